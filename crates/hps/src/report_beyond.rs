//! The report section "the conductor beyond the paper's law" (MODEL.md
//! §3.5a): Fig. 3, Tables 2 and 3 and the sizing under the paper's law
//! (laminar, quasi-steady) and under the full law (all-regime friction with
//! minor losses, unsteady friction), and the validity map of the paper's law
//! over diameter × speed.

use anyhow::Result;
use hps_model::{ConductorDynamics, ConductorFriction, Model, Vehicle};
use hps_report::{Axis, Block, Cell, Highlight, Mark, Section, Series, Table, XyFigure, XySeries};
use hps_road::{AxleInputs, Band, RampIn, RandomRoad, RandomRoadSpec, RoadClass, Speed};
use hps_study::{
    table2, table3, BumpSettings, Design, SizingSettings, Table2, Table3, Table3Settings,
};
use rayon::prelude::*;
use serde::Serialize;

use crate::frf_cmd::{self, DesignFrf};
use crate::report_cmd::{sizing_outputs, Files, SizingOutputs};

/// Diameters (mm) and speeds (km/h) of the validity map.
const MAP_DIAMETERS_MM: [f64; 9] = [5.0, 7.5, 10.0, 12.5, 15.0, 20.0, 25.0, 30.0, 40.0];
const MAP_SPEEDS_KMH: [f64; 4] = [60.0, 70.0, 80.0, 90.0];

/// One cell of the validity map.
#[derive(Clone, Debug, Serialize)]
pub struct ValidityCell {
    pub diameter_mm: f64,
    pub speed_kmh: f64,
    /// Highest conductor Reynolds number on the class-A road (paper's law).
    pub max_reynolds: f64,
    /// Womersley number at the conductor flow's RMS frequency.
    pub womersley_flow: f64,
    /// Womersley number at the top of the road band, n_max V.
    pub womersley_band_top: f64,
}

/// What the section computed, for study.json.
#[derive(Serialize)]
pub struct BeyondJson {
    pub friction: &'static str,
    pub dynamics: &'static str,
    pub table2: Table2,
    pub table3: Table3,
    pub weighted: hps_study::WeightedOptimum,
    pub front: hps_study::SizingFront,
    pub schedule: hps_study::Schedule,
    pub validity_map: Vec<ValidityCell>,
}

/// The paper's truck with the full conductor law.
pub fn full_law(base: &Vehicle) -> Vehicle {
    base.with_conductor_law(
        Some(ConductorFriction::AllRegime),
        Some(ConductorDynamics::Unsteady),
    )
}

/// The sizing settings of the section: no Reynolds constraint (the full law
/// holds across the transition).
pub fn full_law_sizing_settings() -> SizingSettings {
    SizingSettings {
        max_reynolds: None,
        ..SizingSettings::default()
    }
}

