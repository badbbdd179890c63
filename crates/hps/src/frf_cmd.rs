//! `hps frf`: the tyre-force transfer matrix G11…G33 (N/m) of several
//! designs, as Bode and panel SVGs (the paper's Fig. 3 among them) and one
//! CSV per design with unit-carrying columns; with `--state-space`, the same
//! files for any linear model given as JSON (`ss_file`), through the same
//! evaluator, grid and output code.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hps_frf::{FrequencyGrid, FrequencyResponse, FrfEvaluator, FrfOptions};
use hps_linear::{linearise, modes, OutputSet};
use hps_lti::StateSpace;
use hps_report::{Axis, BodeCurve, BodeFigure, Panel, PanelFigure, Series, Table};
use hps_study::ExactModel;
use rayon::prelude::*;

use crate::args::{Designs, ValveArg};
use crate::design::{lim, ranged, ConductorLawArgs, Design};
use crate::io;
use crate::out::outln;

#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file (JSON).
    #[arg(required_unless_present = "state_space")]
    pub vehicle: Option<PathBuf>,
    /// FRFs of this state space instead of a vehicle: hps's own `linearise
    /// --json` output, or a JSON object with `A, B, C, D` (arrays of rows),
    /// optional `E` (y = Cx + Du + E du/dt) and optional `state_names`,
    /// `input_names`, `output_names`. Writes `frf.csv`, `frf_matrix.svg` and
    /// one Bode SVG per output and input.
    #[arg(long, value_name = "FILE", conflicts_with_all = [
        "vehicle", "designs", "valve", "conductor_friction", "conductor_dynamics", "inertance",
    ])]
    pub state_space: Option<PathBuf>,
    /// Designs to compare: `unconnected` and/or conductor diameters in mm.
    #[arg(long, default_value = "unconnected,10,20,30")]
    pub designs: Designs,
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 0.1, value_parser = ranged(lim::FREQUENCY_HZ))]
    pub from_hz: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 30.0, value_parser = ranged(lim::FREQUENCY_HZ))]
    pub to_hz: f64,
    /// Points of the log grid before refinement near lightly damped poles.
    #[arg(long, default_value_t = 400, value_parser = ranged(lim::POINTS))]
    pub points: usize,
    /// Valve linearisation (see `hps linearise --help`).
    #[arg(long, default_value = "stochastic")]
    pub valve: ValveArg,
    #[command(flatten)]
    pub law: ConductorLawArgs,
    /// Output folder.
    #[arg(long, default_value = "out/frf")]
    pub out: PathBuf,
}

/// One computed design: the design, its label, valve description and response.
pub struct DesignFrf {
    /// `None` for a state space given as a file (`--state-space`).
    pub design: Option<Design>,
    /// Legend text (the design's label, or a variant of it in the report).
    pub label: String,
    pub valve: String,
    pub response: FrequencyResponse,
}

/// One design's linear models, ready to sweep: the fitted state space (for
/// its poles) and the exact frequency-domain model.
pub struct DesignModel {
    pub label: String,
    /// The valve linearisation's description.
    pub valve: String,
    pub model: hps_model::Model,
    pub lin: hps_linear::Linearisation,
    pub exact: ExactModel,
}

impl DesignModel {
    /// Linearises `vehicle` (its design and conductor law already applied)
    /// under the `--valve` linearisation `valve`, tyre forces as outputs.
    pub fn new(vehicle: &hps_model::Vehicle, label: String, valve: ValveArg) -> Result<Self> {
        let model = hps_model::Model::new(vehicle)?;
        let spec = valve.resolve(&model)?;
        let lin = linearise(&model, &spec.valve, OutputSet::tyre_forces_only())?;
        let exact = ExactModel::new(&model, &spec.valve, OutputSet::tyre_forces_only(), None)?;
        Ok(DesignModel {
            label,
            valve: spec.description,
            model,
            lin,
            exact,
        })
    }

    /// The fitted model's poles, 1/s.
    pub fn poles(&self) -> Result<Vec<num_complex::Complex<f64>>> {
        Ok(modes(&self.model, &self.lin)?
            .iter()
            .map(|md| md.eigenvalue)
            .collect())
    }

    /// The tyre-force response on `grid`. Unsteady conductors use their
    /// exact (Womersley) impedance, closed at ports (hps-study's
    /// [`ExactModel`]).
    pub fn sweep(&self, grid: &FrequencyGrid) -> Result<FrequencyResponse> {
        let ev = self.exact.evaluator_for_grid(grid)?;
        ev.sweep(grid)
            .map_err(|e| anyhow::anyhow!("frequency response of {}: {e}", self.label))
    }
}

