//! `hps report`: the whole study of one vehicle as a self-contained folder
//! (index.html, SVGs, CSVs, study.json), written atomically: everything is
//! computed in memory first, then the folder replaces any previous one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hps_linear::{linearise, modes, OutputSet};
use hps_model::{solve_statics, Model, StaticCase, Vehicle};
use hps_report::{Block, Cell, Page, Section, Table};
use hps_road::{Speed, SpeedBump};
use hps_sim::{bump_protocol, simulate_into, SimSettings};
use hps_study::{
    table2, table3, BumpSettings, Design, RoadSpectrum, StochasticSettings, Table3Settings,
};
use serde::Serialize;

use crate::args::ValveArg;
use crate::frf_cmd::{self, DesignFrf};
use crate::io;
use crate::out::outln;
use crate::simulate_cmd::HistorySink;
use crate::tables_cmd::{table2_rms, table2_table, table3_rms, table3_table, CALIBRATION_NOTE};

#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    /// Output folder (replaced as a whole).
    #[arg(long, default_value = "reports/out")]
    pub out: PathBuf,
    /// Skip the nonlinear random-road runs of Table 3 (spectral only).
    #[arg(long)]
    pub spectral_only: bool,
    /// The conductor law of the main study (default: the vehicle file's). The
    /// section "the conductor beyond the paper's law" compares the main
    /// study's law (the paper's, unless these flags change it; its
    /// `*_paper_law_*` columns then hold that law) with all-regime friction
    /// and unsteady dynamics.
    #[command(flatten)]
    pub law: crate::design::ConductorLawArgs,
    /// Designs of the main study: `unconnected` and/or conductor diameters
    /// in mm (default: the paper's 10,20,30,unconnected, or the vehicle as it
    /// is when it has no conductor). The sections about the paper's designs
    /// ((g) at 20 and 30 mm, (h)'s paper designs) keep them; with other
    /// designs the paper's findings quoted beside the figures and tables and
    /// the comparison of the paper's designs under two laws (g2) are left
    /// out, with a note.
    #[arg(long)]
    pub designs: Option<crate::args::Designs>,
    /// A full-layout vehicle (MODEL.md 6) only: an alternative
    /// interconnection of the same truck (same units and groups) to compare
    /// with, e.g. fixtures/saglam2016-full-diagonal.json.
    #[arg(long, value_name = "VEHICLE.json")]
    pub compare: Option<PathBuf>,
}

/// Files of the report, by relative path.
#[derive(Default)]
pub struct Files(pub BTreeMap<String, Vec<u8>>);

impl Files {
    pub(crate) fn add(&mut self, name: &str, data: impl Into<Vec<u8>>) -> String {
        self.0.insert(name.to_string(), data.into());
        name.to_string()
    }
    pub(crate) fn csv(&mut self, name: &str, t: &Table) -> Option<String> {
        Some(self.add(name, hps_report::csv(t)))
    }
}

/// Differences from the paper's Table 2 beyond this are highlighted, kN.
const TABLE2_HIGHLIGHT_KN: f64 = 5.0;
/// Differences from the paper's Table 3 beyond this are highlighted, percentage points.
const TABLE3_HIGHLIGHT_PERCENT: f64 = 2.0;

#[derive(Serialize)]
struct StudyJson<'a> {
    tool: String,
    vehicle_file: String,
    vehicle: &'a Vehicle,
    valve_linearisation: BTreeMap<String, String>,
    frf_methods: BTreeMap<String, String>,
    sim_settings: SimSettingsJson,
    stochastic_settings: StochasticJson,
    table2: &'a hps_study::Table2,
    #[serde(skip_serializing_if = "Option::is_none")]
    table3: Option<&'a hps_study::Table3>,
    #[serde(skip_serializing_if = "Option::is_none")]
    table3_inertance_spectral: Option<&'a hps_study::Table3>,
    #[serde(skip_serializing_if = "Option::is_none")]
    conductor_beyond_paper: Option<&'a crate::report_beyond::BeyondJson>,
    statics: Vec<StaticsJson>,
    /// The calibration to the paper's tables (section e2).
    #[serde(skip_serializing_if = "Option::is_none")]
    calibration: Option<&'a hps_fit::calibrate::FitResult>,
    #[serde(skip_serializing_if = "Option::is_none")]
    optimiser: Option<OptimiserJson<'a>>,
    /// Sections left out for this vehicle, and why.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    omitted: Vec<String>,
}

#[derive(Serialize)]
struct OptimiserJson<'a> {
    weighted: &'a hps_study::WeightedOptimum,
    front: &'a hps_study::SizingFront,
    schedule: &'a hps_study::Schedule,
}

#[derive(Serialize)]
struct SimSettingsJson {
    rtol: f64,
    atol: f64,
    max_step_s: f64,
    sample_rate_hz: f64,
}

#[derive(Serialize)]
struct StochasticJson {
    initial_stroke_velocity_m_per_s: f64,
    relaxation: f64,
    anderson_memory: usize,
    rel_tol: f64,
    max_iterations: usize,
}

#[derive(Serialize)]
struct StaticsJson {
    design: String,
    kerb_axle: String,
    kerb_height_m: f64,
    tandem_lsc: Vec<f64>,
}

/// The last section of a report: every vehicle-file field with its value
/// and source, collapsed, and its CSV (`tables/parameters.csv`).
/// Section (b)'s words on the kerb, from the computed load shares: the
/// largest `|LSC − 1|` of the connected designs and of the unconnected one.
fn kerb_text(
    base: &Vehicle,
    group: &[usize],
    several: Option<&str>,
    connected: Option<f64>,
    unconnected: Option<f64>,
) -> String {
    let Some(&first) = group.first() else {
        return String::new();
    };
    let names: Vec<&str> = group.iter().map(|&i| base.axles[i].name.as_str()).collect();
    let mut t = format!(
        "Off-design statics (beyond the paper): a 50 mm kerb under axle {}, the first of {}, gas charges fixed at the \
         design point.",
        base.axles[first].name,
        several.map_or_else(
            || format!("group {} ({})", base.groups[0].name, names.join(", ")),
            str::to_string
        ),
    );
    match connected {
        Some(w) if w <= 1e-9 => t.push_str(
            " Connected, the group's units keep one pressure and share exactly (every LSC = 1 to 1e-9)",
        ),
        Some(w) => t.push_str(&format!(
            " Connected, the largest |LSC - 1| is {w:.3} (not every unit of the group is joined)"
        )),
        None => {}
    }
    if let Some(u) = unconnected {
        t.push_str(&format!(
            "{} the group is statically indeterminate and shares unequally (largest |LSC - 1| {u:.3}).",
            if connected.is_some() { "; unconnected," } else { " Unconnected," }
        ));
    } else {
        t.push('.');
    }
    t
}

