//! Tests of the linearisation against independent references: central
//! finite differences of the nonlinear right-hand side, closed-form limits,
//! and the ranges MODEL.md §5 gives for the paper's truck.

use faer::Mat;
use hps_linear::{jacobian_fd, linearise, modes, ModeKind, OutputSet, ValveLinearisation};
use hps_model::{Model, Vehicle};

fn paper() -> Vehicle {
    Vehicle::from_json_str(include_str!("../../../fixtures/saglam2016.json")).unwrap()
}

/// Every option of MODEL.md §3 switched on: floating-piston mass and friction,
/// seal friction, tyre damping, conductor inertance.
fn everything_on(mut v: Vehicle) -> Vehicle {
    for u in &mut v.units {
        u.floating_piston.mass_kg = 2.0;
        u.floating_piston.friction.force_n = 150.0;
        u.floating_piston.friction.smoothing_velocity_m_per_s = 0.02;
        u.seal_friction.force_n = 300.0;
        u.seal_friction.smoothing_velocity_m_per_s = 0.02;
    }
    for a in &mut v.axles {
        a.tyre.damping_n_s_per_m = 1500.0;
    }
    v.with_inertance(true)
}

/// A four-axle truck with a tridem joined by two conductors that share the
/// middle unit: exercises the general (several algebraic flows) path.
fn tridem() -> Vehicle {
    let mut v = paper();
    let mut s = v.axles[2].clone();
    s.name = "S".into();
    s.position_m = 6.41;
    v.axles.push(s);
    let mut u = v.units[2].clone();
    u.name = "S".into();
    u.axle = "S".into();
    v.units.push(u);
    let mut c = v.conductors[0].clone();
    c.name = "RS".into();
    c.from = "R".into();
    c.to = "S".into();
    c.diameter_m = 0.015;
    v.conductors.push(c);
    v.groups[0].axles.push("S".into());
    v
}

/// Step per state for the finite differences: 1e-10 of the state's natural
/// scale. MODEL.md §3.4: q|q| is not twice differentiable at zero flow, so
/// ordinary steps would see the turbulent term; 1e-10 keeps its effect
/// below 1e-6 while rounding (relative 1e-16 of the static forces) stays
/// far below too.
fn fd_step(model: &Model) -> impl Fn(usize) -> f64 + '_ {
    let area = model.units[0].area;
    move |j| 1e-10 * if model.layout.is_volume(j) { area } else { 1.0 }
}

/// Largest entry-wise error of `fd` against `an`, relative to the largest
/// entry of the matrix after scaling rows and columns to the states'
/// natural units (so m³ and m columns compare fairly).
fn scaled_error(
    an: &Mat<f64>,
    fd: &Mat<f64>,
    scale: &dyn Fn(usize) -> f64,
    col_scale: &dyn Fn(usize) -> f64,
) -> f64 {
    let mut max = 0.0f64;
    let mut err = 0.0f64;
    for i in 0..an.nrows() {
        for j in 0..an.ncols() {
            let s = col_scale(j) / scale(i);
            max = max.max((an[(i, j)] * s).abs());
            err = err.max(((an[(i, j)] - fd[(i, j)]) * s).abs());
        }
    }
    // An all-zero matrix (B1 without tyre damping) must be matched exactly.
    if max == 0.0 {
        err
    } else {
        err / max
    }
}

