//! `hps report` for a full-layout vehicle (MODEL.md §6): the truck with
//! both sides, its interconnection compared with an alternative one (the
//! `--compare` file) and with the unconnected truck, on roll and warp, on
//! a kerb under one wheel, over a full-width and a one-sided bump, and on
//! a two-track random road against a single track.
//!
//! Every number in the texts is read from the computed results; the answer
//! section compares them and says which interconnection does what.

use anyhow::{bail, Result};
use hps_linear::{linearise, modes, Mode, OutputSet};
use hps_model::{solve_statics, Model, StaticCase, Vehicle};
use hps_report::{Block, BodeCurve, BodeFigure, Cell, KeyFact, Page, Section, Table};
use hps_road::{Coherence, Speed};
use hps_study::{
    bump_peaks, spectral_load_sharing, time_domain_load_sharing, track_response, BumpSettings,
    Design, Dynamics, RandomRoadProtocol, RoadSpectrum, SpectralLoadSharing, Table2Row,
    ValveChoice,
};
use rayon::prelude::*;
use serde::Serialize;

use crate::args::ValveArg;
use crate::io;
use crate::report_cmd::{equilibrium_table, parameters_section, Files};

/// Speeds of the random-road comparison, km/h.
const SPEEDS_KMH: [f64; 4] = [60.0, 70.0, 80.0, 90.0];
/// Height of the kerb under one wheel, m.
const KERB_M: f64 = 0.05;
/// Seed of the time-domain check.
const SEED: u64 = 2016;

/// One interconnection studied.
struct Variant {
    label: String,
    vehicle: Vehicle,
}

/// Everything computed for one variant.
#[derive(Serialize)]
struct VariantResult {
    label: String,
    vehicle_name: String,
    valve_linearisation: String,
    #[serde(skip)]
    modes: Vec<Mode>,
    modes_table: Vec<ModeRow>,
    bump_full_width: Table2Row,
    bump_left_only: Table2Row,
    kerb: KerbResult,
    /// Spectral load sharing at each speed on the two-track road.
    two_track: Vec<SpectralLoadSharing>,
    /// The same on identical tracks (the paper's single track).
    single_track: Vec<SpectralLoadSharing>,
    /// The equal-weight conductor sizing of this interconnection (None:
    /// unconnected).
    sizing: Option<hps_study::WeightedOptimum>,
    /// Tyre force per track input at the reference speed, under the same
    /// valve linearisation as the modes.
    #[serde(skip)]
    tracks: hps_study::TrackResponse,
}

#[derive(Serialize)]
struct ModeRow {
    mode: String,
    natural_frequency_hz: f64,
    damping_ratio: f64,
}

#[derive(Serialize)]
struct KerbResult {
    station: String,
    height_m: f64,
    tyre_force_kn: Vec<f64>,
    /// LSC of each group's wheels, by group.
    group_lsc: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct FullStudyJson<'a> {
    tool: String,
    vehicle_file: String,
    compare_file: Option<String>,
    vehicle: &'a Vehicle,
    coherence: String,
    variants: &'a [VariantResult],
    time_domain_check: &'a hps_study::TimeDomainLoadSharing,
}

/// A short label of a vehicle's interconnection: its conductors' unit
/// pairs ("ML-RL + MR-RR"), or "unconnected".
fn interconnection(v: &Vehicle) -> String {
    if v.conductors.is_empty() {
        return "unconnected".into();
    }
    v.conductors
        .iter()
        .map(|c| format!("{}-{}", c.from, c.to))
        .collect::<Vec<_>>()
        .join(" + ")
}

/// True if a line joins a left unit to a right one (it passes oil between
/// the sides in roll).
fn joins_sides(v: &Vehicle) -> bool {
    let side = |unit: &str| v.units.iter().find(|u| u.name == unit).and_then(|u| u.side);
    v.conductors.iter().any(|c| side(&c.from) != side(&c.to))
}

