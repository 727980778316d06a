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


HOSTILE_VALUES = ["-inf", "-nan", "-1/2", "-,1,2,3", "-", "--", "-0", "1e-320", "18446744073709551616", "0x10",
                  "1_000", "", " 1", "1e308", "-1e308", "NaN", "inf", "\u0663", "1/0", "0/0", "-1", "4294967296",
                  "1,2", ",,,", "1e1000", "+5", "١٢", "--force", "-q"]


def tree_mutate(rng, v, depth=0):
    """One structural mutation somewhere in the parsed value `v` (returns the new value)."""
    if depth > 6 or not isinstance(v, (dict, list)) or not v or rng.random() < 0.15:
        return rng.choice([
            lambda x: None, lambda x: "x" * rng.choice([0, 1, 100000]), lambda x: [x, x], lambda x: {"v": x},
            lambda x: True, lambda x: 2 ** 64, lambda x: -(2 ** 63) - 1, lambda x: 1.5, lambda x: -7,
            lambda x: [], lambda x: {}, lambda x: str(x), lambda x: "\u00e9\u0000\u202e",
        ])(v)
    if isinstance(v, dict):
        k = rng.choice(list(v))
        op = rng.random()
        if op < 0.2:
            v.pop(k)
        elif op < 0.3:
            v["unknown_" + str(rng.randrange(100))] = v[k]
        elif op < 0.4 and len(v) > 1:
            k2 = rng.choice(list(v))
            v[k], v[k2] = v[k2], v[k]
        else:
            v[k] = tree_mutate(rng, v[k], depth + 1)
        return v
    i = rng.randrange(len(v))
    op = rng.random()
    if op < 0.15:
        v.pop(i)
    elif op < 0.3:
        v.insert(i, json.loads(json.dumps(v[i])))
    elif op < 0.35:
        v.extend([v[i]] * rng.choice([2, 50, 3000]))
    elif op < 0.4:
        v.reverse()
    else:
        v[i] = tree_mutate(rng, v[i], depth + 1)
    return v


def dup_first_key(t, kind):
    """`t` with its first field given twice (serde must refuse the duplicate)."""
    if kind == "robot":
        return t.replace("(\n", '(\n    name: "dup",\n', 1)
    k = next(iter(json.loads(t)))
    return '{"' + k + '": 0, ' + t.lstrip()[1:]