fn check_jacobian(v: &Vehicle) {
    let model = Model::new(v).unwrap();
    let lin = linearise(
        &model,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    let x0 = model.equilibrium();
    let na = model.axles.len();
    let jac = jacobian_fd(
        &model,
        &x0,
        &vec![0.0; na],
        &vec![0.0; na],
        &fd_step(&model),
    )
    .unwrap();
    let (ja, jz, jv) = (jac.x, jac.zr, jac.zr_dot);
    let step = fd_step(&model);
    let sc = |i: usize| step(i) * 1e10;
    let ss = &lin.state_space;
    let err_a = scaled_error(ss.a(), &ja, &sc, &sc);
    assert!(
        err_a < 1e-6,
        "{}: A vs central differences, scaled error {err_a:e}",
        v.name
    );
    // B of the shifted realisation is B0 + A B1 (crate docs); B1 is ∂f/∂ż_r.
    let err_b1 = scaled_error(&lin.b_velocity, &jv, &sc, &|_| 1.0);
    assert!(
        err_b1 < 1e-6,
        "{}: B1 vs central differences, scaled error {err_b1:e}",
        v.name
    );
    let b_fd = &jz + ss.a() * &jv;
    let err_b = scaled_error(ss.b(), &b_fd, &sc, &|_| 1.0);
    assert!(
        err_b < 1e-6,
        "{}: B vs central differences, scaled error {err_b:e}",
        v.name
    );
}

#[test]
fn jacobian_matches_central_differences_for_the_paper_truck() {
    check_jacobian(&paper());
    check_jacobian(&paper().unconnected());
}

#[test]
fn jacobian_matches_central_differences_with_every_option_on() {
    // Independent paths: the nonlinear mass-matrix solve vs the analytic network.
    check_jacobian(&everything_on(paper()));
    check_jacobian(&everything_on(paper()).unconnected());
}

/// The full vehicle (MODEL.md §6) with every option on: an independent
/// front axle with an anti-roll bar (the couple on its two strokes), solid
/// tandem axles, a bar on the rear one (body roll against axle roll), 53 %
/// of each axle's load on the left (lateral CG offset), and §3's options.
#[test]
fn jacobian_matches_central_differences_for_the_full_vehicle_with_every_option_on() {
    let mut v =
        Vehicle::from_json_str(include_str!("../../../fixtures/saglam2016-full.json")).unwrap();
    let f = &mut v.axles[0];
    f.kind = Some(hps_model::vehicle::AxleKind::Independent);
    f.unsprung_mass_kg = 350.0;
    f.roll_inertia_kg_m2 = None;
    f.anti_roll_bar_n_m_per_rad = Some(1.5e5);
    v.axles[2].anti_roll_bar_n_m_per_rad = Some(3e5);
    for a in &mut v.axles {
        a.left_load_fraction = Some(0.53);
    }
    // Connected units need equal static pressures: with the offset, only
    // same-side conductors (as in the fixture) keep them equal.
    check_jacobian(&everything_on(v));
}

#[test]
fn jacobian_matches_central_differences_for_a_tridem_with_two_conductors() {
    check_jacobian(&tridem());
}

#[test]
fn jacobian_matches_central_differences_with_every_conductor_law() {
    // MODEL.md §3.5a: all-regime friction (slope R_c at zero flow) with each
    // dynamics, on top of every other option; the weighting-function states
    // of `unsteady` are states of both the rhs and the linear model.
    use hps_model::{ConductorDynamics as D, ConductorFriction as F};
    for friction in [F::Laminar, F::AllRegime] {
        for dynamics in [D::QuasiSteady, D::Inertance, D::Unsteady] {
            let v = everything_on(paper()).with_conductor_law(Some(friction), Some(dynamics));
            check_jacobian(&v);
            check_jacobian(&paper().with_conductor_law(Some(friction), Some(dynamics)));
            check_jacobian(&tridem().with_conductor_law(Some(friction), Some(dynamics)));
        }
    }
}

#[test]
fn a_is_non_singular_and_connected_dc_gains_vanish() {
    for v in [paper(), paper().unconnected(), tridem()] {
        let model = Model::new(&v).unwrap();
        let lin = linearise(
            &model,
            &ValveLinearisation::Tangent,
            OutputSet::tyre_forces_only(),
        )
        .unwrap();
        let ss = &lin.state_space;
        let ev = ss.a().eigenvalues().unwrap();
        let max = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let min = ev.iter().map(|l| l.norm()).fold(f64::INFINITY, f64::min);
        assert!(
            min > 1e-6 * max,
            "{}: smallest |λ| {min:e} vs largest {max:e}",
            v.name
        );
        // DC gain −C A⁻¹ B + D.
        use faer::linalg::solvers::Solve;
        let dc = ss.d() - ss.c() * ss.a().partial_piv_lu().solve(ss.b());
        let kt_max = model.axles.iter().map(|a| a.k_t).fold(0.0, f64::max);
        if v.conductors.is_empty() {
            // Unconnected: statically indeterminate, finite non-zero diagonal
            // (MODEL.md §4.1: about 2e5 and 1e5 N/m for G22, G33).
            for i in 1..3 {
                assert!(
                    dc[(i, i)].abs() > 1e4 && dc[(i, i)].abs() < kt_max,
                    "G{0}{0}(0) = {1}",
                    i + 1,
                    dc[(i, i)]
                );
            }
        } else {
            // Connected: the equaliser makes the truck statically determinate,
            // so every tyre-force DC gain is exactly zero (MODEL.md §3.6).
            for i in 0..dc.nrows() {
                for j in 0..dc.ncols() {
                    assert!(
                        dc[(i, j)].abs() < 1e-6 * kt_max,
                        "{}: DC gain ({i},{j}) = {}",
                        v.name,
                        dc[(i, j)]
                    );
                }
            }
        }
    }
}

#[test]
fn unconnected_dc_gains_match_the_closed_form_of_a_rigid_body_on_springs() {
    // Closed form: at DC the body sits on three series springs
    // k_i = k_t k_s / (k_t + k_s); a road rise e_j under axle j gives tyre
    // forces ΔF = K_diag (I − P) e, with P the projection onto the rigid
    // body motions (heave, pitch) in the K-weighted sense.
    let model = Model::new(&paper().unconnected()).unwrap();
    let lin = linearise(
        &model,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    use faer::linalg::solvers::Solve;
    let ss = &lin.state_space;
    let dc = ss.d() - ss.c() * ss.a().partial_piv_lu().solve(ss.b());
    let k: Vec<f64> = model
        .axles
        .iter()
        .map(|a| {
            let ks = model.units[a.unit].gas_stiffness();
            a.k_t * ks / (a.k_t + ks)
        })
        .collect();
    let l: Vec<f64> = model.axles.iter().map(|a| a.lever).collect();
    // Body stiffness matrix in (z, θ) and coupling.
    let (k00, k01, k11) = (
        k.iter().sum::<f64>(),
        k.iter().zip(&l).map(|(k, l)| k * l).sum::<f64>(),
        k.iter().zip(&l).map(|(k, l)| k * l * l).sum::<f64>(),
    );
    let det = k00 * k11 - k01 * k01;
    for j in 0..3 {
        // Body response to road rise under j: [k00 k01; k01 k11] [z θ] = k_j [1 l_j].
        let (f0, f1) = (k[j], k[j] * l[j]);
        let z = (k11 * f0 - k01 * f1) / det;
        let th = (k00 * f1 - k01 * f0) / det;
        for i in 0..3 {
            let e = if i == j { 1.0 } else { 0.0 };
            let expected = k[i] * (e - z - l[i] * th);
            let got = dc[(i, j)];
            assert!(
                (got - expected).abs() < 1e-8 * k[i],
                "G{}{}(0) = {got}, closed form {expected}",
                i + 1,
                j + 1
            );
        }
    }
}

fn find(modes: &[hps_linear::Mode], kind: &ModeKind) -> hps_linear::Mode {
    modes
        .iter()
        .find(|m| &m.kind == kind)
        .cloned()
        .unwrap_or_else(|| panic!("no mode {kind:?} in {modes:#?}"))
}

#[test]
fn paper_modes_lie_in_the_model_md_ranges() {
    // MODEL.md §5: body bounce ≈ 1.5 Hz, pitch ≈ 1.9 Hz, wheel hop 9.4–10.5 Hz
    // (under the equivalent valve linearisation; here harmonic at 0.05 m/s).
    for v in [paper(), paper().unconnected()] {
        let model = Model::new(&v).unwrap();
        let lin = linearise(
            &model,
            &ValveLinearisation::harmonic_stroke_velocity(&model, 0.05),
            OutputSet::all(),
        )
        .unwrap();
        let ms = modes(&model, &lin).unwrap();
        let bounce = find(&ms, &ModeKind::BodyBounce).natural_hz;
        let pitch = find(&ms, &ModeKind::Pitch).natural_hz;
        assert!((1.3..1.7).contains(&bounce), "bounce {bounce} Hz");
        assert!((1.6..2.2).contains(&pitch), "pitch {pitch} Hz");
        for kind in [
            ModeKind::Hop("F".into()),
            ModeKind::GroupInPhase("tandem".into()),
            ModeKind::GroupAntiPhase("tandem".into()),
        ] {
            let f = find(&ms, &kind).natural_hz;
            assert!((9.0..11.0).contains(&f), "{kind:?} at {f} Hz");
        }
    }
}

#[test]
fn small_diameter_eigenvalues_tend_to_the_unconnected_ones() {
    // Limit case: G_c ∝ d⁴ → 0 decouples the units; every unconnected
    // eigenvalue reappears, plus one slow real conductor mode.
    let unc = Model::new(&paper().unconnected()).unwrap();
    let ev_u = linearise(&unc, &ValveLinearisation::Tangent, OutputSet::default())
        .unwrap()
        .state_space
        .a()
        .eigenvalues()
        .unwrap();
    let mut prev_err = f64::INFINITY;
    for d in [4e-3, 1e-3, 2.5e-4] {
        let con = Model::new(&paper().with_conductor_diameter(d).unwrap()).unwrap();
        let ev_c = linearise(&con, &ValveLinearisation::Tangent, OutputSet::default())
            .unwrap()
            .state_space
            .a()
            .eigenvalues()
            .unwrap();
        let err = ev_u
            .iter()
            .map(|lu| {
                ev_c.iter()
                    .map(|lc| (lc - lu).norm() / lu.norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        assert!(
            err < prev_err,
            "d = {d}: error {err:e} did not shrink (was {prev_err:e})"
        );
        prev_err = err;
    }
    assert!(
        prev_err < 1e-6,
        "at d = 0.25 mm the eigenvalues differ by {prev_err:e}"
    );
}

#[test]
fn anti_phase_hop_loses_damping_as_the_conductor_grows() {
    // MODEL.md §4.4 / §5: ζ ≈ 0.3 at 10 mm, ≈ 0.05 at 20 mm, ≈ 0.01 at 30 mm
    // under an equivalent (here harmonic, 0.05 m/s) valve linearisation.
    let zeta = |d: f64| {
        let model = Model::new(&paper().with_conductor_diameter(d).unwrap()).unwrap();
        let lin = linearise(
            &model,
            &ValveLinearisation::harmonic_stroke_velocity(&model, 0.05),
            OutputSet::default(),
        )
        .unwrap();
        find(
            &modes(&model, &lin).unwrap(),
            &ModeKind::GroupAntiPhase("tandem".into()),
        )
        .damping_ratio
    };
    let (z10, z20, z30) = (zeta(0.01), zeta(0.02), zeta(0.03));
    assert!(
        z10 > 0.15 && z20 < 0.1 && z30 < 0.03,
        "ζ = {z10}, {z20}, {z30}"
    );
    assert!(
        z10 > 2.0 * z20 && z20 > 2.0 * z30,
        "ζ = {z10}, {z20}, {z30}"
    );
}

#[test]
fn strut_force_output_equals_tyre_force_minus_unsprung_inertia() {
    // Second method: F_t − F_s = m_u z̈_u for every axle, from the outputs.
    let model = Model::new(&everything_on(paper())).unwrap();
    let lin = linearise(&model, &ValveLinearisation::Tangent, OutputSet::all()).unwrap();
    let ss = &lin.state_space;
    let x: Vec<f64> = (0..ss.n_states())
        .map(|i| ((i * 37 % 11) as f64 - 5.0) * 1e-3)
        .collect();
    let u = [1e-3, -2e-3, 5e-4];
    let y = |row: usize| -> f64 {
        (0..ss.n_states())
            .map(|j| ss.c()[(row, j)] * x[j])
            .sum::<f64>()
            + (0..3).map(|j| ss.d()[(row, j)] * u[j]).sum::<f64>()
    };
    let xdot: Vec<f64> = (0..ss.n_states())
        .map(|i| {
            (0..ss.n_states())
                .map(|j| ss.a()[(i, j)] * x[j])
                .sum::<f64>()
                + (0..3).map(|j| ss.b()[(i, j)] * u[j]).sum::<f64>()
        })
        .collect();
    // With tyre damping the velocity states are shifted: ż_u = v' + B1 z_r terms,
    // so z̈_u is the derivative of the velocity state (u̇ = 0 here).
    for (ai, a) in model.axles.iter().enumerate() {
        let ft = y(ss.output_index(&format!("F_t_{}", a.name)).unwrap());
        let fs = y(ss.output_index(&format!("F_s_{}", a.name)).unwrap());
        let acc = xdot[model.layout.n_coords() + model.layout.z_u(ai)];
        assert!(
            (ft - fs - a.m_u * acc).abs() < 1e-9 * ft.abs().max(fs.abs()),
            "axle {}: {ft} − {fs} vs {}",
            a.name,
            a.m_u * acc
        );
    }
}

#[test]
fn small_kerb_statics_equal_the_linear_dc_gain() {
    // Second method: the nonlinear off-design statics (hps-model) for a 0.1 mm
    // kerb under each axle equal DC gain × kerb of the linear model.
    use faer::linalg::solvers::Solve;
    use hps_model::{solve_statics, StaticCase};
    let model = Model::new(&paper().unconnected()).unwrap();
    let ss = linearise(
        &model,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap()
    .state_space;
    let dc = ss.d() - ss.c() * ss.a().partial_piv_lu().solve(ss.b());
    let h = 1e-4;
    for j in 0..3 {
        let s = solve_statics(&model, &StaticCase::kerb(&model, j, h)).unwrap();
        for i in 0..3 {
            let df = s.tyre_force[i] - model.axles[i].f_t0;
            assert!(
                (df - dc[(i, j)] * h).abs() < 1e-3 * (dc[(j, j)] * h).abs(),
                "kerb {j}, axle {i}: {df} vs {}",
                dc[(i, j)] * h
            );
        }
    }
}
