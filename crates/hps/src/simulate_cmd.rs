//! `hps simulate bump|road`: nonlinear time-domain runs, with a CSV of every
//! history (unit-suffixed columns), a Figs. 4–7 style SVG of the tyre forces
//! and a summary with warnings on stdout.
//!
//! The histories are streamed while the integration runs ([`HistorySink`]):
//! rows go to a writer thread that formats them into the CSV's temporary
//! file (on the second core), and the figure keeps only each pixel column's
//! extremes, so memory does not grow with the road's length.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, SyncSender};
use std::thread::JoinHandle;

use anyhow::{anyhow, bail, Context, Result};
use hps_model::Model;
use hps_report::{
    Cell, Marker, MinMaxDecimator, Series, Table, TimeFigure, TimePanel, TIME_FIGURE_COLUMNS,
};
use hps_road::{
    AxleInputs, MeasuredRoad, RampIn, RandomRoad, RandomRoadSpec, RoadProfile, Speed, SpeedBump,
};
use hps_sim::{sample_count, simulate_into, RunReport, Sample, SampleSink, SimSettings, SinkError};

use crate::design::{check_streamed_samples, in_range, lim, ranged, DesignArgs};
use crate::io::{self, StagedFile};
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
    /// Which wheels cross the bump: both (full width) or only the left or
    /// the right track's (a full-layout vehicle; MODEL.md §6).
    #[arg(long, value_enum, default_value_t = BumpWidth::Both)]
    pub side: BumpWidth,
}

#[derive(clap::Args)]
pub struct RoadArgs {
    #[command(flatten)]
    pub common: Common,
    /// ISO 8608 class A–E (ignored with --profile-csv).
    #[arg(long, default_value = "A")]
    pub class: hps_road::RoadClass,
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
    pub band_cycles_per_m: crate::args::BandArg,
    /// A measured road (`distance_m,height_m` CSV; for a full-layout vehicle
    /// also `distance_m,left_height_m,right_height_m`) instead of a synthetic one.
    #[arg(long)]
    pub profile_csv: Option<PathBuf>,
    /// Coherence of the two tracks of a full-layout vehicle's synthetic road:
    /// `isotropic` (the default, with the vehicle's track spacing), `one`
    /// (identical tracks) or a `wavenumber_cycles_per_m,coherence` CSV.
    #[arg(long, value_name = "isotropic|one|FILE")]
    pub coherence: Option<crate::args::CoherenceArg>,
}

/// Parses `n_min,n_max` (cycles/m).
fn settings(c: &Common) -> Result<SimSettings> {
    sim_settings(c.rtol, c.sample_rate_hz)
}

/// The run settings of `--rtol` and `--sample-rate-hz` (checked).
pub fn sim_settings(rtol: f64, sample_rate_hz: f64) -> Result<SimSettings> {
    in_range("--rtol", rtol, lim::RTOL)?;
    in_range("--sample-rate-hz", sample_rate_hz, lim::SAMPLE_RATE_HZ)?;
    Ok(SimSettings {
        rtol,
        sample_rate_hz,
        ..SimSettings::default()
    })
}

/// Which wheels cross a bump.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BumpWidth {
    /// Every wheel (the paper's bump).
    Both,
    /// The left track's wheels only.
    Left,
    /// The right track's wheels only.
    Right,
}

impl std::str::FromStr for BumpWidth {
    type Err = String;
    /// The flag's values, for the Python front end (`both`, `left`, `right`).
    fn from_str(s: &str) -> Result<Self, String> {
        <BumpWidth as clap::ValueEnum>::from_str(s, false)
            .map_err(|_| "expected `both`, `left` or `right`".into())
    }
}

