//! Typed errors for invalid figure or table input; rendering never panics.

/// Result alias used throughout the crate.
pub type Result<T, E = ReportError> = std::result::Result<T, E>;

/// What was wrong with the input (or, rarely, with drawing it).
///
/// Messages are lower case and name the offending series, panel or column so
/// that the CLI can print them as they are.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// A figure, panel or legend has nothing to draw.
    #[error("{what} has no series to draw")]
    NoSeries {
        /// The figure or panel, e.g. `panel 'G23: F_t,M per z_r,R'`.
        what: String,
    },
    /// A series has no points.
    #[error("series '{series}' is empty")]
    EmptySeries {
        /// Name of the series (prefixed by its panel title where there is one).
        series: String,
    },
    /// The coordinate vectors of one series have different lengths.
    #[error("series '{series}' has {x_len} {x_name} values but {y_len} {y_name} values")]
    LengthMismatch {
        /// Name of the series.
        series: String,
        /// Name of the first coordinate (`x`, `frequency`, ...).
        x_name: &'static str,
        /// Its length.
        x_len: usize,
        /// Name of the second coordinate (`y`, `magnitude`, `phase`, ...).
        y_name: &'static str,
        /// Its length.
        y_len: usize,
    },
    /// A value is NaN or infinite.
    #[error("series '{series}' has a non-finite {axis} value {value} at index {index}")]
    NonFinite {
        /// Name of the series (or of the marker / highlighted point).
        series: String,
        /// Which coordinate (`x`, `y`, `frequency`, `magnitude`, `phase`).
        axis: &'static str,
        /// Position in the vector.
        index: usize,
        /// The value itself.
        value: f64,
    },
    /// A value is zero or negative on a logarithmic axis.
    #[error("series '{series}' has a non-positive {axis} value {value} at index {index} on a logarithmic axis")]
    NonPositiveOnLog {
        /// Name of the series.
        series: String,
        /// Which coordinate.
        axis: &'static str,
        /// Position in the vector.
        index: usize,
        /// The value itself.
        value: f64,
    },
    /// An explicit axis range is empty, reversed, non-finite or non-positive on a log axis.
    #[error("axis '{axis}' has an invalid range [{lo}, {hi}]")]
    InvalidRange {
        /// The axis label.
        axis: String,
        /// Lower end as given.
        lo: f64,
        /// Upper end as given.
        hi: f64,
    },
    /// A panel grid cannot hold the panels given (or has no cells).
    #[error("a {rows}x{cols} grid cannot hold {panels} panels")]
    BadGrid {
        /// Rows requested.
        rows: usize,
        /// Columns requested.
        cols: usize,
        /// Panels given.
        panels: usize,
    },
    /// Panels of one figure do not overlay the same designs in the same order.
    #[error("panel '{panel}' has designs {found:?} but the first panel has {expected:?}")]
    MismatchedDesigns {
        /// Title of the offending panel.
        panel: String,
        /// Labels of the first panel, which the legend shows.
        expected: Vec<String>,
        /// Labels of the offending panel.
        found: Vec<String>,
    },
    /// A table has no columns, an empty or duplicated header.
    #[error("invalid table header '{header}': {reason}")]
    BadHeader {
        /// The header as given.
        header: String,
        /// Why it was refused.
        reason: &'static str,
    },
    /// A table row has the wrong number of cells.
    #[error("table row {row} has {found} cells but the table has {expected} columns")]
    RowLength {
        /// Zero-based index the row would have had.
        row: usize,
        /// Number of columns.
        expected: usize,
        /// Number of cells given.
        found: usize,
    },
    /// The plotting library refused to draw (not expected for valid input).
    #[error("drawing failed: {0}")]
    Draw(String),
}

impl<E: std::error::Error + Send + Sync> From<plotters::drawing::DrawingAreaErrorKind<E>>
    for ReportError
{
    fn from(e: plotters::drawing::DrawingAreaErrorKind<E>) -> Self {
        ReportError::Draw(e.to_string())
    }
}