pub(crate) fn parameters_section(files: &mut Files, v: &Vehicle) -> Result<Section> {
    let params = parameter_table(v)?;
    let csv = files.csv("tables/parameters.csv", &params);
    Ok(Section {
        id: "parameters".into(),
        title: "Parameters and their sources".into(),
        blocks: vec![Block::Details {
            summary: format!(
                "{} vehicle-file fields with their values and sources (click to open)",
                params.rows().len()
            ),
            blocks: vec![Block::Table {
                table: params,
                caption: "Parameters with their sources".into(),
                csv,
                sig_digits: 6,
            }],
        }],
    })
}

fn parameter_table(v: &Vehicle) -> Result<Table> {
    let mut t = Table::new(["field", "value", "source"])?;
    let json = serde_json::to_value(v)?;
    let mut leaves = Vec::new();
    flatten("", &json, &mut leaves);
    for (path, value) in leaves {
        if path.starts_with("provenance") || path == "name" || path == "description" {
            continue;
        }
        let generic = strip_indices(&path);
        let source = v
            .provenance
            .iter()
            .filter(|(k, _)| generic == **k || generic.starts_with(&format!("{k}.")))
            .max_by_key(|(k, _)| k.len())
            .map(|(_, s)| s.clone())
            .unwrap_or_else(|| "vehicle file".into());
        t.push_row(vec![
            Cell::Text(path),
            Cell::Text(value),
            Cell::Text(source),
        ])?;
    }
    Ok(t)
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&p, x, out);
            }
        }
        serde_json::Value::Array(a) if a.iter().any(|x| x.is_object()) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, out);
            }
        }
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// `axles[2].tyre.stiffness_n_per_m` → `axles[].tyre.stiffness_n_per_m`.
fn strip_indices(path: &str) -> String {
    let mut s = String::new();
    let mut skip = false;
    for c in path.chars() {
        match c {
            '[' => {
                skip = true;
                s.push('[');
            }
            ']' => {
                skip = false;
                s.push(']');
            }
            _ if skip => {}
            _ => s.push(c),
        }
    }
    s
}

/// The modes of each design (stochastic valves at the reference road), by
/// design, and their table.
type DesignModes = Vec<(Design, Vec<hps_linear::Mode>)>;

fn modal_table(
    designs: &[Design],
    base: &Vehicle,
    valves: &mut BTreeMap<String, String>,
) -> Result<(Table, DesignModes)> {
    let mut t = Table::new([
        "design",
        "mode",
        "natural_frequency_hz",
        "damped_frequency_hz",
        "damping_ratio",
    ])?;
    let mut by_design = Vec::new();
    for d in designs {
        let m = Model::new(&d.apply(base)?)?;
        let spec = ValveArg::Stochastic.resolve(&m)?;
        valves.insert(d.label(), spec.description.clone());
        let lin = linearise(&m, &spec.valve, OutputSet::tyre_forces_only())?;
        let ms = modes(&m, &lin)?;
        for md in &ms {
            t.push_row(vec![
                Cell::Text(d.label()),
                Cell::Text(md.kind.label()),
                Cell::Num(md.natural_hz),
                Cell::Num(md.damped_hz),
                Cell::Num(md.damping_ratio),
            ])?;
        }
        by_design.push((*d, ms));
    }
    Ok((t, by_design))
}

pub(crate) fn equilibrium_table(m: &Model) -> Result<Table> {
    let mut t = Table::new([
        "unit",
        "static_tyre_force_kn",
        "static_strut_force_kn",
        "p1_gauge_mpa",
        "p3_abs_mpa",
        "gas_volume_l",
        "gas_stiffness_kn_per_m",
        "lever_arm_m",
    ])?;
    for u in &m.units {
        let a = &m.axles[u.axle];
        t.push_row(vec![
            Cell::Text(u.name.clone()),
            Cell::Num(a.f_t0 * 1e-3),
            Cell::Num(u.f0 * 1e-3),
            Cell::Num(u.p10 * 1e-6),
            Cell::Num(u.gas.p30() * 1e-6),
            Cell::Num(u.gas.v30() * 1e3),
            Cell::Num(u.gas_stiffness() * 1e-3),
            Cell::Num(a.lever),
        ])?;
    }
    Ok(t)
}

/// The report's frequency responses of `designs` (stochastic valves at the
/// reference road, 0.1–30 Hz, 400 points before refinement).
pub(crate) fn report_frfs(vehicle: &Vehicle, designs: &[Design]) -> Result<Vec<DesignFrf>> {
    frf_cmd::compute(
        vehicle,
        designs,
        ValveArg::Stochastic,
        Default::default(),
        0.1,
        30.0,
        400,
    )
}

/// The conductor sizing of one vehicle as the report shows it: the weighted
/// optimum, the 21-point Pareto front and the semi-active schedule, with the
/// front's SVG and the CSVs written under names ending in `suffix`.
pub(crate) struct SizingOutputs {
    pub weighted: hps_study::WeightedOptimum,
    pub front: hps_study::SizingFront,
    pub schedule: hps_study::Schedule,
    pub front_svg: String,
    pub front_t: Table,
    pub front_csv: Option<String>,
    pub sched_t: Table,
    pub sched_csv: Option<String>,
}

pub(crate) fn sizing_outputs(
    files: &mut Files,
    vehicle: &Vehicle,
    study: hps_study::SizingStudy,
    suffix: &str,
) -> Result<SizingOutputs> {
    let hps_study::SizingStudy {
        weighted,
        front,
        schedule,
    } = study;
    let front_svg = files.add(
        &format!("optimise/pareto{suffix}.svg"),
        hps_report::xy_svg(&crate::optimise_cmd::front_figure(&front, vehicle))?,
    );
    let front_t = crate::optimise_cmd::front_table(&front)?;
    let front_csv = files.csv(&format!("tables/pareto{suffix}.csv"), &front_t);
    let sched_t = crate::optimise_cmd::schedule_table(&schedule)?;
    let sched_csv = files.csv(&format!("tables/schedule{suffix}.csv"), &sched_t);
    Ok(SizingOutputs {
        weighted,
        front,
        schedule,
        front_svg,
        front_t,
        front_csv,
        sched_t,
        sched_csv,
    })
}

