//! Frequency grids: sorted, strictly increasing, positive, finite and
//! non-empty by construction, in rad/s inside, with an automatic refinement
//! that cannot miss a lightly damped resonance peak.

use std::f64::consts::TAU;

use hps_lti::StateSpace;
use num_complex::Complex;

use crate::error::{FrfError, GridError};
use crate::poles::light_modes;

/// Half-width of the refined band around a damped natural frequency, in
/// units of the half-power half-bandwidth `ζ ω_n`.
const BAND_HALF_WIDTHS: f64 = 3.0;
/// Points per half-power half-bandwidth `ζ ω_n` inside the refined band, so
/// the spacing is `ζ ω_n / 4` and a peak is sampled within about 1 %.
const POINTS_PER_HALF_BANDWIDTH: f64 = 4.0;
/// Two grid points closer than this (relative) are merged.
const MERGE_RELATIVE: f64 = 1e-9;

/// A set of angular frequencies (rad/s): non-empty, finite, positive and
/// strictly increasing. Hz appears only in the `_hz` constructors and accessors.
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyGrid {
    omega: Vec<f64>,
}

impl FrequencyGrid {
    /// A grid of the given angular frequencies (rad/s), which must be
    /// non-empty, finite, positive and strictly increasing.
    pub fn from_rad_per_s(omega: Vec<f64>) -> Result<Self, GridError> {
        validate(&omega, "rad/s")?;
        Ok(FrequencyGrid { omega })
    }

    /// A grid of the given frequencies (Hz), which must be non-empty, finite,
    /// positive and strictly increasing.
    pub fn from_hz(freq_hz: Vec<f64>) -> Result<Self, GridError> {
        validate(&freq_hz, "Hz")?;
        Self::from_rad_per_s(freq_hz.into_iter().map(|f| TAU * f).collect())
    }

    /// `points` logarithmically spaced frequencies from `from_hz` to `to_hz`
    /// (both Hz, both included exactly).
    pub fn log_hz(from_hz: f64, to_hz: f64, points: usize) -> Result<Self, GridError> {
        check_range(from_hz, to_hz, points)?;
        let (a, b) = ((TAU * from_hz).ln(), (TAU * to_hz).ln());
        let last = (points - 1) as f64;
        let mut omega: Vec<f64> = (0..points)
            .map(|k| (a + (b - a) * k as f64 / last).exp())
            .collect();
        omega[0] = TAU * from_hz;
        omega[points - 1] = TAU * to_hz;
        Self::from_rad_per_s(omega)
    }

    /// `points` equally spaced frequencies from `from_hz` to `to_hz` (both Hz,
    /// both included exactly; `from_hz` must be positive).
    pub fn linear_hz(from_hz: f64, to_hz: f64, points: usize) -> Result<Self, GridError> {
        check_range(from_hz, to_hz, points)?;
        let (a, b) = (TAU * from_hz, TAU * to_hz);
        let last = (points - 1) as f64;
        let mut omega: Vec<f64> = (0..points).map(|k| a + (b - a) * k as f64 / last).collect();
        omega[points - 1] = b;
        Self::from_rad_per_s(omega)
    }

    /// A logarithmic grid ([`FrequencyGrid::log_hz`]) refined at the
    /// eigenvalues of the model's `A` ([`FrequencyGrid::refined_near_poles`]).
    pub fn auto(
        model: &StateSpace,
        from_hz: f64,
        to_hz: f64,
        points: usize,
    ) -> Result<Self, FrfError> {
        let grid = Self::log_hz(from_hz, to_hz, points)?;
        if model.n_states() == 0 {
            return Ok(grid);
        }
        let poles = model.a().eigenvalues().map_err(|_| FrfError::Eigenvalues)?;
        Ok(grid.refined_near_poles(&poles))
    }

    /// The grid with extra points at every lightly damped pole (`0 < ζ < 0.5`,
    /// `ζ = −Re λ / |λ|`) whose damped frequency `ω_d = |Im λ|` (rad/s) lies
    /// within the grid's range:
    /// - one point exactly at `ω_d`;
    /// - points at `ω_d + k ζ ω_n / 4`, `k = ±1 … ±12`, so that within three
    ///   half-power bandwidths (`±3 ζ ω_n`, `ω_n = |λ|`) the spacing is at most
    ///   `ζ ω_n / 4` and a resonance peak is sampled to within about 1 %.
    ///
    /// The range is kept; points closer than 1e-9 (relative) to another are
    /// merged, keeping the exact `ω_d`. Poles on the imaginary axis are not
    /// refined (the response is infinite there). Costs at most 25 points per
    /// pole pair.
    pub fn refined_near_poles(self, poles: &[Complex<f64>]) -> Self {
        let (lo, hi) = (self.omega_min(), self.omega_max());
        // (omega, is an exact damped frequency)
        let mut points: Vec<(f64, bool)> = self.omega.iter().map(|&w| (w, false)).collect();
        let k_max = (BAND_HALF_WIDTHS * POINTS_PER_HALF_BANDWIDTH).round() as i32;
        for mode in light_modes(poles) {
            if mode.omega_d < lo || mode.omega_d > hi {
                continue;
            }
            points.push((mode.omega_d, true));
            let h = mode.zeta * mode.omega_n / POINTS_PER_HALF_BANDWIDTH;
            for k in (-k_max..=k_max).filter(|&k| k != 0) {
                let w = mode.omega_d + f64::from(k) * h;
                if w >= lo && w <= hi {
                    points.push((w, false));
                }
            }
        }
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, bool)> = Vec::with_capacity(points.len());
        for (w, exact) in points {
            match merged.last_mut() {
                Some(last) if w - last.0 <= MERGE_RELATIVE * w => {
                    // The range ends win over interior points (the first kept
                    // point is the lower end); otherwise an exact damped
                    // frequency wins over a nearby plain point.
                    let last_is_lower_end = last.0 == lo;
                    if w == hi || (exact && !last.1 && !last_is_lower_end) {
                        *last = (w, exact || last.1);
                    }
                }
                _ => merged.push((w, exact)),
            }
        }
        FrequencyGrid {
            omega: merged.into_iter().map(|p| p.0).collect(),
        }
    }

    /// The angular frequencies, rad/s, strictly increasing.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// The frequencies in Hz (`ω / 2π`), strictly increasing.
    pub fn freq_hz(&self) -> Vec<f64> {
        self.omega.iter().map(|w| w / TAU).collect()
    }

    /// Number of frequencies (at least 1).
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// Always `false`: a grid is non-empty by construction.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }

    /// The lowest frequency, rad/s.
    pub fn omega_min(&self) -> f64 {
        self.omega[0]
    }

    /// The highest frequency, rad/s.
    pub fn omega_max(&self) -> f64 {
        self.omega[self.omega.len() - 1]
    }

    /// Index of the grid point nearest to `omega` (rad/s); the lower one on a tie.
    pub fn nearest_index(&self, omega: f64) -> usize {
        let k = self.omega.partition_point(|&w| w < omega);
        if k == 0 {
            0
        } else if k == self.omega.len() || omega - self.omega[k - 1] <= self.omega[k] - omega {
            k - 1
        } else {
            k
        }
    }
}

