//! Shared helpers of the hps-sim integration tests: the paper's vehicle, a
//! travelling sine road, the reference frequency response by a dense complex
//! solve, and least-squares fits of sampled histories.

use std::f64::consts::PI;

use faer::linalg::solvers::{Solve, SolveLstsq};
use faer::{c64, Mat};
use hps_lti::StateSpace;
use hps_model::{Model, Vehicle};
use hps_road::{AxleInputs, RampIn, RoadProfile, Speed, SpeedBump};
use hps_sim::{bump_protocol, simulate, SimResult, SimSettings};

/// The paper's fixture (d = 20 mm).
pub fn paper() -> Vehicle {
    Vehicle::from_json_str(include_str!("../../../../fixtures/saglam2016.json")).unwrap()
}

/// The paper's truck with conductor diameter `d` (m), or unconnected (`None`).
pub fn model(d: Option<f64>) -> Model {
    let v = paper();
    let v = match d {
        Some(d) => v.with_conductor_diameter(d).unwrap(),
        None => v.unconnected(),
    };
    Model::new(&v).unwrap()
}

/// A flat road under every axle (the speed, 50 km/h, does not matter).
pub fn flat_road(m: &Model) -> AxleInputs<hps_road::Flat> {
    AxleInputs::new(
        hps_road::Flat,
        Speed::from_kmh(50.0).unwrap(),
        m.axles.iter().map(|a| a.x).collect(),
        0.0,
    )
    .unwrap()
}

/// The paper's bump run (MODEL.md §3.9: H = 0.1 m, L_b = 1 m, 5 km/h, front
/// axle at the bump after 0.5 s, 4 s of settling after the rear axle).
pub fn paper_bump(model: &Model, settings: &SimSettings) -> SimResult {
    let bump = SpeedBump::new(0.1, 1.0).unwrap();
    let (road, t_end) =
        bump_protocol(model, bump, Speed::from_kmh(5.0).unwrap(), 0.5, 4.0).unwrap();
    simulate(model, &road, t_end, settings, &mut |_| {}).unwrap()
}

/// `z(x) = a sin(k x)` everywhere: at speed V the axle `x_j` behind the
/// front one (front at x = 0 when t = 0) sees `a sin(ω t − k x_j)`, ω = k V.
#[derive(Clone, Copy, Debug)]
pub struct TravellingSine {
    /// Amplitude a, m.
    pub amplitude: f64,
    /// Wavenumber k, rad/m.
    pub wavenumber: f64,
}

impl RoadProfile for TravellingSine {
    fn height_and_slope(&self, x: f64) -> (f64, f64) {
        let (s, c) = (self.wavenumber * x).sin_cos();
        (self.amplitude * s, self.amplitude * self.wavenumber * c)
    }
}

/// The road of a travelling sine of `amplitude` (m) at `freq_hz` seen at
/// `speed_mps`, faded in (raised cosine) during the first `ramp_s` seconds
/// under every axle, and the phasor of the road height under each axle once
/// faded in (`z_j(t) = Re(U_j e^{jωt})`, `U_j = −j a e^{−j k x_j}`). Returns
/// also the time from which every axle sees the full sine, s.
pub fn sine_road(
    model: &Model,
    amplitude: f64,
    freq_hz: f64,
    speed_mps: f64,
    ramp_s: f64,
) -> (AxleInputs<RampIn<TravellingSine>>, Vec<c64>, f64) {
    let k = 2.0 * PI * freq_hz / speed_mps;
    let positions: Vec<f64> = model.axles.iter().map(|a| a.x).collect();
    let phasors = positions
        .iter()
        .map(|&x| c64::new(0.0, -amplitude) * c64::cis(-k * x))
        .collect();
    // The rear axle is at −x_R on the road at t = 0: start the ramp behind it.
    let x_last = positions.iter().cloned().fold(0.0, f64::max);
    let v = Speed::from_mps(speed_mps).unwrap();
    let road = RampIn::over_duration(
        TravellingSine {
            amplitude,
            wavenumber: k,
        },
        -x_last,
        ramp_s,
        v,
    )
    .unwrap();
    let full = ramp_s + 2.0 * x_last / speed_mps;
    (
        AxleInputs::new(road, v, positions, 0.0).unwrap(),
        phasors,
        full,
    )
}

