//! The conductor law (MODEL.md §3.5a) against independent references:
//! Hagen–Poiseuille and Blasius (closed forms), central differences, a
//! second quadrature (composite Simpson on a different formula), and the
//! closed forms of the minor-loss term.

use std::f64::consts::PI;

use hps_model::{ConductorDynamics as Dynamics, ConductorFriction as Friction, ConductorLaw};

/// The paper's line: d = 20 mm, L = 2.5 m, oil ρ = 870 kg/m³, μ = 0.08 Pa s.
fn law(friction: Friction, d: f64) -> ConductorLaw {
    ConductorLaw::new(friction, Dynamics::QuasiSteady, d, 2.5, 1.5, 870.0, 0.08)
}

/// Flow (m³/s) at Reynolds number `re`.
fn flow_at(l: &ConductorLaw, re: f64) -> f64 {
    re * PI * l.diameter * l.mu / (4.0 * l.rho)
}

/// Composite Simpson on [a, b] with `n` (even) panels.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn churchill_is_hagen_poiseuille_in_laminar_flow() {
    // Reference: f = 64/Re (closed form); MODEL.md asks 1e-9 for Re <= 1000.
    for k in 0..=300 {
        let re = 10f64.powf(-3.0 + 6.0 * k as f64 / 300.0);
        let f = ConductorLaw::churchill_darcy(re);
        assert!(
            (f * re / 64.0 - 1.0).abs() < 1e-9,
            "Re = {re}: f Re/64 = {}",
            f * re / 64.0
        );
    }
}

#[test]
fn churchill_is_within_three_percent_of_blasius_in_turbulent_flow() {
    // Reference: Blasius f = 0.3164 Re^-0.25 for smooth pipes, Re 4e3–1e5.
    let mut worst = 0.0f64;
    for k in 0..=200 {
        let re = 4e3 * (1e5f64 / 4e3).powf(k as f64 / 200.0);
        let rel = ConductorLaw::churchill_darcy(re) / (0.3164 * re.powf(-0.25)) - 1.0;
        worst = worst.max(rel.abs());
    }
    assert!(worst < 0.03, "worst deviation from Blasius {worst}");
}

#[test]
fn all_regime_drop_is_continuous_and_strictly_increasing_across_the_transition() {
    // Dense sampling from Re 1 to 1e5 (1e5 points, log-spaced): every step up
    // in flow raises the drop, and no jump exceeds what the local slope
    // allows (continuity), secant >= R_c everywhere (the solver's bracket).
    let l = law(Friction::AllRegime, 0.02);
    let n = 100_000;
    let mut prev_q = 0.0;
    let mut prev_dp = 0.0;
    for k in 1..=n {
        let re = 10f64.powf(5.0 * k as f64 / n as f64);
        let q = flow_at(&l, re);
        let dp = l.pressure_drop(q);
        assert!(dp > prev_dp, "not increasing at Re = {re}");
        let bound = 1.01 * l.slope(q).max(l.slope(prev_q)) * (q - prev_q);
        assert!(dp - prev_dp <= bound, "jump at Re = {re}");
        assert!(
            dp / q >= l.r_c * (1.0 - 1e-12),
            "secant below R_c at Re = {re}"
        );
        assert_eq!(l.pressure_drop(-q), -dp, "odd at Re = {re}");
        prev_q = q;
        prev_dp = dp;
    }
    assert_eq!(l.slope(0.0), l.r_c);
}

#[test]
fn slope_and_potential_match_central_differences() {
    // Reference: central differences of pressure_drop (slope) and of the
    // potential (its derivative is the drop), step 1e-6 relative.
    for d in [0.005, 0.01, 0.02, 0.05] {
        let l = law(Friction::AllRegime, d);
        for re in [0.5, 50.0, 1500.0, 2300.0, 3000.0, 5600.0, 2e4, 1e5] {
            let q = flow_at(&l, re);
            let h = 1e-6 * q;
            let fd = (l.pressure_drop(q + h) - l.pressure_drop(q - h)) / (2.0 * h);
            let rel = (l.slope(q) / fd - 1.0).abs();
            assert!(
                rel < 1e-6,
                "d = {d}, Re = {re}: slope {} vs {fd}",
                l.slope(q)
            );
            let fd_pot = (l.potential(q + h) - l.potential(q - h)) / (2.0 * h);
            let rel = (fd_pot / l.pressure_drop(q) - 1.0).abs();
            assert!(rel < 1e-6, "d = {d}, Re = {re}: potential' {fd_pot}");
        }
    }
}

