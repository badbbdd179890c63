//! Adaptive explicit Runge–Kutta integration (Dormand–Prince 5(4) and DOP853) for the hps time-domain models.
//!
//! The crate solves the initial-value problem
//!
//! ```text
//! dy/dt = f(t, y),   y(t0) = y0,   t0 ≤ t ≤ t_end,
//! ```
//!
//! with one of two embedded pairs ([`Method`]), both with local extrapolation,
//! FSAL, a PI (Gustafsson/Hairer) step-size controller, Hairer's automatic
//! initial step and a continuous extension for dense output:
//! - the Dormand–Prince 5(4) pair (Hairer, Nørsett & Wanner, *Solving ODEs I*,
//!   §II.4–II.6, code `dopri5`): the embedded 4th-order error estimate and
//!   Shampine's 4th-order dense output;
//! - DOP853 (*ibid.* §II.10, code `dop853`): order 8, the combined 5th/3rd-order
//!   error estimate and a 7th-order dense output. On smooth problems at the
//!   tolerances of vehicle simulation (1e-7) it needs about half the
//!   evaluations (hps-study's linear road runs use it). The nonlinear runs
//!   stay on Dormand–Prince: the orifice valves' flow reversals (a square-root
//!   law near zero flow) reject a fifth to a third of its steps, and it took
//!   1.3–1.5 times Dormand–Prince's evaluations there (BENCHMARKS.md).
//!
//! What this crate adds for vehicle simulation, and what the crates checked in
//! `shared/CRATES.md` lacked:
//! - a **maximum step** ([`Settings::max_step`]) so short road features are not
//!   stepped over;
//! - **breakpoints**: times where the input has kinks; every one is landed on
//!   exactly and the integration restarts there (FSAL stage discarded,
//!   derivative re-evaluated, initial step re-estimated);
//! - a trial step whose right-hand side is **not finite** is rejected and shrunk
//!   rather than aborting (an `Err` from the right-hand side does abort);
//! - an [`Observer`] after every accepted step with the dense [`Interpolant`],
//!   so samples at fixed rates ([`SampleClock`]) and events come from
//!   interpolation, not from forced small steps;
//! - the outcome is data: a [`Status`] plus [`Stats`]; invalid input is a typed
//!   error. The step loop does not allocate.
//!
//! Time is in seconds; the state has whatever units the system gives it, and
//! the absolute tolerance is in those units.
//!
//! ```
//! use hps_ode::{integrate, OdeSystem, SampleClock, SampleObserver, Settings, Status};
//!
//! /// dy/dt = −y.
//! struct Decay;
//! impl OdeSystem for Decay {
//!     type Error = std::convert::Infallible;
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error> {
//!         dy[0] = -y[0];
//!         Ok(())
//!     }
//! }
//!
//! // Samples at 200 Hz over [0, 1] s come from the dense output.
//! let mut samples = Vec::new();
//! let clock = SampleClock::uniform(0.0, 1.0 / 200.0, 201).unwrap();
//! let mut observer = SampleObserver::new(clock, |t: f64, y: &[f64]| samples.push((t, y[0])));
//! let settings = Settings::with_tolerances(1e-8, 1e-12);
//! let out = integrate(&mut Decay, 0.0, &[1.0], 1.0, &[], &settings, &mut observer).unwrap();
//! assert_eq!(out.status, Status::Finished);
//! assert_eq!(samples.len(), 201);
//! // Closed form e^(−t), within 10 × rtol.
//! assert!(samples.iter().all(|&(t, y)| (y - (-t).exp()).abs() <= 1e-7 * (-t).exp()));
//! ```

mod dense;
mod dop853;
mod dop853_tableau;
mod dopri5;
mod observer;
mod pair;
mod settings;
mod solver;
mod system;
mod tableau;

pub use dense::Interpolant;
pub use observer::{
    AcceptedStep, Control, NoObserver, Observer, SampleClock, SampleObserver, SampleTimesError,
};
pub use settings::{Method, Settings, SettingsError, Tolerance};
pub use solver::{integrate, IntegrationError, Outcome, Stats, Status};
pub use system::OdeSystem;
