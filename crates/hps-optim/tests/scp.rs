//! The SCP solver against closed-form optima (KKT), dense grid searches and
//! known minimax and infeasible cases.

use hps_optim::{grid_search, solve, Bounds, Problem, ScalarFn, ScpSettings, ScpStatus, Solution};

/// A stand-in for the static-versus-dynamic trade-off in the conductor
/// diameter d (m): a decreasing "static" term and an increasing "dynamic"
/// term, each sigmoid-shaped (not convex), weighted 0.6 / 0.4.
fn tradeoff(d: f64) -> f64 {
    let f_static = 1.0 / (1.0 + (d / 0.012).powi(2));
    let f_dynamic = 1.0 - (-(d / 0.025).powi(2)).exp();
    0.6 * f_static + 0.4 * f_dynamic
}

fn run(problem: &Problem<'_>, x0: &[f64]) -> Solution {
    solve(problem, x0, &ScpSettings::default()).unwrap()
}

/// Reference: a dense grid of 3 501 points on [5, 40] mm (spacing 0.01 mm);
/// the objective is unimodal there (one sign change of the slope on the
/// grid), so the true minimiser is within one spacing of the grid's best.
/// Required: the SCP optimum within one spacing from three starts (one at a
/// bound), and no worse than the grid's best value.
#[test]
fn one_variable_tradeoff_matches_dense_grid() {
    let grid = grid_search(tradeoff, 0.005, 0.040, 3501).unwrap();
    let (d_grid, f_grid) = (grid.x_min().unwrap(), grid.f_min().unwrap());
    let slope_changes = grid
        .f
        .windows(3)
        .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
        .count();
    assert_eq!(slope_changes, 1, "reference objective must be unimodal");
    let bounds = Bounds::new(vec![0.005], vec![0.040])
        .unwrap()
        .with_scale(vec![0.01])
        .unwrap();
    let problem = Problem::minimize(bounds, |x| tradeoff(x[0]));
    for d0 in [0.005, 0.0225, 0.040] {
        let sol = run(&problem, &[d0]);
        assert_eq!(sol.status, ScpStatus::Converged, "start {d0}: {sol:?}");
        assert!(
            (sol.x[0] - d_grid).abs() <= grid.spacing(),
            "start {d0}: d = {} m, grid {d_grid} m",
            sol.x[0]
        );
        assert!(sol.objective <= f_grid + 1e-12);
        assert!(sol.evaluations < 200, "{} evaluations", sol.evaluations);
    }
}

/// min (x1 − 2)² + 2 (x2 − 1)² s.t. x1 + x2 ≤ 1 in [−5, 5]². KKT by hand:
/// 2(x1 − 2) + λ = 0, 4(x2 − 1) + λ = 0, x1 + x2 = 1 ⇒ λ = 8/3,
/// x = (2/3, 1/3), f = 8/3. Required: 1e-6 in x and f.
#[test]
fn quadratic_with_active_linear_constraint_meets_kkt_solution() {
    let bounds = Bounds::new(vec![-5.0, -5.0], vec![5.0, 5.0]).unwrap();
    let problem = Problem::minimize(bounds, |x| {
        (x[0] - 2.0).powi(2) + 2.0 * (x[1] - 1.0).powi(2)
    })
    .subject_to(|x| x[0] + x[1] - 1.0);
    for x0 in [[0.0, 0.0], [-4.0, 4.5], [5.0, 5.0]] {
        let sol = run(&problem, &x0);
        assert_eq!(sol.status, ScpStatus::Converged, "start {x0:?}: {sol:?}");
        assert!((sol.x[0] - 2.0 / 3.0).abs() < 1e-6, "{:?}", sol.x);
        assert!((sol.x[1] - 1.0 / 3.0).abs() < 1e-6, "{:?}", sol.x);
        assert!((sol.objective - 8.0 / 3.0).abs() < 1e-6);
        assert!(sol.max_violation <= 1e-8);
    }
}

