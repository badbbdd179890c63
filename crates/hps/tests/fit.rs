//! `hps fit` end to end: targets written by hps's own commands from a
//! vehicle with perturbed parameters are fitted back (MODEL.md §7's check,
//! through files as a user would); bad input fails naming what is wrong,
//! with a non-zero exit and nothing written; the committed paper targets
//! and fitted fixture agree with the code and with the committed report.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn hps(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hps"))
        .args(args)
        .output()
        .expect("hps runs")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture() -> String {
    root()
        .join("fixtures/saglam2016.json")
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hps-fit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

const FREE: [&str; 4] = [
    "units[*].valve.area_m2=1e-5,1.5e-4",
    "units[*].gas_volume_m3*=0.5,2",
    "axles[F].unsprung_mass_kg=300,450",
    "conductors[*].length_m=1.5,4",
];

/// Perturbed truth: valve area 7.8e-5 m², gas volumes × 0.85, front
/// unsprung mass 385 kg, conductor length 3.1 m; the targets are what
/// `hps table2 --json`, `hps table3 --json`, `hps linearise --json` and
/// `hps frf` write for it, and the fit from the fixture's start values
/// must return the perturbed values to 1e-4 relative.
#[test]
fn targets_written_by_hps_are_fitted_back_through_files() {
    let d = tmp("recovery");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture()).unwrap()).unwrap();
    for u in v["units"].as_array_mut().unwrap() {
        u["valve"]["area_m2"] = 7.8e-5.into();
        let g = u["gas_volume_m3"].as_f64().unwrap();
        u["gas_volume_m3"] = (g * 0.85).into();
    }
    v["axles"][0]["unsprung_mass_kg"] = 385.0.into();
    v["conductors"][0]["length_m"] = 3.1.into();
    let truth = d.join("truth.json");
    std::fs::write(&truth, v.to_string()).unwrap();
    let t = truth.to_str().unwrap();
    let p = |n: &str| d.join(n).display().to_string();
    ok(&hps(&[
        "table2",
        t,
        "--designs",
        "10,30,unconnected",
        "--json",
        &p("t2.json"),
    ]));
    ok(&hps(&[
        "table3",
        t,
        "--designs",
        "10,30",
        "--speeds-kmh",
        "60,90",
        "--spectral-only",
        "--json",
        &p("t3.json"),
    ]));
    ok(&hps(&[
        "linearise",
        t,
        "--conductor-diameter-mm",
        "20",
        "--valve",
        "tangent",
        "--json",
        "--out",
        &p("lin.json"),
    ]));
    ok(&hps(&[
        "frf",
        t,
        "--designs",
        "20",
        "--valve",
        "tangent",
        "--points",
        "30",
        "--from-hz",
        "0.5",
        "--to-hz",
        "20",
        "--out",
        &p("frf"),
    ]));
    std::fs::write(
        d.join("targets.json"),
        r#"{"targets": [
            {"kind": "modes", "file": "lin.json", "design": 20, "valve": "tangent"},
            {"kind": "frf", "file": "frf/frf_d20mm.csv", "design": 20, "valve": "tangent", "columns": ["G22", "G23", "G33"]}
        ]}"#,
    )
    .unwrap();
    let mut args = vec![
        "fit".to_string(),
        fixture(),
        "--targets".into(),
        p("t2.json"),
        p("t3.json"),
        p("targets.json"),
        "--free".into(),
    ];
    args.extend(FREE.iter().map(|s| s.to_string()));
    args.extend([
        "--json".into(),
        p("fit.json"),
        "--out".into(),
        p("fitted.json"),
    ]);
    let out = hps(&args.iter().map(String::as_str).collect::<Vec<_>>());
    ok(&out);
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("fit.json")).unwrap()).unwrap();
    let truth = [7.8e-5, 0.85, 385.0, 3.1];
    for (k, p) in fit["fit"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let value = p["value"].as_f64().unwrap();
        let rel = (value - truth[k]).abs() / truth[k];
        // The FRF CSV prints about 10 significant digits, the JSON all:
        // far below the 1e-4 asked for.
        assert!(
            rel < 1e-4,
            "{}: {value} vs {} ({rel:e})",
            p["path"],
            truth[k]
        );
    }
    // The fitted file is a valid vehicle carrying the fitted values.
    let fitted: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("fitted.json")).unwrap()).unwrap();
    assert!((fitted["conductors"][0]["length_m"].as_f64().unwrap() - 3.1).abs() < 3.1e-4);
    assert!(fitted["provenance"]["conductors[].length_m"]
        .as_str()
        .unwrap()
        .starts_with("fitted to t2.json, t3.json, targets.json#1, targets.json#2"));
    ok(&hps(&["linearise", &p("fitted.json")]));
}

