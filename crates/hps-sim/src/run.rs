//! One simulation run: settings, the ODE wrapper, the sampling observer and
//! the summary of events.

use std::cell::RefCell;
use std::rc::Rc;

use hps_model::conductor::QUASI_STEADY_WOMERSLEY_LIMIT;
use hps_model::{ConductorDynamics, ConductorFriction, Internals, Model, ModelError, P_ATM};
use hps_ode::{
    integrate, AcceptedStep, Control, IntegrationError, Observer, Settings, Status, Tolerance,
};
use hps_road::{
    AxleInputs, Coherence, RampIn, RandomRoad, RandomRoadSpec, RoadInput, RoadProfile, Speed,
    SpeedBump, TwoTrackRoad,
};

use crate::weighting::Weighting;

/// Laminar-to-turbulent Reynolds number above which the Hagen–Poiseuille
/// conductor law no longer holds (MODEL.md §3.5).
pub const REYNOLDS_LIMIT: f64 = hps_model::conductor::LAMINAR_REYNOLDS_LIMIT;

/// Settings of a run. Defaults in brackets.
#[derive(Clone, Debug)]
pub struct SimSettings {
    /// Relative tolerance of the integrator [1e-7].
    pub rtol: f64,
    /// Absolute tolerance scale [1e-9]: m for positions, rad, m/s …; the
    /// conductor volume and flow states use it times the piston area.
    pub atol: f64,
    /// Largest step, s [5e-3]: well below the wheel-hop period.
    pub max_step: f64,
    /// Output sampling rate, Hz [200].
    pub sample_rate_hz: f64,
    /// Absolute P1 below which a run warns of cavitation, Pa [20 kPa].
    pub cavitation_margin_pa: f64,
    /// Fraction of V30 left at which a run stops as bottomed out [0.01].
    pub gas_margin: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            rtol: 1e-7,
            atol: 1e-9,
            max_step: 5e-3,
            sample_rate_hz: 200.0,
            cavitation_margin_pa: 20e3,
            gas_margin: 0.01,
        }
    }
}

/// A failure that prevents a run (bad settings or input), not a physical outcome.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("{field} = {value}: expected {expected}")]
    Setting {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("road input: {0}")]
    Road(#[from] hps_road::RoadError),
    #[error("integrator: {0}")]
    Integrator(String),
    /// The sample sink failed (for example a full disk) at `time`, s.
    #[error("output failed at t = {time:.3} s: {source}")]
    Output { time: f64, source: SinkError },
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Reached the end time.
    Finished,
    /// A gas volume ran out (less than `gas_margin` of V30 left) at `time`, s.
    GasBottomedOut { unit: String, time: f64 },
    /// The integrator could not continue at `time`, s.
    IntegratorFailed { time: f64, reason: String },
}

impl RunStatus {
    /// True if the run reached its end time; any other status means the
    /// histories stop early and no result may be computed from them.
    pub fn is_finished(&self) -> bool {
        matches!(self, RunStatus::Finished)
    }

    /// The time at which a run that did not finish stopped, s (None if it
    /// finished).
    pub fn stopped_at(&self) -> Option<f64> {
        match self {
            RunStatus::Finished => None,
            RunStatus::GasBottomedOut { time, .. } | RunStatus::IntegratorFailed { time, .. } => {
                Some(*time)
            }
        }
    }
}

impl std::fmt::Display for RunStatus {
    /// How the run ended, without the time (see [`RunStatus::stopped_at`]):
    /// `finished`, `GasBottomedOut (unit M)` or
    /// `IntegratorFailed (MaxStepsReached)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunStatus::Finished => write!(f, "finished"),
            RunStatus::GasBottomedOut { unit, .. } => write!(f, "GasBottomedOut (unit {unit})"),
            RunStatus::IntegratorFailed { reason, .. } => {
                write!(f, "IntegratorFailed ({reason})")
            }
        }
    }
}

/// Something a run noticed, with the time it happened (to step resolution).
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    LiftOff {
        axle: String,
        time: f64,
    },
    TouchDown {
        axle: String,
        time: f64,
    },
    StrokeLimit {
        unit: String,
        time: f64,
        stroke_m: f64,
    },
}

