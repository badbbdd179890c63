//! Bad input gives a clear error (naming the field and what was expected),
//! never a panic; a physical outcome (bottoming out) is a status.

use hps_model::Model;
use hps_road::{
    AxleInputs, Band, CsvError, Flat, MeasuredRoad, RandomRoad, RandomRoadSpec, RoadClass,
    RoadError, Speed, SpeedBump,
};
use hps_sim::{bump_protocol, simulate, Event, RunStatus, SimError, SimSettings};

use crate::common::{flat_road, model, paper};

#[test]
fn bad_road_input_is_a_clear_error() {
    let e = Speed::from_kmh(-5.0).unwrap_err();
    assert!(
        matches!(e, RoadError::NotPositive { field: "speed", .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("speed = -5 km/h"), "{e}");

    let e = SpeedBump::new(0.1, 0.0).unwrap_err();
    assert!(e.to_string().contains("bump length L_b = 0 m"), "{e}");

    let e = "F".parse::<RoadClass>().unwrap_err();
    assert!(
        matches!(&e, RoadError::UnknownRoadClass { value } if value == "F"),
        "{e:?}"
    );
    assert!(e.to_string().contains("A, B, C, D, E"), "{e}");

    // An empty band, and a band that holds no component at 1/D = 1e-3 cycles/m
    // (bin midpoints 0.0095, 0.0105).
    assert!(matches!(Band::new(0.3, 0.3), Err(RoadError::Band { .. })));
    let narrow = Band::new(0.0101, 0.0104).unwrap();
    let e = RandomRoad::synthesize(&RandomRoadSpec::new(RoadClass::A, narrow, 1)).unwrap_err();
    assert!(matches!(e, RoadError::EmptyBand { .. }), "{e:?}");
    assert!(e.to_string().contains("holds no component"), "{e}");

    assert_eq!(MeasuredRoad::from_csv("").unwrap_err(), CsvError::Empty);
    assert!(matches!(
        MeasuredRoad::from_csv("x,z\n0,0\n1,0\n"),
        Err(CsvError::Header { line: 1, .. })
    ));
    let e = MeasuredRoad::from_csv("distance_m,height_m\n0,0\n1,abc\n").unwrap_err();
    assert!(
        matches!(
            e,
            CsvError::NotANumber {
                line: 3,
                column: "height_m",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("line 3"), "{e}");
    assert!(matches!(
        MeasuredRoad::from_csv("distance_m,height_m\n0,0\n0,0.1\n"),
        Err(CsvError::NotIncreasing { line: 3, .. })
    ));
}

#[test]
fn bad_run_settings_are_a_clear_error() {
    let m = model(Some(0.02));
    let road = flat_road(&m);
    let run = |t_end: f64, s: &SimSettings| simulate(&m, &road, t_end, s, &mut |_| {});
    let e = run(-1.0, &SimSettings::default()).unwrap_err();
    assert!(
        matches!(e, SimError::Setting { field: "t_end", .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("t_end = -1"), "{e}");
    for (field, s) in [
        (
            "rtol",
            SimSettings {
                rtol: f64::NAN,
                ..SimSettings::default()
            },
        ),
        (
            "atol",
            SimSettings {
                atol: 0.0,
                ..SimSettings::default()
            },
        ),
        (
            "max_step",
            SimSettings {
                max_step: -1e-3,
                ..SimSettings::default()
            },
        ),
        (
            "sample_rate_hz",
            SimSettings {
                sample_rate_hz: 0.0,
                ..SimSettings::default()
            },
        ),
    ] {
        let e = run(1.0, &s).unwrap_err();
        assert!(
            matches!(e, SimError::Setting { field: f, .. } if f == field),
            "{field}: {e:?}"
        );
    }
    let two_axles =
        AxleInputs::new(Flat, Speed::from_kmh(50.0).unwrap(), vec![0.0, 3.8], 0.0).unwrap();
    let e = simulate(&m, &two_axles, 1.0, &SimSettings::default(), &mut |_| {}).unwrap_err();
    assert!(e.to_string().contains("one road input per axle"), "{e}");
}

/// With the polytropic gas (1)–(3), using up 99 % of V30 needs P3 = 100^κ P30
/// ≈ 630 P30, i.e. a strut force about 630 times its static value: no bump
/// reaches it (the tyre force is bounded by k_t H). Measured min gas left
/// (fraction of V30): 0.29 at H = 0.5 m, 5 km/h; 0.13 at H = 0.5 m, 90 km/h with
/// 1 % of V30. So the stop is exercised through the margin: a run told to stop
/// when less than half of V30 is left must stop as bottomed out, with a time
/// that agrees with the unstopped run's gas history (reference: the first
/// sample where A_p δ > V30 / 2 — unconnected, so ΔV_g = A_p δ — within one
/// sample interval).
#[test]
fn a_bottoming_run_reports_its_unit_and_time() {
    let m = model(None);
    let bump = SpeedBump::new(0.5, 1.0).unwrap();
    let (road, t_end) = bump_protocol(&m, bump, Speed::from_kmh(5.0).unwrap(), 0.5, 4.0).unwrap();
    let full = simulate(&m, &road, t_end, &SimSettings::default(), &mut |_| {}).unwrap();
    assert_eq!(full.status, RunStatus::Finished);
    let margin = 0.5;
    let (mut first, mut unit) = (f64::INFINITY, 0);
    for (u, up) in m.units.iter().enumerate() {
        let k = full.histories.stroke[u]
            .iter()
            .position(|&s| up.area * s > (1.0 - margin) * up.gas.v30());
        if let Some(k) = k {
            if full.histories.time[k] < first {
                (first, unit) = (full.histories.time[k], u);
            }
        }
    }
    assert!(
        first.is_finite(),
        "the reference run must use half the gas: {:?}",
        full.summary.min_gas_fraction
    );

    let s = SimSettings {
        gas_margin: margin,
        ..SimSettings::default()
    };
    let r = simulate(&m, &road, t_end, &s, &mut |_| {}).unwrap();
    let RunStatus::GasBottomedOut { unit: name, time } = &r.status else {
        panic!("expected GasBottomedOut, got {:?}", r.status);
    };
    // Measured: unit M at 3.43 s.
    println!("bottomed out: unit {name} at {time:.4} s (first sample beyond: {first:.4} s)");
    assert_eq!(name, &m.units[unit].name);
    assert!(
        *time <= first + 1e-12 && *time > first - 1.0 / s.sample_rate_hz,
        "{time} vs {first}"
    );
    assert!(r.histories.time.last().unwrap() <= time);
    let w = r.warnings(&m, &s);
    assert!(
        w.iter().any(|w| w.contains(&format!(
            "unit {name}: gas volume ran out at t = {time:.3} s"
        ))),
        "{w:?}"
    );
}

/// An absurd input — a 0.5 m bump at 90 km/h with 1 % of the gas volume —
/// must still end in a result (lift-off, cavitation and stroke warnings),
/// not a panic.
#[test]
fn an_absurd_run_ends_with_warnings_not_a_panic() {
    let mut v = paper();
    for u in &mut v.units {
        u.gas_volume_m3 *= 0.01;
    }
    let m = Model::new(&v).unwrap();
    let (road, t_end) = bump_protocol(
        &m,
        SpeedBump::new(0.5, 1.0).unwrap(),
        Speed::from_kmh(90.0).unwrap(),
        0.2,
        1.0,
    )
    .unwrap();
    let s = SimSettings::default();
    let r = simulate(&m, &road, t_end, &s, &mut |_| {}).unwrap();
    assert!(
        matches!(
            r.status,
            RunStatus::Finished | RunStatus::GasBottomedOut { .. }
        ),
        "{:?}",
        r.status
    );
    assert!(r.events.iter().any(|e| matches!(e, Event::LiftOff { .. })));
    let w = r.warnings(&m, &s);
    assert!(
        w.iter().any(|w| w.contains("lifted off")) && w.iter().any(|w| w.contains("cavitation")),
        "{w:?}"
    );
}
