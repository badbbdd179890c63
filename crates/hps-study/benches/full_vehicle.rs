//! The full vehicle (MODEL.md §6) against the half vehicle, in one run:
//! - `frf_10000`: the tyre-force FRF matrix of every wheel input at 10 000
//!   frequencies (full 6×6, 22 states; half 3×3, 11 states), stochastic
//!   valves at the reference road, evaluator built outside the timing;
//! - `road_90kmh`: the nonlinear run of MODEL.md §3.9's random-road
//!   protocol at 90 km/h over 1000 m (46 s simulated, 200 Hz samples), the
//!   full vehicle on two tracks of isotropic coherence, with the DLSC of its
//!   groups (`time_domain_load_sharing`); real time over wall time is the
//!   figure BENCHMARKS.md quotes.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use hps_frf::FrequencyGrid;
use hps_linear::OutputSet;
use hps_model::{Model, Vehicle};
use hps_study::{
    reference_stochastic_linearisation, time_domain_load_sharing, Dynamics, ExactModel,
    RandomRoadProtocol, RoadSpectrum,
};

const HALF: &str = include_str!("../../../fixtures/saglam2016.json");
const FULL: &str = include_str!("../../../fixtures/saglam2016-full.json");

fn bench(c: &mut Criterion) {
    let grid = FrequencyGrid::log_hz(0.1, 30.0, 10_000).unwrap();
    let mut g = c.benchmark_group("full_vehicle");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for (name, text) in [("half", HALF), ("full", FULL)] {
        let m = Model::new(&Vehicle::from_json_str(text).unwrap()).unwrap();
        let st = reference_stochastic_linearisation(&m).unwrap();
        let ev =
            ExactModel::with_equivalent(&m, &st.equivalent, OutputSet::tyre_forces_only(), None)
                .unwrap()
                .evaluator()
                .unwrap();
        g.bench_function(format!("frf_10000/{name}"), |b| {
            b.iter(|| black_box(ev.sweep(&grid).unwrap()))
        });
        let road = RoadSpectrum::reference(&m.vehicle).unwrap();
        let protocol = RandomRoadProtocol::new(&road, 1);
        let sim = Dynamics::Nonlinear(hps_sim::SimSettings::default());
        g.bench_function(format!("road_90kmh/{name}"), |b| {
            b.iter(|| black_box(time_domain_load_sharing(&m, &protocol, &sim).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
