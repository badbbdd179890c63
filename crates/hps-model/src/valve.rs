//! The damper valve law between oil volumes 1 and 2 (MODEL.md §3.4), with the
//! floating piston's smoothed friction folded in (both are pressure drops that
//! grow with the valve flow, §3.3).
//!
//! `Δp(q) = R_lam q + k_v q|q| + (F_c / A_p) tanh(q / (A_p v_ε))`
//!
//! The turbulent orifice alone has zero slope at q = 0; the small laminar
//! series term `R_lam` keeps the law strictly monotone, so the flow can always
//! be found from a pressure difference without dividing by √Δp.

use crate::vehicle::{Friction, Valve};

#[derive(Clone, Debug, PartialEq)]
pub struct ValveLaw {
    /// Laminar series resistance R_lam = Re_c μ / (2 C_D² A_v d_h), Pa s/m³.
    pub r_lam: f64,
    /// Turbulent coefficient k_v = ρ / (2 C_D² A_v²), Pa s²/m⁶.
    pub k_v: f64,
    /// Floating-piston friction as a pressure, F_c / A_p, Pa.
    pub friction_pressure: f64,
    /// Flow at which the friction saturates, A_p v_ε, m³/s.
    pub friction_flow: f64,
}

impl ValveLaw {
    /// From the valve, the piston area (m²), the floating-piston friction and the oil.
    pub fn new(
        valve: &Valve,
        piston_area: f64,
        fp_friction: &Friction,
        rho: f64,
        mu: f64,
    ) -> ValveLaw {
        let cd = valve.discharge_coefficient;
        let av = valve.area_m2;
        let d_h = (4.0 * av / std::f64::consts::PI).sqrt();
        ValveLaw {
            r_lam: valve.laminar_reynolds * mu / (2.0 * cd * cd * av * d_h),
            k_v: rho / (2.0 * cd * cd * av * av),
            friction_pressure: fp_friction.force_n / piston_area,
            friction_flow: piston_area * fp_friction.smoothing_velocity_m_per_s,
        }
    }

    /// Pressure drop P1 − P2 for valve flow `q` (m³/s, volume 1 → 2), Pa.
    pub fn pressure_drop(&self, q: f64) -> f64 {
        let mut dp = self.r_lam * q + self.k_v * q * q.abs();
        if self.friction_pressure != 0.0 {
            dp += self.friction_pressure * (q / self.friction_flow).tanh();
        }
        dp
    }

    /// dΔp/dq, Pa s/m³.
    pub fn slope(&self, q: f64) -> f64 {
        let mut s = self.r_lam + 2.0 * self.k_v * q.abs();
        if self.friction_pressure != 0.0 {
            let t = (q / self.friction_flow).tanh();
            s += self.friction_pressure * (1.0 - t * t) / self.friction_flow;
        }
        s
    }

    /// A lower bound of the slope over all flows, Pa s/m³.
    pub fn min_slope(&self) -> f64 {
        self.r_lam
    }

    /// ∫₀^q Δp, J/m³·(m³/s) — the convex potential whose derivative is the law.
    pub fn potential(&self, q: f64) -> f64 {
        let mut p = 0.5 * self.r_lam * q * q + self.k_v * q.abs().powi(3) / 3.0;
        if self.friction_pressure != 0.0 {
            let x = (q / self.friction_flow).abs();
            let ln_cosh = x + (-2.0 * x).exp().ln_1p() - std::f64::consts::LN_2;
            p += self.friction_pressure * self.friction_flow * ln_cosh;
        }
        p
    }

    /// Tangent resistance at zero flow (the Jacobian), Pa s/m³.
    pub fn tangent_resistance(&self) -> f64 {
        self.slope(0.0)
    }

    /// Describing-function resistance for a harmonic flow of amplitude `q_hat`
    /// (m³/s): R_lam + (8/(3π)) k_v q̂, plus the friction's tangent slope, Pa s/m³.
    pub fn harmonic_resistance(&self, q_hat: f64) -> f64 {
        self.tangent_resistance() + 8.0 / (3.0 * std::f64::consts::PI) * self.k_v * q_hat
    }

    /// Equivalent resistance for a Gaussian flow with standard deviation
    /// `sigma_q` (m³/s): R_lam + √(8/π) k_v σ_q, plus the friction's tangent slope, Pa s/m³.
    pub fn stochastic_resistance(&self, sigma_q: f64) -> f64 {
        self.tangent_resistance() + (8.0 / std::f64::consts::PI).sqrt() * self.k_v * sigma_q
    }
}
