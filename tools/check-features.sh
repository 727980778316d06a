#!/usr/bin/env bash
# Checks that `cargo test --workspace --release` can reuse the main job's build (`cargo run --release`, the
# `clamber` binary): every package of the binary's dependency tree must have the same features in the whole
# workspace's tree with dev-dependencies. A dev-dependency that turns on a feature of a shared crate (proptest's
# `fork` turned on bitflags' `std` through tempfile; parry2d turns on num-traits' `libm`) would rebuild
# everything above that crate, about four minutes on two cores. Exit 1, naming the packages, if any differs.
set -euo pipefail
cd "$(dirname "$0")/.."
main=$(mktemp); ws=$(mktemp)
trap 'rm -f "$main" "$ws"' EXIT
cargo tree -q -f '{p} [{f}]' -e normal,build -p clamber-cli --prefix none | sort -u > "$main"
cargo tree -q -f '{p} [{f}]' -e normal,build,dev --workspace --prefix none | sort -u > "$ws"
python3 - "$main" "$ws" <<'PY'
import re, sys
def load(p):
    d = {}
    for line in open(p):
        m = re.match(r'(\S+ v\S+)(?: \([^)]*\))? \[(.*)\]', line.strip())
        if m:
            d[m.group(1)] = m.group(2)
    return d
main, ws = load(sys.argv[1]), load(sys.argv[2])
bad = [(k, main[k], ws[k]) for k in main if k in ws and main[k] != ws[k]]
for k, a, b in bad:
    print(f"{k}: features [{a}] in the binary's build, [{b}] in the test build")
print(f"{len(main)} packages of the binary's build checked, {len(bad)} with other features in the test build")
sys.exit(1 if bad else 0)
PY
