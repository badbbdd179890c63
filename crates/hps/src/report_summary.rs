//! The report's first section: the answer (which conductor, and why), its
//! key numbers and the figures that carry the argument. Every number and
//! every comparison is read from the computed study, so the text holds for
//! any vehicle, not only the paper's.

use hps_report::{Block, KeyFact, Section};
use hps_study::{Design, Schedule, SizingFront, SizingMeasures, Table2, Table3, WeightedOptimum};

use crate::report_beyond::{top_speed_dlsc, BeyondJson};

/// Reynolds number above which the laminar law fails (MODEL.md §3.5).
const LAMINAR_LIMIT: f64 = hps_model::conductor::LAMINAR_REYNOLDS_LIMIT;
/// Womersley number above which the quasi-steady law misses frequency-dependent friction.
const QUASI_STEADY_LIMIT: f64 = hps_model::conductor::QUASI_STEADY_WOMERSLEY_LIMIT;

/// What the summary reads.
pub struct SummaryInputs<'a> {
    /// The first axle group's name and axle names (the measures are its).
    pub group: Option<(&'a str, &'a [String])>,
    pub t2: &'a Table2,
    pub t3: Option<&'a Table3>,
    /// The modes of section (b), by design.
    pub modes: &'a [(Design, Vec<hps_linear::Mode>)],
    /// Kerb LSC per design (section b).
    pub kerb_lsc: Vec<(Design, Vec<f64>)>,
    /// The sizing under the paper's law (section h).
    pub sizing: Option<(&'a WeightedOptimum, &'a SizingFront, &'a Schedule)>,
    /// The full conductor law (section g2).
    pub full: Option<&'a BeyondJson>,
    /// Figures the page has: Fig. 3, the Pareto fronts, the bump per design
    /// `(diameter in mm or None for unconnected, src)`.
    pub fig3: Option<String>,
    pub pareto: Option<String>,
    pub pareto_full: Option<String>,
    pub bumps: Vec<(Option<f64>, String)>,
    /// Notes on what the report left out.
    pub omitted: &'a [String],
    /// Number of conductors (the sizing gives every one the same diameter).
    pub n_conductors: usize,
    /// The groups the sizing measures, named, when there are several.
    pub sized_groups: Option<String>,
}

fn unconnected(front: &SizingFront) -> Option<&SizingMeasures> {
    front.paper_designs.iter().find(|m| m.diameter_m.is_none())
}

/// The group's peak tyre forces of a bump run, kN.
fn group_peaks_kn(m: &SizingMeasures, axles: &[usize]) -> Vec<f64> {
    m.bump
        .as_ref()
        .map(|b| {
            axles
                .iter()
                .map(|&i| b.peak_tyre_force_n[i] * 1e-3)
                .collect()
        })
        .unwrap_or_default()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NAN, f64::max)
}

/// The least damping ratio of `group`'s anti-phase hop modes of `design`
/// (mode labels name the group: `tandem anti-phase hop`).
fn anti_phase_damping(
    modes: &[(Design, Vec<hps_linear::Mode>)],
    design: &Design,
    group: &str,
) -> Option<f64> {
    let label = format!("{group} anti-phase");
    let (_, ms) = modes.iter().find(|(d, _)| d.same(design))?;
    ms.iter()
        .filter(|m| m.kind.label().starts_with(&label))
        .map(|m| m.damping_ratio)
        .reduce(f64::min)
}

/// Diameter intervals, mm, where every bump constraint holds, from
/// `(diameter in mm, largest constraint violation)` of the start grid.
fn feasible_intervals(grid: impl IntoIterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, bool)> = grid.into_iter().map(|(d, v)| (d, v <= 1e-9)).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut open: Option<(f64, f64)> = None;
    for (d, ok) in pts {
        match (ok, open.as_mut()) {
            (true, Some(iv)) => iv.1 = d,
            (true, None) => open = Some((d, d)),
            (false, Some(_)) => out.extend(open.take()),
            (false, None) => {}
        }
    }
    out.extend(open);
    out
}

