//! Typed errors of hps-metrics: every variant names the offending value.

use std::fmt;

/// Which response channel a non-finite value came from (see
/// [`crate::spectral_metrics`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResponseChannel {
    /// Tyre-force response `H_i` of axle `i` of the group (N/m).
    Axle(usize),
    /// Extra response `h_k` number `k`.
    Extra(usize),
}

impl fmt::Display for ResponseChannel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ResponseChannel::Axle(i) => write!(f, "tyre-force response of axle {i}"),
            ResponseChannel::Extra(k) => write!(f, "extra response {k}"),
        }
    }
}

/// Invalid input to a metric or quadrature routine. Numerical outcomes (such as
/// a quadrature that ran out of evaluations) are not errors; they are reported
/// in the result's status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MetricsError {
    /// Load sharing needs a group of at least two axles.
    #[error("axle group has {n} axle(s); load-sharing metrics need at least 2")]
    TooFewAxles {
        /// Number of axles given.
        n: usize,
    },
    /// A spectral configuration with no source (`n_sources = 0`).
    #[error("n_sources = 0: a spectral analysis needs at least one road source")]
    NoSources,
    /// The number of force histories differs from the number of static loads.
    #[error("{histories} force histories but {static_loads} static loads")]
    AxleCountMismatch {
        /// Number of force histories.
        histories: usize,
        /// Number of static loads.
        static_loads: usize,
    },
    /// A force history has no samples.
    #[error("force history of axle {axle} is empty")]
    EmptyHistory {
        /// Axle index within the group.
        axle: usize,
    },
    /// Force histories of one group must have the same length.
    #[error("force history of axle {axle} has {len} samples but axle 0 has {expected}")]
    LengthMismatch {
        /// Axle index within the group.
        axle: usize,
        /// Its number of samples.
        len: usize,
        /// Number of samples of axle 0.
        expected: usize,
    },
    /// A static load is zero, negative or not finite.
    #[error("static load of axle {axle} is {value} N; it must be positive and finite")]
    NonPositiveStaticLoad {
        /// Axle index within the group.
        axle: usize,
        /// The value given (N).
        value: f64,
    },
    /// A force sample is NaN or infinite.
    #[error("force of axle {axle} at sample {sample} is {value} N; it must be finite")]
    NonFiniteForce {
        /// Axle index within the group.
        axle: usize,
        /// Sample index.
        sample: usize,
        /// The value found (N).
        value: f64,
    },
    /// The group's total tyre force is not positive (the whole group lifted
    /// off), so `DLS_i = n F_i / Σ F_k` is undefined.
    #[error("total group force at sample {sample} is {value} N; DLS needs a positive total")]
    NonPositiveGroupForce {
        /// Sample index.
        sample: usize,
        /// The total force found (N).
        value: f64,
    },
    /// A percentile needs at least one sample.
    #[error("cannot take a percentile of an empty sample")]
    EmptySample,
    /// A sample for a percentile contains NaN or an infinity.
    #[error("sample {index} is {value}; percentiles need finite data")]
    NonFiniteSample {
        /// Index of the sample.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// The percentile fraction is outside `[0, 1]`.
    #[error("percentile fraction {p} is outside [0, 1]")]
    InvalidPercentile {
        /// The fraction given (0.95 for the 95th percentile).
        p: f64,
    },
    /// A frequency band or integration interval is not `0 <= lo < hi < inf`.
    #[error("invalid band [{lo}, {hi}]: need finite 0 <= lo < hi")]
    InvalidBand {
        /// Lower end given.
        lo: f64,
        /// Upper end given.
        hi: f64,
    },
    /// A quadrature setting is out of range.
    #[error("invalid quadrature setting {name} = {value}")]
    InvalidQuadConfig {
        /// Name of the setting.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A hint (initial subdivision point) is not finite.
    #[error("hint {index} is {value}; hints must be finite")]
    InvalidHint {
        /// Index of the hint.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// The integrand returned NaN or an infinity.
    #[error("integrand channel {channel} is {value} at x = {x}")]
    NonFiniteIntegrand {
        /// Abscissa (Hz for the spectral metrics).
        x: f64,
        /// Channel index.
        channel: usize,
        /// The value returned.
        value: f64,
    },
    /// The road PSD returned a negative or non-finite value.
    #[error("road PSD is {value} m^2/Hz at {f_hz} Hz; it must be finite and non-negative")]
    InvalidRoadPsd {
        /// Frequency (Hz).
        f_hz: f64,
        /// The PSD value returned (m²/Hz).
        value: f64,
    },
    /// The frequency-response closure produced a NaN or infinite value.
    #[error("{channel} is not finite at {f_hz} Hz")]
    NonFiniteResponse {
        /// Frequency (Hz).
        f_hz: f64,
        /// Which response.
        channel: ResponseChannel,
    },
}
