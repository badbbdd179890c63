//! Globally adaptive Gauss–Kronrod (G7–K15) quadrature of several channels at
//! once, built for the sharp resonance peaks of spectral integrands.
//!
//! The interval `[lo, hi]` is first cut at `initial_intervals` equal pieces and
//! at the caller's hints (e.g. the natural frequencies of lightly damped
//! modes); then the piece with the largest scaled error estimate is bisected
//! until every channel meets its tolerance or the evaluation budget is spent.
//! The per-piece error estimate is QUADPACK's `qk15` one (Piessens et al.
//! 1983): `resasc · min(1, (200 |K15 − G7| / resasc)^1.5)`, floored at
//! `50 ε · ∫|f|`.

use crate::MetricsError;

/// Settings of the adaptive quadrature.
#[derive(Debug, Clone, PartialEq)]
pub struct QuadConfig {
    /// Relative tolerance per channel: channel `c` has converged when its
    /// summed error estimate is at most `max(abs_tol, rel_tol · |I_c|)`.
    /// Dimensionless; default `1e-8`. Values below about `1e-13` cannot be met
    /// (round-off floor) and end with `converged = false`.
    pub rel_tol: f64,
    /// Absolute tolerance per channel, in each channel's own unit (the unit of
    /// the integrand times the unit of the abscissa). Default 0 (rely on
    /// `rel_tol`; channels of very different magnitude are then each resolved
    /// to the same relative accuracy).
    pub abs_tol: f64,
    /// Budget of integrand evaluations (each fills all channels at one
    /// abscissa). Default 200 000. The initial pass over the starting pieces
    /// (15 evaluations each) always runs; bisection stops when the next one
    /// would exceed the budget.
    pub max_evals: usize,
    /// Number of equal pieces the interval is cut into before adaptation (the
    /// hints add further cuts). Default 8; at least 1.
    pub initial_intervals: usize,
}

impl Default for QuadConfig {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            abs_tol: 0.0,
            max_evals: 200_000,
            initial_intervals: 8,
        }
    }
}

