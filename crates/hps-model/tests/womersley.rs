//! Tests of the Womersley line impedance (the exact reference and the fast
//! table-based evaluation) and of its fitted rational (weighting-function)
//! approximation, including the fitting procedure that produced the committed
//! `WEIGHTING_TERMS`.

use complex_bessel::besselj;
use hps_model::womersley::{
    excess_ratio, excess_ratio_reference, fitted_impedance_ratio, impedance_ratio,
    impedance_ratio_asymptotic, impedance_ratio_bessel, impedance_ratio_reference,
    impedance_ratio_series, rational_impedance_ratio, rational_low_frequency_inertance_ratio,
    WeightingTerm, ASYMPTOTIC_ALPHA_MIN, FIT_ALPHA_RANGE, SERIES_ALPHA_MAX, TABLE_ALPHA_MAX,
    TABLE_ALPHA_MIN, TABLE_PIECES_PER_OCTAVE, WEIGHTING_TERMS,
};
use num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};

const J: Complex64 = Complex64 { re: 0.0, im: 1.0 };

/// A named evaluation of a function of `α`.
type Evaluation = (&'static str, fn(f64) -> Complex64);

/// The two evaluations of `Z/R_c` that every check of the exact impedance
/// runs against: the fast table-based one and the exact reference.
const IMPEDANCES: [Evaluation; 2] = [
    ("impedance_ratio", impedance_ratio),
    ("impedance_ratio_reference", impedance_ratio_reference),
];

/// Same for the excess `Z/R_c − 1 − jα²/8`.
const EXCESSES: [Evaluation; 2] = [
    ("excess_ratio", excess_ratio),
    ("excess_ratio_reference", excess_ratio_reference),
];

/// `1 + jα²/8`: resistance plus plug-flow inertance, per `R_c`.
fn plug(alpha: f64) -> Complex64 {
    Complex64::new(1.0, alpha * alpha / 8.0)
}

fn rel_err(value: Complex64, reference: Complex64) -> f64 {
    (value - reference).norm() / reference.norm()
}

/// `count` log-spaced points from `lo` to `hi` inclusive.
fn log_grid(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    let (a, b) = (lo.ln(), hi.ln());
    (0..count)
        .map(|i| (a + (b - a) * i as f64 / (count - 1) as f64).exp())
        .collect()
}

/// `β = α e^{−jπ/4}`.
fn beta(alpha: f64) -> Complex64 {
    let c = alpha / SQRT_2;
    Complex64::new(c, -c)
}

// ---------------------------------------------------------------------------
// 1. The exact impedance against independent references
// ---------------------------------------------------------------------------

/// Reference values of Z/R_c = (β²/8) J0(β)/J2(β) computed with mpmath 1.3
/// (`mp.besselj`) at 50 significant digits, rounded to the nearest f64
/// (`float(...)`):
/// ```python
/// mp.mp.dps = 50
/// b = mp.mpf(a) * mp.expjpi(mp.mpf(-1) / 4)
/// z = (b * b / 8) * mp.besselj(0, b) / mp.besselj(2, b)
/// ```
const MPMATH_TABLE: &[(f64, f64, f64)] = &[
    (1e-6, 1.0, 1.6666666666666667e-13),
    (1e-3, 1.0000000000000009, 1.6666666666666665e-07),
    (0.05, 1.0000000054253473, 0.0004166666662145544),
    (0.1, 1.000000086805545, 0.0016666666377314855),
    (0.3, 1.000007031180787, 0.014999978906483065),
    (0.5, 1.0000542493517708, 0.041666214592939746),
    (1.0, 1.0008670021142696, 0.16663777089530404),
    (1.5, 1.0043676864438795, 0.3746726698629028),
    (2.0, 1.013624791193489, 0.6648543292858934),
    (3.0, 1.0641003121371717, 1.480995371676203),
    (4.1, 1.1849773536780395, 2.7019896181073313),
    (5.0, 1.322355952914941, 3.9186303650577483),
    (7.5, 1.7448232763098848, 8.304110605702698),
    (10.0, 2.1757684368293093, 14.22972621458254),
    (15.0, 3.0487008206355233, 30.75241256081508),
    (20.0, 3.9270860034462576, 53.517765419540716),
    (25.0, 4.807664731388535, 82.53039704333892),
    (30.0, 5.689342983248902, 117.79172451632421),
    (35.0, 6.57165042543695, 159.30232712623192),
    (40.0, 7.45435145604409, 207.06248550846595),
    (50.0, 9.220462459689518, 321.3320166427525),
    (75.0, 13.63767113433889, 716.3787489540198),
    (100.0, 18.05598390990003, 1267.674307905049),
    (300.0, 53.40911343647526, 11303.031898519406),
    (1000.0, 177.15202675275447, 125176.77636337139),
    (3000.0, 530.7051963753383, 1125530.3299753524),
    (10000.0, 1768.141986111999, 12501767.766919816),
];

#[test]
fn exact_matches_mpmath_table() {
    // Reference: MPMATH_TABLE (50-digit mpmath). Tolerance: 1e-13 relative,
    // for α from 1e-6 to 1e4 (all branches), for the fast evaluation and the
    // reference alike.
    for (name, f) in IMPEDANCES {
        let mut worst: f64 = 0.0;
        for &(alpha, re, im) in MPMATH_TABLE {
            let err = rel_err(f(alpha), Complex64::new(re, im));
            assert!(err <= 1e-13, "{name}, α = {alpha}: relative error {err:e}");
            worst = worst.max(err);
        }
        println!("{name}: worst relative error against mpmath: {worst:e}");
        assert_eq!(f(0.0), Complex64::new(1.0, 0.0));
    }
}

/// Reference values of the excess Z/R_c − 1 − jα²/8 = −(β/4) J3(β)/J2(β)
/// computed with mpmath 1.3 at 50 significant digits, rounded to the nearest
/// f64 (at α = 10 it equals the 50-digit difference (β²/8) J0/J2 − 1 − jα²/8
/// to all 17 digits):
/// ```python
/// mp.mp.dps = 50
/// b = mp.mpf(a) * mp.expjpi(mp.mpf(-1) / 4)
/// e = -(b / 4) * mp.besselj(3, b) / mp.besselj(2, b)
/// ```
const EXCESS_MPMATH_TABLE: &[(f64, f64, f64)] = &[
    (1e-06, 8.680555555555554e-28, 4.166666666666666e-14),
    (0.001, 8.680555555555546e-16, 4.166666666666664e-08),
    (0.05, 5.4253471810140746e-09, 0.00010416666621455441),
    (0.1, 8.68055450062708e-08, 0.00041666663773148546),
    (0.3, 7.03118078692437e-06, 0.003749978906483064),
    (0.5, 5.424935177088324e-05, 0.010416214592939746),
    (1.0, 0.0008670021142695802, 0.04163777089530404),
    (1.5, 0.004367686443879498, 0.0934226698629028),
    (2.0, 0.013624791193489062, 0.16485432928589336),
    (3.0, 0.06410031213717177, 0.3559953716762031),
    (4.1, 0.18497735367803933, 0.6007396181073311),
    (5.0, 0.32235595291494085, 0.7936303650577482),
    (7.5, 0.7448232763098847, 1.2728606057026983),
    (10.0, 1.1757684368293093, 1.7297262145825392),
    (15.0, 2.0487008206355233, 2.6274125608150793),
    (20.0, 2.9270860034462576, 3.5177654195407144),
    (25.0, 3.8076647313885346, 4.405397043338918),
    (30.0, 4.689342983248902, 5.29172451632421),
    (32.0, 5.0422069422919105, 5.64603274309866),
    (35.0, 5.57165042543695, 6.177327126231905),
    (40.0, 6.45435145604409, 7.062485508465966),
    (50.0, 8.220462459689518, 8.832016642752489),
    (75.0, 12.63767113433889, 13.253748954019729),
    (100.0, 17.05598390990003, 17.674307905049147),
    (300.0, 52.40911343647526, 53.031898519406255),
    (1000.0, 176.15202675275447, 176.77636337139674),
    (3000.0, 529.7051963753383, 530.3299753523859),
    (10000.0, 1767.141986111999, 1767.7669198160509),
];

#[test]
fn excess_matches_mpmath_table() {
    // Reference: EXCESS_MPMATH_TABLE (50-digit mpmath). Tolerance: 1e-13
    // relative to the excess itself (not to Z/R_c), for α from 1e-6 to 1e4,
    // fast and reference; α = 0 gives exactly 0.
    for (name, f) in EXCESSES {
        let mut worst: f64 = 0.0;
        for &(alpha, re, im) in EXCESS_MPMATH_TABLE {
            let err = rel_err(f(alpha), Complex64::new(re, im));
            assert!(err <= 1e-13, "{name}, α = {alpha}: relative error {err:e}");
            worst = worst.max(err);
        }
        println!("{name}: worst relative error against mpmath: {worst:e}");
        assert_eq!(f(0.0), Complex64::new(0.0, 0.0));
    }
}

/// Coefficients `c_k` of `(1 − 2 J1(β)/(β J0(β))) / β² = Σ_k c_k β^{2k}`,
/// derived by dividing the power series `2 J1(β)/β = Σ b_k β^{2k}`,
/// `b_k = (−1/4)^k / (k! (k+1)!)`, by `J0(β) = Σ a_k β^{2k}`,
/// `a_k = (−1/4)^k / (k!)²`.
fn small_alpha_series_coefficients(count: usize) -> Vec<f64> {
    let mut a = vec![1.0];
    let mut b = vec![1.0];
    for k in 1..=count {
        let kf = k as f64;
        a.push(a[k - 1] * -0.25 / (kf * kf));
        b.push(b[k - 1] * -0.25 / (kf * (kf + 1.0)));
    }
    // q = b / a (a_0 = 1).
    let mut q = vec![0.0; count + 1];
    for k in 0..=count {
        q[k] = b[k] - (0..k).map(|i| q[i] * a[k - i]).sum::<f64>();
    }
    // 1 − q has no constant term; divide by β².
    (1..=count).map(|k| -q[k]).collect()
}

#[test]
fn exact_matches_small_alpha_series() {
    // Reference: the power series of 1 − 2J1(β)/(βJ0(β)) = −β²/8 − β⁴/48 − 11β⁶/3072 − …
    // (coefficients derived above from the J0, J1 series; it converges for
    // |β| < j_{0,1} = 2.405), 40 terms, so Z/R_c = (jα²/8)/(β² Σ c_k β^{2k}).
    // Tolerance: 1e-13 relative for α in [1e-4, 1.5] (up to 1 this is the
    // small-α branch, which uses a different series, that of J0 and J2).
    let c = small_alpha_series_coefficients(40);
    assert!((c[0] + 1.0 / 8.0).abs() < 1e-16);
    assert!((c[1] + 1.0 / 48.0).abs() < 1e-16);
    assert!((c[2] + 11.0 / 3072.0).abs() < 1e-16);
    // Fast and reference alike.
    for (name, f) in IMPEDANCES {
        let mut worst: f64 = 0.0;
        for alpha in log_grid(1e-4, 1.5, 200) {
            let b2 = beta(alpha) * beta(alpha);
            let mut sum = Complex64::new(0.0, 0.0);
            for &ck in c.iter().rev() {
                sum = sum * b2 + ck;
            }
            let reference = J * (alpha * alpha / 8.0) / (b2 * sum);
            let err = rel_err(f(alpha), reference);
            assert!(err <= 1e-13, "{name}, α = {alpha}: relative error {err:e}");
            worst = worst.max(err);
        }
        println!("{name}: worst relative error against the small-α series: {worst:e}");
    }
}

/// `J0(β)` and `J1(β)` from their power series, summed in `f64` (accurate
/// while `|β| ≲ 15`: the terms grow to about `e^{|β|}` while the result is of
/// order `e^{|β|/√2}`).
fn bessel_j0_j1_power_series(b: Complex64) -> (Complex64, Complex64) {
    let t = -0.25 * b * b;
    let (mut term0, mut term1) = (Complex64::new(1.0, 0.0), 0.5 * b);
    let (mut j0, mut j1) = (term0, term1);
    for k in 1..200 {
        let kf = k as f64;
        term0 *= t / (kf * kf);
        term1 *= t / (kf * (kf + 1.0));
        j0 += term0;
        j1 += term1;
        if term0.norm() < 1e-18 * j0.norm() && term1.norm() < 1e-18 * j1.norm() {
            break;
        }
    }
    (j0, j1)
}

#[test]
fn exact_matches_bessel_power_series() {
    // Reference: the textbook form Z/R_c = (jα²/8)/(1 − 2J1(β)/(βJ0(β))) with
    // J0, J1 from their power series (independent of complex_bessel).
    // Tolerance: 1e-11 relative for α in [0.3, 15] (the cancellation in
    // 1 − 2J1/(βJ0) costs a factor 8/α² ≈ 90 at α = 0.3; the series loses a
    // factor ~e^{α(1 − 1/√2)} ≈ 80 at α = 15).
    // Fast and reference alike.
    let mut worst = [0.0f64; 2];
    for alpha in log_grid(0.3, 15.0, 300) {
        let b = beta(alpha);
        let (j0, j1) = bessel_j0_j1_power_series(b);
        let reference = J * (alpha * alpha / 8.0) / (1.0 - 2.0 * j1 / (b * j0));
        for (k, (name, f)) in IMPEDANCES.into_iter().enumerate() {
            let err = rel_err(f(alpha), reference);
            assert!(err <= 1e-11, "{name}, α = {alpha}: relative error {err:e}");
            worst[k] = worst[k].max(err);
        }
    }
    println!(
        "worst relative error against the J0/J1 power series (fast, reference): {:e}, {:e}",
        worst[0], worst[1]
    );
}

/// The first `count` zeros of `J2`, from McMahon's expansion refined by
/// Newton's method (`J2' = J1 − 2 J2/x`).
fn bessel_j2_zeros(count: usize) -> Vec<f64> {
    let mu: f64 = 16.0; // 4ν², ν = 2
    (1..=count)
        .map(|k| {
            let b = (k as f64 + 0.75) * PI;
            let e = 8.0 * b;
            let mut x = b
                - (mu - 1.0) / e
                - 4.0 * (mu - 1.0) * (7.0 * mu - 31.0) / (3.0 * e.powi(3))
                - 32.0 * (mu - 1.0) * (83.0 * mu * mu - 982.0 * mu + 3779.0) / (15.0 * e.powi(5));
            for _ in 0..6 {
                let z = Complex64::new(x, 0.0);
                let j1 = besselj(1.0, z).unwrap().re;
                let j2 = besselj(2.0, z).unwrap().re;
                let step = j2 / (j1 - 2.0 * j2 / x);
                x -= step;
                if step.abs() <= 1e-15 * x {
                    break;
                }
            }
            x
        })
        .collect()
}

/// Richardson extrapolation of partial sums taken at `N, 2N, 4N, …`, whose
/// error is a power series in `1/N`.
fn richardson<T>(mut values: Vec<T>) -> T
where
    T: Copy
        + std::ops::Sub<Output = T>
        + std::ops::Add<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    let mut factor = 2.0;
    while values.len() > 1 {
        values = values
            .windows(2)
            .map(|w| w[1] + (w[1] - w[0]) * (1.0 / (factor - 1.0)))
            .collect();
        factor *= 2.0;
    }
    values[0]
}

