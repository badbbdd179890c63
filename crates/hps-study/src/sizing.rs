//! Sizing the conductors by optimisation: the static-versus-dynamic
//! load-sharing trade-off of the paper's conclusion (MODEL §4.4), solved with
//! the SCP solver of hps-optim on clarabel.
//!
//! # Design variables
//! `x = [d, (A_v), (V30)]`: the conductor inner diameter `d` (m, every
//! conductor), and optionally the valve area `A_v` (m²) and the static gas
//! volume `V30` (m³). `A_v` and `V30` are the values of the *reference unit*
//! (the `from` unit of the vehicle's first conductor); every unit's value is
//! scaled by the same factor `x / x_base`, so the front unit keeps its ratio
//! to the tandem. The caller gives the bounds; the box scales are fixed
//! typical sizes ([`DIAMETER_SCALE_M`], …), not the box widths.
//!
//! # Measures (of every axle group a conductor reaches)
//! The measured groups are [`sized_groups`]: every group with a unit at an
//! end of some conductor (the paper's truck: its one group, the tandem; the
//! six-axle fixture: the front pair and the tridem; a group no conductor
//! reaches is left out, its sharing does not depend on `d` through its own
//! units). With one such group the measures are exactly that group's, as
//! they always were.
//! - **static** `s(x)`, dimensionless fraction, by default
//!   [`StaticMeasure::BumpPeakImbalance`]: over the 5 km/h speed bump of
//!   Table 2, `s_g = (max_i F̂_i − min_i F̂_i) / mean_i F̂_i` of the peak tyre
//!   forces `F̂_i` of group `g`; for the tandem `|F̂_M − F̂_R| / mean(F̂_M, F̂_R)`.
//!   With several groups `s = max_g s_g`, the worst-shared group: `s_g` is
//!   already the largest of the smooth signed pair differences
//!   `(F̂_i − F̂_j)/mean`, so `s` is the largest of all groups' pairs (one
//!   minimax, no new non-smoothness). A mean over groups would let one
//!   group's good sharing hide another's bad one on the bump.
//!   The alternative [`StaticMeasure::KerbLsc`] is `max_i |LSC_i − 1|` of the
//!   true static load-sharing coefficient under a kerb (`solve_statics`),
//!   over the axles of every measured group. It is
//!   exactly 0 (LSC = 1) for *every* connected diameter, because the conductor
//!   equalises the static pressures (the equaliser makes the truck statically
//!   determinate): it cannot trade off against `d`, which is why the bump
//!   measure is the default. Only the unconnected truck has a kerb LSC ≠ 1.
//! - **dynamic** `D(x)`, in **%**: the spectral DLSC of each group (MODEL
//!   §3.10) under the stochastic valve linearisation re-solved at each road
//!   and speed, on ISO 8608 class `road_class` over `band`; either the mean
//!   over the groups and `speeds_kmh` ([`DynamicMeasure::Mean`], the
//!   default: a random road loads every group at once, and the mean keeps
//!   `D` smooth) or the worst group at the worst speed
//!   ([`DynamicMeasure::Worst`], a minimax over every group and speed solved
//!   in epigraph form). [`SizingMeasures::dlsc_percent`] holds the groups'
//!   mean (or worst) at each speed, [`SizingMeasures::groups`] each group's
//!   own values.
//!
//! # Constraints (all from the same bump run)
//! - conductor Reynolds number: `max_t Re(t) ≤ max_reynolds` (2300 by
//!   default). This is the **bump run's** Re, not the road's: on the random
//!   road at 70 km/h and above the laminar limit is exceeded for d = 20–30 mm
//!   anyway (MODEL §3.5), and the spectral model is linear;
//! - optionally the peak tyre force of every axle `≤ max_tyre_force_n` (N);
//! - optionally every unit's stroke within `stroke_limits_m` (m, compression
//!   positive).
//!
//! Each is scaled to order one, `(value − limit)/limit ≤ 0`.
//!
//! # Non-smoothness, and why the drivers start from a grid
//! `|·|` in the static measure is handled exactly: the measure is the
//! largest of its signed components (`±(F̂_M − F̂_R)/mean`), so a weighted sum
//! becomes a minimax over pieces and an ε-bound becomes two smooth
//! constraints. With the paper's fixture the bump Reynolds number rises from
//! about 870 at 5 mm to 2770 at 11 mm and falls below 2300 again only near
//! 19 mm: the feasible set `{Re ≤ 2300}` is two intervals (about [5, 8.1] and
//! [18.9, 40] mm), and `|F̂_M − F̂_R|` has three zeros (about 13.5, 20.5
//! and 36 mm), each a local minimum. A local solver cannot cross from one
//! basin to another, so every driver first evaluates a start grid (uniform
//! in `d`, refined towards every sign change of the imbalance and of the
//! constraints; other variables at their start values) and runs each SCP
//! solve from the best `starts` grid points in different basins, keeping
//! the best result (an ε-point of a front from its one best candidate; see
//! [`SizingSettings::starts`]).
//!
//! # One sizing, one cache
//! A [`Sizing`] holds the vehicle, the settings and a cache of evaluated
//! designs shared by its drivers (the weighted optimum, the front and the
//! schedule, which all start from the same grid); [`Sizing::study`] runs the
//! three in parallel after evaluating that grid once. The cache returns the
//! very measures an evaluation computes, so every result is bit-identical to
//! the free functions' ([`optimise_weighted`], [`pareto`],
//! [`semi_active_schedule`]), which build a `Sizing` each; each result's
//! `evaluations` counts the designs its driver needed, wherever they were
//! computed. Progress (designs evaluated, solves finished) goes to a
//! callback ([`Sizing::with_progress`]); the crate does no IO.
//!
//! Peak forces, Re and strokes are read from the run sampled at 1 kHz and
//! refined by a parabola through the largest sample and its neighbours, so
//! they are smooth in `x` to about 1e-8 relative (plain sample maxima jump as
//! the peak moves between samples); the SCP's finite-difference step is
//! chosen for that accuracy (see [`SizingSettings::default`]).

use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use hps_metrics::QuadConfig;
use hps_model::{solve_statics, Model, StaticCase, Vehicle};
use hps_optim::{knee, solve, Bounds, IterationRecord, Knee, Problem, ScpSettings, ScpStatus};
use hps_road::{Band, RoadClass, Speed, SpeedBump};
use hps_sim::{bump_protocol, simulate, SimSettings, REYNOLDS_LIMIT};
use rayon::prelude::*;
use serde::Serialize;

use crate::spectral::{spectral_load_sharing, ValveChoice};
use crate::stochastic::StochasticSettings;
use crate::tables::{BumpSettings, PAPER_TABLE3_SPEEDS_KMH};
use crate::{Design, RoadSpectrum, StudyError};

/// Typical size of a conductor diameter change, m: the SCP's scale for `d`.
pub const DIAMETER_SCALE_M: f64 = 0.01;
/// Typical size of a valve-area change, m²: the SCP's scale for `A_v`.
pub const VALVE_AREA_SCALE_M2: f64 = 1e-5;
/// Typical size of a gas-volume change, m³: the SCP's scale for `V30`.
pub const GAS_VOLUME_SCALE_M3: f64 = 5e-4;
/// Weight of the other objective when a Pareto anchor is solved
/// lexicographically (dimensionless): the static anchor minimises
/// `s/s_ref + δ D/D_ref`, the dynamic one `D/D_ref + δ s/s_ref`.
pub const SIZING_ANCHOR_WEIGHT: f64 = 1e-4;

/// Why a sizing study could not be computed. Numerical outcomes of the
/// candidates the search visits (a solve that hit its iteration limit, an
/// infeasible design, a bump run that stopped early) are data that steer the
/// search; but a design *reported* as a result (the weighted optimum, the
/// paper's designs, the schedule's fixed and bump designs, the schedule rows)
/// must come from complete evaluations, otherwise the driver returns
/// [`StudyError::RunFailed`] (inside [`SizingError::Study`]) or
/// [`SizingError::Evaluation`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SizingError {
    /// A setting is out of range.
    #[error("{field} = {value}: expected {expected}")]
    Setting {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// A variable's bounds are not finite, positive and increasing.
    #[error("{field} = [{lo}, {hi}]: expected finite bounds with 0 < lo < hi")]
    Bounds {
        field: &'static str,
        lo: f64,
        hi: f64,
    },
    /// The kerb of [`StaticMeasure::KerbLsc`] names no axle (or, in the
    /// full layout, wheel station) of the vehicle.
    #[error("static_measure.axle = {axle:?}: expected the name of an axle of the vehicle (or of a wheel station such as ML in a full-layout file)")]
    UnknownAxle { axle: String },
    /// A normalisation reference is not finite or not above
    /// [`NORMALISATION_FLOOR`].
    #[error("normalisation: the {measure} reference is {value}; it must be finite and above 1e-9 (the kerb LSC measure is 0 for every connected design and cannot be normalised)")]
    Normalisation { measure: &'static str, value: f64 },
    /// The base vehicle has no conductor, so there is no diameter to size.
    #[error("vehicle {vehicle:?} has no conductor: there is no diameter to size")]
    NoConductor { vehicle: String },
    /// No axle group has a unit at an end of a conductor: no group's load
    /// sharing depends on the diameter.
    #[error("vehicle {vehicle:?}: no axle group has a unit at an end of a conductor, so there is no group whose load sharing the diameter sizes")]
    NoSizedGroup { vehicle: String },
    /// A design reported as a result could not be evaluated completely.
    #[error("{design}: the measures could not be evaluated ({why}); no result is reported from an incomplete evaluation")]
    Evaluation { design: String, why: String },
    /// A failure of the study layer (vehicle, road, group, a run that stopped early).
    #[error(transparent)]
    Study(#[from] StudyError),
    /// The optimiser rejected its input.
    #[error("optimiser: {0}")]
    Optim(#[from] hps_optim::OptimError),
}

/// Checks that measures reported as a result come from complete runs.
fn reported(m: &SizingMeasures) -> Result<(), SizingError> {
    if let Some(b) = m.bump.as_ref().filter(|b| !b.finished) {
        return Err(StudyError::RunFailed {
            design: m.label.clone(),
            run: "bump run".into(),
            time_s: b.stopped_at_s.unwrap_or(f64::NAN),
            status: b.stop_reason.clone(),
        }
        .into());
    }
    if let Some(why) = &m.failure {
        return Err(SizingError::Evaluation {
            design: m.label.clone(),
            why: why.clone(),
        });
    }
    Ok(())
}

fn setting(field: &'static str, value: f64, expected: &'static str) -> SizingError {
    SizingError::Setting {
        field,
        value,
        expected,
    }
}

/// The static load-sharing measure (dimensionless fraction; see the module
/// docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum StaticMeasure {
    /// `(max_i F̂_i − min_i F̂_i) / mean_i F̂_i` of the group's peak tyre forces
    /// over the bump of [`SizingSettings::bump`] (the default).
    BumpPeakImbalance,
    /// `max_i |LSC_i − 1|` of the group under a static kerb of `height_m` (m)
    /// under axle `axle`, from `solve_statics`. Exactly 0 for every connected
    /// design (see the module docs).
    KerbLsc { axle: String, height_m: f64 },
}

/// How the per-speed DLSC values are combined into the dynamic measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum DynamicMeasure {
    /// Mean over the speeds (the default).
    Mean,
    /// Worst (largest) over the speeds: minimax, in epigraph form.
    Worst,
}

/// Bounds of the design variables, SI. `None`: the variable is not a design
/// variable and keeps the base vehicle's value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SizingBounds {
    /// Conductor inner diameter `[lo, hi]`, m [[0.005, 0.040]].
    pub diameter_m: [f64; 2],
    /// Reference unit's valve area `[lo, hi]`, m² [None].
    pub valve_area_m2: Option<[f64; 2]>,
    /// Reference unit's static gas volume `[lo, hi]`, m³ [None].
    pub gas_volume_m3: Option<[f64; 2]>,
}

