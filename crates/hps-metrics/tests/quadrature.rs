//! Adaptive Gauss–Kronrod quadrature against closed forms and exact
//! antiderivatives.

use hps_metrics::{integrate, MetricsError, QuadConfig};
use num_complex::Complex64;
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// |H(r)|² of a single-DOF resonance, H = 1/(1 − r² + 2jζr), r = f/f_n.
fn sdof_gain2(f: f64, f_n: f64, zeta: f64) -> f64 {
    let r = f / f_n;
    1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2))
}

/// Exact ∫_{f_a}^{f_b} |H(f/f_n)|² df by partial fractions:
/// 1 − r² + 2jζr = −(r − r1)(r − r2), r1,2 = jζ ± s, s = sqrt(1 − ζ²), so
/// |H|² = (1/4s²) Σ ±1/((r − a)(r − b)) over a ∈ {r1, r2}, b ∈ {r̄1, r̄2}, and
/// ∫ dr/((r − a)(r − b)) = (ln(r − a) − ln(r − b))/(a − b). The principal
/// logarithm is continuous along real r because Im(r − a) = ∓ζ never vanishes.
fn sdof_exact(f_a: f64, f_b: f64, f_n: f64, zeta: f64) -> f64 {
    let s = (1.0 - zeta * zeta).sqrt();
    let r1 = Complex64::new(s, zeta);
    let r2 = Complex64::new(-s, zeta);
    let prim = |r: f64, a: Complex64, b: Complex64| {
        let r = Complex64::new(r, 0.0);
        ((r - a).ln() - (r - b).ln()) / (a - b)
    };
    let term = |a: Complex64, b: Complex64| prim(f_b / f_n, a, b) - prim(f_a / f_n, a, b);
    let sum = term(r1, r1.conj()) - term(r1, r2.conj()) - term(r2, r1.conj()) + term(r2, r2.conj());
    assert!(sum.im.abs() < 1e-9 * sum.re.abs());
    f_n * sum.re / (4.0 * s * s)
}

/// ζ = 0.01 resonance at 10 Hz over [0, 1000 f_n] with a hint at f_n. The
/// closed form over 0…∞ is π f_n /(4ζ) (π ω_n/(4ζ) in rad/s); the tail beyond
/// 1000 f_n is f_n/(3·1000³) ≈ 4e-12 of it. Required: 1e-6 relative.
#[test]
fn sharp_resonance_matches_closed_form() {
    let (f_n, zeta) = (10.0, 0.01);
    let cfg = QuadConfig {
        rel_tol: 1e-9,
        ..QuadConfig::default()
    };
    let q = integrate(
        |f, out| out[0] = sdof_gain2(f, f_n, zeta),
        1,
        0.0,
        1000.0 * f_n,
        &[f_n],
        &cfg,
    )
    .unwrap();
    let exact = PI * f_n / (4.0 * zeta);
    assert!(q.status.converged);
    assert!(rel(q.values[0], exact) < 1e-6, "{} vs {exact}", q.values[0]);
    // The error estimate is honest: it bounds the true error.
    assert!((q.values[0] - exact).abs() <= q.abs_errors[0] + 4e-12 * exact);
    assert!(q.status.n_evals < 20_000, "{}", q.status.n_evals);
}

/// Without hints, over a band around the peak, ζ = 0.01 and ζ = 0.001,
/// against the exact antiderivative to 1e-6 relative.
#[test]
fn sharp_resonance_without_hint_matches_exact_antiderivative() {
    for (zeta, band) in [(0.01, (3.0, 25.0)), (0.001, (0.5, 40.0))] {
        let f_n = 9.5;
        let q = integrate(
            |f, out| out[0] = sdof_gain2(f, f_n, zeta),
            1,
            band.0,
            band.1,
            &[],
            &QuadConfig {
                rel_tol: 1e-9,
                ..QuadConfig::default()
            },
        )
        .unwrap();
        let exact = sdof_exact(band.0, band.1, f_n, zeta);
        assert!(q.status.converged);
        assert!(
            rel(q.values[0], exact) < 1e-6,
            "ζ {zeta}: {} vs {exact}",
            q.values[0]
        );
    }
}

