#!/usr/bin/env python3
"""Where a run's one-step queries go: a summary of one or more `clamber plan --log-queries FILE.jsonl` logs.

Each line of a log is one one-step PRM query of the run (docs/formats.md, "The one-step query log"): the stance it went
through, its evidence (contact limbs switching elbow branch, chassis distance), the connectability the run
predicted before it ran, whether it found a motion, its milestone attempts and its time. This tool reports,
over all the logs given:

- the queries' total time and the share spent on the ones that failed;
- per evidence class (crates/clamber-search/src/connect.rs: 0 same branches under 0.4 m, 1 same branches
  farther, 2 a switch under 0.2 m, 3 a switch farther) and stance size (3 or 4 holds): queries, success
  rate, mean prediction, time spent failing and the mean attempts of a failure;
- for class 0 (the motions the estimate takes as easy), the success rate by chassis rotation between the two
  ends (`chassis_rotation_rad`, recorded since issue 27; older logs read as 0);
- how many milestone attempts the successful queries needed (0: the direct edge between the two witnesses);
- the failures by the budget they spent (the full `prm_milestones` or the short `prm_requery_milestones`).

Usage: python3 tools/queries.py LOG.jsonl [LOG.jsonl ...]
"""

import bisect
import collections
import json
import sys


def evidence_class(e: dict) -> int:
    """The class of connect.rs's table."""
    switches, d = e["branch_switches"], e["chassis_distance_m"]
    if switches == 0:
        return 0 if d < 0.4 else 1
    return 2 if d < 0.2 else 3


def main(paths: list[str]) -> None:
    if not paths:
        sys.exit(__doc__)
    rows = []
    for p in paths:
        with open(p) as f:
            rows.extend(json.loads(line) for line in f if line.strip())
    if not rows:
        sys.exit("no queries in the logs")
    total = sum(r["time_s"] for r in rows)
    failed = [r for r in rows if not r["found"]]
    t_failed = sum(r["time_s"] for r in failed)
    print(f"{len(rows)} queries in {len(paths)} logs, {total:.3f} s; {len(failed)} failed, "
          f"{t_failed:.3f} s ({100 * t_failed / total:.0f}% of the query time)")
    print()
    print("| class | holds | queries | succeeded | mean prediction | time failing (s) | attempts per failure |")
    print("|---|---|---|---|---|---|---|")
    groups = collections.defaultdict(list)
    for r in rows:
        groups[(evidence_class(r["evidence"]), sum(h is not None for h in r["stance"]))].append(r)
    for (c, holds), rs in sorted(groups.items()):
        bad = [r for r in rs if not r["found"]]
        ok = 1 - len(bad) / len(rs)
        pred = sum(r["predicted"] for r in rs) / len(rs)
        att = sum(r["attempts"] for r in bad) / len(bad) if bad else 0
        print(f"| {c} | {holds} | {len(rs)} | {100 * ok:.0f}% | {pred:.2f} | "
              f"{sum(r['time_s'] for r in bad):.3f} | {att:.0f} |")
    print()
    print("class 0 by chassis rotation (rad):")
    print()
    print("| holds | rotation | queries | succeeded | time failing (s) |")
    print("|---|---|---|---|---|")
    cuts = [0.0, 0.1, 0.3, 0.5, 0.8, float("inf")]
    for holds in (3, 4):
        rs = groups.get((0, holds), [])
        for lo, hi in zip(cuts, cuts[1:]):
            b = [r for r in rs if lo <= r["evidence"].get("chassis_rotation_rad", 0.0) < hi]
            if b:
                ok = sum(r["found"] for r in b) / len(b)
                t = sum(r["time_s"] for r in b if not r["found"])
                print(f"| {holds} | {lo:.1f}-{hi:.1f} | {len(b)} | {100 * ok:.0f}% | {t:.3f} |")
    print()
    ok = sorted(r["attempts"] for r in rows if r["found"])
    if ok:
        cuts = [0, 5, 20, 50, 100, 300]
        shares = ", ".join(f"{x}: {100 * bisect.bisect_right(ok, x) / len(ok):.1f}%" for x in cuts)
        print(f"successful queries found within this many milestone attempts: {shares}")
    by_budget = collections.Counter(r["attempts"] for r in failed)
    for attempts, n in sorted(by_budget.items(), key=lambda kv: -kv[1])[:4]:
        t = sum(r["time_s"] for r in failed if r["attempts"] == attempts)
        print(f"failures after {attempts} attempts: {n}, {t:.3f} s ({1000 * t / n:.2f} ms each)")


if __name__ == "__main__":
    main(sys.argv[1:])
