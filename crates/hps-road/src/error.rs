//! Typed errors of hps-road: every variant names the field, the value and the unit expected.

/// Invalid road or speed parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RoadError {
    /// A parameter that must be positive and finite is not.
    #[error("{field} = {value} {unit} is invalid: expected a finite value > 0 {unit}")]
    NotPositive {
        /// Parameter name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A parameter that must be finite is not.
    #[error("{field} = {value} {unit} is invalid: expected a finite value in {unit}")]
    NotFinite {
        /// Parameter name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A coherence outside [0, 1], or a coherence table that is not one.
    #[error("coherence {field}: {message}")]
    Coherence {
        /// What is wrong where, e.g. `row 3`.
        field: String,
        /// The value and what was expected.
        message: String,
    },
    /// An ISO 8608 class other than A–E.
    #[error("road class {value:?} is invalid: expected one of A, B, C, D, E (ISO 8608)")]
    UnknownRoadClass {
        /// The text given.
        value: String,
    },
    /// A wavenumber band with `n_min ≥ n_max`, a non-positive or non-finite edge.
    #[error(
        "wavenumber band n_min = {n_min} cycles/m, n_max = {n_max} cycles/m is invalid: expected finite 0 < n_min < n_max (cycles/m)"
    )]
    Band {
        /// Lower edge given (cycles/m).
        n_min: f64,
        /// Upper edge given (cycles/m).
        n_max: f64,
    },
    /// No bin midpoint `(k + ½)/D` lies in the band.
    #[error(
        "wavenumber band [{n_min}, {n_max}] cycles/m holds no component at resolution 1/D = {resolution} cycles/m: widen the band or lengthen D"
    )]
    EmptyBand {
        /// Lower edge (cycles/m).
        n_min: f64,
        /// Upper edge (cycles/m).
        n_max: f64,
        /// Bin width `1/D` (cycles/m).
        resolution: f64,
    },
    /// The interpolation grid that the accuracy target needs is too large.
    #[error(
        "the synthesis grid would need {nodes} nodes (limit {limit}): reduce n_max (cycles/m) or the length D (m)"
    )]
    GridTooLarge {
        /// Nodes needed.
        nodes: usize,
        /// Largest number allowed.
        limit: usize,
    },
    /// An axle position is negative or not finite.
    #[error(
        "axle position [{index}] = {value} m is invalid: expected a finite distance ≥ 0 m behind the front axle"
    )]
    AxlePosition {
        /// Axle index.
        index: usize,
        /// The value given (m).
        value: f64,
    },
    /// An empty list where at least one entry is needed.
    #[error("{field} is empty: expected at least one entry")]
    Empty {
        /// Parameter name.
        field: &'static str,
    },
    /// An axle on a track the road does not have.
    #[error("axle {index} runs on track {track} but the road has {tracks} track(s)")]
    Track {
        /// Axle index.
        index: usize,
        /// Its track.
        track: usize,
        /// Number of tracks.
        tracks: usize,
    },
    /// An output buffer of the wrong length.
    #[error("{field} has {found} entries but {expected} are needed")]
    Length {
        /// Parameter name.
        field: &'static str,
        /// Length given.
        found: usize,
        /// Length needed.
        expected: usize,
    },
    /// Measured points that are not strictly increasing in distance or not finite.
    #[error(
        "measured point [{index}]: distance {distance} m, height {height} m is invalid: expected finite values with strictly increasing distance (m)"
    )]
    Point {
        /// Point index.
        index: usize,
        /// Its distance (m).
        distance: f64,
        /// Its height (m).
        height: f64,
    },
}

/// A measured-road CSV that cannot be read. Lines are numbered from 1 as in
/// an editor; columns are named by their header.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CsvError {
    /// No header line (the text is empty or only comments).
    #[error("road CSV is empty: expected the header line \"distance_m,height_m\" (or \"distance_m,left_height_m,right_height_m\" for two tracks)")]
    Empty,
    /// The first non-comment line is not the header.
    #[error("road CSV line {line}: header {found:?} is invalid: expected \"distance_m,height_m\" (or \"distance_m,left_height_m,right_height_m\" for two tracks)")]
    Header {
        /// Line number.
        line: usize,
        /// The line found.
        found: String,
    },
    /// A two-track road where one track is expected.
    #[error("road CSV line {line}: a two-track road (distance_m,left_height_m,right_height_m) where one track is expected: a half vehicle runs on one track (give \"distance_m,height_m\")")]
    TwoTracks {
        /// Line number of the header.
        line: usize,
    },
    /// A data line whose number of fields differs from the header's.
    #[error("road CSV line {line}: {found} field(s) found: expected {expected}, as in the header")]
    FieldCount {
        /// Line number.
        line: usize,
        /// Number of fields found.
        found: usize,
        /// Number of columns of the header.
        expected: usize,
    },
    /// A field that is not a number.
    #[error("road CSV line {line}, column {column}: {value:?} is not a number (expected {unit})")]
    NotANumber {
        /// Line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The text found.
        value: String,
        /// Unit of the column.
        unit: &'static str,
    },
    /// A field that is NaN or infinite.
    #[error("road CSV line {line}, column {column}: {value:?} is not finite (expected {unit})")]
    NotFinite {
        /// Line number.
        line: usize,
        /// Column name.
        column: &'static str,
        /// The text found.
        value: String,
        /// Unit of the column.
        unit: &'static str,
    },
    /// A distance not greater than the previous one.
    #[error(
        "road CSV line {line}, column distance_m: {value} m is not greater than the previous distance {previous} m (distances must increase strictly)"
    )]
    NotIncreasing {
        /// Line number.
        line: usize,
        /// The distance found (m).
        value: f64,
        /// The previous distance (m).
        previous: f64,
    },
    /// Fewer than two data lines.
    #[error("road CSV has {found} data line(s): expected at least 2")]
    TooFewPoints {
        /// Number of data lines.
        found: usize,
    },
}

/// `Ok(value)` if `value` is finite and > 0, else [`RoadError::NotPositive`]
/// naming `field` and `unit`.
pub(crate) fn positive(
    field: &'static str,
    value: f64,
    unit: &'static str,
) -> Result<f64, RoadError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RoadError::NotPositive { field, value, unit })
    }
}
