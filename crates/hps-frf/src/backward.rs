//! The a-posteriori check of a fast method: its states `X ≈ (jωI − A)⁻¹ B`
//! at a check frequency, put back into the original `A` and `B`.
//!
//! The normwise backward error of one column (Rigal and Gaches 1967; what
//! LAPACK's refinement reports, in the ∞-norm),
//!
//! ```text
//! η_j = ‖b_j − (jωI − A) x_j‖∞ / (‖jωI − A‖∞ ‖x_j‖∞ + ‖b_j‖∞),
//! ```
//!
//! is the smallest relative perturbation of `jωI − A` and `b_j` for which
//! `x_j` is the exact solution. A backward-stable solve (the dense LU, the
//! Hessenberg LU) has `η` of a few rounding units; the modal sum has about
//! `κ(V) ε`, and much more where the eigenbasis is nearly defective.
//!
//! A small `η` does not make `C X` accurate where `G` is much smaller than
//! `‖C‖‖X‖` (a cancellation, e.g. a connected tandem's zero DC gain): there
//! the forward error matters, and it is estimated as LAPACK's refinement
//! does, by the correction `δ = M⁻¹ r` that the method itself computes from
//! the residual `r` (first order in the error, so the method's own
//! inaccuracy does not spoil it), against `κ₁(jωI − A) ε`, what any
//! backward-stable solve leaves (`κ₁` by Hager's estimator with the
//! method's own solves). Each check costs O(n²·m) (products with `A` and a
//! few of the method's solves), where a dense reference solve costs O(n³).

use faer::{c64, Mat};

use crate::dense::real_times;

/// `A` and `B` of a model with the parts of `‖jωI − A‖∞` that do not depend on ω.
pub(crate) struct BackwardCheck<'a> {
    a: &'a Mat<f64>,
    b: &'a Mat<f64>,
    /// `Σ_{j≠i} |a_ij|` per row.
    off_diagonal: Vec<f64>,
    /// `Σ_{i≠j} |a_ij|` per column.
    off_diagonal_columns: Vec<f64>,
    /// `‖b_j‖∞` per column.
    b_norm: Vec<f64>,
}

impl<'a> BackwardCheck<'a> {
    pub(crate) fn new(a: &'a Mat<f64>, b: &'a Mat<f64>) -> Self {
        let n = a.nrows();
        // Σ |a_ij| over the off-diagonal entries of row (or column) k.
        let off = |k: usize, entry: &dyn Fn(usize) -> f64| -> f64 {
            (0..n).filter(|&l| l != k).map(entry).sum()
        };
        let off_diagonal = (0..n).map(|i| off(i, &|j| a[(i, j)].abs())).collect();
        let off_diagonal_columns = (0..n).map(|j| off(j, &|i| a[(i, j)].abs())).collect();
        let b_norm = (0..b.ncols())
            .map(|j| (0..n).map(|i| b[(i, j)].abs()).fold(0.0, f64::max))
            .collect();
        BackwardCheck {
            a,
            b,
            off_diagonal,
            off_diagonal_columns,
            b_norm,
        }
    }

    /// `‖jωI − A‖₁`.
    pub(crate) fn matrix_norm1(&self, omega: f64) -> f64 {
        self.off_diagonal_columns
            .iter()
            .enumerate()
            .map(|(j, off)| off + self.a[(j, j)].hypot(omega))
            .fold(0.0, f64::max)
    }

    /// `‖jωI − A‖∞`.
    fn matrix_norm(&self, omega: f64) -> f64 {
        self.off_diagonal
            .iter()
            .enumerate()
            .map(|(i, off)| off + self.a[(i, i)].hypot(omega))
            .fold(0.0, f64::max)
    }

