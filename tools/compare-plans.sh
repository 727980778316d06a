#!/usr/bin/env bash
# Plans every shipped problem with every planner (and a few options) with two builds of `clamber` and
# compares the plan files byte for byte (written with --no-times) and the exit codes.
# Usage: tools/compare-plans.sh OLD_CLAMBER NEW_CLAMBER OUT_DIR   (exit 1 if any run differs)
# An old build: git worktree add /tmp/old REV && CARGO_TARGET_DIR=/tmp/old-target cargo build --release
#   --manifest-path /tmp/old/Cargo.toml -p clamber-cli; then /tmp/old-target/release/clamber.
set -u
old=$1; new=$2; out=$3
mkdir -p "$out"
cd "$(dirname "$0")/.."
fail=0
run() { # NAME PROBLEM ARGS...
  local name=$1; shift; local p=$1; shift
  "$old" plan "fixtures/problems/$p.ron" --no-times --out "$out/$name.old.json" --force "$@" >/dev/null 2>"$out/$name.old.err"; local ra=$?
  "$new" plan "fixtures/problems/$p.ron" --no-times --out "$out/$name.new.json" --force "$@" >/dev/null 2>"$out/$name.new.err"; local rb=$?
  if [ "$ra" != "$rb" ] || ! cmp -s "$out/$name.old.json" "$out/$name.new.json"; then
    echo "DIFF $name (exit $ra / $rb)"; fail=1
  else
    echo "same $name (exit $ra)"
  fi
}
for p in paper-1 paper-2 paper-3 paper-4 demo symmetric; do
  for pl in route-msp fuzzy-msp pruned-msp basic-msp; do run "$p-$pl" "$p" --planner "$pl"; done
done
run paper-3-calibrated paper-3 --posterior calibrated
run paper-2-seed2-nn-large paper-2 --seed 2 --classifier nn-large
run paper-4-weight1 paper-4 --planner fuzzy-msp --heuristic-weight 1
run paper-1-anytime paper-1 --anytime 3
run wall-3m wall-3m
run wall-3m-seed3 wall-3m --seed 3
run wall-6m wall-6m
exit $fail
