//! The compiled model: parameters derived from a [`Vehicle`] at its design
//! point (MODEL.md §3.7), the state layout (§3.6) and the nonlinear right-hand
//! side `ẋ = f(x, z_r, ż_r)` (§3.1–3.5).
//!
//! All states are perturbations from the static equilibrium, so `x = 0` with
//! zero road input is the equilibrium. Absolute quantities (gas pressure,
//! tyre force for lift-off) are rebuilt from the static values.

use crate::conductor::ConductorLaw;
use crate::gas::GasLaw;
use crate::kinematics::{dot2, Kinematics};
use crate::valve::ValveLaw;
use crate::vehicle::{Vehicle, VehicleError};
use crate::{G, P_ATM};

/// Parameters of one axle (per side), SI.
#[derive(Clone, Debug)]
pub struct AxleParams {
    pub name: String,
    /// Position behind the front axle, m.
    pub x: f64,
    /// Lever arm `x_G − x`, m (positive forward of the centre of gravity).
    pub lever: f64,
    /// Unsprung mass, kg.
    pub m_u: f64,
    /// Tyre stiffness, N/m.
    pub k_t: f64,
    /// Tyre damping, N s/m.
    pub c_t: f64,
    /// Static tyre force, N.
    pub f_t0: f64,
    /// Index of the HP unit on this axle.
    pub unit: usize,
}

/// Parameters of one hydro-pneumatic unit, SI.
#[derive(Clone, Debug)]
pub struct UnitParams {
    pub name: String,
    /// Index of the axle it carries.
    pub axle: usize,
    /// Piston area A_p, m².
    pub area: f64,
    /// The gas spring (P30, V30, κ).
    pub gas: GasLaw,
    /// Static gauge pressure of oil volume 1, P1_0, Pa.
    pub p10: f64,
    /// Static strut force F_0 = F_t0 − m_u g, N.
    pub f0: f64,
    /// Valve and floating-piston friction law from volume 1 to volume 2.
    pub valve: ValveLaw,
    /// Floating piston mass, kg.
    pub fp_mass: f64,
    /// Its weight over the piston area, `M_fp g / A_p`, Pa (derived from
    /// `fp_mass` and `area` by `Model::new`; the model's parameters are not
    /// to be changed after it is built).
    pub fp_pressure: f64,
    /// Seal friction level, N, and smoothing velocity, m/s.
    pub seal_force: f64,
    pub seal_velocity: f64,
    /// Stroke range [rebound, compression], m, if limited.
    pub stroke_limits: Option<[f64; 2]>,
}

impl UnitParams {
    /// Gas stiffness of the unit alone, dF/dδ = κ P30 A_p² / V30, N/m.
    pub fn gas_stiffness(&self) -> f64 {
        self.gas.kappa() * self.gas.p30() * self.area * self.area / self.gas.v30()
    }
    /// P1 that balances the gas at absolute pressure `p3_abs` through a
    /// still valve and a still floating piston: P3 − P_atm − M_fp g / A_p,
    /// Pa (gauge).
    pub fn still_side_pressure(&self, p3_abs: f64) -> f64 {
        p3_abs - P_ATM - self.fp_pressure
    }
    /// Floating-piston inertia seen as a pressure per valve-flow rate, M_fp/A_p², Pa s²/m³.
    pub fn fp_inertance(&self) -> f64 {
        self.fp_mass / (self.area * self.area)
    }
    /// Smoothed seal friction force for stroke velocity `v` (m/s), N; it opposes
    /// the relative motion, so it adds to the strut force in compression.
    pub fn seal_friction(&self, v: f64) -> f64 {
        if self.seal_force == 0.0 {
            0.0
        } else {
            self.seal_force * (v / self.seal_velocity).tanh()
        }
    }
}

/// Parameters of one conductor, SI.
#[derive(Clone, Debug)]
pub struct ConductorParams {
    pub name: String,
    pub from: usize,
    pub to: usize,
    pub diameter: f64,
    pub length: f64,
    /// Hagen–Poiseuille conductance G_c = π d⁴ / (128 μ L), m³/(s Pa).
    pub conductance: f64,
    /// Line inertance ρ L / (π d²/4) the dynamics uses, Pa s²/m³ (0 when quasi-steady).
    pub inertance: f64,
    /// True when the flow q_c is a state: inertance or unsteady dynamics, or a
    /// floating piston with mass at either end (its inertia makes the flow differential).
    pub flow_state: bool,
    /// The pressure-drop law with its dynamics and linearisations.
    pub law: ConductorLaw,
}

impl ConductorParams {
    /// Incidence on unit `u`: +1 if the conductor leaves it, −1 if it enters, else 0.
    pub fn incidence(&self, u: usize) -> f64 {
        if self.from == u {
            1.0
        } else if self.to == u {
            -1.0
        } else {
            0.0
        }
    }
}

/// Where each quantity sits in the state vector (MODEL.md §3.6, §3.5a):
/// `[z, θ, z_u(n), V_c(n_c), ż, θ̇, ż_u(n), q_c(flow-state conductors),
///   y(unsteady conductors × weighting terms)]`.
#[derive(Clone, Debug)]
pub struct StateLayout {
    /// Number of mechanical coordinates (the kinematics' coordinates).
    pub n_mech: usize,
    pub n_conductors: usize,
    /// Conductors whose flow is a state, in conductor order.
    pub flow_states: Vec<usize>,
    /// Conductors with unsteady friction, in conductor order; each carries
    /// `n_terms` weighting-function states (all flow states too).
    pub unsteady: Vec<usize>,
    /// Weighting-function terms per unsteady conductor.
    pub n_terms: usize,
}

