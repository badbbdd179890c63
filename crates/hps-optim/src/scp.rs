//! The sequential convex programming loop: a trust-region ℓ1-penalty SQP
//! (Fletcher's Sℓ1QP with a second-order-cone trust region) whose convex
//! subproblems clarabel solves.

use serde::{Deserialize, Serialize};

use crate::fd::{derivatives, Derivatives};
use crate::quasi_newton::damped_bfgs_update;
use crate::subproblem::{self, dot, Failure, Linearisation, Mode};
use crate::{Bounds, OptimError, Problem, ScpSettings};

/// How a solve ended. Every outcome is data; the best iterate found is
/// always returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ScpStatus {
    /// Feasible (`max g ≤ feasibility_tol`) and the subproblem predicts no
    /// further progress: its step lies inside the trust region and is shorter
    /// than `step_tol`, or its predicted merit reduction is below
    /// `reduction_tol · |merit|`. With a positive definite model Hessian this
    /// is a first-order (KKT) point up to finite-difference accuracy.
    Converged,
    /// `max_iterations` subproblems were solved without convergence.
    MaxIterations,
    /// Local infeasibility: the iterate violates the constraints by more than
    /// `feasibility_tol`, and even at the largest trust region `max_radius`
    /// the linearised constraints cannot reduce the ℓ1 violation by more than
    /// `infeasibility_tol` of it, i.e. the iterate is a stationary point of
    /// the violation (for linear constraints: the constraints cannot be met
    /// in the box). Also reported if clarabel calls a subproblem primal
    /// infeasible, which the elastic form excludes up to round-off.
    Infeasible,
    /// Steps kept being rejected until Δ fell below `min_radius`: typically
    /// noise in the functions (raise `fd_step`, `reduction_tol`) or a
    /// non-smooth point the model cannot describe.
    TrustRegionCollapsed,
    /// The functions (or a finite-difference neighbour) were not finite at
    /// the start point.
    EvaluationFailed,
}

/// One trial point (or failed subproblem) of an iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// Iteration number, from 0.
    pub iteration: usize,
    /// Trial point (caller's units); the current iterate if the subproblem
    /// failed.
    pub x: Vec<f64>,
    /// `F = max_k f_k` at the trial point; `None` if not evaluated or not
    /// finite (unit of F).
    pub objective: Option<f64>,
    /// `max(0, max_i g_i)` at the trial point (unit of g).
    pub max_violation: Option<f64>,
    /// Trust-region radius Δ of this subproblem (scaled units).
    pub radius: f64,
    /// Length of the scaled step `‖D (x − x_k)‖₂` (scaled units).
    pub step_norm: f64,
    /// Predicted reduction of the merit `F + μ Σ max(0, g_i)` (unit of F).
    pub predicted_reduction: f64,
    /// Actual over predicted merit reduction; `None` if there was no finite
    /// trial value.
    pub ratio: Option<f64>,
    /// Whether the trial point became the new iterate.
    pub accepted: bool,
    /// ℓ1 penalty μ used (unit of F per unit of g).
    pub penalty: f64,
    /// clarabel solved this subproblem only to reduced accuracy
    /// (`AlmostSolved`), or failed (then there is no trial point).
    pub reduced_accuracy: bool,
    /// This trial is the second-order correction of the rejected trial in
    /// the record before it (same iteration number).
    pub second_order_correction: bool,
}

/// Result of [`solve`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// Final iterate (caller's units).
    pub x: Vec<f64>,
    /// `F(x) = max_k f_k(x)` (unit of F; NaN only with `EvaluationFailed`).
    pub objective: f64,
    /// The `f_k(x)` (empty with `EvaluationFailed`).
    pub objectives: Vec<f64>,
    /// The `g_i(x)` (empty with `EvaluationFailed`).
    pub constraints: Vec<f64>,
    /// `max(0, max_i g_i(x))` (unit of g).
    pub max_violation: f64,
    /// How the run ended.
    pub status: ScpStatus,
    /// Number of subproblems solved.
    pub iterations: usize,
    /// Number of evaluations of the caller's functions (finite differences
    /// included).
    pub evaluations: usize,
    /// Final ℓ1 penalty μ (unit of F per unit of g).
    pub penalty: f64,
    /// One record per trial point (two for an iteration with a
    /// second-order correction) or failed subproblem.
    pub history: Vec<IterationRecord>,
}

