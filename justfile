# Convenience wrappers over cargo; every recipe is a plain cargo command.

# The test suite (the README's test command: installs Chromium if missing).
test:
    .ci/test

# Style checks as CI runs them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# The whole study of the bundled fixture (the README's main command).
report:
    cargo run --release -p hps -- report fixtures/saglam2016.json --out reports/saglam2016

# The full-vehicle study: per-side lines against diagonal ones (MODEL.md 6).
report-full:
    cargo run --release -p hps -- report fixtures/saglam2016-full.json --compare fixtures/saglam2016-full-diagonal.json --out reports/saglam2016-full

# The paper's tables.
tables:
    cargo run --release -p hps -- table2 fixtures/saglam2016.json
    cargo run --release -p hps -- table3 fixtures/saglam2016.json

# Benchmarks (criterion).
bench:
    cargo bench -p hps-frf
    cargo bench -p hps-sim
    cargo bench -p hps-study
    cargo bench -p hps-optim
