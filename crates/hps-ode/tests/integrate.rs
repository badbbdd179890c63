//! Tests of the integrator, with each pair (Dormand–Prince 5(4) and DOP853), against closed-form solutions.

use std::convert::Infallible;
use std::f64::consts::{E, PI};

use hps_ode::{
    integrate, AcceptedStep, Control, IntegrationError, Method, NoObserver, OdeSystem, SampleClock,
    SampleObserver, Settings, Status, Tolerance,
};

const METHODS: [Method; 2] = [Method::DormandPrince54, Method::Dop853];

/// Hairer's defaults for `method` with the given tolerances.
fn settings_for(method: Method, rtol: f64, atol: f64) -> Settings {
    Settings {
        rtol: Tolerance::Scalar(rtol),
        atol: Tolerance::Scalar(atol),
        ..Settings::for_method(method)
    }
}

/// A system given by a closure, for tests.
struct Sys<F> {
    n: usize,
    f: F,
}

impl<F: FnMut(f64, &[f64], &mut [f64])> OdeSystem for Sys<F> {
    type Error = Infallible;
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
        (self.f)(t, y, dy);
        Ok(())
    }
}

fn sys<F: FnMut(f64, &[f64], &mut [f64])>(n: usize, f: F) -> Sys<F> {
    Sys { n, f }
}

const OMEGA: f64 = 2.0 * PI; // rad/s: period 1 s

/// y'' = −ω² y with y(0) = 1, y'(0) = 0; exact y = cos ωt.
fn oscillator() -> Sys<impl FnMut(f64, &[f64], &mut [f64])> {
    sys(2, |_t, y, dy| {
        dy[0] = y[1];
        dy[1] = -OMEGA * OMEGA * y[0];
    })
}

/// Largest error (position, and velocity divided by ω) against cos ωt at `t`.
fn oscillator_error(t: f64, y: &[f64]) -> f64 {
    let e0 = (y[0] - (OMEGA * t).cos()).abs();
    let e1 = (y[1] / OMEGA + (OMEGA * t).sin()).abs();
    e0.max(e1)
}

#[test]
fn exponential_decay_matches_closed_form() {
    for method in METHODS {
        exponential_decay(method);
    }
}

fn exponential_decay(method: Method) {
    // y' = −2y, y(0) = 1: y = exp(−2t) (closed form).
    let mut s = sys(1, |_t, y, dy| dy[0] = -2.0 * y[0]);
    let settings = settings_for(method, 1e-9, 1e-14);
    let mut worst: f64 = 0.0;
    let clock = SampleClock::uniform(0.0, 0.1, 51).unwrap();
    let mut obs = SampleObserver::new(clock, |t: f64, y: &[f64]| {
        let exact = (-2.0 * t).exp();
        worst = worst.max((y[0] - exact).abs() / exact);
    });
    let out = integrate(&mut s, 0.0, &[1.0], 5.0, &[], &settings, &mut obs).unwrap();
    assert_eq!(out.status, Status::Finished);
    assert_eq!(out.t, 5.0);
    assert_eq!(obs.clock.remaining(), 0);
    // Relative error ≤ 10 × rtol along the whole run.
    assert!(worst <= 1e-8, "{method:?}: relative error {worst:e}");
    assert!(out.stats.accepted < 200, "{method:?}: {:?}", out.stats);
}

#[test]
fn harmonic_oscillator_over_100_periods() {
    for method in METHODS {
        harmonic_oscillator(method);
    }
}

fn harmonic_oscillator(method: Method) {
    let mut s = oscillator();
    let settings = settings_for(method, 1e-10, 1e-12);
    let out = integrate(
        &mut s,
        0.0,
        &[1.0, 0.0],
        100.0,
        &[],
        &settings,
        &mut NoObserver,
    )
    .unwrap();
    assert_eq!(out.status, Status::Finished);
    let err = oscillator_error(100.0, &out.y);
    // Closed form cos ωt; the brief asks ≤ 1e-7 at rtol 1e-10.
    assert!(err <= 1e-7, "{method:?}: error after 100 periods {err:e}");
}

