//! Problem definitions: the design box with its scales, and the caller's
//! objective and constraint functions as closures.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::OptimError;

/// A boxed scalar function of the design vector (caller's units in, the
/// function's own unit out).
pub type ScalarFn<'a> = Box<dyn Fn(&[f64]) -> f64 + Send + Sync + 'a>;

/// A boxed vector function: writes all its outputs into the slice it is given.
pub type VectorFn<'a> = Box<dyn Fn(&[f64], &mut [f64]) + Send + Sync + 'a>;

/// The design box `lo ≤ x ≤ hi` and the typical size of each variable.
///
/// The solver works in scaled variables `z_j = x_j / scale_j`: the trust
/// region is `‖D (x − x_k)‖₂ ≤ Δ` with `D = diag(1/scale)`, and finite
/// difference steps are fractions of `scale`. So `scale` should be the size
/// of a meaningful change of the variable (a conductor diameter of ~1e-2 m, a
/// valve area of ~1e-5 m², a gas volume of ~1e-3 m³). Its default is the box
/// width `hi − lo` (or 1 when the width is zero).
#[derive(Debug, Clone, PartialEq)]
pub struct Bounds {
    lo: Vec<f64>,
    hi: Vec<f64>,
    scale: Vec<f64>,
}

impl Bounds {
    /// A box with finite `lo[j] ≤ hi[j]` (caller's units; `lo == hi` fixes a
    /// variable), scaled by its width.
    pub fn new(lo: Vec<f64>, hi: Vec<f64>) -> Result<Self, OptimError> {
        if lo.is_empty() {
            return Err(OptimError::NoVariables);
        }
        if hi.len() != lo.len() {
            return Err(OptimError::LengthMismatch {
                what: "upper bounds",
                len: hi.len(),
                expected: lo.len(),
            });
        }
        for (index, (&l, &h)) in lo.iter().zip(&hi).enumerate() {
            if !l.is_finite() {
                return Err(OptimError::NonFiniteBound {
                    index,
                    side: "lower",
                    value: l,
                });
            }
            if !h.is_finite() {
                return Err(OptimError::NonFiniteBound {
                    index,
                    side: "upper",
                    value: h,
                });
            }
            if l > h {
                return Err(OptimError::InvertedBounds {
                    index,
                    lo: l,
                    hi: h,
                });
            }
        }
        let scale = lo
            .iter()
            .zip(&hi)
            .map(|(&l, &h)| if h > l { h - l } else { 1.0 })
            .collect();
        Ok(Self { lo, hi, scale })
    }

    /// Replaces the scales (caller's units, each positive and finite).
    pub fn with_scale(mut self, scale: Vec<f64>) -> Result<Self, OptimError> {
        if scale.len() != self.lo.len() {
            return Err(OptimError::LengthMismatch {
                what: "scales",
                len: scale.len(),
                expected: self.lo.len(),
            });
        }
        if let Some((index, &value)) = scale
            .iter()
            .enumerate()
            .find(|(_, &s)| !(s.is_finite() && s > 0.0))
        {
            return Err(OptimError::InvalidScale { index, value });
        }
        self.scale = scale;
        Ok(self)
    }

    /// Number of design variables.
    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    /// Lower bounds (caller's units).
    pub fn lo(&self) -> &[f64] {
        &self.lo
    }

    /// Upper bounds (caller's units).
    pub fn hi(&self) -> &[f64] {
        &self.hi
    }

    /// Typical sizes (caller's units).
    pub fn scale(&self) -> &[f64] {
        &self.scale
    }

    /// The box centre, a default start point.
    pub fn centre(&self) -> Vec<f64> {
        self.lo
            .iter()
            .zip(&self.hi)
            .map(|(&l, &h)| 0.5 * (l + h))
            .collect()
    }

    /// Checks that `x` has the right length and lies in the box.
    pub fn check_point(&self, x: &[f64]) -> Result<(), OptimError> {
        if x.len() != self.dim() {
            return Err(OptimError::LengthMismatch {
                what: "start point",
                len: x.len(),
                expected: self.dim(),
            });
        }
        for (index, &value) in x.iter().enumerate() {
            let (lo, hi) = (self.lo[index], self.hi[index]);
            if !(value >= lo && value <= hi) {
                return Err(OptimError::StartOutsideBounds {
                    index,
                    value,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }

    /// Projects `x` onto the box.
    pub(crate) fn clamp(&self, x: &mut [f64]) {
        for (j, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.lo[j], self.hi[j]);
        }
    }
}

/// A scalar or minimax problem:
///
/// ```text
/// minimise  F(x) = max_k f_k(x)      (k = 1…K; K = 1 is plain minimisation)
/// subject to g_i(x) ≤ 0              (i = 1…m)
///            lo ≤ x ≤ hi
/// ```
///
/// The functions are closures that may return NaN or ±∞ where the model
/// cannot be evaluated; the solver treats such points as failed trials. They
/// must be `Send + Sync` so that Pareto points can be solved in parallel.
pub struct Problem<'a> {
    bounds: Bounds,
    n_objectives: usize,
    n_constraints: usize,
    eval: VectorFn<'a>,
}

impl std::fmt::Debug for Problem<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("bounds", &self.bounds)
            .field("n_objectives", &self.n_objectives)
            .field("n_constraints", &self.n_constraints)
            .finish_non_exhaustive()
    }
}