impl StateLayout {
    /// Number of mechanical coordinates (z, θ, z_u… for the half vehicle).
    pub fn n_mech(&self) -> usize {
        self.n_mech
    }
    /// Number of coordinates (mechanical plus conductor volumes).
    pub fn n_coords(&self) -> usize {
        self.n_mech() + self.n_conductors
    }
    /// Number of velocity states (mechanical plus flow-state conductors).
    pub fn n_velocities(&self) -> usize {
        self.n_mech() + self.flow_states.len()
    }
    pub fn len(&self) -> usize {
        self.n_coords() + self.n_velocities() + self.n_weighting()
    }
    /// Number of weighting-function states (unsteady friction).
    pub fn n_weighting(&self) -> usize {
        self.unsteady.len() * self.n_terms
    }
    /// Index of the first weighting-function state.
    pub fn first_weighting(&self) -> usize {
        self.n_coords() + self.n_velocities()
    }
    /// Index of weighting-function state `term` of conductor `conductor`, if unsteady.
    pub fn weighting(&self, conductor: usize, term: usize) -> Option<usize> {
        self.unsteady
            .iter()
            .position(|&c| c == conductor)
            .map(|k| self.first_weighting() + k * self.n_terms + term)
    }
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Body heave and pitch, and axle `axle`'s heave, in the half vehicle's
    /// coordinates ([`crate::Kinematics::half_vehicle`]).
    pub const Z: usize = 0;
    pub const THETA: usize = 1;
    pub fn z_u(&self, axle: usize) -> usize {
        2 + axle
    }
    pub fn volume(&self, conductor: usize) -> usize {
        self.n_mech() + conductor
    }
    /// Index of the velocity of coordinate `k` (< n_mech), or of a flow state.
    pub fn velocity_of_mech(&self, k: usize) -> usize {
        self.n_coords() + k
    }
    /// True for a state measured in oil volume (m³) or flow (m³/s): the
    /// conductor volumes and flow states, whose natural scale is A_p times
    /// that of the mechanical states (used for tolerances and steps).
    pub fn is_volume(&self, i: usize) -> bool {
        (i >= self.n_mech() && i < self.n_coords()) || i >= self.n_coords() + self.n_mech()
    }
    /// True for a weighting-function state (m³/s, like a flow).
    pub fn is_weighting(&self, i: usize) -> bool {
        i >= self.first_weighting() && i < self.len()
    }
    pub fn flow(&self, conductor: usize) -> Option<usize> {
        self.flow_states
            .iter()
            .position(|&c| c == conductor)
            .map(|i| self.n_coords() + self.n_mech() + i)
    }
}

/// The model compiled from a vehicle at its design point.
#[derive(Clone, Debug)]
pub struct Model {
    pub vehicle: Vehicle,
    pub axles: Vec<AxleParams>,
    pub units: Vec<UnitParams>,
    /// The mechanism: coordinates, inertias, strokes and tyre displacements.
    pub kinematics: Kinematics,
    pub conductors: Vec<ConductorParams>,
    /// Sprung mass, kg.
    pub body_mass: f64,
    /// Pitch inertia about G, kg m².
    pub pitch_inertia: f64,
    /// Centre of gravity behind the front axle, m.
    pub x_g: f64,
    /// Lateral CG position, m left of the centre line (0 in the half vehicle).
    pub y_g: f64,
    /// Oil density, kg/m³, and viscosity, Pa s.
    pub rho: f64,
    pub mu: f64,
    pub layout: StateLayout,
    /// True when any floating piston has mass (mass-matrix form).
    coupled_inertia: bool,
    /// `1/m` of each velocity state: the mechanical inertias, then the
    /// flow states' inertances (used without a mass matrix).
    inverse_inertia: Vec<f64>,
    /// The algebraic conductors, by independent network.
    algebraic_networks: Vec<AlgebraicNetwork>,
    /// Per unit, the conductors that touch it with their incidence
    /// ([`Model::incidence`], nonzero only), in conductor order: the
    /// right-hand side sums over these instead of every conductor.
    unit_ports: Vec<Vec<(usize, f64)>>,
}

/// A failure of the right-hand side at a given state.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ModelError {
    #[error("gas volume of unit {unit} used up: reduction {dv:.6e} m^3 >= V30 {v30:.6e} m^3 (the unit bottoms out)")]
    GasExhausted { unit: String, dv: f64, v30: f64 },
    #[error("the mass matrix is singular (parallel conductors without inertance next to a massive floating piston?)")]
    SingularMass,
    #[error("input length {got} does not match the {expected} axles")]
    InputLength { got: usize, expected: usize },
}

/// Values of every internal variable at one state, in SI (absolute where
/// the name says so, else as used by the laws).
#[derive(Clone, Debug, Default)]
pub struct Internals {
    /// Stroke δ per unit (compression positive), m.
    pub stroke: Vec<f64>,
    /// Stroke velocity per unit, m/s.
    pub stroke_rate: Vec<f64>,
    /// Gas volume reduction ΔV_g per unit, m³.
    pub gas_dv: Vec<f64>,
    /// Absolute gas pressure P3 per unit, Pa.
    pub p3_abs: Vec<f64>,
    /// Gauge pressure of oil volume 1, P1, per unit, Pa.
    pub p1: Vec<f64>,
    /// Valve flow from volume 1 to volume 2 per unit, m³/s.
    pub valve_flow: Vec<f64>,
    /// Strut force on the body per unit, N (absolute, includes static load).
    pub strut_force: Vec<f64>,
    /// Tyre force per axle, N (absolute, ≥ 0).
    pub tyre_force: Vec<f64>,
    /// True for an axle whose tyre has lifted off (force clipped to 0).
    pub lifted_off: Vec<bool>,
    /// Flow per conductor from `from` to `to`, m³/s.
    pub conductor_flow: Vec<f64>,
    /// Unsteady-friction pressure `(R_c/2) Σ y_i` per conductor, Pa (0 unless unsteady).
    pub unsteady_dp: Vec<f64>,
    /// Valve-flow rate of change per unit (only where a floating piston has mass), m³/s².
    valve_flow_rate: Vec<f64>,
    /// Generalised accelerations (n_mech + flow states).
    acc: Vec<f64>,
    /// Newton scratch and warm start for the algebraic conductor flows.
    guess: Vec<f64>,
    /// Scratch of the Newton solve of a network of algebraic conductors.
    network: NetworkScratch,
}

/// A connected set of algebraic conductors (joined through shared units),
/// solved together; sets that share no unit are independent.
#[derive(Clone, Debug)]
struct AlgebraicNetwork {
    conductors: Vec<usize>,
    units: Vec<usize>,
    /// Per conductor, the local indices (into `units`) of `from` and `to`.
    ends: Vec<(usize, usize)>,
}