/// `simulate bump`'s protocol (MODEL.md §3.9): the axle inputs over a
/// `height_m × length_m` bump at `speed_kmh` under the wheels of `width`
/// (the other track flat), and the run's end time, s.
///
/// # Errors
/// Values out of range; a one-sided bump for a half vehicle (one track).
pub fn bump_inputs(
    model: &Model,
    speed_kmh: f64,
    height_m: f64,
    length_m: f64,
    width: BumpWidth,
) -> Result<(AxleInputs<Option<SpeedBump>>, f64)> {
    in_range("--speed-kmh", speed_kmh, lim::BUMP_SPEED_KMH)?;
    in_range("--height-m", height_m, lim::BUMP_HEIGHT_M)?;
    in_range("--length-m", length_m, lim::BUMP_LENGTH_M)?;
    let speed = Speed::from_kmh(speed_kmh).with_context(|| format!("--speed-kmh = {speed_kmh}"))?;
    let bump = SpeedBump::new(height_m, length_m).context("--height-m / --length-m")?;
    let track = match width {
        BumpWidth::Both => None,
        _ if model.n_tracks() == 1 => {
            return Err(crate::design::usage(format!(
                "--side {}: vehicle {:?} is a half vehicle (one side on one track); a one-sided bump needs \"layout\": \"full\"",
                if width == BumpWidth::Left { "left" } else { "right" },
                model.vehicle.name
            )))
        }
        BumpWidth::Left => Some(0),
        BumpWidth::Right => Some(1),
    };
    Ok(hps_sim::bump_protocol_on_track(
        model, bump, track, speed, 0.5, 4.0,
    )?)
}

/// `simulate road`'s synthetic road: an ISO 8608 road of `spec`, ramped in
/// over 3 s, at `speed_kmh`; for a full vehicle two tracks of `coherence`
/// (`None`: the vehicle's default); the axle inputs and the run's end time, s.
pub fn road_inputs(
    model: &Model,
    spec: &RandomRoadSpec,
    speed_kmh: f64,
    coherence: Option<&hps_road::Coherence>,
) -> Result<(AxleInputs<RampIn<RandomRoad>>, f64)> {
    in_range("--speed-kmh", speed_kmh, lim::ROAD_SPEED_KMH)?;
    in_range("--distance-m", spec.length, lim::DISTANCE_M)?;
    let speed = Speed::from_kmh(speed_kmh).with_context(|| format!("--speed-kmh = {speed_kmh}"))?;
    let t_end = 6.0 + spec.length / speed.mps() + positions_last(model) / speed.mps();
    let coherence = coherence
        .cloned()
        .unwrap_or_else(|| hps_study::default_coherence(&model.vehicle));
    Ok((
        hps_sim::random_road_inputs(model, spec, &coherence, speed, 3.0)?,
        t_end,
    ))
}

/// A run's histories in memory: the CSV's columns ([`history_headers`])
/// and the rows, row-major.
pub struct History {
    pub headers: Vec<String>,
    pub values: Vec<f64>,
}

struct HistoryRows(Vec<f64>);

impl SampleSink for HistoryRows {
    fn sample(&mut self, s: &Sample<'_>) -> Result<(), SinkError> {
        push_history_row(&mut self.0, s);
        Ok(())
    }
}

/// Runs `model` over `inputs` to `t_end` (at most [`lim::MAX_SAMPLES`]
/// samples) and keeps every history; a run that stops early is an error,
/// as in `simulate`.
pub fn run_history<R: RoadProfile>(
    model: &Model,
    inputs: &AxleInputs<R>,
    t_end: f64,
    s: &SimSettings,
) -> Result<History> {
    crate::design::check_samples(
        "simulate",
        t_end,
        s.sample_rate_hz,
        crate::design::SIMULATE_HINT,
    )?;
    let mut rows = HistoryRows(Vec::new());
    let r = simulate_into(model, inputs, t_end, s, &mut rows, &mut |_| {})?;
    if let Some(t) = r.status.stopped_at() {
        bail!(
            "the simulation failed: it stopped at t = {t:.3} s of {t_end:.3} s ({})",
            r.status
        );
    }
    Ok(History {
        headers: history_headers(model),
        values: rows.0,
    })
}