#[test]
fn global_error_is_roughly_proportional_to_tolerance() {
    // DP5 with local extrapolation: h ∝ tol^(1/5), global error ∝ h^5 ∝ tol.
    // DOP853: h ∝ tol^(1/8), global error ∝ h^8 ∝ tol.
    for method in METHODS {
        proportional_to_tolerance(method);
    }
}

fn proportional_to_tolerance(method: Method) {
    let errors: Vec<f64> = [1e-6, 1e-7, 1e-8]
        .iter()
        .map(|&tol| {
            let mut s = oscillator();
            let settings = settings_for(method, tol, tol);
            let out = integrate(
                &mut s,
                0.0,
                &[1.0, 0.0],
                10.0,
                &[],
                &settings,
                &mut NoObserver,
            )
            .unwrap();
            oscillator_error(10.0, &out.y)
        })
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (5.0..=20.0).contains(&ratio),
            "{method:?}: errors {errors:?}: ratio {ratio}"
        );
    }
}

#[test]
fn dense_output_matches_closed_form_between_steps() {
    for method in METHODS {
        dense_output(method);
    }
}

fn dense_output(method: Method) {
    let mut s = oscillator();
    let tol = 1e-8;
    let settings = settings_for(method, tol, tol);
    let mut worst: f64 = 0.0;
    let mut worst_end_derivative: f64 = 0.0;
    let mut steps = 0;
    let mut buf = [0.0; 2];
    let mut obs = |st: &AcceptedStep<'_>| {
        steps += 1;
        let ip = st.interpolant;
        for theta in [0.1, 0.25, 0.5, 0.75, 0.9] {
            let t = st.t_old + theta * (st.t_new - st.t_old);
            ip.eval(t, &mut buf);
            worst = worst.max(oscillator_error(t, &buf));
            assert_eq!(ip.component(1, t), Some(buf[1]));
        }
        // The interpolant's derivative equals f at both ends (Hermite property).
        for (t, y) in [(st.t_old, ip.y_old()), (st.t_new, st.y_new)] {
            ip.eval_derivative(t, &mut buf);
            let f = [y[1], -OMEGA * OMEGA * y[0]];
            let d = ((buf[0] - f[0]).abs() / OMEGA).max((buf[1] - f[1]).abs() / (OMEGA * OMEGA));
            worst_end_derivative = worst_end_derivative.max(d);
        }
        // And it reproduces the end values exactly.
        ip.eval(st.t_new, &mut buf);
        assert_eq!(&buf[..], st.y_new);
        Control::Continue
    };
    integrate(&mut s, 0.0, &[1.0, 0.0], 3.0, &[], &settings, &mut obs).unwrap();
    assert!(steps > 10, "{method:?}: {steps} steps");
    // Closed form between steps within 10 × tolerance.
    assert!(worst <= 10.0 * tol, "{method:?}: dense error {worst:e}");
    assert!(
        worst_end_derivative <= 1e-9,
        "{method:?}: {worst_end_derivative:e}"
    );
}

/// y' = −y + |t − 1|, y(0) = 0 (a kink in the input at t = 1). Exact:
/// t ≤ 1: y = 2 − t − 2e^(−t); t ≥ 1: y = t − 2 + (2 − 2/e) e^(−(t−1)).
fn kink_exact(t: f64) -> f64 {
    if t <= 1.0 {
        2.0 - t - 2.0 * (-t).exp()
    } else {
        t - 2.0 + (2.0 - 2.0 / E) * (-(t - 1.0)).exp()
    }
}

#[test]
fn breakpoint_is_landed_on_exactly_and_restarts() {
    for method in METHODS {
        breakpoint(method);
    }
}

