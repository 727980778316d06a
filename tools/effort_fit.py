#!/usr/bin/env python3
"""Fits the effort model's search prices (crates/clamber-search/src/effort.rs) to measured runs.

Each argument is the output of `clamber plan FILE --seed S --json`. The search's time outside sampling and
planning (`time_s.other + time_s.classifier`) is fitted, by least squares through the origin, on the run's
expansions and its graph work (`stats.graph_work`); the script prints both prices and how much of that time's
variance the fit explains, and how much the shipped expansion price alone (6,200 ns) and with the fitted
graph-work price explain. docs/performance.md, "Repairs in the effort, and a cap on the direct attempt",
names the runs.

    python3 tools/effort_fit.py RUN.json...
"""
import json
import sys

EXPANSION_NS = 6_200


def main(paths):
    xs, ys = [], []
    for p in paths:
        d = json.load(open(p))
        st, t = d["stats"], d["stats"]["time_s"]
        xs.append((float(st["expansions"]), float(st["graph_work"])))
        ys.append(t["other"] + t["classifier"])
    if len(xs) < 3:
        sys.exit("give at least three runs")
    a11 = sum(x * x for x, _ in xs)
    a12 = sum(x * w for x, w in xs)
    a22 = sum(w * w for _, w in xs)
    b1 = sum(x * y for (x, _), y in zip(xs, ys))
    b2 = sum(w * y for (_, w), y in zip(xs, ys))
    det = a11 * a22 - a12 * a12
    if det == 0:
        sys.exit("the runs do not tell expansions and graph work apart")
    per_exp, per_unit = (b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det
    mean = sum(ys) / len(ys)
    total = sum((y - mean) ** 2 for y in ys)

    def r2(f):
        return 1 - sum((y - f(x, w)) ** 2 for (x, w), y in zip(xs, ys)) / total

    print(f"{len(xs)} runs: {per_exp * 1e9:.0f} ns per expansion, {per_unit * 1e9:.1f} ns per unit of graph work")
    print(f"variance explained: fit {r2(lambda x, w: per_exp * x + per_unit * w):.3f}, "
          f"expansions at {EXPANSION_NS} ns alone {r2(lambda x, w: EXPANSION_NS * 1e-9 * x):.3f}, "
          f"with the fitted graph-work price {r2(lambda x, w: EXPANSION_NS * 1e-9 * x + per_unit * w):.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])
