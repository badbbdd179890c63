//! Reproducibility of random-road runs.

use hps_road::{AxleInputs, Band, RampIn, RandomRoad, RandomRoadSpec, RoadClass, Speed};
use hps_sim::{simulate, Histories, RunStatus, SimSettings};

use crate::common::model;

/// A 3 s run at 90 km/h over a 200 m class-A road of the given seed
/// (band 0.01–0.5 cycles/m, 1 s ramp-in).
fn run(seed: u64) -> Histories {
    let m = model(Some(0.02));
    let speed = Speed::from_kmh(90.0).unwrap();
    let spec = RandomRoadSpec {
        length: 200.0,
        ..RandomRoadSpec::new(RoadClass::A, Band::new(0.01, 0.5).unwrap(), seed)
    };
    let road =
        RampIn::over_duration(RandomRoad::synthesize(&spec).unwrap(), 0.0, 1.0, speed).unwrap();
    let inputs = AxleInputs::new(road, speed, m.axles.iter().map(|a| a.x).collect(), 0.0).unwrap();
    let r = simulate(&m, &inputs, 3.0, &SimSettings::default(), &mut |_| {}).unwrap();
    assert_eq!(r.status, RunStatus::Finished);
    r.histories
}

/// Every sampled channel, flattened, as bit patterns.
fn bits(h: &Histories) -> Vec<u64> {
    let mut out: Vec<u64> = h.time.iter().map(|v| v.to_bits()).collect();
    for chans in [
        &h.road_height,
        &h.tyre_force,
        &h.strut_force,
        &h.stroke,
        &h.p3_abs,
        &h.p1,
        &h.valve_flow,
        &h.conductor_flow,
        &h.reynolds,
        &h.state,
    ] {
        out.extend(chans.iter().flatten().map(|v| v.to_bits()));
    }
    out
}

/// Reference: the first run. The same seed must give bit-identical
/// histories (the road generator is seeded, the integrator deterministic);
/// another seed must not.
#[test]
fn the_same_seed_gives_bit_identical_histories() {
    let (a, b, c) = (run(7), run(7), run(8));
    assert_eq!(a.time.len(), 601);
    assert!(bits(&a) == bits(&b), "two runs with seed 7 differ");
    assert!(bits(&a) != bits(&c), "seeds 7 and 8 gave the same run");
    // The road is not trivially flat: the tyre forces move by kN.
    let f = &a.tyre_force[1];
    let range = f.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - f.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(range > 1e3, "tyre force range {range} N");
}
