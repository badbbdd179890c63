//! Named linear time-invariant state-space models: the hand-over type between
//! the linearisation crate (which builds them) and the frequency-response,
//! spectral and export code (which consumes them).
//!
//! The model is
//!
//! ```text
//!   ẋ = A x + B u
//!   y = C x + D u + E u̇
//! ```
//!
//! `E` is a derivative feedthrough. It is zero except when a tyre has damping
//! (`c_t > 0`): the tyre force then contains `c_t ż_r`, so the map from road
//! displacement to tyre force is improper (it grows like ω). Keeping that term
//! in its own matrix lets `(A, B, C, D)` stay a proper realisation with road
//! *displacement* as the input, so that `−C A⁻¹ B + D` is still the DC gain and
//! `G(jω) = C (jωI − A)⁻¹ B + D + jω E`.

use faer::Mat;
use serde::Serialize;

/// A named signal (state, input or output) with its SI unit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Signal {
    /// Short machine-friendly name, e.g. `F_t_M` or `z_u_R`.
    pub name: String,
    /// SI unit, e.g. `N`, `m`, `m/s`, `rad`, `m^3/s`.
    pub unit: String,
    /// One-line human description.
    pub description: String,
}

impl Signal {
    pub fn new(
        name: impl Into<String>,
        unit: impl Into<String>,
        description: impl Into<String>,
    ) -> Self {
        Signal {
            name: name.into(),
            unit: unit.into(),
            description: description.into(),
        }
    }
}

/// Errors when constructing a [`StateSpace`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LtiError {
    #[error("state-space matrix {matrix} is {rows}x{cols}, expected {exp_rows}x{exp_cols}")]
    Shape {
        matrix: &'static str,
        rows: usize,
        cols: usize,
        exp_rows: usize,
        exp_cols: usize,
    },
    #[error("state-space matrix {matrix} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        matrix: &'static str,
        row: usize,
        col: usize,
    },
}

/// A named continuous-time state-space model (see the crate docs for the form).
///
/// Invariant (checked by [`StateSpace::new`]): the shapes agree with the
/// signal lists and every entry is finite.
#[derive(Clone, Debug)]
pub struct StateSpace {
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    d: Mat<f64>,
    e: Mat<f64>,
    states: Vec<Signal>,
    inputs: Vec<Signal>,
    outputs: Vec<Signal>,
}

