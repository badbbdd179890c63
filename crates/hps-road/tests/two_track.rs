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
/// 2D and take their FFTs (component k sits in bin 2k + 1, an estimate that
/// goes through the tabulation and the Hermite interpolation, not through
/// the cosines). Per bin, the co-spectrum over the power,
/// `Re(X_L X_R*) / |X_L|²`, is ρ(n_k) (to 1e-6: the interpolation error is
/// below 1e-7 of the RMS height), and both tracks have the same power.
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
    let (mut worst, mut worst_power, mut quad) = (0.0f64, 0.0f64, 0.0f64);
    for k in k_lo..=k_hi {
        let nk = (k as f64 + 0.5) / s.length;
        let j = 2 * k + 1;
        let cross = l[j] * r[j].conj() / l[j].norm_sqr();
        worst = worst.max((cross.re - coh.at(nk)).abs());
        worst_power = worst_power.max((r[j].norm_sqr() / l[j].norm_sqr() - 1.0).abs());
        quad += cross.im;
    }
    assert!(worst < 1e-6, "co-spectrum off by {worst}");
    assert!(worst_power < 1e-6, "power ratio off by {worst_power}");
    // The quadrature part alternates in sign: the sum over the band of
    // terms ±√(1 − ρ²), decreasing in magnitude towards 1, is at most one
    // term in magnitude (an alternating series).
    assert!(quad.abs() <= 1.0 + 1e-6, "{quad}");
    assert!((two.right.mean_square() / two.left.mean_square() - 1.0).abs() < 1e-12);
}
