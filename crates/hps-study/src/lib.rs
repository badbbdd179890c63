//! Random-road and speed-bump studies of the hps truck: the stochastic valve
//! linearisation, spectral and time-domain load-sharing metrics, and the
//! paper's Tables 2–3 recomputed beside the published values
//! (Saglam & Unlusoy 2016; physics in `shared/MODEL.md` §3.4, §3.9, §3.10, §4).
//!
//! - [`stochastic_linearisation`]: the fixed point
//!   `R_eq = R_lam + √(8/π) k_v σ_q`, `σ_q² = ∫ |H_qv(f)|² G_z(f) df`;
//! - [`spectral_load_sharing`]: DLC per axle and DLSC per axle group from
//!   `H_i(f) = Σ_j G_ij(j2πf) e^{−j2πf τ_j}` and the ISO 8608 PSD;
//! - [`time_domain_load_sharing`]: the same metrics from a seeded road,
//!   nonlinear (`hps-sim`) or linear (integrated here);
//! - [`table2`], [`table3`]: the paper's designs and speeds in parallel;
//! - [`optimise_weighted`], [`pareto`], [`semi_active_schedule`]: sizing the
//!   conductor (and optionally valve area and gas volume) for the trade-off
//!   of static against dynamic load sharing, with hps-optim's SCP solver.
//!
//! Everything is SI inside; km/h, kN, kPa and % appear only in fields whose
//! names say so. The crate does no IO: results are plain `serde::Serialize`
//! structs for the CLI to print.

mod design;
mod error;

/// Speeds (km/h) at which a random-road run or a spectral analysis is made on
/// request: `simulate road --speed-kmh`, `--speeds-kmh`, and the speeds of
/// fit targets (`table3` cells, `history`). Both ends included.
pub const RUN_SPEED_KMH: (f64, f64) = (1.0, 200.0);

/// Speeds (km/h) of a bump run on request: `simulate bump --speed-kmh` and
/// the speed of a `table2` fit target. Both ends included.
pub const BUMP_SPEED_KMH: (f64, f64) = (0.5, 60.0);

mod exact;
mod response;
pub use response::{track_response, TrackResponse};
mod road;
mod sizing;
mod spectral;
mod stochastic;
mod tables;
mod time_domain;

pub use design::Design;
pub use error::StudyError;
pub use exact::ExactModel;
pub use hps_optim::ScpStatus;
pub use road::{default_coherence, RoadSpectrum, RoadSummary};
pub use sizing::{
    optimise_weighted, pareto, semi_active_schedule, sized_groups, sizing_measures, BumpMeasures,
    ConstraintValue, DynamicMeasure, FrontDrop, FrontPoint, GroupMeasures, Normalisation, Schedule,
    ScheduleRow, ScheduleSettings, Sizing, SizingBounds, SizingError, SizingFront, SizingMeasures,
    SizingProgress, SizingSettings, SizingStudy, StaticMeasure, WeightedOptimum, DIAMETER_SCALE_M,
    GAS_VOLUME_SCALE_M3, NORMALISATION_FLOOR, SIZING_ANCHOR_WEIGHT, VALVE_AREA_SCALE_M2,
};
pub use spectral::{
    spectral_load_sharing, LateralTransfer, SpectralAxle, SpectralGroup, SpectralLoadSharing,
    ValveChoice,
};
pub use stochastic::{
    reference_stochastic_linearisation, stochastic_linearisation, valve_flow_sigma,
    StochasticIterate, StochasticLinearisation, StochasticSettings,
};
pub use tables::{
    bump_peaks, has_paper_layout, paper_table3, table2, table3, table3_cell, BumpSettings, Table2,
    Table2Axle, Table2Row, Table3, Table3Cell, Table3Settings, PAPER_TABLE2_KN,
    PAPER_TABLE3_PERCENT, PAPER_TABLE3_SPEEDS_KMH,
};
pub use time_domain::{
    time_domain_load_sharing, Dynamics, RandomRoadProtocol, TimeAxle, TimeDomainLoadSharing,
    TimeGroup,
};
