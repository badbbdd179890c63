//! The design flags shared by every analysing command: which conductor
//! diameter (or none), and the options beyond the paper.

use anyhow::{bail, Result};
use clap::Args;
use hps_model::Vehicle;
pub use hps_study::Design;

#[derive(Args, Clone, Debug, Default)]
pub struct DesignArgs {
    /// Set every conductor's inner diameter, mm.
    #[arg(long, value_name = "MM", conflicts_with = "unconnected")]
    pub conductor_diameter_mm: Option<f64>,
    /// Remove all conductors (the unconnected truck).
    #[arg(long)]
    pub unconnected: bool,
    /// Include conductor line inertance (off in the paper).
    #[arg(long)]
    pub inertance: bool,
}

impl DesignArgs {
    pub fn apply(&self, v: &Vehicle) -> Result<Vehicle> {
        let mut v = if self.unconnected {
            v.unconnected()
        } else {
            v.clone()
        };
        if let Some(d) = self.conductor_diameter_mm {
            if !(d.is_finite() && d > 0.0) {
                bail!("--conductor-diameter-mm = {d}: expected a positive diameter in mm");
            }
            v = v.with_conductor_diameter(d * 1e-3)?;
        }
        if self.inertance {
            v = v.with_inertance(true);
        }
        Ok(v)
    }
}

/// Parses a `--designs` list: `unconnected` and/or conductor diameters in mm.
pub fn parse_designs(s: &str) -> Result<Vec<Design>> {
    s.split(',')
        .map(|t| t.trim())
        .filter(|t| !t.is_empty())
        .map(|t| {
            if t.eq_ignore_ascii_case("unconnected") {
                Ok(Design::Unconnected)
            } else {
                match t.parse::<f64>() {
                    Ok(d) if d.is_finite() && d > 0.0 => Ok(Design::ConductorDiameter(d * 1e-3)),
                    _ => bail!("--designs: `{t}` is neither `unconnected` nor a positive conductor diameter in mm"),
                }
            }
        })
        .collect()
}

/// Parses a `--speeds-kmh` list: positive speeds in km/h, comma separated.
pub fn parse_speeds_kmh(s: &str) -> Result<Vec<f64>> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
        })
        .collect::<Option<Vec<f64>>>()
        .filter(|v| !v.is_empty())
        .ok_or_else(|| {
            anyhow::anyhow!("--speeds-kmh `{s}`: expected positive speeds in km/h, comma separated")
        })
}
