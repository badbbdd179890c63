//! `hps fit`: calibrates vehicle-file fields to targets (MODEL.md §7) and
//! says how well the targets determine them; the paper's calibration for
//! the report.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use hps_fit::calibrate::FitResult;
use hps_fit::targets::{paper_targets, TargetFile};
use hps_fit::{Calibration, FitError, FitSettings, Target, TargetSpec};
use hps_model::Vehicle;
use hps_report::{Cell, Table};
use serde::Serialize;

use crate::design::{lim, ranged, ConductorLawArgs, DynamicsArg, FrictionArg};
use crate::io;
use crate::out::outln;

#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file (JSON): the start values.
    pub vehicle: PathBuf,
    /// Target files, each a target file (`{"targets": [...]}`, see the
    /// README) or a document `hps table2 --json` / `hps table3 --json` writes.
    #[arg(long = "targets", required = true, num_args = 1.., value_name = "FILE")]
    pub targets: Vec<PathBuf>,
    /// Free parameters: `PATH` (bounds: half and twice the start),
    /// `PATH=LO,HI` (SI unit of the field) or `PATH*=LO,HI` (a common
    /// factor), e.g. `units[*].valve.area_m2=1e-5,8e-5`.
    #[arg(long = "free", required = true, num_args = 1.., value_name = "SPEC")]
    pub free: Vec<String>,
    #[command(flatten)]
    pub law: ConductorLawArgs,
    /// Fit once for every conductor law (friction × dynamics) and keep the
    /// one that fits best (a discrete choice compared by fitting each).
    #[arg(long, conflicts_with_all = ["conductor_friction", "conductor_dynamics", "inertance"])]
    pub each_conductor_law: bool,
    /// Largest number of Levenberg–Marquardt iterations (Jacobians).
    #[arg(long, default_value_t = 50, value_parser = ranged(lim::ITERATIONS))]
    pub max_iterations: usize,
    /// Write the fit (values, errors, correlations, singular values,
    /// residuals) as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the fitted vehicle file here (provenance "fitted to …").
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The free parameters of the paper's calibration (MODEL.md §5 ranges):
/// the valve area, the gas volumes (a common factor: 0.5–2 L), the
/// conductor length, the oil viscosity and the tyre damping.
pub const PAPER_FREE: [&str; 5] = [
    "units[*].valve.area_m2=1e-5,8e-5",
    "units[*].gas_volume_m3*=0.36,1.13",
    "conductors[*].length_m=1.5,4",
    "oil.viscosity_pa_s=0.01,0.1",
    "axles[*].tyre.damping_n_s_per_m=0,3000",
];

/// A target as read from its file: its name, specification and the text
/// of the files it names, ready to compile against a vehicle.
pub struct TargetSource {
    pub name: String,
    pub spec: TargetSpec,
    pub texts: Vec<String>,
}

/// Reads the target files: their specifications, names and the text of
/// the files they name (relative to the target file).
pub fn read_targets(paths: &[PathBuf]) -> Result<Vec<TargetSource>> {
    let mut out = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read target file {}", path.display()))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("target file {}: not JSON", path.display()))?;
        let file_name = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into_owned(),
        );
        let specs: Vec<(String, TargetSpec)> = if value.get("targets").is_some() {
            let f: TargetFile = serde_json::from_value(value)
                .with_context(|| format!("target file {}", path.display()))?;
            if f.targets.is_empty() {
                bail!(
                    "target file {}: `targets` is empty: expected at least one target",
                    path.display()
                );
            }
            f.targets
                .into_iter()
                .enumerate()
                .map(|(k, s)| {
                    let name = f
                        .names
                        .get(k)
                        .cloned()
                        .unwrap_or_else(|| format!("{file_name}#{}", k + 1));
                    (name, s)
                })
                .collect()
        } else if let Some(s) = TargetSpec::from_table_json(&value) {
            vec![(file_name.clone(), s)]
        } else {
            bail!(
                "target file {}: expected a target file (an object with `targets`) or the JSON of `hps table2 --json` / `hps table3 --json`",
                path.display()
            );
        };
        let dir = path.parent().unwrap_or(Path::new("."));
        for (name, spec) in specs {
            let texts = spec
                .files()
                .iter()
                .map(|f| {
                    let p = dir.join(f);
                    std::fs::read_to_string(&p)
                        .with_context(|| format!("target {name}: cannot read {}", p.display()))
                })
                .collect::<Result<Vec<_>>>()?;
            out.push(TargetSource { name, spec, texts });
        }
    }
    Ok(out)
}

/// Compiles the targets read by [`read_targets`] against `base`.
pub fn compile_targets(sources: &[TargetSource], base: &Vehicle) -> Result<Vec<Target>> {
    sources
        .iter()
        .map(|t| Ok(Target::new(&t.name, &t.spec, &t.texts, base)?))
        .collect()
}

