//! A flat road leaves the static equilibrium where it is.

use hps_road::{AxleInputs, Flat, Speed};
use hps_sim::{simulate, RunStatus, SimSettings};

use crate::common::model;

/// Reference: x = 0 is the static equilibrium by construction (MODEL.md
/// §3.7), so on a flat road every displacement must stay at zero up to
/// rounding. Tolerance 1e-9 m over 10 s (the brief); pitch is converted to
/// metres at the longest lever arm, conductor volumes by the piston area.
#[test]
fn flat_road_keeps_the_equilibrium_for_10_s() {
    for d in [Some(0.02), None] {
        let m = model(d);
        let road = AxleInputs::new(
            Flat,
            Speed::from_kmh(90.0).unwrap(),
            m.axles.iter().map(|a| a.x).collect(),
            0.0,
        )
        .unwrap();
        let r = simulate(&m, &road, 10.0, &SimSettings::default(), &mut |_| {}).unwrap();
        assert_eq!(r.status, RunStatus::Finished);
        assert_eq!(*r.histories.time.last().unwrap(), 10.0);
        let lay = &m.layout;
        let lever = m.axles.iter().map(|a| a.lever.abs()).fold(0.0, f64::max);
        let area = m.units[0].area;
        let mut drift: f64 = 0.0;
        for x in &r.histories.state {
            drift = drift.max(x[0].abs()).max(lever * x[1].abs());
            for a in 0..m.axles.len() {
                drift = drift.max(x[lay.z_u(a)].abs());
            }
            for c in 0..m.conductors.len() {
                drift = drift.max(x[lay.volume(c)].abs() / area);
            }
        }
        // Measured: 5e-17 m (connected and unconnected).
        assert!(drift <= 1e-9, "d = {d:?}: drift {drift:e} m");
        assert!(r.events.is_empty(), "{:?}", r.events);
    }
}
