//! Linearisation of the hps model about its static equilibrium (MODEL.md §3.8).
//!
//! The linear model is assembled analytically, as a second-order network
//! `M q̈ + C q̇ + K q = F_k z_r + F_c ż_r` over the coordinates
//! `q = [z, θ, z_u…, V_c…]` ([`SecondOrder`]), with the valves replaced by
//! the resistance a [`ValveLinearisation`] chooses. Massless conductor volumes
//! are first-order coordinates; the rest get velocity states. The result is a
//! named [`hps_lti::StateSpace`] with road displacement as input, whose state
//! order equals the nonlinear model's, so that under `tangent` its A equals
//! the Jacobian of [`hps_model::Model::rhs`] (checked by central differences
//! in the tests, [`jacobian_fd`]).
//!
//! Tyre damping makes the displacement→force map improper. Internally the
//! road velocity enters as a second input; the velocity states are then
//! shifted, `x' = x − B₁ z_r`, so that B multiplies displacement only and
//! the `c_t ż_r` feedthrough lands in the lti crate's derivative term E.

mod modal;
pub use modal::{modes, Mode, ModeKind};

use faer::linalg::solvers::Solve;
use faer::Mat;
use hps_lti::{LtiError, Signal, StateSpace};
use hps_model::{Coordinate, Model};

/// How each damper valve's law, and each conductor's quasi-steady friction
/// law, is replaced by a linear resistance.
///
/// The amplitudes are one per unit (its valve flow), optionally followed by
/// one per conductor (its flow). Without conductor amplitudes the conductors
/// take their tangent resistance `R_c`, which is exact for laminar friction
/// (the paper's law) and the tangent of the all-regime law.
#[derive(Clone, Debug, PartialEq)]
pub enum ValveLinearisation {
    /// The Jacobian at zero flow: `R_lam` only (nearly undamped; for checking),
    /// `R_c` for every conductor.
    Tangent,
    /// Describing function at the given flow amplitudes, m³/s: valves
    /// `R_lam + (8/(3π)) k_v q̂`, conductors `(1/(π q̂)) ∫ Δp(q̂ sin θ) sin θ dθ`.
    Harmonic(Vec<f64>),
    /// Gaussian equivalent at the given flow standard deviations, m³/s: valves
    /// `R_lam + √(8/π) k_v σ_q`, conductors `E[Δp'(q)]`.
    Stochastic(Vec<f64>),
}

impl ValveLinearisation {
    /// Harmonic at the same stroke-velocity amplitude `v_hat` (m/s) in every
    /// unit, i.e. valve-flow amplitude `A_p v̂`, and the same flow amplitude
    /// in each conductor as in the valve of its `from` unit.
    pub fn harmonic_stroke_velocity(model: &Model, v_hat: f64) -> Self {
        let units = model.units.iter().map(|u| u.area * v_hat);
        let conductors = model
            .conductors
            .iter()
            .map(|c| model.units[c.from].area * v_hat);
        ValveLinearisation::Harmonic(units.chain(conductors).collect())
    }

    /// The equivalent resistance of each conductor's quasi-steady law, Pa s/m³.
    pub fn conductor_resistances(&self, model: &Model) -> Result<Vec<f64>, LinearError> {
        self.resistances(model)?;
        let (nu, nc) = (model.units.len(), model.conductors.len());
        let amplitude = |v: &[f64], c: usize| v.get(nu + c).copied();
        Ok((0..nc)
            .map(|c| {
                let law = &model.conductors[c].law;
                match self {
                    ValveLinearisation::Tangent => law.tangent_resistance(),
                    ValveLinearisation::Harmonic(v) => amplitude(v, c)
                        .map_or(law.tangent_resistance(), |q| law.harmonic_resistance(q)),
                    ValveLinearisation::Stochastic(v) => amplitude(v, c)
                        .map_or(law.tangent_resistance(), |q| law.stochastic_resistance(q)),
                }
            })
            .collect())
    }

