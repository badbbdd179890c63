//! Calibration targets: what a fitted vehicle should reproduce, each entry
//! with its observed value and standard deviation, and how hps predicts it.
//!
//! | kind | data | prediction | default σ |
//! |---|---|---|---|
//! | `table2` | the JSON `hps table2 --json` writes (`rows[].axles[].peak_kn`) | peak tyre force over the bump of its header, nonlinear run | 1 kN |
//! | `table3` | the JSON `hps table3 --json` writes (`cells[]`, `dlsc_percent` or `spectral_dlsc_percent`) | spectral DLSC of the first group, stochastic linearisation at that road and speed | 0.1 percentage points |
//! | `frf` | a CSV as `hps frf` writes (`freq_hz`, `G<ij>_mag_n_per_m`, `G<ij>_phase_deg`) | magnitude (dB) and phase (deg) of the exact FRF | 0.5 dB, 5 deg |
//! | `history` | a CSV with `time_s` (uniform from 0) and `F_t_<axle>_n`, and the road profile (`distance_m,height_m`) | tyre forces of the nonlinear run over that road at `speed_kmh` | 1 % of the axle's static tyre force |
//! | `modes` | `{label, natural_frequency_hz, damping_ratio}` as `hps linearise --json` writes them | the linearisation's modes, matched by label (the k-th of a label to the k-th) | 2 % of the frequency, 0.02 |
//!
//! Each entry's residual is `weight · (predicted − observed) / σ`: a weight
//! `w` acts as the standard deviation `σ / w`, in the fit and in the
//! uncertainties reported. Parsing takes text; reading files is the caller's.

use hps_frf::FrequencyGrid;
use hps_linear::{linearise, modes, OutputSet, ValveLinearisation};
use hps_model::{Model, Vehicle};
use hps_road::{AxleInputs, Band, MeasuredRoad, RoadClass, Speed};
use hps_sim::{simulate, SimSettings};
use hps_study::{table3_cell, BumpSettings, Design, ExactModel, Table3Settings};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::FitError;

/// A design as a target names it: a conductor diameter in mm, `"unconnected"`,
/// or absent (the vehicle as its file has it).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum DesignSpec {
    DiameterMm(f64),
    Name(String),
}

fn design_of(spec: &Option<DesignSpec>) -> Result<Option<Design>, String> {
    match spec {
        None => Ok(None),
        Some(DesignSpec::DiameterMm(d)) if d.is_finite() && *d > 0.0 => {
            Ok(Some(Design::ConductorDiameter(d * 1e-3)))
        }
        Some(DesignSpec::Name(s)) if s == "unconnected" => Ok(Some(Design::Unconnected)),
        Some(DesignSpec::Name(s)) => match s.trim().parse::<f64>() {
            Ok(d) if d.is_finite() && d > 0.0 => Ok(Some(Design::ConductorDiameter(d * 1e-3))),
            _ => Err(format!(
                "design `{s}`: expected a conductor diameter in mm or `unconnected`"
            )),
        },
        Some(DesignSpec::DiameterMm(d)) => Err(format!(
            "design {d}: expected a positive conductor diameter in mm"
        )),
    }
}

fn label_of(d: &Option<Design>) -> String {
    d.map_or("as in the file".to_string(), |d| d.label())
}

/// The valve linearisation of an FRF or modes target.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ValveSpec {
    /// The stochastic fixed point at the vehicle's reference road (the CLI's default).
    #[default]
    Stochastic,
    Tangent,
}

