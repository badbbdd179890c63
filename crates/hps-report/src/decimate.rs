//! Min/max decimation of long time histories for figures: per pixel column
//! the smallest and the largest value, in time order, so that the drawn
//! envelope is exactly that of the full history while the SVG stays small.

/// Columns of a time figure's min/max decimation: more than the pixel
/// columns of its plot (about 700 of the 800 px figure width), so nothing
/// visible is lost.
pub const TIME_FIGURE_COLUMNS: usize = 1000;

/// Streams one history into at most `2 × columns` points: the samples of
/// each of `columns` equal time bins over `[t0, t1]` are reduced to their
/// minimum and maximum (in the order they occurred). A history of at most
/// `2 × columns` samples is kept whole.
#[derive(Clone, Debug)]
pub struct MinMaxDecimator {
    t0: f64,
    width: f64,
    columns: usize,
    /// Whole history while it is short enough.
    raw: Option<(Vec<f64>, Vec<f64>)>,
    /// Per column: (t, y) of the minimum and of the maximum.
    bins: Vec<Option<[(f64, f64); 2]>>,
}

impl MinMaxDecimator {
    /// A decimator for samples over `[t0, t1]`, expecting about
    /// `expected_samples` of them (if that is at most `2 × columns`, every
    /// sample is kept).
    pub fn new(t0: f64, t1: f64, columns: usize, expected_samples: usize) -> Self {
        let columns = columns.max(1);
        let keep = expected_samples <= 2 * columns;
        MinMaxDecimator {
            t0,
            width: (t1 - t0).max(f64::MIN_POSITIVE),
            columns,
            raw: keep.then(|| {
                (
                    Vec::with_capacity(expected_samples),
                    Vec::with_capacity(expected_samples),
                )
            }),
            bins: if keep {
                Vec::new()
            } else {
                vec![None; columns]
            },
        }
    }

    /// Adds the sample `y` at time `t` (a non-finite `y` or `t` is skipped:
    /// a figure can show only finite values).
    pub fn push(&mut self, t: f64, y: f64) {
        if !(t.is_finite() && y.is_finite()) {
            return;
        }
        if let Some((ts, ys)) = &mut self.raw {
            ts.push(t);
            ys.push(y);
            return;
        }
        let k = (((t - self.t0) / self.width) * self.columns as f64).floor();
        let k = (k.max(0.0) as usize).min(self.columns - 1);
        match &mut self.bins[k] {
            None => self.bins[k] = Some([(t, y), (t, y)]),
            Some([lo, hi]) => {
                if y < lo.1 {
                    *lo = (t, y);
                }
                if y > hi.1 {
                    *hi = (t, y);
                }
            }
        }
    }

    /// The kept points `(t, y)`, in time order.
    pub fn finish(self) -> (Vec<f64>, Vec<f64>) {
        if let Some(raw) = self.raw {
            return raw;
        }
        let (mut ts, mut ys) = (Vec::new(), Vec::new());
        for [lo, hi] in self.bins.into_iter().flatten() {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            ts.push(a.0);
            ys.push(a.1);
            if b.0 != a.0 {
                ts.push(b.0);
                ys.push(b.1);
            }
        }
        (ts, ys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the extremes of every bin computed by brute force over the
    /// full history, and the global extremes kept exactly.
    #[test]
    fn the_envelope_of_each_column_is_kept_exactly() {
        let n = 100_000;
        let (t0, t1, cols) = (0.0, 50.0, 400);
        let mut d = MinMaxDecimator::new(t0, t1, cols, n);
        let sample = |i: usize| {
            let t = t1 * i as f64 / (n - 1) as f64;
            (t, (7.3 * t).sin() + 0.3 * (131.0 * t).cos())
        };
        for i in 0..n {
            let (t, y) = sample(i);
            d.push(t, y);
        }
        let (ts, ys) = d.finish();
        assert!(ts.len() <= 2 * cols && ts.len() >= cols, "{}", ts.len());
        assert!(ts.windows(2).all(|w| w[0] < w[1]), "not in time order");
        let mut lo = vec![f64::INFINITY; cols];
        let mut hi = vec![f64::NEG_INFINITY; cols];
        for i in 0..n {
            let (t, y) = sample(i);
            let k = ((t / t1 * cols as f64).floor() as usize).min(cols - 1);
            lo[k] = lo[k].min(y);
            hi[k] = hi[k].max(y);
        }
        for k in 0..cols {
            let inside: Vec<f64> = ts
                .iter()
                .zip(&ys)
                .filter(|(t, _)| ((**t / t1 * cols as f64).floor() as usize).min(cols - 1) == k)
                .map(|(_, y)| *y)
                .collect();
            let (a, b) = inside
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                    (a.min(*y), b.max(*y))
                });
            assert_eq!((a, b), (lo[k], hi[k]), "column {k}");
        }
    }

    /// A short history is kept whole (limit case).
    #[test]
    fn a_short_history_is_kept_whole() {
        let mut d = MinMaxDecimator::new(0.0, 1.0, 10, 20);
        for i in 0..20 {
            d.push(i as f64 / 19.0, i as f64);
        }
        let (ts, ys) = d.finish();
        assert_eq!(ts.len(), 20);
        assert_eq!(ys, (0..20).map(|i| i as f64).collect::<Vec<_>>());
    }
}
