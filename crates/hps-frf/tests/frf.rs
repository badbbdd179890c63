//! Frequency-response tests at the crate's public boundary, each against an
//! independent reference (closed form, dense complex LU solve or limit case)
//! with an explicit tolerance.

mod common;

use std::f64::consts::TAU;

use common::*;
use faer::{c64, Mat};
use hps_frf::*;

/// The response at grid point `k` as a p × m matrix.
fn at(r: &FrequencyResponse, k: usize) -> Mat<c64> {
    Mat::from_fn(r.outputs().len(), r.inputs().len(), |o, i| r.get(o, i)[k])
}

/// Checks every grid point of a sweep against the dense solve.
fn check_against_dense(model: &hps_lti::StateSpace, r: &FrequencyResponse, tol: f64) {
    for (k, &w) in r.omega().iter().enumerate() {
        let err = rel_err(&at(r, k), &dense_reference(model, w));
        assert!(
            err <= tol,
            "relative error {err:e} at ω = {w} rad/s ({} method)",
            r.method()
        );
    }
}

#[test]
fn modal_path_matches_dense_solve_for_random_100_state_system() {
    // Reference: faer's dense complex LU of (jωI − A) X = B at every point, 1e-10.
    let model = random_stable(100, 3, 3, 7);
    let grid = FrequencyGrid::log_hz(1e-3, 10.0, 150).unwrap();
    let r = sweep(&model, &grid).unwrap();
    assert_eq!(r.method(), FrfMethod::Modal, "{:?}", r.verification());
    check_against_dense(&model, &r, 1e-10);
}

#[test]
fn modal_path_matches_dense_solve_for_lightly_damped_chain() {
    // Reference: dense complex LU at every point of an auto grid that puts
    // points right on the ζ ≈ 0.02 resonances, 1e-10.
    let model = mass_chain(5, 0.02);
    let grid = FrequencyGrid::auto(&model, 0.1, 30.0, 200).unwrap();
    let r = sweep(&model, &grid).unwrap();
    assert_eq!(r.method(), FrfMethod::Modal, "{:?}", r.verification());
    check_against_dense(&model, &r, 1e-10);
}

#[test]
fn the_evaluators_own_auto_grid_is_the_auto_grid() {
    // Second method: FrequencyGrid::auto (A's eigenvalues alone) and then
    // FrfEvaluator::for_grid give the grid and the response that
    // for_auto_grid gives from its one eigendecomposition, bit for bit;
    // the response also agrees with the dense solve (1e-10).
    let model = mass_chain(5, 0.02);
    let grid = FrequencyGrid::auto(&model, 0.1, 30.0, 200).unwrap();
    let options = FrfOptions::default();
    let (ev, own) = FrfEvaluator::for_auto_grid(&model, 0.1, 30.0, 200, &options).unwrap();
    assert_eq!(own.omega(), grid.omega());
    let (a, b) = (
        ev.sweep(&own).unwrap(),
        FrfEvaluator::for_grid(&model, &grid, &options)
            .unwrap()
            .sweep(&grid)
            .unwrap(),
    );
    for o in 0..a.outputs().len() {
        for i in 0..a.inputs().len() {
            assert_eq!(a.get(o, i), b.get(o, i));
        }
    }
    check_against_dense(&model, &a, 1e-10);
    // A bad grid request is an error before any O(n³) work.
    assert!(FrfEvaluator::for_auto_grid(&model, 10.0, 1.0, 200, &options).is_err());
}

#[test]
fn hessenberg_method_matches_dense_solve() {
    // Reference: dense complex LU at every point, 1e-10, with the Hessenberg
    // method asked for first (a system where both methods are accurate).
    let model = random_stable(40, 2, 3, 11);
    let grid = FrequencyGrid::log_hz(1e-2, 5.0, 60).unwrap();
    let options = FrfOptions {
        first_method: FrfMethod::Hessenberg,
        ..FrfOptions::default()
    };
    let r = sweep_with(&model, &grid, &options).unwrap();
    assert_eq!(r.method(), FrfMethod::Hessenberg);
    check_against_dense(&model, &r, 1e-10);
}

