//! What the targets determine: the covariance of the fitted (scaled)
//! variables from the Jacobian at the solution, their correlations, and the
//! singular value decomposition of the Jacobian, whose weak directions name
//! the parameter combinations the targets cannot fix.
//!
//! The residuals are normalised by each target's standard deviation, so the
//! covariance is `(JᵀJ)⁻¹ = V S⁻² Vᵀ` (Gauss–Newton, linearised at the
//! solution). The reduced χ², `‖r‖² / (m − p)`, says whether the residuals
//! are as large as the stated standard deviations imply; it is reported,
//! not folded into the errors.

use serde::Serialize;

use crate::lsq::Jacobian;

/// Identifiability thresholds. Defaults in brackets.
#[derive(Clone, Debug)]
pub struct IdentifiabilitySettings {
    /// A singular direction is *not determined* when its 1σ, `1 / s_k`,
    /// exceeds this many scaled units [0.5: a factor e^0.5 = 1.65 for a
    /// logarithmic variable].
    pub max_direction_sigma: f64,
    /// … or when `s_k / s_1` is below this (numerically null, whatever the
    /// standard deviations) [1e-6].
    pub min_relative_singular_value: f64,
    /// Components of a weak direction below this are left out of its
    /// description [0.05].
    pub min_component: f64,
}

impl Default for IdentifiabilitySettings {
    fn default() -> Self {
        IdentifiabilitySettings {
            max_direction_sigma: 0.5,
            min_relative_singular_value: 1e-6,
            min_component: 0.05,
        }
    }
}

/// A singular direction the targets do not determine.
#[derive(Clone, Debug, Serialize)]
pub struct WeakDirection {
    /// Index among the singular values (descending).
    pub index: usize,
    pub singular_value: f64,
    /// 1σ along the direction, scaled units (`1 / s_k`; infinite if `s_k = 0`).
    pub sigma: f64,
    /// The unit direction in scaled variables (one entry per variable).
    pub direction: Vec<f64>,
}

/// The uncertainty of a fit.
#[derive(Clone, Debug, Serialize)]
pub struct Uncertainty {
    /// Singular values of the Jacobian of the normalised residuals with
    /// respect to the scaled variables, descending.
    pub singular_values: Vec<f64>,
    /// Right singular vectors, `directions[k][j]` = component `j` of direction `k`.
    pub directions: Vec<Vec<f64>>,
    /// Covariance of the scaled variables (entries may be huge for a
    /// direction the targets do not fix).
    pub covariance: Vec<Vec<f64>>,
    /// Standard errors of the scaled variables (square roots of the diagonal).
    pub std_errors: Vec<f64>,
    /// Correlation matrix.
    pub correlations: Vec<Vec<f64>>,
    /// `‖r‖² / (m − p)` (NaN if m ≤ p).
    pub reduced_chi2: f64,
    pub weak: Vec<WeakDirection>,
    /// Per variable: true if it has a component of at least
    /// `min_component` in a weak direction (its standard error means little).
    pub undetermined: Vec<bool>,
}

/// The uncertainty from the Jacobian `j` at the solution and the cost `‖r‖²`.
pub fn analyse(j: &Jacobian, cost: f64, s: &IdentifiabilitySettings) -> Uncertainty {
    let (m, p) = (j.rows, j.cols);
    let mat = faer::Mat::<f64>::from_fn(m, p, |i, k| j.get(i, k));
    let (sv, v) = match mat.thin_svd() {
        Ok(svd) => {
            let sv: Vec<f64> = (0..p.min(m)).map(|k| svd.S()[k]).collect();
            let v: Vec<Vec<f64>> = (0..p.min(m))
                .map(|k| (0..p).map(|r| svd.V()[(r, k)]).collect())
                .collect();
            (sv, v)
        }
        Err(_) => (vec![0.0; p.min(m)], vec![vec![f64::NAN; p]; p.min(m)]),
    };
    // A Jacobian with fewer rows than columns has p − m null directions
    // the thin SVD does not return; with m ≥ p (every real fit) it does.
    let s1 = sv.first().copied().unwrap_or(0.0);
    let mut covariance = vec![vec![0.0; p]; p];
    for (k, vk) in v.iter().enumerate() {
        let w = if sv[k] > 0.0 {
            1.0 / (sv[k] * sv[k])
        } else {
            f64::INFINITY
        };
        for a in 0..p {
            for b in 0..p {
                let t = vk[a] * vk[b];
                if t != 0.0 {
                    covariance[a][b] += w * t;
                }
            }
        }
    }
    let std_errors: Vec<f64> = (0..p).map(|a| covariance[a][a].sqrt()).collect();
    let correlations = (0..p)
        .map(|a| {
            (0..p)
                .map(|b| covariance[a][b] / (std_errors[a] * std_errors[b]))
                .collect()
        })
        .collect();
    let mut weak = Vec::new();
    let mut undetermined = vec![m < p; p];
    for (k, vk) in v.iter().enumerate() {
        let sigma = if sv[k] > 0.0 {
            1.0 / sv[k]
        } else {
            f64::INFINITY
        };
        if sigma > s.max_direction_sigma || sv[k] < s.min_relative_singular_value * s1 {
            for (a, c) in vk.iter().enumerate() {
                if c.abs() >= s.min_component {
                    undetermined[a] = true;
                }
            }
            weak.push(WeakDirection {
                index: k,
                singular_value: sv[k],
                sigma,
                direction: vk.clone(),
            });
        }
    }
    Uncertainty {
        singular_values: sv,
        directions: v,
        covariance,
        std_errors,
        correlations,
        reduced_chi2: if m > p {
            cost / (m - p) as f64
        } else {
            f64::NAN
        },
        weak,
        undetermined,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jac(rows: &[&[f64]]) -> Jacobian {
        Jacobian {
            rows: rows.len(),
            cols: rows[0].len(),
            data: rows.iter().flat_map(|r| r.iter().copied()).collect(),
            column_rel_error: vec![0.0; rows[0].len()],
        }
    }

    /// Diagonal J = diag(2, 4) on three rows: covariance diag(1/4, 1/16),
    /// no correlation, nothing weak (closed form).
    #[test]
    fn diagonal_jacobian_gives_the_inverse_squares() {
        let u = analyse(
            &jac(&[&[2.0, 0.0], &[0.0, 4.0], &[0.0, 0.0]]),
            3.0,
            &Default::default(),
        );
        assert!((u.std_errors[0] - 0.5).abs() < 1e-12 && (u.std_errors[1] - 0.25).abs() < 1e-12);
        assert!(u.correlations[0][1].abs() < 1e-12);
        assert!(u.weak.is_empty());
        assert!((u.reduced_chi2 - 3.0).abs() < 1e-12);
    }

    /// Two columns that are equal (the residuals depend on u0 + u1 only, as
    /// for two logarithmic parameters entering as a product): one singular
    /// value is zero, its direction is (1, −1)/√2 and both variables are
    /// flagged (closed form).
    #[test]
    fn equal_columns_are_a_weak_direction() {
        let u = analyse(
            &jac(&[&[1.0, 1.0, 0.0], &[2.0, 2.0, 0.0], &[0.0, 0.0, 3.0]]),
            0.0,
            &Default::default(),
        );
        assert_eq!(u.weak.len(), 1);
        let d = &u.weak[0].direction;
        assert!((d[0].abs() - 0.5f64.sqrt()).abs() < 1e-12 && (d[0] + d[1]).abs() < 1e-12);
        assert!(d[2].abs() < 1e-12);
        assert_eq!(u.undetermined, vec![true, true, false]);
    }
}