impl Default for SizingBounds {
    fn default() -> Self {
        SizingBounds {
            diameter_m: [0.005, 0.040],
            valve_area_m2: None,
            gas_volume_m3: None,
        }
    }
}

/// How the two measures are made comparable in [`optimise_weighted`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Normalisation {
    /// `s_ref` = static measure at `d = lo`, `D_ref` = dynamic measure at
    /// `d = hi` (other variables at their start values): each measure's
    /// value at the diameter bound where it is worst, so both normalised
    /// objectives run from about 1 down to their optimum (the default).
    AtDiameterBounds,
    /// Given references: static (fraction) and dynamic (%).
    Given {
        static_ref: f64,
        dynamic_ref_percent: f64,
    },
}

/// Settings of [`semi_active_schedule`]. Defaults in brackets.
#[derive(Clone, Debug, PartialEq)]
pub struct ScheduleSettings {
    /// Road classes to schedule for [empty: `SizingSettings::road_class`].
    pub classes: Vec<RoadClass>,
    /// Largest static measure (fraction) the best fixed diameter may have on
    /// the bump [0.02].
    pub static_limit: f64,
}

impl Default for ScheduleSettings {
    fn default() -> Self {
        ScheduleSettings {
            classes: Vec::new(),
            static_limit: 0.02,
        }
    }
}

/// Settings of the sizing drivers. Defaults in brackets.
#[derive(Clone, Debug)]
pub struct SizingSettings {
    /// Design variables and their bounds [d in [5, 40] mm only].
    pub variables: SizingBounds,
    /// Static measure [bump peak imbalance].
    pub static_measure: StaticMeasure,
    /// Dynamic measure [mean over the speeds].
    pub dynamic_measure: DynamicMeasure,
    /// ISO 8608 class of the random road \[A\].
    pub road_class: RoadClass,
    /// Wavenumber band, cycles/m [0.01–0.5].
    pub band: Band,
    /// Coherence of a full vehicle's two tracks [`None`: the vehicle's
    /// default, [`crate::default_coherence`]].
    pub coherence: Option<hps_road::Coherence>,
    /// Speeds of the dynamic measure, km/h [60, 70, 80, 90].
    pub speeds_kmh: Vec<f64>,
    /// The bump run [Table 2's bump at 5 km/h, sampled at 1 kHz so that the
    /// parabolic peak refinement is accurate].
    pub bump: BumpSettings,
    /// Largest conductor Reynolds number on the bump [Some(2300)].
    pub max_reynolds: Option<f64>,
    /// Largest peak tyre force of any axle on the bump, N [None].
    pub max_tyre_force_n: Option<f64>,
    /// Stroke range every unit must stay within on the bump, m, `[lo, hi]`
    /// with `lo < 0 < hi` (compression positive) [None].
    pub stroke_limits_m: Option<[f64; 2]>,
    /// Normalisation of the weighted objective [at the diameter bounds].
    pub normalisation: Normalisation,
    /// Stochastic fixed point at each speed [hps-study defaults].
    pub stochastic: StochasticSettings,
    /// Quadrature of the spectral DLSC [hps-metrics defaults].
    pub quad: QuadConfig,
    /// SCP solver [see [`SizingSettings::default`]].
    pub scp: ScpSettings,
    /// Points of the coarse start grid over `d` (≥ 2) [15: 2.5 mm apart on
    /// [5, 40] mm, so both Reynolds-feasible intervals are sampled].
    pub grid_points: usize,
    /// Starts of the weighted, anchor and best-fixed solves (≥ 1) \[3\]: the
    /// best candidates of the start grid in different basins (more than half
    /// a grid spacing apart in `d`); the best result is kept. An ε-point of
    /// the front starts only from the candidate with the least dynamic
    /// measure among those meeting its bound: its objective rises with `d`
    /// here, so that candidate lies in the optimum's basin.
    pub starts: usize,
    /// The semi-active schedule \[defaults\].
    pub schedule: ScheduleSettings,
}

impl Default for SizingSettings {
    /// The defaults in brackets on each field. The SCP settings are tuned
    /// for simulation-based functions (hps-optim's caveat): the measures are
    /// accurate to about 1e-8 relative, so the finite-difference step is
    /// `5e-3` of the scale (≈ ε^(1/3); 50 µm of diameter), the predicted
    /// reduction tolerance is raised to 1e-7 of the objective, the step
    /// tolerance is 1e-4 scaled units (1 µm of diameter), constraints count as
    /// met within 1e-6 (scaled to order one), and at most 40 subproblems.
    fn default() -> Self {
        SizingSettings {
            variables: SizingBounds::default(),
            static_measure: StaticMeasure::BumpPeakImbalance,
            dynamic_measure: DynamicMeasure::Mean,
            road_class: RoadClass::A,
            band: Band::new(0.01, 0.5).expect("valid band"),
            coherence: None,
            speeds_kmh: PAPER_TABLE3_SPEEDS_KMH.to_vec(),
            bump: BumpSettings {
                sim: SimSettings {
                    sample_rate_hz: 1000.0,
                    ..SimSettings::default()
                },
                ..BumpSettings::default()
            },
            max_reynolds: Some(REYNOLDS_LIMIT),
            max_tyre_force_n: None,
            stroke_limits_m: None,
            normalisation: Normalisation::AtDiameterBounds,
            stochastic: StochasticSettings::default(),
            quad: QuadConfig::default(),
            scp: ScpSettings {
                max_iterations: 40,
                fd_step: 5e-3,
                reduction_tol: 1e-7,
                step_tol: 1e-4,
                feasibility_tol: 1e-6,
                ..ScpSettings::default()
            },
            grid_points: 15,
            starts: 3,
            schedule: ScheduleSettings::default(),
        }
    }
}

fn check_bounds(field: &'static str, b: [f64; 2]) -> Result<(), SizingError> {
    let [lo, hi] = b;
    if lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi {
        Ok(())
    } else {
        Err(SizingError::Bounds { field, lo, hi })
    }
}

fn check_positive(field: &'static str, v: f64, expected: &'static str) -> Result<(), SizingError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(setting(field, v, expected))
    }
}

impl SizingSettings {
    /// Checks every setting against `base`; the first problem found is
    /// returned, naming the field and the value.
    pub fn validate(&self, base: &Vehicle) -> Result<(), SizingError> {
        check_bounds("variables.diameter_m", self.variables.diameter_m)?;
        if let Some(b) = self.variables.valve_area_m2 {
            check_bounds("variables.valve_area_m2", b)?;
        }
        if let Some(b) = self.variables.gas_volume_m3 {
            check_bounds("variables.gas_volume_m3", b)?;
        }
        if self.speeds_kmh.is_empty() {
            return Err(setting(
                "speeds_kmh (number of speeds)",
                0.0,
                "at least one speed",
            ));
        }
        for &v in &self.speeds_kmh {
            check_positive("speeds_kmh", v, "a positive speed in km/h")?;
        }
        if let Some(r) = self.max_reynolds {
            check_positive("max_reynolds", r, "a positive Reynolds number")?;
        }
        if let Some(f) = self.max_tyre_force_n {
            check_positive("max_tyre_force_n", f, "a positive force in N")?;
        }
        if let Some([lo, hi]) = self.stroke_limits_m {
            if !(lo.is_finite() && lo < 0.0) {
                return Err(setting(
                    "stroke_limits_m[0]",
                    lo,
                    "a negative (rebound) stroke in m",
                ));
            }
            if !(hi.is_finite() && hi > 0.0) {
                return Err(setting(
                    "stroke_limits_m[1]",
                    hi,
                    "a positive (compression) stroke in m",
                ));
            }
        }
        if let Normalisation::Given {
            static_ref,
            dynamic_ref_percent,
        } = self.normalisation
        {
            check_ref("static", static_ref)?;
            check_ref("dynamic", dynamic_ref_percent)?;
        }
        if let StaticMeasure::KerbLsc { axle, height_m } = &self.static_measure {
            if kerb_stations(base, axle)?.is_empty() {
                return Err(SizingError::UnknownAxle { axle: axle.clone() });
            }
            if !(height_m.is_finite() && *height_m != 0.0) {
                return Err(setting(
                    "static_measure.height_m",
                    *height_m,
                    "a finite, non-zero kerb height in m",
                ));
            }
        }
        if self.grid_points < 2 {
            return Err(setting(
                "grid_points",
                self.grid_points as f64,
                "at least 2 grid points",
            ));
        }
        if self.starts == 0 {
            return Err(setting("starts", 0.0, "at least 1 start per solve"));
        }
        check_positive(
            "schedule.static_limit",
            self.schedule.static_limit,
            "a positive static measure (fraction)",
        )?;
        check_positive(
            "bump.height_m",
            self.bump.height_m,
            "a positive height in m",
        )?;
        check_positive(
            "bump.length_m",
            self.bump.length_m,
            "a positive length in m",
        )?;
        self.scp.validate()?;
        if base.conductors.is_empty() {
            return Err(SizingError::NoConductor {
                vehicle: base.name.clone(),
            });
        }
        if base.groups.is_empty() {
            return Err(StudyError::NoGroup {
                vehicle: base.name.clone(),
            }
            .into());
        }
        if sized_groups(base).is_empty() {
            return Err(SizingError::NoSizedGroup {
                vehicle: base.name.clone(),
            });
        }
        Ok(())
    }