#[test]
fn harmonic_linearisation_matches_a_second_quadrature_and_the_minor_loss_closed_form() {
    // Reference 1: (1/(π q̂)) ∫₀^{2π} Δp(q̂ sin θ) sin θ dθ by composite
    // Simpson over the whole period (200 000 panels), 1e-7 relative.
    // Reference 2: the K term alone is k_m q|q|, whose describing function is
    // (8/(3π)) k_m q̂ (the valve's closed form), so the difference between
    // K = 1.5 and K = 0 must be exactly that (1e-9 relative).
    let l = law(Friction::AllRegime, 0.02);
    let l0 = ConductorLaw::new(
        Friction::AllRegime,
        Dynamics::QuasiSteady,
        0.02,
        2.5,
        0.0,
        870.0,
        0.08,
    );
    for re in [100.0, 2300.0, 5600.0, 3e4] {
        let qh = flow_at(&l, re);
        let r = l.harmonic_resistance(qh);
        let simpson_r = simpson(
            |t| l.pressure_drop(qh * t.sin()) * t.sin(),
            0.0,
            2.0 * PI,
            200_000,
        ) / (PI * qh);
        assert!(
            (r / simpson_r - 1.0).abs() < 1e-7,
            "Re {re}: {r} vs {simpson_r}"
        );
        let k_part = r - l0.harmonic_resistance(qh);
        let closed = 8.0 / (3.0 * PI) * l.k_m * qh;
        assert!(
            (k_part / closed - 1.0).abs() < 1e-9,
            "Re {re}: K part {k_part} vs {closed}"
        );
    }
    // Laminar: every linearisation is R_c (the law is linear).
    let lam = law(Friction::Laminar, 0.02);
    assert_eq!(lam.harmonic_resistance(1e-3), lam.r_c);
    assert_eq!(lam.stochastic_resistance(1e-3), lam.r_c);
}

#[test]
fn stochastic_linearisation_matches_stein_identity_and_the_minor_loss_closed_form() {
    // Reference 1: for Gaussian q, E[Δp'(q)] = E[q Δp(q)] / σ² (Stein's
    // identity): a different integrand (no derivative), by composite Simpson
    // over ±12 σ (400 000 panels), 1e-7 relative.
    // Reference 2: the K term's Gaussian equivalent √(8/π) k_m σ (closed form).
    let l = law(Friction::AllRegime, 0.01);
    let l0 = ConductorLaw::new(
        Friction::AllRegime,
        Dynamics::QuasiSteady,
        0.01,
        2.5,
        0.0,
        870.0,
        0.08,
    );
    for re in [50.0, 2300.0, 5600.0, 3e4] {
        let sigma = flow_at(&l, re);
        let r = l.stochastic_resistance(sigma);
        let density = |q: f64| (-0.5 * (q / sigma).powi(2)).exp() / (sigma * (2.0 * PI).sqrt());
        let stein = simpson(
            |q| q * l.pressure_drop(q) * density(q),
            -12.0 * sigma,
            12.0 * sigma,
            400_000,
        ) / (sigma * sigma);
        assert!((r / stein - 1.0).abs() < 1e-7, "Re {re}: {r} vs {stein}");
        let k_part = r - l0.stochastic_resistance(sigma);
        let closed = (8.0 / PI).sqrt() * l.k_m * sigma;
        assert!(
            (k_part / closed - 1.0).abs() < 1e-8,
            "Re {re}: K part {k_part} vs {closed}"
        );
    }
}

#[test]
fn impedances_reduce_to_the_quasi_steady_and_inertance_forms() {
    // Closed forms: quasi-steady Z = r_eq; inertance Z = r_eq + jω I_c;
    // unsteady Z → R_c as ω → 0 (the Womersley limit), and the excess over
    // the inertance form vanishes for the other dynamics.
    let mk = |dy| ConductorLaw::new(Friction::Laminar, dy, 0.02, 2.5, 1.5, 870.0, 0.08);
    let (qs, inert, unst) = (
        mk(Dynamics::QuasiSteady),
        mk(Dynamics::Inertance),
        mk(Dynamics::Unsteady),
    );
    let w = 2.0 * PI * 10.0;
    assert_eq!(qs.impedance(w, 3.0e8).re, 3.0e8);
    assert_eq!(qs.impedance(w, 3.0e8).im, 0.0);
    let z = inert.impedance(w, 3.0e8);
    assert_eq!(z.re, 3.0e8);
    assert!((z.im / (w * inert.line_inertance_pa_s2_per_m3) - 1.0).abs() < 1e-15);
    let z0 = unst.impedance(1e-6, unst.r_c);
    assert!((z0.re / unst.r_c - 1.0).abs() < 1e-9, "{z0}");
    assert_eq!(qs.unsteady_excess(w).norm(), 0.0);
    assert_eq!(inert.unsteady_excess(w).norm(), 0.0);
    assert_eq!(
        unst.n_weighting_states(),
        hps_model::womersley::WEIGHTING_TERMS.len()
    );
    assert_eq!(inert.n_weighting_states(), 0);
}
