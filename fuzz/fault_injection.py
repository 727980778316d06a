#!/usr/bin/env python3
"""Fault injection over every file-reading command and flag of the `clamber` binary.

Runs the binary on hand-made hostile inputs (every numeric field of a problem set to NaN, inf, 1e308, -0, 0,
-1; special files; truncated and tampered plans, models and labels; hostile flags) and on random mutations
of the shipped fixtures, and counts outcomes. A run fails the check when it panics (Rust's panic message on
stderr, or exit 101), aborts (killed by a signal), hangs (time-out), or rejects input with a code other than
2 or without saying what is wrong.

    python3 fuzz/fault_injection.py --bin target/release/clamber --mutations 10000 --out fault-report.json

Prints a summary; exits 1 when any run failed the check. docs/reliability.md records the figures.
"""
import argparse, json, os, random, re, shutil, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIX = os.path.join(ROOT, "fixtures")
BAD_NUMBERS = ["NaN", "inf", "-inf", "1e308", "-1e308", "-0.0", "0", "-1", "1e-320", "4294967296"]


def run(bin_, args, timeout, stdin=None):
    t0 = time.time()
    try:
        p = subprocess.run([bin_] + args, capture_output=True, timeout=timeout, stdin=stdin or subprocess.DEVNULL)
        return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace"), time.time() - t0
    except subprocess.TimeoutExpired:
        return "timeout", "", "", time.time() - t0


