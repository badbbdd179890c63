//! Cost of the spectral Table 3: tandem DLSC for the paper's 4 designs × 4
//! speeds (60–90 km/h, class A, 0.01–0.5 cycles/m), one thread:
//! - `stochastic_per_case`: each case solves its own stochastic fixed point
//!   (about 15 iterations, each a linearisation, an FRF evaluator and a
//!   quadrature of the valve-flow variances), then the metrics;
//! - `fixed_valve`: the metrics alone, with the fixed points precomputed;
//! - `stochastic_per_case_rayon`: the first, cases in parallel.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use hps_metrics::QuadConfig;
use hps_model::{Model, Vehicle};
use hps_road::Speed;
use hps_study::{
    spectral_load_sharing, stochastic_linearisation, Design, RoadSpectrum, StochasticSettings,
    ValveChoice,
};
use rayon::prelude::*;

const FIXTURE: &str = include_str!("../../../fixtures/saglam2016.json");
const SPEEDS_KMH: [f64; 4] = [60.0, 70.0, 80.0, 90.0];

fn cases() -> Vec<(Model, RoadSpectrum)> {
    let base = Vehicle::from_json_str(FIXTURE).unwrap();
    let road = RoadSpectrum::reference(&base).unwrap();
    Design::paper()
        .iter()
        .flat_map(|d| {
            let m = Model::new(&d.apply(&base).unwrap()).unwrap();
            SPEEDS_KMH.map(|v| (m.clone(), road.at_speed(Speed::from_kmh(v).unwrap())))
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let cases = cases();
    let quad = QuadConfig::default();
    let stochastic = ValveChoice::StochasticAtRoad(StochasticSettings::default());
    let fixed: Vec<ValveChoice> = cases
        .iter()
        .map(|(m, r)| {
            ValveChoice::Fixed(
                stochastic_linearisation(m, r, &StochasticSettings::default())
                    .unwrap()
                    .valve,
            )
        })
        .collect();
    let mut g = c.benchmark_group("table3_spectral_16_cases");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("stochastic_per_case", |b| {
        b.iter(|| {
            for (m, r) in &cases {
                black_box(
                    spectral_load_sharing(m, r, &stochastic, &quad)
                        .unwrap()
                        .groups[0]
                        .dlsc_percent,
                );
            }
        })
    });
    g.bench_function("fixed_valve", |b| {
        b.iter(|| {
            for ((m, r), v) in cases.iter().zip(&fixed) {
                black_box(spectral_load_sharing(m, r, v, &quad).unwrap().groups[0].dlsc_percent);
            }
        })
    });
    g.bench_function("stochastic_per_case_rayon", |b| {
        b.iter(|| {
            cases.par_iter().for_each(|(m, r)| {
                black_box(
                    spectral_load_sharing(m, r, &stochastic, &quad)
                        .unwrap()
                        .groups[0]
                        .dlsc_percent,
                );
            })
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
