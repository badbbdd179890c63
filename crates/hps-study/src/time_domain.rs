//! Time-domain load-sharing metrics on a seeded ISO 8608 road (MODEL §3.9,
//! §3.10), for the nonlinear model (`hps_sim::simulate`) or for its linear
//! model integrated on the same road.
//!
//! Protocol: the front axle starts at road position 0 at t = 0 on a flat
//! road; the profile (analysed length D, components at the bin midpoints of
//! width 1/D) is faded in over the first `ramp_in_s` of travel; the analysed
//! window starts `settling_s` after the last axle has passed the ramp and
//! lasts D/V, so every axle crosses exactly D metres of full profile. Samples
//! at `sample_rate_hz` (200 Hz); the window starts on a sample.
//!
//! The linear run integrates `ẋ = A x + B z_r` with the road heights under
//! each axle and outputs `y = C x + D z_r + E ż_r` (the E term carries the
//! tyre damping's `c_t ż_r`, zero in the paper's fixture), plus the static
//! tyre loads. It uses no `max(0, ·)`: a linear tyre pulls.

use std::convert::Infallible;

use hps_linear::{linearise, OutputSet, ValveLinearisation};
use hps_metrics::{lateral_transfer, time_domain_metrics};
use hps_model::Model;
use hps_ode::{
    integrate, Method, OdeSystem, SampleClock, SampleObserver, Settings, Status, Tolerance,
};
use hps_road::{
    AxleInputs, Band, Coherence, RandomRoadSpec, RoadClass, RoadInput, RoadProfile, Speed,
};
use hps_sim::{random_road_inputs, simulate, RunStatus, SimSettings};
use serde::Serialize;

use crate::error::positive;
use crate::{LateralTransfer, RoadSpectrum, RoadSummary, StudyError};

/// The random-road protocol of MODEL §3.9. Defaults in brackets.
#[derive(Clone, Debug, PartialEq)]
pub struct RandomRoadProtocol {
    pub class: RoadClass,
    /// Wavenumber band, cycles/m.
    pub band: Band,
    pub speed: Speed,
    /// Coherence of the two tracks of a full vehicle's road (MODEL §6;
    /// synthesised by [`TwoTrackRoad`]); the half vehicle runs on one.
    pub coherence: Coherence,
    /// Seed of the phase generator.
    pub seed: u64,
    /// Analysed length D, m [1000].
    pub length_m: f64,
    /// Ramp-in duration, s [3].
    pub ramp_in_s: f64,
    /// Settling time between the last axle leaving the ramp and the window, s [3].
    pub settling_s: f64,
    /// Sampling rate, Hz [200].
    pub sample_rate_hz: f64,
}

impl RandomRoadProtocol {
    /// The default protocol on `road` with the given seed.
    pub fn new(road: &RoadSpectrum, seed: u64) -> Self {
        RandomRoadProtocol {
            class: road.class,
            band: road.band,
            speed: road.speed,
            coherence: road.coherence.clone(),
            seed,
            length_m: 1000.0,
            ramp_in_s: 3.0,
            settling_s: 3.0,
            sample_rate_hz: 200.0,
        }
    }

    /// The road's spectrum (for the matching spectral analysis).
    pub fn spectrum(&self) -> RoadSpectrum {
        RoadSpectrum::new(self.class, self.band, self.speed, self.coherence.clone())
    }

    fn validate(&self) -> Result<(), StudyError> {
        positive(
            "length_m",
            self.length_m,
            "a positive analysed length D in m",
        )?;
        positive(
            "ramp_in_s",
            self.ramp_in_s,
            "a positive ramp-in duration in s",
        )?;
        if !(self.settling_s.is_finite() && self.settling_s >= 0.0) {
            return Err(StudyError::Setting {
                field: "settling_s",
                value: self.settling_s,
                expected: "a non-negative settling time in s",
            });
        }
        positive(
            "sample_rate_hz",
            self.sample_rate_hz,
            "a positive sampling rate in Hz",
        )
    }
}

/// Which model is driven.
#[derive(Clone, Debug)]
pub enum Dynamics {
    /// The nonlinear model (`hps_sim::simulate`); the protocol's sampling rate
    /// replaces `sample_rate_hz` of the settings.
    Nonlinear(SimSettings),
    /// The linear model under this valve linearisation, integrated with
    /// DOP853 at rtol 1e-7 (atol 1e-10 m, m/s; × A_p for oil volumes
    /// and flows), largest step a quarter period of the road's highest
    /// frequency, 20 ms at most.
    Linear(ValveLinearisation),
}

