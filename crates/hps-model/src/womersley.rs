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
//! # Exact (reference) evaluation
//!
//! [`impedance_ratio_reference`] evaluates the exact expression in the
//! `J0/J2` form, which has no cancellation at small `α`, on three branches:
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
//! switch points and over bands around them. [`excess_ratio_reference`] does
//! the same for the excess `E = Z/R_c − 1 − j α²/8` (below), on the same three
//! branches, without the cancellation of the difference.
//!
//! # Fast evaluation
//!
//! The reference costs about 2 µs per call in its Bessel branch (0.2 µs in
//! the Hankel one), which would dominate an exact-impedance frequency
//! response. [`impedance_ratio`] and [`excess_ratio`] evaluate the same
//! functions in about 4–15 ns per call over a frequency sweep (calls
//! overlapping in the pipeline) and 17–40 ns for an isolated call, from the
//! excess
//! ```text
//! E(α) = Z/R_c − 1 − j α²/8 = −(β/4) J3(β)/J2(β)       (J0 + J2 = 2 J1/β, J1 + J3 = 4 J2/β)
//!      = j α²/24 + α⁴/1152 + O(α⁶)                     (α → 0)
//!      = (1 + j) α/(4√2) − 5/8 + O(1/α)                 (α → ∞)
//! ```
//! with `Z/R_c = 1 + j α²/8 + E` (so both are equally accurate, and the excess,
//! which is what an exact-impedance port adds to the inertance form, never
//! suffers the cancellation of `Z/R_c − 1 − j α²/8`). Three branches:
//! * `α ≤` [`TABLE_ALPHA_MIN`] (= 1): `E = (t/6) A3(t)/A2(t)`, `t = j α²/4`,
//!   `A_ν(t) = Σ ν! t^k/(k! (k+ν)!)`. The quotient series `Σ q_k t^k`
//!   (radius `α = j_{2,1} = 5.14`, the first zero of `J2`) is truncated after
//!   12 terms (remainder below `1e−17` relative at `α = 1`) and evaluated as
//!   two real polynomials in `α⁴`.
//! * `1 < α <` [`TABLE_ALPHA_MAX`] (= 32): piecewise Chebyshev
//!   interpolation of `E`, in `α` itself, on the [`TABLE_PIECES_PER_OCTAVE`]
//!   (= 8) equal pieces of each octave `[2^e, 2^{e+1}]` (40 pieces),
//!   [`TABLE_TERMS`] (= 12) terms each. `E` is analytic but for the poles
//!   `α = ±j_{2,i} e^{jπ/4}` (the zeros of `J2(β)`), at least `α/√2` away
//!   from real `α`, so the coefficients decay geometrically: past the 12th
//!   they are below `1e−16 |E|` on every piece (checked with mpmath when
//!   the table was laid out). The
//!   piece and the abscissa in `[−1, 1)` come exactly from the exponent and
//!   mantissa bits of `α` (no logarithm, no division); the sum is Clenshaw's
//!   recurrence.
//! * `α ≥` [`TABLE_ALPHA_MAX`]: `E = (j β/4) P3(β)/P2(β)` (from
//!   `J_ν ≈ H¹_ν/2`, as in the reference), the quotient expanded once into a
//!   series `E = α Σ_k d_k α^{−k}` with fixed complex `d_k`, truncated after
//!   17 terms (remainder below `1e−17` relative at `α = 32` and falling fast
//!   beyond; the neglected `H²` part is below `e^{−√2 α} < 3e−20`).
//!
//! All coefficients are computed at the first call (a `OnceLock`, about
//! 1 ms): the series quotients by power-series division, the table by
//! interpolating [`excess_ratio_reference`] (its Bessel branch) at the 12
//! Chebyshev points of each piece.
//!
//! Accuracy (checked in `tests/womersley.rs`): against the reference on
//! 22 000 log-spaced `α` in `[1e−6, 1e8]`, the fast excess is within `3e−15`
//! relative to `|E|` and the fast impedance within `1.5e−15` relative
//! (tested to `1e−10` and `1e−12`); against 40-digit mpmath values at 3 000
//! random `α` in `[1e−6, 1e5]` (a one-off check; the tests hold 28 such
//! values each for `Z/R_c` and `E`), `2.1e−15` and `5e−16`; the jumps at the
//! piece boundaries are below `2e−15`. What is left is the reference's own error (about
//! `1e−15`) at the interpolation nodes, not the truncation.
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
use std::f64::consts::{FRAC_1_SQRT_2, PI};
use std::sync::OnceLock;