impl QuadConfig {
    fn validate(&self) -> Result<(), MetricsError> {
        if !(self.rel_tol.is_finite() && self.rel_tol >= 0.0 && self.rel_tol < 1.0) {
            return Err(MetricsError::InvalidQuadConfig {
                name: "rel_tol",
                value: self.rel_tol,
            });
        }
        if !(self.abs_tol.is_finite() && self.abs_tol >= 0.0) {
            return Err(MetricsError::InvalidQuadConfig {
                name: "abs_tol",
                value: self.abs_tol,
            });
        }
        if self.rel_tol == 0.0 && self.abs_tol == 0.0 {
            return Err(MetricsError::InvalidQuadConfig {
                name: "rel_tol (with abs_tol = 0)",
                value: 0.0,
            });
        }
        if self.initial_intervals == 0 {
            return Err(MetricsError::InvalidQuadConfig {
                name: "initial_intervals",
                value: 0.0,
            });
        }
        if self.max_evals == 0 {
            return Err(MetricsError::InvalidQuadConfig {
                name: "max_evals",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// How an adaptive integration ended. Running out of budget is an outcome,
/// not an error: the estimates are still returned with their error bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QuadStatus {
    /// All channels met their tolerance.
    pub converged: bool,
    /// Number of integrand evaluations used.
    pub n_evals: usize,
    /// Number of pieces in the final subdivision.
    pub n_intervals: usize,
}

/// Result of [`integrate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrature {
    /// Integral estimate per channel (integrand unit × abscissa unit).
    pub values: Vec<f64>,
    /// Error estimate per channel (same unit as `values`).
    pub abs_errors: Vec<f64>,
    /// How the run ended.
    pub status: QuadStatus,
}

/// Kronrod abscissae on [-1, 1] (non-negative half, descending); the odd
/// indices 1, 3, 5, 7 are the 7-point Gauss abscissae. From QUADPACK `qk15`.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights matching `XGK`.
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights for `XGK[1], XGK[3], XGK[5], XGK[7]`.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// One piece of the subdivision with its per-channel estimates.
struct Piece {
    a: f64,
    b: f64,
    value: Vec<f64>,
    error: Vec<f64>,
}

/// Scratch space for one K15 rule application.
struct Rule {
    /// Integrand values: `f[node * n_channels + c]`; node 0 is the centre,
    /// nodes `2j+1`, `2j+2` are `centre ∓ h XGK[j]`.
    f: Vec<f64>,
    buf: Vec<f64>,
    n_channels: usize,
}

impl Rule {
    fn apply<F>(&mut self, a: f64, b: f64, integrand: &mut F) -> Result<Piece, MetricsError>
    where
        F: FnMut(f64, &mut [f64]) -> Result<(), MetricsError>,
    {
        let nc = self.n_channels;
        let centre = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        for node in 0..15 {
            let x = match node {
                0 => centre,
                _ => {
                    let j = (node - 1) / 2;
                    if node % 2 == 1 {
                        centre - h * XGK[j]
                    } else {
                        centre + h * XGK[j]
                    }
                }
            };
            self.buf.iter_mut().for_each(|v| *v = 0.0);
            integrand(x, &mut self.buf)?;
            if let Some((channel, &value)) =
                self.buf.iter().enumerate().find(|(_, v)| !v.is_finite())
            {
                return Err(MetricsError::NonFiniteIntegrand { x, channel, value });
            }
            self.f[node * nc..(node + 1) * nc].copy_from_slice(&self.buf);
        }
        let mut value = vec![0.0; nc];
        let mut error = vec![0.0; nc];
        let f = |node: usize, c: usize| self.f[node * nc + c];
        for c in 0..nc {
            let fc = f(0, c);
            let mut resk = WGK[7] * fc;
            let mut resg = WG[3] * fc;
            let mut resabs = WGK[7] * fc.abs();
            for j in 0..7 {
                let (f1, f2) = (f(2 * j + 1, c), f(2 * j + 2, c));
                resk += WGK[j] * (f1 + f2);
                resabs += WGK[j] * (f1.abs() + f2.abs());
                if j % 2 == 1 {
                    resg += WG[j / 2] * (f1 + f2);
                }
            }
            let mean = 0.5 * resk;
            let mut resasc = WGK[7] * (fc - mean).abs();
            for j in 0..7 {
                resasc +=
                    WGK[j] * ((f(2 * j + 1, c) - mean).abs() + (f(2 * j + 2, c) - mean).abs());
            }
            let ah = h.abs();
            let resabs = resabs * ah;
            let resasc = resasc * ah;
            let mut err = ((resk - resg) * h).abs();
            if resasc != 0.0 && err != 0.0 {
                err = resasc * (200.0 * err / resasc).powf(1.5).min(1.0);
            }
            if resabs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
                err = err.max(50.0 * f64::EPSILON * resabs);
            }
            value[c] = resk * h;
            error[c] = err;
        }
        Ok(Piece { a, b, value, error })
    }
}

/// Integrates `n_channels` functions over `[lo, hi]` at once:
/// `I_c = ∫_lo^hi g_c(x) dx`, where `integrand(x, out)` writes `g_c(x)` into
/// `out[c]` (`out` is zeroed before each call). `hints` are extra initial cut
/// points (those outside `(lo, hi)` are ignored); put them at sharp features
/// such as resonance peaks, and for a peak of half-width `ζ f_n` also at
/// `f_n (1 ± ζ)` if known.
///
/// # Errors
/// [`MetricsError::InvalidBand`] unless `lo < hi` are finite (any sign);
/// [`MetricsError::InvalidQuadConfig`]; [`MetricsError::InvalidHint`] for a
/// non-finite hint; [`MetricsError::NonFiniteIntegrand`] if the integrand
/// returns NaN or an infinity.
pub fn integrate<F>(
    mut integrand: F,
    n_channels: usize,
    lo: f64,
    hi: f64,
    hints: &[f64],
    config: &QuadConfig,
) -> Result<Quadrature, MetricsError>
where
    F: FnMut(f64, &mut [f64]),
{
    integrate_fallible(
        |x, out| {
            integrand(x, out);
            Ok(())
        },
        n_channels,
        lo,
        hi,
        hints,
        config,
    )
}

/// [`integrate`] with an integrand that may fail; its error is passed on.
pub(crate) fn integrate_fallible<F>(
    mut integrand: F,
    n_channels: usize,
    lo: f64,
    hi: f64,
    hints: &[f64],
    config: &QuadConfig,
) -> Result<Quadrature, MetricsError>
where
    F: FnMut(f64, &mut [f64]) -> Result<(), MetricsError>,
{
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(MetricsError::InvalidBand { lo, hi });
    }
    config.validate()?;
    if let Some((index, &value)) = hints.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MetricsError::InvalidHint { index, value });
    }

    // Initial cut points: equal pieces plus the hints inside (lo, hi), with
    // near-duplicates (closer than 1e-12 of the range) merged.
    let width = hi - lo;
    let m = config.initial_intervals;
    let mut points: Vec<f64> = (0..=m).map(|i| lo + width * i as f64 / m as f64).collect();
    points[m] = hi;
    points.extend(hints.iter().copied().filter(|&x| x > lo && x < hi));
    points.sort_by(f64::total_cmp);
    let min_gap = 1e-12 * width;
    let mut cuts: Vec<f64> = Vec::with_capacity(points.len());
    for p in points {
        match cuts.last() {
            Some(&last) if p - last < min_gap => {}
            _ => cuts.push(p),
        }
    }
    if *cuts.last().unwrap_or(&lo) < hi {
        // The last equal-piece point was merged into a hint just below hi.
        if let Some(last) = cuts.last_mut() {
            *last = hi;
        }
    }

    let mut rule = Rule {
        f: vec![0.0; 15 * n_channels],
        buf: vec![0.0; n_channels],
        n_channels,
    };
    let mut pieces: Vec<Piece> = Vec::with_capacity(cuts.len() + 64);
    let mut n_evals = 0;
    for w in cuts.windows(2) {
        pieces.push(rule.apply(w[0], w[1], &mut integrand)?);
        n_evals += 15;
    }

    let mut totals = vec![0.0; n_channels];
    let mut errors = vec![0.0; n_channels];
    let mut scale = vec![0.0; n_channels];
    let converged = loop {
        totals.iter_mut().for_each(|v| *v = 0.0);
        errors.iter_mut().for_each(|v| *v = 0.0);
        for p in &pieces {
            for c in 0..n_channels {
                totals[c] += p.value[c];
                errors[c] += p.error[c];
            }
        }
        let mut done = true;
        for c in 0..n_channels {
            let tol = config.abs_tol.max(config.rel_tol * totals[c].abs());
            if errors[c] > tol {
                done = false;
            }
            scale[c] = tol.max(f64::MIN_POSITIVE);
        }
        if done {
            break true;
        }
        if n_evals + 30 > config.max_evals {
            break false;
        }
        // Bisect the piece whose worst channel carries the largest error
        // relative to that channel's tolerance.
        let mut best: Option<(usize, f64)> = None;
        for (idx, p) in pieces.iter().enumerate() {
            let mid = 0.5 * (p.a + p.b);
            if !(mid > p.a && mid < p.b) {
                continue; // cannot be split in floating point
            }
            let score = (0..n_channels)
                .map(|c| p.error[c] / scale[c])
                .fold(0.0, f64::max);
            if best.is_none_or(|(_, s)| score > s) {
                best = Some((idx, score));
            }
        }
        let Some((idx, _)) = best else {
            break false;
        };
        let (a, b) = (pieces[idx].a, pieces[idx].b);
        let mid = 0.5 * (a + b);
        let left = rule.apply(a, mid, &mut integrand)?;
        let right = rule.apply(mid, b, &mut integrand)?;
        n_evals += 30;
        pieces[idx] = left;
        pieces.push(right);
    };

    Ok(Quadrature {
        values: totals,
        abs_errors: errors,
        status: QuadStatus {
            converged,
            n_evals,
            n_intervals: pieces.len(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The K15 weights sum to 2 (length of [-1, 1]) and the G7 weights too;
    /// K15 integrates x^22 exactly (2/23), G7 integrates x^12 exactly (2/13).
    #[test]
    fn rule_constants_integrate_polynomials_exactly() {
        let k_sum = 2.0 * WGK[..7].iter().sum::<f64>() + WGK[7];
        let g_sum = 2.0 * WG[..3].iter().sum::<f64>() + WG[3];
        assert!((k_sum - 2.0).abs() < 1e-15, "{k_sum}");
        assert!((g_sum - 2.0).abs() < 1e-15, "{g_sum}");
        let k22: f64 = (0..7).map(|j| 2.0 * WGK[j] * XGK[j].powi(22)).sum();
        assert!((k22 - 2.0 / 23.0).abs() < 1e-15, "{k22}");
        let g12: f64 = (0..3).map(|j| 2.0 * WG[j] * XGK[2 * j + 1].powi(12)).sum();
        assert!((g12 - 2.0 / 13.0).abs() < 1e-15, "{g12}");
    }
}