    /// The SCP solves [`Sizing::study`] runs at most with a front of
    /// `n_points` (a progress bar's length): the weighted optimum's and
    /// each anchor's starts, one per interior point of the front, the best
    /// fixed diameter's starts and one per schedule row.
    pub fn study_solves(&self, n_points: usize) -> usize {
        let classes = self.schedule.classes.len().max(1);
        4 * self.starts + n_points.saturating_sub(2) + classes * self.speeds_kmh.len()
    }

    /// The design box with the fixed scales ([`DIAMETER_SCALE_M`], …).
    fn bounds(&self) -> Result<Bounds, SizingError> {
        let v = &self.variables;
        let mut lo = vec![v.diameter_m[0]];
        let mut hi = vec![v.diameter_m[1]];
        let mut scale = vec![DIAMETER_SCALE_M];
        if let Some([l, h]) = v.valve_area_m2 {
            lo.push(l);
            hi.push(h);
            scale.push(VALVE_AREA_SCALE_M2);
        }
        if let Some([l, h]) = v.gas_volume_m3 {
            lo.push(l);
            hi.push(h);
            scale.push(GAS_VOLUME_SCALE_M3);
        }
        Ok(Bounds::new(lo, hi)?.with_scale(scale)?)
    }

    fn roads(&self, class: RoadClass, vehicle: &Vehicle) -> Result<Vec<RoadSpectrum>, SizingError> {
        let coherence = self
            .coherence
            .clone()
            .unwrap_or_else(|| crate::default_coherence(vehicle));
        self.speeds_kmh
            .iter()
            .map(|&v| {
                Ok(RoadSpectrum::new(
                    class,
                    self.band,
                    Speed::from_kmh(v).map_err(StudyError::from)?,
                    coherence.clone(),
                ))
            })
            .collect()
    }
}

/// Smallest usable normalisation reference (fraction for the static, % for
/// the dynamic measure): below it a measure is zero to the accuracy of the
/// solvers behind it (the kerb LSC measure of a connected design is about
/// 2e-16).
pub const NORMALISATION_FLOOR: f64 = 1e-9;

fn check_ref(measure: &'static str, value: f64) -> Result<(), SizingError> {
    if value.is_finite() && value > NORMALISATION_FLOOR {
        Ok(())
    } else {
        Err(SizingError::Normalisation { measure, value })
    }
}

/// What the bump run gave (SI).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BumpMeasures {
    /// The run reached its end time.
    pub finished: bool,
    /// How it ended (`Finished`, or why not).
    pub status: String,
    /// When a run that did not finish stopped, s (absent if it finished).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped_at_s: Option<f64>,
    /// How it ended, without the time (`RunStatus`'s display form).
    #[serde(skip)]
    pub stop_reason: String,
    /// Peak tyre force per axle, N (parabolic refinement of the samples).
    pub peak_tyre_force_n: Vec<f64>,
    /// `(F̂_first − F̂_last) / mean` over the first sized group, signed
    /// (fraction): which end of the group peaks higher (every group's is in
    /// [`GroupMeasures::signed_imbalance`]).
    pub signed_imbalance: f64,
    /// The same for every sized group, in order.
    #[serde(skip)]
    pub(crate) group_signed_imbalance: Vec<f64>,
    /// Highest Reynolds number per conductor (dimensionless).
    pub max_reynolds: Vec<f64>,
    /// Smallest and largest stroke per unit, m (compression positive).
    pub stroke_range_m: Vec<[f64; 2]>,
}

/// One constraint at one design: `value ≤ 0` is feasible (scaled to order
/// one, `(quantity − limit)/limit`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConstraintValue {
    pub name: String,
    pub value: f64,
}

/// Both measures and the constraints of one design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SizingMeasures {
    /// `d = 20 mm`, `unconnected`, or the design vector in mm, mm², L.
    pub label: String,
    /// Conductor diameter, m (None: unconnected).
    pub diameter_m: Option<f64>,
    /// Reference unit's valve area, m².
    pub valve_area_m2: f64,
    /// Reference unit's static gas volume, m³.
    pub gas_volume_m3: f64,
    /// The static measure, dimensionless fraction (NaN if it could not be
    /// evaluated).
    pub static_measure: f64,
    /// The bump run (None if the model could not be built).
    pub bump: Option<BumpMeasures>,
    /// Static LSC per axle of the sized groups (group by group) under the
    /// kerb, with [`StaticMeasure::KerbLsc`].
    pub kerb_lsc: Option<Vec<f64>>,
    /// Speeds of `dlsc_percent`, km/h.
    pub speeds_kmh: Vec<f64>,
    /// Spectral DLSC at each speed, %: the group's, or with several sized
    /// groups their mean ([`DynamicMeasure::Mean`]) or largest
    /// ([`DynamicMeasure::Worst`]).
    pub dlsc_percent: Vec<f64>,
    /// The dynamic measure (mean or worst of `dlsc_percent`), %.
    pub dynamic_percent: f64,
    /// Each sized group's own measures, when there are several (with one
    /// group they are the totals above and are left out).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupMeasures>,
    /// Every stochastic fixed point converged.
    pub stochastic_converged: bool,
    /// The bump constraints.
    pub constraints: Vec<ConstraintValue>,
    /// `max(0, max constraint)`, NaN if not evaluated.
    pub max_violation: f64,
    /// Why the evaluation failed, if it did (a numerical outcome).
    pub failure: Option<String>,
    /// Signed pieces whose maximum is the static measure.
    #[serde(skip)]
    static_components: Vec<f64>,
    /// Every group's DLSC at every speed (speed-major): the pieces of the
    /// worst-case dynamic measure.
    #[serde(skip)]
    dynamic_pieces: Vec<f64>,
}

impl SizingMeasures {
    /// All measures finite and every constraint within `tol`.
    pub fn feasible(&self, tol: f64) -> bool {
        self.failure.is_none()
            && self.static_measure.is_finite()
            && self.dynamic_percent.is_finite()
            && self.max_violation <= tol
    }

    /// The normalised weighted objective
    /// `w s/s_ref + (1 − w) D/D_ref` (dimensionless).
    pub fn weighted(&self, weight: f64, norm: &[f64; 2]) -> f64 {
        weight * self.static_measure / norm[0] + (1.0 - weight) * self.dynamic_percent / norm[1]
    }

    fn dynamic_components(&self, how: DynamicMeasure) -> Vec<f64> {
        match how {
            DynamicMeasure::Mean => vec![self.dynamic_percent],
            DynamicMeasure::Worst => self.dynamic_pieces.clone(),
        }
    }
}

/// One sized group's part of [`SizingMeasures`] (vehicles with several
/// sized groups).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupMeasures {
    /// The group's name and axles, as in the vehicle file.
    pub name: String,
    pub axles: Vec<String>,
    /// The group's static measure (fraction): its peak imbalance over the
    /// bump, or `max |LSC − 1|` of its axles on the kerb.
    pub static_measure: f64,
    /// `(F̂_first − F̂_last) / mean` of the group over the bump (fraction;
    /// NaN without a finished bump run).
    pub signed_imbalance: f64,
    /// The group's spectral DLSC at each speed, %.
    pub dlsc_percent: Vec<f64>,
    /// Mean or worst of `dlsc_percent`, %.
    pub dynamic_percent: f64,
}

/// The axle groups a sizing measures: every group with a unit at either end
/// of a conductor (a group no conductor reaches shares load the same way
/// whatever the diameter), as indices into `vehicle.groups`, in file order.
pub fn sized_groups(vehicle: &Vehicle) -> Vec<usize> {
    // The axle and (full layout) the wheel station of each conductor's ends.
    let ends: Vec<String> = vehicle
        .conductors
        .iter()
        .flat_map(|c| [&c.from, &c.to])
        .filter_map(|unit| vehicle.units.iter().find(|u| &u.name == unit))
        .flat_map(|u| {
            let station = u.side.map(|s| {
                format!(
                    "{}{}",
                    u.axle,
                    if s == hps_model::vehicle::Side::Left {
                        "L"
                    } else {
                        "R"
                    }
                )
            });
            std::iter::once(u.axle.clone()).chain(station)
        })
        .collect();
    (0..vehicle.groups.len())
        .filter(|&g| vehicle.groups[g].axles.iter().any(|a| ends.contains(a)))
        .collect()
}

/// The wheel stations (road inputs) under a kerb named by an axle (both
/// wheels of a full vehicle's axle) or a wheel station (`ML`).
fn kerb_stations(base: &Vehicle, name: &str) -> Result<Vec<usize>, SizingError> {
    let model = Model::new(base).map_err(StudyError::from)?;
    Ok(model.group_stations(&[name.to_string()]))
}

/// The sized groups' DLSC at one road as one value (%): the group's own
/// with one group; with several their mean ([`DynamicMeasure::Mean`]) or
/// the largest ([`DynamicMeasure::Worst`]), NaN if one is NaN.
fn combine_groups(values: &[f64], how: DynamicMeasure) -> f64 {
    if let [one] = values {
        return *one;
    }
    if values.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    combine_speeds(values, how)
}

