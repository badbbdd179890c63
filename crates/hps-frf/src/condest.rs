//! A cheap estimate of `‖M⁻¹‖₁` from an LU factorisation (Hager 1984, Higham
//! 1988, as in LAPACK's `zlacn2`): a few O(n²) solves instead of an O(n³) inverse.

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{c64, Mat};

/// Largest column sum of absolute values, `‖M‖₁`.
pub(crate) fn norm1(m: faer::MatRef<'_, c64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Largest column sum of absolute values of a real matrix, `‖M‖₁`.
pub(crate) fn norm1_real(m: &Mat<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| (0..m.nrows()).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// A lower bound of `‖M⁻¹‖₁`, usually within a factor of 3, from the LU
/// factors of the `n × n` matrix `M`. Non-finite if `M` is singular.
pub(crate) fn inverse_norm1_estimate(lu: &PartialPivLu<c64>, n: usize) -> f64 {
    inverse_norm1_estimate_by(
        n,
        |x: &mut Mat<c64>| lu.solve_in_place(x),
        |z: &mut Mat<c64>| lu.solve_adjoint_in_place(z),
    )
}

/// [`inverse_norm1_estimate`] for an `M` given by its solves: `solve`
/// overwrites an n × 1 `x` with `M⁻¹ x`, `solve_adjoint` with `M⁻ᴴ x`.
pub(crate) fn inverse_norm1_estimate_by(
    n: usize,
    solve: impl Fn(&mut Mat<c64>),
    solve_adjoint: impl Fn(&mut Mat<c64>),
) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let col_norm1 = |x: &Mat<c64>| (0..n).map(|i| x[(i, 0)].norm()).sum::<f64>();
    let sign = |x: &Mat<c64>| {
        Mat::from_fn(n, 1, |i, _| {
            let a = x[(i, 0)].norm();
            if a > 0.0 {
                x[(i, 0)] / a
            } else {
                c64::new(1.0, 0.0)
            }
        })
    };
    let argmax = |z: &Mat<c64>| {
        (0..n)
            .max_by(|&a, &b| z[(a, 0)].norm().total_cmp(&z[(b, 0)].norm()))
            .unwrap_or(0)
    };

    let mut x = Mat::from_fn(n, 1, |_, _| c64::new(1.0 / n as f64, 0.0));
    solve(&mut x);
    let mut est = col_norm1(&x);
    if n > 1 && est.is_finite() {
        let mut z = sign(&x);
        solve_adjoint(&mut z);
        let mut j = argmax(&z);
        for _ in 0..4 {
            let mut x = Mat::from_fn(n, 1, |i, _| c64::new(if i == j { 1.0 } else { 0.0 }, 0.0));
            solve(&mut x);
            let new = col_norm1(&x);
            if new.is_nan() || new <= est {
                est = est.max(new);
                break;
            }
            est = new;
            let mut z = sign(&x);
            solve_adjoint(&mut z);
            let j_new = argmax(&z);
            if z[(j_new, 0)].norm() <= z[(j, 0)].norm() {
                break;
            }
            j = j_new;
        }
        // Higham's extra test vector guards against the rare matrices that
        // fool the power-method-like iteration above.
        let mut x = Mat::from_fn(n, 1, |i, _| {
            let s = if i % 2 == 0 { 1.0 } else { -1.0 };
            c64::new(s * (1.0 + i as f64 / (n - 1) as f64), 0.0)
        });
        solve(&mut x);
        est = est.max(2.0 * col_norm1(&x) / (3.0 * n as f64));
    }
    if est.is_finite() {
        est
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;

    #[test]
    fn estimate_brackets_the_exact_inverse_norm() {
        // Reference: ‖M⁻¹‖₁ of an explicit inverse; the estimator is a lower
        // bound that is rarely off by more than a factor of 3.
        let n = 40;
        let m = Mat::from_fn(n, n, |i, j| {
            let t = (i * 31 + j * 17) as f64;
            c64::new(
                (t * 0.37).sin() + if i == j { 0.5 } else { 0.0 },
                (t * 0.11).cos() * 0.3,
            )
        });
        let lu = m.partial_piv_lu();
        let exact = norm1(lu.inverse().as_ref());
        let est = inverse_norm1_estimate(&lu, n);
        assert!(
            est <= exact * (1.0 + 1e-10) && est >= exact / 3.0,
            "estimate {est}, exact {exact}"
        );
    }
}