/// The paper's Tables 2 and 3 as targets for `base` (what
/// `fixtures/saglam2016-targets.json` holds).
pub fn paper_target_set(base: &Vehicle) -> Result<Vec<Target>> {
    paper_targets()
        .iter()
        .map(|(n, s)| Ok(Target::new(n, s, &[], base)?))
        .collect()
}

/// One discrete choice's fit.
#[derive(Serialize)]
pub struct Choice {
    pub conductor_friction: String,
    pub conductor_dynamics: String,
    pub cost_fitted: f64,
    pub converged: bool,
}

#[derive(Serialize)]
struct FitJson<'a> {
    tool: String,
    vehicle: &'a str,
    free: &'a [String],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    conductor_law_choices: Vec<Choice>,
    fit: &'a FitResult,
}

/// Fits `specs` of `base` to `targets`.
pub fn fit(
    base: &Vehicle,
    specs: &[String],
    targets: Vec<Target>,
    max_iterations: usize,
) -> Result<FitResult> {
    // A bad --free is a usage error (exit 2), a bad target is not.
    let cal = Calibration::new(base, specs, targets).map_err(|e| match e {
        FitError::Parameter { .. } => crate::design::usage(e.to_string()),
        other => other.into(),
    })?;
    let mut s = FitSettings::default();
    s.lsq.max_iterations = max_iterations;
    Ok(cal.fit(&s)?)
}

/// The parameter table: start, fitted, 1σ, bounds and flags.
pub fn parameter_table(f: &FitResult) -> Result<Table> {
    let mut t = Table::new([
        "parameter",
        "unit",
        "start",
        "fitted",
        "std_error",
        "rel_std_error_percent",
        "lo",
        "hi",
        "remark",
    ])?;
    for p in &f.parameters {
        let mut remark = Vec::new();
        if p.at_bound {
            remark.push("at its bound");
        }
        if p.undetermined {
            remark.push("not determined");
        }
        t.push_row(vec![
            Cell::Text(
                p.path.clone()
                    + if p.kind == hps_fit::params::Kind::Factor {
                        " (factor)"
                    } else {
                        ""
                    },
            ),
            Cell::Text(if p.unit.is_empty() {
                "-".into()
            } else {
                p.unit.clone()
            }),
            Cell::Num(p.start),
            Cell::Num(p.value),
            Cell::Num(p.std_error),
            Cell::Num(100.0 * p.rel_std_error),
            Cell::Num(p.lo),
            Cell::Num(p.hi),
            Cell::Text(if remark.is_empty() {
                "-".into()
            } else {
                remark.join(", ")
            }),
        ])?;
    }
    Ok(t)
}

/// Per target: RMS of the normalised residuals before and after.
pub fn target_table(f: &FitResult) -> Result<Table> {
    let mut t = Table::new([
        "target",
        "values",
        "rms_residual_start",
        "rms_residual_fitted",
        "worst_entry_fitted",
        "worst_residual_fitted",
    ])?;
    for r in &f.targets {
        let worst = r
            .entries
            .iter()
            .max_by(|a, b| a.residual_fitted.abs().total_cmp(&b.residual_fitted.abs()));
        t.push_row(vec![
            Cell::Text(r.name.clone()),
            Cell::Num(r.entries.len() as f64),
            Cell::Num(r.rms_start),
            Cell::Num(r.rms_fitted),
            Cell::Text(worst.map_or("-".into(), |w| w.label.clone())),
            worst.map_or(Cell::Text("-".into()), |w| Cell::Num(w.residual_fitted)),
        ])?;
    }
    Ok(t)
}

