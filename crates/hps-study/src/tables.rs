//! The paper's Tables 2 and 3 recomputed for any base vehicle, beside the
//! paper's values (Saglam & Unlusoy 2016): peak tyre forces over the 5 km/h
//! speed bump, and the tandem DLSC on a random road at 60–90 km/h, for the
//! designs d = 10, 20, 30 mm and unconnected. Designs and speeds run in
//! parallel (rayon).

use hps_metrics::QuadConfig;
use hps_model::{Model, Vehicle};
use hps_road::{Band, RoadClass, Speed, SpeedBump};
use hps_sim::{bump_protocol_on_track, simulate, SimSettings, REYNOLDS_LIMIT};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::positive;
use crate::spectral::{spectral_load_sharing, ValveChoice};
use crate::stochastic::StochasticSettings;
use crate::time_domain::{time_domain_load_sharing, Dynamics, RandomRoadProtocol};
use crate::{Design, RoadSpectrum, StudyError};

/// The paper's Table 2, peak tyre force, kN: rows front, intermediate, rear
/// axle; columns d = 10, 20, 30 mm, unconnected (the order of [`Design::paper`]).
pub const PAPER_TABLE2_KN: [[f64; 4]; 3] = [
    [46.7, 46.6, 46.7, 46.8],
    [64.6, 56.7, 57.2, 81.4],
    [68.0, 57.9, 57.4, 65.7],
];

/// The speeds of the paper's Table 3, km/h.
pub const PAPER_TABLE3_SPEEDS_KMH: [f64; 4] = [60.0, 70.0, 80.0, 90.0];

/// The paper's Table 3, tandem DLSC, %: rows d = 10, 20, 30 mm, unconnected;
/// columns [`PAPER_TABLE3_SPEEDS_KMH`].
pub const PAPER_TABLE3_PERCENT: [[f64; 4]; 4] = [
    [1.36, 1.60, 2.06, 2.88],
    [1.38, 2.32, 3.41, 4.55],
    [1.92, 4.86, 7.47, 9.9],
    [1.60, 1.83, 2.28, 3.24],
];

/// The speed-bump run of Table 2 (MODEL §3.9). Defaults in brackets.
#[derive(Clone, Debug)]
pub struct BumpSettings {
    /// Bump height H, m [0.10].
    pub height_m: f64,
    /// Bump length L_b, m [1.0].
    pub length_m: f64,
    /// Speed [5 km/h].
    pub speed: Speed,
    /// Time at which the front axle reaches the bump, s [0.5].
    pub lead_in_s: f64,
    /// Time the run goes on after the rear axle leaves the bump, s [4].
    pub settle_s: f64,
    /// Integrator and diagnostics settings [hps-sim defaults].
    pub sim: SimSettings,
    /// The bump under one road track only (0 left, 1 right: a full
    /// vehicle's one-sided bump) [`None`: every wheel].
    pub track: Option<usize>,
}

impl Default for BumpSettings {
    fn default() -> Self {
        BumpSettings {
            height_m: 0.10,
            length_m: 1.0,
            speed: Speed::from_kmh(5.0).expect("5 km/h is a valid speed"),
            lead_in_s: 0.5,
            settle_s: 4.0,
            sim: SimSettings::default(),
            track: None,
        }
    }
}

/// Peak tyre force of one axle over the bump.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Axle {
    pub name: String,
    /// Peak (total) tyre force, kN, and when, s: the largest sample
    /// refined by a parabola through its neighbours ([`refined_peak`]).
    pub peak_kn: f64,
    pub peak_time_s: f64,
    /// The paper's value, kN (when the vehicle has the paper's three axles
    /// and the design is one of the paper's).
    pub paper_kn: Option<f64>,
    /// `peak_kn − paper_kn`, kN.
    pub difference_kn: Option<f64>,
}

