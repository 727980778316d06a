#!/usr/bin/env python3
"""Random problems through the whole command line: make, plan, verify, replan, verify (docs/results.md,
"Replanning checked on random walls").

Usage: python3 tools/sweep.py CLAMBER OUT_DIR FIRST LAST [ROBOT.ron ...]
For each seed in FIRST..LAST-1 a generator seeded by it picks a recipe and its parameters: a problem of a given
step count (`clamber terrain --holds --steps`), a narrow ladder (`--ladder-rung`), or a wall (`--wall`, with or
without `--route-rung 0.2`). It plans the problem (`clamber plan --time-limit 60`, a random shipped classifier
and seed), checks the plan with `clamber verify --reference`, then replans from a random motion on a wall
changed ahead of the robot (one or two holds of the next five motions removed, or one moved 2-10 cm; never
the goal hold, nor one the robot holds at that motion, though it may hold it at the motion before, which
`clamber replan --time-limit 30` refuses) and checks the new plan the same way. Each seed appends one JSON
line to OUT_DIR/log.jsonl: the commands' exit codes, outcomes and times, `PANIC` when a command panicked (exit 101),
and the verifier's message when a plan is invalid. Two processes over disjoint seed ranges use both cores.

With robot files after LAST, each seed's problem is made for one of them or LEMUR IIb (`clamber terrain
--robot`), chosen by a generator of its own, so that a seed's recipe and change are the same with or without
robots. A problem for another robot is planned with the default classifier choice (`nn-robot` within its range,
docs/learning.md): `clamber plan` refuses LEMUR IIb's classifiers for it.
"""

import json
import math
import os
import random
import subprocess
import sys
import time


def run(clamber, args, timeout):
    t0 = time.time()
    try:
        p = subprocess.run([clamber] + args, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.time() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", "", time.time() - t0


def ladder(rng):
    """`clamber terrain` flags of a narrow ladder of 6-24 steps (also `tools/ladders.py`)."""
    m = 2 * rng.randint(3, 12)
    return ["--holds", str(m // 2 + rng.randint(2, 6)), "--steps", str(m), "--width", "0.5",
            "--height", "%.2f" % rng.uniform(0.8, 1.6), "--normal-spread", "20",
            "--ladder-rung", "%.2f" % rng.uniform(0.18, 0.24), "--tries", "10"]


def recipe(rng, seed):
    kind = rng.choice(["steps", "wall", "wallroute", "ladder"])
    if kind == "steps":
        # Odd step counts, which no plan has (it alternates 4-hold and 3-hold stances), check the refusal.
        args = ["--holds", str(rng.randint(12, 30)), "--steps", str(rng.randint(3, 12)),
                "--width", "%.2f" % rng.uniform(0.8, 1.6), "--height", "%.2f" % rng.uniform(0.8, 1.8),
                "--min-spacing", "%.2f" % rng.uniform(0.1, 0.18), "--normal-spread", str(rng.randint(10, 70)),
                "--tries", "10"]
    elif kind == "ladder":
        args = ladder(rng)
    else:
        args = ["--wall", "--width", "%.2f" % rng.uniform(1.0, 1.6), "--height", "%.2f" % rng.uniform(1.2, 4.0),
                "--density", str(rng.randint(8, 35)), "--min-spacing", "%.2f" % rng.uniform(0.1, 0.18),
                "--normal-spread", str(rng.randint(15, 60))]
        if kind == "wallroute":
            args += ["--route-rung", "0.2"]
    return kind, ["terrain"] + args + ["--seed", str(seed)]


def change(rng, plan, at):
    """A change ahead of the robot at motion `at`, as `clamber replan` flags, or None."""
    motions = plan["motions"]
    held = {h for h in motions[at]["stance"] if h is not None}
    ahead = set()
    for m in motions[at:at + 5]:
        ahead |= {h for h in m["stance"] if h is not None}
    if at + 5 >= len(motions):
        ahead |= {h for h in plan["goal_stance"] if h is not None}
    candidates = sorted(ahead - held - {plan["problem"]["goal_hold"]})
    if not candidates:
        return None
    mode = rng.choice(["remove", "remove", "remove2", "move"])
    picked = rng.sample(candidates, min(len(candidates), 2 if mode == "remove2" else 1))
    if mode == "move":
        holds = {h["id"]: h for h in plan["problem"]["terrain"]["holds"]}
        h = picked[0]
        a, r = rng.uniform(0, 6.283), rng.uniform(0.02, 0.1)
        return ["--moved", "%d=%.4f,%.4f" % (h, holds[h]["x"] + r * math.cos(a), holds[h]["y"] + r * math.sin(a))]
    return [flag for h in picked for flag in ("--without", str(h))]


def main(clamber, out, first, last, robots):
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "log.jsonl"), "a") as log:
        for seed in range(first, last):
            log.write(json.dumps(one(clamber, out, seed, robots)) + "\n")
            log.flush()


