//! Nonlinear time-domain runs of the hps model (MODEL.md §3, §3.9): the
//! model's right-hand side driven by a road under every axle with exact
//! wheelbase delays, integrated by the adaptive Dormand–Prince method of
//! `hps-ode` with breakpoints at the road's kinks, sampled by dense output.
//!
//! Every run reports what the laws it relies on cannot see: tyre lift-off,
//! the lowest absolute oil pressure (cavitation), the highest conductor
//! Reynolds number (laminar law), stroke-limit exceedances and the gas
//! volume left. Nothing is clipped silently.

mod run;
mod weighting;
pub use run::*;