/// One design over the bump.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2Row {
    /// The design's label (`d = 20 mm`, `unconnected`), for texts and files.
    pub design: String,
    /// The design itself: compare designs by this ([`Design::same`]), never
    /// by the label. Not serialised (the JSON has the label and diameter).
    #[serde(skip)]
    pub design_value: Design,
    pub conductor_diameter_mm: Option<f64>,
    pub axles: Vec<Table2Axle>,
    /// Highest conductor Reynolds number of the run (None: unconnected).
    pub max_reynolds: Option<f64>,
    /// True if it exceeded 2300 with the laminar conductor law, which fails there.
    pub reynolds_above_laminar_limit: bool,
    /// Lowest absolute oil pressure P1 per unit, kPa.
    pub min_p1_abs_kpa: Vec<f64>,
    pub finished: bool,
    pub status: String,
    pub warnings: Vec<String>,
}

/// Table 2 as computed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table2 {
    pub bump_height_m: f64,
    pub bump_length_m: f64,
    pub speed_kmh: f64,
    pub rows: Vec<Table2Row>,
}

/// Peak tyre forces of one design over the bump of `settings`.
///
/// # Errors
/// Invalid bump or simulation settings, or [`StudyError::RunFailed`] if the
/// run stopped before its end time (its peaks would be those of a partial
/// history).
pub fn bump_peaks(
    model: &Model,
    design: &Design,
    settings: &BumpSettings,
) -> Result<Table2Row, StudyError> {
    let bump = SpeedBump::new(settings.height_m, settings.length_m)?;
    let (inputs, t_end) = bump_protocol_on_track(
        model,
        bump,
        settings.track,
        settings.speed,
        settings.lead_in_s,
        settings.settle_s,
    )?;
    let run = simulate(model, &inputs, t_end, &settings.sim, &mut |_| {})?;
    if let Some(time_s) = run.status.stopped_at() {
        return Err(StudyError::RunFailed {
            design: design.label(),
            run: "bump run".into(),
            time_s,
            status: run.status.to_string(),
        });
    }
    let paper = has_paper_layout(model)
        .then(|| design.paper_column())
        .flatten();
    let max_re = run
        .summary
        .max_reynolds
        .iter()
        .map(|r| r.0)
        .reduce(f64::max);
    Ok(Table2Row {
        design: design.label(),
        design_value: *design,
        conductor_diameter_mm: design.diameter_mm(),
        axles: model
            .axles
            .iter()
            .zip(&run.histories.tyre_force)
            .enumerate()
            .map(|(i, (a, history))| {
                let (f, t) = refined_peak(&run.histories.time, history);
                let paper_kn = paper.map(|c| PAPER_TABLE2_KN[i][c]);
                Table2Axle {
                    name: a.name.clone(),
                    peak_kn: f * 1e-3,
                    peak_time_s: t,
                    paper_kn,
                    difference_kn: paper_kn.map(|p| f * 1e-3 - p),
                }
            })
            .collect(),
        max_reynolds: max_re,
        reynolds_above_laminar_limit: max_re.is_some_and(|r| r > REYNOLDS_LIMIT)
            && model
                .conductors
                .iter()
                .any(|c| c.law.friction == hps_model::ConductorFriction::Laminar),
        min_p1_abs_kpa: run.summary.min_p1_abs.iter().map(|p| p.0 * 1e-3).collect(),
        finished: run.status.is_finished(),
        status: format!("{:?}", run.status),
        warnings: run.warnings(model, &settings.sim),
    })
}