    /// The resistance of each unit's valve (with floating-piston friction), Pa s/m³.
    pub fn resistances(&self, model: &Model) -> Result<Vec<f64>, LinearError> {
        let per_unit = |v: &Vec<f64>, what: &'static str| -> Result<(), LinearError> {
            let (nu, nc) = (model.units.len(), model.conductors.len());
            if v.len() != nu && v.len() != nu + nc {
                return Err(LinearError::Amplitudes {
                    what,
                    got: v.len(),
                    expected: nu,
                    with_conductors: nu + nc,
                });
            }
            if let Some(bad) = v.iter().find(|a| !(a.is_finite() && **a >= 0.0)) {
                return Err(LinearError::Amplitude { what, value: *bad });
            }
            Ok(())
        };
        Ok(match self {
            ValveLinearisation::Tangent => model
                .units
                .iter()
                .map(|u| u.valve.tangent_resistance())
                .collect(),
            ValveLinearisation::Harmonic(q) => {
                per_unit(q, "harmonic valve-flow amplitude")?;
                model
                    .units
                    .iter()
                    .zip(q.iter())
                    .map(|(u, q)| u.valve.harmonic_resistance(*q))
                    .collect()
            }
            ValveLinearisation::Stochastic(s) => {
                per_unit(s, "valve-flow standard deviation")?;
                model
                    .units
                    .iter()
                    .zip(s.iter())
                    .map(|(u, s)| u.valve.stochastic_resistance(*s))
                    .collect()
            }
        })
    }

    /// Every equivalent resistance this linearisation gives `model`: the
    /// valves' ([`ValveLinearisation::resistances`]) and the conductors'
    /// ([`ValveLinearisation::conductor_resistances`]), computed once. An
    /// iteration that needs them (the stochastic fixed point) and then
    /// linearises passes them to [`linearise_equivalent`] or
    /// [`linearise_ports_equivalent`] instead of having them computed again
    /// (a conductor's Gaussian equivalent is a quadrature).
    ///
    /// # Errors
    /// Amplitudes of the wrong number or not finite and non-negative.
    pub fn equivalent(&self, model: &Model) -> Result<EquivalentResistances, LinearError> {
        Ok(EquivalentResistances {
            units: self.resistances(model)?,
            conductors: self.conductor_resistances(model)?,
            valve: self.clone(),
        })
    }

    /// A one-line description for reports, e.g. `harmonic (q̂ = …)`.
    pub fn describe(&self) -> String {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            ValveLinearisation::Tangent => {
                "tangent (Jacobian at zero flow: laminar term only)".into()
            }
            ValveLinearisation::Harmonic(q) => {
                format!("harmonic (valve-flow amplitudes [{}] m^3/s)", list(q))
            }
            ValveLinearisation::Stochastic(s) => {
                format!("stochastic (valve-flow std devs [{}] m^3/s)", list(s))
            }
        }
    }
}

/// A [`ValveLinearisation`] with the resistances it gives one model
/// (built by [`ValveLinearisation::equivalent`], so the two always agree).
#[derive(Clone, Debug, PartialEq)]
pub struct EquivalentResistances {
    valve: ValveLinearisation,
    units: Vec<f64>,
    conductors: Vec<f64>,
}

impl EquivalentResistances {
    /// The linearisation these resistances come from.
    pub fn valve(&self) -> &ValveLinearisation {
        &self.valve
    }
    /// Equivalent valve resistance per unit, Pa s/m³.
    pub fn units(&self) -> &[f64] {
        &self.units
    }
    /// Equivalent quasi-steady resistance per conductor, Pa s/m³.
    pub fn conductors(&self) -> &[f64] {
        &self.conductors
    }
}

/// Which outputs the state space carries, besides the tyre forces (always first).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OutputSet {
    pub strut_forces: bool,
    pub strokes: bool,
    pub body_acceleration: bool,
    pub conductor_flows: bool,
    pub valve_flows: bool,
    pub pressures: bool,
}

