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
//! `κ(V) ε`, and much more where the eigenbasis is nearly defective. The
//! check costs O(n²·m) per frequency (two real products with `A`), where a
//! dense reference solve costs O(n³).

use faer::{c64, Mat};

/// `A` and `B` of a model with the parts of `‖jωI − A‖∞` that do not depend on ω.
pub(crate) struct BackwardCheck<'a> {
    a: &'a Mat<f64>,
    b: &'a Mat<f64>,
    /// `Σ_{j≠i} |a_ij|` per row.
    off_diagonal: Vec<f64>,
    /// `‖b_j‖∞` per column.
    b_norm: Vec<f64>,
}

impl<'a> BackwardCheck<'a> {
    pub(crate) fn new(a: &'a Mat<f64>, b: &'a Mat<f64>) -> Self {
        let n = a.nrows();
        let off_diagonal = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| j != i)
                    .map(|j| a[(i, j)].abs())
                    .sum::<f64>()
            })
            .collect();
        let b_norm = (0..b.ncols())
            .map(|j| (0..n).map(|i| b[(i, j)].abs()).fold(0.0, f64::max))
            .collect();
        BackwardCheck {
            a,
            b,
            off_diagonal,
            b_norm,
        }
    }

    /// `‖jωI − A‖∞`.
    fn matrix_norm(&self, omega: f64) -> f64 {
        self.off_diagonal
            .iter()
            .enumerate()
            .map(|(i, off)| off + self.a[(i, i)].hypot(omega))
            .fold(0.0, f64::max)
    }

    /// The largest `η_j` over the columns of `x` (n × m); NaN or infinite if
    /// `x` is not finite.
    pub(crate) fn backward_error(&self, omega: f64, x: &Mat<c64>) -> f64 {
        let (n, m) = (x.nrows(), x.ncols());
        let xr = Mat::from_fn(n, m, |i, j| x[(i, j)].re);
        let xi = Mat::from_fn(n, m, |i, j| x[(i, j)].im);
        let (axr, axi) = (self.a * &xr, self.a * &xi);
        let m_norm = self.matrix_norm(omega);
        (0..m)
            .map(|j| {
                // r = b − (jωI − A) x = (b + ω Im x + A Re x) + j (A Im x − ω Re x).
                let mut r_norm = 0.0_f64;
                let mut x_norm = 0.0_f64;
                for i in 0..n {
                    let re = self.b[(i, j)] + omega * xi[(i, j)] + axr[(i, j)];
                    let im = axi[(i, j)] - omega * xr[(i, j)];
                    r_norm = r_norm.max(re.hypot(im));
                    x_norm = x_norm.max(x[(i, j)].norm());
                    if !(re.is_finite() && im.is_finite()) {
                        return f64::INFINITY;
                    }
                }
                let denominator = m_norm * x_norm + self.b_norm[j];
                if denominator > 0.0 {
                    r_norm / denominator
                } else if r_norm == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max)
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
        let eta = BackwardCheck::new(&a, &b).backward_error(omega, &x);
        assert!(eta < 1e-14, "η = {eta:e}");
    }

    #[test]
    fn a_perturbed_solution_has_the_backward_error_of_its_closed_form() {
        // Reference: closed form. For x = 0, r = b, so η = ‖b‖∞ / ‖b‖∞ = 1
        // exactly; for M = 2I (A = −2I, ω = 0), b = e_1 and x = (1 + δ) e_1 / 2,
        // r = −δ e_1 and η = δ / (‖M‖ ‖x‖ + ‖b‖) = δ / (2 + δ), to 1e-14 relative.
        let (a, b) = example(6);
        let check = BackwardCheck::new(&a, &b);
        assert_eq!(check.backward_error(1.0, &Mat::zeros(6, 2)), 1.0);

        let a = Mat::from_fn(3, 3, |i, j| if i == j { -2.0 } else { 0.0 });
        let b = Mat::from_fn(3, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let omega = 0.0;
        // A power of two, so that x, M x and r are exact in floating point.
        let delta = 2f64.powi(-20);
        let x = Mat::from_fn(3, 1, |i, _| {
            c64::new(if i == 0 { (1.0 + delta) * 0.5 } else { 0.0 }, 0.0)
        });
        let eta = BackwardCheck::new(&a, &b).backward_error(omega, &x);
        let want = delta / (2.0 + delta);
        assert!(
            (eta - want).abs() <= 1e-14 * want,
            "η = {eta:e}, want {want:e}"
        );
    }
}
