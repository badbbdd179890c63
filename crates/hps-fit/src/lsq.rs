//! Bounded nonlinear least squares: minimise `‖r(u)‖²` over a box
//! `lo ≤ u ≤ hi` by Levenberg–Marquardt steps, each step the bounded
//! quadratic program
//!
//! ```text
//! min ½ δᵀ (JᵀJ + λ D) δ + (Jᵀr)ᵀ δ   subject to   lo − u ≤ δ ≤ hi − u
//! ```
//!
//! solved by clarabel (so a bound is met exactly instead of by clipping a
//! free step), with `D = diag(JᵀJ)` (Marquardt's scaling, floored) and
//! Nielsen's update of `λ` from the gain ratio. The Jacobian is by central
//! differences (second-order one-sided stencils at a bound); at the
//! solution it is recomputed with Richardson extrapolation, whose two
//! steps give an estimate of its error.
//!
//! Physics-agnostic: the residual function is any
//! `Fn(&[f64]) -> Result<Vec<f64>, String>`; its evaluations for one
//! Jacobian run in parallel (rayon), and the result is the same whatever
//! the number of threads.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use faer::linalg::solvers::Solve;
use rayon::prelude::*;
use serde::Serialize;

/// The residual function: scaled variables in, normalised residuals out.
/// An `Err` at a trial point rejects the step; at the start or inside a
/// Jacobian it ends the fit.
pub type ResidualFn<'a> = dyn Fn(&[f64]) -> Result<Vec<f64>, String> + Sync + 'a;

/// Settings of [`minimise`]. Defaults in brackets.
#[derive(Clone, Debug)]
pub struct LsqSettings {
    /// Largest number of Jacobians (outer iterations) [50].
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this
    /// fraction of it [1e-10].
    pub cost_rel_tol: f64,
    /// Stop when the step's largest component is below this, in scaled
    /// variables [1e-9].
    pub step_tol: f64,
    /// Stop when the projected gradient's largest component is below this
    /// times `max(1, cost)` [1e-12].
    pub gradient_tol: f64,
    /// Finite-difference step in scaled variables [1e-3]: far above the
    /// relative noise of the residuals (integrator and quadrature
    /// tolerances about 1e-7), far below their curvature scale.
    pub fd_step: f64,
    /// Starting damping λ relative to the largest diagonal entry of JᵀJ [1e-3].
    pub initial_damping: f64,
}

impl Default for LsqSettings {
    fn default() -> Self {
        LsqSettings {
            max_iterations: 50,
            cost_rel_tol: 1e-10,
            step_tol: 1e-9,
            gradient_tol: 1e-12,
            fd_step: 1e-3,
            initial_damping: 1e-3,
        }
    }
}

/// Why the iteration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// An accepted step lowered the cost by less than `cost_rel_tol`.
    CostStalled,
    /// An accepted step was shorter than `step_tol`.
    SmallStep,
    /// The projected gradient vanished (a minimum, possibly on a bound).
    SmallGradient,
    /// The residuals are zero to rounding.
    ZeroResidual,
    /// No step lowered the cost, down to steps shorter than `step_tol`:
    /// a (local) minimum to within the residuals' noise, where the
    /// Gauss–Newton model predicts no reduction the noise does not hide.
    DampingLimit,
    /// `max_iterations` Jacobians were used.
    MaxIterations,
    /// Every trial step since the last accepted one failed to evaluate (the
    /// model cannot be run there, e.g. a gas volume exhausted) until the
    /// steps became negligible: the fit gave up against an infeasible
    /// region, not at a minimum. Not converged.
    TrialsFailed,
}

impl Stop {
    /// True if the iteration met one of its convergence tests.
    pub fn converged(self) -> bool {
        !matches!(self, Stop::MaxIterations | Stop::TrialsFailed)
    }
}

/// A Jacobian `∂r_i/∂u_j`, row-major `m × p`, with the estimated error of
/// each column relative to its norm (0 when not estimated).
#[derive(Clone, Debug, Serialize)]
pub struct Jacobian {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
    pub column_rel_error: Vec<f64>,
}

