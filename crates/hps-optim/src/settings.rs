//! Settings of the SCP solver, each with its default and unit.

use serde::{Deserialize, Serialize};

use crate::OptimError;

/// Settings of [`crate::solve`]. "Scaled units" are the units of
/// `z = x / scale` (see [`crate::Bounds`]): 1 is one typical size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ScpSettings {
    /// Maximum number of subproblem solves (accepted or rejected steps).
    /// Default 100.
    pub max_iterations: usize,
    /// Initial trust-region radius Δ₀ (scaled units). Default 0.25.
    pub initial_radius: f64,
    /// Largest trust-region radius (scaled units); also the radius of the
    /// infeasibility test. Default 10.
    pub max_radius: f64,
    /// The run stops with `TrustRegionCollapsed` when Δ falls below this
    /// (scaled units). Default 1e-10.
    pub min_radius: f64,
    /// A step is accepted when the ratio of actual to predicted merit
    /// reduction is at least this (dimensionless). Default 1e-4.
    pub accept_ratio: f64,
    /// Ratio above which Δ grows if the step reached the trust-region
    /// boundary (dimensionless). Default 0.75.
    pub good_ratio: f64,
    /// Ratio below which Δ shrinks to `shrink_factor · ‖step‖`
    /// (dimensionless). Default 0.25.
    pub poor_ratio: f64,
    /// Growth factor of Δ after a good step (dimensionless, > 1). Default 2.
    pub grow_factor: f64,
    /// Shrink factor of Δ after a poor or rejected step (dimensionless, in
    /// (0, 1)). Default 0.25.
    pub shrink_factor: f64,
    /// Finite-difference step as a fraction of each variable's scale
    /// (dimensionless). Central differences, or one-sided at a bound. The
    /// default 1e-5 suits functions accurate to ~1e-13 relative; for a
    /// simulation accurate to ε relative use about ε^(1/3). Default 1e-5.
    pub fd_step: f64,
    /// Largest constraint value `max_i g_i(x)` still counted as feasible
    /// (unit of g: give constraints of order one). Default 1e-8.
    pub feasibility_tol: f64,
    /// Convergence when the subproblem step lies inside the trust region and
    /// is shorter than this (scaled units). Default 1e-9.
    pub step_tol: f64,
    /// Convergence when the predicted merit reduction is at most this
    /// fraction of |merit| (dimensionless). Default 1e-14.
    pub reduction_tol: f64,
    /// Local infeasibility is declared when, at the largest radius, the
    /// linearised constraints cannot reduce the ℓ1 violation by more than
    /// this fraction of it (dimensionless). Default 1e-6.
    pub infeasibility_tol: f64,
    /// Initial ℓ1 penalty μ on constraint violation (unit of F per unit of
    /// g). Raised automatically (steering rule). Default 1.
    pub penalty_initial: f64,
    /// Largest ℓ1 penalty (unit of F per unit of g). Default 1e10.
    pub penalty_max: f64,
    /// Lower bound of the initial quasi-Newton Hessian's diagonal as a
    /// fraction of max(|F(x₀)|, 1e-12) (per scaled unit squared). Default 1e-6.
    pub hessian_floor: f64,
}

impl Default for ScpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            initial_radius: 0.25,
            max_radius: 10.0,
            min_radius: 1e-10,
            accept_ratio: 1e-4,
            good_ratio: 0.75,
            poor_ratio: 0.25,
            grow_factor: 2.0,
            shrink_factor: 0.25,
            fd_step: 1e-5,
            feasibility_tol: 1e-8,
            step_tol: 1e-9,
            reduction_tol: 1e-14,
            infeasibility_tol: 1e-6,
            penalty_initial: 1.0,
            penalty_max: 1e10,
            hessian_floor: 1e-6,
        }
    }
}

impl ScpSettings {
    /// Checks every setting against its documented range.
    pub fn validate(&self) -> Result<(), OptimError> {
        let bad = |name: &'static str, value: f64| Err(OptimError::InvalidSetting { name, value });
        let positive = [
            ("initial_radius", self.initial_radius),
            ("max_radius", self.max_radius),
            ("min_radius", self.min_radius),
            ("fd_step", self.fd_step),
            ("feasibility_tol", self.feasibility_tol),
            ("step_tol", self.step_tol),
            ("reduction_tol", self.reduction_tol),
            ("infeasibility_tol", self.infeasibility_tol),
            ("penalty_initial", self.penalty_initial),
            ("penalty_max", self.penalty_max),
            ("hessian_floor", self.hessian_floor),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return bad(name, value);
            }
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0);
        }
        if self.initial_radius > self.max_radius {
            return bad("initial_radius", self.initial_radius);
        }
        if self.min_radius >= self.initial_radius {
            return bad("min_radius", self.min_radius);
        }
        if self.penalty_initial > self.penalty_max {
            return bad("penalty_initial", self.penalty_initial);
        }
        if !(self.accept_ratio > 0.0 && self.accept_ratio < self.poor_ratio) {
            return bad("accept_ratio", self.accept_ratio);
        }
        if !(self.poor_ratio < self.good_ratio && self.good_ratio < 1.0) {
            return bad("good_ratio", self.good_ratio);
        }
        if !(self.grow_factor.is_finite() && self.grow_factor > 1.0) {
            return bad("grow_factor", self.grow_factor);
        }
        if !(self.shrink_factor > 0.0 && self.shrink_factor < 1.0) {
            return bad("shrink_factor", self.shrink_factor);
        }
        if self.fd_step >= 0.5 {
            return bad("fd_step", self.fd_step);
        }
        Ok(())
    }
}
