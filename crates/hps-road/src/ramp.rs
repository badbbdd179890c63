//! A ramp-in: a profile faded in smoothly over a given distance, with its exact slope.

use std::f64::consts::PI;

use crate::error::{positive, RoadError};
use crate::speed::Speed;
use crate::RoadProfile;

/// `z(x) = w(x) z_inner(x)` with the raised-cosine taper
/// `w = ½ (1 − cos(π (x − x_s)/L))` on `[x_s, x_s + L]`, 0 before, 1 after.
///
/// The slope is exact: `w'(x) z_inner(x) + w(x) z_inner'(x)`. `w` and `w'`
/// are continuous (`w' = 0` at both ends), so height and slope stay
/// continuous; the curvature jumps at `x_s` and `x_s + L`, which are added to
/// the inner profile's kinks.
#[derive(Debug, Clone)]
pub struct RampIn<R> {
    inner: R,
    start: f64,
    length: f64,
}

impl<R: RoadProfile> RampIn<R> {
    /// Fades `inner` in from `start_m` (x_s, m, finite) over `length_m` (L, m, > 0).
    pub fn new(inner: R, start_m: f64, length_m: f64) -> Result<Self, RoadError> {
        if !start_m.is_finite() {
            return Err(RoadError::NotFinite {
                field: "ramp-in start",
                value: start_m,
                unit: "m",
            });
        }
        positive("ramp-in length", length_m, "m")?;
        Ok(Self {
            inner,
            start: start_m,
            length: length_m,
        })
    }

    /// Fades `inner` in from `start_m` (m) over the distance travelled in
    /// `duration_s` (s, > 0) at `speed` (MODEL §3.9: 3 s).
    pub fn over_duration(
        inner: R,
        start_m: f64,
        duration_s: f64,
        speed: Speed,
    ) -> Result<Self, RoadError> {
        positive("ramp-in duration", duration_s, "s")?;
        Self::new(inner, start_m, duration_s * speed.mps())
    }

    /// The profile being faded in.
    pub fn inner(&self) -> &R {
        &self.inner
    }

    /// Start of the ramp x_s (m).
    pub fn start(&self) -> f64 {
        self.start
    }

    /// Length of the ramp L (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The taper `w(x)` (dimensionless) and `dw/dx` (1/m) at `x` (m).
    pub fn weight(&self, x: f64) -> (f64, f64) {
        if x.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        // Compared before dividing: outside the ramp (nearly every call)
        // no division is needed.
        let d = x - self.start;
        if d <= 0.0 {
            (0.0, 0.0)
        } else if d >= self.length {
            (1.0, 0.0)
        } else {
            let s = d / self.length;
            let (sin, cos) = (PI * s).sin_cos();
            (0.5 * (1.0 - cos), 0.5 * PI / self.length * sin)
        }
    }
}

impl<R: RoadProfile> RoadProfile for RampIn<R> {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        if !x.is_finite() {
            return (f64::NAN, f64::NAN);
        }
        let (w, dw) = self.weight(x);
        if w == 0.0 {
            return (0.0, 0.0);
        }
        let (z, s) = self.inner.height_and_slope(x);
        (w * z, dw * z + w * s)
    }

    fn kinks(&self) -> Vec<f64> {
        let mut k = self.inner.kinks();
        k.extend([self.start, self.start + self.length]);
        k.sort_by(f64::total_cmp);
        k.dedup();
        k
    }
}
