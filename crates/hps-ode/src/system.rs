//! The problem interface: a right-hand side `f(t, y)` of fixed dimension.

/// A first-order system `dy/dt = f(t, y)`.
///
/// Two kinds of failure are distinguished on purpose:
/// - writing a **non-finite** value (NaN, ±∞) into `dy` means "this trial state
///   is outside the model's domain": the integrator rejects the trial step and
///   retries with a smaller one (for example a gas volume that a too-long trial
///   step drove negative);
/// - returning **`Err`** means a hard failure: the integration stops at once and
///   the error is returned together with the time of the evaluation.
pub trait OdeSystem {
    /// The error a hard failure of the right-hand side reports.
    type Error;

    /// Number of state components (at least 1).
    fn dim(&self) -> usize;

    /// Writes `f(t, y)` into `dy` (`y.len() == dy.len() == dim()`); `t` in s,
    /// `dy` in units of `y` per second.
    ///
    /// It may be called at times and states that are never accepted (the
    /// stages of rejected trial steps). At a breakpoint `t_b` it is called
    /// both by the last stages of the step that lands there and, after the
    /// restart, for the new initial derivative; breakpoints are meant for
    /// kinks (continuous inputs). An input that *jumps* at `t_b` works too
    /// (return its right-hand value at `t_b`), at the cost of a few rejected
    /// steps before it.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error>;

    /// Called whenever the integrator holds a new accepted point `(t, y)` with
    /// its derivative `dy = f(t, y)`: after the first evaluation, after every
    /// accepted step (after the observer has seen the step) and after the
    /// restart at a breakpoint. Trial stages between two calls all start from
    /// the last point given here. A system may keep auxiliary states that it
    /// advances exactly from one accepted point to the next (for example
    /// stiff linear filters driven by a state), updating them here. The
    /// default does nothing.
    fn accepted(&mut self, t: f64, y: &[f64], dy: &[f64]) {
        let _ = (t, y, dy);
    }

    /// Called right after a finite evaluation of `f` at a trial step's end
    /// point `(t_new, y_new)`: in every trial step for Dormand–Prince (the end
    /// point is evaluated before the error test), once the error test passed
    /// for DOP853 (whose dense-output stages are evaluated after it). So when
    /// the observer sees an accepted step, the last call of this method was
    /// for that step's end point, and a system may keep what it computed there
    /// (internal forces, flows) for the observer without evaluating again.
    /// The default does nothing.
    fn end_point_evaluated(&mut self) {}
}

impl<S: OdeSystem + ?Sized> OdeSystem for &mut S {
    type Error = S::Error;

    fn dim(&self) -> usize {
        (**self).dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error> {
        (**self).rhs(t, y, dy)
    }

    fn accepted(&mut self, t: f64, y: &[f64], dy: &[f64]) {
        (**self).accepted(t, y, dy)
    }

    fn end_point_evaluated(&mut self) {
        (**self).end_point_evaluated()
    }
}
