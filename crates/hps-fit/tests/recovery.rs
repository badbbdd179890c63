//! Recovery: targets computed by hps from a vehicle with perturbed
//! parameters are fitted back to the perturbed values (MODEL.md §7's
//! check), without noise to 1e-4 relative, with noise of known size within
//! the reported 2σ; and a pair that enters only as a product is reported
//! as not determined.

use hps_fit::targets::{DesignSpec, ModeObservation, TargetSpec, ValveSpec};
use hps_fit::{Calibration, FitSettings, Target};
use hps_linear::{linearise, modes, OutputSet, ValveLinearisation};
use hps_model::{Model, Vehicle};
use hps_study::{table2, table3, BumpSettings, Design, ExactModel, Table3Settings};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

fn paper() -> Vehicle {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/saglam2016.json"
    ))
    .unwrap();
    Vehicle::from_json_str(&text).unwrap()
}

/// The paper's truck with four parameters of different kinds changed.
const FREE: [&str; 4] = [
    "units[*].valve.area_m2=1e-5,1.5e-4",
    "units[*].gas_volume_m3*=0.5,2",
    "axles[F].unsprung_mass_kg=300,450",
    "conductors[*].length_m=1.5,4",
];
const TRUTH: [f64; 4] = [7.8e-5, 0.85, 385.0, 3.1];

fn truth(base: &Vehicle) -> Vehicle {
    let mut root: serde_json::Value = serde_json::from_str(&base.to_json_string()).unwrap();
    let start = root.clone();
    for (spec, value) in FREE.iter().zip(TRUTH) {
        hps_fit::FreeParameter::resolve(spec, &start)
            .unwrap()
            .apply(&mut root, value);
    }
    Vehicle::from_json_str(&root.to_string()).unwrap()
}

fn modes_target(
    base: &Vehicle,
    list: &[(&str, f64, Option<f64>)],
    design: Option<DesignSpec>,
) -> Target {
    let spec = TargetSpec::Modes {
        file: None,
        modes: Some(
            list.iter()
                .map(|(l, f, z)| ModeObservation {
                    label: l.to_string(),
                    natural_frequency_hz: *f,
                    damping_ratio: *z,
                    sigma_hz: None,
                    sigma_damping: None,
                })
                .collect(),
        ),
        design,
        valve: ValveSpec::Tangent,
        sigma_hz: Some(0.01),
        sigma_damping: Some(0.005),
        weight: None,
    };
    Target::new("modes", &spec, &[], base).unwrap()
}

/// Every mode of `v` (tangent valve) with design `d`, as targets, noise added.
fn observed_modes(
    v: &Vehicle,
    d: Design,
    noise: Option<(&mut rand_chacha::ChaCha8Rng, f64, f64)>,
) -> Vec<(String, f64, Option<f64>)> {
    let m = Model::new(&d.apply(v).unwrap()).unwrap();
    let lin = linearise(
        &m,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
    )
    .unwrap();
    let mut out: Vec<(String, f64, Option<f64>)> = modes(&m, &lin)
        .unwrap()
        .iter()
        .filter(|md| md.damping_ratio < 0.999)
        .map(|md| (md.kind.label(), md.natural_hz, Some(md.damping_ratio)))
        .collect();
    if let Some((rng, sf, sz)) = noise {
        let (nf, nz) = (Normal::new(0.0, sf).unwrap(), Normal::new(0.0, sz).unwrap());
        for o in &mut out {
            o.1 += nf.sample(rng);
            o.2 = o.2.map(|z| z + nz.sample(rng));
        }
    }
    out
}

/// An FRF target in the CSV form `hps frf` writes (magnitude and phase of
/// G22, G23, G33 on a log grid), optionally with noise in dB and degrees.
fn frf_target(
    base: &Vehicle,
    v: &Vehicle,
    d: Design,
    noise: Option<(&mut rand_chacha::ChaCha8Rng, f64, f64)>,
) -> Target {
    let m = Model::new(&d.apply(v).unwrap()).unwrap();
    let exact = ExactModel::new(
        &m,
        &ValveLinearisation::Tangent,
        OutputSet::tyre_forces_only(),
        None,
    )
    .unwrap();
    let grid = hps_frf::FrequencyGrid::log_hz(0.5, 20.0, 25).unwrap();
    let r = exact
        .evaluator_for_grid(&grid)
        .unwrap()
        .sweep(&grid)
        .unwrap();
    let chans = [(1, 1, "G22"), (1, 2, "G23"), (2, 2, "G33")];
    let mut csv = String::from("freq_hz");
    for (_, _, g) in chans {
        csv += &format!(",{g}_mag_n_per_m,{g}_phase_deg");
    }
    csv.push('\n');
    let mut rng = noise;
    for (k, f) in r.freq_hz().iter().enumerate() {
        csv += &format!("{f:e}");
        for (i, j, _) in chans {
            let g = r.get(i, j)[k];
            let (mut db, mut ph) = (0.0, 0.0);
            if let Some((rng, sdb, sdeg)) = rng.as_mut() {
                db = Normal::new(0.0, *sdb).unwrap().sample(*rng);
                ph = Normal::new(0.0, *sdeg).unwrap().sample(*rng);
            }
            csv += &format!(
                ",{:e},{:e}",
                g.norm() * 10f64.powf(db / 20.0),
                g.arg().to_degrees() + ph
            );
        }
        csv.push('\n');
    }
    let spec = TargetSpec::Frf {
        file: "frf.csv".into(),
        design: Some(DesignSpec::DiameterMm(d.diameter_mm().unwrap_or(0.0))),
        valve: ValveSpec::Tangent,
        columns: None,
        sigma_db: Some(0.2),
        sigma_deg: Some(2.0),
        weight: None,
    };
    Target::new("frf", &spec, &[csv], base).unwrap()
}

