//! Vehicle-file validation, the design-point equilibrium and the valve law,
//! against closed forms.

use hps_model::model::monotone_root;
use hps_model::{Model, Vehicle, VehicleError, G, P_ATM};

const PAPER: &str = include_str!("../../../fixtures/saglam2016.json");

fn paper() -> Vehicle {
    Vehicle::from_json_str(PAPER).unwrap()
}

#[test]
fn equilibrium_balances_forces_and_moments() {
    for v in [paper(), paper().unconnected()] {
        let m = Model::new(&v).unwrap();
        // Closed form: per side M = 12 500 kg, M_s = 12 500 − 1 450 kg.
        assert!((m.body_mass - (12_500.0 - 1_450.0)).abs() < 1e-9);
        let ws = m.internals(&m.equilibrium(), &[0.0; 3], &[0.0; 3]).unwrap();
        let sum: f64 = ws.strut_force.iter().sum();
        let moment: f64 = m
            .axles
            .iter()
            .map(|a| a.lever * ws.strut_force[a.unit])
            .sum();
        let weight = m.body_mass * G;
        assert!(
            (sum - weight).abs() <= 1e-12 * weight,
            "ΣF = {sum}, M_s g = {weight}"
        );
        assert!(moment.abs() <= 1e-12 * weight * 5.0, "moment {moment}");
        // Tyre loads equal the design axle loads.
        for (a, va) in m.axles.iter().zip(&v.axles) {
            assert!((ws.tyre_force[a.unit] - va.static_load_kg * G).abs() < 1e-9);
        }
        // Residual |f(x0, 0)| relative to g.
        let mut dx = vec![0.0; m.n_states()];
        let mut w = m.workspace();
        m.rhs(&m.equilibrium(), &[0.0; 3], &[0.0; 3], &mut w, &mut dx)
            .unwrap();
        let res = dx.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(res <= 1e-9 * G, "residual {res}");
        // CG from moment balance of the strut loads (closed form).
        let f: Vec<f64> = v
            .axles
            .iter()
            .map(|a| (a.static_load_kg - a.unsprung_mass_kg) * G)
            .collect();
        let xg = (0.0 * f[0] + 3.8 * f[1] + 5.105 * f[2]) / f.iter().sum::<f64>();
        assert!((m.x_g - xg).abs() < 1e-12);
        // Static pressures: P30 = F0/A + P_atm.
        for u in &m.units {
            assert!((u.gas.p30() - (u.f0 / u.area + P_ATM)).abs() < 1e-6);
        }
    }
}

#[test]
fn floating_piston_weight_raises_the_static_gas_pressure() {
    // MODEL.md §3.3: the weight shifts P30 by M_fp g / A_p; P1 is unchanged.
    let mut v = paper();
    v.units[0].floating_piston.mass_kg = 3.0;
    let m = Model::new(&v).unwrap();
    let base = Model::new(&paper()).unwrap();
    assert!(
        (m.units[0].gas.p30() - base.units[0].gas.p30() - 3.0 * G / m.units[0].area).abs() < 1e-6
    );
    let ws = m.internals(&m.equilibrium(), &[0.0; 3], &[0.0; 3]).unwrap();
    assert!((ws.p1[0] - base.units[0].p10).abs() < 1e-6);
}

#[test]
fn gas_follows_the_polytropic_law() {
    // Closed form (1)–(3): P3 = P30 (V30 / (V30 − ΔV))^κ at a 10 mm stroke.
    let m = Model::new(&paper().unconnected()).unwrap();
    let mut x = m.equilibrium();
    x[m.layout.z_u(0)] = 0.01;
    let ws = m.internals(&x, &[0.0; 3], &[0.0; 3]).unwrap();
    let u = &m.units[0];
    let expected = u.gas.p30() * (u.gas.v30() / (u.gas.v30() - u.area * 0.01)).powf(u.gas.kappa());
    assert!((ws.p3_abs[0] - expected).abs() < 1e-9 * expected);
}

#[test]
fn valve_law_constants_match_model_md() {
    // MODEL.md §3.4: R_lam ≈ 1.6e6 Pa s/m³ (a 230 N s/m damper per unit).
    let m = Model::new(&paper()).unwrap();
    let v = &m.units[0].valve;
    assert!((v.r_lam - 1.556e6).abs() < 0.01e6, "R_lam = {}", v.r_lam);
    let c = v.r_lam * m.units[0].area.powi(2);
    assert!((c - 234.0).abs() < 5.0, "{c} N s/m");
    // k_v = ρ / (2 C_D² A_v²).
    assert!((v.k_v - 870.0 / (2.0 * 0.49 * 36e-10)).abs() < 1e-3 * v.k_v);
    // Harmonic and stochastic equivalents (closed forms).
    let q = 1e-3;
    assert!(
        (v.harmonic_resistance(q) - (v.r_lam + 8.0 / (3.0 * std::f64::consts::PI) * v.k_v * q))
            .abs()
            < 1e-6
    );
    assert!(
        (v.stochastic_resistance(q) - (v.r_lam + (8.0 / std::f64::consts::PI).sqrt() * v.k_v * q))
            .abs()
            < 1e-6
    );
}

