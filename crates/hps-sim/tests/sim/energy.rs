//! Energy conservation of the lossless truck (no valve, conductor or tyre losses).

use hps_model::{Model, G, P_ATM};
use hps_road::{Speed, SpeedBump};
use hps_sim::{bump_protocol, simulate, Event, RunStatus, SimSettings};

use crate::common::paper;

/// Total mechanical energy (J) at state `x` on a flat road, measured from the
/// static equilibrium (MODEL.md §3.1–3.3):
/// - kinetic: ½ M ż² + ½ I θ̇² + Σ ½ m_u ż_u²;
/// - each unit: the strut force is A_p P1 = A_p (P3 − P_atm) with ΔV_g = A_p δ
///   (unconnected), so its potential is ∫₀^ΔV (P3(v) − P_atm) dv
///   = P30 V30/(κ−1) [(V30/(V30−ΔV))^{κ−1} − 1] − P_atm ΔV;
/// - each tyre (z_r = 0, c_t = 0): F_t = F_t0 − k_t z_u, potential ½ k_t z_u² − F_t0 z_u;
/// - gravity: M g z + Σ m_u g z_u.
///
/// The linear terms cancel at the equilibrium (Σ F_0 = M g, zero moment,
/// F_0 = F_t0 − m_u g), so E(0) = 0 and dE/dt = 0 without losses.
fn energy(m: &Model, x: &[f64]) -> f64 {
    let lay = &m.layout;
    let v = |k: usize| x[lay.velocity_of_mech(k)];
    let mut e = 0.5 * m.body_mass * v(0).powi(2)
        + 0.5 * m.pitch_inertia * v(1).powi(2)
        + m.body_mass * G * x[0];
    for (ai, a) in m.axles.iter().enumerate() {
        let zu = x[lay.z_u(ai)];
        e += 0.5 * a.m_u * v(lay.z_u(ai)).powi(2);
        e += 0.5 * a.k_t * zu * zu - a.f_t0 * zu + a.m_u * G * zu;
        let u = &m.units[a.unit];
        let stroke = zu - x[0] - a.lever * x[1];
        let dv = u.area * stroke;
        // (V30/(V30−ΔV))^{κ−1} − 1 without cancellation.
        let g = &u.gas;
        let ratio_m1 = ((g.kappa() - 1.0) * -(-dv / g.v30()).ln_1p()).exp_m1();
        e += g.p30() * g.v30() / (g.kappa() - 1.0) * ratio_m1 - P_ATM * dv;
    }
    e
}

/// Reference: conservation of energy. With R_lam = k_v = 0, no conductor and
/// c_t = 0 nothing dissipates, so the energy left after the last axle leaves
/// a bump must stay constant while the truck rings on the flat road beyond.
/// Tolerance 1e-6 relative over 10 s (the brief), at the default settings;
/// tyres must not lift off.
#[test]
fn lossless_truck_conserves_energy_for_10_s() {
    let mut m = Model::new(&paper().unconnected()).unwrap();
    for u in &mut m.units {
        u.valve.r_lam = 0.0;
        u.valve.k_v = 0.0;
    }
    assert!(m.axles.iter().all(|a| a.c_t == 0.0) && m.conductors.is_empty());
    // A 3 cm bump at 5 km/h excites bounce and pitch (and the hops a little)
    // without lifting a tyre, even undamped.
    let v = Speed::from_kmh(5.0).unwrap();
    let (road, _) = bump_protocol(&m, SpeedBump::new(0.03, 1.0).unwrap(), v, 0.1, 0.0).unwrap();
    let t_exit = 0.1 + (m.axles[2].x + 1.0) / v.mps();
    let t_end = t_exit + 10.0;
    let drift = |s: SimSettings| {
        let r = simulate(&m, &road, t_end, &s, &mut |_| {}).unwrap();
        assert_eq!(r.status, RunStatus::Finished);
        assert!(
            !r.events.iter().any(|e| matches!(e, Event::LiftOff { .. })),
            "{:?}",
            r.events.first()
        );
        let h = &r.histories;
        let f_min = h
            .tyre_force
            .iter()
            .flatten()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        assert!(f_min > 0.0, "a tyre lifted off: min force {f_min} N");
        let ring: Vec<f64> = (0..h.time.len())
            .filter(|&k| h.time[k] >= t_exit)
            .map(|k| energy(&m, &h.state[k]))
            .collect();
        let e0 = ring[0];
        let worst = ring.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / e0;
        (e0, worst, f_min)
    };
    let (e0, worst, f_min) = drift(SimSettings::default());
    let (_, worst_tight, _) = drift(SimSettings {
        rtol: 1e-9,
        atol: 1e-12,
        ..SimSettings::default()
    });
    println!("rtol 1e-9: drift {worst_tight:.2e}");
    // Measured: E = 447 J after the bump; drift 8.7e-8 relative at the default
    // settings, 5.8e-10 at rtol 1e-9; min tyre force 22.2 kN.
    println!("energy {e0:.3} J, drift {worst:.2e}, min tyre force {f_min:.0} N");
    assert!(e0 > 1.0, "the bump must leave energy to conserve: {e0} J");
    assert!(worst <= 1e-6, "relative energy drift {worst:e}");
    // And it converges with the tolerance (a modelling error would not).
    assert!(
        worst_tight <= 1e-8,
        "relative energy drift at rtol 1e-9: {worst_tight:e}"
    );
}