fn breakpoint(method: Method) {
    let mut s = sys(1, |t, y, dy| dy[0] = -y[0] + (t - 1.0).abs());
    let settings = settings_for(method, 1e-10, 1e-12);
    let mut ends = Vec::new();
    let mut flagged = Vec::new();
    let mut worst: f64 = 0.0;
    let mut obs = |st: &AcceptedStep<'_>| {
        ends.push(st.t_new);
        if st.at_breakpoint {
            flagged.push(st.t_new);
        }
        worst = worst.max((st.y_new[0] - kink_exact(st.t_new)).abs());
        Control::Continue
    };
    // Duplicates and breakpoints at t0 / t_end are harmless.
    let bps = [0.0, 1.0, 1.0, 3.0];
    let out = integrate(&mut s, 0.0, &[0.0], 3.0, &bps, &settings, &mut obs).unwrap();
    assert_eq!(out.status, Status::Finished);
    assert!(ends.contains(&1.0), "no step ends at 1.0");
    assert_eq!(flagged, vec![1.0]);
    assert_eq!(out.stats.restarts, 1);
    // Exact piecewise solution at every step end.
    assert!(worst <= 1e-9, "{method:?}: error {worst:e}");
}

#[test]
fn nan_from_a_too_large_trial_step_is_recovered() {
    for method in METHODS {
        nan_recovered(method);
    }
}

fn nan_recovered(method: Method) {
    // y' = −y is undefined (NaN) for y ≤ 0, as a gas law would be for a
    // negative volume; a forced 20 s first step overshoots below zero.
    let mut s = sys(1, |_t, y, dy| {
        dy[0] = if y[0] > 0.0 { -y[0] } else { f64::NAN };
    });
    let settings = Settings {
        initial_step: Some(20.0),
        ..settings_for(method, 1e-9, 1e-12)
    };
    let out = integrate(&mut s, 0.0, &[1.0], 10.0, &[], &settings, &mut NoObserver).unwrap();
    assert_eq!(out.status, Status::Finished);
    assert!(out.stats.nonfinite_rejections >= 1, "{:?}", out.stats);
    // Closed form e^(−10), within 10 × rtol.
    let exact = (-10.0f64).exp();
    assert!(
        (out.y[0] - exact).abs() <= 1e-8 * exact,
        "{method:?}: {} vs {exact}",
        out.y[0]
    );
}

#[test]
fn a_right_hand_side_that_stays_nan_ends_with_step_too_small() {
    for method in METHODS {
        // Undefined beyond t = 1: the step shrinks to the time resolution there.
        let mut s = sys(1, |t, _y, dy| dy[0] = if t <= 1.0 { 1.0 } else { f64::NAN });
        let settings = Settings::for_method(method);
        let out = integrate(&mut s, 0.0, &[0.0], 2.0, &[], &settings, &mut NoObserver).unwrap();
        assert_eq!(out.status, Status::StepTooSmall);
        assert!(out.t <= 1.0 && out.t > 1.0 - 1e-9, "t = {}", out.t);
        // y = t exactly for a constant derivative.
        assert!((out.y[0] - out.t).abs() < 1e-12);
    }
}

/// A 10 ms unit pulse at t = 5 s; y' = pulse, so y(10) = 0.01 (closed form).
fn pulse(t: f64) -> f64 {
    if (5.0..5.01).contains(&t) {
        1.0
    } else {
        0.0
    }
}

