//! Time-domain load-sharing metrics of an axle group from sampled tyre-force
//! histories (MODEL §3.10): DLS, DLSC, DLC, peak and impact factor, 95th
//! percentile, road-stress factor, static LSC.

use crate::stats::{mean, percentile_in_place, road_stress_factor, std_about};
use crate::MetricsError;

/// Time-domain metrics of one axle of a group. Forces are total tyre forces
/// (static plus dynamic, N). Statistics are over the `k` samples given, with
/// the population (`1/k`) normalisation, as in the DLSC definition; uniform
/// sampling is assumed (the sample interval does not enter).
#[derive(Debug, Clone, PartialEq)]
pub struct AxleTimeMetrics {
    /// Static load `F_i0` as given (N).
    pub static_load_n: f64,
    /// Mean force `F̄_i` (N).
    pub mean_force_n: f64,
    /// Standard deviation `σ(F_i)` about the mean (N).
    pub std_force_n: f64,
    /// Peak (maximum) force (N).
    pub peak_force_n: f64,
    /// Minimum force (N); zero or below means tyre lift-off.
    pub min_force_n: f64,
    /// 95th-percentile force, linear interpolation between order statistics
    /// (see [`crate::percentile`]) (N).
    pub p95_force_n: f64,
    /// Dynamic impact factor `max F_i / F_i0` (dimensionless).
    pub dynamic_impact_factor: f64,
    /// Dynamic load coefficient `DLC_i = σ(F_i) / F_i0` (fraction).
    pub dlc: f64,
    /// `DLC_i` in %.
    pub dlc_percent: f64,
    /// Gaussian fourth-power road-stress factor `1 + 6 DLC² + 3 DLC⁴`
    /// (dimensionless).
    pub road_stress_factor: f64,
    /// Static load-sharing coefficient from the mean forces,
    /// `LSC_i = n F̄_i / Σ_k F̄_k` (dimensionless; 1 is perfect sharing).
    pub lsc: f64,
    /// Time mean of `DLS_i(t)` (dimensionless). Close to, but not equal to,
    /// `lsc` (mean of a ratio versus ratio of means).
    pub dls_mean: f64,
    /// Dynamic load-sharing coefficient
    /// `DLSC_i = sqrt((1/k) Σ_j (DLS_i(j) − mean DLS_i)²)` (fraction).
    pub dlsc: f64,
    /// `DLSC_i` in %.
    pub dlsc_percent: f64,
}

/// Time-domain metrics of an axle group of `n ≥ 2` axles.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupTimeMetrics {
    /// Number of samples `k` per history.
    pub n_samples: usize,
    /// Per-axle metrics, in the order of the input histories.
    pub axles: Vec<AxleTimeMetrics>,
    /// Largest `DLSC_i` over the group (fraction); for `n = 2` both axles have
    /// the same DLSC because `DLS_1 + DLS_2 = 2`.
    pub max_dlsc: f64,
    /// `max_dlsc` in %.
    pub max_dlsc_percent: f64,
}

/// Checks a group of force histories: `n ≥ 2`, non-empty, equal lengths,
/// finite samples. Returns the common length.
fn validate_histories<S: AsRef<[f64]>>(forces_n: &[S]) -> Result<usize, MetricsError> {
    let n = forces_n.len();
    if n < 2 {
        return Err(MetricsError::TooFewAxles { n });
    }
    let expected = forces_n[0].as_ref().len();
    for (axle, f) in forces_n.iter().enumerate() {
        let f = f.as_ref();
        if f.is_empty() {
            return Err(MetricsError::EmptyHistory { axle });
        }
        if f.len() != expected {
            return Err(MetricsError::LengthMismatch {
                axle,
                len: f.len(),
                expected,
            });
        }
        if let Some((sample, &value)) = f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(MetricsError::NonFiniteForce {
                axle,
                sample,
                value,
            });
        }
    }
    Ok(expected)
}

/// Dynamic load-sharing histories `DLS_i(t_j) = n F_i(t_j) / Σ_k F_k(t_j)`
/// (dimensionless), one vector per axle, from total tyre-force histories
/// `forces_n[i][j]` (N). By construction `Σ_i DLS_i(t_j) = n`.
///
/// # Errors
/// [`MetricsError::TooFewAxles`], [`MetricsError::EmptyHistory`],
/// [`MetricsError::LengthMismatch`], [`MetricsError::NonFiniteForce`], and
/// [`MetricsError::NonPositiveGroupForce`] if the group total is not positive
/// at some sample.
pub fn dls_histories<S: AsRef<[f64]>>(forces_n: &[S]) -> Result<Vec<Vec<f64>>, MetricsError> {
    let k = validate_histories(forces_n)?;
    let n = forces_n.len();
    let mut dls = vec![vec![0.0; k]; n];
    for j in 0..k {
        let total: f64 = forces_n.iter().map(|f| f.as_ref()[j]).sum();
        if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(MetricsError::NonPositiveGroupForce {
                sample: j,
                value: total,
            });
        }
        let scale = n as f64 / total;
        for (d, f) in dls.iter_mut().zip(forces_n) {
            d[j] = f.as_ref()[j] * scale;
        }
    }
    Ok(dls)
}

