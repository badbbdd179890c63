//! `hps optimise`: conductor sizing on clarabel (sequential convex
//! programming): a weighted compromise, the Pareto front of static against
//! dynamic load sharing, and the semi-active valve schedule.

use std::path::PathBuf;

use anyhow::{Context, Result};
use hps_model::Vehicle;
use hps_report::{Axis, Cell, Highlight, Mark, Series, Table, XyFigure, XySeries};
use hps_study::{DynamicMeasure, Schedule, Sizing, SizingFront, SizingMeasures, SizingSettings};
use serde::Serialize;

use hps_road::{Band, RoadClass};

use crate::args::{BandArg, BoundsMm, SpeedsKmh};
use crate::design::{lim, ranged};
use crate::io;
use crate::out::outln;

#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    /// Weight on the static measure, 0…1 (the rest on the dynamic one).
    #[arg(long, conflicts_with = "pareto", value_parser = ranged(lim::WEIGHT))]
    pub weight: Option<f64>,
    /// Compute the Pareto front with this many points instead.
    #[arg(long, value_parser = ranged(lim::PARETO))]
    pub pareto: Option<usize>,
    /// Also compute the semi-active schedule (diameter per speed).
    #[arg(long)]
    pub schedule: bool,
    /// Speeds of the dynamic measure, km/h.
    #[arg(long, default_value = "60,70,80,90", value_name = "LIST")]
    pub speeds_kmh: SpeedsKmh,
    /// ISO 8608 class of the road.
    #[arg(long, default_value = "A")]
    pub class: RoadClass,
    /// Spatial band n_min,n_max, cycles/m.
    #[arg(long = "band", default_value = "0.01,0.5", value_name = "NMIN,NMAX")]
    pub band_cycles_per_m: BandArg,
    /// Conductor diameter bounds lo,hi, mm.
    #[arg(long, default_value = "5,40", value_name = "LO,HI")]
    pub bounds_mm: BoundsMm,
    /// Coherence of the two tracks of a full-layout vehicle: `isotropic` (the
    /// default, with the vehicle's track spacing), `one` or a CSV table.
    #[arg(long, value_name = "isotropic|one|FILE")]
    pub coherence: Option<crate::args::CoherenceArg>,
    /// Minimise the worst DLSC over the speeds (minimax) instead of the mean.
    #[arg(long)]
    pub worst: bool,
    /// Drop the constraint Re <= 2300 on the bump (a validity limit of the
    /// laminar law only: it is never applied with all-regime friction).
    #[arg(long)]
    pub no_reynolds_limit: bool,
    #[command(flatten)]
    pub law: crate::design::ConductorLawArgs,
    /// Output folder for the SVG and CSV.
    #[arg(long, default_value = "out/optimise")]
    pub out: PathBuf,
    /// Print the results as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Settings from the flags.
pub fn settings(
    class: RoadClass,
    band: Band,
    speeds_kmh: &[f64],
    bounds_mm: [f64; 2],
    worst: bool,
    reynolds: bool,
    coherence: Option<hps_road::Coherence>,
) -> SizingSettings {
    let [lo, hi] = bounds_mm;
    let mut s = SizingSettings {
        road_class: class,
        coherence,
        band,
        speeds_kmh: speeds_kmh.to_vec(),
        dynamic_measure: if worst {
            DynamicMeasure::Worst
        } else {
            DynamicMeasure::Mean
        },
        ..SizingSettings::default()
    };
    s.variables.diameter_m = [lo * 1e-3, hi * 1e-3];
    if !reynolds {
        s.max_reynolds = None;
    }
    s
}

/// The groups the sizing measures, named for texts and labels, when there
/// are several (`front (F1, F2) and tridem (R1, R2, R3)`); `None` for one
/// group, which the texts call the tandem as the paper does.
pub fn several_groups(v: &Vehicle) -> Option<String> {
    let names: Vec<String> = hps_study::sized_groups(v)
        .into_iter()
        .map(|g| {
            let g = &v.groups[g];
            format!("{} ({})", g.name, g.axles.join(", "))
        })
        .collect();
    match names.as_slice() {
        [] | [_] => None,
        [init @ .., last] => Some(format!("{} and {last}", init.join(", "))),
    }
}

/// The vehicle's first axle group, named for texts (`group front (F1,
/// F2)`), when it has several groups (`None`: the texts say tandem, as the
/// paper does). Table 3, the kerb statics and Fig. 3 use that group.
pub fn first_of_several_groups(v: &Vehicle) -> Option<String> {
    (v.groups.len() > 1).then(|| {
        let g = &v.groups[0];
        format!("group {} ({})", g.name, g.axles.join(", "))
    })
}