#[test]
fn monotone_root_solves_the_valve_equation_without_dividing_by_sqrt() {
    // Inverse of Δp = R q + k q|q| in closed form, for pressures from 1e-3 Pa to 10 MPa.
    let (r, k) = (1.6e6, 2.5e11);
    for dp in [1e-3, 1.0, 1e3, 1e5, 1e7, -1e7, -2.0] {
        let q = monotone_root(
            |q| r * q + k * q * q.abs() - dp,
            |q| r + 2.0 * k * q.abs(),
            r,
            0.0,
        );
        let s = dp.signum();
        let exact = s * (-r + (r * r + 4.0 * k * dp.abs()).sqrt()) / (2.0 * k);
        assert!(
            (q - exact).abs() <= 1e-12 * exact.abs(),
            "Δp = {dp}: {q} vs {exact}"
        );
    }
}

#[test]
fn monotone_root_from_a_warm_start_finds_the_root_to_rounding() {
    use std::cell::Cell;
    // The algebraic conductor's residual: a laminar line between two valves
    // whose flows `ai − q` and `aj + q` change sign near the root (the kinks
    // of g'' that a quadratic-convergence shortcut misjudged by 1e-11; the
    // first case is a reviewer's reproducer). References: the residual is
    // at the rounding level of its terms (backward error 16 ε), and 300
    // bisections of the same g agree to 1e-13 (forward error; the rounding
    // zone of g is about 2e-14 of q wide).
    let cases = (0..400).map(|i| {
        let t = i as f64 / 400.0;
        (
            8.33e8,
            5.07e5,
            3.89e11,
            -3.5e-3 + 7e-3 * t,
            2e-3 * (5.0 * t).sin(),
            -8e6 + 1.6e7 * ((7.0 * t).sin() * 0.5 + 0.5),
        )
    });
    let reviewer = (
        833175989.2459813,
        506982.0475077305,
        389404078213.52734,
        -0.0035221402954768027,
        -1.066723992307145e-05,
        -7825227.250226973,
    );
    for (rc, r, k, ai, aj, p) in std::iter::once(reviewer).chain(cases) {
        let vp = |x: f64| r * x + k * x * x.abs();
        let vs = |x: f64| r + 2.0 * k * x.abs();
        let g = |q: f64| rc * q - (p + vp(ai - q)) + vp(aj + q);
        let dg = |q: f64| rc + vs(ai - q) + vs(aj + q);
        let (mut lo, mut hi) = (-1.0, 1.0);
        for _ in 0..300 {
            let mid = 0.5 * (lo + hi);
            if g(mid) < 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        let exact = 0.5 * (lo + hi);
        for guess in [
            0.0,
            exact * 1.3,
            exact - 1e-4,
            -exact,
            -9.735792654829399e-05,
        ] {
            let q = monotone_root(g, dg, rc + 2.0 * r, guess);
            let size = (rc * q).abs() + p.abs() + vp(ai - q).abs() + vp(aj + q).abs();
            assert!(
                g(q).abs() <= 16.0 * f64::EPSILON * size,
                "residual {} of {size} at q = {q} (guess {guess})",
                g(q)
            );
            assert!(
                (q - exact).abs() <= 1e-13 * exact.abs(),
                "{q} vs {exact} (guess {guess})"
            );
        }
    }
    // An affine g with its root at 0, from a warm start: the Newton step
    // lands on the bracket's end, which is the root (2 evaluations, not 200).
    let n = Cell::new(0);
    let q = monotone_root(
        |q| {
            n.set(n.get() + 1);
            2.0 * q
        },
        |_| 2.0,
        2.0,
        1e-3,
    );
    assert_eq!(q, 0.0);
    assert!(n.get() <= 3, "{} evaluations", n.get());
}

fn expect_value_error(text: &str, field: &str) {
    match Vehicle::from_json_str(text) {
        Err(VehicleError::Value { field: f, .. }) => assert_eq!(f, field),
        other => panic!("expected an error on {field}, got {other:?}"),
    }
}

#[test]
fn bad_vehicle_files_are_rejected_naming_the_field() {
    // Malformed JSON and unknown fields: serde's message with line and column.
    let err = Vehicle::from_json_str("{ \"name\": ").unwrap_err();
    assert!(matches!(err, VehicleError::Json(_)), "{err}");
    let unknown = PAPER.replacen("\"body\": {", "\"body\": {\n    \"colour\": 1,", 1);
    let err = Vehicle::from_json_str(&unknown).unwrap_err().to_string();
    assert!(err.contains("unknown field `colour`"), "{err}");
    // NaN is not JSON: rejected by the parser.
    let nan = PAPER.replacen(
        "\"pitch_inertia_kg_m2\": 31000.0",
        "\"pitch_inertia_kg_m2\": NaN",
        1,
    );
    assert!(matches!(
        Vehicle::from_json_str(&nan),
        Err(VehicleError::Json(_))
    ));
    // Zero or negative mass, area, volume.
    expect_value_error(
        &PAPER.replacen(
            "\"unsprung_mass_kg\": 350.0",
            "\"unsprung_mass_kg\": 0.0",
            1,
        ),
        "axles[0].unsprung_mass_kg",
    );
    expect_value_error(
        &PAPER.replacen(
            "\"piston_area_m2\": 0.012271846",
            "\"piston_area_m2\": -0.01",
            1,
        ),
        "units[0].piston_area_m2",
    );
    expect_value_error(
        &PAPER.replacen("\"gas_volume_m3\": 0.001416074", "\"gas_volume_m3\": 0", 1),
        "units[0].gas_volume_m3",
    );
    expect_value_error(
        &PAPER.replacen("\"from\": \"M\"", "\"from\": \"Q\"", 1),
        "conductors[0].from",
    );
    // A NaN through the API.
    let err = paper().with_conductor_diameter(f64::NAN).unwrap_err();
    assert!(
        err.to_string().contains("conductors[0].diameter_m = NaN"),
        "{err}"
    );
    let msg = Vehicle::from_json_str(&PAPER.replacen(
        "\"unsprung_mass_kg\": 350.0",
        "\"unsprung_mass_kg\": -1",
        1,
    ))
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("axles[0].unsprung_mass_kg = -1") && msg.contains("kg"),
        "{msg}"
    );
}

