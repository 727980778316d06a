# clamber tasks. Install just with `cargo install just`.

# Run every test (what CI runs).
test:
    cargo test --workspace

# Formatting and lints, as CI checks them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# The paper's experiments with `clamber bench`, then the criterion micro-benchmarks of every layer.
bench: bench-paper
    cargo bench -p clamber-benches

# The README's main job.
demo:
    cargo run --release -- plan fixtures/problems/paper-1.ron

# The paper's experiments (Fig. 2, Tables I-II) on the shipped problems; results in bench-out/.
bench-paper:
    cargo run --release -- bench --seeds 10 --out-dir bench-out
