//! The report's calibration section: the MODEL.md §5 start values against
//! the paper's Tables 2 and 3, fitted within their plausible ranges
//! (`hps fit` with [`crate::fit_cmd::PAPER_FREE`]), with what stays out of
//! reach and why. Every number and comparison is read from the fit.

use anyhow::Result;
use hps_fit::calibrate::{FitResult, TargetResult};
use hps_model::Vehicle;
use hps_report::{Block, Cell, KeyFact, Section, Table};

use crate::fit_cmd::{fit, paper_target_set, parameter_table, PAPER_FREE};
use crate::report_cmd::Files;

/// The paper's calibration of `base` (laid out as the paper's truck).
pub fn paper_fit(base: &Vehicle) -> Result<FitResult> {
    let targets = paper_target_set(base)?;
    fit(base, &PAPER_FREE.map(String::from), targets, 50)
}

/// True for the bump-peak target (entries in N; the DLSC target's are fractions).
fn is_forces(t: &TargetResult) -> bool {
    t.entries.first().is_some_and(|e| e.unit == "N")
}

/// The factor from SI to the displayed unit, the unit in a table and in
/// words: kN for the bump peaks, % (percentage points) for the DLSC.
fn display_unit(t: &TargetResult) -> (f64, &'static str, &'static str) {
    if is_forces(t) {
        (1e-3, "kN", "kN")
    } else {
        (1e2, "%", "percentage points")
    }
}

/// RMS of `fitted − observed` (or `start − observed`) in display units.
fn rms_difference(t: &TargetResult, fitted: bool) -> f64 {
    let scale = display_unit(t).0;
    let n = t.entries.len().max(1) as f64;
    (t.entries
        .iter()
        .map(|e| ((if fitted { e.fitted } else { e.start }) - e.observed) * scale)
        .map(|d| d * d)
        .sum::<f64>()
        / n)
        .sqrt()
}

