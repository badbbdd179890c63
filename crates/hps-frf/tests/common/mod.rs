//! Model builders shared by the integration tests and the benchmark: seeded
//! random stable systems and small mechanical systems with known responses.
#![allow(dead_code)]

use std::f64::consts::PI;

use faer::{c64, Mat};
use hps_lti::{Signal, StateSpace};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn signals(prefix: &str, unit: &str, count: usize) -> Vec<Signal> {
    (0..count)
        .map(|i| Signal::new(format!("{prefix}{i}"), unit, format!("{prefix} number {i}")))
        .collect()
}

/// Uniform on [−1, 1) from the top 53 bits.
fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

/// A random stable system: `A = S − 1.5 I` with `S` of i.i.d. entries of
/// variance 1/n (eigenvalues fill the unit disc by the circular law, so the
/// real parts lie near [−2.5, −0.5]); `B`, `C`, `D` uniform on [−1, 1).
pub fn random_stable(n: usize, inputs: usize, outputs: usize, seed: u64) -> StateSpace {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let s = (3.0 / n as f64).sqrt();
    let mut mat = |r: usize, c: usize, scale: f64| {
        let mut m = Mat::zeros(r, c);
        for j in 0..c {
            for i in 0..r {
                m[(i, j)] = scale * uniform(&mut rng);
            }
        }
        m
    };
    let mut a = mat(n, n, s);
    for i in 0..n {
        a[(i, i)] -= 1.5;
    }
    let (b, c, d) = (
        mat(n, inputs, 1.0),
        mat(outputs, n, 1.0),
        mat(outputs, inputs, 1.0),
    );
    StateSpace::new(
        a,
        b,
        c,
        d,
        None,
        signals("x", "-", n),
        signals("u", "-", inputs),
        signals("y", "-", outputs),
    )
    .unwrap()
}

/// Natural frequencies (rad/s) of the fixed–free chain of [`mass_chain`]:
/// `ω_r = 2 √(k/m) sin((2r − 1) π / (2(2N + 1)))`, r = 1…N.
pub fn chain_frequencies(masses: usize, k: f64, m: f64) -> Vec<f64> {
    (1..=masses)
        .map(|r| {
            2.0 * (k / m).sqrt() * ((2 * r - 1) as f64 * PI / (2.0 * (2 * masses + 1) as f64)).sin()
        })
        .collect()
}

/// `N` masses `m` = 100 kg in a chain of springs `k` = 1e5 N/m, the first
/// tied to the base displacement `u` (m), the last free. Rayleigh damping
/// `αM + βK` (to the ground) gives `ζ = zeta` at the first and last modes and
/// a little less between. Outputs: the positions `x_1 … x_N` (m) and the base
/// spring force `k (u − x_1)` (N). States: positions then velocities.
pub fn mass_chain(masses: usize, zeta: f64) -> StateSpace {
    let (m, k) = (100.0, 1e5);
    let w = chain_frequencies(masses, k, m);
    let (w1, wn) = (w[0], w[masses - 1]);
    let alpha = 2.0 * zeta * w1 * wn / (w1 + wn);
    let beta = 2.0 * zeta / (w1 + wn);
    let n = 2 * masses;
    let stiff = |i: usize, j: usize| {
        if i == j {
            if i + 1 == masses {
                k
            } else {
                2.0 * k
            }
        } else if i.abs_diff(j) == 1 {
            -k
        } else {
            0.0
        }
    };
    let a = Mat::from_fn(n, n, |i, j| match (i < masses, j < masses) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - masses == i)),
        (false, true) => -stiff(i - masses, j) / m,
        (false, false) => {
            let (r, c) = (i - masses, j - masses);
            -(alpha * m * f64::from(u8::from(r == c)) + beta * stiff(r, c)) / m
        }
    });
    let b = Mat::from_fn(n, 1, |i, _| if i == masses { k / m } else { 0.0 });
    let c = Mat::from_fn(masses + 1, n, |i, j| {
        if i < masses {
            f64::from(u8::from(i == j))
        } else if j == 0 {
            -k
        } else {
            0.0
        }
    });
    let d = Mat::from_fn(masses + 1, 1, |i, _| if i == masses { k } else { 0.0 });
    let mut outputs = signals("x", "m", masses);
    outputs.push(Signal::new("F_base", "N", "base spring force"));
    StateSpace::new(
        a,
        b,
        c,
        d,
        None,
        signals("q", "-", n),
        vec![Signal::new("z_r", "m", "base displacement")],
        outputs,
    )
    .unwrap()
}