/// Runs into `sink` with a progress bar on stderr when it is a terminal.
pub fn run_with_progress<R: RoadProfile>(
    model: &Model,
    inputs: &AxleInputs<R>,
    t_end: f64,
    s: &SimSettings,
    sink: &mut dyn SampleSink,
) -> Result<RunReport> {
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
    let r = simulate_into(model, inputs, t_end, s, sink, &mut progress);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(r?)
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
            let (vehicle, model, s, _) = prepare(&a.common, a.speed_kmh)?;
            let (inputs, t_end) = bump_inputs(&model, a.speed_kmh, a.height_m, a.length_m, a.side)?;
            check_streamed_samples(
                "simulate bump",
                t_end,
                s.sample_rate_hz,
                "raise --speed-kmh or lower --sample-rate-hz",
            )?;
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
                "{}: {:.0} km/h over a {:.0} mm x {:.2} m bump{}",
                vehicle.name,
                a.speed_kmh,
                a.height_m * 1e3,
                a.length_m,
                match a.side {
                    BumpWidth::Both => "",
                    BumpWidth::Left => " under the left wheels",
                    BumpWidth::Right => " under the right wheels",
                }
            );
            let run = Streamed {
                model: &model,
                t_end,
                settings: &s,
                out: &a.common.out,
                stem: "bump",
                caption: &caption,
            };
            run.run(&inputs, markers)
        }
        Which::Road(a) => {
            let (vehicle, model, s, speed) = prepare(&a.common, a.speed_kmh)?;
            if let Some(path) = &a.profile_csv {
                let positions: Vec<f64> = model.axles.iter().map(|x| x.x).collect();
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read road profile {}", path.display()))?;
                let roads = MeasuredRoad::tracks_from_csv(&text)
                    .with_context(|| format!("invalid road profile {}", path.display()))?;
                if roads.len() > model.n_tracks() {
                    bail!(
                        "invalid road profile {}: two height columns (left and right tracks), but vehicle {:?} is a half vehicle on one track; give distance_m,height_m",
                        path.display(),
                        vehicle.name
                    );
                }
                if a.coherence.is_some() {
                    return Err(crate::design::usage(
                        "--coherence applies to a synthetic road, not to a measured one (--profile-csv)"
                            .into(),
                    ));
                }
                let (x0, x1) = roads[0].range();
                let track = if roads.len() == 2 {
                    model.station_tracks()
                } else {
                    vec![0; positions.len()]
                };
                let inputs = AxleInputs::with_tracks(roads, track, speed, positions.clone(), x0)?;
                let t_end =
                    (x1 - x0 + positions.last().copied().unwrap_or(0.0)) / speed.mps() + 3.0;
                check_streamed_samples(
                    "simulate road (measured profile)",
                    t_end,
                    s.sample_rate_hz,
                    "use a shorter profile, raise --speed-kmh or lower --sample-rate-hz",
                )?;
                let caption = format!(
                    "{}: measured road {} at {:.0} km/h",
                    vehicle.name,
                    path.display(),
                    a.speed_kmh
                );
                let run = Streamed {
                    model: &model,
                    t_end,
                    settings: &s,
                    out: &a.common.out,
                    stem: "road",
                    caption: &caption,
                };
                return run.run(&inputs, Vec::new());
            }
            let spec = RandomRoadSpec {
                class: a.class,
                band: a.band_cycles_per_m.0,
                length: a.distance_m,
                seed: a.seed,
            };
            let coherence = crate::args::CoherenceArg::resolve(a.coherence.as_ref(), &vehicle)?;
            let (inputs, t_end) = road_inputs(&model, &spec, a.speed_kmh, coherence.as_ref())?;
            check_streamed_samples(
                "simulate road",
                t_end,
                s.sample_rate_hz,
                crate::design::SIMULATE_HINT,
            )?;
            let tracks = if model.n_tracks() == 2 {
                let c = coherence
                    .clone()
                    .unwrap_or_else(|| hps_study::default_coherence(&vehicle));
                format!(", two tracks of coherence {}", c.describe())
            } else {
                String::new()
            };
            let caption = format!(
                "{}: ISO 8608 class {} ({}-{} cycles/m, seed {}) at {:.0} km/h{tracks}",
                vehicle.name,
                spec.class.letter(),
                spec.band.n_min(),
                spec.band.n_max(),
                a.seed,
                a.speed_kmh
            );
            let run = Streamed {
                model: &model,
                t_end,
                settings: &s,
                out: &a.common.out,
                stem: "road",
                caption: &caption,
            };
            run.run(&inputs, Vec::new())
        }
    }
}

