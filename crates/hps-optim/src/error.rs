//! Typed errors of hps-optim: every variant names the offending value.
//!
//! Only invalid input is an error. A numerical outcome of a solve (converged,
//! iteration limit, infeasible, trust region collapsed, the caller's function
//! returning NaN) is data: see [`crate::ScpStatus`].

/// Invalid input to a solver, a problem constructor or a driver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptimError {
    /// A problem needs at least one design variable.
    #[error("the problem has no design variables")]
    NoVariables,
    /// Two vectors that describe the same variables differ in length.
    #[error("{what} has {len} entries but there are {expected} design variables")]
    LengthMismatch {
        /// Which vector (`"upper bounds"`, `"scales"`, `"start point"`).
        what: &'static str,
        /// Its length.
        len: usize,
        /// The number of design variables.
        expected: usize,
    },
    /// A bound is NaN or infinite. Bounds must be finite: the trust region,
    /// finite differences and grids all need a finite box.
    #[error("{side} bound of variable {index} is {value}; bounds must be finite")]
    NonFiniteBound {
        /// Variable index.
        index: usize,
        /// `"lower"` or `"upper"`.
        side: &'static str,
        /// The value given (caller's unit).
        value: f64,
    },
    /// A lower bound exceeds its upper bound.
    #[error("variable {index} has lower bound {lo} above upper bound {hi}")]
    InvertedBounds {
        /// Variable index.
        index: usize,
        /// Lower bound given (caller's unit).
        lo: f64,
        /// Upper bound given (caller's unit).
        hi: f64,
    },
    /// A variable scale is zero, negative or not finite.
    #[error("scale of variable {index} is {value}; it must be positive and finite")]
    InvalidScale {
        /// Variable index.
        index: usize,
        /// The value given (caller's unit).
        value: f64,
    },
    /// A start point coordinate is not finite or lies outside its bounds.
    #[error("start point coordinate {index} is {value}, outside [{lo}, {hi}]")]
    StartOutsideBounds {
        /// Variable index.
        index: usize,
        /// The value given (caller's unit).
        value: f64,
        /// Lower bound (caller's unit).
        lo: f64,
        /// Upper bound (caller's unit).
        hi: f64,
    },
    /// A minimax problem needs at least one function under the max.
    #[error("a minimax problem needs at least one objective function")]
    NoObjectives,
    /// A solver setting is out of its documented range.
    #[error("invalid setting {name} = {value}")]
    InvalidSetting {
        /// Name of the setting (the field name of [`crate::ScpSettings`]).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A scalarisation weight is outside `[0, 1]` or not finite.
    #[error("weight {weight} is outside [0, 1]")]
    InvalidWeight {
        /// The weight given (dimensionless).
        weight: f64,
    },
    /// A normalisation of the two objectives is not finite or has a
    /// non-positive range.
    #[error("normalisation of objective {objective} has offset {offset} and range {range}; need finite offset and positive finite range")]
    InvalidNormalisation {
        /// 1 or 2.
        objective: usize,
        /// Offset (objective's unit).
        offset: f64,
        /// Range (objective's unit).
        range: f64,
    },
    /// The ε of an ε-constraint scalarisation is not finite.
    #[error("epsilon bound {epsilon} on f1 is not finite")]
    InvalidEpsilon {
        /// The value given (unit of f1).
        epsilon: f64,
    },
    /// A Pareto front needs at least its two end points.
    #[error("a Pareto front needs n_points >= 2, got {n_points}")]
    TooFewPoints {
        /// The number requested.
        n_points: usize,
    },
    /// A grid search interval is not finite or has `lo >= hi`.
    #[error("grid interval [{lo}, {hi}] is invalid: need finite lo < hi")]
    InvalidInterval {
        /// Lower end given.
        lo: f64,
        /// Upper end given.
        hi: f64,
    },
    /// A grid search needs at least two points.
    #[error("a grid search needs n >= 2 points, got {n}")]
    TooFewGridPoints {
        /// The number requested.
        n: usize,
    },
}
