//! `hps report` end to end: the folder is complete and self-consistent, a
//! rerun is byte-identical, bad input writes nothing, and the committed
//! report under `reports/` still agrees with what the code computes.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `hps report VEHICLE --out OUT`, run from the repository's root as the
/// README does (so a relative vehicle path reads as in the committed page).
fn report(out: &Path, vehicle: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hps"))
        .current_dir(root())
        .args([
            "report",
            vehicle.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("hps runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hps-report-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

fn read_csv(p: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(p)
        .unwrap_or_else(|_| panic!("{} missing", p.display()))
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// Compares two CSV tables cell by cell: text exactly, numbers to `rel` of
/// the largest magnitude in their column (so a history's zero crossings are
/// judged on the history's scale).
fn assert_tables_agree(committed: &Path, fresh: &Path, rel: f64) {
    let (a, b) = (read_csv(committed), read_csv(fresh));
    assert_eq!(a.len(), b.len(), "{}: row count", committed.display());
    assert_eq!(a[0], b[0], "{}: header", committed.display());
    let scale: Vec<f64> = (0..a[0].len())
        .map(|j| {
            a.iter()
                .skip(1)
                .filter_map(|r| r.get(j)?.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .fold(0.0, |m: f64, v| m.max(v.abs()))
        })
        .collect();
    for (ra, rb) in a.iter().zip(&b).skip(1) {
        for (j, (h, (x, y))) in a[0].iter().zip(ra.iter().zip(rb)).enumerate() {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(u), Ok(v)) if u.is_finite() || v.is_finite() => assert!(
                    (u - v).abs() <= rel * scale[j].max(1e-300),
                    "{}: {h} committed {u}, computed {v}",
                    committed.display()
                ),
                _ => assert_eq!(x, y, "{}: {h}", committed.display()),
            }
        }
    }
}

/// Splits text into non-numeric runs and numbers (`-?digits[.digits][e±digits]`).
fn tokens(text: &str) -> Vec<Result<f64, String>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut lit) = (0, String::new());
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        if !starts {
            let ch = text[i..].chars().next().unwrap();
            lit.push(ch);
            i += ch.len_utf8();
            continue;
        }
        let mut j = i + 1;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        if j + 1 < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let k = j + 1 + usize::from(b[j + 1] == b'-' || b[j + 1] == b'+');
            if k < b.len() && b[k].is_ascii_digit() {
                j = k;
                while j < b.len() && b[j].is_ascii_digit() {
                    j += 1;
                }
            }
        }
        match text[i..j].parse::<f64>() {
            Ok(v) => {
                if !lit.is_empty() {
                    out.push(Err(std::mem::take(&mut lit)));
                }
                out.push(Ok(v));
            }
            Err(_) => lit.push_str(&text[i..j]),
        }
        i = j;
    }
    if !lit.is_empty() {
        out.push(Err(lit));
    }
    out
}

/// Compares two text files (HTML, SVG, JSON) token by token: text exactly
/// (the tool version masked), numbers within `tol(committed, computed)`.
fn assert_text_agrees(committed: &Path, fresh: &Path, tol: impl Fn(f64, f64) -> bool) {
    let version = format!("hps {}", env!("CARGO_PKG_VERSION"));
    let read = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap_or_else(|_| panic!("{} missing", p.display()))
            .replace(&version, "hps VERSION")
    };
    let (a, b) = (tokens(&read(committed)), tokens(&read(fresh)));
    assert_eq!(a.len(), b.len(), "{}: token count", committed.display());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        match (x, y) {
            (Ok(u), Ok(v)) => assert!(
                tol(*u, *v),
                "{}: number {k}: committed {u}, computed {v}",
                committed.display()
            ),
            _ => assert_eq!(x, y, "{}: token {k}", committed.display()),
        }
    }
}

