//! The hps vehicle model: the vehicle description read from JSON
//! ([`vehicle`]), the valve law ([`valve`]), the conductor law ([`conductor`], with
//! Womersley's line impedance in [`womersley`]) and the compiled nonlinear model
//! with its state layout and right-hand side ([`model`]).
//!
//! Physics: `shared/MODEL.md` §1–3.7. Everything is SI. This crate does no
//! file or terminal IO: the CLI reads the file and hands the text over.

pub mod conductor;
pub mod gas;
pub mod kinematics;
pub mod model;
pub mod statics;
pub mod valve;
pub mod vehicle;
pub mod womersley;

pub use conductor::{ConductorLaw, Dynamics as ConductorDynamics, Friction as ConductorFriction};
pub use gas::GasLaw;
pub use kinematics::{Coordinate, Kinematics};
pub use model::{
    AxleParams, ConductorParams, Internals, Model, ModelError, StateLayout, UnitParams,
};
pub use statics::{solve_statics, StaticCase, StaticError, StaticSolution};
pub use valve::ValveLaw;
pub use vehicle::{Limit, Vehicle, VehicleError, LIMITS};

/// Gravitational acceleration, m/s².
pub const G: f64 = 9.81;
/// Atmospheric pressure, Pa.
pub const P_ATM: f64 = 101_325.0;