def one(clamber, out, seed, robots=()):
    rng = random.Random(seed)
    d = os.path.join(out, str(seed))
    os.makedirs(d, exist_ok=True)
    kind, make = recipe(rng, seed)
    # The robot comes from a generator of its own, which leaves the recipe's draws as they were.
    pick = random.Random(seed * 7919 + 17)
    robot = pick.choice([None] + list(robots)) if robots else None
    if robot is not None:
        make += ["--robot", robot]
    problem, plan_file, new_file = (os.path.join(d, f) for f in ("problem.json", "plan.json", "replan.json"))
    # Step counts cap their own exhaustive search (exit 1 when it runs out), within the process timeout.
    cap = ["--time-limit", "240"] if kind in ("steps", "ladder") else []
    rc, so, err, _ = run(clamber, make + cap + ["--out", problem, "--force"], 300)
    rec = {"seed": seed, "kind": kind, "terrain": " ".join(make + cap), "terrain_rc": rc}
    if rc != 0:
        rec["terrain_err"] = (err + so)[-300:]
        return rec
    classifier, plan_seed = rng.choice(["nn", "nn-large", "nn-wall"]), rng.randint(1, 1000)
    if robot is not None:
        classifier = None
    chosen = ["--classifier", classifier] if classifier else []
    rc, so, err, t = run(clamber, ["plan", problem] + chosen + ["--seed", str(plan_seed),
                                   "--time-limit", "60", "--json", "--out", plan_file, "--force"], 120)
    rec.update(robot=robot, classifier=classifier or "default", plan_seed=plan_seed, plan_rc=rc,
               plan_s=round(t, 2))
    if rc == 101 or "panicked" in err:
        rec["PANIC"] = err[-500:]
    if rc != 0:
        return rec
    result = json.loads(so)
    rec.update(status=result["status"], motions=result["stats"]["path_length"])
    if result["status"] != "found":
        return rec
    rc, so, err, _ = run(clamber, ["verify", plan_file, "--reference"], 120)
    rec["verify_rc"] = rc
    if rc != 0:
        rec["verify_err"] = (so + err)[-500:]
    plan = json.load(open(plan_file))
    if len(plan["motions"]) < 2:
        return rec
    at = rng.randint(1, len(plan["motions"]) - 1)
    flags = change(rng, plan, at)
    if flags is None:
        return rec
    rc, so, err, t = run(clamber, ["replan", plan_file, "--at", str(at)] + flags
                         + ["--json", "--time-limit", "30", "--out", new_file, "--force"], 120)
    rec.update(replan_at=at, replan_change=" ".join(flags), replan_rc=rc, replan_s=round(t, 2))
    if rc == 101 or "panicked" in err:
        rec["PANIC_replan"] = err[-500:]
    if rc == 0:
        rec["replan_status"] = json.loads(so)["status"]
        rc, so, err, _ = run(clamber, ["verify", new_file, "--reference"], 120)
        rec["replan_verify_rc"] = rc
        if rc != 0:
            rec["replan_verify_err"] = (so + err)[-500:]
    else:
        rec["replan_err"] = err[-300:]
    return rec


if __name__ == "__main__":
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5:])
