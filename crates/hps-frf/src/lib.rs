//! Frequency response of a linear state-space model (`hps_lti::StateSpace`):
//!
//! ```text
//!   G(jω) = C (jωI − A)⁻¹ B + D + jω E        (ω in rad/s)
//! ```
//!
//! computed the way python-control and SLICOT `tb05ad` do, never through
//! transfer-function polynomials: `A` is reduced once and each frequency is
//! then cheap.
//!
//! - [`FrfMethod::Modal`]: `A = V Λ V⁻¹` (faer), O(n·p·m) per frequency, used
//!   when the eigenvector matrix is well conditioned;
//! - [`FrfMethod::Hessenberg`]: `A = Q H Qᵀ`, an O(n²) Hessenberg solve per
//!   frequency (Laub 1981), for nearly defective `A`;
//! - [`FrfMethod::Dense`]: a dense complex LU per frequency, backward stable.
//!
//! The chosen method is verified at a handful of frequencies (grid ends and
//! middle, and the grid points nearest to the four least damped poles) by
//! one step of iterative refinement in the original `A` and `B`: its states
//! `X ≈ (jωI − A)⁻¹ B` give the residual `r`, the method's own solve of `r`
//! the correction `δ`, and `‖C δ‖` estimates the error of `G`. The next
//! method is taken if that exceeds 1e-10 relative (to `‖G‖`, or to 1e-6 of
//! `‖C‖‖X‖ + ‖D + jωE‖` where `G` cancels) and also exceeds `κ₁(jωI − A) ε`
//! relative to that scale (what any backward-stable method leaves; `κ₁` by
//! Hager's estimator with the method's own solves, estimated only where the
//! first test fails), if the states' backward
//! error exceeds 1e-8 (where the estimate is first order), or if its
//! response differs from `C X + D + jωE`. Each check costs O(n²·m), where a
//! dense reference solve would cost O(n³). The result records the method
//! used and what was checked ([`FrequencyResponse::method`],
//! [`FrequencyResponse::verification`]).
//!
//! Non-rational parts of a model (a conductor's frequency-dependent friction)
//! are closed around the rational kernel at ports: [`PortClosure`] lists
//! (input, output, `δ(ω)`) triples, and an evaluator built with
//! [`FrfEvaluator::with_ports`] returns the linear fractional transformation
//! `G_yu − G_yw Δ (I + G_qw Δ)⁻¹ G_qu`, one rational evaluation of the
//! augmented model plus a `k × k` solve per frequency ([`ports`] has the
//! derivation, the cost and the accuracy).
//!
//! Everything is SI and rad/s inside; Hz appears only in `_hz` names. The
//! crate does no IO.

mod backward;
mod condest;
mod dense;
mod error;
mod evaluator;
mod grid;
mod hessenberg;
mod modal;
mod poles;
pub mod ports;
mod response;

use faer::{c64, Mat};
use hps_lti::StateSpace;
use rayon::prelude::*;

pub use error::{FrfError, GridError};
pub use evaluator::{FrfEvaluator, FrfMethod, FrfOptions, FrfScratch, Rejection, Verification};
pub use grid::FrequencyGrid;
pub use ports::{Port, PortClosure, PortDelta};
pub use response::{transfer_name, unwrap_phase_deg, FrequencyResponse};

use condest::{inverse_norm1_estimate, norm1_real};
use dense::DenseKernel;

/// `G(jω)` of `model` on `grid` with the default [`FrfOptions`].
pub fn sweep(model: &StateSpace, grid: &FrequencyGrid) -> Result<FrequencyResponse, FrfError> {
    sweep_with(model, grid, &FrfOptions::default())
}

/// `G(jω)` of `model` on `grid`; the method is chosen and verified for this
/// grid (see [`FrfEvaluator::for_grid`]). Runs on the calling thread.
pub fn sweep_with(
    model: &StateSpace,
    grid: &FrequencyGrid,
    options: &FrfOptions,
) -> Result<FrequencyResponse, FrfError> {
    FrfEvaluator::for_grid(model, grid, options)?.sweep(grid)
}

