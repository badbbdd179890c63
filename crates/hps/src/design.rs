//! The design flags shared by every analysing command: which conductor
//! diameter (or none), and the options beyond the paper.

use anyhow::{bail, Result};
use clap::Args;
use hps_model::vehicle::compact_number;
use hps_model::Vehicle;
pub use hps_study::Design;

/// Plausibility ranges of the command-line flags, `(lo, hi, unit)`, both
/// ends included; the README's "Input limits" lists them. Together they
/// bound the memory and time of every verb.
pub mod lim {
    pub type Range<T> = (T, T, &'static str);
    /// `--conductor-diameter-mm`, `--designs`, `--bounds-mm`.
    pub const DIAMETER_MM: Range<f64> = (0.1, 200.0, "mm");
    /// `simulate road --speed-kmh`, `--speeds-kmh`.
    pub const ROAD_SPEED_KMH: Range<f64> = (
        hps_study::RUN_SPEED_KMH.0,
        hps_study::RUN_SPEED_KMH.1,
        "km/h",
    );
    /// `simulate bump --speed-kmh`.
    pub const BUMP_SPEED_KMH: Range<f64> = (
        hps_study::BUMP_SPEED_KMH.0,
        hps_study::BUMP_SPEED_KMH.1,
        "km/h",
    );
    pub const BUMP_HEIGHT_M: Range<f64> = (0.001, 0.5, "m");
    pub const BUMP_LENGTH_M: Range<f64> = (0.05, 20.0, "m");
    /// `--distance-m` (100 km at most).
    pub const DISTANCE_M: Range<f64> = (1.0, 1e5, "m");
    pub const SAMPLE_RATE_HZ: Range<f64> = (10.0, 1e4, "Hz");
    pub const RTOL: Range<f64> = (1e-12, 1e-2, "(relative)");
    /// `frf --from-hz`, `--to-hz`.
    pub const FREQUENCY_HZ: Range<f64> = (1e-3, 1e3, "Hz");
    pub const POINTS: Range<usize> = (2, 100_000, "points");
    pub const PARETO: Range<usize> = (2, 201, "points");
    /// `fit --max-iterations`.
    pub const ITERATIONS: Range<usize> = (1, 1000, "iterations");
    pub const WEIGHT: Range<f64> = (0.0, 1.0, "(dimensionless)");
    /// Each end of `--band`, `--band-cycles-per-m`.
    pub const BAND_CYCLES_PER_M: Range<f64> = (1e-3, 10.0, "cycles/m");
    /// `--valve harmonic:<m/s>`.
    pub const HARMONIC_VELOCITY_M_PER_S: Range<f64> = (0.0, 10.0, "m/s");
    /// `--valve harmonic-flow:<m^3/s>`.
    pub const HARMONIC_FLOW_M3_PER_S: Range<f64> = (0.0, 0.1, "m^3/s");
    /// Entries of `--designs` and `--speeds-kmh` lists.
    pub const MAX_LIST: usize = 20;
    /// Samples of one time history (duration × rate, [`super::check_samples`]):
    /// a run holds about `samples × (9 axles + 2 conductors + states + 1) × 8`
    /// bytes, 0.35 GB for the paper's truck at the cap.
    pub const MAX_SAMPLES: f64 = 1e6;
    /// Samples of a history `simulate` streams to its CSV
    /// ([`super::check_streamed_samples`]): memory stays constant, the CSV
    /// takes about `samples × columns × 20` bytes (12 GB for the paper's
    /// truck at the cap; a 100 km road at 18 km/h and 200 Hz).
    pub const MAX_STREAMED_SAMPLES: f64 = 2e7;
}

/// A clap value parser accepting a number in `lo..=hi`; clap names the flag
/// and the value, this names the range and unit.
pub fn ranged<T>(
    (lo, hi, unit): lim::Range<T>,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: std::str::FromStr + PartialOrd + Copy + std::fmt::Display + Send + Sync + 'static,
{
    move |s: &str| match s.trim().parse::<T>() {
        Ok(v) if lo <= v && v <= hi => Ok(v),
        _ => Err(format!(
            "expected a number from {} to {} {unit}",
            shown(lo),
            shown(hi)
        )),
    }
}

/// A range end as a message shows it: an integer as it is, any other number
/// compactly ([`compact_number`]: `1e-12`, not `0.000000000001`).
pub fn shown<T: std::fmt::Display>(x: T) -> String {
    let text = x.to_string();
    match text.parse::<f64>() {
        Ok(v) if text.parse::<u64>().is_err() => compact_number(v),
        _ => text,
    }
}

/// Checks a number `v` given in flag `what` against `range` (for values
/// inside lists and pairs, which clap does not parse).
pub fn in_range(what: &str, v: f64, (lo, hi, unit): lim::Range<f64>) -> Result<f64> {
    if !(v.is_finite() && lo <= v && v <= hi) {
        let [v, lo, hi] = [v, lo, hi].map(compact_number);
        return Err(usage(format!(
            "{what} = {v}: expected a number from {lo} to {hi} {unit}"
        )));
    }
    Ok(v)
}

/// A bad flag: a value outside its range, or flags that do not go together.
/// The binary exits 2 for it, as for clap's own usage errors (a bad vehicle
/// file or a failed run exits 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// A [`UsageError`] as an [`anyhow::Error`].
pub fn usage(message: String) -> anyhow::Error {
    UsageError(message).into()
}

/// Checks the length of one time history: `duration_s × rate_hz` samples at
/// most [`lim::MAX_SAMPLES`].
pub fn check_samples(what: &str, duration_s: f64, rate_hz: f64, hint: &str) -> Result<()> {
    check_sample_cap(what, duration_s, rate_hz, lim::MAX_SAMPLES, hint)
}

/// [`check_samples`] for a history streamed to a file: at most
/// [`lim::MAX_STREAMED_SAMPLES`]; `hint` says what the run can change.
pub fn check_streamed_samples(what: &str, duration_s: f64, rate_hz: f64, hint: &str) -> Result<()> {
    check_sample_cap(what, duration_s, rate_hz, lim::MAX_STREAMED_SAMPLES, hint)
}

/// What a `simulate` run can change to stay under the sample cap.
pub const SIMULATE_HINT: &str = "shorten --distance-m, raise --speed-kmh or lower --sample-rate-hz";

fn check_sample_cap(what: &str, duration_s: f64, rate_hz: f64, cap: f64, hint: &str) -> Result<()> {
    let n = duration_s * rate_hz;
    if !(n.is_finite() && n <= cap) {
        return Err(usage(format!(
            "{what}: {duration_s:.0} s at {rate_hz} Hz is {n:.3e} samples; expected at most {cap:e} \
             ({hint})"
        )));
    }
    Ok(())
}

#[derive(Args, Clone, Debug, Default)]
pub struct DesignArgs {
    /// Set every conductor's inner diameter, mm.
    #[arg(long, value_name = "MM", conflicts_with = "unconnected",
          value_parser = ranged(lim::DIAMETER_MM))]
    pub conductor_diameter_mm: Option<f64>,
    /// Remove all conductors (the unconnected truck).
    #[arg(long)]
    pub unconnected: bool,
    #[command(flatten)]
    pub law: ConductorLawArgs,
}

