//! Cost of a 21-point Pareto front on a cheap synthetic bi-objective
//! problem (two quadratics in 2-D, cut by a linear constraint), by weighted
//! sums and by ε-constraints. The function costs nothing, so this measures
//! the solver itself: clarabel subproblems, finite differences, the loop
//! and the rayon fan-out (2 threads on the reference machine).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use hps_optim::{pareto_front, BiObjectiveProblem, Bounds, ParetoMethod, ScpSettings};

fn problem() -> BiObjectiveProblem<'static> {
    let bounds = Bounds::new(vec![-3.0, -3.0], vec![3.0, 3.0]).unwrap();
    BiObjectiveProblem::new(
        bounds,
        |x| x[0] * x[0] + x[1] * x[1],
        |x| (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2),
    )
    .subject_to(|x| x[1] - 1.0)
}

fn fronts(c: &mut Criterion) {
    let p = problem();
    let settings = ScpSettings::default();
    let mut group = c.benchmark_group("pareto21");
    group.sample_size(10);
    for (name, method) in [
        ("weighted_sum", ParetoMethod::WeightedSum),
        ("epsilon_constraint", ParetoMethod::EpsilonConstraint),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| black_box(pareto_front(&p, &[0.0, 0.0], 21, method, &settings).unwrap()))
        });
    }
    group.finish();
}

criterion_group!(benches, fronts);
criterion_main!(benches);