    /// The residual `r = b − (jωI − A) x` (n × m) and the largest `η_j`
    /// (infinite if anything is not finite).
    pub(crate) fn residual(&self, omega: f64, x: &Mat<c64>) -> (Mat<c64>, f64) {
        let (n, m) = (x.nrows(), x.ncols());
        let ax = real_times(self.a.as_ref(), x);
        // r = b − (jωI − A) x = (b + ω Im x + A Re x) + j (A Im x − ω Re x).
        let r = Mat::from_fn(n, m, |i, j| {
            c64::new(
                self.b[(i, j)] + omega * x[(i, j)].im + ax[(i, j)].re,
                ax[(i, j)].im - omega * x[(i, j)].re,
            )
        });
        let m_norm = self.matrix_norm(omega);
        let mut eta = 0.0_f64;
        for j in 0..m {
            let (mut r_norm, mut x_norm) = (0.0_f64, 0.0_f64);
            for i in 0..n {
                r_norm = r_norm.max(r[(i, j)].norm());
                x_norm = x_norm.max(x[(i, j)].norm());
            }
            let denominator = m_norm * x_norm + self.b_norm[j];
            let eta_j = if !(r_norm.is_finite() && denominator.is_finite()) {
                f64::INFINITY
            } else if denominator > 0.0 {
                r_norm / denominator
            } else if r_norm == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            // Not f64::max, which would drop a NaN.
            if eta_j.is_nan() || eta_j > eta {
                eta = eta_j;
            }
        }
        (r, eta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;

    fn example(n: usize) -> (Mat<f64>, Mat<f64>) {
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 13 + j * 7) as f64 * 0.31).sin() - if i == j { 3.0 } else { 0.0 }
        });
        let b = Mat::from_fn(n, 2, |i, j| ((i + 3 * j) as f64 * 0.7).cos());
        (a, b)
    }

    #[test]
    fn a_backward_stable_solve_has_a_backward_error_of_rounding_size() {
        // Reference: LU with partial pivoting is backward stable, η of order
        // n ε (Higham, Accuracy and Stability, Thm. 9.4 with a modest
        // growth factor): below 1e-14 for n = 30.
        let (a, b) = example(30);
        let omega = 2.5;
        let m = Mat::from_fn(30, 30, |i, j| {
            c64::new(-a[(i, j)], if i == j { omega } else { 0.0 })
        });
        let bc = Mat::from_fn(30, 2, |i, j| c64::new(b[(i, j)], 0.0));
        let x = m.partial_piv_lu().solve(&bc);
        let eta = BackwardCheck::new(&a, &b).residual(omega, &x).1;
        assert!(eta < 1e-14, "η = {eta:e}");
    }

    #[test]
    fn a_perturbed_solution_has_the_backward_error_of_its_closed_form() {
        // Reference: closed form. For x = 0, r = b, so η = ‖b‖∞ / ‖b‖∞ = 1
        // exactly; for M = 2I (A = −2I, ω = 0), b = e_1 and x = (1 + δ) e_1 / 2,
        // r = −δ e_1 and η = δ / (‖M‖ ‖x‖ + ‖b‖) = δ / (2 + δ), to 1e-14 relative.
        let (a, b) = example(6);
        let check = BackwardCheck::new(&a, &b);
        assert_eq!(check.residual(1.0, &Mat::zeros(6, 2)).1, 1.0);

        let a = Mat::from_fn(3, 3, |i, j| if i == j { -2.0 } else { 0.0 });
        let b = Mat::from_fn(3, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let omega = 0.0;
        // A power of two, so that x, M x and r are exact in floating point.
        let delta = 2f64.powi(-20);
        let x = Mat::from_fn(3, 1, |i, _| {
            c64::new(if i == 0 { (1.0 + delta) * 0.5 } else { 0.0 }, 0.0)
        });
        let eta = BackwardCheck::new(&a, &b).residual(omega, &x).1;
        let want = delta / (2.0 + delta);
        assert!(
            (eta - want).abs() <= 1e-14 * want,
            "η = {eta:e}, want {want:e}"
        );
    }
}