/// `G(jω) = C (jωI − A)⁻¹ B + D + jω E` by a dense complex LU (faer), p × m:
/// the reference, independent of hps-frf.
pub fn frf(ss: &StateSpace, omega: f64) -> Mat<c64> {
    let a = ss.a();
    let n = a.nrows();
    let m = Mat::from_fn(n, n, |i, j| {
        c64::new(-a[(i, j)], if i == j { omega } else { 0.0 })
    });
    let b = Mat::from_fn(n, ss.n_inputs(), |i, j| c64::new(ss.b()[(i, j)], 0.0));
    let x = m.partial_piv_lu().solve(&b);
    let c = Mat::from_fn(ss.n_outputs(), n, |i, j| c64::new(ss.c()[(i, j)], 0.0));
    let g = &c * &x;
    Mat::from_fn(g.nrows(), g.ncols(), |i, j| {
        g[(i, j)] + c64::new(ss.d()[(i, j)], omega * ss.e()[(i, j)])
    })
}

/// The output phasors `Y_i = Σ_j G_ij U_j` for input phasors `u`.
pub fn response(g: &Mat<c64>, u: &[c64]) -> Vec<c64> {
    (0..g.nrows())
        .map(|i| (0..g.ncols()).map(|j| g[(i, j)] * u[j]).sum())
        .collect()
}

/// Least-squares fit of `y(t)` on the sampled window `t ≥ t0` by a constant,
/// `cos/sin(h ω t)` for each harmonic `h` in `harmonics`, and the free
/// responses `e^{λ (t − t0)}` (real and imaginary parts) of the eigenvalues
/// `modes` (one of each conjugate pair; real ones once). Returns the phasor of
/// the first harmonic (`y ≈ Re(Y e^{j h₁ ω t})`) and the RMS residual.
pub fn fit(
    t: &[f64],
    y: &[f64],
    t0: f64,
    omega: f64,
    harmonics: &[f64],
    modes: &[c64],
) -> (c64, f64) {
    let rows: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= t0 - 1e-12).collect();
    let mut cols: Vec<Box<dyn Fn(f64) -> f64>> = vec![Box::new(|_| 1.0)];
    for &h in harmonics {
        cols.push(Box::new(move |t| (h * omega * t).cos()));
        cols.push(Box::new(move |t| (h * omega * t).sin()));
    }
    for &lam in modes {
        cols.push(Box::new(move |t| {
            ((t - t0) * lam.re).exp() * ((t - t0) * lam.im).cos()
        }));
        if lam.im > 0.0 {
            cols.push(Box::new(move |t| {
                ((t - t0) * lam.re).exp() * ((t - t0) * lam.im).sin()
            }));
        }
    }
    let mut a = Mat::from_fn(rows.len(), cols.len(), |r, c| cols[c](t[rows[r]]));
    // Unit columns keep the QR well scaled.
    let scale: Vec<f64> = (0..cols.len())
        .map(|c| {
            (0..rows.len())
                .map(|r| a[(r, c)] * a[(r, c)])
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE)
        })
        .collect();
    for c in 0..cols.len() {
        for r in 0..rows.len() {
            a[(r, c)] /= scale[c];
        }
    }
    let b = Mat::from_fn(rows.len(), 1, |r, _| y[rows[r]]);
    let x = a.qr().solve_lstsq(&b);
    let coef: Vec<f64> = (0..cols.len()).map(|c| x[(c, 0)] / scale[c]).collect();
    let mut ss = 0.0;
    for (r, &k) in rows.iter().enumerate() {
        let model: f64 = (0..cols.len())
            .map(|c| a[(r, c)] * scale[c] * coef[c])
            .sum();
        ss += (y[k] - model).powi(2);
    }
    (c64::new(coef[1], -coef[2]), (ss / rows.len() as f64).sqrt())
}

/// Eigenvalues of A with Im λ ≥ 0 (one per conjugate pair).
/// A real eigenvalue is returned with its imaginary part set to exactly 0.
pub fn upper_eigenvalues(ss: &StateSpace) -> Vec<c64> {
    let mut out = Vec::new();
    for l in ss.a().eigenvalues().unwrap() {
        if l.im.abs() <= 1e-9 * l.norm() {
            out.push(c64::new(l.re, 0.0));
        } else if l.im > 0.0 {
            out.push(l);
        }
    }
    out
}