/// Bad input names what is wrong, exits 1 and writes nothing.
#[test]
fn bad_fit_input_is_named_and_nothing_is_written() {
    let d = tmp("bad");
    let targets = root()
        .join("fixtures/saglam2016-targets.json")
        .display()
        .to_string();
    let out_file = d.join("fitted.json");
    let start = fixture();
    // A bad --free is a usage error (exit 2); a bad target file exits 1.
    let check_code = |args: &[&str], needle: &str, code: i32| {
        let mut a = vec!["fit", start.as_str()];
        a.extend_from_slice(args);
        let o = out_file.display().to_string();
        a.extend(["--out", &o]);
        let out = hps(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected `{needle}` in: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out_file.exists(), "{args:?} wrote a file");
    };
    let check = |args: &[&str], needle: &str| check_code(args, needle, 1);
    // A path that names no field (and the keys it could have meant).
    check_code(
        &["--targets", &targets, "--free", "units[*].valve.aera_m2"],
        "has no field `aera_m2`",
        2,
    );
    // Bounds outside the field's validity (LIMITS: 1e-4 to 10 Pa s).
    check_code(
        &["--targets", &targets, "--free", "oil.viscosity_pa_s=0,50"],
        "outside its validity",
        2,
    );
    // An empty target set.
    std::fs::write(d.join("empty.json"), r#"{"targets": []}"#).unwrap();
    check(
        &[
            "--targets",
            &d.join("empty.json").display().to_string(),
            "--free",
            "oil.viscosity_pa_s",
        ],
        "`targets` is empty",
    );
    // A target at a speed outside the run commands' range (1-200 km/h, as
    // --speeds-kmh; 250 km/h passed the reference-road range, 1.8-252 km/h,
    // before a hostile-input sweep found the two differed) and a target for
    // an axle it does not have.
    std::fs::write(
        d.join("fast.json"),
        r#"{"road_class": "A", "band_cycles_per_m": [0.01, 0.5], "cells": [{"conductor_diameter_mm": 20, "speed_kmh": 250, "dlsc_percent": 3}]}"#,
    )
    .unwrap();
    for needle in ["fast.json", "250 km/h: expected a speed from 1 to 200 km/h"] {
        check(
            &[
                "--targets",
                &d.join("fast.json").display().to_string(),
                "--free",
                "oil.viscosity_pa_s",
            ],
            needle,
        );
    }
    std::fs::write(
        d.join("axle.json"),
        r#"{"bump_height_m": 0.1, "bump_length_m": 1.0, "speed_kmh": 5.0, "rows": [{"conductor_diameter_mm": 20, "axles": [{"name": "X", "peak_kn": 50}]}]}"#,
    )
    .unwrap();
    check(
        &[
            "--targets",
            &d.join("axle.json").display().to_string(),
            "--free",
            "oil.viscosity_pa_s",
        ],
        "axle `X` is not in the vehicle",
    );
    // A history with the tyre force of an axle the vehicle does not have
    // (it was ignored; found by a hostile-input sweep).
    std::fs::write(
        d.join("road.csv"),
        "distance_m,height_m\n0,0\n10,0.01\n20,0\n",
    )
    .unwrap();
    std::fs::write(d.join("h.csv"), "time_s,F_t_F_n,F_t_X_n\n0,1,2\n0.01,1,2\n").unwrap();
    std::fs::write(
        d.join("history.json"),
        r#"{"description": "x", "names": [], "targets": [{"kind": "history", "file": "h.csv", "road": "road.csv", "speed_kmh": 20, "design": 20}]}"#,
    )
    .unwrap();
    check(
        &[
            "--targets",
            &d.join("history.json").display().to_string(),
            "--free",
            "oil.viscosity_pa_s",
        ],
        "column `F_t_X_n`: axle `X` is not in the vehicle",
    );
    // Observed values no truck shows (found by a hostile-input sweep: 1e308
    // Hz "converged" and wrote the files; -1 Hz blamed the derived sigma).
    for (name, f, needle) in [
        ("huge-mode.json", "1e308", "natural_frequency_hz = 1e308"),
        ("negative-mode.json", "-1", "natural_frequency_hz = -1"),
    ] {
        std::fs::write(
            d.join(name),
            format!(
                r#"{{"targets": [{{"kind": "modes", "design": 20, "valve": "tangent", "modes": [{{"label": "pitch", "natural_frequency_hz": {f}}}]}}]}}"#
            ),
        )
        .unwrap();
        check(
            &[
                "--targets",
                &d.join(name).display().to_string(),
                "--free",
                "units[*].gas_volume_m3",
            ],
            needle,
        );
    }
    std::fs::write(
        d.join("huge-peak.json"),
        r#"{"bump_height_m": 0.1, "bump_length_m": 1.0, "speed_kmh": 5.0, "rows": [{"conductor_diameter_mm": 20, "axles": [{"name": "F", "peak_kn": 1e300}]}]}"#,
    )
    .unwrap();
    check(
        &[
            "--targets",
            &d.join("huge-peak.json").display().to_string(),
            "--free",
            "oil.viscosity_pa_s",
        ],
        "expected a force of at most 1e7 N",
    );
    // A design the vehicle cannot make: a conductor diameter for a vehicle without conductors.
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture()).unwrap()).unwrap();
    v["conductors"] = serde_json::json!([]);
    std::fs::write(d.join("unconnected.json"), v.to_string()).unwrap();
    let out = hps(&[
        "fit",
        &d.join("unconnected.json").display().to_string(),
        "--targets",
        &targets,
        "--free",
        "oil.viscosity_pa_s",
        "--out",
        &out_file.display().to_string(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("paper Table 2") && err.contains("conductor"),
        "{err}"
    );
    assert!(!out_file.exists());
}

/// `fixtures/saglam2016-targets.json` holds exactly the paper's values
/// that hps-study carries (Tables 2 and 3 as published), so the file a user
/// runs and the report's calibration fit the same numbers.
#[test]
fn the_paper_targets_file_holds_the_paper_values() {
    let text = std::fs::read_to_string(root().join("fixtures/saglam2016-targets.json")).unwrap();
    let file: hps_fit::targets::TargetFile = serde_json::from_str(&text).unwrap();
    let built = hps_fit::targets::paper_targets();
    assert_eq!(file.targets.len(), built.len());
    for ((name, spec), (fspec, fname)) in built.iter().zip(file.targets.iter().zip(&file.names)) {
        assert_eq!(name, fname);
        let (a, b) = (
            serde_json::to_value(spec).unwrap(),
            serde_json::to_value(fspec).unwrap(),
        );
        // The numbers, compared through the JSON form (the design labels are
        // informative only and not read).
        let nums = |v: &serde_json::Value| {
            let mut out = Vec::new();
            collect(v, &mut out);
            out
        };
        assert_eq!(nums(&a), nums(&b), "{name}");
    }
}

fn collect(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
        serde_json::Value::Array(a) => a.iter().for_each(|x| collect(x, out)),
        serde_json::Value::Object(o) => o.values().for_each(|x| collect(x, out)),
        _ => {}
    }
}