#[test]
fn connected_units_with_unequal_static_pressure_are_rejected() {
    let text = PAPER.replacen(
        "\"static_load_kg\": 4500.0",
        "\"static_load_kg\": 4700.0",
        1,
    );
    let v = Vehicle::from_json_str(&text).unwrap();
    match Model::new(&v) {
        Err(VehicleError::UnequalPressure {
            a, b, conductor, ..
        }) => {
            assert_eq!(
                (a.as_str(), b.as_str(), conductor.as_str()),
                ("M", "R", "MR")
            );
        }
        other => panic!("expected unequal pressure, got {other:?}"),
    }
    // The unconnected truck with the same loads is fine (statically indeterminate).
    assert!(Model::new(&v.unconnected()).is_ok());
}

#[test]
fn vehicle_round_trips_through_json() {
    let v = paper();
    assert_eq!(Vehicle::from_json_str(&v.to_json_string()).unwrap(), v);
}

mod statics {
    use super::*;
    use hps_model::{solve_statics, StaticCase};

    #[test]
    fn design_case_is_the_design_equilibrium() {
        let m = Model::new(&paper()).unwrap();
        let s = solve_statics(&m, &StaticCase::design(&m)).unwrap();
        assert_eq!(s.iterations, 0);
        assert!(s.coordinates.iter().all(|q| q.abs() < 1e-12));
    }

    #[test]
    fn a_payload_adds_its_weight_and_connected_units_keep_sharing_equally() {
        // Closed form: ΣF_t rises by exactly ΔM g; with the conductor the
        // tandem units keep equal pressure, so their tyre forces differ only
        // by the unsprung weights (equal here): LSC = 1.
        let m = Model::new(&paper()).unwrap();
        let case = StaticCase {
            road_heights_m: vec![0.0; 3],
            extra_mass_kg: 800.0,
            extra_mass_position_m: 4.5,
        };
        let s = solve_statics(&m, &case).unwrap();
        let total: f64 = s.tyre_force.iter().sum();
        let design: f64 = m.axles.iter().map(|a| a.f_t0).sum();
        assert!(
            (total - design - 800.0 * G).abs() < 1e-6 * design,
            "{total} vs {design}"
        );
        let lsc = s.lsc(&[1, 2]);
        assert!((lsc[0] - 1.0).abs() < 1e-9, "LSC {lsc:?}");
    }