/// The antiderivative reference itself agrees with the 0…∞ closed form
/// (limit case: a wide band from 0), to the size of the tail f_n/(3 R³).
#[test]
fn exact_antiderivative_reference_matches_infinite_band_limit() {
    let (f_n, zeta) = (2.0, 0.02);
    let exact = sdof_exact(0.0, 1e4 * f_n, f_n, zeta);
    assert!(rel(exact, PI * f_n / (4.0 * zeta)) < 1e-10);
}

/// Three smooth channels at once to 1e-10: ∫_0^π sin = 2, ∫_0^π e^{x/π} =
/// π(e − 1), ∫_0^π dx/(1 + x²) = atan π; plus an identically zero channel
/// (limit case: must converge, not exhaust the budget).
#[test]
fn smooth_channels_integrate_to_1e_10_in_one_pass() {
    let q = integrate(
        |x, out| {
            out[0] = x.sin();
            out[1] = (x / PI).exp();
            out[2] = 1.0 / (1.0 + x * x);
            out[3] = 0.0;
        },
        4,
        0.0,
        PI,
        &[],
        &QuadConfig {
            rel_tol: 1e-12,
            ..QuadConfig::default()
        },
    )
    .unwrap();
    let exact = [2.0, PI * (1f64.exp() - 1.0), PI.atan()];
    for c in 0..3 {
        assert!(rel(q.values[c], exact[c]) < 1e-10, "{c}: {}", q.values[c]);
    }
    assert_eq!(q.values[3], 0.0);
    assert!(q.status.converged);
    // The initial 8 pieces (120 evaluations) already suffice, or nearly.
    assert!(q.status.n_evals <= 300, "{}", q.status.n_evals);
}

/// Running out of budget is reported in the status, with the estimate and a
/// large error bound, not as an error or a panic.
#[test]
fn exhausted_budget_is_a_status_not_an_error() {
    let q = integrate(
        |f, out| out[0] = sdof_gain2(f, 9.5, 0.001),
        1,
        0.0,
        100.0,
        &[],
        &QuadConfig {
            max_evals: 150,
            ..QuadConfig::default()
        },
    )
    .unwrap();
    assert!(!q.status.converged);
    assert!(q.status.n_evals <= 150);
    assert!(q.abs_errors[0] > 1e-8 * q.values[0].abs());
}

#[test]
fn invalid_quadrature_input_is_reported() {
    let cfg = QuadConfig::default();
    let f = |_: f64, out: &mut [f64]| out[0] = 1.0;
    assert_eq!(
        integrate(f, 1, 2.0, 1.0, &[], &cfg),
        Err(MetricsError::InvalidBand { lo: 2.0, hi: 1.0 })
    );
    assert!(matches!(
        integrate(f, 1, 0.0, 1.0, &[0.5, f64::NAN], &cfg),
        Err(MetricsError::InvalidHint { index: 1, .. })
    ));
    let bad = QuadConfig {
        rel_tol: -1.0,
        ..QuadConfig::default()
    };
    assert_eq!(
        integrate(f, 1, 0.0, 1.0, &[], &bad),
        Err(MetricsError::InvalidQuadConfig {
            name: "rel_tol",
            value: -1.0
        })
    );
    let r = integrate(
        |x, out| {
            out[0] = 1.0;
            out[1] = if x > 0.7 { f64::NAN } else { 1.0 };
        },
        2,
        0.0,
        1.0,
        &[],
        &cfg,
    );
    assert!(matches!(
        r,
        Err(MetricsError::NonFiniteIntegrand { x, channel: 1, value }) if x > 0.7 && value.is_nan()
    ));
}
