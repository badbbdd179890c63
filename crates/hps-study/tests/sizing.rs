//! Sizing the tandem conductor: the SCP optimum against brute force, the
//! paper's static/dynamic trends, the compromise, the Pareto front and the
//! semi-active schedule, each against an independent reference.
//!
//! Most tests use `cheap()`: the two end speeds of Table 3 (60 and 90 km/h)
//! instead of four, and the stochastic fixed point and the DLSC quadrature
//! to 1e-6 instead of 1e-8. The properties tested (where an optimum lies,
//! monotonicity, dominance, schedule ≤ fixed) do not depend on the inner
//! speeds, and 1e-6 relative is far below the differences they compare.

use hps_metrics::QuadConfig;
use hps_model::{solve_statics, Model, StaticCase, Vehicle};
use hps_optim::{grid_search, ScpStatus};
use hps_road::{RoadClass, Speed};
use hps_study::*;

const FIXTURE: &str = include_str!("../../../fixtures/saglam2016.json");

fn base() -> Vehicle {
    Vehicle::from_json_str(FIXTURE).unwrap()
}

fn cheap() -> SizingSettings {
    SizingSettings {
        speeds_kmh: vec![60.0, 90.0],
        stochastic: StochasticSettings {
            rel_tol: 1e-6,
            ..StochasticSettings::default()
        },
        quad: QuadConfig {
            rel_tol: 1e-6,
            ..QuadConfig::default()
        },
        ..SizingSettings::default()
    }
}

fn model(d: Design) -> Model {
    Model::new(&d.apply(&base()).unwrap()).unwrap()
}

/// Tandem imbalance `|F_M − F_R| / mean` from hps-study's Table 2 path
/// (plain sample maxima at 200 Hz): independent of the sizing module's
/// 1 kHz parabolic peak refinement.
fn table2_imbalance(d: Design) -> f64 {
    let row = bump_peaks(&model(d), &d, &BumpSettings::default()).unwrap();
    let (m, r) = (row.axles[1].peak_kn, row.axles[2].peak_kn);
    (m - r).abs() / (0.5 * (m + r))
}

fn table2_reynolds(d_m: f64) -> f64 {
    let d = Design::ConductorDiameter(d_m);
    bump_peaks(&model(d), &d, &BumpSettings::default())
        .unwrap()
        .max_reynolds
        .unwrap()
}

/// Tandem DLSC at one class and speed from the Table 3 path, %.
fn table3_dlsc(d: Design, class: RoadClass, kmh: f64, s: &SizingSettings) -> f64 {
    let road = RoadSpectrum {
        class,
        band: s.band,
        speed: Speed::from_kmh(kmh).unwrap(),
        coherence: hps_road::Coherence::One,
    };
    spectral_load_sharing(
        &model(d),
        &road,
        &ValveChoice::StochasticAtRoad(s.stochastic.clone()),
        &s.quad,
    )
    .unwrap()
    .groups[0]
        .dlsc_percent
}

#[test]
fn scp_optimum_matches_dense_grid_search() {
    // Single diameter, w = 0.5, no Reynolds constraint: the optimum is the
    // kink of |F_M − F_R| near 13.5 mm, which the start grid's crossing
    // search brackets and the minimax form resolves.
    let s = SizingSettings {
        max_reynolds: None,
        ..cheap()
    };
    let b = base();
    let opt = optimise_weighted(&b, &s, 0.5).unwrap();
    assert_eq!(opt.status, ScpStatus::Converged);
    let objective = |d: f64| {
        sizing_measures(&b, &s, &[d])
            .unwrap()
            .weighted(0.5, &opt.normalisation)
    };
    // Reference: hps-optim's brute-force grid_search, 211 points (1/6 mm).
    let grid = grid_search(objective, 0.005, 0.040, 211).unwrap();
    let h = grid.spacing();
    let (d_grid, j_grid) = (grid.x_min().unwrap(), grid.f_min().unwrap());
    assert!(
        (opt.x[0] - d_grid).abs() <= h,
        "SCP d = {} mm, grid d = {} mm, spacing {} mm",
        opt.x[0] * 1e3,
        d_grid * 1e3,
        h * 1e3
    );
    // The SCP resolves the kink, so it is at least as good as the grid
    // (tolerance: 1e-6 of the objective, the inner solvers' accuracy).
    assert!(
        opt.objective <= j_grid * (1.0 + 1e-6),
        "{} vs {j_grid}",
        opt.objective
    );
    assert!((opt.objective - objective(opt.x[0])).abs() <= 1e-12);
}

