//! Spectral (first-order) load-sharing metrics of an axle group from its
//! tyre-force frequency responses and the road PSD (MODEL §3.10), by one
//! adaptive quadrature of all quadratic forms at once.

use num_complex::Complex64;

use crate::quadrature::{integrate_fallible, QuadConfig, QuadStatus};
use crate::stats::road_stress_factor;
use crate::{validate_static_loads, MetricsError, ResponseChannel};

/// A frequency band `[f_min_hz, f_max_hz]` (Hz), finite with
/// `0 ≤ f_min_hz < f_max_hz` by construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyBand {
    f_min_hz: f64,
    f_max_hz: f64,
}

impl FrequencyBand {
    /// Band from `f_min_hz` to `f_max_hz` (Hz).
    ///
    /// # Errors
    /// [`MetricsError::InvalidBand`] unless both are finite and
    /// `0 ≤ f_min_hz < f_max_hz`.
    pub fn new(f_min_hz: f64, f_max_hz: f64) -> Result<Self, MetricsError> {
        if f_min_hz.is_finite() && f_max_hz.is_finite() && 0.0 <= f_min_hz && f_min_hz < f_max_hz {
            Ok(Self { f_min_hz, f_max_hz })
        } else {
            Err(MetricsError::InvalidBand {
                lo: f_min_hz,
                hi: f_max_hz,
            })
        }
    }

    /// Lower end (Hz).
    pub fn f_min_hz(&self) -> f64 {
        self.f_min_hz
    }

    /// Upper end (Hz).
    pub fn f_max_hz(&self) -> f64 {
        self.f_max_hz
    }
}

/// Settings of [`spectral_metrics`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralConfig {
    /// Integration band (Hz); the result depends strongly on it, so report it.
    pub band: FrequencyBand,
    /// Number of extra complex responses `h_k` whose variances
    /// `∫ |h_k(f)|² G_z(f) df` are wanted (e.g. valve flows, for stochastic
    /// linearisation). Default 0 when built with [`SpectralConfig::new`].
    pub n_extra: usize,
    /// Number of mutually uncorrelated unit sources the response is given
    /// for (default 1). With `m` sources the callback writes `m` blocks,
    /// source-major, and every variance is the sum over the sources: a
    /// two-track road of coherence ρ is two sources after the factorisation
    /// `[[1, ρ], [ρ, 1]] = L Lᵀ`, `L = [[1, 0], [ρ, √(1 − ρ²)]]`.
    pub n_sources: usize,
    /// Initial cut points (Hz), typically the damped natural frequencies
    /// `|Im p| / 2π` of the lightly damped modes. Default empty.
    pub hints_hz: Vec<f64>,
    /// Quadrature settings; the abscissa is frequency in Hz.
    pub quad: QuadConfig,
}

impl SpectralConfig {
    /// Config over `band` with no extra channels, no hints and the default
    /// [`QuadConfig`].
    pub fn new(band: FrequencyBand) -> Self {
        Self {
            band,
            n_extra: 0,
            n_sources: 1,
            hints_hz: Vec::new(),
            quad: QuadConfig::default(),
        }
    }
}

/// A variance computed by the quadrature with its error estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelVariance {
    /// `∫ |h(f)|² G_z(f) df` over the band (unit of `h` times m, squared).
    pub variance: f64,
    /// Quadrature error estimate (same unit).
    pub abs_error: f64,
}

