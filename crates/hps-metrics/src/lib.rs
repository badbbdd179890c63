//! Load-sharing and road-loading metrics of an axle group (MODEL §3.10), in
//! the time domain from tyre-force histories and in the frequency domain from
//! tyre-force frequency responses and a road PSD.
//!
//! Within a group of `n ≥ 2` axles with total tyre forces `F_i(t)` (N) and
//! static loads `F_i0` (N):
//!
//! - `DLS_i(t) = n F_i(t) / Σ_k F_k(t)`, `DLSC_i = σ(DLS_i)` (population,
//!   `1/k`), equal for both axles when `n = 2`;
//! - `DLC_i = σ(F_i) / F_i0`, impact factor `max F_i / F_i0`, road-stress
//!   factor `1 + 6 DLC² + 3 DLC⁴`, static `LSC_i = n F̄_i / Σ_k F̄_k`;
//! - spectral, to first order in the dynamic forces `f_k`:
//!   `δDLS_i = n (f_i S0 − F_i0 Σ_k f_k) / S0²` with `S0 = Σ_k F_k0`, hence
//!   `σ²_DLS,i = ∫ |w_i · H(f)|² G_z(f) df` and `σ²_F,i = ∫ |H_i(f)|² G_z(f) df`
//!   over a band in Hz, with `G_z` the one-sided road PSD (m²/Hz), computed by
//!   an adaptive Gauss–Kronrod quadrature ([`integrate`]).
//!
//! Units: forces in N, frequencies in Hz (every such name ends in `_hz`, since
//! road PSDs are one-sided per Hz), fractions unless a name ends in
//! `_percent`. No IO, no printing, no panics on bad input: every error is a
//! [`MetricsError`] naming the bad value.

mod error;
mod quadrature;
mod spectral;
mod stats;
mod time_domain;

pub use error::{MetricsError, ResponseChannel};
pub use quadrature::{integrate, QuadConfig, QuadStatus, Quadrature};
pub use spectral::{
    dls_weights, spectral_metrics, ChannelVariance, FrequencyBand, SpectralAxleMetrics,
    SpectralConfig, SpectralMetrics,
};
pub use stats::{percentile, road_stress_factor};
pub use time_domain::{
    dls_histories, lateral_transfer, time_domain_metrics, AxleTimeMetrics, GroupTimeMetrics,
    LateralTransferMetrics,
};

/// Checks that every static load is positive and finite (N).
pub(crate) fn validate_static_loads(static_loads_n: &[f64]) -> Result<(), MetricsError> {
    match static_loads_n
        .iter()
        .enumerate()
        .find(|(_, &v)| !(v.is_finite() && v > 0.0))
    {
        Some((axle, &value)) => Err(MetricsError::NonPositiveStaticLoad { axle, value }),
        None => Ok(()),
    }
}
