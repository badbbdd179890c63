//! The conductor laws beyond the paper (MODEL.md §3.5a) in the frequency
//! domain and the stochastic fixed point, against independent references.

use std::f64::consts::PI;

use faer::c64;
use hps_linear::{linearise, OutputSet, ValveLinearisation};
use hps_model::{ConductorDynamics, ConductorFriction, Model, Vehicle};
use hps_study::*;

const FIXTURE: &str = include_str!("../../../fixtures/saglam2016.json");

fn vehicle(d: f64, friction: ConductorFriction, dynamics: ConductorDynamics) -> Vehicle {
    Vehicle::from_json_str(FIXTURE)
        .unwrap()
        .with_conductor_diameter(d)
        .unwrap()
        .with_conductor_law(Some(friction), Some(dynamics))
}

/// The linear model with the fitted weighting-function states (what the
/// time domain and `linearise --json` use) against the exact Womersley
/// impedance closed at the conductor's port (what FRFs and spectral DLSC
/// use): the spec's 1 % in magnitude and 1° in phase over 0.1–30 Hz, for
/// d = 10, 20, 30 mm, on every G_ij whose exact magnitude is at least 1e-3
/// of the largest entry at that frequency (the connected tandem's G vanish
/// at DC, where a relative comparison means nothing). The fitted set is
/// within 0.16 % of Z(jω) over α 0.1–50 (womersley tests), so the
/// responses may differ by about that, amplified near lightly damped poles.
#[test]
fn fitted_states_match_the_exact_impedance_response() {
    for d in [0.010, 0.020, 0.030] {
        let v = vehicle(d, ConductorFriction::Laminar, ConductorDynamics::Unsteady);
        let m = Model::new(&v).unwrap();
        let road = RoadSpectrum::reference(&v).unwrap();
        let fp = stochastic_linearisation(&m, &road, &StochasticSettings::default()).unwrap();
        let fitted = linearise(&m, &fp.valve, OutputSet::tyre_forces_only()).unwrap();
        assert!(
            fitted.state_space.n_states()
                > Model::new(&v.with_conductor_law(None, Some(ConductorDynamics::Inertance)))
                    .unwrap()
                    .n_states()
        );
        let exact = ExactModel::new(&m, &fp.valve, OutputSet::tyre_forces_only(), None).unwrap();
        assert_eq!(exact.n_ports(), 1);
        let ev_exact = exact.evaluator().unwrap();
        let ev_fit = hps_frf::FrfEvaluator::new(&fitted.state_space).unwrap();
        let na = m.axles.len();
        let (mut ge, mut gf) = (
            faer::Mat::<c64>::zeros(na, na),
            faer::Mat::<c64>::zeros(na, na),
        );
        let (mut worst_mag, mut worst_deg) = (0.0f64, 0.0f64);
        for k in 0..=400 {
            let f = 0.1 * 300f64.powf(k as f64 / 400.0);
            let w = 2.0 * PI * f;
            ev_exact.eval(w, &mut ge).unwrap();
            ev_fit.eval(w, &mut gf).unwrap();
            let big = (0..na)
                .flat_map(|i| (0..na).map(move |j| (i, j)))
                .map(|(i, j)| ge[(i, j)].norm())
                .fold(0.0, f64::max);
            for i in 0..na {
                for j in 0..na {
                    if ge[(i, j)].norm() < 1e-3 * big {
                        continue;
                    }
                    let r = gf[(i, j)] / ge[(i, j)];
                    worst_mag = worst_mag.max((r.norm() - 1.0).abs());
                    worst_deg = worst_deg.max(r.arg().abs().to_degrees());
                }
            }
        }
        println!("d = {d}: worst |G_fit/G_exact| − 1 = {worst_mag:.2e}, phase {worst_deg:.2e} deg");
        assert!(worst_mag <= 0.01, "d = {d}: magnitude {worst_mag}");
        assert!(worst_deg <= 1.0, "d = {d}: phase {worst_deg} deg");
    }
}