/// `count` identical resonators in series, `ẍ_i = ω0² (x_{i−1} − x_i) − 2ζω0 ẋ_i`,
/// `x_0 = u`, output `x_count`: `G = (ω0² / (ω0² − ω² + 2jζω0ω))^count`.
/// `A` is (numerically) defective: Jordan blocks of size `count`.
pub fn resonator_series(count: usize, omega0: f64, zeta: f64) -> StateSpace {
    let n = 2 * count;
    let w2 = omega0 * omega0;
    let mut a = Mat::zeros(n, n);
    for i in 0..count {
        a[(2 * i, 2 * i + 1)] = 1.0;
        a[(2 * i + 1, 2 * i)] = -w2;
        a[(2 * i + 1, 2 * i + 1)] = -2.0 * zeta * omega0;
        if i > 0 {
            a[(2 * i + 1, 2 * i - 2)] = w2;
        }
    }
    let b = Mat::from_fn(n, 1, |i, _| if i == 1 { w2 } else { 0.0 });
    let c = Mat::from_fn(1, n, |_, j| if j == n - 2 { 1.0 } else { 0.0 });
    StateSpace::new(
        a,
        b,
        c,
        Mat::zeros(1, 1),
        None,
        signals("q", "-", n),
        signals("u", "m", 1),
        signals("y", "m", 1),
    )
    .unwrap()
}

/// The closed form of [`resonator_series`].
pub fn resonator_series_response(count: usize, omega0: f64, zeta: f64, omega: f64) -> c64 {
    let w2 = omega0 * omega0;
    (c64::new(w2, 0.0) / c64::new(w2 - omega * omega, 2.0 * zeta * omega0 * omega))
        .powi(count as i32)
}

/// A base-excited single-DOF oscillator `m ẍ = k (u − x) − c ẋ` with a tyre
/// damper `c_t`: outputs `x` (m) and the force `k (u − x) + c_t (u̇ − ẋ)` (N),
/// so `E = [0; c_t]`.
pub fn sdof(m: f64, k: f64, c: f64, c_t: f64) -> StateSpace {
    let a = Mat::from_fn(2, 2, |i, j| [[0.0, 1.0], [-k / m, -c / m]][i][j]);
    let b = Mat::from_fn(2, 1, |i, _| [0.0, k / m][i]);
    let cm = Mat::from_fn(2, 2, |i, j| [[1.0, 0.0], [-k, -c_t]][i][j]);
    let d = Mat::from_fn(2, 1, |i, _| [0.0, k][i]);
    let e = Mat::from_fn(2, 1, |i, _| [0.0, c_t][i]);
    StateSpace::new(
        a,
        b,
        cm,
        d,
        Some(e),
        vec![
            Signal::new("x", "m", "position"),
            Signal::new("v", "m/s", "velocity"),
        ],
        vec![Signal::new("z_r", "m", "base displacement")],
        vec![
            Signal::new("x", "m", "position"),
            Signal::new("F_t", "N", "tyre force"),
        ],
    )
    .unwrap()
}

/// Closed forms of [`sdof`]: `(x/u, F/u)` at `omega` (rad/s).
pub fn sdof_response(m: f64, k: f64, c: f64, c_t: f64, omega: f64) -> (c64, c64) {
    let x = c64::new(k, 0.0) / c64::new(k - m * omega * omega, c * omega);
    let f = (c64::new(1.0, 0.0) - x) * c64::new(k, c_t * omega);
    (x, f)
}

