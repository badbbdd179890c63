//! Closing ports of a rational model with a frequency-dependent impedance: a
//! linear fractional transformation (LFT) evaluated per frequency.
//!
//! # What it is for
//!
//! A conductor with frequency-dependent (Womersley) friction has an exact
//! series impedance `Z(jω)` that is not rational. The linearisation builds a
//! rational model whose conductor impedance is `Z_rat(jω) = R + jωI`, and
//! gives each such conductor `k` one extra input `w_k` (a pressure injected
//! into its loop) and one extra output `q_k` (its flow). The exact model is
//! the rational one with each port closed by the missing impedance,
//!
//! ```text
//!   w_k = −δ_k(ω) q_k,        δ_k(ω) = Z_k(jω) − Z_rat,k(jω).
//! ```
//!
//! Nothing here knows about hydraulics: a [`PortClosure`] is a list of
//! (input, output, δ(ω)) triples.
//!
//! # The closed loop
//!
//! Split the rational response `G(jω)` of the augmented model (p + k outputs,
//! m + k inputs) into the non-port outputs `y`, the non-port inputs `u`, the
//! port outputs `q` and the port inputs `w`:
//!
//! ```text
//!   [y]   [G_yu  G_yw] [u]
//!   [q] = [G_qu  G_qw] [w],      w = −Δ q,   Δ = diag(δ_k(ω)).
//! ```
//!
//! Eliminating `w` gives `(I + G_qw Δ) q = G_qu u` and
//!
//! ```text
//!   G_closed(jω) = G_yu − G_yw Δ (I + G_qw Δ)⁻¹ G_qu        (p × m).
//! ```
//!
//! All four blocks come from one evaluation of the rational kernel, so they
//! include `D` and `jωE`.
//!
//! # Cost
//!
//! Per frequency: one evaluation of the rational `(p + k) × (m + k)` response
//! (modal, Hessenberg or dense, as chosen and verified for the augmented
//! model), the `k` calls of `δ_k(ω)`, an LU with partial pivoting of the
//! `k × k` matrix `I + G_qw Δ` with `m` right-hand sides (O(k³ + k²m)) and the
//! product `G_yw Δ X` (O(pkm)). Nothing is allocated per frequency when a
//! [`crate::FrfScratch`] is reused.
//!
//! # Accuracy
//!
//! The blocks are as accurate as the rational kernel (verified to 1e-10
//! relative, or to its conditioning, by default). The `k × k` solve is backward
//! stable, so the closed response is accurate to about that error times the
//! condition number of the loop, `(1 + ‖G_qw Δ‖₁) ‖(I + G_qw Δ)⁻¹‖₁` (at least
//! the ordinary condition number of `I + G_qw Δ`; for one port the
//! cancellation factor `(1 + |G_qw δ|) / |1 + G_qw δ|`), plus the error of
//! `δ_k` itself. The largest value at the check frequencies is recorded as
//! [`crate::Verification::port_loop_condition`]. Where `I + G_qw Δ` is
//! exactly singular (the closed loop has a pole on the imaginary axis) the
//! evaluation fails with [`FrfError::PortLoopSingular`].
//!
//! # Limits
//!
//! The poles of the closed loop are not computed (it is not a finite state
//! space): [`crate::FrfEvaluator::poles`] and [`crate::FrequencyGrid::auto`]
//! see the rational model's poles only, which the impedance shifts.

use std::fmt;
use std::sync::Arc;

use faer::c64;

use crate::error::FrfError;

/// The impedance that closes a port: `δ(ω)` with ω in rad/s, in the unit of
/// the port input per unit of the port output (for a conductor: Pa per m³/s).
pub type PortDelta = Arc<dyn Fn(f64) -> c64 + Send + Sync>;

/// One port: the model input `w` and output `q` closed by `w = −δ(ω) q`.
#[derive(Clone)]
pub struct Port {
    /// Index of the port input `w` among the model's inputs.
    pub input: usize,
    /// Index of the port output `q` among the model's outputs.
    pub output: usize,
    /// `δ(ω)`, ω in rad/s.
    pub delta: PortDelta,
}

impl Port {
    /// A port from input `input` to output `output`, closed by `delta(ω)`.
    pub fn new(
        input: usize,
        output: usize,
        delta: impl Fn(f64) -> c64 + Send + Sync + 'static,
    ) -> Self {
        Port {
            input,
            output,
            delta: Arc::new(delta),
        }
    }
}

