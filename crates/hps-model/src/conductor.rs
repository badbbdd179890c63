//! The hydraulic conductor law (MODEL.md §3.5, §3.5a): everything the model,
//! the linearisation and the frequency-domain code need to know about one
//! line between the oil volumes 1 of two units.
//!
//! A law is a **friction regime** for the quasi-steady pressure drop and a
//! **dynamics** on top of it:
//!
//! - [`Friction::Laminar`] (the paper): `Δp = R_c q`, `R_c = 128 μ L / (π d⁴)`.
//! - [`Friction::AllRegime`]: `Δp = (f(Re) L/d + K) ρ v|v| / 2`, `v = q/A_c`,
//!   with Churchill's (1977) smooth-pipe Darcy factor, continuous over
//!   laminar, transition and turbulent flow. Since `f = (64/Re) φ(Re)` with
//!   `φ ≥ 1`, `Δp = R_c q φ(Re) + k_m q|q|`, `k_m = K ρ / (2 A_c²)`: odd,
//!   strictly increasing, C¹, with slope `R_c` at `q = 0` and secant
//!   `Δp(q)/q ≥ R_c` everywhere (what the bracketed flow solve needs).
//! - [`Dynamics::QuasiSteady`] (the paper): `Δp = Δp_qs(q)`, no state.
//! - [`Dynamics::Inertance`]: `Δp = Δp_qs(q) + I_c q̇`, `I_c = ρ L / A_c`.
//! - [`Dynamics::Unsteady`]: laminar frequency-dependent friction. Exactly,
//!   the series impedance of the line is Womersley's
//!   `Z(jω) = R_c · impedance_ratio(α)` ([`crate::womersley`]). In the time
//!   domain Zielke's weighting-function form with the fitted terms
//!   `(n_i, m_i)` of [`crate::womersley::WEIGHTING_TERMS`]:
//!   `Δp = Δp_qs(q) + I_c q̇ + (R_c/2) Σ y_i`,
//!   `ẏ_i = −(n_i ν / r²) y_i + m_i q̇` (one state per term). With all-regime
//!   friction the unsteady terms stay laminar (an approximation: turbulence
//!   changes the velocity profile the kernel assumes).
//!
//! Linearisations, like the valve's (§3.4): tangent (slope at 0 = `R_c`),
//! harmonic describing function at a flow amplitude, and the Gaussian
//! (stochastic) equivalent `E[Δp_qs'(q)]`, by adaptive Gauss–Kronrod
//! quadrature of hps-metrics.

use std::f64::consts::PI;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::womersley::{self, WeightingTerm};

/// Laminar limit of the Reynolds number used for validity warnings.
pub const LAMINAR_REYNOLDS_LIMIT: f64 = 2300.0;
/// Above this Womersley number at the frequencies that matter, the
/// quasi-steady law is itself an approximation (MODEL.md §3.5a).
pub const QUASI_STEADY_WOMERSLEY_LIMIT: f64 = 1.0;

/// Friction regime of the quasi-steady pressure drop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Friction {
    /// Hagen–Poiseuille, the paper's law.
    #[default]
    Laminar,
    /// Churchill (1977) Darcy factor over all regimes plus minor losses K.
    AllRegime,
}

impl Friction {
    /// The name used in the vehicle file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Friction::Laminar => "laminar",
            Friction::AllRegime => "all-regime",
        }
    }
}

/// Dynamics of the line on top of the quasi-steady drop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Dynamics {
    /// No state for the flow (the paper).
    #[default]
    QuasiSteady,
    /// Line inertance `ρ L / A_c`: the flow is a state.
    Inertance,
    /// Frequency-dependent laminar friction (Womersley / Zielke).
    Unsteady,
}

impl Dynamics {
    /// The name used in the vehicle file and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Dynamics::QuasiSteady => "quasi-steady",
            Dynamics::Inertance => "inertance",
            Dynamics::Unsteady => "unsteady",
        }
    }
}

