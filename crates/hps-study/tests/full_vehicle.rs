//! The full vehicle of MODEL.md §6 against its special case and closed
//! forms: the paper's truck as a full vehicle on identical tracks gives at
//! each wheel the half vehicle's tyre forces (FRFs, modes, spectral DLSC,
//! bump peaks); the roll stiffness of unit pairs, tyres and an anti-roll
//! bar; statics with a lateral CG offset balance forces and moments.

use hps_linear::{linearise, modes, OutputSet, ValveLinearisation};
use hps_model::{solve_statics, Model, StaticCase, Vehicle, G};
use hps_study::{
    bump_peaks, spectral_load_sharing, BumpSettings, Design, ExactModel, RoadSpectrum, ValveChoice,
};

fn fixture(name: &str) -> Vehicle {
    let p = format!("{}/../../fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    Vehicle::from_json_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// FRFs: the half vehicle's G_ij equals the full vehicle's response of
/// wheel (i, left) to the same road under both wheels of axle j,
/// `G_(iL)(jL) + G_(iL)(jR)`, to 1e-9 of the largest gain, for the paper's
/// designs (identical tracks excite neither roll nor warp).
#[test]
fn identical_tracks_give_the_half_vehicles_frfs() {
    let (half, full) = (fixture("saglam2016.json"), fixture("saglam2016-full.json"));
    let grid = hps_frf::FrequencyGrid::log_hz(0.2, 30.0, 120).unwrap();
    for d in Design::paper() {
        let frf = |v: &Vehicle| {
            let m = Model::new(&d.apply(v).unwrap()).unwrap();
            let e = ExactModel::new(
                &m,
                &ValveLinearisation::Tangent,
                OutputSet::tyre_forces_only(),
                None,
            )
            .unwrap();
            e.evaluator_for_grid(&grid).unwrap().sweep(&grid).unwrap()
        };
        let (h, f) = (frf(&half), frf(&full));
        let scale = (0..3)
            .flat_map(|i| (0..3).map(move |j| (i, j)))
            .flat_map(|(i, j)| h.get(i, j).iter().map(|g| g.norm()).collect::<Vec<_>>())
            .fold(0.0, f64::max);
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..grid.len() {
                    let g_full = f.get(2 * i, 2 * j)[k] + f.get(2 * i, 2 * j + 1)[k];
                    let g_right = f.get(2 * i + 1, 2 * j)[k] + f.get(2 * i + 1, 2 * j + 1)[k];
                    let g_half = h.get(i, j)[k];
                    assert!(
                        (g_full - g_half).norm() <= 1e-9 * scale,
                        "{} G{}{} at {} Hz: {g_full} vs {g_half}",
                        d.label(),
                        i + 1,
                        j + 1,
                        grid.freq_hz()[k]
                    );
                    assert!((g_right - g_half).norm() <= 1e-9 * scale);
                }
            }
        }
    }
}

/// Modes: every mode of the half vehicle is a (symmetric) mode of the full
/// one, to 1e-9 relative in frequency and damping ratio; the full one adds
/// roll, tramp and warp.
#[test]
fn the_half_vehicles_modes_are_symmetric_modes_of_the_full_one() {
    let (half, full) = (fixture("saglam2016.json"), fixture("saglam2016-full.json"));
    let ms = |v: &Vehicle| {
        let m = Model::new(v).unwrap();
        let l = linearise(
            &m,
            &ValveLinearisation::Tangent,
            OutputSet::tyre_forces_only(),
        )
        .unwrap();
        modes(&m, &l).unwrap()
    };
    let (h, f) = (ms(&half), ms(&full));
    for mh in &h {
        assert!(
            f.iter()
                .any(|mf| (mf.eigenvalue - mh.eigenvalue).norm() <= 1e-9 * mh.eigenvalue.norm()),
            "{} at {} Hz missing from the full vehicle",
            mh.kind.label(),
            mh.natural_hz
        );
    }
    let labels: Vec<String> = f.iter().map(|m| m.kind.label()).collect();
    for l in ["roll", "warp", "tramp F"] {
        assert!(labels.iter().any(|x| x == l), "{l} not in {labels:?}");
    }
}