impl<'a> Problem<'a> {
    /// Minimise one objective `f(x)`.
    pub fn minimize(bounds: Bounds, f: impl Fn(&[f64]) -> f64 + Send + Sync + 'a) -> Self {
        Self {
            bounds,
            n_objectives: 1,
            n_constraints: 0,
            eval: Box::new(move |x, out| out[0] = f(x)),
        }
    }

    /// Minimise `max_k f_k(x)` (solved in epigraph form with an extra
    /// variable `t` and the linearised constraints `f_k ≤ t`).
    pub fn minimax(bounds: Bounds, fs: Vec<ScalarFn<'a>>) -> Result<Self, OptimError> {
        if fs.is_empty() {
            return Err(OptimError::NoObjectives);
        }
        Ok(Self {
            bounds,
            n_objectives: fs.len(),
            n_constraints: 0,
            eval: Box::new(move |x, out| {
                for (o, f) in out.iter_mut().zip(&fs) {
                    *o = f(x);
                }
            }),
        })
    }

    /// A problem whose objectives and constraints come from one function,
    /// which writes `[f_1, …, f_K, g_1, …, g_m]` into its output slice (for a
    /// simulation that yields all of them at once).
    pub fn from_vector_fn(
        bounds: Bounds,
        n_objectives: usize,
        n_constraints: usize,
        eval: impl Fn(&[f64], &mut [f64]) + Send + Sync + 'a,
    ) -> Result<Self, OptimError> {
        if n_objectives == 0 {
            return Err(OptimError::NoObjectives);
        }
        Ok(Self {
            bounds,
            n_objectives,
            n_constraints,
            eval: Box::new(eval),
        })
    }

    /// Adds the constraint `g(x) ≤ 0`. Constraint values should be of order
    /// one where they matter: the feasibility tolerance is absolute.
    pub fn subject_to(self, g: impl Fn(&[f64]) -> f64 + Send + Sync + 'a) -> Self {
        let inner = self.eval;
        let used = self.n_objectives + self.n_constraints;
        Self {
            bounds: self.bounds,
            n_objectives: self.n_objectives,
            n_constraints: self.n_constraints + 1,
            eval: Box::new(move |x, out| {
                inner(x, &mut out[..used]);
                out[used] = g(x);
            }),
        }
    }

    /// The design box.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// Number of functions under the max (K).
    pub fn n_objectives(&self) -> usize {
        self.n_objectives
    }

    /// Number of inequality constraints (m).
    pub fn n_constraints(&self) -> usize {
        self.n_constraints
    }

    /// Evaluates `[f_1, …, f_K, g_1, …, g_m]` at `x`; `None` if any value is
    /// not finite.
    pub fn evaluate(&self, x: &[f64]) -> Option<Vec<f64>> {
        let mut out = vec![f64::NAN; self.n_objectives + self.n_constraints];
        (self.eval)(x, &mut out);
        out.iter().all(|v| v.is_finite()).then_some(out)
    }
}

/// Two objectives to trade off, `f1` (e.g. static load sharing) and `f2`
/// (e.g. dynamic load sharing), under common constraints `g_i(x) ≤ 0`.
pub struct BiObjectiveProblem<'a> {
    bounds: Bounds,
    n_constraints: usize,
    eval: VectorFn<'a>,
    calls: AtomicUsize,
}

impl std::fmt::Debug for BiObjectiveProblem<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BiObjectiveProblem")
            .field("bounds", &self.bounds)
            .field("n_constraints", &self.n_constraints)
            .finish_non_exhaustive()
    }
}

impl<'a> BiObjectiveProblem<'a> {
    /// From two scalar objectives.
    pub fn new(
        bounds: Bounds,
        f1: impl Fn(&[f64]) -> f64 + Send + Sync + 'a,
        f2: impl Fn(&[f64]) -> f64 + Send + Sync + 'a,
    ) -> Self {
        Self {
            bounds,
            n_constraints: 0,
            eval: Box::new(move |x, out| {
                out[0] = f1(x);
                out[1] = f2(x);
            }),
            calls: AtomicUsize::new(0),
        }
    }

