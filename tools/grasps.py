#!/usr/bin/env python3
"""How far one grasp moves a hand: a summary of one or more plan files (`clamber plan PROBLEM --out PLAN.json`).

A plan file (docs/formats.md) holds its problem, terrain included, and each motion's stance. A grasp is a limb
taking a hold other than the one it last held; its length is the distance between the two holds. For each plan
this tool prints the number of grasps and the longest, 90th-percentile and median grasp (m). The goal-distance
bound of Route-MSP's direct attempt takes one grasp to move a hand at most 2 r + 2 (r + d) (`motion_bound.rs`:
2.02 m for LEMUR IIb); this says how far real plans move one.

Usage: python3 tools/grasps.py PLAN.json [PLAN.json ...]
"""

import json
import math
import sys


def grasps(plan: dict) -> list:
    """The length (m) of every grasp of `plan`, in no particular order."""
    pos = {h["id"]: (h["x"], h["y"]) for h in plan["problem"]["terrain"]["holds"]}
    stances = [m["stance"] for m in plan["motions"]] + [plan["goal_stance"]]
    lengths = []
    for limb in range(4):
        held = [s[limb] for s in stances if s[limb] is not None]
        lengths += [math.dist(pos[a], pos[b]) for a, b in zip(held, held[1:]) if a != b]
    return lengths


def main(paths: list) -> int:
    if not paths:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    print("| plan | grasps | longest (m) | 90th percentile (m) | median (m) |")
    print("|---|---|---|---|---|")
    for path in paths:
        with open(path) as f:
            plan = json.load(f)
        g = sorted(grasps(plan))
        if not g:
            print(f"| {path} | 0 | | | |")
            continue
        p90 = g[min(len(g) - 1, int(0.9 * len(g)))]
        print(f"| {path} | {len(g)} | {g[-1]:.3f} | {p90:.3f} | {g[len(g) // 2]:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
