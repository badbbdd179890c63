//! The fast method: the eigendecomposition `A = V Λ V⁻¹` turns the response
//! into a sum of modal terms, `G(jω) = Σ_k R_k / (jω − λ_k)` with residues
//! `R_k = (C v_k)(w_kᵀ B)`, so each frequency costs O(n·p·m). Only safe when
//! `V` is well conditioned, which the caller checks.
//!
//! A conjugate pair `λ, λ̄` (faer returns them next to each other, with
//! conjugate eigenvectors) is summed as one real second-order term,
//! `(α s + β) / ((s − λ)(s − λ̄))` with `α = 2 Re R`, `β = −2 Re(R λ̄)`, which
//! halves the work.

use faer::linalg::solvers::{Eigen, PartialPivLu, Solve};
use faer::{c64, Mat};
use hps_lti::StateSpace;

use std::f64::consts::{FRAC_1_SQRT_2, SQRT_2};

use crate::condest::{inverse_norm1_estimate, inverse_norm1_estimate_by, norm1};

/// Poles and residues of a diagonalisable model.
#[derive(Clone, Debug)]
pub(crate) struct ModalKernel {
    pm: usize,
    /// Poles not in a conjugate pair (real ones), rad/s.
    single_re: Vec<f64>,
    single_im: Vec<f64>,
    /// Their residues, `[pole][entry]`.
    single_res_re: Vec<f64>,
    single_res_im: Vec<f64>,
    /// The upper pole `λ` of each conjugate pair, rad/s.
    pair_re: Vec<f64>,
    pair_im: Vec<f64>,
    /// `α = 2 Re R` and `β = −2 Re(R λ̄)` of each pair, `[pair][entry]`.
    pair_alpha: Vec<f64>,
    pair_beta: Vec<f64>,
}

/// Per-frequency accumulators, reused between evaluations.
#[derive(Clone, Debug, Default)]
pub(crate) struct ModalScratch {
    /// Real and imaginary parts of the sum, p × m row-major.
    re: Vec<f64>,
    im: Vec<f64>,
}

/// The eigenbasis behind a [`ModalKernel`], kept while the kernel is checked:
/// the states are `X = V (jωI − Λ)⁻¹ W B`.
pub(crate) struct ModalStates {
    /// Eigenvectors with unit columns, n × n.
    v: Mat<c64>,
    /// `W B = V⁻¹ B`, n × m.
    wb: Mat<c64>,
    lambda: Vec<c64>,
    /// The factors that apply `V⁻¹`.
    inverse: Inverse,
}

impl ModalStates {
    /// `X = (jωI − A)⁻¹ B` (n × m) as the modal method has it at `omega` (rad/s).
    pub(crate) fn states(&self, omega: f64) -> Mat<c64> {
        self.through_modes(omega, &self.wb)
    }

    /// `(jωI − A)⁻¹ R = V (jωI − Λ)⁻¹ V⁻¹ R` for any n × k `R`, as the modal
    /// method would solve it at `omega` (rad/s).
    pub(crate) fn solve_any(&self, omega: f64, r: &Mat<c64>) -> Mat<c64> {
        self.through_modes(omega, &self.inverse.apply(r))
    }

    /// `(jωI − A)⁻ᴴ R = V⁻ᴴ (jωI − Λ)⁻ᴴ Vᴴ R` for any n × k `R` at `omega`
    /// (rad/s).
    pub(crate) fn solve_adjoint_any(&self, omega: f64, r: &Mat<c64>) -> Mat<c64> {
        let jw = c64::new(0.0, omega);
        let vr = self.v.adjoint() * r;
        let scaled = Mat::from_fn(vr.nrows(), vr.ncols(), |k, j| {
            vr[(k, j)] / (jw - self.lambda[k]).conj()
        });
        self.inverse.apply_adjoint(&scaled)
    }

