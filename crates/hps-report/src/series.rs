//! Plain data series and their validation (finite, non-empty, positive on log axes).

use serde::{Deserialize, Serialize};

use crate::axis::Scale;
use crate::error::{ReportError, Result};

/// One labelled curve: `y[i]` against `x[i]`, in the units named by the axis labels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Series {
    /// Legend text, e.g. `"d = 10 mm"`.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`.
    pub y: Vec<f64>,
}

impl Series {
    /// A series from a label and two equally long vectors (checked when drawn).
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series {
            label: label.into(),
            x,
            y,
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Mark {
    /// A polyline through the points (the default).
    #[default]
    Line,
    /// A dot at each point, no line.
    Points,
    /// Both.
    LineAndPoints,
}

/// Checks one coordinate vector: finite everywhere and positive if `scale` is log.
pub(crate) fn check_values(
    series: &str,
    axis: &'static str,
    values: &[f64],
    scale: Scale,
) -> Result<()> {
    for (index, &value) in values.iter().enumerate() {
        if !value.is_finite() {
            return Err(ReportError::NonFinite {
                series: series.to_owned(),
                axis,
                index,
                value,
            });
        }
        if scale == Scale::Log && value <= 0.0 {
            return Err(ReportError::NonPositiveOnLog {
                series: series.to_owned(),
                axis,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// Checks a pair of coordinate vectors: non-empty, equally long, finite, log-positive.
pub(crate) fn check_pair(
    series: &str,
    (x_name, x, x_scale): (&'static str, &[f64], Scale),
    (y_name, y, y_scale): (&'static str, &[f64], Scale),
) -> Result<()> {
    if x.is_empty() || y.is_empty() {
        return Err(ReportError::EmptySeries {
            series: series.to_owned(),
        });
    }
    if x.len() != y.len() {
        return Err(ReportError::LengthMismatch {
            series: series.to_owned(),
            x_name,
            x_len: x.len(),
            y_name,
            y_len: y.len(),
        });
    }
    check_values(series, x_name, x, x_scale)?;
    check_values(series, y_name, y, y_scale)
}

/// Checks a [`Series`] against the scales of the axes it is drawn on.
pub(crate) fn check_series(name: &str, s: &Series, x: Scale, y: Scale) -> Result<()> {
    check_pair(name, ("x", &s.x, x), ("y", &s.y, y))
}

/// Smallest and largest value over several slices (all already checked finite).
pub(crate) fn extent<'a>(slices: impl IntoIterator<Item = &'a [f64]>) -> Option<(f64, f64)> {
    let mut out: Option<(f64, f64)> = None;
    for &v in slices.into_iter().flatten() {
        out = Some(match out {
            None => (v, v),
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
        });
    }
    out
}
