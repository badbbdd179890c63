//! Pareto fronts of two objectives by weighted sums or ε-constraints, with
//! dominance filtering and the knee point.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{solve, BiObjectiveProblem, OptimError, ScpSettings, ScpStatus, Solution};

/// Weight of the other objective when an anchor is refined: the anchor
/// minimising f1 is re-solved as `min (1 − δ) f̃1 + δ f̃2` (normalised by the
/// first anchors), so that a flat optimum of f1 (static load sharing of
/// connected units does not depend on d) does not give a weakly dominated end
/// point. At a smooth unique optimum it moves the anchor by only O(δ) of the
/// ranges (dimensionless).
pub const ANCHOR_WEIGHT: f64 = 1e-7;

/// Relative tolerance on each objective's range below which two points are
/// taken as equal when filtering dominated points (dimensionless).
pub const DOMINANCE_TOL: f64 = 1e-9;

/// How the points between the two anchors are generated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParetoMethod {
    /// Minimise `w (f1 − u1)/R1 + (1 − w)(f2 − u2)/R2` for weights `w`
    /// evenly spaced in `[0, 1]`, with utopia `u` and ranges `R` from the
    /// anchors. Finds only the convex hull of the front.
    WeightedSum,
    /// Minimise `f2` subject to `f1 ≤ ε` for `ε` evenly spaced between the
    /// anchors' f1. Also finds non-convex parts of the front.
    EpsilonConstraint,
}

/// One computed point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoPoint {
    /// Position in the requested sequence, `0…n_points−1`: 0 is the anchor
    /// minimising f1, `n_points − 1` the anchor minimising f2.
    pub index: usize,
    /// The weight `w` on f1 (weighted sum; 1 and 0 for the anchors, which
    /// use `1 − δ` and `δ`, see [`ANCHOR_WEIGHT`]) or the bound ε on f1
    /// (ε-constraint; the anchors' own f1; unit of f1) of this point.
    pub parameter: f64,
    /// Design (caller's units).
    pub x: Vec<f64>,
    /// First objective (its unit).
    pub f1: f64,
    /// Second objective (its unit).
    pub f2: f64,
    /// `max(0, max_i g_i)` of the common constraints (unit of g).
    pub max_violation: f64,
    /// Status of the scalarised solve.
    pub status: ScpStatus,
}

/// Why a computed point is not on the reported front.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DropReason {
    /// Another feasible point (by its `index`) is no worse in both
    /// objectives and better in one.
    Dominated {
        /// Index of a dominating point.
        by: usize,
    },
    /// Equal (within [`DOMINANCE_TOL`]) to a point with a lower index.
    Duplicate {
        /// Index of the kept point.
        of: usize,
    },
    /// Violates the constraints by more than `feasibility_tol`, or its
    /// solve ended `Infeasible` or `EvaluationFailed`.
    Infeasible,
}

/// A computed point left off the front, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DroppedPoint {
    /// The point.
    pub point: ParetoPoint,
    /// Why it was dropped.
    pub reason: DropReason,
}

/// The knee of a front.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Knee {
    /// Position in the f1-sorted point list.
    pub position: usize,
    /// Distance from the line joining the two extremes, in coordinates
    /// normalised by the extremes (both in `[0, 1]`; dimensionless).
    pub distance: f64,
}

/// Result of [`pareto_front`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParetoFront {
    /// Method used.
    pub method: ParetoMethod,
    /// Non-dominated feasible points, sorted by increasing f1 (so f2
    /// decreases).
    pub points: Vec<ParetoPoint>,
    /// Points computed but not on the front.
    pub dropped: Vec<DroppedPoint>,
    /// The point farthest from the line joining the normalised extremes,
    /// on the utopia side; `None` with fewer than three points or none on
    /// that side.
    pub knee: Option<Knee>,
    /// `[(u1, R1), (u2, R2)]`: utopia values and ranges (nadir − utopia) of
    /// the objectives from the anchors (their units); ranges are 0 when the
    /// objectives do not conflict, and then only the anchors are computed.
    pub normalisation: [(f64, f64); 2],
    /// Evaluations of the caller's function by this call (all solves and
    /// threads).
    pub evaluations: usize,
}

/// The knee of a front given as `(f1, f2)` pairs sorted by increasing f1:
/// with the first and last points as extremes, normalise
/// `u = (f1 − f1_first)/(f1_last − f1_first)`,
/// `v = (f2 − f2_last)/(f2_first − f2_last)`, and take the interior point
/// maximising `(1 − u − v)/√2`, its distance below the line `u + v = 1`.
pub fn knee(front: &[(f64, f64)]) -> Option<Knee> {
    if front.len() < 3 {
        return None;
    }
    let (a, b) = (front[0], front[front.len() - 1]);
    let du = b.0 - a.0;
    let dv = a.1 - b.1;
    if !(du > 0.0 && dv > 0.0) {
        return None;
    }
    front[1..front.len() - 1]
        .iter()
        .enumerate()
        .map(|(i, &(f1, f2))| {
            let u = (f1 - a.0) / du;
            let v = (f2 - b.1) / dv;
            (i + 1, (1.0 - u - v) / std::f64::consts::SQRT_2)
        })
        .filter(|(_, d)| *d > 0.0)
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(position, distance)| Knee { position, distance })
}