/// `kerb_station`: the wheel station under the kerb.
fn analyse(v: &Variant, kerb_station: usize) -> Result<VariantResult> {
    let m = Model::new(&v.vehicle)?;
    let spec = ValveArg::Stochastic.resolve(&m)?;
    let lin = linearise(&m, &spec.valve, OutputSet::tyre_forces_only())?;
    let ms = modes(&m, &lin)?;
    let reference = RoadSpectrum::reference(&m.vehicle)?;
    let tracks = track_response(&m, &spec.valve, reference.speed, &track_grid()?)?;
    let design = Design::Unconnected; // a label only: the variant's own file
    let bump = |track| {
        let s = BumpSettings {
            track,
            ..BumpSettings::default()
        };
        bump_peaks(&m, &design, &s).map(|mut r| {
            r.design = v.label.clone();
            r
        })
    };
    let bump_full_width = bump(None)?;
    let bump_left_only = bump(Some(0))?;
    let sol = solve_statics(&m, &StaticCase::kerb(&m, kerb_station, KERB_M))?;
    let group_lsc = m
        .vehicle
        .groups
        .iter()
        .map(|g| sol.lsc(&m.group_stations(&g.axles)))
        .collect();
    let spectral = |coherence: &Coherence| -> Result<Vec<SpectralLoadSharing>> {
        SPEEDS_KMH
            .par_iter()
            .map(|&kmh| {
                let road = reference
                    .at_speed(Speed::from_kmh(kmh)?)
                    .with_coherence(coherence.clone());
                Ok(spectral_load_sharing(
                    &m,
                    &road,
                    &ValveChoice::default(),
                    &Default::default(),
                )?)
            })
            .collect()
    };
    let two_track = spectral(&reference.coherence)?;
    let single_track = spectral(&Coherence::One)?;
    let sizing = if v.vehicle.conductors.is_empty() {
        None
    } else {
        // The settings of `hps optimise` (Re <= 2300 only under the laminar law).
        let mut settings = hps_study::SizingSettings::default();
        if !crate::optimise_cmd::laminar(&v.vehicle) {
            settings.max_reynolds = None;
        }
        let w = hps_study::optimise_weighted(&v.vehicle, &settings, 0.5)?;
        if w.status != hps_study::ScpStatus::Converged
            || !w.measures.stochastic_converged
            || w.measures.failure.is_some()
        {
            bail!(
                "{}: the conductor sizing did not converge ({:?}{}{})",
                v.label,
                w.status,
                if w.measures.stochastic_converged {
                    ""
                } else {
                    "; a stochastic valve linearisation did not converge"
                },
                w.measures
                    .failure
                    .as_ref()
                    .map(|f| format!("; {f}"))
                    .unwrap_or_default()
            );
        }
        Some(w)
    };
    for s in two_track.iter().chain(&single_track) {
        if !s.quadrature_converged {
            bail!(
                "{}: the spectral quadrature at {:.0} km/h did not converge",
                v.label,
                s.road.speed_kmh
            );
        }
        if let Some(st) = &s.stochastic {
            if !st.converged {
                bail!(
                    "{}: the stochastic valve linearisation at {:.0} km/h did not converge",
                    v.label,
                    s.road.speed_kmh
                );
            }
        }
    }
    Ok(VariantResult {
        label: v.label.clone(),
        vehicle_name: v.vehicle.name.clone(),
        valve_linearisation: spec.description,
        modes_table: ms
            .iter()
            .map(|md| ModeRow {
                mode: md.kind.label(),
                natural_frequency_hz: md.natural_hz,
                damping_ratio: md.damping_ratio,
            })
            .collect(),
        modes: ms,
        bump_full_width,
        bump_left_only,
        kerb: KerbResult {
            station: m.axles[kerb_station].name.clone(),
            height_m: KERB_M,
            tyre_force_kn: sol.tyre_force.iter().map(|f| f * 1e-3).collect(),
            group_lsc,
        },
        two_track,
        single_track,
        sizing,
        tracks,
    })
}

/// The frequencies of the FRFs per track input.
fn track_grid() -> Result<hps_frf::FrequencyGrid> {
    Ok(hps_frf::FrequencyGrid::log_hz(0.2, 30.0, 300)?)
}

/// The first mode with this label.
fn mode<'a>(r: &'a VariantResult, label: &str) -> Option<&'a Mode> {
    r.modes.iter().find(|m| m.kind.label() == label)
}

/// `max |LSC − 1|` of a list.
fn worst_lsc(l: &[f64]) -> f64 {
    l.iter().map(|x| (x - 1.0).abs()).fold(0.0, f64::max)
}