/// Noise-free: bump peaks (Table 2 form), spectral DLSC (Table 3 form),
/// modes and an FRF of the perturbed truck, written by hps's own
/// functions, bring the fit from the start values back to the perturbed
/// ones within 1e-4 relative (the requirement).
#[test]
fn noise_free_targets_are_fitted_back_to_the_perturbed_values() {
    let base = paper();
    let t = truth(&base);
    let designs = [
        Design::ConductorDiameter(0.010),
        Design::ConductorDiameter(0.030),
        Design::Unconnected,
    ];
    let t2 = serde_json::to_value(table2(&t, &designs, &BumpSettings::default()).unwrap()).unwrap();
    let t3s = Table3Settings {
        speeds_kmh: vec![60.0, 90.0],
        time_domain: false,
        ..Table3Settings::default()
    };
    let t3 = serde_json::to_value(table3(&t, &designs[..2], &t3s).unwrap()).unwrap();
    let targets = vec![
        Target::new(
            "table2",
            &TargetSpec::from_table_json(&t2).unwrap(),
            &[],
            &base,
        )
        .unwrap(),
        Target::new(
            "table3",
            &TargetSpec::from_table_json(&t3).unwrap(),
            &[],
            &base,
        )
        .unwrap(),
        modes_target(
            &base,
            &observed_modes(&t, Design::ConductorDiameter(0.02), None)
                .iter()
                .map(|(l, f, z)| (l.as_str(), *f, *z))
                .collect::<Vec<_>>(),
            Some(DesignSpec::DiameterMm(20.0)),
        ),
        frf_target(&base, &t, Design::ConductorDiameter(0.02), None),
    ];
    let cal = Calibration::new(&base, &FREE.map(String::from), targets).unwrap();
    let fit = cal.fit(&FitSettings::default()).unwrap();
    assert!(fit.converged, "{:?}", fit.stop);
    for (p, truth) in fit.parameters.iter().zip(TRUTH) {
        let rel = (p.value - truth).abs() / truth;
        assert!(
            rel < 1e-4,
            "{}: fitted {} vs {truth} ({rel:e}); start {}",
            p.path,
            p.value,
            p.start
        );
        assert!(!p.undetermined, "{}", p.path);
    }
    assert!(fit.weak.is_empty(), "{:?}", fit.weak);
    // The start is far off: the fit did the work.
    assert!(
        fit.cost_start > 1e3 * fit.cost_fitted.max(1e-12),
        "{} {}",
        fit.cost_start,
        fit.cost_fitted
    );
    // The fitted file records where its values come from.
    assert!(fit.vehicle.provenance["units[].valve.area_m2"]
        .starts_with("fitted to table2, table3, modes, frf by hps fit"));
}

/// With Gaussian noise of the stated σ on modes and FRF (0.01 Hz, 0.005,
/// 0.2 dB, 2°), the true values lie within the reported 2σ of each
/// parameter in at least 9 of 10 seeds (for a nearly linear problem each
/// does with probability 0.954).
#[test]
fn with_noise_the_truth_lies_within_the_reported_two_sigma() {
    let base = paper();
    let t = truth(&base);
    let mut inside = [0usize; 4];
    for seed in 0..10u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let obs = observed_modes(
            &t,
            Design::ConductorDiameter(0.02),
            Some((&mut rng, 0.01, 0.005)),
        );
        let targets = vec![
            modes_target(
                &base,
                &obs.iter()
                    .map(|(l, f, z)| (l.as_str(), *f, *z))
                    .collect::<Vec<_>>(),
                Some(DesignSpec::DiameterMm(20.0)),
            ),
            frf_target(
                &base,
                &t,
                Design::ConductorDiameter(0.02),
                Some((&mut rng, 0.2, 2.0)),
            ),
        ];
        let cal = Calibration::new(&base, &FREE.map(String::from), targets).unwrap();
        let fit = cal.fit(&FitSettings::default()).unwrap();
        assert!(fit.converged, "seed {seed}: {:?}", fit.stop);
        for (k, (p, truth)) in fit.parameters.iter().zip(TRUTH).enumerate() {
            if (p.value - truth).abs() <= 2.0 * p.std_error {
                inside[k] += 1;
            }
        }
        // Residuals as large as the noise: reduced χ² near 1 (χ²/dof of
        // about 150 dof lies in 0.7–1.3 with probability > 0.99).
        assert!(
            (0.7..1.3).contains(&fit.reduced_chi2),
            "seed {seed}: {}",
            fit.reduced_chi2
        );
    }
    for (k, n) in inside.iter().enumerate() {
        assert!(*n >= 9, "{}: truth within 2σ in {n} of 10 seeds", FREE[k]);
    }
}