/// Evaluates the bi-objective problem at a solution into a Pareto point.
fn to_point(
    problem: &BiObjectiveProblem<'_>,
    sol: &Solution,
    index: usize,
    parameter: f64,
) -> ParetoPoint {
    let values = problem.evaluate(&sol.x);
    let (f1, f2, max_violation) = match values {
        Some(v) => (v[0], v[1], v[2..].iter().fold(0.0, |a: f64, &g| a.max(g))),
        None => (f64::NAN, f64::NAN, f64::NAN),
    };
    ParetoPoint {
        index,
        parameter,
        x: sol.x.clone(),
        f1,
        f2,
        max_violation,
        status: sol.status,
    }
}

/// Refines the anchor that minimised objective `which` (0: f1, 1: f2) by
/// minimising the normalised weighted sum with weight [`ANCHOR_WEIGHT`] on
/// the other objective, started from it. Falls back to the first solve if
/// the refinement does not end feasible.
fn refine_anchor(
    problem: &BiObjectiveProblem<'_>,
    which: usize,
    first: &Solution,
    norm: [(f64, f64); 2],
    settings: &ScpSettings,
) -> Result<Solution, OptimError> {
    if !(norm[0].1 > 0.0 && norm[1].1 > 0.0 && first.status != ScpStatus::EvaluationFailed) {
        return Ok(first.clone());
    }
    let w = if which == 0 {
        1.0 - ANCHOR_WEIGHT
    } else {
        ANCHOR_WEIGHT
    };
    let second = solve(&problem.weighted(w, norm)?, &first.x, settings)?;
    let usable = matches!(
        second.status,
        ScpStatus::Converged | ScpStatus::MaxIterations
    ) && second.max_violation <= settings.feasibility_tol;
    Ok(if usable { second } else { first.clone() })
}

/// Computes `n_points ≥ 2` points of the Pareto front of `(f1, f2)` under
/// the common constraints, from start point `x0` (in the box):
///
/// 1. anchors: minimise f1 and f2 alone from `x0`, each refined with a
///    small weight on the other objective (see [`ANCHOR_WEIGHT`]); they give
///    the utopia `u` and ranges `R` (nadir − utopia);
/// 2. the `n_points − 2` interior points by `method`, each started from the
///    straight line between the anchors' designs, solved in parallel (rayon);
/// 3. infeasible, dominated and duplicate points are dropped (and listed),
///    the rest sorted by f1, and the knee located with [`knee`].
pub fn pareto_front(
    problem: &BiObjectiveProblem<'_>,
    x0: &[f64],
    n_points: usize,
    method: ParetoMethod,
    settings: &ScpSettings,
) -> Result<ParetoFront, OptimError> {
    if n_points < 2 {
        return Err(OptimError::TooFewPoints { n_points });
    }
    settings.validate()?;
    problem.bounds().check_point(x0)?;
    let calls_before = problem.evaluations();

    let (first_a, first_b) = rayon::join(
        || solve(&problem.single(0, None), x0, settings),
        || solve(&problem.single(1, None), x0, settings),
    );
    let (first_a, first_b) = (first_a?, first_b?);
    let pa = to_point(problem, &first_a, 0, 1.0);
    let pb = to_point(problem, &first_b, n_points - 1, 0.0);
    let range = |lo: f64, hi: f64| {
        let r = hi - lo;
        let tiny = 1e-12 * lo.abs().max(hi.abs()).max(f64::MIN_POSITIVE);
        if r.is_finite() && r > tiny {
            r
        } else {
            0.0
        }
    };
    let r1 = range(pa.f1, pb.f1);
    let r2 = range(pb.f2, pa.f2);
    let (anchor_a, anchor_b) = rayon::join(
        || refine_anchor(problem, 0, &first_a, [(pa.f1, r1), (pb.f2, r2)], settings),
        || refine_anchor(problem, 1, &first_b, [(pa.f1, r1), (pb.f2, r2)], settings),
    );
    let (anchor_a, anchor_b) = (anchor_a?, anchor_b?);
    let pa = to_point(problem, &anchor_a, 0, 1.0);
    let pb = to_point(problem, &anchor_b, n_points - 1, 0.0);
    let u1 = pa.f1;
    let u2 = pb.f2;
    let r1 = range(pa.f1, pb.f1);
    let r2 = range(pb.f2, pa.f2);
    let normalisation = [(u1, r1), (u2, r2)];
    let conflict = r1 > 0.0 && r2 > 0.0 && pa.f1.is_finite() && pb.f1.is_finite();
    let interior: Vec<usize> = if conflict && n_points > 2 {
        (1..n_points - 1).collect()
    } else {
        Vec::new()
    };
    let denom = (n_points - 1) as f64;
    let interior_points: Vec<ParetoPoint> = interior
        .par_iter()
        .map(|&j| {
            let frac = j as f64 / denom;
            let mut start: Vec<f64> = anchor_a
                .x
                .iter()
                .zip(&anchor_b.x)
                .map(|(a, b)| a + frac * (b - a))
                .collect();
            problem.bounds().clamp(&mut start);
            let (scalar, parameter) = match method {
                ParetoMethod::WeightedSum => {
                    let w = 1.0 - frac;
                    (problem.weighted(w, normalisation)?, w)
                }
                ParetoMethod::EpsilonConstraint => {
                    let eps = u1 + frac * r1;
                    (problem.epsilon_constrained(eps, r1)?, eps)
                }
            };
            let sol = solve(&scalar, &start, settings)?;
            Ok(to_point(problem, &sol, j, parameter))
        })
        .collect::<Result<_, OptimError>>()?;

    let mut all = Vec::with_capacity(n_points);
    let (mut pa, mut pb) = (pa, pb);
    if method == ParetoMethod::EpsilonConstraint {
        pa.parameter = pa.f1;
        pb.parameter = pb.f1;
    }
    all.push(pa);
    all.extend(interior_points);
    all.push(pb);

    let (points, dropped) = filter_front(all, [r1, r2], settings.feasibility_tol);
    let pairs: Vec<(f64, f64)> = points.iter().map(|p| (p.f1, p.f2)).collect();
    Ok(ParetoFront {
        method,
        knee: knee(&pairs),
        points,
        dropped,
        normalisation,
        evaluations: problem.evaluations() - calls_before,
    })
}

