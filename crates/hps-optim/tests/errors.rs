//! Invalid input gives typed errors that name the bad value.

use hps_optim::{
    grid_search, pareto_front, solve, BiObjectiveProblem, Bounds, OptimError, ParetoMethod,
    Problem, ScalarFn, ScpSettings,
};

fn check(err: OptimError, expected: OptimError, text: &str) {
    assert_eq!(err, expected);
    let msg = err.to_string();
    assert!(msg.contains(text), "message {msg:?} lacks {text:?}");
}

#[test]
fn inverted_bounds_name_variable_and_values() {
    let err = Bounds::new(vec![0.0, 0.04], vec![1.0, 0.005]).unwrap_err();
    check(
        err,
        OptimError::InvertedBounds {
            index: 1,
            lo: 0.04,
            hi: 0.005,
        },
        "variable 1 has lower bound 0.04 above upper bound 0.005",
    );
}

#[test]
fn nan_and_infinite_bounds_are_rejected() {
    let err = Bounds::new(vec![f64::NAN], vec![1.0]).unwrap_err();
    assert!(
        matches!(err, OptimError::NonFiniteBound { index: 0, side: "lower", value } if value.is_nan())
    );
    assert!(err.to_string().contains("lower bound of variable 0 is NaN"));
    let err = Bounds::new(vec![0.0, 0.0], vec![1.0, f64::INFINITY]).unwrap_err();
    check(
        err,
        OptimError::NonFiniteBound {
            index: 1,
            side: "upper",
            value: f64::INFINITY,
        },
        "upper bound of variable 1 is inf",
    );
    assert_eq!(
        Bounds::new(vec![], vec![]).unwrap_err(),
        OptimError::NoVariables
    );
    check(
        Bounds::new(vec![0.0], vec![1.0, 2.0]).unwrap_err(),
        OptimError::LengthMismatch {
            what: "upper bounds",
            len: 2,
            expected: 1,
        },
        "upper bounds has 2 entries",
    );
}

#[test]
fn bad_scale_names_variable() {
    let err = Bounds::new(vec![0.0, 0.0], vec![1.0, 1.0])
        .unwrap()
        .with_scale(vec![1e-2, -1e-5])
        .unwrap_err();
    check(
        err,
        OptimError::InvalidScale {
            index: 1,
            value: -1e-5,
        },
        "scale of variable 1 is -0.00001",
    );
}

#[test]
fn start_outside_bounds_names_coordinate() {
    let bounds = Bounds::new(vec![0.005], vec![0.04]).unwrap();
    let problem = Problem::minimize(bounds, |x| x[0]);
    let err = solve(&problem, &[0.05], &ScpSettings::default()).unwrap_err();
    check(
        err,
        OptimError::StartOutsideBounds {
            index: 0,
            value: 0.05,
            lo: 0.005,
            hi: 0.04,
        },
        "0.05, outside [0.005, 0.04]",
    );
    let err = solve(&problem, &[f64::NAN], &ScpSettings::default()).unwrap_err();
    assert!(matches!(
        err,
        OptimError::StartOutsideBounds { index: 0, .. }
    ));
}

#[test]
fn invalid_settings_name_the_setting() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    let problem = Problem::minimize(bounds, |x| x[0]);
    let settings = ScpSettings {
        fd_step: -1e-5,
        ..ScpSettings::default()
    };
    check(
        solve(&problem, &[0.5], &settings).unwrap_err(),
        OptimError::InvalidSetting {
            name: "fd_step",
            value: -1e-5,
        },
        "fd_step = -0.00001",
    );
    let settings = ScpSettings {
        shrink_factor: 1.5,
        ..ScpSettings::default()
    };
    assert_eq!(
        settings.validate().unwrap_err(),
        OptimError::InvalidSetting {
            name: "shrink_factor",
            value: 1.5
        }
    );
    // Settings round-trip through JSON, missing fields take their defaults.
    let s: ScpSettings = serde_json::from_str(r#"{"max_iterations": 7}"#).unwrap();
    assert_eq!(
        s,
        ScpSettings {
            max_iterations: 7,
            ..ScpSettings::default()
        }
    );
}

#[test]
fn pareto_needs_two_points_and_valid_weights() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    let problem = BiObjectiveProblem::new(bounds, |x| x[0], |x| 1.0 - x[0]);
    check(
        pareto_front(
            &problem,
            &[0.5],
            1,
            ParetoMethod::WeightedSum,
            &ScpSettings::default(),
        )
        .unwrap_err(),
        OptimError::TooFewPoints { n_points: 1 },
        "n_points >= 2, got 1",
    );
    check(
        problem
            .weighted(1.5, [(0.0, 1.0), (0.0, 1.0)])
            .map(|_| ())
            .unwrap_err(),
        OptimError::InvalidWeight { weight: 1.5 },
        "weight 1.5",
    );
    check(
        problem
            .weighted(0.5, [(0.0, 1.0), (0.0, 0.0)])
            .map(|_| ())
            .unwrap_err(),
        OptimError::InvalidNormalisation {
            objective: 2,
            offset: 0.0,
            range: 0.0,
        },
        "objective 2",
    );
    assert!(matches!(
        problem
            .epsilon_constrained(f64::NAN, 1.0)
            .map(|_| ())
            .unwrap_err(),
        OptimError::InvalidEpsilon { .. }
    ));
}

#[test]
fn minimax_needs_a_function() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    let fs: Vec<ScalarFn> = Vec::new();
    assert_eq!(
        Problem::minimax(bounds, fs).unwrap_err(),
        OptimError::NoObjectives
    );
}

#[test]
fn grid_search_checks_interval_and_count() {
    check(
        grid_search(|x| x, 1.0, 0.0, 10).unwrap_err(),
        OptimError::InvalidInterval { lo: 1.0, hi: 0.0 },
        "[1, 0]",
    );
    check(
        grid_search(|x| x, 0.0, 1.0, 1).unwrap_err(),
        OptimError::TooFewGridPoints { n: 1 },
        "n >= 2 points, got 1",
    );
}