/// For the unconnected truck the valve's laminar series term is
/// `Re_c μ / (2 C_D² A_v d_h)` and μ enters nothing else, so `laminar_reynolds`
/// and `viscosity` enter only as their product: the fit must say the
/// targets fix the product and not each, instead of reporting a confident
/// value for both.
#[test]
fn a_pair_entering_as_a_product_is_reported_as_not_determined() {
    let base = paper();
    let obs = observed_modes(&base, Design::Unconnected, None);
    let target = modes_target(
        &base,
        &obs.iter()
            .map(|(l, f, z)| (l.as_str(), *f * 1.01, *z))
            .collect::<Vec<_>>(),
        Some(DesignSpec::Name("unconnected".into())),
    );
    let free = [
        "units[*].valve.laminar_reynolds=2,50".to_string(),
        "oil.viscosity_pa_s=0.01,0.2".to_string(),
        "units[*].gas_volume_m3*=0.5,2".to_string(),
    ];
    let cal = Calibration::new(&base, &free, vec![target]).unwrap();
    let fit = cal.fit(&FitSettings::default()).unwrap();
    assert_eq!(fit.weak.len(), 1, "{:?}", fit.singular_values);
    let w = &fit.weak[0];
    assert!(
        w.description.contains("only the product"),
        "{}",
        w.description
    );
    assert!(fit.parameters[0].undetermined && fit.parameters[1].undetermined);
    assert!(!fit.parameters[2].undetermined);
    // The singular value of the pair's direction is zero to rounding
    // against the largest (both columns are the same function of Re_c μ).
    assert!(
        w.singular_value < 1e-6 * fit.singular_values[0],
        "{:?}",
        fit.singular_values
    );
}

/// A measured tyre-force history over a measured road profile (the CSV
/// forms of `hps simulate road --profile-csv`): the nonlinear run of the
/// perturbed truck over a 30 m road of two 20 mm humps at 20 km/h, sampled
/// at 100 Hz, is fitted back to the four perturbed values to 1e-4
/// relative (noise-free).
#[test]
fn a_tyre_force_history_is_fitted_back() {
    let base = paper();
    let t = truth(&base);
    let mut road = String::from("distance_m,height_m\n");
    for k in 0..=300 {
        let x = k as f64 * 0.1;
        let hump = |c: f64| {
            if (x - c).abs() < 0.5 {
                0.01 * (1.0 + (2.0 * std::f64::consts::PI * (x - c)).cos())
            } else {
                0.0
            }
        };
        road += &format!("{x},{}\n", hump(8.0) + hump(17.0));
    }
    let m = Model::new(&t).unwrap();
    let speed = hps_road::Speed::from_kmh(20.0).unwrap();
    let profile = hps_road::MeasuredRoad::from_csv(&road).unwrap();
    let inputs =
        hps_road::AxleInputs::new(profile, speed, m.axles.iter().map(|a| a.x).collect(), 0.0)
            .unwrap();
    let settings = hps_sim::SimSettings {
        sample_rate_hz: 100.0,
        ..Default::default()
    };
    let run = hps_sim::simulate(&m, &inputs, 4.0, &settings, &mut |_| {}).unwrap();
    let h = &run.histories;
    let mut csv = String::from("time_s,F_t_F_n,F_t_M_n,F_t_R_n\n");
    for k in 0..h.time.len() {
        csv += &format!(
            "{},{},{},{}\n",
            h.time[k], h.tyre_force[0][k], h.tyre_force[1][k], h.tyre_force[2][k]
        );
    }
    let spec = TargetSpec::History {
        file: "forces.csv".into(),
        road: "road.csv".into(),
        speed_kmh: 20.0,
        design: None,
        axles: None,
        sigma_n: Some(100.0),
        weight: None,
    };
    let target = Target::new("history", &spec, &[csv, road], &base).unwrap();
    assert_eq!(target.entries.len(), 3 * h.time.len());
    let cal = Calibration::new(&base, &FREE.map(String::from), vec![target]).unwrap();
    let fit = cal.fit(&FitSettings::default()).unwrap();
    assert!(fit.converged, "{:?}", fit.stop);
    for (p, truth) in fit.parameters.iter().zip(TRUTH) {
        let rel = (p.value - truth).abs() / truth;
        assert!(rel < 1e-4, "{}: {} vs {truth} ({rel:e})", p.path, p.value);
    }
}
