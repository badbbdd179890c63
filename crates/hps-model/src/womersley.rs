//! Frequency-dependent series impedance of a laminar oil line (Womersley flow).
//!
//! A hose or pipe of diameter `d` and length `L` carrying an incompressible
//! Newtonian oil (density `ρ`, dynamic viscosity `μ`, kinematic viscosity
//! `ν = μ/ρ`) in fully developed laminar oscillating flow has the series
//! impedance `Z(jω) = Δp/q` (Womersley 1955; Brown 1962)
//!
//! ```text
//! Z(jω)/R_c = (j α²/8) / (1 − 2 J1(β) / (β J0(β)))      β = α·√(−j) = α e^{−jπ/4}
//!           = (β²/8) · J0(β) / J2(β)                    (since J0 + J2 = 2 J1/β)
//! ```
//!
//! with the Womersley number `α = r √(ω/ν)` (`r = d/2`), the Hagen–Poiseuille
//! resistance `R_c = 128 μ L / (π d⁴)` and the plug-flow inertance
//! `I_c = ρ L / A_c`, `A_c = π d²/4`, so that `I_c ω / R_c = α²/8`.
//! The ratio `Z/R_c` depends on `α` alone: one function (and one fitted
//! weighting set, below) serves every diameter (`d` = 5–50 mm and beyond) and
//! every oil; only the conversion `α ↔ ω` and the scale `R_c` carry the
//! geometry and the fluid.
//!
//! Limits:
//! * `α → 0`: `Z/R_c = 1 + j α²/6 + α⁴/1152 + O(α⁶)`, i.e. `R_c + jω (4/3) I_c`
//!   (the parabolic profile carries 4/3 of the plug-flow kinetic energy).
//! * `α → ∞` (from the Hankel expansion, `J_ν ≈ H¹_ν/2` because `Im β < 0`;
//!   the neglected `H²_ν` part is smaller by `e^{−√2 α}`):
//!   ```text
//!   Z/R_c = −1/(8w²) + j/(4w) + 3/8 − (15/32) j w − (15/32) w² + …,   w = 1/β
//!   Re Z/R_c = α/(4√2) + 3/8 + 15√2/(64 α) + O(α⁻³)
//!   Im Z/R_c = α²/8 + α/(4√2) − 15√2/(64 α) − 15/(32 α²) + O(α⁻³)
//!   ```
//!   so the resistance grows like `α/(4√2)` (boundary-layer friction,
//!   relative correction `(3√2/2)/α`) and the inertance tends to `I_c`
//!   (relative correction `√2/α`).
//!
//! [`impedance_ratio`] evaluates the exact expression in the `J0/J2` form,
//! which has no cancellation at small `α`, on three branches:
//! * `α ≤` [`SERIES_ALPHA_MAX`] (= 1): the power series of `J0(β)` and
//!   `8 J2(β)/β²` in `t = jα²/4` (both entire, all terms small here);
//! * [`SERIES_ALPHA_MAX`] `< α <` [`ASYMPTOTIC_ALPHA_MIN`] (= 35): `J0` and
//!   `J2` of complex argument from `complex_bessel` (Amos, ACM TOMS 644);
//! * `α ≥` [`ASYMPTOTIC_ALPHA_MIN`]: the Hankel asymptotic series
//!   `Z/R_c = (j α²/8) P0(β)/P2(β)`, `P_ν(β) = Σ_k j^k a_k(ν) β^{−k}`,
//!   `a_k(ν) = Π_{i=1..k} (4ν² − (2i−1)²) / (k! 8^k)`, summed to machine
//!   precision. At `α = 35` the neglected `H²` part is `≈ 3e−22` relative and
//!   the series reaches `1e−17` after about 20 terms. Unscaled `J_ν(β)` grows
//!   like `e^{α/√2}` and would overflow near `α ≈ 1000` (the middle branch
//!   scales it away, but it gets slower and, beyond `|β| ≈ 3e4`, less
//!   accurate). This branch is good for any `α` until `α²` overflows.
//!
//! The relative error is below `1e−15` against 50-digit mpmath values over
//! `α ∈ [0, 1e4]` (tested to `1e−13`); the branches agree to that level at the
//! switch points and over bands around them.
//!
//! # Rational (weighting-function) approximation
//!
//! Zielke (1968) wrote the same impedance as a sum of first-order terms,
//! ```text
//! Z/R_c = 1 + j α²/8 + ½ Σ_{i≥1} j α² / (j α² + n_i),     n_i = j²_{2,i}
//! ```
//! (`j_{2,i}` the zeros of `J2`: `n_i` = 26.37, 70.85, 135.0, …; `Σ 1/n_i = 1/12`
//! gives the 4/3 inertance), which in the time domain is the frequency-dependent
//! friction weighting function `W(τ) = Σ e^{−n_i τ}`, `τ = ν t / r²`. The raw
//! sum converges slowly. [`WEIGHTING_TERMS`] replaces it by a few terms with
//! fitted decays `n_i` and weights `m_i`:
//! ```text
//! Z_N/R_c = 1 + j α²/8 + ½ Σ_i m_i · j α² / (j α² + n_i),    n_i > 0, m_i > 0
//! ```
//! Time domain (`q` volume flow, `λ_i = n_i ν / r²`):
//! ```text
//! Δp = R_c q + I_c q̇ + (R_c/2) Σ y_i,     ẏ_i = −λ_i y_i + m_i q̇
//! ```
//! or, without `q̇` on the right, with `x_i = y_i − m_i q`:
//! `Δp = R_c (1 + ½ Σ m_i) q + I_c q̇ + (R_c/2) Σ x_i`, `ẋ_i = −λ_i (x_i + m_i q)`.
//! Each term is a stable, passive first-order state.
//!
//! Fit method (the procedure is in the tests, `tests/womersley.rs`, which re-run
//! it and check that it reproduces the committed set): for fixed `n_i` the
//! weights `m_i` are the linear least-squares solution for the relative complex
//! error `(Z_N − Z)/Z` on 400 log-spaced `α` in [0.1, 50], under the equality
//! constraint `Σ m_i/n_i = 1/12` (the exact 4/3 low-frequency inertance); the
//! `ln n_i` are optimised by Levenberg–Marquardt on the same residual (variable
//! projection; Golub & Pereyra 1973), starting from log-spaced decays. The
//! optimum has all `m_i > 0`. With four terms the error over
//! [`FIT_ALPHA_RANGE`] is at most 0.134 % in magnitude, 0.049° in phase and
//! 0.159 % as a complex ratio (specification: 1 % and 1°). Below the range the
//! error vanishes (the low-frequency limit is exact); above it, it peaks at
//! 0.73 % (complex), 0.31° near `α ≈ 127` and decays again, since the
//! inertance `j α²/8`, which the fit carries exactly, dominates. Note that
//! `α = 50` is reached early in wide lines: at `ν = 9.2e−5 m²/s` it is 59 Hz
//! for `d` = 50 mm (650 Hz for 15 mm).
//!
//! References:
//! * J. R. Womersley, "Method for the calculation of velocity, rate of flow and
//!   viscous drag in arteries when the pressure gradient is known",
//!   J. Physiol. 127 (1955) 553–563.
//! * F. T. Brown, "The transient response of fluid lines", J. Basic Eng.
//!   84 (1962) 547–553.
//! * W. Zielke, "Frequency-dependent friction in transient pipe flow",
//!   J. Basic Eng. 90 (1968) 109–115.
//! * A. K. Trikha, "An efficient method for simulating frequency-dependent
//!   friction in transient liquid flow", J. Fluids Eng. 97 (1975) 97–105
//!   (the few-exponential approximation of Zielke's weighting function).