    #[test]
    fn a_kerb_is_equalised_by_the_conductor_but_not_without_it() {
        let con = Model::new(&paper()).unwrap();
        let unc = Model::new(&paper().unconnected()).unwrap();
        let kerb = 0.05;
        let sc = solve_statics(&con, &StaticCase::kerb(&con, 1, kerb)).unwrap();
        let su = solve_statics(&unc, &StaticCase::kerb(&unc, 1, kerb)).unwrap();
        let (lc, lu) = (sc.lsc(&[1, 2]), su.lsc(&[1, 2]));
        assert!((lc[0] - 1.0).abs() < 1e-9, "connected LSC {lc:?}");
        assert!(
            lu[0] > 1.05,
            "unconnected LSC {lu:?}: the kerb axle should carry more"
        );
        // Limit case: for small kerbs the nonlinear statics become linear
        // (10x the kerb, 10x the force change, to the gas law's curvature);
        // hps-linear checks the same steps against the linear DC gain.
        let small = solve_statics(&unc, &StaticCase::kerb(&unc, 1, 1e-3)).unwrap();
        let tiny = solve_statics(&unc, &StaticCase::kerb(&unc, 1, 1e-4)).unwrap();
        for i in 0..3 {
            let d_small = small.tyre_force[i] - unc.axles[i].f_t0;
            let d_tiny = tiny.tyre_force[i] - unc.axles[i].f_t0;
            assert!(
                (d_small - 10.0 * d_tiny).abs() < 2e-3 * d_small.abs().max(1.0),
                "axle {i}: {d_small} vs {}",
                10.0 * d_tiny
            );
        }
    }

    #[test]
    fn bad_static_cases_are_rejected() {
        let m = Model::new(&paper()).unwrap();
        let mut c = StaticCase::design(&m);
        c.extra_mass_kg = f64::NAN;
        assert!(solve_statics(&m, &c)
            .unwrap_err()
            .to_string()
            .contains("extra_mass_kg = NaN"));
        let c = StaticCase {
            road_heights_m: vec![0.0; 2],
            ..StaticCase::design(&m)
        };
        assert!(solve_statics(&m, &c).is_err());
    }
}

/// The algebraic conductor flows of a vehicle with two separate networks
/// (a pair, and a tridem chain whose two conductors share the middle unit)
/// satisfy each conductor's own equation `Δp_c(q_c) = P1_from − P1_to`
/// (MODEL.md §3.6) at a state far from equilibrium and at one near rest
/// (flows of about 1e-9 m³/s, where the solver's step reaches its rounding
/// floor before a tolerance relative to the flows), for both friction laws:
/// the reference is the law itself, evaluated at the solver's flows.
#[test]
fn algebraic_conductor_networks_satisfy_the_conductor_equations() {
    let text = include_str!("../../../fixtures/six-axle-two-groups.json");
    let laws = [
        hps_model::ConductorFriction::Laminar,
        hps_model::ConductorFriction::AllRegime,
    ];
    for (friction, size) in laws.into_iter().flat_map(|f| [(f, 1.0), (f, 1e-7)]) {
        let v = Vehicle::from_json_str(text)
            .unwrap()
            .with_conductor_law(Some(friction), None);
        let m = Model::new(&v).unwrap();
        let mut x = m.equilibrium();
        // Deterministic, unequal perturbations of every state (velocities of
        // up to about 0.3 m/s drive flows well into the turbulent range).
        for (i, xi) in x.iter_mut().enumerate() {
            let s = ((i as f64 + 1.0) * 1.618_033_988_75).fract() - 0.5;
            *xi += size
                * if m.layout.is_volume(i) {
                    1e-6 * s
                } else {
                    0.02 * s
                };
        }
        let n_axles = m.axles.len();
        let zr_dot: Vec<f64> = (0..n_axles)
            .map(|a| size * 0.3 * (a as f64 - 2.5))
            .collect();
        let ws = m.internals(&x, &vec![0.0; n_axles], &zr_dot).unwrap();
        let mut largest_flow: f64 = 0.0;
        for (c, cd) in m.conductors.iter().enumerate() {
            let q = ws.conductor_flow[c];
            largest_flow = largest_flow.max(q.abs());
            let dp = ws.p1[cd.from] - ws.p1[cd.to];
            let r = cd.law.pressure_drop(q) - dp;
            // Tolerance: 1e-11 of the static pressure (the solver takes its
            // last Newton step once it is below 1e-8 of the flows, or near
            // rest of a piston's flow at 1 m/s, leaving an error of order
            // that step squared; a solver that stopped with that step untaken,
            // as a line search that cannot resolve the potential's decrease
            // does, leaves 5e-4 Pa, 1e-10 of the pressure, in the far state).
            assert!(
                r.abs() <= 1e-11 * ws.p1[cd.from].abs(),
                "{friction:?} conductor {}: residual {r:e} Pa of {dp:e}",
                cd.name
            );
        }
        assert!(
            largest_flow > 1e-4 * size,
            "the test state drives no flow ({largest_flow:e} m³/s)"
        );
    }
}
