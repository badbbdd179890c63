//! The paper's speed-bump runs (MODEL.md §3.9, §4.2; Table 2): tolerance
//! convergence, the paper's findings, and the conductor Reynolds warning.

use hps_sim::{RunStatus, SimResult, SimSettings};

use crate::common::{model, paper_bump};

/// Peak tyre force per axle [F, M, R], N.
fn peaks(r: &SimResult) -> Vec<f64> {
    assert_eq!(r.status, RunStatus::Finished);
    r.summary.peak_tyre_force.iter().map(|p| p.0).collect()
}

/// Reference: the same run at half the tolerances (rtol and atol); a
/// converged integration changes by far less than the asked 0.1 %.
#[test]
fn halving_the_tolerance_changes_the_bump_peaks_by_less_than_0_1_percent() {
    let base = SimSettings::default();
    let half = SimSettings {
        rtol: 0.5 * base.rtol,
        atol: 0.5 * base.atol,
        ..base.clone()
    };
    for d in [Some(0.01), Some(0.02), Some(0.03), None] {
        let m = model(d);
        let (a, b) = (peaks(&paper_bump(&m, &base)), peaks(&paper_bump(&m, &half)));
        for (i, (pa, pb)) in a.iter().zip(&b).enumerate() {
            let change = (pa - pb).abs() / pb;
            // Measured: at most 4.3e-5 (unconnected, F); 1e-6–4e-5 elsewhere. The peaks
            // are maxima over samples and step ends, so they move with the step sequence.
            assert!(
                change < 1e-3,
                "d = {d:?}, axle {}: peak {pa} N vs {pb} N",
                m.axles[i].name
            );
        }
    }
}

/// Reference: the paper's Table 2 (maximum axle forces, kN, 5 km/h bump) and
/// MODEL.md §4.2, which asks for its shape, not its digits:
///
/// | axle | d = 10 mm    | d = 20 mm    | d = 30 mm    | unconnected  |
/// |------|--------------|--------------|--------------|--------------|
/// | F    | 46.7 (48.81) | 46.6 (49.17) | 46.7 (49.19) | 46.8 (48.77) |
/// | M    | 64.6 (62.27) | 56.7 (56.31) | 57.2 (55.91) | 81.4 (76.37) |
/// | R    | 68.0 (55.85) | 57.9 (56.35) | 57.4 (55.65) | 65.7 (63.36) |
///
/// paper (computed here, MODEL.md §5 start values, default settings).
/// Asserted: unconnected M > 1.1 R (paper 1.24, here 1.205); d = 20 and
/// 30 mm tandem peaks within 3 % (here 0.06 % and 0.5 %); the front peak
/// unaffected by d within 1 % (here 0.86 % spread over all four) and
/// 46.7 kN within 10 % (here +4.5 %). At d = 10 mm the paper's R > M is
/// not reproduced (M > R here); MODEL.md does not ask for it.
#[test]
fn bump_peaks_show_the_paper_s_findings() {
    let s = SimSettings::default();
    let kn = |d| {
        peaks(&paper_bump(&model(d), &s))
            .iter()
            .map(|p| p * 1e-3)
            .collect::<Vec<f64>>()
    };
    let (d10, d20, d30, unc) = (kn(Some(0.01)), kn(Some(0.02)), kn(Some(0.03)), kn(None));
    println!(
        "peaks kN [F, M, R]: d=10 {d10:.2?}, d=20 {d20:.2?}, d=30 {d30:.2?}, unconnected {unc:.2?}"
    );
    assert!(
        unc[1] > 1.1 * unc[2],
        "unconnected: M {} kN vs R {} kN",
        unc[1],
        unc[2]
    );
    for p in [&d20, &d30] {
        let spread = (p[1] - p[2]).abs() / p[1].max(p[2]);
        assert!(
            spread <= 0.03,
            "tandem peaks {} and {} kN differ by {spread}",
            p[1],
            p[2]
        );
    }
    let fronts = [d10[0], d20[0], d30[0], unc[0]];
    let (lo, hi) = fronts.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &f| {
        (lo.min(f), hi.max(f))
    });
    assert!((hi - lo) / lo <= 0.01, "front peaks {fronts:?} kN");
    for f in fronts {
        assert!(
            (f - 46.7).abs() / 46.7 <= 0.10,
            "front peak {f} kN vs the paper's 46.7 kN"
        );
    }
}

/// Reference: MODEL.md §3.5 says the 5 km/h bump drives the 10 mm
/// conductor above Re = 2300, and Re = 4ρ|q_c|/(π d μ) recomputed here
/// from the sampled conductor flow with the fixture's ρ = 870 kg/m³,
/// μ = 0.08 Pa s. The run's maximum (taken at samples and step ends) must be
/// at least the sampled one and within 1 % of it. At 30 mm the same bump
/// stays laminar (MODEL.md §3.5: only d = 10 mm on the bump), so no warning.
#[test]
fn reynolds_warning_is_raised_on_the_bump_at_10_mm_only() {
    let s = SimSettings::default();
    let m = model(Some(0.01));
    let r = paper_bump(&m, &s);
    let sampled = r.histories.conductor_flow[0]
        .iter()
        .map(|q| 4.0 * 870.0 * q.abs() / (std::f64::consts::PI * 0.01 * 0.08))
        .fold(0.0, f64::max);
    let (re, t) = r.summary.max_reynolds[0];
    // Measured: 2723 at t = 3.49 s (sampled 2722).
    println!("d = 10 mm: max Re {re:.0} at {t:.3} s, sampled {sampled:.0}");
    assert!(
        re > 2300.0 && re >= sampled && re <= 1.01 * sampled,
        "Re {re} vs sampled {sampled}"
    );
    let w = r.warnings(&m, &s);
    assert!(
        w.iter()
            .any(|w| w.contains("conductor MR") && w.contains("Reynolds") && w.contains("2300")),
        "{w:?}"
    );

    let m = model(Some(0.03));
    let r = paper_bump(&m, &s);
    // Measured: 1602.
    assert!(
        r.summary.max_reynolds[0].0 < 2300.0,
        "{:?}",
        r.summary.max_reynolds
    );
    assert!(!r.warnings(&m, &s).iter().any(|w| w.contains("Reynolds")));
}