#[test]
fn exact_matches_zielke_weighting_sum() {
    // Reference: Zielke's (1968) exact kernel,
    //   Z/R_c = 1 + jα²/8 + ½ Σ_i jα²/(jα² + j²_{2,i}),
    // with the zeros j_{2,i} of J2 (McMahon + Newton), partial sums at
    // N = 1000, 2000, 4000, 8000 Richardson-extrapolated in 1/N (the raw sum
    // is only ≈1e-4 accurate at N = 4000). Tolerance: 1e-9 relative for α in
    // [0.05, 100] (observed ≈1e-11).
    const N0: usize = 1000;
    const LEVELS: usize = 4;
    let zeros = bessel_j2_zeros(N0 << (LEVELS - 1));
    assert!((zeros[0] - 5.135_622_301_840_683).abs() < 1e-13);
    assert!((zeros[1] - 8.417_244_140_399_865).abs() < 1e-13);
    let squares: Vec<f64> = zeros.iter().map(|z| z * z).collect();

    let partial_sums = |f: &dyn Fn(f64) -> Complex64| -> Vec<Complex64> {
        let mut sums = Vec::new();
        let mut sum = Complex64::new(0.0, 0.0);
        for (i, &n) in squares.iter().enumerate() {
            sum += f(n);
            if (i + 1) % N0 == 0 && ((i + 1) / N0).is_power_of_two() {
                sums.push(sum);
            }
        }
        sums
    };

    // Rayleigh's sum Σ 1/j²_{2,i} = 1/(4(ν+1)) = 1/12 (the 4/3 inertance).
    let rayleigh = richardson(partial_sums(&|n| Complex64::new(1.0 / n, 0.0)));
    assert!((rayleigh.re - 1.0 / 12.0).abs() < 1e-12, "{rayleigh}");

    // Fast and reference alike.
    let mut worst = [0.0f64; 2];
    for alpha in log_grid(0.05, 100.0, 60) {
        let s = J * alpha * alpha;
        let kernel = richardson(partial_sums(&|n| s / (s + n)));
        let reference = 1.0 + s / 8.0 + 0.5 * kernel;
        for (k, (name, f)) in IMPEDANCES.into_iter().enumerate() {
            let err = rel_err(f(alpha), reference);
            assert!(err <= 1e-9, "{name}, α = {alpha}: relative error {err:e}");
            worst[k] = worst[k].max(err);
        }
    }
    println!(
        "worst relative error against the Zielke sum (fast, reference): {:e}, {:e}",
        worst[0], worst[1]
    );
}