/// Linearises every design and sweeps them in parallel on one grid, refined
/// near the lightly damped poles of all of them (the fitted models' poles).
pub fn compute(
    vehicle: &hps_model::Vehicle,
    designs: &[Design],
    valve: ValveArg,
    law: ConductorLawArgs,
    from_hz: f64,
    to_hz: f64,
    points: usize,
) -> Result<Vec<DesignFrf>> {
    let mut models = Vec::new();
    for d in designs {
        let v = law.apply(&d.apply(vehicle)?);
        models.push(DesignModel::new(&v, d.label(), valve)?);
    }
    let mut poles = Vec::new();
    for m in &models {
        poles.extend(m.poles()?);
    }
    let grid = FrequencyGrid::log_hz(from_hz, to_hz, points)?.refined_near_poles(&poles);
    let responses: Vec<FrequencyResponse> = models
        .par_iter()
        .map(|m| m.sweep(&grid))
        .collect::<Result<_>>()?;
    Ok(models
        .into_iter()
        .zip(responses)
        .zip(designs)
        .map(|((m, response), &design)| DesignFrf {
            design: Some(design),
            label: m.label,
            valve: m.valve,
            response,
        })
        .collect())
}

pub use hps_frf::transfer_name as gij;

/// How a signal prints in titles: hps's own `F_t_<axle>` and `z_r_<axle>`
/// as `F_t,<axle>` and `z_r,<axle>`, any other by its name.
fn shown(name: &str) -> String {
    for p in ["F_t", "z_r"] {
        if let Some(rest) = name.strip_prefix(p).and_then(|r| r.strip_prefix('_')) {
            return format!("{p},{rest}");
        }
    }
    name.to_string()
}

/// The unit of output `i` per input `j` (0-based), e.g. `N/m`; empty when
/// neither signal has a unit.
fn ratio_unit(r: &FrequencyResponse, i: usize, j: usize) -> String {
    match (r.outputs()[i].unit.as_str(), r.inputs()[j].unit.as_str()) {
        ("", "") => String::new(),
        (o, "") => o.to_string(),
        ("", u) => format!("1/{u}"),
        (o, u) => format!("{o}/{u}"),
    }
}

/// `|G23| [N/m]`, or `|G23|` without a unit.
fn magnitude_label(r: &FrequencyResponse, i: usize, j: usize) -> String {
    let g = gij(i, j, r.outputs().len().max(r.inputs().len()));
    match ratio_unit(r, i - 1, j - 1) {
        u if u.is_empty() => format!("|{g}|"),
        u => format!("|{g}| [{u}]"),
    }
}

/// A unit as a column-name suffix: `N/m` → `_n_per_m`, none → ``.
fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        return String::new();
    }
    let s: String = unit
        .to_lowercase()
        .replace('/', "_per_")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    format!("_{}", s.trim_matches('_'))
}

/// A panel figure of the chosen (output, input) pairs, 1-based like G_ij.
pub fn panel_figure(
    frfs: &[DesignFrf],
    pairs: &[(usize, usize)],
    rows: usize,
    cols: usize,
    caption: &str,
) -> PanelFigure {
    let r0 = &frfs[0].response;
    let n = r0.outputs().len().max(r0.inputs().len());
    let panels = pairs
        .iter()
        .map(|&(i, j)| Panel {
            title: format!(
                "{}: {} per {}",
                gij(i, j, n),
                shown(&r0.outputs()[i - 1].name),
                shown(&r0.inputs()[j - 1].name)
            ),
            x: Axis::log("Frequency [Hz]"),
            y: Axis::log(magnitude_label(r0, i, j)),
            series: frfs
                .iter()
                .map(|f| {
                    Series::new(
                        f.label.clone(),
                        f.response.freq_hz(),
                        f.response.magnitude(i - 1, j - 1),
                    )
                })
                .collect(),
        })
        .collect();
    PanelFigure {
        caption: caption.to_string(),
        rows,
        cols,
        panels,
    }
}

pub fn bode_figure(frfs: &[DesignFrf], i: usize, j: usize, caption: &str) -> BodeFigure {
    let mut fig = BodeFigure::new(caption, magnitude_label(&frfs[0].response, i, j));
    fig.curves = frfs
        .iter()
        .map(|f| BodeCurve {
            label: f.label.clone(),
            frequency: f.response.freq_hz(),
            magnitude: f.response.magnitude(i - 1, j - 1),
            phase: f.response.phase_unwrapped_deg(i - 1, j - 1),
        })
        .collect();
    fig
}