/// Grid of the ten-resonator test: log grid refined at the poles.
fn resonator_case() -> (hps_lti::StateSpace, FrequencyGrid, usize, f64, f64) {
    let (count, omega0, zeta) = (10, 10.0, 0.1);
    let model = resonator_series(count, omega0, zeta);
    let grid = FrequencyGrid::log_hz(0.1, 10.0, 300).unwrap();
    (model, grid, count, omega0, zeta)
}

#[test]
fn nearly_defective_series_takes_the_fallback_and_stays_accurate() {
    // Ten identical resonators in series: A has Jordan blocks of size 10, so
    // its eigenvector matrix is numerically singular. Reference: the dense
    // complex LU at the peak (1e-8) and the closed form
    // (ω0² / (ω0² − ω² + 2jζω0ω))^10 wherever |G| ≥ 1e-3 (1e-8; far above
    // resonance |G| falls to 1e-16 and only norm-wise accuracy, relative to
    // the much larger intermediate states, can be asked of an orthogonal
    // reduction).
    let (model, grid, count, omega0, zeta) = resonator_case();
    let r = sweep(&model, &grid).unwrap();
    assert_eq!(r.method(), FrfMethod::Hessenberg, "{:?}", r.verification());
    assert!(matches!(
        r.verification().rejected[..],
        [(FrfMethod::Modal, _)]
    ));
    let mag = r.magnitude(0, 0);
    let peak = (0..mag.len())
        .max_by(|&a, &b| mag[a].total_cmp(&mag[b]))
        .unwrap();
    let w = r.omega()[peak];
    assert!((w - omega0).abs() < 0.05 * omega0, "peak at {w} rad/s");
    let err = rel_err(&at(&r, peak), &dense_reference(&model, w));
    assert!(err <= 1e-8, "relative error {err:e} at the peak");
    for (k, &w) in r.omega().iter().enumerate() {
        let exact = resonator_series_response(count, omega0, zeta, w);
        let err = (r.get(0, 0)[k] - exact).norm() / exact.norm();
        assert!(
            exact.norm() < 1e-3 || err <= 1e-8,
            "relative error {err:e} at ω = {w} rad/s"
        );
    }
}

#[test]
fn verification_catches_a_bad_modal_result_the_condition_test_let_through() {
    // With the condition gate switched off, the check against the dense LU
    // (reference) must still refuse the modal sum of the defective series.
    let (model, grid, ..) = resonator_case();
    let options = FrfOptions {
        modal_condition_limit: f64::INFINITY,
        ..FrfOptions::default()
    };
    let r = sweep_with(&model, &grid, &options).unwrap();
    assert_ne!(r.method(), FrfMethod::Modal);
    assert!(r
        .verification()
        .rejected
        .iter()
        .any(|(m, _)| *m == FrfMethod::Modal));
    // The modal states were refused at a check (the defective eigenbasis
    // gives states far from any nearby model's), and the method taken
    // instead is backward stable: its backward error is within 1e-10, and
    // its response agrees with C X of its own states to that tolerance.
    let v = r.verification();
    assert!(v
        .rejected
        .iter()
        .any(|(m, why)| *m == FrfMethod::Modal
            && matches!(why, hps_frf::Rejection::Inaccurate { .. })));
    assert!(
        v.max_backward_error <= 1e-10 && v.max_output_discrepancy <= 1e-10,
        "{v:?}"
    );
}

