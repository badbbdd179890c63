//! The vehicle description as read from a JSON file: axles, HP units,
//! conductors, oil, axle groups and the reference road, all in SI units with
//! the unit in every field name. Parsing and validation live here; the
//! compiled, precomputed model is in [`crate::model`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::conductor::{Dynamics as ConductorDynamics, Friction as ConductorFriction};

/// A whole vehicle side (pitch-plane model), as in the JSON file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Short name used in reports.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `"half"` (default: one side in the pitch plane, the paper) or
    /// `"full"` (both sides, roll, MODEL.md §6).
    #[serde(default, skip_serializing_if = "Layout::is_half")]
    pub layout: Layout,
    pub body: Body,
    /// Axles, front first. At least two.
    pub axles: Vec<Axle>,
    /// One hydro-pneumatic unit per axle.
    pub units: Vec<HpUnit>,
    /// Hydraulic conductors joining the oil volumes 1 of two units. May be empty.
    #[serde(default)]
    pub conductors: Vec<Conductor>,
    pub oil: Oil,
    /// Axle groups over which load sharing is measured (e.g. the tandem),
    /// whether or not their units are connected.
    #[serde(default)]
    pub groups: Vec<AxleGroup>,
    /// The road at which reports linearise the valves (MODEL.md §3.4).
    pub reference_road: ReferenceRoad,
    /// Where each assumed value comes from: key = field path, value = note.
    #[serde(default)]
    pub provenance: BTreeMap<String, String>,
}

/// The sprung body. Its mass follows from the static axle loads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Pitch moment of inertia of the sprung body about its centre of gravity, kg m².
    pub pitch_inertia_kg_m2: f64,
    /// Roll moment of inertia about the sprung body's centre of gravity,
    /// kg m² (full layout only; required there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_inertia_kg_m2: Option<f64>,
}

/// Which model a vehicle file describes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// One side in the pitch plane (MODEL.md §1–§3): loads and masses per side.
    #[default]
    Half,
    /// Both sides with body roll (MODEL.md §6): loads and masses per axle.
    Full,
}

impl Layout {
    pub fn is_half(&self) -> bool {
        *self == Layout::Half
    }
}

/// How an axle carries its wheels (full layout).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxleKind {
    /// A beam with heave and roll: one mass for both wheels.
    #[default]
    Solid,
    /// One unsprung mass per side.
    Independent,
}