fn positions_last(model: &Model) -> f64 {
    model.axles.iter().map(|a| a.x).fold(0.0, f64::max)
}

/// The CSV columns of a run's histories, each carrying its unit.
pub fn history_headers(model: &Model) -> Vec<String> {
    let mut headers = vec!["time_s".to_string()];
    for a in &model.axles {
        headers.push(format!("z_r_{}_m", a.name));
        headers.push(format!("F_t_{}_n", a.name));
    }
    for up in &model.units {
        for (name, unit) in [
            ("F_s", "n"),
            ("delta", "m"),
            ("P3_abs", "pa"),
            ("P1", "pa"),
            ("q_v", "m3_per_s"),
        ] {
            headers.push(format!("{name}_{}_{unit}", up.name));
        }
    }
    for cd in &model.conductors {
        headers.push(format!("q_c_{}_m3_per_s", cd.name));
        headers.push(format!("Re_{}", cd.name));
    }
    headers
}

/// Appends one sample's values in the order of [`history_headers`].
fn push_history_row(row: &mut Vec<f64>, s: &Sample<'_>) {
    let ws = s.internals;
    row.push(s.time);
    for (a, z) in s.road_height.iter().enumerate() {
        row.push(*z);
        row.push(ws.tyre_force[a]);
    }
    for u in 0..ws.stroke.len() {
        row.extend([
            ws.strut_force[u],
            ws.stroke[u],
            ws.p3_abs[u],
            ws.p1[u],
            ws.valve_flow[u],
        ]);
    }
    for (c, q) in ws.conductor_flow.iter().enumerate() {
        row.push(*q);
        row.push(s.reynolds[c]);
    }
}

/// Formats rows of `ncols` values as CSV lines ([`hps_report::push_csv_number`]).
fn push_csv_rows(out: &mut String, values: &[f64], ncols: usize) {
    for row in values.chunks(ncols) {
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            hps_report::push_csv_number(out, *v);
        }
        out.push('\n');
    }
}

/// Rows per batch handed to the CSV writer thread.
const ROWS_PER_BATCH: usize = 512;

/// Where [`HistorySink`] puts the CSV.
enum CsvOut {
    /// Kept as text (the report's short bump runs).
    Memory(String),
    /// Sent in batches to a writer thread that streams them to a staged file.
    Stream {
        tx: Option<SyncSender<Vec<f64>>>,
        batch: Vec<f64>,
        writer: Option<JoinHandle<Result<StagedFile>>>,
    },
}

/// A run's outputs, built while it runs: the CSV of every history
/// ([`history_headers`]) and the tyre-force figure's series, min/max
/// decimated per pixel column ([`MinMaxDecimator`]; a history of at most
/// `2 × TIME_FIGURE_COLUMNS` samples is drawn whole).
pub struct HistorySink<'a> {
    model: &'a Model,
    ncols: usize,
    row: Vec<f64>,
    csv: CsvOut,
    tyre_kn: Vec<MinMaxDecimator>,
}

impl<'a> HistorySink<'a> {
    fn new(model: &'a Model, t_end: f64, settings: &SimSettings, csv: CsvOut) -> Self {
        let n = sample_count(t_end, settings.sample_rate_hz);
        let ncols = history_headers(model).len();
        HistorySink {
            model,
            ncols,
            row: Vec::with_capacity(ncols),
            csv,
            tyre_kn: (0..model.axles.len())
                .map(|_| MinMaxDecimator::new(0.0, t_end, TIME_FIGURE_COLUMNS, n))
                .collect(),
        }
    }

    /// Keeps the CSV in memory.
    pub fn in_memory(model: &'a Model, t_end: f64, settings: &SimSettings) -> Self {
        let mut text = history_headers(model).join(",");
        text.push('\n');
        Self::new(model, t_end, settings, CsvOut::Memory(text))
    }

