//! The Dormand–Prince 5(4) pair (Hairer's `dopri5`): seven stages with FSAL, the embedded 4th-order error estimate and Shampine's dense output.

use crate::dense::hermite_part;
use crate::pair::{eval, Pair};
use crate::settings::Settings;
use crate::solver::{IntegrationError, Stats};
use crate::system::OdeSystem;
use crate::tableau::*;

/// Stage storage of the Dormand–Prince pair.
pub(crate) struct Dopri5 {
    n: usize,
    ys: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
}

impl Pair for Dopri5 {
    const ORDER: i32 = 5;
    const BETA_WEIGHT: f64 = 0.75;
    const DENSE_TERMS: usize = 4;

    fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        Self {
            n,
            ys: z(),
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
        }
    }

    fn f0(&self) -> &[f64] {
        &self.k1
    }

    fn f0_mut(&mut self) -> &mut [f64] {
        &mut self.k1
    }

    fn scratch(&mut self) -> (&mut [f64], &mut [f64], &[f64]) {
        (&mut self.ys, &mut self.k2, &self.k1)
    }

    fn hand_over(&mut self) {
        std::mem::swap(&mut self.k1, &mut self.k7);
    }

    /// Leaves the 5th-order solution in `y1` and its derivative in `k7` (the
    /// FSAL stage, evaluated in every trial step: the end point is evaluated
    /// before the error test).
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
        // Each stage's combination is a zip over whole slices (no bounds checks,
        // so it vectorises), in the same operation order as the tableau reads.
        let n = self.n;
        let w = self;
        for ((ys, &y), &k1) in w.ys.iter_mut().zip(y).zip(&w.k1) {
            *ys = y + h * A21 * k1;
        }
        if !eval(system, t + C2 * h, &w.ys, &mut w.k2, stats)? {
            return Ok(None);
        }
        for (((ys, &y), &k1), &k2) in w.ys.iter_mut().zip(y).zip(&w.k1).zip(&w.k2) {
            *ys = y + h * (A31 * k1 + A32 * k2);
        }
        if !eval(system, t + C3 * h, &w.ys, &mut w.k3, stats)? {
            return Ok(None);
        }
        let stage = w.ys.iter_mut().zip(y).zip(&w.k1).zip(&w.k2).zip(&w.k3);
        for ((((ys, &y), &k1), &k2), &k3) in stage {
            *ys = y + h * (A41 * k1 + A42 * k2 + A43 * k3);
        }
        if !eval(system, t + C4 * h, &w.ys, &mut w.k4, stats)? {
            return Ok(None);
        }
        let stage =
            w.ys.iter_mut()
                .zip(y)
                .zip(&w.k1)
                .zip(&w.k2)
                .zip(&w.k3)
                .zip(&w.k4);
        for (((((ys, &y), &k1), &k2), &k3), &k4) in stage {
            *ys = y + h * (A51 * k1 + A52 * k2 + A53 * k3 + A54 * k4);
        }
        if !eval(system, t + C5 * h, &w.ys, &mut w.k5, stats)? {
            return Ok(None);
        }
        let stage = (w.ys.iter_mut().zip(y))
            .zip(w.k1.iter().zip(&w.k2))
            .zip(w.k3.iter().zip(&w.k4).zip(&w.k5));
        for (((ys, &y), (&k1, &k2)), ((&k3, &k4), &k5)) in stage {
            *ys = y + h * (A61 * k1 + A62 * k2 + A63 * k3 + A64 * k4 + A65 * k5);
        }
        if !eval(system, t_new, &w.ys, &mut w.k6, stats)? {
            return Ok(None);
        }
        let stage = (y1.iter_mut().zip(y))
            .zip(w.k1.iter().zip(&w.k3))
            .zip(w.k4.iter().zip(&w.k5).zip(&w.k6));
        for (((y1, &y), (&k1, &k3)), ((&k4, &k5), &k6)) in stage {
            *y1 = y + h * (A71 * k1 + A73 * k3 + A74 * k4 + A75 * k5 + A76 * k6);
        }
        if !eval(system, t_new, y1, &mut w.k7, stats)? {
            return Ok(None);
        }
        system.end_point_evaluated();
        let mut sum = 0.0;
        let stages = (w.k1.iter().zip(&w.k3).zip(&w.k4))
            .zip(w.k5.iter().zip(&w.k6).zip(&w.k7))
            .zip(y.iter().zip(y1.iter()));
        for (i, ((((&k1, &k3), &k4), ((&k5, &k6), &k7)), (&y, &y1))) in stages.enumerate() {
            let e = h * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7);
            let sc = settings.atol.at(i) + settings.rtol.at(i) * y.abs().max(y1.abs());
            sum += (e / sc) * (e / sc);
        }
        Ok(Some((sum / n as f64).sqrt()))
    }

    /// Hairer's `CONTD5` coefficients; the end derivative is already in `k7`,
    /// so nothing is evaluated.
    fn complete<S: OdeSystem + ?Sized>(
        &mut self,
        _system: &mut S,
        _t: f64,
        h: f64,
        _t_new: f64,
        y: &[f64],
        y1: &[f64],
        coeffs: &mut [f64],
        _stats: &mut Stats,
    ) -> Result<bool, IntegrationError<S::Error>> {
        let r5 = hermite_part(h, y, y1, &self.k1, &self.k7, coeffs);
        let slopes = (self.k1.iter().zip(&self.k3).zip(&self.k4))
            .zip(self.k5.iter().zip(&self.k6).zip(&self.k7));
        for (c5, (((&k1, &k3), &k4), ((&k5, &k6), &k7))) in r5.iter_mut().zip(slopes) {
            *c5 = h * (D1 * k1 + D3 * k3 + D4 * k4 + D5 * k5 + D6 * k6 + D7 * k7);
        }
        Ok(true)
    }
}
