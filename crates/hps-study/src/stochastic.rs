//! Stochastic (Gaussian-equivalent) linearisation of the damper valves at a
//! random road, iterated to a fixed point (MODEL §3.4).
//!
//! Each valve's turbulent law `Δp = k_v q|q|` is replaced by the resistance
//! that is exact in the mean-square sense for a Gaussian flow of standard
//! deviation `σ_q`: `R_eq = R_lam + √(8/π) k_v σ_q`. The σ_q it needs comes
//! from the linear model it defines,
//!
//! ```text
//!   σ_q,u² = ∫ |Σ_j H_qv,u j(j2πf) e^{−j2πf τ_j}|² G_z(f) df   over [n_min V, n_max V],
//! ```
//!
//! so the pair is solved by relaxed fixed-point iteration: start from
//! `σ_q = A_p × 0.05 m/s`, compute `σ̂_q` at the current `R_eq`, move `R_eq`
//! half-way to `R_eq(σ̂_q)` (relaxation 0.5; since `R_eq` is affine in σ_q
//! this is the same as relaxing σ_q), and stop when no `R_eq` changes by more
//! than 1e-8 relative. In a connected unit σ_q is the valve flow, not
//! `A_p σ_δ̇`: the conductor carries the rest.
//!
//! Beyond MODEL.md §3.4, the relaxed steps are Anderson-accelerated by
//! default (the last 3 iterates; [`StochasticSettings::anderson_memory`]):
//! the same fixed point and the same stopping test, in about 8 iterations
//! instead of 16 (23 → 9 under the all-regime conductor law). Each
//! iteration is a spectral quadrature, so every stochastic analysis (modes,
//! FRFs, spectral DLSC, the optimiser, the report) costs about half as
//! much. Memory 0 is the plain relaxation of MODEL.md.

use faer::c64;
use hps_linear::{EquivalentResistances, OutputSet, ValveLinearisation};
use hps_metrics::{integrate, QuadConfig, QuadStatus};
use hps_model::Model;
use serde::Serialize;

use crate::error::positive;
use crate::exact::ExactModel;
use crate::response::{frequency_band, DelayedResponse};
use crate::{RoadSpectrum, RoadSummary, StudyError};

/// Settings of [`stochastic_linearisation`]. Defaults in brackets.
#[derive(Clone, Debug, PartialEq)]
pub struct StochasticSettings {
    /// Starting stroke-velocity standard deviation, m/s [0.05]: σ_q starts at
    /// `A_p ×` this in every unit.
    pub initial_stroke_velocity_m_per_s: f64,
    /// Relaxation α in (0, 1] [0.5]: `R ← (1 − α) R + α R_eq(σ̂_q)`.
    pub relaxation: f64,
    /// Stop when `max_u |ΔR_u| / R_u` falls below this, dimensionless [1e-8].
    pub rel_tol: f64,
    /// Largest number of iterations [100]; reaching it is reported in
    /// [`StochasticLinearisation::converged`], not an error.
    pub max_iterations: usize,
    /// Anderson acceleration: how many previous iterates the next one is
    /// extrapolated from [3]; 0 is MODEL.md §3.4's plain relaxation. Both
    /// converge to the same fixed point (within `rel_tol`); the
    /// accelerated one in about 8 iterations instead of 16.
    pub anderson_memory: usize,
    /// Quadrature of the flow variances (abscissa in Hz) [rel_tol 1e-10, so
    /// that its error stays well below the fixed point's tolerance].
    pub quad: QuadConfig,
}

impl Default for StochasticSettings {
    fn default() -> Self {
        StochasticSettings {
            initial_stroke_velocity_m_per_s: 0.05,
            relaxation: 0.5,
            rel_tol: 1e-8,
            max_iterations: 100,
            anderson_memory: 3,
            quad: QuadConfig {
                rel_tol: 1e-10,
                ..QuadConfig::default()
            },
        }
    }
}

impl StochasticSettings {
    fn validate(&self) -> Result<(), StudyError> {
        positive(
            "initial_stroke_velocity_m_per_s",
            self.initial_stroke_velocity_m_per_s,
            "a positive stroke velocity in m/s",
        )?;
        if !(self.relaxation > 0.0 && self.relaxation <= 1.0) {
            return Err(StudyError::Setting {
                field: "relaxation",
                value: self.relaxation,
                expected: "a factor in (0, 1]",
            });
        }
        positive("rel_tol", self.rel_tol, "a positive relative tolerance")?;
        if self.max_iterations == 0 {
            return Err(StudyError::Setting {
                field: "max_iterations",
                value: 0.0,
                expected: "at least 1 iteration",
            });
        }
        Ok(())
    }
}