#[test]
fn low_frequency_limit_equals_static_gain_for_the_chain() {
    // Reference (closed form): statically every mass follows the base, so
    // −C A⁻¹ B + D = [1, 1, 1, 1, 1, 0]ᵀ (positions in m/m, base spring force
    // in N/m), to 1e-12 relative to the spring rate k = 1e5 N/m; and
    // G(jω) → that limit as ω → 0: at 1e-9 rad/s the O(ω) term is below
    // 1e-6 (relative to 1 m/m and to k).
    let model = mass_chain(5, 0.02);
    let dc = dc_gain(&model).unwrap();
    let want = [1.0, 1.0, 1.0, 1.0, 1.0, 0.0];
    for (i, want) in want.iter().enumerate() {
        assert!(
            (dc[(i, 0)] - want).abs() <= 1e-12 * 1e5,
            "dc gain {} at output {i}",
            dc[(i, 0)]
        );
    }
    let ev = FrfEvaluator::new(&model).unwrap();
    let mut g = Mat::zeros(6, 1);
    ev.eval(1e-9, &mut g).unwrap();
    for (i, want) in want.iter().enumerate() {
        let scale = if i < 5 { 1.0 } else { 1e5 };
        assert!(
            (g[(i, 0)] - c64::new(*want, 0.0)).norm() <= 1e-6 * scale,
            "G(1e-9 j) = {} at output {i}",
            g[(i, 0)]
        );
    }
}

/// `ẋ = A x + [0, 1]ᵀ u`, `y = x₁`: a second-order system in (x, v) driven
/// on its velocity and observed by its position.
fn position_from_force(a: Mat<f64>) -> hps_lti::StateSpace {
    let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let s = |n: &str| hps_lti::Signal::new(n, "m", n);
    hps_lti::StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(1, 1),
        None,
        vec![s("x"), s("v")],
        vec![s("u")],
        vec![s("y")],
    )
    .unwrap()
}

#[test]
fn dc_gain_rejects_a_singular_a() {
    // Reference: a free mass (ẍ = u) has A = [[0, 1], [0, 0]], exactly singular.
    let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
    let model = position_from_force(a);
    let err = dc_gain(&model).unwrap_err();
    assert!(matches!(err, FrfError::SingularA { .. }), "{err}");
    // The closed form at ω = 2 rad/s is 1 / (jω)² = −1/4.
    let g = evaluate_at(&model, 2.0).unwrap();
    assert!((g[(0, 0)] - c64::new(-0.25, 0.0)).norm() <= 1e-15);
}

#[test]
fn a_check_frequency_on_an_undamped_pole_is_left_out_not_failed() {
    // Reference (closed form): the undamped oscillator ẍ = −4x + u has poles
    // ±2j, so jωI − A is exactly singular at ω = 2 rad/s, the middle of the
    // grid [1, 2, 4]: no method has a response there to check. The modal
    // method is kept (checked at 1 and 4 rad/s, where G = 1 / (4 − ω²) to
    // 1e-14), and the sweep then fails at the pole, naming it.
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 1) => 1.0,
        (1, 0) => -4.0,
        _ => 0.0,
    });
    let model = position_from_force(a);
    let grid = FrequencyGrid::from_rad_per_s(vec![1.0, 2.0, 4.0]).unwrap();
    let ev = FrfEvaluator::for_grid(&model, &grid, &FrfOptions::default()).unwrap();
    assert_eq!(ev.method(), FrfMethod::Modal, "{:?}", ev.verification());
    assert_eq!(ev.verification().checked_omega, vec![1.0, 4.0]);
    let mut g = Mat::zeros(1, 1);
    for w in [1.0, 4.0] {
        ev.eval(w, &mut g).unwrap();
        let want = 1.0 / (4.0 - w * w);
        assert!((g[(0, 0)] - c64::new(want, 0.0)).norm() <= 1e-14 * want.abs());
    }
    assert!(matches!(ev.sweep(&grid), Err(FrfError::SingularAt { .. })));
}

