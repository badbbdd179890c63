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
    #[command(flatten)]
    pub law: ConductorLawArgs,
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
        Ok(self.law.apply(&v))
    }
}

/// Friction regime of every conductor's quasi-steady law (MODEL.md §3.5a).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrictionArg {
    /// Hagen–Poiseuille (the paper).
    Laminar,
    /// Churchill (1977) over laminar, transition and turbulent flow, plus minor losses K.
    AllRegime,
}

/// Dynamics of every conductor (MODEL.md §3.5a).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsArg {
    /// No flow state (the paper).
    QuasiSteady,
    /// Line inertance ρL/A_c (one state per conductor).
    Inertance,
    /// Frequency-dependent laminar friction: exact Womersley impedance in the
    /// frequency domain, fitted weighting-function states in the time domain.
    Unsteady,
}

/// The conductor-law flags shared by every analysing command. Absent flags
/// keep what the vehicle file says (the paper's fixture: laminar,
/// quasi-steady).
#[derive(Args, Clone, Copy, Debug, Default)]
pub struct ConductorLawArgs {
    /// Friction regime of every conductor: laminar (the paper) or all-regime.
    #[arg(long, value_enum, value_name = "LAW")]
    pub conductor_friction: Option<FrictionArg>,
    /// Dynamics of every conductor: quasi-steady (the paper), inertance or unsteady.
    #[arg(
        long,
        value_enum,
        value_name = "DYNAMICS",
        conflicts_with = "inertance"
    )]
    pub conductor_dynamics: Option<DynamicsArg>,
    /// Shorthand for --conductor-dynamics inertance.
    #[arg(long)]
    pub inertance: bool,
}

impl ConductorLawArgs {
    /// The friction and dynamics the flags ask for (`None`: keep the file's).
    pub fn choice(
        &self,
    ) -> (
        Option<hps_model::ConductorFriction>,
        Option<hps_model::ConductorDynamics>,
    ) {
        use hps_model::{ConductorDynamics as D, ConductorFriction as F};
        let friction = self.conductor_friction.map(|f| match f {
            FrictionArg::Laminar => F::Laminar,
            FrictionArg::AllRegime => F::AllRegime,
        });
        let dynamics = match (self.conductor_dynamics, self.inertance) {
            (Some(DynamicsArg::QuasiSteady), _) => Some(D::QuasiSteady),
            (Some(DynamicsArg::Inertance), _) | (None, true) => Some(D::Inertance),
            (Some(DynamicsArg::Unsteady), _) => Some(D::Unsteady),
            (None, false) => None,
        };
        (friction, dynamics)
    }

    /// The vehicle with the flags' conductor law.
    pub fn apply(&self, v: &Vehicle) -> Vehicle {
        let (friction, dynamics) = self.choice();
        if friction.is_none() && dynamics.is_none() {
            return v.clone();
        }
        v.with_conductor_law(friction, dynamics)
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
