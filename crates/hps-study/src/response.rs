//! The road-to-output response of a linear model with the exact wheelbase
//! delays, `H_i(f) = Σ_j G_ij(j2πf) e^{−j2πf τ_j}` (`τ_j = x_j / V`), evaluated
//! by the reusable [`FrfEvaluator`] of hps-frf (exact for every conductor
//! law: see [`crate::exact`]).
//!
//! A full vehicle on a two-track road (MODEL §6) has the response to each
//! track, `H_s = Σ_{j on s} G_ij e^{−j2πf τ_j}`, and the output spectrum
//! `G_z [H_L H_R] [[1, ρ], [ρ, 1]] [H_L H_R]^H`. With the factor
//! `L = [[1, 0], [ρ, √(1 − ρ²)]]` of that matrix this is the sum over two
//! uncorrelated unit sources of `|h_a|² + |h_b|²`, `h_a = H_L + ρ H_R`,
//! `h_b = √(1 − ρ²) H_R`: the form every quadrature here takes. Identical
//! tracks (ρ ≡ 1) and the half vehicle are one source, `Σ_j` over all inputs.

use std::f64::consts::PI;

use faer::{c64, Mat};
use hps_frf::{FrfError, FrfEvaluator, FrfScratch};
use hps_metrics::FrequencyBand;
use hps_road::Coherence;

use crate::{RoadSpectrum, StudyError};

/// Damping ratio below which a mode's damped frequency becomes a quadrature
/// cut: its peak is narrow enough for an adaptive rule to need the hint.
const HINT_DAMPING_RATIO: f64 = 0.5;

/// A linear model prepared for `H(f)` at any frequency.
pub(crate) struct DelayedResponse {
    evaluator: FrfEvaluator,
    delays_s: Vec<f64>,
    g: Mat<c64>,
    scratch: FrfScratch,
    shifts: Vec<c64>,
    /// Two tracks of less than full coherence: which inputs run on the
    /// right track, the coherence and the speed (m/s); `None`: one source.
    tracks: Option<(Vec<bool>, Coherence, f64)>,
    /// The first evaluation error, if any (the quadrature closures cannot return one).
    pub(crate) error: Option<FrfError>,
}

impl DelayedResponse {
    /// The response of `model`'s evaluator (inputs: the wheel stations) to
    /// `road`: its wheelbase delays and, for a full vehicle, its tracks.
    pub(crate) fn new(
        evaluator: FrfEvaluator,
        model: &hps_model::Model,
        road: &RoadSpectrum,
    ) -> Result<Self, StudyError> {
        road.coherence.clone().validated()?;
        let delays_s = axle_delays(model, road);
        let g = Mat::zeros(evaluator.outputs().len(), evaluator.inputs().len());
        let shifts = vec![c64::new(1.0, 0.0); delays_s.len()];
        let tracks = (model.n_tracks() == 2 && road.coherence != Coherence::One).then(|| {
            let right = (0..delays_s.len())
                .map(|j| model.station_track(j) == 1)
                .collect();
            (right, road.coherence.clone(), road.speed.mps())
        });
        Ok(DelayedResponse {
            scratch: evaluator.scratch(),
            evaluator,
            delays_s,
            g,
            shifts,
            tracks,
            error: None,
        })
    }

    /// Number of uncorrelated unit sources [`DelayedResponse::eval`] writes
    /// a block of responses for: 2 for a full vehicle on tracks of
    /// coherence below one, else 1.
    pub(crate) fn n_sources(&self) -> usize {
        if self.tracks.is_some() {
            2
        } else {
            1
        }
    }

    /// Writes the response of every output `i` to each source `s` into
    /// `out[s n + i]` (`n` outputs; unit of the output per m of road; see
    /// the module docs). On failure writes NaN and keeps the error.
    pub(crate) fn eval(&mut self, f_hz: f64, out: &mut [c64]) {
        let omega = 2.0 * PI * f_hz;
        if let Err(e) = self
            .evaluator
            .eval_with(omega, &mut self.g, &mut self.scratch)
        {
            self.error.get_or_insert(e);
            out.iter_mut()
                .for_each(|v| *v = c64::new(f64::NAN, f64::NAN));
            return;
        }
        for (s, t) in self.shifts.iter_mut().zip(&self.delays_s) {
            *s = c64::from_polar(1.0, -omega * t);
        }
        let n = self.g.nrows();
        match &self.tracks {
            None => {
                for (i, o) in out.iter_mut().enumerate().take(n) {
                    *o = (0..self.g.ncols())
                        .map(|j| self.g[(i, j)] * self.shifts[j])
                        .sum();
                }
            }
            Some((right, coherence, speed)) => {
                let rho = coherence.at(f_hz / speed);
                let rest = (1.0 - rho * rho).max(0.0).sqrt();
                for i in 0..n {
                    let (mut hl, mut hr) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
                    for (j, &r) in right.iter().enumerate() {
                        let v = self.g[(i, j)] * self.shifts[j];
                        if r {
                            hr += v;
                        } else {
                            hl += v;
                        }
                    }
                    out[i] = hl + hr * rho;
                    out[n + i] = hr * rest;
                }
            }
        }
    }