// ---------------------------------------------------------------------------
// Exact (reference) evaluation
// ---------------------------------------------------------------------------

/// Upper end (inclusive) of the small-`α` power-series branch of
/// [`impedance_ratio_reference`] and [`excess_ratio_reference`].
pub const SERIES_ALPHA_MAX: f64 = 1.0;

/// Lower end (inclusive) of the large-`α` asymptotic branch of
/// [`impedance_ratio_reference`] and [`excess_ratio_reference`].
pub const ASYMPTOTIC_ALPHA_MIN: f64 = 35.0;

/// Exact `Z(jω)/R_c` at Womersley number `alpha` (≥ 0): the reference,
/// exact but slow (about 2 µs in its Bessel branch); [`impedance_ratio`] is
/// the fast evaluation of the same function.
///
/// Relative error below `1e−15` (tested: `1e−13`) for every `alpha` in
/// `[0, 1e4]`, and as good beyond, until `alpha²` overflows. `alpha = 0`
/// gives exactly 1.
///
/// # Panics
/// If `alpha` is negative or NaN.
pub fn impedance_ratio_reference(alpha: f64) -> Complex64 {
    assert_alpha(alpha);
    if alpha <= SERIES_ALPHA_MAX {
        impedance_ratio_series(alpha)
    } else if alpha < ASYMPTOTIC_ALPHA_MIN {
        impedance_ratio_bessel(alpha)
    } else {
        impedance_ratio_asymptotic(alpha)
    }
}

/// Exact excess `Z/R_c − 1 − j α²/8 = −(β/4) J3(β)/J2(β)` at `alpha` (≥ 0):
/// the reference for [`excess_ratio`], exact but slow, and free of the
/// cancellation in the difference (which loses all digits as `α → 0`, where
/// the excess is `j α²/24 + α⁴/1152 + …`).
///
/// The form follows from `Z/R_c = (β²/8) J0/J2`, `−β²/8 = j α²/8` and the
/// recurrences `J0 + J2 = 2 J1/β`, `J1 + J3 = 4 J2/β`. Same three branches
/// as [`impedance_ratio_reference`]: for `α ≤` [`SERIES_ALPHA_MAX`]
/// `(t/6) A3(t)/A2(t)` with the power series
/// `A_ν(t) = Σ ν! t^k/(k! (k+ν)!)` in `t = j α²/4`; up to
/// [`ASYMPTOTIC_ALPHA_MIN`] `J3`, `J2` from `complex_bessel`; beyond it the
/// Hankel series, `(j β/4) P3(β)/P2(β)`. Relative error below `1e−15`
/// against 50-digit mpmath values on `[1e−6, 1e4]` (tested: `1e−13`).
/// `alpha = 0` gives exactly 0.
///
/// # Panics
/// If `alpha` is negative or NaN.
pub fn excess_ratio_reference(alpha: f64) -> Complex64 {
    assert_alpha(alpha);
    if alpha <= SERIES_ALPHA_MAX {
        excess_ratio_series(alpha)
    } else if alpha < ASYMPTOTIC_ALPHA_MIN {
        excess_ratio_bessel(alpha)
    } else {
        excess_ratio_asymptotic(alpha)
    }
}

fn assert_alpha(alpha: f64) {
    assert!(
        alpha >= 0.0,
        "Womersley number must be non-negative, got {alpha}"
    );
}

