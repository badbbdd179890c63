//! The step loop shared by both pairs: error test, PI step-size control, breakpoints and recovery from non-finite trial steps.

use crate::dense::Interpolant;
use crate::dop853::Dop853;
use crate::dopri5::Dopri5;
use crate::observer::{AcceptedStep, Control, Observer};
use crate::pair::{eval, Pair};
use crate::settings::{Method, Settings, SettingsError};
use crate::system::OdeSystem;

/// How a run ended. None of these is an error: invalid input is reported as
/// an [`IntegrationError`] before any step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// `t_end` was reached.
    Finished,
    /// The observer returned [`Control::Stop`].
    StoppedByObserver,
    /// [`Settings::max_steps`] step attempts were made before `t_end`.
    MaxStepsReached,
    /// The step size fell below `4 ε max(|t0|, |t_end|)` (time resolution of
    /// `f64`), e.g. because the right-hand side stayed non-finite or the problem
    /// is too stiff for the tolerance.
    StepTooSmall,
}

/// Work counters of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected trial steps (error test failed or right-hand side not finite).
    pub rejected: u64,
    /// Of the rejected steps, those rejected because the right-hand side was
    /// not finite.
    pub nonfinite_rejections: u64,
    /// Right-hand-side evaluations, including those for initial-step estimates.
    pub rhs_evaluations: u64,
    /// Breakpoints landed on (each one restarts the method).
    pub restarts: u64,
}

impl Stats {
    /// Step attempts, accepted plus rejected (what [`Settings::max_steps`] limits).
    pub fn attempts(&self) -> u64 {
        self.accepted + self.rejected
    }
}

/// The result of a run that started.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// How the run ended.
    pub status: Status,
    /// Time reached (s): `t_end` if finished, else the end of the last accepted step.
    pub t: f64,
    /// State at `t`.
    pub y: Vec<f64>,
    /// Work counters.
    pub stats: Stats,
    /// Size of the last accepted step (s; 0 if none).
    pub last_step: f64,
}

/// Invalid input, or a hard failure of the right-hand side.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IntegrationError<E> {
    /// A setting is out of range.
    #[error("invalid integrator settings")]
    Settings(#[from] SettingsError),
    /// `dim()` is zero.
    #[error("the system has dimension 0: nothing to integrate")]
    EmptySystem,
    /// `y0` has the wrong length.
    #[error("initial state y0 has {found} components but the system has dimension {dim}")]
    InitialStateLength {
        /// Length given.
        found: usize,
        /// The system's dimension.
        dim: usize,
    },
    /// A component of `y0` is not finite.
    #[error("initial state y0[{index}] = {value} is not finite")]
    NonFiniteInitialState {
        /// Component index.
        index: usize,
        /// The value given.
        value: f64,
    },
    /// The time span is not finite or not increasing.
    #[error("time span t0 = {t0} s, t_end = {t_end} s is invalid: expected finite times (s) with t_end > t0")]
    TimeSpan {
        /// Start (s).
        t0: f64,
        /// End (s).
        t_end: f64,
    },
    /// A breakpoint is not finite or the list is not sorted.
    #[error("breakpoint [{index}] = {value} s is invalid: breakpoints must be finite and sorted non-decreasing (s)")]
    Breakpoint {
        /// Index in the list.
        index: usize,
        /// The value given (s).
        value: f64,
    },
    /// The right-hand side is not finite at an accepted state (the initial
    /// state or a breakpoint), where a smaller step cannot help.
    #[error("the right-hand side is not finite at the accepted state at t = {t} s")]
    NonFiniteDerivative {
        /// Time (s).
        t: f64,
    },
    /// The right-hand side returned an error.
    #[error("the right-hand side failed at t = {t} s")]
    Rhs {
        /// Time of the failing evaluation (s); it may belong to a trial stage.
        t: f64,
        /// The system's error.
        #[source]
        source: E,
    },
}