    /// `V (jωI − Λ)⁻¹ Y` for modal coordinates `Y`.
    fn through_modes(&self, omega: f64, y: &Mat<c64>) -> Mat<c64> {
        let jw = c64::new(0.0, omega);
        let scaled = Mat::from_fn(y.nrows(), y.ncols(), |k, j| {
            y[(k, j)] / (jw - self.lambda[k])
        });
        &self.v * &scaled
    }
}

/// `V⁻¹` as LU factors: of the real form (with its `T`) or of `V` itself.
enum Inverse {
    Real(RealForm, PartialPivLu<f64>),
    Complex(PartialPivLu<c64>),
}

impl Inverse {
    /// `V⁻¹ R` for an n × k `R`.
    fn apply(&self, r: &Mat<c64>) -> Mat<c64> {
        match self {
            Inverse::Complex(lu) => lu.solve(r),
            Inverse::Real(form, lu) => {
                let mut out = real_solve_by_parts(lu, r, false);
                form.apply_t_adjoint_columns(&mut out);
                out
            }
        }
    }

    /// `V⁻ᴴ R` for an n × k `R` (`V⁻ᴴ = V_r⁻ᵀ T` in the real form).
    fn apply_adjoint(&self, r: &Mat<c64>) -> Mat<c64> {
        match self {
            Inverse::Complex(lu) => {
                let mut out = r.clone();
                lu.solve_adjoint_in_place(&mut out);
                out
            }
            Inverse::Real(form, lu) => {
                let mut t = r.clone();
                form.apply_t_columns(&mut t);
                real_solve_by_parts(lu, &t, true)
            }
        }
    }
}

/// `M⁻¹ R` (or `M⁻ᵀ R`) for a real `M` given by its LU and a complex
/// n × k `R`, solving its real and imaginary parts together.
fn real_solve_by_parts(lu: &PartialPivLu<f64>, r: &Mat<c64>, transpose: bool) -> Mat<c64> {
    let (n, k) = (r.nrows(), r.ncols());
    let mut parts = Mat::from_fn(n, 2 * k, |i, j| {
        if j < k {
            r[(i, j)].re
        } else {
            r[(i, j - k)].im
        }
    });
    if transpose {
        lu.solve_transpose_in_place(&mut parts);
    } else {
        lu.solve_in_place(&mut parts);
    }
    Mat::from_fn(n, k, |i, j| c64::new(parts[(i, j)], parts[(i, j + k)]))
}

/// The unit-column eigenvector matrix of a real `A` as a real matrix:
/// `V = V_r T`, where a real eigenvector is its own column of `V_r` and a
/// conjugate pair `v, v̄ = (a ± j b) / √2` has the columns `a, b`, so that
/// `T` is block diagonal with the unitary blocks `[[1, 1], [j, −j]] / √2`.
/// `V⁻¹ = Tᴴ V_r⁻¹` then needs the LU of a real matrix (a quarter of the
/// complex one's work), and `κ₂(V) = κ₂(V_r)`.
struct RealForm {
    vr: Mat<f64>,
    /// `true` at the first column of each conjugate pair.
    pair_start: Vec<bool>,
}

impl RealForm {
    /// The real form, if every real eigenvalue has a real eigenvector and
    /// every complex one is followed by its conjugate with the conjugate
    /// eigenvector (as faer returns them for a real matrix).
    fn of(lambda: &[c64], v: &Mat<c64>) -> Option<RealForm> {
        let n = lambda.len();
        let mut pair_start = vec![false; n];
        let mut k = 0;
        while k < n {
            let real_column = (0..n).all(|i| v[(i, k)].im == 0.0);
            if lambda[k].im == 0.0 && real_column {
                k += 1;
            } else if k + 1 < n
                && lambda[k + 1] == lambda[k].conj()
                && (0..n).all(|i| v[(i, k + 1)] == v[(i, k)].conj())
            {
                pair_start[k] = true;
                k += 2;
            } else {
                return None;
            }
        }
        let vr = Mat::from_fn(n, n, |i, j| {
            if pair_start[j] {
                SQRT_2 * v[(i, j)].re
            } else if j > 0 && pair_start[j - 1] {
                SQRT_2 * v[(i, j - 1)].im
            } else {
                v[(i, j)].re
            }
        });
        Some(RealForm { vr, pair_start })
    }

