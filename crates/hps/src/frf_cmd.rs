//! `hps frf`: the tyre-force transfer matrix G11…G33 (N/m) of several
//! designs, as Bode and panel SVGs (the paper's Fig. 3 among them) and one
//! CSV per design with unit-carrying columns.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use hps_frf::{FrequencyGrid, FrequencyResponse};
use hps_linear::{linearise, modes, OutputSet};
use hps_report::{Axis, BodeCurve, BodeFigure, Panel, PanelFigure, Series, Table};
use hps_study::ExactModel;
use rayon::prelude::*;

use crate::design::{lim, parse_designs, ranged, ConductorLawArgs, Design};
use crate::io;
use crate::linearise_cmd::parse_valve;
use crate::out::outln;

#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    /// Designs to compare: `unconnected` and/or conductor diameters in mm.
    #[arg(long, default_value = "unconnected,10,20,30")]
    pub designs: String,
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
    pub valve: String,
    #[command(flatten)]
    pub law: ConductorLawArgs,
    /// Output folder.
    #[arg(long, default_value = "out/frf")]
    pub out: PathBuf,
}

/// One computed design: its label, valve description and response.
pub struct DesignFrf {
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
    pub fn new(vehicle: &hps_model::Vehicle, label: String, valve: &str) -> Result<Self> {
        let model = hps_model::Model::new(vehicle)?;
        let spec = parse_valve(valve, &model)?;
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
    valve: &str,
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
        .map(|(m, response)| DesignFrf {
            label: m.label,
            valve: m.valve,
            response,
        })
        .collect())
}

/// The name of the transfer function from road input `j` to tyre force `i`
/// (1-based) of an `n`-axle vehicle: `G23` while every index has one digit,
/// `G2_11` from ten axles on, so that no two names coincide (`G111` could
/// be G1,11 or G11,1).
pub fn gij(i: usize, j: usize, n: usize) -> String {
    if n <= 9 {
        format!("G{i}{j}")
    } else {
        format!("G{i}_{j}")
    }
}

fn axle_names(r: &FrequencyResponse) -> Vec<String> {
    r.inputs()
        .iter()
        .map(|s| s.name.trim_start_matches("z_r_").to_string())
        .collect()
}

/// A panel figure of the chosen (output, input) pairs, 1-based like G_ij.
pub fn panel_figure(
    frfs: &[DesignFrf],
    pairs: &[(usize, usize)],
    rows: usize,
    cols: usize,
    caption: &str,
) -> PanelFigure {
    let names = axle_names(&frfs[0].response);
    let n = names.len();
    let panels = pairs
        .iter()
        .map(|&(i, j)| Panel {
            title: format!(
                "{}: F_t,{} per z_r,{}",
                gij(i, j, n),
                names[i - 1],
                names[j - 1]
            ),
            x: Axis::log("Frequency [Hz]"),
            y: Axis::log(format!("|{}| [N/m]", gij(i, j, n))),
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
    let n = frfs[0].response.inputs().len();
    let mut fig = BodeFigure::new(caption, format!("|{}| [N/m]", gij(i, j, n)));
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

/// The CSV of one design: `freq_hz`, then re, im, magnitude and unwrapped
/// phase of every G_ij.
pub fn csv_table(f: &DesignFrf) -> Result<Table> {
    let r = &f.response;
    let (p, m) = (r.outputs().len(), r.inputs().len());
    let mut headers = vec!["freq_hz".to_string()];
    let n = p.max(m);
    for i in 1..=p {
        for j in 1..=m {
            let g = gij(i, j, n);
            for part in ["re_n_per_m", "im_n_per_m", "mag_n_per_m"] {
                headers.push(format!("{g}_{part}"));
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

pub fn file_stem(label: &str) -> String {
    label
        .replace("d = ", "d")
        .replace(' ', "")
        .replace('.', "p")
}

pub fn run(a: Args) -> Result<()> {
    let vehicle = io::read_vehicle(&a.vehicle)?;
    let designs = parse_designs(&a.designs)?;
    if !(a.from_hz.is_finite() && a.to_hz.is_finite() && a.from_hz > 0.0 && a.to_hz > a.from_hz) {
        bail!(
            "--from-hz {} --to-hz {}: expected 0 < from < to, in Hz",
            a.from_hz,
            a.to_hz
        );
    }
    let frfs = compute(
        &vehicle, &designs, &a.valve, a.law, a.from_hz, a.to_hz, a.points,
    )?;
    let n = frfs[0].response.inputs().len();
    let mut files = io::OutputSet::files();
    let all: Vec<(usize, usize)> = (1..=n).flat_map(|i| (1..=n).map(move |j| (i, j))).collect();
    let caption = format!("{}: tyre force per road displacement", vehicle.name);
    files.add(
        a.out.join("frf_matrix.svg"),
        hps_report::panel_svg(&panel_figure(&frfs, &all, n, n, &caption))?,
    )?;
    if n >= 3 {
        let fig3 = panel_figure(
            &frfs,
            &[(2, 2), (2, 3), (3, 2), (3, 3)],
            2,
            2,
            "Fig. 3 of the paper: tandem tyre-force FRFs",
        );
        files.add(a.out.join("fig3.svg"), hps_report::panel_svg(&fig3)?)?;
    }
    for &(i, j) in &all {
        if i <= j {
            let g = gij(i, j, n);
            let c = format!("{g}: tyre force per road displacement");
            files.add(
                a.out.join(format!("bode_{g}.svg")),
                hps_report::bode_svg(&bode_figure(&frfs, i, j, &c))?,
            )?;
        }
    }
    for f in &frfs {
        files.add(
            a.out.join(format!("frf_{}.csv", file_stem(&f.label))),
            hps_report::csv(&csv_table(f)?),
        )?;
    }
    let n_files = files.len();
    files.commit().with_context(|| {
        format!(
            "--out {}: the frequency responses were not written",
            a.out.display()
        )
    })?;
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