/// The fit as text: summary, parameters, correlations, singular values,
/// weak combinations and targets.
pub fn fit_text(f: &FitResult) -> Result<String> {
    let mut s = String::new();
    s += &format!(
        "{} after {} iterations ({} model evaluations; stop: {:?}); cost (sum of squared normalised residuals) {:.4} -> {:.4} over {} values; reduced chi^2 {:.3}; Jacobian error estimate {:.1e} (relative)\n",
        if f.converged { "converged" } else { "NOT converged" },
        f.iterations,
        f.evaluations,
        f.stop,
        f.cost_start,
        f.cost_fitted,
        f.residuals,
        f.reduced_chi2,
        f.jacobian_rel_error
    );
    s += &hps_report::aligned_text(&parameter_table(f)?, 4);
    if f.parameters.len() > 1 {
        s += "correlations:\n";
        for (i, row) in f.correlations.iter().enumerate() {
            s += &format!(
                "  {:>2} {}\n",
                i + 1,
                row.iter()
                    .map(|c| format!("{c:+.3}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
    s += &format!(
        "singular values of the scaled Jacobian: {}\n",
        f.singular_values
            .iter()
            .map(|v| format!("{v:.4e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if f.weak.is_empty() {
        s += "every direction is determined by the targets (1 sigma below 0.5 scaled units)\n";
    }
    for w in &f.weak {
        s += &format!("{}\n", w.description);
    }
    s += &hps_report::aligned_text(&target_table(f)?, 4);
    Ok(s)
}

fn law_name(f: FrictionArg, d: DynamicsArg) -> (String, String) {
    use clap::ValueEnum;
    let n = |p: Option<clap::builder::PossibleValue>| {
        p.map_or(String::new(), |p| p.get_name().to_string())
    };
    (n(f.to_possible_value()), n(d.to_possible_value()))
}

pub fn run(a: Args) -> Result<()> {
    if a.targets.is_empty() {
        return Err(crate::design::usage(
            "--targets: the target set is empty: give at least one target file".into(),
        ));
    }
    let file = io::read_vehicle(&a.vehicle)?;
    crate::design::half_layout_only(&file, "fit")?;
    let vehicle_name = a.vehicle.display().to_string();
    let sources = read_targets(&a.targets)?;
    let mut choices = Vec::new();
    let result = if a.each_conductor_law {
        if file.conductors.is_empty() {
            return Err(crate::design::usage(
                "--each-conductor-law: the vehicle has no conductor".into(),
            ));
        }
        let mut fits = Vec::new();
        for f in [FrictionArg::Laminar, FrictionArg::AllRegime] {
            for d in [
                DynamicsArg::QuasiSteady,
                DynamicsArg::Inertance,
                DynamicsArg::Unsteady,
            ] {
                let law = ConductorLawArgs {
                    conductor_friction: Some(f),
                    conductor_dynamics: Some(d),
                    inertance: false,
                };
                let base = law.apply(&file);
                let (fname, dname) = law_name(f, d);
                let r = fit(
                    &base,
                    &a.free,
                    compile_targets(&sources, &base)?,
                    a.max_iterations,
                )
                .with_context(|| format!("conductor law {fname}, {dname}"))?;
                outln!(
                    "conductor law {fname}, {dname}: cost {:.4} ({})",
                    r.cost_fitted,
                    if r.converged {
                        "converged"
                    } else {
                        "not converged"
                    }
                );
                choices.push(Choice {
                    conductor_friction: fname,
                    conductor_dynamics: dname,
                    cost_fitted: r.cost_fitted,
                    converged: r.converged,
                });
                fits.push(r);
            }
        }
        // A converged fit beats any that did not converge; then the lowest
        // cost; the first of equals (the order above) is kept.
        let best = (0..choices.len())
            .min_by(|&x, &y| {
                let (a, b) = (&choices[x], &choices[y]);
                b.converged
                    .cmp(&a.converged)
                    .then(a.cost_fitted.total_cmp(&b.cost_fitted))
            })
            .expect("six laws fitted");
        let c = &choices[best];
        outln!(
            "best conductor law: {}, {}",
            c.conductor_friction,
            c.conductor_dynamics
        );
        let ties: Vec<String> = choices
            .iter()
            .enumerate()
            .filter(|(k, x)| {
                *k != best
                    && x.converged == c.converged
                    && (x.cost_fitted - c.cost_fitted).abs() <= 1e-6 * c.cost_fitted.max(1e-9)
            })
            .map(|(_, x)| format!("{}, {}", x.conductor_friction, x.conductor_dynamics))
            .collect();
        if !ties.is_empty() {
            outln!(
                "note: {} fit{} as well: the targets cannot tell these laws apart (the first in the order laminar, all-regime x quasi-steady, inertance, unsteady is kept)",
                ties.join("; "),
                if ties.len() == 1 { "s" } else { "" }
            );
        }
        fits.swap_remove(best)
    } else {
        let base = a.law.apply(&file);
        fit(
            &base,
            &a.free,
            compile_targets(&sources, &base)?,
            a.max_iterations,
        )?
    };
    outln!(
        "Fit of {} ({} parameters)",
        vehicle_name,
        result.parameters.len()
    );
    crate::out::print(&fit_text(&result)?);
    for p in &result.parameters {
        for n in &p.notes {
            outln!("note ({}): {n}", p.path);
        }
    }
    if !result.converged {
        bail!(
            "the fit did not converge ({:?} after {} iterations{}); no file was written",
            result.stop,
            result.iterations,
            result
                .last_trial_error
                .as_ref()
                .map(|e| format!("; the last trial point failed: {e}"))
                .unwrap_or_default()
        );
    }
    let mut set = io::OutputSet::files();
    if let Some(p) = &a.json {
        let doc = FitJson {
            tool: format!("hps {}", env!("CARGO_PKG_VERSION")),
            vehicle: &vehicle_name,
            free: &a.free,
            conductor_law_choices: choices,
            fit: &result,
        };
        set.add(p, io::json_text(&doc)?)?;
    }
    if let Some(p) = &a.out {
        set.add(p, result.vehicle.to_json_string() + "\n")
            .context("--json and --out name the same file")?;
    }
    if !set.is_empty() {
        set.commit()
            .context("--json/--out: the fit's files were not written")?;
    }
    Ok(())
}
