//! Integration tests of nonlinear time-domain runs (hps-sim) against
//! independent references: the static equilibrium, energy conservation of a
//! lossless truck, the linear model's frequency response (tangent and
//! harmonic valve linearisations), the paper's Table 2, and the error paths.

mod common;

mod bump;
mod energy;
mod equilibrium;
mod errors;
mod frequency_response;
mod random_road;
mod sampling;