impl AlgebraicNetwork {
    /// The connected components of the algebraic (no flow state) conductors.
    fn components(conductors: &[ConductorParams]) -> Vec<AlgebraicNetwork> {
        let mut out: Vec<AlgebraicNetwork> = Vec::new();
        for (c, cd) in conductors.iter().enumerate() {
            if cd.flow_state {
                continue;
            }
            // Merge every component that touches either end.
            let touching: Vec<usize> = (0..out.len())
                .filter(|&k| out[k].units.contains(&cd.from) || out[k].units.contains(&cd.to))
                .collect();
            let mut net = AlgebraicNetwork {
                conductors: vec![c],
                units: vec![cd.from, cd.to],
                ends: Vec::new(),
            };
            for &k in touching.iter().rev() {
                let other = out.remove(k);
                net.conductors.extend(other.conductors);
                net.units.extend(other.units);
            }
            net.conductors.sort_unstable();
            net.units.sort_unstable();
            net.units.dedup();
            out.push(net);
        }
        for net in &mut out {
            let local = |u: usize| net.units.iter().position(|&v| v == u).expect("member");
            net.ends = net
                .conductors
                .iter()
                .map(|&c| (local(conductors[c].from), local(conductors[c].to)))
                .collect();
        }
        out.sort_by_key(|n| n.conductors[0]);
        out
    }
}

impl Internals {
    /// Exchanges the warm starts of the algebraic conductor flows (the last
    /// solve's flows, where the next solve starts) of two workspaces. A
    /// caller that swaps two workspaces to keep one evaluation's internals
    /// calls this too, so the next evaluation starts where it would have.
    pub fn exchange_warm_start(&mut self, other: &mut Internals) {
        std::mem::swap(&mut self.guess, &mut other.guess);
    }
}

/// Buffers of [`Model::solve_algebraic_network`], grown on first use.
#[derive(Clone, Debug, Default)]
struct NetworkScratch {
    q: Vec<f64>,
    trial: Vec<f64>,
    qv: Vec<f64>,
    base: Vec<f64>,
    pbase: Vec<f64>,
    grad: Vec<f64>,
    /// Column-major n × n Newton matrix, factored in place.
    hess: Vec<f64>,
}

impl NetworkScratch {
    fn reserve(&mut self, n: usize, nu: usize) {
        for (v, len) in [
            (&mut self.q, n),
            (&mut self.trial, n),
            (&mut self.grad, n),
            (&mut self.qv, nu),
            (&mut self.base, nu),
            (&mut self.pbase, nu),
            (&mut self.hess, n * n),
        ] {
            if v.len() < len {
                v.resize(len, 0.0);
            }
        }
    }
}

/// Solves `H x = b` in place for a symmetric positive definite column-major
/// `n × n` matrix `H` (its lower triangle is read and overwritten by the
/// Cholesky factor L, `H = L Lᵀ`); `false` if `H` is not positive definite.
///
/// A network's Newton matrix has one row per conductor of a connected group
/// (2–4 in a tridem or a four-wheel network), solved at every right-hand
/// side: faer's general factorisation spent about 400 instructions per
/// call (callgrind) on its recursion and workspace at n = 2, where the
/// arithmetic is a dozen operations (test
/// `the_small_cholesky_solve_equals_faers`).
fn cholesky_solve_in_place(h: &mut [f64], n: usize, b: &mut [f64]) -> bool {
    for j in 0..n {
        let d = h[j + n * j] - (0..j).map(|k| h[j + n * k].powi(2)).sum::<f64>();
        // NaN fails too.
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let ljj = d.sqrt();
        h[j + n * j] = ljj;
        for i in j + 1..n {
            let dot = (0..j).map(|k| h[i + n * k] * h[j + n * k]).sum::<f64>();
            h[i + n * j] = (h[i + n * j] - dot) / ljj;
        }
    }
    for i in 0..n {
        let dot = (0..i).map(|k| h[i + n * k] * b[k]).sum::<f64>();
        b[i] = (b[i] - dot) / h[i + n * i];
    }
    for i in (0..n).rev() {
        let dot = (i + 1..n).map(|k| h[k + n * i] * b[k]).sum::<f64>();
        b[i] = (b[i] - dot) / h[i + n * i];
    }
    true
}

/// The design point's geometry and loads: the wheel stations (one per axle
/// in the half vehicle; left and right of each axle in the full one), each
/// unit's station and static strut force, the sprung mass and CG from
/// force and moment balance (MODEL.md §3.7, §6), and the kinematics.
struct DesignPoint {
    stations: Vec<AxleParams>,
    unit_station: Vec<usize>,
    strut0: Vec<f64>,
    body_mass: f64,
    x_g: f64,
    y_g: f64,
    kinematics: Kinematics,
}