/// Spectral metrics of one axle of the group (linear model about the static
/// equilibrium, so the mean force is `F_i0`).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralAxleMetrics {
    /// Static load `F_i0` as given (N).
    pub static_load_n: f64,
    /// Dynamic tyre-force variance `σ²_F,i = ∫ |H_i|² G_z df` (N²).
    pub force_variance_n2: f64,
    /// Quadrature error estimate of `force_variance_n2` (N²).
    pub force_variance_abs_error_n2: f64,
    /// `σ_F,i` (N).
    pub force_sigma_n: f64,
    /// `DLC_i = σ_F,i / F_i0` (fraction).
    pub dlc: f64,
    /// `DLC_i` in %.
    pub dlc_percent: f64,
    /// `1 + 6 DLC² + 3 DLC⁴` (dimensionless).
    pub road_stress_factor: f64,
    /// First-order DLS variance `σ²_DLS,i = ∫ |w_i · H|² G_z df`
    /// (dimensionless).
    pub dls_variance: f64,
    /// Quadrature error estimate of `dls_variance` (dimensionless).
    pub dls_variance_abs_error: f64,
    /// `DLSC_i = σ_DLS,i` (fraction).
    pub dlsc: f64,
    /// `DLSC_i` in %.
    pub dlsc_percent: f64,
}

/// Result of [`spectral_metrics`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralMetrics {
    /// The integration band (Hz).
    pub band: FrequencyBand,
    /// Per-axle metrics in the order of the static loads.
    pub axles: Vec<SpectralAxleMetrics>,
    /// Variances of the extra responses, in order.
    pub extra: Vec<ChannelVariance>,
    /// Largest `DLSC_i` (fraction).
    pub max_dlsc: f64,
    /// `max_dlsc` in %.
    pub max_dlsc_percent: f64,
    /// How the quadrature ended (check `converged`).
    pub status: QuadStatus,
}

/// First-order DLS weights: row `i` is `w_i` with
/// `w_ik = n (δ_ik S0 − F_i0) / S0²` (1/N), `S0 = Σ_k F_k0`, so that
/// `δDLS_i = Σ_k w_ik f_k` for small dynamic forces `f_k` (N). Every column
/// sums to zero because `Σ_i DLS_i = n` identically.
///
/// # Errors
/// [`MetricsError::TooFewAxles`], [`MetricsError::NonPositiveStaticLoad`].
pub fn dls_weights(static_loads_n: &[f64]) -> Result<Vec<Vec<f64>>, MetricsError> {
    let n = static_loads_n.len();
    if n < 2 {
        return Err(MetricsError::TooFewAxles { n });
    }
    validate_static_loads(static_loads_n)?;
    let s0: f64 = static_loads_n.iter().sum();
    let nf = n as f64;
    Ok((0..n)
        .map(|i| {
            (0..n)
                .map(|k| {
                    let delta = if i == k { s0 } else { 0.0 };
                    nf * (delta - static_loads_n[i]) / (s0 * s0)
                })
                .collect()
        })
        .collect())
}