/// The peak of a sampled history: the largest sample, refined by the
/// vertex of the parabola through it and its two neighbours (uniform
/// samples). The vertex is continuous in the history where the largest
/// sample is not (that jumps between samples as parameters change; the
/// vertex's slope changes only by O(Δt³) there), so a calibration can
/// differentiate it; for a peak of angular frequency
/// ω sampled every Δt it is off by O((ωΔt)⁴) instead of the raw sample's
/// O((ωΔt)²).
pub fn refined_peak(time: &[f64], f: &[f64]) -> (f64, f64) {
    let Some((k, &fk)) = f.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
        return (f64::NAN, f64::NAN);
    };
    if k == 0 || k + 1 >= f.len() {
        return (fk, time[k]);
    }
    let (y0, y1, y2) = (f[k - 1], fk, f[k + 1]);
    let curvature = y0 - 2.0 * y1 + y2;
    if curvature >= 0.0 {
        return (fk, time[k]);
    }
    // Vertex offset in samples, within ±1/2 since y1 is the largest.
    let p = 0.5 * (y0 - y2) / curvature;
    let dt = time[k + 1] - time[k];
    (y1 - 0.25 * (y0 - y2) * p, time[k] + p * dt)
}

/// Table 2 for `designs` of `base` (designs in parallel).
///
/// # Errors
/// An invalid design for this vehicle, or those of [`bump_peaks`].
pub fn table2(
    base: &Vehicle,
    designs: &[Design],
    settings: &BumpSettings,
) -> Result<Table2, StudyError> {
    let rows = designs
        .par_iter()
        .map(|d| bump_peaks(&Model::new(&d.apply(base)?)?, d, settings))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Table2 {
        bump_height_m: settings.height_m,
        bump_length_m: settings.length_m,
        speed_kmh: settings.speed.mps() * 3.6,
        rows,
    })
}

/// Settings of [`table3`]. Defaults in brackets.
#[derive(Clone, Debug)]
pub struct Table3Settings {
    /// ISO 8608 class [A] and band, cycles/m [0.01–0.5]: the paper's are unknown (MODEL §5).
    pub class: RoadClass,
    pub band: Band,
    /// Coherence of a full vehicle's two tracks [`None`: the vehicle's
    /// default, [`crate::default_coherence`]].
    pub coherence: Option<hps_road::Coherence>,
    /// Speeds, km/h [60, 70, 80, 90].
    pub speeds_kmh: Vec<f64>,
    /// Run the seeded nonlinear time-domain analysis too [true]; spectral only if false.
    pub time_domain: bool,
    /// Seed of the road, the same for every design and speed (paired
    /// comparison) [2016].
    pub seed: u64,
    /// Analysed length D, m [1000].
    pub length_m: f64,
    /// Nonlinear-run settings [hps-sim defaults].
    pub sim: SimSettings,
    /// Stochastic fixed point at each speed [defaults].
    pub stochastic: StochasticSettings,
    /// Quadrature of the spectral metrics [hps-metrics defaults].
    pub quad: QuadConfig,
}

impl Default for Table3Settings {
    fn default() -> Self {
        Table3Settings {
            class: RoadClass::A,
            band: Band::new(0.01, 0.5).expect("valid band"),
            coherence: None,
            speeds_kmh: PAPER_TABLE3_SPEEDS_KMH.to_vec(),
            time_domain: true,
            seed: 2016,
            length_m: 1000.0,
            sim: SimSettings::default(),
            stochastic: StochasticSettings::default(),
            quad: QuadConfig::default(),
        }
    }
}

/// One design at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table3Cell {
    /// The design's label (`d = 20 mm`, `unconnected`), for texts and files.
    pub design: String,
    /// The design itself: compare designs by this ([`Design::same`]), never
    /// by the label. Not serialised (the JSON has the label and diameter).
    #[serde(skip)]
    pub design_value: Design,
    pub conductor_diameter_mm: Option<f64>,
    pub speed_kmh: f64,
    /// The axle group whose DLSC is given (the vehicle's first group).
    pub group: String,
    /// Spectral DLSC under the stochastic linearisation at this road and speed, %.
    pub spectral_dlsc_percent: f64,
    /// Time-domain DLSC of the nonlinear model on the seeded road, % (None if
    /// not run; a run that stopped early is an error, not a cell).
    pub time_domain_dlsc_percent: Option<f64>,
    /// The paper's value, %.
    pub paper_dlsc_percent: Option<f64>,
    /// Spectral DLC per axle, %.
    pub spectral_dlc_percent: Vec<f64>,
    /// Time-domain DLC per axle, % (empty if not run).
    pub time_domain_dlc_percent: Vec<f64>,
    /// Fixed-point iterations and whether they converged.
    pub stochastic_iterations: usize,
    pub stochastic_converged: bool,
    /// Highest conductor Reynolds number of the nonlinear run.
    pub max_reynolds: Option<f64>,
    pub warnings: Vec<String>,
}