/// The dynamic measure from one value per road (%): the mean, or the
/// largest.
fn combine_speeds(values: &[f64], how: DynamicMeasure) -> f64 {
    match how {
        DynamicMeasure::Mean => values.iter().sum::<f64>() / values.len() as f64,
        DynamicMeasure::Worst => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

/// Largest value of a sampled signal, refined by the parabola through the
/// largest sample and its neighbours (exact for a quadratic peak; smooth in
/// the signal's parameters, unlike the plain sample maximum).
fn refined_peak(v: &[f64]) -> f64 {
    let Some((i, &b)) = v
        .iter()
        .enumerate()
        .filter(|(_, x)| x.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
    else {
        return f64::NAN;
    };
    if i == 0 || i + 1 >= v.len() {
        return b;
    }
    let (a, c) = (v[i - 1], v[i + 1]);
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        b - 0.125 * (c - a) * (c - a) / den
    } else {
        b
    }
}

/// A design vector and its measures.
type Candidate = (Vec<f64>, Arc<SizingMeasures>);

/// The cache key of a design vector: the bits of its values.
type Key = Vec<u64>;

fn key_of(x: &[f64]) -> Key {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Measures by design vector, shared by the drivers of one [`Sizing`] that
/// evaluate designs the same way (same design variables, roads and
/// measures): the weighted optimum, the front and the schedule all start
/// from the same grid, which is then evaluated once.
#[derive(Default)]
struct Cache {
    map: Mutex<HashMap<Key, Arc<SizingMeasures>>>,
}

/// Counts of one [`Sizing`] and its progress callback.
struct Monitor<'a> {
    /// Model evaluations run (bump run plus every road), all drivers.
    evaluations: AtomicUsize,
    /// SCP solves finished, all drivers.
    solves: AtomicUsize,
    callback: Option<&'a (dyn Fn(SizingProgress) + Sync)>,
}

impl Monitor<'_> {
    fn new() -> Self {
        Monitor {
            evaluations: AtomicUsize::new(0),
            solves: AtomicUsize::new(0),
            callback: None,
        }
    }

    fn progress(&self) -> SizingProgress {
        SizingProgress {
            evaluations: self.evaluations.load(Ordering::Relaxed),
            solves: self.solves.load(Ordering::Relaxed),
        }
    }

    fn tick(&self, counter: &AtomicUsize) {
        counter.fetch_add(1, Ordering::Relaxed);
        if let Some(f) = self.callback {
            f(self.progress());
        }
    }
}

/// A sized group: its index in `vehicle.groups` and its axles' indices.
struct SizedGroup {
    index: usize,
    axles: Vec<usize>,
    /// The wheels whose bump peaks are compared with each other: all of
    /// them in the half vehicle; in the full one the wheels of each track
    /// (a lateral difference, which a static CG offset makes and no
    /// diameter removes, is not a load-sharing error), unless no track has
    /// two of the group's wheels.
    parts: Vec<Vec<usize>>,
}

/// [`SizedGroup::parts`] of a group's wheel stations.
fn track_parts(model: &Model, stations: &[usize]) -> Vec<Vec<usize>> {
    let parts: Vec<Vec<usize>> = (0..model.n_tracks())
        .map(|t| {
            stations
                .iter()
                .copied()
                .filter(|&i| model.station_track(i) == t)
                .collect::<Vec<_>>()
        })
        .filter(|p| p.len() >= 2)
        .collect();
    if parts.is_empty() {
        vec![stations.to_vec()]
    } else {
        parts
    }
}

/// Evaluates the designs of one driver, through the [`Cache`] it shares
/// (the drivers revisit grid points, start points and optima), and counts
/// the designs this driver needed, whether it or another driver ran them.
struct Evaluator<'a> {
    base: &'a Vehicle,
    settings: &'a SizingSettings,
    /// The groups measured ([`sized_groups`]).
    groups: Vec<SizedGroup>,
    /// The wheel stations' names (the axles of a half vehicle).
    stations: Vec<String>,
    /// The stations under the kerb of [`StaticMeasure::KerbLsc`].
    kerb: Vec<usize>,
    /// The dynamic measure's roads (one per speed; for the schedule one per
    /// class and speed).
    roads: Vec<RoadSpectrum>,
    /// The reference unit's base valve area (m²) and gas volume (m³).
    base_area: f64,
    base_volume: f64,
    cache: Arc<Cache>,
    monitor: &'a Monitor<'a>,
    /// The design vectors this driver asked for.
    requested: Mutex<HashSet<Key>>,
    /// Designs this driver needed: distinct design vectors, plus every
    /// design of [`Evaluator::design`].
    evaluations: AtomicUsize,
}

impl<'a> Evaluator<'a> {
    fn new(
        base: &'a Vehicle,
        settings: &'a SizingSettings,
        roads: Vec<RoadSpectrum>,
        cache: Arc<Cache>,
        monitor: &'a Monitor<'a>,
    ) -> Result<Self, SizingError> {
        settings.validate(base)?;
        let model = Model::new(base).map_err(StudyError::from)?;
        let groups = sized_groups(base)
            .into_iter()
            .map(|g| {
                let axles = model.group_stations(&base.groups[g].axles);
                SizedGroup {
                    index: g,
                    parts: track_parts(&model, &axles),
                    axles,
                }
            })
            .collect();
        let kerb = match &settings.static_measure {
            StaticMeasure::KerbLsc { axle, .. } => model.group_stations(std::slice::from_ref(axle)),
            StaticMeasure::BumpPeakImbalance => Vec::new(),
        };
        let stations = model.axles.iter().map(|a| a.name.clone()).collect();
        let ref_unit = base
            .unit_index(&base.conductors[0].from)
            .expect("validated conductor");
        Ok(Evaluator {
            base,
            settings,
            groups,
            stations,
            kerb,
            roads,
            base_area: base.units[ref_unit].valve.area_m2,
            base_volume: base.units[ref_unit].gas_volume_m3,
            cache,
            monitor,
            requested: Mutex::new(HashSet::new()),
            evaluations: AtomicUsize::new(0),
        })
    }

    fn evaluations(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }

    /// Numbers of static components, dynamic components and bump
    /// constraints every successful evaluation yields.
    fn shape(&self) -> (usize, usize, usize) {
        let s = self.settings;
        let ns = self
            .groups
            .iter()
            .map(|g| match s.static_measure {
                StaticMeasure::BumpPeakImbalance => {
                    g.parts.iter().map(|p| p.len() * (p.len() - 1)).sum()
                }
                StaticMeasure::KerbLsc { .. } => 2 * g.axles.len(),
            })
            .sum();
        let nd = match s.dynamic_measure {
            DynamicMeasure::Mean => 1,
            DynamicMeasure::Worst => self.roads.len() * self.groups.len(),
        };
        let nc = usize::from(s.max_reynolds.is_some()) * self.base.conductors.len()
            + usize::from(s.max_tyre_force_n.is_some()) * self.stations.len()
            + usize::from(s.stroke_limits_m.is_some()) * 2 * self.base.units.len();
        (ns, nd, nc)
    }

    /// The start values of the design vector: `d` at the middle of its box,
    /// the other variables at the base vehicle's values clamped into theirs.
    fn start_values(&self) -> Vec<f64> {
        let v = &self.settings.variables;
        let mut x = vec![0.5 * (v.diameter_m[0] + v.diameter_m[1])];
        if let Some([l, h]) = v.valve_area_m2 {
            x.push(self.base_area.clamp(l, h));
        }
        if let Some([l, h]) = v.gas_volume_m3 {
            x.push(self.base_volume.clamp(l, h));
        }
        x
    }

    /// `(A_v, V30)` of the reference unit for design vector `x`.
    fn area_volume(&self, x: &[f64]) -> (f64, f64) {
        let v = &self.settings.variables;
        let mut k = 1;
        let mut next = |on: bool, base: f64| {
            if on {
                k += 1;
                x[k - 1]
            } else {
                base
            }
        };
        let a = next(v.valve_area_m2.is_some(), self.base_area);
        let vol = next(v.gas_volume_m3.is_some(), self.base_volume);
        (a, vol)
    }

    /// The vehicle of design vector `x`.
    fn vehicle(&self, x: &[f64]) -> Result<Vehicle, StudyError> {
        let mut v = self.base.with_conductor_diameter(x[0])?;
        let (a, vol) = self.area_volume(x);
        let (fa, fv) = (a / self.base_area, vol / self.base_volume);
        for u in &mut v.units {
            u.valve.area_m2 *= fa;
            u.gas_volume_m3 *= fv;
        }
        v.validate()?;
        Ok(v)
    }

    /// Measures of design vector `x` (cached). Two threads that miss the
    /// same design at once both evaluate it (the first result is kept; both
    /// are the same), which is rare and never blocks a thread.
    fn at(&self, x: &[f64]) -> Arc<SizingMeasures> {
        let key = key_of(x);
        if self
            .requested
            .lock()
            .expect("requested")
            .insert(key.clone())
        {
            self.evaluations.fetch_add(1, Ordering::Relaxed);
        }
        if let Some(m) = self.cache.map.lock().expect("cache").get(&key) {
            return m.clone();
        }
        let (a, vol) = self.area_volume(x);
        let label = format!(
            "d = {:.3} mm, A_v = {:.2} mm², V30 = {:.3} L",
            x[0] * 1e3,
            a * 1e6,
            vol * 1e3
        );
        let m = match self.vehicle(x) {
            Ok(v) => self.measure(&v, label, Some(x[0]), a, vol),
            Err(e) => self.failed(label, Some(x[0]), a, vol, e.to_string()),
        };
        let mut cache = self.cache.map.lock().expect("cache");
        cache.entry(key).or_insert_with(|| Arc::new(m)).clone()
    }

    /// Measures of one of the paper's designs (other variables at base).
    fn design(&self, design: &Design) -> SizingMeasures {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let label = design.label();
        let d = match design {
            Design::ConductorDiameter(d) => Some(*d),
            Design::Unconnected => None,
        };
        match design.apply(self.base) {
            Ok(v) => self.measure(&v, label, d, self.base_area, self.base_volume),
            Err(e) => self.failed(label, d, self.base_area, self.base_volume, e.to_string()),
        }
    }

    fn failed(
        &self,
        label: String,
        d: Option<f64>,
        a: f64,
        vol: f64,
        why: String,
    ) -> SizingMeasures {
        SizingMeasures {
            label,
            diameter_m: d,
            valve_area_m2: a,
            gas_volume_m3: vol,
            static_measure: f64::NAN,
            bump: None,
            kerb_lsc: None,
            speeds_kmh: self.roads.iter().map(|r| r.speed.mps() * 3.6).collect(),
            dlsc_percent: vec![f64::NAN; self.roads.len()],
            dynamic_percent: f64::NAN,
            groups: Vec::new(),
            stochastic_converged: false,
            constraints: Vec::new(),
            max_violation: f64::NAN,
            failure: Some(why),
            static_components: vec![f64::NAN],
            dynamic_pieces: vec![f64::NAN],
        }
    }

    fn measure(
        &self,
        vehicle: &Vehicle,
        label: String,
        d: Option<f64>,
        a: f64,
        vol: f64,
    ) -> SizingMeasures {
        let m = self.measure_model(vehicle, label, d, a, vol);
        self.monitor.tick(&self.monitor.evaluations);
        m
    }

