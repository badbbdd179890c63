//! The `hps` binary end to end: bad input gives a clear error naming the
//! field and a non-zero exit, never a panic; good input writes what it says.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const PAPER: &str = include_str!("../../../fixtures/saglam2016.json");

fn hps(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hps"))
        .args(args)
        .output()
        .expect("hps runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hps-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fixture() -> String {
    format!(
        "{}/../../fixtures/saglam2016.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Runs `hps linearise` on a modified fixture and expects failure with `needle` in stderr.
fn expect_failure(text: &str, needle: &str) {
    let dir = tmp("bad");
    let path = dir.join(format!("v{}.json", text.len()));
    std::fs::write(&path, text).unwrap();
    let out = hps(&["linearise", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    assert!(err.contains(needle), "expected `{needle}` in: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_vehicle_files_fail_with_the_field_named() {
    expect_failure("{ \"name\": ", "invalid vehicle file");
    expect_failure(
        &PAPER.replacen("\"body\": {", "\"body\": {\n \"colour\": 1,", 1),
        "unknown field `colour`",
    );
    expect_failure(
        &PAPER.replacen(
            "\"unsprung_mass_kg\": 350.0",
            "\"unsprung_mass_kg\": 0.0",
            1,
        ),
        "axles[0].unsprung_mass_kg = 0",
    );
    expect_failure(
        &PAPER.replacen(
            "\"piston_area_m2\": 0.012271846",
            "\"piston_area_m2\": -1",
            1,
        ),
        "units[0].piston_area_m2 = -1",
    );
    expect_failure(
        &PAPER.replacen("\"gas_volume_m3\": 0.001416074", "\"gas_volume_m3\": 0", 1),
        "units[0].gas_volume_m3 = 0",
    );
    expect_failure(
        &PAPER.replacen(
            "\"pitch_inertia_kg_m2\": 31000.0",
            "\"pitch_inertia_kg_m2\": NaN",
            1,
        ),
        "invalid vehicle file",
    );
    expect_failure(
        &PAPER.replacen("\"to\": \"R\"", "\"to\": \"X\"", 1),
        "conductors[0].to = X",
    );
    expect_failure(
        &PAPER.replacen(
            "\"static_load_kg\": 4500.0",
            "\"static_load_kg\": 4600.0",
            1,
        ),
        "units M and R",
    );
    let out = hps(&["linearise", "/nonexistent/truck.json"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read vehicle file"));
}

#[test]
fn bad_flags_fail_with_the_value_and_unit() {
    let f = fixture();
    for (args, needle) in [
        (
            vec!["linearise", &f, "--conductor-diameter-mm=-2"],
            "--conductor-diameter-mm",
        ),
        (vec!["linearise", &f, "--valve", "harmonic:x"], "m/s"),
        (vec!["simulate", "bump", &f, "--length-m", "0"], "m"),
        (
            vec!["simulate", "road", &f, "--speed-kmh", "80", "--class", "Q"],
            "class",
        ),
        (
            vec![
                "simulate",
                "road",
                &f,
                "--speed-kmh",
                "80",
                "--band-cycles-per-m",
                "0.5,0.1",
            ],
            "band",
        ),
        (vec!["simulate", "road", &f, "--speed-kmh=-5"], "speed"),
        (
            vec![
                "simulate",
                "road",
                &f,
                "--speed-kmh",
                "80",
                "--profile-csv",
                "/nonexistent.csv",
            ],
            "cannot read road profile",
        ),
        (vec!["frf", &f, "--designs", "unconnected,banana"], "banana"),
        (
            vec!["optimise", &f, "--weight", "1.5"],
            "'1.5' for '--weight",
        ),
        (vec!["optimise", &f, "--bounds-mm", "40,5"], "--bounds-mm"),
        (vec!["optimise", &f, "--pareto", "1"], "'1' for '--pareto"),
        (
            vec!["table3", &f, "--speeds-kmh", "60,fast"],
            "--speeds-kmh",
        ),
        (
            vec!["frf", &f, "--from-hz", "10", "--to-hz", "1"],
            "--from-hz",
        ),
    ] {
        let out = hps(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        // A bad flag is a usage error, exit 2 (README, "Input limits"),
        // whether clap or hps's own check refuses it; a file that cannot be
        // read is not, exit 1.
        let code = if needle == "cannot read road profile" {
            1
        } else {
            2
        };
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            err.to_lowercase().contains(&needle.to_lowercase()),
            "{args:?}: expected `{needle}` in {err}"
        );
    }
}

#[test]
fn linearise_json_has_named_matrices_that_python_control_can_read() {
    let out = hps(&["linearise", &fixture(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ss = &v["state_space"];
    let n = ss["states"].as_array().unwrap().len();
    // d = 20 mm: 5 positions, 1 conductor volume, 5 velocities.
    assert_eq!(n, 11);
    assert_eq!(ss["A"].as_array().unwrap().len(), n);
    assert_eq!(ss["B"][0].as_array().unwrap().len(), 3);
    assert_eq!(ss["outputs"][1]["name"], "F_t_M");
    assert_eq!(ss["outputs"][1]["unit"], "N");
    // MODEL.md §3.4: modes default to the stochastic linearisation at the
    // vehicle's reference road, and say so.
    assert!(v["valve_linearisation"]
        .as_str()
        .unwrap()
        .starts_with("stochastic at ISO 8608 class A"));
    // The static strut loads in the operating point equal (axle load − unsprung) g.
    let f0 = v["operating_point"]["units"][1]["static_strut_force_n"]
        .as_f64()
        .unwrap();
    assert!((f0 - (4500.0 - 550.0) * 9.81).abs() < 1e-6);
}

fn assert_files(dir: &Path, names: &[&str]) {
    for n in names {
        let p = dir.join(n);
        let len = std::fs::metadata(&p)
            .unwrap_or_else(|_| panic!("{} missing", p.display()))
            .len();
        assert!(len > 100, "{} is nearly empty", p.display());
    }
}

#[test]
fn frf_writes_svgs_and_a_csv_with_units() {
    let dir = tmp("frf");
    let out = hps(&[
        "frf",
        &fixture(),
        "--points",
        "60",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_files(
        &dir,
        &[
            "fig3.svg",
            "frf_matrix.svg",
            "bode_G22.svg",
            "frf_unconnected.csv",
            "frf_d10mm.csv",
        ],
    );
    let csv = std::fs::read_to_string(dir.join("frf_d20mm.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("freq_hz,G11_re_n_per_m,G11_im_n_per_m,G11_mag_n_per_m,G11_phase_deg"),
        "{header}"
    );
    let svg = std::fs::read_to_string(dir.join("fig3.svg")).unwrap();
    assert!(
        svg.contains("Frequency [Hz]") && svg.contains("d = 30 mm") && svg.contains("unconnected")
    );
}

#[test]
fn simulate_bump_writes_histories_and_is_repeatable() {
    let dir = tmp("bump");
    let run = || {
        let out = hps(&[
            "simulate",
            "bump",
            &fixture(),
            "--conductor-diameter-mm",
            "10",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        (
            String::from_utf8_lossy(&out.stdout).into_owned(),
            std::fs::read(dir.join("bump.csv")).unwrap(),
        )
    };
    let (text, csv1) = run();
    // MODEL.md §3.5: at d = 10 mm the bump drives the conductor past Re 2300.
    assert!(
        text.contains("warning: conductor MR: Reynolds number"),
        "{text}"
    );
    let (_, csv2) = run();
    assert_eq!(csv1, csv2, "same inputs must give byte-identical CSV");
    assert_files(&dir, &["bump_tyre_forces.svg"]);
}

/// The conductor laws (MODEL.md §3.5a) at the input edge: unknown names in
/// the vehicle file and on the command line, bad minor-loss coefficients and
/// contradictory dynamics are refused with the field or flag named, exit 1
/// or 2 (clap's usage error), and nothing is written.
#[test]
fn bad_conductor_laws_fail_with_the_field_or_flag_named() {
    let cond = "\"inertance\": false";
    assert!(PAPER.contains(cond));
    expect_failure(
        &PAPER.replacen(cond, "\"inertance\": false, \"friction\": \"turbulent\"", 1),
        "friction",
    );
    expect_failure(
        &PAPER.replacen(cond, "\"inertance\": false, \"dynamics\": \"womersley\"", 1),
        "dynamics",
    );
    expect_failure(
        &PAPER.replacen(
            cond,
            "\"inertance\": false, \"minor_loss_coefficient\": -0.5",
            1,
        ),
        "conductors[0].minor_loss_coefficient = -0.5",
    );
    expect_failure(
        &PAPER.replacen(
            cond,
            "\"inertance\": true, \"dynamics\": \"quasi-steady\"",
            1,
        ),
        "conductors[0].dynamics = quasi-steady",
    );
    expect_failure(
        &PAPER
            .replacen("\"length_m\": 2.5", "\"length_m\": 0.0", 1)
            .replacen(cond, "\"inertance\": false, \"dynamics\": \"unsteady\"", 1),
        "conductors[0].length_m = 0",
    );
    let out_dir = tmp("law-flags").join("never");
    let (f, o) = (fixture(), out_dir.to_str().unwrap().to_string());
    for args in [
        vec!["frf", &f, "--conductor-friction", "turbulent", "--out", &o],
        vec!["table2", &f, "--conductor-dynamics", "womersley"],
        vec![
            "linearise",
            &f,
            "--conductor-dynamics",
            "unsteady",
            "--inertance",
        ],
    ] {
        let out = hps(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("--conductor-friction")
                || err.contains("--conductor-dynamics")
                || err.contains("--inertance"),
            "{args:?}: {err}"
        );
        assert!(!out_dir.exists(), "{args:?} wrote {}", out_dir.display());
    }
}

/// `linearise --json` with unsteady friction exports the weighting-function
/// states, named per conductor and term, and the modal table still labels
/// the tandem's anti-phase hop (reference: the state layout of MODEL.md
/// §3.5a, four fitted terms per unsteady conductor).
#[test]
fn linearise_json_names_the_unsteady_friction_states() {
    let out = hps(&[
        "linearise",
        &fixture(),
        "--conductor-dynamics",
        "unsteady",
        "--conductor-friction",
        "all-regime",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = v.to_string();
    for i in 1..=4 {
        assert!(
            text.contains(&format!("\"y_MR_{i}\"")),
            "state y_MR_{i} missing"
        );
    }
    assert!(text.contains("\"q_c_MR\""));
}

// ---------------------------------------------------------------------------
// `hps frf --state-space`: the FRF of a linear model given as JSON, against
// a closed form (a mass-spring-damper) and against `hps frf` on the vehicle
// whose `linearise --json` it reads; bad matrices are refused with the field
// and the shape expected, and nothing is written.

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A CSV as its header and its columns of numbers.
fn read_csv(p: &Path) -> (Vec<String>, BTreeMap<String, Vec<f64>>) {
    let text = std::fs::read_to_string(p).unwrap_or_else(|_| panic!("{} missing", p.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for l in lines {
        for (h, x) in header.iter().zip(l.split(',')) {
            cols.entry(h.clone()).or_default().push(x.parse().unwrap());
        }
    }
    (header, cols)
}

fn assert_ok(o: &Output) {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn mass_spring_damper_matches_its_closed_form() {
    // x = [position, velocity], u = force, y = position:
    // G(jω) = 1 / (k − m ω² + j c ω), lightly damped (ζ = c / (2 √(k m)) = 0.053).
    let (m, c, k) = (2.0_f64, 1.5_f64, 200.0_f64);
    let d = tmp("ss-msd");
    let file = d.join("msd.json");
    std::fs::write(
        &file,
        format!(
            r#"{{"A": [[0, 1], [{}, {}]], "B": [[0], [{}]], "C": [[1, 0]], "D": [[0]],
                "state_names": ["x", "v"], "input_names": ["F"], "output_names": ["x"]}}"#,
            -k / m,
            -c / m,
            1.0 / m
        ),
    )
    .unwrap();
    let out = d.join("out");
    std::fs::remove_dir_all(&out).ok();
    let o = hps(&["frf", "--state-space", s(&file), "--out", s(&out)]);
    assert_ok(&o);
    for f in ["frf.csv", "frf_matrix.svg", "bode_G11.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let (header, cols) = read_csv(&out.join("frf.csv"));
    // No units given: the columns carry none.
    assert_eq!(
        header,
        ["freq_hz", "G11_re", "G11_im", "G11_mag", "G11_phase_deg"]
    );
    let f_n = (k / m).sqrt() / std::f64::consts::TAU;
    let freq = &cols["freq_hz"];
    // The automatic grid is refined at the resonance: a point within 1e-3 of
    // the damped frequency.
    let f_d = f_n * (1.0 - (c / (2.0 * (k * m).sqrt())).powi(2)).sqrt();
    assert!(freq.iter().any(|f| (f - f_d).abs() < 1e-3 * f_d));
    for (idx, &fh) in freq.iter().enumerate() {
        let w = std::f64::consts::TAU * fh;
        let (re_d, im_d) = (k - m * w * w, c * w);
        let den = re_d * re_d + im_d * im_d;
        let (re, im) = (re_d / den, -im_d / den);
        let mag = den.sqrt().recip();
        let tol = 1e-9 * mag;
        assert!((cols["G11_re"][idx] - re).abs() <= tol, "re at {fh} Hz");
        assert!((cols["G11_im"][idx] - im).abs() <= tol, "im at {fh} Hz");
        assert!((cols["G11_mag"][idx] - mag).abs() <= tol, "mag at {fh} Hz");
        // Phase from 0 (below resonance) to −180° (above), unwrapped.
        let phase = (-im_d).atan2(re_d).to_degrees();
        assert!(
            (cols["G11_phase_deg"][idx] - phase).abs() <= 1e-6,
            "phase at {fh} Hz"
        );
    }
}

/// `hps frf --state-space` of the JSON `system` written as `d/name.json`,
/// into `d/name`: its output and the folder.
fn state_space_frf(d: &Path, name: &str, system: &str, points: &str) -> (Output, PathBuf) {
    let file = d.join(format!("{name}.json"));
    std::fs::write(&file, system).unwrap();
    let out = d.join(name);
    std::fs::remove_dir_all(&out).ok();
    let args = [
        "frf",
        "--state-space",
        s(&file),
        "--out",
        s(&out),
        "--points",
        points,
    ];
    (hps(&args), out)
}

/// Found by a hostile-input sweep: a decoupled system (a pair whose
/// response is exactly zero) failed in the log-axis plot, and D = 1e308
/// aborted on a tick vector sized by an overflowed axis end. Reference:
/// closed forms, G11 = 1/(jω + 1), G22 = 1/(jω + 2), G12 = G21 = 0, and
/// G = 1e308 + 1/(jω + 1) = 1e308 to rounding.
#[test]
fn decoupled_and_huge_state_spaces_give_their_frfs() {
    let d = tmp("ss-decoupled");
    let (o, out) = state_space_frf(
        &d,
        "diag",
        r#"{"A": [[-1, 0], [0, -2]], "B": [[1, 0], [0, 1]], "C": [[1, 0], [0, 1]], "D": [[0, 0], [0, 0]]}"#,
        "50",
    );
    assert_ok(&o);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("G12, G21 identically zero"), "{said}");
    for f in ["frf.csv", "frf_matrix.svg", "bode_G11.svg", "bode_G22.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(!out.join("bode_G12.svg").exists());
    let (_, cols) = read_csv(&out.join("frf.csv"));
    for (k, f) in cols["freq_hz"].iter().enumerate() {
        let w = std::f64::consts::TAU * f;
        assert_eq!(cols["G12_mag"][k], 0.0);
        assert_eq!(cols["G21_mag"][k], 0.0);
        let g22 = 1.0 / (4.0 + w * w).sqrt();
        assert!((cols["G22_mag"][k] / g22 - 1.0).abs() < 1e-12, "{f} Hz");
    }
    let (o, out) = state_space_frf(
        &d,
        "huge",
        r#"{"A": [[-1]], "B": [[1]], "C": [[1]], "D": [[1e308]]}"#,
        "10",
    );
    assert_ok(&o);
    let (_, cols) = read_csv(&out.join("frf.csv"));
    assert!(cols["G11_mag"]
        .iter()
        .all(|&g| (g / 1e308 - 1.0).abs() < 1e-12));
}

#[test]
fn the_vehicles_linearise_json_gives_the_vehicles_frf() {
    // Reference: `hps frf` on the vehicle for the same design (the same
    // evaluator on the same state space; the grid is refined at the same
    // poles, computed once from the modal analysis and once from A).
    let d = tmp("ss-vehicle");
    let lin = d.join("lin.json");
    assert_ok(&hps(&[
        "linearise",
        &fixture(),
        "--conductor-diameter-mm",
        "20",
        "--json",
        "--out",
        s(&lin),
    ]));
    let (a, b) = (d.join("a"), d.join("b"));
    for o in [&a, &b] {
        std::fs::remove_dir_all(o).ok();
    }
    assert_ok(&hps(&["frf", "--state-space", s(&lin), "--out", s(&a)]));
    assert_ok(&hps(&[
        "frf",
        &fixture(),
        "--designs",
        "20",
        "--out",
        s(&b),
    ]));
    let (ha, ca) = read_csv(&a.join("frf.csv"));
    let (hb, cb) = read_csv(&b.join("frf_d20mm.csv"));
    assert_eq!(ha, hb, "the same columns, units included");
    assert_eq!(ca["freq_hz"].len(), cb["freq_hz"].len());
    for (x, y) in ca["freq_hz"].iter().zip(&cb["freq_hz"]) {
        assert!((x - y).abs() <= 1e-9 * y, "{x} vs {y} Hz");
    }
    for g in ha.iter().filter_map(|h| h.strip_suffix("_mag_n_per_m")) {
        let mag = &cb[&format!("{g}_mag_n_per_m")];
        for part in ["re_n_per_m", "im_n_per_m", "mag_n_per_m"] {
            let col = format!("{g}_{part}");
            for (k, (x, y)) in ca[&col].iter().zip(&cb[&col]).enumerate() {
                assert!((x - y).abs() <= 1e-9 * mag[k], "{col}[{k}]: {x} vs {y}");
            }
        }
        let col = format!("{g}_phase_deg");
        for (x, y) in ca[&col].iter().zip(&cb[&col]) {
            assert!((x - y).abs() <= 1e-6, "{col}: {x} vs {y}");
        }
    }
    // The vehicle's own figures (Fig. 3) are not made for a plain model;
    // every output and input pair gets its Bode figure.
    assert!(b.join("fig3.svg").is_file() && !a.join("fig3.svg").exists());
    assert!(a.join("bode_G21.svg").is_file() && !b.join("bode_G21.svg").exists());
}

#[test]
fn bad_state_spaces_name_the_field_and_shape_and_write_nothing() {
    let d = tmp("ss-bad");
    let out = d.join("out");
    std::fs::remove_dir_all(&out).ok();
    for (name, json, needles) in [
        (
            "shape",
            r#"{"A": [[0, 1], [-4, -1]], "B": [[0], [1]], "C": [[1, 0, 0]], "D": [[0]]}"#,
            vec!["C[0] has 3 entries; expected 2", "p x n"],
        ),
        (
            "nonfinite",
            r#"{"A": [[0, 1], [-4, null]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]]}"#,
            vec!["A[1][1] = null: expected a finite number"],
        ),
        (
            "missing",
            r#"{"A": [[0, 1], [-4, -1]], "B": [[0], [1]], "C": [[1, 0]]}"#,
            vec!["D is missing"],
        ),
        (
            "export",
            r#"{"state_space": {"A": [[0, 1], [-4, -1]], "B": [[0], [1]], "C": [[1, 0]], "D": [[0]], "E": [[0, 0]]}}"#,
            vec!["state_space.E[0] has 2 entries; expected 1"],
        ),
    ] {
        let f = d.join(format!("{name}.json"));
        std::fs::write(&f, json).unwrap();
        let o = hps(&["frf", "--state-space", s(&f), "--out", s(&out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {err}");
        assert!(err.contains("--state-space"), "{name}: {err}");
        for n in needles {
            assert!(err.contains(n), "{name}: expected `{n}` in {err}");
        }
        assert!(!out.exists(), "{name}: nothing is written");
    }
    // A vehicle's design flags do not apply to a state space: clap's usage error.
    let f = d.join("shape.json");
    let o = hps(&["frf", "--state-space", s(&f), "--designs", "20"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--designs"));
}

const FULL: &str = include_str!("../../../fixtures/saglam2016-full.json");

/// Full-layout files (MODEL.md §6): a unit on a wheel station that does not
/// exist, two units on one station, a conductor joining a unit to itself,
/// negative track widths and inertias, full-layout fields in a half-layout
/// file, and a load split that leaves a strut pulling: each an error naming
/// the field and the value, exit 1, no panic.
#[test]
fn bad_full_vehicle_files_fail_with_the_field_named() {
    // The first right-hand unit moved to an axle that does not exist.
    expect_failure(
        &FULL.replacen(
            "\"axle\": \"F\",\n      \"side\": \"right\"",
            "\"axle\": \"X\",\n      \"side\": \"right\"",
            1,
        ),
        "units[1].axle = X",
    );
    // Two units on FL (FR left without one).
    expect_failure(
        &FULL.replacen("\"side\": \"right\"", "\"side\": \"left\"", 1),
        "units[1].axle = F: expected a wheel station (axle and side) that no other unit carries",
    );
    expect_failure(
        &FULL.replacen("\"to\": \"RL\"", "\"to\": \"ML\"", 1),
        "conductors[0].to = ML: expected a unit other than `from`",
    );
    expect_failure(
        &FULL.replacen("\"tyre_track_m\": 2.0", "\"tyre_track_m\": -2.0", 1),
        "axles[0].tyre_track_m = -2",
    );
    expect_failure(
        &FULL.replacen(
            "\"roll_inertia_kg_m2\": 25000.0",
            "\"roll_inertia_kg_m2\": -1",
            1,
        ),
        "body.roll_inertia_kg_m2 = -1",
    );
    expect_failure(
        &PAPER.replacen("\"tyre\": {", "\"unit_track_m\": 1.1,\n \"tyre\": {", 1),
        "axles[0].unit_track_m = (given): expected no such field in a half-layout file",
    );
    expect_failure(
        &FULL.replacen(
            "\"unit_track_m\": 1.1,",
            "\"unit_track_m\": 1.1,\n \"left_load_fraction\": 0.9,",
            1,
        ),
        "axles[0].left_load_fraction = 0.9",
    );
    // A group naming a wheel and its axle counts that wheel twice.
    expect_failure(
        &FULL.replacen("\"ML\",\n        \"RL\"", "\"ML\",\n        \"M\"", 1),
        "groups[1].axles[1] = M",
    );
}

/// Bad two-track inputs (MODEL.md §6): a coherence table outside [0, 1] or
/// not a table, a coherence or a one-sided bump for a half vehicle, a
/// two-track measured road for a half vehicle, a track spacing in a
/// half-layout file: an error naming the flag or field and the value,
/// exit 1, and no output folder.
#[test]
fn bad_two_track_inputs_fail_with_the_flag_named_and_write_nothing() {
    let dir = tmp("two-track");
    let full = dir.join("full.json");
    std::fs::write(&full, FULL).unwrap();
    let half = dir.join("half.json");
    std::fs::write(&half, PAPER).unwrap();
    let above = dir.join("above.csv");
    std::fs::write(
        &above,
        "wavenumber_cycles_per_m,coherence\n0.01,1\n0.1,1.3\n",
    )
    .unwrap();
    let not_table = dir.join("not-table.csv");
    std::fs::write(&not_table, "n,rho\n0.01,1\n").unwrap();
    let two = dir.join("two.csv");
    std::fs::write(
        &two,
        "distance_m,left_height_m,right_height_m\n0,0,0\n10,0.01,0\n20,0,0\n",
    )
    .unwrap();
    fn road<'a>(v: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
        let mut a = vec![
            "simulate",
            "road",
            s(v),
            "--speed-kmh",
            "60",
            "--distance-m",
            "100",
        ];
        a.extend_from_slice(extra);
        a
    }
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            road(&full, &["--coherence", s(&above)]),
            "row 2: 1.3: expected a coherence in [0, 1]",
        ),
        (road(&full, &["--coherence", s(&not_table)]), "header"),
        (
            road(&full, &["--coherence", "missing.csv"]),
            "cannot read the table missing.csv",
        ),
        (
            road(&half, &["--coherence", "isotropic"]),
            "is a half vehicle (one side on one track)",
        ),
        (
            road(&half, &["--profile-csv", s(&two)]),
            "two height columns (left and right tracks)",
        ),
        (
            vec!["simulate", "bump", s(&half), "--side", "left"],
            "--side left",
        ),
    ];
    for (mut args, needle) in cases {
        let out_dir = dir.join("out");
        args.extend_from_slice(&["--out", s(&out_dir)]);
        let o = hps(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        // A flag that does not apply to the vehicle is a usage error (exit
        // 2, README "Input limits"); a bad or mismatched file exits 1.
        let usage = needle.starts_with("--side") || needle.starts_with("is a half vehicle");
        let code = if usage { 2 } else { 1 };
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: expected `{needle}` in {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out_dir.exists(), "{args:?} wrote {}", out_dir.display());
    }
    expect_failure(
        &PAPER.replacen(
            "\"speed_m_per_s\": 25.0",
            "\"speed_m_per_s\": 25.0,\n \"track_spacing_m\": 1.9",
            1,
        ),
        "reference_road.track_spacing_m = 1.9: expected no value in a half-layout file",
    );
    expect_failure(
        &FULL.replacen("\"track_spacing_m\": 1.9", "\"track_spacing_m\": -1", 1),
        "reference_road.track_spacing_m = -1",
    );
}