/// Table 3 as computed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table3 {
    pub road_class: String,
    pub band_cycles_per_m: [f64; 2],
    pub seed: u64,
    pub length_m: f64,
    /// Coherence of a full vehicle's two tracks (absent for a half vehicle).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coherence: Option<String>,
    /// Cells in design-major order: every speed of the first design, then the next.
    pub cells: Vec<Table3Cell>,
}

/// Tandem (first group) DLSC of one design at one speed: spectral under the
/// stochastic linearisation there, and optionally time domain (nonlinear).
///
/// # Errors
/// [`StudyError::NoGroup`], invalid settings, a failure of the analyses, or
/// [`StudyError::RunFailed`] if the time-domain run stopped before its end.
pub fn table3_cell(
    model: &Model,
    design: &Design,
    speed_kmh: f64,
    settings: &Table3Settings,
) -> Result<Table3Cell, StudyError> {
    let group = model
        .vehicle
        .groups
        .first()
        .ok_or_else(|| StudyError::NoGroup {
            vehicle: model.vehicle.name.clone(),
        })?;
    positive("speed_kmh", speed_kmh, "a positive speed in km/h")?;
    let road = RoadSpectrum::new(
        settings.class,
        settings.band,
        Speed::from_kmh(speed_kmh)?,
        settings
            .coherence
            .clone()
            .unwrap_or_else(|| crate::default_coherence(&model.vehicle)),
    );
    let spec = spectral_load_sharing(
        model,
        &road,
        &ValveChoice::StochasticAtRoad(settings.stochastic.clone()),
        &settings.quad,
    )?;
    let fp = spec.stochastic.as_ref().expect("stochastic at road");
    let mut cell = Table3Cell {
        design: design.label(),
        design_value: *design,
        conductor_diameter_mm: design.diameter_mm(),
        speed_kmh,
        group: group.name.clone(),
        spectral_dlsc_percent: spec.groups[0].dlsc_percent,
        time_domain_dlsc_percent: None,
        paper_dlsc_percent: has_paper_layout(model)
            .then(|| paper_table3(design, speed_kmh))
            .flatten(),
        spectral_dlc_percent: spec.axles.iter().map(|a| a.dlc_percent).collect(),
        time_domain_dlc_percent: Vec::new(),
        stochastic_iterations: fp.iterations,
        stochastic_converged: fp.converged,
        max_reynolds: None,
        warnings: Vec::new(),
    };
    if settings.time_domain {
        let protocol = RandomRoadProtocol {
            length_m: settings.length_m,
            ..RandomRoadProtocol::new(&road, settings.seed)
        };
        let td =
            time_domain_load_sharing(model, &protocol, &Dynamics::Nonlinear(settings.sim.clone()))?;
        if !td.finished {
            return Err(StudyError::RunFailed {
                design: design.label(),
                run: format!("time-domain run at {speed_kmh} km/h"),
                time_s: td.stopped_at_s.unwrap_or(f64::NAN),
                status: td.status,
            });
        }
        cell.time_domain_dlsc_percent = td.groups.first().map(|g| g.dlsc_percent);
        cell.time_domain_dlc_percent = td.axles.iter().map(|a| a.dlc_percent).collect();
        cell.max_reynolds = td.max_reynolds.iter().copied().reduce(f64::max);
        cell.warnings = td.warnings;
    }
    Ok(cell)
}

