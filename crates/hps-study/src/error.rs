//! Typed errors of hps-study: bad settings name the field, the value and what
//! was expected; failures of the lower layers are passed on with their own
//! messages. Numerical outcomes that still give a result (a fixed point that
//! did not converge, Reynolds numbers above the laminar limit) are data in the
//! results; a simulation run that stopped before its end time gives no result
//! and is an error ([`StudyError::RunFailed`]) wherever a table or a measure
//! would be computed from it.

/// Why a study could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A setting is out of range.
    #[error("{field} = {value}: expected {expected}")]
    Setting {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The vehicle has no axle group, so there is no DLSC to compute.
    #[error("vehicle {vehicle:?} has no axle group (`groups` is empty): load sharing needs at least one group")]
    NoGroup { vehicle: String },
    /// A design asks for a conductor diameter on a vehicle without conductors, or is invalid.
    #[error("design: {0}")]
    Vehicle(#[from] hps_model::VehicleError),
    /// The linearisation failed.
    #[error("linearisation: {0}")]
    Linear(#[from] hps_linear::LinearError),
    /// The frequency response could not be evaluated.
    #[error("frequency response: {0}")]
    Frf(#[from] hps_frf::FrfError),
    /// A metric or the quadrature rejected its input.
    #[error("metrics: {0}")]
    Metrics(#[from] hps_metrics::MetricsError),
    /// A road or speed parameter is invalid.
    #[error("road: {0}")]
    Road(#[from] hps_road::RoadError),
    /// The nonlinear simulation could not start.
    #[error("simulation: {0}")]
    Sim(#[from] hps_sim::SimError),
    /// A simulation run stopped before its end time (integrator failure, gas
    /// bottoming out): its histories are incomplete, so nothing is computed
    /// from them.
    #[error("{design}: the {run} stopped at t = {time_s:.3} s ({status}); no result is computed from an incomplete run")]
    RunFailed {
        /// The design's label, e.g. `d = 10 mm`.
        design: String,
        /// Which run, e.g. `bump run` or `time-domain run at 90 km/h`.
        run: String,
        /// When it stopped, s.
        time_s: f64,
        /// How it ended (the run status).
        status: String,
    },
    /// The linear time-domain integration failed.
    #[error("linear integration: {0}")]
    Integrator(String),
    /// The stochastic fixed point at the reference road did not converge,
    /// so there is no valve linearisation to use.
    #[error("the stochastic valve linearisation did not converge in {iterations} fixed-point iterations")]
    StochasticNotConverged { iterations: usize },
}

pub(crate) fn positive(
    field: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), StudyError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(StudyError::Setting {
            field,
            value,
            expected,
        })
    }
}