fn design_point(vehicle: &Vehicle) -> DesignPoint {
    use crate::vehicle::{AxleKind, Layout, Side};
    let full = vehicle.layout == Layout::Full;
    let sides: Vec<Option<Side>> = if full {
        vec![Some(Side::Left), Some(Side::Right)]
    } else {
        vec![None]
    };
    let ns = sides.len();
    let station_of = |axle: usize, side: Option<Side>| {
        axle * ns
            + sides
                .iter()
                .position(|s| *s == side)
                .expect("validated side")
    };
    let unit_station: Vec<usize> = vehicle
        .units
        .iter()
        .map(|u| station_of(vehicle.axle_index(&u.axle).expect("validated"), u.side))
        .collect();
    let mut unit_of_station = vec![0; vehicle.axles.len() * ns];
    for (u, &st) in unit_station.iter().enumerate() {
        unit_of_station[st] = u;
    }
    // Per station: static tyre force, strut force, the unsprung mass it
    // carries, the lateral positions of its tyre and unit.
    let mut tyre0 = Vec::new();
    let mut strut_st = Vec::new();
    let mut m_st = Vec::new();
    let mut y_unit = Vec::new();
    for a in &vehicle.axles {
        if !full {
            tyre0.push(a.static_load_kg * G);
            strut_st.push((a.static_load_kg - a.unsprung_mass_kg) * G);
            m_st.push(a.unsprung_mass_kg);
            y_unit.push(0.0);
            continue;
        }
        let fl = a.left_load_fraction.unwrap_or(0.5);
        let (tl, tr) = (fl * a.static_load_kg * G, (1.0 - fl) * a.static_load_kg * G);
        let (yt, yu) = (
            0.5 * a.tyre_track_m.expect("validated"),
            0.5 * a.unit_track_m.expect("validated"),
        );
        match a.kind.unwrap_or_default() {
            AxleKind::Independent => {
                let w = a.unsprung_mass_kg * G;
                strut_st.extend([tl - w, tr - w]);
                m_st.extend([a.unsprung_mass_kg; 2]);
            }
            AxleKind::Solid => {
                // Heave and roll balance of the beam: F_sL + F_sR = F_tL + F_tR − m g,
                // y_u (F_sL − F_sR) = y_t (F_tL − F_tR).
                let sum = tl + tr - a.unsprung_mass_kg * G;
                let diff = yt / yu * (tl - tr);
                strut_st.extend([0.5 * (sum + diff), 0.5 * (sum - diff)]);
                m_st.extend([0.5 * a.unsprung_mass_kg; 2]);
            }
        }
        tyre0.extend([tl, tr]);
        y_unit.extend([yu, -yu]);
    }
    let total: f64 = strut_st.iter().sum();
    let body_mass = total / G;
    let x_of = |st: usize| vehicle.axles[st / ns].position_m;
    let x_g = (0..strut_st.len())
        .map(|st| x_of(st) * strut_st[st])
        .sum::<f64>()
        / total;
    let y_g = (0..strut_st.len())
        .map(|st| y_unit[st] * strut_st[st])
        .sum::<f64>()
        / total;
    let stations: Vec<AxleParams> = (0..strut_st.len())
        .map(|st| {
            let a = &vehicle.axles[st / ns];
            AxleParams {
                name: match sides[st % ns] {
                    None => a.name.clone(),
                    Some(s) => format!("{}{}", a.name, s.letter()),
                },
                x: a.position_m,
                lever: x_g - a.position_m,
                m_u: m_st[st],
                k_t: a.tyre.stiffness_n_per_m,
                c_t: a.tyre.damping_n_s_per_m,
                f_t0: tyre0[st],
                unit: unit_of_station[st],
            }
        })
        .collect();
    let kinematics = if full {
        Kinematics::full_vehicle(vehicle, body_mass, x_g, y_g, &unit_station)
    } else {
        Kinematics::half_vehicle(
            body_mass,
            vehicle.body.pitch_inertia_kg_m2,
            &stations.iter().map(|a| a.m_u).collect::<Vec<_>>(),
            &stations.iter().map(|a| a.lever).collect::<Vec<_>>(),
            &unit_station,
        )
    };
    let strut0 = unit_station.iter().map(|&st| strut_st[st]).collect();
    DesignPoint {
        stations,
        unit_station,
        strut0,
        body_mass,
        x_g,
        y_g,
        kinematics,
    }
}

impl Model {
    /// Compiles a validated vehicle at its design point (MODEL.md §3.7): the
    /// CG from moment balance, static pressures from the strut loads, and a
    /// check that units joined by a conductor have equal static pressure.
    pub fn new(vehicle: &Vehicle) -> Result<Model, VehicleError> {
        vehicle.validate()?;
        let rho = vehicle.oil.density_kg_per_m3;
        let mu = vehicle.oil.viscosity_pa_s;
        let dp = design_point(vehicle);
        // A lopsided split can leave a strut pulling (a solid axle's beam
        // balance moves load by y_t/y_u): the gas law would then run at
        // negative pressure. Refuse it, naming the axle's split.
        for (ui, &f0) in dp.strut0.iter().enumerate() {
            if f0.is_nan() || f0 <= 0.0 {
                let st = &dp.stations[dp.unit_station[ui]];
                let ai = vehicle
                    .axle_index(&vehicle.units[ui].axle)
                    .expect("validated");
                let a = &vehicle.axles[ai];
                return Err(VehicleError::Value {
                    field: format!("axles[{ai}].left_load_fraction"),
                    value: a.left_load_fraction.unwrap_or(0.5).to_string(),
                    expected: format!(
                        "a split of the static load that leaves every strut in compression (unit {} at wheel {} would carry {f0:.0} N)",
                        vehicle.units[ui].name, st.name
                    ),
                });
            }
        }
        let (x_g, body_mass) = (dp.x_g, dp.body_mass);
        let axles = dp.stations;
        let units: Vec<UnitParams> = vehicle
            .units
            .iter()
            .enumerate()
            .map(|(ui, u)| {
                let f0 = dp.strut0[ui];
                let area = u.piston_area_m2;
                let p10 = f0 / area;
                let fp_mass = u.floating_piston.mass_kg;
                let fp_pressure = fp_mass * G / area;
                UnitParams {
                    name: u.name.clone(),
                    axle: dp.unit_station[ui],
                    area,
                    // (4) at rest: the gas also carries the floating piston's weight.
                    gas: GasLaw::new(
                        p10 + P_ATM + fp_pressure,
                        u.gas_volume_m3,
                        u.polytropic_index,
                    ),
                    p10,
                    f0,
                    valve: ValveLaw::new(&u.valve, area, &u.floating_piston.friction, rho, mu),
                    fp_mass,
                    fp_pressure,
                    seal_force: u.seal_friction.force_n,
                    seal_velocity: u.seal_friction.smoothing_velocity_m_per_s,
                    stroke_limits: u.stroke_limits_m,
                }
            })
            .collect();
        let mut conductors = Vec::new();
        for c in &vehicle.conductors {
            let from = vehicle.unit_index(&c.from).expect("validated");
            let to = vehicle.unit_index(&c.to).expect("validated");
            let (pa, pb) = (units[from].p10, units[to].p10);
            if (pa - pb).abs() > 1e-6 * pa.abs().max(pb.abs()) {
                return Err(VehicleError::UnequalPressure {
                    conductor: c.name.clone(),
                    a: c.from.clone(),
                    b: c.to.clone(),
                    pa,
                    pb,
                });
            }
            let law = ConductorLaw::new(
                c.friction,
                c.effective_dynamics(),
                c.diameter_m,
                c.length_m,
                c.minor_loss_coefficient,
                rho,
                mu,
            );
            conductors.push(ConductorParams {
                name: c.name.clone(),
                from,
                to,
                diameter: c.diameter_m,
                length: c.length_m,
                conductance: law.conductance(),
                inertance: law.inertance(),
                flow_state: law.has_flow_state()
                    || units[from].fp_mass > 0.0
                    || units[to].fp_mass > 0.0,
                law,
            });
        }
        let kinematics = dp.kinematics;
        let layout = StateLayout {
            n_mech: kinematics.len(),
            n_conductors: conductors.len(),
            flow_states: (0..conductors.len())
                .filter(|&c| conductors[c].flow_state)
                .collect(),
            unsteady: (0..conductors.len())
                .filter(|&c| conductors[c].law.n_weighting_states() > 0)
                .collect(),
            n_terms: crate::womersley::WEIGHTING_TERMS.len(),
        };
        let coupled_inertia = units.iter().any(|u| u.fp_mass > 0.0);
        let inverse_inertia = (kinematics.inertia.iter().copied())
            .chain(layout.flow_states.iter().map(|&c| conductors[c].inertance))
            .map(|m| 1.0 / m)
            .collect();
        let algebraic_networks = AlgebraicNetwork::components(&conductors);
        let unit_ports = (0..units.len())
            .map(|u| {
                (conductors.iter().enumerate())
                    .map(|(c, cd)| (c, cd.incidence(u)))
                    .filter(|&(_, s)| s != 0.0)
                    .collect()
            })
            .collect();
        Ok(Model {
            vehicle: vehicle.clone(),
            axles,
            units,
            kinematics,
            conductors,
            body_mass,
            pitch_inertia: vehicle.body.pitch_inertia_kg_m2,
            x_g,
            y_g: dp.y_g,
            rho,
            mu,
            layout,
            coupled_inertia,
            inverse_inertia,
            algebraic_networks,
            unit_ports,
        })
    }

