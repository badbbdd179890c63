//! The convex subproblem of one SCP iteration, solved by clarabel.
//!
//! In scaled step variables `z = D (x − x_k)` (see [`crate::Bounds`]), with
//! `d_k = f_k(x_k) − F(x_k) ≤ 0`, scaled gradients `a_k`, `c_i`, constraint
//! values `g_i` and the quasi-Newton Hessian `B ⪰ 0`:
//!
//! ```text
//! penalty:      minimise ½ zᵀBz + t + μ Σ v_i
//!               s.t. d_k + a_kᵀz ≤ t,  g_i + c_iᵀz ≤ v_i,  v ≥ 0,
//!                    z_lo ≤ z ≤ z_hi,  ‖z‖₂ ≤ Δ
//! feasibility:  minimise Σ v_i   s.t. the same rows without t
//! ```
//!
//! `t` is shifted by `F(x_k)` so that the subproblem's objective is of the
//! size of the predicted reduction, not of `F`. Both are feasible at `z = 0`
//! (elastic constraints), so clarabel's `PrimalInfeasible` can only come from
//! round-off; the caller reports it as infeasibility.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// The linearised problem at an iterate, in scaled variables.
#[derive(Debug, Clone)]
pub(crate) struct Linearisation {
    /// `f_k − F` at the iterate (≤ 0; unit of F).
    pub obj_shift: Vec<f64>,
    /// Scaled gradients of the objectives, `K × n`.
    pub obj_grad: Vec<Vec<f64>>,
    /// Constraint values `g_i` (unit of g).
    pub con: Vec<f64>,
    /// Scaled constraint gradients, `m × n`.
    pub con_grad: Vec<Vec<f64>>,
    /// Quasi-Newton Hessian in scaled variables, `n × n`, symmetric PD.
    pub hessian: Vec<Vec<f64>>,
    /// Lower step bounds `(lo − x_k)/scale` (≤ 0).
    pub z_lo: Vec<f64>,
    /// Upper step bounds `(hi − x_k)/scale` (≥ 0).
    pub z_hi: Vec<f64>,
}

impl Linearisation {
    pub fn n(&self) -> usize {
        self.z_lo.len()
    }

    /// ℓ1 violation of the linearised constraints at step `z`.
    pub fn linear_violation(&self, z: &[f64]) -> f64 {
        self.con
            .iter()
            .zip(&self.con_grad)
            .map(|(&g, c)| (g + dot(c, z)).max(0.0))
            .sum()
    }

    /// Reduction of the model merit `max_k(f_k + a_kᵀz) + ½zᵀBz + μ Σ
    /// max(0, g_i + c_iᵀz)` from `z = 0` to `z`, evaluated directly (not from
    /// clarabel's objective, which is only accurate to its gap tolerance).
    pub fn predicted_reduction(&self, z: &[f64], mu: f64) -> f64 {
        let model_max = self
            .obj_shift
            .iter()
            .zip(&self.obj_grad)
            .map(|(&d, a)| d + dot(a, z))
            .fold(f64::NEG_INFINITY, f64::max);
        let quad = 0.5 * quad_form(&self.hessian, z);
        let viol0: f64 = self.con.iter().map(|g| g.max(0.0)).sum();
        -model_max - quad + mu * (viol0 - self.linear_violation(z))
    }
}

/// Which subproblem to solve.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Mode {
    /// The ℓ1-penalty QP with penalty μ (unit of F per unit of g).
    Penalty { mu: f64 },
    /// Minimise the linearised ℓ1 violation alone.
    Feasibility,
}

/// A subproblem solution.
#[derive(Debug, Clone)]
pub(crate) struct Step {
    /// Scaled step.
    pub z: Vec<f64>,
    /// Multipliers of the epigraph rows (empty for feasibility).
    pub obj_duals: Vec<f64>,
    /// Multipliers of the linearised constraints.
    pub con_duals: Vec<f64>,
    /// clarabel stopped at reduced accuracy.
    pub reduced_accuracy: bool,
}

