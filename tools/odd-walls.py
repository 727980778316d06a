#!/usr/bin/env python3
"""Walls that clamber's own generators do not make, to try the planner on (docs/results.md, "Sparse walls
without a route", "Other layouts"): a board-like grid, clustered holds, a vertical wall, a wide wall.

Usage: python3 tools/odd-walls.py BASE.json OUT_DIR
BASE.json gives the robot, the start holds (its first four) and the start configuration, e.g.
`clamber terrain --wall --height 4 --density 1 --seed 1 --out BASE.json`. For seeds 1-5 it writes
grid35-S.json (11 x 20 positions 0.2 m apart, 35% used, normals in 8 directions), cluster-S.json (clusters of
3-6 holds every 0.4-0.8 m up), vert-S.json (12 holds per m^2 at 90 degrees, friction 0.8) and wide-S.json (3 m
wide, 10 holds per m^2); the goal is each wall's highest hold. Plan them with `clamber plan FILE --time-limit 60`.
"""

import json
import math
import random
import sys
from pathlib import Path


def main(base_path: str, out_dir: str) -> None:
    base = json.loads(Path(base_path).read_text())
    start = base["terrain"]["holds"][:4]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    def spaced(holds, d):
        kept = []
        for h in holds:
            near = [(s["x"], s["y"]) for s in start] + [(k[0], k[1]) for k in kept]
            if all(math.hypot(h[0] - x, h[1] - y) > d for x, y in near):
                kept.append(h)
        return kept

    def write(name, holds, incline=60.0, friction=0.5):
        p = json.loads(json.dumps(base))
        p["name"] = name
        p["terrain"]["holds"] = start + [
            {"id": 4 + i, "x": x, "y": y, "normal_deg": n} for i, (x, y, n) in enumerate(holds)
        ]
        p["terrain"]["incline_deg"], p["terrain"]["friction"] = incline, friction
        p["goal_hold"] = max(p["terrain"]["holds"][4:], key=lambda h: h["y"])["id"]
        (out / f"{name}.json").write_text(json.dumps(p))

    for seed in range(1, 6):
        rng = random.Random(seed)
        grid = [
            (-1.0 + 0.2 * c, 0.4 + 0.2 * r, rng.choice([45, 90, 90, 90, 135, 0, 180, 270]))
            for c in range(11)
            for r in range(20)
            if rng.random() < 0.35
        ]
        write(f"grid35-{seed}", spaced(grid, 0.08))
        clusters, y = [], 0.6
        while y < 5.0:
            cx = rng.uniform(-0.5, 0.5)
            for _ in range(rng.randint(3, 6)):
                clusters.append((cx + rng.gauss(0, 0.15), y + rng.gauss(0, 0.1), 90 + rng.uniform(-60, 60)))
            y += rng.uniform(0.4, 0.8)
        write(f"cluster-{seed}", spaced(clusters, 0.08))
        vert = [(rng.uniform(-0.6, 0.6), rng.uniform(0.3, 4.3), 90 + rng.uniform(-45, 45)) for _ in range(57)]
        write(f"vert-{seed}", spaced(vert, 0.12), incline=90.0, friction=0.8)
        wide = [(rng.uniform(-1.5, 1.5), rng.uniform(0.3, 4.3), 90 + rng.uniform(-45, 45)) for _ in range(120)]
        write(f"wide-{seed}", spaced(wide, 0.12))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