impl fmt::Debug for Port {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Port")
            .field("input", &self.input)
            .field("output", &self.output)
            .finish_non_exhaustive()
    }
}

/// The ports of a model to close, each `w_k = −δ_k(ω) q_k` (see the module
/// documentation of the LFT). No input and no output is used by two ports;
/// whether the indices exist in a model is checked when an evaluator is built
/// ([`crate::FrfEvaluator::with_ports`]).
#[derive(Clone, Debug, Default)]
pub struct PortClosure {
    ports: Vec<Port>,
}

impl PortClosure {
    /// The closure of `ports`; an error names an input or output used by two
    /// ports.
    pub fn new(ports: Vec<Port>) -> Result<Self, FrfError> {
        for (second, p) in ports.iter().enumerate() {
            if let Some(first) = ports[..second].iter().position(|o| o.input == p.input) {
                return Err(FrfError::PortInputReused {
                    input: p.input,
                    first,
                    second,
                });
            }
            if let Some(first) = ports[..second].iter().position(|o| o.output == p.output) {
                return Err(FrfError::PortOutputReused {
                    output: p.output,
                    first,
                    second,
                });
            }
        }
        Ok(PortClosure { ports })
    }

    /// The ports, in the order given.
    pub fn ports(&self) -> &[Port] {
        &self.ports
    }

    /// The number of ports.
    pub fn len(&self) -> usize {
        self.ports.len()
    }

    /// `true` if there are no ports (closing nothing).
    pub fn is_empty(&self) -> bool {
        self.ports.is_empty()
    }

    /// Checks that every port's indices exist in a model with `n_inputs`
    /// inputs and `n_outputs` outputs; the error names the port and index.
    pub fn check_indices(&self, n_inputs: usize, n_outputs: usize) -> Result<(), FrfError> {
        for (port, p) in self.ports.iter().enumerate() {
            if p.input >= n_inputs {
                return Err(FrfError::PortInputOutOfRange {
                    port,
                    input: p.input,
                    n_inputs,
                });
            }
            if p.output >= n_outputs {
                return Err(FrfError::PortOutputOutOfRange {
                    port,
                    output: p.output,
                    n_outputs,
                });
            }
        }
        Ok(())
    }
}

/// A closure bound to a model: the index lists of the four blocks.
#[derive(Clone, Debug)]
pub(crate) struct ClosedPorts {
    closure: PortClosure,
    /// Columns of the rational response (its m + k inputs).
    full_inputs: usize,
    /// Non-port outputs `y` and inputs `u`, in model order.
    y: Vec<usize>,
    u: Vec<usize>,
    /// Port outputs `q_k` and inputs `w_k`, in port order.
    q: Vec<usize>,
    w: Vec<usize>,
}

/// Per-frequency working storage of [`ClosedPorts::close`].
#[derive(Clone, Debug, Default)]
pub(crate) struct PortScratch {
    /// `δ_k(ω)`.
    delta: Vec<c64>,
    /// `I + G_qw Δ`, k × k row-major, overwritten by its LU factors.
    lu: Vec<c64>,
    /// `G_qu`, k × m row-major, overwritten by `X = (I + G_qw Δ)⁻¹ G_qu`.
    x: Vec<c64>,
    /// The reciprocals of the pivots (the diagonal of `U`).
    inv_pivot: Vec<c64>,
}

/// `1 / z` with one real division, scaled where `|z|²` would underflow or
/// overflow; not finite if `z` is zero or too small to invert.
#[inline]
fn reciprocal(z: c64) -> c64 {
    let n = z.norm_sqr();
    if n.is_normal() {
        let s = 1.0 / n;
        return c64::new(z.re * s, -z.im * s);
    }
    let a = z.re.abs().max(z.im.abs());
    let w = c64::new(z.re / a, z.im / a);
    let s = 1.0 / (a * w.norm_sqr());
    c64::new(w.re * s, -w.im * s)
}

