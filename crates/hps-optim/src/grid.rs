//! Brute-force 1-D grid search, for tests, reports and checking the SCP.

use serde::{Deserialize, Serialize};

use crate::OptimError;

/// Values of a 1-D function on an evenly spaced grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridSearch {
    /// Abscissae `lo + (hi − lo) i/(n − 1)`, `i = 0…n−1` (caller's unit).
    pub x: Vec<f64>,
    /// Function values (NaN where the function was not finite).
    pub f: Vec<f64>,
    /// Index of the smallest finite value (the first one on ties); `None`
    /// if no value is finite.
    pub best: Option<usize>,
}

impl GridSearch {
    /// Grid spacing (caller's unit).
    pub fn spacing(&self) -> f64 {
        (self.x[self.x.len() - 1] - self.x[0]) / (self.x.len() - 1) as f64
    }

    /// Abscissa of the smallest value.
    pub fn x_min(&self) -> Option<f64> {
        self.best.map(|i| self.x[i])
    }

    /// Smallest value.
    pub fn f_min(&self) -> Option<f64> {
        self.best.map(|i| self.f[i])
    }
}

/// Evaluates `f` at `n ≥ 2` evenly spaced points of `[lo, hi]` (finite,
/// `lo < hi`) and locates the smallest finite value.
pub fn grid_search(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    n: usize,
) -> Result<GridSearch, OptimError> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(OptimError::InvalidInterval { lo, hi });
    }
    if n < 2 {
        return Err(OptimError::TooFewGridPoints { n });
    }
    let x: Vec<f64> = (0..n)
        .map(|i| {
            if i == n - 1 {
                hi
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        })
        .collect();
    let f: Vec<f64> = x
        .iter()
        .map(|&xi| {
            let v = f(xi);
            if v.is_finite() {
                v
            } else {
                f64::NAN
            }
        })
        .collect();
    let best = (0..n)
        .filter(|&i| f[i].is_finite())
        .min_by(|&a, &b| f[a].total_cmp(&f[b]).then(a.cmp(&b)));
    Ok(GridSearch { x, f, best })
}