use complex_bessel::besselj_scaled;
use num_complex::Complex64;
use std::f64::consts::FRAC_1_SQRT_2;

/// Upper end (inclusive) of the small-`α` power-series branch of
/// [`impedance_ratio`].
pub const SERIES_ALPHA_MAX: f64 = 1.0;

/// Lower end (inclusive) of the large-`α` asymptotic branch of
/// [`impedance_ratio`].
pub const ASYMPTOTIC_ALPHA_MIN: f64 = 35.0;

/// Exact `Z(jω)/R_c` at Womersley number `alpha` (≥ 0).
///
/// Relative error below `1e−15` (tested: `1e−13`) for every `alpha` in
/// `[0, 1e4]`, and as good beyond, until `alpha²` overflows. `alpha = 0`
/// gives exactly 1.
///
/// # Panics
/// If `alpha` is negative or NaN.
pub fn impedance_ratio(alpha: f64) -> Complex64 {
    assert!(
        alpha >= 0.0,
        "Womersley number must be non-negative, got {alpha}"
    );
    if alpha <= SERIES_ALPHA_MAX {
        impedance_ratio_series(alpha)
    } else if alpha < ASYMPTOTIC_ALPHA_MIN {
        impedance_ratio_bessel(alpha)
    } else {
        impedance_ratio_asymptotic(alpha)
    }
}