/// The weight of the report's weighted optimum and the points of its fronts.
const REPORT_WEIGHT: f64 = 0.5;
const REPORT_FRONT_POINTS: usize = 21;

/// The sizings of sections (h) (the vehicle's own law) and (g2) (the full
/// conductor law), both at once on a thread of their own, so that they run
/// beside the rest of the study; progress goes to `bar`.
/// The full-law one only when `with_full` (section (g2) is shown).
type Sizings = (hps_study::SizingStudy, Option<hps_study::SizingStudy>);

fn start_sizings(
    base: &Vehicle,
    with_full: bool,
    bar: &crate::progress::Bar,
) -> std::thread::JoinHandle<Result<Sizings>> {
    let main = (base.clone(), hps_study::SizingSettings::default());
    let full = (
        crate::report_beyond::full_law(base),
        crate::report_beyond::full_law_sizing_settings(),
    );
    let bar = bar.clone();
    std::thread::spawn(move || -> Result<Sizings> {
        let report = |k: usize| {
            let bar = bar.clone();
            move |p: hps_study::SizingProgress| bar.sizing(k, p)
        };
        let (on_main, on_full) = (report(0), report(1));
        let study = |(v, s): &(Vehicle, hps_study::SizingSettings),
                     on: &(dyn Fn(hps_study::SizingProgress) + Sync)|
         -> Result<hps_study::SizingStudy> {
            Ok(hps_study::Sizing::new(v, s)?
                .with_progress(on)
                .study(REPORT_WEIGHT, REPORT_FRONT_POINTS)?)
        };
        let (a, b) = rayon::join(
            || study(&main, &on_main),
            || with_full.then(|| study(&full, &on_full)).transpose(),
        );
        Ok((a?, b?))
    })
}

/// Waits for the sizings of [`start_sizings`] (a panic there is resumed here).
fn join_sizings(h: std::thread::JoinHandle<Result<Sizings>>) -> Result<Sizings> {
    h.join().unwrap_or_else(|p| std::panic::resume_unwind(p))
}