/// Summary values of a run (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Highest Reynolds number per conductor, and when.
    pub max_reynolds: Vec<(f64, f64)>,
    /// Per conductor: the flow's RMS (mean zero-crossing) frequency
    /// `f_c = σ(q̇) / (2π σ(q))` over the sampled run, Hz, and the Womersley
    /// number at it, `α = r √(2π f_c ρ / μ)`: where the line works.
    pub flow_frequency_womersley: Vec<(f64, f64)>,
    /// Lowest absolute P1 per unit, Pa, and when.
    pub min_p1_abs: Vec<(f64, f64)>,
    /// Smallest fraction of V30 left per unit.
    pub min_gas_fraction: Vec<f64>,
    /// Peak tyre force per axle, N, and when.
    pub peak_tyre_force: Vec<(f64, f64)>,
    /// Integrator statistics: accepted and rejected steps, rhs evaluations.
    pub steps_accepted: u64,
    pub steps_rejected: u64,
    pub rhs_evaluations: u64,
}

/// Sampled time histories, `[channel][sample]`, SI, absolute values.
#[derive(Clone, Debug, Default)]
pub struct Histories {
    pub time: Vec<f64>,
    pub road_height: Vec<Vec<f64>>,
    pub tyre_force: Vec<Vec<f64>>,
    pub strut_force: Vec<Vec<f64>>,
    pub stroke: Vec<Vec<f64>>,
    pub p3_abs: Vec<Vec<f64>>,
    pub p1: Vec<Vec<f64>>,
    pub valve_flow: Vec<Vec<f64>>,
    pub conductor_flow: Vec<Vec<f64>>,
    pub reynolds: Vec<Vec<f64>>,
    /// Full state at each sample (for tests and restarts).
    pub state: Vec<Vec<f64>>,
}

/// One output sample, as a run hands it to its [`SampleSink`] (SI,
/// absolute values as in [`Histories`]).
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Time, s.
    pub time: f64,
    /// Road height under each axle, m.
    pub road_height: &'a [f64],
    /// Every internal variable at the sample (tyre forces, strokes, pressures, flows).
    pub internals: &'a Internals,
    /// Reynolds number of each conductor's flow.
    pub reynolds: &'a [f64],
    /// The model's full state (ODE state and weighting states).
    pub state: &'a [f64],
}

/// Why a sink refused a sample (for example a full disk): the run stops.
pub type SinkError = Box<dyn std::error::Error + Send + Sync>;

