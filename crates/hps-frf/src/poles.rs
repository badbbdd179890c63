//! Natural frequency, damping ratio and damped frequency of a pole, shared by
//! the grid refinement and the choice of verification frequencies.

use num_complex::Complex;

/// Poles with a damping ratio below this are "lightly damped": their
/// resonance is narrow enough that a plain logarithmic grid can miss it.
pub(crate) const LIGHT_DAMPING_RATIO: f64 = 0.5;

/// A lightly damped pole, described by its modal parameters.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightMode {
    /// Undamped natural frequency `|λ|`, rad/s.
    pub omega_n: f64,
    /// Damping ratio `|Re λ| / |λ|` (absolute value, so unstable poles count too), -.
    pub zeta: f64,
    /// Damped natural frequency `|Im λ|`, rad/s.
    pub omega_d: f64,
}

/// The modal parameters of `pole` if it is finite, oscillatory and lightly
/// damped with `0 < ζ < 0.5`. Poles on the imaginary axis (`ζ = 0`) are left
/// out: the response is infinite at their frequency, there is no peak to sample.
pub(crate) fn light_mode(pole: Complex<f64>) -> Option<LightMode> {
    if !(pole.re.is_finite() && pole.im.is_finite()) {
        return None;
    }
    let omega_n = pole.norm();
    if omega_n == 0.0 || pole.im == 0.0 || pole.re == 0.0 {
        return None;
    }
    let zeta = pole.re.abs() / omega_n;
    (zeta < LIGHT_DAMPING_RATIO).then_some(LightMode {
        omega_n,
        zeta,
        omega_d: pole.im.abs(),
    })
}

/// The lightly damped modes among `poles`, one per conjugate pair, with the
/// least damped first.
pub(crate) fn light_modes(poles: &[Complex<f64>]) -> Vec<LightMode> {
    let mut modes: Vec<LightMode> = poles
        .iter()
        .filter(|p| p.im > 0.0)
        .filter_map(|&p| light_mode(p))
        .collect();
    // A pole list that is not closed under conjugation (a complex model, or a
    // caller passing only one half) still counts its lower-half poles.
    for p in poles.iter().filter(|p| p.im < 0.0) {
        if !poles.contains(&p.conj()) {
            modes.extend(light_mode(*p));
        }
    }
    modes.sort_by(|a, b| a.zeta.total_cmp(&b.zeta));
    modes
}
