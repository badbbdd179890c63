//! Closing ports with a frequency-dependent impedance (the LFT of
//! `hps_frf::ports`), each test against an independent reference with an
//! explicit tolerance: a closed-loop state space eliminated by hand and
//! evaluated by the dense LU of `hps_frf::evaluate_at`, the open-loop
//! response, or the documented error.

mod common;

use std::sync::Arc;

use common::*;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use hps_frf::*;
use hps_lti::{Signal, StateSpace};

/// The augmented test model: 3 ordinary inputs and outputs plus 2 ports,
/// with the port indices interleaved with the others and not in order.
const PORTS: [(usize, usize); 2] = [(3, 1), (0, 4)];
/// Non-port inputs and outputs of that model, in model order.
const KEPT_INPUTS: [usize; 3] = [1, 2, 4];
const KEPT_OUTPUTS: [usize; 3] = [0, 2, 3];

/// A random well-conditioned model (`random_stable`, so `D` and in
/// particular `D_qw` are dense) with 5 inputs and 5 outputs, and `E` nonzero
/// in the rows and columns that are not ports (a derivative feedthrough of
/// the ordinary signals, which passes through the closure unchanged).
fn augmented(seed: u64) -> StateSpace {
    let base = random_stable(24, 5, 5, seed);
    let e = Mat::from_fn(5, 5, |i, j| {
        if KEPT_OUTPUTS.contains(&i) && KEPT_INPUTS.contains(&j) {
            0.01 * (1.0 + i as f64 - 0.5 * j as f64)
        } else {
            0.0
        }
    });
    StateSpace::new(
        base.a().clone(),
        base.b().clone(),
        base.c().clone(),
        base.d().clone(),
        Some(e),
        base.states().to_vec(),
        base.inputs().to_vec(),
        base.outputs().to_vec(),
    )
    .unwrap()
}