/// Where a run's samples go as they are computed: collected in memory
/// ([`Histories`]), or streamed (a file writer, a decimated figure), so
/// memory need not grow with the length of the run.
pub trait SampleSink {
    /// Receives the next sample (samples come in time order, at the
    /// settings' rate from t = 0). An error stops the run, and
    /// [`simulate_into`] returns it as [`SimError::Output`].
    fn sample(&mut self, s: &Sample<'_>) -> Result<(), SinkError>;
}

impl Histories {
    /// Empty histories for a model, with room for `n_samples` samples.
    pub fn with_capacity(model: &Model, n_samples: usize) -> Histories {
        let chans = |k: usize| vec![Vec::with_capacity(n_samples); k];
        let (na, nu, nc) = (model.axles.len(), model.units.len(), model.conductors.len());
        Histories {
            time: Vec::with_capacity(n_samples),
            road_height: chans(na),
            tyre_force: chans(na),
            strut_force: chans(nu),
            stroke: chans(nu),
            p3_abs: chans(nu),
            p1: chans(nu),
            valve_flow: chans(nu),
            conductor_flow: chans(nc),
            reynolds: chans(nc),
            state: Vec::with_capacity(n_samples),
        }
    }
}

impl SampleSink for Histories {
    fn sample(&mut self, s: &Sample<'_>) -> Result<(), SinkError> {
        let ws = s.internals;
        self.time.push(s.time);
        for (a, r) in s.road_height.iter().enumerate() {
            self.road_height[a].push(*r);
            self.tyre_force[a].push(ws.tyre_force[a]);
        }
        for u in 0..self.stroke.len() {
            self.strut_force[u].push(ws.strut_force[u]);
            self.stroke[u].push(ws.stroke[u]);
            self.p3_abs[u].push(ws.p3_abs[u]);
            self.p1[u].push(ws.p1[u]);
            self.valve_flow[u].push(ws.valve_flow[u]);
        }
        for (c, q) in ws.conductor_flow.iter().enumerate() {
            self.conductor_flow[c].push(*q);
            self.reynolds[c].push(s.reynolds[c]);
        }
        self.state.push(s.state.to_vec());
        Ok(())
    }
}

/// How a run ended and what it noticed, without its samples (which went
/// to a [`SampleSink`]).
#[derive(Clone, Debug)]
pub struct RunReport {
    pub status: RunStatus,
    pub events: Vec<Event>,
    pub summary: Summary,
    /// Number of samples handed to the sink.
    pub samples: usize,
}

impl RunReport {
    /// Human-readable warnings; see [`SimResult::warnings`].
    pub fn warnings(&self, model: &Model, settings: &SimSettings) -> Vec<String> {
        warnings(&self.status, &self.events, &self.summary, model, settings)
    }
}

/// The result of a run: status, histories, events and summary.
#[derive(Clone, Debug)]
pub struct SimResult {
    pub status: RunStatus,
    pub histories: Histories,
    pub events: Vec<Event>,
    pub summary: Summary,
}

impl SimResult {
    /// Human-readable warnings (Reynolds above 2300, cavitation margin, lift-off,
    /// stroke limits), each naming what and when.
    pub fn warnings(&self, model: &Model, settings: &SimSettings) -> Vec<String> {
        warnings(&self.status, &self.events, &self.summary, model, settings)
    }
}

fn warnings(
    status: &RunStatus,
    events: &[Event],
    summary: &Summary,
    model: &Model,
    settings: &SimSettings,
) -> Vec<String> {
    {
        let mut w = Vec::new();
        for (c, &(re, t)) in summary.max_reynolds.iter().enumerate() {
            let law = &model.conductors[c].law;
            if re > REYNOLDS_LIMIT && law.friction == ConductorFriction::Laminar {
                w.push(format!(
                    "conductor {}: Reynolds number reached {re:.0} at t = {t:.3} s, above {REYNOLDS_LIMIT}: the laminar (Hagen-Poiseuille) law no longer holds (try --conductor-friction all-regime)",
                    model.conductors[c].name
                ));
            }
        }
        for (c, &(f, alpha)) in summary.flow_frequency_womersley.iter().enumerate() {
            let law = &model.conductors[c].law;
            if alpha > QUASI_STEADY_WOMERSLEY_LIMIT && law.dynamics != ConductorDynamics::Unsteady {
                w.push(format!(
                    "conductor {}: the flow's RMS frequency {f:.2} Hz gives a Womersley number {alpha:.2}, above {QUASI_STEADY_WOMERSLEY_LIMIT}: the {} law misses the frequency-dependent friction (try --conductor-dynamics unsteady)",
                    model.conductors[c].name,
                    law.dynamics.name()
                ));
            }
        }
        for (u, &(p, t)) in summary.min_p1_abs.iter().enumerate() {
            if p < settings.cavitation_margin_pa {
                w.push(format!(
                    "unit {}: oil pressure P1 fell to {:.1} kPa absolute at t = {t:.3} s (below the {:.0} kPa cavitation margin)",
                    model.units[u].name,
                    p * 1e-3,
                    settings.cavitation_margin_pa * 1e-3
                ));
            }
        }
        for e in events {
            match e {
                Event::LiftOff { axle, time } => {
                    w.push(format!("axle {axle}: tyre lifted off at t = {time:.3} s"))
                }
                Event::StrokeLimit {
                    unit,
                    time,
                    stroke_m,
                } => w.push(format!(
                    "unit {unit}: stroke {:.1} mm left the stroke limits at t = {time:.3} s",
                    stroke_m * 1e3
                )),
                Event::TouchDown { .. } => {}
            }
        }
        if let RunStatus::GasBottomedOut { unit, time } = status {
            w.push(format!(
                "unit {unit}: gas volume ran out at t = {time:.3} s; the run stopped there"
            ));
        }
        if let RunStatus::IntegratorFailed { time, reason } = status {
            w.push(format!(
                "the integrator stopped at t = {time:.3} s: {reason}"
            ));
        }
        w
    }
}

/// The model driven by a road: the ODE the integrator sees.
struct Driven<'a, R> {
    model: &'a Model,
    road: &'a AxleInputs<R>,
    /// The workspace of every evaluation (boxed, so that exchanging it with
    /// `end` moves two pointers).
    ws: Rc<RefCell<Box<Internals>>>,
    /// For the integrator's copy: the internals of the last evaluation at a
    /// step's end point (t_new, y_new), exchanged out of `ws` when the
    /// integrator says so ([`hps_ode::OdeSystem::end_point_evaluated`]) and
    /// shared with the recorder, which reads events and extremes there
    /// without evaluating again.
    end: Option<Rc<RefCell<Box<Internals>>>>,
    inputs: Vec<RoadInput>,
    zr: Vec<f64>,
    zr_dot: Vec<f64>,
    /// The time `zr` and `zr_dot` are for (NaN before the first evaluation).
    road_t: f64,
    /// The unsteady-friction states, stepped exactly outside the ODE
    /// (shared with the recorder, which reads them between accepted points).
    weighting: Rc<RefCell<Weighting>>,
    /// The model's full state (ODE state + weighting states).
    full: Vec<f64>,
}