#[test]
fn max_step_prevents_stepping_over_a_short_pulse() {
    for method in METHODS {
        let max_step = 0.004;
        let settings = Settings {
            max_step,
            ..settings_for(method, 1e-8, 1e-10)
        };
        let mut longest: f64 = 0.0;
        let mut obs = |st: &AcceptedStep<'_>| {
            longest = longest.max(st.t_new - st.t_old);
            Control::Continue
        };
        let mut s = sys(1, |t, _y, dy| dy[0] = pulse(t));
        let out = integrate(&mut s, 0.0, &[0.0], 10.0, &[], &settings, &mut obs).unwrap();
        assert_eq!(out.status, Status::Finished);
        // t_new − t_old is rounded at the scale of t (≤ 10 s): allow 4 ε t_end.
        assert!(
            longest <= max_step + 4.0 * f64::EPSILON * 10.0,
            "longest step {longest}"
        );
        // The jumps are not breakpoints here, so accuracy is limited by the
        // error control across them: 1e-7 absolute, 10 × rtol relative to 0.01.
        assert!((out.y[0] - 0.01).abs() <= 1e-7, "y(10) = {}", out.y[0]);

        // Control: without max_step the pulse is stepped over entirely, which is
        // what this test guards against.
        let mut s = sys(1, |t, _y, dy| dy[0] = pulse(t));
        let free = settings_for(method, 1e-8, 1e-10);
        let out = integrate(&mut s, 0.0, &[0.0], 10.0, &[], &free, &mut NoObserver).unwrap();
        assert_eq!(out.y[0], 0.0);
    }
}

#[test]
fn sample_times_are_produced_exactly_once_in_order() {
    for method in METHODS {
        sample_times(method);
    }
}

fn sample_times(method: Method) {
    // 200 Hz over [0, 2] s, with a breakpoint and the end on sample times, and
    // two requested times after the end.
    let mut times: Vec<f64> = (0..=400).map(|k| k as f64 / 200.0).collect();
    times.extend([2.5, 3.0]);
    let clock = SampleClock::new(times.clone()).unwrap();
    let mut got = Vec::new();
    let mut worst: f64 = 0.0;
    let mut obs = SampleObserver::new(clock, |t: f64, y: &[f64]| {
        got.push(t);
        worst = worst.max((y[0] - kink_exact(t)).abs());
    });
    let mut s = sys(1, |t, y, dy| dy[0] = -y[0] + (t - 1.0).abs());
    let settings = settings_for(method, 1e-9, 1e-12);
    let out = integrate(&mut s, 0.0, &[0.0], 2.0, &[1.0], &settings, &mut obs).unwrap();
    assert_eq!(out.status, Status::Finished);
    assert_eq!(obs.clock.remaining(), 2);
    assert_eq!(obs.clock.produced(), 401);
    assert_eq!(got, times[..401].to_vec());
    // Far fewer steps than samples: samples come from interpolation.
    assert!(out.stats.accepted < 100, "{:?}", out.stats);
    // Exact piecewise solution, within 10 × rtol.
    assert!(worst <= 1e-8, "{method:?}: sample error {worst:e}");
}

#[test]
fn observer_can_stop_the_run() {
    for method in METHODS {
        let mut s = sys(1, |_t, y, dy| dy[0] = -y[0]);
        let mut seen = (0.0, 0.0);
        let mut obs = |st: &AcceptedStep<'_>| {
            seen = (st.t_new, st.y_new[0]);
            if st.t_new >= 0.5 {
                Control::Stop
            } else {
                Control::Continue
            }
        };
        let out = integrate(
            &mut s,
            0.0,
            &[1.0],
            10.0,
            &[],
            &Settings::for_method(method),
            &mut obs,
        )
        .unwrap();
        assert_eq!(out.status, Status::StoppedByObserver);
        assert_eq!((out.t, out.y[0]), seen);
        assert!(out.t >= 0.5 && out.t < 10.0);
    }
}

