//! The DOP853 pair (Hairer's `dop853`): an explicit Runge–Kutta method of order 8 with twelve stages and FSAL, the combined 5th/3rd-order error estimate and the 7th-order dense output (three more stages per accepted step).

use crate::dense::hermite_part;
use crate::dop853_tableau::{A, B, C, D, E3, E5};
use crate::pair::{eval, Pair};
use crate::settings::Settings;
use crate::solver::{IntegrationError, Stats};
use crate::system::OdeSystem;

/// Stages of a step (12), the FSAL stage and the three dense-output stages.
const STAGES: usize = 16;
/// Index of `f(t_new, y_new)`.
const END: usize = 12;

/// Stage storage of DOP853: `k` holds the 16 stage derivatives, stage `j`
/// at `k[j n .. (j + 1) n]`; stage 0 is `f(t, y)`.
pub(crate) struct Dop853 {
    n: usize,
    ys: Vec<f64>,
    k: Vec<f64>,
}

impl Dop853 {
    fn stage(&self, j: usize) -> &[f64] {
        &self.k[j * self.n..(j + 1) * self.n]
    }

    /// Component `i` of `Σ_j w_j k_j` over the non-zero entries of `row`.
    fn weighted(&self, row: &[(usize, f64)], i: usize) -> f64 {
        let n = self.n;
        row.iter().map(|&(j, w)| w * self.k[j * n + i]).sum()
    }

    /// `ys = y + h Σ_j a_j k_j` over the non-zero entries of `row`. The sum is
    /// formed first (one pass per entry), then scaled and added to `y`.
    fn combine(&mut self, y: &[f64], h: f64, row: &[(usize, f64)]) {
        let n = self.n;
        self.ys.fill(0.0);
        for &(j, a) in row {
            for (s, &kj) in self.ys.iter_mut().zip(&self.k[j * n..(j + 1) * n]) {
                *s += a * kj;
            }
        }
        for (s, &y) in self.ys.iter_mut().zip(y) {
            *s = y + h * *s;
        }
    }

    /// Evaluates stage `j` at time `t` from the state in `ys`.
    fn eval_stage<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        j: usize,
        t: f64,
        stats: &mut Stats,
    ) -> Result<bool, IntegrationError<S::Error>> {
        let n = self.n;
        eval(system, t, &self.ys, &mut self.k[j * n..(j + 1) * n], stats)
    }
}

impl Pair for Dop853 {
    const ORDER: i32 = 8;
    const BETA_WEIGHT: f64 = 0.2;
    const DENSE_TERMS: usize = 7;

    fn new(n: usize) -> Self {
        Self {
            n,
            ys: vec![0.0; n],
            k: vec![0.0; STAGES * n],
        }
    }

    fn f0(&self) -> &[f64] {
        self.stage(0)
    }

    fn f0_mut(&mut self) -> &mut [f64] {
        &mut self.k[..self.n]
    }

    fn scratch(&mut self) -> (&mut [f64], &mut [f64], &[f64]) {
        let n = self.n;
        let (f0, rest) = self.k.split_at_mut(n);
        (&mut self.ys, &mut rest[..n], f0)
    }

    fn hand_over(&mut self) {
        let n = self.n;
        self.k.copy_within(END * n..(END + 1) * n, 0);
    }

