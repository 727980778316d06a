#!/usr/bin/env python3
"""Replanning on problems of any origin, two builds side by side (docs/performance.md, "A cap on a
replanning's detour").

Usage: python3 tools/replan-inputs.py NEW_CLAMBER OLD_CLAMBER IN_DIR OUT_DIR
For each problem file in IN_DIR (.ron or .json, e.g. made by benches/robots/variants.sh,
benches/walls/variants.sh, tools/odd-walls.py, or hand-set like benches/layouts), it plans with NEW
(`clamber plan FILE --time-limit 60`), checks the plan with `clamber verify --reference`, then replans from
the motions at a quarter, a half and three quarters of the plan (even indices: where the robot has just
grasped) without the first hold the next five motions grasp that the robot does not hold and that is not the
goal, once with each build (`clamber replan --time-limit 60`; OLD gets the plan file with the settings fields
it does not know removed), and checks every new plan with NEW's `clamber verify --reference`. One JSON line
per replanning on standard output (with each build's time, effort and new plan's motions); OUT_DIR/rows.json
holds them all.
"""

import json
import os
import subprocess
import sys
import time

# Settings fields an older build may not know: removed from the plan file it is given.
NEWER_FIELDS = ["repair_max_effort_s"]


def run(args, timeout=300):
    t0 = time.time()
    try:
        p = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.time() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", "", time.time() - t0


def main(new, old, in_dir, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    rows = []
    for f in sorted(os.listdir(in_dir)):
        name = os.path.splitext(f)[0]
        plan = os.path.join(out_dir, name + ".json")
        rc, so, se, _ = run([new, "plan", os.path.join(in_dir, f), "--time-limit", "60", "--out", plan, "--force"])
        if rc != 0:
            rows.append({"p": name, "plan_rc": rc, "err": (so + se)[-200:]})
            print(json.dumps(rows[-1]), flush=True)
            continue
        verified, _, _, _ = run([new, "verify", plan, "--reference"])
        d = json.load(open(plan))
        motions, goal = d["motions"], d["problem"]["goal_hold"]
        for field in NEWER_FIELDS:
            d["planner"]["settings"]["route"].pop(field, None)
        stripped = os.path.join(out_dir, name + ".old.json")
        json.dump(d, open(stripped, "w"))
        n = len(motions)
        for frac in (0.25, 0.5, 0.75):
            at = max(2, int(n * frac) // 2 * 2)
            if at + 5 > n:
                continue
            held = {h for k in (at - 1, at) for h in motions[k]["stance"] if h is not None}
            ahead = (h for m in motions[at : at + 5] for h in m["stance"] if h is not None)
            hold = next((h for h in ahead if h not in held and h != goal), None)
            if hold is None:
                continue
            row = {"p": name, "motions": n, "plan_verify": verified, "at": at, "hold": hold}
            for tag, build, plan_file in (("new", new, plan), ("old", old, stripped)):
                out = os.path.join(out_dir, "%s-%d-%s.json" % (name, at, tag))
                args = [build, "replan", plan_file, "--at", str(at), "--without", str(hold)]
                rc, so, se, t = run(args + ["--time-limit", "60", "--out", out, "--force"])
                r = {"rc": rc, "t": round(t, 3), "how": (so.splitlines() or [""])[0].split(": ", 1)[-1][:60]}
                if rc in (0, 1) and os.path.exists(out):
                    # The effort model's seconds: deterministic, so builds compare without timing noise.
                    stats = json.load(open(out))["stats"]
                    r.update(effort_s=round(stats["effort"] * 1e-9, 4), new_motions=stats["path_length"])
                if rc == 0:
                    v, _, ve, _ = run([new, "verify", out, "--reference"])
                    r["verify"] = v
                    if v != 0:
                        r["verify_error"] = ve[-200:]
                if rc == 101 or "panicked" in se:
                    r["PANIC"] = se[-300:]
                row[tag] = r
            rows.append(row)
            print(json.dumps(row), flush=True)
    json.dump(rows, open(os.path.join(out_dir, "rows.json"), "w"))


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
