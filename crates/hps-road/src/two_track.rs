//! A two-track ISO 8608 road (MODEL.md §6): left and right tracks with the
//! class's spectrum each and the co-spectrum `ρ(n) G_d(n)`.
//!
//! The left track is exactly the single-track [`RandomRoad`] of the same
//! spec (the same cosines, bit for bit). The right one has the same
//! amplitudes with each phase shifted by `±arccos ρ_k`,
//!
//! ```text
//! right(x) = Σ a_k cos(2π n_k x + φ_k + s_k arccos ρ_k),   s_k = (−1)^k,
//! ```
//!
//! Every bin's power is then exactly the class's on both tracks, and its
//! co-spectrum (the real part of the cross-spectrum) exactly
//! `ρ_k G_d(n_k)`. The quadrature part `s_k √(1 − ρ_k²) G_d` alternates in
//! sign from bin to bin, so it cancels over any band of a few bins, as the
//! zero quadrature spectrum of an isotropic surface requires. (Random signs
//! cancel only in expectation: on the paper's truck they left a 4-6 %
//! error in a tandem's DLSC against the spectral two-track analysis, which
//! alternation removes. MODEL.md §6 mixes in a second cosine of
//! independent phase, `ρ cos(…+φ) + √(1−ρ²) cos(…+ψ)`, which gives the
//! cross-spectrum only in expectation and each bin of the right track a
//! random power between 0 and 2× the class's, so a time-domain result on
//! it would not match the spectral one bin by bin; the phase shift keeps
//! both exact.) With `ρ ≡ 1` the tracks are identical.

use crate::coherence::Coherence;
use crate::error::RoadError;
use crate::random::{Component, RandomRoad, RandomRoadSpec};

/// The two tracks.
#[derive(Debug, Clone)]
pub struct TwoTrackRoad {
    pub left: RandomRoad,
    pub right: RandomRoad,
    /// `ρ` at each component's wavenumber.
    pub coherence: Vec<f64>,
}

impl TwoTrackRoad {
    /// Synthesises both tracks of `spec` with `coherence`.
    ///
    /// # Errors
    /// Those of [`RandomRoad::synthesize`] and [`Coherence::validated`].
    pub fn synthesize(spec: &RandomRoadSpec, coherence: &Coherence) -> Result<Self, RoadError> {
        let coherence = coherence.clone().validated()?;
        let left = RandomRoad::synthesize(spec)?;
        let rho: Vec<f64> = left
            .components()
            .iter()
            .map(|c| coherence.at(c.wavenumber))
            .collect();
        let right: Vec<Component> = left
            .components()
            .iter()
            .zip(&rho)
            .enumerate()
            .map(|(k, (c, &r))| {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                if r == 1.0 {
                    *c
                } else {
                    Component {
                        wavenumber: c.wavenumber,
                        amplitude: c.amplitude,
                        phase: (c.phase + sign * r.clamp(-1.0, 1.0).acos())
                            .rem_euclid(2.0 * std::f64::consts::PI),
                    }
                }
            })
            .collect();
        let k_lo = (left.components()[0].wavenumber * spec.length - 0.5).round() as usize;
        let right = RandomRoad::from_components(spec, right, k_lo)?;
        Ok(TwoTrackRoad {
            left,
            right,
            coherence: rho,
        })
    }
}
