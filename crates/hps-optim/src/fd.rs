//! Finite-difference derivatives of the caller's functions in scaled
//! variables.
//!
//! For variable `j` the step is `h = fd_step · scale_j` (caller's unit):
//! central differences `(f(x + h e_j) − f(x − h e_j)) / 2h` when both points
//! lie in the box; otherwise a one-sided difference into the box (first-order
//! accurate), with `h` cut to the room left when the box is narrower than
//! `h` on both sides. A fixed variable (`lo == hi`) has zero derivative.

use crate::Problem;

/// Scaled Jacobian of `[f_1…f_K, g_1…g_m]` and, where central differences
/// were used, the scaled diagonal curvature `∂²/∂z_j²`.
#[derive(Debug, Clone)]
pub(crate) struct Derivatives {
    /// `(K + m) × n`: `∂(function)/∂z_j = scale_j ∂/∂x_j`.
    pub jac: Vec<Vec<f64>>,
    /// `(K + m) × n`; `None` where a one-sided difference was used.
    pub curvature: Vec<Vec<Option<f64>>>,
}

/// Derivatives at `x` (in the box) whose values are `values`; `None` if a
/// neighbour evaluates to a non-finite value. Counts evaluations in `evals`.
pub(crate) fn derivatives(
    problem: &Problem<'_>,
    x: &[f64],
    values: &[f64],
    fd_step: f64,
    evals: &mut usize,
) -> Option<Derivatives> {
    let bounds = problem.bounds();
    let (lo, hi, scale) = (bounds.lo(), bounds.hi(), bounds.scale());
    let n = x.len();
    let nf = values.len();
    let mut jac = vec![vec![0.0; n]; nf];
    let mut curvature = vec![vec![None; n]; nf];
    let mut xp = x.to_vec();
    for j in 0..n {
        let h = fd_step * scale[j];
        let room_hi = hi[j] - x[j];
        let room_lo = x[j] - lo[j];
        let mut at = |v: f64, evals: &mut usize| {
            xp[j] = v;
            *evals += 1;
            let out = problem.evaluate(&xp);
            xp[j] = x[j];
            out
        };
        if room_hi >= h && room_lo >= h {
            let fp = at(x[j] + h, evals)?;
            let fm = at(x[j] - h, evals)?;
            // Differences in the actual abscissae absorb round-off in x ± h.
            let span = ((x[j] + h) - (x[j] - h)) / scale[j];
            let hz = span / 2.0;
            for f in 0..nf {
                jac[f][j] = (fp[f] - fm[f]) / span;
                curvature[f][j] = Some((fp[f] - 2.0 * values[f] + fm[f]) / (hz * hz));
            }
        } else {
            let forward = room_hi >= room_lo;
            let step = h.min(if forward { room_hi } else { room_lo });
            if step <= 0.0 {
                continue;
            }
            let xs = if forward { x[j] + step } else { x[j] - step };
            let fs = at(xs, evals)?;
            let dz = (xs - x[j]) / scale[j];
            for f in 0..nf {
                jac[f][j] = (fs[f] - values[f]) / dz;
            }
        }
    }
    Some(Derivatives { jac, curvature })
}
