//! What the step loop needs from an embedded Runge–Kutta pair: a trial step with its error estimate, the completion of an accepted step (end derivative, dense output) and the FSAL hand-over.

use crate::settings::Settings;
use crate::solver::{IntegrationError, Stats};
use crate::system::OdeSystem;

/// An embedded explicit Runge–Kutta pair with its own stage storage.
///
/// The step loop owns the states `y` (start of the step) and `y1` (its end);
/// the pair owns the stage derivatives, among them `f0 = f(t, y)` (kept from
/// the last accepted step: FSAL) and, once a step is accepted,
/// `f(t_new, y1)`.
pub(crate) trait Pair {
    /// The order `p` of the propagated solution's local-error estimate: the step
    /// law is `h_new = h · err^(−1/p)` (5 for Dormand–Prince, whose estimate is
    /// 4th order; 8 for DOP853, as in Hairer's codes).
    const ORDER: i32;
    /// Weight of the PI controller's β in the current error's exponent
    /// `1/p − weight·β` (Hairer: 0.75 in `dopri5`, 0.2 in `dop853`).
    const BETA_WEIGHT: f64;
    /// Number of dense-output coefficient vectors after `y_old`.
    const DENSE_TERMS: usize;

    /// Storage for a system of dimension `n`.
    fn new(n: usize) -> Self;

    /// `f(t, y)` at the start of the step.
    fn f0(&self) -> &[f64];
    /// `f(t, y)` at the start of the step, to be written (start and restarts).
    fn f0_mut(&mut self) -> &mut [f64];
    /// Two scratch vectors of length `n` (a state and a derivative), free
    /// between steps, for the initial-step estimate, and `f0`.
    fn scratch(&mut self) -> (&mut [f64], &mut [f64], &[f64]);

    /// One trial step of size `h` from `(t, y, f0)` ending at `t_new`: the
    /// solution into `y1` and the pair's error measure (≤ 1 passes; see
    /// [`crate::Settings`]), `None` as soon as a stage is not finite.
    #[allow(clippy::too_many_arguments)]
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        t_new: f64,
        y: &[f64],
        y1: &mut [f64],
        settings: &Settings,
        stats: &mut Stats,
    ) -> Result<Option<f64>, IntegrationError<S::Error>>;

    /// Completes a step that passed its error test: the derivative at
    /// `(t_new, y1)` (then [`OdeSystem::end_point_evaluated`]) and the dense
    /// coefficients into `coeffs` (`(1 + DENSE_TERMS) n` values, `y_old`
    /// first). `Ok(false)` if an evaluation was not finite: the step must be
    /// rejected.
    #[allow(clippy::too_many_arguments)]
    fn complete<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        t_new: f64,
        y: &[f64],
        y1: &[f64],
        coeffs: &mut [f64],
        stats: &mut Stats,
    ) -> Result<bool, IntegrationError<S::Error>>;

    /// FSAL: the accepted step's end derivative becomes the next start's.
    fn hand_over(&mut self);
}

/// One right-hand-side evaluation; `Ok(false)` if `dy` is not all finite.
pub(crate) fn eval<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    stats: &mut Stats,
) -> Result<bool, IntegrationError<S::Error>> {
    stats.rhs_evaluations += 1;
    system
        .rhs(t, y, dy)
        .map_err(|source| IntegrationError::Rhs { t, source })?;
    Ok(dy.iter().all(|v| v.is_finite()))
}
