//! The calibration itself: free parameters and targets joined into one
//! residual function, fitted, and the outcome described (values with
//! standard errors, correlations, weak combinations in words, each
//! target's residuals before and after, the fitted vehicle file with its
//! provenance).

use hps_model::Vehicle;
use serde::Serialize;
use serde_json::Value;

use crate::lsq::{minimise, LsqSettings, Stop};
use crate::params::{FreeParameter, Scale};
use crate::targets::Target;
use crate::uncertainty::{analyse, IdentifiabilitySettings};
use crate::FitError;

/// Settings of [`Calibration::fit`].
#[derive(Clone, Debug, Default)]
pub struct FitSettings {
    pub lsq: LsqSettings,
    pub identifiability: IdentifiabilitySettings,
}

/// A base vehicle, its free parameters and the targets.
pub struct Calibration {
    base: Value,
    pub params: Vec<FreeParameter>,
    pub targets: Vec<Target>,
}

/// One fitted parameter.
#[derive(Clone, Debug, Serialize)]
pub struct FittedParameter {
    pub path: String,
    pub unit: String,
    pub kind: crate::params::Kind,
    pub scale: Scale,
    pub lo: f64,
    pub hi: f64,
    pub start: f64,
    pub value: f64,
    /// 1σ of the value (linearised at the solution; for a logarithmic
    /// variable `value × σ_u`).
    pub std_error: f64,
    /// `std_error / |value|`.
    pub rel_std_error: f64,
    pub at_bound: bool,
    /// Part of a combination the targets do not determine: its standard
    /// error means little.
    pub undetermined: bool,
    pub notes: Vec<String>,
}

/// A parameter combination the targets leave open.
#[derive(Clone, Debug, Serialize)]
pub struct WeakCombination {
    pub singular_value: f64,
    /// 1σ along the direction in scaled units.
    pub sigma: f64,
    /// (path, component) of the unit direction, components ≥ the threshold.
    pub components: Vec<(String, f64)>,
    /// The combination in words.
    pub description: String,
}

/// One target entry before and after.
#[derive(Clone, Debug, Serialize)]
pub struct EntryResult {
    pub label: String,
    pub unit: &'static str,
    pub observed: f64,
    pub sigma: f64,
    pub start: f64,
    pub fitted: f64,
    /// Normalised residuals, `weight (predicted − observed) / σ`.
    pub residual_start: f64,
    pub residual_fitted: f64,
}

/// One target before and after.
#[derive(Clone, Debug, Serialize)]
pub struct TargetResult {
    pub name: String,
    pub weight: f64,
    /// RMS of the normalised residuals.
    pub rms_start: f64,
    pub rms_fitted: f64,
    pub entries: Vec<EntryResult>,
}

/// The outcome of a fit.
#[derive(Clone, Debug, Serialize)]
pub struct FitResult {
    pub parameters: Vec<FittedParameter>,
    /// Correlations of the fitted (scaled) variables.
    pub correlations: Vec<Vec<f64>>,
    /// Singular values of the Jacobian of the normalised residuals in
    /// scaled variables, descending.
    pub singular_values: Vec<f64>,
    pub weak: Vec<WeakCombination>,
    pub targets: Vec<TargetResult>,
    /// `‖r‖²` at the start and at the solution.
    pub cost_start: f64,
    pub cost_fitted: f64,
    /// `‖r‖² / (m − p)`: about 1 when the residuals are as large as the
    /// stated standard deviations.
    pub reduced_chi2: f64,
    pub residuals: usize,
    pub iterations: usize,
    pub evaluations: usize,
    pub stop: Stop,
    pub converged: bool,
    /// Largest estimated relative error of a Jacobian column at the solution.
    pub jacobian_rel_error: f64,
    /// The last trial point the model could not evaluate, if any.
    pub last_trial_error: Option<String>,
    /// The fitted vehicle file (provenance says "fitted to …").
    #[serde(skip)]
    pub vehicle: Vehicle,
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x * x;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

impl Calibration {
    /// Resolves the free-parameter specifications against `base` and takes
    /// the compiled targets.
    ///
    /// # Errors
    /// A bad specification ([`FitError::Parameter`]), no parameter, no
    /// target, or the same field freed twice.
    pub fn new(
        base: &Vehicle,
        specs: &[String],
        targets: Vec<Target>,
    ) -> Result<Calibration, FitError> {
        if base.layout == hps_model::vehicle::Layout::Full {
            return Err(FitError::Setup(format!(
                "vehicle {:?} has \"layout\": \"full\": calibration handles the half vehicle only so far (its targets name axles, not wheels)",
                base.name
            )));
        }
        let root: Value = serde_json::from_str(&base.to_json_string())
            .map_err(|e| FitError::Setup(format!("vehicle as JSON: {e}")))?;
        if specs.is_empty() {
            return Err(FitError::Setup(
                "no free parameter: give at least one --free PATH".into(),
            ));
        }
        if targets.is_empty() {
            return Err(FitError::Setup(
                "the target set is empty: give at least one target".into(),
            ));
        }
        let params = specs
            .iter()
            .map(|s| FreeParameter::resolve(s, &root))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, p) in params.iter().enumerate() {
            for q in &params[..i] {
                if let Some(f) = p
                    .fields
                    .iter()
                    .find(|f| q.fields.iter().any(|g| g.0 == f.0))
                {
                    return Err(FitError::Parameter {
                        spec: p.path.clone(),
                        message: format!("{} is already freed by --free {}", f.0, q.path),
                    });
                }
            }
        }
        let m: usize = targets.iter().map(|t| t.entries.len()).sum();
        if m < params.len() {
            return Err(FitError::Setup(format!(
                "{m} target values cannot determine {} parameters",
                params.len()
            )));
        }
        Ok(Calibration {
            base: root,
            params,
            targets,
        })
    }