/// Classifies candidate points of a two-objective minimisation: `None` for
/// a point on the front, else why not. `f[i]` are the objectives of point
/// `i`, `feasible[i]` whether it may be on the front, `index[i]` the label
/// reported in [`DropReason`], and `tol(i, j)` the tolerances below which the
/// objectives of points `i` and `j` count as equal. A point is dominated when
/// another feasible point is no worse in both objectives (within `tol`) and
/// better in one; of equal points the first is kept.
pub fn classify_front(
    f: &[[f64; 2]],
    feasible: &[bool],
    index: &[usize],
    tol: impl Fn(usize, usize) -> [f64; 2],
) -> Vec<Option<DropReason>> {
    let mut reasons: Vec<Option<DropReason>> = vec![None; f.len()];
    for i in 0..f.len() {
        if !feasible[i] {
            reasons[i] = Some(DropReason::Infeasible);
            continue;
        }
        for j in 0..f.len() {
            if j == i || !feasible[j] {
                continue;
            }
            let [t1, t2] = tol(i, j);
            let no_worse = f[j][0] <= f[i][0] + t1 && f[j][1] <= f[i][1] + t2;
            let better = f[j][0] < f[i][0] - t1 || f[j][1] < f[i][1] - t2;
            if no_worse && better {
                reasons[i] = Some(DropReason::Dominated { by: index[j] });
                break;
            }
            if no_worse && j < i && reasons[j].is_none() {
                reasons[i] = Some(DropReason::Duplicate { of: index[j] });
                break;
            }
        }
    }
    reasons
}

/// Splits points into the sorted non-dominated feasible front and the rest.
fn filter_front(
    all: Vec<ParetoPoint>,
    ranges: [f64; 2],
    feasibility_tol: f64,
) -> (Vec<ParetoPoint>, Vec<DroppedPoint>) {
    let tol = |r: f64, a: f64, b: f64| DOMINANCE_TOL * r.max(a.abs().max(b.abs()) * 1e-3);
    let feasible = |p: &ParetoPoint| {
        p.f1.is_finite()
            && p.f2.is_finite()
            && p.max_violation <= feasibility_tol
            && !matches!(
                p.status,
                ScpStatus::Infeasible | ScpStatus::EvaluationFailed
            )
    };
    let f: Vec<[f64; 2]> = all.iter().map(|p| [p.f1, p.f2]).collect();
    let ok: Vec<bool> = all.iter().map(feasible).collect();
    let index: Vec<usize> = all.iter().map(|p| p.index).collect();
    let reasons = classify_front(&f, &ok, &index, |i, j| {
        [
            tol(ranges[0], f[i][0], f[j][0]),
            tol(ranges[1], f[i][1], f[j][1]),
        ]
    });
    let mut points = Vec::new();
    let mut dropped = Vec::new();
    for (p, r) in all.into_iter().zip(reasons) {
        match r {
            Some(reason) => dropped.push(DroppedPoint { point: p, reason }),
            None => points.push(p),
        }
    }
    points.sort_by(|a, b| a.f1.total_cmp(&b.f1).then(b.f2.total_cmp(&a.f2)));
    (points, dropped)
}
