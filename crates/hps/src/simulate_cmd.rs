//! `hps simulate bump|road`: nonlinear time-domain runs, with a CSV of every
//! history (unit-suffixed columns), a Figs. 4–7 style SVG of the tyre forces
//! and a summary with warnings on stdout.

use std::io::IsTerminal;
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use hps_model::Model;
use hps_report::{Cell, Marker, Series, Table, TimeFigure, TimePanel};
use hps_road::{
    AxleInputs, Band, MeasuredRoad, RampIn, RandomRoad, RandomRoadSpec, RoadClass, RoadProfile,
    Speed, SpeedBump,
};
use hps_sim::{bump_protocol, simulate, SimResult, SimSettings};

use crate::design::{check_samples, in_range, lim, ranged, DesignArgs};
use crate::io;
use crate::out::outln;

#[derive(clap::Subcommand)]
pub enum Which {
    /// The paper's 1 − cos speed bump (Table 2, Figs. 4–7).
    Bump(BumpArgs),
    /// An ISO 8608 random road (Table 3), or a measured profile from CSV.
    Road(RoadArgs),
}

#[derive(clap::Args)]
pub struct Common {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    #[command(flatten)]
    pub design: DesignArgs,
    /// Output folder for the CSV and SVG.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Integrator relative tolerance.
    #[arg(long, default_value_t = 1e-7, value_parser = ranged(lim::RTOL))]
    pub rtol: f64,
    /// Output sampling rate, Hz.
    #[arg(long, default_value_t = 200.0, value_parser = ranged(lim::SAMPLE_RATE_HZ))]
    pub sample_rate_hz: f64,
}

#[derive(clap::Args)]
pub struct BumpArgs {
    #[command(flatten)]
    pub common: Common,
    /// Vehicle speed, km/h.
    #[arg(long, default_value_t = 5.0, value_parser = ranged(lim::BUMP_SPEED_KMH))]
    pub speed_kmh: f64,
    /// Bump height H, m.
    #[arg(long, default_value_t = 0.10, value_parser = ranged(lim::BUMP_HEIGHT_M))]
    pub height_m: f64,
    /// Bump length L_b, m.
    #[arg(long, default_value_t = 1.0, value_parser = ranged(lim::BUMP_LENGTH_M))]
    pub length_m: f64,
}

#[derive(clap::Args)]
pub struct RoadArgs {
    #[command(flatten)]
    pub common: Common,
    /// ISO 8608 class A–E (ignored with --profile-csv).
    #[arg(long, default_value = "A")]
    pub class: String,
    /// Vehicle speed, km/h.
    #[arg(long, value_parser = ranged(lim::ROAD_SPEED_KMH))]
    pub speed_kmh: f64,
    /// Seed of the random phases (same seed, same output).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Analysed length D, m.
    #[arg(long, default_value_t = 1000.0, value_parser = ranged(lim::DISTANCE_M))]
    pub distance_m: f64,
    /// Spatial band n_min,n_max, cycles/m.
    #[arg(long, default_value = "0.01,0.5", value_name = "NMIN,NMAX")]
    pub band_cycles_per_m: String,
    /// A measured road (`distance_m,height_m` CSV) instead of a synthetic one.
    #[arg(long)]
    pub profile_csv: Option<PathBuf>,
}

/// Parses `n_min,n_max` (cycles/m).
pub fn parse_band(s: &str) -> Result<Band> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let nums: Vec<f64> = parts.iter().filter_map(|p| p.parse::<f64>().ok()).collect();
    if parts.len() != 2 || nums.len() != 2 {
        bail!("--band-cycles-per-m `{s}`: expected two numbers n_min,n_max in cycles/m");
    }
    for &n in &nums {
        in_range("--band-cycles-per-m", n, lim::BAND_CYCLES_PER_M)?;
    }
    Band::new(nums[0], nums[1]).with_context(|| format!("--band-cycles-per-m `{s}`"))
}

pub fn parse_class(s: &str) -> Result<RoadClass> {
    s.parse::<RoadClass>()
        .map_err(|e| anyhow::anyhow!("--class `{s}`: {e}"))
}