fn validate(values: &[f64], unit: &'static str) -> Result<(), GridError> {
    if values.is_empty() {
        return Err(GridError::Empty);
    }
    for (index, &value) in values.iter().enumerate() {
        if !value.is_finite() {
            return Err(GridError::NonFinite { index, value, unit });
        }
        if value <= 0.0 {
            return Err(GridError::NotPositive { index, value, unit });
        }
        if index > 0 && value <= values[index - 1] {
            return Err(GridError::NotIncreasing {
                index,
                previous: values[index - 1],
                value,
                unit,
            });
        }
    }
    Ok(())
}

fn check_range(from_hz: f64, to_hz: f64, points: usize) -> Result<(), GridError> {
    for (name, value) in [("from_hz", from_hz), ("to_hz", to_hz)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(GridError::Bound { name, value });
        }
    }
    if to_hz <= from_hz {
        return Err(GridError::Range { from_hz, to_hz });
    }
    if points < 2 {
        return Err(GridError::TooFewPoints { points });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_grid_hits_both_ends_and_is_geometric() {
        // Reference: the definition of a logarithmic grid, ω_k = ω_0 r^k.
        let g = FrequencyGrid::log_hz(0.1, 100.0, 4).unwrap();
        let hz = g.freq_hz();
        for (got, want) in hz.iter().zip([0.1, 1.0, 10.0, 100.0]) {
            assert!((got - want).abs() <= 1e-12 * want, "{got} vs {want}");
        }
        assert_eq!(g.omega()[3], TAU * 100.0);
    }

    #[test]
    fn linear_grid_is_evenly_spaced() {
        // Reference: the definition, f_k = f_0 + k Δf with Δf = 1 Hz.
        let g = FrequencyGrid::linear_hz(1.0, 5.0, 5).unwrap();
        for (k, f) in g.freq_hz().iter().enumerate() {
            assert!((f - (1.0 + k as f64)).abs() <= 1e-12, "{f}");
        }
    }

    #[test]
    fn nearest_index_picks_closest_point() {
        // Reference: counted by hand on the grid 1, 2, 4 rad/s.
        let g = FrequencyGrid::from_rad_per_s(vec![1.0, 2.0, 4.0]).unwrap();
        assert_eq!(
            [0.1, 1.4, 1.6, 3.1, 9.0].map(|w| g.nearest_index(w)),
            [0, 0, 1, 2, 2]
        );
    }

    #[test]
    fn refinement_brackets_a_pole_with_the_promised_spacing() {
        // Reference: a pole λ = −ζω_n ± jω_d with ζ = 0.01, ω_n = 10 rad/s; the
        // rule asks for ω_d on the grid and spacing ≤ ζ ω_n / 4 within ±3 ζ ω_n.
        let (zeta, wn) = (0.01_f64, 10.0_f64);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let pole = Complex::new(-zeta * wn, wd);
        let g = FrequencyGrid::log_hz(0.1, 10.0, 20)
            .unwrap()
            .refined_near_poles(&[pole, pole.conj()]);
        assert!(g.omega().contains(&wd));
        let band: Vec<f64> = g
            .omega()
            .iter()
            .copied()
            .filter(|w| (w - wd).abs() <= 3.0 * zeta * wn + 1e-12)
            .collect();
        assert!(band.len() >= 24, "{} points in band", band.len());
        for pair in band.windows(2) {
            assert!(pair[1] - pair[0] <= zeta * wn / 4.0 * (1.0 + 1e-9));
        }
        assert_eq!(g.omega_min(), TAU * 0.1);
        assert_eq!(g.omega_max(), TAU * 10.0);
        assert!(g.omega().windows(2).all(|p| p[1] > p[0]));
    }

    #[test]
    fn refinement_ignores_damped_real_and_out_of_range_poles() {
        // Reference: ζ = 0.6 (> 0.5), a real pole and a pole at 1000 rad/s
        // (outside 0.63–63 rad/s) all leave the grid unchanged.
        let g = FrequencyGrid::log_hz(0.1, 10.0, 7).unwrap();
        let poles = [
            Complex::new(-6.0, 8.0),
            Complex::new(-3.0, 0.0),
            Complex::new(-1.0, 1000.0),
        ];
        assert_eq!(g.clone().refined_near_poles(&poles), g);
    }
}
