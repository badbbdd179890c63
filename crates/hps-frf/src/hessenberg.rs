//! Laub's method (SLICOT `tb05ad`): reduce `A = Q H Qᵀ` once (faer), then at
//! each frequency solve the upper-Hessenberg system `(jωI − H) Y = Qᵀ B` by an
//! LU with partial pivoting in O(n²), and form `G = (C Q) Y + D + jωE`.
//!
//! faer has no banded/Hessenberg LU, so the small elimination is written here.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::evd::hessenberg::{hessenberg_in_place, hessenberg_in_place_scratch};
use faer::linalg::householder::{
    apply_block_householder_sequence_on_the_right_in_place_scratch,
    apply_block_householder_sequence_on_the_right_in_place_with_conj,
};
use faer::{c64, Conj, Mat, Par};

use crate::dense::real_times;

/// The Hessenberg form of a model, ready for per-frequency solves.
#[derive(Clone, Debug)]
pub(crate) struct HessenbergKernel {
    n: usize,
    m: usize,
    p: usize,
    /// Rows of `H`, packed: row `i` holds columns `lo(i) = max(i−1, 0) … n−1`.
    h: Vec<f64>,
    /// Start of row `i` in `h`, plus the end as the last entry.
    row_start: Vec<usize>,
    /// `Qᵀ B`, n × m, row-major.
    qt_b: Vec<f64>,
    /// `C Q`, p × n, row-major.
    cq: Vec<f64>,
}

/// Reusable per-frequency storage of [`HessenbergKernel::eval`].
#[derive(Clone, Debug, Default)]
pub(crate) struct HessenbergScratch {
    w: Vec<c64>,
    y: Vec<c64>,
}

/// The orthogonal reduction `A = Q H Qᵀ` with `H` upper Hessenberg.
pub(crate) fn hessenberg_reduce(a: &Mat<f64>) -> (Mat<f64>, Mat<f64>) {
    let n = a.nrows();
    let mut h = a.clone();
    let mut q = Mat::<f64>::identity(n, n);
    if n <= 2 {
        return (h, q);
    }
    let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n - 1, n - 1);
    let mut householder = Mat::<f64>::zeros(bs, n - 1);
    let par = Par::Seq;
    let req = StackReq::any_of(&[
        hessenberg_in_place_scratch::<f64>(n, bs, par, Default::default()),
        apply_block_householder_sequence_on_the_right_in_place_scratch::<f64>(n - 1, bs, n - 1),
    ]);
    let mut buf = MemBuffer::new(req);
    let stack = MemStack::new(&mut buf);
    hessenberg_in_place(
        h.as_mut(),
        householder.as_mut(),
        par,
        stack,
        Default::default(),
    );
    apply_block_householder_sequence_on_the_right_in_place_with_conj(
        h.as_ref().submatrix(1, 0, n - 1, n - 1),
        householder.as_ref(),
        Conj::No,
        q.as_mut().submatrix_mut(1, 1, n - 1, n - 1),
        par,
        stack,
    );
    // The Householder vectors were stored below the subdiagonal.
    for j in 0..n {
        for i in (j + 2)..n {
            h[(i, j)] = 0.0;
        }
    }
    (h, q)
}

#[inline]
fn lo(i: usize) -> usize {
    i.saturating_sub(1)
}