#[test]
fn report_is_complete_repeatable_and_matches_the_committed_one() {
    let fixture = PathBuf::from("fixtures/saglam2016.json");
    let (a, b) = (tmp("a"), tmp("b"));
    for out in [&a, &b] {
        let o = report(out, &fixture);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // Every file that index.html references exists.
    let html = std::fs::read_to_string(a.join("index.html")).unwrap();
    let refs = hps_report::referenced_files(&html);
    assert!(refs.len() >= 15, "only {} references", refs.len());
    for r in &refs {
        assert!(
            a.join(r).is_file(),
            "index.html references {r}, which is missing"
        );
    }
    for section in [
        "The answer",
        "(a)",
        "(b)",
        "(c)",
        "(d)",
        "(e)",
        "(f)",
        "(g)",
        "(g2)",
        "(h)",
        "Parameters and their sources",
    ] {
        assert!(html.contains(section), "section {section} missing");
    }
    // Same inputs, byte-identical CSV and JSON.
    let mut checked = 0;
    for entry in walk(&a) {
        let rel = entry.strip_prefix(&a).unwrap();
        if matches!(
            entry.extension().and_then(|e| e.to_str()),
            Some("csv" | "json")
        ) {
            assert_eq!(
                std::fs::read(&entry).unwrap(),
                std::fs::read(b.join(rel)).unwrap(),
                "{} differs between runs",
                rel.display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 10);
    // The committed report cannot go stale silently: every file it has is
    // generated, and every generated file is committed, with the same
    // content. Spectral and linear results are deterministic to rounding
    // (1e-9); the nonlinear runs go through an adaptive integrator at rtol
    // 1e-7, whose step sequence can differ in the last bits between CPUs
    // (1e-5); the optimiser stops within its own tolerances (1 µm of
    // diameter, 1e-7 of the objective) on measures that contain the bump
    // run (1e-4), and so does the calibration (section e2: its steps stop
    // below 1e-9 scaled units, its cost stalls at 1e-10). Figures and the page: numbers as drawn or printed (to 4
    // significant digits, 1e-3; SVG coordinates within a pixel).
    let optimiser = ["pareto", "schedule", "calibration"];
    assert_report_agrees(&root().join("reports/saglam2016"), &a, |name| {
        if STRICT.contains(&name) || name.starts_with("frf/") {
            1e-9
        } else if optimiser.iter().any(|o| name.contains(o)) {
            1e-4
        } else {
            1e-5
        }
    });
}

/// The paper report's tables computed without an adaptive run (1e-9).
const STRICT: [&str; 4] = [
    "tables/modes.csv",
    "tables/equilibrium.csv",
    "tables/kerb_statics.csv",
    "tables/table3_inertance_spectral.csv",
];

/// The committed report `committed` has the files of the fresh one and
/// agrees with it: CSVs to `csv_tol(name)` relative, JSON to 1e-4, SVGs
/// within a pixel, the page to its printed digits.
fn assert_report_agrees(committed: &Path, fresh: &Path, csv_tol: impl Fn(&str) -> f64) {
    let rel = |p: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = walk(p)
            .into_iter()
            .map(|f| f.strip_prefix(p).unwrap().to_path_buf())
            .collect();
        v.sort();
        v
    };
    assert_eq!(rel(committed), rel(fresh), "the committed report's files");
    for f in rel(committed) {
        let (c, g) = (committed.join(&f), fresh.join(&f));
        let name = f.to_string_lossy().to_string();
        match f.extension().and_then(|e| e.to_str()) {
            Some("csv") => assert_tables_agree(&c, &g, csv_tol(&name)),
            Some("json") => assert_text_agrees(&c, &g, |u, v| {
                (u - v).abs() <= 1e-4 * u.abs().max(v.abs()) + 1e-9
            }),
            Some("svg") => assert_text_agrees(&c, &g, |u, v| {
                (u - v).abs() <= 1.0 + 1e-3 * u.abs().max(v.abs())
            }),
            Some("html") => assert_text_agrees(&c, &g, |u, v| {
                (u - v).abs() <= 1e-3 * u.abs().max(v.abs()) + 1e-9
            }),
            other => panic!("{name}: unexpected kind of file {other:?}"),
        }
    }
}

#[test]
fn a_bad_vehicle_file_writes_nothing() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    let text = std::fs::read_to_string(root().join("fixtures/saglam2016.json"))
        .unwrap()
        .replacen("\"static_load_kg\": 4500.0", "\"static_load_kg\": -1", 1);
    std::fs::write(&bad, text).unwrap();
    let out = dir.join("report");
    let o = report(&out, &bad);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("axles[1].static_load_kg = -1"));
    assert!(!out.exists(), "a failed run left {}", out.display());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name())
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "temporary files left behind: {leftovers:?}"
    );
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

