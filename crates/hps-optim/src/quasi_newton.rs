//! Damped BFGS (Powell 1978) on the Lagrangian Hessian in scaled variables,
//! kept symmetric positive definite.

use crate::subproblem::{dot, quad_form};

/// `B·s` for a dense symmetric `B`.
fn mat_vec(b: &[Vec<f64>], s: &[f64]) -> Vec<f64> {
    b.iter().map(|row| dot(row, s)).collect()
}

/// True if `B` is symmetric positive definite (Cholesky succeeds).
pub(crate) fn is_positive_definite(b: &[Vec<f64>]) -> bool {
    let n = b.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = b[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if !(s > 0.0 && s.is_finite()) {
                    return false;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    true
}

/// Powell-damped BFGS update of `B` with step `s` and gradient change `y`
/// (scaled variables). With `θ = 1` if `sᵀy ≥ 0.2 sᵀBs`, else
/// `θ = 0.8 sᵀBs / (sᵀBs − sᵀy)`, and `r = θ y + (1 − θ) B s`:
/// `B ← B − B s sᵀ B / sᵀBs + r rᵀ / sᵀr`, where `sᵀr ≥ 0.2 sᵀBs > 0` keeps
/// `B` positive definite. Returns false (leaving `B` as it was) when the step
/// is degenerate or round-off would break definiteness.
pub(crate) fn damped_bfgs_update(b: &mut [Vec<f64>], s: &[f64], y: &[f64]) -> bool {
    let n = s.len();
    let bs = mat_vec(b, s);
    let sbs = quad_form(b, s);
    let sy = dot(s, y);
    if !(sbs > 0.0 && sbs.is_finite() && sy.is_finite()) {
        return false;
    }
    let theta = if sy >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sy)
    };
    let r: Vec<f64> = (0..n)
        .map(|i| theta * y[i] + (1.0 - theta) * bs[i])
        .collect();
    let sr = dot(s, &r);
    if sr.is_nan() || sr <= 0.0 {
        return false;
    }
    let mut next = b.to_vec();
    for i in 0..n {
        for j in 0..n {
            next[i][j] += r[i] * r[j] / sr - bs[i] * bs[j] / sbs;
        }
    }
    for i in 0..n {
        for j in 0..i {
            let avg = 0.5 * (next[i][j] + next[j][i]);
            next[i][j] = avg;
            next[j][i] = avg;
        }
    }
    if !is_positive_definite(&next) {
        return false;
    }
    b.clone_from_slice(&next);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Negative curvature sᵀy = −1 < 0.2 sᵀBs = 0.2 with B = I, s = e1,
    /// y = −e1: by hand θ = 0.8/(1 + 1) = 0.4, r = 0.2 e1, sᵀr = 0.2, so
    /// B11 ← 1 − 1 + 0.04/0.2 = 0.2 and the rest of I is unchanged.
    #[test]
    fn powell_damping_keeps_positive_definite() {
        let mut b = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        assert!(damped_bfgs_update(&mut b, &[1.0, 0.0], &[-1.0, 0.0]));
        assert!((b[0][0] - 0.2).abs() < 1e-15);
        assert_eq!((b[0][1], b[1][0], b[1][1]), (0.0, 0.0, 1.0));
        assert!(is_positive_definite(&b));
    }

    /// Without damping (sᵀy ≥ 0.2 sᵀBs) BFGS meets the secant condition
    /// B⁺ s = y exactly (a property of the update).
    #[test]
    fn undamped_update_meets_secant_condition() {
        let mut b = vec![vec![2.0, 0.5], vec![0.5, 1.0]];
        let (s, y) = ([0.3, -0.7], [0.9, -0.2]);
        assert!(damped_bfgs_update(&mut b, &s, &y));
        for i in 0..2 {
            assert!((dot(&b[i], &s) - y[i]).abs() < 1e-14);
        }
    }
}