#[test]
fn single_dof_matches_closed_form_including_derivative_feedthrough() {
    // Reference (closed form): x/u = k / (k − mω² + jcω) to 1e-12 relative,
    // and F/u = (1 − x/u)(k + jωc_t) to 1e-12 relative to |F/u| + k (below
    // resonance F = k(u − x) cancels, so only accuracy relative to the terms
    // D = k and C X ≈ −k can be asked); above resonance F/u grows like jωc_t
    // (the E term).
    let (m, k, c, ct) = (500.0, 2.0e5, 1.0e3, 2.0e3);
    let model = sdof(m, k, c, ct);
    let grid = FrequencyGrid::log_hz(0.01, 1000.0, 200).unwrap();
    let r = sweep(&model, &grid).unwrap();
    let ev = FrfEvaluator::new(&model).unwrap();
    let mut g = Mat::zeros(2, 1);
    for (idx, &w) in r.omega().iter().enumerate() {
        let (x, f) = sdof_response(m, k, c, ct, w);
        assert!(
            (r.get(0, 0)[idx] - x).norm() <= 1e-12 * x.norm(),
            "x/u at {w}"
        );
        assert!(
            (r.get(1, 0)[idx] - f).norm() <= 1e-12 * (f.norm() + k),
            "F/u at {w}"
        );
        ev.eval(w, &mut g).unwrap();
        assert!(
            (g[(1, 0)] - f).norm() <= 1e-12 * (f.norm() + k),
            "evaluator F/u at {w}"
        );
    }
    let w_top = *r.omega().last().unwrap();
    let slope = r.magnitude(1, 0).last().unwrap() / w_top;
    assert!(
        (slope - ct).abs() <= 0.01 * ct,
        "|F/u| / ω = {slope} N s/m at {w_top} rad/s"
    );
    assert_eq!(r.unit(1, 0), "N/m");
}

#[test]
fn unwrapped_phase_follows_the_continuous_phase_through_wrapping_resonances() {
    // Reference (closed form): the ten-resonator series has the continuous
    // phase −10 atan2(2ζω0ω, ω0² − ω²), falling from 0° to about −1800°; the
    // unwrapped phase must never jump by 180° or more, and equal it to 1e-6°
    // where |G| ≥ 1e-3 and to 1° (same branch) where |G| is down to 1e-16.
    let (model, grid, count, omega0, zeta) = resonator_case();
    let r = sweep(&model, &grid).unwrap();
    let phase = r.phase_unwrapped_deg(0, 0);
    for pair in phase.windows(2) {
        assert!(
            (pair[1] - pair[0]).abs() < 180.0,
            "jump {} → {}",
            pair[0],
            pair[1]
        );
    }
    for ((p, &w), mag) in phase.iter().zip(r.omega()).zip(r.magnitude(0, 0)) {
        let exact = -(count as f64)
            * (2.0 * zeta * omega0 * w)
                .atan2(omega0 * omega0 - w * w)
                .to_degrees();
        let tol = if mag >= 1e-3 { 1e-6 } else { 1.0 };
        assert!(
            (p - exact).abs() <= tol,
            "phase {p}° vs {exact}° at {w} rad/s"
        );
    }
    assert!(*phase.last().unwrap() < -1700.0);
}

#[test]
fn auto_grid_samples_single_dof_peak_within_one_percent() {
    // Reference (closed form): the peak of k / (k − mω² + jcω) is
    // 1 / (2ζ √(1 − ζ²)) at ω_n √(1 − 2ζ²); ω_d = ω_n √(1 − ζ²).
    let (m, k) = (1.0_f64, 1.0e4_f64);
    let wn: f64 = (k / m).sqrt();
    let zeta: f64 = 0.005;
    let model = sdof(m, k, 2.0 * zeta * wn * m, 0.0);
    let grid = FrequencyGrid::auto(&model, 0.1, 100.0, 30).unwrap();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let nearest = grid.omega()[grid.nearest_index(wd)];
    assert!((nearest - wd).abs() <= 0.01 * wd);
    let r = sweep(&model, &grid).unwrap();
    let sampled = r.magnitude(0, 0).into_iter().fold(0.0, f64::max);
    let exact = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
    assert!(
        (sampled - exact).abs() <= 0.01 * exact,
        "sampled peak {sampled}, exact {exact}"
    );
    // The same number of plain log points misses it badly (why refinement exists).
    let plain = sweep(
        &model,
        &FrequencyGrid::log_hz(0.1, 100.0, grid.len()).unwrap(),
    )
    .unwrap();
    assert!(plain.magnitude(0, 0).into_iter().fold(0.0, f64::max) < 0.9 * exact);
}