/// Integrates `system` from `(t0, y0)` to `t_end` (s, `t_end > t0`).
///
/// `breakpoints` (s) must be sorted (duplicates allowed); those inside
/// `(t0, t_end)` are landed on exactly and the method restarts at each: the
/// FSAL derivative is discarded and re-evaluated at the breakpoint, the
/// controller history is reset and the step is re-estimated. Breakpoints
/// closer than the time resolution to `t0`, `t_end` or the previous one are
/// merged with it.
///
/// `observer` sees the initial state and every accepted step (with dense
/// output) and may stop the run. Invalid input is an `Err` before any step; a
/// right-hand-side `Err` aborts with its time; every other ending is a
/// [`Status`] in the [`Outcome`].
///
/// All work storage is allocated before the first step; the step loop does
/// not allocate.
pub fn integrate<S, O>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    breakpoints: &[f64],
    settings: &Settings,
    observer: &mut O,
) -> Result<Outcome, IntegrationError<S::Error>>
where
    S: OdeSystem + ?Sized,
    O: Observer + ?Sized,
{
    let n = system.dim();
    if n == 0 {
        return Err(IntegrationError::EmptySystem);
    }
    if y0.len() != n {
        return Err(IntegrationError::InitialStateLength {
            found: y0.len(),
            dim: n,
        });
    }
    if let Some((index, &value)) = y0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(IntegrationError::NonFiniteInitialState { index, value });
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(IntegrationError::TimeSpan { t0, t_end });
    }
    let mut prev = f64::NEG_INFINITY;
    for (index, &value) in breakpoints.iter().enumerate() {
        if !(value.is_finite() && value >= prev) {
            return Err(IntegrationError::Breakpoint { index, value });
        }
        prev = value;
    }
    settings.validate(n)?;
    match settings.method {
        Method::DormandPrince54 => {
            run::<Dopri5, S, O>(system, t0, y0, t_end, breakpoints, settings, observer)
        }
        Method::Dop853 => {
            run::<Dop853, S, O>(system, t0, y0, t_end, breakpoints, settings, observer)
        }
    }
}

/// The step loop of [`integrate`] with the pair `P`, on validated input.
fn run<P, S, O>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    breakpoints: &[f64],
    settings: &Settings,
    observer: &mut O,
) -> Result<Outcome, IntegrationError<S::Error>>
where
    P: Pair,
    S: OdeSystem + ?Sized,
    O: Observer + ?Sized,
{
    let n = y0.len();
    // Time resolution: steps below this cannot advance t reliably.
    let h_min = (4.0 * f64::EPSILON * t0.abs().max(t_end.abs())).max(f64::MIN_POSITIVE);
    let expo1 = 1.0 / f64::from(P::ORDER) - P::BETA_WEIGHT * settings.beta;
    let grow_limit = 1.0 / settings.max_factor;
    let shrink_limit = 1.0 / settings.min_factor;

    let mut w = Work::<P>::new(y0);
    let mut stats = Stats::default();
    let mut t = t0;

    if !eval(system, t, &w.y, w.pair.f0_mut(), &mut stats)? {
        return Err(IntegrationError::NonFiniteDerivative { t });
    }
    system.accepted(t, &w.y, w.pair.f0());
    if observer.start(t0, &w.y) == Control::Stop {
        return Ok(w.finish(Status::StoppedByObserver, t, stats, 0.0));
    }

    // Next segment end: the first breakpoint clearly after t and clearly
    // before t_end, else t_end.
    let mut bp_index = 0;
    let mut next_segment = |t: f64| -> (f64, bool) {
        while bp_index < breakpoints.len() && breakpoints[bp_index] <= t + h_min {
            bp_index += 1;
        }
        match breakpoints.get(bp_index) {
            Some(&b) if b < t_end - h_min => (b, true),
            _ => (t_end, false),
        }
    };
    let (mut seg_end, mut seg_is_breakpoint) = next_segment(t);

    let mut h = match settings.initial_step {
        Some(h) => h,
        None => initial_step(system, t, t_end, &mut w, settings, &mut stats)?,
    };
    let mut facold: f64 = 1e-4;
    let mut rejected_last = false;
    let mut last_step = 0.0;

    loop {
        if stats.attempts() >= settings.max_steps {
            return Ok(w.finish(Status::MaxStepsReached, t, stats, last_step));
        }
        h = h.min(settings.max_step);
        if h < h_min {
            return Ok(w.finish(Status::StepTooSmall, t, stats, last_step));
        }
        // Land exactly on the segment end if it is within 1 % of reach
        // (Hairer's rule), never exceeding max_step.
        let remaining = seg_end - t;
        let lands = remaining <= 1.01 * h && remaining <= settings.max_step;
        if lands {
            h = remaining;
        }
        let t_new = if lands { seg_end } else { t + h };

        let trial = w
            .pair
            .attempt(system, t, h, t_new, &w.y, &mut w.y1, settings, &mut stats)?;
        // A passed error test still needs a finite new state (a right-hand
        // side may stay finite where the state overflowed) and the step's
        // completion (the end derivative and, for DOP853, the dense-output
        // stages) to be finite.
        let err = match trial {
            Some(e) if e.is_finite() && e > 1.0 => Some(e),
            Some(_) if !w.y1.iter().all(|v| v.is_finite()) => None,
            Some(e) if e.is_finite() => w
                .pair
                .complete(system, t, h, t_new, &w.y, &w.y1, &mut w.coeffs, &mut stats)?
                .then_some(e),
            _ => None,
        };
        let Some(err) = err else {
            stats.rejected += 1;
            stats.nonfinite_rejections += 1;
            h *= settings.nonfinite_factor;
            rejected_last = true;
            continue;
        };

        let fac11 = err.powf(expo1);
        if err <= 1.0 {
            let fac = (fac11 / facold.powf(settings.beta) / settings.safety)
                .clamp(grow_limit, shrink_limit);
            let mut h_new = h / fac;
            facold = err.max(1e-4);
            stats.accepted += 1;

            std::mem::swap(&mut w.y, &mut w.y1);
            w.pair.hand_over(); // FSAL
            let at_breakpoint = lands && seg_is_breakpoint;
            let control = observer.step(&AcceptedStep {
                t_old: t,
                t_new,
                y_new: &w.y,
                interpolant: Interpolant {
                    t_old: t,
                    t_new,
                    n,
                    coeffs: &w.coeffs,
                    y_new: &w.y,
                },
                at_breakpoint,
            });
            t = t_new;
            last_step = h;
            if control == Control::Stop {
                return Ok(w.finish(Status::StoppedByObserver, t, stats, last_step));
            }
            system.accepted(t, &w.y, w.pair.f0());
            if rejected_last {
                // Do not grow right after a rejection (Hairer).
                h_new = h_new.min(h);
            }
            rejected_last = false;
            if lands {
                if !at_breakpoint {
                    return Ok(w.finish(Status::Finished, t, stats, last_step));
                }
                // Restart: the input's derivative jumps here, so neither the
                // FSAL stage nor the controller history is valid.
                stats.restarts += 1;
                if !eval(system, t, &w.y, w.pair.f0_mut(), &mut stats)? {
                    return Err(IntegrationError::NonFiniteDerivative { t });
                }
                system.accepted(t, &w.y, w.pair.f0());
                (seg_end, seg_is_breakpoint) = next_segment(t);
                facold = 1e-4;
                let h_init = initial_step(system, t, t_end, &mut w, settings, &mut stats)?;
                h_new = h_new.min(h_init);
            }
            h = h_new;
        } else {
            h /= shrink_limit.min(fac11 / settings.safety);
            stats.rejected += 1;
            rejected_last = true;
        }
    }
}

