#!/usr/bin/env bash
# The paper's four problems on other walls: the same holds, start and goal with the incline and friction
# replaced, for benchmarking classifiers away from the paper's wall (docs/learning.md, "A classifier for
# every wall"). Writes OUT_DIR/paper-N-INCLINE.ron for each INCLINE,FRICTION pair given.
#
#   bash benches/walls/variants.sh OUT_DIR 45,0.4 75,0.6
#   clamber bench --problems OUT_DIR/paper-1-45.ron,...,OUT_DIR/paper-4-45.ron --planners fuzzy \
#     --classifiers nn-wall,nn,nn-large --out-dir bench-45
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: variants.sh OUT_DIR INCLINE,FRICTION...}
shift
mkdir -p "$out"
for wall in "$@"; do
  incline=${wall%,*}
  friction=${wall#*,}
  for p in 1 2 3 4; do
    sed -e "s/incline_deg: [0-9.]*/incline_deg: $incline/" -e "s/friction: [0-9.]*/friction: $friction/" \
      -e "s/name: \"paper-$p\"/name: \"paper-$p-$incline-$friction\"/" \
      -e "s|robot: \"../robots/lemur2b.ron\"|robot: \"$root/fixtures/robots/lemur2b.ron\"|" \
      "$root/fixtures/problems/paper-$p.ron" > "$out/paper-$p-$incline.ron"
  done
done
ls "$out"