impl ClosedPorts {
    /// Binds `closure` to a model with `n_inputs` inputs and `n_outputs`
    /// outputs (the augmented model, ports included).
    pub(crate) fn new(
        closure: PortClosure,
        n_inputs: usize,
        n_outputs: usize,
    ) -> Result<Self, FrfError> {
        closure.check_indices(n_inputs, n_outputs)?;
        let q: Vec<usize> = closure.ports.iter().map(|p| p.output).collect();
        let w: Vec<usize> = closure.ports.iter().map(|p| p.input).collect();
        Ok(ClosedPorts {
            y: (0..n_outputs).filter(|i| !q.contains(i)).collect(),
            u: (0..n_inputs).filter(|j| !w.contains(j)).collect(),
            q,
            w,
            full_inputs: n_inputs,
            closure,
        })
    }

    /// Number of ports.
    pub(crate) fn len(&self) -> usize {
        self.q.len()
    }

    /// Indices of the non-port outputs of the augmented model.
    pub(crate) fn kept_outputs(&self) -> &[usize] {
        &self.y
    }

    /// Indices of the non-port inputs of the augmented model.
    pub(crate) fn kept_inputs(&self) -> &[usize] {
        &self.u
    }

    /// `δ_k(ω)` into `s.delta` and `I + G_qw Δ`, factored, into `s.lu`
    /// (row `k` of `s.x` receives row `q_k` of `G_qu` and follows the
    /// pivoting). `full` is the rational response, row-major with
    /// `full_inputs` columns.
    fn factor(&self, omega: f64, full: &[c64], s: &mut PortScratch) -> Result<(), FrfError> {
        let (k, mf) = (self.len(), self.full_inputs);
        let m = self.u.len();
        s.delta.clear();
        for (port, p) in self.closure.ports.iter().enumerate() {
            let d = (p.delta)(omega);
            if !(d.re.is_finite() && d.im.is_finite()) {
                return Err(FrfError::PortDeltaNotFinite {
                    port,
                    omega,
                    re: d.re,
                    im: d.im,
                });
            }
            s.delta.push(d);
        }
        s.lu.clear();
        for (i, &qi) in self.q.iter().enumerate() {
            let row = &full[qi * mf..(qi + 1) * mf];
            for (j, (&wj, &dj)) in self.w.iter().zip(&s.delta).enumerate() {
                let eye = if i == j { 1.0 } else { 0.0 };
                s.lu.push(c64::new(eye, 0.0) + row[wj] * dj);
            }
        }
        s.x.clear();
        for &qi in &self.q {
            let row = &full[qi * mf..(qi + 1) * mf];
            s.x.extend(self.u.iter().map(|&uj| row[uj]));
        }
        // Gaussian elimination with partial pivoting (largest |·|₁ in the
        // column), applied to the right-hand sides as it goes.
        s.inv_pivot.clear();
        for c in 0..k {
            let pivot_row = (c..k)
                .max_by(|&a, &b| {
                    s.lu[a * k + c]
                        .l1_norm()
                        .total_cmp(&s.lu[b * k + c].l1_norm())
                })
                .unwrap_or(c);
            let pivot = s.lu[pivot_row * k + c];
            if pivot == c64::new(0.0, 0.0) || !(pivot.re.is_finite() && pivot.im.is_finite()) {
                return Err(FrfError::PortLoopSingular { omega, port: c });
            }
            if pivot_row != c {
                for j in 0..k {
                    s.lu.swap(c * k + j, pivot_row * k + j);
                }
                for j in 0..m {
                    s.x.swap(c * m + j, pivot_row * m + j);
                }
            }
            let inv = reciprocal(pivot);
            if !(inv.re.is_finite() && inv.im.is_finite()) {
                return Err(FrfError::PortLoopSingular { omega, port: c });
            }
            s.inv_pivot.push(inv);
            for r in c + 1..k {
                let l = s.lu[r * k + c] * inv;
                s.lu[r * k + c] = l;
                if l == c64::new(0.0, 0.0) {
                    continue;
                }
                for j in c + 1..k {
                    let u = s.lu[c * k + j];
                    s.lu[r * k + j] -= l * u;
                }
                for j in 0..m {
                    let b = s.x[c * m + j];
                    s.x[r * m + j] -= l * b;
                }
            }
        }
        Ok(())
    }