#[test]
fn auto_grid_samples_every_chain_resonance_within_one_percent() {
    // Reference: the damped frequencies |Im λ| of the chain's eigenvalues, and
    // each local peak of |x_5/u| found by a brute-force dense evaluation on
    // 4001 points over ±3ζω_n around it; the auto grid must have a point within
    // 1 % of each ω_d and sample each peak within 1 %.
    let model = mass_chain(5, 0.02);
    let grid = FrequencyGrid::auto(&model, 0.5, 20.0, 50).unwrap();
    let r = sweep(&model, &grid).unwrap();
    let mag = r.magnitude(4, 0);
    let poles = model.a().eigenvalues().unwrap();
    let mut modes = 0;
    for p in poles.iter().filter(|p| p.im > 0.0) {
        let (wd, wn) = (p.im, p.norm());
        let zeta = -p.re / wn;
        let nearest = grid.omega()[grid.nearest_index(wd)];
        assert!(
            (nearest - wd).abs() <= 0.01 * wd,
            "no point near {wd} rad/s"
        );
        let (lo, hi) = (wd - 3.0 * zeta * wn, wd + 3.0 * zeta * wn);
        let true_peak = (0..=4000)
            .map(|s| lo + (hi - lo) * s as f64 / 4000.0)
            .map(|w| evaluate_at(&model, w).unwrap()[(4, 0)].norm())
            .fold(0.0, f64::max);
        let sampled = r
            .omega()
            .iter()
            .zip(&mag)
            .filter(|(w, _)| **w >= lo && **w <= hi)
            .map(|(_, m)| *m)
            .fold(0.0, f64::max);
        assert!(
            (sampled - true_peak).abs() <= 0.01 * true_peak,
            "peak near {wd}: sampled {sampled}, true {true_peak}"
        );
        modes += 1;
    }
    assert_eq!(modes, 5);
}