fn settings(c: &Common) -> Result<SimSettings> {
    if !(c.rtol.is_finite() && c.rtol > 0.0 && c.rtol < 1e-2) {
        bail!(
            "--rtol = {}: expected a relative tolerance between 0 and 1e-2",
            c.rtol
        );
    }
    if !(c.sample_rate_hz.is_finite() && c.sample_rate_hz > 0.0) {
        bail!(
            "--sample-rate-hz = {}: expected a positive rate in Hz",
            c.sample_rate_hz
        );
    }
    Ok(SimSettings {
        rtol: c.rtol,
        sample_rate_hz: c.sample_rate_hz,
        ..SimSettings::default()
    })
}

/// Runs with a progress bar on stderr when it is a terminal.
pub fn run_with_progress<R: RoadProfile>(
    model: &Model,
    inputs: &AxleInputs<R>,
    t_end: f64,
    s: &SimSettings,
) -> Result<SimResult> {
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {percent:>3}% simulated")
                .expect("template"),
        );
        b
    });
    let mut progress = |f: f64| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let r = simulate(model, inputs, t_end, s, &mut progress)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(r)
}

/// The vehicle with its design flags, its model, the run settings and the speed.
fn prepare(c: &Common, speed_kmh: f64) -> Result<(hps_model::Vehicle, Model, SimSettings, Speed)> {
    let vehicle = c.design.apply(&io::read_vehicle(&c.vehicle)?)?;
    let model = Model::new(&vehicle)?;
    let s = settings(c)?;
    let speed = Speed::from_kmh(speed_kmh).with_context(|| format!("--speed-kmh = {speed_kmh}"))?;
    Ok((vehicle, model, s, speed))
}

pub fn run(which: Which) -> Result<()> {
    match which {
        Which::Bump(a) => {
            let (vehicle, model, s, speed) = prepare(&a.common, a.speed_kmh)?;
            let bump = SpeedBump::new(a.height_m, a.length_m).context("--height-m / --length-m")?;
            let (inputs, t_end) = bump_protocol(&model, bump, speed, 0.5, 4.0)?;
            check_samples("simulate bump", t_end, s.sample_rate_hz)?;
            let result = run_with_progress(&model, &inputs, t_end, &s)?;
            let markers = model
                .axles
                .iter()
                .enumerate()
                .filter_map(|(j, a)| {
                    inputs.arrival_time(j, 0.0).map(|t| Marker {
                        x: t,
                        label: format!("{} on bump", a.name),
                    })
                })
                .collect();
            let caption = format!(
                "{}: {:.0} km/h over a {:.0} mm x {:.2} m bump",
                vehicle.name,
                a.speed_kmh,
                a.height_m * 1e3,
                a.length_m
            );
            finish(
                &model,
                &result,
                t_end,
                &s,
                &a.common.out,
                "bump",
                &caption,
                markers,
            )
        }
        Which::Road(a) => {
            let (vehicle, model, s, speed) = prepare(&a.common, a.speed_kmh)?;
            let positions: Vec<f64> = model.axles.iter().map(|x| x.x).collect();
            if let Some(path) = &a.profile_csv {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read road profile {}", path.display()))?;
                let road = MeasuredRoad::from_csv(&text)
                    .with_context(|| format!("invalid road profile {}", path.display()))?;
                let (x0, x1) = road.range();
                let inputs = AxleInputs::new(road, speed, positions.clone(), x0)?;
                let t_end =
                    (x1 - x0 + positions.last().copied().unwrap_or(0.0)) / speed.mps() + 3.0;
                check_samples("simulate road (measured profile)", t_end, s.sample_rate_hz)?;
                let result = run_with_progress(&model, &inputs, t_end, &s)?;
                let caption = format!(
                    "{}: measured road {} at {:.0} km/h",
                    vehicle.name,
                    path.display(),
                    a.speed_kmh
                );
                return finish(
                    &model,
                    &result,
                    t_end,
                    &s,
                    &a.common.out,
                    "road",
                    &caption,
                    Vec::new(),
                );
            }
            let class = parse_class(&a.class)?;
            let band = parse_band(&a.band_cycles_per_m)?;
            let t_end = 6.0 + a.distance_m / speed.mps() + positions_last(&model) / speed.mps();
            check_samples("simulate road", t_end, s.sample_rate_hz)?;
            let spec = RandomRoadSpec {
                class,
                band,
                length: a.distance_m,
                seed: a.seed,
            };
            let road = RampIn::over_duration(RandomRoad::synthesize(&spec)?, 0.0, 3.0, speed)?;
            let inputs = AxleInputs::new(road, speed, positions, 0.0)?;
            let result = run_with_progress(&model, &inputs, t_end, &s)?;
            let caption = format!(
                "{}: ISO 8608 class {} ({}-{} cycles/m, seed {}) at {:.0} km/h",
                vehicle.name,
                class.letter(),
                band.n_min(),
                band.n_max(),
                a.seed,
                a.speed_kmh
            );
            finish(
                &model,
                &result,
                t_end,
                &s,
                &a.common.out,
                "road",
                &caption,
                Vec::new(),
            )
        }
    }
}

