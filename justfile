# clamber tasks. Install just with `cargo install just`.

# Run every test (what CI runs).
test:
    cargo test --workspace

# Formatting and lints, as CI checks them.
lint:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings

# Criterion micro-benchmarks of every layer.
bench:
    cargo bench -p clamber-benches

# The README's main job.
demo:
    cargo run --release -- plan fixtures/problems/paper-1.ron