/// Small-`α` branch: `Z/R_c = J0(β) / (8 J2(β)/β²)` from the power series
/// `J0 = Σ t^k/(k!)²` and `8 J2/β² = 2 Σ t^k/(k! (k+2)!)` in `t = −β²/4 = jα²/4`.
///
/// Both series converge for every `α`, but in `f64` this is meant for
/// `α ≲ 3` (used by [`impedance_ratio`] up to [`SERIES_ALPHA_MAX`]).
pub fn impedance_ratio_series(alpha: f64) -> Complex64 {
    let t = Complex64::new(0.0, 0.25 * alpha * alpha);
    let mut term_j0 = Complex64::new(1.0, 0.0);
    let mut term_j2 = Complex64::new(0.5, 0.0);
    let mut sum_j0 = term_j0;
    let mut sum_j2 = term_j2;
    for k in 1..200 {
        let kf = k as f64;
        term_j0 *= t / (kf * kf);
        term_j2 *= t / (kf * (kf + 2.0));
        sum_j0 += term_j0;
        sum_j2 += term_j2;
        if term_j0.norm() <= 1e-17 * sum_j0.norm() && term_j2.norm() <= 1e-17 * sum_j2.norm() {
            break;
        }
    }
    sum_j0 / (2.0 * sum_j2)
}

/// Middle branch: `Z/R_c = (β²/8) J0(β)/J2(β)` with `J0`, `J2` of complex
/// argument from `complex_bessel` (Amos' algorithm).
///
/// The Bessel functions are taken exponentially scaled (by `e^{−|Im β|}`,
/// which cancels in the ratio): unscaled, `|J_ν(β)| ~ e^{α/√2}` overflows the
/// complex division from `α ≈ 500` and `f64` itself near `α ≈ 1000`. Valid for
/// `1e−150 ≲ α ≲ 3e4` (for tiny `α`, `J2 ~ β²/8` underflows); used by
/// [`impedance_ratio`] between [`SERIES_ALPHA_MAX`] and [`ASYMPTOTIC_ALPHA_MIN`].
///
/// # Panics
/// If `complex_bessel` reports an error (only for `α` beyond about `1e9`).
pub fn impedance_ratio_bessel(alpha: f64) -> Complex64 {
    let c = alpha * FRAC_1_SQRT_2;
    let beta = Complex64::new(c, -c);
    let j0 = besselj_scaled(0.0, beta).expect("scaled J0(β) is finite for |β| < 1e9");
    let j2 = besselj_scaled(2.0, beta).expect("scaled J2(β) is finite for |β| < 1e9");
    // β² = −j α² exactly.
    Complex64::new(0.0, -0.125 * alpha * alpha) * (j0 / j2)
}