#[test]
fn max_steps_is_a_status_not_an_error() {
    for method in METHODS {
        let mut s = oscillator();
        let settings = Settings {
            max_steps: 7,
            ..Settings::for_method(method)
        };
        let out = integrate(
            &mut s,
            0.0,
            &[1.0, 0.0],
            100.0,
            &[],
            &settings,
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(out.status, Status::MaxStepsReached);
        assert_eq!(out.stats.attempts(), 7);
        assert!(out.t > 0.0 && out.t < 100.0);
        // Default is generous (10 million), not 5000.
        assert_eq!(Settings::default().max_steps, 10_000_000);
    }
}

#[derive(Debug, thiserror::Error)]
#[error("gas volume exhausted")]
struct GasExhausted;

struct Failing;

impl OdeSystem for Failing {
    type Error = GasExhausted;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dy: &mut [f64]) -> Result<(), GasExhausted> {
        if t > 0.3 {
            return Err(GasExhausted);
        }
        dy[0] = 1.0;
        Ok(())
    }
}

#[test]
fn rhs_error_aborts_and_reports_its_time() {
    for method in METHODS {
        let settings = Settings {
            max_step: 0.01,
            ..Settings::for_method(method)
        };
        let err = integrate(
            &mut Failing,
            0.0,
            &[0.0],
            1.0,
            &[],
            &settings,
            &mut NoObserver,
        )
        .unwrap_err();
        match err {
            IntegrationError::Rhs { t, .. } => assert!(t > 0.3 && t <= 0.31, "t = {t}"),
            other => panic!("unexpected {other:?}"),
        }
    }
}

#[test]
fn invalid_input_is_a_typed_error_naming_the_field() {
    let check = |settings: Settings, y0: &[f64], t_end: f64, bps: &[f64], needle: &str| {
        let mut s = oscillator();
        let err = integrate(&mut s, 0.0, y0, t_end, bps, &settings, &mut NoObserver).unwrap_err();
        let text = match &err {
            IntegrationError::Settings(inner) => inner.to_string(),
            other => other.to_string(),
        };
        assert!(text.contains(needle), "{text:?} lacks {needle:?}");
    };
    let ok = [1.0, 0.0];
    check(
        Settings::with_tolerances(-1e-6, 1e-9),
        &ok,
        1.0,
        &[],
        "rtol = -0.000001",
    );
    check(
        Settings {
            atol: Tolerance::PerComponent(vec![1e-9]),
            ..Settings::default()
        },
        &ok,
        1.0,
        &[],
        "atol has 1 components but the system has dimension 2",
    );
    check(
        Settings {
            atol: Tolerance::PerComponent(vec![1e-9, 0.0]),
            ..Settings::default()
        },
        &ok,
        1.0,
        &[],
        "atol[1] = 0",
    );
    check(
        Settings {
            max_step: 0.0,
            ..Settings::default()
        },
        &ok,
        1.0,
        &[],
        "max_step = 0",
    );
    check(Settings::default(), &[1.0], 1.0, &[], "y0 has 1 components");
    check(
        Settings::default(),
        &[1.0, f64::NAN],
        1.0,
        &[],
        "y0[1] = NaN",
    );
    check(Settings::default(), &ok, 0.0, &[], "t_end = 0 s");
    check(
        Settings::default(),
        &ok,
        1.0,
        &[0.5, 0.2],
        "breakpoint [1] = 0.2 s",
    );
}

/// A step whose error test passes but one of whose completing evaluations
/// (DOP853's dense-output stage at t + 0.1 h) is not finite is rejected as
/// non-finite and retried smaller; the result is still the closed form
/// e^(−t) within 10 × rtol.
#[test]
fn a_non_finite_dense_output_stage_rejects_the_step() {
    // NaN only at t = 0.1 exactly: the first trial step of h = 1 from 0
    // evaluates its 14th stage (c = 0.1) there, no other stage does.
    let mut s = sys(1, |t, y, dy| {
        dy[0] = if t == 0.1 { f64::NAN } else { -y[0] };
    });
    let settings = Settings {
        initial_step: Some(1.0),
        ..settings_for(Method::Dop853, 1e-3, 1e-6)
    };
    let out = integrate(&mut s, 0.0, &[1.0], 3.0, &[], &settings, &mut NoObserver).unwrap();
    assert_eq!(out.status, Status::Finished);
    // One rejection, and it is the non-finite one: the first step passed
    // its error test and failed at its completion.
    assert_eq!(
        (out.stats.rejected, out.stats.nonfinite_rejections),
        (1, 1),
        "{:?}",
        out.stats
    );
    let exact = (-3.0f64).exp();
    assert!(
        (out.y[0] - exact).abs() <= 1e-2 * exact,
        "{} vs {exact}",
        out.y[0]
    );
}

