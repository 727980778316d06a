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

# The 600,000-label training set behind the shipped network (three seeded runs, concatenated; about 45 min on
# 2 cores). Not committed: data/ is ignored.
data:
    mkdir -p data
    cargo run --release -- data --count 100000 --seed 1 --out data/lemur-100k.jsonl --noise-check 2000
    cargo run --release -- data --count 200000 --seed 2 --out data/lemur-200k-s2.jsonl
    cargo run --release -- data --count 300000 --seed 3 --out data/lemur-300k-s3.jsonl
    cat data/lemur-100k.jsonl data/lemur-200k-s2.jsonl data/lemur-300k-s3.jsonl > data/lemur-600k.jsonl

# Rebuild the shipped classifiers from `just data`'s labels (cross-validated; nn-large takes about 22 min).
models:
    cargo run --release -- train --labels data/lemur-100k.jsonl --model nn --out fixtures/models/nn.json --folds 5
    cargo run --release -- train --labels data/lemur-600k.jsonl --model nn --hidden 128,64 --positive-weight 0.8 --folds 3 --name nn-large --out fixtures/models/nn-large.json
    cargo run --release -- train --labels data/lemur-100k.jsonl --model svm --max-examples 20000 --search 4000 --folds 5 --out fixtures/models/svm.json

# The HTML plan player in headless Chromium (apt-get install chromium); see tests/browser/viewer.sh.
viewer-test:
    cargo build --release
    bash tests/browser/viewer.sh target/release/clamber

# Fault injection against the release binary (docs/reliability.md); about 5 minutes.
fault:
    cargo build --release
    python3 fuzz/fault_injection.py --mutations 10000 --out fault-report.json

# A half-minute smoke run of the benchmark.
bench-quick:
    cargo run --release -- bench --quick --out-dir bench-quick
