//! The random-road input of a spectral analysis: ISO 8608 class, wavenumber
//! band and speed, hence the temporal PSD `G_z(f) = G_d(f/V)/V` over the band
//! `[n_min V, n_max V]` in Hz (MODEL §3.9), and for a full vehicle the
//! coherence of its two wheel tracks (MODEL §6).

use hps_model::Vehicle;
use hps_road::{Band, Coherence, RoadClass, Speed};
use serde::Serialize;

use crate::StudyError;

/// A stationary ISO 8608 road travelled at constant speed.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadSpectrum {
    pub class: RoadClass,
    /// Wavenumber band, cycles/m (always reported: DLSC depends strongly on it).
    pub band: Band,
    pub speed: Speed,
    /// Coherence of the left and right tracks (a half vehicle runs on one
    /// track and ignores it).
    pub coherence: Coherence,
}

/// The two-track coherence a vehicle's random-road analyses use unless told
/// otherwise: isotropic with the vehicle's track spacing for a full vehicle
/// (MODEL §6), one (a single track) for the half vehicle.
pub fn default_coherence(vehicle: &Vehicle) -> Coherence {
    match vehicle.road_track_spacing_m() {
        Some(track_m) => Coherence::Isotropic { track_m },
        None => Coherence::One,
    }
}

impl RoadSpectrum {
    /// A road of `class` over `band` at `speed` with the tracks' `coherence`.
    pub fn new(class: RoadClass, band: Band, speed: Speed, coherence: Coherence) -> Self {
        RoadSpectrum {
            class,
            band,
            speed,
            coherence,
        }
    }

    /// The road a vehicle file names as its reference for valve linearisation
    /// (MODEL §3.4; the paper's fixture: class A, 0.01–0.5 cycles/m, 25 m/s).
    ///
    /// # Errors
    /// [`StudyError::Road`] if the class, band or speed is invalid.
    pub fn reference(vehicle: &Vehicle) -> Result<Self, StudyError> {
        let r = &vehicle.reference_road;
        Ok(RoadSpectrum {
            class: r.class.parse()?,
            band: Band::new(r.band_cycles_per_m[0], r.band_cycles_per_m[1])?,
            speed: Speed::from_mps(r.speed_m_per_s)?,
            coherence: default_coherence(vehicle),
        })
    }

    /// The same road at another speed.
    pub fn at_speed(&self, speed: Speed) -> Self {
        RoadSpectrum {
            speed,
            ..self.clone()
        }
    }

    /// The same road with another coherence of its tracks.
    pub fn with_coherence(&self, coherence: Coherence) -> Self {
        RoadSpectrum {
            coherence,
            ..self.clone()
        }
    }

    /// The band as temporal frequencies `[n_min V, n_max V]`, Hz.
    pub fn band_hz(&self) -> (f64, f64) {
        self.band.frequencies(self.speed)
    }

    /// One-sided temporal displacement PSD `G_z(f)` at `f_hz` (Hz), m²/Hz.
    pub fn psd(&self, f_hz: f64) -> f64 {
        self.class.temporal_psd(f_hz, self.speed)
    }

    /// Travel delay of an axle `x_m` metres behind the front axle, s.
    pub fn delay(&self, x_m: f64) -> f64 {
        x_m / self.speed.mps()
    }

    /// A plain summary for reports.
    pub fn summary(&self) -> RoadSummary {
        let (lo, hi) = self.band_hz();
        RoadSummary {
            class: self.class.letter().to_string(),
            band_cycles_per_m: [self.band.n_min(), self.band.n_max()],
            band_hz: [lo, hi],
            speed_m_per_s: self.speed.mps(),
            speed_kmh: self.speed.mps() * 3.6,
            coherence: (self.coherence != Coherence::One).then(|| self.coherence.describe()),
        }
    }
}

/// What road a result was computed for (serialisable).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoadSummary {
    /// ISO 8608 class letter.
    pub class: String,
    /// Wavenumber band, cycles/m.
    pub band_cycles_per_m: [f64; 2],
    /// The band at this speed, Hz.
    pub band_hz: [f64; 2],
    pub speed_m_per_s: f64,
    pub speed_kmh: f64,
    /// Coherence of the two tracks; absent for identical tracks (and the
    /// half vehicle's single track).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coherence: Option<String>,
}