/// Spectral DLSC of the left tandem (one side's group, the paper's) equals
/// the half vehicle's tandem DLSC under the stochastic linearisation at the
/// reference road, to 1e-9 relative (the fixed point sees the same flows
/// in every unit).
#[test]
fn identical_tracks_give_the_half_vehicles_spectral_dlsc() {
    let (half, full) = (fixture("saglam2016.json"), fixture("saglam2016-full.json"));
    for d in [Design::ConductorDiameter(0.02), Design::Unconnected] {
        let dlsc = |v: &Vehicle, group: &str| {
            let m = Model::new(&d.apply(v).unwrap()).unwrap();
            let r = spectral_load_sharing(
                &m,
                &RoadSpectrum::reference(v).unwrap(),
                &ValveChoice::default(),
                &Default::default(),
            )
            .unwrap();
            let g = v.groups.iter().position(|g| g.name == group).unwrap();
            r.groups[g].dlsc_percent
        };
        let (a, b) = (dlsc(&half, "tandem"), dlsc(&full, "tandem-left"));
        assert!((a - b).abs() <= 1e-9 * a, "{}: {a} vs {b}", d.label());
        // The four tandem wheels share as each side does.
        let c = dlsc(&full, "tandem");
        assert!((a - c).abs() <= 1e-9 * a, "{}: {a} vs {c}", d.label());
    }
}

/// Bump peaks (nonlinear): each left wheel peaks as the half vehicle's
/// axle, to the integrator's tolerance (1e-6 relative at rtol 1e-9).
#[test]
fn identical_tracks_give_the_half_vehicles_bump_peaks() {
    let (half, full) = (fixture("saglam2016.json"), fixture("saglam2016-full.json"));
    let mut s = BumpSettings::default();
    s.sim.rtol = 1e-9;
    let d = Design::ConductorDiameter(0.02);
    let (h, f) = (
        bump_peaks(&Model::new(&d.apply(&half).unwrap()).unwrap(), &d, &s).unwrap(),
        bump_peaks(&Model::new(&d.apply(&full).unwrap()).unwrap(), &d, &s).unwrap(),
    );
    for i in 0..3 {
        for side in 0..2 {
            let (a, b) = (h.axles[i].peak_kn, f.axles[2 * i + side].peak_kn);
            assert!(
                (a - b).abs() <= 1e-6 * a,
                "axle {i} side {side}: {a} vs {b}"
            );
        }
    }
}