/// The section and the table of every target entry.
pub fn section(f: &FitResult, files: &mut Files) -> Result<Section> {
    let ptable = parameter_table(f)?;
    let pcsv = files.csv("tables/calibration_parameters.csv", &ptable);
    let mut etable = Table::new([
        "target",
        "entry",
        "paper",
        "start",
        "fitted",
        "unit",
        "residual_start",
        "residual_fitted",
    ])?;
    for t in &f.targets {
        let (scale, unit, _) = display_unit(t);
        for e in &t.entries {
            etable.push_row(vec![
                Cell::Text(t.name.clone()),
                Cell::Text(e.label.clone()),
                Cell::Num(e.observed * scale),
                Cell::Num(e.start * scale),
                Cell::Num(e.fitted * scale),
                Cell::Text(unit.into()),
                Cell::Num(e.residual_start),
                Cell::Num(e.residual_fitted),
            ])?;
        }
    }
    etable.highlight("residual_fitted", 2.0)?;
    let ecsv = files.csv("tables/calibration_targets.csv", &etable);
    let facts: Vec<KeyFact> = f
        .targets
        .iter()
        .map(|t| {
            let unit = display_unit(t).2;
            KeyFact {
                label: format!("RMS difference from {}", t.name),
                value: format!("{:.2} {unit}", rms_difference(t, true)),
                detail: format!("start values: {:.2} {unit}", rms_difference(t, false)),
            }
        })
        .collect();
    let mut blocks = vec![
        Block::Paragraph(format!(
            "The start values of MODEL.md section 5 are guesses within plausible ranges. Here {} of them are fitted, within those ranges, to the \
             paper's Tables 2 and 3 as published (sigma 1 kN per bump peak, 0.25 percentage points per DLSC; Table 3 predicted spectrally on \
             the assumed class A road of 0.01-0.5 cycles/m, since the paper does not give its road) by weighted least squares: `hps fit \
             fixtures/saglam2016.json --targets fixtures/saglam2016-targets.json --free {}`. {} after {} iterations; reduced chi^2 {:.2}.",
            f.parameters.len(),
            PAPER_FREE.map(|s| format!("'{s}'")).join(" "),
            if f.converged { "Converged" } else { "Not converged" },
            f.iterations,
            f.reduced_chi2
        )),
        Block::KeyFacts(facts),
    ];
    if !f.converged {
        blocks.push(Block::Note(format!(
            "The fit did not converge in {} iterations: the values below are where it stopped, not a calibration.",
            f.iterations
        )));
    }
    blocks.extend([
        Block::Table {
            table: ptable,
            caption: "Fitted parameters: start, fitted value, 1 sigma from the Jacobian at the solution, bounds".into(),
            csv: pcsv,
            sig_digits: 4,
        },
    ]);
    let at_bound: Vec<&str> = f
        .parameters
        .iter()
        .filter(|p| p.at_bound)
        .map(|p| p.path.as_str())
        .collect();
    if !at_bound.is_empty() {
        blocks.push(Block::Paragraph(format!(
            "At the end of its plausible range: {}. The paper's numbers pull these beyond what MODEL.md section 5 allows{}.",
            at_bound.join(", "),
            if at_bound.iter().any(|p| p.starts_with("conductors") || p.starts_with("oil")) {
                "; for the conductor length and the oil viscosity this is the larger A_p^2 mu L that MODEL.md section 5 says the paper's trends need"
            } else {
                ""
            }
        )));
    }
    for w in &f.weak {
        blocks.push(Block::Note(w.description.clone()));
    }
    // What stays out of reach: entries beyond 2 sigma after the fit, and
    // the paper's intermediate/rear order at d = 10 mm where the fit keeps
    // the opposite one.
    let out: Vec<String> = f
        .targets
        .iter()
        .flat_map(|t| t.entries.iter())
        .filter(|e| e.residual_fitted.abs() > 2.0)
        .map(|e| format!("{} ({:+.1} sigma)", e.label, e.residual_fitted))
        .collect();
    if !out.is_empty() {
        let connected_dlsc = out
            .iter()
            .any(|e| e.contains("DLSC") && e.starts_with("d = "));
        blocks.push(Block::Paragraph(format!(
            "Out of reach (beyond 2 sigma after the fit): {}.{}",
            out.join("; "),
            if connected_dlsc {
                " The connected designs' DLSC at speed is where the paper's conductor law (laminar, quasi-steady) is outside its \
                 validity (see the note of section (e)); section (g2) recomputes Table 3 with the conductor law beyond the paper, \
                 without any fit."
            } else {
                ""
            }
        )));
    }
    if let Some(t2) = f.targets.iter().find(|t| is_forces(t)) {
        let find = |label: &str| t2.entries.iter().find(|e| e.label == label);
        for d in ["d = 10 mm", "d = 20 mm", "d = 30 mm"] {
            let (Some(m), Some(r)) = (
                find(&format!("{d}, axle M bump peak")),
                find(&format!("{d}, axle R bump peak")),
            ) else {
                continue;
            };
            // Only an order that both the paper and the fit state clearly
            // (gaps above one sigma) is worth a sentence.
            let clear = |a: f64, b: f64| (a - b).abs() > m.sigma.max(r.sigma);
            if (m.observed < r.observed) != (m.fitted < r.fitted)
                && clear(m.observed, r.observed)
                && clear(m.fitted, r.fitted)
            {
                blocks.push(Block::Paragraph(format!(
                    "At {d} the paper's rear axle peaks {} its intermediate one ({:.1} vs {:.1} kN); the fit, which weighs every target, keeps the opposite order ({:.1} vs {:.1} kN).",
                    if r.observed > m.observed { "above" } else { "below" },
                    r.observed * 1e-3,
                    m.observed * 1e-3,
                    r.fitted * 1e-3,
                    m.fitted * 1e-3
                )));
            }
        }
    }
    blocks.push(Block::Details {
        summary: format!("Every target value: paper, start and fitted ({} values)", etable.rows().len()),
        blocks: vec![Block::Table {
            table: etable,
            caption: "Targets: the paper's value, the model at the start and fitted values, and the normalised residuals".into(),
            csv: ecsv,
            sig_digits: 4,
        }],
    });
    blocks.push(Block::Note(
        "The fitted vehicle is fixtures/saglam2016-fitted.json (its provenance says what was fitted to what). The rest of this report keeps \
         the start values: the fit shows how far the paper's numbers can be reached within the plausible ranges; it does not replace the \
         assumptions."
            .into(),
    ));
    Ok(Section {
        id: "calibration".into(),
        title: "(e2) Calibration to the paper's Tables 2 and 3".into(),
        blocks,
    })
}