/// One target of a target file (`{"targets": [ … ]}`), as written by the user.
/// Files (`file`, `road`) are paths relative to the target file; the caller
/// reads them and passes their text to [`Target::new`].
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TargetSpec {
    Table2 {
        #[serde(default)]
        file: Option<String>,
        #[serde(default)]
        data: Option<Value>,
        #[serde(default)]
        sigma_kn: Option<f64>,
        #[serde(default)]
        weight: Option<f64>,
    },
    Table3 {
        #[serde(default)]
        file: Option<String>,
        #[serde(default)]
        data: Option<Value>,
        #[serde(default)]
        sigma_percent: Option<f64>,
        #[serde(default)]
        weight: Option<f64>,
    },
    Frf {
        file: String,
        #[serde(default)]
        design: Option<DesignSpec>,
        #[serde(default)]
        valve: ValveSpec,
        /// Transfer functions to fit, e.g. `["G22", "G23"]` (default: every one in the file).
        #[serde(default)]
        columns: Option<Vec<String>>,
        #[serde(default)]
        sigma_db: Option<f64>,
        #[serde(default)]
        sigma_deg: Option<f64>,
        #[serde(default)]
        weight: Option<f64>,
    },
    History {
        file: String,
        road: String,
        speed_kmh: f64,
        #[serde(default)]
        design: Option<DesignSpec>,
        /// Axles to fit, e.g. `["M", "R"]` (default: every `F_t_<axle>_n` column).
        #[serde(default)]
        axles: Option<Vec<String>>,
        #[serde(default)]
        sigma_n: Option<f64>,
        #[serde(default)]
        weight: Option<f64>,
    },
    Modes {
        /// A JSON file with a `modes` list (e.g. `hps linearise --json` output) instead of `modes`.
        #[serde(default)]
        file: Option<String>,
        #[serde(default)]
        modes: Option<Vec<ModeObservation>>,
        #[serde(default)]
        design: Option<DesignSpec>,
        #[serde(default)]
        valve: ValveSpec,
        #[serde(default)]
        sigma_hz: Option<f64>,
        #[serde(default)]
        sigma_damping: Option<f64>,
        #[serde(default)]
        weight: Option<f64>,
    },
}

impl TargetSpec {
    /// The files this target needs read, relative to the target file.
    pub fn files(&self) -> Vec<&str> {
        match self {
            TargetSpec::Table2 { file, .. }
            | TargetSpec::Table3 { file, .. }
            | TargetSpec::Modes { file, .. } => file.iter().map(String::as_str).collect(),
            TargetSpec::Frf { file, .. } => vec![file],
            TargetSpec::History { file, road, .. } => vec![file, road],
        }
    }

    /// A bare `hps table2 --json` or `hps table3 --json` document as a target.
    pub fn from_table_json(v: &Value) -> Option<TargetSpec> {
        if v.get("rows").is_some() && v.get("bump_height_m").is_some() {
            Some(TargetSpec::Table2 {
                file: None,
                data: Some(v.clone()),
                sigma_kn: None,
                weight: None,
            })
        } else if v.get("cells").is_some() && v.get("road_class").is_some() {
            Some(TargetSpec::Table3 {
                file: None,
                data: Some(v.clone()),
                sigma_percent: None,
                weight: None,
            })
        } else {
            None
        }
    }
}

/// An observed mode.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct ModeObservation {
    pub label: String,
    pub natural_frequency_hz: f64,
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    #[serde(default)]
    pub sigma_hz: Option<f64>,
    #[serde(default)]
    pub sigma_damping: Option<f64>,
}

#[derive(Deserialize)]
struct T2File {
    bump_height_m: f64,
    bump_length_m: f64,
    speed_kmh: f64,
    rows: Vec<T2Row>,
}

#[derive(Deserialize)]
struct T2Row {
    conductor_diameter_mm: Option<f64>,
    axles: Vec<T2Axle>,
}

#[derive(Deserialize)]
struct T2Axle {
    name: String,
    peak_kn: f64,
    #[serde(default)]
    sigma_kn: Option<f64>,
}

#[derive(Deserialize)]
struct T3File {
    road_class: String,
    band_cycles_per_m: [f64; 2],
    cells: Vec<T3Cell>,
}

#[derive(Deserialize)]
struct T3Cell {
    conductor_diameter_mm: Option<f64>,
    speed_kmh: f64,
    #[serde(default)]
    dlsc_percent: Option<f64>,
    #[serde(default)]
    spectral_dlsc_percent: Option<f64>,
    #[serde(default)]
    sigma_percent: Option<f64>,
}

#[derive(Deserialize)]
struct ModesFile {
    modes: Vec<ModeObservation>,
}

/// One observed number.
#[derive(Clone, Debug, Serialize)]
pub struct Entry {
    /// What it is, e.g. `d = 10 mm, axle R peak`.
    pub label: String,
    pub observed: f64,
    pub sigma: f64,
    pub unit: &'static str,
}

#[derive(Clone, Debug)]
enum Eval {
    Table2 {
        settings: BumpSettings,
        /// Per design: the axle index of each of its entries.
        rows: Vec<(Design, Vec<usize>)>,
    },
    Table3 {
        settings: Table3Settings,
        cells: Vec<(Design, f64)>,
    },
    Frf {
        design: Option<Design>,
        valve: ValveSpec,
        freq_hz: Vec<f64>,
        /// (output, input) of each fitted transfer function.
        channels: Vec<(usize, usize)>,
    },
    History {
        design: Option<Design>,
        road: MeasuredRoad,
        speed: Speed,
        rate_hz: f64,
        samples: usize,
        axles: Vec<usize>,
    },
    Modes {
        design: Option<Design>,
        valve: ValveSpec,
        /// (label, occurrence, has damping).
        wanted: Vec<(String, usize, bool)>,
    },
}