/// Computes the whole study in memory. The paper's designs need a conductor
/// to resize: a vehicle without one is studied as it is (unconnected), and
/// the sections about conductors (inertance, sizing) are left out with a
/// note; without an axle group there is no Table 3 (DLSC). `source` names
/// where the vehicle came from (the vehicle file as given on the command
/// line), for the page's subtitle and `study.json`.
pub fn build(
    vehicle: &Vehicle,
    source: &str,
    spectral_only: bool,
    law: crate::design::ConductorLawArgs,
    designs: Option<&[Design]>,
    bar: &crate::progress::Bar,
) -> Result<(Files, String)> {
    crate::design::half_layout_only(vehicle, "report")?;
    let base = law.apply(vehicle);
    let model0 = Model::new(&base)?;
    let connected = !base.conductors.is_empty();
    let grouped = !base.groups.is_empty();
    let designs: Vec<Design> = match designs {
        Some(d) => d.to_vec(),
        None if connected => Design::paper().to_vec(),
        None => vec![Design::Unconnected],
    };
    // The paper's findings quoted in the texts, and (g2), hold for the
    // paper's design set only (compared by value).
    let paper_designs = connected
        && designs.len() == Design::paper().len()
        && designs.iter().zip(Design::paper()).all(|(a, b)| a.same(&b));
    let mut omitted: Vec<String> = Vec::new();
    if connected && !paper_designs {
        omitted.push(format!(
            "--designs chose {} instead of the paper's d = 10, 20, 30 mm and unconnected: the paper's findings quoted beside \
             Fig. 3 and Tables 2-3 and the comparison of the paper's designs under two conductor laws (g2) are left out; \
             the inertance (g) and the sizing (h) still show the paper's designs.",
            designs.iter().map(Design::label).collect::<Vec<_>>().join(", ")
        ));
    }
    if !connected {
        omitted.push(
            "The vehicle has no conductors: it is studied as it is (unconnected); the paper's designs d = 10, 20, 30 mm, \
             the conductor inertance (g), the conductor laws beyond the paper (g2) and the conductor sizing (h) need a conductor and are left out."
                .into(),
        );
    }
    if !grouped {
        omitted.push(
            "The vehicle has no axle group (`groups` is empty): Table 3 and the spectral vs time-domain comparison \
             (DLSC is a group measure) and the kerb statics are left out."
                .into(),
        );
    }
    // With several groups the texts name the first group where the paper
    // speaks of the tandem (Table 3, the kerb and Fig. 3 use that group).
    let first_group = crate::optimise_cmd::first_of_several_groups(&base);
    // The sizing measures the groups a conductor reaches.
    let sizable = connected && grouped && !hps_study::sized_groups(&base).is_empty();
    if connected && grouped && !sizable {
        omitted.push(
            "No axle group has a unit joined by a conductor: the conductor laws beyond the paper (g2) and the conductor \
             sizing (h), which measure the load sharing of such groups, are left out."
                .into(),
        );
    }
    let mut files = Files::default();
    let mut sections = Vec::new();
    let mut valves = BTreeMap::new();
    let road = RoadSpectrum::reference(&base)?.summary();
    // The two sizings take most of the time: they start now and run beside
    // sections (a) to (g).
    let sizings = sizable.then(|| start_sizings(&base, paper_designs, bar));
    // The calibration to the paper's tables runs beside them too.
    let calibration = (connected && grouped && hps_study::has_paper_layout(&model0)).then(|| {
        let b = base.clone();
        std::thread::spawn(move || crate::report_calibration::paper_fit(&b))
    });
    bar.stage("(a)-(b) model, equilibrium and modes");

    // (a) Model and assumptions.
    sections.push(Section {
        id: "model".into(),
        title: "(a) Model and assumptions".into(),
        blocks: vec![
            Block::Paragraph(format!(
                "{}. One side of the truck in the pitch plane: body heave and pitch, one unsprung mass per axle, one \
                 hydro-pneumatic unit per axle (polytropic gas, damper valve with a laminar series term, optional \
                 floating-piston mass and friction), conductors with Hagen-Poiseuille conductance (optional inertance). \
                 Physics: shared/MODEL.md.",
                base.name
            )),
            Block::Paragraph(format!(
                "Valve linearisation of every FRF and modal table: stochastic (Gaussian equivalent) at the reference road, \
                 ISO 8608 class {}, band {}-{} cycles/m, {:.0} km/h; the fixed point is solved for each design. The linear \
                 model drops tyre lift-off.",
                road.class, road.band_cycles_per_m[0], road.band_cycles_per_m[1], road.speed_kmh
            )),
            Block::Note(CALIBRATION_NOTE.into()),
            Block::Paragraph(
                "Every parameter, with its value and source, is in the last section (collapsed) and in tables/parameters.csv."
                    .into(),
            ),
        ],
    });

    if let Some(model_section) = sections.last_mut() {
        model_section
            .blocks
            .extend(omitted.iter().map(|o| Block::Note(o.clone())));
    }

    // (b) Equilibrium and modes.
    let eq = equilibrium_table(&model0)?;
    let eq_csv = files.csv("tables/equilibrium.csv", &eq);
    let (modal, design_modes) = modal_table(&designs, &base, &mut valves)?;
    let modal_csv = files.csv("tables/modes.csv", &modal);
    let mut statics = Vec::new();
    // The kerb under the first axle of the first group; one LSC column per
    // axle of that group (the paper's tandem: lsc_M, lsc_R).
    let kerb_group: Vec<usize> = base
        .groups
        .first()
        .map(|g| g.axles.iter().filter_map(|a| base.axle_index(a)).collect())
        .unwrap_or_default();
    let mut kerb = Table::new(
        ["design", "kerb_under", "kerb_height_m"]
            .into_iter()
            .map(String::from)
            .chain(
                kerb_group
                    .iter()
                    .map(|&i| format!("lsc_{}", base.axles[i].name)),
            )
            .collect::<Vec<_>>(),
    )?;
    // The largest |LSC − 1| of the connected designs and of the unconnected one.
    let (mut worst_connected, mut worst_unconnected) = (0.0f64, None::<f64>);
    if let Some(&first) = kerb_group.first() {
        let idx = &kerb_group;
        for d in &designs {
            let m = Model::new(&d.apply(&base)?)?;
            let s = solve_statics(&m, &StaticCase::kerb(&m, first, 0.05))?;
            let lsc = s.lsc(idx);
            let worst = lsc.iter().map(|l| (l - 1.0).abs()).fold(0.0, f64::max);
            if !m.conductors.is_empty() {
                worst_connected = worst_connected.max(worst);
            } else {
                worst_unconnected = Some(worst_unconnected.unwrap_or(0.0).max(worst));
            }
            let mut row = vec![
                Cell::Text(d.label()),
                Cell::Text(base.axles[first].name.clone()),
                Cell::Num(0.05),
            ];
            row.extend(lsc.iter().map(|&l| Cell::Num(l)));
            kerb.push_row(row)?;
            statics.push(StaticsJson {
                design: d.label(),
                kerb_axle: base.axles[first].name.clone(),
                kerb_height_m: 0.05,
                tandem_lsc: lsc,
            });
        }
    }
    let kerb_csv = files.csv("tables/kerb_statics.csv", &kerb);
    sections.push(Section {
        id: "equilibrium".into(),
        title: "(b) Equilibrium and modes, connected vs unconnected".into(),
        blocks: vec![
            Block::Paragraph(format!(
                "Design point: sprung mass {:.0} kg, pitch inertia {:.0} kg m^2, CG {:.3} m behind the front axle.{}",
                model0.body_mass,
                model0.pitch_inertia,
                model0.x_g,
                if connected { " Connected units have equal static pressure (checked)." } else { "" }
            )),
            Block::Table { table: eq, caption: "Static equilibrium per unit".into(), csv: eq_csv, sig_digits: 5 },
            Block::Table { table: modal.clone(), caption: "Modes under the stochastic valve linearisation".into(), csv: modal_csv, sig_digits: 4 },
            Block::Paragraph(kerb_text(
                &base,
                &kerb_group,
                first_group.as_deref(),
                connected.then_some(worst_connected),
                worst_unconnected,
            )),
            Block::Table { table: kerb, caption: "Static load sharing on a kerb".into(), csv: kerb_csv, sig_digits: 4 },
        ],
    });

    // (c) Fig. 3 and the FRF matrix.
    bar.stage("(c) frequency responses");
    let frfs: Vec<DesignFrf> = report_frfs(&base, &designs)?;
    let mut frf_methods = BTreeMap::new();
    for f in &frfs {
        frf_methods.insert(f.label.clone(), f.response.method().name().to_string());
        files.add(
            &format!("frf/frf_{}.csv", frf_cmd::file_stem(&f.label)),
            hps_report::csv(&frf_cmd::csv_table(f)?),
        );
    }
    let n_axles = base.axles.len();
    let mut frf_blocks = Vec::new();
    let paper_layout = hps_study::has_paper_layout(&model0);
    // The first group's panels (the paper's Fig. 3 for its tandem), at most 3 × 3.
    let fig3_axles: Vec<usize> = base
        .groups
        .first()
        .map(|g| {
            g.axles
                .iter()
                .filter_map(|a| base.axle_index(a).map(|i| i + 1))
                .take(3)
                .collect()
        })
        .unwrap_or_default();
    if fig3_axles.len() >= 2 {
        let group = &base.groups[0].name;
        let panels: Vec<(usize, usize)> = fig3_axles
            .iter()
            .flat_map(|&i| fig3_axles.iter().map(move |&j| (i, j)))
            .collect();
        let names = panels
            .iter()
            .map(|(i, j)| frf_cmd::gij(*i, *j, n_axles))
            .collect::<Vec<_>>()
            .join(", ");
        let fig3 = files.add(
            "frf/fig3.svg",
            hps_report::panel_svg(&frf_cmd::panel_figure(
                &frfs,
                &panels,
                fig3_axles.len(),
                fig3_axles.len(),
                &if paper_layout {
                    "Fig. 3 reproduced: tandem tyre-force FRFs".to_string()
                } else {
                    format!("{group} tyre-force FRFs")
                },
            ))?,
        );
        frf_blocks.push(Block::Figure {
            src: fig3,
            caption: match (connected, paper_layout) {
                (true, true) if paper_designs => "G22, G23, G32, G33 for the unconnected truck and d = 10, 20, 30 mm (compare the paper's Fig. 3)".into(),
                (false, true) => "G22, G23, G32, G33 (the panels of the paper's Fig. 3)".into(),
                _ => format!("{names}: the {group} group's tyre forces per road displacement under its axles"),
            },
        });
    }
    if paper_designs && paper_layout {
        frf_blocks.push(Block::List(vec![
            "Below body bounce the connected G22 and G33 fall towards zero (the equaliser makes the truck statically determinate); the unconnected ones stay near 2e5 and 1e5 N/m.".into(),
            "Between bounce and wheel hop the connected FRFs are lower on about 2-5 Hz; near 7 Hz the curves cross, so the paper's 2-7 Hz is only roughly reproduced.".into(),
            format!(
                "Around wheel hop the unconnected FRFs are lower; the anti-phase {} hop loses its damping as d grows.",
                if first_group.is_some() { "group" } else { "tandem" }
            ),
            "On the lower flank of bounce (0.75-1.6 Hz) the connected FRFs are higher, which the paper's figure does not resolve.".into(),
        ]));
    }
    let all: Vec<(usize, usize)> = (1..=n_axles)
        .flat_map(|i| (1..=n_axles).map(move |j| (i, j)))
        .collect();
    let matrix = files.add(
        "frf/frf_matrix.svg",
        hps_report::panel_svg(&frf_cmd::panel_figure(
            &frfs,
            &all,
            n_axles,
            n_axles,
            "All G_ij, tyre force per road displacement",
        ))?,
    );
    frf_blocks.push(Block::Figure {
        src: matrix,
        caption: format!("The full {n_axles}x{n_axles} transfer matrix"),
    });
    let k = n_axles.min(2);
    let g = frf_cmd::gij(k, k, n_axles);
    let bode = files.add(
        &format!("frf/bode_{g}.svg"),
        hps_report::bode_svg(&frf_cmd::bode_figure(
            &frfs,
            k,
            k,
            &format!("{g} with phase"),
        ))?,
    );
    frf_blocks.push(Block::Figure {
        src: bode,
        caption: format!(
            "Bode plot of {g} (phase unwrapped from its principal value at the lowest frequency)"
        ),
    });
    sections.push(Section {
        id: "frf".into(),
        title: if n_axles >= 3 {
            "(c) Frequency responses: Fig. 3 reproduced".into()
        } else {
            "(c) Frequency responses".into()
        },
        blocks: frf_blocks,
    });

    // (d) Figs. 4–7: bump histories.
    bar.stage("(d) bump runs");
    let settings = SimSettings::default();
    let mut bump_figs: Vec<(Option<f64>, String)> = Vec::new();
    let mut bump_blocks = vec![Block::Paragraph(
        "The nonlinear model over a 100 mm x 1 m 1-cos bump at 5 km/h; the front axle reaches it at 0.5 s.".into(),
    )];
    for d in &designs {
        let m = Model::new(&d.apply(&base)?)?;
        let (inputs, t_end) = bump_protocol(
            &m,
            SpeedBump::new(0.1, 1.0)?,
            Speed::from_kmh(5.0)?,
            0.5,
            4.0,
        )?;
        let mut sink = HistorySink::in_memory(&m, t_end, &settings);
        let run = simulate_into(&m, &inputs, t_end, &settings, &mut sink, &mut |_| {})?;
        if let Some(time_s) = run.status.stopped_at() {
            return Err(hps_study::StudyError::RunFailed {
                design: d.label(),
                run: "bump run of section (d)".into(),
                time_s,
                status: run.status.to_string(),
            }
            .into());
        }
        let stem = frf_cmd::file_stem(&d.label());
        let fig = sink.figure(&format!("Bump at 5 km/h, {}", d.label()), Vec::new());
        let src = files.add(
            &format!("bump/bump_{stem}.svg"),
            hps_report::time_series_svg(&fig)?,
        );
        bump_figs.push((
            match d {
                Design::ConductorDiameter(m) => Some(m * 1e3),
                Design::Unconnected => None,
            },
            src.clone(),
        ));
        files.add(
            &format!("bump/bump_{stem}.csv"),
            sink.csv_text().expect("an in-memory sink").to_string(),
        );
        bump_blocks.push(Block::Figure {
            src,
            caption: format!("Tyre forces over the bump, {}", d.label()),
        });
        for w in run.warnings(&m, &settings) {
            bump_blocks.push(Block::Note(format!("{}: {w}", d.label())));
        }
    }
    sections.push(Section {
        id: "bump".into(),
        title: "(d) Figs. 4-7 reproduced: the speed bump".into(),
        blocks: bump_blocks,
    });

    // (e) Tables 2 and 3.
    bar.stage("(e)-(f) Tables 2 and 3");
    let t2 = table2(&base, &designs, &BumpSettings::default())?;
    let mut t2_table = table2_table(&t2)?;
    t2_table.highlight("difference_kn", TABLE2_HIGHLIGHT_KN)?;
    let t2_csv = files.csv("tables/table2.csv", &t2_table);
    let t3 = if grouped {
        let t3_settings = Table3Settings {
            time_domain: !spectral_only,
            ..Table3Settings::default()
        };
        Some(table3(&base, &designs, &t3_settings)?)
    } else {
        None
    };
    let mut table_blocks = vec![Block::Table {
        table: t2_table,
        caption: "Table 2: peak tyre forces over the bump, kN".into(),
        csv: t2_csv,
        sig_digits: 4,
    }];
    let paper_values = t2
        .rows
        .iter()
        .any(|r| r.axles.iter().any(|a| a.paper_kn.is_some()));
    table_blocks.push(if paper_designs && paper_values {
        Block::Paragraph(format!(
                "RMS difference from the paper's Table 2: {:.2} kN. The findings hold: unconnected, the intermediate axle peaks far above the rear; \
                 with d = 20 or 30 mm both peak almost equally; the front is unaffected by d. At d = 10 mm the paper's rear axle peaks above the \
                 intermediate one, ours below, and our front peak is about 2 kN above the paper's.",
                table2_rms(&t2).unwrap_or(f64::NAN)
            ))
    } else {
        Block::Paragraph(match table2_rms(&t2) {
            Some(rms) => format!(
                "RMS difference from the paper's Table 2 (where it has a value for this design): {rms:.2} kN."
            ),
            None => "The paper's Table 2 has no values for this vehicle (it is not laid out as the paper's three-axle truck).".into(),
        })
    });
    if let Some(t3) = &t3 {
        let mut t3_table = table3_table(t3)?;
        t3_table.highlight("spectral_minus_paper_percent", TABLE3_HIGHLIGHT_PERCENT)?;
        let t3_csv = files.csv("tables/table3.csv", &t3_table);
        let (rms_s, rms_t) = table3_rms(t3);
        let whose = match &first_group {
            None => "tandem DLSC".to_string(),
            Some(g) => format!("DLSC of {g}, the first of the vehicle's groups"),
        };
        table_blocks.push(Block::Table { table: t3_table, caption: format!("Table 3: {whose}, % (spectral under the stochastic linearisation; time domain: nonlinear model on a seeded road)"), csv: t3_csv, sig_digits: 4 });
        if paper_designs && paper_values {
            table_blocks.push(Block::Paragraph(format!(
                "RMS difference from the paper's Table 3: spectral {:.2}{} percentage points. The trends hold (DLSC rises with speed, and with d at high \
                 speed, 30 mm worst), but at d = 20-30 mm from 70 km/h our DLSC is 2-3 times the paper's, and d = 10 mm is slightly worse than \
                 unconnected where the paper has it slightly better. The paper's road class and band are unknown.",
                rms_s.unwrap_or(f64::NAN),
                rms_t.map(|t| format!(", time domain {t:.2}")).unwrap_or_default()
            )));
        }
    }
    if paper_designs && paper_values {
        table_blocks.push(Block::Note("The laminar conductor law is exceeded (Re > 2300) at d = 10 mm on the bump and at d = 20-30 mm on the road from 70 km/h; at wheel-hop frequency the Womersley number is 4-12, so the quasi-steady law is itself an approximation.".into()));
    }
    sections.push(Section {
        id: "tables".into(),
        title: if grouped {
            "(e) Tables 2 and 3 beside the paper".into()
        } else {
            "(e) Table 2 beside the paper".into()
        },
        blocks: table_blocks,
    });

    // (e2) Calibration to the paper's tables.
    let calibrated = match calibration {
        Some(h) => {
            let fit = h
                .join()
                .map_err(|_| anyhow::anyhow!("the calibration thread panicked"))??;
            sections.push(crate::report_calibration::section(&fit, &mut files)?);
            Some(fit)
        }
        None => None,
    };

    // (f) Spectral vs time domain.
    if let Some(t3) = &t3 {
        let mut cmp = Table::new([
            "design",
            "speed_kmh",
            "spectral_dlsc_percent",
            "time_domain_dlsc_percent",
            "relative_difference",
        ])?;
        for c in &t3.cells {
            if let Some(td) = c.time_domain_dlsc_percent {
                cmp.push_row(vec![
                    Cell::Text(c.design.clone()),
                    Cell::Num(c.speed_kmh),
                    Cell::Num(c.spectral_dlsc_percent),
                    Cell::Num(td),
                    Cell::Num(c.spectral_dlsc_percent / td - 1.0),
                ])?;
            }
        }
        let cmp_csv = files.csv("tables/spectral_vs_time.csv", &cmp);
        sections.push(Section {
            id: "spectral".into(),
            title: "(f) Spectral vs time-domain DLSC".into(),
            blocks: vec![
                Block::Paragraph("The spectral DLSC (first-order expansion of DLS, exact wheelbase delays, adaptive quadrature over the road band) takes milliseconds; the nonlinear time-domain DLSC takes a 46-56 s simulation per cell. They agree within a few per cent; the Gaussian-equivalent valve linearisation is least exact where the valves carry most of the flow (unconnected, d = 10 mm).".into()),
                Block::Table { table: cmp, caption: "Spectral against nonlinear time-domain DLSC".into(), csv: cmp_csv, sig_digits: 4 },
            ],
        });
    }

    // (g) Conductor inertance.
    bar.stage("(g) conductor inertance");
    let t3i = if connected {
        let with_i = base.with_inertance(true);
        let inertance_designs = [
            Design::ConductorDiameter(0.03),
            Design::ConductorDiameter(0.02),
        ];
        let frf_i = report_frfs(&with_i, &inertance_designs)?;
        // The curves without inertance: the main study's when it has these
        // designs (the paper's), else computed here.
        let own: Vec<DesignFrf>;
        let without: Vec<&DesignFrf> = if paper_designs {
            frfs.iter()
                .filter(|f| {
                    inertance_designs
                        .iter()
                        .any(|i| f.design.is_some_and(|d| i.same(&d)))
                })
                .collect()
        } else {
            own = report_frfs(&base, &[inertance_designs[1], inertance_designs[0]])?;
            own.iter().collect()
        };
        let mut pair: Vec<DesignFrf> = Vec::new();
        for (a, b) in without.into_iter().zip(frf_i) {
            pair.push(DesignFrf {
                design: a.design,
                label: format!("{} (no inertance)", a.label),
                valve: a.valve.clone(),
                response: a.response.clone(),
            });
            pair.push(DesignFrf {
                design: b.design,
                label: format!("{} with inertance", b.label),
                valve: b.valve,
                response: b.response,
            });
        }
        // The tandem's G22 and G23 when there are three axles or more; the
        // diagonal of the last axle otherwise.
        let inert_pairs: Vec<(usize, usize)> = if n_axles >= 3 {
            vec![(2, 2), (2, 3)]
        } else {
            vec![(n_axles, n_axles)]
        };
        let inert_names: Vec<String> = inert_pairs
            .iter()
            .map(|&(i, j)| frf_cmd::gij(i, j, n_axles))
            .collect();
        let inert_fig = files.add(
            &format!("frf/inertance_{}.svg", inert_names.join("_")),
            hps_report::panel_svg(&frf_cmd::panel_figure(
                &pair,
                &inert_pairs,
                1,
                inert_pairs.len(),
                "Conductor inertance, which the paper neglects",
            ))?,
        );
        let t3i = if grouped {
            Some(table3(
                &with_i,
                &Design::paper()[..3],
                &Table3Settings {
                    time_domain: false,
                    ..Table3Settings::default()
                },
            )?)
        } else {
            None
        };
        let cd = &model0.conductors[0];
        let g_c = cd.conductance;
        let i_c = model0.rho * cd.length / (std::f64::consts::PI * cd.diameter * cd.diameter / 4.0);
        let mut inert_blocks = vec![
                Block::Paragraph(format!(
                    "Line inertance I_c = rho L / (pi d^2 / 4) adds one state per conductor. At 10 Hz its impedance 2 pi f I_c exceeds the resistance \
                     1/G_c for every diameter of the study (d = {:.0} mm: {:.2e} vs {:.2e} Pa s/m^3), so it changes the wheel-hop behaviour the paper's \
                     conclusions rest on.",
                    cd.diameter * 1e3,
                    2.0 * std::f64::consts::PI * 10.0 * i_c,
                    1.0 / g_c
                )),
                Block::Figure { src: inert_fig, caption: format!("{} at d = 20 and 30 mm, with and without inertance", inert_names.join(" and ")) },
            ];
        if let Some(t3i) = &t3i {
            let t3i_table = table3_table(t3i)?;
            let t3i_csv = files.csv("tables/table3_inertance_spectral.csv", &t3i_table);
            inert_blocks.push(Block::Table {
                table: t3i_table,
                caption: "Table 3 with inertance (spectral), %".into(),
                csv: t3i_csv,
                sig_digits: 4,
            });
        }
        sections.push(Section {
            id: "inertance".into(),
            title: "(g) The effect of conductor inertance".into(),
            blocks: inert_blocks,
        });
        t3i
    } else {
        None
    };

    // (g2) The conductor beyond the paper's law (needs the paper's designs
    // and a group: a three-axle vehicle with a conductor and a tandem).
    bar.stage("(g2) conductor laws: tables and validity map");
    let sizings = sizings.map(join_sizings).transpose()?;
    let (main_study, full_study) = match sizings {
        Some((a, b)) => (Some(a), b),
        None => (None, None),
    };
    let beyond = if let Some(full_study) = full_study {
        let connected_frfs: Vec<DesignFrf> = frfs
            .iter()
            .filter(|f| f.design != Some(Design::Unconnected))
            .map(|f| DesignFrf {
                design: f.design,
                label: f.label.clone(),
                valve: f.valve.clone(),
                response: f.response.clone(),
            })
            .collect();
        let t3 = t3.as_ref().expect("grouped vehicles have Table 3");
        let (section, json) = crate::report_beyond::section(
            &mut files,
            &base,
            &connected_frfs,
            &t2,
            t3,
            spectral_only,
            full_study,
        )?;
        sections.push(section);
        Some(json)
    } else {
        // Said in the omitted notes above (no conductor or no group).
        None
    };

    // (h) The optimiser.
    let sized = if let Some(main_study) = main_study {
        let SizingOutputs {
            weighted,
            front,
            schedule,
            front_svg,
            front_t,
            front_csv,
            sched_t,
            sched_csv,
        } = sizing_outputs(&mut files, &base, main_study, "")?;
        // With several groups, each group's measures follow, named.
        let group_columns = crate::optimise_cmd::group_columns(front.paper_designs.first());
        let mut header: Vec<String> = [
            "design",
            "static_imbalance_percent",
            "dynamic_dlsc_percent",
            "bump_constraints_met",
        ]
        .map(String::from)
        .to_vec();
        header.extend(group_columns.iter().cloned());
        let mut paper_t = Table::new(header)?;
        for m in &front.paper_designs {
            let mut row = vec![
                Cell::Text(m.label.clone()),
                Cell::Num(m.static_measure * 100.0),
                Cell::Num(m.dynamic_percent),
                Cell::Text(if m.max_violation <= 1e-6 {
                    "yes".into()
                } else {
                    "no (Re > 2300)".into()
                }),
            ];
            row.extend(crate::optimise_cmd::group_cells(m, group_columns.len()));
            paper_t.push_row(row)?;
        }
        let measures_words = match crate::optimise_cmd::several_groups(&base) {
            None => "Static measure: the tandem's peak-force imbalance over the 5 km/h bump (the kerb LSC is exactly 1 for every connected \
                     diameter, so it cannot trade off). Dynamic measure: the mean spectral tandem DLSC at 60-90 km/h on the class-A road, \
                     stochastic valve linearisation at each speed."
                .to_string(),
            Some(groups) => format!(
                "Sized groups (those a conductor reaches): {groups}. Static measure: the largest peak-force imbalance of those groups over \
                 the 5 km/h bump (the kerb LSC is exactly 1 for every connected diameter, so it cannot trade off). Dynamic measure: the \
                 spectral DLSC averaged over the groups and 60-90 km/h on the class-A road, stochastic valve linearisation at each speed; \
                 the tables give each group's measures too."
            ),
        };
        let paper_csv = files.csv("tables/paper_designs_measures.csv", &paper_t);
        let chosen_mm = weighted.measures.diameter_m.unwrap_or(f64::NAN) * 1e3;
        sections.push(Section {
            id: "optimiser".into(),
            title: "(h) Sizing the conductor: optimiser, Pareto front, semi-active schedule".into(),
            blocks: vec![
                Block::Paragraph(format!(
                    "{measures_words} Constraint: conductor Re <= 2300 on the bump (the laminar law's range). \
                     Solver: sequential convex programming on clarabel (finite-difference gradients, damped BFGS, second-order-cone trust region). \
                     For equal weights the chosen diameter is {chosen_mm:.2} mm (static {:.2} %, DLSC {:.2} %, status {:?}).",
                    weighted.measures.static_measure * 100.0,
                    weighted.measures.dynamic_percent,
                    weighted.status
                )),
                Block::Figure { src: front_svg, caption: "Pareto front of static against dynamic load sharing, with the paper's designs on the same axes".into() },
                Block::Table { table: front_t, caption: "The front".into(), csv: front_csv, sig_digits: 4 },
                Block::Table { table: paper_t, caption: "The paper's designs on the same measures".into(), csv: paper_csv, sig_digits: 4 },
                Block::Note("With these parameters the DLSC rises with d at every speed, and the unconnected truck shares dynamically best of all; the bump's Reynolds number peaks near 11 mm, so Re <= 2300 leaves two feasible intervals and the compromise sits on the Reynolds boundary near 19 mm. The paper's 10 mm design breaks the laminar limit on the bump.".into()),
                Block::Table { table: sched_t, caption: format!(
                    "Semi-active schedule (the paper's closing suggestion): diameter per speed, valve fully open on the bump; best fixed diameter {:.2} mm. Mean DLSC {:.2} % against {:.2} %.",
                    schedule.best_fixed_diameter_m * 1e3, schedule.mean_dlsc_percent, schedule.best_fixed_mean_dlsc_percent
                ), csv: sched_csv, sig_digits: 4 },
            ],
        });
        Some((weighted, front, schedule, chosen_mm))
    } else {
        None
    };

    // The answer, first; the parameters, last.
    let group = base
        .groups
        .first()
        .map(|g| (g.name.as_str(), g.axles.as_slice()));
    let summary = crate::report_summary::summary_section(&crate::report_summary::SummaryInputs {
        group,
        t2: &t2,
        t3: t3.as_ref(),
        modes: &design_modes,
        // One kerb case per design, in the designs' order.
        kerb_lsc: designs
            .iter()
            .zip(&statics)
            .map(|(d, s)| (*d, s.tandem_lsc.clone()))
            .collect(),
        sizing: sized.as_ref().map(|(w, f, s, _)| (w, f, s)),
        full: beyond.as_ref(),
        fig3: files
            .0
            .contains_key("frf/fig3.svg")
            .then(|| "frf/fig3.svg".to_string()),
        pareto: files
            .0
            .contains_key("optimise/pareto.svg")
            .then(|| "optimise/pareto.svg".to_string()),
        pareto_full: files
            .0
            .contains_key("optimise/pareto_full_law.svg")
            .then(|| "optimise/pareto_full_law.svg".to_string()),
        bumps: bump_figs,
        omitted: &omitted,
        n_conductors: base.conductors.len(),
        sized_groups: crate::optimise_cmd::several_groups(&base),
    });
    sections.insert(0, summary);
    sections.push(parameters_section(&mut files, &base)?);

    let page = Page {
        title: format!("hps study: {}", base.name),
        subtitle: format!("hps {} from {}", env!("CARGO_PKG_VERSION"), source),
        sections,
    };
    let html = hps_report::render_html(&page);
    files.add("index.html", html.clone());
    let sim = SimSettings::default();
    let st = StochasticSettings::default();
    let study = StudyJson {
        tool: format!("hps {}", env!("CARGO_PKG_VERSION")),
        vehicle_file: source.to_string(),
        vehicle: &base,
        valve_linearisation: valves,
        frf_methods,
        sim_settings: SimSettingsJson {
            rtol: sim.rtol,
            atol: sim.atol,
            max_step_s: sim.max_step,
            sample_rate_hz: sim.sample_rate_hz,
        },
        stochastic_settings: StochasticJson {
            initial_stroke_velocity_m_per_s: st.initial_stroke_velocity_m_per_s,
            relaxation: st.relaxation,
            anderson_memory: st.anderson_memory,
            rel_tol: st.rel_tol,
            max_iterations: st.max_iterations,
        },
        table2: &t2,
        table3: t3.as_ref(),
        table3_inertance_spectral: t3i.as_ref(),
        conductor_beyond_paper: beyond.as_ref(),
        statics,
        calibration: calibrated.as_ref(),
        optimiser: sized
            .as_ref()
            .map(|(weighted, front, schedule, _)| OptimiserJson {
                weighted,
                front,
                schedule,
            }),
        omitted: omitted.clone(),
    };
    files.add("study.json", io::json_text(&study)?);
    Ok((files, html))
}