/// The caller's physical scales: x = (d in m, a in m², v in m³) with typical
/// sizes (1e-2, 1e-5, 1e-3). In scaled units u = x/s, minimise
/// ‖u − c‖² subject to ‖u‖² ≤ 1 with c = (2, 1, −2): the projection onto the
/// unit ball, u* = c/‖c‖ = (2, 1, −2)/3 (closed form; ‖c‖ = 3 > 1, so the
/// constraint is active). Required: 1e-6 relative in each coordinate.
#[test]
fn physically_scaled_variables_with_nonlinear_constraint() {
    let s = [1e-2, 1e-5, 1e-3];
    let c = [2.0, 1.0, -2.0];
    let bounds = Bounds::new(vec![0.0, 0.0, -5e-3], vec![5e-2, 5e-5, 5e-3])
        .unwrap()
        .with_scale(s.to_vec())
        .unwrap();
    let problem = Problem::minimize(bounds, move |x| {
        (0..3).map(|j| (x[j] / s[j] - c[j]).powi(2)).sum()
    })
    .subject_to(move |x| (0..3).map(|j| (x[j] / s[j]).powi(2)).sum::<f64>() - 1.0);
    let sol = run(&problem, &[1e-3, 1e-6, 0.0]);
    assert_eq!(sol.status, ScpStatus::Converged, "{sol:?}");
    for j in 0..3 {
        let expected = c[j] / 3.0 * s[j];
        assert!(
            (sol.x[j] - expected).abs() < 1e-6 * s[j],
            "x[{j}] = {}, expected {expected}",
            sol.x[j]
        );
    }
    // f* = (‖c‖ − 1)² = 4.
    assert!((sol.objective - 4.0).abs() < 1e-6);
}

/// max((x − 1)², (x + 1)²) = (|x| + 1)² has its minimum 1 at x = 0 (a kink:
/// the two branches cross there). Required: 1e-6.
#[test]
fn minimax_of_two_parabolas_is_at_the_crossing() {
    let bounds = Bounds::new(vec![-3.0], vec![3.0]).unwrap();
    let fs: Vec<ScalarFn> = vec![
        Box::new(|x| (x[0] - 1.0).powi(2)),
        Box::new(|x| (x[0] + 1.0).powi(2)),
    ];
    let problem = Problem::minimax(bounds, fs).unwrap();
    for x0 in [-3.0, 0.7, 2.5] {
        let sol = run(&problem, &[x0]);
        assert_eq!(sol.status, ScpStatus::Converged, "start {x0}: {sol:?}");
        assert!(sol.x[0].abs() < 1e-6, "x = {}", sol.x[0]);
        assert!((sol.objective - 1.0).abs() < 1e-6);
    }
}

/// max(2x − 1, 2 − x) on [−5, 5]: the lines cross at x = 1 where both are 1
/// (by hand). Linear pieces: the model Hessian carries no curvature, so the
/// trust region alone bounds the steps. Required: 1e-6.
#[test]
fn minimax_of_two_lines_is_at_the_crossing() {
    let bounds = Bounds::new(vec![-5.0], vec![5.0]).unwrap();
    let fs: Vec<ScalarFn> = vec![Box::new(|x| 2.0 * x[0] - 1.0), Box::new(|x| 2.0 - x[0])];
    let problem = Problem::minimax(bounds, fs).unwrap();
    let sol = run(&problem, &[-4.0]);
    assert_eq!(sol.status, ScpStatus::Converged, "{sol:?}");
    assert!((sol.x[0] - 1.0).abs() < 1e-6, "x = {}", sol.x[0]);
    assert!((sol.objective - 1.0).abs() < 1e-6);
}

