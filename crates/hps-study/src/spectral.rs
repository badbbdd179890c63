//! Spectral (first-order) load-sharing metrics of a design on a random road
//! (MODEL §3.10): DLC of every axle and DLSC of every axle group, from the
//! tyre-force response with the exact wheelbase delays
//! `H_i(f) = Σ_j G_ij(j2πf) e^{−j2πf τ_j}` and the ISO 8608 temporal PSD,
//! integrated over `[n_min V, n_max V]` by hps-metrics' adaptive quadrature.
//!
//! The valves are linearised for the road being analysed: by default the
//! stochastic fixed point at that road and speed ("random-road analyses
//! re-linearise at each speed", MODEL §3.4).

use faer::c64;
use hps_linear::{OutputSet, ValveLinearisation};

use crate::exact::ExactModel;
use hps_metrics::{integrate, spectral_metrics, QuadConfig, SpectralConfig};
use hps_model::Model;
use serde::Serialize;

use crate::response::{frequency_band, DelayedResponse};
use crate::stochastic::{stochastic_linearisation, StochasticLinearisation, StochasticSettings};
use crate::{RoadSpectrum, RoadSummary, StudyError};

/// Which valve linearisation a random-road analysis uses.
#[derive(Clone, Debug, PartialEq)]
pub enum ValveChoice {
    /// The stochastic fixed point at the road analysed (the default).
    StochasticAtRoad(StochasticSettings),
    /// A given linearisation (e.g. one fixed point reused at other speeds).
    Fixed(ValveLinearisation),
}

impl Default for ValveChoice {
    fn default() -> Self {
        ValveChoice::StochasticAtRoad(StochasticSettings::default())
    }
}

/// Spectral statistics of one axle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpectralAxle {
    pub name: String,
    /// Static tyre load F_t0, N.
    pub static_load_n: f64,
    /// Standard deviation of the dynamic tyre force, N.
    pub force_sigma_n: f64,
    /// Dynamic load coefficient σ_F / F_t0, %.
    pub dlc_percent: f64,
    /// Gaussian fourth-power road-stress factor 1 + 6 DLC² + 3 DLC⁴, dimensionless.
    pub road_stress_factor: f64,
}

/// Spectral DLSC of one axle group.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpectralGroup {
    pub name: String,
    pub axles: Vec<String>,
    /// DLSC of each wheel station of the group, %: in the order of `axles`
    /// for the half vehicle; for a full one each named axle's left and
    /// right wheel (`Model::group_stations`).
    pub dlsc_percent_per_axle: Vec<f64>,
    /// The largest of them (for two axles they are equal), %.
    pub dlsc_percent: f64,
}

/// Lateral load transfer of one axle of a full vehicle (MODEL §6):
/// `LLT = (F_L − F_R) / (F_L0 + F_R0)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LateralTransfer {
    pub axle: String,
    /// Static value `(F_L0 − F_R0) / (F_L0 + F_R0)`, %.
    pub static_percent: f64,
    /// Standard deviation of the dynamic part on the road, %.
    pub sigma_percent: f64,
}

/// Spectral load-sharing metrics of one design on one road.
#[derive(Clone, Debug, Serialize)]
pub struct SpectralLoadSharing {
    pub vehicle: String,
    pub road: RoadSummary,
    /// How the valves were linearised.
    pub valve_description: String,
    /// Equivalent valve resistance per unit, Pa s/m³.
    pub valve_resistance_pa_s_per_m3: Vec<f64>,
    /// The fixed point, when the valves were linearised at this road.
    pub stochastic: Option<StochasticLinearisation>,
    pub axles: Vec<SpectralAxle>,
    /// Unit names, in the order of `valve_flow_sigma_m3_per_s`.
    pub units: Vec<String>,
    /// Valve-flow standard deviation per unit under this linearisation, m³/s.
    pub valve_flow_sigma_m3_per_s: Vec<f64>,
    pub groups: Vec<SpectralGroup>,
    /// Lateral load transfer of each axle (full vehicle; empty for the half).
    pub lateral_transfer: Vec<LateralTransfer>,
    /// True if every quadrature met its tolerance.
    pub quadrature_converged: bool,
    /// Integrand evaluations used (all quadratures), for the record.
    pub quadrature_evaluations: usize,
}