/// Table 3 for `designs` of `base` at `settings.speeds_kmh` (cells in parallel).
///
/// # Errors
/// Those of [`table3_cell`], or an invalid design for this vehicle.
pub fn table3(
    base: &Vehicle,
    designs: &[Design],
    settings: &Table3Settings,
) -> Result<Table3, StudyError> {
    let models = designs
        .iter()
        .map(|d| Ok(Model::new(&d.apply(base)?)?))
        .collect::<Result<Vec<_>, StudyError>>()?;
    let jobs: Vec<(usize, f64)> = (0..designs.len())
        .flat_map(|i| settings.speeds_kmh.iter().map(move |&v| (i, v)))
        .collect();
    let cells = jobs
        .par_iter()
        .map(|&(i, v)| table3_cell(&models[i], &designs[i], v, settings))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Table3 {
        road_class: settings.class.letter().to_string(),
        band_cycles_per_m: [settings.band.n_min(), settings.band.n_max()],
        seed: settings.seed,
        coherence: base.road_track_spacing_m().map(|_| {
            settings
                .coherence
                .clone()
                .unwrap_or_else(|| crate::default_coherence(base))
                .describe()
        }),
        length_m: settings.length_m,
        cells,
    })
}

/// True for a vehicle laid out as the paper's truck (three axles, whose
/// first group is the last two): only then are the paper's values beside
/// its results.
pub fn has_paper_layout(model: &Model) -> bool {
    let v = &model.vehicle;
    v.layout == hps_model::vehicle::Layout::Half
        && v.axles.len() == 3
        && v.groups.first().is_none_or(|g| {
            g.axles.len() == 2 && g.axles[0] == v.axles[1].name && g.axles[1] == v.axles[2].name
        })
}

/// The paper's Table 3 value for a design and speed, %.
pub fn paper_table3(design: &Design, speed_kmh: f64) -> Option<f64> {
    let c = design.paper_column()?;
    let s = PAPER_TABLE3_SPEEDS_KMH
        .iter()
        .position(|v| (v - speed_kmh).abs() < 1e-6)?;
    Some(PAPER_TABLE3_PERCENT[c][s])
}

#[cfg(test)]
mod tests {
    use super::refined_peak;

    /// A 10 Hz cosine peak sampled every 5 ms (ωΔt = 0.31), its phase
    /// swept across one sample interval: the parabolic vertex is within
    /// (ωΔt)⁴/30 of the true peak 1 and within Δt/10 of its time, where the
    /// largest sample misses by up to (ωΔt)²/8 = 1.2e-2 (Taylor series of
    /// cos: the vertex error's leading term is O((ωΔt)⁴)).
    #[test]
    fn the_parabolic_vertex_finds_a_peak_between_samples() {
        let (w, dt) = (2.0 * std::f64::consts::PI * 10.0, 0.005);
        let wdt = w * dt;
        let t: Vec<f64> = (0..20).map(|k| k as f64 * dt).collect();
        let (mut worst_raw, mut worst) = (0.0f64, 0.0f64);
        for j in 0..20 {
            let t0 = 0.04 + dt * j as f64 / 20.0;
            let f: Vec<f64> = t.iter().map(|&x| (w * (x - t0)).cos()).collect();
            let raw = f.iter().copied().fold(f64::MIN, f64::max);
            let (p, tp) = refined_peak(&t, &f);
            worst_raw = worst_raw.max(1.0 - raw);
            worst = worst.max((1.0 - p).abs());
            assert!((tp - t0).abs() < dt / 10.0, "{tp} vs {t0}");
        }
        assert!(worst < wdt.powi(4) / 30.0, "{worst}");
        assert!(worst_raw > 0.9 * wdt * wdt / 8.0, "{worst_raw}");
    }
}
