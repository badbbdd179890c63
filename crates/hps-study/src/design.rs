//! The designs the paper compares: the tandem units joined by a conductor of a
//! given diameter, or not joined at all.

use hps_model::Vehicle;
use serde::Serialize;

use crate::StudyError;

/// One suspension design applied to a base vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Design {
    /// Every conductor set to this inner diameter, m.
    ConductorDiameter(f64),
    /// No conductors (the unconnected truck).
    Unconnected,
}

impl Design {
    /// The paper's four designs, in the column order of its Tables 2–3:
    /// d = 10, 20, 30 mm and unconnected.
    pub fn paper() -> [Design; 4] {
        [
            Design::ConductorDiameter(0.010),
            Design::ConductorDiameter(0.020),
            Design::ConductorDiameter(0.030),
            Design::Unconnected,
        ]
    }

    /// Short label for reports, e.g. `d = 20 mm` or `unconnected`.
    pub fn label(&self) -> String {
        match self {
            Design::ConductorDiameter(d) => format!("d = {} mm", round_mm(*d)),
            Design::Unconnected => "unconnected".into(),
        }
    }

    /// Conductor diameter in mm, if connected.
    pub fn diameter_mm(&self) -> Option<f64> {
        match self {
            Design::ConductorDiameter(d) => Some(round_mm(*d)),
            Design::Unconnected => None,
        }
    }

    /// The base vehicle with this design.
    ///
    /// # Errors
    /// [`StudyError::Vehicle`] if the diameter is invalid or the vehicle has no
    /// conductor to resize.
    pub fn apply(&self, base: &Vehicle) -> Result<Vehicle, StudyError> {
        Ok(match self {
            Design::ConductorDiameter(d) => base.with_conductor_diameter(*d)?,
            Design::Unconnected => base.unconnected(),
        })
    }

    /// Whether `self` and `other` are the same design: both unconnected, or
    /// diameters equal to a relative 1e-9 or rounding to the same µm (the
    /// resolution of labels and file names). Designs are compared by this,
    /// never by their labels.
    pub fn same(&self, other: &Design) -> bool {
        match (self, other) {
            (Design::Unconnected, Design::Unconnected) => true,
            (Design::ConductorDiameter(a), Design::ConductorDiameter(b)) => {
                (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) || round_mm(*a) == round_mm(*b)
            }
            _ => false,
        }
    }

    /// Index of this design among [`Design::paper`] (diameters compared to
    /// 1 µm), for looking up the paper's values.
    pub(crate) fn paper_column(&self) -> Option<usize> {
        Design::paper().iter().position(|p| match (p, self) {
            (Design::ConductorDiameter(a), Design::ConductorDiameter(b)) => (a - b).abs() < 1e-6,
            (Design::Unconnected, Design::Unconnected) => true,
            _ => false,
        })
    }
}

/// Diameter in mm, rounded to 1 µm so that 0.02 m prints as 20.
fn round_mm(d: f64) -> f64 {
    (d * 1e6).round() / 1e3
}
