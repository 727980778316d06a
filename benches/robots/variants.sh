#!/usr/bin/env bash
# The paper's four problems with other robots: the same wall, holds, start stance and goal, the robot
# replaced and the start configuration dropped (the planner samples one for the new robot), for
# benchmarking robot-conditioned classifiers (docs/learning.md, "Robots like LEMUR IIb"). Writes
# OUT_DIR/paper-N-ROBOT.ron for each robot file given.
#
#   clamber data --robots 1004 --index 1000 --count 5000 --seed 0 --block-size 1000 --out data/robots-test
#   bash benches/robots/variants.sh OUT_DIR data/robots-test/robot-1000.ron
#   clamber plan OUT_DIR/paper-1-robot-1000.ron --classifier nn-robot
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: variants.sh OUT_DIR ROBOT.ron...}
shift
mkdir -p "$out"
for robot in "$@"; do
  path=$(realpath "$robot")
  name=$(basename "$robot" .ron)
  for p in 1 2 3 4; do
    python3 - "$root/fixtures/problems/paper-$p.ron" "$path" "paper-$p-$name" > "$out/paper-$p-$name.ron" <<'PY'
import re, sys
src, robot, name = sys.argv[1:]
text = open(src).read()
text = re.sub(r'\n        config: Some\(\[[^\]]*\]\),', '', text)
text = re.sub(r'robot: "[^"]*"', f'robot: "{robot}"', text, count=1)
text = re.sub(r'name: "[^"]*"', f'name: "{name}"', text, count=1)
print(text, end="")
PY
  done
done
ls "$out"
