//! Spectral (first-order) metrics against finite differences, closed forms and
//! a time-domain simulation of a linear two-axle toy system.

use hps_metrics::{
    dls_weights, spectral_metrics, time_domain_metrics, FrequencyBand, MetricsError,
    ResponseChannel, SpectralConfig,
};
use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The weights are the gradient of the exact DLS_i = n F_i / Σ F_k at the
/// static loads: compared with central differences (step 1 N, truncation
/// O(h²/F²) ≈ 1e-10), for n = 3. Each column sums to zero (Σ_i DLS_i ≡ n).
#[test]
fn dls_weights_are_the_gradient_of_dls() {
    let f0 = [60e3, 95e3, 125e3];
    let w = dls_weights(&f0).unwrap();
    let dls = |f: &[f64; 3], i: usize| 3.0 * f[i] / f.iter().sum::<f64>();
    let h = 1.0;
    for i in 0..3 {
        for k in 0..3 {
            let (mut fp, mut fm) = (f0, f0);
            fp[k] += h;
            fm[k] -= h;
            let fd = (dls(&fp, i) - dls(&fm, i)) / (2.0 * h);
            assert!((w[i][k] - fd).abs() < 1e-8 * w[i][i].abs(), "{i}{k}");
        }
    }
    for k in 0..3 {
        let col: f64 = (0..3).map(|i| w[i][k]).sum();
        assert!(col.abs() < 1e-15 * w[0][0].abs());
    }
}

/// ISO 8608 class A at V = 25 m/s: G_z(f) = G_d(n0) n0² V / f² (m²/Hz).
const G0_N0_SQ_V: f64 = 16e-6 * 0.1 * 0.1 * 25.0;
fn road_psd(f_hz: f64) -> f64 {
    G0_N0_SQ_V / (f_hz * f_hz)
}

/// Toy linear tandem: two unsprung masses m on tyres k_t, hung from a fixed
/// body by k_s, c_s and coupled to each other by k_c. Returns the 2×2 tyre
/// force per road displacement G(jω) (N/m), G = k_t (I − k_t M⁻¹) with
/// M = (−mω² + jωc_s + k_t + k_s + k_c) I − k_c J.
struct Toy {
    m: f64,
    k_t: f64,
    k_s: f64,
    c_s: f64,
    k_c: f64,
    /// Axle delays τ_j (s).
    tau: [f64; 2],
}

impl Toy {
    fn h(&self, f_hz: f64) -> [Complex64; 2] {
        let w = TAU * f_hz;
        let a = Complex64::new(
            -self.m * w * w + self.k_t + self.k_s + self.k_c,
            w * self.c_s,
        );
        let b = Complex64::new(-self.k_c, 0.0);
        let det = a * a - b * b;
        let (inv_d, inv_o) = (a / det, -b / det);
        let g_d = self.k_t * (1.0 - self.k_t * inv_d);
        let g_o = -self.k_t * self.k_t * inv_o;
        let e: Vec<Complex64> = self
            .tau
            .iter()
            .map(|t| Complex64::from_polar(1.0, -w * t))
            .collect();
        [g_d * e[0] + g_o * e[1], g_o * e[0] + g_d * e[1]]
    }

    /// Undamped natural frequencies (Hz): in phase and anti-phase.
    fn modes_hz(&self) -> [f64; 2] {
        let k = self.k_t + self.k_s;
        [
            (k / self.m).sqrt() / TAU,
            ((k + 2.0 * self.k_c) / self.m).sqrt() / TAU,
        ]
    }
}

fn toy() -> Toy {
    Toy {
        m: 550.0,
        k_t: 2.0e6,
        k_s: 3.9e5,
        c_s: 1500.0, // ζ ≈ 0.02 for both modes: sharp peaks
        k_c: 2.0e5,
        tau: [0.0, 1.305 / 25.0],
    }
}