// ---------------------------------------------------------------------------
// 2. Limits
// ---------------------------------------------------------------------------

#[test]
fn small_alpha_limit() {
    // Reference: Z/R_c = 1 + jα²/6 + α⁴/1152 + O(α⁶) (Hagen–Poiseuille
    // resistance and 4/3 of the plug-flow inertance). Tolerance: 1e-9 at
    // α = 1e-3, both for the complex value and for the inertance alone
    // (Im Z/R_c)/(α²/6); and for the next real term α⁴/1152 at α = 0.01.
    // Fast and reference alike.
    for (name, f) in IMPEDANCES {
        let alpha: f64 = 1e-3;
        let z = f(alpha);
        let limit = Complex64::new(1.0, alpha * alpha / 6.0);
        assert!(rel_err(z, limit) <= 1e-9, "{name}: {z}");
        assert!(
            (z.im / (alpha * alpha / 6.0) - 1.0).abs() <= 1e-9,
            "{name}: {z}"
        );
        let alpha: f64 = 1e-2;
        let z = f(alpha);
        assert!(
            ((z.re - 1.0) / (alpha.powi(4) / 1152.0) - 1.0).abs() <= 1e-3,
            "{name}: {z}"
        );
    }
}

#[test]
fn small_alpha_excess_limit() {
    // Reference: excess = jα²/24 + α⁴/1152 − jα⁶/34560 + O(α⁸) (the
    // neglected terms are at most α⁴/1440 ≤ 7e-16 relative here; from
    // (t/6)(1 − t/12 + t²/90 − …), t = jα²/4). Tolerance: 1e-12
    // relative on each part separately, at α = 1e-6, 1e-4, 1e-3 (where the
    // difference impedance_ratio − 1 − jα²/8 has lost 12, 8 and 6 digits
    // of its imaginary part and all of its real part): fast and reference.
    for (name, f) in EXCESSES {
        for alpha in [1e-6f64, 1e-4, 1e-3] {
            let e = f(alpha);
            let im = alpha * alpha / 24.0;
            let re = alpha.powi(4) / 1152.0;
            assert!((e.im / im - 1.0).abs() <= 1e-12, "{name}, α = {alpha}: {e}");
            assert!((e.re / re - 1.0).abs() <= 1e-12, "{name}, α = {alpha}: {e}");
        }
    }
}