/// `G(jω)` of each model on the same grid, the models in parallel (rayon).
/// An error names the index of the model that failed.
pub fn sweep_many(
    models: &[&StateSpace],
    grid: &FrequencyGrid,
) -> Result<Vec<FrequencyResponse>, FrfError> {
    models
        .par_iter()
        .enumerate()
        .map(|(index, model)| {
            sweep(model, grid).map_err(|e| FrfError::InModel {
                index,
                source: Box::new(e),
            })
        })
        .collect()
}

/// `G(jω)` of each model on the same grid, the models in parallel (rayon),
/// each with its ports closed if a [`PortClosure`] is given (see
/// [`FrfEvaluator::for_grid_with_ports`]; `None` is exactly [`sweep`]). An
/// error names the index of the model that failed.
pub fn sweep_many_closed(
    models: &[(&StateSpace, Option<&PortClosure>)],
    grid: &FrequencyGrid,
) -> Result<Vec<FrequencyResponse>, FrfError> {
    models
        .par_iter()
        .enumerate()
        .map(|(index, &(model, closure))| {
            let r = match closure {
                None => sweep(model, grid),
                Some(c) => {
                    FrfEvaluator::for_grid_with_ports(model, c, grid, &FrfOptions::default())
                        .and_then(|ev| ev.sweep(grid))
                }
            };
            r.map_err(|e| FrfError::InModel {
                index,
                source: Box::new(e),
            })
        })
        .collect()
}

/// `G(jω)` at one frequency `omega` (rad/s, any finite value), p × m, by a
/// dense complex LU of `jωI − A` (O(n³)). For many frequencies build an
/// [`FrfEvaluator`] once instead.
pub fn evaluate_at(model: &StateSpace, omega: f64) -> Result<Mat<c64>, FrfError> {
    if !omega.is_finite() {
        return Err(FrfError::NonFiniteOmega { omega });
    }
    let (p, m) = (model.n_outputs(), model.n_inputs());
    let mut g = vec![c64::new(0.0, 0.0); p * m];
    if !DenseKernel::new(model).eval(omega, &mut g) {
        return Err(FrfError::SingularAt { omega });
    }
    Ok(Mat::from_fn(p, m, |i, j| {
        g[i * m + j] + c64::new(model.d()[(i, j)], omega * model.e()[(i, j)])
    }))
}

/// The static gain `−C A⁻¹ B + D` (`G` at ω = 0), p × m. An error if `A` is
/// singular to working precision (reciprocal 1-norm condition estimate below
/// the rounding unit), e.g. for a free rigid-body mode.
pub fn dc_gain(model: &StateSpace) -> Result<Mat<f64>, FrfError> {
    let n = model.n_states();
    if n > 0 {
        let lu = DenseKernel::new(model).factor(0.0);
        let rcond = 1.0 / (norm1_real(model.a()) * inverse_norm1_estimate(&lu, n));
        if rcond.is_nan() || rcond < f64::EPSILON {
            return Err(FrfError::SingularA {
                rcond: if rcond.is_nan() { 0.0 } else { rcond },
            });
        }
    }
    let g = evaluate_at(model, 0.0).map_err(|_| FrfError::SingularA { rcond: 0.0 })?;
    Ok(Mat::from_fn(g.nrows(), g.ncols(), |i, j| g[(i, j)].re))
}

impl FrfEvaluator {
    /// `G(jω)` on `grid` with this evaluator's method (chosen and checked
    /// when it was built). Runs on the calling thread.
    pub fn sweep(&self, grid: &FrequencyGrid) -> Result<FrequencyResponse, FrfError> {
        let (p, m, nf) = (self.outputs().len(), self.inputs().len(), grid.len());
        let mut data = vec![c64::new(0.0, 0.0); p * m * nf];
        let mut scratch = self.scratch();
        for (k, &omega) in grid.omega().iter().enumerate() {
            self.eval_into(omega, &mut scratch)?;
            for (q, &g) in scratch.g.iter().enumerate() {
                data[q * nf + k] = g;
            }
        }
        Ok(FrequencyResponse::new(
            grid.clone(),
            self.outputs().to_vec(),
            self.inputs().to_vec(),
            data,
            self.verification().clone(),
        ))
    }
}