/// The summary section (id `summary`).
pub fn summary_section(inp: &SummaryInputs<'_>) -> Section {
    let mut blocks = Vec::new();
    let (Some((weighted, front, schedule)), Some((group, group_axles))) = (inp.sizing, inp.group)
    else {
        blocks.push(Block::Paragraph(
            "No conductor sizing for this vehicle: the sections below give what could be computed."
                .into(),
        ));
        blocks.extend(inp.omitted.iter().map(|o| Block::Note(o.clone())));
        return Section {
            id: "summary".into(),
            title: "The answer".into(),
            blocks,
        };
    };
    let axles: Vec<usize> = group_axles
        .iter()
        .filter_map(|a| inp.t2.rows.first()?.axles.iter().position(|x| &x.name == a))
        .collect();
    // The recommendation: the full law's equal-weight optimum when computed.
    let (rec, rec_front, law) = match inp.full {
        Some(b) => (&b.weighted, &b.front, "all-regime, unsteady conductor law"),
        None => (
            weighted,
            front,
            "the paper's laminar, quasi-steady conductor law",
        ),
    };
    let m = &rec.measures;
    let d_rec = m.diameter_m.unwrap_or(f64::NAN) * 1e3;
    let unc = unconnected(rec_front);
    let top = m.speeds_kmh.last().copied().unwrap_or(f64::NAN);
    let dlsc = m.dlsc_percent.last().copied().unwrap_or(f64::NAN);
    let dlsc_u = unc.and_then(|u| u.dlsc_percent.last().copied());
    let s_u = unc.map(|u| u.static_measure * 100.0);
    let peak = max(&group_peaks_kn(m, &axles));
    let peak_u = unc.map(|u| max(&group_peaks_kn(u, &axles)));
    let who = match &inp.sized_groups {
        Some(g) => format!("the groups {g}"),
        None => format!("the {group} group"),
    };
    let measure_of = if inp.sized_groups.is_some() {
        "sizing measure".to_string()
    } else {
        group.to_string()
    };
    let fmt_opt = |v: Option<f64>, digits: usize| {
        v.filter(|x| x.is_finite())
            .map_or("n/a".to_string(), |x| format!("{x:.digits$}"))
    };
    blocks.push(Block::Paragraph(format!(
        "Recommended: {} of d = {d_rec:.1} mm{} (the equal-weight optimum of static against dynamic load \
         sharing of {who}, with the {law}). On the 5 km/h bump the sizing's static measure (peak tyre-force \
         imbalance) is {:.2} % (unconnected: {} %); on the ISO 8608 class-A road at {top:.0} km/h its DLSC measure is \
         {dlsc:.2} % (unconnected: {} %).",
        if inp.n_conductors > 1 { "conductors" } else { "a conductor" },
        if inp.n_conductors > 1 {
            format!(" in all {} conductors, which the sizing varies together", inp.n_conductors)
        } else {
            format!(" between the {group} units")
        },
        m.static_measure * 100.0,
        fmt_opt(s_u, 1),
        fmt_opt(dlsc_u, 2),
    )));
    // Validity of the paper's law where the trade-off is decided.
    let validity = inp.full.map(|b| {
        let re = b
            .validity_map
            .iter()
            .map(|c| c.max_reynolds)
            .fold(0.0, f64::max);
        let alpha = b
            .validity_map
            .iter()
            .map(|c| c.womersley_flow)
            .fold(0.0, f64::max);
        (re, alpha)
    });
    let mut facts = vec![
        KeyFact {
            label: "Recommended conductor".into(),
            value: format!("{d_rec:.1} mm"),
            detail: if inp.full.is_some() {
                format!(
                    "with the full conductor law; the paper's law gives {:.1} mm",
                    weighted.measures.diameter_m.unwrap_or(f64::NAN) * 1e3
                )
            } else {
                "with the paper's conductor law".into()
            },
        },
        KeyFact {
            label: format!("Bump peak imbalance, {measure_of}"),
            value: format!("{:.2} %", m.static_measure * 100.0),
            detail: format!("unconnected: {} %", fmt_opt(s_u, 1)),
        },
        KeyFact {
            label: format!("DLSC at {top:.0} km/h, {measure_of}"),
            value: format!("{dlsc:.2} %"),
            detail: format!("unconnected: {} %", fmt_opt(dlsc_u, 2)),
        },
        KeyFact {
            label: format!("Peak {group} tyre force on the bump"),
            value: format!("{peak:.1} kN"),
            detail: format!("unconnected: {} kN", fmt_opt(peak_u, 1)),
        },
    ];
    if let Some((re, alpha)) = validity {
        let holds = re <= LAMINAR_LIMIT && alpha <= QUASI_STEADY_LIMIT;
        facts.push(KeyFact {
            label: "The paper's conductor law on the road".into(),
            value: if holds { "holds" } else { "does not hold" }.into(),
            detail: format!(
                "Reynolds number up to {re:.0} (laminar limit {LAMINAR_LIMIT:.0}), Womersley number up to {alpha:.1} \
                 (quasi-steady limit {QUASI_STEADY_LIMIT:.0}); section (g2)"
            ),
        });
    }
    blocks.push(Block::KeyFacts(facts));

    // The figures that carry the argument.
    let nearest_bump = inp
        .bumps
        .iter()
        .filter_map(|(d, src)| d.map(|d| ((d - d_rec).abs(), d, src)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let mut figs = Vec::new();
    if let Some(src) = &inp.fig3 {
        figs.push((
            src.clone(),
            "Fig. 3: tyre force per road displacement, unconnected and d = 10, 20, 30 mm"
                .to_string(),
        ));
    }
    if let Some(src) = if inp.full.is_some() {
        &inp.pareto_full
    } else {
        &inp.pareto
    } {
        figs.push((
            src.clone(),
            format!("The trade-off: static against dynamic load sharing ({law})"),
        ));
    }
    if let Some((_, d, src)) = nearest_bump {
        figs.push((
            src.clone(),
            format!("Tyre forces over the 5 km/h bump, d = {d:.0} mm"),
        ));
    }
    blocks.push(Block::FigureRow(figs));

    // Why, from the computed results.
    let mut why = Vec::new();
    let kerb_connected: Vec<f64> = inp
        .kerb_lsc
        .iter()
        .filter(|(d, _)| *d != Design::Unconnected)
        .flat_map(|(_, l)| l.iter().map(|x| (x - 1.0).abs()))
        .collect();
    let t2_row = |d: &Design| inp.t2.rows.iter().find(|r| r.design_value.same(d));
    let peaks_of = |d: &Design| {
        t2_row(d).map(|r| {
            axles
                .iter()
                .map(|&i| format!("{:.1}", r.axles[i].peak_kn))
                .collect::<Vec<_>>()
                .join(" and ")
        })
    };
    if let (Some(big), Some(unc_peaks)) = (
        inp.t2
            .rows
            .iter()
            .filter(|r| r.conductor_diameter_mm.is_some())
            .max_by(|a, b| {
                a.conductor_diameter_mm
                    .unwrap_or(0.0)
                    .total_cmp(&b.conductor_diameter_mm.unwrap_or(0.0))
            }),
        peaks_of(&Design::Unconnected),
    ) {
        let deviation = max(&kerb_connected);
        let kerb = if deviation == 0.0 {
            "1 to double precision".to_string()
        } else {
            format!("within {deviation:.1e} of 1")
        };
        why.push(format!(
            "Static sharing: a conductor equalises the {group}'s static loads (kerb load-sharing coefficient {kerb} \
             for every connected design) and evens out slow loads: over the bump the {group} axles peak at {} kN with \
             {} against {unc_peaks} kN unconnected.",
            peaks_of(&big.design_value).unwrap_or_default(),
            big.design
        ));
    }
    if let Some(t3) = inp.t3 {
        // (diameter for the order, the design, its label for the texts).
        let mut designs: Vec<(Option<f64>, Design, String)> = inp
            .t2
            .rows
            .iter()
            .map(|r| (r.conductor_diameter_mm, r.design_value, r.design.clone()))
            .collect();
        designs.sort_by(|a, b| a.0.unwrap_or(-1.0).total_cmp(&b.0.unwrap_or(-1.0)));
        let connected: Vec<&(Option<f64>, Design, String)> =
            designs.iter().filter(|(d, _, _)| d.is_some()).collect();
        let zeta: Vec<(Design, String, f64)> = designs
            .iter()
            .filter_map(|(_, d, l)| {
                anti_phase_damping(inp.modes, d, group).map(|z| (*d, l.clone(), z))
            })
            .collect();
        let zeta_connected: Vec<f64> = connected
            .iter()
            .filter_map(|(_, d, _)| zeta.iter().find(|(e, _, _)| e.same(d)).map(|z| z.2))
            .collect();
        let dl_connected: Vec<f64> = connected
            .iter()
            .map(|(_, d, _)| top_speed_dlsc(t3, d))
            .collect();
        let falls = |v: &[f64]| v.len() >= 2 && v.windows(2).all(|w| w[1] < w[0]);
        let rises = |v: &[f64]| v.len() >= 2 && v.windows(2).all(|w| w[1] > w[0]);
        let list = |v: Vec<String>| v.join(", ");
        let unc_top = top_speed_dlsc(t3, &Design::Unconnected);
        let beats = connected
            .iter()
            .filter(|(_, d, _)| top_speed_dlsc(t3, d) < unc_top)
            .count();
        let mut text = String::from("Dynamic sharing: ");
        if !zeta.is_empty() {
            text += &format!(
                "the damping ratio of the {group}'s anti-phase wheel hop is {} ({}); ",
                list(
                    zeta.iter()
                        .map(|(_, l, z)| format!("{l}: {z:.3}"))
                        .collect()
                ),
                if falls(&zeta_connected) {
                    "it falls as d grows: the conductor lets that mode push oil through the line instead of the damper valves"
                } else {
                    "not monotone in d"
                }
            );
        }
        text += &format!(
            "the DLSC at {top:.0} km/h is {} (paper's law){}. ",
            list(
                designs
                    .iter()
                    .map(|(_, d, l)| format!("{l}: {:.2} %", top_speed_dlsc(t3, d)))
                    .collect()
            ),
            if rises(&dl_connected) {
                ", rising with d"
            } else {
                ""
            }
        );
        let paper_set = designs.len() == Design::paper().len()
            && Design::paper()
                .iter()
                .all(|p| designs.iter().any(|(_, d, _)| d.same(p)));
        let set = if paper_set {
            "the paper's"
        } else {
            "the study's"
        };
        text += &if beats == 0 {
            format!("No connected design of {set} set beats the unconnected truck dynamically.")
        } else {
            format!(
                "{beats} connected design(s) of {set} set beat the unconnected truck dynamically."
            )
        };
        why.push(text);
    }
    let gaps = feasible_intervals(
        weighted
            .grid
            .iter()
            .filter_map(|m| Some((m.diameter_m? * 1e3, m.max_violation))),
    );
    if !gaps.is_empty() {
        why.push(format!(
            "With the paper's law the optimiser must keep the bump constraints (by default the bump's Reynolds number at \
             most {LAMINAR_LIMIT:.0}, the laminar law's limit), which hold for d in {} on the start grid: its optimum is \
             {:.1} mm.",
            gaps.iter()
                .map(|(a, b)| format!("[{a:.1}, {b:.1}] mm"))
                .collect::<Vec<_>>()
                .join(" and "),
            weighted.measures.diameter_m.unwrap_or(f64::NAN) * 1e3
        ));
    }
    if !schedule.rows.is_empty() {
        let rows = schedule
            .rows
            .iter()
            .map(|r| format!("{:.1} mm at {:.0} km/h", r.diameter_m * 1e3, r.speed_kmh))
            .collect::<Vec<_>>()
            .join(", ");
        let (sched, fixed) = (
            schedule.mean_dlsc_percent,
            schedule.best_fixed_mean_dlsc_percent,
        );
        let verdict = if sched < fixed {
            format!("lowers the mean DLSC from {fixed:.2} % (best fixed diameter, {:.1} mm) to {sched:.2} %", schedule.best_fixed_diameter_m * 1e3)
        } else {
            format!("does not beat the best fixed diameter ({:.1} mm: mean DLSC {fixed:.2} % against {sched:.2} %)", schedule.best_fixed_diameter_m * 1e3)
        };
        let caveats = [
            (!schedule.bump_constraints_met).then_some("the open valve violates a bump constraint"),
            (!schedule.best_fixed_feasible)
                .then_some("the best fixed diameter violates a constraint"),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>();
        why.push(format!(
            "A switchable conductor (the paper's closing suggestion), fully open ({:.0} mm) on the bump and {rows} on the road, \
             {verdict}, paper's law{}.",
            schedule.bump_diameter_m * 1e3,
            if caveats.is_empty() {
                String::new()
            } else {
                format!(" (but {})", caveats.join("; "))
            }
        ));
    }
    if let (Some(b), Some(t3), Some((re, alpha))) = (inp.full, inp.t3, validity) {
        let big = inp
            .t2
            .rows
            .iter()
            .filter_map(|r| Some((r.conductor_diameter_mm?, r.design_value, r.design.clone())))
            .max_by(|a, c| a.0.total_cmp(&c.0));
        if let Some((_, big_design, big)) = big {
            let (full, paper_law) = (
                top_speed_dlsc(&b.table3, &big_design),
                top_speed_dlsc(t3, &big_design),
            );
            let paper_value = t3
                .cells
                .iter()
                .filter(|c| c.design_value.same(&big_design))
                .max_by(|a, c| a.speed_kmh.total_cmp(&c.speed_kmh))
                .and_then(|c| c.paper_dlsc_percent)
                .map(|p| format!("; the paper: {p:.1} %"))
                .unwrap_or_default();
            let holds = re <= LAMINAR_LIMIT && alpha <= QUASI_STEADY_LIMIT;
            why.push(format!(
                "The conductor law: on the road the paper's laminar, quasi-steady law {} (Reynolds number up to {re:.0}, \
                 Womersley number up to {alpha:.1}; section g2). With all-regime and unsteady friction the DLSC of {big} \
                 at {top:.0} km/h is {full:.1} % instead of {paper_law:.1} %{paper_value}, and the optimum moves from {:.1} mm \
                 to {d_rec:.1} mm.{}",
                if holds { "holds" } else { "does not hold" },
                weighted.measures.diameter_m.unwrap_or(f64::NAN) * 1e3,
                if holds { "" } else { " Design with the full law." }
            ));
        }
    }
    blocks.push(Block::Paragraph("Why:".into()));
    blocks.push(Block::List(why));
    blocks.extend(inp.omitted.iter().map(|o| Block::Note(o.clone())));
    Section {
        id: "summary".into(),
        title: "The answer".into(),
        blocks,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Limit cases of the interval reader: gaps, a one-point interval, none,
    /// unsorted input, and a failed evaluation (NaN violation) as infeasible.
    #[test]
    fn feasible_intervals_are_read_off_the_grid() {
        let grid = [
            (19.0, 0.0),
            (5.0, 0.0),
            (8.0, 0.0),
            (11.0, 0.2),
            (40.0, -0.1),
            (30.0, f64::NAN),
        ];
        assert_eq!(
            feasible_intervals(grid),
            vec![(5.0, 8.0), (19.0, 19.0), (40.0, 40.0)]
        );
        assert!(feasible_intervals([(5.0, 1.0)]).is_empty());
        assert_eq!(
            feasible_intervals([(5.0, 0.0), (9.0, 0.0)]),
            vec![(5.0, 9.0)]
        );
    }
}