/// A compiled target.
#[derive(Clone, Debug)]
pub struct Target {
    /// E.g. `table2 (paper.json)`.
    pub name: String,
    pub entries: Vec<Entry>,
    pub weight: f64,
    eval: Eval,
}

/// The highest natural frequency a mode target may give, Hz (a truck's
/// modes lie below 100 Hz).
const MAX_OBSERVED_HZ: f64 = 1000.0;

/// An observed value within what a truck can show, by its unit: a
/// measurement of 1e308 N passed before and made the fit "converge" on a
/// meaningless cost. Tyre forces at most 10 MN, frequencies (0, 1000] Hz,
/// magnitudes within ±400 dB, phases within ±1e5°, dimensionless values
/// (DLSC, damping ratios, noisy ones a little below 0) in [−1, 10].
fn plausible(e: &Entry) -> Result<(), String> {
    let v = e.observed;
    let (ok, expected) = match e.unit {
        "N" => (v.abs() <= 1e7, "a force of at most 1e7 N"),
        "Hz" => (
            v > 0.0 && v <= MAX_OBSERVED_HZ,
            "a frequency above 0 and at most 1000 Hz",
        ),
        "dB" => (v.abs() <= 400.0, "a magnitude within ±400 dB"),
        "deg" => (v.abs() <= 1e5, "a phase within ±1e5 deg"),
        // A measured damping ratio near zero can come out below it.
        _ => (
            (-1.0..=10.0).contains(&v),
            "a dimensionless value from -1 to 10",
        ),
    };
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(format!(
            "{}: observed {} {}: expected {expected}",
            e.label,
            shown(v),
            e.unit
        ))
    }
}

/// A number for a message: positional in 1e-4 ≤ |v| < 1e15, else in
/// exponent form (1e308 is not written with 309 digits).
fn shown(v: f64) -> String {
    if v == 0.0 || (1e-4..1e15).contains(&v.abs()) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn need(what: &str, v: Option<f64>, default: f64) -> Result<f64, String> {
    let s = v.unwrap_or(default);
    if s.is_finite() && s > 0.0 {
        Ok(s)
    } else {
        Err(format!(
            "{what} = {s}: expected a positive standard deviation"
        ))
    }
}

/// A numeric CSV: header names and columns.
fn numeric_csv(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (_, head) = lines.next().ok_or("the CSV is empty")?;
    let names: Vec<String> = head
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let mut cols = vec![Vec::new(); names.len()];
    for (n, l) in lines {
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != names.len() {
            return Err(format!(
                "line {n}: {} fields, expected {} as in the header",
                f.len(),
                names.len()
            ));
        }
        for (k, s) in f.iter().enumerate() {
            let v: f64 = s
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    format!(
                        "line {n}, column {}: `{s}` is not a finite number",
                        names[k]
                    )
                })?;
            cols[k].push(v);
        }
    }
    if cols.first().is_none_or(|c| c.is_empty()) {
        return Err("the CSV has a header but no rows".into());
    }
    Ok((names, cols))
}

fn valve_of(model: &Model, valve: ValveSpec) -> Result<ValveLinearisation, String> {
    match valve {
        ValveSpec::Tangent => Ok(ValveLinearisation::Tangent),
        ValveSpec::Stochastic => hps_study::reference_stochastic_linearisation(model)
            .map(|st| st.valve)
            .map_err(|e| e.to_string()),
    }
}

fn designed(v: &Vehicle, d: &Option<Design>) -> Result<Model, String> {
    let v = match d {
        Some(d) => d.apply(v).map_err(|e| e.to_string())?,
        None => v.clone(),
    };
    Model::new(&v).map_err(|e| e.to_string())
}

/// A target's speed, km/h, within the range `(lo, hi)` the run commands
/// accept for it: [`hps_study::RUN_SPEED_KMH`] for roads (as `--speed-kmh`
/// of `simulate road` and `--speeds-kmh`), [`hps_study::BUMP_SPEED_KMH`]
/// for a bump (as `simulate bump --speed-kmh`).
fn speed_of(what: &str, kmh: f64, (lo, hi): (f64, f64)) -> Result<Speed, String> {
    if !(kmh.is_finite() && lo <= kmh && kmh <= hi) {
        return Err(format!(
            "{what} = {kmh} km/h: expected a speed from {lo} to {hi} km/h"
        ));
    }
    Speed::from_kmh(kmh).map_err(|e| e.to_string())
}