/// One step of the fixed-point iteration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StochasticIterate {
    /// Equivalent valve resistance per unit used in this step, Pa s/m³.
    pub resistance_pa_s_per_m3: Vec<f64>,
    /// Valve-flow standard deviation per unit computed at that resistance, m³/s.
    pub sigma_q_m3_per_s: Vec<f64>,
    /// Largest relative change of the resistance this step caused, dimensionless.
    pub relative_change: f64,
}

/// The result of the fixed-point iteration.
#[derive(Clone, Debug, Serialize)]
pub struct StochasticLinearisation {
    /// The valve linearisation to use: `Stochastic(σ_q)` at the fixed point.
    #[serde(skip)]
    pub valve: ValveLinearisation,
    /// `valve` with the resistances it gives the model (for linearising
    /// again without recomputing them).
    #[serde(skip)]
    pub equivalent: EquivalentResistances,
    /// [`ValveLinearisation::describe`] of `valve`.
    pub valve_description: String,
    pub road: RoadSummary,
    /// Unit names, then (when the conductor laws are nonlinear) conductor
    /// names, in the order of the per-element vectors.
    pub units: Vec<String>,
    /// Final equivalent resistance per unit (valve) and conductor, Pa s/m³.
    pub resistance_pa_s_per_m3: Vec<f64>,
    /// Final flow standard deviation per unit (valve) and conductor (the
    /// ones `valve` holds), m³/s.
    pub sigma_q_m3_per_s: Vec<f64>,
    /// Iterations done.
    pub iterations: usize,
    /// True if the relative change fell below the tolerance.
    pub converged: bool,
    /// The last relative change of the resistances, dimensionless.
    pub last_relative_change: f64,
    /// Every step, first to last.
    pub history: Vec<StochasticIterate>,
}

/// Anderson acceleration of the relaxed iteration `σ ← σ + α (σ̂(σ) − σ)`
/// (Walker & Ni 2011, "type II" with mixing α): the next iterate combines the
/// last `m` iterates with the weights that minimise the combined residual
/// `σ̂ − σ` in the least-squares sense (faer's column-pivoted QR), in
/// units of the starting σ so that every element weighs alike. With no
/// history it is the plain relaxed step, so memory 0 reproduces MODEL.md
/// §3.4 exactly. A combination with a non-positive or non-finite σ, or
/// weights that are not finite, is replaced by the plain step and the
/// history restarts from the current iterate, so the method is never worse
/// than relaxation for more than one step. The least-squares weights are
/// regularised (a ridge of 1e-10 of the differences' norm), so dependent
/// differences cannot make them blow up.
struct Anderson {
    memory: usize,
    scale: Vec<f64>,
    /// The last iterates `σ` and their residuals `σ̂ − σ`, scaled, oldest first.
    x: std::collections::VecDeque<Vec<f64>>,
    f: std::collections::VecDeque<Vec<f64>>,
}

impl Anderson {
    fn new(start: &[f64], memory: usize) -> Anderson {
        Anderson {
            memory,
            scale: start.to_vec(),
            x: Default::default(),
            f: Default::default(),
        }
    }

