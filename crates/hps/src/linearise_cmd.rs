//! `hps linearise`: equilibrium, modal table, and the named state space as JSON.

use std::path::PathBuf;

use anyhow::Result;
use hps_linear::{linearise, modes, OutputSet};
use hps_model::{Model, G};
use serde::Serialize;

pub use crate::args::{ValveArg, ValveSpec};
use crate::design::DesignArgs;
use crate::io;
use crate::out::outln;

#[derive(clap::Args)]
pub struct Args {
    /// Vehicle file (JSON).
    pub vehicle: PathBuf,
    #[command(flatten)]
    pub design: DesignArgs,
    /// Valve linearisation: `stochastic` (at the vehicle's reference road),
    /// `tangent`, `harmonic:<stroke velocity amplitude, m/s>` or
    /// `harmonic-flow:<valve flow amplitude, m^3/s>`.
    #[arg(long, default_value = "stochastic")]
    pub valve: ValveArg,
    /// Include every output (strut forces, strokes, body acceleration, flows, pressures),
    /// not only the tyre forces.
    #[arg(long)]
    pub all_outputs: bool,
    /// Print the state space, operating point and modes as JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Write the JSON to this file (atomically) instead of stdout.
    #[arg(long, requires = "json")]
    pub out: Option<PathBuf>,
}

#[derive(Serialize)]
pub struct OperatingPoint {
    body_mass_kg: f64,
    pitch_inertia_kg_m2: f64,
    cg_behind_front_axle_m: f64,
    units: Vec<UnitPoint>,
    axles: Vec<AxlePoint>,
}

#[derive(Serialize)]
pub struct UnitPoint {
    name: String,
    static_gauge_pressure_p1_pa: f64,
    static_gas_pressure_p3_abs_pa: f64,
    static_strut_force_n: f64,
    gas_stiffness_n_per_m: f64,
    valve_resistance_pa_s_per_m3: f64,
}

#[derive(Serialize)]
pub struct AxlePoint {
    name: String,
    static_tyre_force_n: f64,
    lever_arm_m: f64,
}

#[derive(Serialize)]
pub struct ModeJson {
    label: String,
    eigenvalue_re_per_s: f64,
    eigenvalue_im_rad_per_s: f64,
    natural_frequency_hz: f64,
    damping_ratio: f64,
}

/// What `linearise --json` writes: the named state space, the operating
/// point and the modes.
#[derive(Serialize)]
pub struct Export {
    tool: String,
    vehicle: String,
    valve_linearisation: String,
    note: &'static str,
    operating_point: OperatingPoint,
    state_space: hps_lti::StateSpaceExport,
    modes: Vec<ModeJson>,
}

/// A linearised vehicle: its model, valve linearisation, state space and
/// modes, computed once for the JSON export and the text tables.
pub struct Linearised {
    pub vehicle: hps_model::Vehicle,
    pub model: Model,
    pub spec: ValveSpec,
    pub lin: hps_linear::Linearisation,
    pub modes: Vec<hps_linear::Mode>,
}

impl Linearised {
    /// Linearises `vehicle` (with its design already applied) under the
    /// `--valve` linearisation `valve`; `all_outputs` adds every output
    /// beside the tyre forces.
    pub fn new(vehicle: hps_model::Vehicle, valve: ValveArg, all_outputs: bool) -> Result<Self> {
        let model = Model::new(&vehicle)?;
        let spec = valve.resolve(&model)?;
        let outputs = if all_outputs {
            OutputSet::all()
        } else {
            OutputSet::tyre_forces_only()
        };
        let lin = linearise(&model, &spec.valve, outputs)?;
        let modes = modes(&model, &lin)?;
        Ok(Linearised {
            vehicle,
            model,
            spec,
            lin,
            modes,
        })
    }

    /// The `linearise --json` document.
    pub fn export(&self) -> Result<Export> {
        let (vehicle, model, spec, lin, ms) = (
            &self.vehicle,
            &self.model,
            &self.spec,
            &self.lin,
            &self.modes,
        );
        let resistances = spec.valve.resistances(model)?;
        Ok(Export {
        tool: format!("hps {}", env!("CARGO_PKG_VERSION")),
        vehicle: vehicle.name.clone(),
        valve_linearisation: spec.description.clone(),
        note: "x' = A x + B u, y = C x + D u + E du/dt; SI units; u = road displacement under each axle (m), \
               measured from the static equilibrium; tyre lift-off (max(0, .)) is dropped in the linear model",
        operating_point: OperatingPoint {
            body_mass_kg: model.body_mass,
            pitch_inertia_kg_m2: model.pitch_inertia,
            cg_behind_front_axle_m: model.x_g,
            units: model
                .units
                .iter()
                .zip(&resistances)
                .map(|(u, r)| UnitPoint {
                    name: u.name.clone(),
                    static_gauge_pressure_p1_pa: u.p10,
                    static_gas_pressure_p3_abs_pa: u.gas.p30(),
                    static_strut_force_n: u.f0,
                    gas_stiffness_n_per_m: u.gas_stiffness(),
                    valve_resistance_pa_s_per_m3: *r,
                })
                .collect(),
            axles: model
                .axles
                .iter()
                .map(|a| AxlePoint { name: a.name.clone(), static_tyre_force_n: a.f_t0, lever_arm_m: a.lever })
                .collect(),
        },
        state_space: lin.state_space.to_export(),
        modes: ms
            .iter()
            .map(|m| ModeJson {
                label: m.kind.label(),
                eigenvalue_re_per_s: m.eigenvalue.re,
                eigenvalue_im_rad_per_s: m.eigenvalue.im,
                natural_frequency_hz: m.natural_hz,
                damping_ratio: m.damping_ratio,
            })
            .collect(),
        })
    }