/// Time-domain statistics of one axle over the analysed window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeAxle {
    pub name: String,
    /// Static tyre load F_t0, N.
    pub static_load_n: f64,
    /// Mean tyre force, N.
    pub mean_force_n: f64,
    /// Standard deviation of the tyre force, N.
    pub std_force_n: f64,
    /// σ_F / F_t0, %.
    pub dlc_percent: f64,
    /// Largest and smallest tyre force, N.
    pub peak_force_n: f64,
    pub min_force_n: f64,
}

/// Time-domain DLSC of one axle group over the analysed window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimeGroup {
    pub name: String,
    pub axles: Vec<String>,
    /// Largest DLSC of the group's axles, %.
    pub dlsc_percent: f64,
    /// Static load-sharing coefficient n F̄_i / Σ F̄_k per axle, dimensionless.
    pub lsc: Vec<f64>,
}

/// Time-domain load sharing of one design on one seeded road.
#[derive(Clone, Debug, Serialize)]
pub struct TimeDomainLoadSharing {
    pub vehicle: String,
    /// `nonlinear`, or `linear, ` and the valve linearisation.
    pub dynamics: String,
    pub road: RoadSummary,
    pub seed: u64,
    /// Analysed length D, m.
    pub length_m: f64,
    /// Start of the analysed window, s, and its duration D/V, s.
    pub window_start_s: f64,
    pub window_s: f64,
    pub n_samples: usize,
    /// True if the run reached the end of the window; otherwise `axles` and
    /// `groups` are empty and `status` says why.
    pub finished: bool,
    pub status: String,
    /// When a run that did not finish stopped, s (None if it finished);
    /// `status` says how it ended.
    pub stopped_at_s: Option<f64>,
    pub axles: Vec<TimeAxle>,
    pub groups: Vec<TimeGroup>,
    /// Lateral load transfer of each axle (full vehicle; empty for the half):
    /// the static value and the standard deviation over the window.
    pub lateral_transfer: Vec<LateralTransfer>,
    /// Highest conductor Reynolds number per conductor over the whole run
    /// (nonlinear runs only; empty for linear ones), dimensionless.
    pub max_reynolds: Vec<f64>,
    /// Womersley number of each conductor at its flow's RMS frequency
    /// (nonlinear runs only), dimensionless (see hps-sim's `Summary`).
    pub flow_womersley: Vec<f64>,
    /// Lowest absolute oil pressure P1 per unit over the whole run (nonlinear only), Pa.
    pub min_p1_abs_pa: Vec<f64>,
    /// The run's warnings (Reynolds above 2300, cavitation, lift-off, stroke limits).
    pub warnings: Vec<String>,
}