    /// The iterate after `sigma`, whose map gave `sigma_hat`.
    fn next(&mut self, sigma: &[f64], sigma_hat: &[f64], alpha: f64) -> Vec<f64> {
        let relaxed: Vec<f64> = sigma
            .iter()
            .zip(sigma_hat)
            .map(|(s, h)| s + alpha * (h - s))
            .collect();
        if self.memory == 0 {
            return relaxed;
        }
        let x: Vec<f64> = sigma.iter().zip(&self.scale).map(|(s, c)| s / c).collect();
        let f: Vec<f64> = (sigma_hat.iter().zip(sigma))
            .zip(&self.scale)
            .map(|((h, s), c)| (h - s) / c)
            .collect();
        self.x.push_back(x);
        self.f.push_back(f);
        // At most n differences: more than n cannot be independent.
        if self.x.len() > self.memory.min(sigma.len()) + 1 {
            self.x.pop_front();
            self.f.pop_front();
        }
        let m = self.x.len() - 1;
        if m == 0 {
            return relaxed;
        }
        // Differences of consecutive iterates and residuals (n × m).
        let n = sigma.len();
        let dx = faer::Mat::<f64>::from_fn(n, m, |i, j| self.x[j + 1][i] - self.x[j][i]);
        let df = faer::Mat::<f64>::from_fn(n, m, |i, j| self.f[j + 1][i] - self.f[j][i]);
        let (xk, fk) = (&self.x[m], &self.f[m]);
        // min ‖f_k − ΔF γ‖² + λ ‖γ‖², λ = (1e-10 ‖ΔF‖)²: the Tikhonov rows
        // keep γ bounded when differences are (nearly) dependent, e.g. the
        // equal σ of a symmetric vehicle's left and right units, and change
        // a well-conditioned γ by about 1e-20 of itself.
        let ridge = 1e-10 * df.norm_l2();
        let a = faer::Mat::<f64>::from_fn(n + m, m, |i, j| {
            if i < n {
                df[(i, j)]
            } else if i - n == j {
                ridge
            } else {
                0.0
            }
        });
        let rhs = faer::Mat::<f64>::from_fn(n + m, 1, |i, _| if i < n { fk[i] } else { 0.0 });
        use faer::linalg::solvers::SolveLstsq;
        let gamma = a.col_piv_qr().solve_lstsq(&rhs);
        let accelerated: Vec<f64> = (0..n)
            .map(|i| {
                let mut v = xk[i] + alpha * fk[i];
                for j in 0..m {
                    v -= (dx[(i, j)] + alpha * df[(i, j)]) * gamma[(j, 0)];
                }
                v * self.scale[i]
            })
            .collect();
        if accelerated.iter().all(|v| v.is_finite() && *v > 0.0) {
            accelerated
        } else {
            // Restart the history from the current pair.
            let (x, f) = (self.x.pop_back(), self.f.pop_back());
            self.x.clear();
            self.f.clear();
            self.x.extend(x);
            self.f.extend(f);
            relaxed
        }
    }
}

/// Standard deviation of every unit's valve flow (m³/s) for the linear model
/// under `valve`, driven by `road` with exact wheelbase delays: the spectral
/// integral in the module docs, by the adaptive quadrature of hps-metrics
/// with the lightly damped modes as cuts. Also returns the quadrature status.
///
/// # Errors
/// Those of the linearisation, the frequency response and the quadrature.
pub fn valve_flow_sigma(
    model: &Model,
    road: &RoadSpectrum,
    valve: &ValveLinearisation,
    quad: &QuadConfig,
) -> Result<(Vec<f64>, QuadStatus), StudyError> {
    flow_sigma(model, road, &valve.equivalent(model)?, quad)
}

/// [`valve_flow_sigma`] with the linearisation's resistances given.
fn flow_sigma(
    model: &Model,
    road: &RoadSpectrum,
    equivalent: &EquivalentResistances,
    quad: &QuadConfig,
) -> Result<(Vec<f64>, QuadStatus), StudyError> {
    let outputs = OutputSet {
        valve_flows: true,
        conductor_flows: true,
        ..OutputSet::default()
    };
    let na = model.axles.len();
    let nu = model.units.len();
    let nc = if needs_conductor_sigma(model) {
        model.conductors.len()
    } else {
        0
    };
    // Tyre forces come first, then the conductor flows, then the valve
    // flows; σ is returned valves first, then (if needed) conductors.
    let n_cond = model.conductors.len();
    let rows: Vec<usize> = (na + n_cond..na + n_cond + nu).chain(na..na + nc).collect();
    let exact = ExactModel::with_equivalent(model, equivalent, outputs, Some(&rows))?;
    let mut resp = DelayedResponse::new(exact.evaluator()?, model, road)?;
    let band = frequency_band(road)?;
    let hints = resp.hints_hz(&band);
    let ns = resp.n_sources();
    let mut h = vec![c64::new(0.0, 0.0); (nu + nc) * ns];
    let q = integrate(
        |f, out| {
            resp.eval(f, &mut h);
            let g = road.psd(f);
            out.iter_mut().for_each(|o| *o = 0.0);
            for hs in h.chunks_exact(nu + nc) {
                for (o, hu) in out.iter_mut().zip(hs) {
                    *o += hu.norm_sqr() * g;
                }
            }
        },
        nu + nc,
        band.f_min_hz(),
        band.f_max_hz(),
        &hints,
        quad,
    )
    .map_err(|e| resp.explain(e))?;
    if let Some(e) = resp.error.take() {
        return Err(StudyError::Frf(e));
    }
    Ok((
        q.values.iter().map(|v| v.max(0.0).sqrt()).collect(),
        q.status,
    ))
}

