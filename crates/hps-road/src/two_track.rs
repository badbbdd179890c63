//! A two-track ISO 8608 road (MODEL.md §6): left and right tracks with the
//! class's spectrum each and the cross-spectrum `ρ(n) G_d(n)`.
//!
//! The left track is exactly the single-track [`RandomRoad`] of the same
//! spec (the same cosines, bit for bit). The right one is
//!
//! ```text
//! Σ a_k [ρ_k cos(2π n_k x + φ_k) + √(1 − ρ_k²) cos(2π n_k x + ψ_k)]
//! ```
//!
//! with phases `ψ_k` independent of `φ_k` (ChaCha20 of the same seed, stream
//! 1), which is a cosine of amplitude `a_k |ρ_k e^{iφ_k} + √(1−ρ_k²) e^{iψ_k}|`
//! per bin, tabulated like the left. Its expected cross-spectrum with the
//! left is exactly `ρ(n) G_d(n)`; with `ρ ≡ 1` the tracks are identical.

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha20Rng;

use crate::coherence::Coherence;
use crate::error::RoadError;
use crate::random::{uniform_phase, Component, RandomRoad, RandomRoadSpec};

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
        let mut rng = ChaCha20Rng::seed_from_u64(spec.seed);
        rng.set_stream(1);
        let rho: Vec<f64> = left
            .components()
            .iter()
            .map(|c| coherence.at(c.wavenumber))
            .collect();
        let right: Vec<Component> = left
            .components()
            .iter()
            .zip(&rho)
            .map(|(c, &r)| {
                let psi = uniform_phase(&mut rng);
                let z = Complex64::from_polar(r, c.phase)
                    + Complex64::from_polar((1.0 - r * r).max(0.0).sqrt(), psi);
                if r == 1.0 {
                    *c
                } else {
                    Component {
                        wavenumber: c.wavenumber,
                        amplitude: c.amplitude * z.norm(),
                        phase: z.arg().rem_euclid(2.0 * std::f64::consts::PI),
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