/// Why a subproblem gave no step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Failure {
    /// clarabel reported (almost) primal infeasibility.
    Infeasible,
    /// Any other clarabel outcome (numerical error, iteration limit, …) or
    /// non-finite data.
    Failed,
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(crate) fn quad_form(h: &[Vec<f64>], z: &[f64]) -> f64 {
    h.iter().zip(z).map(|(row, &zi)| zi * dot(row, z)).sum()
}

/// Solves the subproblem at trust-region radius `radius` (scaled units).
pub(crate) fn solve(lin: &Linearisation, mode: Mode, radius: f64) -> Result<Step, Failure> {
    let n = lin.n();
    let m = lin.con.len();
    let (with_t, mu) = match mode {
        Mode::Penalty { mu } => (true, mu),
        Mode::Feasibility => (false, 0.0),
    };
    let k = if with_t { lin.obj_shift.len() } else { 0 };
    let it = n; // index of t
    let iv = n + usize::from(with_t); // first v
    let nv = iv + m;

    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let data_ok = finite(&lin.con)
        && finite(&lin.z_lo)
        && finite(&lin.z_hi)
        && lin.con_grad.iter().all(|r| finite(r))
        && (!with_t
            || (finite(&lin.obj_shift)
                && lin.obj_grad.iter().all(|r| finite(r))
                && lin.hessian.iter().all(|r| finite(r))
                && mu.is_finite()))
        && radius.is_finite();
    if !data_ok {
        return Err(Failure::Failed);
    }

    // Rows of `A z + s = b`, `s` in the cones, as (row of A, entry of b).
    let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
    // Fixed variables (lo == hi) as equalities: two opposite inequalities
    // with zero slack would leave the interior-point method no interior.
    let fixed: Vec<usize> = (0..n)
        .filter(|&j| lin.z_hi[j] - lin.z_lo[j] <= 0.0)
        .collect();
    for &j in &fixed {
        let mut row = vec![0.0; nv];
        row[j] = 1.0;
        rows.push((row, 0.0));
    }
    let n_zero = fixed.len();
    for (d, a) in lin.obj_shift.iter().zip(&lin.obj_grad).take(k) {
        let mut row = vec![0.0; nv];
        row[..n].copy_from_slice(a);
        row[it] = -1.0;
        rows.push((row, -d));
    }
    for (i, (g, c)) in lin.con.iter().zip(&lin.con_grad).enumerate() {
        let mut row = vec![0.0; nv];
        row[..n].copy_from_slice(c);
        row[iv + i] = -1.0;
        rows.push((row, -g));
    }
    for i in 0..m {
        let mut row = vec![0.0; nv];
        row[iv + i] = -1.0;
        rows.push((row, 0.0));
    }
    for j in (0..n).filter(|j| !fixed.contains(j)) {
        let mut row = vec![0.0; nv];
        row[j] = 1.0;
        rows.push((row, lin.z_hi[j]));
        let mut row = vec![0.0; nv];
        row[j] = -1.0;
        rows.push((row, -lin.z_lo[j]));
    }
    let n_nonneg = rows.len() - n_zero;
    rows.push((vec![0.0; nv], radius));
    for j in 0..n {
        let mut row = vec![0.0; nv];
        row[j] = -1.0;
        rows.push((row, 0.0));
    }

    // clarabel reads only the upper triangle of P.
    let mut p = vec![vec![0.0; nv]; nv];
    if with_t {
        for r in 0..n {
            for c in r..n {
                p[r][c] = 0.5 * (lin.hessian[r][c] + lin.hessian[c][r]);
            }
        }
    }
    let mut q = vec![0.0; nv];
    if with_t {
        q[it] = 1.0;
    }
    for qi in q.iter_mut().skip(iv) {
        *qi = if with_t { mu } else { 1.0 };
    }

    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if n_zero > 0 {
        cones.push(SupportedConeT::ZeroConeT(n_zero));
    }
    cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
    cones.push(SupportedConeT::SecondOrderConeT(n + 1));

    let p = CscMatrix::from(&p);
    let (rows, b): (Vec<Vec<f64>>, Vec<f64>) = rows.into_iter().unzip();
    let a = CscMatrix::from(&rows);
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        tol_feas: 1e-11,
        ..DefaultSettings::default()
    };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, settings) else {
        return Err(Failure::Failed);
    };
    solver.solve();
    let sol = &solver.solution;
    let reduced_accuracy = match sol.status {
        SolverStatus::Solved => false,
        SolverStatus::AlmostSolved => true,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            return Err(Failure::Infeasible)
        }
        _ => return Err(Failure::Failed),
    };
    if !finite(&sol.x) {
        return Err(Failure::Failed);
    }
    let mut z: Vec<f64> = sol.x[..n].to_vec();
    // Interior-point iterates sit a hair inside the cones; keep them there.
    for j in 0..n {
        z[j] = z[j].clamp(lin.z_lo[j], lin.z_hi[j]);
    }
    let obj_duals = sol.z[n_zero..n_zero + k].to_vec();
    let con_duals = sol.z[n_zero + k..n_zero + k + m].to_vec();
    Ok(Step {
        z,
        obj_duals,
        con_duals,
        reduced_accuracy,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lin(grad: Vec<f64>, curvature: f64, con: Vec<(f64, Vec<f64>)>) -> Linearisation {
        let n = grad.len();
        let mut hessian = vec![vec![0.0; n]; n];
        for (j, row) in hessian.iter_mut().enumerate() {
            row[j] = curvature;
        }
        Linearisation {
            obj_shift: vec![0.0],
            obj_grad: vec![grad],
            con: con.iter().map(|c| c.0).collect(),
            con_grad: con.into_iter().map(|c| c.1).collect(),
            hessian,
            z_lo: vec![-10.0; n],
            z_hi: vec![10.0; n],
        }
    }

    /// Nearly linear model, gradient (3, 4): the trust-region minimiser is
    /// −Δ g/‖g‖ = (−0.3, −0.4) for Δ = 0.5 (closed form; the 1e-9 curvature
    /// moves it by far less than the 1e-7 tolerance).
    #[test]
    fn trust_region_step_follows_steepest_descent() {
        let step = solve(
            &lin(vec![3.0, 4.0], 1e-9, vec![]),
            Mode::Penalty { mu: 1.0 },
            0.5,
        )
        .unwrap();
        assert!((step.z[0] + 0.3).abs() < 1e-7 && (step.z[1] + 0.4).abs() < 1e-7);
        assert!((step.obj_duals[0] - 1.0).abs() < 1e-7);
    }

    /// A fixed variable (z_lo = z_hi = 0) does not move; the free one takes
    /// the whole radius: z = (0, −0.5) (by hand).
    #[test]
    fn fixed_variable_stays_put() {
        let mut l = lin(vec![3.0, 4.0], 1e-9, vec![]);
        l.z_lo[0] = 0.0;
        l.z_hi[0] = 0.0;
        let step = solve(&l, Mode::Penalty { mu: 1.0 }, 0.5).unwrap();
        assert!(step.z[0].abs() < 1e-9 && (step.z[1] + 0.5).abs() < 1e-7);
    }

    /// Feasibility mode: g = 1 + z1 ≤ 0 needs z1 ≤ −1; within Δ = 0.25 the
    /// best is z1 = −0.25, leaving a linear violation 0.75 (by hand).
    #[test]
    fn feasibility_step_reduces_violation_within_radius() {
        let l = lin(vec![0.0, 0.0], 1.0, vec![(1.0, vec![1.0, 0.0])]);
        let step = solve(&l, Mode::Feasibility, 0.25).unwrap();
        assert!((l.linear_violation(&step.z) - 0.75).abs() < 1e-7);
    }
}