#[test]
fn static_falls_and_high_speed_dlsc_rises_with_diameter() {
    let s = SizingSettings {
        speeds_kmh: vec![90.0],
        ..SizingSettings::default()
    };
    let b = base();
    let at = |d_mm: f64| sizing_measures(&b, &s, &[d_mm * 1e-3]).unwrap();
    let ds = [5.0, 7.5, 10.0, 12.5, 20.0, 30.0, 40.0];
    let m: Vec<SizingMeasures> = ds.iter().map(|&d| at(d)).collect();
    for (mi, &d) in m.iter().zip(&ds) {
        // Reference: the Table 2 path (200 Hz sample maxima); the sampling
        // error of the peaks is below 2e-4 of the mean.
        let t2 = table2_imbalance(Design::ConductorDiameter(d * 1e-3));
        assert!(
            (mi.static_measure - t2).abs() < 2e-4,
            "d = {d} mm: {} vs {t2}",
            mi.static_measure
        );
        // Reference: the Table 3 path at the same settings, to round-off.
        let t3 = table3_dlsc(Design::ConductorDiameter(d * 1e-3), RoadClass::A, 90.0, &s);
        assert!((mi.dlsc_percent[0] - t3).abs() <= 1e-9 * t3);
    }
    // Static falls steeply up to the equaliser's floor (paper's Table 2:
    // unconnected 21 %, d = 20 and 30 mm within 2.1 %); beyond about 13 mm
    // it only wanders below 0.5 % (zero crossings at about 13.5, 20.5 and
    // 36 mm), so monotonic is checked up to 12.5 mm, the floor beyond.
    for w in m[..4].windows(2) {
        assert!(w[1].static_measure < w[0].static_measure);
    }
    assert!(m[0].static_measure > 0.15);
    for mi in &m[4..] {
        assert!(
            mi.static_measure < 0.005,
            "{}: {}",
            mi.label,
            mi.static_measure
        );
    }
    // High-speed DLSC rises with d at every step (paper's Table 3 at
    // 90 km/h: 2.88, 4.55, 9.9 % for d = 10, 20, 30 mm).
    for w in m.windows(2) {
        assert!(w[1].dlsc_percent[0] > w[0].dlsc_percent[0]);
    }
    // The unconnected truck: paper's Table 2 gives (81.4 − 65.7)/73.55 =
    // 21.3 %; the model with the MODEL §5 start values about 18.6 %.
    let un = table2_imbalance(Design::Unconnected);
    assert!((un - 0.213).abs() < 0.2 * 0.213, "{un}");
}