impl<'a, R: RoadProfile> Driven<'a, R> {
    fn new(
        model: &'a Model,
        road: &'a AxleInputs<R>,
        ws: Rc<RefCell<Box<Internals>>>,
        weighting: Rc<RefCell<Weighting>>,
    ) -> Self {
        let na = model.axles.len();
        let n = model.n_states();
        Driven {
            model,
            road,
            ws,
            end: None,
            inputs: vec![RoadInput::default(); na],
            zr: vec![0.0; na],
            zr_dot: vec![0.0; na],
            road_t: f64::NAN,
            weighting,
            full: vec![0.0; n],
        }
    }

    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        // Dormand–Prince evaluates its last two stages at the same time.
        if t != self.road_t {
            self.road
                .inputs_into(t, &mut self.inputs)
                .expect("buffer sized to the axles");
            for (i, r) in self.inputs.iter().enumerate() {
                self.zr[i] = r.height;
                self.zr_dot[i] = r.velocity;
            }
            self.road_t = t;
        }
        let n_ode = x.len();
        if n_ode == self.full.len() {
            self.full.copy_from_slice(x);
            return self
                .model
                .rhs(x, &self.zr, &self.zr_dot, &mut self.ws.borrow_mut(), dx);
        }
        self.full[..n_ode].copy_from_slice(x);
        self.weighting
            .borrow()
            .states_at(t, x, &mut self.full[n_ode..]);
        // The ODE state ends where the weighting states begin, so `dx` takes
        // the model's derivative without them.
        self.model.rhs(
            &self.full,
            &self.zr,
            &self.zr_dot,
            &mut self.ws.borrow_mut(),
            dx,
        )
    }
}

impl<R: RoadProfile> hps_ode::OdeSystem for Driven<'_, R> {
    type Error = ModelError;
    fn dim(&self) -> usize {
        self.model.n_states() - self.weighting.borrow().len()
    }
    fn accepted(&mut self, t: f64, y: &[f64], dy: &[f64]) {
        self.weighting.borrow_mut().advance(t, y, dy);
    }
    fn end_point_evaluated(&mut self) {
        if let Some(end) = &self.end {
            let (mut ws, mut end) = (self.ws.borrow_mut(), end.borrow_mut());
            std::mem::swap(&mut *ws, &mut *end);
            ws.exchange_warm_start(&mut end);
        }
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), ModelError> {
        match self.eval(t, x, dx) {
            // A trial stage that empties a gas volume is outside the model's
            // domain: reject it (the integrator shrinks the step). A real
            // bottoming-out is caught by the observer's gas margin first.
            Err(ModelError::GasExhausted { .. }) => {
                dx.iter_mut().for_each(|v| *v = f64::NAN);
                Ok(())
            }
            other => other,
        }
    }
}