/// Small-`α` branch: `Z/R_c = J0(β) / (8 J2(β)/β²)` from the power series
/// `J0 = Σ t^k/(k!)²` and `8 J2/β² = 2 Σ t^k/(k! (k+2)!)` in `t = −β²/4 = jα²/4`.
///
/// Both series converge for every `α`, but in `f64` this is meant for
/// `α ≲ 3` (used by [`impedance_ratio_reference`] up to [`SERIES_ALPHA_MAX`]).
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
/// [`impedance_ratio_reference`] between [`SERIES_ALPHA_MAX`] and
/// [`ASYMPTOTIC_ALPHA_MIN`].
///
/// # Panics
/// If `complex_bessel` reports an error (only for `α` beyond about `1e9`).
pub fn impedance_ratio_bessel(alpha: f64) -> Complex64 {
    let beta = beta(alpha);
    let j0 = besselj_scaled(0.0, beta).expect("scaled J0(β) is finite for |β| < 1e9");
    let j2 = besselj_scaled(2.0, beta).expect("scaled J2(β) is finite for |β| < 1e9");
    // β² = −j α² exactly.
    Complex64::new(0.0, -0.125 * alpha * alpha) * (j0 / j2)
}

/// Large-`α` branch: `Z/R_c = (j α²/8) P0(β)/P2(β)`, the Hankel asymptotic
/// series `P_ν(β) = Σ_k j^k a_k(ν) β^{−k}` summed until the terms fall below
/// machine precision (or start to grow).
///
/// Accurate to machine precision for `α ≳ 30` (used by
/// [`impedance_ratio_reference`] from [`ASYMPTOTIC_ALPHA_MIN`] on).
pub fn impedance_ratio_asymptotic(alpha: f64) -> Complex64 {
    let jw = j_over_beta(alpha);
    let p0 = hankel_series(0.0, jw);
    let p2 = hankel_series(2.0, jw);
    Complex64::new(0.0, 0.125 * alpha * alpha) * (p0 / p2)
}

/// `β = α e^{−jπ/4}`.
fn beta(alpha: f64) -> Complex64 {
    let c = alpha * FRAC_1_SQRT_2;
    Complex64::new(c, -c)
}

/// `j/β = j e^{jπ/4}/α`.
fn j_over_beta(alpha: f64) -> Complex64 {
    let c = FRAC_1_SQRT_2 / alpha;
    Complex64::new(-c, c)
}

/// Excess, small `α`: `(t/6) A3(t)/A2(t)`, `t = j α²/4`, both series summed
/// to machine precision (they are entire and all their terms are small for
/// `α ≲ 3`).
fn excess_ratio_series(alpha: f64) -> Complex64 {
    let t = Complex64::new(0.0, 0.25 * alpha * alpha);
    let mut term_3 = Complex64::new(1.0, 0.0);
    let mut term_2 = Complex64::new(1.0, 0.0);
    let mut sum_3 = term_3;
    let mut sum_2 = term_2;
    for k in 1..200 {
        let kf = k as f64;
        term_3 *= t / (kf * (kf + 3.0));
        term_2 *= t / (kf * (kf + 2.0));
        sum_3 += term_3;
        sum_2 += term_2;
        if term_3.norm() <= 1e-17 * sum_3.norm() && term_2.norm() <= 1e-17 * sum_2.norm() {
            break;
        }
    }
    t / 6.0 * (sum_3 / sum_2)
}

/// Excess, middle `α`: `−(β/4) J3(β)/J2(β)` from `complex_bessel`
/// (exponentially scaled, as in [`impedance_ratio_bessel`]).
fn excess_ratio_bessel(alpha: f64) -> Complex64 {
    let beta = beta(alpha);
    let j3 = besselj_scaled(3.0, beta).expect("scaled J3(β) is finite for |β| < 1e9");
    let j2 = besselj_scaled(2.0, beta).expect("scaled J2(β) is finite for |β| < 1e9");
    -0.25 * beta * (j3 / j2)
}

