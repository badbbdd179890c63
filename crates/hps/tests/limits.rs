//! Input plausibility limits at the command line: every former unbounded or
//! meaningless input exits 1 or 2 naming the flag or field and writes
//! nothing; perturbed vehicle files give a clean error or a result, never a
//! panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use proptest::prelude::*;

const PAPER: &str = include_str!("../../../fixtures/saglam2016.json");

fn hps(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hps"))
        .args(args)
        .output()
        .expect("hps runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hps-limits-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The fixture with the field at JSON `pointer` set to `value`, in `dir`.
fn vehicle(dir: &Path, name: &str, pointer: &str, value: f64) -> PathBuf {
    let mut v: serde_json::Value = serde_json::from_str(PAPER).unwrap();
    *v.pointer_mut(pointer).expect("field exists") = value.into();
    let p = dir.join(name);
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

fn assert_rejected(o: &Output, needles: &[&str], what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(matches!(o.status.code(), Some(1 | 2)), "{what}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    for n in needles {
        assert!(err.contains(n), "{what}: expected `{n}` in {err}");
    }
}

/// The README's range of `--rtol` is 1e-12 – 1e-2 with both ends in; the
/// run's own check refused 1e-2 (found by a hostile-input sweep).
#[test]
fn the_ends_of_a_documented_range_are_accepted() {
    let d = scratch("ends");
    let f = PAPER_PATH.with(|p| p.clone());
    let out = d.join("out");
    let o = hps(&["simulate", "bump", &f, "--rtol", "1e-2", "--out", s(&out)]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = hps(&[
        "simulate",
        "bump",
        &f,
        "--rtol",
        "1.1e-2",
        "--out",
        s(&d.join("o2")),
    ]);
    assert_rejected(&o, &["--rtol", "1.1e-2"], "--rtol above its range");
}

#[test]
fn former_unbounded_flags_are_rejected_and_write_nothing() {
    let d = scratch("flags");
    let f = PAPER_PATH.with(|p| p.clone());
    let out = d.join("out");
    let o = s(&out);
    for (args, needles) in [
        (
            vec!["simulate", "bump", &f, "--length-m", "1e9", "--out", o],
            vec!["--length-m", "1e9", "m"],
        ),
        (
            vec![
                "simulate",
                "bump",
                &f,
                "--sample-rate-hz",
                "1e15",
                "--out",
                o,
            ],
            vec!["--sample-rate-hz", "Hz"],
        ),
        (
            vec!["simulate", "road", &f, "--speed-kmh", "0.001", "--out", o],
            vec!["--speed-kmh", "km/h"],
        ),
        (
            vec!["simulate", "road", &f, "--speed-kmh", "1e308", "--out", o],
            vec!["--speed-kmh", "km/h"],
        ),
        (
            vec!["simulate", "bump", &f, "--speed-kmh", "0.001", "--out", o],
            vec!["--speed-kmh", "km/h"],
        ),
        (
            vec![
                "simulate",
                "road",
                &f,
                "--speed-kmh",
                "60",
                "--distance-m",
                "1e9",
                "--out",
                o,
            ],
            vec!["--distance-m"],
        ),
        (
            vec![
                "simulate",
                "road",
                &f,
                "--speed-kmh",
                "1",
                "--distance-m",
                "1e5",
                "--out",
                o,
            ],
            vec!["samples", "--distance-m"],
        ),
        (
            vec![
                "simulate",
                "road",
                &f,
                "--speed-kmh",
                "60",
                "--band-cycles-per-m",
                "0.01,1e9",
                "--out",
                o,
            ],
            vec!["--band-cycles-per-m", "cycles/m"],
        ),
        (
            vec!["frf", &f, "--points", "1e7", "--out", o],
            vec!["--points"],
        ),
        (
            vec!["frf", &f, "--points", "10000000", "--out", o],
            vec!["--points", "points"],
        ),
        (
            vec!["frf", &f, "--to-hz", "1e9", "--out", o],
            vec!["--to-hz", "Hz"],
        ),
        (
            vec!["frf", &f, "--designs", "10,1e300", "--out", o],
            vec!["--designs", "mm"],
        ),
        (
            vec![
                "simulate",
                "bump",
                &f,
                "--conductor-diameter-mm",
                "1e300",
                "--out",
                o,
            ],
            vec!["--conductor-diameter-mm", "mm"],
        ),
        (
            vec![
                "linearise",
                &f,
                "--conductor-diameter-mm",
                "1e300",
                "--json",
                "--out",
                o,
            ],
            vec!["--conductor-diameter-mm", "mm"],
        ),
        (
            vec![
                "linearise",
                &f,
                "--valve",
                "harmonic:1e300",
                "--json",
                "--out",
                o,
            ],
            vec!["--valve", "harmonic = ", "m/s"],
        ),
        (
            vec!["table3", &f, "--speeds-kmh", "60,1e308", "--csv", o],
            vec!["--speeds-kmh", "km/h"],
        ),
        (
            vec![
                "table3",
                &f,
                "--speeds-kmh",
                "1",
                "--distance-m",
                "1e5",
                "--csv",
                o,
            ],
            vec!["samples"],
        ),
        (
            vec!["optimise", &f, "--pareto", "100000", "--out", o],
            vec!["--pareto"],
        ),
        (
            vec!["optimise", &f, "--bounds-mm", "5,1e6", "--out", o],
            vec!["--bounds-mm", "mm"],
        ),
    ] {
        let r = hps(&args);
        assert_rejected(&r, &needles, &format!("{args:?}"));
        assert!(r.stdout.is_empty(), "{args:?}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

#[test]
fn former_extreme_vehicle_values_are_rejected_naming_the_field() {
    let d = scratch("fields");
    for (k, (pointer, value, field)) in [
        ("/axles/1/static_load_kg", 1e308, "axles[1].static_load_kg"),
        ("/units/0/piston_area_m2", 1e308, "units[0].piston_area_m2"),
        ("/oil/viscosity_pa_s", 1e308, "oil.viscosity_pa_s"),
        (
            "/body/pitch_inertia_kg_m2",
            1e-300,
            "body.pitch_inertia_kg_m2",
        ),
        ("/units/1/gas_volume_m3", 1e-15, "units[1].gas_volume_m3"),
        (
            "/conductors/0/diameter_m",
            1e300,
            "conductors[0].diameter_m",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let v = vehicle(&d, &format!("v{k}.json"), pointer, value);
        let out = d.join("ss.json");
        let r = hps(&["linearise", s(&v), "--json", "--out", s(&out)]);
        assert_eq!(r.status.code(), Some(1), "{field}");
        assert_rejected(&r, &[field, "expected a finite value from"], field);
        assert!(!out.exists());
    }
}

thread_local! {
    static PAPER_PATH: String =
        format!("{}/../../fixtures/saglam2016.json", env!("CARGO_MANIFEST_DIR"));
}

/// JSON pointers of numeric vehicle fields the property test perturbs.
const FIELDS: &[&str] = &[
    "/body/pitch_inertia_kg_m2",
    "/axles/1/position_m",
    "/axles/2/static_load_kg",
    "/axles/0/unsprung_mass_kg",
    "/axles/1/tyre/stiffness_n_per_m",
    "/axles/2/tyre/damping_n_s_per_m",
    "/units/0/piston_area_m2",
    "/units/1/gas_volume_m3",
    "/units/2/polytropic_index",
    "/units/0/valve/discharge_coefficient",
    "/units/1/valve/area_m2",
    "/units/2/valve/laminar_reynolds",
    "/units/0/floating_piston/mass_kg",
    "/units/1/seal_friction/force_n",
    "/units/2/stroke_limits_m/1",
    "/conductors/0/diameter_m",
    "/conductors/0/length_m",
    "/oil/density_kg_per_m3",
    "/oil/viscosity_pa_s",
    "/reference_road/speed_m_per_s",
    "/reference_road/band_cycles_per_m/1",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// `hps linearise` on one perturbed field (scaled by 10^k, or set to an
    /// edge value): success, or exit 1 with an error; never a panic or abort.
    #[test]
    fn linearise_errs_cleanly_or_succeeds(
        i in 0..FIELDS.len(),
        k in -30i32..30,
        edge in prop_oneof![Just(None), Just(Some(0.0)), Just(Some(-1.0)), Just(Some(1e308)), Just(Some(1e-300))],
    ) {
        let base: serde_json::Value = serde_json::from_str(PAPER).unwrap();
        let x0 = base.pointer(FIELDS[i]).and_then(|x| x.as_f64()).unwrap();
        let x = edge.unwrap_or(if x0 == 0.0 { 10f64.powi(k) } else { x0 * 10f64.powi(k) });
        let d = scratch(&format!("prop{i}"));
        let v = vehicle(&d, "v.json", FIELDS[i], x);
        let r = hps(&["linearise", s(&v)]);
        let err = String::from_utf8_lossy(&r.stderr);
        prop_assert!(matches!(r.status.code(), Some(0 | 1)), "{} = {x}: {:?} {err}", FIELDS[i], r.status);
        prop_assert!(!err.contains("panicked"), "{err}");
        if r.status.code() == Some(1) {
            prop_assert!(err.starts_with("error:"), "{} = {x}: {err}", FIELDS[i]);
        }
        std::fs::remove_dir_all(&d).ok();
    }
}
