//! Steady-state sinusoidal responses of the nonlinear model against the
//! frequency response of its linearisations (MODEL.md §3.4, §3.8).

use std::f64::consts::PI;

use hps_linear::{linearise, OutputSet, ValveLinearisation};
use hps_model::Model;
use hps_sim::{simulate, Event, RunStatus, SimSettings};

use crate::common::{fit, frf, model, response, sine_road, upper_eigenvalues};

/// Speed of the travelling sine, m/s (90 km/h): at 9.6 Hz the tandem axles
/// (C = 1.305 m apart) then see the road in anti-phase (MODEL.md §4.4).
const SPEED: f64 = 25.0;

/// Worst errors of one tangent comparison: (amplitude, phase in rad, residual),
/// each relative to the expected amplitude, and the largest turbulent-to-laminar
/// ratio k_v |q_v| / R_lam that any valve reached in the run.
fn tangent_errors(m: &Model, amp: f64, f: f64) -> (f64, f64, f64, f64) {
    // Motions of amp: atol far below them, so rtol governs.
    let settings = SimSettings {
        rtol: 1e-9,
        atol: 1e-6 * amp,
        sample_rate_hz: 400.0,
        ..SimSettings::default()
    };
    let lin = linearise(
        m,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    let ss = &lin.state_space;
    let modes = upper_eigenvalues(ss);
    let w = 2.0 * PI * f;
    let (road, u, t_full) = sine_road(m, amp, f, SPEED, 0.5);
    let r = simulate(m, &road, t_full + 3.0, &settings, &mut |_| {}).unwrap();
    assert_eq!(r.status, RunStatus::Finished);
    let expected = response(&frf(ss, w), &u);
    let turbulence = m
        .units
        .iter()
        .zip(&r.histories.valve_flow)
        .map(|(up, q)| up.valve.k_v * q.iter().fold(0.0f64, |a, b| a.max(b.abs())) / up.valve.r_lam)
        .fold(0.0, f64::max);
    let mut worst = (0.0f64, 0.0f64, 0.0f64, turbulence);
    for (i, ax) in m.axles.iter().enumerate() {
        let (y, res) = fit(
            &r.histories.time,
            &r.histories.tyre_force[i],
            t_full,
            w,
            &[1.0],
            &modes,
        );
        let e = expected[i];
        let (a, p, s) = (
            (y.norm() - e.norm()) / e.norm(),
            (y / e).arg(),
            res / e.norm(),
        );
        println!("  a={amp:e} m f={f} Hz {}: |Y| {:.4e} N, |G u| {:.4e} N, amp {a:+.1e}, phase {p:+.1e} rad, residual {s:.1e}", ax.name, y.norm(), e.norm());
        worst = (
            worst.0.max(a.abs()),
            worst.1.max(p.abs()),
            worst.2.max(s),
            worst.3,
        );
    }
    worst
}

/// Reference: the tangent linearisation (hps-linear) evaluated by a dense
/// complex solve, `Y_i = Σ_j G_ij(jω) U_j` for the travelling sine's delayed
/// inputs U_j.
///
/// The tangent model is nearly undamped (ζ ≈ 0.002–0.04), so the free
/// response a run starts with never dies in a short run. Rather than run for
/// minutes, the fit includes it exactly: the response of a linear system to a
/// sine is the forced phasor plus Σ c_k e^{λ_k t} over the eigenvalues of A
/// (from the same linear model), so a least-squares fit on that basis
/// separates the two, and its residual shows that the run is that linear
/// system.
///
/// At 1 µm (the brief) the tyre-force amplitudes agree within 1 % (the
/// brief's tolerance) at 1 and 3 Hz (measured ≤ 3e-4). At 9.6 Hz 1 µm is not
/// tangent any more: the front valve flow reaches k_v q̂ ≈ 0.8 R_lam near the
/// lightly damped front hop (10.1 Hz, ζ 0.006), and F is off by −3.2 % in
/// amplitude and −0.10 rad in phase (measured). So every frequency is also
/// run at 10 nm, where k_v |q_v| < 2e-2 R_lam throughout (measured peaks 3e-4,
/// 6e-4 and 1.5e-2 at 1, 3 and 9.6 Hz): the run is then the tangent model
/// to 1e-3 in amplitude and residual and 2e-3 rad in phase (measured worst:
/// 6e-4, 1.2e-3 rad, 7e-4, all at F, 9.6 Hz; ≤ 1e-5 at 1 and 3 Hz).
#[test]
fn tiny_sine_matches_the_tangent_frf() {
    for d in [Some(0.02), None] {
        let m = model(d);
        println!("d = {d:?}");
        for f in [1.0, 3.0] {
            let (amp_err, _, _, _) = tangent_errors(&m, 1e-6, f);
            assert!(
                amp_err <= 1e-2,
                "d={d:?} f={f}: 1 µm amplitude error {amp_err:e}"
            );
        }
        for f in [1.0, 3.0, 9.6] {
            let (amp_err, phase_err, res, turbulence) = tangent_errors(&m, 1e-8, f);
            println!("  10 nm, {f} Hz: max k_v |q_v| / R_lam = {turbulence:.1e}");
            assert!(
                turbulence < 2e-2,
                "d={d:?} f={f}: 10 nm is not tangent ({turbulence:e})"
            );
            assert!(
                amp_err <= 1e-3,
                "d={d:?} f={f}: 10 nm amplitude error {amp_err:e}"
            );
            assert!(
                phase_err <= 2e-3,
                "d={d:?} f={f}: 10 nm phase error {phase_err:e} rad"
            );
            assert!(res <= 1e-3, "d={d:?} f={f}: 10 nm residual {res:e}");
        }
    }
}

/// Reference: the harmonic (describing-function) linearisation at the valve
/// flow amplitudes the run itself produced, `R_eq = R_lam + 8/(3π) k_v q̂`
/// (MODEL.md §3.4), evaluated by a dense complex solve. The road amplitude
/// (5 mm at 1 Hz, 2 mm at 3 Hz, 1 mm at 9.6 Hz) makes the turbulent term
/// dominate (measured k_v q̂ = 30–140 R_lam) without lifting a tyre. q̂ is each valve flow's
/// fundamental, fitted with its 2nd and 3rd harmonics over the last second;
/// the tyre-force fundamentals are compared. Steady state is checked: the
/// fits over the last two 1 s windows agree to 5e-3. Tolerance 5 % (the
/// brief); what remains is the describing function's own error (the flows
/// are not pure sines). Measured: ≤ 0.04 % at 1 Hz; −2.6 … −1.1 % at 3 Hz;
/// +0.4 … +2.6 % at 9.6 Hz (d = 20 mm and unconnected).
#[test]
fn moderate_sine_matches_the_harmonic_frf_at_the_run_s_flow_amplitudes() {
    let settings = SimSettings {
        sample_rate_hz: 400.0,
        ..SimSettings::default()
    };
    for d in [Some(0.02), None] {
        let m = model(d);
        for (f, amp) in [(1.0, 5e-3), (3.0, 2e-3), (9.6, 1e-3)] {
            let w = 2.0 * PI * f;
            let (road, u, t_full) = sine_road(&m, amp, f, SPEED, 2.0);
            let t_end = t_full + if f < 2.0 { 8.0 } else { 4.0 };
            let r = simulate(&m, &road, t_end, &settings, &mut |_| {}).unwrap();
            assert_eq!(r.status, RunStatus::Finished);
            assert!(
                !r.events.iter().any(|e| matches!(e, Event::LiftOff { .. })),
                "{:?}",
                r.events.first()
            );
            let h = &r.histories;
            let window = |x: &[f64], t0: f64| {
                let k: Vec<usize> = (0..h.time.len())
                    .filter(|&k| h.time[k] >= t0 && h.time[k] < t0 + 1.0 - 1e-9)
                    .collect();
                let t: Vec<f64> = k.iter().map(|&k| h.time[k]).collect();
                let y: Vec<f64> = k.iter().map(|&k| x[k]).collect();
                fit(&t, &y, t0, w, &[1.0, 2.0, 3.0], &[]).0
            };
            let q_hat: Vec<f64> = h
                .valve_flow
                .iter()
                .map(|q| window(q, t_end - 1.0).norm())
                .collect();
            let lin = linearise(
                &m,
                &ValveLinearisation::Harmonic(q_hat.clone()),
                OutputSet::tyre_forces_only(),
            )
            .unwrap();
            let expected = response(&frf(&lin.state_space, w), &u);
            for (i, ax) in m.axles.iter().enumerate() {
                let y = window(&h.tyre_force[i], t_end - 1.0);
                let settled = (y - window(&h.tyre_force[i], t_end - 2.0)).norm() / y.norm();
                let e = expected[i];
                let amp_err = (y.norm() - e.norm()) / e.norm();
                let unit = &m.units[ax.unit];
                println!(
                    "d={d:?} f={f} Hz a={amp} m {}: k_v q̂/R_lam {:.0}, |Y| {:.1} N, |G u| {:.1} N, amp err {amp_err:+.4}, settled {settled:.0e}",
                    ax.name,
                    unit.valve.k_v * q_hat[ax.unit] / unit.valve.r_lam,
                    y.norm(),
                    e.norm()
                );
                assert!(
                    settled <= 5e-3,
                    "d={d:?} f={f} axle {}: not steady ({settled:e})",
                    ax.name
                );
                assert!(
                    amp_err.abs() <= 0.05,
                    "d={d:?} f={f} axle {}: amplitude error {amp_err}",
                    ax.name
                );
            }
        }
    }
}

/// The exact-impedance (Womersley) frequency response of the tangent model:
/// the inertance-form linearisation with one port per unsteady conductor
/// (`linearise_ports`), closed here by a dense scalar solve per frequency,
/// `G = G_yu − G_yw δ (1 + G_qw δ)⁻¹ G_qu`, `δ = Z(jω) − R_c − jω I_c`
/// (independent of hps-frf's port closure).
fn exact_z_tangent_frf(m: &Model, w: f64) -> faer::Mat<num_complex::Complex64> {
    let lin = hps_linear::linearise_ports(
        m,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    assert_eq!(lin.ports.len(), 1);
    let port = lin.ports[0];
    let g = frf(&lin.state_space, w);
    let delta = m.conductors[port.conductor].law.unsteady_excess(w);
    let na = m.axles.len();
    let k = delta / (1.0 + g[(port.output, port.input)] * delta);
    faer::Mat::from_fn(na, na, |i, j| {
        g[(i, j)] - g[(i, port.input)] * k * g[(port.output, j)]
    })
}

/// Unsteady conductor friction in the time domain (fitted weighting states,
/// stepped exactly outside the integrator) against the exact Womersley
/// impedance in the frequency domain (MODEL.md §3.5a; the spec's tolerance
/// 2 % at 1, 5 and 10 Hz). A 1 nm travelling sine keeps every valve in its
/// tangent regime even at 10 Hz, next to the front hop (ζ 0.006; at 10 nm
/// the front valve's turbulent term costs F 1.9 %, see
/// `tiny_sine_matches_the_tangent_frf`), so what remains is the fit of the
/// weighting function and the stepping of its states. d = 10 mm has the
/// stiffest terms (rates up to ~1e4 1/s). Measured: ≤ 1.3e-3 on the
/// connected axles M and R, ≤ 1.9e-3 on F at 10 Hz.
#[test]
fn unsteady_friction_run_matches_the_exact_impedance_frf() {
    use hps_model::ConductorDynamics;
    let amp = 1e-9;
    let settings = SimSettings {
        rtol: 1e-9,
        atol: 1e-6 * amp,
        sample_rate_hz: 400.0,
        ..SimSettings::default()
    };
    for d in [0.01, 0.02] {
        let v = crate::common::paper()
            .with_conductor_diameter(d)
            .unwrap()
            .with_conductor_law(None, Some(ConductorDynamics::Unsteady));
        let m = Model::new(&v).unwrap();
        let fitted = linearise(
            &m,
            &ValveLinearisation::Tangent,
            OutputSet::tyre_forces_only(),
        )
        .unwrap();
        // Free-response basis of the run: the fitted model's slow modes (the
        // fast weighting terms have died out before the fit window).
        let modes: Vec<_> = upper_eigenvalues(&fitted.state_space)
            .into_iter()
            .filter(|l| l.re > -60.0)
            .collect();
        for f in [1.0, 5.0, 10.0] {
            let w = 2.0 * PI * f;
            let (road, u, t_full) = sine_road(&m, amp, f, SPEED, 0.5);
            let r = simulate(&m, &road, t_full + 3.0, &settings, &mut |_| {}).unwrap();
            assert_eq!(r.status, RunStatus::Finished);
            let expected = response(&exact_z_tangent_frf(&m, w), &u);
            for (i, ax) in m.axles.iter().enumerate() {
                let (y, _) = fit(
                    &r.histories.time,
                    &r.histories.tyre_force[i],
                    t_full,
                    w,
                    &[1.0],
                    &modes,
                );
                let e = expected[i];
                let err = (y / e - 1.0).norm();
                println!(
                    "d = {d} m, {f} Hz, {}: |Y| {:.4e} N, |G u| {:.4e} N, |Y/Gu − 1| {err:.2e}",
                    ax.name,
                    y.norm(),
                    e.norm()
                );
                assert!(err <= 0.02, "d = {d}, {f} Hz, axle {}: {err:e}", ax.name);
            }
        }
    }
}