    /// The vehicle with parameter values `values`.
    ///
    /// # Errors
    /// The vehicle's validation message (e.g. connected units whose static
    /// pressures no longer agree).
    pub fn vehicle_at(&self, values: &[f64]) -> Result<Vehicle, String> {
        let mut v = self.base.clone();
        for (p, x) in self.params.iter().zip(values) {
            p.apply(&mut v, *x);
        }
        Vehicle::from_json_str(&v.to_string()).map_err(|e| e.to_string())
    }

    fn values(&self, u: &[f64]) -> Vec<f64> {
        self.params
            .iter()
            .zip(u)
            .map(|(p, x)| p.from_scaled(*x))
            .collect()
    }

    /// Every target's predictions at scaled variables `u`.
    fn predictions(&self, u: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        let v = self.vehicle_at(&self.values(u))?;
        self.targets
            .iter()
            .map(|t| t.predict(&v).map_err(|e| format!("{}: {e}", t.name)))
            .collect()
    }

    fn residuals(&self, u: &[f64]) -> Result<Vec<f64>, String> {
        Ok(self
            .predictions(u)?
            .iter()
            .zip(&self.targets)
            .flat_map(|(p, t)| t.residuals(p))
            .collect())
    }

    /// Fits the parameters to the targets.
    ///
    /// # Errors
    /// The targets cannot be predicted at the start, or the solver failed.
    pub fn fit(&self, s: &FitSettings) -> Result<FitResult, FitError> {
        let u0: Vec<f64> = self.params.iter().map(|p| p.to_scaled(p.start)).collect();
        let lo: Vec<f64> = self.params.iter().map(|p| p.to_scaled(p.lo)).collect();
        let hi: Vec<f64> = self.params.iter().map(|p| p.to_scaled(p.hi)).collect();
        let start = self
            .predictions(&u0)
            .map_err(|e| FitError::Setup(format!("at the start values: {e}")))?;
        let f = |u: &[f64]| self.residuals(u);
        let r = minimise(&f, &u0, &lo, &hi, &s.lsq)?;
        let unc = analyse(&r.jacobian, r.cost, &s.identifiability);
        let fitted = self.predictions(&r.u).map_err(FitError::Setup)?;
        let values = self.values(&r.u);
        let parameters: Vec<FittedParameter> = self
            .params
            .iter()
            .enumerate()
            .map(|(j, p)| {
                let se = unc.std_errors[j] * p.derivative(r.u[j]);
                FittedParameter {
                    path: p.path.clone(),
                    unit: p.unit.clone(),
                    kind: p.kind,
                    scale: p.scale,
                    lo: p.lo,
                    hi: p.hi,
                    start: p.start,
                    value: values[j],
                    std_error: se,
                    rel_std_error: se / values[j].abs(),
                    at_bound: r.at_bound[j],
                    undetermined: unc.undetermined[j],
                    notes: p.notes.clone(),
                }
            })
            .collect();
        let weak = unc
            .weak
            .iter()
            .map(|w| self.describe_weak(&w.direction, w.sigma, w.singular_value, &r.u, s))
            .collect();
        let targets = self
            .targets
            .iter()
            .zip(start.iter().zip(&fitted))
            .map(|(t, (a, b))| {
                let (ra, rb) = (t.residuals(a), t.residuals(b));
                TargetResult {
                    name: t.name.clone(),
                    weight: t.weight,
                    rms_start: rms(ra.iter().copied()),
                    rms_fitted: rms(rb.iter().copied()),
                    entries: t
                        .entries
                        .iter()
                        .enumerate()
                        .map(|(k, e)| EntryResult {
                            label: e.label.clone(),
                            unit: e.unit,
                            observed: e.observed,
                            sigma: e.sigma,
                            start: a[k],
                            fitted: b[k],
                            residual_start: ra[k],
                            residual_fitted: rb[k],
                        })
                        .collect(),
                }
            })
            .collect();
        let mut vehicle = self.vehicle_at(&values).map_err(FitError::Setup)?;
        let names: Vec<&str> = self.targets.iter().map(|t| t.name.as_str()).collect();
        vehicle.description = format!(
            "{} Fitted by hps fit to {} (free: {}); see provenance.",
            vehicle.description.trim_end(),
            names.join(", "),
            parameters
                .iter()
                .map(|p| p.path.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
        for p in &parameters {
            let key = p.path.replace("[*]", "[]");
            let was = vehicle
                .provenance
                .get(&key)
                .map(|w| format!("; was: {w}"))
                .unwrap_or_default();
            let what = match p.kind {
                crate::params::Kind::Value => {
                    format!("{:.6e} {} ± {:.2e} (1σ)", p.value, p.unit, p.std_error)
                }
                crate::params::Kind::Factor => {
                    format!("start values × {:.6} ± {:.2e} (1σ)", p.value, p.std_error)
                }
            };
            vehicle.provenance.insert(
                key,
                format!(
                    "fitted to {} by hps fit: {what}{}{}, bounds {:e} to {:e}{was}",
                    names.join(", "),
                    if p.at_bound { ", at its bound" } else { "" },
                    if p.undetermined {
                        ", not determined by the targets (see the fit's weak combinations)"
                    } else {
                        ""
                    },
                    p.lo,
                    p.hi
                )
                .trim()
                .to_string(),
            );
        }
        Ok(FitResult {
            parameters,
            correlations: unc.correlations,
            singular_values: unc.singular_values,
            weak,
            targets,
            cost_start: r.start_cost,
            cost_fitted: r.cost,
            reduced_chi2: unc.reduced_chi2,
            residuals: r.residuals.len(),
            iterations: r.iterations,
            evaluations: r.evaluations,
            stop: r.stop,
            converged: r.stop.converged(),
            jacobian_rel_error: r
                .jacobian
                .column_rel_error
                .iter()
                .copied()
                .fold(0.0, f64::max),
            last_trial_error: r.last_trial_error.clone(),
            vehicle,
        })
    }

    /// A weak direction in words: which parameters move together, by how
    /// much, and what the targets fix instead.
    fn describe_weak(
        &self,
        d: &[f64],
        sigma: f64,
        sv: f64,
        u: &[f64],
        s: &FitSettings,
    ) -> WeakCombination {
        let min = s.identifiability.min_component;
        let big: Vec<usize> = (0..d.len()).filter(|&j| d[j].abs() >= min).collect();
        let dmax = big.iter().map(|&j| d[j].abs()).fold(0.0, f64::max);
        // A step along the direction whose largest component moves its
        // parameter by 10 % (log) or 10 % of its range (linear).
        let t = 0.1f64.ln_1p() / dmax.max(f64::MIN_POSITIVE);
        let moves: Vec<String> = big
            .iter()
            .map(|&j| {
                let p = &self.params[j];
                match p.scale {
                    Scale::Log => format!("{} {:+.1} %", p.path, ((t * d[j]).exp() - 1.0) * 100.0),
                    Scale::Linear => format!(
                        "{} {:+.3e} {}",
                        p.path,
                        (p.from_scaled(u[j] + t * d[j]) - p.from_scaled(u[j])),
                        p.unit
                    ),
                }
            })
            .collect();
        let all_log = big.iter().all(|&j| self.params[j].scale == Scale::Log);
        let fixed = if big.len() == 2 && all_log && (d[big[0]].abs() - d[big[1]].abs()).abs() < 0.1
        {
            let (a, b) = (&self.params[big[0]].path, &self.params[big[1]].path);
            if d[big[0]] * d[big[1]] < 0.0 {
                format!("; the targets fix only the product {a} × {b}")
            } else {
                format!("; the targets fix only the ratio {a} / {b}")
            }
        } else {
            String::new()
        };
        // 1σ along the unit direction moves parameter j by σ |d_j| scaled units.
        let spread = if sigma.is_finite() {
            let per: Vec<String> = big
                .iter()
                .map(|&j| {
                    let p = &self.params[j];
                    let s = sigma * d[j].abs();
                    match p.scale {
                        Scale::Log if s > 27f64.ln() => {
                            format!("{} by more than a factor 27", p.path)
                        }
                        Scale::Log => format!("{} by a factor {:.3}", p.path, s.exp()),
                        Scale::Linear => {
                            format!("{} by {:.3e} {}", p.path, s * (p.hi - p.lo), p.unit)
                        }
                    }
                })
                .collect();
            format!("1σ along it moves {}", per.join(", "))
        } else {
            "no target changes along it".to_string()
        };
        WeakCombination {
            singular_value: sv,
            sigma,
            components: big
                .iter()
                .map(|&j| (self.params[j].path.clone(), d[j]))
                .collect(),
            description: format!(
                "not determined: moving {} together changes no target by much ({spread}){fixed}",
                moves.join(", ")
            ),
        }
    }
}
