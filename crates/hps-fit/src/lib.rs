//! Calibration of an hps vehicle to measurements or to the paper
//! (`shared/MODEL.md` §7): chosen vehicle-file fields ([`params`]) are
//! fitted within bounds to targets ([`targets`]: bump peaks, DLSC, FRFs,
//! tyre-force histories, modes) by weighted least squares of normalised
//! residuals in scaled variables ([`lsq`]: Levenberg–Marquardt steps
//! solved on clarabel, finite-difference Jacobians with an error
//! estimate), and the result says how well the targets determine them
//! ([`uncertainty`]: standard errors, correlations, the singular values of
//! the scaled Jacobian and the parameter combinations they leave open).
//!
//! No IO: target files arrive as text, the fitted vehicle leaves as a value.

pub mod calibrate;
pub mod lsq;
pub mod params;
pub mod targets;
pub mod uncertainty;

pub use calibrate::{Calibration, FitResult, FitSettings};
pub use params::FreeParameter;
pub use targets::{Target, TargetSpec};

/// Errors of a calibration: each names the parameter specification or the
/// target it is about.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("--free {spec}: {message}")]
    Parameter { spec: String, message: String },
    #[error("target {target}: {message}")]
    Target { target: String, message: String },
    #[error("{0}")]
    Setup(String),
    #[error("the fit failed: {0}")]
    Solver(#[from] lsq::LsqError),
}