/// Writes the report's `files` as the folder `out`, replaced as a whole
/// (see `io::OutputSet::folder`); returns the number of files.
pub fn write(out: &Path, files: Files) -> Result<usize> {
    let mut set = io::OutputSet::folder(out);
    for (name, data) in files.0 {
        set.add(name, data)?;
    }
    let n = set.len();
    set.commit()
        .with_context(|| format!("cannot write the report to {}", out.display()))?;
    Ok(n)
}

/// The study of any vehicle file, as `hps report` builds it (the CLI and
/// the Python package both call this): the paper's study of a half-layout
/// vehicle, or for a full-layout one the comparison of its interconnection
/// with `compare` (`(vehicle, source)`, optional) and the unconnected truck.
///
/// # Errors
/// Options that do not apply to the vehicle's layout, and those of the
/// two builders.
pub fn build_study(
    vehicle: &Vehicle,
    source: &str,
    compare: Option<(&Vehicle, &str)>,
    spectral_only: bool,
    law: crate::design::ConductorLawArgs,
    designs: Option<&[Design]>,
    bar: &crate::progress::Bar,
) -> Result<Files> {
    if vehicle.layout == hps_model::vehicle::Layout::Full {
        if designs.is_some() || spectral_only {
            return Err(crate::design::usage("hps report: --designs and --spectral-only apply to a half-layout vehicle; a full-layout report studies the files' own interconnections".into()));
        }
        let base = law.apply(vehicle);
        let compare = compare.map(|(v, p)| (law.apply(v), p));
        let (files, _) =
            crate::report_full::build(&base, source, compare.as_ref().map(|(v, p)| (v, *p)))?;
        return Ok(files);
    }
    if compare.is_some() {
        return Err(crate::design::usage(
            "hps report: --compare applies to a full-layout vehicle (\"layout\": \"full\", MODEL.md 6)"
                .into(),
        ));
    }
    Ok(build(vehicle, source, spectral_only, law, designs, bar)?.0)
}