/// DLC, DLSC and run diagnostics of `model` on the seeded road of `protocol`.
///
/// # Errors
/// Invalid protocol, road synthesis, linearisation or integrator settings.
/// A run that stops early is not an error (see [`TimeDomainLoadSharing::finished`]).
pub fn time_domain_load_sharing(
    model: &Model,
    protocol: &RandomRoadProtocol,
    dynamics: &Dynamics,
) -> Result<TimeDomainLoadSharing, StudyError> {
    protocol.validate()?;
    let v = protocol.speed.mps();
    let spec = RandomRoadSpec {
        class: protocol.class,
        band: protocol.band,
        length: protocol.length_m,
        seed: protocol.seed,
    };
    let inputs = random_road_inputs(
        model,
        &spec,
        &protocol.coherence,
        protocol.speed,
        protocol.ramp_in_s,
    )?;
    let last = inputs.axle_positions().iter().copied().fold(0.0, f64::max);
    let fs = protocol.sample_rate_hz;
    let first = ((protocol.ramp_in_s + last / v + protocol.settling_s) * fs - 1e-9).ceil() as usize;
    let n = (protocol.length_m / v * fs).round() as usize;
    if n < 2 {
        return Err(StudyError::Setting {
            field: "length_m",
            value: protocol.length_m,
            expected: "an analysed length of at least two samples at this speed and rate",
        });
    }
    let t_end = (first + n - 1) as f64 / fs;

    let mut out = TimeDomainLoadSharing {
        vehicle: model.vehicle.name.clone(),
        dynamics: String::new(),
        road: protocol.spectrum().summary(),
        seed: protocol.seed,
        length_m: protocol.length_m,
        window_start_s: first as f64 / fs,
        window_s: protocol.length_m / v,
        n_samples: n,
        finished: false,
        status: String::new(),
        stopped_at_s: None,
        axles: Vec::new(),
        groups: Vec::new(),
        lateral_transfer: Vec::new(),
        max_reynolds: Vec::new(),
        flow_womersley: Vec::new(),
        min_p1_abs_pa: Vec::new(),
        warnings: Vec::new(),
    };
    let forces: Option<Vec<Vec<f64>>> = match dynamics {
        Dynamics::Nonlinear(settings) => {
            out.dynamics = "nonlinear".into();
            let settings = SimSettings {
                sample_rate_hz: fs,
                ..settings.clone()
            };
            let run = simulate(model, &inputs, t_end, &settings, &mut |_| {})?;
            out.max_reynolds = run.summary.max_reynolds.iter().map(|r| r.0).collect();
            out.flow_womersley = run
                .summary
                .flow_frequency_womersley
                .iter()
                .map(|r| r.1)
                .collect();
            out.min_p1_abs_pa = run.summary.min_p1_abs.iter().map(|p| p.0).collect();
            out.warnings = run.warnings(model, &settings);
            let h = &run.histories.tyre_force;
            match &run.status {
                RunStatus::Finished if h.iter().all(|f| f.len() >= first + n) => {
                    out.status = "finished".into();
                    Some(h.iter().map(|f| f[first..first + n].to_vec()).collect())
                }
                RunStatus::Finished => {
                    // Finished, yet a sample is missing (an output could not
                    // be evaluated there): the window is incomplete.
                    out.status = "finished with samples missing from the analysed window".into();
                    out.stopped_at_s = Some(run.histories.time.last().copied().unwrap_or(0.0));
                    None
                }
                other => {
                    out.status = other.to_string();
                    out.stopped_at_s = other.stopped_at();
                    None
                }
            }
        }
        Dynamics::Linear(valve) => {
            out.dynamics = format!("linear, {}", valve.describe());
            let f_max_hz = protocol.band.n_max() * v;
            match linear_run(model, valve, &inputs, first, n, fs, f_max_hz)? {
                Ok(f) => {
                    out.status = "finished".into();
                    Some(f)
                }
                Err((status, t)) => {
                    out.status = status;
                    out.stopped_at_s = Some(t);
                    None
                }
            }
        }
    };
    let Some(forces) = forces else {
        return Ok(out);
    };
    out.finished = true;
    let static_all: Vec<f64> = model.axles.iter().map(|a| a.f_t0).collect();
    // Per-axle statistics: all axles as one group (its group fields unused).
    let all = time_domain_metrics(&forces, &static_all)?;
    out.axles = model
        .axles
        .iter()
        .zip(&all.axles)
        .map(|(a, m)| TimeAxle {
            name: a.name.clone(),
            static_load_n: a.f_t0,
            mean_force_n: m.mean_force_n,
            std_force_n: m.std_force_n,
            dlc_percent: m.dlc_percent,
            peak_force_n: m.peak_force_n,
            min_force_n: m.min_force_n,
        })
        .collect();
    for g in &model.vehicle.groups {
        let idx: Vec<usize> = model.group_stations(&g.axles);
        let f: Vec<&[f64]> = idx.iter().map(|&i| forces[i].as_slice()).collect();
        let loads: Vec<f64> = idx.iter().map(|&i| static_all[i]).collect();
        let m = time_domain_metrics(&f, &loads)?;
        out.groups.push(TimeGroup {
            name: g.name.clone(),
            axles: g.axles.clone(),
            dlsc_percent: m.max_dlsc_percent,
            lsc: m.axles.iter().map(|a| a.lsc).collect(),
        });
    }
    for (axle, (l, r)) in model.vehicle.axles.iter().zip(model.axle_wheels()) {
        let t = lateral_transfer(&forces[l], &forces[r], [static_all[l], static_all[r]])?;
        out.lateral_transfer.push(LateralTransfer {
            axle: axle.name.clone(),
            static_percent: 100.0 * t.static_fraction,
            sigma_percent: 100.0 * t.sigma_fraction,
        });
    }
    Ok(out)
}

/// `ẋ = A x + B z_r(t)` with the road under each axle; A and B row-major.
struct LinearDriven<'a, R> {
    n: usize,
    a: Vec<f64>,
    b: Vec<f64>,
    road: &'a AxleInputs<R>,
    inputs: Vec<RoadInput>,
}