/// Excess, large `α`: `J3/J2 ≈ H¹_3/H¹_2 = −j P3/P2`, so the excess is
/// `(j β/4) P3(β)/P2(β)` (Hankel series to machine precision).
fn excess_ratio_asymptotic(alpha: f64) -> Complex64 {
    let jw = j_over_beta(alpha);
    let p3 = hankel_series(3.0, jw);
    let p2 = hankel_series(2.0, jw);
    let c = 0.25 * alpha * FRAC_1_SQRT_2; // j β/4 = (α/4) e^{jπ/4}
    Complex64::new(c, c) * (p3 / p2)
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

// ---------------------------------------------------------------------------
// Fast evaluation
// ---------------------------------------------------------------------------

/// Lower end (exclusive) of the Chebyshev table of [`impedance_ratio`] and
/// [`excess_ratio`]; at and below it they use a fixed-length power series.
pub const TABLE_ALPHA_MIN: f64 = 1.0;

/// Upper end (exclusive) of the Chebyshev table of [`impedance_ratio`] and
/// [`excess_ratio`]; from it on they use a fixed-length Hankel series.
pub const TABLE_ALPHA_MAX: f64 = 32.0;

/// Pieces per octave of the Chebyshev table: the pieces are
/// `[2^e (1 + i/P), 2^e (1 + (i+1)/P)]`, `i = 0..P`, for each octave
/// `[2^e, 2^{e+1}]` between [`TABLE_ALPHA_MIN`] and [`TABLE_ALPHA_MAX`].
pub const TABLE_PIECES_PER_OCTAVE: usize = 1 << LOG2_PIECES_PER_OCTAVE;

/// Chebyshev coefficients per piece (polynomial degree + 1).
pub const TABLE_TERMS: usize = 12;

const LOG2_PIECES_PER_OCTAVE: u32 = 3;
const TABLE_OCTAVES: usize = 5;
const TABLE_PIECES: usize = TABLE_OCTAVES * TABLE_PIECES_PER_OCTAVE;
const _: () = assert!(TABLE_ALPHA_MIN == 1.0 && TABLE_ALPHA_MAX == (1u64 << TABLE_OCTAVES) as f64);

/// Coefficients kept of the small-`α` series, in each of its two real
/// polynomials (so `2 ×` this many powers of `t`).
const SERIES_TERMS: usize = 6;

/// Terms kept of the large-`α` Hankel series of the excess.
const ASYMPTOTIC_TERMS: usize = 17;

/// Fast `Z(jω)/R_c` at Womersley number `alpha` (≥ 0):
/// `1 + j α²/8 +` [`excess_ratio`]`(alpha)` (see the module docs, "Fast
/// evaluation").
///
/// Within `2e−15` relative of the exact value ([`impedance_ratio_reference`];
/// tested to `1e−12`) for every `alpha` ≥ 0, until `alpha²` overflows; about
/// 4–15 ns per call in a sweep, 17–40 ns isolated (the first call also
/// builds the coefficient table, about 1 ms). `alpha = 0` gives exactly 1.
///
/// # Panics
/// If `alpha` is negative or NaN.
pub fn impedance_ratio(alpha: f64) -> Complex64 {
    let e = excess_ratio(alpha);
    Complex64::new(1.0 + e.re, 0.125 * alpha * alpha + e.im)
}

/// Fast excess `Z/R_c − 1 − j α²/8` at Womersley number `alpha` (≥ 0),
/// computed directly (no cancellation): what the exact impedance adds to the
/// resistance-plus-plug-inertance form.
///
/// Within `3e−15` relative (to the excess itself) of the exact excess
/// ([`excess_ratio_reference`]; tested to `1e−10`) for every `alpha` ≥ 0.
/// Three branches (module docs, "Fast evaluation"):
/// * `α ≤` [`TABLE_ALPHA_MIN`]: the power series of `(t/6) A3(t)/A2(t)`
///   (see [`excess_ratio_reference`]), 12 terms in `t = j α²/4`, as two real
///   polynomials in `α⁴`;
/// * [`TABLE_ALPHA_MIN`] `< α <` [`TABLE_ALPHA_MAX`]: the piecewise
///   Chebyshev table;
/// * `α ≥` [`TABLE_ALPHA_MAX`]: `(j β/4) P3/P2` as one series in `1/α`,
///   17 terms.
///
/// `alpha = 0` gives exactly 0.
///
/// # Panics
/// If `alpha` is negative or NaN.
pub fn excess_ratio(alpha: f64) -> Complex64 {
    assert_alpha(alpha);
    let tables = fast_tables();
    if alpha <= TABLE_ALPHA_MIN {
        // (t/6) Σ q_k t^k with t = j u, u = α²/4: Re = u² Σ q'_m (u²)^m over odd
        // k, Im = u Σ q''_m (u²)^m over even k (signs and 1/6 folded in).
        let u = 0.25 * alpha * alpha;
        let y = u * u;
        let re = horner(&tables.series_re, y);
        let im = horner(&tables.series_im, y);
        Complex64::new(y * re, u * im)
    } else if alpha < TABLE_ALPHA_MAX {
        // The exponent and the top mantissa bits of α give the piece; the
        // remaining mantissa bits, the abscissa in [−1, 1) (exactly).
        let bits = alpha.to_bits();
        let shift = 52 - LOG2_PIECES_PER_OCTAVE;
        let piece = ((bits >> shift) - (1023 << LOG2_PIECES_PER_OCTAVE)) as usize;
        let x = (bits & ((1 << shift) - 1)) as f64 * f64::powi(2.0, 1 - shift as i32) - 1.0;
        clenshaw(&tables.chebyshev[piece], x)
    } else {
        let v = 1.0 / alpha;
        let mut sum = Complex64::new(0.0, 0.0);
        for &d in tables.asymptotic.iter().rev() {
            sum = sum * v + d;
        }
        sum * alpha
    }
}

/// Coefficients of the fast evaluation, computed once.
struct FastTables {
    series_re: [f64; SERIES_TERMS],
    series_im: [f64; SERIES_TERMS],
    chebyshev: [[Complex64; TABLE_TERMS]; TABLE_PIECES],
    asymptotic: [Complex64; ASYMPTOTIC_TERMS],
}

fn fast_tables() -> &'static FastTables {
    static TABLES: OnceLock<FastTables> = OnceLock::new();
    TABLES.get_or_init(FastTables::build)
}