/// A side of the vehicle (full layout).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// +1 for left (y points left), −1 for right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
    /// `L` or `R`, appended to an axle's name to name a wheel station.
    pub fn letter(self) -> char {
        match self {
            Side::Left => 'L',
            Side::Right => 'R',
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axle {
    pub name: String,
    /// Distance behind the front axle, m (front axle at 0).
    pub position_m: f64,
    /// Static tyre load at the design point, kg (half layout: per side;
    /// full layout: both wheels of the axle).
    pub static_load_kg: f64,
    /// Unsprung mass, kg (half layout: per side; full layout: the whole
    /// solid axle, or each side of an independent one).
    pub unsprung_mass_kg: f64,
    /// Tyre of each wheel station (duals: both tyres of the side together).
    pub tyre: Tyre,
    /// Full layout: `solid` (default) or `independent`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<AxleKind>,
    /// Full layout: lateral distance between the tyre (dual-centre) contact
    /// points, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tyre_track_m: Option<f64>,
    /// Full layout: lateral distance between the two HP units, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit_track_m: Option<f64>,
    /// Full layout, solid axle: roll inertia about its centre, kg m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_inertia_kg_m2: Option<f64>,
    /// Full layout: anti-roll bar stiffness, N m/rad (0 or absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anti_roll_bar_n_m_per_rad: Option<f64>,
    /// Full layout: the left wheel's fraction of `static_load_kg` (default
    /// 0.5; another value offsets the centre of gravity laterally).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub left_load_fraction: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tyre {
    /// Radial stiffness, N/m (duals: both tyres of the side together).
    pub stiffness_n_per_m: f64,
    /// Radial damping, N s/m (0 allowed).
    #[serde(default)]
    pub damping_n_s_per_m: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HpUnit {
    pub name: String,
    /// Name of the axle this unit carries (motion ratio 1, vertical).
    pub axle: String,
    /// Full layout: the side of the axle (one unit per wheel station).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// Main piston area, m² (the floating piston has the same area).
    pub piston_area_m2: f64,
    /// Static gas volume V30, m³.
    pub gas_volume_m3: f64,
    /// Polytropic index κ (1 isothermal … 1.4 adiabatic).
    pub polytropic_index: f64,
    pub valve: Valve,
    #[serde(default)]
    pub floating_piston: FloatingPiston,
    #[serde(default)]
    pub seal_friction: Friction,
    /// Allowed stroke range (compression positive), m; runs report when a
    /// stroke leaves it. `None`: no limit.
    #[serde(default)]
    pub stroke_limits_m: Option<[f64; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Valve {
    /// Discharge coefficient C_D, dimensionless.
    pub discharge_coefficient: f64,
    /// Orifice area A_v, m².
    pub area_m2: f64,
    /// Reynolds number Re_c setting the small laminar series term, dimensionless
    /// (MODEL.md §3.4; default 10).
    #[serde(default = "default_laminar_reynolds")]
    pub laminar_reynolds: f64,
}

fn default_laminar_reynolds() -> f64 {
    10.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct FloatingPiston {
    /// Mass, kg (0: the paper's massless piston).
    #[serde(default)]
    pub mass_kg: f64,
    #[serde(default)]
    pub friction: Friction,
}

/// Smoothed Coulomb friction `F_c tanh(v / v_ε)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Coulomb level F_c, N (0: off).
    #[serde(default)]
    pub force_n: f64,
    /// Smoothing velocity v_ε, m/s.
    #[serde(default = "default_friction_velocity")]
    pub smoothing_velocity_m_per_s: f64,
}

impl Default for Friction {
    fn default() -> Self {
        Friction {
            force_n: 0.0,
            smoothing_velocity_m_per_s: default_friction_velocity(),
        }
    }
}

fn default_friction_velocity() -> f64 {
    0.01
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conductor {
    pub name: String,
    /// Unit at the start; positive flow goes from `from` to `to`.
    pub from: String,
    pub to: String,
    /// Inner diameter, m.
    pub diameter_m: f64,
    /// Length, m.
    pub length_m: f64,
    /// Include the line inertance ρL/(πd²/4) (one more state). Off in the
    /// paper. Kept for older files: `true` means `dynamics = "inertance"`
    /// unless `dynamics` says more (`"unsteady"` includes the inertance).
    #[serde(default)]
    pub inertance: bool,
    /// Friction regime of the quasi-steady law: `"laminar"` (Hagen–Poiseuille,
    /// the paper) or `"all-regime"` (Churchill 1977 plus minor losses).
    #[serde(default)]
    pub friction: ConductorFriction,
    /// Sum of minor-loss coefficients K (entrance 0.5 + exit 1.0 for a
    /// sharp-edged line between two chambers, Idelchik), dimensionless; used
    /// by `"all-regime"` friction only. Default 1.5.
    #[serde(default = "default_minor_loss")]
    pub minor_loss_coefficient: f64,
    /// Line dynamics: `"quasi-steady"` (the paper), `"inertance"` or
    /// `"unsteady"` (frequency-dependent friction). Absent: from `inertance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dynamics: Option<ConductorDynamics>,
}

fn default_minor_loss() -> f64 {
    1.5
}

impl Conductor {
    /// The dynamics in effect (`dynamics`, else `inertance`).
    pub fn effective_dynamics(&self) -> ConductorDynamics {
        match self.dynamics {
            Some(d) => d,
            None if self.inertance => ConductorDynamics::Inertance,
            None => ConductorDynamics::QuasiSteady,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Oil {
    /// Density ρ, kg/m³.
    pub density_kg_per_m3: f64,
    /// Dynamic viscosity μ, Pa s.
    pub viscosity_pa_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxleGroup {
    pub name: String,
    /// Axle names, at least two.
    pub axles: Vec<String>,
}

/// The road at which reports linearise the valves (stochastic linearisation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceRoad {
    /// ISO 8608 class, "A" … "E".
    pub class: String,
    /// Spatial band [n_min, n_max], cycles/m.
    pub band_cycles_per_m: [f64; 2],
    /// Vehicle speed, m/s.
    pub speed_m_per_s: f64,
    /// Full layout: distance `B` between the left and right wheel tracks
    /// of the two-track road (MODEL.md §6), m; default the mean tyre track.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track_spacing_m: Option<f64>,
}

/// An invalid vehicle description. Every message names the field, the value
/// and what was expected.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum VehicleError {
    #[error("vehicle file is not valid: {0}")]
    Json(String),
    #[error("{field} = {value}: expected {expected}")]
    Value {
        field: String,
        value: String,
        expected: String,
    },
    #[error(
        "units {a} and {b} are joined by conductor {conductor} but their static pressures differ \
         ({pa:.6e} Pa vs {pb:.6e} Pa): connected units must have equal static pressure"
    )]
    UnequalPressure {
        conductor: String,
        a: String,
        b: String,
        pa: f64,
        pb: f64,
    },
}

fn bad(field: impl Into<String>, value: impl std::fmt::Display, expected: &str) -> VehicleError {
    VehicleError::Value {
        field: field.into(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// A physical plausibility range of one vehicle field: `lo <= value <= hi`
/// in `unit`. `field` is the JSON path; `[]` stands for the index of the
/// axle, unit or conductor. The README's "Input limits" lists [`LIMITS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub field: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub unit: &'static str,
}

/// Whether `c` is an invisible format or bidi character that hides or
/// reorders text (U+200B–U+200F, U+2028–U+202E, U+2066–U+2069, U+FEFF). Names
/// may not hold one, and the CLI escapes them on the terminal.
pub fn hides_text(c: char) -> bool {
    matches!(
        c,
        '\u{200B}'..='\u{200F}' | '\u{2028}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}'
    )
}

/// Longest name (characters) of a vehicle, axle, unit, conductor or group.
pub const MAX_NAME_CHARS: usize = 100;

/// Formats a number for a message compactly: plain from 1e-3 to 1e4
/// (`0.5`, `250`), else in exponent form (`1e-5`, `1e308`, not 309 digits).
pub fn compact_number(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e4).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Limit {
    const fn new(field: &'static str, lo: f64, hi: f64, unit: &'static str) -> Limit {
        Limit {
            field,
            lo,
            hi,
            unit,
        }
    }

    /// The range as text, e.g. `1 to 1e5 kg`.
    pub fn describe(&self) -> String {
        format!(
            "{} to {} {}",
            compact_number(self.lo),
            compact_number(self.hi),
            self.unit
        )
        .trim_end()
        .to_string()
    }

    /// Checks `v` of the element `i` (ignored for fields without `[]`).
    pub fn check(&self, i: usize, v: f64) -> Result<(), VehicleError> {
        if v.is_finite() && (self.lo..=self.hi).contains(&v) {
            return Ok(());
        }
        Err(bad(
            self.field.replacen("[]", &format!("[{i}]"), 1),
            v,
            &format!("a finite value from {}", self.describe()),
        ))
    }
}

/// The plausibility limits of the vehicle fields (road vehicles, generous:
/// the paper's values sit well inside, and values outside make the numerics
/// fail or the results meaningless).
pub mod limits {
    use super::Limit;
    pub const PITCH_INERTIA: Limit = Limit::new("body.pitch_inertia_kg_m2", 10.0, 1e7, "kg m^2");
    pub const POSITION: Limit = Limit::new("axles[].position_m", 0.0, 50.0, "m");
    pub const STATIC_LOAD: Limit = Limit::new("axles[].static_load_kg", 1.0, 1e5, "kg");
    pub const UNSPRUNG_MASS: Limit = Limit::new("axles[].unsprung_mass_kg", 0.1, 1e4, "kg");
    pub const TYRE_STIFFNESS: Limit = Limit::new("axles[].tyre.stiffness_n_per_m", 1e4, 1e8, "N/m");
    pub const TYRE_DAMPING: Limit = Limit::new("axles[].tyre.damping_n_s_per_m", 0.0, 1e6, "N s/m");
    pub const PISTON_AREA: Limit = Limit::new("units[].piston_area_m2", 1e-5, 1.0, "m^2");
    pub const GAS_VOLUME: Limit = Limit::new("units[].gas_volume_m3", 1e-6, 1.0, "m^3");
    pub const POLYTROPIC_INDEX: Limit = Limit::new("units[].polytropic_index", 1.0, 2.0, "");
    pub const DISCHARGE_COEFFICIENT: Limit =
        Limit::new("units[].valve.discharge_coefficient", 0.01, 1.0, "");
    pub const VALVE_AREA: Limit = Limit::new("units[].valve.area_m2", 1e-9, 1e-2, "m^2");
    pub const LAMINAR_REYNOLDS: Limit = Limit::new("units[].valve.laminar_reynolds", 0.1, 1e4, "");
    pub const FLOATING_PISTON_MASS: Limit =
        Limit::new("units[].floating_piston.mass_kg", 0.0, 100.0, "kg");
    pub const FLOATING_PISTON_FRICTION: Limit =
        Limit::new("units[].floating_piston.friction.force_n", 0.0, 1e5, "N");
    pub const FLOATING_PISTON_SMOOTHING: Limit = Limit::new(
        "units[].floating_piston.friction.smoothing_velocity_m_per_s",
        1e-5,
        1.0,
        "m/s",
    );
    pub const SEAL_FRICTION: Limit = Limit::new("units[].seal_friction.force_n", 0.0, 1e5, "N");
    pub const SEAL_SMOOTHING: Limit = Limit::new(
        "units[].seal_friction.smoothing_velocity_m_per_s",
        1e-5,
        1.0,
        "m/s",
    );
    pub const STROKE_REBOUND: Limit = Limit::new("units[].stroke_limits_m[0]", -2.0, -1e-3, "m");
    pub const STROKE_COMPRESSION: Limit = Limit::new("units[].stroke_limits_m[1]", 1e-3, 2.0, "m");
    pub const OIL_DENSITY: Limit = Limit::new("oil.density_kg_per_m3", 300.0, 3000.0, "kg/m^3");
    pub const OIL_VISCOSITY: Limit = Limit::new("oil.viscosity_pa_s", 1e-4, 10.0, "Pa s");
    pub const CONDUCTOR_DIAMETER: Limit = Limit::new("conductors[].diameter_m", 1e-4, 0.2, "m");
    pub const CONDUCTOR_LENGTH: Limit = Limit::new("conductors[].length_m", 0.01, 100.0, "m");
    pub const MINOR_LOSS: Limit = Limit::new("conductors[].minor_loss_coefficient", 0.0, 100.0, "");
    pub const ROAD_BAND: Limit =
        Limit::new("reference_road.band_cycles_per_m", 1e-3, 10.0, "cycles/m");
    pub const ROAD_SPEED: Limit = Limit::new("reference_road.speed_m_per_s", 0.5, 70.0, "m/s");
    pub const ROAD_TRACK: Limit = Limit::new("reference_road.track_spacing_m", 0.1, 5.0, "m");
    pub const ROLL_INERTIA: Limit = Limit::new("body.roll_inertia_kg_m2", 10.0, 1e7, "kg m^2");
    pub const TYRE_TRACK: Limit = Limit::new("axles[].tyre_track_m", 0.1, 5.0, "m");
    pub const UNIT_TRACK: Limit = Limit::new("axles[].unit_track_m", 0.1, 5.0, "m");
    pub const AXLE_ROLL_INERTIA: Limit =
        Limit::new("axles[].roll_inertia_kg_m2", 0.1, 1e5, "kg m^2");
    pub const ANTI_ROLL_BAR: Limit =
        Limit::new("axles[].anti_roll_bar_n_m_per_rad", 0.0, 1e8, "N m/rad");
    pub const LEFT_LOAD_FRACTION: Limit = Limit::new("axles[].left_load_fraction", 0.05, 0.95, "");
}

/// Every vehicle-field limit, in file order.
pub const LIMITS: [Limit; 33] = {
    use limits::*;
    [
        ROLL_INERTIA,
        TYRE_TRACK,
        UNIT_TRACK,
        AXLE_ROLL_INERTIA,
        ANTI_ROLL_BAR,
        LEFT_LOAD_FRACTION,
        PITCH_INERTIA,
        POSITION,
        STATIC_LOAD,
        UNSPRUNG_MASS,
        TYRE_STIFFNESS,
        TYRE_DAMPING,
        PISTON_AREA,
        GAS_VOLUME,
        POLYTROPIC_INDEX,
        DISCHARGE_COEFFICIENT,
        VALVE_AREA,
        LAMINAR_REYNOLDS,
        FLOATING_PISTON_MASS,
        FLOATING_PISTON_FRICTION,
        FLOATING_PISTON_SMOOTHING,
        SEAL_FRICTION,
        SEAL_SMOOTHING,
        STROKE_REBOUND,
        STROKE_COMPRESSION,
        OIL_DENSITY,
        OIL_VISCOSITY,
        CONDUCTOR_DIAMETER,
        CONDUCTOR_LENGTH,
        MINOR_LOSS,
        ROAD_BAND,
        ROAD_SPEED,
        ROAD_TRACK,
    ]
};

impl Vehicle {
    /// Parses and validates a vehicle from JSON text. Unknown fields are rejected.
    pub fn from_json_str(text: &str) -> Result<Vehicle, VehicleError> {
        let v: Vehicle =
            serde_json::from_str(text).map_err(|e| VehicleError::Json(e.to_string()))?;
        v.validate()?;
        Ok(v)
    }

    /// Serialises to pretty JSON (round-trips through [`Vehicle::from_json_str`]).
    pub fn to_json_string(&self) -> String {
        serde_json::to_string_pretty(self).expect("vehicle serialises")
    }

    /// The same vehicle with every conductor set to diameter `d` (m).
    pub fn with_conductor_diameter(&self, d: f64) -> Result<Vehicle, VehicleError> {
        let mut v = self.clone();
        for c in &mut v.conductors {
            c.diameter_m = d;
        }
        if v.conductors.is_empty() {
            return Err(bad("conductors", "[]", "at least one conductor to resize"));
        }
        v.validate()?;
        Ok(v)
    }

    /// The same vehicle with conductor inertance switched on or off everywhere
    /// (on: `dynamics = "inertance"`; off: `"quasi-steady"`).
    pub fn with_inertance(&self, on: bool) -> Vehicle {
        let mut v = self.clone();
        for c in &mut v.conductors {
            c.inertance = on;
            c.dynamics = None;
        }
        v
    }

    /// The same vehicle with every conductor's friction regime and/or
    /// dynamics replaced (`None`: keep each conductor's own).
    pub fn with_conductor_law(
        &self,
        friction: Option<ConductorFriction>,
        dynamics: Option<ConductorDynamics>,
    ) -> Vehicle {
        let mut v = self.clone();
        for c in &mut v.conductors {
            if let Some(f) = friction {
                c.friction = f;
            }
            if let Some(d) = dynamics {
                c.inertance = d != ConductorDynamics::QuasiSteady;
                c.dynamics = Some(d);
            }
        }
        v
    }

    /// The same vehicle with no conductors (the unconnected truck).
    pub fn unconnected(&self) -> Vehicle {
        let mut v = self.clone();
        v.conductors.clear();
        v.name = format!("{} (unconnected)", self.name);
        v
    }

    pub fn axle_index(&self, name: &str) -> Option<usize> {
        self.axles.iter().position(|a| a.name == name)
    }

    pub fn unit_index(&self, name: &str) -> Option<usize> {
        self.units.iter().position(|u| u.name == name)
    }

    /// Every name (the vehicle's, its axles', units', conductors' and
    /// groups') is printed on terminals and in SVG text: 1 to
    /// [`MAX_NAME_CHARS`] characters, none of them a control character (a
    /// newline would break a CSV header, an escape sequence drive the
    /// terminal) or an invisible format or bidi character ([`hides_text`]). The
    /// names of axles, units, conductors and groups are also CSV column
    /// names (`F_t_<axle>_n`), which are not quoted: no comma or double quote
    /// in them. Found by a hostile-input sweep.
    fn validate_names(&self) -> Result<(), VehicleError> {
        let check = |field: String, name: &str, column: bool| {
            let n = name.chars().count();
            let bad_char =
                |c: char| c.is_control() || hides_text(c) || (column && matches!(c, ',' | '"'));
            if n == 0 || n > MAX_NAME_CHARS || name.chars().any(bad_char) {
                // Shown escaped ({:?}), and an overlong one cut short.
                let shown: String = name.chars().take(40).collect();
                let more = if n > 40 { "…" } else { "" };
                let also = if column {
                    ", commas or double quotes (it names CSV columns)"
                } else {
                    ""
                };
                return Err(bad(
                    field,
                    format!("{shown:?}{more} ({n} characters)"),
                    &format!(
                        "a name of 1 to {MAX_NAME_CHARS} characters without control, format or \
                         bidi characters{also}"
                    ),
                ));
            }
            Ok(())
        };
        check("name".into(), &self.name, false)?;
        for (i, a) in self.axles.iter().enumerate() {
            check(format!("axles[{i}].name"), &a.name, true)?;
        }
        for (i, u) in self.units.iter().enumerate() {
            check(format!("units[{i}].name"), &u.name, true)?;
        }
        for (i, c) in self.conductors.iter().enumerate() {
            check(format!("conductors[{i}].name"), &c.name, true)?;
        }
        for (i, g) in self.groups.iter().enumerate() {
            check(format!("groups[{i}].name"), &g.name, true)?;
        }
        Ok(())
    }

    /// The full layout's axle fields: required there, absent in a half-layout file.
    fn validate_axle_layout(&self, i: usize, a: &Axle) -> Result<(), VehicleError> {
        use limits as L;
        let f = |s: &str| format!("axles[{i}].{s}");
        let given = [
            ("kind", a.kind.is_some()),
            ("tyre_track_m", a.tyre_track_m.is_some()),
            ("unit_track_m", a.unit_track_m.is_some()),
            ("roll_inertia_kg_m2", a.roll_inertia_kg_m2.is_some()),
            (
                "anti_roll_bar_n_m_per_rad",
                a.anti_roll_bar_n_m_per_rad.is_some(),
            ),
            ("left_load_fraction", a.left_load_fraction.is_some()),
        ];
        if self.layout == Layout::Half {
            if let Some((name, _)) = given.iter().find(|g| g.1) {
                return Err(bad(
                    f(name),
                    "(given)",
                    "no such field in a half-layout file (set \"layout\": \"full\")",
                ));
            }
            return Ok(());
        }
        let need = |name: &str, v: Option<f64>| {
            v.ok_or_else(|| bad(f(name), "(absent)", "a value in a full-layout file"))
        };
        L::TYRE_TRACK.check(i, need("tyre_track_m", a.tyre_track_m)?)?;
        L::UNIT_TRACK.check(i, need("unit_track_m", a.unit_track_m)?)?;
        if a.kind.unwrap_or_default() == AxleKind::Solid {
            L::AXLE_ROLL_INERTIA.check(i, need("roll_inertia_kg_m2", a.roll_inertia_kg_m2)?)?;
        } else if a.roll_inertia_kg_m2.is_some() {
            return Err(bad(
                f("roll_inertia_kg_m2"),
                "(given)",
                "no roll inertia for an independent axle (each side is a mass)",
            ));
        }
        L::ANTI_ROLL_BAR.check(i, a.anti_roll_bar_n_m_per_rad.unwrap_or(0.0))?;
        L::LEFT_LOAD_FRACTION.check(i, a.left_load_fraction.unwrap_or(0.5))?;
        Ok(())
    }

    /// Checks every value; the first problem found is returned.
    pub fn validate(&self) -> Result<(), VehicleError> {
        use limits as L;
        self.validate_names()?;
        L::PITCH_INERTIA.check(0, self.body.pitch_inertia_kg_m2)?;
        match (self.layout, self.body.roll_inertia_kg_m2) {
            (Layout::Full, Some(v)) => L::ROLL_INERTIA.check(0, v)?,
            (Layout::Full, None) => {
                return Err(bad(
                    "body.roll_inertia_kg_m2",
                    "(absent)",
                    "a roll inertia in kg m^2 in a full-layout file",
                ))
            }
            (Layout::Half, Some(_)) => {
                return Err(bad(
                    "body.roll_inertia_kg_m2",
                    "(given)",
                    "no roll inertia in a half-layout file (set \"layout\": \"full\")",
                ))
            }
            (Layout::Half, None) => {}
        }
        if self.axles.len() < 2 {
            return Err(bad("axles", self.axles.len(), "at least two axles"));
        }
        let mut prev = f64::NEG_INFINITY;
        for (i, a) in self.axles.iter().enumerate() {
            let f = |s: &str| format!("axles[{i}].{s}");
            if !a.position_m.is_finite() || a.position_m <= prev {
                return Err(bad(
                    f("position_m"),
                    a.position_m,
                    "a finite position in m, increasing from front to rear",
                ));
            }
            prev = a.position_m;
            L::POSITION.check(i, a.position_m)?;
            L::STATIC_LOAD.check(i, a.static_load_kg)?;
            L::UNSPRUNG_MASS.check(i, a.unsprung_mass_kg)?;
            let wheels = if self.layout == Layout::Full && a.kind == Some(AxleKind::Independent) {
                2.0
            } else {
                1.0
            };
            if wheels * a.unsprung_mass_kg >= a.static_load_kg {
                return Err(bad(
                    f("unsprung_mass_kg"),
                    a.unsprung_mass_kg,
                    "less than the axle's static_load_kg (an independent axle: half of it)",
                ));
            }
            self.validate_axle_layout(i, a)?;
            L::TYRE_STIFFNESS.check(i, a.tyre.stiffness_n_per_m)?;
            L::TYRE_DAMPING.check(i, a.tyre.damping_n_s_per_m)?;
            if self.axles[..i].iter().any(|b| b.name == a.name) {
                return Err(bad(f("name"), &a.name, "a unique axle name"));
            }
        }
        if self.axles[0].position_m != 0.0 {
            return Err(bad(
                "axles[0].position_m",
                self.axles[0].position_m,
                "0 m (positions are measured from the front axle)",
            ));
        }
        let full = self.layout == Layout::Full;
        let sides: &[Option<Side>] = if full {
            &[Some(Side::Left), Some(Side::Right)]
        } else {
            &[None]
        };
        let mut unit_of_station = vec![None; self.axles.len() * sides.len()];
        for (i, u) in self.units.iter().enumerate() {
            let f = |s: &str| format!("units[{i}].{s}");
            let Some(ai) = self.axle_index(&u.axle) else {
                return Err(bad(f("axle"), &u.axle, "the name of an axle in `axles`"));
            };
            let Some(si) = sides.iter().position(|s| *s == u.side) else {
                return Err(match u.side {
                    None => bad(
                        f("side"),
                        "(absent)",
                        "\"left\" or \"right\" in a full-layout file (one unit per wheel station)",
                    ),
                    Some(s) => bad(
                        f("side"),
                        format!("{s:?}"),
                        "no side in a half-layout file (set \"layout\": \"full\" for both sides)",
                    ),
                });
            };
            let station = ai * sides.len() + si;
            if unit_of_station[station].is_some() {
                return Err(bad(
                    f("axle"),
                    &u.axle,
                    if full {
                        "a wheel station (axle and side) that no other unit carries"
                    } else {
                        "an axle that no other unit carries (one unit per axle)"
                    },
                ));
            }
            unit_of_station[station] = Some(i);
            if self.units[..i].iter().any(|b| b.name == u.name) {
                return Err(bad(f("name"), &u.name, "a unique unit name"));
            }
            let fp = &u.floating_piston;
            for (limit, v) in [
                (L::PISTON_AREA, u.piston_area_m2),
                (L::GAS_VOLUME, u.gas_volume_m3),
                (L::POLYTROPIC_INDEX, u.polytropic_index),
                (L::DISCHARGE_COEFFICIENT, u.valve.discharge_coefficient),
                (L::VALVE_AREA, u.valve.area_m2),
                (L::LAMINAR_REYNOLDS, u.valve.laminar_reynolds),
                (L::FLOATING_PISTON_MASS, fp.mass_kg),
                (L::FLOATING_PISTON_FRICTION, fp.friction.force_n),
                (
                    L::FLOATING_PISTON_SMOOTHING,
                    fp.friction.smoothing_velocity_m_per_s,
                ),
                (L::SEAL_FRICTION, u.seal_friction.force_n),
                (
                    L::SEAL_SMOOTHING,
                    u.seal_friction.smoothing_velocity_m_per_s,
                ),
            ] {
                limit.check(i, v)?;
            }
            if let Some([lo, hi]) = u.stroke_limits_m {
                L::STROKE_REBOUND.check(i, lo)?;
                L::STROKE_COMPRESSION.check(i, hi)?;
            }
        }
        if let Some(k) = unit_of_station.iter().position(Option::is_none) {
            let a = &self.axles[k / sides.len()].name;
            return Err(bad(
                "units",
                match sides[k % sides.len()] {
                    None => format!("no unit for axle {a}"),
                    Some(s) => format!("no unit for wheel station {a}{}", s.letter()),
                },
                if full {
                    "one HP unit for every wheel station"
                } else {
                    "one HP unit for every axle"
                },
            ));
        }
        L::OIL_DENSITY.check(0, self.oil.density_kg_per_m3)?;
        L::OIL_VISCOSITY.check(0, self.oil.viscosity_pa_s)?;
        for (i, c) in self.conductors.iter().enumerate() {
            let f = |s: &str| format!("conductors[{i}].{s}");
            for (field, name) in [("from", &c.from), ("to", &c.to)] {
                if self.unit_index(name).is_none() {
                    return Err(bad(f(field), name, "the name of a unit in `units`"));
                }
            }
            if c.from == c.to {
                return Err(bad(f("to"), &c.to, "a unit other than `from`"));
            }
            if self.conductors[..i].iter().any(|b| b.name == c.name) {
                return Err(bad(f("name"), &c.name, "a unique conductor name"));
            }
            L::CONDUCTOR_DIAMETER.check(i, c.diameter_m)?;
            L::CONDUCTOR_LENGTH.check(i, c.length_m)?;
            L::MINOR_LOSS.check(i, c.minor_loss_coefficient)?;
            if c.inertance && c.dynamics == Some(ConductorDynamics::QuasiSteady) {
                return Err(bad(
                    f("dynamics"),
                    "quasi-steady",
                    "\"inertance\" or \"unsteady\" when `inertance` is true (or set `inertance` to false)",
                ));
            }
        }
        for (i, g) in self.groups.iter().enumerate() {
            if g.axles.len() < 2 {
                return Err(bad(
                    format!("groups[{i}].axles"),
                    g.axles.len(),
                    "at least two axle names",
                ));
            }
            for (k, a) in g.axles.iter().enumerate() {
                // Full layout: an axle (both wheels) or a wheel station
                // (axle name + L or R).
                let station = full
                    && a.len() > 1
                    && (a.ends_with('L') || a.ends_with('R'))
                    && self.axle_index(&a[..a.len() - 1]).is_some();
                // A wheel and its axle in one group would count the wheel twice.
                let overlaps = full
                    && g.axles[..k].iter().any(|b| {
                        (station && *b == a[..a.len() - 1])
                            || (self.axle_index(a).is_some()
                                && b.len() == a.len() + 1
                                && b.starts_with(a.as_str()))
                    });
                if (self.axle_index(a).is_none() && !station)
                    || g.axles[..k].contains(a)
                    || overlaps
                {
                    return Err(bad(
                        format!("groups[{i}].axles[{k}]"),
                        a,
                        if full {
                            "the name of an axle in `axles` or of a wheel station (axle name + L or R), each wheel once"
                        } else {
                            "the name of an axle in `axles`, once"
                        },
                    ));
                }
            }
        }
        let r = &self.reference_road;
        if !["A", "B", "C", "D", "E"].contains(&r.class.as_str()) {
            return Err(bad(
                "reference_road.class",
                &r.class,
                "an ISO 8608 class A, B, C, D or E",
            ));
        }
        let [n0, n1] = r.band_cycles_per_m;
        L::ROAD_BAND.check(0, n0)?;
        L::ROAD_BAND.check(0, n1)?;
        if n1 <= n0 {
            return Err(bad(
                "reference_road.band_cycles_per_m",
                format!("[{n0}, {n1}]"),
                "0 < n_min < n_max in cycles/m",
            ));
        }
        L::ROAD_SPEED.check(0, r.speed_m_per_s)?;
        if let Some(b) = r.track_spacing_m {
            if self.layout != Layout::Full {
                return Err(bad(
                    "reference_road.track_spacing_m",
                    b,
                    "no value in a half-layout file (one side runs on one track); \"layout\": \"full\" for two tracks",
                ));
            }
            L::ROAD_TRACK.check(0, b)?;
        }
        Ok(())
    }

    /// The distance between the two wheel tracks of the road (MODEL.md §6),
    /// m: the reference road's `track_spacing_m`, else the mean tyre track
    /// over the axles; `None` for a half vehicle (one track).
    pub fn road_track_spacing_m(&self) -> Option<f64> {
        if self.layout != Layout::Full {
            return None;
        }
        self.reference_road.track_spacing_m.or_else(|| {
            let t: Vec<f64> = self.axles.iter().filter_map(|a| a.tyre_track_m).collect();
            (!t.is_empty()).then(|| t.iter().sum::<f64>() / t.len() as f64)
        })
    }
}