fn positions_last(model: &Model) -> f64 {
    model.axles.iter().map(|a| a.x).fold(0.0, f64::max)
}

/// The CSV of every history, columns carrying their units.
pub fn histories_table(model: &Model, r: &SimResult) -> Result<Table> {
    let h = &r.histories;
    let mut headers = vec!["time_s".to_string()];
    let mut cols: Vec<&Vec<f64>> = Vec::new();
    for (i, a) in model.axles.iter().enumerate() {
        headers.push(format!("z_r_{}_m", a.name));
        cols.push(&h.road_height[i]);
        headers.push(format!("F_t_{}_n", a.name));
        cols.push(&h.tyre_force[i]);
    }
    for (u, up) in model.units.iter().enumerate() {
        for (name, v) in [
            ("F_s", &h.strut_force[u]),
            ("delta", &h.stroke[u]),
            ("P3_abs", &h.p3_abs[u]),
            ("P1", &h.p1[u]),
            ("q_v", &h.valve_flow[u]),
        ] {
            let unit = match name {
                "F_s" => "n",
                "delta" => "m",
                "q_v" => "m3_per_s",
                _ => "pa",
            };
            headers.push(format!("{name}_{}_{unit}", up.name));
            cols.push(v);
        }
    }
    for (c, cd) in model.conductors.iter().enumerate() {
        headers.push(format!("q_c_{}_m3_per_s", cd.name));
        cols.push(&h.conductor_flow[c]);
        headers.push(format!("Re_{}", cd.name));
        cols.push(&h.reynolds[c]);
    }
    let mut t = Table::new(headers)?;
    for k in 0..h.time.len() {
        let mut row = vec![h.time[k]];
        row.extend(cols.iter().map(|c| c[k]));
        t.push_numbers(&row)?;
    }
    Ok(t)
}