impl HessenbergKernel {
    /// The kernel and the orthogonal `Q` of `A = Q H Qᵀ` (for
    /// [`HessenbergKernel::solve_any`]).
    pub(crate) fn new(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>) -> (Self, Mat<f64>) {
        let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
        let (hm, q) = hessenberg_reduce(a);
        let mut row_start = Vec::with_capacity(n + 1);
        let mut h = Vec::new();
        for i in 0..n {
            row_start.push(h.len());
            h.extend((lo(i)..n).map(|j| hm[(i, j)]));
        }
        row_start.push(h.len());
        let qt_b_m = q.transpose() * b;
        let cq_m = c * &q;
        let qt_b = (0..n)
            .flat_map(|i| (0..m).map(move |j| (i, j)))
            .map(|(i, j)| qt_b_m[(i, j)])
            .collect();
        let cq = (0..p)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| cq_m[(i, j)])
            .collect();
        let kernel = HessenbergKernel {
            n,
            m,
            p,
            h,
            row_start,
            qt_b,
            cq,
        };
        (kernel, q)
    }

    /// `C (jωI − A)⁻¹ B` at `omega` (rad/s) into `out` (p × m, row-major).
    /// Returns `false` if `jωI − H` is exactly singular or the result overflows.
    pub(crate) fn eval(&self, omega: f64, out: &mut [c64], s: &mut HessenbergScratch) -> bool {
        s.y.clear();
        s.y.extend(self.qt_b.iter().map(|&x| c64::new(x, 0.0)));
        if !self.solve(omega, self.m, s) {
            return false;
        }
        let (n, m, p) = (self.n, self.m, self.p);
        let y = &s.y;
        for o in 0..p {
            let c_row = &self.cq[o * n..(o + 1) * n];
            let g = &mut out[o * m..(o + 1) * m];
            g.fill(c64::new(0.0, 0.0));
            for (i, &cv) in c_row.iter().enumerate() {
                for (a, &b) in g.iter_mut().zip(&y[i * m..(i + 1) * m]) {
                    *a += b * cv;
                }
            }
        }
        out[..p * m]
            .iter()
            .all(|z| z.re.is_finite() && z.im.is_finite())
    }

    /// `(jωI − A)⁻¹ R = Q (jωI − H)⁻¹ Qᵀ R`, or with `adjoint` the
    /// `(jωI − A)⁻ᴴ R = Q (jωI − H)⁻ᴴ Qᵀ R`, for any n × k `R` at `omega`
    /// (rad/s), with the `q` returned by [`HessenbergKernel::new`]; `None` if
    /// `jωI − H` is exactly singular.
    pub(crate) fn solve_any(
        &self,
        q: &Mat<f64>,
        omega: f64,
        r: &Mat<c64>,
        adjoint: bool,
        s: &mut HessenbergScratch,
    ) -> Option<Mat<c64>> {
        let (n, k) = (self.n, r.ncols());
        let qt_r = real_times(q.transpose(), r);
        // (jωI − H)ᴴ is lower Hessenberg; with rows and columns reversed
        // (J, the reversal) it is upper Hessenberg again:
        // (jωI − H)ᴴ Z = Y ⇔ (J (jωI − H)ᴴ J) (J Z) = J Y.
        let row = |i: usize| if adjoint { n - 1 - i } else { i };
        s.y.clear();
        s.y.extend((0..n * k).map(|e| qt_r[(row(e / k), e % k)]));
        let solved = if adjoint {
            self.solve_reversed_adjoint(omega, k, s)
        } else {
            self.solve(omega, k, s)
        };
        if !solved {
            return None;
        }
        let y = Mat::from_fn(n, k, |i, j| s.y[row(i) * k + j]);
        Some(real_times(q.as_ref(), &y))
    }

    /// `Y = (jωI − H)⁻¹ Y` in place in `s.y` (n × `m` right-hand sides,
    /// row-major); `false` if `jωI − H` is exactly singular.
    fn solve(&self, omega: f64, m: usize, s: &mut HessenbergScratch) -> bool {
        let n = self.n;
        s.w.clear();
        s.w.extend(self.h.iter().map(|&x| c64::new(-x, 0.0)));
        for i in 0..n {
            s.w[self.row_start[i] + i - lo(i)].im += omega;
        }
        self.eliminate(m, s)
    }

    /// `Y = G⁻¹ Y` in place in `s.y` for `G = J (jωI − H)ᴴ J`, upper
    /// Hessenberg: `G[i][j] = conj((jωI − H)[n−1−j][n−1−i])`.
    fn solve_reversed_adjoint(&self, omega: f64, m: usize, s: &mut HessenbergScratch) -> bool {
        let n = self.n;
        s.w.clear();
        for i in 0..n {
            for j in lo(i)..n {
                let (r, c) = (n - 1 - j, n - 1 - i);
                let h = self.h[self.row_start[r] + c - lo(r)];
                s.w.push(c64::new(-h, if r == c { -omega } else { 0.0 }));
            }
        }
        self.eliminate(m, s)
    }

    /// The LU elimination with partial pivoting of the packed upper
    /// Hessenberg `s.w` (rows as in `row_start`), applied to `s.y` (n × m,
    /// row-major) in place; `false` if it is exactly singular.
    fn eliminate(&self, m: usize, s: &mut HessenbergScratch) -> bool {
        let n = self.n;
        let (w, y) = (&mut s.w, &mut s.y);

        // Forward elimination: one subdiagonal entry per column, with a row
        // swap when it is larger than the diagonal (partial pivoting).
        for k in 0..n.saturating_sub(1) {
            let (head, tail) = w.split_at_mut(self.row_start[k + 1]);
            let row_k = &mut head[self.row_start[k] + k - lo(k)..];
            let row_k1 = &mut tail[..self.row_start[k + 2] - self.row_start[k + 1]];
            if row_k1[0].l1_norm() > row_k[0].l1_norm() {
                row_k.swap_with_slice(row_k1);
                let (yk, yk1) = y.split_at_mut((k + 1) * m);
                yk[k * m..].swap_with_slice(&mut yk1[..m]);
            }
            if row_k[0] == c64::new(0.0, 0.0) {
                // The whole column is zero: U is singular, caught below.
                continue;
            }
            let l = row_k1[0] / row_k[0];
            for (a, &b) in row_k1[1..].iter_mut().zip(&row_k[1..]) {
                *a -= l * b;
            }
            let (yk, yk1) = y.split_at_mut((k + 1) * m);
            for (a, &b) in yk1[..m].iter_mut().zip(&yk[k * m..]) {
                *a -= l * b;
            }
        }
        // Back substitution with the upper triangle.
        for i in (0..n).rev() {
            let row = &w[self.row_start[i] + i - lo(i)..self.row_start[i + 1]];
            let (yi, rest) = y[i * m..].split_at_mut(m);
            for (offset, &u) in row[1..].iter().enumerate() {
                let yj = &rest[offset * m..offset * m + m];
                for (a, &b) in yi.iter_mut().zip(yj) {
                    *a -= u * b;
                }
            }
            if row[0] == c64::new(0.0, 0.0) {
                return false;
            }
            let r = row[0].inv();
            for a in yi.iter_mut() {
                *a *= r;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_reconstructs_a_with_orthogonal_q() {
        // Reference: the definition A = Q H Qᵀ, QᵀQ = I, H zero below the
        // subdiagonal, checked to 1e-13 relative to ‖A‖ (backward stability).
        let n = 9;
        let a = Mat::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) as f64 * 0.7).sin() + (i as f64 - j as f64) * 0.1
        });
        let (h, q) = hessenberg_reduce(&a);
        let back = &q * &h * q.transpose();
        let qtq = q.transpose() * &q;
        let a_norm = a.norm_l2();
        for i in 0..n {
            for j in 0..n {
                assert!((back[(i, j)] - a[(i, j)]).abs() <= 1e-13 * a_norm);
                let eye = if i == j { 1.0 } else { 0.0 };
                assert!((qtq[(i, j)] - eye).abs() <= 1e-13);
                if i > j + 1 {
                    assert_eq!(h[(i, j)], 0.0);
                }
            }
        }
    }
}
