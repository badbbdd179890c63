//! Sequential convex programming for hps design studies: a small,
//! physics-agnostic optimiser for `n = 1…3` design variables (conductor
//! diameter in m, valve area in m², gas volume in m³, …) whose objectives
//! and constraints the caller supplies as closures.
//!
//! The problem solved by [`solve`] is
//!
//! ```text
//! minimise   F(x) = max_k f_k(x)          (K = 1: plain minimisation)
//! subject to g_i(x) ≤ 0,   lo ≤ x ≤ hi,   x ∈ ℝⁿ
//! ```
//!
//! by a trust-region ℓ1-penalty SQP: central finite-difference gradients,
//! a damped-BFGS Hessian of the Lagrangian, linearised constraints made
//! elastic, the trust region `‖D(x − x_k)‖₂ ≤ Δ` as a second-order cone, each
//! convex subproblem solved by clarabel, steps accepted on the ratio of
//! actual to predicted merit reduction. Variables are scaled by
//! [`Bounds::with_scale`] so that the subproblems are well conditioned.
//!
//! [`pareto_front`] traces the trade-off of two objectives (static against
//! dynamic load sharing) by weighted sums or ε-constraints, filters dominated
//! points and locates the knee; [`grid_search`] is the brute-force 1-D check.
//!
//! No IO, no printing. Invalid input is an [`OptimError`] naming the bad
//! value; every numerical outcome (converged, iteration limit, infeasible,
//! trust region collapsed) is an [`ScpStatus`] in the result, with the
//! iteration history.

mod error;
mod fd;
mod grid;
mod pareto;
mod problem;
mod quasi_newton;
mod scp;
mod settings;
mod subproblem;

pub use error::OptimError;
pub use grid::{grid_search, GridSearch};
pub use pareto::{
    classify_front, knee, pareto_front, DropReason, DroppedPoint, Knee, ParetoFront, ParetoMethod,
    ParetoPoint, ANCHOR_WEIGHT, DOMINANCE_TOL,
};
pub use problem::{BiObjectiveProblem, Bounds, Problem, ScalarFn, VectorFn};
pub use scp::{solve, IterationRecord, ScpStatus, Solution};
pub use settings::ScpSettings;
