//! Tests of hps-study at its public boundary, on the paper's fixture
//! (`fixtures/saglam2016.json`). Each test names where its reference comes
//! from and why its tolerance is what it is.

use std::f64::consts::PI;

use hps_linear::{linearise, modes, ModeKind, OutputSet};
use hps_metrics::QuadConfig;
use hps_model::{Model, Vehicle};
use hps_road::{RoadClass, Speed};
use hps_sim::SimSettings;
use hps_study::*;
use rayon::prelude::*;

const FIXTURE: &str = include_str!("../../../fixtures/saglam2016.json");

fn base() -> Vehicle {
    Vehicle::from_json_str(FIXTURE).expect("fixture parses")
}

fn model(design: Design) -> Model {
    Model::new(&design.apply(&base()).expect("design applies")).expect("model compiles")
}

fn at_kmh(kmh: f64) -> RoadSpectrum {
    RoadSpectrum::reference(&base())
        .expect("reference road")
        .at_speed(Speed::from_kmh(kmh).expect("speed"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The fixed point is self-consistent: σ_q recomputed at the final R_eq
/// equals the σ_q that produced it (to 1e-3, the brief's figure; the
/// iteration stops at 1e-8, so the actual agreement is far better). The
/// spectral integral itself is checked against an independent computation:
/// G(jω) by a dense complex LU per frequency (`hps_frf::evaluate_at`, not the
/// modal evaluator) and a composite Simpson rule on 40 001 points over the
/// band (spacing 3e-4 Hz, 300 points across the 0.1 Hz half-power width of
/// the least damped mode), to 1e-5 relative.
#[test]
fn stochastic_fixed_point_is_self_consistent() {
    let road = RoadSpectrum::reference(&base()).unwrap();
    for design in Design::paper() {
        let m = model(design);
        let fp = stochastic_linearisation(&m, &road, &StochasticSettings::default()).unwrap();
        assert!(
            fp.converged,
            "{}: {} iterations, last change {}",
            design.label(),
            fp.iterations,
            fp.last_relative_change
        );
        // Second method: MODEL §3.4's plain relaxation ("about 16
        // iterations") reaches the same fixed point as the Anderson-
        // accelerated default, which needs at most 10: both stop when R_eq
        // changes by less than 1e-8, so σ_q agrees to well within 1e-6.
        let plain = stochastic_linearisation(
            &m,
            &road,
            &StochasticSettings {
                anderson_memory: 0,
                ..StochasticSettings::default()
            },
        )
        .unwrap();
        assert!(
            (10..=25).contains(&plain.iterations) && fp.iterations <= 10,
            "{}: {} plain, {} accelerated iterations",
            design.label(),
            plain.iterations,
            fp.iterations
        );
        for (a, p) in fp.sigma_q_m3_per_s.iter().zip(&plain.sigma_q_m3_per_s) {
            assert!(
                rel(*a, *p) < 1e-6,
                "{}: σ_q {a} accelerated vs {p} plain",
                design.label()
            );
        }
        let (again, status) =
            valve_flow_sigma(&m, &road, &fp.valve, &QuadConfig::default()).unwrap();
        assert!(status.converged);
        for (a, s) in again.iter().zip(&fp.sigma_q_m3_per_s) {
            assert!(
                rel(*a, *s) < 1e-3,
                "{}: σ_q {a} recomputed vs {s}",
                design.label()
            );
        }
        // The equivalent resistance follows from σ_q by R_lam + √(8/π) k_v σ_q.
        for ((u, s), r) in m
            .units
            .iter()
            .zip(&fp.sigma_q_m3_per_s)
            .zip(&fp.resistance_pa_s_per_m3)
        {
            assert!(rel(u.valve.r_lam + (8.0 / PI).sqrt() * u.valve.k_v * s, *r) < 1e-12);
        }
    }

    // Independent quadrature of σ_q for the fixture (d = 20 mm).
    let m = model(Design::ConductorDiameter(0.020));
    let fp = stochastic_linearisation(&m, &road, &StochasticSettings::default()).unwrap();
    let lin = linearise(
        &m,
        &fp.valve,
        OutputSet {
            valve_flows: true,
            ..OutputSet::default()
        },
    )
    .unwrap();
    let (lo, hi) = road.band_hz();
    let n = 40_000;
    let h = (hi - lo) / n as f64;
    let na = m.axles.len();
    let mut var = vec![0.0; m.units.len()];
    for k in 0..=n {
        let f = lo + k as f64 * h;
        let w = 2.0 * PI * f;
        let g = hps_frf::evaluate_at(&lin.state_space, w).unwrap();
        let simpson = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        for (u, v) in var.iter_mut().enumerate() {
            let hq: num_complex::Complex64 = (0..na)
                .map(|j| {
                    g[(na + u, j)]
                        * num_complex::Complex64::from_polar(
                            1.0,
                            -w * m.axles[j].x / road.speed.mps(),
                        )
                })
                .sum();
            *v += simpson * h / 3.0 * hq.norm_sqr() * road.psd(f);
        }
    }
    for (v, s) in var.iter().zip(&fp.sigma_q_m3_per_s) {
        assert!(
            rel(v.sqrt(), *s) < 1e-5,
            "Simpson σ_q {} vs fixed point {s}",
            v.sqrt()
        );
    }
}

/// The linear model driven by the seeded road gives the spectral DLC and
/// DLSC within 5 % (MODEL §3.10). Reference: the time-domain run is an
/// independent computation (road synthesis, Dormand–Prince integration of
/// ẋ = Ax + Bz_r, sample statistics). The D-periodic road makes the sample
/// variance equal to the bin sum, so what remains is the bin sum against the
/// integral, the DLS ratio's second-order terms and the window mean; observed
/// agreement is better than 0.3 % for DLSC and 1e-3 for DLC. D = 1000 m: at 300 m the 0.083 Hz bins at
/// 90 km/h resolve the d = 30 mm anti-phase peak (half-power width 0.2 Hz)
/// too coarsely for the property to hold by design.
#[test]
fn linear_time_domain_matches_spectral() {
    let cases: Vec<(Design, f64)> = vec![
        (Design::ConductorDiameter(0.020), 90.0),
        (Design::ConductorDiameter(0.030), 90.0),
        (Design::Unconnected, 60.0),
        (Design::ConductorDiameter(0.010), 70.0),
    ];
    cases.par_iter().for_each(|&(design, kmh)| {
        let m = model(design);
        let road = at_kmh(kmh);
        let sp = spectral_load_sharing(&m, &road, &ValveChoice::default(), &QuadConfig::default())
            .unwrap();
        assert!(sp.quadrature_converged);
        let valve = sp.stochastic.as_ref().unwrap().valve.clone();
        let td = time_domain_load_sharing(
            &m,
            &RandomRoadProtocol::new(&road, 11),
            &Dynamics::Linear(valve),
        )
        .unwrap();
        assert!(td.finished, "{}", td.status);
        assert_eq!(
            td.n_samples,
            (1000.0 / road.speed.mps() * 200.0).round() as usize
        );
        let (s, t) = (sp.groups[0].dlsc_percent, td.groups[0].dlsc_percent);
        assert!(
            rel(t, s) < 0.05,
            "{} {kmh} km/h: DLSC time {t} % vs spectral {s} %",
            design.label()
        );
        for (a, b) in sp.axles.iter().zip(&td.axles) {
            assert!(
                rel(b.dlc_percent, a.dlc_percent) < 0.05,
                "{} {kmh}: DLC {} {} vs {}",
                design.label(),
                a.name,
                b.dlc_percent,
                a.dlc_percent
            );
        }
    });
}

/// With tyre damping the displacement→force map is improper (E = diag c_t);
/// the time domain adds E ż_r to the output, the spectral side jωE. Both must
/// still agree within 5 % (same reference and reasoning as above).
#[test]
fn linear_time_domain_matches_spectral_with_tyre_damping() {
    let mut v = base();
    for a in &mut v.axles {
        a.tyre.damping_n_s_per_m = 3000.0;
    }
    let m = Model::new(&v).unwrap();
    let road = at_kmh(90.0);
    let sp =
        spectral_load_sharing(&m, &road, &ValveChoice::default(), &QuadConfig::default()).unwrap();
    let valve = sp.stochastic.as_ref().unwrap().valve.clone();
    assert!(!linearise(&m, &valve, OutputSet::default())
        .unwrap()
        .state_space
        .is_proper());
    let td = time_domain_load_sharing(
        &m,
        &RandomRoadProtocol::new(&road, 3),
        &Dynamics::Linear(valve),
    )
    .unwrap();
    let (s, t) = (sp.groups[0].dlsc_percent, td.groups[0].dlsc_percent);
    assert!(rel(t, s) < 0.05, "DLSC time {t} % vs spectral {s} %");
    for (a, b) in sp.axles.iter().zip(&td.axles) {
        assert!(
            rel(b.dlc_percent, a.dlc_percent) < 0.05,
            "DLC {}: {} vs {}",
            a.name,
            b.dlc_percent,
            a.dlc_percent
        );
    }
    // Tyre damping lowers the tandem DLSC of the undamped fixture (10.8 % at
    // 90 km/h, see the test below): a sanity check that c_t entered at all.
    assert!(s < 10.0, "{s}");
}

/// The nonlinear model on the seeded class-A road against the spectral DLSC
/// under the stochastic linearisation at that speed: within 15 % (the
/// brief's tolerance for what is a statistical linearisation of q|q|, plus
/// the gas law and one seed). Figures found (seed 11, D = 1000 m), tandem
/// DLSC %, spectral / nonlinear (relative difference):
///
/// | design      | 60 km/h               | 90 km/h               |
/// |-------------|-----------------------|-----------------------|
/// | d = 10 mm   | 1.630 / 1.655 (1.6 %) | 3.661 / 3.792 (3.6 %) |
/// | d = 20 mm   | 2.265 / 2.258 (0.3 %) | 10.83 / 10.92 (0.8 %) |
/// | d = 30 mm   | 2.348 / 2.348 (0.0 %) | 24.27 / 24.34 (0.3 %) |
/// | unconnected | 1.524 / 1.570 (3.1 %) | 2.961 / 3.119 (5.3 %) |
///
/// The nonlinear DLSC is a little higher where the valves carry most of the
/// flow (unconnected, d = 10 mm): the Gaussian equivalent is exact only for
/// Gaussian flows, and the turbulent law makes the response less so.
#[test]
fn nonlinear_time_domain_close_to_stochastic_spectral() {
    let cases: Vec<(Design, f64)> = Design::paper()
        .into_iter()
        .flat_map(|d| [60.0, 90.0].map(|v| (d, v)))
        .collect();
    let found: Vec<(String, f64, f64, f64)> = cases
        .par_iter()
        .map(|&(design, kmh)| {
            let m = model(design);
            let road = at_kmh(kmh);
            let sp =
                spectral_load_sharing(&m, &road, &ValveChoice::default(), &QuadConfig::default())
                    .unwrap();
            let td = time_domain_load_sharing(
                &m,
                &RandomRoadProtocol::new(&road, 11),
                &Dynamics::Nonlinear(SimSettings::default()),
            )
            .unwrap();
            assert!(td.finished, "{}", td.status);
            (
                design.label(),
                kmh,
                sp.groups[0].dlsc_percent,
                td.groups[0].dlsc_percent,
            )
        })
        .collect();
    for (label, kmh, s, t) in &found {
        assert!(
            rel(*t, *s) < 0.15,
            "{label} {kmh} km/h: nonlinear {t} % vs spectral {s} %"
        );
    }
}

/// Table 3's findings (MODEL §4.3), spectral: DLSC rises with speed for
/// every design; at 90 km/h it rises with d and d = 30 mm is the worst; d =
/// 10 mm stays within 25 % of unconnected. Reference: the paper's Table 3
/// (shape, not digits). Values found here, % (60/70/80/90 km/h): d = 10 mm
/// 1.63 2.45 3.15 3.66; 20 mm 2.27 6.81 9.76 10.8; 30 mm 2.35 17.2 22.3 24.3;
/// unconnected 1.52 2.10 2.59 2.96 — 2–3× the paper at d = 20–30 mm from
/// 70 km/h, as MODEL §5 predicts for these start values.
#[test]
fn table3_findings_spectral() {
    let settings = Table3Settings {
        time_domain: false,
        ..Table3Settings::default()
    };
    let t = table3(&base(), &Design::paper(), &settings).unwrap();
    assert_eq!(t.cells.len(), 16);
    let dlsc = |d: usize, s: usize| t.cells[4 * d + s].spectral_dlsc_percent;
    for d in 0..4 {
        for s in 1..4 {
            assert!(
                dlsc(d, s) > dlsc(d, s - 1),
                "{}: {} then {}",
                t.cells[4 * d].design,
                dlsc(d, s - 1),
                dlsc(d, s)
            );
        }
        for s in 0..4 {
            let c = &t.cells[4 * d + s];
            assert!(c.stochastic_converged);
            assert_eq!(c.paper_dlsc_percent, Some(PAPER_TABLE3_PERCENT[d][s]));
        }
    }
    assert!(dlsc(0, 3) < dlsc(1, 3) && dlsc(1, 3) < dlsc(2, 3));
    assert!((0..4).all(|d| dlsc(2, 3) >= dlsc(d, 3)));
    for s in 0..4 {
        assert!(
            rel(dlsc(0, s), dlsc(3, s)) < 0.25,
            "speed {s}: d = 10 mm {} vs unconnected {}",
            dlsc(0, s),
            dlsc(3, s)
        );
    }
    // Serialisable for the CLI.
    let json = serde_json::to_string(&t).unwrap();
    assert!(json.contains("\"spectral_dlsc_percent\""));
}

/// Table 2's findings (MODEL §4.2), nonlinear bump at 5 km/h: unconnected,
/// the intermediate axle peaks more than 10 % above the rear (paper 81.4 vs
/// 65.7 kN); with d = 20 or 30 mm both peak within 3 % (paper 56.7/57.9,
/// 57.2/57.4); the front is unaffected (paper 46.6–46.8 kN; here a spread
/// below 1 kN). Found, kN (F, M, R): d = 10: 48.8 62.3 55.9; d = 20: 49.2
/// 56.3 56.3; d = 30: 49.2 55.9 55.7; unconnected: 48.8 76.4 63.4.
#[test]
fn table2_findings() {
    let t = table2(&base(), &Design::paper(), &BumpSettings::default()).unwrap();
    let peak = |d: usize, a: usize| t.rows[d].axles[a].peak_kn;
    assert!(t.rows.iter().all(|r| r.finished));
    assert!(
        peak(3, 1) > 1.10 * peak(3, 2),
        "unconnected M {} R {}",
        peak(3, 1),
        peak(3, 2)
    );
    for d in [1, 2] {
        assert!(
            rel(peak(d, 1), peak(d, 2)) < 0.03,
            "{}: M {} R {}",
            t.rows[d].design,
            peak(d, 1),
            peak(d, 2)
        );
    }
    let fronts: Vec<f64> = (0..4).map(|d| peak(d, 0)).collect();
    let spread = fronts.iter().cloned().fold(f64::MIN, f64::max)
        - fronts.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread < 1.0, "front peaks {fronts:?}");
    for (d, row) in t.rows.iter().enumerate() {
        for (a, ax) in row.axles.iter().enumerate() {
            assert_eq!(ax.paper_kn, Some(PAPER_TABLE2_KN[a][d]));
            assert!(
                (ax.difference_kn.unwrap() - (ax.peak_kn - PAPER_TABLE2_KN[a][d])).abs() < 1e-12
            );
        }
    }
    // MODEL §3.5: the Reynolds warning is real at d = 10 mm on the bump.
    assert!(
        t.rows[0].reynolds_above_laminar_limit,
        "{:?}",
        t.rows[0].max_reynolds
    );
    assert_eq!(t.rows[3].max_reynolds, None);
}

/// MODEL §5: under the stochastic linearisation at the reference road (class
/// A, 0.01–0.5 cycles/m, 90 km/h) the anti-phase tandem mode has ζ ≈ 0.3 at
/// d = 10 mm, 0.05 at 20 mm and 0.01 at 30 mm; body bounce ≈ 1.5 Hz, pitch
/// ≈ 1.9 Hz, wheel hop 9.4–10.5 Hz. The figures carry one significant digit,
/// so the tolerance is half a unit in that digit. Found: ζ = 0.306, 0.0509,
/// 0.0111; bounce 1.51, pitch 1.89 Hz (d = 20 mm); hops 9.45–10.2 Hz.
#[test]
fn anti_phase_damping_matches_model_section_5() {
    let road = RoadSpectrum::reference(&base()).unwrap();
    assert_eq!(road.class, RoadClass::A);
    assert!(rel(road.speed.mps() * 3.6, 90.0) < 1e-12);
    for (design, zeta, half_unit) in [
        (Design::ConductorDiameter(0.010), 0.3, 0.05),
        (Design::ConductorDiameter(0.020), 0.05, 0.005),
        (Design::ConductorDiameter(0.030), 0.01, 0.005),
    ] {
        let m = model(design);
        let fp = stochastic_linearisation(&m, &road, &StochasticSettings::default()).unwrap();
        let lin = linearise(&m, &fp.valve, OutputSet::default()).unwrap();
        let ms = modes(&m, &lin).unwrap();
        let anti = ms
            .iter()
            .find(|x| matches!(&x.kind, ModeKind::GroupAntiPhase(g) if g == "tandem"))
            .expect("anti-phase mode");
        assert!(
            (anti.damping_ratio - zeta).abs() < half_unit,
            "{}: ζ = {}",
            design.label(),
            anti.damping_ratio
        );
        let hz = |k: ModeKind| {
            ms.iter()
                .find(|x| x.kind == k)
                .map(|x| x.natural_hz)
                .unwrap()
        };
        assert!((hz(ModeKind::BodyBounce) - 1.5).abs() < 0.05);
        assert!((hz(ModeKind::Pitch) - 1.9).abs() < 0.05);
        for x in ms.iter().filter(|x| {
            matches!(
                x.kind,
                ModeKind::Hop(_) | ModeKind::GroupInPhase(_) | ModeKind::GroupAntiPhase(_)
            )
        }) {
            assert!(
                (9.4 - 0.05..10.5 + 0.05).contains(&x.natural_hz),
                "{}: {} Hz",
                x.kind.label(),
                x.natural_hz
            );
        }
    }
}

/// Bad settings fail with an error naming the field and the value.
#[test]
fn bad_settings_name_the_value() {
    let m = model(Design::ConductorDiameter(0.020));
    let road = RoadSpectrum::reference(&base()).unwrap();
    let s = StochasticSettings {
        relaxation: 1.5,
        ..StochasticSettings::default()
    };
    let e = stochastic_linearisation(&m, &road, &s)
        .unwrap_err()
        .to_string();
    assert!(e.contains("relaxation") && e.contains("1.5"), "{e}");
    let p = RandomRoadProtocol {
        length_m: -3.0,
        ..RandomRoadProtocol::new(&road, 1)
    };
    let e = time_domain_load_sharing(&m, &p, &Dynamics::Nonlinear(SimSettings::default()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("length_m") && e.contains("-3"), "{e}");
    let mut v = base();
    v.groups.clear();
    let e = table3_cell(
        &Model::new(&v).unwrap(),
        &Design::Unconnected,
        60.0,
        &Table3Settings::default(),
    )
    .unwrap_err();
    assert!(matches!(e, StudyError::NoGroup { .. }), "{e}");
    let e = Design::ConductorDiameter(0.02)
        .apply(&base().unconnected())
        .unwrap_err()
        .to_string();
    assert!(e.contains("conductors"), "{e}");
    assert_eq!(Design::ConductorDiameter(0.02).label(), "d = 20 mm");
    assert_eq!(
        paper_table3(&Design::ConductorDiameter(0.03), 90.0),
        Some(9.9)
    );
    assert_eq!(paper_table3(&Design::ConductorDiameter(0.025), 90.0), None);
}

/// Settings under which every nonlinear run stops early: the gas "bottoms
/// out" as soon as 0.01 % of V30 is used (the bump or road compresses it).
fn stopping_sim() -> SimSettings {
    SimSettings {
        gas_margin: 0.9999,
        ..SimSettings::default()
    }
}

/// A run that stops early gives no Table 2 row and no Table 3 cell: the
/// error names the design, the run, the time and the status.
#[test]
fn a_run_that_stops_early_is_an_error_not_a_table_entry() {
    let bump = BumpSettings {
        sim: stopping_sim(),
        ..BumpSettings::default()
    };
    let e = table2(&base(), &[Design::ConductorDiameter(0.02)], &bump).unwrap_err();
    let StudyError::RunFailed {
        design,
        run,
        time_s,
        status,
    } = &e
    else {
        panic!("expected RunFailed, got {e}");
    };
    assert_eq!(design, "d = 20 mm");
    assert_eq!(run, "bump run");
    // The front axle reaches the bump at 0.5 s; the run ends at 8.9 s.
    assert!(*time_s > 0.5 && *time_s < 2.0, "{time_s}");
    assert!(status.starts_with("GasBottomedOut"), "{status}");
    assert!(e
        .to_string()
        .contains("d = 20 mm: the bump run stopped at t = "));

    let t3 = Table3Settings {
        sim: stopping_sim(),
        speeds_kmh: vec![60.0],
        length_m: 100.0,
        ..Table3Settings::default()
    };
    let e = table3_cell(&model(Design::Unconnected), &Design::Unconnected, 60.0, &t3).unwrap_err();
    let StudyError::RunFailed {
        design,
        run,
        status,
        time_s,
    } = &e
    else {
        panic!("expected RunFailed, got {e}");
    };
    assert_eq!(design, "unconnected");
    assert_eq!(run, "time-domain run at 60 km/h");
    assert!(status.starts_with("GasBottomedOut"), "{status}");
    assert!(time_s.is_finite() && *time_s < 3.0, "{time_s}");
    // Spectral only, the same settings give a cell.
    let spectral = Table3Settings {
        time_domain: false,
        ..t3
    };
    assert!(table3(&base(), &[Design::Unconnected], &spectral).is_ok());
}