struct Recorder<'a, R> {
    /// The recorder's own copy of the driven model, for the samples.
    sys: Driven<'a, R>,
    /// The internals at the last accepted step's end point (see [`Driven::end`]).
    last: Rc<RefCell<Box<Internals>>>,
    settings: &'a SimSettings,
    next_sample: usize,
    dt: f64,
    n_samples: usize,
    buf: Vec<f64>,
    dx: Vec<f64>,
    /// Where the samples go, how many went, and the error that stopped it.
    sink: &'a mut dyn SampleSink,
    samples: usize,
    /// The sample time and error of a sink that refused a sample.
    sink_error: Option<(f64, SinkError)>,
    /// The sample time and error where the model could not be evaluated.
    sample_error: Option<(f64, String)>,
    /// Scratch: Reynolds number per conductor at a sample.
    reynolds: Vec<f64>,
    events: Vec<Event>,
    lifted: Vec<bool>,
    beyond_limit: Vec<bool>,
    summary: Summary,
    bottomed: Option<(String, f64)>,
    /// Per conductor: Σ q², Σ q̇² (sample differences) and the last sample.
    flow_moments: Vec<(f64, f64, Option<f64>)>,
    progress: &'a mut dyn FnMut(f64),
    t_end: f64,
}

impl<R: RoadProfile> Recorder<'_, R> {
    /// Tracks extremes and events at time `t` from the internals `ws`.
    fn observe(&mut self, t: f64, ws: &Internals) {
        let m = self.sys.model;
        for (c, q) in ws.conductor_flow.iter().enumerate() {
            let re = m.reynolds(c, *q);
            if re > self.summary.max_reynolds[c].0 {
                self.summary.max_reynolds[c] = (re, t);
            }
        }
        for (u, up) in m.units.iter().enumerate() {
            let p = ws.p1[u] + P_ATM;
            if p < self.summary.min_p1_abs[u].0 {
                self.summary.min_p1_abs[u] = (p, t);
            }
            let frac = (up.gas.v30() - ws.gas_dv[u]) / up.gas.v30();
            self.summary.min_gas_fraction[u] = self.summary.min_gas_fraction[u].min(frac);
            if frac < self.settings.gas_margin && self.bottomed.is_none() {
                self.bottomed = Some((up.name.clone(), t));
            }
            if let Some([lo, hi]) = up.stroke_limits {
                let s = ws.stroke[u];
                let out = s < lo || s > hi;
                if out && !self.beyond_limit[u] {
                    self.events.push(Event::StrokeLimit {
                        unit: up.name.clone(),
                        time: t,
                        stroke_m: s,
                    });
                }
                self.beyond_limit[u] = out;
            }
        }
        for (a, ax) in m.axles.iter().enumerate() {
            let f = ws.tyre_force[a];
            if f > self.summary.peak_tyre_force[a].0 {
                self.summary.peak_tyre_force[a] = (f, t);
            }
            if ws.lifted_off[a] != self.lifted[a] {
                self.events.push(if ws.lifted_off[a] {
                    Event::LiftOff {
                        axle: ax.name.clone(),
                        time: t,
                    }
                } else {
                    Event::TouchDown {
                        axle: ax.name.clone(),
                        time: t,
                    }
                });
                self.lifted[a] = ws.lifted_off[a];
            }
        }
    }

    /// Evaluates the outputs at sample time `t`, state `x`, tracks events and
    /// extremes there, and hands them to the sink.
    fn sample(&mut self, t: f64, x: &[f64]) {
        if self.sink_error.is_some() || self.sample_error.is_some() {
            return;
        }
        let mut dx = std::mem::take(&mut self.dx);
        let r = self.sys.eval(t, x, &mut dx);
        self.dx = dx;
        if let Err(e) = r {
            // No sample may go missing: the run stops here, as failed.
            self.sample_error = Some((t, e.to_string()));
            return;
        }
        let shared = Rc::clone(&self.sys.ws);
        let ws = shared.borrow();
        self.observe(t, &ws);
        let m = self.sys.model;
        for (c, q) in ws.conductor_flow.iter().enumerate() {
            self.reynolds[c] = m.reynolds(c, *q);
            let (sq, dsq, last) = &mut self.flow_moments[c];
            *sq += q * q;
            if let Some(p) = *last {
                *dsq += ((q - p) / self.dt).powi(2);
            }
            *last = Some(*q);
        }
        let sample = Sample {
            time: t,
            road_height: &self.sys.zr,
            internals: &ws,
            reynolds: &self.reynolds,
            state: &self.sys.full,
        };
        match self.sink.sample(&sample) {
            Ok(()) => self.samples += 1,
            Err(e) => self.sink_error = Some((t, e)),
        }
    }
}

