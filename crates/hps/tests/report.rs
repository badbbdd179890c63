//! `hps report` end to end: the folder is complete and self-consistent, a
//! rerun is byte-identical, bad input writes nothing, and the committed
//! report under `reports/` still agrees with what the code computes.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn report(out: &Path, vehicle: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hps"))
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

/// Compares two CSV tables cell by cell: text exactly, numbers to `rel`.
fn assert_tables_agree(committed: &Path, fresh: &Path, rel: f64) {
    let (a, b) = (read_csv(committed), read_csv(fresh));
    assert_eq!(a.len(), b.len(), "{}: row count", committed.display());
    assert_eq!(a[0], b[0], "{}: header", committed.display());
    for (ra, rb) in a.iter().zip(&b).skip(1) {
        for (h, (x, y)) in a[0].iter().zip(ra.iter().zip(rb)) {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(u), Ok(v)) => assert!(
                    (u - v).abs() <= rel * u.abs().max(v.abs()).max(1e-12),
                    "{}: {h} committed {u}, computed {v}",
                    committed.display()
                ),
                _ => assert_eq!(x, y, "{}: {h}", committed.display()),
            }
        }
    }
}

#[test]
fn report_is_complete_repeatable_and_matches_the_committed_one() {
    let fixture = root().join("fixtures/saglam2016.json");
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
        "(a)", "(b)", "(c)", "(d)", "(e)", "(f)", "(g)", "(g2)", "(h)", "(i)",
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
    // The committed report cannot go stale silently. Spectral and linear
    // results are deterministic to rounding (1e-9); the nonlinear runs go
    // through an adaptive integrator at rtol 1e-7, whose step sequence can
    // differ in the last bits between CPUs (1e-5).
    let committed = root().join("reports/saglam2016");
    for (t, rel) in [
        ("tables/modes.csv", 1e-9),
        ("tables/equilibrium.csv", 1e-9),
        ("tables/kerb_statics.csv", 1e-9),
        ("tables/table2.csv", 1e-5),
        ("tables/table3.csv", 1e-5),
        ("tables/table3_inertance_spectral.csv", 1e-9),
        // The optimiser stops within its own tolerances (1 µm of diameter,
        // 1e-7 of the objective), on measures that contain the bump run.
        ("tables/pareto.csv", 1e-4),
        ("tables/schedule.csv", 1e-4),
        ("tables/paper_designs_measures.csv", 1e-5),
        // The conductor beyond the paper's law (section g2): nonlinear runs
        // and the optimiser as above.
        ("tables/table2_conductor_laws.csv", 1e-5),
        ("tables/table3_conductor_laws.csv", 1e-5),
        ("tables/validity_map.csv", 1e-5),
        ("tables/pareto_full_law.csv", 1e-4),
        ("tables/schedule_full_law.csv", 1e-4),
    ] {
        assert_tables_agree(&committed.join(t), &a.join(t), rel);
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
