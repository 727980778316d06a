#!/usr/bin/env python3
"""The classifier peer of issue #12: gradient-boosted trees (LightGBM) on the same labels as clamber's network,
scored the way `clamber eval` scores a model (eps+, eps-, accuracy at 0.5, AUC, time per single query).

Not part of CI. Needs `pip install lightgbm scikit-learn` (docs/learning.md gives the versions measured).

    python3 benches/peers/gbdt.py --train TRAIN.jsonl --test TEST.jsonl [--rounds 3000] [--leaves 63,127,255]

The inputs are the 18 geometric features of clamber's default network (`FeatureMap::Geometric` in
crates/clamber-learn/src/features.rs): per shared hold dx, dy, cos n, sin n, its distance to the free hold, and
the three distances between shared holds, computed here from each record's 9 canonical features. Early stopping
uses a seeded 10% of the training labels; each grid point is scored on the test labels.
"""
import argparse
import json
import math
import time

import numpy as np


def load(path):
    x, y = [], []
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if "header" in r:
                continue
            x.append(geometric(r["features"]))
            y.append(1 if r["label"] else 0)
    return np.array(x), np.array(y)


def geometric(f):
    out = [0.0] * 18
    pts = [(f[3 * k], f[3 * k + 1]) for k in range(3)]
    for k in range(3):
        x, y = pts[k]
        out[4 * k], out[4 * k + 1] = x, y
        out[4 * k + 2], out[4 * k + 3] = math.cos(f[3 * k + 2]), math.sin(f[3 * k + 2])
        out[12 + k] = math.hypot(x, y)
    for i, (a, b) in enumerate([(0, 1), (1, 2), (0, 2)]):
        out[15 + i] = math.hypot(pts[a][0] - pts[b][0], pts[a][1] - pts[b][1])
    return out


def scores(p, y):
    from sklearn.metrics import roc_auc_score

    pred = p >= 0.5
    pos, neg = y == 1, y == 0
    return {
        "eps_plus": float(np.mean(pred[pos])),
        "eps_minus": float(np.mean(~pred[neg])),
        "accuracy": float(np.mean(pred == (y == 1))),
        "auc": float(roc_auc_score(y, p)),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--train", required=True)
    ap.add_argument("--test", required=True)
    ap.add_argument("--rounds", type=int, default=3000)
    ap.add_argument("--leaves", default="31,63,127,255")
    ap.add_argument("--rates", default="0.05,0.02")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    import lightgbm as lgb

    xtr, ytr = load(a.train)
    xte, yte = load(a.test)
    rng = np.random.default_rng(a.seed)
    idx = rng.permutation(len(ytr))
    cut = len(ytr) // 10
    val, fit = idx[:cut], idx[cut:]
    print(f"train {len(ytr)} labels ({ytr.mean():.1%} positive), test {len(yte)} ({yte.mean():.1%} positive)")
    best = None
    for leaves in [int(v) for v in a.leaves.split(",")]:
        for rate in [float(v) for v in a.rates.split(",")]:
            params = {
                "objective": "binary",
                "num_leaves": leaves,
                "learning_rate": rate,
                "min_data_in_leaf": 20,
                "feature_fraction": 0.9,
                "bagging_fraction": 0.8,
                "bagging_freq": 1,
                "seed": a.seed,
                "verbose": -1,
                "num_threads": 2,
            }
            t0 = time.time()
            model = lgb.train(
                params,
                lgb.Dataset(xtr[fit], ytr[fit]),
                a.rounds,
                valid_sets=[lgb.Dataset(xtr[val], ytr[val])],
                callbacks=[lgb.early_stopping(100, verbose=False)],
            )
            s = scores(model.predict(xte), yte)
            s.update(leaves=leaves, rate=rate, trees=model.best_iteration, train_s=round(time.time() - t0, 1))
            print(json.dumps(s))
            if best is None or s["accuracy"] > best[1]["accuracy"]:
                best = (model, s)
    model, s = best
    # One query at a time, as a planner asks: the median of 2,000 single-row predictions on one thread.
    times = []
    for i in range(2000):
        row = xte[i % len(xte)].reshape(1, -1)
        t0 = time.perf_counter()
        model.predict(row, num_threads=1)
        times.append(time.perf_counter() - t0)
    s["us_per_query"] = round(float(np.median(times)) * 1e6, 1)
    print("best:", json.dumps(s))


if __name__ == "__main__":
    main()
