//! The fast method: the eigendecomposition `A = V Λ V⁻¹` turns the response
//! into a sum of modal terms, `G(jω) = Σ_k R_k / (jω − λ_k)` with residues
//! `R_k = (C v_k)(w_kᵀ B)`, so each frequency costs O(n·p·m). Only safe when
//! `V` is well conditioned, which the caller checks.
//!
//! A conjugate pair `λ, λ̄` (faer returns them next to each other, with
//! conjugate eigenvectors) is summed as one real second-order term,
//! `(α s + β) / ((s − λ)(s − λ̄))` with `α = 2 Re R`, `β = −2 Re(R λ̄)`, which
//! halves the work.

use faer::linalg::solvers::{Eigen, Solve};
use faer::{c64, Mat};
use hps_lti::StateSpace;

use crate::condest::{inverse_norm1_estimate, norm1};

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
    ) -> Result<(Self, f64), ModalFailure> {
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
        let lu = v.partial_piv_lu();
        let condition = norm1(v.as_ref()) * inverse_norm1_estimate(&lu, n);
        if !(condition.is_finite() && condition <= condition_limit) {
            return Err(ModalFailure::IllConditioned(condition));
        }
        let b = Mat::from_fn(n, m, |i, j| c64::new(model.b()[(i, j)], 0.0));
        let c = Mat::from_fn(p, n, |i, j| c64::new(model.c()[(i, j)], 0.0));
        let wb = lu.solve(&b);
        let cv = &c * &v;
        let residue = |k: usize, q: usize| cv[(q / m, k)] * wb[(k, q % m)];
        let lambda: Vec<c64> = (0..n).map(|k| eig.S()[k]).collect();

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
        Ok((kernel, condition))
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