impl OutputSet {
    pub fn tyre_forces_only() -> Self {
        OutputSet::default()
    }
    pub fn all() -> Self {
        OutputSet {
            strut_forces: true,
            strokes: true,
            body_acceleration: true,
            conductor_flows: true,
            valve_flows: true,
            pressures: true,
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LinearError {
    #[error(
        "{what}: {got} values given, expected one per unit ({expected}), \
         or one per unit and then one per conductor ({with_conductors})"
    )]
    Amplitudes {
        what: &'static str,
        got: usize,
        expected: usize,
        with_conductors: usize,
    },
    #[error("{what} = {value}: expected a non-negative finite value in m^3/s")]
    Amplitude { what: &'static str, value: f64 },
    #[error("the linear model is singular: {0}")]
    Singular(&'static str),
    #[error(transparent)]
    Lti(#[from] LtiError),
}

/// The linear network `M q̈ + C q̇ + K q = F_k z_r + F_c ż_r` (SI), over
/// `q = [z, θ, z_u…, V_c…]`. M, C, K are symmetric; the rows of massless
/// conductor volumes have zero mass.
#[derive(Clone, Debug)]
pub struct SecondOrder {
    pub mass: Mat<f64>,
    pub damping: Mat<f64>,
    pub stiffness: Mat<f64>,
    /// Road-displacement forcing, per axle (columns), N/m or Pa… per m.
    pub forcing_k: Mat<f64>,
    /// Road-velocity forcing, per axle, N s/m.
    pub forcing_c: Mat<f64>,
    /// Gas-volume map: ΔV_g = W q, one row per unit.
    pub w: Mat<f64>,
    /// Equivalent valve resistance per unit, Pa s/m³.
    pub resistance: Vec<f64>,
    /// Equivalent quasi-steady resistance per conductor, Pa s/m³.
    pub conductor_resistance: Vec<f64>,
}

/// A linear model with its parts.
#[derive(Clone, Debug)]
pub struct Linearisation {
    pub state_space: StateSpace,
    pub second_order: SecondOrder,
    pub valve: ValveLinearisation,
    /// `B₁` (velocity-input matrix before the state shift), for the record.
    pub b_velocity: Mat<f64>,
    /// The ports of [`linearise_ports`] (empty for [`linearise`]).
    pub ports: Vec<Port>,
}

/// Builds the second-order network for the given valve and conductor
/// resistances (Pa s/m³). Unsteady friction's weighting-function states are
/// not part of it (see [`linearise`]); their conductors carry `I_c`.
pub fn second_order(
    model: &Model,
    resistance: &[f64],
    conductor_resistance: &[f64],
) -> SecondOrder {
    let lay = &model.layout;
    let (np, nq, na, nu) = (
        lay.n_mech(),
        lay.n_coords(),
        model.axles.len(),
        model.units.len(),
    );
    let kin = &model.kinematics;
    // ΔV_g = A_p δ − Σ s_uc V_c: the stroke rows of the one kinematics.
    let mut w = Mat::<f64>::zeros(nu, nq);
    for (ui, up) in model.units.iter().enumerate() {
        for &(k, c) in &kin.stroke[ui] {
            w[(ui, k)] += up.area * c;
        }
        for c in 0..model.conductors.len() {
            w[(ui, lay.volume(c))] = -model.incidence(ui, c);
        }
    }
    let mut mass = Mat::<f64>::zeros(nq, nq);
    let mut damping = Mat::<f64>::zeros(nq, nq);
    let mut stiffness = Mat::<f64>::zeros(nq, nq);
    for (k, m) in kin.inertia.iter().enumerate() {
        mass[(k, k)] = *m;
    }
    let mut forcing_k = Mat::<f64>::zeros(nq, na);
    let mut forcing_c = Mat::<f64>::zeros(nq, na);
    // Tyre t (road input t): F_t = k_t (z_r − T_t q) + c_t (ż_r − T_t q̇).
    for (t, a) in model.axles.iter().enumerate() {
        let row = &kin.tyre[t];
        for &(i, ci) in row {
            for &(j, cj) in row {
                stiffness[(i, j)] += a.k_t * ci * cj;
                damping[(i, j)] += a.c_t * ci * cj;
            }
            forcing_k[(i, t)] += a.k_t * ci;
            forcing_c[(i, t)] += a.c_t * ci;
        }
    }
    // Anti-roll bars: K += k rowᵀ row.
    for (row, k) in &kin.springs {
        for &(i, ci) in row {
            for &(j, cj) in row {
                stiffness[(i, j)] += k * ci * cj;
            }
        }
    }
    for (c, cd) in model.conductors.iter().enumerate() {
        let k = lay.volume(c);
        mass[(k, k)] += cd.inertance;
        damping[(k, k)] += conductor_resistance[c];
    }
    for (ui, up) in model.units.iter().enumerate() {
        let kg = up.gas.static_slope();
        let m = up.fp_inertance();
        let r = resistance[ui];
        // Seal friction acts on the stroke: δ = W_u q / A_p on the mechanical part.
        let cs = if up.seal_force > 0.0 {
            up.seal_force / up.seal_velocity
        } else {
            0.0
        };
        for i in 0..nq {
            for j in 0..nq {
                let ww = w[(ui, i)] * w[(ui, j)];
                if ww == 0.0 {
                    continue;
                }
                stiffness[(i, j)] += kg * ww;
                damping[(i, j)] += r * ww;
                mass[(i, j)] += m * ww;
                if i < np && j < np {
                    damping[(i, j)] += cs * ww / (up.area * up.area);
                }
            }
        }
    }
    SecondOrder {
        mass,
        damping,
        stiffness,
        forcing_k,
        forcing_c,
        w,
        resistance: resistance.to_vec(),
        conductor_resistance: conductor_resistance.to_vec(),
    }
}

fn solve(a: &Mat<f64>, b: &Mat<f64>) -> Result<Mat<f64>, LinearError> {
    let x = a.partial_piv_lu().solve(b);
    if (0..x.ncols()).all(|j| (0..x.nrows()).all(|i| x[(i, j)].is_finite())) {
        Ok(x)
    } else {
        Err(LinearError::Singular(
            "a mass or conductor-resistance block is singular",
        ))
    }
}

fn sub(m: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

/// How unsteady (frequency-dependent) conductor friction enters the linear model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum UnsteadyForm {
    /// The fitted weighting-function states (the time-domain form): the
    /// state order is the nonlinear model's.
    Fitted,
    /// The inertance form `R_eq + jω I_c` with one port per unsteady
    /// conductor, to be closed by the exact excess impedance.
    Ports,
}

/// A port of [`linearise_ports`]: a pressure input `w` added to the driving
/// pressure difference of an unsteady conductor's loop (`I_c q̇ = P1_from −
/// P1_to − R_eq q + w`), and that conductor's flow `q` as an output. Closing
/// it with `w = −δ(ω) q`, `δ = ConductorLaw::unsteady_excess`, gives the
/// exact (Womersley) frequency response.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Port {
    /// Conductor index in the model.
    pub conductor: usize,
    /// Input index of the pressure `w` (Pa) in the state space.
    pub input: usize,
    /// Output index of the flow `q` (m³/s) in the state space.
    pub output: usize,
}

/// Linearises the model about its static equilibrium. Unsteady conductors
/// carry their fitted weighting-function states, so the state order is that
/// of [`hps_model::StateLayout`] and A is the rhs Jacobian under `tangent`.
pub fn linearise(
    model: &Model,
    valve: &ValveLinearisation,
    outputs: OutputSet,
) -> Result<Linearisation, LinearError> {
    build(
        model,
        &valve.equivalent(model)?,
        outputs,
        UnsteadyForm::Fitted,
    )
}

/// [`linearise`] with the resistances already computed (`equivalent` must
/// come from [`ValveLinearisation::equivalent`] on the same `model`).
pub fn linearise_equivalent(
    model: &Model,
    equivalent: &EquivalentResistances,
    outputs: OutputSet,
) -> Result<Linearisation, LinearError> {
    build(model, equivalent, outputs, UnsteadyForm::Fitted)
}

/// Like [`linearise`], but unsteady conductors are in the inertance form
/// `R_eq + jω I_c` and each gets a [`Port`]: an extra input (pressure in its
/// loop, after the road inputs) and an extra output (its flow, after the
/// requested outputs). Without unsteady conductors it equals [`linearise`].
pub fn linearise_ports(
    model: &Model,
    valve: &ValveLinearisation,
    outputs: OutputSet,
) -> Result<Linearisation, LinearError> {
    build(
        model,
        &valve.equivalent(model)?,
        outputs,
        UnsteadyForm::Ports,
    )
}

/// [`linearise_ports`] with the resistances already computed (`equivalent`
/// must come from [`ValveLinearisation::equivalent`] on the same `model`).
pub fn linearise_ports_equivalent(
    model: &Model,
    equivalent: &EquivalentResistances,
    outputs: OutputSet,
) -> Result<Linearisation, LinearError> {
    build(model, equivalent, outputs, UnsteadyForm::Ports)
}

fn build(
    model: &Model,
    equivalent: &EquivalentResistances,
    outputs: OutputSet,
    form: UnsteadyForm,
) -> Result<Linearisation, LinearError> {
    let valve = &equivalent.valve;
    let resistance = &equivalent.units;
    let so = second_order(model, resistance, &equivalent.conductors);
    let lay = &model.layout;
    let (np, nq, na) = (lay.n_mech(), lay.n_coords(), model.axles.len());
    let (ny, n_ports) = match form {
        UnsteadyForm::Fitted => (lay.n_weighting(), 0),
        UnsteadyForm::Ports => (0, lay.unsteady.len()),
    };
    let n_in = na + n_ports;
    let massive: Vec<usize> = (0..np)
        .chain(lay.flow_states.iter().map(|&c| lay.volume(c)))
        .collect();
    let massless: Vec<usize> = (0..model.conductors.len())
        .filter(|c| !model.conductors[*c].flow_state)
        .map(|c| lay.volume(c))
        .collect();
    let nm = massive.len();
    let n_rat = nq + nm;
    let n = n_rat + ny;
    let all: Vec<usize> = (0..nq).collect();
    // Massless volumes: C_ll q̇_l = −C_lm v_m − K_l q.
    let (xl_q, xl_v) = if massless.is_empty() {
        (Mat::<f64>::zeros(0, nq), Mat::<f64>::zeros(0, nm))
    } else {
        let cll = sub(&so.damping, &massless, &massless);
        let neg = |m: Mat<f64>| -m;
        (
            neg(solve(&cll, &sub(&so.stiffness, &massless, &all))?),
            neg(solve(&cll, &sub(&so.damping, &massless, &massive))?),
        )
    };
    // Massive: M_mm v̇ = −(C_mm + C_ml X_v) v − (K_m + C_ml X_q) q + F_m.
    let mmm = sub(&so.mass, &massive, &massive);
    let cml = sub(&so.damping, &massive, &massless);
    let k_eff = sub(&so.stiffness, &massive, &all) + &cml * &xl_q;
    let c_eff = sub(&so.damping, &massive, &massive) + &cml * &xl_v;
    let acc_q = -solve(&mmm, &k_eff)?;
    let acc_v = -solve(&mmm, &c_eff)?;
    let b0m = solve(
        &mmm,
        &sub(&so.forcing_k, &massive, &(0..na).collect::<Vec<_>>()),
    )?;
    let b1m = solve(
        &mmm,
        &sub(&so.forcing_c, &massive, &(0..na).collect::<Vec<_>>()),
    )?;
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b0 = Mat::<f64>::zeros(n, n_in);
    let mut b1 = Mat::<f64>::zeros(n, n_in);
    for (j, &k) in massive.iter().enumerate() {
        a[(k, nq + j)] = 1.0;
    }
    for (i, &k) in massless.iter().enumerate() {
        for j in 0..nq {
            a[(k, j)] = xl_q[(i, j)];
        }
        for j in 0..nm {
            a[(k, nq + j)] = xl_v[(i, j)];
        }
    }
    for i in 0..nm {
        for j in 0..nq {
            a[(nq + i, j)] = acc_q[(i, j)];
        }
        for j in 0..nm {
            a[(nq + i, nq + j)] = acc_v[(i, j)];
        }
        for j in 0..na {
            b0[(nq + i, j)] = b0m[(i, j)];
            b1[(nq + i, j)] = b1m[(i, j)];
        }
    }
    // Unsteady friction. Row j of the massive block is the loop equation of
    // conductor c: I_c q̇ = … − (R_c/2) Σ y_i (fitted) or … + w (port).
    let loop_row = |c: usize| {
        massive
            .iter()
            .position(|&k| k == lay.volume(c))
            .expect("unsteady conductors are massive")
    };
    let mut port_rows = Vec::new();
    if !lay.unsteady.is_empty() {
        let mut force = Mat::<f64>::zeros(nm, lay.unsteady.len());
        for (u, &c) in lay.unsteady.iter().enumerate() {
            force[(loop_row(c), u)] = 1.0;
        }
        // Acceleration per unit pressure opposing each unsteady loop's flow.
        let per_pressure = -solve(&mmm, &force)?;
        for (u, &c) in lay.unsteady.iter().enumerate() {
            let law = &model.conductors[c].law;
            match form {
                UnsteadyForm::Ports => {
                    // The port pressure drives the flow (w = −δ q closes it).
                    for i in 0..nm {
                        b0[(nq + i, na + u)] = -per_pressure[(i, u)];
                    }
                    port_rows.push((c, nq + loop_row(c)));
                }
                UnsteadyForm::Fitted => {
                    let k0 = n_rat + u * lay.n_terms;
                    for i in 0..nm {
                        for t in 0..lay.n_terms {
                            a[(nq + i, k0 + t)] += 0.5 * law.r_c * per_pressure[(i, u)];
                        }
                    }
                }
            }
        }
        if form == UnsteadyForm::Fitted {
            // ẏ_i = −(n_i ν/r²) y_i + m_i q̇, q̇ the loop row's acceleration.
            for (u, &c) in lay.unsteady.iter().enumerate() {
                let r = nq + loop_row(c);
                let k0 = n_rat + u * lay.n_terms;
                for (t, &(rate, m)) in model.conductors[c].law.weighting_terms().iter().enumerate()
                {
                    let row = k0 + t;
                    for k in 0..n {
                        a[(row, k)] = m * a[(r, k)];
                    }
                    a[(row, row)] -= rate;
                    for k in 0..n_in {
                        b0[(row, k)] = m * b0[(r, k)];
                        b1[(row, k)] = m * b1[(r, k)];
                    }
                }
            }
        }
    }

    // Outputs as y = Cx x + Cd ẋ + D0 u + D1 u̇ in the unshifted states.
    let mut rows: Vec<OutputRow> = Vec::new();
    let zero_x = || vec![0.0; n];
    let zero_u = || vec![0.0; n_in];
    for (ai, ax) in model.axles.iter().enumerate() {
        let (mut cx, cd, mut d0, mut d1) = (zero_x(), zero_x(), zero_u(), zero_u());
        for &(k, c) in &model.kinematics.tyre[ai] {
            cx[k] -= ax.k_t * c;
            cx[nq + k] -= ax.c_t * c;
        }
        d0[ai] = ax.k_t;
        d1[ai] = ax.c_t;
        rows.push(OutputRow(
            Signal::new(
                format!("F_t_{}", ax.name),
                "N",
                format!("tyre force of axle {} (from static)", ax.name),
            ),
            cx,
            cd,
            d0,
            d1,
        ));
    }
    let massive_pos = |k: usize| massive.iter().position(|&m| m == k);
    // P1 perturbation of unit u: K_g W q + R W q̇ + m W q̈.
    let p1_row = |ui: usize| -> (Vec<f64>, Vec<f64>) {
        let up = &model.units[ui];
        let (mut cx, mut cd) = (zero_x(), zero_x());
        for k in 0..nq {
            let wk = so.w[(ui, k)];
            cx[k] += up.gas.static_slope() * wk;
            cd[k] += resistance[ui] * wk;
            if let Some(j) = massive_pos(k) {
                cd[nq + j] += up.fp_inertance() * wk;
            }
        }
        (cx, cd)
    };
    if outputs.strut_forces {
        for (ui, up) in model.units.iter().enumerate() {
            let (mut cx, mut cd) = p1_row(ui);
            cx.iter_mut().for_each(|v| *v *= up.area);
            cd.iter_mut().for_each(|v| *v *= up.area);
            if up.seal_force > 0.0 {
                let cs = up.seal_force / up.seal_velocity;
                for k in 0..np {
                    cd[k] += cs * so.w[(ui, k)] / up.area;
                }
            }
            rows.push(OutputRow(
                Signal::new(
                    format!("F_s_{}", up.name),
                    "N",
                    format!("strut force of unit {} on the body (from static)", up.name),
                ),
                cx,
                cd,
                zero_u(),
                zero_u(),
            ));
        }
    }
    if outputs.strokes {
        for (ui, up) in model.units.iter().enumerate() {
            let mut cx = zero_x();
            for k in 0..np {
                cx[k] = so.w[(ui, k)] / up.area;
            }
            rows.push(OutputRow(
                Signal::new(
                    format!("delta_{}", up.name),
                    "m",
                    format!("stroke of unit {} (compression positive)", up.name),
                ),
                cx,
                zero_x(),
                zero_u(),
                zero_u(),
            ));
        }
    }
    if outputs.body_acceleration {
        let mut cd = zero_x();
        cd[nq] = 1.0;
        rows.push(OutputRow(
            Signal::new("a_z", "m/s^2", "body vertical acceleration at the CG"),
            zero_x(),
            cd,
            zero_u(),
            zero_u(),
        ));
    }
    if outputs.conductor_flows {
        for (c, cdp) in model.conductors.iter().enumerate() {
            let mut cd = zero_x();
            cd[lay.volume(c)] = 1.0;
            rows.push(OutputRow(
                Signal::new(
                    format!("q_c_{}", cdp.name),
                    "m^3/s",
                    format!("flow through conductor {}", cdp.name),
                ),
                zero_x(),
                cd,
                zero_u(),
                zero_u(),
            ));
        }
    }
    if outputs.valve_flows {
        for (ui, up) in model.units.iter().enumerate() {
            let mut cd = zero_x();
            for k in 0..nq {
                cd[k] = so.w[(ui, k)];
            }
            rows.push(OutputRow(
                Signal::new(
                    format!("q_v_{}", up.name),
                    "m^3/s",
                    format!("damper-valve flow of unit {} (volume 1 to 2)", up.name),
                ),
                zero_x(),
                cd,
                zero_u(),
                zero_u(),
            ));
        }
    }
    if outputs.pressures {
        for (ui, up) in model.units.iter().enumerate() {
            let mut cx = zero_x();
            for k in 0..nq {
                cx[k] = up.gas.static_slope() * so.w[(ui, k)];
            }
            rows.push(OutputRow(
                Signal::new(
                    format!("P3_{}", up.name),
                    "Pa",
                    format!("gas pressure of unit {} (from static)", up.name),
                ),
                cx,
                zero_x(),
                zero_u(),
                zero_u(),
            ));
            let (cx, cd) = p1_row(ui);
            rows.push(OutputRow(
                Signal::new(
                    format!("P1_{}", up.name),
                    "Pa",
                    format!("oil pressure in volume 1 of unit {} (from static)", up.name),
                ),
                cx,
                cd,
                zero_u(),
                zero_u(),
            ));
        }
    }
    let mut ports = Vec::new();
    for (u, &(c, state)) in port_rows.iter().enumerate() {
        let mut cx = zero_x();
        cx[state] = 1.0;
        let name = &model.conductors[c].name;
        ports.push(Port {
            conductor: c,
            input: na + u,
            output: rows.len(),
        });
        rows.push(OutputRow(
            Signal::new(
                format!("q_port_{name}"),
                "m^3/s",
                format!("flow through conductor {name} (port of the exact line impedance)"),
            ),
            cx,
            zero_x(),
            zero_u(),
            zero_u(),
        ));
    }
    let p = rows.len();
    let to_mat = |k: usize, cols: usize| -> Mat<f64> {
        Mat::from_fn(p, cols, |i, j| match k {
            0 => rows[i].1[j],
            1 => rows[i].2[j],
            2 => rows[i].3[j],
            _ => rows[i].4[j],
        })
    };
    let (cx, cd, d0, d1) = (to_mat(0, n), to_mat(1, n), to_mat(2, n_in), to_mat(3, n_in));
    let c = &cx + &cd * &a;
    let d0 = &d0 + &cd * &b0;
    let e = &d1 + &cd * &b1;
    // Shift x' = x − B₁ z_r so that no road velocity enters the state equation.
    let b = &b0 + &a * &b1;
    let d = &d0 + &c * &b1;

    let ct_shift: Vec<bool> = (0..n).map(|i| (0..na).any(|j| b1[(i, j)] != 0.0)).collect();
    let mut states = state_signals(model, &ct_shift);
    states.truncate(n);
    let mut inputs: Vec<Signal> = model
        .axles
        .iter()
        .map(|a| {
            Signal::new(
                format!("z_r_{}", a.name),
                "m",
                format!("road displacement under axle {}", a.name),
            )
        })
        .collect();
    for &(c, _) in &port_rows {
        let name = &model.conductors[c].name;
        inputs.push(Signal::new(
            format!("w_port_{name}"),
            "Pa",
            format!("pressure added to the drive of conductor {name} (port of the exact line impedance)"),
        ));
    }
    let outputs_sig = rows.into_iter().map(|r| r.0).collect();
    let ss = StateSpace::new(a, b, c, d, Some(e), states, inputs, outputs_sig)?;
    Ok(Linearisation {
        state_space: ss,
        second_order: so,
        valve: valve.clone(),
        b_velocity: b1,
        ports,
    })
}

/// One output as `y = c_x·x + c_d·ẋ + d_0·u + d_1·u̇` in the unshifted states.
struct OutputRow(Signal, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

/// Central-difference Jacobians of the nonlinear right-hand side.
#[derive(Clone, Debug)]
pub struct Jacobians {
    /// ∂f/∂x.
    pub x: Mat<f64>,
    /// ∂f/∂z_r (road displacement), per axle.
    pub zr: Mat<f64>,
    /// ∂f/∂ż_r (road velocity), per axle.
    pub zr_dot: Mat<f64>,
}

/// Names and units of the states, in [`StateLayout`] order.
pub fn state_signals(model: &Model, shifted: &[bool]) -> Vec<Signal> {
    let lay = &model.layout;
    let names = |a: usize| model.vehicle.axles[a].name.clone();
    // (position signal, velocity signal) of each mechanical coordinate.
    let coords: Vec<(Signal, Signal)> = model
        .kinematics
        .coords
        .iter()
        .map(|c| match c {
            Coordinate::BodyHeave => (
                Signal::new("z", "m", "body heave at the CG (up positive)"),
                Signal::new("v_z", "m/s", "body heave velocity"),
            ),
            Coordinate::BodyPitch => (
                Signal::new("theta", "rad", "body pitch (nose up positive)"),
                Signal::new("v_theta", "rad/s", "body pitch rate"),
            ),
            Coordinate::BodyRoll => (
                Signal::new(
                    "phi",
                    "rad",
                    "body roll about the sprung CG (left side up positive)",
                ),
                Signal::new("v_phi", "rad/s", "body roll rate"),
            ),
            Coordinate::AxleHeave(a) => (
                Signal::new(
                    format!("z_u_{}", names(*a)),
                    "m",
                    format!("unsprung displacement of axle {}", names(*a)),
                ),
                Signal::new(
                    format!("v_u_{}", names(*a)),
                    "m/s",
                    format!("unsprung velocity of axle {}", names(*a)),
                ),
            ),
            Coordinate::AxleRoll(a) => (
                Signal::new(
                    format!("phi_{}", names(*a)),
                    "rad",
                    format!("roll of axle {} (left side up positive)", names(*a)),
                ),
                Signal::new(
                    format!("v_phi_{}", names(*a)),
                    "rad/s",
                    format!("roll rate of axle {}", names(*a)),
                ),
            ),
            Coordinate::WheelHeave { axle, left } => {
                let st = format!("{}{}", names(*axle), if *left { 'L' } else { 'R' });
                (
                    Signal::new(
                        format!("z_u_{st}"),
                        "m",
                        format!("unsprung displacement of wheel {st}"),
                    ),
                    Signal::new(
                        format!("v_u_{st}"),
                        "m/s",
                        format!("unsprung velocity of wheel {st}"),
                    ),
                )
            }
        })
        .collect();
    let mut s: Vec<Signal> = coords.iter().map(|c| c.0.clone()).collect();
    for c in &model.conductors {
        s.push(Signal::new(
            format!("V_c_{}", c.name),
            "m^3",
            format!(
                "oil volume moved through conductor {} from {} to {}",
                c.name, model.units[c.from].name, model.units[c.to].name
            ),
        ));
    }
    s.extend(coords.into_iter().map(|c| c.1));
    for &c in &lay.flow_states {
        let cd = &model.conductors[c];
        s.push(Signal::new(
            format!("q_c_{}", cd.name),
            "m^3/s",
            format!("flow through conductor {}", cd.name),
        ));
    }
    for &c in &lay.unsteady {
        let cd = &model.conductors[c];
        for (i, (rate, m)) in cd.law.weighting_terms().iter().enumerate() {
            s.push(Signal::new(
                format!("y_{}_{}", cd.name, i + 1),
                "m^3/s",
                format!(
                    "unsteady-friction state {} of conductor {} (weighting term: rate {rate:.4e} 1/s, weight {m:.4e}; \
                     adds (R_c/2) y to the line's pressure drop)",
                    i + 1,
                    cd.name
                ),
            ));
        }
    }
    for (sig, &sh) in s.iter_mut().zip(shifted) {
        if sh {
            sig.name.push('\'');
            sig.description
                .push_str(", minus (B1 z_r): shifted because the tyres have damping");
        }
    }
    s
}

/// Central-difference Jacobians of the nonlinear right-hand side at state
/// `x` and road input (`zr`, `zr_dot`): returns (∂f/∂x, ∂f/∂z_r, ∂f/∂ż_r).
/// `step(j)` is the perturbation of state `j` (in its unit).
pub fn jacobian_fd(
    model: &Model,
    x: &[f64],
    zr: &[f64],
    zr_dot: &[f64],
    step: &dyn Fn(usize) -> f64,
) -> Result<Jacobians, hps_model::ModelError> {
    let n = x.len();
    let na = zr.len();
    let mut ws = model.workspace();
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    let mut jx = Mat::<f64>::zeros(n, n);
    let mut jz = Mat::<f64>::zeros(n, na);
    let mut jv = Mat::<f64>::zeros(n, na);
    let mut xp = x.to_vec();
    for j in 0..n {
        let h = step(j);
        xp[j] = x[j] + h;
        model.rhs(&xp, zr, zr_dot, &mut ws, &mut fp)?;
        xp[j] = x[j] - h;
        model.rhs(&xp, zr, zr_dot, &mut ws, &mut fm)?;
        xp[j] = x[j];
        for i in 0..n {
            jx[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    for (which, jac) in [(0, &mut jz), (1, &mut jv)] {
        for j in 0..na {
            let h = 1e-7;
            let mut zp = zr.to_vec();
            let mut vp = zr_dot.to_vec();
            if which == 0 {
                zp[j] += h;
            } else {
                vp[j] += h;
            }
            model.rhs(x, &zp, &vp, &mut ws, &mut fp)?;
            if which == 0 {
                zp[j] -= 2.0 * h;
            } else {
                vp[j] -= 2.0 * h;
            }
            model.rhs(x, &zp, &vp, &mut ws, &mut fm)?;
            for i in 0..n {
                jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
    }
    Ok(Jacobians {
        x: jx,
        zr: jz,
        zr_dot: jv,
    })
}
