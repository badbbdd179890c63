//! The reference method: a dense complex LU of `jωI − A` per frequency
//! (faer, partial pivoting), O(n³) each, backward stable. Used for single
//! evaluations and as the last fallback.

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{c64, Mat};
use hps_lti::StateSpace;

/// `A`, `B` and `C` of a model, with `B` and `C` already complex.
#[derive(Clone, Debug)]
pub(crate) struct DenseKernel {
    a: Mat<f64>,
    b: Mat<c64>,
    c: Mat<c64>,
    c_norm: f64,
}

impl DenseKernel {
    pub(crate) fn new(model: &StateSpace) -> Self {
        let to_c =
            |m: &Mat<f64>| Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0));
        let c = to_c(model.c());
        DenseKernel {
            a: model.a().clone(),
            b: to_c(model.b()),
            c_norm: model.c().norm_l2(),
            c,
        }
    }

    /// The LU factors of `jωI − A` at `omega` (rad/s).
    pub(crate) fn factor(&self, omega: f64) -> PartialPivLu<c64> {
        let a = &self.a;
        Mat::from_fn(a.nrows(), a.ncols(), |i, j| {
            c64::new(-a[(i, j)], if i == j { omega } else { 0.0 })
        })
        .partial_piv_lu()
    }

    /// `X = (jωI − A)⁻¹ B` at `omega` (rad/s); `None` if `jωI − A` is singular.
    pub(crate) fn solve(&self, omega: f64) -> Option<Mat<c64>> {
        let x = self.factor(omega).solve(&self.b);
        all_finite(&x).then_some(x)
    }

    /// `C X` for a solution `X` of [`DenseKernel::solve`], into `out`
    /// (p × m, row-major).
    pub(crate) fn output(&self, x: &Mat<c64>, out: &mut [c64]) {
        let g = &self.c * x;
        let m = g.ncols();
        for i in 0..g.nrows() {
            for j in 0..m {
                out[i * m + j] = g[(i, j)];
            }
        }
    }

    /// `C (jωI − A)⁻¹ B` at `omega` (rad/s) into `out` (p × m, row-major);
    /// `false` if `jωI − A` is singular.
    pub(crate) fn eval(&self, omega: f64, out: &mut [c64]) -> bool {
        match self.solve(omega) {
            Some(x) => {
                self.output(&x, out);
                true
            }
            None => false,
        }
    }

    /// Frobenius norm of `C`, the natural scale of `C X` next to `‖X‖`.
    pub(crate) fn c_norm(&self) -> f64 {
        self.c_norm
    }
}

/// `M X` for a real `M` and a complex `X`, as two real products (of `Re X`
/// and `Im X`), a quarter of the work of a complex product.
pub(crate) fn real_times(m: faer::MatRef<'_, f64>, x: &Mat<c64>) -> Mat<c64> {
    let (n, k) = (x.nrows(), x.ncols());
    let re = m * Mat::from_fn(n, k, |i, j| x[(i, j)].re);
    let im = m * Mat::from_fn(n, k, |i, j| x[(i, j)].im);
    Mat::from_fn(m.nrows(), k, |i, j| c64::new(re[(i, j)], im[(i, j)]))
}

pub(crate) fn all_finite(x: &Mat<c64>) -> bool {
    (0..x.ncols())
        .all(|j| (0..x.nrows()).all(|i| x[(i, j)].re.is_finite() && x[(i, j)].im.is_finite()))
}