impl<R: RoadProfile> OdeSystem for LinearDriven<'_, R> {
    type Error = Infallible;
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Infallible> {
        self.road
            .inputs_into(t, &mut self.inputs)
            .expect("buffer sized to the axles");
        let (n, m) = (x.len(), self.inputs.len());
        for (i, d) in dx.iter_mut().enumerate() {
            let a = &self.a[i * n..(i + 1) * n];
            let b = &self.b[i * m..(i + 1) * m];
            *d = a.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()
                + b.iter()
                    .zip(&self.inputs)
                    .map(|(b, u)| b * u.height)
                    .sum::<f64>();
        }
        Ok(())
    }
}

/// How and when a linear run stopped early: the integrator status and the time, s.
type Stopped = (String, f64);

/// Total tyre forces of the linear model at samples `first .. first + n`
/// (rate `fs`), or the integrator's status and time if it stopped early;
/// `f_max_hz` is the road's highest frequency.
fn linear_run<R: RoadProfile>(
    model: &Model,
    valve: &ValveLinearisation,
    inputs: &AxleInputs<R>,
    first: usize,
    n: usize,
    fs: f64,
    f_max_hz: f64,
) -> Result<Result<Vec<Vec<f64>>, Stopped>, StudyError> {
    let lin = linearise(model, valve, OutputSet::tyre_forces_only())?;
    let ss = &lin.state_space;
    let (c, d, e) = (ss.c(), ss.d(), ss.e());
    let na = model.axles.len();
    let dim = ss.n_states();
    let atol = hps_sim::state_atol(model, 1e-10);
    let settings = Settings {
        rtol: Tolerance::Scalar(1e-7),
        atol: Tolerance::PerComponent(atol),
        // The linear model is smooth, so the 8th-order pair takes about half
        // the evaluations of Dormand–Prince here (measured on the study's
        // road runs: 58-90 k against 118-148 k). Its steps reach about 12 ms.
        // The step limit only guards against stepping over road content: a
        // quarter period of the band's highest frequency (20 ms for 12.5 Hz,
        // 0.5 cycles/m at 90 km/h), 20 ms at most; the ramp ends are
        // breakpoints.
        max_step: (0.25 / f_max_hz).min(2e-2),
        ..Settings::for_method(Method::Dop853)
    };
    let row_major = |x: &faer::Mat<f64>| -> Vec<f64> {
        (0..x.nrows())
            .flat_map(|i| (0..x.ncols()).map(move |j| x[(i, j)]))
            .collect()
    };
    let mut sys = LinearDriven {
        n: dim,
        a: row_major(ss.a()),
        b: row_major(ss.b()),
        road: inputs,
        inputs: vec![RoadInput::default(); na],
    };
    let mut forces = vec![Vec::with_capacity(n); na];
    let mut buf = vec![RoadInput::default(); na];
    let static_all: Vec<f64> = model.axles.iter().map(|a| a.f_t0).collect();
    let clock = SampleClock::uniform(first as f64 / fs, 1.0 / fs, n)
        .map_err(|e| StudyError::Integrator(e.to_string()))?;
    // The clock's last time, so that rounding cannot leave it beyond the end.
    let t_end = *clock.times().last().expect("n >= 2 samples");
    let outcome = {
        let mut obs = SampleObserver::new(clock, |t: f64, x: &[f64]| {
            inputs
                .inputs_into(t, &mut buf)
                .expect("buffer sized to the axles");
            for (i, f) in forces.iter_mut().enumerate() {
                let mut y = static_all[i];
                for (k, xk) in x.iter().enumerate() {
                    y += c[(i, k)] * xk;
                }
                for (j, u) in buf.iter().enumerate() {
                    y += d[(i, j)] * u.height + e[(i, j)] * u.velocity;
                }
                f.push(y);
            }
        });
        integrate(
            &mut sys,
            0.0,
            &vec![0.0; dim],
            t_end,
            &inputs.breakpoints(0.0, t_end),
            &settings,
            &mut obs,
        )
        .map_err(|e| StudyError::Integrator(e.to_string()))?
    };
    if outcome.status != Status::Finished || forces[0].len() != n {
        return Ok(Err((format!("{:?}", outcome.status), outcome.t)));
    }
    Ok(Ok(forces))
}