#[test]
fn grid_constructors_reject_bad_input_naming_the_value() {
    // Reference: each input violates exactly one documented precondition.
    assert_eq!(
        FrequencyGrid::from_rad_per_s(vec![]).unwrap_err(),
        GridError::Empty
    );
    let e = FrequencyGrid::from_rad_per_s(vec![1.0, 3.0, 2.0]).unwrap_err();
    assert_eq!(
        e,
        GridError::NotIncreasing {
            index: 2,
            previous: 3.0,
            value: 2.0,
            unit: "rad/s"
        }
    );
    assert!(e.to_string().contains("2 rad/s at index 2"), "{e}");
    let e = FrequencyGrid::from_rad_per_s(vec![1.0, 1.0]).unwrap_err();
    assert!(matches!(e, GridError::NotIncreasing { index: 1, .. }));
    let e = FrequencyGrid::from_rad_per_s(vec![-1.5, 2.0]).unwrap_err();
    assert!(e.to_string().contains("-1.5"), "{e}");
    assert!(matches!(e, GridError::NotPositive { index: 0, .. }));
    let e = FrequencyGrid::from_hz(vec![1.0, f64::NAN]).unwrap_err();
    assert!(
        matches!(
            e,
            GridError::NonFinite {
                index: 1,
                unit: "Hz",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("NaN"), "{e}");
    assert!(matches!(
        FrequencyGrid::from_rad_per_s(vec![0.0]),
        Err(GridError::NotPositive { .. })
    ));
    let e = FrequencyGrid::log_hz(0.0, 10.0, 10).unwrap_err();
    assert_eq!(
        e,
        GridError::Bound {
            name: "from_hz",
            value: 0.0
        }
    );
    let e = FrequencyGrid::log_hz(1.0, f64::INFINITY, 10).unwrap_err();
    assert!(e.to_string().contains("to_hz = inf"), "{e}");
    assert_eq!(
        FrequencyGrid::linear_hz(5.0, 1.0, 10).unwrap_err(),
        GridError::Range {
            from_hz: 5.0,
            to_hz: 1.0
        }
    );
    assert_eq!(
        FrequencyGrid::log_hz(1.0, 10.0, 1).unwrap_err(),
        GridError::TooFewPoints { points: 1 }
    );
}

#[test]
fn evaluator_matches_dense_solve_off_grid_and_rejects_bad_calls() {
    // Reference: the dense complex LU at frequencies not on any grid
    // (including a negative one), 1e-10; then wrong shapes and NaN.
    let model = three_axle_standin();
    let ev = FrfEvaluator::new(&model).unwrap();
    assert_eq!(ev.method(), FrfMethod::Modal);
    let mut g = Mat::zeros(3, 3);
    let mut scratch = ev.scratch();
    for w in [0.0, 0.37, 9.5, 61.0, -20.0, 3.0e3] {
        ev.eval_with(w, &mut g, &mut scratch).unwrap();
        let err = rel_err(&g, &dense_reference(&model, w));
        assert!(err <= 1e-10, "relative error {err:e} at {w} rad/s");
    }
    let mut wrong = Mat::zeros(2, 3);
    assert_eq!(
        ev.eval(1.0, &mut wrong).unwrap_err(),
        FrfError::OutputShape {
            rows: 2,
            cols: 3,
            expected_rows: 3,
            expected_cols: 3
        }
    );
    assert!(matches!(
        ev.eval(f64::NAN, &mut g),
        Err(FrfError::NonFiniteOmega { .. })
    ));
}

#[test]
fn sweep_many_equals_individual_sweeps_and_names_signals() {
    // Reference: the sequential sweep of each model (same code path, so the
    // results must be identical), and the signal names given to the models.
    let a = three_axle_standin();
    let b = mass_chain(3, 0.05);
    let grid = FrequencyGrid::log_hz(0.1, 30.0, 100).unwrap();
    let many = sweep_many(&[&a, &b], &grid).unwrap();
    assert_eq!(many[0], sweep(&a, &grid).unwrap());
    assert_eq!(many[1], sweep(&b, &grid).unwrap());
    let (o, i) = many[0].index_of("F_t_R", "z_r_M").unwrap();
    assert_eq!((o, i), (2, 1));
    assert_eq!(
        many[0].index_of("F_t_X", "z_r_M").unwrap_err(),
        FrfError::UnknownOutput("F_t_X".into())
    );
    assert_eq!(many[0].get(o, i).len(), grid.len());
    let db = many[0].db(0, 0);
    let mag = many[0].magnitude(0, 0);
    assert!((db[10] - 20.0 * mag[10].log10()).abs() < 1e-12);
    assert!((many[0].freq_hz()[0] - 0.1).abs() < 1e-15);
    assert!((grid.omega()[0] - TAU * 0.1).abs() < 1e-15);
}

#[test]
fn static_and_empty_models_do_not_panic() {
    // Reference (closed form): with no states G(jω) = D + jωE exactly; with
    // no inputs the response is empty. Also checks FrfEvaluator is Sync.
    fn assert_sync<T: Sync + Send>() {}
    assert_sync::<FrfEvaluator>();
    let s = |n: &str| hps_lti::Signal::new(n, "m", n);
    let d = Mat::from_fn(1, 1, |_, _| 2.0);
    let e = Mat::from_fn(1, 1, |_, _| 0.5);
    let model = hps_lti::StateSpace::new(
        Mat::zeros(0, 0),
        Mat::zeros(0, 1),
        Mat::zeros(1, 0),
        d,
        Some(e),
        vec![],
        vec![s("u")],
        vec![s("y")],
    )
    .unwrap();
    let grid = FrequencyGrid::log_hz(0.1, 10.0, 5).unwrap();
    let r = sweep(&model, &grid).unwrap();
    for (g, &w) in r.get(0, 0).iter().zip(r.omega()) {
        assert!((g - c64::new(2.0, 0.5 * w)).norm() <= 1e-15);
    }
    assert_eq!(dc_gain(&model).unwrap()[(0, 0)], 2.0);
    let chain = mass_chain(3, 0.05);
    let no_inputs = hps_lti::StateSpace::new(
        chain.a().clone(),
        Mat::zeros(6, 0),
        chain.c().clone(),
        Mat::zeros(4, 0),
        None,
        chain.states().to_vec(),
        vec![],
        chain.outputs().to_vec(),
    )
    .unwrap();
    let r = sweep(&no_inputs, &grid).unwrap();
    assert!(r.as_slice().is_empty());
    assert_eq!(r.method(), FrfMethod::Modal);
}

/// Uniform pseudo-random numbers in [−0.5, 0.5) (a 64-bit LCG).
fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    (*state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

#[test]
fn a_cancelling_response_of_a_nearly_defective_pair_is_accurate_relative_to_itself() {
    // Two resonators at 10 and 10 + 1e-4 rad/s (ζ = 1e-3) coupled into a
    // nearly defective pair (κ(V) about 4e4, under the modal gate of 1e6),
    // mixed by an orthogonal similarity; D and E cancel G at the grid's
    // lowest point to 1e-6 of itself. A backward error of a few rounding
    // units does not make such a G accurate relative to itself: the modal
    // sum is off there by about 5e-6 (review of the backward-error check,
    // 2026-12-15). Reference: the dense complex LU at that point, accurate
    // to about κ(jωI − A) ε ‖C‖‖X‖ (1e-9 of the cancelled G here); the
    // chosen method must agree with it to 1e-7 of G.
    let (n, w0, zeta, delta) = (4, 10.0, 1e-3, 1e-4);
    let block = |w: f64| [[-zeta * w, w], [-w, -zeta * w]];
    let (r1, r2) = (block(w0), block(w0 + delta));
    let mut t = Mat::<f64>::zeros(n, n);
    for i in 0..2 {
        for j in 0..2 {
            t[(i, j)] = r1[i][j];
            t[(i + 2, j + 2)] = r2[i][j];
        }
    }
    t[(0, 2)] = 1.0;
    t[(1, 3)] = 1.0;
    let mut state = 0x1234_5678_9abc_def1_u64;
    // An orthogonal Q by Gram–Schmidt of a random matrix.
    let mut q = Mat::from_fn(n, n, |_, _| lcg(&mut state));
    for j in 0..n {
        for k in 0..j {
            let d: f64 = (0..n).map(|i| q[(i, j)] * q[(i, k)]).sum();
            for i in 0..n {
                q[(i, j)] -= d * q[(i, k)];
            }
        }
        let norm = (0..n).map(|i| q[(i, j)].powi(2)).sum::<f64>().sqrt();
        for i in 0..n {
            q[(i, j)] /= norm;
        }
    }
    let a = &q * &t * q.transpose();
    let b = Mat::from_fn(n, 1, |_, _| lcg(&mut state));
    let c = Mat::from_fn(1, n, |_, _| lcg(&mut state));
    let sig = |p: &str| {
        (0..n)
            .map(|i| hps_lti::Signal::new(format!("{p}{i}"), "-", ""))
            .collect::<Vec<_>>()
    };
    let one = |name: &str| vec![hps_lti::Signal::new(name, "-", "")];
    let bare = hps_lti::StateSpace::new(
        a.clone(),
        b.clone(),
        c.clone(),
        Mat::zeros(1, 1),
        None,
        sig("x"),
        one("u"),
        one("y"),
    )
    .unwrap();
    let grid = FrequencyGrid::auto(&bare, 0.1, 10.0, 200).unwrap();
    let w_low = grid.omega()[0];
    let g0 = dense_reference(&bare, w_low)[(0, 0)];
    let cancel = 1e-6;
    let d = Mat::from_fn(1, 1, |_, _| -(1.0 - cancel) * g0.re);
    let e = Mat::from_fn(1, 1, |_, _| -(1.0 - cancel) * g0.im / w_low);
    let model =
        hps_lti::StateSpace::new(a, b, c, d, Some(e), sig("x"), one("u"), one("y")).unwrap();
    let ev = FrfEvaluator::for_grid(&model, &grid, &FrfOptions::default()).unwrap();
    let mut g = Mat::zeros(1, 1);
    ev.eval(w_low, &mut g).unwrap();
    let want = dense_reference(&model, w_low)[(0, 0)];
    let err = (g[(0, 0)] - want).norm() / want.norm();
    assert!(
        err <= 1e-7,
        "relative error {err:e} of the cancelled G ({} method, {:?})",
        ev.method(),
        ev.verification()
    );
}