    fn measure_model(
        &self,
        vehicle: &Vehicle,
        label: String,
        d: Option<f64>,
        a: f64,
        vol: f64,
    ) -> SizingMeasures {
        let model = match Model::new(vehicle) {
            Ok(m) => m,
            Err(e) => return self.failed(label, d, a, vol, e.to_string()),
        };
        let s = self.settings;
        let (bump, dyns) = rayon::join(
            || self.bump(&model),
            || {
                self.roads
                    .par_iter()
                    .map(|r| group_dlsc(&model, r, s, &self.groups))
                    .collect::<Vec<_>>()
            },
        );
        let mut failure = None;
        let bump = match bump {
            Ok(b) => Some(b),
            Err(e) => {
                failure = Some(format!("bump run: {e}"));
                None
            }
        };
        let ng = self.groups.len();
        // Per road the groups' DLSC, combined; and every value by group.
        let mut dlsc = Vec::with_capacity(dyns.len());
        let mut pieces = Vec::with_capacity(dyns.len() * ng);
        let mut by_group = vec![Vec::with_capacity(dyns.len()); ng];
        let mut converged = true;
        for r in dyns {
            let v = match r {
                Ok((v, c)) => {
                    converged &= c;
                    dlsc.push(combine_groups(&v, s.dynamic_measure));
                    v
                }
                Err(e) => {
                    failure.get_or_insert(format!("spectral DLSC: {e}"));
                    dlsc.push(f64::NAN);
                    vec![f64::NAN; ng]
                }
            };
            pieces.extend_from_slice(&v);
            for (g, x) in by_group.iter_mut().zip(v) {
                g.push(x);
            }
        }
        let dynamic = combine_speeds(&dlsc, s.dynamic_measure);

        let mut kerb_lsc = None;
        // The static components, group by group (ranges into the list).
        let mut ranges = Vec::with_capacity(ng);
        let static_components = match (&s.static_measure, &bump) {
            (StaticMeasure::BumpPeakImbalance, Some(b)) if b.finished => {
                let mut c = Vec::new();
                for g in &self.groups {
                    let start = c.len();
                    for p in &g.parts {
                        let f: Vec<f64> = p.iter().map(|&i| b.peak_tyre_force_n[i]).collect();
                        c.extend(pair_differences(&f));
                    }
                    ranges.push(start..c.len());
                }
                c
            }
            (StaticMeasure::BumpPeakImbalance, Some(b)) => {
                failure.get_or_insert(format!("bump run stopped early: {}", b.status));
                vec![f64::NAN]
            }
            (StaticMeasure::BumpPeakImbalance, None) => vec![f64::NAN],
            (StaticMeasure::KerbLsc { height_m, .. }, _) => {
                let mut case = StaticCase::design(&model);
                for &i in &self.kerb {
                    case.road_heights_m[i] = *height_m;
                }
                match solve_statics(&model, &case) {
                    Ok(sol) => {
                        let (mut c, mut all) = (Vec::new(), Vec::new());
                        for g in &self.groups {
                            let lsc = sol.lsc(&g.axles);
                            let start = c.len();
                            c.extend(lsc.iter().flat_map(|l| [l - 1.0, 1.0 - l]));
                            ranges.push(start..c.len());
                            all.extend(lsc);
                        }
                        kerb_lsc = Some(all);
                        c
                    }
                    Err(e) => {
                        failure.get_or_insert(format!("kerb statics: {e}"));
                        vec![f64::NAN]
                    }
                }
            }
        };
        let largest = |c: &[f64]| c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let static_measure = largest(&static_components);
        let groups = if ng > 1 {
            let signed = |g: usize| {
                bump.as_ref()
                    .filter(|b| b.finished)
                    .and_then(|b| b.group_signed_imbalance.get(g).copied())
                    .unwrap_or(f64::NAN)
            };
            self.groups
                .iter()
                .zip(&by_group)
                .enumerate()
                .map(|(k, (g, v))| {
                    let group = &self.base.groups[g.index];
                    GroupMeasures {
                        name: group.name.clone(),
                        axles: group.axles.clone(),
                        static_measure: ranges
                            .get(k)
                            .map_or(f64::NAN, |r| largest(&static_components[r.clone()])),
                        signed_imbalance: signed(k),
                        dlsc_percent: v.clone(),
                        dynamic_percent: combine_speeds(v, s.dynamic_measure),
                    }
                })
                .collect()
        } else {
            Vec::new()
        };
        let constraints = bump
            .as_ref()
            .map(|b| self.constraints(b))
            .unwrap_or_default();
        let max_violation = if bump.as_ref().is_some_and(|b| b.finished) {
            constraints.iter().fold(0.0, |m: f64, c| m.max(c.value))
        } else {
            f64::NAN
        };
        SizingMeasures {
            label,
            diameter_m: d,
            valve_area_m2: a,
            gas_volume_m3: vol,
            static_measure,
            bump,
            kerb_lsc,
            speeds_kmh: self.roads.iter().map(|r| r.speed.mps() * 3.6).collect(),
            dlsc_percent: dlsc,
            dynamic_percent: dynamic,
            groups,
            stochastic_converged: converged,
            constraints,
            max_violation,
            failure,
            static_components,
            dynamic_pieces: pieces,
        }
    }

    fn bump(&self, model: &Model) -> Result<BumpMeasures, StudyError> {
        let b = &self.settings.bump;
        let bump = SpeedBump::new(b.height_m, b.length_m)?;
        let (inputs, t_end) = bump_protocol(model, bump, b.speed, b.lead_in_s, b.settle_s)?;
        let run = simulate(model, &inputs, t_end, &b.sim, &mut |_| {})?;
        let h = &run.histories;
        let peak = |v: &Vec<f64>| refined_peak(v);
        let trough = |v: &Vec<f64>| {
            let neg: Vec<f64> = v.iter().map(|x| -x).collect();
            -refined_peak(&neg)
        };
        let peak_tyre_force_n: Vec<f64> = h.tyre_force.iter().map(peak).collect();
        let group_signed_imbalance: Vec<f64> = self
            .groups
            .iter()
            .map(|g| {
                // Along one track: the first part's first and last wheel.
                let p = &g.parts[0];
                let (first, last) = (p[0], p[p.len() - 1]);
                let mean = p.iter().map(|&i| peak_tyre_force_n[i]).sum::<f64>() / p.len() as f64;
                (peak_tyre_force_n[first] - peak_tyre_force_n[last]) / mean
            })
            .collect();
        Ok(BumpMeasures {
            finished: run.status.is_finished(),
            status: format!("{:?}", run.status),
            stopped_at_s: run.status.stopped_at(),
            stop_reason: run.status.to_string(),
            signed_imbalance: group_signed_imbalance[0],
            group_signed_imbalance,
            peak_tyre_force_n,
            max_reynolds: h.reynolds.iter().map(peak).collect(),
            stroke_range_m: h.stroke.iter().map(|s| [trough(s), peak(s)]).collect(),
        })
    }

    fn constraints(&self, b: &BumpMeasures) -> Vec<ConstraintValue> {
        let s = self.settings;
        let m = &self.base;
        let mut out = Vec::new();
        if let Some(limit) = s.max_reynolds {
            for (c, re) in b.max_reynolds.iter().enumerate() {
                out.push(ConstraintValue {
                    name: format!(
                        "conductor {} bump Reynolds <= {limit}",
                        m.conductors[c].name
                    ),
                    value: (re - limit) / limit,
                });
            }
        }
        if let Some(limit) = s.max_tyre_force_n {
            for (a, f) in b.peak_tyre_force_n.iter().enumerate() {
                out.push(ConstraintValue {
                    name: format!(
                        "axle {} bump peak tyre force <= {limit} N",
                        self.stations[a]
                    ),
                    value: (f - limit) / limit,
                });
            }
        }
        if let Some([lo, hi]) = s.stroke_limits_m {
            let half = 0.5 * (hi - lo);
            for (u, [smin, smax]) in b.stroke_range_m.iter().enumerate() {
                let name = &m.units[u].name;
                out.push(ConstraintValue {
                    name: format!("unit {name} bump stroke <= {hi} m"),
                    value: (smax - hi) / half,
                });
                out.push(ConstraintValue {
                    name: format!("unit {name} bump stroke >= {lo} m"),
                    value: (lo - smin) / half,
                });
            }
        }
        out
    }
}

/// `(F_i − F_j)/mean F` for every ordered pair `i ≠ j`: their maximum is
/// `(max F − min F)/mean F`, and each is smooth.
fn pair_differences(f: &[f64]) -> Vec<f64> {
    let mean = f.iter().sum::<f64>() / f.len() as f64;
    let mut out = Vec::new();
    for i in 0..f.len() {
        for j in 0..f.len() {
            if i != j {
                out.push((f[i] - f[j]) / mean);
            }
        }
    }
    out
}

/// Spectral DLSC of each sized group at one road, %, under the stochastic
/// linearisation there; and whether its fixed point converged.
fn group_dlsc(
    model: &Model,
    road: &RoadSpectrum,
    s: &SizingSettings,
    groups: &[SizedGroup],
) -> Result<(Vec<f64>, bool), StudyError> {
    let sp = spectral_load_sharing(
        model,
        road,
        &ValveChoice::StochasticAtRoad(s.stochastic.clone()),
        &s.quad,
    )?;
    let converged = sp.stochastic.as_ref().is_some_and(|f| f.converged) && sp.quadrature_converged;
    Ok((
        groups
            .iter()
            .map(|g| sp.groups[g.index].dlsc_percent)
            .collect(),
        converged,
    ))
}

/// Regula-falsi (Illinois) steps spent locating each sign change found on
/// the start grid.
const CROSSING_STEPS: usize = 4;

/// The start grid. First `grid_points` diameters evenly over the box (the
/// other variables at their start values), evaluated in parallel; then,
/// between every two neighbours where the signed bump imbalance or a bump
/// constraint changes sign, [`CROSSING_STEPS`] Illinois steps towards the
/// crossing, every iterate kept. Those crossings are where the optima of
/// `|imbalance|` (a kink) and of the active constraints lie, and a uniform
/// grid alone easily misses a narrow kink between two of its points. The
/// uniform points come first, in order.
fn start_grid(ev: &Evaluator<'_>) -> Vec<Candidate> {
    let [lo, hi] = ev.settings.variables.diameter_m;
    let n = ev.settings.grid_points;
    let x0 = ev.start_values();
    let at_d = |d: f64| {
        let mut x = x0.clone();
        x[0] = d;
        let m = ev.at(&x);
        (x, m)
    };
    let mut grid: Vec<_> = (0..n)
        .into_par_iter()
        .map(|i| {
            at_d(if i + 1 == n {
                hi
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            })
        })
        .collect();
    // Signed functions whose zeros matter: each group's imbalance, then
    // each constraint.
    let ng = ev.groups.len();
    let bump_measure = ev.settings.static_measure == StaticMeasure::BumpPeakImbalance;
    let signed = |m: &SizingMeasures, k: usize| -> f64 {
        match &m.bump {
            Some(b) if k < ng && bump_measure => b.group_signed_imbalance[k],
            _ if k < ng => f64::NAN,
            _ => m.constraints.get(k - ng).map_or(f64::NAN, |c| c.value),
        }
    };
    let n_fn = ng
        + grid
            .iter()
            .map(|g| g.1.constraints.len())
            .max()
            .unwrap_or(0);
    let brackets: Vec<(usize, usize)> = (0..n - 1)
        .flat_map(|i| (0..n_fn).map(move |k| (i, k)))
        .filter(|&(i, k)| signed(&grid[i].1, k) * signed(&grid[i + 1].1, k) < 0.0)
        .collect();
    let extra: Vec<_> = brackets
        .par_iter()
        .flat_map_iter(|&(i, k)| {
            let (mut a, mut fa) = (grid[i].0[0], signed(&grid[i].1, k));
            let (mut b, mut fb) = (grid[i + 1].0[0], signed(&grid[i + 1].1, k));
            let mut side = 0;
            let mut out = Vec::with_capacity(CROSSING_STEPS);
            for _ in 0..CROSSING_STEPS {
                let c = (a * fb - b * fa) / (fb - fa);
                let p = at_d(c);
                let fc = signed(&p.1, k);
                out.push(p);
                if !fc.is_finite() || fc == 0.0 {
                    break;
                }
                // Illinois: halve the retained end's value when it is kept twice.
                if fc * fb < 0.0 {
                    (a, fa) = (b, fb);
                    if side == 1 {
                        fa *= 0.5;
                    }
                    side = 1;
                } else if side == -1 {
                    fa *= 0.5;
                } else {
                    side = -1;
                }
                (b, fb) = (c, fc);
            }
            out
        })
        .collect();
    grid.extend(extra);
    grid
}