    /// The wheel stations (tyres, road inputs, `self.axles`) of a group's
    /// names: in the half vehicle the axles themselves; in the full one an
    /// axle name means both its wheels and a station name (`ML`) one wheel.
    /// Unknown names are left out (groups are validated against the file).
    pub fn group_stations(&self, names: &[String]) -> Vec<usize> {
        let full = self.vehicle.layout == crate::vehicle::Layout::Full;
        names
            .iter()
            .flat_map(|n| match self.vehicle.axle_index(n) {
                Some(a) if full => {
                    let (l, r) = Self::wheels_of(a);
                    vec![l, r]
                }
                Some(a) => vec![a],
                None => self
                    .axles
                    .iter()
                    .position(|s| &s.name == n)
                    .into_iter()
                    .collect(),
            })
            .collect()
    }

    /// The road track (0 left, 1 right) under wheel station `station`: in
    /// the full layout stations are axle-major, left then right; the half
    /// vehicle runs on one track (0).
    pub fn station_track(&self, station: usize) -> usize {
        if self.vehicle.layout == crate::vehicle::Layout::Full {
            station % 2
        } else {
            0
        }
    }

    /// The (left, right) wheel stations of axle `a` in the full layout
    /// (stations are axle-major, left then right).
    fn wheels_of(a: usize) -> (usize, usize) {
        (2 * a, 2 * a + 1)
    }

    /// The (left, right) wheel stations of every axle of a full vehicle, in
    /// axle order; empty for the half vehicle (one wheel per axle).
    pub fn axle_wheels(&self) -> Vec<(usize, usize)> {
        if self.vehicle.layout == crate::vehicle::Layout::Full {
            (0..self.vehicle.axles.len()).map(Self::wheels_of).collect()
        } else {
            Vec::new()
        }
    }

    /// The road track of every wheel station, in station order.
    pub fn station_tracks(&self) -> Vec<usize> {
        (0..self.axles.len())
            .map(|j| self.station_track(j))
            .collect()
    }

    /// Number of road tracks the wheel stations run on: 2 in the full
    /// layout, 1 in the half vehicle.
    pub fn n_tracks(&self) -> usize {
        if self.vehicle.layout == crate::vehicle::Layout::Full {
            2
        } else {
            1
        }
    }

    pub fn n_states(&self) -> usize {
        self.layout.len()
    }

    /// The equilibrium state (all perturbations zero).
    pub fn equilibrium(&self) -> Vec<f64> {
        vec![0.0; self.n_states()]
    }

    /// Incidence `s_uc`: +1 if conductor `c` leaves unit `u`, −1 if it enters.
    pub fn incidence(&self, u: usize, c: usize) -> f64 {
        self.conductors[c].incidence(u)
    }

    /// Reynolds number of a conductor flow `q` (m³/s), dimensionless.
    pub fn reynolds(&self, c: usize, q: f64) -> f64 {
        self.conductors[c].law.reynolds(q)
    }

    /// The unsteady-friction pressure `(R_c/2) Σ y_i` of conductor `c` at state `x`, Pa.
    pub fn unsteady_pressure(&self, c: usize, x: &[f64]) -> f64 {
        let lay = &self.layout;
        match lay.weighting(c, 0) {
            None => 0.0,
            Some(k0) => {
                0.5 * self.conductors[c].law.r_c * x[k0..k0 + lay.n_terms].iter().sum::<f64>()
            }
        }
    }

    /// A workspace sized for this model (reuse it across calls: no allocation
    /// happens in [`Model::rhs`]).
    pub fn workspace(&self) -> Internals {
        let (n, nc) = (self.units.len(), self.conductors.len());
        Internals {
            stroke: vec![0.0; n],
            stroke_rate: vec![0.0; n],
            gas_dv: vec![0.0; n],
            p3_abs: vec![0.0; n],
            p1: vec![0.0; n],
            valve_flow: vec![0.0; n],
            strut_force: vec![0.0; n],
            tyre_force: vec![0.0; self.axles.len()],
            lifted_off: vec![false; self.axles.len()],
            conductor_flow: vec![0.0; nc],
            unsteady_dp: vec![0.0; nc],
            valve_flow_rate: vec![0.0; n],
            acc: vec![0.0; self.layout.n_velocities()],
            guess: vec![0.0; nc],
            network: NetworkScratch::default(),
        }
    }

