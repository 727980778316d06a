#!/usr/bin/env python3
"""Two clamber builds on the same walls and seeds, run back to back per run, compared run by run.

A Route-MSP run's time depends on its seed far more than a small change does: over the ten 12 m walls of the
scaling suite the sum of times moves by +-20% from one set of plan seeds to another, and a wall's time by 2-3x.
So a change measured on a few walls once each can look better or worse than it is (docs/performance.md,
"Cheaper redraws"). This tool runs both builds on every (wall, seed) pair, one right after the other so that
the machine's drift touches both alike, and reports the geometric mean of the per-run time ratios, how many
runs got faster, and the plans' total length.

Usage: python3 tools/paired.py OLD_BIN NEW_BIN [--height H] [--walls N] [--offsets K] [--first-offset F]
                                [-- PLAN FLAGS...]

The walls are the scaling suite's (`clamber terrain --wall --width 1.2 --height H --density 20 --route-rung
0.2 --seed W`, W = 1..N, made with OLD_BIN); the plan seeds are W + 100 k for k = F..F+K-1, so that a second
round with F = K runs on seeds the first did not. Defaults: H = 12, N = 10, K = 5, F = 0 (50 runs per build).
Every run's figures go to paired-H.json in the working directory.
"""

import json
import math
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def run(binary: str, wall: Path, seed: int, out: Path, flags: list[str]) -> dict:
    cmd = [binary, "plan", str(wall), "--seed", str(seed), "--out", str(out), "--force", *flags]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    st = json.loads(out.read_text())["stats"]
    return {"time_s": st["time_s"]["total"], "path_length": st["path_length"], "prm_failures": st["prm_failures"],
            "found": json.loads(out.read_text())["status"] == "found"}


def main(argv: list[str]) -> None:
    flags: list[str] = []
    if "--" in argv:
        flags = argv[argv.index("--") + 1:]
        argv = argv[:argv.index("--")]
    if len(argv) < 2:
        sys.exit(__doc__)
    old, new = argv[0], argv[1]
    opts = dict(zip(argv[2::2], argv[3::2]))
    height, walls, offsets = opts.get("--height", "12"), int(opts.get("--walls", 10)), int(opts.get("--offsets", 5))
    first = int(opts.get("--first-offset", 0))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for w in range(1, walls + 1):
            wall = d / f"w{height}-{w}.json"
            subprocess.run([old, "terrain", "--wall", "--width", "1.2", "--height", height, "--density", "20",
                            "--route-rung", "0.2", "--seed", str(w), "--out", str(wall)],
                           check=True, stdout=subprocess.DEVNULL)
        for k in range(first, first + offsets):
            for w in range(1, walls + 1):
                wall, seed = d / f"w{height}-{w}.json", w + 100 * k
                a = run(old, wall, seed, d / "a.json", flags)
                b = run(new, wall, seed, d / "b.json", flags)
                rows.append({"wall": w, "seed": seed, "old": a, "new": b})
    Path(f"paired-{height}.json").write_text(json.dumps(rows, indent=1))
    logs = [math.log(r["new"]["time_s"] / r["old"]["time_s"]) for r in rows]
    for side in ("old", "new"):
        t = [r[side]["time_s"] for r in rows]
        print(f"{side}: found {sum(r[side]['found'] for r in rows)}/{len(rows)}, median {statistics.median(t):.3f} s, "
              f"sum {sum(t):.2f} s, plans {sum(r[side]['path_length'] for r in rows)} motions, "
              f"failed one-step queries {sum(r[side]['prm_failures'] for r in rows)}")
    print(f"new / old: geometric mean of the time ratios {math.exp(statistics.mean(logs)):.3f} "
          f"(standard error of its log {statistics.stdev(logs) / math.sqrt(len(logs)):.3f}), "
          f"faster in {sum(v < 0 for v in logs)} of {len(logs)} runs")


if __name__ == "__main__":
    main(sys.argv[1:])
