# clamber tasks. Install just with `cargo install just`.

# Run every test (what CI runs).
test:
    cargo test --workspace --release

# The Python package: build it into the active environment (a virtual environment is advised) and test it.
python-test:
    pip install './python[test]'
    pytest python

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

# The labels behind the wall-conditioned `nn-wall`: 96 walls of 8,000 labels over inclines 30-90 degrees
# and frictions 0.3-1.0 (about 65 min on 2 cores), and 60,000 labels at 60 degrees / 0.5; then the fresh test
# sets of docs/learning.md. Not committed: data/ is ignored.
data-walls:
    mkdir -p data
    cargo run --release -- data --walls 96 --count 8000 --seed 100 --block-size 1000 --out data/walls --resume
    cargo run --release -- data --count 60000 --seed 31 --out data/lemur-60k-s31.jsonl
    just data-walls-test

# Fresh labels for scoring `nn-wall` wall by wall (docs/learning.md, "A classifier for every wall").
data-walls-test:
    mkdir -p data/walls-test
    cargo run --release -- data --count 10000 --seed 201 --incline 45 --friction 0.4 --block-size 1000 --out data/walls-test/t45-040.jsonl
    cargo run --release -- data --count 10000 --seed 202 --incline 75 --friction 0.6 --block-size 1000 --out data/walls-test/t75-060.jsonl
    cargo run --release -- data --count 10000 --seed 203 --incline 60 --friction 0.5 --block-size 1000 --out data/walls-test/t60-050.jsonl
    cargo run --release -- data --count 5000 --seed 204 --incline 30 --friction 0.5 --block-size 1000 --out data/walls-test/t30-050.jsonl
    cargo run --release -- data --count 5000 --seed 205 --incline 45 --friction 0.5 --block-size 1000 --out data/walls-test/t45-050.jsonl
    cargo run --release -- data --count 5000 --seed 206 --incline 75 --friction 0.5 --block-size 1000 --out data/walls-test/t75-050.jsonl
    cargo run --release -- data --count 5000 --seed 207 --incline 90 --friction 0.5 --block-size 1000 --out data/walls-test/t90-050.jsonl
    cargo run --release -- data --count 5000 --seed 208 --incline 60 --friction 0.3 --block-size 1000 --out data/walls-test/t60-030.jsonl
    cargo run --release -- data --count 5000 --seed 209 --incline 60 --friction 0.7 --block-size 1000 --out data/walls-test/t60-070.jsonl
    cargo run --release -- data --count 5000 --seed 210 --incline 60 --friction 1.0 --block-size 1000 --out data/walls-test/t60-100.jsonl
    cargo run --release -- data --count 5000 --seed 211 --incline 90 --friction 0.3 --block-size 1000 --out data/walls-test/t90-030.jsonl

# The labels behind the robot-conditioned `nn-robot`: 40 robots within 20% of LEMUR IIb's dimensions, masses
# and torque limits, each on its own wall, 8,000 labels each (about 30 min); and 4 robots it never sees, for
# scoring it.
data-robots:
    mkdir -p data
    cargo run --release -- data --robots 40 --count 8000 --seed 300 --block-size 1000 --out data/robots --resume
    for k in 1000 1001 1002 1003; do cargo run --release -- data --robots 1004 --index $k --count 5000 --seed $((k - 500)) --block-size 1000 --out data/robots-test --resume; done

# Rebuild the shipped classifiers from `just data`'s labels (cross-validated; nn-large takes about 22 min).
models:
    cargo run --release -- train --labels data/lemur-100k.jsonl --model nn --out fixtures/models/nn.json --folds 5
    cargo run --release -- train --labels data/lemur-600k.jsonl --model nn --hidden 128,64 --positive-weight 0.8 --folds 3 --name nn-large --out fixtures/models/nn-large.json
    cargo run --release -- train --labels data/lemur-100k.jsonl --model svm --max-examples 20000 --search 4000 --folds 5 --out fixtures/models/svm.json

# Rebuild the wall- and robot-conditioned classifiers from `just data-walls` and `just data-robots` (about 22 and
# 8 min on 2 cores).
models-conditioned:
    cargo run --release -- train --labels data/walls data/lemur-60k-s31.jsonl --model nn-wall --hidden 128,64 --folds 2 --positive-weight 0.8 --incline-range 30,90 --friction-range 0.3,1.0 --out fixtures/models/nn-wall.json
    cargo run --release -- train --labels data/robots --model nn-robot --hidden 128,64 --folds 2 --sweep-ranges --out fixtures/models/nn-robot.json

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
