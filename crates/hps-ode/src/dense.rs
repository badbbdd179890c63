//! Dense output: the continuous extension of one accepted step, for either pair (Shampine's 4th-order one for Dormand–Prince 5(4), Hairer's 7th-order one for DOP853).

/// Writes the part both pairs' continuous extensions share into the first
/// four coefficient vectors of `coeffs`: `c0 = y`, `c1 = Δy`,
/// `c2 = h f0 − Δy`, `c3 = Δy − h f1 − c2` (`Δy = y1 − y`; the cubic Hermite
/// interpolant of the step, Hairer's `CONTD5`/`CONTD8` rows 1–4), and
/// returns the rest of `coeffs` for the pair's own higher rows.
pub(crate) fn hermite_part<'c>(
    h: f64,
    y: &[f64],
    y1: &[f64],
    f0: &[f64],
    f1: &[f64],
    coeffs: &'c mut [f64],
) -> &'c mut [f64] {
    let n = y.len();
    let (c0, rest) = coeffs.split_at_mut(n);
    let (c1, rest) = rest.split_at_mut(n);
    let (c2, rest) = rest.split_at_mut(n);
    let (c3, rest) = rest.split_at_mut(n);
    let ends = y.iter().zip(y1).zip(f0.iter().zip(f1));
    let rows = (c0.iter_mut().zip(c1.iter_mut())).zip(c2.iter_mut().zip(c3.iter_mut()));
    for (((&y, &y1), (&f0, &f1)), ((r0, r1), (r2, r3))) in ends.zip(rows) {
        let ydiff = y1 - y;
        let bspl = h * f0 - ydiff;
        *r0 = y;
        *r1 = ydiff;
        *r2 = bspl;
        *r3 = ydiff - h * f1 - bspl;
    }
    rest
}

/// The interpolating polynomial of one accepted step `[t_old, t_new]`.
///
/// With `θ = (t − t_old)/h`, `h = t_new − t_old`, `θ₁ = 1 − θ` and coefficient
/// vectors `c0 = y_old, c1, …, cm`, it is the nested form of Hairer's codes:
///
/// ```text
/// y(t_old + θ h) = c0 + θ (c1 + θ₁ (c2 + θ (c3 + θ₁ (c4 + …))))
/// ```
///
/// (`m = 4`, `CONTD5`, for [`crate::Method::DormandPrince54`], 4th-order
/// accurate; `m = 7`, `CONTD8`, for [`crate::Method::Dop853`], 7th-order
/// accurate). It matches `y_old` and `y_new` exactly and its derivative matches
/// `f(t_old, y_old)` and `f(t_new, y_new)`, so it is C¹ across steps. Meant for
/// `t` in `[t_old, t_new]`; outside it extrapolates.
#[derive(Debug, Clone, Copy)]
pub struct Interpolant<'a> {
    pub(crate) t_old: f64,
    pub(crate) t_new: f64,
    pub(crate) n: usize,
    /// `c0 | c1 | … | cm`, each of length `n`.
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

    /// The number `m` of coefficient vectors after `y_old`.
    #[inline]
    fn terms(&self) -> usize {
        self.coeffs.len() / self.n - 1
    }

    /// Component `i` at `θ`: the nested form evaluated from the inside out
    /// (factor `θ` on odd levels, `1 − θ` on even ones).
    #[inline]
    fn value_at(&self, i: usize, th: f64) -> f64 {
        let (n, c) = (self.n, self.coeffs);
        let mut acc = 0.0;
        for k in (1..=self.terms()).rev() {
            let g = if k % 2 == 1 { th } else { 1.0 - th };
            acc = g * (c[k * n + i] + acc);
        }
        c[i] + acc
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
        Some(self.value_at(i, self.theta(t)))
    }

    /// Writes the interpolated state at time `t` (s) into `out`. Writes
    /// `min(out.len(), dim())` components. At `t == t_new` it copies `y_new`
    /// exactly.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        if t == self.t_new {
            for (o, y) in out.iter_mut().zip(self.y_new) {
                *o = *y;
            }
            return;
        }
        let (n, c) = (self.n, self.coeffs);
        let th = self.theta(t);
        let len = n.min(out.len());
        let out = &mut out[..len];
        // The nested form level by level over all components (each level a
        // vectorisable pass), the same operations per component as `value_at`.
        out.fill(0.0);
        for k in (1..=self.terms()).rev() {
            let g = if k % 2 == 1 { th } else { 1.0 - th };
            for (o, &ck) in out.iter_mut().zip(&c[k * n..]) {
                *o = g * (ck + *o);
            }
        }
        for (o, &c0) in out.iter_mut().zip(c) {
            *o += c0;
        }
    }

    /// Writes the time derivative of the interpolant at `t` (s) into `out`
    /// (state units per second); `min(out.len(), dim())` components.
    pub fn eval_derivative(&self, t: f64, out: &mut [f64]) {
        let (n, c) = (self.n, self.coeffs);
        let h = self.t_new - self.t_old;
        let th = self.theta(t);
        for (i, o) in out.iter_mut().enumerate().take(n) {
            // Inside out: p_k = g_k (c_k + p_{k+1}), so
            // p_k' = g_k' (c_k + p_{k+1}) + g_k p_{k+1}' with g' = ±1 (d/dθ).
            let (mut p, mut dp) = (0.0, 0.0);
            for k in (1..=self.terms()).rev() {
                let (g, dg) = if k % 2 == 1 {
                    (th, 1.0)
                } else {
                    (1.0 - th, -1.0)
                };
                let inner = c[k * n + i] + p;
                dp = dg * inner + g * dp;
                p = g * inner;
            }
            *o = dp / h;
        }
    }
}