#[test]
fn large_alpha_asymptote() {
    // Reference: the Hankel expansion (module docs)
    //   Re Z/R_c = α/(4√2) + 3/8 + 15√2/(64α) − 135√2/(1024α³) + …,
    //   Im Z/R_c = α²/8 + α/(4√2) − 15√2/(64α) − 15/(32α²) + …,
    // so resistance/(α/(4√2)) = 1 + (3√2/2)/α + (15/8)/α² + O(α⁻⁴) and
    //    reactance/(α²/8)     = 1 + √2/α − (15√2/8)/α³ + O(α⁻⁴).
    // Tolerance: the ratios tend to 1 at the stated rate: the remainders
    // after the 1/α terms, scaled by α² (resistance) and α³ (reactance),
    // match 15/8 and −15√2/8 to within 2/α² and 4/α, at α = 30, 100, 1e3, 1e4
    // (the first in the Bessel branch, the others in the asymptotic one).
    // Fast and reference alike.
    for (alpha, (name, f)) in [30.0, 100.0, 1e3, 1e4]
        .into_iter()
        .flat_map(|a| IMPEDANCES.map(|f| (a, f)))
    {
        let z = f(alpha);
        let resistance = z.re / (alpha / (4.0 * SQRT_2));
        let reactance = z.im / (alpha * alpha / 8.0);
        assert!(
            (resistance - 1.0).abs() <= 2.2 / alpha,
            "{name}, α = {alpha}"
        );
        assert!(
            (reactance - 1.0).abs() <= 1.5 / alpha,
            "{name}, α = {alpha}"
        );
        let r_rest = (resistance - 1.0 - 1.5 * SQRT_2 / alpha) * alpha.powi(2);
        let x_rest = (reactance - 1.0 - SQRT_2 / alpha) * alpha.powi(3);
        assert!(
            (r_rest - 15.0 / 8.0).abs() <= 2.0 / alpha.powi(2),
            "{name}, α = {alpha}: {r_rest}"
        );
        assert!(
            (x_rest + 15.0 * SQRT_2 / 8.0).abs() <= 4.0 / alpha,
            "{name}, α = {alpha}: {x_rest}"
        );
    }
}