/// Large-`α` branch: `Z/R_c = (j α²/8) P0(β)/P2(β)`, the Hankel asymptotic
/// series `P_ν(β) = Σ_k j^k a_k(ν) β^{−k}` summed until the terms fall below
/// machine precision (or start to grow).
///
/// Accurate to machine precision for `α ≳ 30` (used by [`impedance_ratio`]
/// from [`ASYMPTOTIC_ALPHA_MIN`] on).
pub fn impedance_ratio_asymptotic(alpha: f64) -> Complex64 {
    // j / β = j e^{jπ/4} / α.
    let c = FRAC_1_SQRT_2 / alpha;
    let jw = Complex64::new(-c, c);
    let p0 = hankel_series(0.0, jw);
    let p2 = hankel_series(2.0, jw);
    Complex64::new(0.0, 0.125 * alpha * alpha) * (p0 / p2)
}

/// `Σ_k a_k(ν) (j/β)^k`, truncated at the smallest term or at machine
/// precision.
fn hankel_series(nu: f64, jw: Complex64) -> Complex64 {
    let mu = 4.0 * nu * nu;
    let mut term = Complex64::new(1.0, 0.0);
    let mut sum = term;
    let mut last = f64::INFINITY;
    for k in 1..100 {
        let odd = (2 * k - 1) as f64;
        term *= jw * ((mu - odd * odd) / (8.0 * k as f64));
        let size = term.norm();
        if size >= last {
            break; // the asymptotic series has started to diverge
        }
        sum += term;
        if size <= 1e-17 * sum.norm() {
            break;
        }
        last = size;
    }
    sum
}

/// One fitted term: decay `n` (dimensionless, rate `n ν / r²`) and weight `m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightingTerm {
    /// Dimensionless decay: the state relaxes at `n ν / r²` (1/s).
    pub n: f64,
    /// Weight of the term (Zielke's exact kernel has `m = 1` for every zero).
    pub m: f64,
}

/// The committed fitted set (four terms), ordered by increasing decay.
///
/// Over [`FIT_ALPHA_RANGE`] it meets `| |Z_N/Z| − 1 | ≤ 0.134 %`,
/// `|arg(Z_N/Z)| ≤ 0.049°` (and `|Z_N/Z − 1| ≤ 0.159 %`), and
/// `Σ m_i/n_i = 1/12` (exact 4/3 low-frequency inertance). Produced by the
/// fit in `tests/womersley.rs`, rounded to 12 significant digits.
///
/// The fastest state relaxes at `6263 ν/r²`: about `9e4` 1/s for `d` = 5 mm
/// and `ν = 9.2e−5 m²/s`, so an explicit integrator needs a step below
/// about `3e−5` s there (the slowest one, `27.8 ν/r²`, is 400 1/s).
pub const WEIGHTING_TERMS: &[WeightingTerm] = &[
    WeightingTerm {
        n: 27.7839950366,
        m: 1.17428018723,
    },
    WeightingTerm {
        n: 118.228506646,
        m: 2.57571612197,
    },
    WeightingTerm {
        n: 604.849157781,
        m: 6.95536143487,
    },
    WeightingTerm {
        n: 6263.05770617,
        m: 48.7482571474,
    },
];

/// Range of `α` over which the fit is guaranteed (1 % / 1°).
pub const FIT_ALPHA_RANGE: (f64, f64) = (0.1, 50.0);

/// `Z_N/R_c` of the fitted set [`WEIGHTING_TERMS`] at `alpha`.
pub fn fitted_impedance_ratio(alpha: f64) -> Complex64 {
    rational_impedance_ratio(WEIGHTING_TERMS, alpha)
}

/// `Z_N/R_c = 1 + j α²/8 + ½ Σ m_i j α²/(j α² + n_i)` for any set of terms.
pub fn rational_impedance_ratio(terms: &[WeightingTerm], alpha: f64) -> Complex64 {
    let s = Complex64::new(0.0, alpha * alpha);
    let sum: Complex64 = terms.iter().map(|t| t.m * s / (s + t.n)).sum();
    1.0 + s / 8.0 + 0.5 * sum
}

/// Low-frequency inertance of a set of terms relative to `I_c`:
/// `1 + 4 Σ m_i/n_i` (the exact line has 4/3).
pub fn rational_low_frequency_inertance_ratio(terms: &[WeightingTerm]) -> f64 {
    1.0 + 4.0 * terms.iter().map(|t| t.m / t.n).sum::<f64>()
}
