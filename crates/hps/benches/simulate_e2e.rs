//! End to end: `hps simulate road` as a user runs it (process start, road
//! synthesis, integration, the CSV streamed to disk, the SVG), on the
//! class-A road at 90 km/h. Simulated time per wall-clock time is the
//! figure of merit (BENCHMARKS.md); the 1 km road is the default, the 20 km
//! one shows the steady rate once start-up is amortised.

use std::path::PathBuf;
use std::process::Command;

use criterion::{criterion_group, criterion_main, Criterion};

fn run(distance_m: &str, out: &PathBuf) {
    let fixture = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/saglam2016.json"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_hps"))
        .args([
            "simulate",
            "road",
            fixture,
            "--speed-kmh",
            "90",
            "--distance-m",
            distance_m,
        ])
        .arg("--out")
        .arg(out)
        .output()
        .expect("hps runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn bench(c: &mut Criterion) {
    let out = std::env::temp_dir().join(format!("hps-bench-e2e-{}", std::process::id()));
    let mut g = c.benchmark_group("simulate_road_e2e");
    g.sample_size(10);
    // Simulated: 6 s (ramp-in and settling) + (D + wheelbase 5.105 m) / 25 m/s.
    for (d, simulated_s) in [("1000", 46.2042), ("20000", 806.2042)] {
        g.bench_function(
            format!("class A, 90 km/h, {d} m ({simulated_s:.1} s simulated)"),
            |b| b.iter(|| run(d, &out)),
        );
    }
    g.finish();
    std::fs::remove_dir_all(&out).ok();
}

criterion_group!(benches, bench);
criterion_main!(benches);
