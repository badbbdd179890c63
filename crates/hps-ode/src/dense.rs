//! Dense output: Shampine's 4th-order continuous extension of one accepted Dormand–Prince step.

/// The interpolating polynomial of one accepted step `[t_old, t_new]`.
///
/// `y(t_old + θ h) = r1 + θ (r2 + (1−θ) (r3 + θ (r4 + (1−θ) r5)))`, `h = t_new − t_old`,
/// with Hairer's `CONTD5` coefficients. It is 4th-order accurate, matches
/// `y_old` and `y_new` exactly and its derivative matches `f(t_old, y_old)` and
/// `f(t_new, y_new)`, so it is C¹ across steps. Meant for `t` in
/// `[t_old, t_new]`; outside it extrapolates.
#[derive(Debug, Clone, Copy)]
pub struct Interpolant<'a> {
    pub(crate) t_old: f64,
    pub(crate) t_new: f64,
    pub(crate) n: usize,
    /// `r1 | r2 | r3 | r4 | r5`, each of length `n`.
    pub(crate) coeffs: &'a [f64],
    pub(crate) y_new: &'a [f64],
}

impl<'a> Interpolant<'a> {
    /// Start of the step (s).
    pub fn t_old(&self) -> f64 {
        self.t_old
    }

    /// End of the step (s).
    pub fn t_new(&self) -> f64 {
        self.t_new
    }

    /// Number of state components.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The state at the start of the step.
    pub fn y_old(&self) -> &'a [f64] {
        &self.coeffs[..self.n]
    }

    /// The state at the end of the step.
    pub fn y_new(&self) -> &'a [f64] {
        self.y_new
    }

    #[inline]
    fn theta(&self, t: f64) -> f64 {
        (t - self.t_old) / (self.t_new - self.t_old)
    }

    /// Component `i` of the interpolated state at time `t` (s). `None` if
    /// `i ≥ dim()`. At `t == t_new` it returns `y_new` exactly.
    pub fn component(&self, i: usize, t: f64) -> Option<f64> {
        if i >= self.n {
            return None;
        }
        if t == self.t_new {
            return Some(self.y_new[i]);
        }
        let th = self.theta(t);
        let th1 = 1.0 - th;
        let n = self.n;
        let c = self.coeffs;
        Some(
            c[i] + th
                * (c[n + i] + th1 * (c[2 * n + i] + th * (c[3 * n + i] + th1 * c[4 * n + i]))),
        )
    }

    /// Writes the interpolated state at time `t` (s) into `out`. Writes
    /// `min(out.len(), dim())` components. At `t == t_new` it copies `y_new`
    /// exactly.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        if t == self.t_new {
            for (o, y) in out.iter_mut().zip(self.y_new) {
                *o = *y;
            }
            return;
        }
        let th = self.theta(t);
        let th1 = 1.0 - th;
        let (r1, rest) = self.coeffs.split_at(n);
        let (r2, rest) = rest.split_at(n);
        let (r3, rest) = rest.split_at(n);
        let (r4, r5) = rest.split_at(n);
        for (i, o) in out.iter_mut().enumerate().take(n) {
            *o = r1[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
        }
    }

    /// Writes the time derivative of the interpolant at `t` (s) into `out`
    /// (state units per second); `min(out.len(), dim())` components.
    pub fn eval_derivative(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let h = self.t_new - self.t_old;
        let th = self.theta(t);
        let th1 = 1.0 - th;
        let (_, rest) = self.coeffs.split_at(n);
        let (r2, rest) = rest.split_at(n);
        let (r3, rest) = rest.split_at(n);
        let (r4, r5) = rest.split_at(n);
        for (i, o) in out.iter_mut().enumerate().take(n) {
            // Differentiate the nested form from the inside out (d/dθ).
            let p = r4[i] + th1 * r5[i];
            let dp = -r5[i];
            let q = r3[i] + th * p;
            let dq = p + th * dp;
            let s = r2[i] + th1 * q;
            let ds = -q + th1 * dq;
            *o = (s + th * ds) / h;
        }
    }
}