#[test]
fn spec_example_points() {
    // Reference: the specification's example (10 Hz, μ = 0.08 Pa s,
    // ρ = 870 kg/m³): α = 4.1 / 8.3 / 12.4 and Re Z/R_c = 1.19 / 1.88 / 2.59
    // for d = 10 / 20 / 30 mm. Tolerance: half a unit of the quoted last digit.
    let nu = 0.08 / 870.0;
    let omega = 2.0 * PI * 10.0;
    for (d, alpha_spec, re_spec) in [(0.010, 4.1, 1.19), (0.020, 8.3, 1.88), (0.030, 12.4, 2.59)] {
        let alpha = 0.5 * d * (omega / nu).sqrt();
        assert!((alpha - alpha_spec).abs() <= 0.05, "d = {d}: α = {alpha}");
        for (name, f) in IMPEDANCES {
            let re = f(alpha).re;
            assert!(
                (re - re_spec).abs() <= 0.005,
                "{name}, d = {d}: Re Z/R_c = {re}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 5. Continuity of the branches
// ---------------------------------------------------------------------------

/// Largest relative jump of `f` between the f64 just below `switch`,
/// `switch` itself and the f64 just above it.
fn jump(f: fn(f64) -> Complex64, switch: f64) -> f64 {
    let below = f64::from_bits(switch.to_bits() - 1);
    let above = f64::from_bits(switch.to_bits() + 1);
    let (zb, zs, za) = (f(below), f(switch), f(above));
    rel_err(zb, zs).max(rel_err(za, zs)).max(rel_err(zb, za))
}

#[test]
fn continuous_across_switch_points() {
    // Reference: the function itself on either side of each switch point of
    // the reference evaluations (the largest f64 below it and the switch
    // point itself / the smallest f64 above it). Tolerance: 1e-10 relative
    // (observed ≈1e-15), for the impedance and for the excess.
    for switch in [SERIES_ALPHA_MAX, ASYMPTOTIC_ALPHA_MIN] {
        for (name, f) in [IMPEDANCES[1], EXCESSES[1]] {
            let err = jump(f, switch);
            assert!(err <= 1e-10, "{name} at {switch}: jump {err:e}");
        }
    }
}

/// Every switch point of the fast evaluation: the ends of the table and the
/// boundaries `2^e (1 + i/P)` of its pieces.
fn table_boundaries() -> Vec<f64> {
    let mut points = Vec::new();
    let mut octave = TABLE_ALPHA_MIN;
    while octave < TABLE_ALPHA_MAX {
        let p = TABLE_PIECES_PER_OCTAVE;
        points.extend((0..p).map(|i| octave * (1.0 + i as f64 / p as f64)));
        octave *= 2.0;
    }
    points.push(TABLE_ALPHA_MAX);
    points
}

#[test]
fn fast_continuous_at_piece_boundaries() {
    // Reference: the fast functions themselves on either side of every piece
    // boundary (as above: previous f64, the boundary, next f64), including
    // the switches to the small-α series at TABLE_ALPHA_MIN and to the Hankel
    // series at TABLE_ALPHA_MAX. Tolerance: 1e-13 relative for the impedance
    // and for the excess (each side is within ≈3e-15 of the exact value,
    // which itself moves by ≈4e-16 between neighbouring f64; observed ≈2e-15).
    let points = table_boundaries();
    assert_eq!(points.len(), 5 * TABLE_PIECES_PER_OCTAVE + 1);
    let mut worst = [0.0f64; 2];
    for &switch in &points {
        for (k, (name, f)) in [IMPEDANCES[0], EXCESSES[0]].into_iter().enumerate() {
            let err = jump(f, switch);
            assert!(err <= 1e-13, "{name} at {switch}: jump {err:e}");
            worst[k] = worst[k].max(err);
        }
    }
    println!(
        "largest jump at the piece boundaries (impedance, excess): {:e}, {:e}",
        worst[0], worst[1]
    );
}

#[test]
fn fast_matches_reference_on_dense_grid() {
    // Reference: impedance_ratio_reference and excess_ratio_reference (exact;
    // verified against mpmath above) on 20 001 log-spaced α in [1e-6, 1e4]
    // and 2 001 more in [1e4, 1e8]. Tolerance: 1e-12 relative for the
    // impedance and 1e-10 relative (to the excess itself) for the excess
    // (observed ≈1.5e-15 and ≈3e-15). The fast impedance is also exactly
    // 1 + jα²/8 + the fast excess.
    let mut worst = [0.0f64; 2];
    let grid = log_grid(1e-6, 1e4, 20_001);
    for alpha in grid.into_iter().chain(log_grid(1e4, 1e8, 2_001)) {
        let (z, e) = (impedance_ratio(alpha), excess_ratio(alpha));
        let err_z = rel_err(z, impedance_ratio_reference(alpha));
        let err_e = rel_err(e, excess_ratio_reference(alpha));
        assert!(err_z <= 1e-12, "α = {alpha}: impedance error {err_z:e}");
        assert!(err_e <= 1e-10, "α = {alpha}: excess error {err_e:e}");
        assert_eq!(z, Complex64::new(1.0 + e.re, alpha * alpha / 8.0 + e.im));
        worst[0] = worst[0].max(err_z);
        worst[1] = worst[1].max(err_e);
    }
    println!(
        "fast vs reference, worst relative error (impedance, excess): {:e}, {:e}",
        worst[0], worst[1]
    );
}

#[test]
fn excess_reference_consistent_with_impedance_reference() {
    // Reference: impedance_ratio_reference − 1 − jα²/8, computed by
    // subtraction, which is exact up to rounding of size ε |Z/R_c|.
    // Tolerance: the difference from excess_ratio_reference is at most
    // 1e-14 |Z/R_c| (observed ≈1e-15) on 2 000 log-spaced α in [1e-3, 1e6].
    let mut worst: f64 = 0.0;
    for alpha in log_grid(1e-3, 1e6, 2_000) {
        let z = impedance_ratio_reference(alpha);
        let e = excess_ratio_reference(alpha);
        let err = (z - plug(alpha) - e).norm() / z.norm();
        assert!(err <= 1e-14, "α = {alpha}: {err:e}");
        worst = worst.max(err);
    }
    println!("reference excess vs reference impedance − 1 − jα²/8: {worst:e} |Z/R_c|");
}

#[test]
fn branches_agree_where_they_overlap() {
    // Reference: each branch against its neighbour over a band around the
    // switch point, series vs Bessel on α in [0.1, 3], Bessel vs asymptotic on
    // α in [30, 1e4]. Tolerance: 1e-13 relative.
    for alpha in log_grid(0.1, 3.0, 200) {
        let err = rel_err(impedance_ratio_series(alpha), impedance_ratio_bessel(alpha));
        assert!(err <= 1e-13, "α = {alpha}: series vs Bessel {err:e}");
    }
    for alpha in log_grid(30.0, 1e4, 200) {
        let err = rel_err(
            impedance_ratio_asymptotic(alpha),
            impedance_ratio_bessel(alpha),
        );
        assert!(err <= 1e-13, "α = {alpha}: asymptotic vs Bessel {err:e}");
    }
}

// ---------------------------------------------------------------------------
// 3. The committed fitted set meets the specification
// ---------------------------------------------------------------------------

/// Largest `|Z_N/Z − 1|`, `| |Z_N/Z| − 1 |` and `|arg(Z_N/Z)|` (degrees)
/// over `alphas`.
fn fit_errors(terms: &[WeightingTerm], alphas: &[f64]) -> (f64, f64, f64) {
    let mut complex: f64 = 0.0;
    let mut magnitude: f64 = 0.0;
    let mut phase: f64 = 0.0;
    for &alpha in alphas {
        let ratio = rational_impedance_ratio(terms, alpha) / impedance_ratio(alpha);
        complex = complex.max((ratio - 1.0).norm());
        magnitude = magnitude.max((ratio.norm() - 1.0).abs());
        phase = phase.max(ratio.arg().abs().to_degrees());
    }
    (complex, magnitude, phase)
}

#[test]
fn fitted_set_meets_spec() {
    // Reference: impedance_ratio (verified above). Tolerance: the
    // specification, |Z_N/Z − 1| ≤ 1 % and |arg(Z_N/Z)| ≤ 1° on 2000
    // log-spaced α in [0.1, 50] (and the complex error |Z_N/Z − 1| ≤ 1 %);
    // in addition the committed set's own bounds (0.16 % complex, 0.14 %
    // magnitude, 0.05° phase) as a regression check, all n_i, m_i > 0, and the
    // low-frequency inertance 4/3 I_c within 1 % (it is exact by construction).
    assert_eq!(FIT_ALPHA_RANGE, (0.1, 50.0));
    assert!((4..=8).contains(&WEIGHTING_TERMS.len()));
    for t in WEIGHTING_TERMS {
        assert!(t.n > 0.0 && t.m > 0.0, "{t:?}");
    }
    let grid = log_grid(FIT_ALPHA_RANGE.0, FIT_ALPHA_RANGE.1, 2000);
    let (complex, magnitude, phase) = fit_errors(WEIGHTING_TERMS, &grid);
    println!(
        "fitted set: max |Z_N/Z − 1| {complex:e}, magnitude error {magnitude:e}, \
         phase error {phase:e}°"
    );
    assert!(complex <= 0.01 && magnitude <= 0.01 && phase <= 1.0);
    assert!(complex <= 0.0016 && magnitude <= 0.0014 && phase <= 0.05);
    // Same for the public evaluator, which must be the rational form above.
    for &alpha in &grid {
        assert_eq!(
            fitted_impedance_ratio(alpha),
            rational_impedance_ratio(WEIGHTING_TERMS, alpha)
        );
    }
    let inertance = rational_low_frequency_inertance_ratio(WEIGHTING_TERMS);
    assert!((inertance / (4.0 / 3.0) - 1.0).abs() <= 0.01, "{inertance}");
    let alpha: f64 = 1e-3;
    let z = fitted_impedance_ratio(alpha);
    assert!((z.im / (alpha * alpha / 6.0) - 1.0).abs() <= 0.01, "{z}");
}

// ---------------------------------------------------------------------------
// 4. The fitting procedure reproduces the committed set
// ---------------------------------------------------------------------------

/// Least squares `min |A x − b|` by Householder QR; `a` is row-major with
/// `cols` columns.
fn least_squares(mut a: Vec<f64>, mut b: Vec<f64>, cols: usize) -> Vec<f64> {
    let rows = b.len();
    assert_eq!(a.len(), rows * cols);
    for k in 0..cols {
        let norm = (k..rows)
            .map(|i| a[i * cols + k].powi(2))
            .sum::<f64>()
            .sqrt();
        let alpha = if a[k * cols + k] > 0.0 { -norm } else { norm };
        let mut v: Vec<f64> = (k..rows).map(|i| a[i * cols + k]).collect();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        for j in k..cols {
            let dot: f64 = (k..rows).map(|i| v[i - k] * a[i * cols + j]).sum();
            let f = 2.0 * dot / vv;
            for i in k..rows {
                a[i * cols + j] -= f * v[i - k];
            }
        }
        let dot: f64 = (k..rows).map(|i| v[i - k] * b[i]).sum();
        let f = 2.0 * dot / vv;
        for i in k..rows {
            b[i] -= f * v[i - k];
        }
    }
    let mut x = vec![0.0; cols];
    for k in (0..cols).rev() {
        let s: f64 = (k + 1..cols).map(|j| a[k * cols + j] * x[j]).sum();
        x[k] = (b[k] - s) / a[k * cols + k];
    }
    x
}

/// Solve the small dense system `M x = r` (Gaussian elimination, partial
/// pivoting); `m` is row-major `n × n`.
fn solve_dense(mut m: Vec<f64>, mut r: Vec<f64>) -> Vec<f64> {
    let n = r.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| m[i * n + k].abs().total_cmp(&m[j * n + k].abs()))
            .unwrap();
        if p != k {
            for j in 0..n {
                m.swap(k * n + j, p * n + j);
            }
            r.swap(k, p);
        }
        for i in k + 1..n {
            let f = m[i * n + k] / m[k * n + k];
            for j in k..n {
                m[i * n + j] -= f * m[k * n + j];
            }
            r[i] -= f * r[k];
        }
    }
    let mut x = vec![0.0; n];
    for k in (0..n).rev() {
        let s: f64 = (k + 1..n).map(|j| m[k * n + j] * x[j]).sum();
        x[k] = (r[k] - s) / m[k * n + k];
    }
    x
}

/// Sampled target of the fit: `α` on a log grid and the exact `Z/R_c`.
struct FitTarget {
    s: Vec<Complex64>,
    z: Vec<Complex64>,
}

impl FitTarget {
    fn new(lo: f64, hi: f64, count: usize) -> Self {
        let alphas = log_grid(lo, hi, count);
        FitTarget {
            s: alphas.iter().map(|a| J * a * a).collect(),
            z: alphas.iter().map(|&a| impedance_ratio(a)).collect(),
        }
    }

    /// For decays `n`, the weights minimising the relative complex error
    /// `Σ |(Z_N − Z)/Z|²` subject to `Σ m_i/n_i = 1/12`, and the residual
    /// (real and imaginary parts of `(Z_N − Z)/Z`).
    ///
    /// The constraint is eliminated through the last weight,
    /// `m_N = n_N (1/12 − Σ_{i<N} m_i/n_i)`.
    fn weights(&self, n: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let count = n.len();
        let last = count - 1;
        let free = last;
        let rows = 2 * self.s.len();
        let mut a = vec![0.0; rows * free];
        let mut b = vec![0.0; rows];
        for (g, (&s, &z)) in self.s.iter().zip(&self.z).enumerate() {
            let phi = |ni: f64| s / (s + ni);
            let phi_last = phi(n[last]);
            // Z_N − Z = [1 + s/8 − Z + (n_N/24) φ_N] + Σ_{i<N} m_i ½ (φ_i − (n_N/n_i) φ_N).
            let rhs = -(1.0 + s / 8.0 - z + n[last] / 24.0 * phi_last) / z;
            b[2 * g] = rhs.re;
            b[2 * g + 1] = rhs.im;
            for i in 0..free {
                let col = 0.5 * (phi(n[i]) - n[last] / n[i] * phi_last) / z;
                a[2 * g * free + i] = col.re;
                a[(2 * g + 1) * free + i] = col.im;
            }
        }
        let mut m = least_squares(a.clone(), b.clone(), free);
        let tail: f64 = m.iter().zip(n).map(|(mi, ni)| mi / ni).sum();
        m.push(n[last] * (1.0 / 12.0 - tail));
        let residual = (0..rows)
            .map(|r| (0..free).map(|i| a[r * free + i] * m[i]).sum::<f64>() - b[r])
            .collect();
        (m, residual)
    }
}

fn sum_squares(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// The fitting procedure behind `WEIGHTING_TERMS`: variable projection,
/// Levenberg–Marquardt on `ln n_i` (central-difference Jacobian) with the
/// weights from [`FitTarget::weights`]; the start is `count` decays
/// log-spaced from 20 to 3000. Returns the terms ordered by decay.
fn fit_weighting_terms(count: usize) -> Vec<WeightingTerm> {
    let target = FitTarget::new(FIT_ALPHA_RANGE.0, FIT_ALPHA_RANGE.1, 400);
    let residual = |x: &[f64]| -> Vec<f64> {
        let n: Vec<f64> = x.iter().map(|v| v.exp()).collect();
        target.weights(&n).1
    };
    let (lo, hi) = (20f64.ln(), 3000f64.ln());
    let mut x: Vec<f64> = (0..count)
        .map(|i| lo + (hi - lo) * i as f64 / (count - 1) as f64)
        .collect();
    let mut r = residual(&x);
    let mut cost = sum_squares(&r);
    let mut lambda = 1e-3;
    let h = 1e-6;
    let mut converged = false;
    'outer: for _ in 0..500 {
        // Jacobian, column by column.
        let columns: Vec<Vec<f64>> = (0..count)
            .map(|k| {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += h;
                xm[k] -= h;
                let (rp, rm) = (residual(&xp), residual(&xm));
                rp.iter()
                    .zip(&rm)
                    .map(|(p, m)| (p - m) / (2.0 * h))
                    .collect()
            })
            .collect();
        let mut jtj = vec![0.0; count * count];
        let mut jtr = vec![0.0; count];
        for i in 0..count {
            jtr[i] = columns[i].iter().zip(&r).map(|(a, b)| a * b).sum();
            for j in 0..count {
                jtj[i * count + j] = columns[i].iter().zip(&columns[j]).map(|(a, b)| a * b).sum();
            }
        }
        loop {
            let mut damped = jtj.clone();
            for i in 0..count {
                damped[i * count + i] *= 1.0 + lambda;
            }
            let step = solve_dense(damped, jtr.iter().map(|g| -g).collect());
            let x_new: Vec<f64> = x.iter().zip(&step).map(|(a, b)| a + b).collect();
            let r_new = residual(&x_new);
            let cost_new = sum_squares(&r_new);
            if cost_new < cost {
                converged = step.iter().all(|s| s.abs() < 1e-11);
                x = x_new;
                r = r_new;
                cost = cost_new;
                lambda = (lambda / 3.0).max(1e-12);
                if converged {
                    break 'outer;
                }
                break;
            }
            lambda *= 4.0;
            if lambda > 1e10 {
                converged = true; // no descent left: at the minimum to rounding
                break 'outer;
            }
        }
    }
    assert!(converged, "Levenberg–Marquardt did not converge");
    let n: Vec<f64> = x.iter().map(|v| v.exp()).collect();
    let (m, _) = target.weights(&n);
    let mut terms: Vec<WeightingTerm> = n
        .iter()
        .zip(&m)
        .map(|(&n, &m)| WeightingTerm { n, m })
        .collect();
    terms.sort_by(|a, b| a.n.total_cmp(&b.n));
    terms
}

#[test]
fn fitting_procedure_reproduces_committed_terms() {
    // Reference: the committed WEIGHTING_TERMS. Tolerance: 1e-8 relative on
    // every n_i and m_i (the committed values are the output of this fit
    // rounded to 12 significant digits; starting the optimiser elsewhere, e.g.
    // from 10..8000, changes its result by about 1e-10). The refitted set must
    // also meet the specification (1 %, 1°) with the committed set's margin.
    let terms = fit_weighting_terms(WEIGHTING_TERMS.len());
    for t in &terms {
        println!("    WeightingTerm {{ n: {:.17e}, m: {:.17e} }},", t.n, t.m);
    }
    let grid = log_grid(FIT_ALPHA_RANGE.0, FIT_ALPHA_RANGE.1, 2000);
    let (complex, magnitude, phase) = fit_errors(&terms, &grid);
    println!(
        "refitted set: max |Z_N/Z − 1| {complex:e}, magnitude error {magnitude:e}, \
         phase error {phase:e}°"
    );
    assert_eq!(terms.len(), WEIGHTING_TERMS.len());
    for (fitted, committed) in terms.iter().zip(WEIGHTING_TERMS) {
        assert!(fitted.n > 0.0 && fitted.m > 0.0, "{fitted:?}");
        assert!(
            (fitted.n / committed.n - 1.0).abs() <= 1e-8,
            "{fitted:?} vs {committed:?}"
        );
        assert!(
            (fitted.m / committed.m - 1.0).abs() <= 1e-8,
            "{fitted:?} vs {committed:?}"
        );
    }
    assert!(complex <= 0.0016 && magnitude <= 0.0014 && phase <= 0.05);
}
