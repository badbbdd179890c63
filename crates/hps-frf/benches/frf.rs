//! Cost of the frequency response per frequency: the crate's method (reduce
//! once, then cheap per-frequency evaluation) against a naive dense complex
//! LU solve of (jωI − A) X = B at every frequency, in the same run.
//!
//! Measurements (criterion, 10 samples each):
//! - `setup/n…`: building the evaluator (eigendecomposition, condition
//!   estimate, dense checks) for a random stable system, 3 inputs, 3 outputs;
//! - `eval/n…/f…`: sweeping 1 000 or 10 000 frequencies with a built evaluator;
//! - `naive/n…`: the dense LU per frequency on a subsample (its cost per
//!   frequency does not depend on the grid), reported per frequency;
//! - `hessenberg/n…`: the Hessenberg fallback per frequency, on a subsample;
//! - `paper_truck/…`: the paper's truck (fixture, d = 20 mm, 11 states), full 3×3 matrix at 10 000
//!   frequencies, whole sweep (setup included) and naive.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use hps_frf::{sweep, FrequencyGrid, FrfEvaluator, FrfMethod, FrfOptions};

fn subsample(grid: &FrequencyGrid, count: usize) -> FrequencyGrid {
    let w = grid.omega();
    let step = w.len() / count;
    FrequencyGrid::from_rad_per_s((0..count).map(|k| w[k * step]).collect()).unwrap()
}

fn naive(model: &hps_lti::StateSpace, grid: &FrequencyGrid) {
    for &w in grid.omega() {
        black_box(common::dense_reference(model, w));
    }
}

fn random_systems(c: &mut Criterion) {
    for (n, naive_points, hess_points) in [(100, 200, 1000), (1000, 4, 40)] {
        let model = common::random_stable(n, 3, 3, 1);
        let grid_1k = FrequencyGrid::log_hz(1e-3, 10.0, 1_000).unwrap();
        let grid_10k = FrequencyGrid::log_hz(1e-3, 10.0, 10_000).unwrap();
        let mut g = c.benchmark_group(format!("random_n{n}"));
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_secs(2));

        g.bench_function(BenchmarkId::new("setup", n), |b| {
            b.iter(|| FrfEvaluator::for_grid(&model, &grid_1k, &FrfOptions::default()).unwrap())
        });
        let ev = FrfEvaluator::for_grid(&model, &grid_1k, &FrfOptions::default()).unwrap();
        assert_eq!(ev.method(), FrfMethod::Modal);
        for grid in [&grid_1k, &grid_10k] {
            g.throughput(Throughput::Elements(grid.len() as u64));
            g.bench_function(BenchmarkId::new("eval_modal", grid.len()), |b| {
                b.iter(|| ev.sweep(grid).unwrap())
            });
        }

        let hess_opts = FrfOptions {
            first_method: FrfMethod::Hessenberg,
            ..FrfOptions::default()
        };
        let hess = FrfEvaluator::for_grid(&model, &grid_1k, &hess_opts).unwrap();
        assert_eq!(hess.method(), FrfMethod::Hessenberg);
        let sub = subsample(&grid_10k, hess_points);
        g.throughput(Throughput::Elements(sub.len() as u64));
        g.bench_function(BenchmarkId::new("eval_hessenberg", sub.len()), |b| {
            b.iter(|| hess.sweep(&sub).unwrap())
        });

        let sub = subsample(&grid_10k, naive_points);
        g.throughput(Throughput::Elements(sub.len() as u64));
        g.bench_function(BenchmarkId::new("naive_dense_lu", sub.len()), |b| {
            b.iter(|| naive(&model, &sub))
        });
        g.finish();
    }
}

/// The paper's truck (fixture, d = 20 mm, 11 states), harmonic valve
/// linearisation at 0.05 m/s: the model the CLI sweeps.
fn paper_model() -> hps_lti::StateSpace {
    let v = hps_model::Vehicle::from_json_str(include_str!("../../../fixtures/saglam2016.json"))
        .unwrap();
    let m = hps_model::Model::new(&v).unwrap();
    let valve = hps_linear::ValveLinearisation::harmonic_stroke_velocity(&m, 0.05);
    hps_linear::linearise(&m, &valve, hps_linear::OutputSet::tyre_forces_only())
        .unwrap()
        .state_space
}

fn truck(c: &mut Criterion) {
    let model = paper_model();
    let grid = FrequencyGrid::log_hz(0.1, 30.0, 10_000).unwrap();
    let mut g = c.benchmark_group("paper_truck");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(grid.len() as u64));
    assert_eq!(sweep(&model, &grid).unwrap().method(), FrfMethod::Modal);
    g.bench_function("sweep_with_setup", |b| {
        b.iter(|| sweep(&model, &grid).unwrap())
    });
    let ev = FrfEvaluator::for_grid(&model, &grid, &FrfOptions::default()).unwrap();
    g.bench_function("eval_modal", |b| b.iter(|| ev.sweep(&grid).unwrap()));
    let hess_opts = FrfOptions {
        first_method: FrfMethod::Hessenberg,
        ..FrfOptions::default()
    };
    let hess = FrfEvaluator::for_grid(&model, &grid, &hess_opts).unwrap();
    g.bench_function("eval_hessenberg", |b| b.iter(|| hess.sweep(&grid).unwrap()));
    g.bench_function("naive_dense_lu", |b| b.iter(|| naive(&model, &grid)));
    g.finish();
}

criterion_group!(benches, truck, random_systems);
criterion_main!(benches);
