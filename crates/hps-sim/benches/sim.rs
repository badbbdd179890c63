//! Speed of nonlinear runs of the paper's truck, as simulated seconds per
//! wall-clock second (the target is ≥ 1000× real time).
//!
//! Cases, each for d = 10 mm, d = 30 mm and unconnected:
//! - `bump/…`: the 5 km/h bump of MODEL.md §3.9 (H 0.1 m, L_b 1 m, 0.5 s
//!   lead-in, 4 s settling: 8.9 s simulated);
//! - `road/…`: ISO 8608 class A, 0.01–0.5 cycles/m, 90 km/h, D = 1000 m with
//!   a 3 s ramp-in and 3 s of settling (46 s simulated).
//!
//! Criterion's throughput is in elements = simulated milliseconds, so
//! "Kelem/s" reads directly as simulated seconds per second (× real time).
//! Before criterion runs, a table of the integrator's work per case is
//! printed to stderr (steps, rejections, right-hand-side evaluations, mean
//! step against max_step, wall time per evaluation), with the road runs
//! repeated at a 4× larger max_step and at rtol 1e-6 to show what sets their
//! cost.
//!
//! Findings (2-core machine shared with other builds, so ±20 %): the road
//! runs take ~21 000 steps for 46 s, a mean step of 2.2 ms, below the 5 ms
//! max_step: raising it to 20 ms changes the step count by < 0.1 %, so the
//! limit is not what makes them slow; the error control at rtol 1e-7 is
//! (wheel hop ≈ 10 Hz and road content up to n_max V = 12.5 Hz); rejections
//! are 6–7 % of the steps. The cubic-Hermite road table (nodes every 3 cm,
//! a jump in z'' at each) does not cost steps either: the same road evaluated
//! as the direct cosine sum took the same number of steps (8 701 vs 8 697 in
//! 20 s at d = 30 mm). At rtol 1e-6 the road runs need ~30 % fewer steps.
//! Each accepted step also costs one uncounted right-hand-side evaluation in
//! the recorder (its own workspace, at the step end), plus one per 200 Hz
//! sample.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use hps_model::{Model, Vehicle};
use hps_road::{
    AxleInputs, Band, RampIn, RandomRoad, RandomRoadSpec, RoadClass, RoadProfile, Speed, SpeedBump,
};
use hps_sim::{bump_protocol, simulate, RunStatus, SimResult, SimSettings};

fn models() -> Vec<(&'static str, Model)> {
    let v = Vehicle::from_json_str(include_str!("../../../fixtures/saglam2016.json")).unwrap();
    vec![
        (
            "d10",
            Model::new(&v.with_conductor_diameter(0.01).unwrap()).unwrap(),
        ),
        (
            "d30",
            Model::new(&v.with_conductor_diameter(0.03).unwrap()).unwrap(),
        ),
        ("unconnected", Model::new(&v.unconnected()).unwrap()),
        // MODEL.md §3.5a's full law: all-regime friction and unsteady
        // friction (4 weighting states, stepped exactly outside the ODE).
        ("d10_full_law", full_law(&v, 0.01)),
        ("d30_full_law", full_law(&v, 0.03)),
    ]
}

fn full_law(v: &Vehicle, d: f64) -> Model {
    let v = v.with_conductor_diameter(d).unwrap().with_conductor_law(
        Some(hps_model::ConductorFriction::AllRegime),
        Some(hps_model::ConductorDynamics::Unsteady),
    );
    Model::new(&v).unwrap()
}

fn bump(m: &Model) -> (AxleInputs<SpeedBump>, f64) {
    bump_protocol(
        m,
        SpeedBump::new(0.1, 1.0).unwrap(),
        Speed::from_kmh(5.0).unwrap(),
        0.5,
        4.0,
    )
    .unwrap()
}

fn road(m: &Model) -> (AxleInputs<RampIn<RandomRoad>>, f64) {
    let speed = Speed::from_kmh(90.0).unwrap();
    let spec = RandomRoadSpec::new(RoadClass::A, Band::new(0.01, 0.5).unwrap(), 1);
    let profile =
        RampIn::over_duration(RandomRoad::synthesize(&spec).unwrap(), 0.0, 3.0, speed).unwrap();
    let t_end = 3.0 + 3.0 + spec.length / speed.mps();
    (
        AxleInputs::new(profile, speed, m.axles.iter().map(|a| a.x).collect(), 0.0).unwrap(),
        t_end,
    )
}

fn run<R: RoadProfile>(
    m: &Model,
    inputs: &AxleInputs<R>,
    t_end: f64,
    s: &SimSettings,
) -> SimResult {
    let r = simulate(m, inputs, t_end, s, &mut |_| {}).unwrap();
    assert_eq!(r.status, RunStatus::Finished);
    r
}

/// Median wall time of `n` runs, s.
fn median_wall<R: RoadProfile>(
    m: &Model,
    inputs: &AxleInputs<R>,
    t_end: f64,
    s: &SimSettings,
    n: usize,
) -> f64 {
    let mut w: Vec<f64> = (0..n)
        .map(|_| {
            let t0 = Instant::now();
            black_box(run(m, inputs, t_end, s));
            t0.elapsed().as_secs_f64()
        })
        .collect();
    w.sort_by(f64::total_cmp);
    w[n / 2]
}

fn row<R: RoadProfile>(case: &str, m: &Model, inputs: &AxleInputs<R>, t_end: f64, s: &SimSettings) {
    let r = run(m, inputs, t_end, s);
    let wall = median_wall(m, inputs, t_end, s, 5);
    let st = &r.summary;
    eprintln!(
        "| {case:<32} | {:>5.1} | {:>7.0} | {:>6} | {:>4} | {:>6} | {:>5.2} | {:>5.2} | {:>5.2} |",
        t_end,
        t_end / wall,
        st.steps_accepted,
        st.steps_rejected,
        st.rhs_evaluations,
        1e3 * t_end / st.steps_accepted as f64,
        1e3 * s.max_step,
        1e6 * wall / st.rhs_evaluations as f64,
    );
}

fn work_table() {
    let s = SimSettings::default();
    eprintln!("| case                             | sim s | x real  | steps  | rej  | evals  | h ms  | hmax  | us/ev |");
    eprintln!("|----------------------------------|-------|---------|--------|------|--------|-------|-------|-------|");
    for (name, m) in models() {
        let (b, t) = bump(&m);
        row(&format!("bump/{name}"), &m, &b, t, &s);
        let (r, t) = road(&m);
        row(&format!("road/{name}"), &m, &r, t, &s);
        row(
            &format!("road/{name} max_step 20 ms"),
            &m,
            &r,
            t,
            &SimSettings {
                max_step: 2e-2,
                ..s.clone()
            },
        );
        row(
            &format!("road/{name} rtol 1e-6"),
            &m,
            &r,
            t,
            &SimSettings {
                rtol: 1e-6,
                ..s.clone()
            },
        );
    }
}

fn bench(c: &mut Criterion) {
    work_table();
    let s = SimSettings::default();
    for (name, m) in models() {
        let mut g = c.benchmark_group("bump");
        let (inputs, t_end) = bump(&m);
        g.throughput(Throughput::Elements((1e3 * t_end).round() as u64));
        g.bench_function(name, |b| b.iter(|| black_box(run(&m, &inputs, t_end, &s))));
        g.finish();
        let mut g = c.benchmark_group("road");
        let (inputs, t_end) = road(&m);
        g.throughput(Throughput::Elements((1e3 * t_end).round() as u64));
        g.bench_function(name, |b| b.iter(|| black_box(run(&m, &inputs, t_end, &s))));
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
