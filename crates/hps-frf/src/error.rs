//! Typed errors of the frequency-response crate; each names the offending value.

/// Errors when building a [`crate::FrequencyGrid`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The list of frequencies is empty.
    #[error("frequency grid is empty")]
    Empty,
    /// A frequency is NaN or infinite.
    #[error("frequency at index {index} is not finite: {value} {unit}")]
    NonFinite {
        index: usize,
        value: f64,
        unit: &'static str,
    },
    /// A frequency is zero or negative.
    #[error("frequency at index {index} is not positive: {value} {unit}")]
    NotPositive {
        index: usize,
        value: f64,
        unit: &'static str,
    },
    /// A frequency is not larger than its predecessor.
    #[error("frequencies are not strictly increasing: {value} {unit} at index {index} follows {previous} {unit}")]
    NotIncreasing {
        index: usize,
        previous: f64,
        value: f64,
        unit: &'static str,
    },
    /// A range bound (`from_hz` or `to_hz`) is not a positive finite number.
    #[error("{name} = {value} Hz must be positive and finite")]
    Bound { name: &'static str, value: f64 },
    /// The range is empty or reversed.
    #[error("frequency range is not increasing: from {from_hz} Hz to {to_hz} Hz")]
    Range { from_hz: f64, to_hz: f64 },
    /// Fewer than two points were asked for a range.
    #[error("a frequency range needs at least 2 points, got {points}")]
    TooFewPoints { points: usize },
}

/// Errors of the frequency-response computations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrfError {
    /// An invalid frequency grid.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// An evaluation frequency is NaN or infinite.
    #[error("evaluation frequency is not finite: {omega} rad/s")]
    NonFiniteOmega { omega: f64 },
    /// `jωI − A` is exactly singular: a pole of the model lies on the imaginary
    /// axis at this frequency, so the response is infinite.
    #[error("jωI − A is singular at ω = {omega} rad/s (a pole on the imaginary axis)")]
    SingularAt { omega: f64 },
    /// `A` is singular to working precision, so the DC gain does not exist.
    #[error("A is singular to working precision (reciprocal condition estimate {rcond:e}); the DC gain is infinite")]
    SingularA { rcond: f64 },
    /// The eigenvalue iteration of faer did not converge.
    #[error("the eigenvalues of A did not converge")]
    Eigenvalues,
    /// The caller's output matrix has the wrong shape.
    #[error("output matrix is {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    OutputShape {
        rows: usize,
        cols: usize,
        expected_rows: usize,
        expected_cols: usize,
    },
    /// No output signal has this name.
    #[error("no output named {0:?}")]
    UnknownOutput(String),
    /// No input signal has this name.
    #[error("no input named {0:?}")]
    UnknownInput(String),
    /// An option has an invalid value.
    #[error("option {name} = {value} must be positive (not NaN)")]
    Option { name: &'static str, value: f64 },
    /// A port's input index does not exist in the model.
    #[error("port {port}: input index {input} is out of range (the model has {n_inputs} inputs)")]
    PortInputOutOfRange {
        port: usize,
        input: usize,
        n_inputs: usize,
    },
    /// A port's output index does not exist in the model.
    #[error(
        "port {port}: output index {output} is out of range (the model has {n_outputs} outputs)"
    )]
    PortOutputOutOfRange {
        port: usize,
        output: usize,
        n_outputs: usize,
    },
    /// Two ports use the same model input.
    #[error("input index {input} is used by port {first} and again by port {second}")]
    PortInputReused {
        input: usize,
        first: usize,
        second: usize,
    },
    /// Two ports use the same model output.
    #[error("output index {output} is used by port {first} and again by port {second}")]
    PortOutputReused {
        output: usize,
        first: usize,
        second: usize,
    },
    /// A port impedance `δ(ω)` returned NaN or an infinity.
    #[error("port {port}: δ(ω) at ω = {omega} rad/s is not finite: {re} + {im}j")]
    PortDeltaNotFinite {
        port: usize,
        omega: f64,
        re: f64,
        im: f64,
    },
    /// `I + G_qw Δ` is singular (or the closed response overflows) at this
    /// frequency: the closed loop has a pole on the imaginary axis there.
    /// `port` is the elimination column (port index) with the failing or
    /// smallest pivot.
    #[error("the port loop I + G_qw Δ is singular at ω = {omega} rad/s (pivot of port {port})")]
    PortLoopSingular { omega: f64, port: usize },
    /// One model of a batch failed (see [`crate::sweep_many`]).
    #[error("model {index}: {source}")]
    InModel { index: usize, source: Box<FrfError> },
}