    /// Evaluates every internal variable and the state derivative `dx` at state
    /// `x` with road heights `zr` (m) and road velocities `zr_dot` (m/s) under
    /// each axle, measured from the static road. `dx` may stop before the
    /// weighting-function states (length [`StateLayout::first_weighting`]):
    /// a caller that steps those itself gets the rest without them.
    pub fn rhs(
        &self,
        x: &[f64],
        zr: &[f64],
        zr_dot: &[f64],
        ws: &mut Internals,
        dx: &mut [f64],
    ) -> Result<(), ModelError> {
        let lay = &self.layout;
        let na = self.axles.len();
        if zr.len() != na || zr_dot.len() != na {
            return Err(ModelError::InputLength {
                got: zr.len().min(zr_dot.len()),
                expected: na,
            });
        }
        let nm = lay.n_mech();
        let nq = lay.n_coords();
        let kin = &self.kinematics;
        // Kinematics and gas.
        let (coords, rates) = (&x[..nm], &x[nq..nq + nm]);
        for ((row, s), r) in kin
            .stroke
            .iter()
            .zip(&mut ws.stroke)
            .zip(&mut ws.stroke_rate)
        {
            (*s, *r) = dot2(row, coords, rates);
        }
        for (ui, up) in self.units.iter().enumerate() {
            let mut dv = up.area * ws.stroke[ui];
            for &(c, s) in &self.unit_ports[ui] {
                dv -= s * x[lay.volume(c)];
            }
            ws.gas_dv[ui] = dv;
            ws.p3_abs[ui] = up
                .gas
                .pressure(dv)
                .ok_or_else(|| ModelError::GasExhausted {
                    unit: up.name.clone(),
                    dv,
                    v30: up.gas.v30(),
                })?;
        }
        // Conductor flows: states, or the root of the monotone algebraic equation.
        for (k, &c) in lay.flow_states.iter().enumerate() {
            ws.conductor_flow[c] = x[nq + nm + k];
        }
        for &c in &lay.unsteady {
            ws.unsteady_dp[c] = self.unsteady_pressure(c, x);
        }
        self.solve_algebraic_flows(ws);
        for (ui, up) in self.units.iter().enumerate() {
            let mut q = up.area * ws.stroke_rate[ui];
            for &(c, s) in &self.unit_ports[ui] {
                q -= s * ws.conductor_flow[c];
            }
            ws.valve_flow[ui] = q;
            // P1 without the floating-piston inertia term, which is added below.
            ws.p1[ui] = up.still_side_pressure(ws.p3_abs[ui]) + up.valve.pressure_drop(q);
        }
        // Tyres.
        for (ai, a) in self.axles.iter().enumerate() {
            let (w, w_dot) = dot2(&kin.tyre[ai], coords, rates);
            let raw = a.k_t * (zr[ai] - w) + a.f_t0 + a.c_t * (zr_dot[ai] - w_dot);
            ws.lifted_off[ai] = raw < 0.0;
            ws.tyre_force[ai] = raw.max(0.0);
        }
        // Generalised accelerations (and the strut forces, which P1 gives).
        if self.coupled_inertia {
            self.coupled_accelerations(x, ws)?;
            // P1 now includes the floating pistons' inertia.
            for (ui, up) in self.units.iter().enumerate() {
                ws.strut_force[ui] = up.area * ws.p1[ui] + up.seal_friction(ws.stroke_rate[ui]);
            }
        } else {
            for ui in 0..self.units.len() {
                ws.valve_flow_rate[ui] = 0.0;
            }
            self.generalised_forces(x, ws);
            for (acc, inv) in ws.acc.iter_mut().zip(&self.inverse_inertia) {
                *acc *= inv;
            }
        }
        // Assemble ẋ.
        dx[..nm].copy_from_slice(&x[nq..nq + nm]);
        for c in 0..self.conductors.len() {
            dx[lay.volume(c)] = ws.conductor_flow[c];
        }
        let nv = lay.n_velocities();
        dx[nq..nq + nv].copy_from_slice(&ws.acc);
        // Weighting-function states: ẏ_i = −(n_i ν/r²) y_i + m_i q̇ (unless
        // `dx` stops before them).
        if dx.len() <= lay.first_weighting() {
            return Ok(());
        }
        for &c in &lay.unsteady {
            let k_flow = lay.flow(c).expect("unsteady conductors carry a flow state");
            let qdot = dx[k_flow];
            let k0 = lay.weighting(c, 0).expect("unsteady");
            for (i, &(rate, m)) in self.conductors[c].law.weighting_terms().iter().enumerate() {
                dx[k0 + i] = -rate * x[k0 + i] + m * qdot;
            }
        }
        Ok(())
    }

    /// Generalised forces on `[z, θ, z_u…, flow states…]` from the current P1
    /// (inertia terms of massive floating pistons excluded), into `ws.acc`.
    fn generalised_forces(&self, x: &[f64], ws: &mut Internals) {
        let nm = self.layout.n_mech();
        let kin = &self.kinematics;
        let gen = &mut ws.acc[..nm];
        kin.set_gravity(gen);
        for (t, &f) in ws.tyre_force.iter().enumerate() {
            kin.add_tyre_force(t, f, gen);
        }
        let unit_state = ws.p1.iter().zip(&ws.stroke_rate).zip(&mut ws.strut_force);
        for (u, (up, ((&p1, &rate), strut))) in self.units.iter().zip(unit_state).enumerate() {
            let f = up.area * p1 + up.seal_friction(rate);
            *strut = f;
            kin.add_strut_force(u, f, gen);
        }
        kin.add_spring_forces(x, gen);
        for (k, &c) in self.layout.flow_states.iter().enumerate() {
            let cd = &self.conductors[c];
            ws.acc[nm + k] = ws.p1[cd.from]
                - ws.p1[cd.to]
                - cd.law.pressure_drop(ws.conductor_flow[c])
                - ws.unsteady_dp[c];
        }
    }

    /// Mass-matrix form when floating pistons have mass (MODEL.md §3.3): P1
    /// depends on the valve-flow rate, hence on the accelerations.
    fn coupled_accelerations(&self, x: &[f64], ws: &mut Internals) -> Result<(), ModelError> {
        let lay = &self.layout;
        let nm = lay.n_mech();
        let nv = lay.n_velocities();
        self.generalised_forces(x, ws);
        // W_m row u: derivative of the valve flow of unit u w.r.t. the accelerations.
        let w_row = |u: usize, k: usize| -> f64 {
            let up = &self.units[u];
            if k < nm {
                let t = self.kinematics.stroke[u]
                    .iter()
                    .filter(|e| e.0 == k)
                    .map(|e| e.1)
                    .sum::<f64>();
                up.area * t
            } else {
                -self.incidence(u, lay.flow_states[k - nm])
            }
        };
        let mut mass = faer::Mat::<f64>::zeros(nv, nv);
        for (k, m) in self.kinematics.inertia.iter().enumerate() {
            mass[(k, k)] = *m;
        }
        for (k, &c) in lay.flow_states.iter().enumerate() {
            mass[(nm + k, nm + k)] = self.conductors[c].inertance;
        }
        for (u, up) in self.units.iter().enumerate() {
            let m = up.fp_inertance();
            if m == 0.0 {
                continue;
            }
            for i in 0..nv {
                let wi = w_row(u, i);
                if wi == 0.0 {
                    continue;
                }
                for j in 0..nv {
                    mass[(i, j)] += wi * m * w_row(u, j);
                }
            }
        }
        let rhs = faer::Mat::<f64>::from_fn(nv, 1, |i, _| ws.acc[i]);
        let lu = mass.partial_piv_lu();
        use faer::linalg::solvers::Solve;
        let sol = lu.solve(&rhs);
        for i in 0..nv {
            if !sol[(i, 0)].is_finite() {
                return Err(ModelError::SingularMass);
            }
            ws.acc[i] = sol[(i, 0)];
        }
        for (u, up) in self.units.iter().enumerate() {
            let qdot: f64 = (0..nv).map(|k| w_row(u, k) * ws.acc[k]).sum();
            ws.valve_flow_rate[u] = qdot;
            ws.p1[u] += up.fp_inertance() * qdot;
        }
        Ok(())
    }

