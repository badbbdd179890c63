//! The two-track road of MODEL.md §6: with coherence one the tracks are the
//! single-track road; with the isotropic coherence the sample
//! cross-spectrum of the synthesised tracks follows ρ(n) within its
//! sampling error.

use hps_road::{Band, Coherence, RandomRoad, RandomRoadSpec, RoadClass, RoadProfile, TwoTrackRoad};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

fn spec() -> RandomRoadSpec {
    RandomRoadSpec::new(RoadClass::A, Band::new(0.01, 0.5).unwrap(), 7)
}

/// ρ ≡ 1: both tracks equal the single-track road bit for bit (the
/// paper's case, MODEL.md §6's special case).
#[test]
fn coherence_one_gives_two_identical_tracks() {
    let two = TwoTrackRoad::synthesize(&spec(), &Coherence::One).unwrap();
    let one = RandomRoad::synthesize(&spec()).unwrap();
    for k in 0..2000 {
        let x = k as f64 * 0.737 - 50.0;
        let (l, r, s) = (
            two.left.height_and_slope(x),
            two.right.height_and_slope(x),
            one.height_and_slope(x),
        );
        assert_eq!(l, s);
        assert_eq!(r, s);
    }
}

/// Isotropic coherence, B = 1.9 m: sample both tracks over their period
/// 2D, take their FFTs (component k sits in bin 2k + 1), and per bin
/// `c = Re(X_L X_R*) / |X_L|²`, which is `ρ + √(1−ρ²) cos(φ − ψ)` with
/// independent phases: mean ρ, variance (1 − ρ²)/2. Over each band the
/// mean of c lies within 4 standard errors of the mean of ρ(n).
#[test]
fn the_sample_cross_spectrum_follows_the_isotropic_coherence() {
    let coh = Coherence::Isotropic { track_m: 1.9 };
    let s = spec();
    let two = TwoTrackRoad::synthesize(&s, &coh).unwrap();
    let n = 8192;
    let period = 2.0 * s.length;
    let sample = |r: &RandomRoad| -> Vec<Complex64> {
        (0..n)
            .map(|m| Complex64::new(r.height_and_slope(m as f64 * period / n as f64).0, 0.0))
            .collect()
    };
    let (mut l, mut r) = (sample(&two.left), sample(&two.right));
    let fft = FftPlanner::new().plan_fft_forward(n);
    fft.process(&mut l);
    fft.process(&mut r);
    let k_lo = (0.01 * s.length - 0.5).ceil() as usize;
    let k_hi = (0.5 * s.length - 0.5).floor() as usize;
    let mut checked = 0;
    for (lo, hi) in [(0.01, 0.05), (0.05, 0.1), (0.1, 0.2), (0.2, 0.5)] {
        let (mut sum_c, mut sum_rho, mut sum_var, mut m) = (0.0, 0.0, 0.0, 0.0);
        for k in k_lo..=k_hi {
            let nk = (k as f64 + 0.5) / s.length;
            if nk < lo || nk >= hi {
                continue;
            }
            let j = 2 * k + 1;
            let c = (l[j] * r[j].conj()).re / l[j].norm_sqr();
            let rho = coh.at(nk);
            sum_c += c;
            sum_rho += rho;
            sum_var += 0.5 * (1.0 - rho * rho);
            m += 1.0;
        }
        let se = (sum_var / m).sqrt() / m.sqrt();
        let (mean_c, mean_rho) = (sum_c / m, sum_rho / m);
        assert!(
            (mean_c - mean_rho).abs() < 4.0 * se + 1e-9,
            "band {lo}-{hi}: {mean_c} vs {mean_rho} (se {se})"
        );
        checked += 1;
    }
    assert_eq!(checked, 4);
    // The right track has the class's spectrum too: equal mean squares
    // within the sampling error of the ρ-mixing (a few per cent here).
    let ratio = two.right.mean_square() / two.left.mean_square();
    assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
}