fn l1_violation(g: &[f64]) -> f64 {
    g.iter().map(|v| v.max(0.0)).sum()
}

fn max_violation(g: &[f64]) -> f64 {
    g.iter().fold(0.0, |a, &v| a.max(v))
}

fn max_of(f: &[f64]) -> f64 {
    f.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn norm(z: &[f64]) -> f64 {
    dot(z, z).sqrt()
}

/// Diagonal start for the quasi-Newton Hessian: the finite-difference
/// curvature of the largest objective where central differences exist, at
/// least `floor · max(|F|, 1e-12)`.
fn initial_hessian(objectives: &[f64], der: &Derivatives, floor: f64) -> Vec<Vec<f64>> {
    let n = der.jac.first().map_or(0, Vec::len);
    let kmax = (0..objectives.len())
        .max_by(|&a, &b| objectives[a].total_cmp(&objectives[b]))
        .unwrap_or(0);
    let lower = floor * max_of(objectives).abs().max(1e-12);
    let mut b = vec![vec![0.0; n]; n];
    for j in 0..n {
        let c = der.curvature[kmax][j].map_or(0.0, f64::abs);
        b[j][j] = if c.is_finite() { c.max(lower) } else { lower };
    }
    b
}

fn linearise(
    bounds: &Bounds,
    x: &[f64],
    values: &[f64],
    der: &Derivatives,
    hessian: &[Vec<f64>],
    k: usize,
) -> Linearisation {
    let f = max_of(&values[..k]);
    let (lo, hi, scale) = (bounds.lo(), bounds.hi(), bounds.scale());
    Linearisation {
        obj_shift: values[..k].iter().map(|v| v - f).collect(),
        obj_grad: der.jac[..k].to_vec(),
        con: values[k..].to_vec(),
        con_grad: der.jac[k..].to_vec(),
        hessian: hessian.to_vec(),
        z_lo: (0..x.len())
            .map(|j| ((lo[j] - x[j]) / scale[j]).min(0.0))
            .collect(),
        z_hi: (0..x.len())
            .map(|j| ((hi[j] - x[j]) / scale[j]).max(0.0))
            .collect(),
    }
}

/// Gradient of `Σ w_k f_k + Σ λ_i g_i` in scaled variables.
fn lagrangian_gradient(der: &Derivatives, w: &[f64], lambda: &[f64]) -> Vec<f64> {
    let n = der.jac.first().map_or(0, Vec::len);
    let mut g = vec![0.0; n];
    for (row, &c) in der.jac.iter().zip(w.iter().chain(lambda)) {
        for j in 0..n {
            g[j] += c * row[j];
        }
    }
    g
}

/// Minimises `max_k f_k(x)` subject to `g_i(x) ≤ 0` and the bounds, from `x0`
/// (in the box), by sequential convex programming:
///
/// 1. at the iterate `x_k`: values, central-difference gradients (see
///    `fd_step`) and a damped-BFGS Hessian `B ≻ 0` of the Lagrangian, all in
///    scaled variables `z = D(x − x_k)`;
/// 2. the convex subproblem (clarabel): minimise the ℓ1-penalty model
///    `max_k(f_k + a_kᵀz) + ½zᵀBz + μ Σ max(0, g_i + c_iᵀz)` within the
///    bounds and the second-order-cone trust region `‖z‖₂ ≤ Δ`; μ is raised
///    (×10) until the step achieves a tenth of the best linearised
///    violation reduction in the trust region (Byrd–Nocedal–Waltz steering);
/// 3. accept the step if actual over predicted reduction of the merit
///    `F + μ Σ max(0, g_i)` is at least `accept_ratio`; a rejected step of a
///    constrained problem gets one second-order correction (constraints
///    re-linearised through the trial values) before it counts as rejected;
///    grow Δ after a good step that reached the boundary, shrink it to
///    `shrink_factor · min(Δ, ‖z‖)` after a poor or rejected one.
///
/// Errors only for invalid settings or a start point outside the box; every
/// numerical outcome is a [`ScpStatus`].
pub fn solve(
    problem: &Problem<'_>,
    x0: &[f64],
    settings: &ScpSettings,
) -> Result<Solution, OptimError> {
    settings.validate()?;
    let bounds = problem.bounds();
    bounds.check_point(x0)?;
    let k = problem.n_objectives();
    let m = problem.n_constraints();
    let scale = bounds.scale();
    let s = settings;

    let mut evaluations = 1;
    let mut x = x0.to_vec();
    let start = problem
        .evaluate(&x)
        .and_then(|v| derivatives(problem, &x, &v, s.fd_step, &mut evaluations).map(|d| (v, d)));
    let Some((mut values, mut der)) = start else {
        return Ok(Solution {
            x,
            objective: f64::NAN,
            objectives: Vec::new(),
            constraints: Vec::new(),
            max_violation: f64::NAN,
            status: ScpStatus::EvaluationFailed,
            iterations: 0,
            evaluations,
            penalty: s.penalty_initial,
            history: Vec::new(),
        });
    };
    let mut hessian = initial_hessian(&values[..k], &der, s.hessian_floor);
    let mut mu = s.penalty_initial;
    let mut radius = s.initial_radius;
    let mut status = ScpStatus::MaxIterations;
    let mut history = Vec::new();
    let mut iterations = 0;

    for iteration in 0..s.max_iterations {
        iterations = iteration + 1;
        let lin = linearise(bounds, &x, &values, &der, &hessian, k);
        let viol0 = l1_violation(&values[k..]);
        let maxv = max_violation(&values[k..]);
        let f_now = max_of(&values[..k]);

        // Best linearised violation reduction: at Δ_max for the
        // infeasibility test, at Δ for the steering rule.
        let mut best_reduction = 0.0;
        if m > 0 && viol0 > 0.0 {
            if maxv > s.feasibility_tol {
                match subproblem::solve(&lin, Mode::Feasibility, s.max_radius) {
                    Ok(step) => {
                        if viol0 - lin.linear_violation(&step.z) <= s.infeasibility_tol * viol0 {
                            status = ScpStatus::Infeasible;
                            break;
                        }
                    }
                    Err(Failure::Infeasible) => {
                        status = ScpStatus::Infeasible;
                        break;
                    }
                    Err(Failure::Failed) => {}
                }
            }
            if let Ok(step) = subproblem::solve(&lin, Mode::Feasibility, radius) {
                best_reduction = (viol0 - lin.linear_violation(&step.z)).max(0.0);
            }
        }

        let mut outcome;
        loop {
            outcome = subproblem::solve(&lin, Mode::Penalty { mu }, radius);
            let Ok(step) = &outcome else { break };
            if m == 0 || mu >= s.penalty_max {
                break;
            }
            let target = (viol0 - 0.1 * best_reduction).max(0.5 * s.feasibility_tol);
            if lin.linear_violation(&step.z) <= target * (1.0 + 1e-9) {
                break;
            }
            mu = (10.0 * mu).min(s.penalty_max);
        }
        let step = match outcome {
            Ok(step) => step,
            Err(Failure::Infeasible) => {
                status = ScpStatus::Infeasible;
                break;
            }
            Err(Failure::Failed) => {
                history.push(IterationRecord {
                    iteration,
                    x: x.clone(),
                    objective: None,
                    max_violation: None,
                    radius,
                    step_norm: 0.0,
                    predicted_reduction: 0.0,
                    ratio: None,
                    accepted: false,
                    penalty: mu,
                    reduced_accuracy: true,
                    second_order_correction: false,
                });
                radius *= s.shrink_factor;
                if radius < s.min_radius {
                    status = ScpStatus::TrustRegionCollapsed;
                    break;
                }
                continue;
            }
        };

        let z_norm = norm(&step.z);
        let pred = lin.predicted_reduction(&step.z, mu);
        let phi = f_now + mu * viol0;
        let inside = z_norm < 0.5 * radius;
        if maxv <= s.feasibility_tol
            && ((inside && z_norm <= s.step_tol) || pred <= s.reduction_tol * phi.abs())
        {
            status = ScpStatus::Converged;
            break;
        }

        // Evaluates a trial step: point, values and ratio of actual to
        // predicted merit reduction (pred from the model at x_k).
        let try_step = |z: &[f64], evaluations: &mut usize| {
            let mut xt: Vec<f64> = (0..x.len()).map(|j| x[j] + scale[j] * z[j]).collect();
            bounds.clamp(&mut xt);
            *evaluations += 1;
            let trial = problem.evaluate(&xt);
            let pred = lin.predicted_reduction(z, mu);
            let ratio = trial
                .as_ref()
                .map(|v| (phi - (max_of(&v[..k]) + mu * l1_violation(&v[k..]))) / pred);
            let ok = pred > 0.0 && ratio.is_some_and(|r| r >= s.accept_ratio);
            (xt, trial, pred, ratio, ok)
        };
        let record = |xt: &[f64],
                      trial: &Option<Vec<f64>>,
                      z_norm: f64,
                      pred: f64,
                      ratio: Option<f64>,
                      accepted: bool,
                      reduced_accuracy: bool,
                      second_order_correction: bool| IterationRecord {
            iteration,
            x: xt.to_vec(),
            objective: trial.as_ref().map(|v| max_of(&v[..k])),
            max_violation: trial.as_ref().map(|v| max_violation(&v[k..])),
            radius,
            step_norm: z_norm,
            predicted_reduction: pred,
            ratio,
            accepted,
            penalty: mu,
            reduced_accuracy,
            second_order_correction,
        };
        let (mut xt, mut trial, mut pred, mut ratio, mut accepted) =
            try_step(&step.z, &mut evaluations);
        let mut step = step;
        let mut z_norm = z_norm;
        let mut soc = false;
        // Second-order correction (Fletcher): a step spoilt by constraint
        // curvature is re-solved once with the constraints linearised through
        // the trial values, g_i(x_t) + c_iᵀ(z' − z) ≤ 0, and tried again.
        if let (false, true, Some(v)) = (accepted, m > 0, trial.as_ref()) {
            let mut corrected = lin.clone();
            for i in 0..m {
                corrected.con[i] = v[k + i] - dot(&lin.con_grad[i], &step.z);
            }
            if let Ok(step2) = subproblem::solve(&corrected, Mode::Penalty { mu }, radius) {
                history.push(record(
                    &xt,
                    &trial,
                    z_norm,
                    pred,
                    ratio,
                    false,
                    step.reduced_accuracy,
                    false,
                ));
                (xt, trial, pred, ratio, accepted) = try_step(&step2.z, &mut evaluations);
                let first_norm = z_norm;
                z_norm = norm(&step2.z);
                if !accepted {
                    // The radius shrinks from the original step's length.
                    z_norm = z_norm.max(first_norm);
                }
                step = step2;
                soc = true;
            }
        }
        let mut new_der = None;
        if accepted {
            let v = trial.as_ref().expect("accepted implies a finite trial");
            new_der = derivatives(problem, &xt, v, s.fd_step, &mut evaluations);
            accepted = new_der.is_some();
        }
        history.push(record(
            &xt,
            &trial,
            z_norm,
            pred,
            ratio,
            accepted,
            step.reduced_accuracy,
            soc,
        ));

        let ratio = ratio.unwrap_or(f64::NEG_INFINITY);
        if let (true, Some(nd), Some(v)) = (accepted, new_der, trial) {
            let sz: Vec<f64> = (0..x.len()).map(|j| (xt[j] - x[j]) / scale[j]).collect();
            let g_old = lagrangian_gradient(&der, &step.obj_duals, &step.con_duals);
            let g_new = lagrangian_gradient(&nd, &step.obj_duals, &step.con_duals);
            let y: Vec<f64> = g_new.iter().zip(&g_old).map(|(a, b)| a - b).collect();
            damped_bfgs_update(&mut hessian, &sz, &y);
            x = xt;
            values = v;
            der = nd;
            if ratio >= s.good_ratio && z_norm >= 0.9 * radius {
                radius = (s.grow_factor * radius).min(s.max_radius);
            } else if ratio < s.poor_ratio {
                radius = s.shrink_factor * radius.min(z_norm);
            }
        } else {
            radius = s.shrink_factor * radius.min(z_norm);
        }
        if radius < s.min_radius {
            status = ScpStatus::TrustRegionCollapsed;
            break;
        }
    }

    Ok(Solution {
        objective: max_of(&values[..k]),
        objectives: values[..k].to_vec(),
        constraints: values[k..].to_vec(),
        max_violation: max_violation(&values[k..]),
        x,
        status,
        iterations,
        evaluations,
        penalty: mu,
        history,
    })
}