impl DesignArgs {
    /// The design flags from values (the Python front end's keyword
    /// arguments), with clap's rules: a diameter and `unconnected` exclude
    /// each other, and the law names are the flags' values.
    pub fn from_values(
        conductor_diameter_mm: Option<f64>,
        unconnected: bool,
        conductor_friction: Option<&str>,
        conductor_dynamics: Option<&str>,
    ) -> Result<DesignArgs> {
        if unconnected && conductor_diameter_mm.is_some() {
            return Err(usage(
                "--conductor-diameter-mm cannot be used with --unconnected".into(),
            ));
        }
        if let Some(d) = conductor_diameter_mm {
            in_range("--conductor-diameter-mm", d, lim::DIAMETER_MM)?;
        }
        Ok(DesignArgs {
            conductor_diameter_mm,
            unconnected,
            law: ConductorLawArgs::from_names(conductor_friction, conductor_dynamics)?,
        })
    }

    pub fn apply(&self, v: &Vehicle) -> Result<Vehicle> {
        let mut v = if self.unconnected {
            v.unconnected()
        } else {
            v.clone()
        };
        if let Some(d) = self.conductor_diameter_mm {
            in_range("--conductor-diameter-mm", d, lim::DIAMETER_MM)?;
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

/// Parses the value `s` of flag `flag` as the clap enum `T`.
fn value_enum<T: clap::ValueEnum>(flag: &str, s: &str) -> Result<T> {
    T::from_str(s, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        anyhow::anyhow!("{flag} `{s}`: expected one of {}", names.join(", "))
    })
}

impl ConductorLawArgs {
    /// The law flags from their values (`laminar`, `all-regime`;
    /// `quasi-steady`, `inertance`, `unsteady`); `None` keeps the file's.
    pub fn from_names(friction: Option<&str>, dynamics: Option<&str>) -> Result<Self> {
        Ok(ConductorLawArgs {
            conductor_friction: friction
                .map(|s| value_enum("--conductor-friction", s))
                .transpose()?,
            conductor_dynamics: dynamics
                .map(|s| value_enum("--conductor-dynamics", s))
                .transpose()?,
            inertance: false,
        })
    }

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

/// Refuses a full-layout vehicle (MODEL.md §6) in a command that does not
/// handle one yet (its groups, kerb and sizing index axles, not wheels),
/// instead of computing wrong numbers.
pub fn half_layout_only(v: &Vehicle, verb: &str) -> Result<()> {
    if v.layout == hps_model::vehicle::Layout::Full {
        bail!(
            "hps {verb}: vehicle {:?} has \"layout\": \"full\" (both sides, MODEL.md 6), which this command does not handle yet; \
             linearise, frf, simulate, table2, table3, optimise and report do",
            v.name
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A range error is a usage error (exit 2) and names the value compactly
    /// (found by a hostile-input sweep: 1e308 was printed as its 309 digits).
    #[test]
    fn a_value_out_of_range_is_a_compact_usage_error() {
        let err = in_range("--speed-kmh", 1e308, lim::ROAD_SPEED_KMH).unwrap_err();
        assert!(err.is::<UsageError>());
        let text = err.to_string();
        assert!(
            text.starts_with("--speed-kmh = 1e308: expected a number from 1 to 200 km/h"),
            "{text}"
        );
        assert!(text.len() < 80, "{text}");
        // In range: the value itself comes back.
        assert_eq!(
            in_range("--speed-kmh", 90.0, lim::ROAD_SPEED_KMH).unwrap(),
            90.0
        );
    }
}