    /// Solves the conductor equations `Δp_c(q_c) = P1_from − P1_to` for the
    /// conductors without a flow state (MODEL.md §3.6), with the conductor's
    /// quasi-steady law (laminar or all-regime, both odd and strictly
    /// increasing with secant at least `R_c`). The residual is the gradient of
    /// a strictly convex potential with secant at least
    /// `R_c + R_lam,from + R_lam,to`, so Newton with a monotone bracket
    /// (one unknown) or a backtracking line search (several) always converges.
    fn solve_algebraic_flows(&self, ws: &mut Internals) {
        for comp in &self.algebraic_networks {
            if let [c] = comp.conductors[..] {
                self.solve_one_conductor(c, ws);
            } else {
                self.solve_algebraic_network(comp, ws);
            }
        }
    }

    /// Valve flow of unit `u` before the algebraic conductors: the piston's
    /// displacement less what the flow-state conductors carry away, m³/s.
    fn base_valve_flow(&self, ws: &Internals, u: usize) -> f64 {
        let mut q = self.units[u].area * ws.stroke_rate[u];
        for &c in &self.layout.flow_states {
            q -= self.incidence(u, c) * ws.conductor_flow[c];
        }
        q
    }

    /// One algebraic conductor whose units no other algebraic conductor
    /// touches: a monotone scalar root.
    fn solve_one_conductor(&self, c: usize, ws: &mut Internals) {
        let cd = &self.conductors[c];
        let (i, j) = (cd.from, cd.to);
        let (ai, aj) = (self.base_valve_flow(ws, i), self.base_valve_flow(ws, j));
        let (pi, pj) = (
            self.units[i].still_side_pressure(ws.p3_abs[i]),
            self.units[j].still_side_pressure(ws.p3_abs[j]),
        );
        let (vi, vj) = (&self.units[i].valve, &self.units[j].valve);
        // g(q) increasing; q leaves unit i (its valve flow falls) and enters j.
        let law = &cd.law;
        let g = |q: f64| {
            law.pressure_drop(q) - (pi + vi.pressure_drop(ai - q)) + (pj + vj.pressure_drop(aj + q))
        };
        let dg = |q: f64| law.slope(q) + vi.slope(ai - q) + vj.slope(aj + q);
        let s_min = law.min_slope() + vi.min_slope() + vj.min_slope();
        ws.conductor_flow[c] = monotone_root(g, dg, s_min, ws.guess[c]);
        ws.guess[c] = ws.conductor_flow[c];
    }

