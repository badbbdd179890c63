//! Cost of the exact-impedance FRF (MODEL.md §3.5a): 10 000 frequencies of
//! the paper's truck at d = 20 mm, full 3×3 tyre-force matrix, one thread:
//! - `quasi_steady`: the paper's law (rational, 11 states);
//! - `fitted_states`: unsteady friction as the fitted rational model
//!   (4 weighting states more);
//! - `exact_ports`: unsteady friction with Womersley's exact Z(jω), the
//!   inertance form closed at one port per conductor (hps-study's
//!   `ExactModel`), a 1×1 solve and one impedance evaluation per frequency.
//!
//! Each case builds its evaluator once (outside the timing) and sweeps the
//! grid. The spec's target: `exact_ports` at most 3× the rational case.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use hps_frf::{FrequencyGrid, FrfEvaluator};
use hps_linear::{linearise, OutputSet, ValveLinearisation};
use hps_model::{ConductorDynamics, Model, Vehicle};
use hps_study::ExactModel;

const FIXTURE: &str = include_str!("../../../fixtures/saglam2016.json");

fn bench(c: &mut Criterion) {
    let base = Vehicle::from_json_str(FIXTURE).unwrap();
    let qs = Model::new(&base).unwrap();
    let unsteady =
        Model::new(&base.with_conductor_law(None, Some(ConductorDynamics::Unsteady))).unwrap();
    let valve = ValveLinearisation::harmonic_stroke_velocity(&qs, 0.05);
    let grid = FrequencyGrid::log_hz(0.1, 30.0, 10_000).unwrap();
    let out = OutputSet::tyre_forces_only();
    let lin_qs = linearise(&qs, &valve, out).unwrap();
    let lin_fit = linearise(&unsteady, &valve, out).unwrap();
    let ev_qs = FrfEvaluator::new(&lin_qs.state_space).unwrap();
    let ev_fit = FrfEvaluator::new(&lin_fit.state_space).unwrap();
    let ev_exact = ExactModel::new(&unsteady, &valve, out, None)
        .unwrap()
        .evaluator()
        .unwrap();
    let mut g = c.benchmark_group("frf_10000");
    g.sample_size(20).measurement_time(Duration::from_secs(3));
    g.bench_function("quasi_steady", |b| {
        b.iter(|| black_box(ev_qs.sweep(&grid).unwrap()))
    });
    g.bench_function("fitted_states", |b| {
        b.iter(|| black_box(ev_fit.sweep(&grid).unwrap()))
    });
    g.bench_function("exact_ports", |b| {
        b.iter(|| black_box(ev_exact.sweep(&grid).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