/// The validity map of `base`'s own law: nonlinear runs on the class-A road
/// of MODEL.md §3.9 (seed 2016, 1000 m after a 3 s ramp-in and 3 s of
/// settling) for every diameter and speed; the whole run counts.
pub fn validity_map(base: &Vehicle) -> Result<Vec<ValidityCell>> {
    let band = Band::new(0.01, 0.5)?;
    let cases: Vec<(f64, f64)> = MAP_DIAMETERS_MM
        .iter()
        .flat_map(|&d| MAP_SPEEDS_KMH.iter().map(move |&v| (d, v)))
        .collect();
    cases
        .par_iter()
        .map(|&(d_mm, v_kmh)| -> Result<ValidityCell> {
            let v = base.with_conductor_diameter(d_mm * 1e-3)?;
            let m = Model::new(&v)?;
            let speed = Speed::from_kmh(v_kmh)?;
            let spec = RandomRoadSpec::new(RoadClass::A, band, 2016);
            let profile = RampIn::over_duration(RandomRoad::synthesize(&spec)?, 0.0, 3.0, speed)?;
            let positions: Vec<f64> = m.axles.iter().map(|a| a.x).collect();
            let last = positions.iter().copied().fold(0.0, f64::max);
            let t_end = 3.0 + last / speed.mps() + 3.0 + spec.length / speed.mps();
            let inputs = AxleInputs::new(profile, speed, positions, 0.0)?;
            let settings = hps_sim::SimSettings::default();
            let run = hps_sim::simulate(&m, &inputs, t_end, &settings, &mut |_| {})?;
            if !run.status.is_finished() {
                anyhow::bail!(
                    "validity map: the run at d = {d_mm} mm, {v_kmh} km/h failed: {:?}",
                    run.status
                );
            }
            let omega_top = 2.0 * std::f64::consts::PI * band.n_max() * v_kmh / 3.6;
            // Largest over the conductors of (value, when) or (frequency, α) pairs.
            let largest = |pairs: &[(f64, f64)], pick: fn(&(f64, f64)) -> f64| {
                pairs.iter().map(pick).fold(0.0, f64::max)
            };
            let summary = &run.summary;
            Ok(ValidityCell {
                diameter_mm: d_mm,
                speed_kmh: v_kmh,
                max_reynolds: largest(&summary.max_reynolds, |r| r.0),
                womersley_flow: largest(&summary.flow_frequency_womersley, |r| r.1),
                womersley_band_top: m.conductors[0].law.womersley(omega_top),
            })
        })
        .collect()
}

