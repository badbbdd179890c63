//! Observers called after each accepted step, and a sampler that produces outputs at requested times.

use crate::dense::Interpolant;

/// What an observer asks the integrator to do next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on integrating.
    Continue,
    /// Stop now; the run ends with [`crate::Status::StoppedByObserver`] at the
    /// end of the step just reported.
    Stop,
}

/// One accepted step, as shown to an [`Observer`].
#[derive(Debug, Clone, Copy)]
pub struct AcceptedStep<'a> {
    /// Start of the step (s).
    pub t_old: f64,
    /// End of the step (s); exactly a breakpoint or `t_end` when the step
    /// landed on one.
    pub t_new: f64,
    /// The state at `t_new`.
    pub y_new: &'a [f64],
    /// Dense output over `[t_old, t_new]`.
    pub interpolant: Interpolant<'a>,
    /// `true` if `t_new` is a breakpoint (the integrator restarts there).
    pub at_breakpoint: bool,
}

/// Receives the initial state and every accepted step; can stop the run.
///
/// Event detection (tyre lift-off, cavitation) belongs here: look at the sign
/// of an output at `t_old` and `t_new` and locate the crossing on the
/// interpolant. Closures `FnMut(&AcceptedStep) -> Control` are observers.
pub trait Observer {
    /// Called once before the first step with `t0` (s) and `y0`.
    fn start(&mut self, _t0: f64, _y0: &[f64]) -> Control {
        Control::Continue
    }

    /// Called after every accepted step.
    fn step(&mut self, step: &AcceptedStep<'_>) -> Control;
}

/// An observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn step(&mut self, _step: &AcceptedStep<'_>) -> Control {
        Control::Continue
    }
}

impl<F> Observer for F
where
    F: FnMut(&AcceptedStep<'_>) -> Control,
{
    fn step(&mut self, step: &AcceptedStep<'_>) -> Control {
        self(step)
    }
}

/// Invalid list of sample times.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SampleTimesError {
    /// A time is not finite or not greater than the one before it.
    #[error(
        "sample time [{index}] = {value} s is invalid: sample times must be finite and strictly increasing (s)"
    )]
    NotIncreasing {
        /// Index in the list.
        index: usize,
        /// The value given (s).
        value: f64,
    },
    /// A parameter of [`SampleClock::uniform`] is invalid.
    #[error("sample clock {field} = {value} is invalid: expected {expected}")]
    Invalid {
        /// `"t_first"` or `"dt"`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The range and unit expected.
        expected: &'static str,
    },
}

/// Produces the state at a sorted list of times, each exactly once, by
/// interpolating accepted steps (never by shortening them).
///
/// A time equal to `t0` is produced by [`SampleClock::start`]; a time in
/// `(t_old, t_new]` by [`SampleClock::step`] for that step (a time equal to
/// `t_new` takes `y_new` exactly). Times before `t0` or after the end of the
/// run are never produced; [`SampleClock::remaining`] counts those still due.
/// Use it inside your own [`Observer`], or wrap it in a [`SampleObserver`].
#[derive(Debug, Clone)]
pub struct SampleClock {
    times: Vec<f64>,
    next: usize,
    buf: Vec<f64>,
}

impl SampleClock {
    /// A clock for the given times (s), which must be finite and strictly increasing.
    pub fn new(times: Vec<f64>) -> Result<Self, SampleTimesError> {
        let mut prev = f64::NEG_INFINITY;
        for (index, &value) in times.iter().enumerate() {
            if !(value.is_finite() && value > prev) {
                return Err(SampleTimesError::NotIncreasing { index, value });
            }
            prev = value;
        }
        Ok(Self {
            times,
            next: 0,
            buf: Vec::new(),
        })
    }

    /// `count` times `t_first + k dt`, `k = 0 … count−1` (s); each is computed by
    /// multiplication, not accumulation, so e.g. 200 Hz gives `k / 200` to
    /// rounding.
    pub fn uniform(t_first: f64, dt: f64, count: usize) -> Result<Self, SampleTimesError> {
        if !t_first.is_finite() {
            return Err(SampleTimesError::Invalid {
                field: "t_first",
                value: t_first,
                expected: "a finite time (s)",
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SampleTimesError::Invalid {
                field: "dt",
                value: dt,
                expected: "a finite interval > 0 (s)",
            });
        }
        Self::new((0..count).map(|k| t_first + k as f64 * dt).collect())
    }

    /// All requested times (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// How many times have been produced so far.
    pub fn produced(&self) -> usize {
        self.next
    }

    /// How many times are still to be produced.
    pub fn remaining(&self) -> usize {
        self.times.len() - self.next
    }

    /// Handles the initial state: skips times before `t0` (s) and produces a
    /// time equal to `t0` with `y0`. Call it from [`Observer::start`].
    pub fn start(&mut self, t0: f64, y0: &[f64], mut f: impl FnMut(f64, &[f64])) {
        while self.next < self.times.len() && self.times[self.next] < t0 {
            self.next += 1;
        }
        if self.next < self.times.len() && self.times[self.next] == t0 {
            f(t0, y0);
            self.next += 1;
        }
        // Allocate here, before the step loop.
        self.buf.resize(y0.len(), 0.0);
    }

    /// Produces every due time in `(t_old, t_new]` of `step`, calling
    /// `f(t, y(t))` in increasing order. Call it from [`Observer::step`].
    pub fn step(&mut self, step: &AcceptedStep<'_>, mut f: impl FnMut(f64, &[f64])) {
        if self.buf.len() != step.y_new.len() {
            self.buf.resize(step.y_new.len(), 0.0);
        }
        while self.next < self.times.len() {
            let t = self.times[self.next];
            if t > step.t_new {
                break;
            }
            if t == step.t_new {
                f(t, step.y_new);
            } else {
                step.interpolant.eval(t, &mut self.buf);
                f(t, &self.buf);
            }
            self.next += 1;
        }
    }
}

/// An [`Observer`] that only samples: calls `f(t, y(t))` at each time of a
/// [`SampleClock`].
#[derive(Debug, Clone)]
pub struct SampleObserver<F> {
    /// The clock (inspect `produced()` / `remaining()` after the run).
    pub clock: SampleClock,
    /// The callback, given time (s) and state.
    pub f: F,
}

impl<F: FnMut(f64, &[f64])> SampleObserver<F> {
    /// Samples `clock`'s times into `f`.
    pub fn new(clock: SampleClock, f: F) -> Self {
        Self { clock, f }
    }
}

impl<F: FnMut(f64, &[f64])> Observer for SampleObserver<F> {
    fn start(&mut self, t0: f64, y0: &[f64]) -> Control {
        self.clock.start(t0, y0, &mut self.f);
        Control::Continue
    }

    fn step(&mut self, step: &AcceptedStep<'_>) -> Control {
        self.clock.step(step, &mut self.f);
        Control::Continue
    }
}