/// The columns of a table of designs with several sized groups: each
/// group's static and dynamic measure, named by group (none with one group).
pub fn group_columns(m: Option<&SizingMeasures>) -> Vec<String> {
    m.map(|m| &m.groups)
        .into_iter()
        .flatten()
        .flat_map(|g| {
            [
                format!("static_{}_percent", g.name),
                format!("dynamic_{}_percent", g.name),
            ]
        })
        .collect()
}

/// The cells of [`group_columns`] for one design.
pub fn group_cells(m: &SizingMeasures, n: usize) -> Vec<Cell> {
    let mut cells: Vec<Cell> = m
        .groups
        .iter()
        .flat_map(|g| {
            [
                Cell::Num(g.static_measure * 100.0),
                Cell::Num(g.dynamic_percent),
            ]
        })
        .collect();
    cells.resize(n, Cell::Num(f64::NAN));
    cells
}

fn label_of(m: &SizingMeasures) -> String {
    match m.diameter_m {
        Some(d) => format!("d = {:.2} mm", d * 1e3),
        None => "unconnected".into(),
    }
}

/// The front with the paper's designs on the same axes.
pub fn front_figure(f: &SizingFront, v: &Vehicle) -> XyFigure {
    let x: Vec<f64> = f
        .points
        .iter()
        .map(|p| p.measures.static_measure * 100.0)
        .collect();
    let y: Vec<f64> = f
        .points
        .iter()
        .map(|p| p.measures.dynamic_percent)
        .collect();
    let mut highlights: Vec<Highlight> = f
        .paper_designs
        .iter()
        .filter(|m| m.static_measure.is_finite() && m.dynamic_percent.is_finite())
        .map(|m| Highlight {
            label: format!("paper: {}", m.label),
            x: m.static_measure * 100.0,
            y: m.dynamic_percent,
        })
        .collect();
    if let Some(k) = &f.knee {
        let p = &f.points[k.position];
        highlights.push(Highlight {
            label: format!("knee, {}", label_of(&p.measures)),
            x: p.measures.static_measure * 100.0,
            y: p.measures.dynamic_percent,
        });
    }
    let grid_x: Vec<f64> = f
        .grid
        .iter()
        .filter(|m| m.static_measure.is_finite())
        .map(|m| m.static_measure * 100.0)
        .collect();
    let grid_y: Vec<f64> = f
        .grid
        .iter()
        .filter(|m| m.static_measure.is_finite())
        .map(|m| m.dynamic_percent)
        .collect();
    XyFigure {
        caption: "Static against dynamic load sharing over the conductor diameter".into(),
        x: Axis::linear(match several_groups(v) {
            None => "Static measure: tandem bump peak imbalance [%]".to_string(),
            Some(_) => format!(
                "Static measure: largest bump peak imbalance of the groups {} [%]",
                group_names(v)
            ),
        }),
        y: Axis::linear(match several_groups(v) {
            None => "Dynamic measure: tandem DLSC [%]".to_string(),
            Some(_) => format!(
                "Dynamic measure: DLSC over the groups {} [%]",
                group_names(v)
            ),
        }),
        series: vec![
            XySeries {
                series: Series::new("Pareto front (Re <= 2300 on the bump)", x, y),
                // Points, not a line: the Reynolds limit leaves a gap in d.
                mark: Mark::Points,
            },
            XySeries {
                series: Series::new("diameter grid (all, feasible or not)", grid_x, grid_y),
                mark: Mark::Points,
            },
        ],
        highlights,
    }
}

/// The front as a table; with several sized groups each group's measures
/// follow in columns named by group.
pub fn front_table(f: &SizingFront) -> Result<Table> {
    let groups = group_columns(f.points.first().map(|p| &p.measures));
    let mut header: Vec<String> = [
        "diameter_mm",
        "static_imbalance_percent",
        "dynamic_dlsc_percent",
        "knee",
        "status",
    ]
    .map(String::from)
    .to_vec();
    header.extend(groups.iter().cloned());
    let mut t = Table::new(header)?;
    for (i, p) in f.points.iter().enumerate() {
        let mut row = vec![
            Cell::Num(p.measures.diameter_m.map_or(f64::NAN, |d| d * 1e3)),
            Cell::Num(p.measures.static_measure * 100.0),
            Cell::Num(p.measures.dynamic_percent),
            Cell::Text(if f.knee.as_ref().is_some_and(|k| k.position == i) {
                "knee".into()
            } else {
                String::new()
            }),
            Cell::Text(format!("{:?}", p.status)),
        ];
        row.extend(group_cells(&p.measures, groups.len()));
        t.push_row(row)?;
    }
    Ok(t)
}