/// Churchill's constants: `A = (2.457 · 0.9 · ln(Re/7))^16`, `B = (37530/Re)^16`.
const CHURCHILL_A: f64 = 2.457 * 0.9;
const CHURCHILL_B: f64 = 37_530.0;
/// Below this Reynolds number Churchill's φ equals 1 to double precision.
const CHURCHILL_LAMINAR_RE: f64 = 600.0;
/// Below this Reynolds number Churchill's φ is evaluated directly (powers of
/// `Re` up to `Re^12` stay far from overflow: `(Re/8)^12 < 1e86`); above it,
/// in logarithms.
const CHURCHILL_DIRECT_RE: f64 = 1e8;
/// Below this `s` the series `(1+s)^(1/12) = 1 + s/12 − 11 s²/288 + …` to
/// three terms is exact to double precision (the next is `< 2e-20`).
const CHURCHILL_SERIES_S: f64 = 1e-5;

/// The compiled law of one conductor, SI.
#[derive(Clone, Debug, PartialEq)]
pub struct ConductorLaw {
    pub friction: Friction,
    pub dynamics: Dynamics,
    /// Inner diameter d, m.
    pub diameter: f64,
    /// Length L, m.
    pub length: f64,
    /// Oil density ρ, kg/m³, and dynamic viscosity μ, Pa s.
    pub rho: f64,
    pub mu: f64,
    /// Hagen–Poiseuille resistance `R_c = 128 μ L / (π d⁴)`, Pa s/m³.
    pub r_c: f64,
    /// Physical line inertance `I_c = ρ L / A_c`, Pa s²/m³ (whether used or not).
    pub line_inertance_pa_s2_per_m3: f64,
    /// Sum of minor-loss coefficients K, dimensionless (all-regime only).
    pub minor_loss: f64,
    /// `k_m = K ρ / (2 A_c²)`, Pa s²/m⁶ (0 for laminar).
    pub k_m: f64,
    /// Hagen–Poiseuille conductance `π d⁴ / (128 μ L)`, m³/(s Pa): the
    /// laminar law is evaluated as `q / G_c`, as the paper writes it.
    g_c: f64,
    /// Weighting-function terms `(rate n_i ν/r², weight m_i)` (unsteady only).
    terms: Vec<(f64, f64)>,
    /// `4 ρ / (π d μ)`, s/m³: the Reynolds number per unit flow.
    reynolds_per_flow: f64,
}

impl ConductorLaw {
    /// A law for a line of diameter `d` and length `l` (m) in oil of density
    /// `rho` and viscosity `mu`, with minor losses `k` (used by all-regime).
    pub fn new(
        friction: Friction,
        dynamics: Dynamics,
        d: f64,
        l: f64,
        k: f64,
        rho: f64,
        mu: f64,
    ) -> ConductorLaw {
        let area = PI * d * d / 4.0;
        let minor_loss = match friction {
            Friction::Laminar => 0.0,
            Friction::AllRegime => k,
        };
        let r = 0.5 * d;
        let rate = mu / (rho * r * r);
        let terms = if dynamics == Dynamics::Unsteady {
            womersley::WEIGHTING_TERMS
                .iter()
                .map(|&WeightingTerm { n, m }| (n * rate, m))
                .collect()
        } else {
            Vec::new()
        };
        ConductorLaw {
            terms,
            friction,
            dynamics,
            diameter: d,
            length: l,
            rho,
            mu,
            r_c: 1.0 / (PI * d.powi(4) / (128.0 * mu * l)),
            line_inertance_pa_s2_per_m3: rho * l / area,
            minor_loss,
            k_m: minor_loss * rho / (2.0 * area * area),
            g_c: PI * d.powi(4) / (128.0 * mu * l),
            reynolds_per_flow: 4.0 * rho / (PI * d * mu),
        }
    }

    /// Cross-section `π d² / 4`, m².
    pub fn area(&self) -> f64 {
        PI * self.diameter * self.diameter / 4.0
    }

    /// Hagen–Poiseuille conductance `1 / R_c`, m³/(s Pa).
    pub fn conductance(&self) -> f64 {
        self.g_c
    }

    /// The inertance the dynamics uses: `I_c` for inertance and unsteady, else 0, Pa s²/m³.
    pub fn inertance(&self) -> f64 {
        match self.dynamics {
            Dynamics::QuasiSteady => 0.0,
            Dynamics::Inertance | Dynamics::Unsteady => self.line_inertance_pa_s2_per_m3,
        }
    }

    /// True when the law itself makes the flow a state.
    pub fn has_flow_state(&self) -> bool {
        self.dynamics != Dynamics::QuasiSteady
    }