    /// `x ← Tᴴ x` (`x` indexed by mode).
    fn apply_t_adjoint(&self, x: &mut [c64]) {
        for k in (0..x.len()).filter(|&k| self.pair_start[k]) {
            let (y0, y1) = (x[k], x[k + 1]);
            let jy1 = c64::new(-y1.im, y1.re);
            x[k] = (y0 - jy1) * FRAC_1_SQRT_2;
            x[k + 1] = (y0 + jy1) * FRAC_1_SQRT_2;
        }
    }

    /// `x ← T x` (`x` indexed by mode).
    fn apply_t(&self, x: &mut [c64]) {
        for k in (0..x.len()).filter(|&k| self.pair_start[k]) {
            let (z0, z1) = (x[k], x[k + 1]);
            let d = z0 - z1;
            x[k] = (z0 + z1) * FRAC_1_SQRT_2;
            x[k + 1] = c64::new(-d.im, d.re) * FRAC_1_SQRT_2;
        }
    }

    /// `x ← Tᴴ x` for each column of `x` (n × k, rows indexed by mode).
    fn apply_t_adjoint_columns(&self, x: &mut Mat<c64>) {
        self.by_columns(x, Self::apply_t_adjoint);
    }

    /// `x ← T x` for each column of `x` (n × k, rows indexed by mode).
    fn apply_t_columns(&self, x: &mut Mat<c64>) {
        self.by_columns(x, Self::apply_t);
    }

    fn by_columns(&self, x: &mut Mat<c64>, f: fn(&Self, &mut [c64])) {
        let mut col = vec![c64::new(0.0, 0.0); x.nrows()];
        for j in 0..x.ncols() {
            for (i, c) in col.iter_mut().enumerate() {
                *c = x[(i, j)];
            }
            f(self, &mut col);
            for (i, c) in col.iter().enumerate() {
                x[(i, j)] = *c;
            }
        }
    }

    /// The 1-norm condition estimate of `V` (given, unit columns),
    /// `W B = V⁻¹ B` and the factors for more solves.
    fn condition_and_solve(self, v: &Mat<c64>, b: &Mat<f64>) -> (f64, Mat<c64>, Inverse) {
        let n = self.vr.nrows();
        let lu = self.vr.partial_piv_lu();
        // A complex right-hand side as its real and imaginary columns.
        let solve = |x: &mut Mat<c64>| {
            *x = real_solve_by_parts(&lu, x, false);
            self.apply_t_adjoint_columns(x);
        };
        // V⁻ᴴ = V_r⁻ᵀ T (V_r is real).
        let solve_adjoint = |z: &mut Mat<c64>| {
            self.apply_t_columns(z);
            *z = real_solve_by_parts(&lu, z, true);
        };
        let condition = norm1(v.as_ref()) * inverse_norm1_estimate_by(n, solve, solve_adjoint);
        let y = lu.solve(b);
        let mut wb = Mat::from_fn(n, b.ncols(), |i, j| c64::new(y[(i, j)], 0.0));
        self.apply_t_adjoint_columns(&mut wb);
        (condition, wb, Inverse::Real(self, lu))
    }
}

/// Why the modal form could not be built.
pub(crate) enum ModalFailure {
    /// 1-norm condition estimate of the column-normalised `V` above the limit.
    IllConditioned(f64),
}