    /// Streams the CSV to `file` from a writer thread.
    fn streaming(
        model: &'a Model,
        t_end: f64,
        settings: &SimSettings,
        mut file: StagedFile,
    ) -> Self {
        let ncols = history_headers(model).len();
        let mut header = history_headers(model).join(",");
        header.push('\n');
        let (tx, rx) = sync_channel::<Vec<f64>>(8);
        let writer = std::thread::spawn(move || -> Result<StagedFile> {
            file.write_all(header.as_bytes())?;
            let mut text = String::new();
            for batch in rx {
                text.clear();
                push_csv_rows(&mut text, &batch, ncols);
                file.write_all(text.as_bytes())?;
            }
            Ok(file)
        });
        Self::new(
            model,
            t_end,
            settings,
            CsvOut::Stream {
                tx: Some(tx),
                batch: Vec::with_capacity(ROWS_PER_BATCH * ncols),
                writer: Some(writer),
            },
        )
    }

    /// The CSV text (in-memory sinks only).
    pub fn csv_text(&self) -> Option<&str> {
        match &self.csv {
            CsvOut::Memory(t) => Some(t),
            CsvOut::Stream { .. } => None,
        }
    }

    /// Sends what is left and waits for the writer: the staged CSV, or why
    /// it could not be written (streaming sinks only).
    fn finish_stream(&mut self) -> Result<StagedFile> {
        let CsvOut::Stream { tx, batch, writer } = &mut self.csv else {
            bail!("the CSV is not streamed");
        };
        if let Some(tx) = tx.take() {
            if !batch.is_empty() {
                // A send fails only if the writer stopped; join tells why.
                let _ = tx.send(std::mem::take(batch));
            }
        }
        let writer = writer
            .take()
            .ok_or_else(|| anyhow!("the CSV writer is gone"))?;
        writer
            .join()
            .map_err(|_| anyhow!("the CSV writer thread panicked"))?
    }

    /// The Figs. 4–7 style tyre-force figure (decimated series).
    pub fn figure(&mut self, caption: &str, markers: Vec<Marker>) -> TimeFigure {
        let series: Vec<(Vec<f64>, Vec<f64>)> = std::mem::take(&mut self.tyre_kn)
            .into_iter()
            .map(MinMaxDecimator::finish)
            .collect();
        tyre_force_figure(self.model, series, caption, markers)
    }
}

impl SampleSink for HistorySink<'_> {
    fn sample(&mut self, s: &Sample<'_>) -> Result<(), SinkError> {
        for (a, d) in self.tyre_kn.iter_mut().enumerate() {
            d.push(s.time, s.internals.tyre_force[a] * 1e-3);
        }
        self.row.clear();
        push_history_row(&mut self.row, s);
        match &mut self.csv {
            CsvOut::Memory(text) => push_csv_rows(text, &self.row, self.ncols),
            CsvOut::Stream { tx, batch, .. } => {
                batch.extend_from_slice(&self.row);
                if batch.len() >= ROWS_PER_BATCH * self.ncols {
                    let full =
                        std::mem::replace(batch, Vec::with_capacity(ROWS_PER_BATCH * self.ncols));
                    let sent = tx.as_ref().is_some_and(|tx| tx.send(full).is_ok());
                    if !sent {
                        return Err("the CSV could not be written".into());
                    }
                }
            }
        }
        Ok(())
    }
}