/// Spectral load-sharing metrics of an axle group of `n ≥ 2` axles.
///
/// With `f` in Hz throughout:
/// - `road_psd(f)` is the one-sided road-displacement PSD `G_z(f)` (m²/Hz),
///   e.g. ISO 8608 at speed V: `G_d(f/V)/V`;
/// - `response(f, h, extra)` writes into `h[i]` the tyre-force response of
///   axle `i` per unit road input, `H_i(f) = Σ_j G_ij(j2πf) e^{−j2πf τ_j}`
///   (N/m), and into `extra[k]` any extra response (unit per metre of road);
///   both buffers are zeroed before each call; with `config.n_sources = m`
///   they hold `m` blocks (`h[s n + i]`, `extra[s n_extra + k]`), one per
///   uncorrelated unit source, and each variance below is summed over them;
///
/// and the result holds, for each axle,
/// `σ²_F,i = ∫ |H_i|² G_z df`, `σ²_DLS,i = ∫ |w_i·H|² G_z df` (weights from
/// [`dls_weights`]), and for each extra response `∫ |h_k|² G_z df`, all from a
/// single adaptive quadrature over `config.band` (every channel to
/// `config.quad.rel_tol`).
///
/// # Errors
/// [`MetricsError::TooFewAxles`], [`MetricsError::NonPositiveStaticLoad`],
/// [`MetricsError::InvalidQuadConfig`], [`MetricsError::InvalidHint`],
/// [`MetricsError::InvalidRoadPsd`] (negative or non-finite PSD),
/// [`MetricsError::NonFiniteResponse`].
pub fn spectral_metrics<P, R>(
    static_loads_n: &[f64],
    config: &SpectralConfig,
    mut road_psd: P,
    mut response: R,
) -> Result<SpectralMetrics, MetricsError>
where
    P: FnMut(f64) -> f64,
    R: FnMut(f64, &mut [Complex64], &mut [Complex64]),
{
    let w = dls_weights(static_loads_n)?;
    let n = static_loads_n.len();
    let n_extra = config.n_extra;
    let n_sources = config.n_sources;
    if n_sources == 0 {
        return Err(MetricsError::NoSources);
    }
    // Channels: [0, n) DLS variance, [n, 2n) force variance, then extras.
    let n_channels = 2 * n + n_extra;
    let mut h = vec![Complex64::new(0.0, 0.0); n * n_sources];
    let mut extra = vec![Complex64::new(0.0, 0.0); n_extra * n_sources];
    let integrand = |f_hz: f64, out: &mut [f64]| -> Result<(), MetricsError> {
        let g = road_psd(f_hz);
        if !(g.is_finite() && g >= 0.0) {
            return Err(MetricsError::InvalidRoadPsd { f_hz, value: g });
        }
        h.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
        extra.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
        response(f_hz, &mut h, &mut extra);
        if let Some(i) = h.iter().position(|v| !v.is_finite()) {
            return Err(MetricsError::NonFiniteResponse {
                f_hz,
                channel: ResponseChannel::Axle(i % n),
            });
        }
        if let Some(k) = extra.iter().position(|v| !v.is_finite()) {
            return Err(MetricsError::NonFiniteResponse {
                f_hz,
                channel: ResponseChannel::Extra(k % n_extra),
            });
        }
        out.iter_mut().for_each(|o| *o = 0.0);
        for hs in h.chunks_exact(n) {
            for i in 0..n {
                let dls: Complex64 = w[i].iter().zip(hs).map(|(wk, hk)| hk * wk).sum();
                out[i] += dls.norm_sqr() * g;
                out[n + i] += hs[i].norm_sqr() * g;
            }
        }
        if n_extra > 0 {
            for es in extra.chunks_exact(n_extra) {
                for k in 0..n_extra {
                    out[2 * n + k] += es[k].norm_sqr() * g;
                }
            }
        }
        Ok(())
    };
    let q = integrate_fallible(
        integrand,
        n_channels,
        config.band.f_min_hz,
        config.band.f_max_hz,
        &config.hints_hz,
        &config.quad,
    )?;

    let axles: Vec<SpectralAxleMetrics> = (0..n)
        .map(|i| {
            let f0 = static_loads_n[i];
            let var_f = q.values[n + i];
            let var_dls = q.values[i];
            let sigma = var_f.max(0.0).sqrt();
            let dlc = sigma / f0;
            let dlsc = var_dls.max(0.0).sqrt();
            SpectralAxleMetrics {
                static_load_n: f0,
                force_variance_n2: var_f,
                force_variance_abs_error_n2: q.abs_errors[n + i],
                force_sigma_n: sigma,
                dlc,
                dlc_percent: 100.0 * dlc,
                road_stress_factor: road_stress_factor(dlc),
                dls_variance: var_dls,
                dls_variance_abs_error: q.abs_errors[i],
                dlsc,
                dlsc_percent: 100.0 * dlsc,
            }
        })
        .collect();
    let extra = (0..n_extra)
        .map(|k| ChannelVariance {
            variance: q.values[2 * n + k],
            abs_error: q.abs_errors[2 * n + k],
        })
        .collect();
    let max_dlsc = axles.iter().map(|a| a.dlsc).fold(0.0, f64::max);
    Ok(SpectralMetrics {
        band: config.band,
        axles,
        extra,
        max_dlsc,
        max_dlsc_percent: 100.0 * max_dlsc,
        status: q.status,
    })
}