/// The committed fitted fixture is what the report's calibration section
/// fitted (study.json of the committed report), field by field, and lies
/// within MODEL.md §5's ranges (the fit's bounds).
#[test]
fn the_fitted_fixture_matches_the_committed_report() {
    let study: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("reports/saglam2016/study.json")).unwrap(),
    )
    .unwrap();
    let fitted: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/saglam2016-fitted.json")).unwrap(),
    )
    .unwrap();
    let params = study["calibration"]["parameters"]
        .as_array()
        .expect("a calibration section");
    assert_eq!(params.len(), hps::fit_cmd::PAPER_FREE.len());
    let get = |path: &str| -> Vec<f64> {
        match path {
            "units[*].valve.area_m2" => fitted["units"]
                .as_array()
                .unwrap()
                .iter()
                .map(|u| u["valve"]["area_m2"].as_f64().unwrap())
                .collect(),
            "units[*].gas_volume_m3" => fitted["units"]
                .as_array()
                .unwrap()
                .iter()
                .map(|u| u["gas_volume_m3"].as_f64().unwrap())
                .collect(),
            "conductors[*].length_m" => vec![fitted["conductors"][0]["length_m"].as_f64().unwrap()],
            "oil.viscosity_pa_s" => vec![fitted["oil"]["viscosity_pa_s"].as_f64().unwrap()],
            "axles[*].tyre.damping_n_s_per_m" => fitted["axles"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a["tyre"]["damping_n_s_per_m"].as_f64().unwrap())
                .collect(),
            other => panic!("unexpected parameter {other}"),
        }
    };
    let start: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture()).unwrap()).unwrap();
    for p in params {
        let path = p["path"].as_str().unwrap();
        let value = p["value"].as_f64().unwrap();
        let (lo, hi) = (p["lo"].as_f64().unwrap(), p["hi"].as_f64().unwrap());
        assert!(lo <= value && value <= hi, "{path}");
        for (k, got) in get(path).iter().enumerate() {
            let want = if path == "units[*].gas_volume_m3" {
                start["units"][k]["gas_volume_m3"].as_f64().unwrap() * value
            } else {
                value
            };
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1e-12),
                "{path}[{k}]: {got} vs {want}"
            );
        }
    }
}

