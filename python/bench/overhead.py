"""What planning from Python costs over the Rust API: the same default plans of the shipped problems, timed
end to end in both (problem loaded once; classifier choice, job and run per plan), interleaved in rounds so
that both see the same machine load. Prints a Markdown table of the medians and their ratio.

    python python/bench/overhead.py [--runs 20] [--rounds 3] [PROBLEM ...]
    python python/bench/overhead.py --instructions [PROBLEM ...]

Wall times on a shared 2-core machine vary by more than the bindings cost; `--instructions` counts
instructions instead (valgrind's callgrind, repeatable): each side runs 1 and 4 plans, and the difference
over 3 is one plan's count, start-up and imports excluded.

Needs the package installed (`pip install ./python`) and runs the Rust side with
`cargo run --release -p clamber --example plan_timing`.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import statistics
import re
import subprocess
import sys
import time

import clamber

REPO = pathlib.Path(__file__).resolve().parents[2]


def python_median(problem: clamber.Problem, runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        plan = clamber.plan(problem)
        times.append(time.perf_counter() - t0)
        assert plan.found, plan
    return statistics.median(times)


def rust_medians(names: list[str], runs: int) -> dict[str, float]:
    command = ["cargo", "run", "-q", "--release", "-p", "clamber", "--example", "plan_timing", "--", str(runs), *names]
    out = subprocess.run(command, cwd=REPO, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


PY_PLANS = "import sys, clamber\np = clamber.Problem.shipped(sys.argv[2])\nfor _ in range(int(sys.argv[1])):\n    assert clamber.plan(p).found\n"


def instructions(command: list[str]) -> int:
    out = subprocess.run(
        ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *command],
        cwd=REPO, check=True, capture_output=True, text=True,
    ).stderr
    return int(re.search(r"Collected : (\d+)", out).group(1))


def per_plan(command: list[str]) -> float:
    """One plan's instructions: `command` (its plan count given as "N") with 4 plans, less with 1, over 3."""

    def run(n: int) -> int:
        return instructions([str(n) if arg == "N" else arg for arg in command])

    return (run(4) - run(1)) / 3


def instruction_table(names: list[str]) -> None:
    example = REPO / "target" / "release" / "examples" / "plan_timing"
    rust_medians(names, 1)  # builds the example
    print("instructions per plan (callgrind; 4 plans less 1, over 3)")
    print()
    print("| problem | Rust API | Python | Python / Rust |")
    print("|---|---|---|---|")
    for name in names:
        r = per_plan([str(example), "N", name])
        p = per_plan([sys.executable, "-c", PY_PLANS, "N", name])
        print(f"| {name} | {r / 1e6:.2f} M | {p / 1e6:.2f} M | {p / r:.4f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="plans per problem and side in each round")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of Rust then Python")
    parser.add_argument("--instructions", action="store_true", help="count instructions with callgrind instead")
    parser.add_argument("problems", nargs="*", default=["paper-1", "paper-2", "paper-3", "paper-4"])
    a = parser.parse_args()
    if a.instructions:
        instruction_table(a.problems)
        return
    problems = {name: clamber.Problem.shipped(name) for name in a.problems}
    rust: dict[str, list[float]] = {n: [] for n in a.problems}
    python: dict[str, list[float]] = {n: [] for n in a.problems}
    rust_medians(a.problems, 1)  # builds the example before any timing
    for _ in range(a.rounds):
        for name, t in rust_medians(a.problems, a.runs).items():
            rust[name].append(t)
        for name, problem in problems.items():
            python[name].append(python_median(problem, a.runs))
    print(f"{a.rounds} rounds of {a.runs} plans per problem and side; median of the rounds' medians")
    print()
    print("| problem | Rust API (ms) | Python (ms) | Python / Rust |")
    print("|---|---|---|---|")
    for name in a.problems:
        r, p = statistics.median(rust[name]), statistics.median(python[name])
        print(f"| {name} | {1e3 * r:.2f} | {1e3 * p:.2f} | {p / r:.3f} |")


if __name__ == "__main__":
    main()
