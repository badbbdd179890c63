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
/// The list must not be empty, and no design may appear twice (diameters
/// compared in m to a relative 1e-9, and by their label, which is resolved to
/// 1 µm): two equal designs would overwrite each other's rows and files.
pub fn parse_designs(s: &str) -> Result<Vec<Design>> {
    let mut out: Vec<(String, Design)> = Vec::new();
    for t in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let d = if t.eq_ignore_ascii_case("unconnected") {
            Design::Unconnected
        } else {
            match t.parse::<f64>() {
                Ok(d) if d.is_finite() && d > 0.0 => Design::ConductorDiameter(d * 1e-3),
                _ => bail!("--designs: `{t}` is neither `unconnected` nor a positive conductor diameter in mm"),
            }
        };
        let same = |e: &Design| match (e, &d) {
            (Design::Unconnected, Design::Unconnected) => true,
            (Design::ConductorDiameter(a), Design::ConductorDiameter(b)) => {
                (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
            }
            _ => false,
        };
        if let Some((first, e)) = out.iter().find(|(_, e)| same(e) || e.label() == d.label()) {
            bail!(
                "--designs `{s}`: `{t}` repeats `{first}` (both are {}); expected each design once",
                e.label()
            );
        }
        out.push((t.to_string(), d));
    }
    if out.is_empty() {
        bail!("--designs `{s}` is empty: expected `unconnected` and/or conductor diameters in mm, comma separated");
    }
    Ok(out.into_iter().map(|(_, d)| d).collect())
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