/// Roll stiffness, closed form: the body-roll entry of the stiffness matrix
/// is `Σ_u k_gas y_u²` (unit pairs at ±t_unit/2) and a solid axle's roll
/// entry `Σ k_t y_t² + Σ k_gas y_u² + k_arb`, with the bar coupling them by
/// `−k_arb`; the roll mode lies at `√(K_eff / I_xx) / 2π` with each axle's
/// unit pair in series with its tyres (1 %: the axles' roll inertia and
/// the pitch coupling are left out of the closed form).
#[test]
fn roll_stiffness_matches_the_closed_form() {
    let mut v = fixture("saglam2016-full.json").unconnected();
    let k_arb = 2e5;
    v.axles[0].anti_roll_bar_n_m_per_rad = Some(k_arb);
    let m = Model::new(&v).unwrap();
    let l = linearise(
        &m,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    let k = &l.second_order.stiffness;
    let yu = 0.55;
    let kg: Vec<f64> = m.units.iter().map(|u| u.gas_stiffness()).collect();
    let body: f64 = kg.iter().map(|k| k * yu * yu).sum();
    assert!(
        (k[(2, 2)] - (body + k_arb)).abs() <= 1e-9 * body,
        "{} vs {}",
        k[(2, 2)],
        body + k_arb
    );
    // Front axle roll coordinate: index 4 (z, θ, φ, z_F, φ_F, …).
    let yt = 1.0;
    let front = 2.0 * 1e6 * yt * yt + 2.0 * kg[0] * yu * yu + k_arb;
    assert!(
        (k[(4, 4)] - front).abs() <= 1e-9 * front,
        "{} vs {front}",
        k[(4, 4)]
    );
    assert!(
        (k[(2, 4)] + 2.0 * kg[0] * yu * yu + k_arb).abs() <= 1e-9 * front,
        "{}",
        k[(2, 4)]
    );
    // The roll mode without the bar.
    let v0 = fixture("saglam2016-full.json").unconnected();
    let m0 = Model::new(&v0).unwrap();
    let l0 = linearise(
        &m0,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    let roll = modes(&m0, &l0)
        .unwrap()
        .into_iter()
        .find(|md| md.kind.label() == "roll")
        .unwrap();
    let series = |ktyre_roll: f64| {
        let pair = 2.0 * m0.units[0].gas_stiffness() * yu * yu;
        1.0 / (1.0 / pair + 1.0 / ktyre_roll)
    };
    let k_eff = series(2.0 * 1e6 * 1.0) + 2.0 * series(2.0 * 2e6 * 0.925 * 0.925);
    let f = (k_eff / 25000.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (roll.natural_hz - f).abs() <= 0.01 * f,
        "{} vs {f}",
        roll.natural_hz
    );
}

/// Statics with the left wheels carrying 55 % of each axle: the design
/// point balances vertical forces and the roll moment about the centre
/// line to 1e-9 of the weight (tyre forces at ±t_tyre/2, the sprung weight
/// at y_G), and the static solver finds it already solved.
#[test]
fn a_lateral_cg_offset_balances_forces_and_moments() {
    let mut v = fixture("saglam2016-full.json").unconnected();
    for a in &mut v.axles {
        a.left_load_fraction = Some(0.55);
    }
    let m = Model::new(&v).unwrap();
    assert!(m.y_g > 0.0);
    let s = solve_statics(&m, &StaticCase::design(&m)).unwrap();
    assert!(s.residual <= 1e-12, "{}", s.residual);
    let weight = (m.body_mass + v.axles.iter().map(|a| a.unsprung_mass_kg).sum::<f64>()) * G;
    let tyres: f64 = s.tyre_force.iter().sum();
    assert!(
        (tyres - weight).abs() <= 1e-9 * weight,
        "{tyres} vs {weight}"
    );
    let tracks: Vec<f64> = v.axles.iter().map(|a| a.tyre_track_m.unwrap()).collect();
    let moment: f64 = s
        .tyre_force
        .iter()
        .enumerate()
        .map(|(st, f)| f * if st % 2 == 0 { 0.5 } else { -0.5 } * tracks[st / 2])
        .sum::<f64>()
        - m.body_mass * G * m.y_g;
    assert!(moment.abs() <= 1e-9 * weight, "roll moment {moment} N m");
}

/// A split that leaves a strut pulling is refused, naming the field: the
/// fixture's front axle (tyre track 2.0 m, unit track 1.1 m, 7000 kg, 700 kg
/// axle) has a right strut load `½[(L − m g) − (y_t/y_u)(2f − 1) L]`, which
/// is negative from f = 0.7475 (by hand: 6300 kg = (2.0/1.1)(2f − 1) 7000 kg).
#[test]
fn a_split_that_leaves_a_strut_pulling_is_refused() {
    let mut v = fixture("saglam2016-full.json").unconnected();
    v.axles[0].left_load_fraction = Some(0.74);
    assert!(Model::new(&v).is_ok());
    v.axles[0].left_load_fraction = Some(0.76);
    let e = Model::new(&v).unwrap_err().to_string();
    assert!(
        e.contains("axles[0].left_load_fraction") && e.contains("FR"),
        "{e}"
    );
}
