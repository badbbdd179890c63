//! Sampling and streaming: every run that finishes delivers exactly the
//! samples its duration and rate give, the last one at `t_end`, and a
//! streaming sink sees the same numbers the collected histories hold.

use hps_road::Speed;
use hps_sim::{
    sample_count, simulate, simulate_into, Sample, SampleSink, SimError, SimSettings, SinkError,
};

use crate::common::{flat_road, model, paper_bump};

/// Reference: t_end = k / fs holds k + 1 samples at i / fs (closed form).
/// k·(1/fs) exceeds k/fs by an ulp for some k, which
/// once dropped the last sample of such runs (k = 1203 at 200 Hz).
#[test]
fn a_finished_run_has_every_sample_up_to_t_end() {
    let m = model(Some(0.015));
    let road = flat_road(&m);
    for (k, fs) in [
        (2401_usize, 200.0),
        (1203, 200.0),
        (997, 1000.0),
        (77, 30.0),
    ] {
        let t_end = k as f64 / fs;
        let s = SimSettings {
            sample_rate_hz: fs,
            ..SimSettings::default()
        };
        let r = simulate(&m, &road, t_end, &s, &mut |_| {}).unwrap();
        assert_eq!(sample_count(t_end, fs), k + 1);
        assert_eq!(r.histories.time.len(), k + 1, "k = {k}, fs = {fs}");
        assert!((r.histories.time.last().unwrap() - t_end).abs() <= 1e-12);
        // Uniform spacing to rounding.
        for (i, t) in r.histories.time.iter().enumerate() {
            assert!((t - i as f64 / fs).abs() <= 1e-12, "sample {i} at {t}");
        }
    }
}

/// Keeps the tyre forces only (a streaming consumer).
struct TyreForces(Vec<Vec<f64>>);

impl SampleSink for TyreForces {
    fn sample(&mut self, s: &Sample<'_>) -> Result<(), SinkError> {
        self.0.push(s.internals.tyre_force.clone());
        Ok(())
    }
}

/// Second method: the collected histories and a streaming sink of the same
/// run hold bit-identical tyre forces, and the report counts them.
#[test]
fn a_streaming_sink_sees_the_collected_numbers() {
    let m = model(Some(0.02));
    let s = SimSettings::default();
    let collected = paper_bump(&m, &s);
    let bump = hps_road::SpeedBump::new(0.1, 1.0).unwrap();
    let (road, t_end) =
        hps_sim::bump_protocol(&m, bump, Speed::from_kmh(5.0).unwrap(), 0.5, 4.0).unwrap();
    let mut sink = TyreForces(Vec::new());
    let report = simulate_into(&m, &road, t_end, &s, &mut sink, &mut |_| {}).unwrap();
    assert_eq!(report.samples, collected.histories.time.len());
    assert_eq!(sink.0.len(), report.samples);
    for (k, f) in sink.0.iter().enumerate() {
        for (a, v) in f.iter().enumerate() {
            assert_eq!(v.to_bits(), collected.histories.tyre_force[a][k].to_bits());
        }
    }
    assert_eq!(report.summary, collected.summary);
}

/// A sink that fails after `n` samples, like a full disk.
struct FailsAfter(usize);

impl SampleSink for FailsAfter {
    fn sample(&mut self, _: &Sample<'_>) -> Result<(), SinkError> {
        if self.0 == 0 {
            return Err("no space left on device".into());
        }
        self.0 -= 1;
        Ok(())
    }
}

/// A failing sink stops the run at once and is an error naming the time of
/// the first sample it refused (sample 100 at 200 Hz: t = 0.5 s).
#[test]
fn a_failing_sink_stops_the_run_with_an_error() {
    let m = model(Some(0.02));
    let road = flat_road(&m);
    let mut sink = FailsAfter(100);
    let e = simulate_into(
        &m,
        &road,
        10.0,
        &SimSettings::default(),
        &mut sink,
        &mut |_| {},
    )
    .unwrap_err();
    match e {
        SimError::Output { time, ref source } => {
            assert!((time - 0.5).abs() < 1e-12, "{time}");
            assert!(source.to_string().contains("no space"));
        }
        other => panic!("expected an output error, got {other}"),
    }
}