/// The Figs. 4–7 style tyre-force figure: the front axle, then the others.
pub fn tyre_force_figure(
    model: &Model,
    r: &SimResult,
    caption: &str,
    markers: Vec<Marker>,
) -> TimeFigure {
    let h = &r.histories;
    let series = |i: usize| {
        Series::new(
            format!("{} axle", model.axles[i].name),
            h.time.clone(),
            h.tyre_force[i].iter().map(|f| f * 1e-3).collect(),
        )
    };
    let rest: Vec<usize> = (1..model.axles.len()).collect();
    TimeFigure {
        caption: caption.to_string(),
        x_label: "Time [s]".into(),
        y_label: "Tyre force [kN]".into(),
        panels: vec![
            TimePanel {
                title: format!("Axle {}", model.axles[0].name),
                series: vec![series(0)],
            },
            TimePanel {
                title: format!(
                    "Axles {}",
                    rest.iter()
                        .map(|&i| model.axles[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                series: rest.iter().map(|&i| series(i)).collect(),
            },
        ],
        markers,
    }
}

/// Summary lines: peaks, Reynolds, pressures, warnings.
pub fn summary_text(model: &Model, r: &SimResult, s: &SimSettings) -> Result<String> {
    let mut t = Table::new([
        "axle",
        "peak tyre force [kN]",
        "at [s]",
        "static [kN]",
        "peak / static",
    ])?;
    for (i, a) in model.axles.iter().enumerate() {
        let (f, at) = r.summary.peak_tyre_force[i];
        t.push_row(vec![
            Cell::Text(a.name.clone()),
            Cell::Num(f * 1e-3),
            Cell::Num(at),
            Cell::Num(a.f_t0 * 1e-3),
            Cell::Num(f / a.f_t0),
        ])?;
    }
    let mut out = format!("status: {:?}\n", r.status);
    out += &hps_report::aligned_text(&t, 4);
    for (c, cd) in model.conductors.iter().enumerate() {
        let (re, at) = r.summary.max_reynolds[c];
        let (f, alpha) = r.summary.flow_frequency_womersley[c];
        out += &format!(
            "conductor {} ({} friction, {} dynamics): max Reynolds number {re:.0} at t = {at:.3} s; \
             flow RMS frequency {f:.2} Hz, Womersley number there {alpha:.2}\n",
            cd.name,
            cd.law.friction.name(),
            cd.law.dynamics.name()
        );
    }
    for (u, up) in model.units.iter().enumerate() {
        let (p, at) = r.summary.min_p1_abs[u];
        out += &format!(
            "unit {}: min P1 {:.1} kPa abs at t = {at:.3} s; least gas volume left {:.1} % of V30\n",
            up.name,
            p * 1e-3,
            r.summary.min_gas_fraction[u] * 100.0
        );
    }
    out += &format!(
        "integrator: {} steps accepted, {} rejected, {} rhs evaluations\n",
        r.summary.steps_accepted, r.summary.steps_rejected, r.summary.rhs_evaluations
    );
    if !model.conductors.is_empty() {
        out += "note: the conductor law is quasi-steady laminar; at wheel-hop frequency the Womersley number is 4-12, so it is itself an approximation (MODEL.md 3.5)\n";
    }
    for w in r.warnings(model, s) {
        out += &format!("warning: {w}\n");
    }
    Ok(out)
}

/// Writes the CSV and SVG of a finished run as one set and prints the
/// summary. A run that stopped early writes its history only as
/// `STEM.partial.csv` (never under the complete names) and is an error.
fn finish(
    model: &Model,
    r: &SimResult,
    t_end: f64,
    s: &SimSettings,
    out: &std::path::Path,
    stem: &str,
    caption: &str,
    markers: Vec<Marker>,
) -> Result<()> {
    let csv = hps_report::csv(&histories_table(model, r)?);
    if let Some(t) = r.status.stopped_at() {
        let partial = out.join(format!("{stem}.partial.csv"));
        let mut set = io::OutputSet::files();
        set.add(&partial, csv)?;
        let kept = match set.commit() {
            Ok(()) => format!(
                "the history up to t = {t:.3} s is in {} ({} and {stem}_tyre_forces.svg were not written)",
                partial.display(),
                out.join(format!("{stem}.csv")).display()
            ),
            Err(e) => format!("the partial history could not be written either: {e:#}"),
        };
        // No peak table: its numbers would be those of a partial history.
        outln!("{caption}");
        for w in r.warnings(model, s) {
            outln!("warning: {w}");
        }
        bail!(
            "the simulation failed: it stopped at t = {t:.3} s of {t_end:.3} s ({}); {kept}",
            r.status
        );
    }
    let text = summary_text(model, r, s)?;
    let svg = hps_report::time_series_svg(&tyre_force_figure(model, r, caption, markers))?;
    let (csv_path, svg_path) = (
        out.join(format!("{stem}.csv")),
        out.join(format!("{stem}_tyre_forces.svg")),
    );
    let mut set = io::OutputSet::files();
    set.add(&csv_path, csv)?;
    set.add(&svg_path, svg)?;
    set.commit()
        .with_context(|| format!("--out {}: the run's files were not written", out.display()))?;
    outln!("{caption}");
    crate::out::print(&text);
    outln!("wrote {} and {}", csv_path.display(), svg_path.display());
    Ok(())
}