/// The CSV of one design: `freq_hz`, then re, im, magnitude (each with the
/// unit of output per input, `_n_per_m` for tyre force per road
/// displacement) and unwrapped phase of every G_ij.
pub fn csv_table(f: &DesignFrf) -> Result<Table> {
    let r = &f.response;
    let (p, m) = (r.outputs().len(), r.inputs().len());
    let mut headers = vec!["freq_hz".to_string()];
    let n = p.max(m);
    for i in 1..=p {
        for j in 1..=m {
            let g = gij(i, j, n);
            let unit = unit_suffix(&ratio_unit(r, i - 1, j - 1));
            for part in ["re", "im", "mag"] {
                headers.push(format!("{g}_{part}{unit}"));
            }
            headers.push(format!("{g}_phase_deg"));
        }
    }
    let mut t = Table::new(headers)?;
    let freq = r.freq_hz();
    let phases: Vec<Vec<f64>> = (0..p * m)
        .map(|k| r.phase_unwrapped_deg(k / m, k % m))
        .collect();
    for (k, fh) in freq.iter().enumerate() {
        let mut row = vec![*fh];
        for i in 0..p {
            for j in 0..m {
                let g = r.get(i, j)[k];
                row.extend([g.re, g.im, g.norm(), phases[i * m + j][k]]);
            }
        }
        t.push_numbers(&row)?;
    }
    Ok(t)
}

/// The FRF of a state space given as a file: the grid refined at the
/// eigenvalues of its `A` ([`FrfEvaluator::for_auto_grid`]), the evaluator chosen
/// and verified for that grid (modal fast path, Hessenberg, dense LU), as
/// for a vehicle's design.
pub fn compute_state_space(
    ss: &StateSpace,
    label: String,
    from_hz: f64,
    to_hz: f64,
    points: usize,
) -> Result<DesignFrf> {
    // The grid from the evaluator's own eigendecomposition (one O(n³)
    // eigenvalue computation, not one for the grid and one for the kernel).
    let response = FrfEvaluator::for_auto_grid(ss, from_hz, to_hz, points, &FrfOptions::default())
        .and_then(|(ev, grid)| ev.sweep(&grid))
        .map_err(|e| anyhow::anyhow!("frequency response of {label}: {e}"))?;
    Ok(DesignFrf {
        design: None,
        label,
        valve: String::new(),
        response,
    })
}

/// The response of a state space on `grid`, by the evaluator chosen and
/// verified for that grid (what `frf --state-space` and the Python
/// package's `state_space_frf` compute).
pub fn sweep_state_space(
    ss: &StateSpace,
    grid: &FrequencyGrid,
) -> Result<FrequencyResponse, hps_frf::FrfError> {
    FrfEvaluator::for_grid(ss, grid, &FrfOptions::default())?.sweep(grid)
}

/// Adds the FRF files of `frfs` (responses with the same signals) under
/// `out`: the panel matrix of every pair, one Bode figure per pair (for a
/// vehicle, whose transfer matrix is symmetric in shape, `i <= j` only, and
/// the paper's Fig. 3 with three axles or more) and one CSV per response,
/// named by `csv_name`.
fn add_files(
    files: &mut io::OutputSet,
    frfs: &[DesignFrf],
    out: &Path,
    caption: &str,
    vehicle: bool,
    csv_name: impl Fn(&DesignFrf) -> String,
) -> Result<Vec<String>> {
    let r0 = &frfs[0].response;
    let (p, m) = (r0.outputs().len(), r0.inputs().len());
    let n = p.max(m);
    let all: Vec<(usize, usize)> = (1..=p).flat_map(|i| (1..=m).map(move |j| (i, j))).collect();
    // A pair whose response is exactly zero at every frequency of every
    // design (a decoupled input and output) has no magnitude on a log axis:
    // it is left out of the figures, said in the caption, and kept in the CSV.
    let zero = |&(i, j): &(usize, usize)| {
        frfs.iter()
            .all(|f| f.response.get(i - 1, j - 1).iter().all(|g| g.norm() == 0.0))
    };
    let (zeros, drawn): (Vec<_>, Vec<_>) = all.iter().copied().partition(zero);
    let names: Vec<String> = zeros.iter().map(|&(i, j)| gij(i, j, n)).collect();
    let caption = if zeros.is_empty() {
        caption.to_string()
    } else {
        format!(
            "{caption} ({} identically zero, not drawn; in the CSV)",
            names.join(", ")
        )
    };
    if !drawn.is_empty() {
        let (rows, cols) = if zeros.is_empty() {
            (p, m)
        } else {
            let cols = drawn.len().min(m);
            (drawn.len().div_ceil(cols), cols)
        };
        files.add(
            out.join("frf_matrix.svg"),
            hps_report::panel_svg(&panel_figure(frfs, &drawn, rows, cols, &caption))?,
        )?;
    }
    if vehicle && n >= 3 && zeros.is_empty() {
        let fig3 = panel_figure(
            frfs,
            &[(2, 2), (2, 3), (3, 2), (3, 3)],
            2,
            2,
            "Fig. 3 of the paper: tandem tyre-force FRFs",
        );
        files.add(out.join("fig3.svg"), hps_report::panel_svg(&fig3)?)?;
    }
    for &(i, j) in &drawn {
        if i <= j || !vehicle {
            let g = gij(i, j, n);
            let c = if vehicle {
                format!("{g}: tyre force per road displacement")
            } else {
                format!(
                    "{g}: {} per {}",
                    r0.outputs()[i - 1].name,
                    r0.inputs()[j - 1].name
                )
            };
            files.add(
                out.join(format!("bode_{g}.svg")),
                hps_report::bode_svg(&bode_figure(frfs, i, j, &c))?,
            )?;
        }
    }
    for f in frfs {
        files.add(out.join(csv_name(f)), hps_report::csv(&csv_table(f)?))?;
    }
    Ok(names)
}