/// The Figs. 4–7 style tyre-force figure from per-axle `(t [s], F [kN])`
/// series: the front axle, then the others.
pub fn tyre_force_figure(
    model: &Model,
    series: Vec<(Vec<f64>, Vec<f64>)>,
    caption: &str,
    markers: Vec<Marker>,
) -> TimeFigure {
    let mut series: Vec<Option<Series>> = series
        .into_iter()
        .enumerate()
        .map(|(i, (t, f))| Some(Series::new(format!("{} axle", model.axles[i].name), t, f)))
        .collect();
    let mut take = |i: usize| series[i].take().expect("each axle once");
    let rest: Vec<usize> = (1..model.axles.len()).collect();
    TimeFigure {
        caption: caption.to_string(),
        x_label: "Time [s]".into(),
        y_label: "Tyre force [kN]".into(),
        panels: vec![
            TimePanel {
                title: format!("Axle {}", model.axles[0].name),
                series: vec![take(0)],
            },
            TimePanel {
                title: format!(
                    "Axles {}",
                    rest.iter()
                        .map(|&i| model.axles[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                series: rest.iter().map(|&i| take(i)).collect(),
            },
        ],
        markers,
    }
}

/// Summary lines: peaks, Reynolds, pressures, warnings.
pub fn summary_text(model: &Model, r: &RunReport, s: &SimSettings) -> Result<String> {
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
    for w in r.warnings(model, s) {
        out += &format!("warning: {w}\n");
    }
    Ok(out)
}

/// One streamed run of `simulate` and where its files go.
struct Streamed<'a> {
    model: &'a Model,
    t_end: f64,
    settings: &'a SimSettings,
    out: &'a std::path::Path,
    stem: &'a str,
    caption: &'a str,
}

impl Streamed<'_> {
    /// Runs with the CSV streamed to a staged `STEM.csv`, then commits the
    /// CSV and the SVG as one set and prints the summary. A run that stopped
    /// early keeps its history only as `STEM.partial.csv` (never under the
    /// complete names) and is an error; so is a CSV that could not be
    /// written (nothing appears).
    fn run<R: RoadProfile>(&self, inputs: &AxleInputs<R>, markers: Vec<Marker>) -> Result<()> {
        let (model, s, out, stem) = (self.model, self.settings, self.out, self.stem);
        let csv_path = out.join(format!("{stem}.csv"));
        let svg_path = out.join(format!("{stem}_tyre_forces.svg"));
        let partial_path = out.join(format!("{stem}.partial.csv"));
        // Refuse a target of the wrong kind before a long run, not after it.
        for p in [&svg_path, &partial_path] {
            io::check_file_target(p).context("nothing was run")?;
        }
        let staged = StagedFile::create(&csv_path).with_context(|| {
            format!("--out {}: the run's files were not written", out.display())
        })?;
        let mut sink = HistorySink::streaming(model, self.t_end, s, staged);
        let run = run_with_progress(model, inputs, self.t_end, s, &mut sink);
        let staged = sink.finish_stream();
        let (r, staged) = match (run, staged) {
            (Ok(r), Ok(f)) => (r, f),
            (_, Err(e)) => {
                return Err(e.context(format!(
                    "the history could not be written to {}; nothing was written",
                    csv_path.display()
                )))
            }
            (Err(e), Ok(_)) => return Err(e),
        };
        if let Some(t) = r.status.stopped_at() {
            let partial = partial_path;
            let mut set = io::OutputSet::files();
            set.add_staged(&partial, staged)?;
            let kept = match set.commit() {
                Ok(()) => format!(
                    "the history up to t = {t:.3} s is in {} ({} and {} were not written)",
                    partial.display(),
                    csv_path.display(),
                    svg_path.display()
                ),
                Err(e) => format!("the partial history could not be written either: {e:#}"),
            };
            // No peak table: its numbers would be those of a partial history.
            outln!("{}", self.caption);
            for w in r.warnings(model, s) {
                outln!("warning: {w}");
            }
            bail!(
                "the simulation failed: it stopped at t = {t:.3} s of {:.3} s ({}); {kept}",
                self.t_end,
                r.status
            );
        }
        let text = summary_text(model, &r, s)?;
        let svg = hps_report::time_series_svg(&sink.figure(self.caption, markers))?;
        let mut set = io::OutputSet::files();
        set.add_staged(&csv_path, staged)?;
        set.add(&svg_path, svg)?;
        set.commit().with_context(|| {
            format!("--out {}: the run's files were not written", out.display())
        })?;
        outln!("{}", self.caption);
        crate::out::print(&text);
        outln!("wrote {} and {}", csv_path.display(), svg_path.display());
        // An earlier failed run's partial history of the same name is
        // superseded by this complete one: remove it, so the folder does not
        // hold two histories that disagree (a link or anything but a regular
        // file is left alone).
        let stale = std::fs::symlink_metadata(&partial_path).is_ok_and(|m| m.is_file());
        if stale {
            match std::fs::remove_file(&partial_path) {
                Ok(()) => outln!(
                    "removed {}, an earlier run's partial history",
                    partial_path.display()
                ),
                Err(e) => outln!(
                    "warning: {} is an earlier run's partial history and could not be removed: {e}",
                    partial_path.display()
                ),
            }
        }
        Ok(())
    }
}