/// Limit case: a line whose α stays far below 1 over the band behaves
/// quasi-steadily, so the exact unsteady response tends to the inertance
/// form with the low-frequency inertance 4/3 I_c and resistance R_c
/// (Z/R_c = 1 + jα²/6 + α⁴/1152 + …). A thin 2 mm line has α ≤ 0.6 up to
/// 5 Hz: the exact response equals the inertance form's with I_c scaled by
/// 4/3 to within the α⁴ term (≤ 1e-4 of Z; tolerance 5e-3 of G).
#[test]
fn thin_line_tends_to_the_quasi_steady_limit() {
    let d = 0.002;
    let v_u = vehicle(d, ConductorFriction::Laminar, ConductorDynamics::Unsteady);
    let m_u = Model::new(&v_u).unwrap();
    let exact = ExactModel::new(
        &m_u,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
        None,
    )
    .unwrap()
    .evaluator()
    .unwrap();
    // Reference: the inertance form with ρ → 4/3 ρ in the inertance only,
    // i.e. the line length scaled so I_c is 4/3 larger while R_c is kept:
    // scale L by 4/3 and μ by 3/4.
    let mut v_i = vehicle(d, ConductorFriction::Laminar, ConductorDynamics::Inertance);
    v_i.conductors[0].length_m *= 4.0 / 3.0;
    v_i.oil.viscosity_pa_s *= 3.0 / 4.0;
    // The valves' laminar term depends on μ: keep it by scaling Re_c.
    for u in &mut v_i.units {
        u.valve.laminar_reynolds *= 4.0 / 3.0;
    }
    let m_i = Model::new(&v_i).unwrap();
    let lin_i = linearise(
        &m_i,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    let ev_i = hps_frf::FrfEvaluator::new(&lin_i.state_space).unwrap();
    let na = m_u.axles.len();
    let (mut ge, mut gi) = (
        faer::Mat::<c64>::zeros(na, na),
        faer::Mat::<c64>::zeros(na, na),
    );
    for f in [0.5, 1.0, 2.0, 3.5, 5.0] {
        let w = 2.0 * PI * f;
        assert!(m_u.conductors[0].law.womersley(w) < 0.6);
        exact.eval(w, &mut ge).unwrap();
        ev_i.eval(w, &mut gi).unwrap();
        for i in 0..na {
            for j in 0..na {
                let e = (gi[(i, j)] - ge[(i, j)]).norm() / ge[(i, j)].norm().max(1e-300);
                assert!(e < 5e-3, "{f} Hz G{}{}: {e}", i + 1, j + 1);
            }
        }
    }
}

/// The stochastic fixed point with all-regime friction carries the
/// conductor flow: at convergence its σ_q equals the σ of the conductor flow
/// recomputed by an independent route (the spectral integral of the exact
/// model's flow output through `valve_flow_sigma`), and the conductor's
/// R_eq = E[Δp'(q)] exceeds R_c (the law's secant and slope are ≥ R_c and
/// grow with the flow).
#[test]
fn all_regime_fixed_point_is_self_consistent_and_raises_the_line_resistance() {
    let v = vehicle(
        0.030,
        ConductorFriction::AllRegime,
        ConductorDynamics::Unsteady,
    );
    let m = Model::new(&v).unwrap();
    let road = RoadSpectrum::reference(&v).unwrap();
    let fp = stochastic_linearisation(&m, &road, &StochasticSettings::default()).unwrap();
    assert!(fp.converged, "{} iterations", fp.iterations);
    let nu = m.units.len();
    assert_eq!(fp.sigma_q_m3_per_s.len(), nu + 1);
    let (sigma_hat, _) =
        valve_flow_sigma(&m, &road, &fp.valve, &hps_metrics::QuadConfig::default()).unwrap();
    for (k, (s, h)) in fp.sigma_q_m3_per_s.iter().zip(&sigma_hat).enumerate() {
        assert!(
            (s / h - 1.0).abs() < 1e-3,
            "element {k}: σ {s} vs recomputed {h}"
        );
    }
    let law = &m.conductors[0].law;
    let r_eq = fp.resistance_pa_s_per_m3[nu];
    assert!(r_eq > law.r_c, "R_eq {r_eq} vs R_c {}", law.r_c);
    assert_eq!(r_eq, law.stochastic_resistance(fp.sigma_q_m3_per_s[nu]));
}

/// The paper's law leaves the fixed point exactly as it was: with laminar
/// conductors only the valves are iterated (the conductor's R_eq = R_c
/// whatever the flow), so the flow vector has one entry per unit.
#[test]
fn laminar_fixed_point_carries_valves_only() {
    let v = vehicle(
        0.020,
        ConductorFriction::Laminar,
        ConductorDynamics::QuasiSteady,
    );
    let m = Model::new(&v).unwrap();
    let road = RoadSpectrum::reference(&v).unwrap();
    let fp = stochastic_linearisation(&m, &road, &StochasticSettings::default()).unwrap();
    assert_eq!(fp.sigma_q_m3_per_s.len(), m.units.len());
}