/// The largest peak minus the smallest over some wheels of a bump row, kN.
fn peak_spread(r: &Table2Row, left: &[usize]) -> f64 {
    let p: Vec<f64> = left.iter().map(|&i| r.axles[i].peak_kn).collect();
    p.iter().copied().fold(f64::MIN, f64::max) - p.iter().copied().fold(f64::MAX, f64::min)
}

/// Builds the report of a full-layout `vehicle` (and of the `compare`
/// vehicle beside it, same layout and wheel stations).
pub fn build(
    vehicle: &Vehicle,
    source: &str,
    compare: Option<(&Vehicle, &str)>,
) -> Result<(Files, String)> {
    if let Some((c, path)) = compare {
        if c.layout != hps_model::vehicle::Layout::Full {
            bail!(
                "--compare {path}: vehicle {:?} is not \"layout\": \"full\"",
                c.name
            );
        }
        let names = |v: &Vehicle| v.units.iter().map(|u| u.name.clone()).collect::<Vec<_>>();
        let axles = |v: &Vehicle| v.axles.iter().map(|a| a.name.clone()).collect::<Vec<_>>();
        if names(c) != names(vehicle) || c.groups != vehicle.groups || axles(c) != axles(vehicle) {
            bail!(
                "--compare {path}: vehicle {:?} must have the same axles, units and groups as {:?} (only the interconnection may differ)",
                c.name,
                vehicle.name
            );
        }
    }
    let mut variants = vec![Variant {
        label: interconnection(vehicle),
        vehicle: vehicle.clone(),
    }];
    if let Some((c, _)) = compare {
        variants.push(Variant {
            label: interconnection(c),
            vehicle: c.clone(),
        });
    }
    if !vehicle.conductors.is_empty() {
        variants.push(Variant {
            label: "unconnected".into(),
            vehicle: vehicle.unconnected(),
        });
    }
    let model0 = Model::new(vehicle)?;
    if vehicle.groups.is_empty() {
        bail!(
            "hps report: vehicle {:?} has no group (`groups` is empty): the full-vehicle study compares the load sharing of a group of wheels",
            vehicle.name
        );
    }
    // The group the answer speaks of: the first one a line reaches (else
    // the first); the kerb and the FRF figure are under its first left wheel.
    let focus = hps_study::sized_groups(vehicle)
        .first()
        .copied()
        .unwrap_or(0);
    let focus_stations = model0.group_stations(&vehicle.groups[focus].axles);
    let left_focus: Vec<usize> = focus_stations
        .iter()
        .copied()
        .filter(|&i| model0.station_track(i) == 0)
        .collect();
    let wheel = left_focus
        .first()
        .or(focus_stations.first())
        .copied()
        .unwrap_or(0);
    let wheel_name = model0.axles[wheel].name.clone();
    let focus_text = format!(
        "group {} ({})",
        vehicle.groups[focus].name,
        focus_stations
            .iter()
            .map(|&i| model0.axles[i].name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let reference = RoadSpectrum::reference(vehicle)?;
    let coherence = reference.coherence.describe();

    // The variants in parallel, and the time-domain check beside them.
    let (results, td) = rayon::join(
        || {
            variants
                .par_iter()
                .map(|v| analyse(v, wheel))
                .collect::<Result<Vec<_>>>()
        },
        || {
            let road = reference.at_speed(Speed::from_kmh(90.0).expect("90 km/h"));
            time_domain_load_sharing(
                &model0,
                &RandomRoadProtocol::new(&road, SEED),
                &Dynamics::Nonlinear(hps_sim::SimSettings::default()),
            )
        },
    );
    let results = results?;
    let td = td?;
    if !td.finished {
        bail!(
            "the time-domain check at 90 km/h stopped at {:?} s: {}",
            td.stopped_at_s,
            td.status
        );
    }

    let mut files = Files::default();
    let mut sections = Vec::new();
    let last = SPEEDS_KMH.len() - 1;

    // The answer.
    let base = &results[0];
    let mut facts = Vec::new();
    let mut text = Vec::new();
    if let Some(alt) = results.get(1).filter(|_| compare.is_some()) {
        let dl = |r: &VariantResult| r.two_track[last].groups[focus].dlsc_percent;
        let roll = |r: &VariantResult| mode(r, "roll").map_or(f64::NAN, |m| m.natural_hz);
        let (better, worse) = if dl(base) <= dl(alt) {
            (base, alt)
        } else {
            (alt, base)
        };
        let unconnected = results.last().filter(|r| r.label == "unconnected");
        text.push(format!(
            "On the two-track road at {:.0} km/h the {} interconnection shares the dynamic load of {focus_text} better of the two: \
             DLSC {:.2} % against {:.2} % for {}.{}",
            SPEEDS_KMH[last],
            better.label,
            dl(better),
            dl(worse),
            worse.label,
            unconnected
                .map(|u| if dl(u) < dl(better)
                    && [base, alt].iter().all(|r| {
                        worst_lsc(&r.kerb.group_lsc[focus]) < worst_lsc(&u.kerb.group_lsc[focus])
                    })
                {
                    format!(
                        " Both raise it above the unconnected truck's {:.2} %: as in the paper, the lines trade dynamic load \
                         sharing for static sharing (below).",
                        dl(u)
                    )
                } else {
                    format!(" The unconnected truck's is {:.2} %.", dl(u))
                })
                .unwrap_or_default()
        ));
        let (stiff, soft, v_soft, v_stiff) = if roll(base) >= roll(alt) {
            (base, alt, &variants[1].vehicle, &variants[0].vehicle)
        } else {
            (alt, base, &variants[0].vehicle, &variants[1].vehicle)
        };
        if roll(stiff).is_finite() && roll(soft).is_finite() {
            let why = if joins_sides(v_soft) && !joins_sides(v_stiff) {
                format!(
                    ": the {} lines join the two sides and pass oil between them in roll, the {} lines do not",
                    soft.label, stiff.label
                )
            } else {
                String::new()
            };
            text.push(format!(
                "The body rolls at {:.2} Hz with {} and at {:.2} Hz with {} (roll stiffness, as the frequency squared, {:.0} %){why}.",
                roll(stiff),
                stiff.label,
                roll(soft),
                soft.label,
                100.0 * (roll(soft) / roll(stiff)).powi(2)
            ));
        }
        for r in [base, alt] {
            facts.push(KeyFact {
                label: format!("DLSC {}, {}", vehicle.groups[focus].name, r.label),
                value: format!("{:.2} %", dl(r)),
                detail: format!(
                    "two tracks at {:.0} km/h; one track: {:.2} %",
                    SPEEDS_KMH[last], r.single_track[last].groups[focus].dlsc_percent
                ),
            });
            if let Some(m) = mode(r, "roll") {
                facts.push(KeyFact {
                    label: format!("Roll mode, {}", r.label),
                    value: format!("{:.2} Hz", m.natural_hz),
                    detail: mode(r, "warp")
                        .map(|w| format!("warp {:.2} Hz", w.natural_hz))
                        .unwrap_or_default(),
                });
            }
        }
    } else {
        text.push(format!(
            "The {} interconnection on a two-track road: DLSC of {focus_text} {:.2} % at {:.0} km/h (one track: {:.2} %). Give --compare \
             with an alternative interconnection to compare them.",
            base.label,
            base.two_track[last].groups[focus].dlsc_percent,
            SPEEDS_KMH[last],
            base.single_track[last].groups[focus].dlsc_percent
        ));
    }
    let kerb_line = results
        .iter()
        .map(|r| format!("{} {:.3}", r.label, worst_lsc(&r.kerb.group_lsc[focus])))
        .collect::<Vec<_>>()
        .join(", ");
    text.push(format!(
        "Static sharing on a {:.0} mm kerb under wheel {}: largest |LSC - 1| of {focus_text}: {kerb_line}.",
        KERB_M * 1e3,
        base.kerb.station
    ));
    let bump_line = results
        .iter()
        .map(|r| {
            format!(
                "{} {:.1} kN",
                r.label,
                peak_spread(&r.bump_left_only, &left_focus)
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    // A spread needs two left wheels in the group.
    if left_focus.len() >= 2 {
        text.push(format!(
            "Over a 5 km/h bump under the left wheels only, the spread of the peak tyre forces of {}: {bump_line}.",
            left_focus
                .iter()
                .map(|&i| model0.axles[i].name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let sized: Vec<String> = results
        .iter()
        .filter_map(|r| {
            r.sizing.as_ref().map(|w| {
                format!(
                    "{} d = {:.1} mm (peak imbalance {:.2} %, mean DLSC {:.2} %)",
                    r.label,
                    w.x[0] * 1e3,
                    w.measures.static_measure * 100.0,
                    w.measures.dynamic_percent
                )
            })
        })
        .collect();
    if !sized.is_empty() {
        text.push(format!(
            "Sized at equal weight on static and dynamic sharing (g): {}.",
            sized.join("; ")
        ));
    }
    let mut answer = vec![Block::Paragraph(text[0].clone())];
    if text.len() > 1 {
        answer.push(Block::List(text[1..].to_vec()));
    }
    if !facts.is_empty() {
        answer.push(Block::KeyFacts(facts));
    }
    answer.push(Block::Note(
        "Simplified (MODEL.md 6): the units act vertically and the roll axis is not modelled; products of inertia are \
         neglected; a payload has no lateral position in the statics; double-acting units (rod-side chambers), which \
         roll-resistant interconnections need, are outside the model."
            .into(),
    ));
    sections.push(Section {
        id: "summary".into(),
        title: "The answer".into(),
        blocks: answer,
    });

    // (a) Model.
    let eq = equilibrium_table(&model0)?;
    let eq_csv = files.csv("tables/equilibrium.csv", &eq);
    sections.push(Section {
        id: "model".into(),
        title: "(a) Model and assumptions".into(),
        blocks: vec![
            Block::Paragraph(format!(
                "{}. Both sides of the truck: body heave, pitch and roll; per axle heave and roll (solid) or one unsprung mass \
                 per wheel (independent); one hydro-pneumatic unit per wheel station; conductors between any two units. The \
                 half vehicle of the paper is the special case of identical tracks (checked to 1e-9 in the tests for the \
                 paper's truck). Physics: \
                 shared/MODEL.md section 6.",
                vehicle.name
            )),
            Block::Paragraph(format!(
                "Road: ISO 8608 class {}, band {}-{} cycles/m, two tracks with coherence {coherence}. Valves: stochastic \
                 linearisation at each road and speed (modes and FRFs at the reference road, {:.0} km/h).",
                reference.class.letter(),
                reference.band.n_min(),
                reference.band.n_max(),
                reference.speed.mps() * 3.6
            )),
            Block::Table {
                table: eq,
                caption: "Design point per wheel station".into(),
                csv: eq_csv,
                sig_digits: 5,
            },
        ],
    });

    // (b) Modes.
    let mut mt = Table::new([
        "interconnection",
        "mode",
        "natural_frequency_hz",
        "damping_ratio",
    ])?;
    for r in &results {
        for m in &r.modes_table {
            mt.push_row(vec![
                Cell::Text(r.label.clone()),
                Cell::Text(m.mode.clone()),
                Cell::Num(m.natural_frequency_hz),
                Cell::Num(m.damping_ratio),
            ])?;
        }
    }
    let mt_csv = files.csv("tables/modes.csv", &mt);
    sections.push(Section {
        id: "modes".into(),
        title: "(b) Modes: roll, warp and tramp".into(),
        blocks: vec![Block::Table {
            table: mt,
            caption: "Modes of each interconnection (labels by energy: roll is body roll, tramp an axle's roll, warp the \
                      axles rolling against each other)"
                .into(),
            csv: mt_csv,
            sig_digits: 4,
        }],
    });

    // (c) FRFs per track input.
    let speed = reference.speed;
    let mut fig = BodeFigure::new(
        format!(
            "Tyre force of wheel {wheel_name} per metre of each road track at {:.0} km/h (wheelbase delays included)",
            speed.mps() * 3.6
        ),
        "|H| [kN/m]",
    );
    let mut ft = Table::new([
        "interconnection",
        "wheel",
        "track",
        "frequency_hz",
        "magnitude_kn_per_m",
        "phase_deg",
    ])?;
    for r in &results {
        let h = &r.tracks;
        let shown = wheel;
        for (i, wheel) in h.stations.iter().enumerate() {
            for (track, hs) in [("left", &h.left[i]), ("right", &h.right[i])] {
                let mag: Vec<f64> = hs.iter().map(|z| z.norm() * 1e-3).collect();
                let phase = hps_frf::unwrap_phase_deg(hs);
                for k in 0..h.freq_hz.len() {
                    ft.push_row(vec![
                        Cell::Text(r.label.clone()),
                        Cell::Text(wheel.clone()),
                        Cell::Text(track.into()),
                        Cell::Num(h.freq_hz[k]),
                        Cell::Num(mag[k]),
                        Cell::Num(phase[k]),
                    ])?;
                }
                if i == shown {
                    fig.curves.push(BodeCurve {
                        label: format!("{}, {track} track", r.label),
                        frequency: h.freq_hz.clone(),
                        magnitude: mag,
                        phase,
                    });
                }
            }
        }
    }
    let svg = files.add("figures/track_frf.svg", hps_report::bode_svg(&fig)?);
    let ft_csv = files.csv("tables/track_frf.csv", &ft);
    sections.push(Section {
        id: "frf".into(),
        title: "(c) Tyre force per track input".into(),
        blocks: vec![
            Block::Figure {
                src: svg,
                caption: format!(
                    "The left track drives wheel {wheel_name} through its own tyre; the right track through a solid axle's \
                     roll, the body's roll and any line joining the two sides. At low wavenumbers the tracks are coherent \
                     and the two inputs act together; the spectral analysis combines them with the coherence."
                ),
            },
            Block::Paragraph(format!(
                "Data: {} (every wheel's tyre force per metre of each track, every interconnection).",
                ft_csv.unwrap_or_default()
            )),
        ],
    });

    // (d) Bumps.
    let mut bt = Table::new({
        let mut h = vec!["interconnection".to_string(), "bump".to_string()];
        h.extend(model0.axles.iter().map(|a| format!("{}_peak_kn", a.name)));
        h
    })?;
    for r in &results {
        for (what, row) in [
            ("full width", &r.bump_full_width),
            ("left wheels only", &r.bump_left_only),
        ] {
            let mut cells = vec![Cell::Text(r.label.clone()), Cell::Text(what.into())];
            cells.extend(row.axles.iter().map(|a| Cell::Num(a.peak_kn)));
            bt.push_row(cells)?;
        }
    }
    let bt_csv = files.csv("tables/bump_peaks.csv", &bt);
    sections.push(Section {
        id: "bump".into(),
        title: "(d) Speed bump: full width and one-sided".into(),
        blocks: vec![Block::Table {
            table: bt,
            caption: "Peak tyre force per wheel over the paper's 100 mm x 1 m bump at 5 km/h (nonlinear model), under every \
                      wheel and under the left wheels only"
                .into(),
            csv: bt_csv,
            sig_digits: 4,
        }],
    });

    // (e) Kerb under one wheel.
    let mut kt = Table::new({
        let mut h = vec!["interconnection".to_string()];
        h.extend(
            model0
                .axles
                .iter()
                .map(|a| format!("{}_tyre_force_kn", a.name)),
        );
        h.extend(
            vehicle
                .groups
                .iter()
                .map(|g| format!("{}_max_abs_lsc_minus_1", g.name)),
        );
        h
    })?;
    for r in &results {
        let mut cells = vec![Cell::Text(r.label.clone())];
        cells.extend(r.kerb.tyre_force_kn.iter().map(|f| Cell::Num(*f)));
        cells.extend(r.kerb.group_lsc.iter().map(|l| Cell::Num(worst_lsc(l))));
        kt.push_row(cells)?;
    }
    let kt_csv = files.csv("tables/kerb.csv", &kt);
    sections.push(Section {
        id: "kerb".into(),
        title: "(e) Static sharing on a kerb under one wheel".into(),
        blocks: vec![Block::Table {
            table: kt,
            caption: format!(
                "Static tyre forces with a {:.0} mm kerb under wheel {} (nonlinear statics, gas charges of the design point): \
                 units joined by a line keep equal pressures",
                KERB_M * 1e3,
                base.kerb.station
            ),
            csv: kt_csv,
            sig_digits: 5,
        }],
    });

    // (f) Random road.
    let mut rt = Table::new({
        let mut h = vec!["interconnection".to_string(), "speed_kmh".to_string()];
        for g in &vehicle.groups {
            h.push(format!("{}_dlsc_two_tracks_percent", g.name));
            h.push(format!("{}_dlsc_one_track_percent", g.name));
        }
        h.extend(
            vehicle
                .axles
                .iter()
                .map(|a| format!("llt_sigma_{}_percent", a.name)),
        );
        h
    })?;
    for r in &results {
        for (k, kmh) in SPEEDS_KMH.iter().enumerate() {
            let mut cells = vec![Cell::Text(r.label.clone()), Cell::Num(*kmh)];
            for g in 0..vehicle.groups.len() {
                cells.push(Cell::Num(r.two_track[k].groups[g].dlsc_percent));
                cells.push(Cell::Num(r.single_track[k].groups[g].dlsc_percent));
            }
            cells.extend(
                r.two_track[k]
                    .lateral_transfer
                    .iter()
                    .map(|t| Cell::Num(t.sigma_percent)),
            );
            rt.push_row(cells)?;
        }
    }
    let rt_csv = files.csv("tables/random_road.csv", &rt);
    let sp90 = &base.two_track[last];
    let check = vehicle
        .groups
        .iter()
        .enumerate()
        .map(|(g, grp)| {
            format!(
                "{} {:.2} % (spectral {:.2} %)",
                grp.name, td.groups[g].dlsc_percent, sp90.groups[g].dlsc_percent
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    sections.push(Section {
        id: "road".into(),
        title: "(f) Random road: two tracks against one".into(),
        blocks: vec![
            Block::Table {
                table: rt,
                caption: format!(
                    "Spectral DLSC of each group on the two-track road (coherence {coherence}) and on identical tracks, and \
                     the lateral load transfer's standard deviation per axle, (F_L - F_R) / (F_L0 + F_R0), on two tracks"
                ),
                csv: rt_csv,
                sig_digits: 4,
            },
            Block::Paragraph(format!(
                "Check in the time domain ({}, nonlinear model, two synthesised tracks, seed {SEED}, {:.0} m at 90 km/h): DLSC \
                 {check}.",
                base.label, td.length_m
            )),
        ],
    });

    // (g) Sizing.
    let mut st = Table::new([
        "interconnection",
        "chosen_diameter_mm",
        "static_peak_imbalance_percent",
        "mean_dlsc_percent",
        "iterations",
    ])?;
    for r in &results {
        if let Some(w) = &r.sizing {
            st.push_row(vec![
                Cell::Text(r.label.clone()),
                Cell::Num(w.x[0] * 1e3),
                Cell::Num(w.measures.static_measure * 100.0),
                Cell::Num(w.measures.dynamic_percent),
                Cell::Num(w.iterations as f64),
            ])?;
        }
    }
    let st_csv = files.csv("tables/sizing.csv", &st);
    sections.push(Section {
        id: "sizing".into(),
        title: "(g) Conductor sizing of each interconnection".into(),
        blocks: vec![Block::Table {
            table: st,
            caption: format!(
                "The equal-weight optimum (w = 0.5) of each interconnection on clarabel, as hps optimise: static = largest \
                 peak imbalance over the 5 km/h bump of the groups a line reaches, dynamic = mean spectral DLSC of those \
                 groups at 60-90 km/h on the two-track road (coherence {coherence}); conductor Re <= 2300 on the bump"
            ),
            csv: st_csv,
            sig_digits: 4,
        }],
    });

    sections.push(parameters_section(&mut files, vehicle)?);

    let page = Page {
        title: format!("hps study: {}", vehicle.name),
        subtitle: format!(
            "hps {} from {}{}",
            env!("CARGO_PKG_VERSION"),
            source,
            compare
                .map(|(_, p)| format!(" compared with {p}"))
                .unwrap_or_default()
        ),
        sections,
    };
    let html = hps_report::render_html(&page);
    files.add("index.html", html.clone());
    let study = FullStudyJson {
        tool: format!("hps {}", env!("CARGO_PKG_VERSION")),
        vehicle_file: source.to_string(),
        compare_file: compare.map(|(_, p)| p.to_string()),
        vehicle,
        coherence,
        variants: &results,
        time_domain_check: &td,
    };
    files.add("study.json", io::json_text(&study)?);
    Ok((files, html))
}