    /// Damped frequencies `|Im λ| / 2π` (Hz) of the lightly damped modes that
    /// lie inside the band: the quadrature's initial cuts.
    pub(crate) fn hints_hz(&self, band: &FrequencyBand) -> Vec<f64> {
        let mut h: Vec<f64> = self
            .evaluator
            .poles()
            .iter()
            .filter(|p| p.im > 0.0 && -p.re / p.norm() < HINT_DAMPING_RATIO)
            .map(|p| p.im / (2.0 * PI))
            .filter(|f| *f > band.f_min_hz() && *f < band.f_max_hz())
            .collect();
        h.sort_by(f64::total_cmp);
        h.dedup();
        h
    }

    /// Turns a metrics error caused by a NaN response into the FRF error behind it.
    pub(crate) fn explain(&mut self, e: hps_metrics::MetricsError) -> StudyError {
        match self.error.take() {
            Some(frf) => StudyError::Frf(frf),
            None => StudyError::Metrics(e),
        }
    }
}

/// The delay of every axle of the model at the road's speed, s.
pub(crate) fn axle_delays(model: &hps_model::Model, road: &RoadSpectrum) -> Vec<f64> {
    model.axles.iter().map(|a| road.delay(a.x)).collect()
}

/// The road band in Hz as the metrics crate's type.
pub(crate) fn frequency_band(road: &RoadSpectrum) -> Result<FrequencyBand, StudyError> {
    let (lo, hi) = road.band_hz();
    Ok(FrequencyBand::new(lo, hi)?)
}

/// The tyre-force response of a full vehicle to each road track at one
/// speed (MODEL §6): `H_s,i(f) = Σ_{j on track s} G_ij(j2πf) e^{−j2πf x_j/V}`,
/// N/m, for every wheel station `i` (`left[i][k]`, `right[i][k]` at
/// `freq_hz[k]`). For a half vehicle `right` is empty (one track).
#[derive(Clone, Debug)]
pub struct TrackResponse {
    /// The wheel stations (outputs), in the model's order.
    pub stations: Vec<String>,
    pub freq_hz: Vec<f64>,
    pub left: Vec<Vec<c64>>,
    pub right: Vec<Vec<c64>>,
}

/// [`TrackResponse`] of `model` under `valve` at `speed` over `grid`.
///
/// # Errors
/// Those of the linearisation and the frequency response.
pub fn track_response(
    model: &hps_model::Model,
    valve: &hps_linear::ValveLinearisation,
    speed: hps_road::Speed,
    grid: &hps_frf::FrequencyGrid,
) -> Result<TrackResponse, StudyError> {
    let exact = crate::ExactModel::new(
        model,
        valve,
        hps_linear::OutputSet::tyre_forces_only(),
        None,
    )?;
    let ev = exact.evaluator_for_grid(grid)?;
    let (no, ni) = (ev.outputs().len(), ev.inputs().len());
    let mut g = Mat::zeros(no, ni);
    let mut scratch = ev.scratch();
    let nt = model.n_tracks();
    let mut h = vec![vec![vec![c64::new(0.0, 0.0); grid.len()]; no]; nt];
    for (k, &f) in grid.freq_hz().iter().enumerate() {
        let omega = 2.0 * PI * f;
        ev.eval_with(omega, &mut g, &mut scratch)?;
        for j in 0..ni {
            let shift = c64::from_polar(1.0, -omega * model.axles[j].x / speed.mps());
            let s = model.station_track(j);
            for (i, hi) in h[s].iter_mut().enumerate() {
                hi[k] += g[(i, j)] * shift;
            }
        }
    }
    let right = if nt == 2 {
        h.pop().unwrap_or_default()
    } else {
        Vec::new()
    };
    let left = h.pop().unwrap_or_default();
    Ok(TrackResponse {
        stations: model.axles.iter().map(|a| a.name.clone()).collect(),
        freq_hz: grid.freq_hz().to_vec(),
        left,
        right,
    })
}