impl ModalKernel {
    /// Builds the modal form from faer's eigendecomposition of `A`, refusing
    /// it when the 1-norm condition estimate of the eigenvector matrix (columns
    /// scaled to unit 2-norm) exceeds `condition_limit`. Returns the estimate.
    pub(crate) fn new(
        model: &StateSpace,
        eig: &Eigen<f64>,
        condition_limit: f64,
    ) -> Result<(Self, f64, ModalStates), ModalFailure> {
        let (n, m, p) = (model.n_states(), model.n_inputs(), model.n_outputs());
        let u = eig.U();
        // Unit columns: the condition number then measures how close to
        // parallel the eigenvectors are, not how they happen to be scaled.
        // (Each column's norm once: computing it per entry made this O(n³),
        // a second at n = 1000.)
        let norms: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|r| u[(r, j)].norm_sqr()).sum::<f64>().sqrt())
            .collect();
        let v = Mat::from_fn(n, n, |i, j| {
            if norms[j] > 0.0 {
                u[(i, j)] / norms[j]
            } else {
                u[(i, j)]
            }
        });
        let lambda: Vec<c64> = (0..n).map(|k| eig.S()[k]).collect();
        let (condition, wb, inverse) = match RealForm::of(&lambda, &v) {
            Some(real) => real.condition_and_solve(&v, model.b()),
            None => {
                let lu = v.partial_piv_lu();
                let condition = norm1(v.as_ref()) * inverse_norm1_estimate(&lu, n);
                let b = Mat::from_fn(n, m, |i, j| c64::new(model.b()[(i, j)], 0.0));
                let wb = lu.solve(&b);
                (condition, wb, Inverse::Complex(lu))
            }
        };
        if !(condition.is_finite() && condition <= condition_limit) {
            return Err(ModalFailure::IllConditioned(condition));
        }
        let c = Mat::from_fn(p, n, |i, j| c64::new(model.c()[(i, j)], 0.0));
        let cv = &c * &v;
        let residue = |k: usize, q: usize| cv[(q / m, k)] * wb[(k, q % m)];

        // Split into conjugate pairs (adjacent, exactly conjugate) and the rest.
        let (mut singles, mut pairs) = (Vec::new(), Vec::new());
        let mut k = 0;
        while k < n {
            if lambda[k].im != 0.0 && k + 1 < n && lambda[k + 1] == lambda[k].conj() {
                pairs.push(k);
                k += 2;
            } else {
                singles.push(k);
                k += 1;
            }
        }
        let pm = p * m;
        let by_mode = |modes: &[usize], f: &dyn Fn(usize, usize) -> f64| {
            modes
                .iter()
                .flat_map(|&k| (0..pm).map(move |q| f(k, q)))
                .collect::<Vec<f64>>()
        };
        let kernel = ModalKernel {
            pm,
            single_re: singles.iter().map(|&k| lambda[k].re).collect(),
            single_im: singles.iter().map(|&k| lambda[k].im).collect(),
            single_res_re: by_mode(&singles, &|k, q| residue(k, q).re),
            single_res_im: by_mode(&singles, &|k, q| residue(k, q).im),
            pair_re: pairs.iter().map(|&k| lambda[k].re).collect(),
            pair_im: pairs.iter().map(|&k| lambda[k].im).collect(),
            pair_alpha: by_mode(&pairs, &|k, q| 2.0 * residue(k, q).re),
            pair_beta: by_mode(&pairs, &|k, q| -2.0 * (residue(k, q) * lambda[k].conj()).re),
        };
        let all = [
            &kernel.single_res_re,
            &kernel.single_res_im,
            &kernel.pair_alpha,
            &kernel.pair_beta,
        ];
        if !all.iter().all(|x| x.iter().all(|v| v.is_finite())) {
            return Err(ModalFailure::IllConditioned(f64::INFINITY));
        }
        let states = ModalStates {
            v,
            wb,
            lambda,
            inverse,
        };
        Ok((kernel, condition, states))
    }

    /// `Σ_k R_k / (jω − λ_k)` at `omega` (rad/s), added to `out` (p × m,
    /// row-major). Returns `false` if `jω` is exactly a pole.
    pub(crate) fn eval_add(&self, omega: f64, out: &mut [c64], s: &mut ModalScratch) -> bool {
        let pm = self.pm;
        if pm == 0 {
            return true;
        }
        s.re.clear();
        s.re.resize(pm, 0.0);
        s.im.clear();
        s.im.resize(pm, 0.0);
        // Modes outer, entries inner: the p·m sums are independent, so the
        // inner loops vectorise without reordering any floating-point sum.
        let singles = self.single_re.iter().zip(&self.single_im);
        let residues = self
            .single_res_re
            .chunks_exact(pm)
            .zip(self.single_res_im.chunks_exact(pm));
        for ((&re, &im), (rr, ri)) in singles.zip(residues) {
            let (a, b) = (-re, omega - im);
            let den = a * a + b * b;
            if den == 0.0 {
                return false;
            }
            let inv = 1.0 / den;
            let (dr, di) = (a * inv, -b * inv);
            for (((gr, gi), &rr), &ri) in s.re.iter_mut().zip(s.im.iter_mut()).zip(rr).zip(ri) {
                *gr += rr * dr - ri * di;
                *gi += rr * di + ri * dr;
            }
        }
        let pairs = self.pair_re.iter().zip(&self.pair_im);
        let coefficients = self
            .pair_alpha
            .chunks_exact(pm)
            .zip(self.pair_beta.chunks_exact(pm));
        for ((&re, &im), (alpha, beta)) in pairs.zip(coefficients) {
            // (jω − λ)(jω − λ̄) = |λ|² − ω² − 2j ω Re λ, with |λ|² − ω² formed
            // as Re² + (Im − ω)(Im + ω) so that it stays accurate at resonance.
            let dr = re * re + (im - omega) * (im + omega);
            let di = -2.0 * re * omega;
            let den = dr * dr + di * di;
            if den == 0.0 {
                return false;
            }
            // q = 1 / ((jω − λ)(jω − λ̄)) and v = jω q.
            let inv = 1.0 / den;
            let (qr, qi) = (dr * inv, -di * inv);
            let (vr, vi) = (-omega * qi, omega * qr);
            for (((gr, gi), &a), &b) in s.re.iter_mut().zip(s.im.iter_mut()).zip(alpha).zip(beta) {
                *gr += b * qr + a * vr;
                *gi += b * qi + a * vi;
            }
        }
        for ((g, &re), &im) in out[..pm].iter_mut().zip(&s.re).zip(&s.im) {
            *g += c64::new(re, im);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_real_form_solves_and_conditions_as_the_complex_eigenvector_matrix() {
        // Reference: a second method, the complex LU of V itself. W B = V⁻¹ B
        // agrees to 1e-12 relative to ‖W B‖ (both are backward stable, κ(V)
        // is modest here), and the condition estimates, which estimate the
        // same ‖V‖₁ ‖V⁻¹‖₁ from different solves, agree within a factor 3
        // (Hager's estimator is a lower bound usually within 3).
        let n = 24;
        // Uniform pseudo-random entries in [−0.5, 0.5) (a 64-bit LCG), so
        // that the eigenvalues are distinct and the eigenbasis well posed.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a = Mat::from_fn(n, n, |_, _| uniform());
        let b = Mat::from_fn(n, 2, |i, j| ((i * 3 + j) as f64 * 0.9).cos());
        let eig = a.eigen().unwrap();
        let lambda: Vec<c64> = (0..n).map(|k| eig.S()[k]).collect();
        assert!(
            lambda.iter().any(|l| l.im != 0.0),
            "no conjugate pair to test"
        );
        let u = eig.U();
        let v = Mat::from_fn(n, n, |i, j| {
            let norm = (0..n).map(|r| u[(r, j)].norm_sqr()).sum::<f64>().sqrt();
            u[(i, j)] / norm
        });
        let real = RealForm::of(&lambda, &v).expect("faer returns a real form");
        let (condition, wb, _) = real.condition_and_solve(&v, &b);

        let lu = v.partial_piv_lu();
        let want_condition = norm1(v.as_ref()) * inverse_norm1_estimate(&lu, n);
        let bc = Mat::from_fn(n, 2, |i, j| c64::new(b[(i, j)], 0.0));
        let want = lu.solve(&bc);
        let err = (&wb - &want).norm_l2() / want.norm_l2();
        assert!(err <= 1e-12, "relative difference {err:e}");
        assert!(
            condition <= 3.0 * want_condition && want_condition <= 3.0 * condition,
            "{condition} against {want_condition}"
        );
    }
}