/// Spectral DLSC of the toy tandem equals the time-domain DLSC of a
/// synthesized Gaussian road (sum of cosines with random phases, through the
/// known complex gains) within 5 %. The time record is one period T = 100 s
/// of components at f_m = m/T, with bins of width 1/T centred on them, so the
/// sample variance of each dynamic force equals the discrete spectral sum
/// Σ A_m²|H(f_m)|²/2 exactly (A_m² = 2 G_z(f_m)/T) whatever the phases. The
/// remaining differences are, separately bounded: the discrete sum versus the
/// integral (midpoint rule, bins 0.01 Hz against half-power widths ≈ 0.4 Hz:
/// relative error ≈ (Δf/width)²/24 ≈ 3e-5, checked to 1e-4), and the
/// nonlinear DLS versus its first-order expansion (O(DLC²) with DLC ≈ 5–7 %:
/// checked to 1 %). The realisation is seeded; the first-order sum does not
/// depend on the phases at all.
#[test]
fn spectral_dlsc_matches_time_domain_simulation() {
    let sys = toy();
    let f0 = [80e3, 100e3];
    let t_rec = 100.0;
    let (m_lo, m_hi) = (50_usize, 1500_usize); // 0.5 … 15 Hz
    let band =
        FrequencyBand::new((m_lo as f64 - 0.5) / t_rec, (m_hi as f64 + 0.5) / t_rec).unwrap();

    let mut cfg = SpectralConfig::new(band);
    cfg.hints_hz = sys.modes_hz().to_vec();
    cfg.n_extra = 2;
    let spec = spectral_metrics(&f0, &cfg, road_psd, |f, h, extra| {
        let hv = sys.h(f);
        h.copy_from_slice(&hv);
        extra[0] = hv[0]; // a duplicate of axle 0's force response
        extra[1] = Complex64::new(1.0, 0.0); // the road itself
    })
    .unwrap();
    assert!(spec.status.converged);

    // Extra channels: the duplicate reproduces axle 0 exactly; the road
    // displacement variance is ∫ G_z df = G0 n0² V (1/f_min − 1/f_max).
    assert!(rel(spec.extra[0].variance, spec.axles[0].force_variance_n2) < 1e-12);
    let road_var = G0_N0_SQ_V * (1.0 / band.f_min_hz() - 1.0 / band.f_max_hz());
    assert!(rel(spec.extra[1].variance, road_var) < 1e-8);

    // Time-domain synthesis at 100 Hz: e^{j2π f_m t_n} = E[(m n) mod N].
    let n_s = 10_000_usize;
    let table: Vec<Complex64> = (0..n_s)
        .map(|q| Complex64::from_polar(1.0, TAU * q as f64 / n_s as f64))
        .collect();
    let w = dls_weights(&f0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2016);
    let mut forces = vec![vec![0.0; n_s]; 2];
    let (mut var_f, mut var_dls) = ([0.0; 2], [0.0; 2]);
    for m in m_lo..=m_hi {
        let f = m as f64 / t_rec;
        let amp = (2.0 * road_psd(f) / t_rec).sqrt();
        let phase = Complex64::from_polar(1.0, TAU * rng.random::<f64>());
        let hv = sys.h(f);
        let c = [amp * hv[0] * phase, amp * hv[1] * phase];
        for i in 0..2 {
            var_f[i] += 0.5 * (amp * hv[i].norm()).powi(2);
            let dls = w[i][0] * hv[0] + w[i][1] * hv[1];
            var_dls[i] += 0.5 * (amp * dls.norm()).powi(2);
        }
        for (n, e) in (0..n_s).map(|n| (n, table[(m * n) % n_s])) {
            forces[0][n] += (c[0] * e).re;
            forces[1][n] += (c[1] * e).re;
        }
    }
    for i in 0..2 {
        forces[i].iter_mut().for_each(|v| *v += f0[i]);
    }
    let td = time_domain_metrics(&forces, &f0).unwrap();

    for i in 0..2 {
        let sp = &spec.axles[i];
        // Synthesis check: sample σ_F equals the discrete sum (exact up to
        // round-off).
        assert!(rel(td.axles[i].std_force_n, var_f[i].sqrt()) < 1e-9);
        // Discrete sum vs adaptive integral (midpoint-rule error only).
        assert!(rel(var_f[i], sp.force_variance_n2) < 1e-4, "{i}");
        assert!(rel(var_dls[i], sp.dls_variance) < 1e-4, "{i}");
        // Nonlinear DLS vs first-order expansion, same realisation.
        assert!(rel(td.axles[i].dlsc, var_dls[i].sqrt()) < 0.01, "{i}");
        // The required agreement: spectral vs time domain within 5 %.
        assert!(
            rel(sp.dlsc, td.axles[i].dlsc) < 0.05,
            "axle {i}: spectral {} vs time {}",
            sp.dlsc,
            td.axles[i].dlsc
        );
        // Force DLC is linear: only the midpoint-rule error remains.
        assert!(rel(sp.dlc, td.axles[i].dlc) < 1e-4);
        assert!((sp.dlsc_percent - 100.0 * sp.dlsc).abs() < 1e-12);
    }
    // The toy is a real load-sharing case: DLSC of a few per cent.
    assert!((0.01..0.2).contains(&spec.max_dlsc), "{}", spec.max_dlsc);
}

/// Two identical, uncoupled axles with no delay move identically, so
/// f_1 = f_2 and δDLS_i = n f (S0 − n F0)/S0² = 0 for equal static loads
/// (limit case): DLSC vanishes while DLC does not.
#[test]
fn in_phase_equal_axles_have_zero_spectral_dlsc() {
    let sys = Toy {
        k_c: 0.0,
        tau: [0.0, 0.0],
        ..toy()
    };
    let cfg = SpectralConfig::new(FrequencyBand::new(0.5, 20.0).unwrap());
    let s = spectral_metrics(&[90e3, 90e3], &cfg, road_psd, |f, h, _| {
        h.copy_from_slice(&sys.h(f));
    })
    .unwrap();
    for ax in &s.axles {
        assert!(ax.dlsc < 1e-9 * ax.dlc, "{} {}", ax.dlsc, ax.dlc);
        assert!(ax.dlc > 1e-3);
    }
}

