//! The speed bump of MODEL §3.9 (the paper's Table 2 input): a one-period raised cosine.

use std::f64::consts::PI;

use crate::error::{positive, RoadError};
use crate::RoadProfile;

/// `z(x) = H/2 (1 − cos(2π x / L_b))` for `0 ≤ x ≤ L_b`, else 0.
///
/// Height and slope are continuous everywhere (the slope is zero at both
/// ends); the curvature jumps at `x = 0` and `x = L_b`, which are its
/// [`RoadProfile::kinks`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedBump {
    height: f64,
    length: f64,
}

impl SpeedBump {
    /// A bump of peak height `height_m` (H, m, > 0) and length `length_m`
    /// (L_b, m, > 0), starting at road position 0.
    pub fn new(height_m: f64, length_m: f64) -> Result<Self, RoadError> {
        positive("bump height H", height_m, "m")?;
        positive("bump length L_b", length_m, "m")?;
        Ok(Self {
            height: height_m,
            length: length_m,
        })
    }

    /// Peak height H (m), reached at `x = L_b / 2`.
    pub fn peak_height(&self) -> f64 {
        self.height
    }

    /// Length L_b (m).
    pub fn length(&self) -> f64 {
        self.length
    }
}

impl RoadProfile for SpeedBump {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        if !x.is_finite() {
            return (f64::NAN, f64::NAN);
        }
        if !(0.0..=self.length).contains(&x) {
            return (0.0, 0.0);
        }
        let k = 2.0 * PI / self.length;
        let (s, c) = (k * x).sin_cos();
        (0.5 * self.height * (1.0 - c), 0.5 * self.height * k * s)
    }

    fn kinks(&self) -> Vec<f64> {
        vec![0.0, self.length]
    }
}
