//! Integrator settings (tolerances, step limits, controller constants), their defaults and validation.

/// A tolerance given once for all components or per component.
#[derive(Debug, Clone, PartialEq)]
pub enum Tolerance {
    /// The same value for every component.
    Scalar(f64),
    /// One value per state component (length = the system's dimension).
    PerComponent(Vec<f64>),
}

impl Tolerance {
    /// The tolerance of component `i` (a `PerComponent` list is indexed; validation
    /// guarantees its length).
    #[inline]
    pub(crate) fn at(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(v) => *v,
            Tolerance::PerComponent(v) => v[i],
        }
    }

    fn check(
        &self,
        field: &'static str,
        dim: usize,
        ok: impl Fn(f64) -> bool,
        expected: &'static str,
    ) -> Result<(), SettingsError> {
        match self {
            Tolerance::Scalar(v) => {
                if !ok(*v) {
                    return Err(SettingsError::Invalid {
                        field: field.to_string(),
                        value: *v,
                        expected,
                    });
                }
            }
            Tolerance::PerComponent(list) => {
                if list.len() != dim {
                    return Err(SettingsError::ToleranceLength {
                        field,
                        found: list.len(),
                        dim,
                    });
                }
                if let Some((i, v)) = list.iter().enumerate().find(|(_, v)| !ok(**v)) {
                    return Err(SettingsError::Invalid {
                        field: format!("{field}[{i}]"),
                        value: *v,
                        expected,
                    });
                }
            }
        }
        Ok(())
    }
}

impl From<f64> for Tolerance {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

impl From<Vec<f64>> for Tolerance {
    fn from(v: Vec<f64>) -> Self {
        Tolerance::PerComponent(v)
    }
}

/// The Runge–Kutta pair of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 5(4), 7 stages with FSAL (6 evaluations per step),
    /// 4th-order dense output (Hairer's `dopri5`).
    #[default]
    DormandPrince54,
    /// DOP853, order 8, 12 stages with FSAL: 11 evaluations per trial step,
    /// and for an accepted one the end derivative (the next step's first
    /// stage) and 3 more for the 7th-order dense output, 15 in all
    /// (Hairer's `dop853`).
    Dop853,
}

/// Settings of [`crate::integrate`]. Every field has a documented default
/// ([`Settings::default`]); [`Settings::for_method`] gives the defaults of
/// Hairer's code for each pair.
///
/// The error test of a step accepts it when its error measure is ≤ 1, with
/// `sc_i = atol_i + rtol_i max(|y_i|, |y_new,i|)`: for Dormand–Prince
/// `sqrt(mean_i (e_i / sc_i)²)`, `e_i` the difference between the embedded 5th-
/// and 4th-order solutions; for DOP853 Hairer's `|h| E5² / sqrt(n (E5² + 0.01 E3²))`,
/// `E5`, `E3` the scaled 2-norms of the 5th- and 3rd-order estimates per unit step.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The pair. Default [`Method::DormandPrince54`].
    pub method: Method,
    /// Relative tolerance (dimensionless, ≥ 0, finite). Default `1e-6`.
    pub rtol: Tolerance,
    /// Absolute tolerance, in the units of each state component (> 0, finite:
    /// a pure relative test fails where a component crosses zero). Default `1e-9`.
    pub atol: Tolerance,
    /// Largest step (s, > 0; `f64::INFINITY` for none). Default `f64::INFINITY`.
    /// Set it below the duration of the shortest input feature that has no
    /// breakpoints, or the integrator may step over it.
    pub max_step: f64,
    /// First step (s, > 0, finite). Default `None`: estimated as in Hairer's
    /// `hinit` (also used at every restart at a breakpoint).
    pub initial_step: Option<f64>,
    /// Largest number of step attempts, accepted plus rejected (≥ 1). Default
    /// 10 000 000; reaching it is [`crate::Status::MaxStepsReached`], not an error.
    pub max_steps: u64,
    /// Safety factor on the optimal step (in (0, 1)). Default `0.9`.
    pub safety: f64,
    /// Smallest ratio new step / old step after an error test (in (0, 1)).
    /// Default `0.2` (Hairer's `FAC1`: one error test shrinks a step at most
    /// five-fold).
    pub min_factor: f64,
    /// Largest ratio new step / old step (> 1, finite). Default `10`.
    pub max_factor: f64,
    /// PI-controller (Gustafsson / Hairer "Lund stabilisation") exponent β on
    /// the previous error (in [0, 0.2]); the current error gets exponent
    /// `0.2 − 0.75 β` (Dormand–Prince) or `1/8 − 0.2 β` (DOP853). `0` gives the
    /// classical I-controller. Default `0.04`.
    pub beta: f64,
    /// Ratio new step / old step after a trial step whose right-hand side was
    /// not finite (in (0, 1)). Default `0.25`.
    pub nonfinite_factor: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            method: Method::DormandPrince54,
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-9),
            max_step: f64::INFINITY,
            initial_step: None,
            max_steps: 10_000_000,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            beta: 0.04,
            nonfinite_factor: 0.25,
        }
    }
}

