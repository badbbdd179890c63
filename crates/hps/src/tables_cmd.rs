//! `hps table2` and `hps table3`: the paper's Tables 2 and 3 recomputed,
//! beside the paper's values, as aligned text, CSV and JSON.

use std::path::PathBuf;

use anyhow::{Context, Result};
use hps_report::{Cell, Table};
use hps_study::{table2, table3, BumpSettings, Table2, Table3, Table3Settings};

use hps_road::{Band, RoadClass};

use crate::args::{BandArg, Designs, SpeedsKmh};
use crate::design::{check_samples, in_range, lim, ranged, ConductorLawArgs};
use crate::io;
use crate::out::outln;

/// The note every table carries about calibration (MODEL.md §5).
pub const CALIBRATION_NOTE: &str =
    "The fixture uses the MODEL.md section 5 start values; it has not been \
calibrated to the paper, so the differences below are the model's, not a fit's.";

#[derive(clap::Args)]
pub struct Table2Args {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    /// Designs: `unconnected` and/or conductor diameters in mm.
    #[arg(long, default_value = "10,20,30,unconnected")]
    pub designs: Designs,
    #[command(flatten)]
    pub law: ConductorLawArgs,
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Also write the table as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct Table3Args {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    /// Designs: `unconnected` and/or conductor diameters in mm.
    #[arg(long, default_value = "10,20,30,unconnected")]
    pub designs: Designs,
    /// ISO 8608 road class A–E.
    #[arg(long, default_value = "A")]
    pub class: RoadClass,
    /// Spatial band n_min,n_max, cycles/m.
    #[arg(long = "band", default_value = "0.01,0.5", value_name = "NMIN,NMAX")]
    pub band_cycles_per_m: BandArg,
    /// Speeds, km/h.
    #[arg(long, default_value = "60,70,80,90", value_name = "LIST")]
    pub speeds_kmh: SpeedsKmh,
    /// Seed of the time-domain road (the same for every design and speed).
    #[arg(long, default_value_t = 2016)]
    pub seed: u64,
    /// Analysed road length D, m.
    #[arg(long, default_value_t = 1000.0, value_parser = ranged(lim::DISTANCE_M))]
    pub distance_m: f64,
    /// Spectral only: skip the nonlinear time-domain runs.
    #[arg(long)]
    pub spectral_only: bool,
    /// Coherence of the two tracks of a full-layout vehicle: `isotropic` (the
    /// default, with the vehicle's track spacing), `one` or a CSV table.
    #[arg(long, value_name = "isotropic|one|FILE")]
    pub coherence: Option<crate::args::CoherenceArg>,
    #[command(flatten)]
    pub law: ConductorLawArgs,
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Also write the table as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

fn base(vehicle: &std::path::Path, law: &ConductorLawArgs) -> Result<hps_model::Vehicle> {
    Ok(law.apply(&io::read_vehicle(vehicle)?))
}

fn rms(diffs: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = diffs.collect();
    (!v.is_empty()).then(|| (v.iter().map(|d| d * d).sum::<f64>() / v.len() as f64).sqrt())
}

/// Table 2 as a long table: one row per design and axle.
pub fn table2_table(t: &Table2) -> Result<Table> {
    let mut out = Table::new([
        "design",
        "axle",
        "peak_kn",
        "paper_kn",
        "difference_kn",
        "peak_time_s",
        "max_reynolds",
    ])?;
    for r in &t.rows {
        for a in &r.axles {
            out.push_row(vec![
                Cell::Text(r.design.clone()),
                Cell::Text(a.name.clone()),
                Cell::Num(a.peak_kn),
                a.paper_kn.map_or(Cell::Text("-".into()), Cell::Num),
                a.difference_kn.map_or(Cell::Text("-".into()), Cell::Num),
                Cell::Num(a.peak_time_s),
                r.max_reynolds.map_or(Cell::Text("-".into()), Cell::Num),
            ])?;
        }
    }
    Ok(out)
}

/// RMS of the differences from the paper, kN.
pub fn table2_rms(t: &Table2) -> Option<f64> {
    rms(t
        .rows
        .iter()
        .flat_map(|r| r.axles.iter().filter_map(|a| a.difference_kn)))
}

/// Table 3 as a long table: one row per design and speed.
pub fn table3_table(t: &Table3) -> Result<Table> {
    let mut out = Table::new([
        "design",
        "speed_kmh",
        "spectral_dlsc_percent",
        "time_domain_dlsc_percent",
        "paper_dlsc_percent",
        "spectral_minus_paper_percent",
        "max_reynolds",
    ])?;
    let opt = |v: Option<f64>| v.map_or(Cell::Text("-".into()), Cell::Num);
    for c in &t.cells {
        out.push_row(vec![
            Cell::Text(c.design.clone()),
            Cell::Num(c.speed_kmh),
            Cell::Num(c.spectral_dlsc_percent),
            opt(c.time_domain_dlsc_percent),
            opt(c.paper_dlsc_percent),
            opt(c.paper_dlsc_percent.map(|p| c.spectral_dlsc_percent - p)),
            opt(c.max_reynolds),
        ])?;
    }
    Ok(out)
}

/// RMS of spectral and of time-domain DLSC minus the paper's, percentage points.
pub fn table3_rms(t: &Table3) -> (Option<f64>, Option<f64>) {
    let spectral = rms(t
        .cells
        .iter()
        .filter_map(|c| c.paper_dlsc_percent.map(|p| c.spectral_dlsc_percent - p)));
    let time = rms(t
        .cells
        .iter()
        .filter_map(|c| Some(c.time_domain_dlsc_percent? - c.paper_dlsc_percent?)));
    (spectral, time)
}

fn write_extras(
    csv: &Option<PathBuf>,
    json: &Option<PathBuf>,
    table: &Table,
    value: &impl serde::Serialize,
) -> Result<()> {
    let mut set = io::OutputSet::files();
    if let Some(p) = csv {
        set.add(p, hps_report::csv(table))?;
    }
    if let Some(p) = json {
        set.add(p, io::json_text(value)?)
            .context("--csv and --json name the same file")?;
    }
    if !set.is_empty() {
        set.commit()
            .context("--csv/--json: the table files were not written")?;
    }
    Ok(())
}

pub fn run2(a: Table2Args) -> Result<()> {
    let vehicle = base(&a.vehicle, &a.law)?;
    let t = table2(&vehicle, &a.designs.0, &BumpSettings::default())?;
    let table = table2_table(&t)?;
    outln!(
        "Table 2: peak tyre forces over a {:.0} mm x {} m bump at {} km/h (paper's values beside)",
        t.bump_height_m * 1e3,
        t.bump_length_m,
        t.speed_kmh
    );
    crate::out::print(&hps_report::aligned_text(&table, 4));
    if let Some(r) = table2_rms(&t) {
        outln!("RMS difference from the paper: {r:.2} kN");
    }
    outln!("{CALIBRATION_NOTE}");
    for r in &t.rows {
        for w in &r.warnings {
            outln!("warning ({}): {w}", r.design);
        }
    }
    write_extras(&a.csv, &a.json, &table, &t)
}

/// Table 3's settings from the flags' values (checked: the distance's
/// range and the time-domain histories' length; `coherence` as
/// `args::CoherenceArg::resolve` gives it).
pub fn table3_settings(
    class: RoadClass,
    band: Band,
    speeds_kmh: &[f64],
    seed: u64,
    distance_m: f64,
    spectral_only: bool,
    coherence: Option<hps_road::Coherence>,
) -> Result<Table3Settings> {
    in_range("--distance-m", distance_m, lim::DISTANCE_M)?;
    if !spectral_only {
        // The slowest speed gives the longest history (sampled at 200 Hz).
        let v_min = speeds_kmh.iter().copied().fold(f64::INFINITY, f64::min) / 3.6;
        check_samples(
            "table3 time domain",
            distance_m / v_min,
            200.0,
            "shorten --distance-m or raise the lowest of --speeds-kmh; table3 samples its runs at 200 Hz",
        )?;
    }
    Ok(Table3Settings {
        class,
        band,
        speeds_kmh: speeds_kmh.to_vec(),
        time_domain: !spectral_only,
        seed,
        length_m: distance_m,
        coherence,
        ..Table3Settings::default()
    })
}

pub fn run3(a: Table3Args) -> Result<()> {
    let vehicle = base(&a.vehicle, &a.law)?;
    let settings = table3_settings(
        a.class,
        a.band_cycles_per_m.0,
        &a.speeds_kmh.0,
        a.seed,
        a.distance_m,
        a.spectral_only,
        crate::args::CoherenceArg::resolve(a.coherence.as_ref(), &vehicle)?,
    )?;
    let t = table3(&vehicle, &a.designs.0, &settings)?;
    let table = table3_table(&t)?;
    outln!(
        "Table 3: tandem DLSC on an ISO 8608 class {} road, {}-{} cycles/m, D = {} m, seed {} (spectral: stochastic valve linearisation at each speed)",
        t.road_class, t.band_cycles_per_m[0], t.band_cycles_per_m[1], t.length_m, t.seed
    );
    if let Some(c) = &t.coherence {
        outln!("two tracks (full vehicle), coherence {c}");
    }
    crate::out::print(&hps_report::aligned_text(&table, 4));
    let (s, td) = table3_rms(&t);
    if let Some(s) = s {
        outln!(
            "RMS difference from the paper: spectral {s:.2} percentage points{}",
            td.map(|t| format!(", time domain {t:.2}"))
                .unwrap_or_default()
        );
    }
    outln!("{CALIBRATION_NOTE}");
    outln!("note: the paper's road class and band are unknown (MODEL.md 5); DLSC changes several-fold with n_max");
    let mut seen = std::collections::BTreeSet::new();
    for c in &t.cells {
        for w in &c.warnings {
            if seen.insert(format!("{}{w}", c.design)) {
                outln!("warning ({}, {} km/h): {w}", c.design, c.speed_kmh);
            }
        }
    }
    write_extras(&a.csv, &a.json, &table, &t)
}
