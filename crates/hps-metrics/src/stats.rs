//! Sample statistics used by the metrics: mean, population standard deviation,
//! percentile (linear interpolation between order statistics) and the Gaussian
//! fourth-power road-stress factor.

use crate::MetricsError;

/// Arithmetic mean `(1/k) Σ x_j`, summed as deviations from the first sample
/// so that a constant (or nearly constant, e.g. static load plus a small
/// dynamic part) history keeps its digits. Returns NaN for an empty slice
/// (callers validate first).
pub(crate) fn mean(x: &[f64]) -> f64 {
    let Some(&x0) = x.first() else {
        return f64::NAN;
    };
    x0 + x.iter().map(|v| v - x0).sum::<f64>() / x.len() as f64
}

/// Population standard deviation `sqrt((1/k) Σ (x_j − m)²)` about the given
/// mean `m` (two-pass, so no cancellation from `E[x²] − m²`).
pub(crate) fn std_about(x: &[f64], m: f64) -> f64 {
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

/// The `p`-quantile of `data` (`p` in `[0, 1]`; 0.95 is the 95th percentile),
/// by linear interpolation between order statistics (Hyndman & Fan 1996 type 7,
/// the default of NumPy, R and Excel `PERCENTILE.INC`): with the sorted sample
/// `x_(0) ≤ … ≤ x_(k−1)` and `h = (k − 1) p`,
/// `Q(p) = x_(⌊h⌋) + (h − ⌊h⌋) (x_(⌊h⌋+1) − x_(⌊h⌋))`.
/// `Q(0)` is the minimum and `Q(1)` the maximum. Same unit as the data.
///
/// Runs in O(k) (selection, no full sort) on a copy of the data.
///
/// # Errors
/// [`MetricsError::EmptySample`], [`MetricsError::NonFiniteSample`],
/// [`MetricsError::InvalidPercentile`].
pub fn percentile(data: &[f64], p: f64) -> Result<f64, MetricsError> {
    if data.is_empty() {
        return Err(MetricsError::EmptySample);
    }
    if !(0.0..=1.0).contains(&p) {
        return Err(MetricsError::InvalidPercentile { p });
    }
    if let Some((index, &value)) = data.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(MetricsError::NonFiniteSample { index, value });
    }
    let mut work = data.to_vec();
    Ok(percentile_in_place(&mut work, p))
}

/// Type-7 quantile of finite, non-empty `work` (reordered in place);
/// `p` in `[0, 1]`.
pub(crate) fn percentile_in_place(work: &mut [f64], p: f64) -> f64 {
    let h = (work.len() - 1) as f64 * p;
    let lo = (h.floor() as usize).min(work.len() - 1);
    let frac = h - lo as f64;
    let (_, &mut x_lo, upper) = work.select_nth_unstable_by(lo, f64::total_cmp);
    if frac == 0.0 || upper.is_empty() {
        return x_lo;
    }
    // After selection every element of `upper` is ≥ x_lo, so its minimum is
    // the next order statistic.
    let x_hi = upper.iter().copied().fold(f64::INFINITY, f64::min);
    x_lo + frac * (x_hi - x_lo)
}

/// Gaussian fourth-power road-stress factor `1 + 6 DLC² + 3 DLC⁴`
/// (dimensionless; `dlc` as a fraction, not %). It is `E[(F/F0)⁴]` for a
/// Gaussian force with mean `F0` and coefficient of variation `dlc`, i.e. the
/// fourth-power-law pavement damage relative to the static load.
pub fn road_stress_factor(dlc: f64) -> f64 {
    let d2 = dlc * dlc;
    1.0 + 6.0 * d2 + 3.0 * d2 * d2
}