impl Jacobian {
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    /// `Jᵀ r`.
    pub fn t_mul(&self, r: &[f64]) -> Vec<f64> {
        let mut g = vec![0.0; self.cols];
        for (i, ri) in r.iter().enumerate() {
            for (j, gj) in g.iter_mut().enumerate() {
                *gj += self.get(i, j) * ri;
            }
        }
        g
    }

    /// `JᵀJ`.
    pub fn gram(&self) -> Vec<Vec<f64>> {
        let p = self.cols;
        let mut h = vec![vec![0.0; p]; p];
        for i in 0..self.rows {
            let row = &self.data[i * p..(i + 1) * p];
            for a in 0..p {
                for b in a..p {
                    h[a][b] += row[a] * row[b];
                }
            }
        }
        for a in 0..p {
            for b in 0..a {
                h[a][b] = h[b][a];
            }
        }
        h
    }
}

/// One accepted iterate.
#[derive(Clone, Debug, Serialize)]
pub struct Iterate {
    pub cost: f64,
    pub damping: f64,
    pub step_inf_norm: f64,
}

/// The outcome of [`minimise`].
#[derive(Clone, Debug, Serialize)]
pub struct LsqResult {
    /// The solution, scaled variables.
    pub u: Vec<f64>,
    pub residuals: Vec<f64>,
    /// `‖r‖²` at the solution and at the start.
    pub cost: f64,
    pub start_cost: f64,
    /// The Jacobian at the solution (Richardson-extrapolated, with error estimate).
    pub jacobian: Jacobian,
    pub iterations: usize,
    /// Residual evaluations, Jacobians included.
    pub evaluations: usize,
    pub stop: Stop,
    /// Which variables sit on a bound at the solution (within 1e-9 of the box width).
    pub at_bound: Vec<bool>,
    pub history: Vec<Iterate>,
    /// The last failed trial evaluation's message, if any.
    pub last_trial_error: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum LsqError {
    #[error("bounds of variable {index}: lo = {lo}, hi = {hi}, start = {start}: expected lo < hi and the start within them")]
    Bounds {
        index: usize,
        lo: f64,
        hi: f64,
        start: f64,
    },
    #[error("no residuals to fit")]
    Empty,
    #[error("at the start point: {0}")]
    Start(String),
    #[error(
        "the residual function returned {got} values where it returned {expected} at the start"
    )]
    Length { expected: usize, got: usize },
    #[error("a residual is not finite ({what})")]
    NonFinite { what: String },
    #[error("derivative with respect to variable {index}: {message}")]
    Jacobian { index: usize, message: String },
    #[error("the step subproblem failed: clarabel ended with {0}")]
    Subproblem(String),
}

