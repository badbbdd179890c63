//! A validated vehicle speed (m/s).

use crate::error::RoadError;

/// Forward speed, finite and > 0, stored in m/s.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Speed(f64);

impl Speed {
    /// A speed in m/s (finite, > 0).
    pub fn from_mps(v: f64) -> Result<Self, RoadError> {
        if v.is_finite() && v > 0.0 {
            Ok(Self(v))
        } else {
            Err(RoadError::NotPositive {
                field: "speed",
                value: v,
                unit: "m/s",
            })
        }
    }

    /// A speed in km/h (finite, > 0), converted to m/s.
    pub fn from_kmh(v: f64) -> Result<Self, RoadError> {
        if v.is_finite() && v > 0.0 {
            Ok(Self(v / 3.6))
        } else {
            Err(RoadError::NotPositive {
                field: "speed",
                value: v,
                unit: "km/h",
            })
        }
    }

    /// The speed in m/s.
    pub fn mps(self) -> f64 {
        self.0
    }
}