impl<R: RoadProfile> Observer for Recorder<'_, R> {
    fn start(&mut self, t0: f64, y0: &[f64]) -> Control {
        if self.n_samples > 0 && (t0 - 0.0).abs() < 1e-15 {
            self.sample(t0, y0);
            self.next_sample = 1;
        }
        Control::Continue
    }

    fn step(&mut self, step: &AcceptedStep<'_>) -> Control {
        while self.next_sample < self.n_samples {
            // The last sample time k·dt may exceed t_end by an ulp
            // (k·(1/fs) against k/fs): it is t_end.
            let ts = (self.next_sample as f64 * self.dt).min(self.t_end);
            if ts > step.t_new {
                break;
            }
            let mut buf = std::mem::take(&mut self.buf);
            step.interpolant.eval(ts, &mut buf);
            self.sample(ts, &buf);
            self.buf = buf;
            self.next_sample += 1;
        }
        // Events and extremes also at every step end, between samples, from
        // the integrator's own last evaluation (at t_new, y_new).
        let last = Rc::clone(&self.last);
        self.observe(step.t_new, &last.borrow());
        (self.progress)(step.t_new / self.t_end);
        if self.bottomed.is_some() || self.sink_error.is_some() || self.sample_error.is_some() {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// Absolute tolerance per state: `atol` for the mechanical states (m, rad,
/// m/s, rad/s) and `atol` times the smallest piston area for the oil volume
/// and flow states, so every state is controlled on its natural scale.
pub fn state_atol(model: &Model, atol: f64) -> Vec<f64> {
    let area = model
        .units
        .iter()
        .map(|u| u.area)
        .fold(f64::INFINITY, f64::min);
    (0..model.n_states())
        .map(|i| atol * if model.layout.is_volume(i) { area } else { 1.0 })
        .collect()
}

/// Number of samples a run of `t_end` s at `sample_rate_hz` produces
/// (t = 0 included), if it finishes.
pub fn sample_count(t_end: f64, sample_rate_hz: f64) -> usize {
    (t_end / (1.0 / sample_rate_hz) + 1e-9).floor() as usize + 1
}

/// Runs the model from its static equilibrium at t = 0 to `t_end` (s) over
/// the given road, sampling at `settings.sample_rate_hz` from t = 0, and
/// collects every history in memory.
/// `progress` receives the fraction done (for a progress bar; pass `&mut |_| {}`).
pub fn simulate<R: RoadProfile>(
    model: &Model,
    road: &AxleInputs<R>,
    t_end: f64,
    settings: &SimSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    let n = if t_end.is_finite() && settings.sample_rate_hz.is_finite() {
        sample_count(t_end.max(0.0), settings.sample_rate_hz.max(0.0)).min(1 << 24)
    } else {
        0
    };
    let mut h = Histories::with_capacity(model, n);
    let r = simulate_into(model, road, t_end, settings, &mut h, progress)?;
    Ok(SimResult {
        status: r.status,
        histories: h,
        events: r.events,
        summary: r.summary,
    })
}

/// [`simulate`] with the samples handed to `sink` as they are computed
/// (memory does not grow with the run's length).
pub fn simulate_into<R: RoadProfile>(
    model: &Model,
    road: &AxleInputs<R>,
    t_end: f64,
    settings: &SimSettings,
    sink: &mut dyn SampleSink,
    progress: &mut dyn FnMut(f64),
) -> Result<RunReport, SimError> {
    let check = |field: &'static str, v: f64, expected: &'static str| -> Result<(), SimError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(SimError::Setting {
                field,
                value: v,
                expected,
            })
        }
    };
    check("t_end", t_end, "a positive duration in s")?;
    check("rtol", settings.rtol, "a positive relative tolerance")?;
    check("atol", settings.atol, "a positive absolute tolerance")?;
    check("max_step", settings.max_step, "a positive step in s")?;
    check(
        "sample_rate_hz",
        settings.sample_rate_hz,
        "a positive rate in Hz",
    )?;
    if road.axle_count() != model.axles.len() {
        return Err(SimError::Setting {
            field: "road axle count",
            value: road.axle_count() as f64,
            expected: "one road input per axle",
        });
    }
    let weighting = Rc::new(RefCell::new(Weighting::new(model)));
    let n = model.n_states() - weighting.borrow().len();
    let mut atol = state_atol(model, settings.atol);
    atol.truncate(n);
    let ode = Settings {
        rtol: Tolerance::Scalar(settings.rtol),
        atol: Tolerance::PerComponent(atol),
        max_step: settings.max_step,
        ..Settings::default()
    };
    let na = model.axles.len();
    let (nu, nc) = (model.units.len(), model.conductors.len());
    let dt = 1.0 / settings.sample_rate_hz;
    let n_samples = sample_count(t_end, settings.sample_rate_hz);
    let last = Rc::new(RefCell::new(Box::new(model.workspace())));
    let mut rec = Recorder {
        sys: Driven::new(
            model,
            road,
            Rc::new(RefCell::new(Box::new(model.workspace()))),
            Rc::clone(&weighting),
        ),
        last: Rc::clone(&last),
        settings,
        next_sample: 0,
        dt,
        n_samples,
        buf: vec![0.0; n],
        dx: vec![0.0; n],
        sink,
        samples: 0,
        sink_error: None,
        sample_error: None,
        reynolds: vec![0.0; nc],
        events: Vec::new(),
        lifted: vec![false; na],
        beyond_limit: vec![false; nu],
        summary: Summary {
            max_reynolds: vec![(0.0, 0.0); nc],
            flow_frequency_womersley: vec![(0.0, 0.0); nc],
            min_p1_abs: vec![(f64::INFINITY, 0.0); nu],
            min_gas_fraction: vec![1.0; nu],
            peak_tyre_force: vec![(f64::NEG_INFINITY, 0.0); na],
            steps_accepted: 0,
            steps_rejected: 0,
            rhs_evaluations: 0,
        },
        bottomed: None,
        flow_moments: vec![(0.0, 0.0, None); nc],
        progress,
        t_end,
    };
    let breakpoints = road.breakpoints(0.0, t_end);
    let x0 = &model.equilibrium()[..n];
    let mut sys = Driven::new(
        model,
        road,
        Rc::new(RefCell::new(Box::new(model.workspace()))),
        weighting,
    );
    sys.end = Some(last);
    let outcome = integrate(&mut sys, 0.0, x0, t_end, &breakpoints, &ode, &mut rec);
    if let Some((time, source)) = rec.sink_error.take() {
        return Err(SimError::Output { time, source });
    }
    let status = match outcome {
        Ok(o) => {
            rec.summary.steps_accepted = o.stats.accepted;
            rec.summary.steps_rejected = o.stats.rejected;
            rec.summary.rhs_evaluations = o.stats.rhs_evaluations;
            match (o.status, rec.bottomed.take()) {
                (_, Some((unit, time))) => RunStatus::GasBottomedOut { unit, time },
                (_, None) if rec.sample_error.is_some() => {
                    let (time, e) = rec.sample_error.take().expect("checked");
                    RunStatus::IntegratorFailed {
                        time,
                        reason: format!(
                            "the model could not be evaluated at the sample t = {time:.6} s: {e}"
                        ),
                    }
                }
                (Status::Finished, None) => RunStatus::Finished,
                (s, None) => RunStatus::IntegratorFailed {
                    time: o.t,
                    reason: format!("{s:?}"),
                },
            }
        }
        Err(IntegrationError::Rhs { t, source }) => RunStatus::IntegratorFailed {
            time: t,
            reason: source.to_string(),
        },
        Err(e) => return Err(SimError::Integrator(e.to_string())),
    };
    let samples = rec.samples;
    for (c, &(sq, dsq, _)) in rec.flow_moments.iter().enumerate() {
        if samples > 1 && sq > 0.0 {
            let rate = (dsq / (samples - 1) as f64).sqrt();
            let f = rate / (sq / samples as f64).sqrt() / (2.0 * std::f64::consts::PI);
            let alpha = model.conductors[c]
                .law
                .womersley(2.0 * std::f64::consts::PI * f);
            rec.summary.flow_frequency_womersley[c] = (f, alpha);
        }
    }
    Ok(RunReport {
        status,
        events: rec.events,
        summary: rec.summary,
        samples,
    })
}

