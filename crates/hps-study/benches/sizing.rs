//! Cost of one full 21-point Pareto front of the conductor sizing with the
//! default settings (d in [5, 40] mm, mean DLSC over 60–90 km/h on class A,
//! bump imbalance, Re ≤ 2300 on the bump), rayon over the front's points.
//! Each design evaluation is one 5 km/h bump run plus, per speed, a
//! stochastic fixed point (about 16 linearisations, FRF evaluators and
//! quadratures) and the DLSC quadrature.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use hps_model::Vehicle;
use hps_study::{pareto, SizingSettings};

const FIXTURE: &str = include_str!("../../../fixtures/saglam2016.json");

fn bench(c: &mut Criterion) {
    let base = Vehicle::from_json_str(FIXTURE).unwrap();
    let settings = SizingSettings::default();
    let mut g = c.benchmark_group("sizing");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(30));
    g.bench_function("pareto_21_points_default", |b| {
        b.iter(|| {
            let f = pareto(&base, &settings, 21).unwrap();
            black_box((f.points.len(), f.evaluations))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