    /// Reynolds number `4 ρ |q| / (π d μ)` of the flow `q` (m³/s).
    pub fn reynolds(&self, q: f64) -> f64 {
        self.reynolds_per_flow * q.abs()
    }

    /// Womersley number `r √(ω ρ / μ)` at angular frequency `omega` (rad/s).
    pub fn womersley(&self, omega: f64) -> f64 {
        0.5 * self.diameter * (omega.abs() * self.rho / self.mu).sqrt()
    }

    /// Kinematic viscosity over the radius squared, `ν / r²`, 1/s: the time
    /// scale of viscous diffusion across the line.
    pub fn viscous_rate(&self) -> f64 {
        let r = 0.5 * self.diameter;
        self.mu / (self.rho * r * r)
    }

    // ---- quasi-steady friction ------------------------------------------

    /// `φ(Re) = f Re / 64 ≥ 1` and `Re φ'(Re)`.
    ///
    /// `φ = (1 + s)^(1/12)`, `s = (Re/8)^12 (A + B)^(−3/2)`, and
    /// `Re s'(Re) = s (12 − 1.5 Re (ln(A + B))')` with
    /// `Re (ln(A + B))' = 16 [(2.457·0.9 / u) A − B] / (A + B)`,
    /// `u = 2.457·0.9 ln(Re/7)`.
    fn churchill_phi(re: f64) -> (f64, f64) {
        // s = (Re/8)^12 (A + B)^(−3/2) ≤ Re^36 / (8^12 · 37530^24) < 1e-20
        // below Re = 600, where φ = 1 + s/12 is 1 to double precision: the
        // laminar branch exactly (and without a transcendental function).
        if re < CHURCHILL_LAMINAR_RE {
            return (1.0, 0.0);
        }
        if re < CHURCHILL_DIRECT_RE {
            return Self::churchill_phi_direct(re);
        }
        Self::churchill_phi_logarithmic(re)
    }

    /// [`ConductorLaw::churchill_phi`] for `600 ≤ Re < 1e8` from the powers
    /// themselves: one logarithm and one square root, and the series of
    /// `(1 + s)^(1/12)` while `s < 1e-5` (up to Re ≈ 1 630), else one
    /// `ln_1p` and one `exp`. The flow solve and the right-hand side call it
    /// at every evaluation once a line leaves the laminar range.
    fn churchill_phi_direct(re: f64) -> (f64, f64) {
        let u = CHURCHILL_A * (re / 7.0).ln();
        let a = u.powi(16);
        let b = (CHURCHILL_B / re).powi(16);
        let t = a + b;
        let s = (re / 8.0).powi(12) / (t * t.sqrt());
        let (phi, ratio) = if s < CHURCHILL_SERIES_S {
            // φ and φ / (1 + s) = (1 + s)^(−11/12).
            (
                1.0 + s * (1.0 / 12.0 - s * (11.0 / 288.0 - s * (253.0 / 10368.0))),
                1.0 - s * (11.0 / 12.0 - s * (253.0 / 288.0 - s * (8855.0 / 10368.0))),
            )
        } else {
            let phi = (s.ln_1p() / 12.0).exp();
            (phi, phi / (1.0 + s))
        };
        let dlab = 16.0 * (CHURCHILL_A / u * a - b) / t;
        let re_ds = s * (12.0 - 1.5 * dlab);
        (phi, re_ds * ratio / 12.0)
    }

    /// [`ConductorLaw::churchill_phi`] in logarithms, so that nothing
    /// overflows at any `Re ≥ 600`.
    fn churchill_phi_logarithmic(re: f64) -> (f64, f64) {
        let ln_re = re.ln();
        let u = CHURCHILL_A * (ln_re - 7f64.ln());
        let la = if u == 0.0 {
            f64::NEG_INFINITY
        } else {
            16.0 * u.abs().ln()
        };
        let lb = 16.0 * (CHURCHILL_B.ln() - ln_re);
        let (hi, lo) = if la > lb { (la, lb) } else { (lb, la) };
        let lab = hi + (lo - hi).exp().ln_1p();
        let s = (12.0 * (ln_re - 8f64.ln()) - 1.5 * lab).exp();
        let ln1s = s.ln_1p();
        let phi = (ln1s / 12.0).exp();
        // Re d(ln(A+B))/dRe = 16 [ (2.457·0.9 / u) A/(A+B) − B/(A+B) ],
        // with A/(A+B) + B/(A+B) = 1.
        let wa = (la - lab).exp();
        let dlab = 16.0 * (if u == 0.0 { 0.0 } else { CHURCHILL_A / u * wa } - (1.0 - wa));
        let re_ds = s * (12.0 - 1.5 * dlab);
        // (1 + s)^(11/12) = (1 + s) / φ.
        let re_dphi = re_ds * phi / (12.0 * (1.0 + s));
        (phi, re_dphi)
    }

