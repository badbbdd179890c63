//! Tests of the road inputs against closed forms, independent spectra and direct sums.

use std::f64::consts::PI;

use hps_road::{
    AxleInputs, Band, CsvError, MeasuredRoad, RampIn, RandomRoad, RandomRoadSpec, RoadClass,
    RoadError, RoadInput, RoadProfile, Speed, SpeedBump, N0,
};
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

fn paper_band() -> Band {
    Band::new(0.01, 0.5).unwrap()
}

fn class_a_road(seed: u64) -> RandomRoad {
    RandomRoad::synthesize(&RandomRoadSpec::new(RoadClass::A, paper_band(), seed)).unwrap()
}

/// Deterministic scattered points in [lo, hi) (golden-ratio sequence).
fn scattered(count: usize, lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (0..count).map(move |i| lo + (hi - lo) * ((i as f64 * 0.618_033_988_749_895) % 1.0))
}

/// Simpson's rule of `f` over `[a, b]` in the variable u = ln x, `m` (even) intervals.
fn simpson_log(f: impl Fn(f64) -> f64, a: f64, b: f64, m: usize) -> f64 {
    let (ua, ub) = (a.ln(), b.ln());
    let h = (ub - ua) / m as f64;
    let g = |u: f64| {
        let x = u.exp();
        f(x) * x
    };
    let mut s = g(ua) + g(ub);
    for i in 1..m {
        s += g(ua + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

// ---------------------------------------------------------------- speed bump

#[test]
fn bump_matches_closed_form() {
    let (h, l) = (0.10, 1.0);
    let bump = SpeedBump::new(h, l).unwrap();
    // z = H/2 (1 − cos 2πx/L), dz/dx = (πH/L) sin 2πx/L (MODEL §3.9).
    assert!((bump.height(0.5) - h).abs() < 1e-15);
    assert!((bump.height(0.25) - h / 2.0).abs() < 1e-15);
    assert!((bump.slope(0.25) - PI * h / l).abs() < 1e-14);
    assert!(bump.slope(0.5).abs() < 1e-15);
    for x in [-5.0, -1e-9, 1.0 + 1e-9, 3.0] {
        assert_eq!((bump.height(x), bump.slope(x)), (0.0, 0.0));
    }
    // Slope continuous at both ends: from inside it tends to 0 like
    // (2π²H/L²) ε ≈ 2e-9 at ε = 1e-9 m.
    assert!(bump.slope(1e-9).abs() < 3e-9 && bump.slope(l - 1e-9).abs() < 3e-9);
    // Slope is the derivative of the height (central differences, error ~ δ² z‴/6).
    let d = 1e-6;
    for x in scattered(50, 0.001, 0.999) {
        let fd = (bump.height(x + d) - bump.height(x - d)) / (2.0 * d);
        assert!((fd - bump.slope(x)).abs() < 1e-8, "x = {x}");
    }
    assert_eq!(bump.kinks(), vec![0.0, l]);
    assert!(bump.height(f64::NAN).is_nan());
}

#[test]
fn bump_rejects_bad_dimensions() {
    let check = |h: f64, l: f64, needle: &str| {
        let text = SpeedBump::new(h, l).unwrap_err().to_string();
        assert!(text.contains(needle), "{text:?} lacks {needle:?}");
    };
    check(0.0, 1.0, "bump height H = 0 m");
    check(-0.1, 1.0, "bump height H = -0.1 m");
    check(f64::NAN, 1.0, "bump height H = NaN m");
    check(0.1, 0.0, "bump length L_b = 0 m");
    check(0.1, f64::INFINITY, "bump length L_b = inf m");
}

// ---------------------------------------------------------------- ISO 8608

#[test]
fn road_classes_parse_and_have_the_iso_geometric_means() {
    // ISO 8608 class geometric means (×1e-6 m³ at n0 = 0.1 cycles/m).
    let expected = [16.0, 64.0, 256.0, 1024.0, 4096.0];
    for (letter, (class, g)) in ["A", "B", "C", "D", "E"]
        .iter()
        .zip(RoadClass::ALL.iter().zip(expected))
    {
        assert_eq!(letter.parse::<RoadClass>().unwrap(), *class);
        assert_eq!(letter.to_lowercase().parse::<RoadClass>().unwrap(), *class);
        assert_eq!(class.to_string(), *letter);
        assert!((class.gd_n0() - g * 1e-6).abs() < 1e-18);
    }
    let err = "F".parse::<RoadClass>().unwrap_err();
    assert_eq!(
        err,
        RoadError::UnknownRoadClass {
            value: "F".to_string()
        }
    );
    assert!(err.to_string().contains("\"F\""));
}

#[test]
fn spatial_and_temporal_psd_follow_the_iso_law() {
    let c = RoadClass::C;
    let g0 = 256e-6;
    // G_d(n) = G_d(n0) (n/n0)^−2.
    assert!((c.spatial_psd(N0) - g0).abs() < 1e-18);
    assert!((c.spatial_psd(0.2) - g0 / 4.0).abs() < 1e-18);
    assert!((c.spatial_psd(0.01) - 100.0 * g0).abs() < 1e-15);
    assert!(c.spatial_psd(0.0).is_nan() && c.spatial_psd(-1.0).is_nan());
    // G_z(f) = G_d(f/V)/V: at V = 25 m/s, f = 2.5 Hz is n = n0.
    let v = Speed::from_kmh(90.0).unwrap();
    assert!((v.mps() - 25.0).abs() < 1e-14);
    assert!((c.temporal_psd(2.5, v) - g0 / 25.0).abs() < 1e-18);
    // Velocity PSD (2πf)² G_z is white: (2π n0)² G_d(n0) V.
    let white = (2.0 * PI * N0).powi(2) * g0 * 25.0;
    for f in [0.3, 1.0, 9.6] {
        assert!((c.temporal_velocity_psd(f, v) / white - 1.0).abs() < 1e-13);
    }
}

#[test]
fn band_variance_closed_form_agrees_with_quadrature() {
    let band = paper_band();
    let class = RoadClass::B;
    let closed = class.band_variance(band);
    // Reference: Simpson quadrature of G_d over the band, in ln n.
    let spatial = simpson_log(|n| class.spatial_psd(n), 0.01, 0.5, 2000);
    assert!(
        (closed / spatial - 1.0).abs() < 1e-10,
        "{closed} vs {spatial}"
    );
    // The temporal PSD integrates to the same variance at any speed.
    let v = Speed::from_mps(17.0).unwrap();
    let (f0, f1) = band.frequencies(v);
    let temporal = simpson_log(|f| class.temporal_psd(f, v), f0, f1, 2000);
    assert!((closed / temporal - 1.0).abs() < 1e-10);
    // And its value: 64e-6 · 0.01 · (100 − 2) m².
    assert!((closed - 64e-6 * 0.01 * 98.0).abs() < 1e-18);
}

#[test]
fn band_and_speed_are_validated() {
    for (lo, hi) in [
        (0.0, 0.5),
        (-0.1, 0.5),
        (0.5, 0.01),
        (0.1, 0.1),
        (f64::NAN, 0.5),
        (0.01, f64::INFINITY),
    ] {
        let err = Band::new(lo, hi).unwrap_err();
        assert!(matches!(err, RoadError::Band { .. }), "{err:?}");
        assert!(err.to_string().contains(&format!("n_min = {lo} cycles/m")));
    }
    for v in [0.0, -3.0, f64::NAN, f64::INFINITY] {
        let text = Speed::from_mps(v).unwrap_err().to_string();
        assert!(text.contains(&format!("speed = {v} m/s")), "{text}");
        let text = Speed::from_kmh(v).unwrap_err().to_string();
        assert!(text.contains(&format!("speed = {v} km/h")), "{text}");
    }
}

// ---------------------------------------------------------------- random road

#[test]
fn synthesized_psd_matches_the_iso_target_in_third_octave_bands() {
    let road = class_a_road(11);
    let class = RoadClass::A;
    let d = road.length();
    // Independent estimate: FFT of the evaluated profile over its true period
    // 2D (so every component falls on an FFT bin), one-sided periodogram.
    let period = road.period();
    let m = 16384;
    let dx = period / m as f64;
    let mut buf: Vec<Complex64> = (0..m)
        .map(|i| Complex64::new(road.height(i as f64 * dx), 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(m).process(&mut buf);
    let power: Vec<f64> = (0..m / 2)
        .map(|j| 2.0 * buf[j].norm_sqr() / (m as f64 * m as f64))
        .collect();
    let dn = 1.0 / period;

    // Nothing outside the band (no leakage, no aliasing).
    let total: f64 = power.iter().sum();
    let outside: f64 = (0..m / 2)
        .filter(|&j| {
            let n = j as f64 * dn;
            !(0.01..=0.5).contains(&n)
        })
        .map(|j| power[j])
        .sum();
    assert!(outside < 1e-10 * total, "outside {outside:e} of {total:e}");

    // 1/3-octave bands about n0 inside [0.01, 0.5], edges snapped to whole
    // synthesis bins (multiples of 1/D).
    let mut bands = 0;
    for k in -9..=6 {
        let centre = N0 * 2f64.powf(k as f64 / 3.0);
        let lo = (centre * 2f64.powf(-1.0 / 6.0) * d).round() / d;
        let hi = (centre * 2f64.powf(1.0 / 6.0) * d).round() / d;
        let measured: f64 = (0..m / 2)
            .filter(|&j| {
                let n = j as f64 * dn;
                n >= lo && n < hi
            })
            .map(|j| power[j])
            .sum::<f64>()
            / (hi - lo);
        // Reference: the mean ISO 8608 PSD over the band, in closed form.
        let target = class.gd_n0() * N0 * N0 * (1.0 / lo - 1.0 / hi) / (hi - lo);
        let ratio = measured / target;
        // The amplitudes are deterministic (only the phases are random), so
        // the agreement is far inside the 10 % a random-amplitude synthesis
        // would need: the residual is the midpoint rule, < 0.2 %.
        assert!((ratio - 1.0).abs() <= 0.02, "band {lo}–{hi}: ratio {ratio}");
        bands += 1;
    }
    assert_eq!(bands, 16);
}

#[test]
fn mean_square_is_the_component_sum_and_the_band_variance() {
    let road = class_a_road(3);
    let sum_a2 = road.mean_square();
    let direct: f64 = road
        .components()
        .iter()
        .map(|c| c.amplitude * c.amplitude / 2.0)
        .sum();
    assert_eq!(sum_a2, direct);
    // Σ a_k²/2 = Σ G_d(n_k) Δn, a midpoint rule of the closed-form band
    // variance; the rule's error for n^−2 is ≈ Δn²/(4 n²) per bin, < 0.5 %.
    let closed = RoadClass::A.band_variance(paper_band());
    assert!((sum_a2 / closed - 1.0).abs() < 5e-3, "{sum_a2} vs {closed}");

    // z² is D-periodic (z(x + D) = −z(x)), so the rectangle rule over any
    // window of length D gives its mean exactly, up to interpolation error.
    let d = road.length();
    let m = 8192;
    let x0 = 123.4;
    let samples: Vec<f64> = (0..m)
        .map(|i| road.height(x0 + i as f64 * d / m as f64))
        .collect();
    let mean_sq = samples.iter().map(|z| z * z).sum::<f64>() / m as f64;
    assert!(
        (mean_sq / sum_a2 - 1.0).abs() < 1e-6,
        "{mean_sq} vs {sum_a2}"
    );
    // The sample variance about the window's mean equals the band variance
    // within sampling error (the mean is O(a/(nD)), here ≪ 1 % of σ²).
    let mean = samples.iter().sum::<f64>() / m as f64;
    let var = samples.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / m as f64;
    assert!((var / closed - 1.0).abs() < 1e-2, "{var} vs {closed}");
}

#[test]
fn same_seed_is_bit_identical_and_another_seed_differs() {
    let a = class_a_road(42);
    let b = class_a_road(42);
    let c = class_a_road(43);
    assert_eq!(a.components(), b.components());
    let mut diff2 = 0.0;
    let xs: Vec<f64> = scattered(1000, -2500.0, 2500.0).collect();
    for &x in &xs {
        assert_eq!(a.height(x).to_bits(), b.height(x).to_bits());
        assert_eq!(a.slope(x).to_bits(), b.slope(x).to_bits());
        diff2 += (a.height(x) - c.height(x)).powi(2);
    }
    // Independent phases: the difference has RMS √2 σ; demand at least σ/2.
    let rms_diff = (diff2 / xs.len() as f64).sqrt();
    assert!(rms_diff > 0.5 * a.mean_square().sqrt(), "{rms_diff}");
}

#[test]
fn interpolation_matches_the_direct_cosine_sum() {
    let road = class_a_road(5);
    let rms = road.mean_square().sqrt();
    let slope_rms = road
        .components()
        .iter()
        .map(|c| 0.5 * (c.amplitude * 2.0 * PI * c.wavenumber).powi(2))
        .sum::<f64>()
        .sqrt();
    let (mut e2, mut emax, mut s2, mut smax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let count = 3000;
    for x in scattered(count, -3000.0, 3000.0) {
        let (z, s) = road.height_and_slope(x);
        let ez = z - road.direct_height(x);
        let es = s - road.direct_slope(x);
        e2 += ez * ez;
        s2 += es * es;
        emax = emax.max(ez.abs());
        smax = smax.max(es.abs());
    }
    // Reference: the direct sum of the 490 cosines.
    assert!((e2 / count as f64).sqrt() <= 1e-6 * rms);
    assert!(
        emax <= 1e-6 * rms,
        "max height error {:e} of rms",
        emax / rms
    );
    // The slope is the derivative of the cubic: one order less accurate.
    assert!((s2 / count as f64).sqrt() <= 1e-5 * slope_rms);
    assert!(
        smax <= 1e-4 * slope_rms,
        "max slope error {:e} of rms",
        smax / slope_rms
    );
}

#[test]
fn random_profile_flips_sign_over_d_and_repeats_over_2d() {
    let road = class_a_road(9);
    let d = road.length();
    let scale = road.mean_square().sqrt();
    for x in scattered(200, -1500.0, 1500.0) {
        // Each component has n_k D = k + ½ (closed form of the synthesis).
        assert!((road.direct_height(x + d) + road.direct_height(x)).abs() < 1e-10 * scale);
        assert!((road.height(x + d) + road.height(x)).abs() < 1e-9 * scale);
        assert!((road.height(x + 2.0 * d) - road.height(x)).abs() < 1e-9 * scale);
    }
}

#[test]
fn random_road_spec_errors() {
    let narrow = Band::new(0.0101, 0.0104).unwrap();
    let err = RandomRoad::synthesize(&RandomRoadSpec::new(RoadClass::A, narrow, 1)).unwrap_err();
    assert!(matches!(err, RoadError::EmptyBand { .. }), "{err:?}");
    let mut spec = RandomRoadSpec::new(RoadClass::A, paper_band(), 1);
    spec.length = 0.0;
    let text = RandomRoad::synthesize(&spec).unwrap_err().to_string();
    assert!(text.contains("analysed length D = 0 m"), "{text}");
    let mut huge = RandomRoadSpec::new(RoadClass::A, Band::new(0.01, 100.0).unwrap(), 1);
    huge.length = 10_000.0;
    let err = RandomRoad::synthesize(&huge).unwrap_err();
    assert!(matches!(err, RoadError::GridTooLarge { .. }), "{err:?}");
}

// ---------------------------------------------------------------- ramp-in

#[test]
fn ramp_in_tapers_smoothly_and_its_slope_is_exact() {
    let v = Speed::from_mps(25.0).unwrap();
    let x_s = 10.0;
    let ramp = RampIn::over_duration(class_a_road(2), x_s, 3.0, v).unwrap();
    assert_eq!(ramp.length(), 75.0);
    let inner = ramp.inner();
    // Flat before, untouched after, half-way at the midpoint (w = ½(1 − cos πs)).
    for x in [-100.0, 0.0, x_s] {
        assert_eq!(ramp.height_and_slope(x), (0.0, 0.0));
    }
    for x in [85.0, 85.5, 400.0] {
        assert_eq!(ramp.height_and_slope(x), inner.height_and_slope(x));
    }
    assert!((ramp.height(x_s + 37.5) - 0.5 * inner.height(x_s + 37.5)).abs() < 1e-18);
    // Reference for the slope: central differences of the height.
    let slope_scale = 2.0 * PI * 0.5 * inner.mean_square().sqrt();
    let d = 1e-5;
    for x in scattered(300, x_s - 5.0, x_s + 80.0) {
        let fd = (ramp.height(x + d) - ramp.height(x - d)) / (2.0 * d);
        assert!((fd - ramp.slope(x)).abs() < 1e-8 * slope_scale, "x = {x}");
    }
    assert_eq!(ramp.kinks(), vec![x_s, x_s + 75.0]);
    let text = RampIn::new(inner.clone(), 0.0, -1.0)
        .unwrap_err()
        .to_string();
    assert!(text.contains("ramp-in length = -1 m"), "{text}");
}

// ---------------------------------------------------------------- measured road

#[test]
fn measured_road_parses_comments_and_reproduces_a_line() {
    let text = "# road survey, heights in m\r\n\
                distance_m, height_m\r\n\
                \r\n\
                0.0, 0.02   # start\r\n\
                0.5,0.025\r\n\
                2.0 ,0.04\r\n\
                # gap in the survey\n\
                5.0,0.07\n";
    let road = MeasuredRoad::from_csv(text).unwrap();
    assert_eq!(road.distances(), &[0.0, 0.5, 2.0, 5.0]);
    assert_eq!(road.range(), (0.0, 5.0));
    // The points lie on z = 0.02 + 0.01 x; PCHIP reproduces straight lines.
    for x in scattered(100, 0.0, 5.0) {
        let (z, s) = road.height_and_slope(x);
        assert!((z - (0.02 + 0.01 * x)).abs() < 1e-15, "x = {x}");
        assert!((s - 0.01).abs() < 1e-14);
    }
    // Outside: flat at the end heights (documented extension), slope 0.
    assert_eq!(road.height_and_slope(-3.0), (0.02, 0.0));
    assert_eq!(road.height_and_slope(9.0), (0.07, 0.0));
    assert_eq!(road.kinks(), vec![0.0, 5.0]);
}

#[test]
fn measured_road_is_monotone_and_c1() {
    // A step in the data: PCHIP must not overshoot (Fritsch–Carlson). The
    // slope at x = 1 and x = 2 is 0 (a flat neighbour), so on [1, 2] the curve
    // is the Hermite smoothstep 3θ² − 2θ³ (closed form).
    let road =
        MeasuredRoad::from_points(vec![0.0, 1.0, 2.0, 3.0], vec![0.0, 0.0, 1.0, 1.0]).unwrap();
    assert!((road.height(1.5) - 0.5).abs() < 1e-15);
    assert!((road.height(1.25) - 0.15625).abs() < 1e-15);
    for x in scattered(500, -1.0, 4.0) {
        let z = road.height(x);
        assert!((0.0..=1.0).contains(&z), "overshoot {z} at {x}");
    }
    // Uneven spacing and a local extremum: slope continuous at the points and
    // equal to the derivative of the height.
    let road = MeasuredRoad::from_points(
        vec![0.0, 0.3, 1.0, 1.2, 2.5, 4.0],
        vec![0.0, 0.01, 0.015, 0.012, -0.004, 0.0],
    )
    .unwrap();
    for &x in &road.distances()[1..5] {
        let (l, r) = (road.slope(x - 1e-12), road.slope(x + 1e-12));
        assert!((l - r).abs() < 1e-9, "slope jump at {x}: {l} vs {r}");
    }
    let d = 1e-6;
    for x in scattered(200, 0.01, 3.99) {
        let fd = (road.height(x + d) - road.height(x - d)) / (2.0 * d);
        assert!((fd - road.slope(x)).abs() < 1e-7, "x = {x}");
    }
}

#[test]
fn csv_errors_name_the_line_the_column_and_the_value() {
    let check = |text: &str, expected: CsvError, needles: &[&str]| {
        let err = MeasuredRoad::from_csv(text).unwrap_err();
        assert_eq!(err, expected);
        let msg = err.to_string();
        for n in needles {
            assert!(msg.contains(n), "{msg:?} lacks {n:?}");
        }
    };
    check("", CsvError::Empty, &["empty"]);
    check("# nothing\n\n", CsvError::Empty, &["distance_m,height_m"]);
    check(
        "x,z\n0,0\n1,1\n",
        CsvError::Header {
            line: 1,
            found: "x,z".into(),
        },
        &["line 1", "\"x,z\""],
    );
    check(
        "distance_m,height_m\n",
        CsvError::TooFewPoints { found: 0 },
        &["0 data"],
    );
    check(
        "distance_m,height_m\n0,0\n1,abc\n",
        CsvError::NotANumber {
            line: 3,
            column: "height_m",
            value: "abc".into(),
            unit: "m",
        },
        &["line 3", "height_m", "\"abc\""],
    );
    check(
        "distance_m,height_m\n# c\n0,0\nfar,0\n",
        CsvError::NotANumber {
            line: 4,
            column: "distance_m",
            value: "far".into(),
            unit: "m",
        },
        &["line 4", "distance_m"],
    );
    check(
        "distance_m,height_m\n0,0\n1,0\n1,0.1\n",
        CsvError::NotIncreasing {
            line: 4,
            value: 1.0,
            previous: 1.0,
        },
        &["line 4", "distance_m", "not greater"],
    );
    check(
        "distance_m,height_m\n0,0\n1,NaN\n",
        CsvError::NotFinite {
            line: 3,
            column: "height_m",
            value: "NaN".into(),
            unit: "m",
        },
        &["line 3", "height_m", "not finite"],
    );
    check(
        "distance_m,height_m\n0,0,7\n",
        CsvError::FieldCount {
            line: 2,
            found: 3,
            expected: 2,
        },
        &["line 2", "3 field"],
    );
    let err = MeasuredRoad::from_points(vec![0.0, 1.0, 0.5], vec![0.0; 3]).unwrap_err();
    assert!(matches!(err, RoadError::Point { index: 2, .. }), "{err:?}");
}

// ---------------------------------------------------------------- axle inputs

#[test]
fn axle_inputs_apply_exact_delays_and_list_bump_breakpoints() {
    let (h, l) = (0.10, 1.0);
    let v = Speed::from_kmh(5.0).unwrap();
    let vm = v.mps();
    let axles = vec![0.0, 3.8, 3.8 + 1.305];
    // MODEL §3.9: the front axle reaches the bump at t = 0.5 s.
    let inputs =
        AxleInputs::new(SpeedBump::new(h, l).unwrap(), v, axles.clone(), -0.5 * vm).unwrap();
    for (j, &xj) in axles.iter().enumerate() {
        // Closed form: axle j is at the crest at t = 0.5 + (x_j + L/2)/V.
        let t_peak = 0.5 + (xj + l / 2.0) / vm;
        let at_peak = inputs.input(j, t_peak).unwrap();
        assert!((at_peak.height - h).abs() < 1e-12);
        // Road velocity V dz/dx against the closed-form slope (πH/L) sin(2πx/L).
        let t = 0.5 + (xj + 0.3) / vm;
        let vel = inputs.input(j, t).unwrap().velocity;
        assert!((vel - vm * PI * h / l * (2.0 * PI * 0.3).sin()).abs() < 1e-12);
        // And against a central difference of the height in time.
        let dt = 1e-6;
        let fd = (inputs.input(j, t + dt).unwrap().height
            - inputs.input(j, t - dt).unwrap().height)
            / (2.0 * dt);
        assert!((fd - vel).abs() < 1e-8);
    }
    assert!(inputs.input(3, 1.0).is_none());

    let mut buf = [RoadInput::default(); 3];
    inputs.inputs_into(3.4, &mut buf).unwrap();
    for (j, b) in buf.iter().enumerate() {
        assert_eq!(*b, inputs.input(j, 3.4).unwrap());
    }
    let err = inputs.inputs_into(3.4, &mut buf[..2]).unwrap_err();
    assert!(matches!(
        err,
        RoadError::Length {
            found: 2,
            expected: 3,
            ..
        }
    ));

    // Breakpoints: each axle's entry 0.5 + x_j/V and exit 0.5 + (x_j + L)/V.
    let mut expected: Vec<f64> = axles
        .iter()
        .flat_map(|&xj| [0.5 + xj / vm, 0.5 + (xj + l) / vm])
        .collect();
    expected.sort_by(f64::total_cmp);
    let got = inputs.breakpoints(0.0, 20.0);
    assert_eq!(got.len(), 6);
    for (g, e) in got.iter().zip(&expected) {
        assert!((g - e).abs() < 1e-12, "{got:?} vs {expected:?}");
    }
    // Only times inside the open window are listed.
    assert_eq!(inputs.breakpoints(1.0, 3.0).len(), 1);
}

#[test]
fn axle_inputs_are_validated() {
    let v = Speed::from_mps(20.0).unwrap();
    let bump = SpeedBump::new(0.1, 1.0).unwrap();
    let err = AxleInputs::new(bump, v, vec![0.0, -3.8], 0.0).unwrap_err();
    assert_eq!(
        err,
        RoadError::AxlePosition {
            index: 1,
            value: -3.8
        }
    );
    assert!(err.to_string().contains("[1] = -3.8 m"));
    let err = AxleInputs::new(bump, v, vec![], 0.0).unwrap_err();
    assert!(matches!(err, RoadError::Empty { .. }));
    let text = AxleInputs::new(bump, v, vec![0.0], f64::NAN)
        .unwrap_err()
        .to_string();
    assert!(text.contains("front axle start position = NaN m"), "{text}");
}

/// Two tracks: a one-sided bump (left the bump, right `None`, a flat road)
/// gives each left wheel the bump at its delay and each right wheel zero;
/// the breakpoints are the left wheels' only. A two-track CSV gives both
/// tracks at the same distances; a track index without a road is refused.
#[test]
fn axle_inputs_on_two_tracks_and_two_track_csvs() {
    let (h, l) = (0.10, 1.0);
    let v = Speed::from_kmh(5.0).unwrap();
    let vm = v.mps();
    let bump = SpeedBump::new(h, l).unwrap();
    let x = vec![0.0, 0.0, 3.8, 3.8];
    let inputs =
        AxleInputs::with_tracks(vec![Some(bump), None], vec![0, 1, 0, 1], v, x.clone(), 0.0)
            .unwrap();
    for (j, &xj) in x.iter().enumerate() {
        let t_peak = (xj + l / 2.0) / vm;
        let z = inputs.input(j, t_peak).unwrap().height;
        let want = if j % 2 == 0 { h } else { 0.0 };
        assert!((z - want).abs() < 1e-12, "{j}: {z}");
    }
    let both = AxleInputs::new(bump, v, vec![0.0, 3.8], 0.0).unwrap();
    assert_eq!(
        inputs.breakpoints(-1.0, 100.0),
        both.breakpoints(-1.0, 100.0)
    );
    let err = AxleInputs::with_tracks(vec![bump], vec![0, 1], v, vec![0.0, 0.0], 0.0).unwrap_err();
    assert!(err.to_string().contains("track 1"), "{err}");

    let csv = "distance_m,left_height_m,right_height_m\n0,0,0\n1,0.01,-0.02\n2,0,0\n";
    let t = MeasuredRoad::tracks_from_csv(csv).unwrap();
    assert_eq!(t.len(), 2);
    assert!((t[0].height(1.0) - 0.01).abs() < 1e-15 && (t[1].height(1.0) + 0.02).abs() < 1e-15);
    let e = MeasuredRoad::from_csv(csv).unwrap_err();
    assert!(e.to_string().contains("two-track"), "{e}");
    let e = MeasuredRoad::tracks_from_csv("distance_m,left_height_m,right_height_m\n0,0\n")
        .unwrap_err();
    assert!(e.to_string().contains("expected 3"), "{e}");
}
