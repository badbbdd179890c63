//! ISO 8608 random road synthesis: a seeded sum of cosines, tabulated by FFT and evaluated by cubic Hermite interpolation.
//!
//! The profile is
//!
//! ```text
//! z(x) = Σ_k a_k cos(2π n_k x + φ_k),   n_k = (k + ½) Δn,   a_k = √(2 G_d(n_k) Δn),
//! ```
//!
//! over the bins of width `Δn = 1/D` whose midpoint `n_k` lies in the band
//! (D = analysed length), with phases `φ_k` uniform on `[0, 2π)` from a
//! ChaCha20 generator seeded by [`RandomRoadSpec::seed`].
//!
//! **Periodicity.** Because `n_k D = k + ½`, shifting by D flips every
//! component: `z(x + D) = −z(x)`. The profile is therefore 2D-periodic (not
//! D-periodic), but `z²` is D-periodic, so the mean square over *any* window
//! of length D is exactly `Σ a_k²/2` whatever the phases (the cross terms
//! integrate to zero), and so is that of any linear response in steady state.
//! The sample mean over such a window is not exactly zero (each component
//! contributes `O(a_k / (n_k D))`), so the sample variance about the window's
//! mean is smaller than `Σ a_k²/2` by that mean squared.
//!
//! **Evaluation.** `z` and its exact slope are computed at `N` nodes over one
//! half-period D by two inverse FFTs (the `½` bin offset is a modulation by
//! `e^{iπx/D}`; a long road's table is computed in parts of at most 2¹⁸
//! points, so memory is the table's 16 bytes per node), and evaluated between nodes by cubic Hermite interpolation,
//! extended by the antisymmetry. `N` (a power of two) is chosen from the
//! Hermite error bound `h⁴/384 max|z⁗|`, with `max|z⁗|` taken as 4 × its RMS,
//! so that the interpolation error is below 1e-7 × the RMS height (the
//! accuracy promised is 1e-6). The slope returned is the derivative of the
//! interpolated height, so height and slope are consistent.
//!
//! **Reproducibility.** The same spec gives bit-identical values on every
//! machine: the phases come from ChaCha20 (`seed_from_u64`, then
//! `φ = 2π (u64 >> 11) 2⁻⁵³`, one draw per component in increasing `n`) and
//! the FFT uses rustfft's scalar planner (no CPU-dependent SIMD paths).

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use rustfft::num_complex::Complex64;
use rustfft::FftPlannerScalar;

use crate::error::{positive, RoadError};
use crate::hermite::hermite;
use crate::iso8608::{Band, RoadClass};
use crate::RoadProfile;

/// Default analysed length D (m): MODEL §3.9.
pub const DEFAULT_LENGTH: f64 = 1000.0;

/// Interpolation error target, relative to the RMS height (a tenth of the
/// 1e-6 promised, for margin).
const ACCURACY: f64 = 1e-7;

/// Largest number of interpolation nodes (each 16 bytes).
const MAX_NODES: usize = 1 << 24;

/// What to synthesise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomRoadSpec {
    /// ISO 8608 class.
    pub class: RoadClass,
    /// Wavenumber band (cycles/m).
    pub band: Band,
    /// Analysed length D (m, > 0); the components are spaced `1/D` cycles/m.
    /// Default [`DEFAULT_LENGTH`] = 1000 m.
    pub length: f64,
    /// Seed of the ChaCha20 phase generator.
    pub seed: u64,
}

impl RandomRoadSpec {
    /// A spec with the default analysed length D = 1000 m.
    pub fn new(class: RoadClass, band: Band, seed: u64) -> Self {
        Self {
            class,
            band,
            length: DEFAULT_LENGTH,
            seed,
        }
    }
}

/// One cosine of the synthesis: `a cos(2π n x + φ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Component {
    /// Wavenumber n (cycles/m), a bin midpoint `(k + ½)/D`.
    pub wavenumber: f64,
    /// Amplitude a (m): `√(2 G_d(n) Δn)`.
    pub amplitude: f64,
    /// Phase φ (rad) in `[0, 2π)`.
    pub phase: f64,
}

/// A synthesised ISO 8608 random road (see the module docs).
#[derive(Debug, Clone)]
pub struct RandomRoad {
    spec: RandomRoadSpec,
    components: Vec<Component>,
    /// `[z, dz/dx]` at `x = m dx`, `m = 0 … N` (the last is `−` the first).
    nodes: Vec<[f64; 2]>,
    dx: f64,
    inv_dx: f64,
}