    /// Stages 1..=11, the 8th-order solution into `y1` and Hairer's error
    /// measure `|h| e5² / sqrt(n (e5² + 0.01 e3²))` (e5, e3: the scaled 2-norms
    /// of the 5th- and 3rd-order estimates), which behaves as h⁸ for small h
    /// and stays reliable for large h. The end point is not evaluated here.
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        t_new: f64,
        y: &[f64],
        y1: &mut [f64],
        settings: &Settings,
        stats: &mut Stats,
    ) -> Result<Option<f64>, IntegrationError<S::Error>> {
        for (j, (row, &c)) in A.iter().zip(&C).enumerate().take(END).skip(1) {
            self.combine(y, h, row);
            // c = 1 is the step's end: use t_new itself (exact at landings).
            let ts = if c == 1.0 { t_new } else { t + c * h };
            if !self.eval_stage(system, j, ts, stats)? {
                return Ok(None);
            }
        }
        self.combine(y, h, B);
        y1.copy_from_slice(&self.ys);
        let n = self.n;
        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..n {
            let sc = settings.atol.at(i) + settings.rtol.at(i) * y[i].abs().max(y1[i].abs());
            e5 += (self.weighted(E5, i) / sc).powi(2);
            e3 += (self.weighted(E3, i) / sc).powi(2);
        }
        // Hairer's `IF (DENO.LE.0) DENO = 1`: a zero estimate is a zero
        // error, and a NaN (overflowing stages) stays NaN, which the step
        // loop rejects as non-finite.
        let deno = e5 + 0.01 * e3;
        let deno = if deno <= 0.0 { 1.0 } else { deno };
        Ok(Some(h.abs() * e5 / (n as f64 * deno).sqrt()))
    }

    /// `f(t_new, y1)` (the FSAL stage), the three dense-output stages and
    /// Hairer's `CONTD8` coefficients:
    /// `Δy, h f0 − Δy, Δy − h f1 − (h f0 − Δy)` and four rows `h Σ d_j k_j`.
    fn complete<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        h: f64,
        t_new: f64,
        y: &[f64],
        y1: &[f64],
        coeffs: &mut [f64],
        stats: &mut Stats,
    ) -> Result<bool, IntegrationError<S::Error>> {
        let n = self.n;
        if !eval(
            system,
            t_new,
            y1,
            &mut self.k[END * n..(END + 1) * n],
            stats,
        )? {
            return Ok(false);
        }
        system.end_point_evaluated();
        for (j, (row, &c)) in A.iter().zip(&C).enumerate().skip(END + 1) {
            self.combine(y, h, row);
            if !self.eval_stage(system, j, t + c * h, stats)? {
                return Ok(false);
            }
        }
        let rest = hermite_part(h, y, y1, self.stage(0), self.stage(END), coeffs);
        for (row, out) in D.iter().zip(rest.chunks_exact_mut(n)) {
            for (i, o) in out.iter_mut().enumerate() {
                *o = h * self.weighted(row, i);
            }
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense::Interpolant;
    use std::convert::Infallible;

    /// A planar system with a closed-form solution that exercises nonlinear
    /// coupling between components: in polar form r' = r (1 − r²), φ' = 1, so
    /// r(t) = 1 / sqrt(1 + (1/r0² − 1) e^{−2t}), φ(t) = φ0 + t.
    struct LimitCycle;
    impl OdeSystem for LimitCycle {
        type Error = Infallible;
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
            let r2 = y[0] * y[0] + y[1] * y[1];
            dy[0] = y[0] * (1.0 - r2) - y[1];
            dy[1] = y[1] * (1.0 - r2) + y[0];
            Ok(())
        }
    }

    fn exact(t: f64) -> [f64; 2] {
        let r0: f64 = 0.5;
        let r = 1.0 / (1.0 + (1.0 / (r0 * r0) - 1.0) * (-2.0 * t).exp()).sqrt();
        [r * t.cos(), r * t.sin()]
    }

    /// Integrates [0, T] with `steps` equal steps; returns the end error and
    /// the largest error of the dense output at θ = 0.37 of each step.
    fn fixed_steps(steps: usize) -> (f64, f64) {
        let t_end = 2.0;
        let h = t_end / steps as f64;
        let mut pair = Dop853::new(2);
        let mut sys = LimitCycle;
        let mut stats = Stats::default();
        let settings = Settings::default();
        let mut y = exact(0.0).to_vec();
        let mut y1 = vec![0.0; 2];
        let mut coeffs = vec![0.0; (1 + Dop853::DENSE_TERMS) * 2];
        sys.rhs(0.0, &y, pair.f0_mut()).unwrap();
        let mut dense_err: f64 = 0.0;
        for s in 0..steps {
            let t = s as f64 * h;
            let t_new = t + h;
            pair.attempt(&mut sys, t, h, t_new, &y, &mut y1, &settings, &mut stats)
                .unwrap()
                .unwrap();
            assert!(pair
                .complete(&mut sys, t, h, t_new, &y, &y1, &mut coeffs, &mut stats)
                .unwrap());
            let ip = Interpolant {
                t_old: t,
                t_new,
                n: 2,
                coeffs: &coeffs,
                y_new: &y1,
            };
            let tm = t + 0.37 * h;
            let e = exact(tm);
            for (i, ei) in e.iter().enumerate() {
                dense_err = dense_err.max((ip.component(i, tm).unwrap() - ei).abs());
            }
            pair.hand_over();
            std::mem::swap(&mut y, &mut y1);
        }
        let e = exact(t_end);
        let end_err = (y[0] - e[0]).abs().max((y[1] - e[1]).abs());
        (end_err, dense_err)
    }

    /// The observed orders with fixed steps against the closed form: halving
    /// the step divides the global error by 2⁸ (order 8) and the dense
    /// output's local error by 2⁸ (a 7th-order interpolant has local error
    /// O(h⁸)). Tolerance: an observed order above 7.5 for both; an error in
    /// any coefficient drops the order to at most 7 (or far lower).
    #[test]
    fn observed_orders_are_eight_for_the_solution_and_the_dense_output() {
        // 5 and 10 steps keep both errors far above rounding (10 steps:
        // about 1e-12; 20 would be within 25 ulp of it).
        let (e1, d1) = fixed_steps(5);
        let (e2, d2) = fixed_steps(10);
        let order = (e1 / e2).log2();
        let dense_order = (d1 / d2).log2();
        assert!(e2 > 1e-13, "errors must stay above rounding: {e2:e}");
        assert!(order > 7.5, "solution order {order} ({e1:e} -> {e2:e})");
        assert!(
            dense_order > 7.5,
            "dense local order {dense_order} ({d1:e} -> {d2:e})"
        );
    }
}
