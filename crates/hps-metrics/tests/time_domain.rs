//! Time-domain metrics against closed forms, exact formulas and sampling
//! statistics.

use hps_metrics::{
    dls_histories, percentile, road_stress_factor, time_domain_metrics, MetricsError,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Standard normal samples by Box–Muller (independent of any distribution crate).
fn gaussian(rng: &mut ChaCha8Rng, k: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(k + 1);
    while out.len() < k {
        let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
        let u2: f64 = rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        out.push(r * c);
        out.push(r * s);
    }
    out.truncate(k);
    out
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// F_i = F_i0 + a_i ξ_i with ξ_1, ξ_2 independent white N(0, 1), k = 1e5.
/// First-order closed form (MODEL §3.10): δDLS_1 = 2 (f_1 F_20 − F_10 f_2)/S0²,
/// so σ_DLS = 2 sqrt(F_20² a_1² + F_10² a_2²) / S0². The sample standard
/// deviation of k iid Gaussian values has relative standard error 1/sqrt(2k)
/// = 0.22 %; the neglected second-order terms change σ_DLS by O(DLC²) ≈ 2e-4.
/// Tolerance 1 % ≈ 4.5 standard errors.
#[test]
fn dlsc_of_gaussian_history_matches_first_order_closed_form() {
    let (f10, f20) = (80e3, 100e3);
    let (a1, a2) = (800.0, 1500.0);
    let k = 100_000;
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let f1: Vec<f64> = gaussian(&mut rng, k).iter().map(|x| f10 + a1 * x).collect();
    let f2: Vec<f64> = gaussian(&mut rng, k).iter().map(|x| f20 + a2 * x).collect();
    let m = time_domain_metrics(&[f1, f2], &[f10, f20]).unwrap();
    let s0 = f10 + f20;
    let dlsc_ref = 2.0 * ((f20 * a1).powi(2) + (f10 * a2).powi(2)).sqrt() / (s0 * s0);
    let tol = 0.01;
    for ax in &m.axles {
        assert!(rel(ax.dlsc, dlsc_ref) < tol, "{} vs {dlsc_ref}", ax.dlsc);
        assert!((ax.dlsc_percent - 100.0 * ax.dlsc).abs() < 1e-12);
    }
    // n = 2: DLS_2 = 2 − DLS_1, so both DLSC are equal (to round-off).
    assert!(rel(m.axles[0].dlsc, m.axles[1].dlsc) < 1e-10);
    assert_eq!(m.max_dlsc, m.axles[0].dlsc.max(m.axles[1].dlsc));
    // DLC_i = a_i / F_i0, same 1/sqrt(2k) sampling error.
    assert!(rel(m.axles[0].dlc, a1 / f10) < tol);
    assert!(rel(m.axles[1].dlc, a2 / f20) < tol);
    // Mean within 4 standard errors a/sqrt(k); LSC from means n F_i0 / S0 to
    // the same order (4 a / (sqrt(k) F0) ≈ 1e-4).
    assert!((m.axles[0].mean_force_n - f10).abs() < 4.0 * a1 / (k as f64).sqrt());
    assert!((m.axles[0].lsc - 2.0 * f10 / s0).abs() < 2e-4);
    // 95th percentile: F0 + 1.644854 a (standard normal quantile); the
    // quantile's standard error is sqrt(p(1−p)/k)/φ(1.645) a = 6.7e-3 a;
    // tolerance 4 of them.
    let q = f20 + 1.644_853_6 * a2;
    assert!((m.axles[1].p95_force_n - q).abs() < 4.0 * 6.7e-3 * a2);
    // Peak and impact factor are consistent; with 1e5 samples the max of a
    // standard normal lies in about [3.7, 5.0].
    let z = (m.axles[1].peak_force_n - f20) / a2;
    assert!((3.7..5.0).contains(&z), "{z}");
    assert_eq!(
        m.axles[1].dynamic_impact_factor,
        m.axles[1].peak_force_n / f20
    );
}

/// Σ_i DLS_i(t) = n at every sample (to 1e-12), and for n = 3 the per-axle
/// DLSC are reported separately.
#[test]
fn dls_sums_to_group_size_at_every_sample() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let k = 5_000;
    let forces: Vec<Vec<f64>> = [50e3, 90e3, 120e3]
        .iter()
        .map(|&f0| {
            (0..k)
                .map(|_| f0 * (0.3 + 1.4 * rng.random::<f64>()))
                .collect()
        })
        .collect();
    let dls = dls_histories(&forces).unwrap();
    for j in 0..k {
        let s: f64 = dls.iter().map(|d| d[j]).sum();
        assert!((s - 3.0).abs() < 1e-12, "sample {j}: {s}");
    }
    let m = time_domain_metrics(&forces, &[50e3, 90e3, 120e3]).unwrap();
    assert_eq!(m.axles.len(), 3);
    let sum_lsc: f64 = m.axles.iter().map(|a| a.lsc).sum();
    assert!((sum_lsc - 3.0).abs() < 1e-12);
    let sum_dls_mean: f64 = m.axles.iter().map(|a| a.dls_mean).sum();
    assert!((sum_dls_mean - 3.0).abs() < 1e-12);
}

/// A constant history: DLSC = DLC = 0, stress factor 1, LSC = n c_i / Σ c,
/// impact factor c_i / F_i0, percentile c_i.
#[test]
fn constant_history_gives_zero_dlsc_and_lsc_from_loads() {
    let c = [70e3, 110e3];
    let f0 = [80e3, 100e3];
    let h: Vec<Vec<f64>> = c.iter().map(|&v| vec![v; 1000]).collect();
    let m = time_domain_metrics(&h, &f0).unwrap();
    for (i, ax) in m.axles.iter().enumerate() {
        assert!(ax.dlsc.abs() < 1e-14, "{}", ax.dlsc);
        assert!(ax.dlc.abs() < 1e-14);
        assert!((ax.road_stress_factor - 1.0).abs() < 1e-14);
        assert!((ax.lsc - 2.0 * c[i] / (c[0] + c[1])).abs() < 1e-14);
        assert!((ax.dls_mean - ax.lsc).abs() < 1e-14);
        assert_eq!(ax.peak_force_n, c[i]);
        assert_eq!(ax.p95_force_n, c[i]);
        assert!((ax.dynamic_impact_factor - c[i] / f0[i]).abs() < 1e-15);
    }
}

/// Exact (nonlinear) DLSC: F_1 alternates between A and B, F_2 is constant C,
/// so DLS_1 takes the two values 2A/(A+C), 2B/(B+C) equally often and its
/// population standard deviation is half their difference.
#[test]
fn square_wave_dlsc_matches_exact_two_level_formula() {
    let (a, b, c) = (40e3, 140e3, 90e3);
    let f1: Vec<f64> = (0..1000).map(|j| if j % 2 == 0 { a } else { b }).collect();
    let f2 = vec![c; 1000];
    let m = time_domain_metrics(&[f1, f2], &[90e3, 90e3]).unwrap();
    let exact = 0.5 * (2.0 * b / (b + c) - 2.0 * a / (a + c));
    assert!(rel(m.axles[0].dlsc, exact) < 1e-12);
    assert!(rel(m.axles[1].dlsc, exact) < 1e-12);
    // σ(F_1) = (B − A)/2 exactly; DLC = σ / F0.
    assert!(rel(m.axles[0].dlc, 0.5 * (b - a) / 90e3) < 1e-12);
}

/// Type-7 percentile of 1..=10 (in shuffled order): h = 9 p, so the 95th
/// percentile is 9 + 0.55 = 9.55 (NumPy `percentile(range(1, 11), 95)`), the
/// median 5.5, p = 0 the minimum and p = 1 the maximum.
#[test]
fn percentile_of_known_sequence() {
    let data = [7.0, 3.0, 10.0, 1.0, 5.0, 9.0, 2.0, 8.0, 6.0, 4.0];
    assert!((percentile(&data, 0.95).unwrap() - 9.55).abs() < 1e-12);
    assert!((percentile(&data, 0.5).unwrap() - 5.5).abs() < 1e-12);
    assert!((percentile(&data, 0.25).unwrap() - 3.25).abs() < 1e-12);
    assert_eq!(percentile(&data, 0.0).unwrap(), 1.0);
    assert_eq!(percentile(&data, 1.0).unwrap(), 10.0);
    assert_eq!(percentile(&[4.2], 0.95).unwrap(), 4.2);
    assert_eq!(percentile(&[], 0.5), Err(MetricsError::EmptySample));
    assert_eq!(
        percentile(&data, 1.5),
        Err(MetricsError::InvalidPercentile { p: 1.5 })
    );
    assert!(matches!(
        percentile(&[1.0, f64::NAN], 0.5),
        Err(MetricsError::NonFiniteSample { index: 1, .. })
    ));
}

/// 1 + 6 D² + 3 D⁴ = E[(1 + D ξ)⁴] for ξ ~ N(0, 1); the reference is the
/// 3-point Gauss–Hermite rule (nodes 0, ±√3, weights 2/3, 1/6, 1/6), exact
/// for polynomials of degree ≤ 5.
#[test]
fn road_stress_factor_is_gaussian_fourth_moment() {
    for d in [0.0, 0.05, 0.1, 0.3, 1.0] {
        let s3 = 3.0_f64.sqrt();
        let gh = 2.0 / 3.0 + ((1.0 + d * s3).powi(4) + (1.0 - d * s3).powi(4)) / 6.0;
        assert!((road_stress_factor(d) - gh).abs() < 1e-13 * gh, "{d}");
    }
    assert!((road_stress_factor(0.1) - 1.0603).abs() < 1e-15);
}

/// Bad input is a typed error naming the value, never a panic.
#[test]
fn invalid_input_is_reported() {
    let ok = vec![1.0e4; 4];
    let r = time_domain_metrics(std::slice::from_ref(&ok), &[1e4]);
    assert_eq!(r, Err(MetricsError::TooFewAxles { n: 1 }));
    let r = time_domain_metrics(&[ok.clone(), vec![1e4; 3]], &[1e4, 1e4]);
    assert_eq!(
        r,
        Err(MetricsError::LengthMismatch {
            axle: 1,
            len: 3,
            expected: 4
        })
    );
    let r = time_domain_metrics(&[Vec::new(), Vec::new()], &[1e4, 1e4]);
    assert_eq!(r, Err(MetricsError::EmptyHistory { axle: 0 }));
    let r = time_domain_metrics(&[ok.clone(), ok.clone()], &[1e4, -5.0]);
    assert_eq!(
        r,
        Err(MetricsError::NonPositiveStaticLoad {
            axle: 1,
            value: -5.0
        })
    );
    let r = time_domain_metrics(&[ok.clone(), ok.clone()], &[1e4]);
    assert_eq!(
        r,
        Err(MetricsError::AxleCountMismatch {
            histories: 2,
            static_loads: 1
        })
    );
    let r = time_domain_metrics(&[vec![1.0, -2.0], vec![1.0, 1.0]], &[1.0, 1.0]);
    assert_eq!(
        r,
        Err(MetricsError::NonPositiveGroupForce {
            sample: 1,
            value: -1.0
        })
    );
    let r = time_domain_metrics(&[vec![1.0, f64::INFINITY], vec![1.0, 1.0]], &[1.0, 1.0]);
    assert!(matches!(
        r,
        Err(MetricsError::NonFiniteForce {
            axle: 0,
            sample: 1,
            ..
        })
    ));
}

/// Lateral load transfer, closed form: left `F_L0 + a sin t`, right
/// `F_R0 − a sin t` over whole periods gives the static value
/// `(F_L0 − F_R0)/(F_L0 + F_R0)`, mean equal to it and σ `√2 a / S0`
/// (the population σ of `2 a sin t / S0` over a period).
#[test]
fn lateral_transfer_matches_the_closed_form() {
    let (fl, fr, a) = (52e3, 48e3, 3e3);
    let k = 4000;
    let t = |j: usize| std::f64::consts::TAU * j as f64 / k as f64;
    let left: Vec<f64> = (0..k).map(|j| fl + a * t(j).sin()).collect();
    let right: Vec<f64> = (0..k).map(|j| fr - a * t(j).sin()).collect();
    let m = hps_metrics::lateral_transfer(&left, &right, [fl, fr]).unwrap();
    let s0 = fl + fr;
    assert!((m.static_fraction - 0.04).abs() < 1e-15);
    assert!((m.mean_fraction - 0.04).abs() < 1e-12);
    let want = 2f64.sqrt() * a / s0;
    assert!(
        (m.sigma_fraction - want).abs() < 1e-12 * want,
        "{}",
        m.sigma_fraction
    );
    assert!(hps_metrics::lateral_transfer(&left, &right[..10], [fl, fr]).is_err());
    assert!(hps_metrics::lateral_transfer(&left, &right, [fl, 0.0]).is_err());
}