impl RandomRoad {
    /// Synthesises the road of `spec`. Errors: a non-positive or non-finite
    /// length, a band holding no bin midpoint, or a grid beyond 2²⁴ nodes.
    pub fn synthesize(spec: &RandomRoadSpec) -> Result<Self, RoadError> {
        let d = spec.length;
        positive("analysed length D", d, "m")?;
        let dn = 1.0 / d;
        let (n_min, n_max) = (spec.band.n_min(), spec.band.n_max());
        let k_lo = (n_min * d - 0.5).ceil().max(0.0);
        let k_hi = (n_max * d - 0.5).floor();
        if k_hi < k_lo {
            return Err(RoadError::EmptyBand {
                n_min,
                n_max,
                resolution: dn,
            });
        }
        if k_hi >= MAX_NODES as f64 {
            return Err(RoadError::GridTooLarge {
                nodes: (k_hi + 1.0).min(usize::MAX as f64) as usize,
                limit: MAX_NODES,
            });
        }
        let (k_lo, k_hi) = (k_lo as usize, k_hi as usize);

        let mut rng = ChaCha20Rng::seed_from_u64(spec.seed);
        let components: Vec<Component> = (k_lo..=k_hi)
            .map(|k| {
                let n = (k as f64 + 0.5) * dn;
                Component {
                    wavenumber: n,
                    amplitude: (2.0 * spec.class.spatial_psd(n) * dn).sqrt(),
                    phase: uniform_phase(&mut rng),
                }
            })
            .collect();
        Self::from_components(spec, components, k_lo)
    }

    /// The road of `spec`'s length with the given cosines, the first at bin
    /// `k_lo` (`n = (k_lo + ½)/D`) and one per bin from there (the other
    /// tracks of [`crate::TwoTrackRoad`] are built so).
    pub(crate) fn from_components(
        spec: &RandomRoadSpec,
        components: Vec<Component>,
        k_lo: usize,
    ) -> Result<Self, RoadError> {
        let d = spec.length;
        let k_hi = k_lo + components.len().saturating_sub(1);
        // Grid from the Hermite bound h⁴/384 · max|z⁗| ≤ ACCURACY · rms(z).
        let (mut ms0, mut ms4) = (0.0, 0.0);
        for c in &components {
            let p = 0.5 * c.amplitude * c.amplitude;
            ms0 += p;
            ms4 += p * (2.0 * PI * c.wavenumber).powi(8);
        }
        let h_req = (384.0 * ACCURACY * ms0.sqrt() / (4.0 * ms4.sqrt())).powf(0.25);
        let needed = (d / h_req).ceil().max((k_hi + 1) as f64).max(16.0);
        if needed > MAX_NODES as f64 {
            return Err(RoadError::GridTooLarge {
                nodes: needed.min(usize::MAX as f64) as usize,
                limit: MAX_NODES,
            });
        }
        let n_nodes = (needed as usize).next_power_of_two();
        let nodes = tabulate(&components, k_lo, n_nodes);
        let dx = d / n_nodes as f64;
        Ok(Self {
            spec: *spec,
            components,
            nodes,
            dx,
            inv_dx: n_nodes as f64 / d,
        })
    }

    /// The spec it was synthesised from.
    pub fn spec(&self) -> &RandomRoadSpec {
        &self.spec
    }

    /// The cosines, in increasing wavenumber.
    pub fn components(&self) -> &[Component] {
        &self.components
    }

    /// Analysed length D (m); `z(x + D) = −z(x)`.
    pub fn length(&self) -> f64 {
        self.spec.length
    }

    /// True period 2D (m).
    pub fn period(&self) -> f64 {
        2.0 * self.spec.length
    }

    /// Spacing of the interpolation nodes (m).
    pub fn grid_spacing(&self) -> f64 {
        self.dx
    }

    /// Number of interpolation intervals over D.
    pub fn grid_intervals(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Mean square height over any window of length D (m²): `Σ a_k²/2`.
    pub fn mean_square(&self) -> f64 {
        self.components
            .iter()
            .map(|c| 0.5 * c.amplitude * c.amplitude)
            .sum()
    }

    /// Height (m) at `x` (m) by the direct cosine sum (slow; a reference).
    pub fn direct_height(&self, x: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * (2.0 * PI * c.wavenumber * x + c.phase).cos())
            .sum()
    }

    /// Slope (m/m) at `x` (m) by the direct sum (slow; a reference).
    pub fn direct_slope(&self, x: f64) -> f64 {
        self.components
            .iter()
            .map(|c| {
                let w = 2.0 * PI * c.wavenumber;
                -c.amplitude * w * (w * x + c.phase).sin()
            })
            .sum()
    }
}

/// A phase uniform on `[0, 2π)`: `2π (u64 >> 11) 2⁻⁵³`.
pub(crate) fn uniform_phase(rng: &mut ChaCha20Rng) -> f64 {
    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    2.0 * PI * u
}

/// `[z, dz/dx]` at `x_m = m D/N`, `m = 0 … N`, for components starting at bin
/// `k_lo`: `z(x_m) = Re(e^{iπ m/N} Σ_k c_k e^{i2π k m/N})` with
/// `c_k = a_k e^{iφ_k}`, and the slope with `c_k · i 2π n_k`.
/// Largest FFT length of one part of the table (see [`tabulate_in_parts`]):
/// 2¹⁸ points, so the FFT buffers and scratch take 12 MB whatever the road's
/// length, and the table itself (16 bytes per node) dominates memory.
const MAX_PART: usize = 1 << 18;