fn evaluate(f: &ResidualFn, u: &[f64], m: usize) -> Result<Vec<f64>, String> {
    let r = f(u)?;
    if m != usize::MAX && r.len() != m {
        return Err(format!(
            "returned {} residuals where it returned {m} at the start",
            r.len()
        ));
    }
    if let Some(i) = r.iter().position(|x| !x.is_finite()) {
        return Err(format!("residual {i} is {}", r[i]));
    }
    Ok(r)
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// A first-derivative stencil: offsets (in steps h) and weights (over h),
/// second order. Central where the box allows, one-sided at a bound.
fn stencil(u: f64, lo: f64, hi: f64, h: f64) -> (f64, &'static [(f64, f64)]) {
    const CENTRAL: &[(f64, f64)] = &[(-1.0, -0.5), (1.0, 0.5)];
    const FORWARD: &[(f64, f64)] = &[(1.0, 2.0), (2.0, -0.5)];
    const BACKWARD: &[(f64, f64)] = &[(-1.0, -2.0), (-2.0, 0.5)];
    // A box narrower than the stencil gets a smaller step.
    let h = h.min((hi - lo) / 4.0);
    if u - h >= lo && u + h <= hi {
        (h, CENTRAL)
    } else if u + 2.0 * h <= hi {
        (h, FORWARD)
    } else {
        (h, BACKWARD)
    }
}

/// The forward and backward stencils also weigh the centre, `∓1.5 r0`.
fn centre_weight(s: &[(f64, f64)]) -> f64 {
    -s.iter().map(|&(_, w)| w).sum::<f64>()
}

/// Finite-difference Jacobian at `u` (residuals `r0`) with step `h`.
fn fd_jacobian(
    f: &ResidualFn,
    u: &[f64],
    r0: &[f64],
    lo: &[f64],
    hi: &[f64],
    h: f64,
) -> Result<(Jacobian, usize), LsqError> {
    let p = u.len();
    let m = r0.len();
    let plans: Vec<(f64, &[(f64, f64)])> = (0..p).map(|j| stencil(u[j], lo[j], hi[j], h)).collect();
    let jobs: Vec<(usize, f64)> = plans
        .iter()
        .enumerate()
        .flat_map(|(j, (hj, s))| s.iter().map(move |&(o, _)| (j, o * hj)))
        .collect();
    let evals: Vec<Result<Vec<f64>, String>> = jobs
        .par_iter()
        .map(|&(j, d)| {
            let mut x = u.to_vec();
            x[j] += d;
            evaluate(f, &x, m)
        })
        .collect();
    let mut data = vec![0.0; m * p];
    let mut k = 0;
    for (j, (hj, s)) in plans.iter().enumerate() {
        let c0 = centre_weight(s);
        for i in 0..m {
            data[i * p + j] = c0 * r0[i] / hj;
        }
        for &(_, w) in s.iter() {
            let r = evals[k].as_ref().map_err(|e| LsqError::Jacobian {
                index: j,
                message: e.clone(),
            })?;
            for i in 0..m {
                data[i * p + j] += w * r[i] / hj;
            }
            k += 1;
        }
    }
    Ok((
        Jacobian {
            rows: m,
            cols: p,
            data,
            column_rel_error: vec![0.0; p],
        },
        jobs.len(),
    ))
}

/// Jacobian by Richardson extrapolation of second-order differences at
/// steps `2h` and `h`: `(4 D(h) − D(2h)) / 3`, with `‖D(h) − D(2h)‖ / 3`
/// (the error estimate of `D(h)`, an upper estimate of the extrapolated
/// one's) relative to the column norm as the column's error.
pub fn jacobian_with_error(
    f: &ResidualFn,
    u: &[f64],
    r0: &[f64],
    lo: &[f64],
    hi: &[f64],
    h: f64,
) -> Result<(Jacobian, usize), LsqError> {
    let (coarse, n1) = fd_jacobian(f, u, r0, lo, hi, 2.0 * h)?;
    let (fine, n2) = fd_jacobian(f, u, r0, lo, hi, h)?;
    let (m, p) = (fine.rows, fine.cols);
    let mut out = fine.clone();
    for k in 0..m * p {
        out.data[k] = (4.0 * fine.data[k] - coarse.data[k]) / 3.0;
    }
    for j in 0..p {
        let (mut diff, mut norm) = (0.0f64, 0.0f64);
        for i in 0..m {
            diff += (fine.get(i, j) - coarse.get(i, j)).powi(2);
            norm += out.get(i, j).powi(2);
        }
        out.column_rel_error[j] = if norm > 0.0 {
            diff.sqrt() / 3.0 / norm.sqrt()
        } else if diff > 0.0 {
            f64::INFINITY
        } else {
            0.0
        };
    }
    Ok((out, n1 + n2))
}

/// The bounded Levenberg–Marquardt step for damping `lambda`: the
/// unconstrained step `(JᵀJ + λD) δ = −Jᵀr` when it stays in the box,
/// else the bounded quadratic program on clarabel, Jacobi-scaled (`δ = S δ̃`
/// with `S = diag(JᵀJ + λD)^{-1/2}`) so that its entries are of order one.
fn lm_step(
    gram: &[Vec<f64>],
    g: &[f64],
    u: &[f64],
    lo: &[f64],
    hi: &[f64],
    lambda: f64,
) -> Result<Vec<f64>, LsqError> {
    let p = u.len();
    let dmax = (0..p).map(|j| gram[j][j]).fold(0.0, f64::max);
    let floor = (dmax * 1e-12).max(f64::MIN_POSITIVE);
    let h = |a: usize, b: usize| {
        gram[a][b]
            + if a == b {
                lambda * gram[a][a].max(floor)
            } else {
                0.0
            }
    };
    let sc: Vec<f64> = (0..p).map(|j| 1.0 / h(j, j).sqrt()).collect();
    // Scaled system: H̃ = S H S, g̃ = S g.
    let ht = faer::Mat::<f64>::from_fn(p, p, |a, b| sc[a] * h(a, b) * sc[b]);
    let gt = faer::Mat::<f64>::from_fn(p, 1, |a, _| -sc[a] * g[a]);
    if let Ok(llt) = ht.llt(faer::Side::Lower) {
        let x = llt.solve(&gt);
        let d: Vec<f64> = (0..p).map(|j| sc[j] * x[(j, 0)]).collect();
        if d.iter().all(|v| v.is_finite())
            && (0..p).all(|j| lo[j] <= u[j] + d[j] && u[j] + d[j] <= hi[j])
        {
            return Ok(d);
        }
    }
    // clarabel reads the upper triangle of P.
    let mut pm = vec![vec![0.0; p]; p];
    for a in 0..p {
        for b in a..p {
            pm[a][b] = ht[(a, b)];
        }
    }
    let q: Vec<f64> = (0..p).map(|a| -gt[(a, 0)]).collect();
    let mut rows = Vec::with_capacity(2 * p);
    let mut bv = Vec::with_capacity(2 * p);
    for j in 0..p {
        let mut r = vec![0.0; p];
        r[j] = 1.0;
        rows.push(r);
        bv.push((hi[j] - u[j]) / sc[j]);
        let mut r = vec![0.0; p];
        r[j] = -1.0;
        rows.push(r);
        bv.push((u[j] - lo[j]) / sc[j]);
    }
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        ..DefaultSettings::default()
    };
    let cones = [SupportedConeT::NonnegativeConeT(2 * p)];
    let mut solver = DefaultSolver::new(
        &CscMatrix::from(&pm),
        &q,
        &CscMatrix::from(&rows),
        &bv,
        &cones,
        settings,
    )
    .map_err(|e| LsqError::Subproblem(format!("{e:?}")))?;
    solver.solve();
    let x = &solver.solution.x;
    let usable = matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved | SolverStatus::InsufficientProgress
    ) && x.iter().all(|v| v.is_finite());
    if !usable {
        return Err(LsqError::Subproblem(format!(
            "{:?}",
            solver.solution.status
        )));
    }
    // Interior-point iterates sit a hair inside the box; a step that
    // reduces the cost less than predicted is rejected by the gain ratio.
    Ok((0..p)
        .map(|j| (sc[j] * x[j]).clamp(lo[j] - u[j], hi[j] - u[j]))
        .collect())
}

