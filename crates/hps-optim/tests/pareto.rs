//! Pareto fronts against closed-form fronts and knees.

use hps_optim::{
    knee, pareto_front, BiObjectiveProblem, Bounds, DropReason, ParetoFront, ParetoMethod,
    ScpSettings, ScpStatus,
};

const E2: f64 = 0.135_335_283_236_612_7; // e^{-2}

/// f1 = x, f2 = e^{−x} on [0, 2]: every x is Pareto optimal, the front is
/// f2 = e^{−f1} (convex), with extremes (0, 1) and (2, e^{−2}).
fn exponential_tradeoff() -> BiObjectiveProblem<'static> {
    let bounds = Bounds::new(vec![0.0], vec![2.0]).unwrap();
    BiObjectiveProblem::new(bounds, |x| x[0], |x| (-x[0]).exp())
}

/// Normalised distance below the extremes' line, closed form for the
/// exponential front: u = x/2, v = (e^{−x} − e^{−2})/(1 − e^{−2}).
fn knee_distance(x: f64) -> f64 {
    (1.0 - x / 2.0 - ((-x).exp() - E2) / (1.0 - E2)) / std::f64::consts::SQRT_2
}

/// f1 increasing ⇒ f2 strictly decreasing, and no reported point dominated
/// by another (pairwise check, independent of the crate's filter).
fn assert_monotone_nondominated(front: &ParetoFront) {
    for w in front.points.windows(2) {
        assert!(w[1].f1 > w[0].f1, "f1 not increasing: {w:?}");
        assert!(w[1].f2 < w[0].f2, "f2 not decreasing: {w:?}");
    }
    for p in &front.points {
        for q in &front.points {
            let dominates = q.f1 <= p.f1 && q.f2 <= p.f2 && (q.f1 < p.f1 || q.f2 < p.f2);
            assert!(!dominates, "{q:?} dominates {p:?}");
        }
    }
}

/// Every dropped point is a duplicate (to 1e-9) of a reported point.
fn assert_duplicates_of_kept(front: &ParetoFront) {
    for d in &front.dropped {
        let DropReason::Duplicate { of } = d.reason else {
            panic!("not a duplicate: {d:?}");
        };
        let kept = front.points.iter().find(|p| p.index == of).unwrap();
        assert!((kept.f1 - d.point.f1).abs() < 1e-9 && (kept.f2 - d.point.f2).abs() < 1e-9);
    }
}

/// Weighted sum with 21 weights w = 1, 0.95, …, 0 on f1. Minimising
/// w x/2 + (1 − w)(e^{−x} − e^{−2})/(1 − e^{−2}) gives (closed form)
/// x(w) = clamp(ln(2(1 − w)/(w (1 − e^{−2}))), 0, 2): for w ≥ 0.7 and
/// w ≤ 0.2 it lands on a bound, so those 10 interior solves duplicate the
/// anchors and must be reported as dropped. At w = 1/2 the sum minimises
/// u + v, i.e. maximises the distance below the extremes' line, so the knee
/// is x* = ln(2/(1 − e^{−2})) = 0.838 56…. Required: 1e-6 on x(w), 1e-5 on
/// the knee.
#[test]
fn weighted_sum_front_and_knee_match_closed_form() {
    let problem = exponential_tradeoff();
    let front = pareto_front(
        &problem,
        &[1.0],
        21,
        ParetoMethod::WeightedSum,
        &ScpSettings::default(),
    )
    .unwrap();
    let x_of_w = |w: f64| (2.0 * (1.0 - w) / (w * (1.0 - E2))).ln().clamp(0.0, 2.0);
    let clipped = (1..20)
        .map(|j| x_of_w(1.0 - j as f64 / 20.0))
        .filter(|&x| x == 0.0 || x == 2.0)
        .count();
    assert_eq!(clipped, 10);
    assert_eq!(front.dropped.len(), clipped, "{:?}", front.dropped);
    assert_duplicates_of_kept(&front);
    assert_eq!(front.points.len(), 21 - clipped);
    assert_monotone_nondominated(&front);
    for p in &front.points {
        assert_eq!(p.status, ScpStatus::Converged, "{p:?}");
        let expected = x_of_w(p.parameter);
        assert!(
            (p.x[0] - expected).abs() < 1e-6,
            "w = {}: x = {}, expected {expected}",
            p.parameter,
            p.x[0]
        );
    }
    let knee = front.knee.expect("convex front has a knee");
    let x_knee = front.points[knee.position].x[0];
    let x_star = (2.0 / (1.0 - E2)).ln();
    assert!(
        (x_knee - x_star).abs() < 1e-5,
        "knee at {x_knee}, closed form {x_star}"
    );
    assert!((knee.distance - knee_distance(x_star)).abs() < 1e-5);
    assert!((front.normalisation[0].1 - 2.0).abs() < 1e-5);
    assert!((front.normalisation[1].1 - (1.0 - E2)).abs() < 1e-5);
}