    /// From one function writing `[f1, f2, g_1, …, g_m]`.
    pub fn from_vector_fn(
        bounds: Bounds,
        n_constraints: usize,
        eval: impl Fn(&[f64], &mut [f64]) + Send + Sync + 'a,
    ) -> Self {
        Self {
            bounds,
            n_constraints,
            eval: Box::new(eval),
            calls: AtomicUsize::new(0),
        }
    }

    /// Adds the constraint `g(x) ≤ 0`.
    pub fn subject_to(self, g: impl Fn(&[f64]) -> f64 + Send + Sync + 'a) -> Self {
        let inner = self.eval;
        let used = 2 + self.n_constraints;
        Self {
            bounds: self.bounds,
            n_constraints: self.n_constraints + 1,
            eval: Box::new(move |x, out| {
                inner(x, &mut out[..used]);
                out[used] = g(x);
            }),
            calls: self.calls,
        }
    }

    /// The design box.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// Number of inequality constraints (m).
    pub fn n_constraints(&self) -> usize {
        self.n_constraints
    }

    /// Writes `[f1, f2, g_1, …, g_m]` at `x` into `out`.
    pub(crate) fn eval_into(&self, x: &[f64], out: &mut [f64]) {
        self.calls.fetch_add(1, Ordering::Relaxed);
        (self.eval)(x, out)
    }

    /// Number of evaluations of the caller's function so far (all threads).
    pub fn evaluations(&self) -> usize {
        self.calls.load(Ordering::Relaxed)
    }

    /// Evaluates `[f1, f2, g_1, …, g_m]` at `x`; `None` if any is not finite.
    pub fn evaluate(&self, x: &[f64]) -> Option<Vec<f64>> {
        let mut out = vec![f64::NAN; 2 + self.n_constraints];
        self.eval_into(x, &mut out);
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// The scalar problem `minimise f_index(x)` (`index` 0 for f1, 1 for f2)
    /// under the common constraints, optionally with the extra constraint
    /// `f_other(x) ≤ cap` (lexicographic anchors and ε-constraint points).
    pub(crate) fn single(&self, index: usize, cap: Option<(f64, f64)>) -> Problem<'_> {
        let m = self.n_constraints;
        let other = 1 - index;
        let extra = usize::from(cap.is_some());
        Problem {
            bounds: self.bounds.clone(),
            n_objectives: 1,
            n_constraints: m + extra,
            eval: Box::new(move |x, out| {
                let mut buf = vec![f64::NAN; 2 + m];
                self.eval_into(x, &mut buf);
                out[0] = buf[index];
                out[1..1 + m].copy_from_slice(&buf[2..]);
                if let Some((cap, unit)) = cap {
                    out[1 + m] = (buf[other] - cap) / unit;
                }
            }),
        }
    }

    /// The weighted-sum scalarisation
    /// `minimise w (f1 − o1)/r1 + (1 − w)(f2 − o2)/r2` under the common
    /// constraints, with `norm = [(o1, r1), (o2, r2)]` the offsets and ranges
    /// of the objectives (their units) and `w ∈ [0, 1]`.
    pub fn weighted(&self, weight: f64, norm: [(f64, f64); 2]) -> Result<Problem<'_>, OptimError> {
        if !(0.0..=1.0).contains(&weight) {
            return Err(OptimError::InvalidWeight { weight });
        }
        check_normalisation(norm)?;
        let m = self.n_constraints;
        let [(o1, r1), (o2, r2)] = norm;
        Ok(Problem {
            bounds: self.bounds.clone(),
            n_objectives: 1,
            n_constraints: m,
            eval: Box::new(move |x, out| {
                let mut buf = vec![f64::NAN; 2 + m];
                self.eval_into(x, &mut buf);
                out[0] = weight * (buf[0] - o1) / r1 + (1.0 - weight) * (buf[1] - o2) / r2;
                out[1..].copy_from_slice(&buf[2..]);
            }),
        })
    }

    /// The ε-constraint scalarisation `minimise f2` under the common
    /// constraints and `(f1 − ε)/unit ≤ 0`, where `unit > 0` (unit of f1)
    /// scales the extra constraint to order one.
    pub fn epsilon_constrained(&self, epsilon: f64, unit: f64) -> Result<Problem<'_>, OptimError> {
        if !epsilon.is_finite() {
            return Err(OptimError::InvalidEpsilon { epsilon });
        }
        check_normalisation([(0.0, unit), (0.0, 1.0)])?;
        Ok(self.single(1, Some((epsilon, unit))))
    }
}

fn check_normalisation(norm: [(f64, f64); 2]) -> Result<(), OptimError> {
    for (k, &(offset, range)) in norm.iter().enumerate() {
        if !(offset.is_finite() && range.is_finite() && range > 0.0) {
            return Err(OptimError::InvalidNormalisation {
                objective: k + 1,
                offset,
                range,
            });
        }
    }
    Ok(())
}