    /// `G_closed = G_yu − G_yw Δ (I + G_qw Δ)⁻¹ G_qu` at `omega` (rad/s) from
    /// the rational response `full` ((p + k) × (m + k), row-major) into `out`
    /// (p × m, row-major). An error if a `δ_k` is not finite, `I + G_qw Δ` is
    /// singular or the result is not finite.
    pub(crate) fn close(
        &self,
        omega: f64,
        full: &[c64],
        out: &mut Vec<c64>,
        s: &mut PortScratch,
    ) -> Result<(), FrfError> {
        let (k, mf) = (self.len(), self.full_inputs);
        let m = self.u.len();
        self.factor(omega, full, s)?;
        // Back substitution: X = U⁻¹ (L⁻¹ G_qu), row by row from the bottom.
        for r in (0..k).rev() {
            for c in r + 1..k {
                let u = s.lu[r * k + c];
                for j in 0..m {
                    let b = s.x[c * m + j];
                    s.x[r * m + j] -= u * b;
                }
            }
            let inv = s.inv_pivot[r];
            for v in &mut s.x[r * m..(r + 1) * m] {
                *v *= inv;
            }
        }
        // Scale the rows of X by Δ once, so the product below is G_yw (Δ X).
        for (row, &d) in s.x.chunks_exact_mut(m.max(1)).zip(&s.delta) {
            for v in row.iter_mut() {
                *v *= d;
            }
        }
        out.clear();
        for &yi in &self.y {
            let row = &full[yi * mf..(yi + 1) * mf];
            let start = out.len();
            out.extend(self.u.iter().map(|&uj| row[uj]));
            let g = &mut out[start..];
            for (c, &wc) in self.w.iter().enumerate() {
                let gyw = row[wc];
                for (o, &x) in g.iter_mut().zip(&s.x[c * m..(c + 1) * m]) {
                    *o -= gyw * x;
                }
            }
        }
        if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            Ok(())
        } else {
            Err(FrfError::PortLoopSingular {
                omega,
                port: self.smallest_pivot(s),
            })
        }
    }

    /// The port (elimination column) with the smallest pivot, the one that
    /// made the loop nearly singular.
    fn smallest_pivot(&self, s: &PortScratch) -> usize {
        let k = self.len();
        (0..k)
            .max_by(|&a, &b| s.inv_pivot[a].norm().total_cmp(&s.inv_pivot[b].norm()))
            .unwrap_or(0)
    }

    /// The condition number `(1 + ‖G_qw Δ‖₁) ‖M⁻¹‖₁` of the port loop
    /// `M = I + G_qw Δ` at `omega`: how much a relative error of `G_qw Δ` (from
    /// the rational kernel or `δ`) is amplified in `M⁻¹`. It bounds the usual
    /// `‖M‖₁ ‖M⁻¹‖₁` from above and, unlike it, sees the cancellation in
    /// `1 + g δ` of a single port: there it is `(1 + |g δ|) / |1 + g δ|`.
    /// Exact (`M⁻¹` is formed column by column from the LU factors, cheap for
    /// the few ports there are); infinite if `M` is singular or a `δ_k` is
    /// not finite.
    pub(crate) fn loop_condition(&self, omega: f64, full: &[c64], s: &mut PortScratch) -> f64 {
        let (k, mf) = (self.len(), self.full_inputs);
        if k == 0 {
            return 1.0;
        }
        if self.factor(omega, full, s).is_err() {
            return f64::INFINITY;
        }
        // ‖G_qw Δ‖₁ from the rational response.
        let norm_loop = (0..k)
            .map(|j| {
                self.q
                    .iter()
                    .map(|&qi| (full[qi * mf + self.w[j]] * s.delta[j]).norm())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max);
        // The pivoting permutation is not stored; solving with the factors of
        // P M for the unit vectors gives the columns of (P M)⁻¹ = M⁻¹ Pᵀ, the
        // columns of M⁻¹ in another order, so the same largest column sum.
        let mut norm_inv = 0.0_f64;
        let mut col = vec![c64::new(0.0, 0.0); k];
        for e in 0..k {
            col.fill(c64::new(0.0, 0.0));
            col[e] = c64::new(1.0, 0.0);
            for r in 0..k {
                let mut v = col[r];
                for c in 0..r {
                    v -= s.lu[r * k + c] * col[c];
                }
                col[r] = v;
            }
            for r in (0..k).rev() {
                let mut v = col[r];
                for c in r + 1..k {
                    v -= s.lu[r * k + c] * col[c];
                }
                col[r] = v * s.inv_pivot[r];
            }
            norm_inv = norm_inv.max(col.iter().map(|z| z.norm()).sum());
        }
        let kappa = (1.0 + norm_loop) * norm_inv;
        if kappa.is_nan() {
            f64::INFINITY
        } else {
            kappa
        }
    }
}
