//! Cost of the frequency response per frequency: the crate's method (reduce
//! once, then cheap per-frequency evaluation) against a naive dense complex
//! LU solve of (jωI − A) X = B at every frequency, in the same run.
//!
//! Measurements (criterion, 10 samples each):
//! - `setup/n…`: building the evaluator (eigendecomposition, condition
//!   estimate, backward-error checks) for a random stable system, 3 inputs,
//!   3 outputs; `eigen_only/n…`: faer's eigendecomposition of its A alone;
//! - `eval/n…/f…`: sweeping 1 000 or 10 000 frequencies with a built evaluator;
//! - `naive/n…`: the dense LU per frequency on a subsample (its cost per
//!   frequency does not depend on the grid), reported per frequency;
//! - `hessenberg/n…`: the Hessenberg fallback per frequency, on a subsample;
//! - `paper_truck/…`: the paper's truck (fixture, d = 20 mm, 11 states), full 3×3 matrix at 10 000
//!   frequencies, whole sweep (setup included) and naive;
//! - `paper_truck_port/…`: the same model and grid with one port closed
//!   ([`hps_frf::PortClosure`]): the model is augmented by one extra input
//!   (a copy of the `z_r_M` column of B, D and E) and one extra output (a copy
//!   of the `F_t_M` row of C, D and E), and closed by a cheap first-order
//!   δ(ω) (`closed_cheap_delta`) or by a δ(ω) built on a complex Bessel ratio
//!   J1/J0 of a Womersley argument α, by ⌈|α|⌉ + 16 terms (18 to 38 on this
//!   grid) of its continued fraction, accurate to about 1e-15
//!   (`closed_bessel_delta`; what an exact laminar line impedance costs).
//!   `plain` is the 3×3 rational sweep, `augmented_open` the 4×4 rational
//!   sweep without closing, `bessel_delta_only` the δ calls alone.

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use faer::{c64, Mat};
use hps_frf::{
    evaluate_at, sweep, FrequencyGrid, FrfEvaluator, FrfMethod, FrfOptions, Port, PortClosure,
};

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
        // What the setup costs beyond faer's eigendecomposition of A alone.
        g.bench_function(BenchmarkId::new("eigen_only", n), |b| {
            b.iter(|| model.a().eigen().unwrap())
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

/// `model` with one more input, a copy of input `input` (its columns of B,
/// D and E), and one more output, a copy of output `output` (its rows of C,
/// D and E): a port pair coupled to the vehicle like a conductor's.
fn with_port(model: &hps_lti::StateSpace, input: usize, output: usize) -> hps_lti::StateSpace {
    let (p, m) = (model.n_outputs(), model.n_inputs());
    let col = |x: &Mat<f64>| {
        Mat::from_fn(x.nrows(), m + 1, |i, j| {
            x[(i, if j == m { input } else { j })]
        })
    };
    let row = |x: &Mat<f64>| {
        Mat::from_fn(p + 1, x.ncols(), |i, j| {
            x[(if i == p { output } else { i }, j)]
        })
    };
    let mut inputs = model.inputs().to_vec();
    inputs.push(hps_lti::Signal::new("w_port", "m", "port input (copy)"));
    let mut outputs = model.outputs().to_vec();
    outputs.push(hps_lti::Signal::new("q_port", "N", "port output (copy)"));
    hps_lti::StateSpace::new(
        model.a().clone(),
        col(model.b()),
        row(model.c()),
        row(&col(model.d())),
        Some(row(&col(model.e()))),
        model.states().to_vec(),
        inputs,
        outputs,
    )
    .unwrap()
}

/// `J1(z) / J0(z)` by the backward recurrence `r_ν = z / (2ν − z r_{ν+1})`
/// from `r_{terms+1} = 0` (the continued fraction of the ratio; to about
/// 1e-15 relative with `terms ≥ ⌈|z|⌉ + 16` for `|z|` up to 22, checked
/// against 200 terms).
fn bessel_ratio(z: c64, terms: usize) -> c64 {
    let mut r = c64::new(0.0, 0.0);
    for nu in (1..=terms).rev() {
        r = z / (c64::new(2.0 * nu as f64, 0.0) - z * r);
    }
    r
}

/// The non-rational part of a laminar line impedance per unit
/// `R_0 = 8 μ l / (π r⁴)`, dimensionless: `Z / R_0 − (1 + jω τ (4/3) / 8)`
/// with `Z / R_0 = (jωτ / 8) / (1 − 2 J1(α) / (α J0(α)))`, `α = j^{3/2} √(ωτ)`,
/// `τ = r² / ν` (r = 10 mm, ν = 4e-5 m²/s, so τ = 2.5 s: Womersley numbers up
/// to 22 on the bench grid).
fn womersley_excess(omega: f64) -> c64 {
    let tau = 0.01_f64 * 0.01 / 4e-5;
    let wt = omega.abs() * tau;
    let alpha = c64::from_polar(wt.sqrt(), 0.75 * std::f64::consts::PI);
    let s = c64::new(0.0, omega * tau);
    let terms = alpha.norm().ceil() as usize + 16;
    let z = (s / 8.0) / (1.0 - 2.0 * bessel_ratio(alpha, terms) / alpha);
    z - (1.0 + s * (4.0 / 3.0) / 8.0)
}

fn truck_port(c: &mut Criterion) {
    let model = paper_model();
    let aug = with_port(&model, 1, 1);
    let grid = FrequencyGrid::log_hz(0.1, 30.0, 10_000).unwrap();
    let options = FrfOptions::default();
    // Scale both δ so that |G_qw δ| is about 0.5 at 1.5 Hz: a loop that
    // changes the response visibly but stays well conditioned.
    let w_ref = std::f64::consts::TAU * 1.5;
    let g_qw = evaluate_at(&aug, w_ref).unwrap()[(3, 3)].norm();
    let cheap_gain = 0.5 / g_qw;
    let cheap = PortClosure::new(vec![Port::new(3, 3, move |w| {
        c64::new(cheap_gain * 20.0, 0.0) / c64::new(20.0, w)
    })])
    .unwrap();
    let bessel_gain = 0.5 / (g_qw * womersley_excess(w_ref).norm());
    let bessel = PortClosure::new(vec![Port::new(3, 3, move |w| {
        bessel_gain * womersley_excess(w)
    })])
    .unwrap();

    let plain = FrfEvaluator::for_grid(&model, &grid, &options).unwrap();
    let open = FrfEvaluator::for_grid(&aug, &grid, &options).unwrap();
    let closed_cheap = FrfEvaluator::for_grid_with_ports(&aug, &cheap, &grid, &options).unwrap();
    let closed_bessel = FrfEvaluator::for_grid_with_ports(&aug, &bessel, &grid, &options).unwrap();
    for ev in [&plain, &open, &closed_cheap, &closed_bessel] {
        assert_eq!(ev.method(), FrfMethod::Modal);
    }
    assert_eq!(closed_bessel.outputs(), plain.outputs());
    assert_eq!(closed_bessel.inputs(), plain.inputs());

    let mut g = c.benchmark_group("paper_truck_port");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(grid.len() as u64));
    g.bench_function("plain", |b| b.iter(|| plain.sweep(&grid).unwrap()));
    g.bench_function("augmented_open", |b| b.iter(|| open.sweep(&grid).unwrap()));
    g.bench_function("closed_cheap_delta", |b| {
        b.iter(|| closed_cheap.sweep(&grid).unwrap())
    });
    g.bench_function("closed_bessel_delta", |b| {
        b.iter(|| closed_bessel.sweep(&grid).unwrap())
    });
    g.bench_function("bessel_delta_only", |b| {
        b.iter(|| {
            for &w in grid.omega() {
                black_box(womersley_excess(black_box(w)));
            }
        })
    });
    g.bench_function("plain_with_setup", |b| {
        b.iter(|| sweep(&model, &grid).unwrap())
    });
    g.bench_function("closed_bessel_with_setup", |b| {
        b.iter(|| {
            FrfEvaluator::for_grid_with_ports(&aug, &bessel, &grid, &options)
                .unwrap()
                .sweep(&grid)
                .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, truck, truck_port, random_systems);
criterion_main!(benches);