/// x ≥ 2 and x ≤ 1 in [0, 3]: no feasible point. The ℓ1 violation
/// max(0, 2 − x) + max(0, x − 1) is 1 on all of [1, 2] and larger outside,
/// so the solver must stop there with status Infeasible and a violation of
/// at least 0.5 (the two violations sum to 1).
#[test]
fn contradictory_constraints_are_reported_infeasible() {
    let bounds = Bounds::new(vec![0.0], vec![3.0]).unwrap();
    let problem = Problem::minimize(bounds, |x| x[0] * x[0])
        .subject_to(|x| 2.0 - x[0])
        .subject_to(|x| x[0] - 1.0);
    for x0 in [0.0, 1.5, 3.0] {
        let sol = run(&problem, &[x0]);
        assert_eq!(sol.status, ScpStatus::Infeasible, "start {x0}: {sol:?}");
        assert!(sol.max_violation >= 0.5 - 1e-9);
        assert!(
            sol.x[0] >= 1.0 - 1e-6 && sol.x[0] <= 2.0 + 1e-6,
            "x = {}",
            sol.x[0]
        );
    }
}

/// x ≥ 5 with x ∈ [0, 3]: infeasible because of the box; the least violation
/// is at x = 3 (violation 2, by hand).
#[test]
fn constraint_outside_the_box_is_reported_infeasible() {
    let bounds = Bounds::new(vec![0.0], vec![3.0]).unwrap();
    let problem = Problem::minimize(bounds, |x| x[0]).subject_to(|x| 5.0 - x[0]);
    let sol = run(&problem, &[0.5]);
    assert_eq!(sol.status, ScpStatus::Infeasible, "{sol:?}");
    assert!((sol.x[0] - 3.0).abs() < 1e-9);
    assert!((sol.max_violation - 2.0).abs() < 1e-9);
}

/// A start point where the model cannot be evaluated is data, not a panic.
#[test]
fn nan_at_start_is_a_status() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    let problem = Problem::minimize(bounds, |x| if x[0] < 0.5 { f64::NAN } else { x[0] });
    let sol = run(&problem, &[0.25]);
    assert_eq!(sol.status, ScpStatus::EvaluationFailed);
}

/// NaN regions away from the start are rejected trials: min x on [0, 1]
/// where f is NaN below 0.3 ends at the edge of the region of definition
/// (x → 0.3 from above; within 1e-3 of it) without reporting a NaN optimum.
#[test]
fn nan_region_is_avoided() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    let problem = Problem::minimize(bounds, |x| if x[0] < 0.3 { f64::NAN } else { x[0] });
    let sol = run(&problem, &[0.9]);
    assert!(sol.objective.is_finite());
    assert!(sol.x[0] >= 0.3 && sol.x[0] < 0.301, "{sol:?}");
}

/// The iteration limit is data too, and the history has one record per
/// subproblem with Δ and ratio.
#[test]
fn iteration_limit_and_history() {
    // Scale 1 (not the box width 20) keeps the finite-difference step at
    // 1e-5, so that gradient truncation error stays below the tolerance.
    let bounds = Bounds::new(vec![-10.0, -10.0], vec![10.0, 10.0])
        .unwrap()
        .with_scale(vec![1.0, 1.0])
        .unwrap();
    // Rosenbrock, minimum (1, 1).
    let problem = Problem::minimize(bounds, |x| {
        100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2)
    });
    let settings = ScpSettings {
        max_iterations: 3,
        ..ScpSettings::default()
    };
    let sol = solve(&problem, &[-1.2, 1.0], &settings).unwrap();
    assert_eq!(sol.status, ScpStatus::MaxIterations);
    assert_eq!(sol.iterations, 3);
    assert_eq!(sol.history.len(), 3);
    assert!(sol.history.iter().all(|r| r.radius > 0.0));
    // Full run converges to (1, 1) (known minimum); 1e-5.
    let sol = solve(&problem, &[-1.2, 1.0], &ScpSettings::default()).unwrap();
    assert_eq!(sol.status, ScpStatus::Converged, "{sol:?}");
    assert!((sol.x[0] - 1.0).abs() < 1e-5 && (sol.x[1] - 1.0).abs() < 1e-5);
    // The solution round-trips through JSON.
    let json = serde_json::to_string(&sol).unwrap();
    let back: Solution = serde_json::from_str(&json).unwrap();
    assert_eq!(back, sol);
}