/// The speed-bump protocol of MODEL.md §3.9: the front axle reaches the bump
/// at `lead_in` s (0.5), and the run ends `settle` s (4) after the rear axle
/// leaves it. Returns the axle inputs and the end time, s.
pub fn bump_protocol(
    model: &Model,
    bump: SpeedBump,
    speed: Speed,
    lead_in: f64,
    settle: f64,
) -> Result<(AxleInputs<SpeedBump>, f64), SimError> {
    let positions: Vec<f64> = model.axles.iter().map(|a| a.x).collect();
    let last = positions.iter().cloned().fold(0.0, f64::max);
    let v = speed.mps();
    let t_end = lead_in + (last + bump.length()) / v + settle;
    let inputs = AxleInputs::new(bump, speed, positions, -lead_in * v)?;
    Ok((inputs, t_end))
}

/// The inputs of `model` on the ISO 8608 road of `spec` at `speed`, faded
/// in over the first `ramp_in_s` of travel, the front axle at road position
/// 0 at t = 0: one track, or for a full vehicle on tracks of `coherence`
/// below one the two-track road (MODEL.md §6; its left track is the
/// single-track road bit for bit).
///
/// # Errors
/// Those of the road's synthesis, the ramp and [`AxleInputs::with_tracks`].
pub fn random_road_inputs(
    model: &Model,
    spec: &RandomRoadSpec,
    coherence: &Coherence,
    speed: Speed,
    ramp_in_s: f64,
) -> Result<AxleInputs<RampIn<RandomRoad>>, SimError> {
    let ramp = |r: RandomRoad| RampIn::over_duration(r, 0.0, ramp_in_s, speed);
    let (roads, track) = if model.n_tracks() == 2 && *coherence != Coherence::One {
        let two = TwoTrackRoad::synthesize(spec, coherence)?;
        (
            vec![ramp(two.left)?, ramp(two.right)?],
            model.station_tracks(),
        )
    } else {
        (
            vec![ramp(RandomRoad::synthesize(spec)?)?],
            vec![0; model.axles.len()],
        )
    };
    let positions = model.axles.iter().map(|a| a.x).collect();
    Ok(AxleInputs::with_tracks(
        roads, track, speed, positions, 0.0,
    )?)
}