    /// Darcy friction factor of Churchill (1977) for a smooth pipe at `re`.
    pub fn churchill_darcy(re: f64) -> f64 {
        64.0 / re * Self::churchill_phi(re).0
    }

    /// Quasi-steady pressure drop for flow `q` (m³/s, `from` → `to`), Pa.
    pub fn pressure_drop(&self, q: f64) -> f64 {
        match self.friction {
            Friction::Laminar => q / self.g_c,
            Friction::AllRegime => {
                let (phi, _) = Self::churchill_phi(self.reynolds(q));
                self.r_c * q * phi + self.k_m * q * q.abs()
            }
        }
    }

    /// `dΔp_qs/dq`, Pa s/m³.
    pub fn slope(&self, q: f64) -> f64 {
        match self.friction {
            Friction::Laminar => self.r_c,
            Friction::AllRegime => {
                let (phi, re_dphi) = Self::churchill_phi(self.reynolds(q));
                self.r_c * (phi + re_dphi) + 2.0 * self.k_m * q.abs()
            }
        }
    }

    /// A lower bound of the slope `dΔp_qs/dq` over all flows (hence also of
    /// the secant `Δp_qs(q) / q`), Pa s/m³: `R_c`, since Churchill's factor
    /// and the minor losses only add to the laminar drop, and more steeply
    /// as the flow grows. It brackets the flow solve from any point
    /// ([`crate::model::monotone_root`]).
    pub fn min_slope(&self) -> f64 {
        self.r_c
    }

    /// `∫₀^q Δp_qs` (the convex potential whose derivative is the law), Pa m³/s.
    pub fn potential(&self, q: f64) -> f64 {
        match self.friction {
            Friction::Laminar => q * q / (2.0 * self.g_c),
            Friction::AllRegime => {
                // φ turns sharply at the transition: adaptive quadrature.
                let a = q.abs();
                let laminar_part = quad(|s| s * Self::churchill_phi(self.reynolds(s)).0, 0.0, a);
                self.r_c * laminar_part + self.k_m * a * a * a / 3.0
            }
        }
    }

    // ---- linearisations ---------------------------------------------------

    /// Tangent resistance at zero flow (the Jacobian), Pa s/m³.
    pub fn tangent_resistance(&self) -> f64 {
        self.r_c
    }

    /// Describing-function resistance for a harmonic flow of amplitude `q_hat`
    /// (m³/s): `(1/(π q̂)) ∫₀^{2π} Δp_qs(q̂ sin θ) sin θ dθ`, Pa s/m³.
    pub fn harmonic_resistance(&self, q_hat: f64) -> f64 {
        if self.friction == Friction::Laminar || q_hat <= 0.0 {
            return self.r_c;
        }
        // Odd law: four times the quarter period.
        let r = quad(
            |t| self.pressure_drop(q_hat * t.sin()) * t.sin(),
            0.0,
            0.5 * PI,
        );
        4.0 * r / (PI * q_hat)
    }

    /// Gaussian-equivalent resistance `E[Δp_qs'(q)]` for a zero-mean Gaussian
    /// flow of standard deviation `sigma_q` (m³/s), Pa s/m³.
    pub fn stochastic_resistance(&self, sigma_q: f64) -> f64 {
        if self.friction == Friction::Laminar || sigma_q <= 0.0 {
            return self.r_c;
        }
        // The slope is even: 2 ∫₀^∞ Δp'(σ t) φ(t) dt, φ the standard normal density.
        let density = |t: f64| (-0.5 * t * t).exp() / (2.0 * PI).sqrt();
        2.0 * quad(|t| self.slope(sigma_q * t) * density(t), 0.0, 12.0)
    }

    // ---- unsteady friction --------------------------------------------------