/// A stand-in for the 3-axle half-truck (11 states): body heave and pitch,
/// three unsprung masses, and a Maxwell element (spring in series with a
/// damper, one internal state) between the intermediate and rear struts, like
/// an interconnecting conductor. Inputs: road displacement under each axle
/// (m); outputs: dynamic tyre forces (N).
pub fn three_axle_standin() -> StateSpace {
    let (ms, inertia) = (12_500.0, 31_000.0);
    let x_axle = [2.7, -1.1, -2.405];
    let mu = [350.0, 550.0, 550.0];
    let kt = [1.0e6, 2.0e6, 2.0e6];
    let (ks, cs) = (3.9e5, 1.2e4);
    let (kc, cc) = (2.0e5, 4.0e3);
    // Strut deflection s_i = L_i · y, y = (z, θ, z_u1, z_u2, z_u3).
    let l = |i: usize| {
        let mut v = [0.0; 5];
        v[0] = 1.0;
        v[1] = x_axle[i];
        v[2 + i] = -1.0;
        v
    };
    let lc: Vec<f64> = (0..5).map(|r| l(1)[r] - l(2)[r]).collect();
    let mass = [ms, inertia, mu[0], mu[1], mu[2]];
    let mut kmat = [[0.0; 5]; 5];
    let mut cmat = [[0.0; 5]; 5];
    for i in 0..3 {
        let li = l(i);
        for r in 0..5 {
            for c in 0..5 {
                kmat[r][c] += ks * li[r] * li[c] + kc * lc[r] * lc[c] * f64::from(u8::from(i == 0));
                cmat[r][c] += cs * li[r] * li[c];
            }
        }
        kmat[2 + i][2 + i] += kt[i];
    }
    let n = 11;
    let mut a = Mat::zeros(n, n);
    for r in 0..5 {
        a[(r, 5 + r)] = 1.0;
        for c in 0..5 {
            a[(5 + r, c)] = -kmat[r][c] / mass[r];
            a[(5 + r, 5 + c)] = -cmat[r][c] / mass[r];
        }
        a[(5 + r, 10)] = kc * lc[r] / mass[r];
        a[(10, r)] = kc / cc * lc[r];
    }
    a[(10, 10)] = -kc / cc;
    let b = Mat::from_fn(n, 3, |r, j| if r == 7 + j { kt[j] / mu[j] } else { 0.0 });
    let c = Mat::from_fn(3, n, |i, j| if j == 2 + i { -kt[i] } else { 0.0 });
    let d = Mat::from_fn(3, 3, |i, j| if i == j { kt[i] } else { 0.0 });
    let axles = ["F", "M", "R"];
    StateSpace::new(
        a,
        b,
        c,
        d,
        None,
        signals("q", "-", n),
        axles
            .iter()
            .map(|s| Signal::new(format!("z_r_{s}"), "m", "road displacement"))
            .collect(),
        axles
            .iter()
            .map(|s| Signal::new(format!("F_t_{s}"), "N", "dynamic tyre force"))
            .collect(),
    )
    .unwrap()
}

/// Independent reference: `C X + D + jωE` with `X` from faer's dense complex
/// LU of `(jωI − A) X = B`.
pub fn dense_reference(model: &StateSpace, omega: f64) -> Mat<c64> {
    use faer::linalg::solvers::Solve;
    let n = model.n_states();
    let cplx = |m: &Mat<f64>| Mat::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0));
    let a = model.a();
    let lhs = Mat::from_fn(n, n, |i, j| {
        c64::new(-a[(i, j)], if i == j { omega } else { 0.0 })
    });
    let x = lhs.partial_piv_lu().solve(cplx(model.b()));
    let g = cplx(model.c()) * x;
    Mat::from_fn(g.nrows(), g.ncols(), |i, j| {
        g[(i, j)] + c64::new(model.d()[(i, j)], omega * model.e()[(i, j)])
    })
}

/// `‖got − want‖_F / ‖want‖_F`.
pub fn rel_err(got: &Mat<c64>, want: &Mat<c64>) -> f64 {
    let mut num = 0.0;
    let mut den = 0.0;
    for j in 0..want.ncols() {
        for i in 0..want.nrows() {
            num += (got[(i, j)] - want[(i, j)]).norm_sqr();
            den += want[(i, j)].norm_sqr();
        }
    }
    (num / den).sqrt()
}
