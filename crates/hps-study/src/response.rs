//! The road-to-output response of a linear model with the exact wheelbase
//! delays, `H_i(f) = Σ_j G_ij(j2πf) e^{−j2πf τ_j}` (`τ_j = x_j / V`), evaluated
//! by the reusable [`FrfEvaluator`] of hps-frf (exact for every conductor
//! law: see [`crate::exact`]).

use std::f64::consts::PI;

use faer::{c64, Mat};
use hps_frf::{FrfError, FrfEvaluator, FrfScratch};
use hps_metrics::FrequencyBand;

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
    /// The first evaluation error, if any (the quadrature closures cannot return one).
    pub(crate) error: Option<FrfError>,
}

impl DelayedResponse {
    /// `delays_s[j]` is the delay of input j (axle j), s.
    pub(crate) fn new(evaluator: FrfEvaluator, delays_s: Vec<f64>) -> Result<Self, StudyError> {
        let g = Mat::zeros(evaluator.outputs().len(), evaluator.inputs().len());
        let shifts = vec![c64::new(1.0, 0.0); delays_s.len()];
        Ok(DelayedResponse {
            scratch: evaluator.scratch(),
            evaluator,
            delays_s,
            g,
            shifts,
            error: None,
        })
    }

    /// Writes `H_i(f)` for every output `i` into `out[..n_outputs]` (unit of
    /// the output per m of road). On failure writes NaN and keeps the error.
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
        for (i, o) in out.iter_mut().enumerate().take(self.g.nrows()) {
            *o = (0..self.g.ncols())
                .map(|j| self.g[(i, j)] * self.shifts[j])
                .sum();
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
