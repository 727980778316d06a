#!/usr/bin/env python3
"""Narrow ladders, each planned with several seeds: does a run give up on a ladder another seed climbs?
(docs/performance.md, "A narrow ladder declared exhausted").

Usage: python3 tools/ladders.py CLAMBER OUT_DIR FIRST LAST [SEEDS [TIME_LIMIT]]
For each seed in FIRST..LAST-1, `clamber terrain` makes the ladder of tools/sweep.py's recipe drawn by a
generator seeded by it (OUT_DIR/lSEED.ron; a recipe with no such ladder within its tries makes none). Each
ladder is planned with every run seed of SEEDS (default 1,2,3,4,5) by `clamber plan --time-limit TIME_LIMIT`
(default 30), and every plan found is checked by `clamber verify --reference`. Appends one JSON line per run to
OUT_DIR/runs.jsonl and prints, per ladder that not every seed climbed, the outcome of each seed (f found, n not
found) and the reasons. The CLAMBER environment of this process reaches the commands.
"""

import collections
import json
import os
import random
import subprocess
import sys

from sweep import ladder


def main(clamber, out, first, last, seeds, time_limit):
    os.makedirs(out, exist_ok=True)
    runs = []
    with open(os.path.join(out, "runs.jsonl"), "a") as log:
        for seed in range(first, last):
            problem = os.path.join(out, "l%d.ron" % seed)
            make = [clamber, "terrain"] + ladder(random.Random(seed)) + ["--seed", str(seed), "--time-limit",
                                                                         "60", "--out", problem, "--force"]
            if subprocess.run(make, capture_output=True).returncode != 0:
                continue
            for s in seeds:
                plan = os.path.join(out, "l%d-%s.json" % (seed, s))
                p = subprocess.run([clamber, "plan", problem, "--seed", s, "--time-limit", time_limit, "--json",
                                    "--no-times", "--out", plan, "--force"], capture_output=True, text=True)
                rec = {"ladder": seed, "seed": s, "rc": p.returncode}
                try:
                    d = json.loads(p.stdout)
                    rec.update(status=d["status"], reason=d["reason"], motions=d["path_length"],
                               effort_s=d["stats"]["effort"] / 1e9)
                except ValueError:
                    rec.update(status="rc%d" % p.returncode, error=p.stderr[-300:])
                if rec["status"] == "found":
                    v = subprocess.run([clamber, "verify", plan, "--reference"], capture_output=True)
                    rec["verify_rc"] = v.returncode
                log.write(json.dumps(rec) + "\n")
                log.flush()
                runs.append(rec)
    by = collections.defaultdict(list)
    for r in runs:
        by[r["ladder"]].append(r)
    found = sum(r["status"] == "found" for r in runs)
    bad = [r for r in runs if r["status"] == "found" and r["verify_rc"] != 0]
    print("%d ladders, %d runs, %d found, %d of them invalid" % (len(by), len(runs), found, len(bad)))
    for ladder_seed, rs in sorted(by.items()):
        if any(r["status"] != "found" for r in rs):
            print("ladder %d: %s %s" % (ladder_seed, "".join(r["status"][0] for r in rs),
                                        sorted({r.get("reason") or r.get("error") for r in rs} - {None})))


if __name__ == "__main__":
    if not 5 <= len(sys.argv) <= 7:
        sys.exit(__doc__)
    seeds = (sys.argv[5] if len(sys.argv) > 5 else "1,2,3,4,5").split(",")
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), seeds,
         sys.argv[6] if len(sys.argv) > 6 else "30")