/// True when some conductor's quasi-steady law is nonlinear (all-regime), so
/// that its linearisation needs the conductor flow's σ. For laminar lines
/// R_eq = R_c whatever the flow, and the fixed point carries valves only.
fn needs_conductor_sigma(model: &Model) -> bool {
    model
        .conductors
        .iter()
        .any(|c| c.law.friction != hps_model::ConductorFriction::Laminar)
}

/// The stochastic linearisation at the vehicle's own reference road (the
/// valve linearisation of `--valve stochastic` and of fit targets), with
/// the default settings; a fixed point that did not converge is an error.
///
/// # Errors
/// An invalid reference road, those of [`stochastic_linearisation`], or
/// [`StudyError::StochasticNotConverged`].
pub fn reference_stochastic_linearisation(
    model: &Model,
) -> Result<StochasticLinearisation, StudyError> {
    let road = RoadSpectrum::reference(&model.vehicle)?;
    let st = stochastic_linearisation(model, &road, &StochasticSettings::default())?;
    if !st.converged {
        return Err(StudyError::StochasticNotConverged {
            iterations: st.iterations,
        });
    }
    Ok(st)
}

/// Solves the stochastic valve linearisation of `model` at `road` (see the
/// module docs).
///
/// # Errors
/// Invalid settings, or a failure of the linearisation, frequency response
/// or quadrature. Non-convergence is not an error: see
/// [`StochasticLinearisation::converged`].
pub fn stochastic_linearisation(
    model: &Model,
    road: &RoadSpectrum,
    settings: &StochasticSettings,
) -> Result<StochasticLinearisation, StudyError> {
    settings.validate()?;
    let v0 = settings.initial_stroke_velocity_m_per_s;
    let nu = model.units.len();
    // Valves first, then (for nonlinear conductor laws) the conductors,
    // which start from the flow of their `from` unit.
    let mut sigma: Vec<f64> = model.units.iter().map(|u| u.area * v0).collect();
    if needs_conductor_sigma(model) {
        sigma.extend(
            model
                .conductors
                .iter()
                .map(|c| model.units[c.from].area * v0),
        );
    }
    // The resistances of σ, computed once per iterate: the change test of
    // one iteration and the linear model of the next use the same values
    // (a conductor's Gaussian equivalent is a quadrature). `resist` lists
    // the valves, then the conductors whose σ the iteration carries.
    let equivalent = |s: &[f64]| ValveLinearisation::Stochastic(s.to_vec()).equivalent(model);
    let nc = sigma.len() - nu;
    let resist = |e: &EquivalentResistances| -> Vec<f64> {
        e.units()
            .iter()
            .chain(&e.conductors()[..nc])
            .copied()
            .collect()
    };
    let mut eq = equivalent(&sigma)?;
    let mut history = Vec::new();
    let mut converged = false;
    let mut change = f64::INFINITY;
    let mut anderson = Anderson::new(&sigma, settings.anderson_memory);
    for _ in 0..settings.max_iterations {
        let (sigma_hat, _) = flow_sigma(model, road, &eq, &settings.quad)?;
        let next = anderson.next(&sigma, &sigma_hat, settings.relaxation);
        let eq_next = equivalent(&next)?;
        let (r, r_next) = (resist(&eq), resist(&eq_next));
        change = r
            .iter()
            .zip(&r_next)
            .map(|(a, b)| (b - a).abs() / a)
            .fold(0.0, f64::max);
        history.push(StochasticIterate {
            resistance_pa_s_per_m3: r,
            sigma_q_m3_per_s: sigma_hat,
            relative_change: change,
        });
        sigma = next;
        eq = eq_next;
        if change < settings.rel_tol {
            converged = true;
            break;
        }
    }
    let valve = ValveLinearisation::Stochastic(sigma.clone());
    Ok(StochasticLinearisation {
        valve_description: valve.describe(),
        resistance_pa_s_per_m3: resist(&eq),
        valve,
        equivalent: eq,
        road: road.summary(),
        units: model
            .units
            .iter()
            .map(|u| u.name.clone())
            .chain(
                model
                    .conductors
                    .iter()
                    .map(|c| format!("conductor {}", c.name))
                    .take(sigma.len() - nu),
            )
            .collect(),
        sigma_q_m3_per_s: sigma,
        iterations: history.len(),
        converged,
        last_relative_change: change,
        history,
    })
}