    /// The weighting-function terms `(rate n_i ν/r² in 1/s, weight m_i)` the
    /// time-domain form uses (empty unless the dynamics is unsteady).
    pub fn weighting_terms(&self) -> &[(f64, f64)] {
        &self.terms
    }

    /// Number of weighting-function states of this conductor.
    pub fn n_weighting_states(&self) -> usize {
        self.terms.len()
    }

    /// The line's series impedance at `omega` (rad/s) with the quasi-steady
    /// resistance linearised to `r_eq` (Pa s/m³), exactly as the dynamics
    /// defines it: `r_eq` (quasi-steady), `r_eq + jω I_c` (inertance), or
    /// Womersley's `Z(jω) + (r_eq − R_c)` (unsteady), Pa s/m³.
    pub fn impedance(&self, omega: f64, r_eq: f64) -> Complex64 {
        match self.dynamics {
            Dynamics::QuasiSteady => Complex64::new(r_eq, 0.0),
            Dynamics::Inertance => Complex64::new(r_eq, omega * self.inertance()),
            Dynamics::Unsteady => {
                let z = womersley::impedance_ratio(self.womersley(omega)) * self.r_c;
                let z = if omega < 0.0 { z.conj() } else { z };
                z + (r_eq - self.r_c)
            }
        }
    }

    /// The impedance the rational (fitted-state) form implies at `omega`:
    /// `r_eq + jω I_c + (R_c/2) Σ m_i jω / (jω + n_i ν/r²)`, Pa s/m³.
    pub fn rational_impedance(&self, omega: f64, r_eq: f64) -> Complex64 {
        let jw = Complex64::new(0.0, omega);
        let mut z = Complex64::new(r_eq, 0.0) + jw * self.inertance();
        for &(rate, m) in self.weighting_terms() {
            z += 0.5 * self.r_c * m * jw / (jw + rate);
        }
        z
    }

    /// What the exact impedance adds to the inertance form `r_eq + jω I_c`:
    /// `Z(jω) − R_c − jω I_c` for unsteady lines (0 otherwise), Pa s/m³. It
    /// closes the conductor's port in the exact frequency response.
    pub fn unsteady_excess(&self, omega: f64) -> Complex64 {
        if self.dynamics != Dynamics::Unsteady {
            return Complex64::new(0.0, 0.0);
        }
        // Z/R_c − 1 − jα²/8 without the cancellation of the subtraction.
        let e = womersley::excess_ratio(self.womersley(omega)) * self.r_c;
        if omega < 0.0 {
            e.conj()
        } else {
            e
        }
    }
}

/// `∫_a^b f` by the adaptive Gauss–Kronrod quadrature of hps-metrics (1e-12 relative).
fn quad(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let config = hps_metrics::QuadConfig {
        rel_tol: 1e-12,
        ..hps_metrics::QuadConfig::default()
    };
    match hps_metrics::integrate(|x, out| out[0] = f(x), 1, a, b, &[], &config) {
        Ok(q) => q.values[0],
        Err(_) => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::ConductorLaw;

    /// Second method: the direct evaluation of Churchill's φ and `Re φ'`
    /// against the logarithmic one (the form that cannot overflow) on 4 000
    /// log-spaced Re in [600, 1e8], across the series switch at s = 1e-5.
    /// Tolerance: 1e-14 relative on φ and 1e-11 on `Re φ'`, set by the
    /// logarithmic form, which takes `s` from an exponential of an argument up
    /// to ~100 (a review's 50-digit check on this grid found it off by up to
    /// 4.6e-15 on φ and 5.3e-14 on `Re φ'`, the direct form by 1.5e-15 and
    /// 2.5e-15).
    #[test]
    fn direct_churchill_matches_logarithmic_form() {
        for i in 0..=4000 {
            let re = 600.0 * (1e8f64 / 600.0).powf(i as f64 / 4000.0);
            let (phi, dphi) = ConductorLaw::churchill_phi_direct(re);
            let (phi_log, dphi_log) = ConductorLaw::churchill_phi_logarithmic(re);
            assert!(
                (phi - phi_log).abs() <= 1e-14 * phi_log,
                "Re {re}: {phi} vs {phi_log}"
            );
            assert!(
                (dphi - dphi_log).abs() <= 1e-11 * dphi_log.abs(),
                "Re {re}: {dphi:e} vs {dphi_log:e}"
            );
        }
    }
}