    /// The `linearise --json` text (pretty JSON and a final line end).
    pub fn export_json(&self) -> Result<String> {
        io::json_text(&self.export()?)
    }
}

pub fn run(args: Args) -> Result<()> {
    let vehicle = args.design.apply(&io::read_vehicle(&args.vehicle)?)?;
    let l = Linearised::new(vehicle, args.valve, args.all_outputs)?;
    if args.json {
        let text = l.export_json()?;
        match &args.out {
            Some(p) => io::write_atomic(p, text.as_bytes())?,
            None => crate::out::print(&text),
        }
        return Ok(());
    }
    let (vehicle, model, spec, lin, ms) = (&l.vehicle, &l.model, &l.spec, &l.lin, &l.modes);
    let ws = model.internals(
        &model.equilibrium(),
        &vec![0.0; model.axles.len()],
        &vec![0.0; model.axles.len()],
    )?;
    let mut dx = vec![0.0; model.n_states()];
    model.rhs(
        &model.equilibrium(),
        &vec![0.0; model.axles.len()],
        &vec![0.0; model.axles.len()],
        &mut model.workspace(),
        &mut dx,
    )?;
    let residual = dx.iter().fold(0.0f64, |a, b| a.max(b.abs())) / G;

    outln!("{}", vehicle.name);
    outln!("valve linearisation: {}", spec.description);
    outln!();
    outln!("Static equilibrium (design point)");
    outln!(
        "  sprung mass {:.1} kg, pitch inertia {:.0} kg m^2, CG {:.4} m behind the front axle",
        model.body_mass,
        model.pitch_inertia,
        model.x_g
    );
    outln!("  residual |f(x0, 0)| = {residual:.2e} g");
    outln!(
        "  {:<6} {:>12} {:>12} {:>12} {:>12} {:>14}",
        "unit",
        "P1 [MPa]",
        "P3 [MPa abs]",
        "strut [kN]",
        "tyre [kN]",
        "k_gas [kN/m]"
    );
    for u in &model.units {
        outln!(
            "  {:<6} {:>12.4} {:>12.4} {:>12.3} {:>12.3} {:>14.1}",
            u.name,
            u.p10 * 1e-6,
            u.gas.p30() * 1e-6,
            ws.strut_force[model.units.iter().position(|x| x.name == u.name).unwrap()] * 1e-3,
            ws.tyre_force[u.axle] * 1e-3,
            u.gas_stiffness() * 1e-3
        );
    }
    for c in &model.conductors {
        outln!(
            "  conductor {}: {} -> {}, d = {:.1} mm, L = {:.2} m, G_c = {:.3e} m^3/(s Pa){}",
            c.name,
            model.units[c.from].name,
            model.units[c.to].name,
            c.diameter * 1e3,
            c.length,
            c.conductance,
            if c.inertance > 0.0 {
                format!(", inertance {:.3e} Pa s^2/m^3", c.inertance)
            } else {
                String::new()
            }
        );
    }
    outln!();
    outln!("Modes ({} states)", lin.state_space.n_states());
    // The label column fits the longest label (26 at least, as before).
    let w = ms.iter().map(|m| m.kind.label().len()).fold(26, usize::max);
    outln!(
        "  {:<w$} {:>12} {:>12} {:>10} {:>24}",
        "mode",
        "f_n [Hz]",
        "f_d [Hz]",
        "zeta",
        "eigenvalue [1/s]"
    );
    for m in ms {
        outln!(
            "  {:<w$} {:>12.4} {:>12.4} {:>10.4} {:>11.4} {:+11.4}j",
            m.kind.label(),
            m.natural_hz,
            m.damped_hz,
            m.damping_ratio,
            m.eigenvalue.re,
            m.eigenvalue.im
        );
    }
    Ok(())
}