pub fn run(a: Args) -> Result<()> {
    let t0 = std::time::Instant::now();
    // Refuse a target of the wrong kind before the long computation.
    io::check_folder_target(&a.out).with_context(|| format!("--out {}", a.out.display()))?;
    let vehicle = io::read_vehicle(&a.vehicle)?;
    let compare = a
        .compare
        .as_ref()
        .map(|p| Ok::<_, anyhow::Error>((io::read_vehicle(p)?, p.display().to_string())))
        .transpose()?;
    let solves = if vehicle.layout == hps_model::vehicle::Layout::Full {
        0
    } else {
        hps_study::SizingSettings::default().study_solves(REPORT_FRONT_POINTS)
            + crate::report_beyond::full_law_sizing_settings().study_solves(REPORT_FRONT_POINTS)
    };
    let bar = crate::progress::Bar::new(solves, 2);
    let built = build_study(
        &vehicle,
        &a.vehicle.display().to_string(),
        compare.as_ref().map(|(v, p)| (v, p.as_str())),
        a.spectral_only,
        a.law,
        a.designs.as_ref().map(|d| d.0.as_slice()),
        &bar,
    );
    bar.finish();
    wrote(&a.out, built?, t0)
}

/// Writes the report and says where.
fn wrote(out: &Path, files: Files, t0: std::time::Instant) -> Result<()> {
    let n = write(out, files)?;
    outln!(
        "wrote {n} files to {} in {:.1} s; open {}",
        out.display(),
        t0.elapsed().as_secs_f64(),
        out.join("index.html").display()
    );
    Ok(())
}