/// ε-constraint with 21 bounds ε = 0, 0.1, …, 2 on f1: min e^{−x} s.t.
/// x ≤ ε gives x = ε. The knee is the grid point maximising the closed-form
/// distance: x = 0.8 (distance 0.167 54 against 0.167 15 at 0.9). Required:
/// x = ε to 1e-6 and the knee at 0.8 to 1e-6.
#[test]
fn epsilon_constraint_front_and_knee_match_closed_form() {
    let problem = exponential_tradeoff();
    let front = pareto_front(
        &problem,
        &[1.0],
        21,
        ParetoMethod::EpsilonConstraint,
        &ScpSettings::default(),
    )
    .unwrap();
    assert!(front.dropped.is_empty(), "{:?}", front.dropped);
    assert_eq!(front.points.len(), 21);
    assert_monotone_nondominated(&front);
    for (j, p) in front.points.iter().enumerate() {
        assert!((p.x[0] - 0.1 * j as f64).abs() < 1e-6, "{p:?}");
        assert!((p.parameter - 0.1 * j as f64).abs() < 1e-6);
    }
    let best = (1..20)
        .map(|j| 0.1 * j as f64)
        .max_by(|a, b| knee_distance(*a).total_cmp(&knee_distance(*b)))
        .unwrap();
    assert!((best - 0.8).abs() < 1e-12);
    let knee = front.knee.unwrap();
    assert!((front.points[knee.position].x[0] - 0.8).abs() < 1e-6);
    assert!((knee.distance - knee_distance(0.8)).abs() < 1e-6);
}

/// A non-convex front: f1 = x, f2 = 1 − x² on [0, 1] (every x Pareto
/// optimal; the front bulges away from the utopia point). A weighted sum of
/// these is concave in x, so every weight ends at an end point: the 18
/// interior solves are duplicates of the anchors and must be reported as
/// dropped. The ε-constraint method finds the interior (x = ε); no point
/// lies below the extremes' line, so there is no knee.
#[test]
fn nonconvex_front_weighted_sum_drops_duplicates_epsilon_keeps_all() {
    let bounds = Bounds::new(vec![0.0], vec![1.0]).unwrap();
    let problem = BiObjectiveProblem::new(bounds, |x| x[0], |x| 1.0 - x[0] * x[0]);
    let settings = ScpSettings::default();
    let ws = pareto_front(&problem, &[0.3], 20, ParetoMethod::WeightedSum, &settings).unwrap();
    assert_eq!(ws.points.len(), 2, "{:?}", ws.points);
    assert_eq!(ws.dropped.len(), 18);
    assert_duplicates_of_kept(&ws);
    assert!(ws.knee.is_none());
    let eps = pareto_front(
        &problem,
        &[0.3],
        11,
        ParetoMethod::EpsilonConstraint,
        &settings,
    )
    .unwrap();
    assert_eq!(eps.points.len(), 11);
    assert_monotone_nondominated(&eps);
    for (j, p) in eps.points.iter().enumerate() {
        assert!((p.x[0] - 0.1 * j as f64).abs() < 1e-6, "{p:?}");
    }
    assert!(eps.knee.is_none());
}

/// Two quadratics in 2-D with a constraint cutting the front:
/// f1 = x1² + x2², f2 = (x1 − 1)² + (x2 − 2)², x2 ≤ 1. Unconstrained, the
/// front is the segment from (0, 0) to (1, 2); with x2 ≤ 1 the part beyond
/// x2 = 1 is replaced by the projection of (1, 2) on the constraint, (1, 1).
/// The constrained anchors (by hand): min f1 at (0, 0) with f = (0, 5);
/// min f2 at (1, 1) with f = (2, 1). Required: 1e-6; every point feasible.
#[test]
fn constrained_two_variable_front() {
    let bounds = Bounds::new(vec![-3.0, -3.0], vec![3.0, 3.0]).unwrap();
    let problem = BiObjectiveProblem::new(
        bounds,
        |x| x[0] * x[0] + x[1] * x[1],
        |x| (x[0] - 1.0).powi(2) + (x[1] - 2.0).powi(2),
    )
    .subject_to(|x| x[1] - 1.0);
    for method in [ParetoMethod::WeightedSum, ParetoMethod::EpsilonConstraint] {
        let front =
            pareto_front(&problem, &[0.0, 0.0], 11, method, &ScpSettings::default()).unwrap();
        assert_monotone_nondominated(&front);
        let (a, b) = (&front.points[0], front.points.last().unwrap());
        assert!(a.f1.abs() < 1e-6 && (a.f2 - 5.0).abs() < 1e-6, "{a:?}");
        assert!(
            (b.f1 - 2.0).abs() < 1e-6 && (b.f2 - 1.0).abs() < 1e-6,
            "{b:?}"
        );
        assert!(front.points.iter().all(|p| p.max_violation <= 1e-8));
        assert!(front.knee.is_some());
        assert!(front.evaluations > 0);
    }
}

/// The knee of a hand-made front: (0, 1), (0.2, 0.3), (0.5, 0.1), (1, 0).
/// Normalised by the extremes these are unchanged; distances below u + v = 1
/// are (1 − 0.5)/√2 and (1 − 0.6)/√2, so the knee is position 1 with
/// distance 0.5/√2 (by hand).
#[test]
fn knee_of_a_hand_made_front() {
    let k = knee(&[(0.0, 1.0), (0.2, 0.3), (0.5, 0.1), (1.0, 0.0)]).unwrap();
    assert_eq!(k.position, 1);
    assert!((k.distance - 0.5 / std::f64::consts::SQRT_2).abs() < 1e-15);
    assert!(knee(&[(0.0, 1.0), (1.0, 0.0)]).is_none());
}

/// The front round-trips through JSON.
#[test]
fn front_round_trips_through_json() {
    let problem = exponential_tradeoff();
    let front = pareto_front(
        &problem,
        &[1.0],
        5,
        ParetoMethod::WeightedSum,
        &ScpSettings::default(),
    )
    .unwrap();
    let json = serde_json::to_string(&front).unwrap();
    let back: ParetoFront = serde_json::from_str(&json).unwrap();
    assert_eq!(back, front);
}