pub fn file_stem(label: &str) -> String {
    label
        .replace("d = ", "d")
        .replace(' ', "")
        .replace('.', "p")
}

/// Checks `--from-hz` and `--to-hz` together.
fn check_band(from_hz: f64, to_hz: f64) -> Result<()> {
    if !(from_hz.is_finite() && to_hz.is_finite() && from_hz > 0.0 && to_hz > from_hz) {
        return Err(crate::design::usage(format!(
            "--from-hz {from_hz} --to-hz {to_hz}: expected 0 < from < to, in Hz"
        )));
    }
    Ok(())
}

fn commit(files: io::OutputSet, out: &Path) -> Result<usize> {
    let n_files = files.len();
    files.commit().with_context(|| {
        format!(
            "--out {}: the frequency responses were not written",
            out.display()
        )
    })?;
    Ok(n_files)
}

/// `frf --state-space FILE`.
fn run_state_space(a: &Args, path: &Path) -> Result<()> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--state-space {}: cannot read the file", path.display()))?;
    let ss = crate::ss_file::parse_state_space(&text)
        .with_context(|| format!("--state-space {}", path.display()))?;
    check_band(a.from_hz, a.to_hz)?;
    let label = path.file_stem().map_or_else(
        || "state space".to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    let f = compute_state_space(&ss, label, a.from_hz, a.to_hz, a.points)?;
    let caption = format!("{}: frequency responses", path.display());
    let mut files = io::OutputSet::files();
    let frfs = [f];
    let zeros = add_files(&mut files, &frfs, &a.out, &caption, false, |_| {
        "frf.csv".to_string()
    })?;
    let n_files = commit(files, &a.out)?;
    let r = &frfs[0].response;
    outln!(
        "{caption}: {} states, {} inputs, {} outputs; {} frequencies from {} to {} Hz (log grid refined near lightly damped poles); method {}",
        ss.n_states(),
        ss.n_inputs(),
        ss.n_outputs(),
        r.omega().len(),
        a.from_hz,
        a.to_hz,
        r.method().name()
    );
    if !zeros.is_empty() {
        outln!(
            "{} identically zero at every frequency: in frf.csv, not drawn (no magnitude on a log axis)",
            zeros.join(", ")
        );
    }
    outln!("wrote {n_files} files to {}", a.out.display());
    Ok(())
}

pub fn run(a: Args) -> Result<()> {
    if let Some(p) = &a.state_space {
        return run_state_space(&a, p);
    }
    let path = a
        .vehicle
        .as_ref()
        .expect("clap requires a vehicle without --state-space");
    let vehicle = io::read_vehicle(path)?;
    check_band(a.from_hz, a.to_hz)?;
    let frfs = compute(
        &vehicle,
        &a.designs.0,
        a.valve,
        a.law,
        a.from_hz,
        a.to_hz,
        a.points,
    )?;
    let mut files = io::OutputSet::files();
    let caption = format!("{}: tyre force per road displacement", vehicle.name);
    add_files(&mut files, &frfs, &a.out, &caption, true, |f| {
        format!("frf_{}.csv", file_stem(&f.label))
    })?;
    let n_files = commit(files, &a.out)?;
    outln!(
        "{caption}, {} frequencies from {} to {} Hz (log grid refined near lightly damped poles)",
        frfs[0].response.omega().len(),
        a.from_hz,
        a.to_hz
    );
    for f in &frfs {
        let r = &f.response;
        outln!(
            "  {:<14} method {:<10} valve: {}",
            f.label,
            r.method().name(),
            f.valve
        );
    }
    outln!("note: the linear model drops tyre lift-off (max(0, .)) and uses the valve linearisation above");
    outln!("wrote {n_files} files to {}", a.out.display());
    Ok(())
}