/// Spectral DLC and DLSC of `model` on `road` (see the module docs). `quad`
/// sets the quadrature of the metrics (the fixed point has its own).
///
/// # Errors
/// Those of the fixed point, the linearisation, the frequency response and
/// the metrics.
pub fn spectral_load_sharing(
    model: &Model,
    road: &RoadSpectrum,
    valve: &ValveChoice,
    quad: &QuadConfig,
) -> Result<SpectralLoadSharing, StudyError> {
    let (equivalent, stochastic) = match valve {
        ValveChoice::StochasticAtRoad(s) => {
            let fp = stochastic_linearisation(model, road, s)?;
            (fp.equivalent.clone(), Some(fp))
        }
        ValveChoice::Fixed(v) => (v.equivalent(model)?, None),
    };
    let valve = equivalent.valve();
    let outputs = OutputSet {
        valve_flows: true,
        ..OutputSet::default()
    };
    let exact = ExactModel::with_equivalent(model, &equivalent, outputs, None)?;
    let na = model.axles.len();
    let nu = model.units.len();
    let mut resp = DelayedResponse::new(exact.evaluator()?, model, road)?;
    let band = frequency_band(road)?;
    let ns = resp.n_sources();
    let config = SpectralConfig {
        band,
        n_extra: 0,
        n_sources: ns,
        hints_hz: resp.hints_hz(&band),
        quad: quad.clone(),
    };
    let static_all: Vec<f64> = model.axles.iter().map(|a| a.f_t0).collect();
    let no = na + nu;
    let mut all = vec![c64::new(0.0, 0.0); no * ns];
    // Full vehicle: the wheel pairs (left, right station) of each axle.
    let pairs = model.axle_wheels();
    let np = pairs.len();

    // Per-axle statistics and the valve flows in one quadrature: every axle
    // is treated as one group, whose group-level DLS fields are not used.
    let per_axle = {
        let cfg = SpectralConfig {
            n_extra: nu,
            ..config.clone()
        };
        spectral_metrics(
            &static_all,
            &cfg,
            |f| road.psd(f),
            |f, h, extra| {
                resp.eval(f, &mut all);
                for s in 0..ns {
                    let a = &all[s * no..(s + 1) * no];
                    h[s * na..(s + 1) * na].copy_from_slice(&a[..na]);
                    extra[s * nu..(s + 1) * nu].copy_from_slice(&a[na..]);
                }
            },
        )
        .map_err(|e| resp.explain(e))?
    };
    let mut converged = per_axle.status.converged;
    let mut evals = per_axle.status.n_evals;

    let mut groups = Vec::new();
    for g in &model.vehicle.groups {
        let idx: Vec<usize> = model.group_stations(&g.axles);
        let loads: Vec<f64> = idx.iter().map(|&i| static_all[i]).collect();
        let m = spectral_metrics(
            &loads,
            &config,
            |f| road.psd(f),
            |f, h, _| {
                resp.eval(f, &mut all);
                let n = idx.len();
                for s in 0..ns {
                    for (hk, &i) in h[s * n..(s + 1) * n].iter_mut().zip(&idx) {
                        *hk = all[s * no + i];
                    }
                }
            },
        )
        .map_err(|e| resp.explain(e))?;
        converged &= m.status.converged;
        evals += m.status.n_evals;
        groups.push(SpectralGroup {
            name: g.name.clone(),
            axles: g.axles.clone(),
            dlsc_percent_per_axle: m.axles.iter().map(|a| a.dlsc_percent).collect(),
            dlsc_percent: m.max_dlsc_percent,
        });
    }
    // The lateral transfers in a quadrature of their own: on identical
    // tracks a symmetric truck has none, and a variance that is zero to
    // rounding cannot meet a relative tolerance, so these channels also
    // have an absolute one (σ to 1e-7 of the axle load).
    let lateral = if np > 0 {
        let q = integrate(
            |f, out: &mut [f64]| {
                resp.eval(f, &mut all);
                let g = road.psd(f);
                out.iter_mut().for_each(|o| *o = 0.0);
                for s in 0..ns {
                    let a = &all[s * no..(s + 1) * no];
                    for (o, &(l, r)) in out.iter_mut().zip(&pairs) {
                        *o += ((a[l] - a[r]) / (static_all[l] + static_all[r])).norm_sqr() * g;
                    }
                }
            },
            np,
            band.f_min_hz(),
            band.f_max_hz(),
            &config.hints_hz,
            &QuadConfig {
                abs_tol: 1e-14,
                ..quad.clone()
            },
        )
        .map_err(|e| resp.explain(e))?;
        converged &= q.status.converged;
        evals += q.status.n_evals;
        q.values
    } else {
        Vec::new()
    };
    if let Some(e) = resp.error.take() {
        return Err(StudyError::Frf(e));
    }

    Ok(SpectralLoadSharing {
        vehicle: model.vehicle.name.clone(),
        road: road.summary(),
        valve_description: valve.describe(),
        valve_resistance_pa_s_per_m3: equivalent.units().to_vec(),
        stochastic,
        axles: model
            .axles
            .iter()
            .zip(&per_axle.axles)
            .map(|(a, m)| SpectralAxle {
                name: a.name.clone(),
                static_load_n: a.f_t0,
                force_sigma_n: m.force_sigma_n,
                dlc_percent: m.dlc_percent,
                road_stress_factor: m.road_stress_factor,
            })
            .collect(),
        units: model.units.iter().map(|u| u.name.clone()).collect(),
        valve_flow_sigma_m3_per_s: per_axle
            .extra
            .iter()
            .map(|c| c.variance.max(0.0).sqrt())
            .collect(),
        groups,
        lateral_transfer: pairs
            .iter()
            .zip(&lateral)
            .enumerate()
            .map(|(a, (&(l, r), v))| LateralTransfer {
                axle: model.vehicle.axles[a].name.clone(),
                static_percent: 100.0 * (static_all[l] - static_all[r])
                    / (static_all[l] + static_all[r]),
                sigma_percent: 100.0 * v.max(0.0).sqrt(),
            })
            .collect(),
        quadrature_converged: converged,
        quadrature_evaluations: evals,
    })
}