/// [`bump_protocol`] with the bump under the wheels of one road track only
/// (`Some(0)` left, `Some(1)` right; the other track flat: a one-sided bump
/// of a full vehicle, MODEL.md §6) or under every wheel (`None`).
///
/// # Errors
/// Those of [`bump_protocol`]; [`SimError::Setting`] for a track the
/// vehicle does not have (a half vehicle has one).
pub fn bump_protocol_on_track(
    model: &Model,
    bump: SpeedBump,
    track: Option<usize>,
    speed: Speed,
    lead_in: f64,
    settle: f64,
) -> Result<(AxleInputs<Option<SpeedBump>>, f64), SimError> {
    let (inputs, t_end) = bump_protocol(model, bump, speed, lead_in, settle)?;
    let n = model.axles.len();
    let (roads, tracks) =
        match track {
            None => (vec![Some(bump)], vec![0; n]),
            Some(t) if t < model.n_tracks() && model.n_tracks() == 2 => {
                let mut roads = vec![None, None];
                roads[t] = Some(bump);
                (roads, model.station_tracks())
            }
            Some(t) => return Err(SimError::Setting {
                field: "bump track",
                value: t as f64,
                expected:
                    "0 (left) or 1 (right) on a full-layout vehicle (a half vehicle has one track)",
            }),
        };
    let inputs = AxleInputs::with_tracks(
        roads,
        tracks,
        speed,
        inputs.axle_positions().to_vec(),
        inputs.front_start(),
    )?;
    Ok((inputs, t_end))
}