impl FastTables {
    fn build() -> Self {
        // Small α: q = A3/A2 by power-series division (both series start at 1).
        let mut a3 = [0.0; 2 * SERIES_TERMS];
        let mut a2 = [0.0; 2 * SERIES_TERMS];
        (a3[0], a2[0]) = (1.0, 1.0);
        for k in 1..2 * SERIES_TERMS {
            let kf = k as f64;
            a3[k] = a3[k - 1] / (kf * (kf + 3.0));
            a2[k] = a2[k - 1] / (kf * (kf + 2.0));
        }
        let q = series_quotient(&a3, &a2);
        // t^{2m} = (−1)^m u^{2m}, t^{2m+1} = j (−1)^m u^{2m+1}; times t/6 = j u/6.
        let mut series_re = [0.0; SERIES_TERMS];
        let mut series_im = [0.0; SERIES_TERMS];
        for m in 0..SERIES_TERMS {
            let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
            series_im[m] = sign * q[2 * m] / 6.0;
            series_re[m] = -sign * q[2 * m + 1] / 6.0;
        }

        // Middle α: Chebyshev interpolation of the exact excess at the
        // TABLE_TERMS Chebyshev points (of the first kind) of each piece.
        let n = TABLE_TERMS;
        let nodes: Vec<f64> = (0..n)
            .map(|k| (PI * (k as f64 + 0.5) / n as f64).cos())
            .collect();
        let mut chebyshev = [[Complex64::new(0.0, 0.0); TABLE_TERMS]; TABLE_PIECES];
        for (piece, coefficients) in chebyshev.iter_mut().enumerate() {
            let (lo, hi) = table_piece(piece);
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            let values: Vec<Complex64> = nodes
                .iter()
                .map(|&x| excess_ratio_bessel(mid + half * x))
                .collect();
            for (j, c) in coefficients.iter_mut().enumerate() {
                let sum: Complex64 = values
                    .iter()
                    .enumerate()
                    .map(|(k, &f)| f * (PI * j as f64 * (k as f64 + 0.5) / n as f64).cos())
                    .sum();
                *c = sum
                    * if j == 0 {
                        1.0 / n as f64
                    } else {
                        2.0 / n as f64
                    };
            }
        }

        // Large α: (j β/4) P3/P2 = (α/4) e^{jπ/4} Σ p_k w^k, w = j/β =
        // e^{j3π/4}/α, so the excess is α Σ d_k α^{−k} with
        // d_k = (p_k/4) e^{jπ(1+3k)/4}.
        let hankel = |nu: f64| {
            let mu = 4.0 * nu * nu;
            let mut a = [0.0; ASYMPTOTIC_TERMS];
            a[0] = 1.0;
            for k in 1..ASYMPTOTIC_TERMS {
                let odd = (2 * k - 1) as f64;
                a[k] = a[k - 1] * (mu - odd * odd) / (8.0 * k as f64);
            }
            a
        };
        let p = series_quotient(&hankel(3.0), &hankel(2.0));
        let h = FRAC_1_SQRT_2;
        let eighth_roots = [
            Complex64::new(1.0, 0.0),
            Complex64::new(h, h),
            Complex64::new(0.0, 1.0),
            Complex64::new(-h, h),
            Complex64::new(-1.0, 0.0),
            Complex64::new(-h, -h),
            Complex64::new(0.0, -1.0),
            Complex64::new(h, -h),
        ];
        let mut asymptotic = [Complex64::new(0.0, 0.0); ASYMPTOTIC_TERMS];
        for (k, d) in asymptotic.iter_mut().enumerate() {
            *d = 0.25 * p[k] * eighth_roots[(1 + 3 * k) % 8];
        }

        FastTables {
            series_re,
            series_im,
            chebyshev,
            asymptotic,
        }
    }
}

