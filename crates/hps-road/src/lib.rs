//! Road inputs for hps: profiles `z(x)` with exact slopes, ISO 8608 spectra, and the delayed input under each axle.
//!
//! A road is a height profile `z(x)` (m) along the distance `x` (m) with its
//! slope `dz/dx` (m/m), behind the [`RoadProfile`] trait:
//! - [`SpeedBump`]: `z = H/2 (1 − cos(2π x / L_b))` on `[0, L_b]`;
//! - [`RandomRoad`]: an ISO 8608 random road ([`RoadClass`], [`Band`]),
//!   synthesised as a seeded sum of cosines with random phase, tabulated by FFT
//!   and evaluated by cubic Hermite interpolation;
//! - [`MeasuredRoad`]: `distance_m,height_m` points parsed from CSV text,
//!   monotone-cubic interpolated;
//! - [`TwoTrackRoad`]: left and right tracks of an ISO 8608 road with a
//!   [`Coherence`] (isotropic, one, or a table; MODEL.md §6);
//! - [`RampIn`]: any profile faded in over a distance;
//! - [`Flat`].
//!
//! [`AxleInputs`] turns a profile, a [`Speed`] and the axle positions into the
//! road height and road velocity under every axle at time `t` (exact
//! wheelbase delays), and lists the breakpoint times where those inputs have
//! kinks, for the integrator.
//!
//! Everything is SI: m, s, m/s, cycles/m, Hz. km/h appears only in
//! [`Speed::from_kmh`]. The crate does no IO: a CSV road is parsed from a `&str`.

mod axle;
mod bump;
mod coherence;
mod error;
mod hermite;
mod iso8608;
mod measured;
mod ramp;
mod random;
mod speed;
mod two_track;

pub use axle::{AxleInputs, RoadInput};
pub use bump::SpeedBump;
pub use coherence::Coherence;
pub use error::{CsvError, RoadError};
pub use iso8608::{Band, RoadClass, N0};
pub use measured::MeasuredRoad;
pub use ramp::RampIn;
pub use random::{Component, RandomRoad, RandomRoadSpec, DEFAULT_LENGTH};
pub use speed::Speed;
pub use two_track::TwoTrackRoad;

/// A road height profile along the travelled distance.
///
/// `x` is the longitudinal position on the road (m), increasing in the
/// direction of travel. Implementations are total: every finite `x` gives a
/// finite height; a non-finite `x` gives NaN.
pub trait RoadProfile {
    /// Road height `z(x)` (m, positive up) and slope `dz/dx` (m/m, its exact
    /// derivative) at `x` (m), together: every profile computes both from
    /// the same interpolation or formula.
    fn height_and_slope(&self, x: f64) -> (f64, f64);

    /// Road height `z(x)` (m, positive up).
    fn height(&self, x: f64) -> f64 {
        self.height_and_slope(x).0
    }

    /// Road slope `dz/dx` (m/m) at `x` (m).
    fn slope(&self, x: f64) -> f64 {
        self.height_and_slope(x).1
    }

    /// Positions (m), sorted, where the profile's slope or curvature jumps
    /// (the integrator should restart when an axle passes one). Default: none.
    fn kinks(&self) -> Vec<f64> {
        Vec::new()
    }
}

/// An optional profile: `None` is a flat road (e.g. the other track of a
/// one-sided bump).
impl<R: RoadProfile> RoadProfile for Option<R> {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        match self {
            Some(r) => r.height_and_slope(x),
            None if x.is_finite() => (0.0, 0.0),
            None => (f64::NAN, f64::NAN),
        }
    }
    fn kinks(&self) -> Vec<f64> {
        self.as_ref().map(|r| r.kinks()).unwrap_or_default()
    }
}

impl<R: RoadProfile + ?Sized> RoadProfile for &R {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        (**self).height_and_slope(x)
    }
    fn kinks(&self) -> Vec<f64> {
        (**self).kinks()
    }
}

impl<R: RoadProfile + ?Sized> RoadProfile for Box<R> {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        (**self).height_and_slope(x)
    }
    fn kinks(&self) -> Vec<f64> {
        (**self).kinks()
    }
}

/// A flat road: `z = 0` everywhere.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Flat;

impl RoadProfile for Flat {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        if x.is_finite() {
            (0.0, 0.0)
        } else {
            (f64::NAN, f64::NAN)
        }
    }
}