def new_strategies(a, rng, work, case, write, base, plan, model, labels, results):
    """The second pass's strategies (docs/reliability.md, "Second pass"): none of them ran in the first."""
    problem = json.load(open(base))
    robot_json = problem["robot"]
    # 8. Structural mutations of the parsed files.
    sources = [("problem", problem), ("plan", plan), ("model", model), ("robot", robot_json)]
    for k in range(a.tree_mutations):
        kind, src = sources[k % len(sources)]
        v = json.loads(json.dumps(src))
        for _ in range(rng.randint(1, 3)):
            v = tree_mutate(rng, v)
        f = write(f"tree-{kind}.json", json.dumps(v))
        if kind == "problem":
            case("tree:problem", ["plan", f, "--planner", "basic-msp", "--max-expansions", "100", "--time-limit",
                                  "10"], timeout=30, expect=[0, 1, 2])
        elif kind == "plan":
            case("tree:plan", ["verify", f], timeout=30, expect=[0, 1, 2])
        elif kind == "model":
            case("tree:model", ["plan", base, "--classifier", f, "--max-expansions", "100"], timeout=30,
                 expect=[0, 1, 2])
        else:
            case("tree:robot", ["data", "--count", "2", "--budget", "300", "--robot", f, "--out",
                                os.path.join(work, f"t{k}.jsonl")], timeout=30, expect=[0, 2])
            for x in os.listdir(work):
                if x.startswith("t") and (".jsonl" in x):
                    shutil.rmtree(os.path.join(work, x), ignore_errors=True) if os.path.isdir(
                        os.path.join(work, x)) else os.remove(os.path.join(work, x))
    # 9. Random flag combinations with hostile values (leading hyphens, overflow, unicode digits).
    d = os.path.join(work, "ff.jsonl")
    bases = {
        "plan": (["plan", base, "--max-expansions", "200", "--time-limit", "5"],
                 ["--seed", "--prior", "--time-limit", "--heuristic-weight", "--max-graph", "--path-budget",
                  "--explore-budget", "--segment-length", "--second-segment-length", "--segment-expansions",
                  "--segment-motion-cost", "--shorten-window", "--anytime", "--prm-milestones", "--planner",
                  "--classifier", "--posterior"]),
        "check": (["check", base], ["--config", "--stance", "--support"]),
        "steps": (["steps", base, "--time-limit", "3"], ["--budget", "--max-steps", "--seed", "--time-limit"]),
        "data": (["data", "--count", "4", "--budget", "300", "--out", d],
                 ["--count", "--seed", "--shard", "--budget", "--domain", "--incline", "--friction", "--block-size",
                  "--walls", "--index", "--incline-range", "--time-limit"]),
        "terrain": (["terrain", "--out", os.path.join(work, "ff.ron")],
                    ["--holds", "--steps", "--seed", "--width", "--height", "--min-spacing", "--normal-spread"]),
        "render": (["render", os.path.join(work, "plan.json"), "--out", os.path.join(work, "ff.svg")],
                   ["--seconds"]),
        "bench": (["bench", "--out-dir", os.path.join(work, "ffb"), "--seeds", "1", "--problems", base],
                  ["--seeds", "--jobs", "--time-limit", "--heuristic-weight", "--planners", "--classifiers"]),
    }
    names = sorted(bases)
    for k in range(a.flag_fuzz):
        cmd, (args, flags) = names[k % len(names)], bases[names[k % len(names)]]
        args = list(args)
        for _ in range(rng.randint(1, 3)):
            args += [rng.choice(flags), rng.choice(HOSTILE_VALUES)]
        case("flags:" + cmd, args + ["--force"], timeout=60, expect=[0, 1, 2])
        for x in ("ff.jsonl", "ff.jsonl.partial", "ff.jsonl.partial.digests", "ff.ron", "ff.svg"):
            x = os.path.join(work, x)
            if os.path.isdir(x):
                shutil.rmtree(x, ignore_errors=True)
            elif os.path.exists(x):
                os.remove(x)
        shutil.rmtree(os.path.join(work, "ffb"), ignore_errors=True)
    # 10. Encodings: a BOM, CRLF, UTF-16, NUL bytes, trailing garbage, duplicate keys.
    if a.encodings:
        texts = {"problem": open(base).read(), "plan": open(os.path.join(work, "plan.json")).read(),
                 "robot": open(os.path.join(FIX, "robots/lemur2b.ron")).read()}
        for kind, t in texts.items():
            ext = ".ron" if kind == "robot" else ".json"
            variants = {
                "bom": b"\xef\xbb\xbf" + t.encode(), "crlf": t.replace("\n", "\r\n").encode(),
                "utf16": t.encode("utf-16"), "nul": t.encode()[:100] + b"\0" + t.encode()[100:],
                "trailing": t.encode() + b" }garbage", "latin1": t.replace("LEMUR", "L\u00c9MUR").encode("latin-1"),
                "dupkey": dup_first_key(t, kind).encode(),
            }
            for vname, data in variants.items():
                f = os.path.join(work, f"enc-{vname}{ext}")
                open(f, "wb").write(data)
                if kind == "problem":
                    cmd = ["plan", f, "--planner", "basic-msp", "--max-expansions", "50"]
                elif kind == "plan":
                    cmd = ["verify", f]
                else:
                    cmd = ["data", "--count", "2", "--budget", "200", "--robot", f, "--out",
                           os.path.join(work, f"enc-{vname}.jsonl")]
                case(f"encoding:{kind}:{vname}", cmd, expect=[0, 1, 2] if vname == "crlf" else [2])
    # 11. Tampered partial files of an interrupted labelling run.
    if a.resume_tamper:
        out = os.path.join(work, "r.jsonl")
        cmd = ["data", "--count", "400", "--block-size", "10", "--budget", "3000", "--seed", "5", "--out", out]
        for trial in range(6):
            for x in (out, out + ".partial", out + ".partial.digests"):
                if os.path.exists(x):
                    os.remove(x)
            p = subprocess.Popen([a.bin] + cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            time.sleep(0.3 + 0.2 * trial)
            p.send_signal(2)
            p.wait()
            if not os.path.exists(out + ".partial"):
                continue
            lines = open(out + ".partial").read().splitlines(keepends=True)
            dig = open(out + ".partial.digests").read().splitlines(keepends=True)
            pristine = ("".join(lines), "".join(dig))
            blocks = (len(lines) - 1) // 10
            if blocks < 2:
                continue
            edits = {
                "repeat-block": lambda L, D: (L[:11] + L[1:11] + L[21:], D),
                "flip-label": lambda L, D: ([L[0]] + [L[1].replace('"label":true', '"label":false') if '"label":true'
                                            in L[1] else L[1].replace('"label":false', '"label":true')] + L[2:], D),
                "swap-lines": lambda L, D: (L[:3] + [L[4], L[3]] + L[5:], D),
                "drop-digests": None,
                "edit-digest": lambda L, D: (L, D[:1] + [D[1].replace(D[1][-6], "0" if D[1][-6] != "0" else "1")]
                                             + D[2:]),
                "other-header": lambda L, D: ([L[0].replace('"seed":5', '"seed":6')] + L[1:], D),
                "digests-cut": lambda L, D: (L, D[:2]),
            }
            for name, fn in edits.items():
                open(out + ".partial", "w").write(pristine[0])
                open(out + ".partial.digests", "w").write(pristine[1])
                if fn is None:
                    os.remove(out + ".partial.digests")
                else:
                    L, D = fn(list(lines), list(dig))
                    open(out + ".partial", "w").write("".join(L))
                    open(out + ".partial.digests", "w").write("".join(D))
                if os.path.exists(out):
                    os.remove(out)
                case(f"resume:{name}", cmd + ["--resume"], timeout=120, expect=[0] if name == "digests-cut" else [2])
    # 12. A file that appears at the output path while the run goes on.
    if a.races:
        for trial in range(5):
            for cmd, out in [
                (["plan", os.path.join(FIX, "problems/wall-12m.ron"), "--planner", "basic-msp", "--time-limit", "1.5"],
                 "race.json"),
                (["data", "--count", "300", "--budget", "2000", "--seed", str(trial)], "race.jsonl"),
                (["terrain", "--holds", "30", "--steps", "4", "--tries", "1", "--seed", str(trial)], "race.ron"),
            ]:
                path = os.path.join(work, out)
                for x in os.listdir(work):
                    if x.startswith("race"):
                        os.remove(os.path.join(work, x))
                t0 = time.time()
                p = subprocess.Popen([a.bin] + cmd + ["--out", path], stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE)
                time.sleep(0.2 + 0.1 * trial)
                finished_first = p.poll() is not None
                if not finished_first:
                    open(path, "w").write("theirs")
                err = p.communicate()[1].decode(errors="replace")
                code = p.returncode
                verdict = classify(code, err)
                if verdict == "ok" and not finished_first:
                    theirs = open(path).read() == "theirs"
                    if code != 2 or not theirs or "the finished output is in" not in err:
                        verdict = "replaced-a-file"
                results.append({"kind": "race:" + cmd[0], "args": cmd, "code": code, "verdict": verdict,
                                "secs": round(time.time() - t0, 2), "stderr": err[-400:]})
    # 13. Time limits and signals on walls of 100,000 to 1,000,000 holds.
    if a.large_walls:
        hs = problem["terrain"]["holds"]
        xs = [h["x"] for h in hs]; ys = [h["y"] for h in hs]
        cx, cy = (max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2
        top = max(h["id"] for h in hs)
        for n in (100000, 300000, 1000000 - len(hs)):
            r = random.Random(n)
            q = json.loads(json.dumps(problem))
            q["terrain"]["holds"] += [{"id": top + 1 + i, "x": round(r.uniform(cx - 3, cx + 3), 5),
                                       "y": round(r.uniform(cy - 3, cy + 3), 5),
                                       "normal_deg": round(r.uniform(0, 180), 2)} for i in range(n)]
            f = os.path.join(work, f"wall-{n}.json")
            json.dump(q, open(f, "w"))
            # The time to read the input: `check` reads it and checks the start (microseconds).
            _, _, _, read = run(a.bin, ["check", f], 120)
            for planner in ("route-msp", "fuzzy-msp", "pruned-msp", "basic-msp"):
                for limit in (1.0, 2.0):
                    code, out, err, secs = run(a.bin, ["plan", f, "--planner", planner, "--time-limit", str(limit)],
                                               120)
                    verdict = classify(code, err)
                    if verdict == "ok" and secs > limit + 0.5 + read:
                        verdict = "late"
                    results.append({"kind": "time-limit:plan", "args": [f, planner, str(limit)], "code": code,
                                    "verdict": verdict, "secs": round(secs, 2), "read_s": round(read, 2),
                                    "stderr": err[-400:]})
            code, out, err, secs = run(a.bin, ["steps", f, "--time-limit", "2"], 120)
            verdict = classify(code, err)
            if verdict == "ok" and secs > 2.5 + read:
                verdict = "late"
            results.append({"kind": "time-limit:steps", "args": [f], "code": code, "verdict": verdict,
                            "secs": round(secs, 2), "read_s": round(read, 2), "stderr": err[-400:]})
            for sig in (2, 15):
                for delay in (0.5 + read, 2.0 + read):
                    p = subprocess.Popen([a.bin, "plan", f], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                    time.sleep(delay)
                    t0 = time.time()
                    p.send_signal(sig)
                    try:
                        err = p.communicate(timeout=30)[1].decode(errors="replace")
                        stop = time.time() - t0
                        verdict = "ok" if stop <= 0.5 and p.returncode in (130, -sig) else "late-signal"
                    except subprocess.TimeoutExpired:
                        p.kill()
                        err, stop, verdict = "", 30.0, "hang"
                    results.append({"kind": f"signal-{sig}:plan", "args": [f, str(round(delay, 2))],
                                    "code": p.returncode, "verdict": verdict, "secs": round(stop, 3),
                                    "stderr": err[-400:]})
            os.remove(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/clamber"))
    ap.add_argument("--mutations", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60)
    ap.add_argument("--out")
    ap.add_argument("--tree-mutations", type=int, default=0,
                    help="structural mutations of the parsed files (keys dropped, types swapped, lists grown)")
    ap.add_argument("--flag-fuzz", type=int, default=0, help="random flag combinations with hostile values")
    ap.add_argument("--encodings", action="store_true", help="BOM, CRLF, UTF-16, NUL bytes, trailing garbage")
    ap.add_argument("--resume-tamper", action="store_true", help="tampered partial files and digests for --resume")
    ap.add_argument("--races", action="store_true", help="an output file created while the run goes on")
    ap.add_argument("--large-walls", action="store_true",
                    help="time limits and signals on walls of 100,000 to 1,000,000 holds")
    ap.add_argument("--only-new", action="store_true",
                    help="skip the first pass's strategies (sections 1-7) and run only the options above")
    ap.add_argument("--sample-messages", type=int, default=0, help="print N random refusals (exit 2) to read")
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

    for path in ([] if a.only_new else numeric_paths(problem)):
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
    for f in ([] if a.only_new else special):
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
    for f in ([] if a.only_new else flags):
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
    for desc, p in ([] if a.only_new else tamper):
        f = write("tampered.json", json.dumps(p))
        args = ["verify", f] + (["--problem", base] if desc == "shifted 10 m" else [])
        case("tampered-plan:" + desc, args, expect=[1, 2])
    # 5. Mutated models: truncated layers, shapes, huge sizes.
    def tm(desc, fn):
        if a.only_new:
            return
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
        if a.only_new:
            return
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
    new_strategies(a, rng, work, case, write, base, plan, model, labels, results)
    bad = [r for r in results if r["verdict"] != "ok"]
    summary = {"runs": len(results), "failed": len(bad), "by_verdict": {}, "exit_codes": {}}
    for r in results:
        summary["by_verdict"][r["verdict"]] = summary["by_verdict"].get(r["verdict"], 0) + 1
        kind = r["kind"].split(":")[0]
        codes = summary["exit_codes"].setdefault(kind, {})
        codes[str(r["code"])] = codes.get(str(r["code"]), 0) + 1
    print(json.dumps(summary))
    if a.sample_messages:
        refused = [r for r in results if r["code"] == 2 and r["stderr"].strip()]
        pick = random.Random(a.seed + 1).sample(refused, min(a.sample_messages, len(refused)))
        print(f"--- {len(pick)} refusals drawn at random from {len(refused)} (seed {a.seed + 1}) ---")
        for r in pick:
            print(r["kind"], "|", " ".join(r["args"])[:160])
            print("   ", r["stderr"].strip().splitlines()[0][:400] if r["stderr"].strip() else "")
    for r in bad[:40]:
        print(r["verdict"], r["kind"], " ".join(r["args"])[:200], "|", r["stderr"][-300:].replace("\n", " "))
    if a.out:
        json.dump({"summary": summary, "failures": bad, "all": results}, open(a.out, "w"), indent=1)
    shutil.rmtree(work, ignore_errors=True)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