/// Minimises `‖f(u)‖²` over `lo ≤ u ≤ hi` from `u0`.
///
/// # Errors
/// Bad bounds, an empty or non-finite residual vector, a residual
/// evaluation that fails at the start or inside a Jacobian, or a failed
/// subproblem.
pub fn minimise(
    f: &ResidualFn,
    u0: &[f64],
    lo: &[f64],
    hi: &[f64],
    s: &LsqSettings,
) -> Result<LsqResult, LsqError> {
    let p = u0.len();
    for j in 0..p {
        if !(lo[j] < hi[j] && lo[j] <= u0[j] && u0[j] <= hi[j]) {
            return Err(LsqError::Bounds {
                index: j,
                lo: lo[j],
                hi: hi[j],
                start: u0[j],
            });
        }
    }
    let mut u = u0.to_vec();
    let mut r = evaluate(f, &u, usize::MAX).map_err(LsqError::Start)?;
    let m = r.len();
    if m == 0 {
        return Err(LsqError::Empty);
    }
    let start_cost = cost(&r);
    let mut c = start_cost;
    let mut evaluations = 1;
    let mut history = Vec::new();
    let mut lambda = f64::NAN;
    let mut nu = 2.0;
    let mut stop = Stop::MaxIterations;
    let mut iterations = 0;
    let mut last_trial_error = None;
    'outer: while iterations < s.max_iterations {
        if c <= 1e-30 {
            stop = Stop::ZeroResidual;
            break;
        }
        let (jac, n) = fd_jacobian(f, &u, &r, lo, hi, s.fd_step)?;
        evaluations += n;
        iterations += 1;
        let g = jac.t_mul(&r);
        let pg = (0..p)
            .map(|j| ((u[j] - g[j]).clamp(lo[j], hi[j]) - u[j]).abs())
            .fold(0.0, f64::max);
        if pg <= s.gradient_tol * c.max(1.0) {
            stop = Stop::SmallGradient;
            break;
        }
        let gram = jac.gram();
        if lambda.is_nan() {
            lambda = s.initial_damping;
        }
        let mut all_failed = true;
        loop {
            let d = lm_step(&gram, &g, &u, lo, hi, lambda)?;
            let dinf = d.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let un: Vec<f64> = (0..p).map(|j| (u[j] + d[j]).clamp(lo[j], hi[j])).collect();
            // Predicted reduction of ‖r + J d‖² from ‖r‖².
            let mut jd2 = 0.0;
            for i in 0..m {
                let jd: f64 = (0..p).map(|j| jac.get(i, j) * d[j]).sum();
                jd2 += jd * jd;
            }
            let gd: f64 = (0..p).map(|j| g[j] * d[j]).sum();
            let predicted = -(2.0 * gd + jd2);
            evaluations += 1;
            let trial = evaluate(f, &un, m);

            let (rho, rn, cn) = match trial {
                Ok(rn) => {
                    let cn = cost(&rn);
                    ((c - cn) / predicted, Some(rn), cn)
                }
                Err(e) => {
                    last_trial_error = Some(e);
                    (f64::NEG_INFINITY, None, f64::INFINITY)
                }
            };
            if rn.is_some() {
                all_failed = false;
            }
            if rho > 1e-4 && predicted > 0.0 {
                let reduction = c - cn;
                u = un;
                r = rn.expect("accepted step has residuals");
                c = cn;
                lambda *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                history.push(Iterate {
                    cost: c,
                    damping: lambda,
                    step_inf_norm: dinf,
                });
                if reduction <= s.cost_rel_tol * (c + reduction) {
                    stop = Stop::CostStalled;
                    break 'outer;
                }
                if dinf < s.step_tol {
                    stop = Stop::SmallStep;
                    break 'outer;
                }
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            if dinf < s.step_tol || lambda > 1e16 {
                stop = if all_failed {
                    Stop::TrialsFailed
                } else {
                    Stop::DampingLimit
                };
                break 'outer;
            }
        }
    }
    // A variable within 1e-9 of the box width from a bound is on it (the
    // interior-point step stops a hair inside): snap it there.
    let mut at_bound = vec![false; p];
    let mut snapped = false;
    for j in 0..p {
        let tol = 1e-9 * (hi[j] - lo[j]);
        for b in [lo[j], hi[j]] {
            if (u[j] - b).abs() <= tol {
                at_bound[j] = true;
                snapped |= u[j] != b;
                u[j] = b;
            }
        }
    }
    if snapped {
        r = evaluate(f, &u, m).map_err(LsqError::Start)?;
        c = cost(&r);
        evaluations += 1;
    }
    let (jacobian, n) = jacobian_with_error(f, &u, &r, lo, hi, s.fd_step)?;
    evaluations += n;
    Ok(LsqResult {
        u,
        residuals: r,
        cost: c,
        start_cost,
        jacobian,
        iterations,
        evaluations,
        stop,
        at_bound,
        history,
        last_trial_error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock as least squares, r = (10 (u1 − u0²), 1 − u0): the
    /// minimum is (1, 1) with zero cost (closed form).
    #[test]
    fn rosenbrock_reaches_its_minimum() {
        let f = |u: &[f64]| Ok(vec![10.0 * (u[1] - u[0] * u[0]), 1.0 - u[0]]);
        let r = minimise(
            &f,
            &[-1.2, 1.0],
            &[-5.0, -5.0],
            &[5.0, 5.0],
            &LsqSettings::default(),
        )
        .unwrap();
        assert!(r.stop.converged(), "{:?}", r.stop);
        assert!(
            (r.u[0] - 1.0).abs() < 1e-6 && (r.u[1] - 1.0).abs() < 1e-6,
            "{:?}",
            r.u
        );
    }

    /// The same with the bound u0 ≤ 0.5: the constrained minimum lies on
    /// the bound at u0 = 0.5, u1 = u0² = 0.25 (r1 = 0 is reachable), found
    /// by hand.
    #[test]
    fn a_bound_is_met_exactly() {
        let f = |u: &[f64]| Ok(vec![10.0 * (u[1] - u[0] * u[0]), 1.0 - u[0]]);
        let r = minimise(
            &f,
            &[-1.2, 1.0],
            &[-5.0, -5.0],
            &[0.5, 5.0],
            &LsqSettings::default(),
        )
        .unwrap();
        assert!((r.u[0] - 0.5).abs() < 1e-9, "{:?}", r.u);
        assert!((r.u[1] - 0.25).abs() < 1e-6, "{:?}", r.u);
        assert_eq!(r.at_bound, vec![true, false]);
    }

    /// The residual (u0 − 1, u1 − 1) cannot be evaluated where both
    /// variables grow from the start (0.1, 0.2) (an infeasible quadrant),
    /// which is where every Levenberg–Marquardt step points, while the
    /// axis-aligned difference points stay feasible: the fit gives up and
    /// says so (not converged), with the evaluation's message.
    #[test]
    fn failing_trials_are_not_a_convergence() {
        let f = |u: &[f64]| {
            if u[0] - 0.1 > 1e-12 && u[1] - 0.2 > 1e-12 {
                Err("outside the model's domain".to_string())
            } else {
                Ok(vec![u[0] - 1.0, u[1] - 1.0])
            }
        };
        let r = minimise(
            &f,
            &[0.1, 0.2],
            &[-5.0; 2],
            &[5.0; 2],
            &LsqSettings::default(),
        )
        .unwrap();
        assert_eq!(r.stop, Stop::TrialsFailed);
        assert!(!r.stop.converged());
        assert_eq!(
            r.last_trial_error.as_deref(),
            Some("outside the model's domain")
        );
        assert_eq!(r.u, vec![0.1, 0.2]);
    }

    /// The Richardson Jacobian of r = (sin u0 · e^{u1}) against the
    /// analytic derivatives (cos u0 e^{u1}, sin u0 e^{u1}), to 1e-9, and
    /// its error estimate within a factor 10 above the actual error of the
    /// h-step difference's (h²/6 · f''' for the central difference).
    #[test]
    fn richardson_jacobian_matches_the_analytic_one() {
        let f = |u: &[f64]| Ok(vec![u[0].sin() * u[1].exp()]);
        let u = [0.7, 0.3];
        let r0 = f(&u).unwrap();
        let (j, _) = jacobian_with_error(&f, &u, &r0, &[-1.0; 2], &[1.0; 2], 1e-3).unwrap();
        let exact = [u[0].cos() * u[1].exp(), u[0].sin() * u[1].exp()];
        for k in 0..2 {
            assert!(
                (j.get(0, k) - exact[k]).abs() < 1e-9,
                "{k}: {}",
                j.get(0, k)
            );
            // Central-difference error of D(h): h²/6 |f'''|, here h²/6 × |f'| (both are e^{u1} sin/cos-like, same size).
            let est = j.column_rel_error[k];
            assert!(est > 1e-8 && est < 1e-6, "{k}: {est}");
        }
        // At a bound the one-sided stencil is still second order.
        let (jb, _) = jacobian_with_error(
            &f,
            &[1.0, 0.3],
            &f(&[1.0, 0.3]).unwrap(),
            &[-1.0; 2],
            &[1.0; 2],
            1e-3,
        )
        .unwrap();
        assert!((jb.get(0, 0) - 1.0f64.cos() * 0.3f64.exp()).abs() < 1e-8);
    }
}
