//! ISO 8608 road roughness: classes A–E, the wavenumber band, spatial and temporal PSDs and band variances.
//!
//! Displacement PSD (one-sided), waviness w = 2:
//! `G_d(n) = G_d(n0) (n / n0)^−2`, `n0 = 0.1` cycles/m, with the class
//! geometric means `G_d(n0)` = 16, 64, 256, 1024, 4096 × 10⁻⁶ m³ for A–E.
//! At speed V the time-domain PSD is `G_z(f) = G_d(f / V) / V` (m²/Hz).

use std::fmt;
use std::str::FromStr;

use crate::error::RoadError;
use crate::speed::Speed;

/// Reference wavenumber n0 of ISO 8608 (cycles/m).
pub const N0: f64 = 0.1;

/// ISO 8608 road class (geometric mean of the class).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RoadClass {
    /// Very good: `G_d(n0) = 16e-6 m³`.
    A,
    /// Good: `64e-6 m³`.
    B,
    /// Average: `256e-6 m³`.
    C,
    /// Poor: `1024e-6 m³`.
    D,
    /// Very poor: `4096e-6 m³`.
    E,
}

impl RoadClass {
    /// All classes, A to E.
    pub const ALL: [RoadClass; 5] = [Self::A, Self::B, Self::C, Self::D, Self::E];

    /// `G_d(n0)` (m³), the class's geometric mean at `n0 = 0.1` cycles/m.
    pub fn gd_n0(self) -> f64 {
        match self {
            Self::A => 16e-6,
            Self::B => 64e-6,
            Self::C => 256e-6,
            Self::D => 1024e-6,
            Self::E => 4096e-6,
        }
    }

    /// The class letter.
    pub fn letter(self) -> char {
        match self {
            Self::A => 'A',
            Self::B => 'B',
            Self::C => 'C',
            Self::D => 'D',
            Self::E => 'E',
        }
    }

    /// Spatial displacement PSD `G_d(n)` (m³ = m²/(cycles/m)), one-sided, at
    /// wavenumber `n` (cycles/m). NaN unless `n` is finite and > 0.
    pub fn spatial_psd(self, n: f64) -> f64 {
        if n.is_finite() && n > 0.0 {
            self.gd_n0() * (N0 / n).powi(2)
        } else {
            f64::NAN
        }
    }

    /// Temporal displacement PSD `G_z(f) = G_d(f/V)/V` (m²/Hz), one-sided, at
    /// frequency `f` (Hz, > 0) and speed `speed`. NaN unless `f` is finite and > 0.
    pub fn temporal_psd(self, f: f64, speed: Speed) -> f64 {
        let v = speed.mps();
        self.spatial_psd(f / v) / v
    }

    /// Temporal PSD of the road **velocity** `dz/dt` at `f` (Hz, > 0):
    /// `(2πf)² G_z(f) = (2π n0)² G_d(n0) V` ((m/s)²/Hz), white for w = 2.
    pub fn temporal_velocity_psd(self, f: f64, speed: Speed) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f;
        w * w * self.temporal_psd(f, speed)
    }

    /// Variance of the road height over the band (m²), closed form:
    /// `∫ G_d dn = G_d(n0) n0² (1/n_min − 1/n_max)`. The same number is the
    /// integral of `G_z` over `[V n_min, V n_max]` at any speed.
    pub fn band_variance(self, band: Band) -> f64 {
        self.gd_n0() * N0 * N0 * (1.0 / band.n_min - 1.0 / band.n_max)
    }
}

impl fmt::Display for RoadClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.letter())
    }
}

impl FromStr for RoadClass {
    type Err = RoadError;

    /// Parses "A" … "E" (either case, surrounding spaces ignored).
    fn from_str(s: &str) -> Result<Self, RoadError> {
        match s.trim() {
            "A" | "a" => Ok(Self::A),
            "B" | "b" => Ok(Self::B),
            "C" | "c" => Ok(Self::C),
            "D" | "d" => Ok(Self::D),
            "E" | "e" => Ok(Self::E),
            _ => Err(RoadError::UnknownRoadClass {
                value: s.to_string(),
            }),
        }
    }
}

/// A wavenumber band `[n_min, n_max]` (cycles/m), finite with `0 < n_min < n_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    n_min: f64,
    n_max: f64,
}

impl Band {
    /// The band `[n_min, n_max]` (cycles/m); an error unless finite with
    /// `0 < n_min < n_max`. The paper's fixture uses `Band::new(0.01, 0.5)`.
    pub fn new(n_min: f64, n_max: f64) -> Result<Self, RoadError> {
        if n_min.is_finite() && n_max.is_finite() && n_min > 0.0 && n_min < n_max {
            Ok(Self { n_min, n_max })
        } else {
            Err(RoadError::Band { n_min, n_max })
        }
    }

    /// Lower edge (cycles/m).
    pub fn n_min(&self) -> f64 {
        self.n_min
    }

    /// Upper edge (cycles/m).
    pub fn n_max(&self) -> f64 {
        self.n_max
    }

    /// The band seen at speed V as temporal frequencies `[V n_min, V n_max]` (Hz).
    pub fn frequencies(&self, speed: Speed) -> (f64, f64) {
        (speed.mps() * self.n_min, speed.mps() * self.n_max)
    }
}