/// The interval `[lo, hi]` of table piece `piece`.
fn table_piece(piece: usize) -> (f64, f64) {
    let p = TABLE_PIECES_PER_OCTAVE;
    let octave = TABLE_ALPHA_MIN * (1u64 << (piece / p)) as f64;
    let i = (piece % p) as f64;
    let step = octave / p as f64;
    (octave + i * step, octave + (i + 1.0) * step)
}

/// Coefficients of `num/den` (power series, `den[0] ≠ 0`), as many as `num`.
fn series_quotient<const N: usize>(num: &[f64; N], den: &[f64; N]) -> [f64; N] {
    let mut q = [0.0; N];
    for k in 0..N {
        let s: f64 = (0..k).map(|i| q[i] * den[k - i]).sum();
        q[k] = (num[k] - s) / den[0];
    }
    q
}

/// `Σ c_m y^m`.
fn horner(c: &[f64], y: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &cm| acc * y + cm)
}

/// `Σ c_j T_j(x)` by Clenshaw's recurrence.
fn clenshaw(c: &[Complex64; TABLE_TERMS], x: f64) -> Complex64 {
    let tx = 2.0 * x;
    let (mut b1, mut b2) = (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0));
    for &cj in c[1..].iter().rev() {
        let b0 = (cj - b2) + b1 * tx;
        b2 = b1;
        b1 = b0;
    }
    (c[0] - b2) + b1 * x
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