/// The normalisation `[s_ref, D_ref]` (fraction, %).
fn normalisation(ev: &Evaluator<'_>, grid: &[Candidate]) -> Result<[f64; 2], SizingError> {
    let (s_ref, d_ref) = match ev.settings.normalisation {
        Normalisation::AtDiameterBounds => (
            grid[0].1.static_measure,
            grid[ev.settings.grid_points - 1].1.dynamic_percent,
        ),
        Normalisation::Given {
            static_ref,
            dynamic_ref_percent,
        } => (static_ref, dynamic_ref_percent),
    };
    check_ref("static", s_ref)?;
    check_ref("dynamic", d_ref)?;
    Ok([s_ref, d_ref])
}

/// Up to `k` start points from `candidates`: the feasible ones (by
/// `violation ≤ tol`) by increasing `score`, then the others by increasing
/// violation, skipping any whose diameter lies within half a grid spacing
/// (`min_gap`, m) of one already taken, so that the starts lie in different
/// basins.
fn ranked_starts(
    candidates: &[Candidate],
    score: impl Fn(&SizingMeasures) -> f64,
    violation: impl Fn(&SizingMeasures) -> f64,
    tol: f64,
    k: usize,
    min_gap: f64,
) -> Vec<Candidate> {
    let mut ranked: Vec<(bool, f64, &Candidate)> = candidates
        .iter()
        .filter_map(|c| {
            let (f, v) = (score(&c.1), violation(&c.1));
            (f.is_finite() && v.is_finite()).then_some((v > tol, if v > tol { v } else { f }, c))
        })
        .collect();
    ranked.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut out: Vec<Candidate> = Vec::with_capacity(k);
    for (_, _, c) in ranked {
        if out.len() == k {
            break;
        }
        if out.iter().all(|o| (o.0[0] - c.0[0]).abs() > min_gap) {
            out.push(c.clone());
        }
    }
    out
}

/// A scalarised sizing problem for the SCP: objective pieces
/// `a·c_s/s_ref + b·c_d/D_ref` over every static component `c_s` and
/// dynamic component `c_d` (a minimax when there is more than one), the
/// bump constraints, and optionally `(c_s − cap)/unit ≤ 0` for every static
/// component.
struct Scalarised {
    static_weight: f64,
    dynamic_weight: f64,
    norm: [f64; 2],
    static_cap: Option<(f64, f64)>,
}

impl Scalarised {
    fn objective(&self, m: &SizingMeasures, how: DynamicMeasure) -> f64 {
        let cs = m
            .static_components
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let cd = m
            .dynamic_components(how)
            .into_iter()
            .fold(f64::NEG_INFINITY, f64::max);
        self.static_weight * cs / self.norm[0] + self.dynamic_weight * cd / self.norm[1]
    }

    fn violation(&self, m: &SizingMeasures) -> f64 {
        let cap = self.static_cap.map_or(0.0, |(cap, unit)| {
            m.static_components
                .iter()
                .fold(0.0, |v: f64, c| v.max((c - cap) / unit))
        });
        m.max_violation.max(cap)
    }

    fn problem<'e>(
        &'e self,
        ev: &'e Evaluator<'e>,
        bounds: Bounds,
    ) -> Result<Problem<'e>, SizingError> {
        let how = ev.settings.dynamic_measure;
        let (ns, nd, nc) = ev.shape();
        let ncap = if self.static_cap.is_some() { ns } else { 0 };
        Ok(Problem::from_vector_fn(
            bounds,
            ns * nd,
            nc + ncap,
            move |x, out| {
                let m = ev.at(x);
                let cd = m.dynamic_components(how);
                let valid = m.failure.is_none()
                    && m.static_components.len() == ns
                    && cd.len() == nd
                    && m.constraints.len() == nc;
                if !valid {
                    out.iter_mut().for_each(|o| *o = f64::NAN);
                    return;
                }
                let mut k = 0;
                for cs in &m.static_components {
                    for c in &cd {
                        out[k] = self.static_weight * cs / self.norm[0]
                            + self.dynamic_weight * c / self.norm[1];
                        k += 1;
                    }
                }
                for c in &m.constraints {
                    out[k] = c.value;
                    k += 1;
                }
                if let Some((cap, unit)) = self.static_cap {
                    for cs in &m.static_components {
                        out[k] = (cs - cap) / unit;
                        k += 1;
                    }
                }
            },
        )?)
    }
}

/// One SCP run of a scalarised problem from the best candidate start.
struct Run {
    x: Vec<f64>,
    measures: Arc<SizingMeasures>,
    objective: f64,
    status: ScpStatus,
    iterations: usize,
    history: Vec<IterationRecord>,
    start: Vec<f64>,
}

fn run_scalarised(
    ev: &Evaluator<'_>,
    scal: &Scalarised,
    candidates: &[Candidate],
    n_starts: usize,
) -> Result<Run, SizingError> {
    let s = ev.settings;
    let tol = s.scp.feasibility_tol;
    let how = s.dynamic_measure;
    let [lo, hi] = s.variables.diameter_m;
    let gap = 0.5 * (hi - lo) / (s.grid_points - 1) as f64;
    let mut starts = ranked_starts(
        candidates,
        |m| scal.objective(m, how),
        |m| scal.violation(m),
        tol,
        n_starts,
        gap,
    );
    if starts.is_empty() {
        let x = ev.start_values();
        let m = ev.at(&x);
        starts.push((x, m));
    }
    let problem = scal.problem(ev, s.bounds()?)?;
    let runs = starts
        .into_par_iter()
        .map(|(start, _)| {
            let sol = solve(&problem, &start, &s.scp)?;
            ev.monitor.tick(&ev.monitor.solves);
            let m = ev.at(&sol.x);
            Ok(Run {
                objective: scal.objective(&m, how),
                measures: m,
                x: sol.x,
                status: sol.status,
                iterations: sol.iterations,
                history: sol.history,
                start,
            })
        })
        .collect::<Result<Vec<Run>, SizingError>>()?;
    // Feasible before infeasible, then the smaller objective (or violation).
    let key = |r: &Run| {
        let v = scal.violation(&r.measures);
        let feasible = v <= tol && r.objective.is_finite();
        (!feasible, if feasible { r.objective } else { v })
    };
    Ok(runs
        .into_iter()
        .min_by(|a, b| {
            let (ka, kb) = (key(a), key(b));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
        })
        .expect("at least one start"))
}

/// Result of [`optimise_weighted`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WeightedOptimum {
    /// The weight w on the static measure (dimensionless, in [0, 1]).
    pub weight: f64,
    /// `[s_ref, D_ref]`: static reference (fraction) and dynamic reference (%).
    pub normalisation: [f64; 2],
    /// Design vector `[d (m), (A_v (m²)), (V30 (m³))]` where the SCP started
    /// (the best grid point).
    pub start: Vec<f64>,
    /// The optimum, same layout.
    pub x: Vec<f64>,
    /// `w s/s_ref + (1 − w) D/D_ref` at the optimum (dimensionless).
    pub objective: f64,
    /// Both measures and the constraints at the optimum.
    pub measures: SizingMeasures,
    /// How the SCP ended.
    pub status: ScpStatus,
    /// Subproblems solved.
    pub iterations: usize,
    /// The SCP's iteration history.
    pub history: Vec<IterationRecord>,
    /// The start grid (for plotting the objective's landscape).
    pub grid: Vec<SizingMeasures>,
    /// Model evaluations (bump run plus every speed), grid included.
    pub evaluations: usize,
}

/// The weighted optimum (see [`Sizing::optimise_weighted`]).
///
/// # Errors
/// Invalid settings, or see [`Sizing::optimise_weighted`].
pub fn optimise_weighted(
    base: &Vehicle,
    settings: &SizingSettings,
    weight: f64,
) -> Result<WeightedOptimum, SizingError> {
    Sizing::new(base, settings)?.optimise_weighted(weight)
}

/// Measures of design vector `x` (layout `[d, (A_v), (V30)]`, SI) under
/// `settings`: the same evaluation the optimisers use.
///
/// # Errors
/// Invalid settings, or `x` of the wrong length or outside the box.
pub fn sizing_measures(
    base: &Vehicle,
    settings: &SizingSettings,
    x: &[f64],
) -> Result<SizingMeasures, SizingError> {
    Sizing::new(base, settings)?.measures(x)
}

/// The front of static against dynamic measure (see [`Sizing::pareto`]).
///
/// # Errors
/// Invalid settings, or see [`Sizing::pareto`].
pub fn pareto(
    base: &Vehicle,
    settings: &SizingSettings,
    n_points: usize,
) -> Result<SizingFront, SizingError> {
    Sizing::new(base, settings)?.pareto(n_points)
}

/// The semi-active schedule (see [`Sizing::semi_active_schedule`]).
///
/// # Errors
/// Invalid settings, or see [`Sizing::semi_active_schedule`].
pub fn semi_active_schedule(
    base: &Vehicle,
    settings: &SizingSettings,
) -> Result<Schedule, SizingError> {
    Sizing::new(base, settings)?.semi_active_schedule()
}

