//! Fault tests of the `hps` binary: a failed run is an error; every output
//! (single file, file set, report folder) appears complete or not at all;
//! existing files survive a full disk, a target of the wrong kind, a failed
//! rename, SIGTERM and SIGKILL; stale temporaries are cleaned by a later
//! run; a full stdout and a closed stderr are handled.
//!
//! The full disk is injected (`HPS_TEST_FAULT=disk-full-after=N`, see
//! `crates/hps/src/io.rs`): a small tmpfs needs root.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const PAPER: &str = include_str!("../../../fixtures/saglam2016.json");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hps"))
}

fn hps(args: &[&str]) -> Output {
    bin().args(args).output().expect("hps runs")
}

fn hps_fault(fault: &str, args: &[&str]) -> Output {
    bin()
        .env("HPS_TEST_FAULT", fault)
        .args(args)
        .output()
        .expect("hps runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hps-faults-{}-{name}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn fixture() -> String {
    format!(
        "{}/../../fixtures/saglam2016.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The fixture edited through its JSON, written into `dir`.
fn vehicle(dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let mut v: serde_json::Value = serde_json::from_str(PAPER).unwrap();
    edit(&mut v);
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    p
}

/// The fixture without conductors: every verb is fast on it.
fn no_conductors(dir: &Path) -> PathBuf {
    vehicle(dir, "noc.json", |v| v["conductors"] = serde_json::json!([]))
}

/// Every file under `dir` (relative path → content).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(root).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Names in `dir` that start with a dot (temporaries are hidden).
fn hidden(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

fn assert_failed(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "expected `{n}` in: {err}");
    }
}

// ---------------------------------------------------------------------------
// A failed integration is an error.

#[test]
fn a_failed_road_run_exits_1_and_keeps_only_a_partial_history() {
    let d = scratch("road-fail");
    let road = d.join("big.csv");
    std::fs::write(&road, "distance_m,height_m\n0,0\n1,1e300\n2,0\n3,0\n").unwrap();
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // A complete result of an earlier run stays as it was.
    std::fs::write(out.join("road.csv"), "earlier result").unwrap();
    let vehicle = fixture();
    let run = || {
        hps(&[
            "simulate",
            "road",
            &vehicle,
            "--speed-kmh",
            "60",
            "--profile-csv",
            s(&road),
            "--out",
            s(&out),
        ])
    };
    let o = run();
    assert_failed(
        &o,
        &[
            "the simulation failed",
            "stopped at t = ",
            "IntegratorFailed",
            "road.partial.csv",
        ],
    );
    assert_eq!(
        std::fs::read(out.join("road.csv")).unwrap(),
        b"earlier result"
    );
    assert!(!out.join("road_tyre_forces.svg").exists());
    let partial = std::fs::read_to_string(out.join("road.partial.csv")).unwrap();
    assert!(partial.starts_with("time_s,"), "{partial}");
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    // No peak table from the partial history on stdout.
    assert!(!String::from_utf8_lossy(&o.stdout).contains("peak tyre force"));

    // A later complete run of the same name supersedes the partial history:
    // it is removed, and the run says so (two disagreeing histories stayed
    // side by side before; found by a hostile-input sweep).
    std::fs::write(&road, "distance_m,height_m\n0,0\n1,0.01\n2,0\n3,0\n").unwrap();
    let o = run();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("an earlier run's partial history"));
    assert!(!out.join("road.partial.csv").exists());
    assert!(std::fs::read_to_string(out.join("road.csv"))
        .unwrap()
        .starts_with("time_s,"));
}

/// A valve area of 1e-9 m² at the rear unit makes the bump run stop early
/// (MaxStepsReached near t = 3.15 s; the stochastic linearisation still
/// converges): `table2` and `report` must fail, naming the design, the time
/// and the status, and write nothing.
#[test]
fn a_failed_bump_run_fails_table2_and_report() {
    let d = scratch("bump-fail");
    let v = vehicle(&d, "tiny_rear_valve.json", |v| {
        v["units"][2]["valve"]["area_m2"] = serde_json::json!(1e-9);
        v["conductors"] = serde_json::json!([]);
    });
    let csv = d.join("t2.csv");
    let report = d.join("report");
    // Both at once (each is one long run).
    let t2 = bin()
        .args([
            "table2",
            s(&v),
            "--designs",
            "unconnected",
            "--csv",
            s(&csv),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let rep = hps(&["report", s(&v), "--out", s(&report), "--spectral-only"]);
    let t2 = t2.wait_with_output().unwrap();
    assert_failed(
        &t2,
        &[
            "unconnected: the bump run stopped at t = ",
            "MaxStepsReached",
        ],
    );
    assert!(!csv.exists());
    assert!(!String::from_utf8_lossy(&t2.stdout).contains("peak_kn"));
    assert_failed(
        &rep,
        &[
            "unconnected: the bump run",
            "stopped at t = ",
            "IntegratorFailed",
        ],
    );
    assert!(!report.exists());
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

// ---------------------------------------------------------------------------
// Targets of the wrong kind.

#[test]
fn targets_of_the_wrong_kind_are_refused_and_left_untouched() {
    let d = scratch("kind");
    let f = fixture();
    // report --out at a regular file.
    let file = d.join("notes.txt");
    std::fs::write(&file, "my notes").unwrap();
    let o = hps(&["report", &f, "--out", s(&file)]);
    assert_failed(&o, &["notes.txt", "existing file"]);
    assert_eq!(std::fs::read(&file).unwrap(), b"my notes");
    // report --out at a folder that is no report.
    let docs = d.join("docs");
    std::fs::create_dir(&docs).unwrap();
    std::fs::write(docs.join("thesis.tex"), "years of work").unwrap();
    let o = hps(&["report", &f, "--out", s(&docs)]);
    assert_failed(&o, &["docs", "does not look like an hps report"]);
    assert_eq!(
        std::fs::read(docs.join("thesis.tex")).unwrap(),
        b"years of work"
    );
    // A single file at a folder.
    let o = hps(&["linearise", &f, "--json", "--out", s(&docs)]);
    assert_failed(&o, &["docs", "is a folder"]);
    assert_eq!(snapshot(&docs).len(), 1);
    // A file set into a "folder" that is a file.
    let o = hps(&["frf", &f, "--points", "20", "--out", s(&file)]);
    assert_failed(&o, &["notes.txt", "is a file"]);
    assert_eq!(std::fs::read(&file).unwrap(), b"my notes");
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

/// Found by a hostile-input sweep: a symlink, a FIFO or a device at an
/// output path was replaced by a regular file (as root even /dev/null), and
/// a folder that only looked like a report (an index.html and a study.json
/// by name) lost a user's file.
#[test]
fn links_fifos_and_foreign_report_folders_are_refused_and_left_untouched() {
    use std::os::unix::fs::FileTypeExt;
    let d = scratch("special");
    let v = no_conductors(&d);
    let kind = |p: &Path| std::fs::symlink_metadata(p).unwrap().file_type();
    // A symlink to a user's file: neither the link nor its target changes.
    let target = d.join("mine.json");
    std::fs::write(&target, "mine").unwrap();
    let link = d.join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = hps(&["linearise", s(&v), "--json", "--out", s(&link)]);
    assert_failed(&o, &["link.json", "symbolic link"]);
    assert!(kind(&link).is_symlink());
    assert_eq!(std::fs::read(&target).unwrap(), b"mine");
    // A FIFO (mkfifo): still a FIFO afterwards.
    let fifo = d.join("pipe.csv");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let o = hps(&[
        "table2",
        s(&v),
        "--designs",
        "unconnected",
        "--csv",
        s(&fifo),
    ]);
    assert_failed(&o, &["pipe.csv", "FIFO"]);
    assert!(kind(&fifo).is_fifo());
    // report --out at a symlink to a folder.
    let real = d.join("real");
    std::fs::create_dir(&real).unwrap();
    let dir_link = d.join("report-link");
    std::os::unix::fs::symlink(&real, &dir_link).unwrap();
    let o = hps(&["report", s(&v), "--spectral-only", "--out", s(&dir_link)]);
    assert_failed(&o, &["report-link", "symbolic link"]);
    assert!(kind(&dir_link).is_symlink());
    // A folder with an index.html and a study.json that hps did not write.
    let site = d.join("site");
    std::fs::create_dir(&site).unwrap();
    std::fs::write(site.join("index.html"), "hi").unwrap();
    std::fs::write(site.join("study.json"), "not json").unwrap();
    std::fs::write(site.join("thesis.tex"), "years of work").unwrap();
    let o = hps(&["report", s(&v), "--spectral-only", "--out", s(&site)]);
    assert_failed(&o, &["site", "does not look like an hps report"]);
    assert_eq!(snapshot(&site).len(), 3);
    // A real hps report with a user's file added: refused, naming the file.
    let report = d.join("report");
    let o = hps(&["report", s(&v), "--spectral-only", "--out", s(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    std::fs::write(report.join("notes.txt"), "my notes").unwrap();
    let o = hps(&["report", s(&v), "--spectral-only", "--out", s(&report)]);
    assert_failed(&o, &["notes.txt", "no hps report writes"]);
    assert_eq!(
        std::fs::read(report.join("notes.txt")).unwrap(),
        b"my notes"
    );
    // Without it, the report is replaced as before.
    std::fs::remove_file(report.join("notes.txt")).unwrap();
    let o = hps(&["report", s(&v), "--spectral-only", "--out", s(&report)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

// ---------------------------------------------------------------------------
// A full disk, injected.

fn frf_into(out: &Path, fault: Option<&str>) -> Output {
    let args = ["frf", &fixture(), "--points", "30", "--out", s(out)].map(String::from);
    let mut c = bin();
    c.args(&args);
    if let Some(f) = fault {
        c.env("HPS_TEST_FAULT", f);
    }
    c.output().unwrap()
}

#[test]
fn a_full_disk_leaves_an_frf_set_as_it_was() {
    let d = scratch("frf-full");
    let out = d.join("frf");
    let o = frf_into(&out, None);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&out);
    assert_eq!(before.len(), 12, "{:?}", before.keys());
    let total: usize = before.values().map(Vec::len).sum();
    for n in [0, 1, total / 3, total / 2, total - 1] {
        let o = frf_into(&out, Some(&format!("disk-full-after={n}")));
        assert_failed(&o, &["no space left", "were not written"]);
        assert_eq!(snapshot(&out), before, "disk full after {n} bytes");
        assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    }
    // A failed rename half-way through the renames: the files already
    // replaced are put back.
    let o = frf_into(&out, Some("fail-rename-at=6"));
    assert_failed(&o, &["rename failure injected"]);
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    // Into a new folder: nothing at all, not even the folder.
    let fresh = d.join("new/frf");
    let o = frf_into(&fresh, Some(&format!("disk-full-after={}", total / 2)));
    assert_failed(&o, &["no space left"]);
    assert!(!d.join("new").exists());
}

#[test]
fn a_full_disk_writes_neither_the_bump_csv_nor_its_svg() {
    let d = scratch("bump-full");
    let run = |out: &Path, fault: Option<&str>| {
        let mut c = bin();
        c.args(["simulate", "bump", &fixture(), "--out", s(out)]);
        if let Some(f) = fault {
            c.env("HPS_TEST_FAULT", f);
        }
        c.output().unwrap()
    };
    let out = d.join("bump");
    let o = run(&out, None);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&out);
    assert_eq!(before.len(), 2);
    let csv_len = before[Path::new("bump.csv")].len() as u64;
    // Into a new folder, the disk full just after the CSV: a CSV without its
    // SVG must not appear.
    let fresh = d.join("fresh");
    let o = run(&fresh, Some(&format!("disk-full-after={}", csv_len + 10)));
    assert_failed(&o, &["no space left", "were not written"]);
    assert!(!fresh.exists());
    // Over an earlier result: it stays as it was.
    for n in [10, csv_len, csv_len + 10] {
        let o = run(&out, Some(&format!("disk-full-after={n}")));
        assert_failed(&o, &["no space left"]);
        assert_eq!(snapshot(&out), before, "after {n} bytes");
        assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    }
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

#[test]
fn a_full_disk_keeps_the_previous_report() {
    let d = scratch("report-full");
    let v = no_conductors(&d);
    let out = d.join("report");
    let o = hps(&["report", s(&v), "--out", s(&out), "--spectral-only"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&out);
    let total: usize = before.values().map(Vec::len).sum();
    let o = hps_fault(
        &format!("disk-full-after={}", total / 2),
        &["report", s(&v), "--out", s(&out), "--spectral-only"],
    );
    assert_failed(&o, &["no space left", "cannot write the report"]);
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

// ---------------------------------------------------------------------------
// Killed while writing.

fn wait_for(dir: &Path, prefix: &str, child: &mut Child) -> String {
    let t0 = Instant::now();
    loop {
        if let Some(n) = hidden(dir).into_iter().find(|n| n.starts_with(prefix)) {
            return n;
        }
        if let Ok(Some(st)) = child.try_wait() {
            panic!("hps ended ({st}) before {prefix}… appeared");
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "no {prefix}…");
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn spawn_report(v: &Path, out: &Path, fault: &str) -> Child {
    bin()
        .env("HPS_TEST_FAULT", fault)
        .args(["report", s(v), "--out", s(out), "--spectral-only"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: &str) {
    let st = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
}

/// A first report, with an edit so that a rerun's content differs.
fn old_report(d: &Path, v: &Path) -> (PathBuf, BTreeMap<PathBuf, Vec<u8>>) {
    let out = d.join("report");
    let o = hps(&["report", s(v), "--out", s(&out), "--spectral-only"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(out.join("index.html"), "the old report").unwrap();
    (out.clone(), snapshot(&out))
}

#[test]
fn sigterm_during_a_report_write_rolls_back() {
    let d = scratch("term");
    let v = no_conductors(&d);
    let (out, before) = old_report(&d, &v);
    // While the temporary folder fills.
    let mut c = spawn_report(&v, &out, "delay-per-file-ms=200");
    wait_for(&d, ".report.hps-tmp.", &mut c);
    signal(&c, "-TERM");
    let o = c.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("stopped by signal 15"),
        "{}",
        stderr(&o)
    );
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
    // In the swap window, the old folder moved aside: it is put back.
    let mut c = spawn_report(&v, &out, "delay-in-swap-ms=5000");
    wait_for(&d, ".report.hps-old.", &mut c);
    assert!(!out.exists(), "the window: the old folder is aside");
    signal(&c, "-INT");
    let o = c.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

#[test]
fn after_sigkill_a_later_run_cleans_up_and_restores() {
    let d = scratch("kill");
    let v = no_conductors(&d);
    let (out, before) = old_report(&d, &v);
    // Killed while writing the temporary folder: the old report is intact.
    let mut c = spawn_report(&v, &out, "delay-per-file-ms=200");
    let tmp = wait_for(&d, ".report.hps-tmp.", &mut c);
    c.kill().unwrap();
    c.wait().unwrap();
    assert_eq!(snapshot(&out), before);
    assert!(d.join(&tmp).exists(), "SIGKILL leaves the temporary");
    // Killed in the swap window: the old report is aside, intact.
    let mut c = spawn_report(&v, &out, "delay-in-swap-ms=5000");
    let old = wait_for(&d, ".report.hps-old.", &mut c);
    c.kill().unwrap();
    c.wait().unwrap();
    assert!(!out.exists());
    assert_eq!(snapshot(&d.join(&old)), before);
    // Any later run that writes into the folder sweeps it: the swap is
    // undone and every temporary of the dead processes removed.
    let o = hps(&[
        "linearise",
        &fixture(),
        "--json",
        "--out",
        s(&d.join("ss.json")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&d).is_empty(), "{:?}", hidden(&d));
}

// ---------------------------------------------------------------------------
// stdout and stderr.

#[test]
fn a_full_stdout_is_an_error_and_a_closed_pipe_is_not() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = bin()
        .args(["linearise", &fixture()])
        .stdout(full)
        .output()
        .unwrap();
    assert_failed(&o, &["cannot write to standard output", "No space left"]);
    // `hps … | head`: the reader goes away; that is no error.
    let mut c = bin()
        .args(["frf", &fixture(), "--points", "20", "--out"])
        .arg(scratch("pipe"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(c.stdout.take());
    let o = c.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "{}", stderr(&o));
}

#[test]
fn a_closed_stderr_does_not_panic() {
    // stderr closed (`2>&-`): the error path exits 1, not 101.
    let o = Command::new("sh")
        .args(["-c", "exec \"$0\" \"$@\" 2>&-"])
        .arg(env!("CARGO_BIN_EXE_hps"))
        .args(["linearise", "/nonexistent/truck.json"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    // stderr a pipe whose reader has gone (EPIPE on every write): a failed
    // run exits 1, a usage error (clap's value parser) 2, neither panics.
    for (args, code) in [
        (["frf", "/nonexistent/truck.json", "--designs", "10"], 1),
        (["frf", "/nonexistent/truck.json", "--designs", "banana"], 2),
    ] {
        let mut c = bin()
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(c.stderr.take());
        assert_eq!(c.wait().unwrap().code(), Some(code), "{args:?}");
    }
    // With stderr closed, no message leaks into an output file that took
    // descriptor 2.
    let d = scratch("closed-stderr");
    let json = d.join("ss.json");
    let o = Command::new("sh")
        .args(["-c", "exec \"$0\" \"$@\" 2>&-"])
        .arg(env!("CARGO_BIN_EXE_hps"))
        .args(["linearise", &fixture(), "--json", "--out", s(&json)])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert!(v["state_space"]["A"].is_array());
}

// ---------------------------------------------------------------------------
// Names and sets.

#[test]
fn design_lists_must_be_non_empty_and_distinct() {
    let f = fixture();
    // clap's value parser reads `--designs`: a bad list is a usage error
    // (exit code 2) naming the flag, the value and what is wrong.
    let usage_error = |o: &Output, needles: &[&str]| {
        let err = stderr(o);
        assert_eq!(o.status.code(), Some(2), "stderr: {err}");
        for n in needles {
            assert!(err.contains(n), "expected `{n}` in: {err}");
        }
    };
    for verb in ["frf", "table2", "table3", "report"] {
        let o = hps(&[verb, &f, "--designs", ""]);
        usage_error(&o, &["--designs", "is empty"]);
        let o = hps(&[verb, &f, "--designs", " , "]);
        usage_error(&o, &["--designs", "is empty"]);
        let o = hps(&[verb, &f, "--designs", "10,10.0,1e1"]);
        usage_error(&o, &["--designs", "`10.0` repeats `10`", "d = 10 mm"]);
        let o = hps(&[verb, &f, "--designs", "unconnected,20,Unconnected"]);
        usage_error(&o, &["`Unconnected` repeats `unconnected`"]);
        // Different numbers, the same label (resolved to 1 µm): also refused.
        let o = hps(&[verb, &f, "--designs", "20,20.0000001"]);
        usage_error(&o, &["repeats `20`"]);
    }
}

#[test]
fn a_wrong_length_array_names_its_field() {
    let d = scratch("json");
    let v = vehicle(&d, "three.json", |v| {
        v["units"][1]["stroke_limits_m"] = serde_json::json!([-0.1, 0.1, 0.2]);
    });
    let o = hps(&["linearise", s(&v)]);
    assert_failed(&o, &["units[1].stroke_limits_m", "too many values"]);
    let v = vehicle(&d, "type.json", |v| {
        v["axles"][2]["tyre"]["stiffness_n_per_m"] = serde_json::json!("stiff");
    });
    let o = hps(&["linearise", s(&v)]);
    assert_failed(&o, &["axles[2].tyre.stiffness_n_per_m", "invalid type"]);
}

/// An eleven-axle truck: `G1_11` and `G11_1` are different columns.
#[test]
fn eleven_axles_give_unambiguous_frf_names() {
    let d = scratch("eleven");
    let v = vehicle(&d, "eleven.json", |v| {
        let (axles, units) = (v["axles"].clone(), v["units"].clone());
        let mut a2 = Vec::new();
        let mut u2 = Vec::new();
        for k in 0..11 {
            let mut a = axles[k.min(2)].clone();
            a["name"] = serde_json::json!(format!("A{}", k + 1));
            a["position_m"] = serde_json::json!(1.3 * k as f64);
            let mut u = units[k.min(2)].clone();
            u["name"] = serde_json::json!(format!("U{}", k + 1));
            u["axle"] = serde_json::json!(format!("A{}", k + 1));
            a2.push(a);
            u2.push(u);
        }
        v["axles"] = serde_json::json!(a2);
        v["units"] = serde_json::json!(u2);
        v["conductors"] = serde_json::json!([]);
        v["groups"] = serde_json::json!([{"name": "tandem", "axles": ["A2", "A3"]}]);
        v["provenance"] = serde_json::json!({});
    });
    let out = d.join("frf");
    let o = hps(&[
        "frf",
        s(&v),
        "--designs",
        "unconnected",
        "--points",
        "20",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("frf_unconnected.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 4 * 121);
    assert!(header.contains(&"G1_11_re_n_per_m") && header.contains(&"G11_1_re_n_per_m"));
    assert!(out.join("bode_G1_11.svg").is_file());
    let report = d.join("report");
    let o = hps(&["report", s(&v), "--out", s(&report), "--spectral-only"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t: Vec<String> = std::fs::read_to_string(report.join("frf/frf_unconnected.csv"))
        .unwrap()
        .lines()
        .take(1)
        .map(String::from)
        .collect();
    assert!(t[0].contains("G11_11_phase_deg"));
}

/// A vehicle without conductors gets a report without the conductor sections.
#[test]
fn a_report_without_conductors_says_what_it_left_out() {
    let d = scratch("noc");
    let v = no_conductors(&d);
    let out = d.join("report");
    let o = hps(&["report", s(&v), "--out", s(&out), "--spectral-only"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("no conductors"), "no note in the page");
    assert!(html.contains("(e) Tables 2 and 3"));
    assert!(!html.contains("(h) Sizing"));
    for r in hps_report::referenced_files(&html) {
        assert!(out.join(&r).is_file(), "{r} is referenced but missing");
    }
    let t2 = std::fs::read_to_string(out.join("tables/table2.csv")).unwrap();
    assert_eq!(t2.lines().count(), 1 + 3, "{t2}");
    assert!(!out.join("tables/pareto.csv").exists());
    let study: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("study.json")).unwrap()).unwrap();
    assert!(study.get("optimiser").is_none());
    assert!(study["omitted"][0]
        .as_str()
        .unwrap()
        .contains("no conductors"));
}

/// A connected two-axle truck (the fixture's tandem alone): the report
/// plots the panels that exist (its group's), instead of indexing a third axle.
#[test]
fn a_report_on_two_axles_plots_the_panels_that_exist() {
    let d = scratch("two");
    let v = vehicle(&d, "two.json", |v| {
        let p0 = v["axles"][1]["position_m"].as_f64().unwrap();
        let mut axles = v["axles"].as_array().unwrap()[1..].to_vec();
        for a in &mut axles {
            a["position_m"] = serde_json::json!(a["position_m"].as_f64().unwrap() - p0);
        }
        v["axles"] = serde_json::json!(axles);
        v["units"] = serde_json::json!(v["units"].as_array().unwrap()[1..].to_vec());
        v["provenance"] = serde_json::json!({});
    });
    let out = d.join("report");
    let o = hps(&["report", s(&v), "--out", s(&out), "--spectral-only"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    // Fig. 3 shows the first group's panels: here G11, G12, G21, G22 (no third axle).
    let fig3 = std::fs::read_to_string(out.join("frf/fig3.svg")).unwrap();
    assert!(fig3.contains("G12") && fig3.contains("G22"), "{fig3}");
    assert!(!fig3.contains("G33") && !fig3.contains("G23"));
    assert!(out.join("frf/inertance_G22.svg").is_file());
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    for r in hps_report::referenced_files(&html) {
        assert!(out.join(&r).is_file(), "{r} is referenced but missing");
    }
}

/// `simulate road` streams its CSV into a temporary while it runs: a full
/// disk in the middle of the stream, or a signal during it, leaves the
/// earlier result as it was and no temporary behind.
#[test]
fn a_streamed_history_interrupted_leaves_the_earlier_result() {
    let d = scratch("stream");
    let out = d.join("road");
    let road = |distance: &str| {
        let mut c = bin();
        c.args([
            "simulate",
            "road",
            &fixture(),
            "--speed-kmh",
            "90",
            "--distance-m",
            distance,
            "--out",
            s(&out),
        ]);
        c
    };
    let o = road("200").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&out);
    assert_eq!(before.len(), 2);
    // The disk fills 100 kB into a stream of about 75 MB.
    let o = road("20000")
        .env("HPS_TEST_FAULT", "disk-full-after=100000")
        .output()
        .unwrap();
    assert_failed(&o, &["no space left", "nothing was written"]);
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
    // SIGTERM once the stream has started.
    let mut c = road("20000")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let tmp = out.join(wait_for(&out, ".road.csv.hps-tmp.", &mut c));
    let t0 = Instant::now();
    while std::fs::metadata(&tmp).map_or(0, |m| m.len()) < 100_000 {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the stream never grew"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    signal(&c, "-TERM");
    let o = c.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    assert_eq!(snapshot(&out), before);
    assert!(hidden(&out).is_empty(), "{:?}", hidden(&out));
}