/// Wraps `x` by multiples of 360 to the one nearest `reference`.
fn nearest_turn(x: f64, reference: f64) -> f64 {
    x - 360.0 * ((x - reference) / 360.0).round()
}

impl Target {
    /// Compiles `spec` against the base vehicle `base`, with the text of
    /// each of [`TargetSpec::files`] in `texts`, and checks that the base
    /// vehicle can make it (its designs, axles and speeds) by predicting it
    /// once.
    ///
    /// # Errors
    /// [`FitError::Target`] naming the target: malformed data, an axle,
    /// transfer function or mode the vehicle does not have, a design it
    /// cannot make, a speed outside the valid range, an empty target.
    pub fn new(
        name: &str,
        spec: &TargetSpec,
        texts: &[String],
        base: &Vehicle,
    ) -> Result<Target, FitError> {
        let err = |message: String| FitError::Target {
            target: name.to_string(),
            message,
        };
        let t = Self::compile(name, spec, texts, base).map_err(err)?;
        if t.entries.is_empty() {
            return Err(err("has no entries to fit".into()));
        }
        t.predict(base)
            .map_err(|e| err(format!("the vehicle cannot make it: {e}")))?;
        Ok(t)
    }

    fn compile(
        name: &str,
        spec: &TargetSpec,
        texts: &[String],
        base: &Vehicle,
    ) -> Result<Target, String> {
        let axle_index = |n: &str| {
            base.axles.iter().position(|a| a.name == n).ok_or_else(|| {
                format!(
                    "axle `{n}` is not in the vehicle (its axles: {})",
                    base.axles
                        .iter()
                        .map(|a| a.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
        };
        let doc = |data: &Option<Value>| -> Result<Value, String> {
            match (data, texts.first()) {
                (Some(_), Some(_)) => {
                    Err("gives both `data` and `file`: expected one of them".into())
                }
                (Some(d), None) => Ok(d.clone()),
                (None, Some(t)) => serde_json::from_str(t).map_err(|e| format!("not JSON: {e}")),
                (None, None) => Err("gives neither `data` nor `file`".into()),
            }
        };
        let mut entries = Vec::new();
        let (eval, weight) = match spec {
            TargetSpec::Table2 {
                data,
                sigma_kn,
                weight,
                ..
            } => {
                let f: T2File = serde_json::from_value(doc(data)?)
                    .map_err(|e| format!("not in the form `hps table2 --json` writes: {e}"))?;
                let default = need("sigma_kn", *sigma_kn, 1.0)?;
                let mut rows = Vec::new();
                for r in &f.rows {
                    let d = design_of(&r.conductor_diameter_mm.map(DesignSpec::DiameterMm))?
                        .unwrap_or(Design::Unconnected);
                    let mut idx = Vec::new();
                    for a in &r.axles {
                        idx.push(axle_index(&a.name)?);
                        entries.push(Entry {
                            label: format!("{}, axle {} bump peak", d.label(), a.name),
                            observed: a.peak_kn * 1e3,
                            sigma: need("sigma_kn", a.sigma_kn, default)? * 1e3,
                            unit: "N",
                        });
                    }
                    rows.push((d, idx));
                }
                // Integrated at rtol 1e-9 so that the peaks are smooth in
                // the parameters well below the finite-difference step.
                let settings = BumpSettings {
                    height_m: f.bump_height_m,
                    length_m: f.bump_length_m,
                    speed: speed_of("speed_kmh", f.speed_kmh, hps_study::BUMP_SPEED_KMH)?,
                    sim: SimSettings {
                        rtol: 1e-9,
                        ..SimSettings::default()
                    },
                    ..BumpSettings::default()
                };
                (Eval::Table2 { settings, rows }, *weight)
            }
            TargetSpec::Table3 {
                data,
                sigma_percent,
                weight,
                ..
            } => {
                let f: T3File = serde_json::from_value(doc(data)?)
                    .map_err(|e| format!("not in the form `hps table3 --json` writes: {e}"))?;
                let default = need("sigma_percent", *sigma_percent, 0.1)?;
                let class: RoadClass = f
                    .road_class
                    .parse()
                    .map_err(|e: hps_road::RoadError| e.to_string())?;
                let band = Band::new(f.band_cycles_per_m[0], f.band_cycles_per_m[1])
                    .map_err(|e| e.to_string())?;
                let mut cells = Vec::new();
                for c in &f.cells {
                    let d = design_of(&c.conductor_diameter_mm.map(DesignSpec::DiameterMm))?
                        .unwrap_or(Design::Unconnected);
                    let observed = c.dlsc_percent.or(c.spectral_dlsc_percent).ok_or_else(|| {
                        format!(
                            "cell {} at {} km/h has neither dlsc_percent nor spectral_dlsc_percent",
                            d.label(),
                            c.speed_kmh
                        )
                    })?;
                    entries.push(Entry {
                        label: format!("{} at {} km/h DLSC", d.label(), c.speed_kmh),
                        observed: observed * 1e-2,
                        sigma: need("sigma_percent", c.sigma_percent, default)? * 1e-2,
                        unit: "",
                    });
                    speed_of(
                        &format!("cell {} speed_kmh", d.label()),
                        c.speed_kmh,
                        hps_study::RUN_SPEED_KMH,
                    )?;
                    cells.push((d, c.speed_kmh));
                }
                let settings = Table3Settings {
                    class,
                    band,
                    time_domain: false,
                    ..Table3Settings::default()
                };
                (Eval::Table3 { settings, cells }, *weight)
            }
            TargetSpec::Frf {
                design,
                valve,
                columns,
                sigma_db,
                sigma_deg,
                weight,
                ..
            } => {
                let (names, cols) =
                    numeric_csv(texts.first().ok_or("the FRF CSV's text is missing")?)?;
                let col = |n: &str| names.iter().position(|h| h == n);
                let fi = col("freq_hz").ok_or("no `freq_hz` column (the CSV `hps frf` writes)")?;
                let n = base.axles.len();
                let mut channels = Vec::new();
                for i in 1..=n {
                    for j in 1..=n {
                        let g = hps_frf::transfer_name(i, j, n);
                        let wanted = columns.as_ref().is_none_or(|c| c.contains(&g));
                        if wanted && col(&format!("{g}_mag_n_per_m")).is_some() {
                            channels.push((i - 1, j - 1, g));
                        }
                    }
                }
                if let Some(c) = columns {
                    for g in c {
                        if !channels.iter().any(|ch| &ch.2 == g) {
                            return Err(format!("column {g}: no `{g}_mag_n_per_m` in the CSV, or not a transfer function of this {n}-axle vehicle"));
                        }
                    }
                }
                let s_db = need("sigma_db", *sigma_db, 0.5)?;
                let s_deg = need("sigma_deg", *sigma_deg, 5.0)?;
                let d = design_of(design)?;
                let freq_hz = cols[fi].clone();
                for (_, _, g) in &channels {
                    let mag = &cols[col(&format!("{g}_mag_n_per_m")).expect("checked")];
                    let phase = col(&format!("{g}_phase_deg")).map(|k| &cols[k]);
                    for (k, f) in freq_hz.iter().enumerate() {
                        if mag[k] <= 0.0 {
                            return Err(format!(
                                "{g}_mag_n_per_m at {f} Hz is {}: expected a positive magnitude",
                                mag[k]
                            ));
                        }
                        entries.push(Entry {
                            label: format!("{} {g} at {f} Hz, dB", label_of(&d)),
                            observed: 20.0 * mag[k].log10(),
                            sigma: s_db,
                            unit: "dB",
                        });
                        if let Some(p) = phase {
                            entries.push(Entry {
                                label: format!("{} {g} at {f} Hz, phase", label_of(&d)),
                                observed: p[k],
                                sigma: s_deg,
                                unit: "deg",
                            });
                        }
                    }
                }
                FrequencyGrid::from_hz(freq_hz.clone()).map_err(|e| format!("freq_hz: {e}"))?;
                let has_phase: Vec<bool> = channels
                    .iter()
                    .map(|c| col(&format!("{}_phase_deg", c.2)).is_some())
                    .collect();
                if has_phase.iter().any(|p| !p) && has_phase.iter().any(|p| *p) {
                    return Err("give a phase column for every fitted magnitude or for none".into());
                }
                (
                    Eval::Frf {
                        design: d,
                        valve: *valve,
                        freq_hz,
                        channels: channels.iter().map(|c| (c.0, c.1)).collect(),
                    },
                    *weight,
                )
            }
            TargetSpec::History {
                speed_kmh,
                design,
                axles,
                sigma_n,
                weight,
                ..
            } => {
                let (Some(forces), Some(road_text)) = (texts.first(), texts.get(1)) else {
                    return Err("the history's and the road profile's texts are missing".into());
                };
                let (names, cols) = numeric_csv(forces)?;
                let road =
                    MeasuredRoad::from_csv(road_text).map_err(|e| format!("road profile: {e}"))?;
                let ti = names
                    .iter()
                    .position(|h| h == "time_s")
                    .ok_or("no `time_s` column")?;
                let t = &cols[ti];
                if t.len() < 2 || t[0].abs() > 1e-12 {
                    return Err("time_s must start at 0 and have at least two samples".into());
                }
                let dt = t[1] - t[0];
                for (k, tk) in t.iter().enumerate() {
                    if (tk - k as f64 * dt).abs() > 1e-6 * dt {
                        return Err(format!(
                            "time_s row {}: {tk} s; expected uniform samples k × {dt} s",
                            k + 1
                        ));
                    }
                }
                let d = design_of(design)?;
                let speed = speed_of("speed_kmh", *speed_kmh, hps_study::RUN_SPEED_KMH)?;
                let model = designed(base, &d)?;
                let mut idx = Vec::new();
                for (ai, a) in base.axles.iter().enumerate() {
                    let wanted = axles.as_ref().is_none_or(|w| w.contains(&a.name));
                    let Some(ci) = names.iter().position(|h| *h == format!("F_t_{}_n", a.name))
                    else {
                        if axles.is_some() && wanted {
                            return Err(format!("axle {}: no `F_t_{}_n` column", a.name, a.name));
                        }
                        continue;
                    };
                    if !wanted {
                        continue;
                    }
                    let s = need("sigma_n", *sigma_n, 0.01 * model.axles[ai].f_t0)?;
                    for (k, f) in cols[ci].iter().enumerate() {
                        entries.push(Entry {
                            label: format!(
                                "{} tyre force {} at {:.4} s",
                                label_of(&d),
                                a.name,
                                t[k]
                            ),
                            observed: *f,
                            sigma: s,
                            unit: "N",
                        });
                    }
                    idx.push(ai);
                }
                if let Some(w) = axles {
                    if let Some(a) = w.iter().find(|a| axle_index(a).is_err()) {
                        return Err(axle_index(a).unwrap_err());
                    }
                }
                // A tyre-force column of an axle the vehicle does not have
                // means the history belongs to another vehicle (it was
                // ignored before a hostile-input sweep found it).
                for h in names {
                    if let Some(a) = h.strip_prefix("F_t_").and_then(|r| r.strip_suffix("_n")) {
                        if let Err(e) = axle_index(a) {
                            return Err(format!("column `{h}`: {e}"));
                        }
                    }
                }
                (
                    Eval::History {
                        design: d,
                        road,
                        speed,
                        rate_hz: 1.0 / dt,
                        samples: t.len(),
                        axles: idx,
                    },
                    *weight,
                )
            }
            TargetSpec::Modes {
                modes: inline,
                design,
                valve,
                sigma_hz,
                sigma_damping,
                weight,
                ..
            } => {
                let list = match (inline, texts.first()) {
                    (Some(_), Some(_)) => {
                        return Err("gives both `modes` and `file`: expected one of them".into())
                    }
                    (Some(m), None) => m.clone(),
                    (None, Some(t)) => {
                        serde_json::from_str::<ModesFile>(t)
                            .map_err(|e| {
                                format!("expected a JSON object with a `modes` list: {e}")
                            })?
                            .modes
                    }
                    (None, None) => return Err("gives neither `modes` nor `file`".into()),
                };
                let d = design_of(design)?;
                let mut seen = std::collections::BTreeMap::<String, usize>::new();
                let mut wanted = Vec::new();
                for m in &list {
                    let f = m.natural_frequency_hz;
                    if !(f.is_finite() && f > 0.0 && f <= MAX_OBSERVED_HZ) {
                        return Err(format!(
                            "mode {}: natural_frequency_hz = {}: expected a natural frequency above 0 and at most {MAX_OBSERVED_HZ} Hz",
                            m.label,
                            shown(f)
                        ));
                    }
                    let k = seen.entry(m.label.clone()).or_default();
                    entries.push(Entry {
                        label: format!("{} mode {} #{}, Hz", label_of(&d), m.label, *k + 1),
                        observed: m.natural_frequency_hz,
                        sigma: need(
                            "sigma_hz",
                            m.sigma_hz.or(*sigma_hz),
                            0.02 * m.natural_frequency_hz,
                        )?,
                        unit: "Hz",
                    });
                    if let Some(z) = m.damping_ratio {
                        entries.push(Entry {
                            label: format!(
                                "{} mode {} #{}, damping ratio",
                                label_of(&d),
                                m.label,
                                *k + 1
                            ),
                            observed: z,
                            sigma: need("sigma_damping", m.sigma_damping.or(*sigma_damping), 0.02)?,
                            unit: "",
                        });
                    }
                    wanted.push((m.label.clone(), *k, m.damping_ratio.is_some()));
                    *k += 1;
                }
                (
                    Eval::Modes {
                        design: d,
                        valve: *valve,
                        wanted,
                    },
                    *weight,
                )
            }
        };
        let weight = weight.unwrap_or(1.0);
        if !(weight.is_finite() && weight > 0.0) {
            return Err(format!("weight = {weight}: expected a positive number"));
        }
        for e in &entries {
            plausible(e)?;
        }
        Ok(Target {
            name: name.to_string(),
            entries,
            weight,
            eval,
        })
    }

    /// Predicts every entry for vehicle `v`, in the entries' order and units.
    ///
    /// # Errors
    /// The message of whatever analysis failed (a run that stopped early,
    /// a linearisation that failed, an invalid design).
    pub fn predict(&self, v: &Vehicle) -> Result<Vec<f64>, String> {
        let e = |x: hps_study::StudyError| x.to_string();
        match &self.eval {
            Eval::Table2 { settings, rows } => {
                let peaks = rows
                    .par_iter()
                    .map(|(d, idx)| {
                        let m = designed(v, &Some(*d))?;
                        let row = hps_study::bump_peaks(&m, d, settings).map_err(e)?;
                        Ok(idx
                            .iter()
                            .map(|&a| row.axles[a].peak_kn * 1e3)
                            .collect::<Vec<_>>())
                    })
                    .collect::<Result<Vec<_>, String>>()?;
                Ok(peaks.concat())
            }
            Eval::Table3 { settings, cells } => cells
                .par_iter()
                .map(|(d, speed)| {
                    let m = designed(v, &Some(*d))?;
                    let c = table3_cell(&m, d, *speed, settings).map_err(e)?;
                    if !c.stochastic_converged {
                        return Err(format!(
                            "{} at {speed} km/h: the stochastic linearisation did not converge",
                            d.label()
                        ));
                    }
                    Ok(c.spectral_dlsc_percent * 1e-2)
                })
                .collect(),
            Eval::Frf {
                design,
                valve,
                freq_hz,
                channels,
            } => {
                let model = designed(v, design)?;
                let valve = valve_of(&model, *valve)?;
                let exact = ExactModel::new(&model, &valve, OutputSet::tyre_forces_only(), None)
                    .map_err(e)?;
                let grid = FrequencyGrid::from_hz(freq_hz.clone()).map_err(|x| x.to_string())?;
                let r = exact
                    .evaluator_for_grid(&grid)
                    .map_err(e)?
                    .sweep(&grid)
                    .map_err(|x| x.to_string())?;
                let with_phase = self.entries.len() == 2 * channels.len() * freq_hz.len();
                let mut out = Vec::with_capacity(self.entries.len());
                for &(i, j) in channels {
                    for g in r.get(i, j) {
                        out.push(20.0 * g.norm().log10());
                        if with_phase {
                            let k = out.len();
                            out.push(nearest_turn(g.arg().to_degrees(), self.entries[k].observed));
                        }
                    }
                }
                Ok(out)
            }
            Eval::History {
                design,
                road,
                speed,
                rate_hz,
                samples,
                axles,
            } => {
                let model = designed(v, design)?;
                let positions: Vec<f64> = model.axles.iter().map(|a| a.x).collect();
                let (x0, _) = road.range();
                let inputs = AxleInputs::new(road.clone(), *speed, positions, x0)
                    .map_err(|x| x.to_string())?;
                let settings = SimSettings {
                    sample_rate_hz: *rate_hz,
                    rtol: 1e-9,
                    ..SimSettings::default()
                };
                let t_end = (*samples - 1) as f64 / rate_hz;
                let run = simulate(&model, &inputs, t_end, &settings, &mut |_| {})
                    .map_err(|x| x.to_string())?;
                if let Some(t) = run.status.stopped_at() {
                    return Err(format!(
                        "the run over the measured road stopped at t = {t:.3} s ({})",
                        run.status
                    ));
                }
                let h = &run.histories;
                if h.time.len() < *samples {
                    return Err(format!(
                        "the run gave {} samples, the history has {samples}",
                        h.time.len()
                    ));
                }
                Ok(axles
                    .iter()
                    .flat_map(|&a| h.tyre_force[a][..*samples].iter().copied())
                    .collect())
            }
            Eval::Modes {
                design,
                valve,
                wanted,
            } => {
                let model = designed(v, design)?;
                let valve = valve_of(&model, *valve)?;
                let lin = linearise(&model, &valve, OutputSet::tyre_forces_only())
                    .map_err(|x| x.to_string())?;
                let ms = modes(&model, &lin).map_err(|x| x.to_string())?;
                let mut out = Vec::new();
                for (label, k, damping) in wanted {
                    let Some(m) = ms.iter().filter(|m| &m.kind.label() == label).nth(*k) else {
                        let labels: Vec<String> = ms.iter().map(|m| m.kind.label()).collect();
                        return Err(format!(
                            "no mode `{label}` #{} (its modes: {})",
                            k + 1,
                            labels.join(", ")
                        ));
                    };
                    out.push(m.natural_hz);
                    if *damping {
                        out.push(m.damping_ratio);
                    }
                }
                Ok(out)
            }
        }
    }

    /// Normalised residuals `weight · (predicted − observed) / σ`.
    pub fn residuals(&self, predicted: &[f64]) -> Vec<f64> {
        self.entries
            .iter()
            .zip(predicted)
            .map(|(e, p)| self.weight * (p - e.observed) / e.sigma)
            .collect()
    }
}

/// The paper's Tables 2 and 3 as published (Saglam & Unlusoy 2016), as
/// targets: peak tyre forces over the 0.10 m × 1.0 m bump at 5 km/h
/// (σ 1 kN) and the tandem DLSC at 60–90 km/h (σ 0.25 percentage
/// points) on the class A road of 0.01–0.5 cycles/m (the paper's class and
/// band are unknown: MODEL.md §5's assumption). `fixtures/saglam2016-targets.json`
/// is this, written out.
pub fn paper_targets() -> Vec<(String, TargetSpec)> {
    use hps_study::{PAPER_TABLE2_KN, PAPER_TABLE3_PERCENT, PAPER_TABLE3_SPEEDS_KMH};
    let designs = Design::paper();
    let names = ["F", "M", "R"];
    let rows: Vec<Value> = designs
        .iter()
        .enumerate()
        .map(|(c, d)| {
            serde_json::json!({
                "design": d.label(),
                "conductor_diameter_mm": d.diameter_mm(),
                "axles": (0..3).map(|a| serde_json::json!({"name": names[a], "peak_kn": PAPER_TABLE2_KN[a][c]})).collect::<Vec<_>>(),
            })
        })
        .collect();
    let cells: Vec<Value> = designs
        .iter()
        .enumerate()
        .flat_map(|(c, d)| {
            PAPER_TABLE3_SPEEDS_KMH
                .iter()
                .enumerate()
                .map(move |(s, v)| {
                    serde_json::json!({
                        "design": d.label(),
                        "conductor_diameter_mm": d.diameter_mm(),
                        "speed_kmh": v,
                        "dlsc_percent": PAPER_TABLE3_PERCENT[c][s],
                    })
                })
        })
        .collect();
    vec![
        (
            "paper Table 2".to_string(),
            TargetSpec::Table2 {
                file: None,
                data: Some(serde_json::json!({
                    "bump_height_m": 0.1, "bump_length_m": 1.0, "speed_kmh": 5.0, "rows": rows,
                })),
                sigma_kn: Some(1.0),
                weight: None,
            },
        ),
        (
            "paper Table 3".to_string(),
            TargetSpec::Table3 {
                file: None,
                data: Some(serde_json::json!({
                    "road_class": "A", "band_cycles_per_m": [0.01, 0.5], "cells": cells,
                })),
                sigma_percent: Some(0.25),
                weight: None,
            },
        ),
    ]
}

/// A target file: `{"description": …, "targets": [ {"kind": …}, … ]}`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TargetFile {
    #[serde(default)]
    pub description: String,
    /// Names of the targets, in order (default: `<file>#<k> (<kind>)`).
    #[serde(default)]
    pub names: Vec<String>,
    pub targets: Vec<TargetSpec>,
}