/// How far a [`Sizing`] has got, for a progress display (counts so far,
/// over every driver of the sizing).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SizingProgress {
    /// Designs evaluated (bump run plus every road), each once.
    pub evaluations: usize,
    /// SCP solves finished.
    pub solves: usize,
}

/// The weighted optimum, the front and the schedule of one vehicle under
/// one set of settings ([`Sizing::study`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SizingStudy {
    pub weighted: WeightedOptimum,
    pub front: SizingFront,
    pub schedule: Schedule,
}

/// The sizing of one vehicle under one set of settings. Its drivers
/// ([`Sizing::optimise_weighted`], [`Sizing::pareto`],
/// [`Sizing::semi_active_schedule`], [`Sizing::measures`]) share one cache
/// of evaluated designs whenever they evaluate designs the same way (the
/// schedule does when the settings have `d` as the only variable, the mean
/// dynamic measure and no other road classes): the start grid they all
/// begin from is then evaluated once. Each result is the same, bit for bit,
/// as from the free functions, which build a `Sizing` of their own; the
/// `evaluations` each reports counts the designs that driver needed,
/// wherever they were computed ([`Sizing::progress`] counts the runs).
///
/// The library does no IO: [`Sizing::with_progress`] takes a callback
/// (called from worker threads) for the caller to draw progress with.
pub struct Sizing<'a> {
    base: &'a Vehicle,
    settings: &'a SizingSettings,
    cache: Arc<Cache>,
    monitor: Monitor<'a>,
}

impl<'a> Sizing<'a> {
    /// # Errors
    /// Invalid settings for `base` (see [`SizingSettings::validate`]).
    pub fn new(base: &'a Vehicle, settings: &'a SizingSettings) -> Result<Self, SizingError> {
        settings.validate(base)?;
        Ok(Sizing {
            base,
            settings,
            cache: Arc::new(Cache::default()),
            monitor: Monitor::new(),
        })
    }

    /// Calls `progress` after every design evaluated and every SCP solve
    /// finished, from whichever thread did it.
    pub fn with_progress(mut self, progress: &'a (dyn Fn(SizingProgress) + Sync)) -> Self {
        self.monitor.callback = Some(progress);
        self
    }

    /// Designs evaluated and solves finished so far.
    pub fn progress(&self) -> SizingProgress {
        self.monitor.progress()
    }

    /// The evaluator of the settings' own roads, on the shared cache.
    fn evaluator(&self) -> Result<Evaluator<'_>, SizingError> {
        let roads = self.settings.roads(self.settings.road_class, self.base)?;
        Evaluator::new(
            self.base,
            self.settings,
            roads,
            self.cache.clone(),
            &self.monitor,
        )
    }

    /// The weighted optimum (`weight` on the static measure), the
    /// `n_points` front and the schedule, the three drivers in parallel
    /// after the start grid they share has been evaluated.
    ///
    /// # Errors
    /// Those of the three drivers.
    pub fn study(&self, weight: f64, n_points: usize) -> Result<SizingStudy, SizingError> {
        start_grid(&self.evaluator()?);
        let (weighted, (front, schedule)) = rayon::join(
            || self.optimise_weighted(weight),
            || rayon::join(|| self.pareto(n_points), || self.semi_active_schedule()),
        );
        Ok(SizingStudy {
            weighted: weighted?,
            front: front?,
            schedule: schedule?,
        })
    }

    /// Measures of design vector `x` (layout `[d, (A_v), (V30)]`, SI): the
    /// same evaluation the optimisers use.
    ///
    /// # Errors
    /// `x` of the wrong length or outside the box.
    pub fn measures(&self, x: &[f64]) -> Result<SizingMeasures, SizingError> {
        let ev = self.evaluator()?;
        let bounds = self.settings.bounds()?;
        if x.len() != bounds.dim() {
            return Err(setting(
                "x (number of values)",
                x.len() as f64,
                "one value per design variable",
            ));
        }
        for (j, &v) in x.iter().enumerate() {
            if !(v >= bounds.lo()[j] && v <= bounds.hi()[j]) {
                return Err(setting("x", v, "a design inside the bounds"));
            }
        }
        Ok((*ev.at(x)).clone())
    }

    /// Minimises `w s(x)/s_ref + (1 − w) D(x)/D_ref` over the box, subject
    /// to the bump constraints, by SCP from the best points of the start
    /// grid (see the module docs; normalisation per
    /// [`SizingSettings::normalisation`]).
    ///
    /// # Errors
    /// An invalid weight (named), a degenerate normalisation, or an optimum
    /// whose evaluation is incomplete (see [`SizingError`]).
    pub fn optimise_weighted(&self, weight: f64) -> Result<WeightedOptimum, SizingError> {
        if !(weight.is_finite() && (0.0..=1.0).contains(&weight)) {
            return Err(setting("weight", weight, "a weight in [0, 1]"));
        }
        let settings = self.settings;
        let ev = self.evaluator()?;
        let grid = start_grid(&ev);
        let norm = normalisation(&ev, &grid)?;
        let scal = Scalarised {
            static_weight: weight,
            dynamic_weight: 1.0 - weight,
            norm,
            static_cap: None,
        };
        let run = run_scalarised(&ev, &scal, &grid, settings.starts)?;
        reported(&run.measures)?;
        Ok(WeightedOptimum {
            weight,
            normalisation: norm,
            start: run.start,
            x: run.x,
            objective: run.objective,
            measures: (*run.measures).clone(),
            status: run.status,
            iterations: run.iterations,
            history: run.history,
            grid: grid.iter().map(|(_, m)| (**m).clone()).collect(),
            evaluations: ev.evaluations(),
        })
    }

    /// The front of static against dynamic measure by ε-constraints, with the
    /// knee, and the paper's designs on the same axes:
    ///
    /// 1. the start grid (module docs) and the normalisation;
    /// 2. anchors: minimise `s/s_ref + δ D/D_ref` and `D/D_ref + δ s/s_ref`
    ///    ([`SIZING_ANCHOR_WEIGHT`]), each from its best grid points;
    /// 3. for `ε_j = s_A + j/(n − 1)·(s_B − s_A)`, `j = 1…n−2`: minimise `D`
    ///    subject to every signed static component `≤ ε_j` and the bump
    ///    constraints, from the grid point or anchor with the least `D` among
    ///    those with `s ≤ ε_j` (in parallel);
    /// 4. infeasible, dominated and duplicate points are dropped and listed.
    ///
    /// hps-optim's `pareto_front` is not used because it starts every point
    /// from the line between the anchors, which cannot reach the other interval
    /// of the Reynolds-feasible set (module docs).
    ///
    /// # Errors
    /// `n_points < 2`, a degenerate normalisation, or one of
    /// the paper's designs whose evaluation is incomplete (see [`SizingError`]).
    pub fn pareto(&self, n_points: usize) -> Result<SizingFront, SizingError> {
        if n_points < 2 {
            return Err(setting(
                "n_points",
                n_points as f64,
                "at least 2 points (the two anchors)",
            ));
        }
        let settings = self.settings;
        let ev = self.evaluator()?;
        let grid = start_grid(&ev);
        let norm = normalisation(&ev, &grid)?;
        let tol = settings.scp.feasibility_tol;
        let anchor = |ws: f64, wd: f64| Scalarised {
            static_weight: ws,
            dynamic_weight: wd,
            norm,
            static_cap: None,
        };
        let (sa, sb) = (
            anchor(1.0, SIZING_ANCHOR_WEIGHT),
            anchor(SIZING_ANCHOR_WEIGHT, 1.0),
        );
        let (a, b) = rayon::join(
            || run_scalarised(&ev, &sa, &grid, settings.starts),
            || run_scalarised(&ev, &sb, &grid, settings.starts),
        );
        let (a, b) = (a?, b?);
        let to_point = |index: usize, epsilon: f64, r: &Run| FrontPoint {
            index,
            epsilon,
            x: r.x.clone(),
            measures: (*r.measures).clone(),
            status: r.status,
            iterations: r.iterations,
        };
        let (s_a, s_b) = (a.measures.static_measure, b.measures.static_measure);
        let mut all = vec![to_point(0, s_a, &a)];
        let conflict = s_b - s_a > 1e-9 * s_a.abs().max(norm[0])
            && a.measures.dynamic_percent - b.measures.dynamic_percent
                > 1e-9 * b.measures.dynamic_percent.abs().max(norm[1]);
        if conflict && n_points > 2 {
            let mut candidates = grid.clone();
            candidates.push((a.x.clone(), a.measures.clone()));
            candidates.push((b.x.clone(), b.measures.clone()));
            let interior = (1..n_points - 1)
                .into_par_iter()
                .map(|j| {
                    let eps = s_a + (s_b - s_a) * j as f64 / (n_points - 1) as f64;
                    let scal = Scalarised {
                        static_weight: 0.0,
                        dynamic_weight: 1.0,
                        norm,
                        static_cap: Some((eps, norm[0])),
                    };
                    Ok(to_point(
                        j,
                        eps,
                        &run_scalarised(&ev, &scal, &candidates, 1)?,
                    ))
                })
                .collect::<Result<Vec<_>, SizingError>>()?;
            all.extend(interior);
        }
        all.push(to_point(n_points - 1, s_b, &b));

        let (points, dropped) = filter_front(all, tol);
        let pairs: Vec<(f64, f64)> = points
            .iter()
            .map(|p| (p.measures.static_measure, p.measures.dynamic_percent))
            .collect();
        let paper_designs: Vec<SizingMeasures> =
            Design::paper().par_iter().map(|d| ev.design(d)).collect();
        for m in &paper_designs {
            reported(m)?;
        }
        Ok(SizingFront {
            knee: knee(&pairs),
            points,
            dropped,
            normalisation: norm,
            paper_designs,
            grid: grid.iter().map(|(_, m)| (**m).clone()).collect(),
            evaluations: ev.evaluations(),
        })
    }

    /// The paper's closing suggestion, a conductor valve whose opening follows
    /// the driving condition: for every road class (`schedule.classes`) and
    /// speed, the diameter in `[lo, hi]` minimising the DLSC there (of the measured groups, their mean)
    /// (coarse grid, then SCP from the best grid point; the best fixed diameter
    /// is a candidate too, so the schedule is never worse than it), the valve
    /// fully open (`d = hi`) on the bump so that the static measure is the
    /// equalised one; compared with the best fixed diameter, minimising the mean
    /// DLSC over the same roads subject to `static ≤ schedule.static_limit` and
    /// the bump constraints. Only `d` is scheduled: valve area and gas volume
    /// keep the base values.
    ///
    /// # Errors
    /// A reported design (best fixed, bump, a row) whose
    /// evaluation is incomplete (see [`SizingError`]).
    pub fn semi_active_schedule(&self) -> Result<Schedule, SizingError> {
        let settings = self.settings;
        let classes = if settings.schedule.classes.is_empty() {
            vec![settings.road_class]
        } else {
            settings.schedule.classes.clone()
        };
        // One-variable problems over d, every row in the mean.
        let s1 = SizingSettings {
            variables: SizingBounds {
                diameter_m: settings.variables.diameter_m,
                valve_area_m2: None,
                gas_volume_m3: None,
            },
            dynamic_measure: DynamicMeasure::Mean,
            ..settings.clone()
        };
        let mut roads = Vec::new();
        for &c in &classes {
            roads.extend(s1.roads(c, self.base)?);
        }
        // The same evaluations as the other drivers' when s1 evaluates designs
        // as the settings do; otherwise a cache of its own.
        let same = s1.variables == settings.variables
            && s1.dynamic_measure == settings.dynamic_measure
            && roads == settings.roads(settings.road_class, self.base)?;
        let cache = if same {
            self.cache.clone()
        } else {
            Arc::new(Cache::default())
        };
        let ev = Evaluator::new(self.base, &s1, roads.clone(), cache, &self.monitor)?;
        let grid = start_grid(&ev);
        let tol = s1.scp.feasibility_tol;
        let limit = s1.schedule.static_limit;

        // Best fixed diameter.
        let scal = Scalarised {
            static_weight: 0.0,
            dynamic_weight: 1.0,
            norm: [1.0, 1.0],
            static_cap: Some((limit, limit)),
        };
        let fixed = run_scalarised(&ev, &scal, &grid, settings.starts)?;
        let fixed_feasible = fixed.measures.feasible(tol) && scal.violation(&fixed.measures) <= tol;
        let d_fixed = fixed.x[0];

        let hi = s1.variables.diameter_m[1];
        let road_evals = AtomicUsize::new(0);
        let rows = roads
            .par_iter()
            .enumerate()
            .map(|(k, road)| {
                let dlsc = |d: f64| -> f64 {
                    road_evals.fetch_add(1, Ordering::Relaxed);
                    let v = match ev.vehicle(&[d]).and_then(|v| Ok(Model::new(&v)?)) {
                        Ok(m) => m,
                        Err(_) => return f64::NAN,
                    };
                    group_dlsc(&v, road, &s1, &ev.groups)
                        .map_or(f64::NAN, |r| combine_groups(&r.0, s1.dynamic_measure))
                };
                // The coarse grid is the start grid, already evaluated.
                let (g_best, g_val) = grid
                    .iter()
                    .map(|(x, m)| (x[0], m.dlsc_percent[k]))
                    .filter(|(_, v)| v.is_finite())
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap_or((hi, f64::NAN));
                let problem = Problem::minimize(s1.bounds()?, |x| dlsc(x[0]));
                let sol = solve(&problem, &[g_best], &s1.scp)?;
                ev.monitor.tick(&ev.monitor.solves);
                let fixed_val = fixed.measures.dlsc_percent[k];
                let mut best = (d_fixed, fixed_val);
                for cand in [(g_best, g_val), (sol.x[0], sol.objective)] {
                    if cand.1.is_finite() && (best.1.is_nan() || cand.1 < best.1) {
                        best = cand;
                    }
                }
                Ok(ScheduleRow {
                    class: road.class.letter().to_string(),
                    speed_kmh: road.speed.mps() * 3.6,
                    diameter_m: best.0,
                    dlsc_percent: best.1,
                    best_fixed_dlsc_percent: fixed_val,
                    gain_percent_points: fixed_val - best.1,
                    relative_gain: (fixed_val - best.1) / fixed_val,
                    grid_diameter_m: g_best,
                    status: sol.status,
                })
            })
            .collect::<Result<Vec<_>, SizingError>>()?;
        let bump = grid[s1.grid_points - 1].1.clone();
        reported(&fixed.measures)?;
        reported(&bump)?;
        if let Some(r) = rows.iter().find(|r| !r.dlsc_percent.is_finite()) {
            return Err(SizingError::Evaluation {
                design: format!("schedule at class {} and {} km/h", r.class, r.speed_kmh),
                why: "no diameter gave a finite DLSC".into(),
            });
        }
        let bump_met = bump.feasible(tol) && bump.static_measure <= limit;
        let n = rows.len() as f64;
        Ok(Schedule {
            mean_dlsc_percent: rows.iter().map(|r| r.dlsc_percent).sum::<f64>() / n,
            best_fixed_mean_dlsc_percent: rows
                .iter()
                .map(|r| r.best_fixed_dlsc_percent)
                .sum::<f64>()
                / n,
            rows,
            bump_diameter_m: hi,
            bump_measures: (*bump).clone(),
            bump_constraints_met: bump_met,
            best_fixed_diameter_m: d_fixed,
            best_fixed_measures: (*fixed.measures).clone(),
            best_fixed_status: fixed.status,
            best_fixed_feasible: fixed_feasible,
            evaluations: ev.evaluations(),
            road_evaluations: road_evals.load(Ordering::Relaxed),
        })
    }
}