/// Rows `rows` and columns `cols` of `m`.
fn pick(m: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

fn all(n: usize) -> Vec<usize> {
    (0..n).collect()
}

/// The blocks of the augmented model split by the ports.
struct Blocks {
    a: Mat<f64>,
    b_u: Mat<f64>,
    b_w: Mat<f64>,
    c_y: Mat<f64>,
    c_q: Mat<f64>,
    d_yu: Mat<f64>,
    d_yw: Mat<f64>,
    d_qu: Mat<f64>,
    d_qw: Mat<f64>,
    e_yu: Mat<f64>,
    states: Vec<Signal>,
    inputs: Vec<Signal>,
    outputs: Vec<Signal>,
}

fn blocks(model: &StateSpace) -> Blocks {
    let n = all(model.n_states());
    let w: Vec<usize> = PORTS.iter().map(|p| p.0).collect();
    let q: Vec<usize> = PORTS.iter().map(|p| p.1).collect();
    let (u, y) = (&KEPT_INPUTS[..], &KEPT_OUTPUTS[..]);
    Blocks {
        a: model.a().clone(),
        b_u: pick(model.b(), &n, u),
        b_w: pick(model.b(), &n, &w),
        c_y: pick(model.c(), y, &n),
        c_q: pick(model.c(), &q, &n),
        d_yu: pick(model.d(), y, u),
        d_yw: pick(model.d(), y, &w),
        d_qu: pick(model.d(), &q, u),
        d_qw: pick(model.d(), &q, &w),
        e_yu: pick(model.e(), y, u),
        states: model.states().to_vec(),
        inputs: u.iter().map(|&j| model.inputs()[j].clone()).collect(),
        outputs: y.iter().map(|&i| model.outputs()[i].clone()).collect(),
    }
}

fn diag(values: &[f64]) -> Mat<f64> {
    Mat::from_fn(values.len(), values.len(), |i, j| {
        if i == j {
            values[i]
        } else {
            0.0
        }
    })
}

/// The closure of [`PORTS`] with the given impedances.
fn closure(deltas: Vec<PortDelta>) -> PortClosure {
    PortClosure::new(
        PORTS
            .iter()
            .zip(deltas)
            .map(|(&(input, output), delta)| Port {
                input,
                output,
                delta,
            })
            .collect(),
    )
    .unwrap()
}

/// Frequencies for the comparisons, rad/s: 0, a negative one and a
/// logarithmic sweep over six decades around the poles (|λ| ≈ 0.5 … 2.5).
fn omegas() -> Vec<f64> {
    let mut w: Vec<f64> = (0..=240)
        .map(|k| 10f64.powf(-3.0 + 6.0 * k as f64 / 240.0))
        .collect();
    w.extend([0.0, -1.3]);
    w
}

/// Compares the closed evaluator with the dense LU of the hand-built closed
/// model at every frequency: `‖got − want‖_F ≤ tol (‖want‖_F + ‖G_aug‖_F)`,
/// the natural scale being the size of the blocks the LFT combines.
fn compare(ev: &FrfEvaluator, augmented: &StateSpace, reference: &StateSpace, tol: f64) {
    assert_eq!(ev.outputs(), reference.outputs());
    assert_eq!(ev.inputs(), reference.inputs());
    let mut g = Mat::zeros(3, 3);
    let mut scratch = ev.scratch();
    for w in omegas() {
        ev.eval_with(w, &mut g, &mut scratch).unwrap();
        let want = evaluate_at(reference, w).unwrap();
        let scale = want.norm_l2() + evaluate_at(augmented, w).unwrap().norm_l2();
        let err = (&g - &want).norm_l2();
        assert!(
            err <= tol * scale,
            "error {err:e} at ω = {w} rad/s (scale {scale:e}, {} kernel)",
            ev.method()
        );
    }
}

#[test]
fn constant_real_impedance_matches_the_algebraically_closed_state_space() {
    // Reference: the closed loop eliminated by hand. With w = −Δ q and
    // q = C_q x + D_qu u + D_qw w, q = N (C_q x + D_qu u), N = (I + D_qw Δ)⁻¹,
    // so A − B_w Δ N C_q, B_u − B_w Δ N D_qu, C_y − D_yw Δ N C_q,
    // D_yu − D_yw Δ N D_qu and E_yu, evaluated by evaluate_at (dense LU), to
    // 1e-10 of the natural scale at 243 frequencies, for each kernel.
    let model = augmented(3);
    let deltas = [0.35, -0.6];
    let bl = blocks(&model);
    let dl = diag(&deltas);
    let eye = Mat::<f64>::identity(2, 2);
    let lu = (&eye + &bl.d_qw * &dl).partial_piv_lu();
    let n_cq = lu.solve(&bl.c_q);
    let n_dqu = lu.solve(&bl.d_qu);
    let reference = StateSpace::new(
        &bl.a - &bl.b_w * &dl * &n_cq,
        &bl.b_u - &bl.b_w * &dl * &n_dqu,
        &bl.c_y - &bl.d_yw * &dl * &n_cq,
        &bl.d_yu - &bl.d_yw * &dl * &n_dqu,
        Some(bl.e_yu.clone()),
        bl.states.clone(),
        bl.inputs.clone(),
        bl.outputs.clone(),
    )
    .unwrap();
    let c = closure(
        deltas
            .iter()
            .map(|&d| Arc::new(move |_: f64| c64::new(d, 0.0)) as PortDelta)
            .collect(),
    );
    for first_method in [FrfMethod::Modal, FrfMethod::Hessenberg, FrfMethod::Dense] {
        let options = FrfOptions {
            first_method,
            ..FrfOptions::default()
        };
        let ev = FrfEvaluator::with_ports(&model, &c, &options).unwrap();
        assert_eq!(ev.method(), first_method);
        assert_eq!(ev.verification().closed_ports, 2);
        let kappa = ev.verification().port_loop_condition;
        assert!((1.0..1e3).contains(&kappa), "loop condition {kappa}");
        compare(&ev, &model, &reference, 1e-10);
    }
}

#[test]
fn first_order_impedance_matches_the_closed_state_space_with_one_state_per_port() {
    // Reference: δ_k(ω) = g_k a_k / (jω + a_k) is the port state
    // ξ̇_k = −a_k ξ_k + a_k q_k with w_k = −g_k ξ_k, so the closed loop has
    // states [x; ξ]: A_cl = [A, −B_w G; a C_q, −a − a D_qw G],
    // B_cl = [B_u; a D_qu], C_cl = [C_y, −D_yw G], D_cl = D_yu, E_cl = E_yu
    // (G = diag g, a = diag a_k). The two ports are coupled through the dense
    // G_qw of a random model. Dense LU of that model (evaluate_at), 1e-10 of
    // the natural scale at 243 frequencies; also through a grid sweep.
    let model = augmented(5);
    let (gain, corner) = ([0.4, -0.25], [0.8, 6.0]);
    let bl = blocks(&model);
    let n = model.n_states();
    let (gm, am) = (diag(&gain), diag(&corner));
    let top_right = -(&bl.b_w * &gm);
    let bottom_left = &am * &bl.c_q;
    let bottom_right = -(&am + &am * &bl.d_qw * &gm);
    let b_bottom = &am * &bl.d_qu;
    let c_right = -(&bl.d_yw * &gm);
    let a_cl = Mat::from_fn(n + 2, n + 2, |i, j| match (i < n, j < n) {
        (true, true) => bl.a[(i, j)],
        (true, false) => top_right[(i, j - n)],
        (false, true) => bottom_left[(i - n, j)],
        (false, false) => bottom_right[(i - n, j - n)],
    });
    let b_cl = Mat::from_fn(n + 2, 3, |i, j| {
        if i < n {
            bl.b_u[(i, j)]
        } else {
            b_bottom[(i - n, j)]
        }
    });
    let c_cl = Mat::from_fn(3, n + 2, |i, j| {
        if j < n {
            bl.c_y[(i, j)]
        } else {
            c_right[(i, j - n)]
        }
    });
    let mut states = bl.states.clone();
    states.extend((0..2).map(|k| Signal::new(format!("xi{k}"), "-", "port state")));
    let reference = StateSpace::new(
        a_cl,
        b_cl,
        c_cl,
        bl.d_yu.clone(),
        Some(bl.e_yu.clone()),
        states,
        bl.inputs.clone(),
        bl.outputs.clone(),
    )
    .unwrap();
    let c = closure(
        gain.iter()
            .zip(corner)
            .map(|(&g, a)| {
                Arc::new(move |w: f64| c64::new(g * a, 0.0) / c64::new(a, w)) as PortDelta
            })
            .collect(),
    );
    for first_method in [FrfMethod::Modal, FrfMethod::Hessenberg, FrfMethod::Dense] {
        let options = FrfOptions {
            first_method,
            ..FrfOptions::default()
        };
        let ev = FrfEvaluator::with_ports(&model, &c, &options).unwrap();
        assert_eq!(ev.method(), first_method);
        compare(&ev, &model, &reference, 1e-10);
    }
    // The same through a sweep on a grid, and through the batch function.
    let grid = FrequencyGrid::log_hz(1e-3, 100.0, 120).unwrap();
    let ev = FrfEvaluator::for_grid_with_ports(&model, &c, &grid, &FrfOptions::default()).unwrap();
    let r = ev.sweep(&grid).unwrap();
    assert_eq!(r.closed_ports(), 2);
    assert_eq!(r.outputs(), reference.outputs());
    for (k, &w) in r.omega().iter().enumerate() {
        let want = evaluate_at(&reference, w).unwrap();
        let scale = want.norm_l2() + evaluate_at(&model, w).unwrap().norm_l2();
        for o in 0..3 {
            for i in 0..3 {
                let err = (r.get(o, i)[k] - want[(o, i)]).norm();
                assert!(err <= 1e-10 * scale, "({o}, {i}) at {w} rad/s: {err:e}");
            }
        }
    }
    let plain = random_stable(10, 2, 2, 1);
    let many = sweep_many_closed(&[(&plain, None), (&model, Some(&c))], &grid).unwrap();
    assert_eq!(many[0], sweep(&plain, &grid).unwrap());
    assert_eq!(many[0].closed_ports(), 0);
    assert_eq!(many[1], r);
}

#[test]
fn zero_impedance_gives_exactly_the_open_loop_non_port_response() {
    // Reference: with δ ≡ 0 the LFT is G_yu − G_yw · 0 · … = G_yu, so the
    // closed sweep must equal (bit for bit) the rows and columns of the
    // plain sweep of the same model that are not ports; same kernel, same
    // signals in the same order.
    let model = augmented(9);
    let zero = closure(vec![
        Arc::new(|_: f64| c64::new(0.0, 0.0)) as PortDelta,
        Arc::new(|_: f64| c64::new(0.0, 0.0)) as PortDelta,
    ]);
    let grid = FrequencyGrid::log_hz(1e-2, 50.0, 80).unwrap();
    let options = FrfOptions::default();
    let closed = FrfEvaluator::for_grid_with_ports(&model, &zero, &grid, &options)
        .unwrap()
        .sweep(&grid)
        .unwrap();
    let open = sweep_with(&model, &grid, &options).unwrap();
    assert_eq!(closed.method(), open.method());
    assert_eq!(closed.closed_ports(), 2);
    assert_eq!(open.closed_ports(), 0);
    let names = |s: &[Signal]| s.iter().map(|s| s.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(closed.inputs()), ["u1", "u2", "u4"]);
    assert_eq!(names(closed.outputs()), ["y0", "y2", "y3"]);
    for (o, &oo) in KEPT_OUTPUTS.iter().enumerate() {
        for (i, &ii) in KEPT_INPUTS.iter().enumerate() {
            assert_eq!(closed.get(o, i), open.get(oo, ii), "entry ({o}, {i})");
        }
    }
    // An empty closure is the plain evaluator.
    let none = PortClosure::new(vec![]).unwrap();
    let ev = FrfEvaluator::for_grid_with_ports(&model, &none, &grid, &options).unwrap();
    assert_eq!(ev.sweep(&grid).unwrap(), open);
}

/// A 2-input, 2-output static model `G = D` (no states).
fn static_model(d: [[f64; 2]; 2]) -> StateSpace {
    let s = |n: &str| Signal::new(n, "-", n);
    StateSpace::new(
        Mat::zeros(0, 0),
        Mat::zeros(0, 2),
        Mat::zeros(2, 0),
        Mat::from_fn(2, 2, |i, j| d[i][j]),
        None,
        vec![],
        vec![s("u"), s("w")],
        vec![s("y"), s("q")],
    )
    .unwrap()
}

#[test]
fn bad_closures_and_singular_loops_give_typed_errors() {
    // Reference: each closure violates exactly one documented rule; the
    // singular loop is exact (1 + D_qw δ = 1 + 2 · (−0.5) = 0 in floating
    // point), and a NaN impedance is reported with its port.
    let model = augmented(3);
    let one = |_: f64| c64::new(1.0, 0.0);
    let options = FrfOptions::default();
    let build = |ports: Vec<Port>| {
        PortClosure::new(ports).and_then(|c| FrfEvaluator::with_ports(&model, &c, &options))
    };
    let e = build(vec![Port::new(1, 0, one), Port::new(5, 2, one)]).unwrap_err();
    assert_eq!(
        e,
        FrfError::PortInputOutOfRange {
            port: 1,
            input: 5,
            n_inputs: 5
        }
    );
    assert!(e.to_string().contains("input index 5"), "{e}");
    let e = build(vec![Port::new(0, 7, one)]).unwrap_err();
    assert_eq!(
        e,
        FrfError::PortOutputOutOfRange {
            port: 0,
            output: 7,
            n_outputs: 5
        }
    );
    let e = build(vec![
        Port::new(2, 0, one),
        Port::new(1, 1, one),
        Port::new(2, 3, one),
    ])
    .unwrap_err();
    assert_eq!(
        e,
        FrfError::PortInputReused {
            input: 2,
            first: 0,
            second: 2
        }
    );
    assert!(e.to_string().contains("input index 2"), "{e}");
    let e = build(vec![Port::new(0, 4, one), Port::new(1, 4, one)]).unwrap_err();
    assert_eq!(
        e,
        FrfError::PortOutputReused {
            output: 4,
            first: 0,
            second: 1
        }
    );
    // The batch function names the model.
    let bad = PortClosure::new(vec![Port::new(9, 0, one)]).unwrap();
    let grid = FrequencyGrid::log_hz(0.1, 1.0, 3).unwrap();
    let e = sweep_many_closed(&[(&model, None), (&model, Some(&bad))], &grid).unwrap_err();
    assert!(
        matches!(&e, FrfError::InModel { index: 1, source }
            if matches!(**source, FrfError::PortInputOutOfRange { input: 9, .. })),
        "{e}"
    );

    // Exactly singular loop at every frequency.
    let st = static_model([[1.0, 3.0], [0.5, 2.0]]);
    let c = PortClosure::new(vec![Port::new(1, 1, |_| c64::new(-0.5, 0.0))]).unwrap();
    let ev = FrfEvaluator::with_ports(&st, &c, &options).unwrap();
    let mut g = Mat::zeros(1, 1);
    assert_eq!(
        ev.eval(2.0, &mut g).unwrap_err(),
        FrfError::PortLoopSingular {
            omega: 2.0,
            port: 0
        }
    );
    assert!(ev.verification().port_loop_condition.is_infinite());
    // Away from singular it is the scalar LFT G_yu − G_yw δ G_qu / (1 + G_qw δ)
    // = 1 − 3 δ 0.5 / (1 + 2 δ), to 1e-15.
    let c = PortClosure::new(vec![Port::new(1, 1, |w| c64::new(0.0, w))]).unwrap();
    let ev = FrfEvaluator::with_ports(&st, &c, &options).unwrap();
    ev.eval(2.0, &mut g).unwrap();
    let d = c64::new(0.0, 2.0);
    let want = 1.0 - 3.0 * d * 0.5 / (1.0 + 2.0 * d);
    assert!(
        (g[(0, 0)] - want).norm() <= 1e-15,
        "{} vs {want}",
        g[(0, 0)]
    );
    // Its loop condition, checked at ω = 1 rad/s (a static model without a
    // grid), is the cancellation factor (1 + |2j|) / |1 + 2j| = 3 / √5.
    let kappa = ev.verification().port_loop_condition;
    assert!((kappa - 3.0 / 5f64.sqrt()).abs() <= 1e-14, "{kappa}");
    // Every input and output a port: an empty closed response, no panic.
    let c = PortClosure::new(vec![
        Port::new(1, 0, |_| c64::new(0.1, 0.0)),
        Port::new(0, 1, |_| c64::new(0.2, 0.0)),
    ])
    .unwrap();
    let ev = FrfEvaluator::with_ports(&st, &c, &options).unwrap();
    assert!(ev.inputs().is_empty() && ev.outputs().is_empty());
    assert!(ev.sweep(&grid).unwrap().as_slice().is_empty());
    // A non-finite impedance.
    let c = PortClosure::new(vec![Port::new(1, 1, |w| c64::new(1.0 / (w - 3.0), 0.0))]).unwrap();
    let ev = FrfEvaluator::with_ports(&st, &c, &options).unwrap();
    let e = ev.eval(3.0, &mut g).unwrap_err();
    assert!(
        matches!(e, FrfError::PortDeltaNotFinite { port: 0, omega, .. } if omega == 3.0),
        "{e}"
    );
    // The wrong output shape names the closed size.
    let mut wrong = Mat::zeros(2, 2);
    assert_eq!(
        ev.eval(1.0, &mut wrong).unwrap_err(),
        FrfError::OutputShape {
            rows: 2,
            cols: 2,
            expected_rows: 1,
            expected_cols: 1
        }
    );
}

#[test]
fn closed_evaluator_is_sync_and_closures_are_shareable() {
    // Reference: the compiler (Send + Sync + Clone bounds), then the same
    // evaluator used from two threads must give bit-identical results to
    // the calling thread's; Debug shows the indices.
    fn assert_sync<T: Sync + Send>() {}
    fn assert_clone<T: Clone>() {}
    assert_sync::<FrfEvaluator>();
    assert_sync::<PortClosure>();
    assert_sync::<Port>();
    assert_clone::<PortClosure>();
    let model = augmented(3);
    let c = closure(vec![
        Arc::new(|w: f64| c64::new(0.1, 0.02 * w)) as PortDelta,
        Arc::new(|w: f64| c64::new(0.3 / (1.0 + w * w), 0.0)) as PortDelta,
    ]);
    let text = format!("{c:?}");
    assert!(
        text.contains("input: 3") && text.contains("output: 4"),
        "{text}"
    );
    let ev = FrfEvaluator::with_ports(&model, &c.clone(), &FrfOptions::default()).unwrap();
    let at = |w: f64| {
        let mut g = Mat::zeros(3, 3);
        ev.eval(w, &mut g).unwrap();
        g
    };
    let here = [at(0.5), at(5.0)];
    let there = std::thread::scope(|s| {
        let h: Vec<_> = [0.5, 5.0].map(|w| s.spawn(move || at(w))).into();
        h.into_iter().map(|h| h.join().unwrap()).collect::<Vec<_>>()
    });
    assert_eq!(here.to_vec(), there);
}