def classify(code, err):
    if code == "timeout":
        return "hang"
    if "panicked" in err or code == 101:
        return "panic"
    if isinstance(code, int) and code < 0:
        return "abort"
    if code == 2 and not err.strip():
        return "silent-error"
    return "ok"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/clamber"))
    ap.add_argument("--mutations", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--out")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="clamber-fault-")
    results = []

    def case(kind, args, timeout=None, expect=None):
        code, out, err, secs = run(a.bin, args, timeout or a.timeout)
        verdict = classify(code, err)
        if expect is not None and verdict == "ok" and code not in expect:
            verdict = f"unexpected-exit-{code}"
        results.append({"kind": kind, "args": args, "code": code, "verdict": verdict, "secs": round(secs, 2),
                        "stderr": err[-400:]})
        return code, out, err

    def write(name, text):
        p = os.path.join(work, name)
        with open(p, "w") as f:
            f.write(text)
        return p

    # A small valid problem in JSON with robot and terrain inline, made by the binary itself.
    base = os.path.join(work, "base.json")
    case("setup", ["plan", os.path.join(FIX, "problems/paper-1.ron"), "--out", os.path.join(work, "plan.json"),
                   "--no-times"], expect=[0])
    if not os.path.exists(os.path.join(work, "plan.json")):  # an older binary without --no-times
        case("setup", ["plan", os.path.join(FIX, "problems/paper-1.ron"), "--out", os.path.join(work, "plan.json")])
    plan = json.load(open(os.path.join(work, "plan.json")))
    problem = plan["problem"]
    json.dump(problem, open(base, "w"))
    model = json.load(open(os.path.join(FIX, "models/nn.json")))

    # 1. Every numeric field of the problem set to every bad number (RON accepts NaN/inf; JSON gets null).
    def numeric_paths(v, at=()):
        if isinstance(v, dict):
            for k, x in v.items():
                yield from numeric_paths(x, at + (k,))
        elif isinstance(v, list):
            for i, x in enumerate(v[:3]):
                yield from numeric_paths(x, at + (i,))
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            yield at

    def set_path(v, path, value):
        for k in path[:-1]:
            v = v[k]
        v[path[-1]] = value

    for path in numeric_paths(problem):
        for bad in BAD_NUMBERS:
            p = json.loads(json.dumps(problem))
            set_path(p, path, "__BAD__")
            text = json.dumps(p).replace('"__BAD__"', bad if bad not in ("NaN", "inf", "-inf") else "null")
            f = write("num.json", text)
            case("problem-number", ["plan", f, "--planner", "basic-msp", "--max-expansions", "200",
                                    "--time-limit", "20"], expect=[0, 1, 2])
    # 2. Special files and sizes, for every reader.
    special = ["/dev/zero", "/dev/null", "/", work, os.path.join(work, "missing.json")]
    fifo = os.path.join(work, "fifo.json")
    os.mkfifo(fifo)
    special.append(fifo)
    for f in special:
        for cmd in (["plan", f], ["verify", f], ["merge", f, "--out", os.path.join(work, "mm.jsonl")], ["render", f, "--out", os.path.join(work, "r.svg")],
                    ["check", f], ["steps", f, "--time-limit", "5"], ["eval", "--model", f, "--labels", f],
                    ["train", "--labels", f, "--out", os.path.join(work, "m.json")],
                    ["plan", base, "--classifier", f], ["data", "--count", "5", "--robot", f,
                                                         "--out", os.path.join(work, "d.jsonl")]):
            case("special-file", cmd, timeout=30, expect=[2])
    # 3. Hostile flags.
    flags = [
        ["plan", base, "--time-limit", "inf"], ["plan", base, "--time-limit", "1e20"],
        ["plan", base, "--time-limit", "NaN"], ["plan", base, "--time-limit", "-1"],
        ["plan", base, "--prior", "-1"], ["plan", base, "--prior", "NaN"], ["plan", base, "--heuristic-weight", "inf"],
        ["plan", base, "--max-expansions", "0"], ["plan", base, "--path-budget", "0"],
        ["plan", base, "--max-graph", "0"], ["plan", base, "--seed", "-1"],
        ["plan", base, "--out", base], ["plan", base, "--out", "/nonexistent/dir/p.json"],
        ["plan", base, "--out", os.path.join(work, "p.txt")],
        ["data", "--count", "0", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "18446744073709551615", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--domain", "1e308", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--friction", "1e308", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--sigma-position", "inf", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--incline", "NaN", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--budget", "0", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--shard", "3/2", "--out", os.path.join(work, "d.jsonl")],
        ["terrain", "--width", "inf", "--out", os.path.join(work, "t.ron")],
        ["terrain", "--height", "inf", "--out", os.path.join(work, "t.ron")],
        ["terrain", "--normal-spread", "NaN", "--out", os.path.join(work, "t.ron")],
        ["terrain", "--holds", "18446744073709551615", "--out", os.path.join(work, "t.ron")],
        ["terrain", "--out", os.path.join(work, "x.txt")],
        ["render", os.path.join(work, "plan.json"), "--out", os.path.join(work, "r.svg"), "--seconds", "NaN"],
        ["render", os.path.join(work, "plan.json"), "--out", os.path.join(work, "plan.json")],
        ["steps", base, "--budget", "0"], ["steps", base, "--time-limit", "inf"],
        ["check", base, "--config", "1,2,3"], ["check", base, "--stance", "garbage"],
        ["check", base, "--support", "99"], ["check", base, "--config", "nan,0,0,0,0,0,0,0,0,0,0"],
        ["train", "--labels", base, "--out", os.path.join(work, "m.json"), "--positive-weight", "inf"],
        ["train", "--labels", base, "--out", os.path.join(work, "m.json"), "--folds", "1"],
        ["bench", "--seeds", "0"], ["eval", "--model", "x", "--labels", "y"],
        ["terrain", "--wall", "--height", "inf", "--out", os.path.join(work, "w.ron")],
        ["terrain", "--wall", "--density", "1e9", "--out", os.path.join(work, "w.ron")],
        ["terrain", "--wall", "--route-rung", "0", "--out", os.path.join(work, "w.ron")],
        ["terrain", "--wall", "--width", "NaN", "--out", os.path.join(work, "w.ron")],
        ["merge", "--out", os.path.join(work, "m.jsonl"), base],
        ["merge", "--out", os.path.join(work, "m.jsonl"), "/dev/zero"],
        ["merge", "--out", base, base],
        ["learn", base, "--count", "10"], ["learn", "/dev/zero"],
        ["learn", os.path.join(FIX, "robots/lemur2b.ron"), "--count", "0"],
        ["learn", os.path.join(FIX, "robots/lemur2b.ron"), "--no-register"],
        ["learn", os.path.join(FIX, "robots/lemur2b.ron"), "--time-limit", "-3"],
        ["data", "--count", "5", "--block-size", "0", "--out", os.path.join(work, "d.jsonl")],
        ["data", "--count", "5", "--time-limit", "inf", "--out", os.path.join(work, "d.jsonl")],
        ["completions", "nosuchshell"],
        ["render", os.path.join(work, "plan.json")],
        ["render", os.path.join(work, "plan.json"), "--html", os.path.join(work, "p.svg")],
        ["plan", base, "--json", "--out", "-"],
    ]
    for f in flags:
        case("flag", f, timeout=60, expect=[2])
    # 4. Tampered plans: verify must reject (1) or refuse (2), never accept.
    tamper = []
    def tp(desc, fn):
        p = json.loads(json.dumps(plan))
        fn(p)
        tamper.append((desc, p))
    tp("friction 1000", lambda p: p["problem"]["terrain"].__setitem__("friction", 1000))
    tp("planner bogus", lambda p: p["planner"].__setitem__("name", "bogus-msp"))
    tp("null classifier", lambda p: p["planner"].__setitem__("classifier", None))
    tp("path length", lambda p: p["stats"].__setitem__("path_length", 999))
    tp("unknown field", lambda p: p["stats"].__setitem__("surprise", 1))
    tp("status", lambda p: p.__setitem__("status", "maybe"))
    def shift(p):
        for h in p["problem"]["terrain"]["holds"]:
            h["x"] += 10
        for m in p["motions"]:
            for w in m["waypoints"]:
                w[0] += 10
        if p["problem"]["start"].get("config"):
            p["problem"]["start"]["config"][0] += 10
    tp("shifted 10 m", shift)
    tp("waypoint jump", lambda p: p["motions"][1]["waypoints"][3].__setitem__(0, 5.0))
    for desc, p in tamper:
        f = write("tampered.json", json.dumps(p))
        args = ["verify", f] + (["--problem", base] if desc == "shifted 10 m" else [])
        case("tampered-plan:" + desc, args, expect=[1, 2])
    # 5. Mutated models: truncated layers, shapes, huge sizes.
    def tm(desc, fn):
        m = json.loads(json.dumps(model))
        fn(m)
        f = write("model.json", json.dumps(m))
        case("mutated-model:" + desc, ["plan", base, "--classifier", f, "--max-expansions", "300"], expect=[2])
        case("mutated-model-eval:" + desc, ["eval", "--model", f, "--labels", labels], expect=[2])
    # A small labels file to evaluate on.
    labels = os.path.join(work, "l.jsonl")
    case("setup", ["data", "--count", "30", "--budget", "2000", "--out", labels], expect=[0])
    mlp = lambda m: m["model"]["Mlp"]
    tm("empty layers", lambda m: mlp(m).__setitem__("layers", []))
    tm("dropped layer", lambda m: mlp(m)["layers"].pop(0))
    tm("n_out 0", lambda m: mlp(m)["layers"][0].__setitem__("n_out", 0))
    tm("n_out 2^32", lambda m: mlp(m)["layers"][0].__setitem__("n_out", 2 ** 32))
    tm("short weights", lambda m: mlp(m)["layers"][0].__setitem__("w", mlp(m)["layers"][0]["w"][:-3]))
    tm("short std", lambda m: mlp(m)["pre"].__setitem__("std", mlp(m)["pre"]["std"][:-1]))
    tm("incline 10", lambda m: m.__setitem__("incline_deg", -10))
    tm("friction 1e308", lambda m: m.__setitem__("friction", 1e308))
    tm("format", lambda m: m.__setitem__("format", "clamber-model/9"))
    # 6. Labels: cut at a line boundary, a torn line, missing features (accepted), bad limb.
    lines = open(labels).read().splitlines()
    def tl(desc, text, expect):
        f = write("labels.jsonl", text)
        case("labels:" + desc, ["eval", "--model", os.path.join(FIX, "models/nn.json"), "--labels", f],
             expect=expect)
    tl("cut at line boundary", "\n".join(lines[:-5]) + "\n", [2])
    tl("torn last line", "\n".join(lines)[:-20], [2])
    rec = json.loads(lines[1]); rec.pop("features")
    hdr = json.loads(lines[0]); hdr["header"].pop("records", None)
    tl("no features", json.dumps(hdr) + "\n" + json.dumps(rec) + "\n", [0])
    rec["free_limb"] = 7
    tl("bad limb", json.dumps(hdr) + "\n" + json.dumps(rec) + "\n", [2])
    # 7. Random mutations of the shipped fixtures and of the plan.
    seeds = [open(base).read(), open(os.path.join(work, "plan.json")).read(), json.dumps(model)[:200000],
             open(os.path.join(FIX, "robots/lemur2b.ron")).read(), open(labels).read()]
    tokens = ["NaN", "inf", "1e308", "-1", "0", "null", "[]", "{}", '""', "[[[[[[[[", "}", ",", "9" * 40, "-0"]
    for k in range(a.mutations):
        src = rng.randrange(len(seeds))
        t = seeds[src]
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(max(1, len(t)))
            op = rng.random()
            if op < 0.4:
                m = re.compile(r"-?\d+(\.\d+)?(e-?\d+)?").search(t, i)
                if m:
                    t = t[:m.start()] + rng.choice(tokens) + t[m.end():]
            elif op < 0.6:
                t = t[:i] + t[i + rng.randint(1, 50):]
            elif op < 0.8:
                t = t[:i] + rng.choice(tokens) + t[i:]
            else:
                t = t[:i]
        if src == 0:
            f = write("mut.json", t)
            case("mutation:problem", ["plan", f, "--planner", "basic-msp", "--max-expansions", "100",
                                      "--time-limit", "10"], timeout=30, expect=[0, 1, 2])
        elif src == 1:
            f = write("mut.json", t)
            case("mutation:plan", ["verify", f], timeout=30, expect=[0, 1, 2])
        elif src == 2:
            f = write("mut.json", t)
            case("mutation:model", ["eval", "--model", f, "--labels", labels], timeout=30, expect=[0, 2])
        elif src == 3:
            f = write("mut.ron", t)
            case("mutation:robot", ["data", "--count", "3", "--budget", "500", "--robot", f, "--out",
                                    os.path.join(work, f"m{k}.jsonl")], timeout=30, expect=[0, 2])
            for x in os.listdir(work):
                if x.startswith("m") and (x.endswith(".jsonl") or x.endswith(".partial")):
                    os.remove(os.path.join(work, x))
        else:
            f = write("mut.jsonl", t)
            case("mutation:labels", ["eval", "--model", os.path.join(FIX, "models/nn.json"), "--labels", f],
                 timeout=30, expect=[0, 2])
    bad = [r for r in results if r["verdict"] != "ok"]
    summary = {"runs": len(results), "failed": len(bad), "by_verdict": {}, "exit_codes": {}}
    for r in results:
        summary["by_verdict"][r["verdict"]] = summary["by_verdict"].get(r["verdict"], 0) + 1
        kind = r["kind"].split(":")[0]
        codes = summary["exit_codes"].setdefault(kind, {})
        codes[str(r["code"])] = codes.get(str(r["code"]), 0) + 1
    print(json.dumps(summary))
    for r in bad[:40]:
        print(r["verdict"], r["kind"], " ".join(r["args"])[:200], "|", r["stderr"][-300:].replace("\n", " "))
    if a.out:
        json.dump({"summary": summary, "failures": bad, "all": results}, open(a.out, "w"), indent=1)
    shutil.rmtree(work, ignore_errors=True)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