/// `hps report --designs`: the main study uses the designs given, and its
/// Table 2 is exactly what `hps table2` computes for the same designs (the
/// reference: the table2 verb, the same library function); the sections
/// about the paper's design set are left out with a note.
#[test]
fn report_designs_flag_sets_the_studys_designs() {
    let out = tmp("designs");
    let o = Command::new(env!("CARGO_BIN_EXE_hps"))
        .current_dir(root())
        .args([
            "report",
            "fixtures/saglam2016.json",
            "--designs",
            "25,unconnected",
            "--spectral-only",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("hps runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let study: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("study.json")).unwrap()).unwrap();
    let t2 = Command::new(env!("CARGO_BIN_EXE_hps"))
        .current_dir(root())
        .args([
            "table2",
            "fixtures/saglam2016.json",
            "--designs",
            "25,unconnected",
            "--json",
            out.join("t2.json").to_str().unwrap(),
        ])
        .output()
        .expect("hps runs");
    assert!(
        t2.status.success(),
        "{}",
        String::from_utf8_lossy(&t2.stderr)
    );
    let t2: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("t2.json")).unwrap()).unwrap();
    // Bit-identical: the same computation on the same designs.
    assert_eq!(study["table2"], t2);
    let labels: Vec<&str> = study["table2"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["design"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["d = 25 mm", "unconnected"]);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("--designs chose d = 25 mm, unconnected"));
    assert!(
        !html.contains("(g2) The conductor beyond"),
        "(g2) compares the paper's designs"
    );
    assert!(html.contains("(g)") && html.contains("(h)"));
    assert!(out.join("frf/frf_d25mm.csv").is_file());
    assert!(!out.join("frf/frf_d10mm.csv").exists());
}

/// The full-vehicle report (MODEL.md §6) of the paper's truck, per-side
/// lines against diagonal ones, end to end. Independent references: on
/// identical tracks its left tandem's spectral DLSC at 90 km/h is the half
/// vehicle's (the committed paper report's Table 3, d = 20 mm, 1e-6), and
/// over the full-width bump each wheel peaks as the half vehicle's axle
/// (Table 2, d = 20 mm, 1e-4: two adaptive runs); on a kerb under ML the
/// per-side line keeps the left tandem's two loads equal (connected units
/// have one pressure, limit case, 1e-9); the nonlinear two-track run agrees
/// with the spectral DLSC within 2 %. Then the committed report under
/// `reports/saglam2016-full` still agrees with what the code computes.
#[test]
fn the_full_vehicle_report_checks_out_and_matches_the_committed_one() {
    let a = tmp("full");
    let o = Command::new(env!("CARGO_BIN_EXE_hps"))
        .current_dir(root())
        .args([
            "report",
            "fixtures/saglam2016-full.json",
            "--compare",
            "fixtures/saglam2016-full-diagonal.json",
            "--out",
            a.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let study: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("study.json")).unwrap()).unwrap();
    let per_side = &study["variants"][0];
    assert_eq!(per_side["label"], "ML-RL + MR-RR");
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    let cell = |file: &str, design: &str, key: &str, col: &str| -> f64 {
        let rows = read_csv(&root().join("reports/saglam2016/tables").join(file));
        let c = rows[0].iter().position(|h| h == col).unwrap();
        rows.iter()
            .find(|r| r[0] == design && r[1] == key)
            .map(|r| r[c].parse().unwrap())
            .unwrap()
    };
    // Single track at 90 km/h (index 3), group tandem-left (index 1).
    let dlsc = num(&per_side["single_track"][3]["groups"][1]["dlsc_percent"]);
    let half = cell("table3.csv", "d = 20 mm", "90", "spectral_dlsc_percent");
    assert!((dlsc - half).abs() <= 1e-6 * half, "{dlsc} vs {half}");
    let peaks = &per_side["bump_full_width"]["axles"];
    for (i, axle) in ["F", "M", "R"].iter().enumerate() {
        let want = cell("table2.csv", "d = 20 mm", axle, "peak_kn");
        for side in 0..2 {
            let got = num(&peaks[2 * i + side]["peak_kn"]);
            assert!(
                (got - want).abs() <= 1e-4 * want,
                "{axle} {side}: {got} vs {want}"
            );
        }
    }
    let kerb = &per_side["kerb"]["tyre_force_kn"];
    let (ml, rl) = (num(&kerb[2]), num(&kerb[4]));
    assert!((ml - rl).abs() <= 1e-9 * ml, "{ml} vs {rl}");
    let td = &study["time_domain_check"]["groups"];
    for g in 0..2 {
        let (t, s) = (
            num(&td[g]["dlsc_percent"]),
            num(&per_side["two_track"][3]["groups"][g]["dlsc_percent"]),
        );
        assert!(
            (t - s).abs() <= 0.02 * s,
            "group {g}: time {t} vs spectral {s}"
        );
    }

    assert_report_agrees(&root().join("reports/saglam2016-full"), &a, |name| {
        // The bump runs are adaptive (1e-5); the rest is linear and spectral.
        if name.contains("bump") {
            1e-5
        } else {
            1e-7
        }
    });
}