/// Time-domain load-sharing metrics of an axle group.
///
/// `forces_n[i]` is the total tyre-force history of axle `i` (N; equal
/// lengths, uniform sampling; the caller selects the analysed window), and
/// `static_loads_n[i]` its static load `F_i0` (N, positive), the reference for
/// DLC and the impact factor.
///
/// # Errors
/// Those of [`dls_histories`], plus [`MetricsError::AxleCountMismatch`] and
/// [`MetricsError::NonPositiveStaticLoad`].
pub fn time_domain_metrics<S: AsRef<[f64]>>(
    forces_n: &[S],
    static_loads_n: &[f64],
) -> Result<GroupTimeMetrics, MetricsError> {
    let n = forces_n.len();
    if n < 2 {
        return Err(MetricsError::TooFewAxles { n });
    }
    if static_loads_n.len() != n {
        return Err(MetricsError::AxleCountMismatch {
            histories: n,
            static_loads: static_loads_n.len(),
        });
    }
    crate::validate_static_loads(static_loads_n)?;
    let dls = dls_histories(forces_n)?;
    let k = dls[0].len();

    let means: Vec<f64> = forces_n.iter().map(|f| mean(f.as_ref())).collect();
    let sum_means: f64 = means.iter().sum();
    let mut work = vec![0.0; k];
    let mut axles = Vec::with_capacity(n);
    for i in 0..n {
        let f = forces_n[i].as_ref();
        let f0 = static_loads_n[i];
        let m = means[i];
        let sd = std_about(f, m);
        let peak = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min = f.iter().copied().fold(f64::INFINITY, f64::min);
        work.copy_from_slice(f);
        let p95 = percentile_in_place(&mut work, 0.95);
        let dls_mean = mean(&dls[i]);
        let dlsc = std_about(&dls[i], dls_mean);
        let dlc = sd / f0;
        axles.push(AxleTimeMetrics {
            static_load_n: f0,
            mean_force_n: m,
            std_force_n: sd,
            peak_force_n: peak,
            min_force_n: min,
            p95_force_n: p95,
            dynamic_impact_factor: peak / f0,
            dlc,
            dlc_percent: 100.0 * dlc,
            road_stress_factor: road_stress_factor(dlc),
            lsc: n as f64 * m / sum_means,
            dls_mean,
            dlsc,
            dlsc_percent: 100.0 * dlsc,
        });
    }
    let max_dlsc = axles.iter().map(|a| a.dlsc).fold(0.0, f64::max);
    Ok(GroupTimeMetrics {
        n_samples: k,
        axles,
        max_dlsc,
        max_dlsc_percent: 100.0 * max_dlsc,
    })
}

/// Lateral load transfer of one axle (MODEL.md §6) over a window, as
/// fractions of the axle's static load `F_L0 + F_R0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralTransferMetrics {
    /// `(F_L0 − F_R0) / (F_L0 + F_R0)`.
    pub static_fraction: f64,
    /// Mean of `(F_L − F_R) / (F_L0 + F_R0)` over the window.
    pub mean_fraction: f64,
    /// Population standard deviation of the same.
    pub sigma_fraction: f64,
}

/// The lateral load transfer of an axle from its left and right tyre-force
/// histories (N) and static loads `[F_L0, F_R0]` (N).
///
/// # Errors
/// Those of [`time_domain_metrics`] for a group of the two wheels.
pub fn lateral_transfer(
    left_n: &[f64],
    right_n: &[f64],
    static_loads_n: [f64; 2],
) -> Result<LateralTransferMetrics, MetricsError> {
    validate_histories(&[left_n, right_n])?;
    crate::validate_static_loads(&static_loads_n)?;
    let sum0 = static_loads_n[0] + static_loads_n[1];
    let d: Vec<f64> = left_n
        .iter()
        .zip(right_n)
        .map(|(l, r)| (l - r) / sum0)
        .collect();
    let m = mean(&d);
    Ok(LateralTransferMetrics {
        static_fraction: (static_loads_n[0] - static_loads_n[1]) / sum0,
        mean_fraction: m,
        sigma_fraction: std_about(&d, m),
    })
}