/// Work storage of one run, allocated once.
struct Work<P> {
    n: usize,
    y: Vec<f64>,
    y1: Vec<f64>,
    /// Dense-output coefficients `y_old, c1 … cm`, each of length `n`.
    coeffs: Vec<f64>,
    pair: P,
}

impl<P: Pair> Work<P> {
    fn new(y0: &[f64]) -> Self {
        let n = y0.len();
        Self {
            n,
            y: y0.to_vec(),
            y1: vec![0.0; n],
            coeffs: vec![0.0; (1 + P::DENSE_TERMS) * n],
            pair: P::new(n),
        }
    }

    fn finish(self, status: Status, t: f64, stats: Stats, last_step: f64) -> Outcome {
        Outcome {
            status,
            t,
            y: self.y,
            stats,
            last_step,
        }
    }
}

/// Initial step estimate at `(t, y, f0)` (Hairer's `hinit`, with RMS norms as
/// in Hairer–Nørsett–Wanner §II.4, for the pair's order), capped by
/// `max_step` and by `t_end − t`. Uses the pair's scratch vectors.
fn initial_step<P: Pair, S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    t_end: f64,
    w: &mut Work<P>,
    settings: &Settings,
    stats: &mut Stats,
) -> Result<f64, IntegrationError<S::Error>> {
    let n = w.n;
    let y = &w.y;
    let (ys, k2, f0) = w.pair.scratch();
    let cap = settings.max_step.min(t_end - t);
    let scale = |i: usize, y: f64| settings.atol.at(i) + settings.rtol.at(i) * y.abs();
    let (mut d0, mut d1) = (0.0, 0.0);
    for i in 0..n {
        let sc = scale(i, y[i]);
        d0 += (y[i] / sc).powi(2);
        d1 += (f0[i] / sc).powi(2);
    }
    let d0 = (d0 / n as f64).sqrt();
    let d1 = (d1 / n as f64).sqrt();
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(cap);

    // Explicit Euler probe; shrink it if it leaves the model's domain.
    let mut finite = false;
    for _ in 0..30 {
        for i in 0..n {
            ys[i] = y[i] + h0 * f0[i];
        }
        if eval(system, t + h0, ys, k2, stats)? {
            finite = true;
            break;
        }
        h0 *= 0.1;
    }
    if !finite {
        return Ok(h0);
    }
    let mut d2 = 0.0;
    for i in 0..n {
        d2 += ((k2[i] - f0[i]) / scale(i, y[i])).powi(2);
    }
    let d2 = (d2 / n as f64).sqrt() / h0;
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dmax).powf(1.0 / f64::from(P::ORDER))
    };
    Ok((100.0 * h0).min(h1).min(cap))
}