/// A flat PSD and a flat unit response: σ²_F = G (f_max − f_min), and with
/// H = (1, 0) the DLS variance is w_00² G (f_max − f_min) (closed form).
#[test]
fn flat_spectrum_gives_closed_form_variances() {
    let f0 = [50e3, 150e3];
    let (g, lo, hi) = (2.0e-6, 1.0, 11.0);
    let cfg = SpectralConfig::new(FrequencyBand::new(lo, hi).unwrap());
    let s = spectral_metrics(
        &f0,
        &cfg,
        |_| g,
        |_, h, _| {
            h[0] = Complex64::new(0.0, 3.0e5); // N/m, phase irrelevant
        },
    )
    .unwrap();
    let w00 = 2.0 * (200e3 - 50e3) / (200e3_f64 * 200e3);
    let var_f = 9.0e10 * g * (hi - lo);
    assert!(rel(s.axles[0].force_variance_n2, var_f) < 1e-13);
    assert_eq!(s.axles[1].force_variance_n2, 0.0);
    assert!(rel(s.axles[0].dls_variance, w00 * w00 * var_f) < 1e-13);
    // n = 2: both axles share the DLS variance.
    assert!(rel(s.axles[1].dls_variance, s.axles[0].dls_variance) < 1e-13);
    assert!(s.status.converged);
}

#[test]
fn invalid_spectral_input_is_reported() {
    assert_eq!(
        FrequencyBand::new(5.0, 5.0),
        Err(MetricsError::InvalidBand { lo: 5.0, hi: 5.0 })
    );
    assert!(FrequencyBand::new(-1.0, 5.0).is_err());
    let cfg = SpectralConfig::new(FrequencyBand::new(1.0, 10.0).unwrap());
    let ok = |_: f64, h: &mut [Complex64], _: &mut [Complex64]| h[0] = Complex64::new(1.0, 0.0);
    assert_eq!(
        spectral_metrics(&[1e4], &cfg, |_| 1.0, ok).unwrap_err(),
        MetricsError::TooFewAxles { n: 1 }
    );
    assert_eq!(
        spectral_metrics(&[1e4, 0.0], &cfg, |_| 1.0, ok).unwrap_err(),
        MetricsError::NonPositiveStaticLoad {
            axle: 1,
            value: 0.0
        }
    );
    assert!(matches!(
        spectral_metrics(&[1e4, 1e4], &cfg, |_| -1.0, ok),
        Err(MetricsError::InvalidRoadPsd { value, .. }) if value == -1.0
    ));
    let nan =
        |_: f64, h: &mut [Complex64], _: &mut [Complex64]| h[1] = Complex64::new(f64::NAN, 0.0);
    assert!(matches!(
        spectral_metrics(&[1e4, 1e4], &cfg, |_| 1.0, nan),
        Err(MetricsError::NonFiniteResponse {
            channel: ResponseChannel::Axle(1),
            ..
        })
    ));
}

/// Two uncorrelated sources, closed form: with a flat PSD G and constant
/// responses h_a, h_b per source, every variance is the sum over the
/// sources, σ²_F,i = (|h_a,i|² + |h_b,i|²) G (f_max − f_min), and so is the
/// DLS variance (weights from `dls_weights`); no source is an error.
#[test]
fn uncorrelated_sources_add_their_variances() {
    let f0 = [80e3, 120e3];
    let (g, lo, hi) = (3.0e-6, 1.0, 9.0);
    let ha = [Complex64::new(2e5, 1e5), Complex64::new(-5e4, 0.0)];
    let hb = [Complex64::new(0.0, 7e4), Complex64::new(3e4, -2e4)];
    let cfg = SpectralConfig {
        n_sources: 2,
        ..SpectralConfig::new(FrequencyBand::new(lo, hi).unwrap())
    };
    let s = spectral_metrics(
        &f0,
        &cfg,
        |_| g,
        |_, h, _| {
            h[..2].copy_from_slice(&ha);
            h[2..].copy_from_slice(&hb);
        },
    )
    .unwrap();
    let w = dls_weights(&f0).unwrap();
    for i in 0..2 {
        let var_f = (ha[i].norm_sqr() + hb[i].norm_sqr()) * g * (hi - lo);
        assert!(rel(s.axles[i].force_variance_n2, var_f) < 1e-12);
        let dls = |h: &[Complex64; 2]| (h[0] * w[i][0] + h[1] * w[i][1]).norm_sqr();
        let var_dls = (dls(&ha) + dls(&hb)) * g * (hi - lo);
        assert!(rel(s.axles[i].dls_variance, var_dls) < 1e-12);
    }
    let none = SpectralConfig {
        n_sources: 0,
        ..cfg.clone()
    };
    assert_eq!(
        spectral_metrics(&f0, &none, |_| g, |_, _, _| {}).unwrap_err(),
        MetricsError::NoSources
    );
}