/// The node table `[z(x_m), z'(x_m)]`, `x_m = m D / n`, and one node more
/// (the antisymmetric continuation), computed in as many parts as keep
/// each FFT at most [`MAX_PART`] long.
fn tabulate(components: &[Component], k_lo: usize, n: usize) -> Vec<[f64; 2]> {
    tabulate_in_parts(components, k_lo, n, (n / MAX_PART).max(1))
}

/// [`tabulate`] by `parts` inverse FFTs of length `L = n / parts` each
/// (`parts` a power of two dividing `n`): the nodes `m = parts·j + r` of
/// part `r` are
///
/// ```text
///   Σ_k c_k ω^{k m} = Σ_{k1<L} ω_L^{k1 j} · ω^{k1 r} Σ_{s<parts} c_{k1+Ls} e^{2πi s r/parts},
/// ```
///
/// with `ω = e^{2πi/n}` (a decimation in the output index). One part is the
/// plain length-n transform, computed exactly as before the split.
fn tabulate_in_parts(
    components: &[Component],
    k_lo: usize,
    n: usize,
    parts: usize,
) -> Vec<[f64; 2]> {
    assert!(parts.is_power_of_two() && n % parts == 0, "parts divide n");
    let len = n / parts;
    let mut nodes: Vec<[f64; 2]> = Vec::with_capacity(n + 1);
    nodes.resize(n, [0.0, 0.0]);
    let fft = FftPlannerScalar::new().plan_fft_inverse(len);
    let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    let mut hz = vec![Complex64::new(0.0, 0.0); len];
    let mut hs = vec![Complex64::new(0.0, 0.0); len];
    for r in 0..parts {
        hz.iter_mut().for_each(|c| *c = Complex64::new(0.0, 0.0));
        hs.iter_mut().for_each(|c| *c = Complex64::new(0.0, 0.0));
        for (j, c) in components.iter().enumerate() {
            let k = k_lo + j;
            let ck = Complex64::from_polar(c.amplitude, c.phase);
            let sk = ck * Complex64::new(0.0, 2.0 * PI * c.wavenumber);
            let k1 = k % len;
            if parts == 1 {
                hz[k1] = ck;
                hs[k1] = sk;
            } else {
                // ω^{k1 r} e^{2πi s r/parts} = e^{2πi r (k1 + L s)/n} = ω^{r k}.
                let w = Complex64::from_polar(1.0, 2.0 * PI * (r * k % n) as f64 / n as f64);
                hz[k1] += ck * w;
                hs[k1] += sk * w;
            }
        }
        fft.process_with_scratch(&mut hz, &mut scratch);
        fft.process_with_scratch(&mut hs, &mut scratch);
        for j in 0..len {
            let m = parts * j + r;
            let rot = Complex64::from_polar(1.0, PI * m as f64 / n as f64);
            nodes[m] = [(rot * hz[j]).re, (rot * hs[j]).re];
        }
    }
    let first = nodes[0];
    nodes.push([-first[0], -first[1]]);
    nodes
}

impl RoadProfile for RandomRoad {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        if !x.is_finite() {
            return (f64::NAN, f64::NAN);
        }
        let d = self.spec.length;
        // rem_euclid returns x itself on [0, 2D) (the common case): skip it.
        let mut p = if (0.0..2.0 * d).contains(&x) {
            x
        } else {
            x.rem_euclid(2.0 * d)
        };
        let mut sign = 1.0;
        if p >= d {
            p -= d;
            sign = -1.0;
        }
        let u = p * self.inv_dx;
        // u ≥ 0, so truncation is the floor (and needs no libm call).
        let i = (u as usize).min(self.nodes.len() - 2);
        let theta = u - i as f64;
        let [z0, s0] = self.nodes[i];
        let [z1, s1] = self.nodes[i + 1];
        let (z, s) = hermite(theta, self.dx, self.inv_dx, z0, s0, z1, s1);
        (sign * z, sign * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Second method: the table computed in 1, 2, 8 and 32 parts agrees with
    /// the single length-n transform to rounding (1e-12 of the largest node).
    #[test]
    fn the_table_in_parts_equals_the_whole_transform() {
        let spec = RandomRoadSpec {
            class: RoadClass::C,
            band: Band::new(0.01, 10.0).unwrap(),
            length: 200.0,
            seed: 7,
        };
        let road = RandomRoad::synthesize(&spec).unwrap();
        let n = road.nodes.len() - 1;
        let k_lo = (0.01 * 200.0 - 0.5_f64).ceil() as usize;
        let whole = tabulate_in_parts(&road.components, k_lo, n, 1);
        assert_eq!(whole, road.nodes, "the default path is the whole transform");
        let scale = whole
            .iter()
            .flat_map(|v| v.iter().map(|x| x.abs()))
            .fold(0.0, f64::max);
        for parts in [2, 8, 32] {
            let split = tabulate_in_parts(&road.components, k_lo, n, parts);
            let err = whole
                .iter()
                .zip(&split)
                .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
                .fold(0.0, f64::max);
            assert!(err <= 1e-12 * scale, "{parts} parts: {err:e} of {scale:e}");
        }
    }
}