fn map_figure(
    cells: &[ValidityCell],
    caption: &str,
    y: Axis,
    pick: fn(&ValidityCell) -> f64,
    limit: (&str, f64),
) -> Result<XyFigure> {
    let mut series = MAP_SPEEDS_KMH
        .iter()
        .map(|&v| -> Result<XySeries> {
            let row: Vec<&ValidityCell> = cells.iter().filter(|c| c.speed_kmh == v).collect();
            Ok(XySeries {
                series: Series::new(
                    format!("{v:.0} km/h"),
                    row.iter().map(|c| c.diameter_mm).collect(),
                    row.iter().map(|c| pick(c)).collect(),
                ),
                mark: Mark::LineAndPoints,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let (lo, hi) = (
        MAP_DIAMETERS_MM[0],
        MAP_DIAMETERS_MM[MAP_DIAMETERS_MM.len() - 1],
    );
    series.push(XySeries {
        series: Series::new(limit.0, vec![lo, hi], vec![limit.1, limit.1]),
        mark: Mark::Line,
    });
    Ok(XyFigure {
        caption: caption.into(),
        x: Axis::linear("conductor diameter d [mm]"),
        y,
        series,
        highlights: Vec::<Highlight>::new(),
    })
}

/// Side-by-side Table 2: peak tyre force per design and axle under both laws.
fn table2_pair(paper: &Table2, full: &Table2) -> Result<Table> {
    let mut t = Table::new([
        "design",
        "axle",
        "peak_paper_law_kn",
        "peak_full_law_kn",
        "full_minus_paper_kn",
        "paper_kn",
        "max_reynolds_paper_law",
        "max_reynolds_full_law",
    ])?;
    for (a, b) in paper.rows.iter().zip(&full.rows) {
        for (x, y) in a.axles.iter().zip(&b.axles) {
            let opt = |v: Option<f64>| v.map_or(Cell::Text("-".into()), Cell::Num);
            t.push_row(vec![
                Cell::Text(a.design.clone()),
                Cell::Text(x.name.clone()),
                Cell::Num(x.peak_kn),
                Cell::Num(y.peak_kn),
                Cell::Num(y.peak_kn - x.peak_kn),
                opt(x.paper_kn),
                opt(a.max_reynolds),
                opt(b.max_reynolds),
            ])?;
        }
    }
    Ok(t)
}

/// Side-by-side Table 3: tandem DLSC per design and speed under both laws.
fn table3_pair(paper: &Table3, full: &Table3) -> Result<Table> {
    let mut t = Table::new([
        "design",
        "speed_kmh",
        "spectral_paper_law_percent",
        "spectral_full_law_percent",
        "time_domain_paper_law_percent",
        "time_domain_full_law_percent",
        "paper_percent",
    ])?;
    let opt = |v: Option<f64>| v.map_or(Cell::Text("-".into()), Cell::Num);
    for (a, b) in paper.cells.iter().zip(&full.cells) {
        t.push_row(vec![
            Cell::Text(a.design.clone()),
            Cell::Num(a.speed_kmh),
            Cell::Num(a.spectral_dlsc_percent),
            Cell::Num(b.spectral_dlsc_percent),
            opt(a.time_domain_dlsc_percent),
            opt(b.time_domain_dlsc_percent),
            opt(a.paper_dlsc_percent),
        ])?;
    }
    Ok(t)
}

/// Builds the section. `paper_frfs` are the main study's FRFs (paper's law)
/// of the three connected designs; `paper_t2`, `paper_t3` its tables;
/// `full_study` the sizing of [`full_law`] under [`full_law_sizing_settings`].
pub fn section(
    files: &mut Files,
    base: &Vehicle,
    paper_frfs: &[DesignFrf],
    paper_t2: &Table2,
    paper_t3: &Table3,
    spectral_only: bool,
    full_study: hps_study::SizingStudy,
) -> Result<(Section, BeyondJson)> {
    let full = full_law(base);
    let connected = [
        Design::ConductorDiameter(0.010),
        Design::ConductorDiameter(0.020),
        Design::ConductorDiameter(0.030),
    ];
    let designs = Design::paper();
    let full_frfs = crate::report_cmd::report_frfs(&full, &connected)?;
    // The main study's curves are the paper's law unless the user chose
    // another law for the whole report.
    let paper_law = base.conductors.iter().all(|c| {
        c.friction == ConductorFriction::Laminar
            && c.effective_dynamics() == ConductorDynamics::QuasiSteady
    });
    let main_law = if paper_law {
        "paper's law"
    } else {
        "the report's law"
    };
    let mut curves: Vec<DesignFrf> = Vec::new();
    for (a, b) in paper_frfs.iter().zip(full_frfs) {
        curves.push(DesignFrf {
            design: a.design,
            label: format!("{}, {main_law}", a.label),
            valve: a.valve.clone(),
            response: a.response.clone(),
        });
        curves.push(DesignFrf {
            design: b.design,
            label: format!("{}, all-regime + unsteady", b.label),
            valve: b.valve,
            response: b.response,
        });
    }
    // With several groups the texts name the first, whose panels and Table 3
    // these are.
    let first_group = crate::optimise_cmd::first_of_several_groups(base);
    // The panels of the first axle group (the tandem: G22, G23, G32, G33).
    let group: Vec<usize> = base
        .groups
        .first()
        .map(|g| {
            g.axles
                .iter()
                .filter_map(|a| base.axle_index(a))
                .map(|i| i + 1)
                .collect()
        })
        .unwrap_or_default();
    let pairs: Vec<(usize, usize)> = group
        .iter()
        .flat_map(|&i| group.iter().map(move |&j| (i, j)))
        .collect();
    let n = group.len().max(1);
    let fig = files.add(
        "frf/fig3_full_law.svg",
        hps_report::panel_svg(&frf_cmd::panel_figure(
            &curves,
            &pairs,
            n,
            n,
            "Fig. 3 under the paper's conductor law and the full law",
        ))?,
    );

    let t2 = table2(&full, &designs, &BumpSettings::default())?;
    let t3 = table3(
        &full,
        &designs,
        &Table3Settings {
            time_domain: !spectral_only,
            ..Table3Settings::default()
        },
    )?;
    let t2p = table2_pair(paper_t2, &t2)?;
    let t2p_csv = files.csv("tables/table2_conductor_laws.csv", &t2p);
    let t3p = table3_pair(paper_t3, &t3)?;
    let t3p_csv = files.csv("tables/table3_conductor_laws.csv", &t3p);

    // Sizing under the full law (computed beside the rest of the study).
    let SizingOutputs {
        weighted,
        front,
        schedule,
        front_svg,
        front_t,
        front_csv,
        sched_t,
        sched_csv,
    } = sizing_outputs(files, &full, full_study, "_full_law")?;

    let map = validity_map(base)?;
    let mut map_t = Table::new([
        "diameter_mm",
        "speed_kmh",
        "max_reynolds",
        "womersley_flow_rms",
        "womersley_band_top",
    ])?;
    for c in &map {
        map_t.push_row(vec![
            Cell::Num(c.diameter_mm),
            Cell::Num(c.speed_kmh),
            Cell::Num(c.max_reynolds),
            Cell::Num(c.womersley_flow),
            Cell::Num(c.womersley_band_top),
        ])?;
    }
    let map_csv = files.csv("tables/validity_map.csv", &map_t);
    let re_fig = files.add(
        "validity/reynolds.svg",
        hps_report::xy_svg(&map_figure(
            &map,
            "Max conductor Reynolds number, class-A road",
            Axis::log("max Re [-]"),
            |c| c.max_reynolds.max(1.0),
            ("laminar limit Re = 2300", 2300.0),
        )?)?,
    );
    let alpha_fig = files.add(
        "validity/womersley.svg",
        hps_report::xy_svg(&map_figure(
            &map,
            "Womersley number at the flow's RMS frequency",
            Axis::log("alpha [-]"),
            |c| c.womersley_flow.max(1e-3),
            ("quasi-steady limit alpha = 1", 1.0),
        )?)?,
    );
    let turbulent: Vec<String> = map
        .iter()
        .filter(|c| c.max_reynolds > 2300.0)
        .map(|c| format!("{} mm at {} km/h", c.diameter_mm, c.speed_kmh))
        .collect();
    let alpha_range = map
        .iter()
        .map(|c| c.womersley_band_top)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), a| {
            (lo.min(a), hi.max(a))
        });
    let words = format!(
        "Under the full law the equal-weight optimum is {:.2} mm (static {:.2} %, DLSC {:.2} %, {:?}), found with no Reynolds \
         constraint: the law holds across the transition, so the optimiser may use diameters the laminar law had to exclude. \
         Unsteady friction raises the line's resistance at wheel-hop frequency (1.19, 1.88, 2.59 R_c at 10 Hz for d = 10, 20, 30 mm) \
         and all-regime friction adds resistance wherever the flow is fast. {}",
        weighted.measures.diameter_m.unwrap_or(f64::NAN) * 1e3,
        weighted.measures.static_measure * 100.0,
        weighted.measures.dynamic_percent,
        weighted.status,
        dlsc_change(paper_t3, &t3, first_group.as_deref())
    );
    let section = Section {
        id: "conductor-law".into(),
        title: "(g2) The conductor beyond the paper's law".into(),
        blocks: vec![
            Block::Paragraph(format!(
                "The paper's conductor law is laminar (Hagen-Poiseuille) and quasi-steady. Where the trade-off is decided, neither holds: \
                 {} anti-phase hop near 10 Hz runs the line at Womersley numbers 4-12, and fast roads push the Reynolds number \
                 past 2300. The full law (MODEL.md 3.5a) uses Churchill's friction factor over all regimes with minor losses K = 1.5 and \
                 Womersley's frequency-dependent impedance: exact in the frequency domain (closed at a port of the linear model), fitted \
                 weighting-function states (4 terms, 0.16 % and 0.05 deg over alpha 0.1-50) in the time domain. With all-regime friction \
                 the unsteady terms stay laminar (an approximation).",
                if first_group.is_some() { "each group's" } else { "the tandem's" }
            )),
            Block::Figure { src: fig, caption: format!("{} at d = 10, 20, 30 mm: paper's law against all-regime + unsteady (stochastic valve and conductor linearisation at the reference road)", match &first_group {
                None => "Tandem FRFs".to_string(),
                Some(g) => format!("FRFs of {g}"),
            }) },
            Block::Table { table: t2p, caption: "Table 2 under both conductor laws, kN".into(), csv: t2p_csv, sig_digits: 4 },
            Block::Table { table: t3p, caption: "Table 3 under both conductor laws, %".into(), csv: t3p_csv, sig_digits: 4 },
            Block::Paragraph(words),
            Block::Figure { src: front_svg, caption: "Pareto front under the full law (no Reynolds constraint)".into() },
            Block::Table { table: front_t, caption: "The front under the full law".into(), csv: front_csv, sig_digits: 4 },
            Block::Table { table: sched_t, caption: format!(
                "Semi-active schedule under the full law; best fixed diameter {:.2} mm. Mean DLSC {:.2} % against {:.2} %.",
                schedule.best_fixed_diameter_m * 1e3, schedule.mean_dlsc_percent, schedule.best_fixed_mean_dlsc_percent
            ), csv: sched_csv, sig_digits: 4 },
            Block::Figure { src: re_fig, caption: "Validity of the laminar law: highest Reynolds number over diameter and speed".into() },
            Block::Figure { src: alpha_fig, caption: "Validity of the quasi-steady law: Womersley number at the flow's RMS frequency".into() },
            Block::Table { table: map_t, caption: format!(
                "Validity map of the paper's law (class-A road, 1000 m, seed 2016). The road band's top frequency gives alpha {:.1}-{:.1}. \
                 The laminar law is exceeded at: {}.",
                alpha_range.0, alpha_range.1,
                if turbulent.is_empty() { "none".to_string() } else { turbulent.join(", ") }
            ), csv: map_csv, sig_digits: 4 },
            Block::Note(format!(
                "What changes for a designer: with the paper's law the sizing must stay where that law is valid (Re <= 2300 on \
                 the bump), which splits the diameter range in two (section h); the full law removes that artificial limit and \
                 corrects the line's damping at wheel hop, so the equal-weight optimum moves to {:.1} mm and the predicted DLSC \
                 at the highest speed falls by a factor {:.1} at d = 20 mm and {:.1} at d = 30 mm. Use the full law for design; \
                 the paper's law only to reproduce the paper.",
                weighted.measures.diameter_m.unwrap_or(f64::NAN) * 1e3,
                top_speed_ratio(paper_t3, &t3, &Design::ConductorDiameter(0.020)),
                top_speed_ratio(paper_t3, &t3, &Design::ConductorDiameter(0.030)),
            )),
        ],
    };
    let json = BeyondJson {
        friction: ConductorFriction::AllRegime.name(),
        dynamics: ConductorDynamics::Unsteady.name(),
        table2: t2,
        table3: t3,
        weighted,
        front,
        schedule,
        validity_map: map,
    };
    Ok((section, json))
}

/// Spectral DLSC of `design` at the highest speed, paper's law over full law.
fn top_speed_ratio(paper: &Table3, full: &Table3, design: &Design) -> f64 {
    top_speed_dlsc(paper, design) / top_speed_dlsc(full, design)
}

/// Spectral DLSC of `design` at the highest speed of `t`, % (NaN if absent).
pub fn top_speed_dlsc(t: &Table3, design: &Design) -> f64 {
    t.cells
        .iter()
        .filter(|c| c.design_value.same(design))
        .max_by(|a, b| a.speed_kmh.total_cmp(&b.speed_kmh))
        .map_or(f64::NAN, |c| c.spectral_dlsc_percent)
}

/// A sentence on how the spectral DLSC at the highest speed moves from the
/// paper's law to the full law, design by design (computed, not asserted).
fn dlsc_change(paper: &Table3, full: &Table3, group: Option<&str>) -> String {
    let top = paper.cells.iter().map(|c| c.speed_kmh).fold(0.0, f64::max);
    let cells: Vec<String> = paper
        .cells
        .iter()
        .zip(&full.cells)
        .filter(|(a, _)| a.speed_kmh == top && a.design_value != Design::Unconnected)
        .map(|(a, b)| {
            format!(
                "{} {:.2} % -> {:.2} %",
                a.design, a.spectral_dlsc_percent, b.spectral_dlsc_percent
            )
        })
        .collect();
    let whose = group.map_or("tandem DLSC".to_string(), |g| format!("DLSC of {g}"));
    format!(
        "Spectral {whose} at {top:.0} km/h, paper's law -> full law: {}.",
        cells.join(", ")
    )
}