/// A discrete choice compared by fitting each: targets written from the
/// truck with conductor inertance (d = 10 mm, where the line's inertance
/// shapes the tandem's anti-phase mode) are fitted best with the
/// inertance law among the six conductor laws, and the fit recovers the
/// valve area there (1e-4; the truth is 7.0e-5 m²). The FRF is of the
/// tangent linearisation at rest, where Churchill's all-regime friction
/// equals the laminar law (Re → 0), so laminar and all-regime tie and the
/// command says so; the first of them, laminar, is kept.
#[test]
fn each_conductor_law_picks_the_law_the_targets_came_from() {
    let d = tmp("laws");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture()).unwrap()).unwrap();
    for u in v["units"].as_array_mut().unwrap() {
        u["valve"]["area_m2"] = 7.0e-5.into();
    }
    let truth = d.join("truth.json");
    std::fs::write(&truth, v.to_string()).unwrap();
    let t = truth.to_str().unwrap();
    let p = |n: &str| d.join(n).display().to_string();
    ok(&hps(&[
        "frf",
        t,
        "--designs",
        "10",
        "--valve",
        "tangent",
        "--points",
        "40",
        "--from-hz",
        "0.5",
        "--to-hz",
        "20",
        "--conductor-dynamics",
        "inertance",
        "--out",
        &p("frf"),
    ]));
    std::fs::write(
        d.join("targets.json"),
        r#"{"targets": [{"kind": "frf", "file": "frf/frf_d10mm.csv", "design": 10, "valve": "tangent", "sigma_db": 0.1, "sigma_deg": 1}]}"#,
    )
    .unwrap();
    let out = hps(&[
        "fit",
        &fixture(),
        "--targets",
        &p("targets.json"),
        "--free",
        "units[*].valve.area_m2=1e-5,1.5e-4",
        "--each-conductor-law",
        "--json",
        &p("fit.json"),
    ]);
    ok(&out);
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("fit.json")).unwrap()).unwrap();
    let choices = fit["conductor_law_choices"].as_array().unwrap();
    assert_eq!(choices.len(), 6);
    let best = choices
        .iter()
        .min_by(|a, b| {
            a["cost_fitted"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["cost_fitted"].as_f64().unwrap())
        })
        .unwrap();
    assert_eq!(best["conductor_friction"], "laminar", "{choices:?}");
    assert_eq!(best["conductor_dynamics"], "inertance", "{choices:?}");
    // The winner reproduces the targets (cost at the noise floor), the others do not.
    assert!(best["cost_fitted"].as_f64().unwrap() < 1e-6, "{choices:?}");
    let value = fit["fit"]["parameters"][0]["value"].as_f64().unwrap();
    assert!((value - 7.0e-5).abs() < 7.0e-9, "{value}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("all-regime, inertance fits as well"),
        "{text}"
    );
}