    /// Several algebraic conductors sharing units (one connected network):
    /// damped Newton on the convex potential, the symmetric positive
    /// definite Newton system factored in place by faer's Cholesky. Uses
    /// only the workspace's scratch (no allocation per call).
    fn solve_algebraic_network(&self, comp: &AlgebraicNetwork, ws: &mut Internals) {
        let (n, nu) = (comp.conductors.len(), comp.units.len());
        let mut sc = std::mem::take(&mut ws.network);
        sc.reserve(n, nu);
        let NetworkScratch {
            q,
            trial,
            qv,
            base,
            pbase,
            grad,
            hess,
        } = &mut sc;
        for (k, &u) in comp.units.iter().enumerate() {
            pbase[k] = self.units[u].still_side_pressure(ws.p3_abs[u]);
            base[k] = self.base_valve_flow(ws, u);
        }
        // Local incidence: conductor k leaves unit from[k] and enters to[k].
        let ends = &comp.ends;
        let flows = |q: &[f64], qv: &mut [f64]| {
            qv[..nu].copy_from_slice(&base[..nu]);
            for (k, &(f, t)) in ends.iter().enumerate() {
                qv[f] -= q[k];
                qv[t] += q[k];
            }
        };
        let potential = |q: &[f64], qv: &mut [f64]| -> f64 {
            flows(q, qv);
            let mut phi = 0.0;
            for (k, &c) in comp.conductors.iter().enumerate() {
                let (f, t) = ends[k];
                phi += self.conductors[c].law.potential(q[k]) - q[k] * (pbase[f] - pbase[t]);
            }
            phi + comp
                .units
                .iter()
                .enumerate()
                .map(|(k, &u)| self.units[u].valve.potential(qv[k]))
                .sum::<f64>()
        };
        for (k, &c) in comp.conductors.iter().enumerate() {
            q[k] = ws.guess[c];
        }
        // A reference flow: the largest piston of the network at 1 m/s, m³/s.
        // A final Newton step of 1e-8 of it leaves an error of about 1e-16
        // m³/s, far below what any analysis resolves (the integrator's volume
        // tolerance is 1e-9 m times the piston area, about 1e-11 m³).
        let q_ref = comp
            .units
            .iter()
            .map(|&u| self.units[u].area * 1.0)
            .fold(f64::MIN_POSITIVE, f64::max);
        for _ in 0..100 {
            flows(&q[..n], &mut qv[..]);
            hess[..n * n].iter_mut().for_each(|h| *h = 0.0);
            for (a, &ca) in comp.conductors.iter().enumerate() {
                let law = &self.conductors[ca].law;
                let (f, t) = ends[a];
                let side =
                    |k: usize| pbase[k] + self.units[comp.units[k]].valve.pressure_drop(qv[k]);
                grad[a] = law.pressure_drop(q[a]) - side(f) + side(t);
                hess[a + n * a] += law.slope(q[a]);
                for (b, &(fb, tb)) in ends.iter().enumerate() {
                    for (k, sign_a) in [(f, 1.0), (t, -1.0)] {
                        let sign_b = if k == fb {
                            1.0
                        } else if k == tb {
                            -1.0
                        } else {
                            continue;
                        };
                        hess[a + n * b] +=
                            sign_a * sign_b * self.units[comp.units[k]].valve.slope(qv[k]);
                    }
                }
            }
            if !cholesky_solve_in_place(&mut hess[..n * n], n, &mut grad[..n]) {
                break;
            }
            let step = &grad[..n];
            // Near the root Newton converges quadratically: after a full step
            // of size s the error is about (H'/2H) s², below 1e-16 m³/s for
            // s ≤ 1e-8 of the flow scale (H ≥ R_c, H' = 2K of the valves:
            // K/R_c is about 1e4 s/m³). So a step that small is taken without
            // a line search, and the solve stops. (A line search there
            // compares potentials that differ by less than their rounding: it
            // would halve the step many times, and leave it untaken.) The
            // scale is the largest flow, or `q_ref` near rest, where the step
            // stalls at its rounding floor (about 1e-17 m³/s) below any
            // tolerance relative to flows of 1e-9 m³/s.
            let scale: f64 = q[..n].iter().map(|v| v.abs()).fold(1e-12, f64::max);
            if step.iter().all(|s| s.abs() <= 1e-8 * scale.max(q_ref)) {
                for k in 0..n {
                    q[k] -= step[k];
                }
                break;
            }
            let phi0 = potential(&q[..n], &mut qv[..]);
            let mut t = 1.0;
            let mut accepted = false;
            for _ in 0..60 {
                for k in 0..n {
                    trial[k] = q[k] - t * step[k];
                }
                if potential(&trial[..n], &mut qv[..]) <= phi0 {
                    q[..n].copy_from_slice(&trial[..n]);
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            let size: f64 = step.iter().map(|s| (t * s).abs()).fold(0.0, f64::max);
            if !accepted || size <= 1e-13 * scale {
                break;
            }
        }
        for (k, &c) in comp.conductors.iter().enumerate() {
            ws.conductor_flow[c] = q[k];
            ws.guess[c] = q[k];
        }
        ws.network = sc;
    }

    /// Full internal state at `x` (allocates a workspace; for reports and tests).
    pub fn internals(
        &self,
        x: &[f64],
        zr: &[f64],
        zr_dot: &[f64],
    ) -> Result<Internals, ModelError> {
        let mut ws = self.workspace();
        let mut dx = vec![0.0; self.n_states()];
        self.rhs(x, zr, zr_dot, &mut ws, &mut dx)?;
        Ok(ws)
    }
}

/// Root of a strictly increasing function `g` with `g' ≥ s_min > 0`
/// everywhere (a lower bound of the slope, not only of the secant through
/// 0), by Newton's method inside a bracket that monotonicity gives at once:
/// from any point `q`, the root lies between `q` and `q − g(q)/s_min`.
/// The bracket is taken at the guess (a warm start costs no extra
/// evaluation), shrinks with every iterate, and bisection replaces any
/// Newton step that leaves it, so it never diverges. It stops when a Newton
/// step changes `q` by at most 1e-15 of it (the root to rounding) or the
/// bracket has closed to a few ulps.
pub fn monotone_root(
    g: impl Fn(f64) -> f64,
    dg: impl Fn(f64) -> f64,
    s_min: f64,
    guess: f64,
) -> f64 {
    let mut q = if guess.is_finite() { guess } else { 0.0 };
    let mut gq = g(q);
    if gq == 0.0 {
        return q;
    }
    let far = q - gq / s_min;
    let (mut lo, mut hi) = if gq < 0.0 { (q, far) } else { (far, q) };
    for _ in 0..200 {
        let mut next = q - gq / dg(q);
        if !(next > lo && next < hi) {
            // A step onto an end of the bracket (an affine g lands on `far`,
            // its root) is the root if g vanishes there; else bisect.
            if (next == lo || next == hi) && g(next) == 0.0 {
                return next;
            }
            next = 0.5 * (lo + hi);
        }
        if (next - q).abs() <= 1e-15 * q.abs().max(1e-300)
            || hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs())
        {
            return next;
        }
        q = next;
        gq = g(q);
        if gq == 0.0 {
            return q;
        }
        if gq < 0.0 {
            lo = q;
        } else {
            hi = q;
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::cholesky_solve_in_place;
    use faer::linalg::solvers::Solve;

    /// Second method: faer's own Cholesky solve of the same random symmetric
    /// positive definite systems (n = 1–8, condition up to about 1e6), to
    /// 1e-9 relative; and an indefinite matrix is refused.
    #[test]
    fn the_small_cholesky_solve_equals_faers() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in 1..=8 {
            for trial in 0..20 {
                let m = faer::Mat::<f64>::from_fn(n, n, |_, _| uniform());
                let spread = 10f64.powi(trial % 4);
                let mut h = &m * m.transpose();
                for i in 0..n {
                    h[(i, i)] += 1e-3 * spread * (1 + i) as f64;
                }
                let b: Vec<f64> = (0..n).map(|_| uniform()).collect();
                let reference = h
                    .llt(faer::Side::Lower)
                    .expect("positive definite")
                    .solve(faer::Mat::from_fn(n, 1, |i, _| b[i]));
                let mut col = vec![0.0; n * n];
                for j in 0..n {
                    for i in 0..n {
                        col[i + n * j] = h[(i, j)];
                    }
                }
                let mut x = b.clone();
                assert!(cholesky_solve_in_place(&mut col, n, &mut x));
                let norm = (0..n).map(|i| reference[(i, 0)].abs()).fold(0.0, f64::max);
                for i in 0..n {
                    assert!(
                        (x[i] - reference[(i, 0)]).abs() <= 1e-9 * norm,
                        "n = {n}, trial {trial}: {} against {}",
                        x[i],
                        reference[(i, 0)]
                    );
                }
            }
        }
        let mut indefinite = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_solve_in_place(
            &mut indefinite,
            2,
            &mut [1.0, 1.0]
        ));
        let mut nan = vec![f64::NAN];
        assert!(!cholesky_solve_in_place(&mut nan, 1, &mut [1.0]));
    }
}