/// The `end_point_evaluated` contract, for both pairs: when the observer
/// sees an accepted step, the last evaluation the hook announced was at
/// exactly (t_new, y_new).
#[test]
fn the_end_point_hook_announces_each_accepted_step_end() {
    struct Recording {
        last: (f64, Vec<f64>),
        announced: (f64, Vec<f64>),
    }
    impl OdeSystem for Recording {
        type Error = Infallible;
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
            self.last = (t, y.to_vec());
            dy[0] = y[1];
            dy[1] = -OMEGA * OMEGA * y[0];
            Ok(())
        }
        fn end_point_evaluated(&mut self) {
            self.announced = self.last.clone();
        }
    }
    for method in METHODS {
        let sys = std::cell::RefCell::new(Recording {
            last: (f64::NAN, vec![]),
            announced: (f64::NAN, vec![]),
        });
        let mut steps = 0;
        let mut obs = |st: &AcceptedStep<'_>| {
            let s = sys.borrow();
            assert_eq!(s.announced.0, st.t_new, "{method:?}");
            assert_eq!(s.announced.1, st.y_new, "{method:?}");
            steps += 1;
            Control::Continue
        };
        let settings = settings_for(method, 1e-8, 1e-10);
        // The hook may not borrow the cell while the integrator holds it.
        struct Cell<'a>(&'a std::cell::RefCell<Recording>);
        impl OdeSystem for Cell<'_> {
            type Error = Infallible;
            fn dim(&self) -> usize {
                2
            }
            fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Infallible> {
                self.0.borrow_mut().rhs(t, y, dy)
            }
            fn end_point_evaluated(&mut self) {
                self.0.borrow_mut().end_point_evaluated()
            }
        }
        let mut cell = Cell(&sys);
        let bps = [0.73];
        let out = integrate(&mut cell, 0.0, &[1.0, 0.0], 2.0, &bps, &settings, &mut obs).unwrap();
        assert_eq!(out.status, Status::Finished);
        assert!(steps > 10, "{method:?}: {steps} steps");
    }
}

/// DOP853's error estimate and controller against a second implementation:
/// scipy 1.x's `solve_ivp(method="DOP853")` (Hairer's estimate, scipy's
/// controller: safety 0.9, step ratio 0.2–10, no PI term, rtol = atol = tol)
/// takes 63, 140 and 314 accepted steps on van der Pol (μ = 1, y0 = (2, 0),
/// t in [0, 20]) at tol 1e-6, 1e-9, 1e-12. With the same constants hps must
/// take the same number, ±1 for summation order in the estimate.
#[test]
fn dop853_takes_scipys_steps_with_scipys_controller() {
    for (tol, scipy_accepted) in [(1e-6, 63), (1e-9, 140), (1e-12, 314)] {
        let mut s = sys(2, |_t, y, dy| {
            dy[0] = y[1];
            dy[1] = (1.0 - y[0] * y[0]) * y[1] - y[0];
        });
        let settings = Settings {
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            beta: 0.0,
            ..settings_for(Method::Dop853, tol, tol)
        };
        let out = integrate(
            &mut s,
            0.0,
            &[2.0, 0.0],
            20.0,
            &[],
            &settings,
            &mut NoObserver,
        )
        .unwrap();
        assert_eq!(out.status, Status::Finished);
        let got = out.stats.accepted as i64;
        assert!(
            (got - scipy_accepted).abs() <= 1,
            "tol {tol:e}: {got} accepted steps, scipy {scipy_accepted}"
        );
    }
}
