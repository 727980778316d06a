"""Compares the counts of two `clamber bench` runs, run by run (every column but the times and the oracle).

Usage: tools/compare-bench.py OLD_DIR NEW_DIR [OLD_DIR NEW_DIR ...]; a directory holds runs.csv (the paper's
experiments) or scaling.json (--scaling). Exit 1 if any run's counts differ or the runs differ.
"""
import csv, json, os, sys
def rows(path):
    out = {}
    for r in csv.DictReader(open(path)):
        key = (r['planner'], r['problem'], r['seed'])
        out[key] = {k: v for k, v in r.items() if not k.startswith('time_') and k != 'oracle_s'}
    return out
def scal(path):
    j = json.load(open(path))
    out = {}
    for r in j['runs']:
        s = dict(r['stats']); s.pop('time_s', None)
        out[(r['planner'], r['height'], r['seed'])] = (r['holds'], r['found'], r['verified'], json.dumps(s, sort_keys=True))
    return out
bad = 0
args = sys.argv[1:]
for a, b in zip(args[::2], args[1::2]):
    if os.path.exists(os.path.join(a, 'runs.csv')):
        x, y = rows(os.path.join(a, 'runs.csv')), rows(os.path.join(b, 'runs.csv'))
    else:
        x, y = scal(os.path.join(a, 'scaling.json')), scal(os.path.join(b, 'scaling.json'))
    same = sum(1 for k in x if y.get(k) == x[k])
    print(f"{a} vs {b}: {len(x)} runs, {same} with identical counts, {'the same runs' if set(x) == set(y) else 'OTHER RUNS'}")
    bad += len(x) - same + (set(x) != set(y))
sys.exit(1 if bad else 0)