impl StateSpace {
    /// Builds a model, checking the shapes against the signal lists and that
    /// every entry is finite. Pass `e = None` for a proper model (`E = 0`).
    pub fn new(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        e: Option<Mat<f64>>,
        states: Vec<Signal>,
        inputs: Vec<Signal>,
        outputs: Vec<Signal>,
    ) -> Result<Self, LtiError> {
        let (n, m, p) = (states.len(), inputs.len(), outputs.len());
        let e = e.unwrap_or_else(|| Mat::zeros(p, m));
        for (name, mat, r, c_) in [
            ("A", &a, n, n),
            ("B", &b, n, m),
            ("C", &c, p, n),
            ("D", &d, p, m),
            ("E", &e, p, m),
        ] {
            if mat.nrows() != r || mat.ncols() != c_ {
                return Err(LtiError::Shape {
                    matrix: name,
                    rows: mat.nrows(),
                    cols: mat.ncols(),
                    exp_rows: r,
                    exp_cols: c_,
                });
            }
            for j in 0..mat.ncols() {
                for i in 0..mat.nrows() {
                    if !mat[(i, j)].is_finite() {
                        return Err(LtiError::NonFinite {
                            matrix: name,
                            row: i,
                            col: j,
                        });
                    }
                }
            }
        }
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            e,
            states,
            inputs,
            outputs,
        })
    }

    pub fn a(&self) -> &Mat<f64> {
        &self.a
    }
    pub fn b(&self) -> &Mat<f64> {
        &self.b
    }
    pub fn c(&self) -> &Mat<f64> {
        &self.c
    }
    pub fn d(&self) -> &Mat<f64> {
        &self.d
    }
    /// Derivative feedthrough (`y` contains `E u̇`); zero for proper models.
    pub fn e(&self) -> &Mat<f64> {
        &self.e
    }
    pub fn states(&self) -> &[Signal] {
        &self.states
    }
    pub fn inputs(&self) -> &[Signal] {
        &self.inputs
    }
    pub fn outputs(&self) -> &[Signal] {
        &self.outputs
    }
    pub fn n_states(&self) -> usize {
        self.states.len()
    }
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }
    /// True when `E = 0`, i.e. the model is proper.
    pub fn is_proper(&self) -> bool {
        (0..self.e.ncols()).all(|j| (0..self.e.nrows()).all(|i| self.e[(i, j)] == 0.0))
    }

    /// Index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|s| s.name == name)
    }

    /// The same model with only the listed outputs, in that order.
    ///
    /// # Panics
    /// If an index is out of range (a programming error, not bad input).
    pub fn select_outputs(&self, rows: &[usize]) -> StateSpace {
        let pick = |m: &Mat<f64>| Mat::from_fn(rows.len(), m.ncols(), |i, j| m[(rows[i], j)]);
        StateSpace {
            a: self.a.clone(),
            b: self.b.clone(),
            c: pick(&self.c),
            d: pick(&self.d),
            e: pick(&self.e),
            states: self.states.clone(),
            inputs: self.inputs.clone(),
            outputs: rows.iter().map(|&r| self.outputs[r].clone()).collect(),
        }
    }

    /// A serialisable copy with row-major nested vectors, for JSON export.
    pub fn to_export(&self) -> StateSpaceExport {
        let rows = |m: &Mat<f64>| -> Vec<Vec<f64>> {
            (0..m.nrows())
                .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
                .collect()
        };
        StateSpaceExport {
            a: rows(&self.a),
            b: rows(&self.b),
            c: rows(&self.c),
            d: rows(&self.d),
            e: rows(&self.e),
            states: self.states.clone(),
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
        }
    }
}

/// Row-major export form of a [`StateSpace`] (see [`StateSpace::to_export`]).
#[derive(Clone, Debug, Serialize)]
pub struct StateSpaceExport {
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
    /// Derivative feedthrough: y = C x + D u + E du/dt.
    #[serde(rename = "E")]
    pub e: Vec<Vec<f64>>,
    pub states: Vec<Signal>,
    pub inputs: Vec<Signal>,
    pub outputs: Vec<Signal>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sig(n: &str) -> Signal {
        Signal::new(n, "m", n)
    }

    #[test]
    fn rejects_wrong_shape_and_nan() {
        let a = Mat::<f64>::zeros(2, 2);
        let b = Mat::<f64>::zeros(2, 1);
        let c = Mat::<f64>::zeros(1, 2);
        let d = Mat::<f64>::zeros(1, 1);
        let st = vec![sig("x1"), sig("x2")];
        let err = StateSpace::new(
            a.clone(),
            Mat::zeros(3, 1),
            c.clone(),
            d.clone(),
            None,
            st.clone(),
            vec![sig("u")],
            vec![sig("y")],
        )
        .unwrap_err();
        assert!(matches!(
            err,
            LtiError::Shape {
                matrix: "B",
                rows: 3,
                ..
            }
        ));
        let mut bad = a.clone();
        bad[(1, 0)] = f64::NAN;
        let err = StateSpace::new(
            bad,
            b.clone(),
            c.clone(),
            d.clone(),
            None,
            st.clone(),
            vec![sig("u")],
            vec![sig("y")],
        )
        .unwrap_err();
        assert_eq!(
            err,
            LtiError::NonFinite {
                matrix: "A",
                row: 1,
                col: 0
            }
        );
        let ok = StateSpace::new(a, b, c, d, None, st, vec![sig("u")], vec![sig("y")]).unwrap();
        assert!(ok.is_proper());
        assert_eq!(ok.to_export().a.len(), 2);
    }
}