impl Settings {
    /// The defaults of Hairer's code for `method`: those of
    /// [`Settings::default`] for Dormand–Prince (`dopri5`); for DOP853
    /// (`dop853`) the step ratio limits 1/3 and 6 and β = 0.
    pub fn for_method(method: Method) -> Self {
        match method {
            Method::DormandPrince54 => Self::default(),
            Method::Dop853 => Self {
                method,
                min_factor: 1.0 / 3.0,
                max_factor: 6.0,
                beta: 0.0,
                ..Self::default()
            },
        }
    }

    /// Default settings with the given scalar tolerances (`rtol` dimensionless,
    /// `atol` in state units).
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol: Tolerance::Scalar(rtol),
            atol: Tolerance::Scalar(atol),
            ..Self::default()
        }
    }

    /// Checks every field for a system of dimension `dim`; the error names the
    /// field, its value and what was expected.
    pub fn validate(&self, dim: usize) -> Result<(), SettingsError> {
        self.rtol.check(
            "rtol",
            dim,
            |v| v.is_finite() && v >= 0.0,
            "a finite value ≥ 0 (dimensionless)",
        )?;
        self.atol.check(
            "atol",
            dim,
            |v| v.is_finite() && v > 0.0,
            "a finite value > 0 (units of the state component)",
        )?;
        let invalid = |field: &str, value: f64, expected: &'static str| SettingsError::Invalid {
            field: field.to_string(),
            value,
            expected,
        };
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(invalid(
                "max_step",
                self.max_step,
                "> 0 s (may be infinite)",
            ));
        }
        if let Some(h) = self.initial_step {
            if !(h.is_finite() && h > 0.0) {
                return Err(invalid("initial_step", h, "a finite step > 0 s"));
            }
        }
        if self.max_steps == 0 {
            return Err(invalid("max_steps", 0.0, "at least 1 step"));
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return Err(invalid("safety", self.safety, "in (0, 1) (dimensionless)"));
        }
        if !(self.min_factor > 0.0 && self.min_factor < 1.0) {
            return Err(invalid(
                "min_factor",
                self.min_factor,
                "in (0, 1) (dimensionless)",
            ));
        }
        if !(self.max_factor > 1.0 && self.max_factor.is_finite()) {
            return Err(invalid(
                "max_factor",
                self.max_factor,
                "finite and > 1 (dimensionless)",
            ));
        }
        if !(0.0..=0.2).contains(&self.beta) {
            return Err(invalid("beta", self.beta, "in [0, 0.2] (dimensionless)"));
        }
        if !(self.nonfinite_factor > 0.0 && self.nonfinite_factor < 1.0) {
            return Err(invalid(
                "nonfinite_factor",
                self.nonfinite_factor,
                "in (0, 1) (dimensionless)",
            ));
        }
        Ok(())
    }
}

/// An invalid [`Settings`] field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingsError {
    /// A field (or one component of a per-component tolerance) is out of range.
    #[error("setting {field} = {value} is invalid: expected {expected}")]
    Invalid {
        /// Field name, with `[i]` for a component of a per-component tolerance.
        field: String,
        /// The value given.
        value: f64,
        /// The range and unit expected.
        expected: &'static str,
    },
    /// A per-component tolerance has the wrong length.
    #[error("setting {field} has {found} components but the system has dimension {dim}")]
    ToleranceLength {
        /// `"rtol"` or `"atol"`.
        field: &'static str,
        /// Length given.
        found: usize,
        /// The system's dimension.
        dim: usize,
    },
}