/// The sized groups' names, `front, tridem`.
fn group_names(v: &Vehicle) -> String {
    hps_study::sized_groups(v)
        .into_iter()
        .map(|g| v.groups[g].name.clone())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The static and dynamic measures' description for texts.
pub fn measures_text(v: &Vehicle, worst: bool) -> (String, String) {
    let how = if worst { "worst" } else { "mean" };
    match several_groups(v) {
        None => (
            "tandem peak imbalance over the 5 km/h bump".into(),
            format!("{how} spectral tandem DLSC"),
        ),
        Some(groups) => (
            format!("largest peak imbalance over the 5 km/h bump of the groups {groups}"),
            format!(
                "{how} over the groups {} and the speeds of the spectral DLSC",
                group_names(v)
            ),
        ),
    }
}

pub fn schedule_table(s: &Schedule) -> Result<Table> {
    let mut t = Table::new([
        "class",
        "speed_kmh",
        "scheduled_diameter_mm",
        "dlsc_percent",
        "best_fixed_dlsc_percent",
        "gain_percent_points",
    ])?;
    for r in &s.rows {
        t.push_row(vec![
            Cell::Text(r.class.clone()),
            Cell::Num(r.speed_kmh),
            Cell::Num(r.diameter_m * 1e3),
            Cell::Num(r.dlsc_percent),
            Cell::Num(r.best_fixed_dlsc_percent),
            Cell::Num(r.gain_percent_points),
        ])?;
    }
    Ok(t)
}

/// What `optimise --json` writes: the results of the drivers asked for.
#[derive(Serialize)]
pub struct Output {
    pub tool: String,
    pub weighted: Option<hps_study::WeightedOptimum>,
    pub front: Option<SizingFront>,
    pub schedule: Option<Schedule>,
}

/// The drivers `optimise` runs: the weighted optimum at `weight` (if any),
/// the Pareto front of `pareto` points (if any) and the semi-active
/// schedule (if `schedule`), on one sizing so that they share the
/// evaluations of the start grid.
#[derive(Clone, Copy, Debug)]
pub struct Drivers {
    pub weight: Option<f64>,
    pub pareto: Option<usize>,
    pub schedule: bool,
}

impl Drivers {
    /// The drivers of the flags: `--weight` (0.5 when neither it nor
    /// `--pareto` is given), `--pareto`, `--schedule`.
    pub fn from_flags(weight: Option<f64>, pareto: Option<usize>, schedule: bool) -> Self {
        let weight = match (weight, pareto) {
            (Some(w), _) => Some(w),
            (None, None) => Some(0.5),
            _ => None,
        };
        Drivers {
            weight,
            pareto,
            schedule,
        }
    }

    /// SCP solves the drivers take under `s` (the progress bar's length).
    pub fn solves(&self, s: &SizingSettings) -> usize {
        usize::from(self.weight.is_some()) * s.starts
            + self
                .pareto
                .map_or(0, |n| 2 * s.starts + n.saturating_sub(2))
            + usize::from(self.schedule) * (s.starts + s.speeds_kmh.len())
    }
}

/// Whether the vehicle's conductors all use the laminar law (the Reynolds
/// limit applies only then).
pub fn laminar(vehicle: &Vehicle) -> bool {
    vehicle
        .conductors
        .iter()
        .all(|c| c.friction == hps_model::ConductorFriction::Laminar)
}

/// Runs `drivers` on the sizing of `vehicle` under `s`, reporting progress
/// to `on_progress`: what `optimise --json` writes (the CLI and the Python
/// package both call this).
pub fn compute(
    vehicle: &Vehicle,
    s: &SizingSettings,
    drivers: Drivers,
    on_progress: &(dyn Fn(hps_study::SizingProgress) + Sync),
) -> Result<Output> {
    let sizing = Sizing::new(vehicle, s)?.with_progress(on_progress);
    let weighted = drivers
        .weight
        .map(|w| sizing.optimise_weighted(w))
        .transpose()?;
    let front = drivers.pareto.map(|n| sizing.pareto(n)).transpose()?;
    let schedule = drivers
        .schedule
        .then(|| sizing.semi_active_schedule())
        .transpose()?;
    Ok(Output {
        tool: format!("hps {}", env!("CARGO_PKG_VERSION")),
        weighted,
        front,
        schedule,
    })
}

pub fn run(a: Args) -> Result<()> {
    let vehicle = a.law.apply(&io::read_vehicle(&a.vehicle)?);
    let s = settings(
        a.class,
        a.band_cycles_per_m.0,
        &a.speeds_kmh.0,
        a.bounds_mm.0,
        a.worst,
        !a.no_reynolds_limit && laminar(&vehicle),
        crate::args::CoherenceArg::resolve(a.coherence.as_ref(), &vehicle)?,
    );
    let drivers = Drivers::from_flags(a.weight, a.pareto, a.schedule);
    // Progress on stderr when it is a terminal.
    let bar = crate::progress::Bar::new(drivers.solves(&s), 1);
    bar.stage("sizing");
    let on_progress = |p: hps_study::SizingProgress| bar.sizing(0, p);
    let computed = compute(&vehicle, &s, drivers, &on_progress);
    bar.finish();
    let o = computed?;
    let (weighted, front, schedule) = (&o.weighted, &o.front, &o.schedule);
    let mut files = io::OutputSet::files();
    if let Some(f) = &front {
        files.add(
            a.out.join("pareto.svg"),
            hps_report::xy_svg(&front_figure(f, &vehicle))?,
        )?;
        files.add(a.out.join("pareto.csv"), hps_report::csv(&front_table(f)?))?;
    }
    if let Some(sc) = &schedule {
        files.add(
            a.out.join("schedule.csv"),
            hps_report::csv(&schedule_table(sc)?),
        )?;
    }
    if !files.is_empty() {
        files.commit().with_context(|| {
            format!(
                "--out {}: the sizing files were not written",
                a.out.display()
            )
        })?;
    }
    if a.json {
        crate::out::print(&crate::io::json_text(&o)?);
        return Ok(());
    }
    let (static_text, dynamic_text) = measures_text(&vehicle, a.worst);
    outln!(
        "Conductor sizing: static = {static_text}; dynamic = {dynamic_text} at {:?} km/h on ISO 8608 class {} ({}-{} cycles/m{}), stochastic valve linearisation at each speed{}",
        s.speeds_kmh,
        s.road_class.letter(),
        s.band.n_min(),
        s.band.n_max(),
        vehicle
            .road_track_spacing_m()
            .map(|_| format!(
                "; two tracks, coherence {}",
                s.coherence
                    .clone()
                    .unwrap_or_else(|| hps_study::default_coherence(&vehicle))
                    .describe()
            ))
            .unwrap_or_default(),
        if s.max_reynolds.is_some() { "; constraint: conductor Re <= 2300 on the bump" } else { "" }
    );
    if let Some(w) = &weighted {
        outln!(
            "weight {}: chosen {} ; static imbalance {:.3} %, DLSC {:.3} % ; solver status {:?} after {} iterations, {} evaluations",
            w.weight,
            label_of(&w.measures),
            w.measures.static_measure * 100.0,
            w.measures.dynamic_percent,
            w.status,
            w.iterations,
            w.evaluations
        );
        for c in &w.measures.constraints {
            outln!("  constraint {}: {:.4} (<= 0 is met)", c.name, c.value);
        }
    }
    if let Some(f) = &front {
        outln!(
            "Pareto front ({} points kept, {} dropped):",
            f.points.len(),
            f.dropped.len()
        );
        crate::out::print(&hps_report::aligned_text(&front_table(f)?, 4));
        for m in &f.paper_designs {
            outln!(
                "  paper design {}: static {:.3} %, DLSC {:.3} %, constraints met: {}",
                m.label,
                m.static_measure * 100.0,
                m.dynamic_percent,
                m.max_violation <= 1e-6
            );
        }
    }
    if let Some(sc) = &schedule {
        outln!(
            "Semi-active schedule: fully open ({:.1} mm) on the bump; best fixed diameter {:.2} mm (mean DLSC {:.3} %), schedule mean DLSC {:.3} %",
            sc.bump_diameter_m * 1e3,
            sc.best_fixed_diameter_m * 1e3,
            sc.best_fixed_mean_dlsc_percent,
            sc.mean_dlsc_percent
        );
        crate::out::print(&hps_report::aligned_text(&schedule_table(sc)?, 4));
    }
    if front.is_some() || schedule.is_some() {
        outln!("wrote results to {}", a.out.display());
    }
    Ok(())
}
