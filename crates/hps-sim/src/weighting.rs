//! Exact stepping of the unsteady-friction (weighting-function) states.
//!
//! Each unsteady conductor carries states `ẏ_i = −b_i y_i + m_i q̇`
//! (MODEL.md §3.5a, `b_i = n_i ν / r²`). Their rates reach 1e3–1e4 1/s for
//! thin lines, so an explicit integrator would be limited by them. They are
//! linear and driven by the conductor flow q alone, so they are not given to
//! Dormand–Prince: from the last accepted point (the anchor: `t0`, `q0`,
//! `q̇0`, `y0`) they are evaluated in closed form at any later time, with `q`
//! taken as the quadratic through `q0` with slope `q̇0` and the stage's own
//! `q`:
//!
//! ```text
//!   y(t0 + τ) = e^{−z} y0 + m [ q̇0 τ φ1(z) + 2 (q − q0 − q̇0 τ) φ2(z) ],   z = b τ,
//!   φ1(z) = (1 − e^{−z}) / z,   φ2(z) = (z − 1 + e^{−z}) / z²,
//! ```
//!
//! which is exact when `q` is quadratic over the step, tends to
//! `y0 + m (q − q0)` for slow terms and to the quasi-static `(m / b) q̇` for
//! fast ones, and is unconditionally stable. At each accepted point the
//! anchor moves on (the integrator's `accepted` hook), so the states stay
//! consistent with the integrated flow.

use std::cell::{Cell, RefCell};

use hps_model::Model;

/// The anchored weighting-function states of every unsteady conductor.
#[derive(Clone, Debug)]
pub(crate) struct Weighting {
    /// Index of each unsteady conductor's flow in the ODE state.
    flow_index: Vec<usize>,
    /// Per term (flattened, conductor-major): rate b_i (1/s) and weight m_i.
    rate: Vec<f64>,
    weight: Vec<f64>,
    /// Terms per conductor.
    n_terms: usize,
    /// Anchor time, s; flows and flow rates per conductor; states per term.
    t0: f64,
    q0: Vec<f64>,
    qd0: Vec<f64>,
    y0: Vec<f64>,
    /// Scratch for the next anchor's states.
    y_next: Vec<f64>,
    /// The distinct rates (by bits): conductors of the same law share
    /// theirs, so `phi12` is evaluated once per distinct rate and step.
    distinct: Vec<f64>,
    /// Per term, the index of its rate in `distinct`.
    rate_index: Vec<usize>,
    /// Scratch: `phi12` of each distinct rate at `phi_tau` (the last `τ`
    /// asked for: Dormand–Prince evaluates its last two stages at the same
    /// time, so every step would compute the same factors twice).
    phi: RefCell<Vec<(f64, f64, f64)>>,
    phi_tau: Cell<f64>,
}

/// `e^{−z}`, `φ1(z) = (1 − e^{−z}) / z` and `φ2(z) = (z − 1 + e^{−z}) / z²`,
/// z ≥ 0, from one exponential.
fn phi12(z: f64) -> (f64, f64, f64) {
    let em = -(-z).exp_m1();
    if z < 1e-4 {
        (
            1.0 - em,
            1.0 - z / 2.0 + z * z / 6.0,
            0.5 - z / 6.0 + z * z / 24.0,
        )
    } else {
        let inv = 1.0 / z;
        (1.0 - em, em * inv, (z - em) * inv * inv)
    }
}

impl Weighting {
    pub(crate) fn new(model: &Model) -> Weighting {
        let lay = &model.layout;
        let mut rate = Vec::new();
        let mut weight = Vec::new();
        let mut flow_index = Vec::new();
        for &c in &lay.unsteady {
            flow_index.push(lay.flow(c).expect("unsteady conductors carry a flow state"));
            for &(b, m) in model.conductors[c].law.weighting_terms() {
                rate.push(b);
                weight.push(m);
            }
        }
        let nc = flow_index.len();
        let mut distinct: Vec<f64> = Vec::new();
        let rate_index = rate
            .iter()
            .map(|&b: &f64| {
                distinct
                    .iter()
                    .position(|d| d.to_bits() == b.to_bits())
                    .unwrap_or_else(|| {
                        distinct.push(b);
                        distinct.len() - 1
                    })
            })
            .collect();
        Weighting {
            flow_index,
            n_terms: lay.n_terms,
            y0: vec![0.0; rate.len()],
            y_next: vec![0.0; rate.len()],
            rate,
            weight,
            t0: 0.0,
            q0: vec![0.0; nc],
            qd0: vec![0.0; nc],
            phi: RefCell::new(vec![(0.0, 0.0, 0.0); distinct.len()]),
            phi_tau: Cell::new(f64::NAN),
            distinct,
            rate_index,
        }
    }

    /// Number of weighting states (0 when no conductor is unsteady).
    pub(crate) fn len(&self) -> usize {
        self.rate.len()
    }

    /// Writes the weighting states at time `t` for the ODE state `x` into `y`.
    pub(crate) fn states_at(&self, t: f64, x: &[f64], y: &mut [f64]) {
        let tau = (t - self.t0).max(0.0);
        if tau == 0.0 {
            y[..self.y0.len()].copy_from_slice(&self.y0);
            return;
        }
        let mut phi = self.phi.borrow_mut();
        if self.phi_tau.get().to_bits() != tau.to_bits() {
            for (p, &b) in phi.iter_mut().zip(&self.distinct) {
                *p = phi12(b * tau);
            }
            self.phi_tau.set(tau);
        }
        for (c, &k) in self.flow_index.iter().enumerate() {
            let (q0, qd0) = (self.q0[c], self.qd0[c]);
            let dq = x[k] - q0;
            for i in c * self.n_terms..(c + 1) * self.n_terms {
                let (decay, p1, p2) = phi[self.rate_index[i]];
                y[i] = decay * self.y0[i]
                    + self.weight[i] * (qd0 * tau * p1 + 2.0 * (dq - qd0 * tau) * p2);
            }
        }
    }

    /// Moves the anchor to the accepted point `(t, x)` with derivative `dx`
    /// (the states there follow from the old anchor).
    pub(crate) fn advance(&mut self, t: f64, x: &[f64], dx: &[f64]) {
        if self.rate.is_empty() {
            return;
        }
        let mut next = std::mem::take(&mut self.y_next);
        self.states_at(t, x, &mut next);
        std::mem::swap(&mut self.y0, &mut next);
        self.y_next = next;
        for (c, &k) in self.flow_index.iter().enumerate() {
            self.q0[c] = x[k];
            self.qd0[c] = dx[k];
        }
        self.t0 = t;
    }
}
