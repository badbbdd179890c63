//! The full vehicle of MODEL.md §6 against its special case and closed
//! forms: the paper's truck as a full vehicle on identical tracks gives at
//! each wheel the half vehicle's tyre forces (FRFs, modes, spectral DLSC,
//! bump peaks); the roll stiffness of unit pairs, tyres and an anti-roll
//! bar; statics with a lateral CG offset balance forces and moments.

use hps_linear::{linearise, modes, OutputSet, ValveLinearisation};
use hps_model::{solve_statics, Model, StaticCase, Vehicle, G};
use hps_road::Coherence;
use hps_study::{
    bump_peaks, spectral_load_sharing, time_domain_load_sharing, BumpSettings, Design, Dynamics,
    ExactModel, RandomRoadProtocol, RoadSpectrum, ValveChoice,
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
    // The two lines' modes: the symmetric one (both sides' flows in phase)
    // is the half vehicle's conductor mode, the other is new.
    let conductor = |label: &str| {
        f.iter()
            .find(|m| m.kind.label() == label)
            .unwrap_or_else(|| panic!("{label} not in {labels:?}"))
    };
    let half_line = h.iter().find(|m| m.kind.label() == "conductor MR").unwrap();
    let in_phase = conductor("conductor MR-L + MR-R in phase");
    assert!(
        (in_phase.eigenvalue - half_line.eigenvalue).norm() <= 1e-9 * half_line.eigenvalue.norm()
    );
    let anti = conductor("conductor MR-L + MR-R anti-phase");
    assert!((anti.eigenvalue - half_line.eigenvalue).norm() > 1e-6 * half_line.eigenvalue.norm());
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
                &RoadSpectrum::reference(v)
                    .unwrap()
                    .with_coherence(Coherence::One),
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

/// Two tracks, the factorisation checked against linearity: with a constant
/// coherence ρ every output spectrum `|H_L|² + |H_R|² + 2ρ Re(H_L H_R*)` is
/// linear in ρ, so each variance at ρ = 0.3 is `0.7 V(0) + 0.3 V(1)` (to the
/// quadrature's 1e-6), although the sources carry `√(1 − ρ²)`. The valves
/// are fixed (tangent) so that ρ changes nothing else. Limit cases: on
/// identical tracks the symmetric truck has no lateral load transfer; on
/// uncorrelated ones it has, and the left tandem's DLSC changes (MODEL §6).
#[test]
fn two_track_spectra_are_linear_in_a_constant_coherence() {
    let full = Design::ConductorDiameter(0.02)
        .apply(&fixture("saglam2016-full.json"))
        .unwrap();
    let m = Model::new(&full).unwrap();
    let road = RoadSpectrum::reference(&full).unwrap();
    let run = |rho: f64| {
        let c = Coherence::Table(vec![(0.0, rho), (10.0, rho)]);
        spectral_load_sharing(
            &m,
            &road.with_coherence(c),
            &ValveChoice::Fixed(ValveLinearisation::Tangent),
            &Default::default(),
        )
        .unwrap()
    };
    let (r0, r1, r3) = (run(0.0), run(1.0), run(0.3));
    let mix = |a: f64, b: f64| 0.7 * a * a + 0.3 * b * b;
    for i in 0..r0.axles.len() {
        let (a, b, c) = (
            r0.axles[i].force_sigma_n,
            r1.axles[i].force_sigma_n,
            r3.axles[i].force_sigma_n,
        );
        assert!(
            (c * c - mix(a, b)).abs() <= 1e-6 * mix(a, b),
            "{}: {c} vs {}",
            r0.axles[i].name,
            mix(a, b).sqrt()
        );
    }
    for g in 0..r0.groups.len() {
        let (a, b, c) = (
            r0.groups[g].dlsc_percent,
            r1.groups[g].dlsc_percent,
            r3.groups[g].dlsc_percent,
        );
        assert!((c * c - mix(a, b)).abs() <= 1e-6 * mix(a, b), "{g}: {c}");
    }
    for k in 0..r0.lateral_transfer.len() {
        let (a, b, c) = (
            r0.lateral_transfer[k].sigma_percent,
            r1.lateral_transfer[k].sigma_percent,
            r3.lateral_transfer[k].sigma_percent,
        );
        assert!(b <= 1e-6 * a, "identical tracks, axle {k}: LLT sigma {b} %");
        assert!((c * c - mix(a, b)).abs() <= 1e-6 * mix(a, b), "{k}: {c}");
        assert!(r0.lateral_transfer[k].static_percent.abs() < 1e-9);
    }
    // ρ = 1 through the table equals ρ ≡ 1 (the one-source path).
    let one = spectral_load_sharing(
        &m,
        &road.with_coherence(Coherence::One),
        &ValveChoice::Fixed(ValveLinearisation::Tangent),
        &Default::default(),
    )
    .unwrap();
    let left = full
        .groups
        .iter()
        .position(|g| g.name == "tandem-left")
        .unwrap();
    let (a, b) = (one.groups[left].dlsc_percent, r1.groups[left].dlsc_percent);
    assert!((a - b).abs() <= 1e-6 * a, "{a} vs {b}");
    let c = r0.groups[left].dlsc_percent;
    assert!((c - a).abs() > 0.02 * a, "uncorrelated tracks: {c} vs {a}");
}

/// Two tracks in the time domain: the linear model on the synthesised
/// two-track road (isotropic coherence) against the spectral two-track
/// analysis under the same valve linearisation (the stochastic fixed point
/// on that road). Every bin of both synthesised tracks has the class's
/// power and the co-spectrum ρ G_d exactly, so the DLC and the lateral
/// load transfer σ (linear in the forces) agree to 1e-3 (what is left is
/// leakage of the 1000 m window, found about 1e-5); the DLSC, which the
/// time domain takes as the exact ratio n F_i / Σ F and the spectral
/// analysis to first order, to 2 % (found 0.1-0.5 %).
#[test]
fn two_track_time_domain_matches_the_spectral_analysis() {
    let full = Design::ConductorDiameter(0.02)
        .apply(&fixture("saglam2016-full.json"))
        .unwrap();
    let m = Model::new(&full).unwrap();
    let road = RoadSpectrum::reference(&full).unwrap();
    assert!(matches!(road.coherence, Coherence::Isotropic { .. }));
    let sp =
        spectral_load_sharing(&m, &road, &ValveChoice::default(), &Default::default()).unwrap();
    let valve = sp.stochastic.as_ref().unwrap().valve.clone();
    let td = time_domain_load_sharing(
        &m,
        &RandomRoadProtocol::new(&road, 11),
        &Dynamics::Linear(valve),
    )
    .unwrap();
    assert!(td.finished, "{}", td.status);
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    for (a, b) in sp.axles.iter().zip(&td.axles) {
        assert!(
            rel(b.dlc_percent, a.dlc_percent) < 1e-3,
            "{}: DLC time {} vs spectral {}",
            a.name,
            b.dlc_percent,
            a.dlc_percent
        );
    }
    for (a, b) in sp.groups.iter().zip(&td.groups) {
        assert!(
            rel(b.dlsc_percent, a.dlsc_percent) < 0.02,
            "{}: DLSC time {} vs spectral {}",
            a.name,
            b.dlsc_percent,
            a.dlsc_percent
        );
    }
    for (a, b) in sp.lateral_transfer.iter().zip(&td.lateral_transfer) {
        assert!(
            rel(b.sigma_percent, a.sigma_percent) < 1e-3,
            "{}: LLT time {} vs spectral {}",
            a.axle,
            b.sigma_percent,
            a.sigma_percent
        );
    }
}

/// Random-road DLSC (nonlinear): the full vehicle on identical tracks
/// gives the half vehicle's tandem DLSC, to the integrator's tolerance
/// (1e-6 relative at rtol 1e-9; 300 m of road).
#[test]
fn identical_tracks_give_the_half_vehicles_random_road_dlsc() {
    let (half, full) = (fixture("saglam2016.json"), fixture("saglam2016-full.json"));
    let d = Design::ConductorDiameter(0.02);
    let run = |v: &Vehicle| {
        let m = Model::new(&d.apply(v).unwrap()).unwrap();
        let road = RoadSpectrum::reference(v)
            .unwrap()
            .with_coherence(Coherence::One);
        let sim = hps_sim::SimSettings {
            rtol: 1e-9,
            ..Default::default()
        };
        let p = RandomRoadProtocol {
            length_m: 300.0,
            ..RandomRoadProtocol::new(&road, 5)
        };
        let td = time_domain_load_sharing(&m, &p, &Dynamics::Nonlinear(sim)).unwrap();
        assert!(td.finished, "{}", td.status);
        td
    };
    let (h, f) = (run(&half), run(&full));
    let a = h.groups[0].dlsc_percent;
    for name in ["tandem-left", "tandem"] {
        let g = full.groups.iter().position(|g| g.name == name).unwrap();
        let b = f.groups[g].dlsc_percent;
        assert!((a - b).abs() <= 1e-6 * a, "{name}: {a} vs {b}");
    }
}

/// The conductor sizing (optimiser) on the full vehicle: on identical
/// tracks the equal-weight optimum is the half vehicle's (both groups of
/// the full fixture, the four tandem wheels and the left tandem, share as
/// the half vehicle's tandem), to 10 µm of diameter (the optimiser stops
/// within 1 µm; the bump runs agree to the integrator's tolerance).
#[test]
fn identical_tracks_give_the_half_vehicles_conductor_sizing() {
    let (half, full) = (fixture("saglam2016.json"), fixture("saglam2016-full.json"));
    let h =
        hps_study::optimise_weighted(&half, &hps_study::SizingSettings::default(), 0.5).unwrap();
    let s = hps_study::SizingSettings {
        coherence: Some(Coherence::One),
        ..Default::default()
    };
    let f = hps_study::optimise_weighted(&full, &s, 0.5).unwrap();
    assert_eq!(f.status, hps_study::ScpStatus::Converged);
    let (dh, df) = (h.x[0], f.x[0]);
    assert!((dh - df).abs() < 1e-5, "half {dh} m vs full {df} m");
    let (a, b) = (h.measures.dynamic_percent, f.measures.dynamic_percent);
    assert!((a - b).abs() < 1e-4 * a, "DLSC {a} vs {b}");
}