/// One point of a computed front.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrontPoint {
    /// Position in the ε sequence: 0 is the static anchor, `n_points − 1`
    /// the dynamic anchor.
    pub index: usize,
    /// The bound ε on the static measure (fraction); the anchors' own
    /// static measure for the anchors.
    pub epsilon: f64,
    /// Design vector `[d (m), (A_v), (V30)]`.
    pub x: Vec<f64>,
    pub measures: SizingMeasures,
    pub status: ScpStatus,
    pub iterations: usize,
}

/// Why a computed point is not on the front (`by`/`of` are
/// [`FrontPoint::index`] values): hps-optim's classification.
pub type FrontDrop = hps_optim::DropReason;

/// Result of [`pareto`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SizingFront {
    /// Non-dominated feasible points, by increasing static measure
    /// (decreasing dynamic measure).
    pub points: Vec<FrontPoint>,
    /// Points computed but left off, and why.
    pub dropped: Vec<(FrontPoint, FrontDrop)>,
    /// The knee (hps-optim's [`knee`]: farthest from the line joining the
    /// normalised extremes), as a position in `points`.
    pub knee: Option<Knee>,
    /// `[s_ref, D_ref]` used to scale the ε-constraints and anchors.
    pub normalisation: [f64; 2],
    /// The paper's designs d = 10, 20, 30 mm and the unconnected truck
    /// (other variables at the base values) on the same measures.
    pub paper_designs: Vec<SizingMeasures>,
    /// The start grid.
    pub grid: Vec<SizingMeasures>,
    /// Model evaluations (bump run plus every speed), all included.
    pub evaluations: usize,
}

/// Relative tolerance (of each measure's range on the front) below which two
/// points count as equal when dominated points are removed.
const FRONT_TOL: f64 = 1e-6;

/// Splits points into the sorted non-dominated feasible front and the rest.
fn filter_front(all: Vec<FrontPoint>, tol: f64) -> (Vec<FrontPoint>, Vec<(FrontPoint, FrontDrop)>) {
    let feasible = |p: &FrontPoint| p.measures.feasible(tol);
    let range = |f: &dyn Fn(&FrontPoint) -> f64| {
        let v: Vec<f64> = all.iter().filter(|p| feasible(p)).map(f).collect();
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        FRONT_TOL * (hi - lo).max(hi.abs() * 1e-6).max(f64::MIN_POSITIVE)
    };
    let t1 = range(&|p| p.measures.static_measure);
    let t2 = range(&|p| p.measures.dynamic_percent);
    let f: Vec<[f64; 2]> = all
        .iter()
        .map(|p| [p.measures.static_measure, p.measures.dynamic_percent])
        .collect();
    let ok: Vec<bool> = all.iter().map(feasible).collect();
    let index: Vec<usize> = all.iter().map(|p| p.index).collect();
    let reason = hps_optim::classify_front(&f, &ok, &index, |_, _| [t1, t2]);
    let mut points = Vec::new();
    let mut dropped = Vec::new();
    for (p, r) in all.into_iter().zip(reason) {
        match r {
            Some(r) => dropped.push((p, r)),
            None => points.push(p),
        }
    }
    points.sort_by(|a, b| {
        a.measures
            .static_measure
            .total_cmp(&b.measures.static_measure)
            .then(
                b.measures
                    .dynamic_percent
                    .total_cmp(&a.measures.dynamic_percent),
            )
    });
    (points, dropped)
}

/// One road (class and speed) of the semi-active schedule.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScheduleRow {
    /// ISO 8608 class letter.
    pub class: String,
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// The scheduled conductor diameter (effective conductance
    /// `π d⁴/(128 μ L)`), m.
    pub diameter_m: f64,
    /// DLSC (the measured groups' mean) with the scheduled diameter, %.
    pub dlsc_percent: f64,
    /// The same with the best fixed diameter, %.
    pub best_fixed_dlsc_percent: f64,
    /// `best_fixed_dlsc_percent − dlsc_percent` (≥ 0 by construction), %
    /// points.
    pub gain_percent_points: f64,
    /// The gain relative to the best fixed diameter's DLSC (fraction).
    pub relative_gain: f64,
    /// Best diameter of the coarse grid at this road, m (the SCP's start).
    pub grid_diameter_m: f64,
    /// How the SCP refinement ended.
    pub status: ScpStatus,
}

/// Result of [`semi_active_schedule`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Schedule {
    /// One row per class and speed (class-major).
    pub rows: Vec<ScheduleRow>,
    /// The diameter of the schedule on the bump (the valve fully open: the
    /// upper bound), m, and its measures there.
    pub bump_diameter_m: f64,
    pub bump_measures: SizingMeasures,
    /// The schedule meets `static_limit` and the bump constraints at the bump.
    pub bump_constraints_met: bool,
    /// The best fixed diameter, m: least mean DLSC over the rows subject to
    /// the static measure `≤ static_limit` and the bump constraints.
    pub best_fixed_diameter_m: f64,
    pub best_fixed_measures: SizingMeasures,
    pub best_fixed_status: ScpStatus,
    /// The best fixed diameter meets its constraints.
    pub best_fixed_feasible: bool,
    /// Mean DLSC over the rows, schedule and best fixed, %.
    pub mean_dlsc_percent: f64,
    pub best_fixed_mean_dlsc_percent: f64,
    /// Full design evaluations (bump run and every road), grid included.
    pub evaluations: usize,
    /// Single-road DLSC evaluations of the per-road refinements.
    pub road_evaluations: usize,
}
