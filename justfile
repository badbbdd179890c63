# Convenience wrappers over cargo; every recipe is a plain cargo command.

# The test suite (the README's test command).
test:
    cargo test --workspace

# Style checks as CI runs them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# Frequency responses of the paper's truck (unconnected, 10, 20, 30 mm).
frf:
    cargo run --release -p hps -- frf fixtures/saglam2016.json --out reports/saglam2016/frf

# The 5 km/h speed bump for each design.
bump:
    for d in 10 20 30; do cargo run --release -p hps -- simulate bump fixtures/saglam2016.json --conductor-diameter-mm $d --out reports/saglam2016/bump-d$d; done
    cargo run --release -p hps -- simulate bump fixtures/saglam2016.json --unconnected --out reports/saglam2016/bump-unconnected

# Benchmarks (criterion).
bench:
    cargo bench -p hps-frf
    cargo bench -p hps-sim