#[test]
fn balanced_compromise_is_inside_the_bounds_at_the_laminar_limit() {
    let s = cheap();
    let opt = optimise_weighted(&base(), &s, 0.5).unwrap();
    assert_eq!(opt.status, ScpStatus::Converged);
    let d = opt.x[0];
    assert!(d > 0.006 && d < 0.039, "d* = {} mm", d * 1e3);
    assert!(opt.measures.feasible(1e-6));
    // With Re ≤ 2300 on the bump, the interior optimum (the kink at about
    // 13.5 mm) is excluded and the compromise sits on the laminar limit.
    // Reference: bisection of the Table 2 path's maximum Reynolds number
    // (200 Hz sample maxima) for Re = 2300 on [15, 25] mm, 14 halvings.
    let (mut lo, mut hi) = (0.015, 0.025);
    for _ in 0..14 {
        let mid = 0.5 * (lo + hi);
        if table2_reynolds(mid) > 2300.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let root = 0.5 * (lo + hi);
    assert!(
        (d - root).abs() < 5e-5,
        "d* = {} mm, Re = 2300 at {} mm",
        d * 1e3,
        root * 1e3
    );
    // The worst-speed (minimax) measure is the 90 km/h DLSC here, which also
    // rises with d: the same laminar-limit optimum.
    let worst = SizingSettings {
        dynamic_measure: DynamicMeasure::Worst,
        ..cheap()
    };
    let opt_w = optimise_weighted(&base(), &worst, 0.5).unwrap();
    let m = &opt_w.measures;
    assert_eq!(m.dynamic_percent, m.dlsc_percent[1].max(m.dlsc_percent[0]));
    assert!((opt_w.x[0] - root).abs() < 5e-5, "{}", opt_w.x[0] * 1e3);
    // With the valve area free too, the 1-D optimum (base A_v = 60 mm²) is
    // a feasible point of the 2-D problem with the same normalisation (the
    // start grid is the same): the 2-D optimum is no worse.
    let two = SizingSettings {
        variables: SizingBounds {
            valve_area_m2: Some([3e-5, 8e-5]),
            ..SizingBounds::default()
        },
        ..cheap()
    };
    let opt2 = optimise_weighted(&base(), &two, 0.5).unwrap();
    assert_eq!(opt2.normalisation, opt.normalisation);
    assert!(
        opt2.objective <= opt.objective + 1e-9,
        "{} vs {}",
        opt2.objective,
        opt.objective
    );
    assert!(opt2.measures.feasible(1e-6));
    assert!(opt2.x[1] >= 3e-5 && opt2.x[1] <= 8e-5);
}

#[test]
fn pareto_front_is_monotone_and_not_dominated_by_the_grid() {
    let s = cheap();
    let f = pareto(&base(), &s, 7).unwrap();
    assert!(f.points.len() >= 3, "{} points", f.points.len());
    let pts: Vec<(f64, f64, f64)> = f
        .points
        .iter()
        .map(|p| {
            (
                p.measures.static_measure,
                p.measures.dynamic_percent,
                p.x[0],
            )
        })
        .collect();
    // Monotone: static strictly increasing, dynamic strictly decreasing.
    for w in pts.windows(2) {
        assert!(w[1].0 > w[0].0 && w[1].1 < w[0].1, "{w:?}");
    }
    // Reference: every feasible design evaluated on the start grid; none
    // dominates a front point by more than 1e-6 of the front's ranges.
    let r1 = pts[pts.len() - 1].0 - pts[0].0;
    let r2 = pts[0].1 - pts[pts.len() - 1].1;
    for g in f.grid.iter().filter(|g| g.feasible(1e-6)) {
        for p in &pts {
            let dominated =
                g.static_measure < p.0 - 1e-6 * r1 && g.dynamic_percent < p.1 - 1e-6 * r2;
            assert!(
                !dominated,
                "{} dominates the front point at {} mm",
                g.label,
                p.2 * 1e3
            );
        }
    }
    let k = f.knee.unwrap();
    assert!(k.position > 0 && k.position < pts.len() - 1);
    // The Reynolds gap: no front point where the Table 2 path's bump Re
    // exceeds 2300 (it does at 10 and 15 mm).
    assert!(table2_reynolds(0.010) > 2300.0 && table2_reynolds(0.015) > 2300.0);
    assert!(pts.iter().all(|p| p.2 < 0.0085 || p.2 > 0.0185), "{pts:?}");
    // The paper's designs are on the same axes; d = 10 mm breaks Re ≤ 2300.
    let labels: Vec<&str> = f.paper_designs.iter().map(|p| p.label.as_str()).collect();
    assert_eq!(
        labels,
        ["d = 10 mm", "d = 20 mm", "d = 30 mm", "unconnected"]
    );
    assert!(!f.paper_designs[0].feasible(1e-6) && f.paper_designs[1].feasible(1e-6));
}

#[test]
fn semi_active_schedule_beats_the_best_fixed_diameter() {
    let s = SizingSettings {
        schedule: ScheduleSettings {
            classes: vec![RoadClass::A, RoadClass::B],
            static_limit: 0.02,
        },
        ..cheap()
    };
    let sch = semi_active_schedule(&base(), &s).unwrap();
    assert_eq!(sch.rows.len(), 4);
    let d_fixed = sch.best_fixed_diameter_m;
    assert!(sch.best_fixed_feasible && sch.bump_constraints_met);
    for r in &sch.rows {
        // By construction, up to nothing.
        assert!(r.dlsc_percent <= r.best_fixed_dlsc_percent, "{r:?}");
        assert!(r.gain_percent_points >= 0.0);
        // Reference: the Table 3 path at both diameters (1e-9 relative).
        let class: RoadClass = r.class.parse().unwrap();
        let at = |d: f64| table3_dlsc(Design::ConductorDiameter(d), class, r.speed_kmh, &s);
        assert!((at(r.diameter_m) - r.dlsc_percent).abs() <= 1e-9 * r.dlsc_percent);
        assert!((at(d_fixed) - r.best_fixed_dlsc_percent).abs() <= 1e-9 * r.dlsc_percent);
    }
    // The best fixed diameter honours the bump constraints. Reference: the
    // Table 2 path's imbalance and Reynolds number (sampling error 2e-4 of
    // the imbalance, 0.1 % of Re).
    assert!(table2_imbalance(Design::ConductorDiameter(d_fixed)) <= 0.02 + 2e-4);
    assert!(table2_reynolds(d_fixed) <= 2300.0 * 1.001);
    // The valve fully open on the bump: d = 40 mm, equalised.
    assert_eq!(sch.bump_diameter_m, 0.040);
    assert!(table2_imbalance(Design::ConductorDiameter(0.040)) < 0.02);
}

#[test]
fn kerb_lsc_is_one_for_every_connected_diameter() {
    let s = SizingSettings {
        static_measure: StaticMeasure::KerbLsc {
            axle: "M".into(),
            height_m: 0.05,
        },
        speeds_kmh: vec![90.0],
        ..SizingSettings::default()
    };
    let b = base();
    for d in [0.005, 0.02, 0.04] {
        let m = sizing_measures(&b, &s, &[d]).unwrap();
        // Reference: the equaliser makes the static tandem loads equal
        // (MODEL §3.7), LSC = 1 to the statics solver's residual.
        assert!(m.static_measure < 1e-9, "{d}: {}", m.static_measure);
        assert!(m.kerb_lsc.unwrap().iter().all(|l| (l - 1.0).abs() < 1e-9));
    }
    // The unconnected truck does share unequally (reference: solve_statics).
    let un = model(Design::Unconnected);
    let lsc = solve_statics(&un, &StaticCase::kerb(&un, 1, 0.05))
        .unwrap()
        .lsc(&[1, 2]);
    assert!((lsc[0] - 1.0).abs() > 0.05, "{lsc:?}");
    // Hence it cannot be normalised for a weighted sum: an error naming it.
    let e = optimise_weighted(&b, &s, 0.5).unwrap_err();
    assert!(
        matches!(
            e,
            SizingError::Normalisation {
                measure: "static",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn bad_settings_name_the_value() {
    let b = base();
    let s = SizingSettings {
        variables: SizingBounds {
            diameter_m: [0.02, 0.01],
            ..SizingBounds::default()
        },
        ..SizingSettings::default()
    };
    let e = optimise_weighted(&b, &s, 0.5).unwrap_err();
    assert!(
        matches!(e, SizingError::Bounds { field: "variables.diameter_m", lo, hi } if lo == 0.02 && hi == 0.01)
    );
    assert!(e.to_string().contains("[0.02, 0.01]"), "{e}");

    let s = SizingSettings {
        speeds_kmh: vec![],
        ..SizingSettings::default()
    };
    let e = pareto(&b, &s, 5).unwrap_err();
    assert!(e.to_string().contains("speeds_kmh"), "{e}");

    let e = optimise_weighted(&b, &SizingSettings::default(), f64::NAN).unwrap_err();
    assert!(matches!(e, SizingError::Setting { field: "weight", value, .. } if value.is_nan()));
    assert!(e.to_string().contains("weight = NaN"), "{e}");

    let e = pareto(&b, &SizingSettings::default(), 1).unwrap_err();
    assert!(e.to_string().contains("n_points = 1"), "{e}");

    let s = SizingSettings {
        schedule: ScheduleSettings {
            static_limit: -0.01,
            ..ScheduleSettings::default()
        },
        ..SizingSettings::default()
    };
    let e = semi_active_schedule(&b, &s).unwrap_err();
    assert!(
        e.to_string().contains("schedule.static_limit = -0.01"),
        "{e}"
    );

    let s = SizingSettings {
        variables: SizingBounds {
            valve_area_m2: Some([f64::NAN, 8e-5]),
            ..SizingBounds::default()
        },
        ..SizingSettings::default()
    };
    let e = sizing_measures(&b, &s, &[0.02, 6e-5]).unwrap_err();
    assert!(
        e.to_string().contains("variables.valve_area_m2 = [NaN"),
        "{e}"
    );

    let e = sizing_measures(&b.unconnected(), &SizingSettings::default(), &[0.02]).unwrap_err();
    assert!(matches!(e, SizingError::NoConductor { .. }), "{e}");
}

/// A reported optimum must come from complete runs: with every bump run
/// stopping early (gas margin 0.9999), the weighted optimum is an error that
/// names the design, not a table of NaNs.
#[test]
fn an_optimum_from_failed_bump_runs_is_an_error() {
    let mut s = cheap();
    s.bump.sim.gas_margin = 0.9999;
    s.normalisation = Normalisation::Given {
        static_ref: 0.1,
        dynamic_ref_percent: 5.0,
    };
    let e = optimise_weighted(&base(), &s, 0.5).unwrap_err();
    assert!(
        matches!(
            &e,
            SizingError::Study(StudyError::RunFailed { run, status, .. })
                if run == "bump run" && status.starts_with("GasBottomedOut")
        ),
        "{e}"
    );
    // Without a given normalisation the grid's NaN reference stops it first.
    s.normalisation = Normalisation::AtDiameterBounds;
    assert!(optimise_weighted(&base(), &s, 0.5).is_err());
}

const SIX_AXLE: &str = include_str!("../../../fixtures/six-axle-two-groups.json");

fn six_axle() -> Vehicle {
    Vehicle::from_json_str(SIX_AXLE).unwrap()
}

fn road(s: &SizingSettings, kmh: f64) -> RoadSpectrum {
    RoadSpectrum {
        class: s.road_class,
        band: s.band,
        speed: Speed::from_kmh(kmh).unwrap(),
        coherence: hps_road::Coherence::One,
    }
}

/// Each group's peak imbalance `(max F̂ − min F̂)/mean F̂` over a bump run of
/// its own (the sizing's bump settings), from the plain sample maxima: no
/// parabolic refinement, so it is an independent reference to about 1e-5.
fn bump_imbalances(v: &Vehicle, d: f64, s: &SizingSettings, groups: &[&[usize]]) -> Vec<f64> {
    let m = Model::new(&v.with_conductor_diameter(d).unwrap()).unwrap();
    let b = &s.bump;
    let bump = hps_road::SpeedBump::new(b.height_m, b.length_m).unwrap();
    let (inputs, t_end) =
        hps_sim::bump_protocol(&m, bump, b.speed, b.lead_in_s, b.settle_s).unwrap();
    let run = hps_sim::simulate(&m, &inputs, t_end, &b.sim, &mut |_| {}).unwrap();
    assert!(run.status.is_finished());
    let peak = |i: usize| {
        run.histories.tyre_force[i]
            .iter()
            .copied()
            .fold(0.0, f64::max)
    };
    groups
        .iter()
        .map(|g| {
            let f: Vec<f64> = g.iter().map(|&i| peak(i)).collect();
            let (lo, hi) = f
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
            (hi - lo) / (f.iter().sum::<f64>() / f.len() as f64)
        })
        .collect()
}

#[test]
fn two_group_measures_are_the_groups_own_measures() {
    // The six-axle truck: the front pair F1-F2 and the tridem R1-R2-R3 are
    // both reached by conductors; the pusher M is in no group.
    let v = six_axle();
    assert_eq!(sized_groups(&v), vec![0, 1]);
    let s = SizingSettings {
        max_reynolds: None,
        ..cheap()
    };
    let d = 0.02;
    let m = sizing_measures(&v, &s, &[d]).unwrap();
    assert!(m.failure.is_none() && m.stochastic_converged);
    let names: Vec<&str> = m.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["front", "tridem"]);

    // Dynamic: each group's DLSC from the spectral analysis of the whole
    // vehicle (the public path), at each speed; the sizing's value per speed
    // is their mean, and its measure the mean over the speeds.
    let model = Model::new(&v.with_conductor_diameter(d).unwrap()).unwrap();
    let mut all = Vec::new();
    for (k, &kmh) in s.speeds_kmh.iter().enumerate() {
        let sp = spectral_load_sharing(
            &model,
            &road(&s, kmh),
            &ValveChoice::StochasticAtRoad(s.stochastic.clone()),
            &s.quad,
        )
        .unwrap();
        let (front, tridem) = (sp.groups[0].dlsc_percent, sp.groups[1].dlsc_percent);
        // Same computation: equal to the last bit.
        assert_eq!(m.groups[0].dlsc_percent[k], front);
        assert_eq!(m.groups[1].dlsc_percent[k], tridem);
        assert!((m.dlsc_percent[k] - 0.5 * (front + tridem)).abs() <= 1e-14 * front.max(tridem));
        all.extend([front, tridem]);
    }
    let mean = m.dlsc_percent.iter().sum::<f64>() / m.dlsc_percent.len() as f64;
    assert!((m.dynamic_percent - mean).abs() <= 1e-14 * mean);
    // The groups differ, so both count.
    assert!((m.groups[0].dynamic_percent - m.groups[1].dynamic_percent).abs() > 0.1);

    // Static: the largest of the groups' imbalances, each against a bump
    // run of its own with plain sample maxima (1 kHz; the parabolic
    // refinement moves a peak by at most about 1e-5 of it, so the fraction
    // agrees within 2e-5).
    let reference = bump_imbalances(&v, d, &s, &[&[0, 1], &[3, 4, 5]]);
    for (g, r) in m.groups.iter().zip(&reference) {
        assert!(
            (g.static_measure - r).abs() <= 2e-5,
            "{}: {} vs {r}",
            g.name,
            g.static_measure
        );
    }
    assert_eq!(
        m.static_measure,
        m.groups[0].static_measure.max(m.groups[1].static_measure)
    );

    // The worst-case measure: the largest DLSC of any group at any speed.
    let w = sizing_measures(
        &v,
        &SizingSettings {
            dynamic_measure: DynamicMeasure::Worst,
            ..s.clone()
        },
        &[d],
    )
    .unwrap();
    let worst = all.iter().copied().fold(0.0, f64::max);
    assert_eq!(w.dynamic_percent, worst);
}

#[test]
fn a_one_group_vehicle_is_sized_as_before() {
    // The paper's truck at d = 20 mm with the default settings: the numbers
    // of the code before several groups were sized (commit 673d89e, the
    // committed report's `paper_designs` then), to the accuracy of their
    // computation since the integrator and the fixed point were sped up
    // (2026-12-15): the static imbalance is a difference of bump peaks
    // integrated at rtol 1e-7 (≈ 5 mN of 50 kN, 1e-7 of the fraction), the
    // DLSC a spectral analysis at a fixed point converged to 1e-8 in R_eq.
    let m = sizing_measures(&base(), &SizingSettings::default(), &[0.02]).unwrap();
    assert!(
        (m.static_measure - 0.0006135231222988532).abs() < 1e-7,
        "static {}",
        m.static_measure
    );
    let then = [
        2.264670496551285,
        6.8129776887529605,
        9.757592522257827,
        10.827826440219953,
    ];
    for (now, then) in m.dlsc_percent.iter().zip(then) {
        assert!(((now - then) / then).abs() < 1e-6, "DLSC {now} vs {then}");
    }
    assert!(((m.dynamic_percent - 7.415766786945506) / 7.415766786945506).abs() < 1e-6);
    assert!(m.groups.is_empty(), "one group: no per-group breakdown");

    // Limit case of the two-group truck: with the tridem's group removed,
    // the sizing measures exactly the front group's part of the two-group
    // evaluation (the groups do not enter each other's measures).
    let two = six_axle();
    let mut one = two.clone();
    one.groups.truncate(1);
    let s = SizingSettings {
        max_reynolds: None,
        ..cheap()
    };
    let (m2, m1) = (
        sizing_measures(&two, &s, &[0.02]).unwrap(),
        sizing_measures(&one, &s, &[0.02]).unwrap(),
    );
    let front = &m2.groups[0];
    assert_eq!(m1.static_measure, front.static_measure);
    assert_eq!(m1.dlsc_percent, front.dlsc_percent);
    assert_eq!(m1.dynamic_percent, front.dynamic_percent);
    assert_eq!(m1.bump.unwrap().signed_imbalance, front.signed_imbalance);
}

#[test]
fn drivers_sharing_one_sizing_give_the_free_functions_results() {
    // Sizing::study runs the three drivers in parallel on one cache; each
    // result must be the one its free function computes alone, bit for
    // bit, evaluations count included, while the grid is evaluated once.
    let s = cheap();
    let b = base();
    let sizing = Sizing::new(&b, &s).unwrap();
    let study = sizing.study(0.5, 5).unwrap();
    let weighted = optimise_weighted(&b, &s, 0.5).unwrap();
    let front = pareto(&b, &s, 5).unwrap();
    let schedule = semi_active_schedule(&b, &s).unwrap();
    assert_eq!(study.weighted, weighted);
    assert_eq!(study.front, front);
    assert_eq!(study.schedule, schedule);
    // The three drivers needed these designs; the shared grid (15 points
    // and its crossings) ran once, not three times.
    let needed = weighted.evaluations + front.evaluations + schedule.evaluations;
    let ran = sizing.progress().evaluations;
    assert!(
        ran + 2 * weighted.grid.len() <= needed,
        "{ran} run, {needed} needed"
    );
}
