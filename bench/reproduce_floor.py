#!/usr/bin/env python3
"""How far below its measured time ``reproduce --full`` could go on this machine: the evaluation floor.

A finished ``reproduce --full`` store holds every run's evaluations and thread CPU time. The floor of a
block is what its evaluations alone cost at the fastest rates the CEC kernels reach on this machine
(bench/results/cec_speed_cpp.csv, best of the repetitions, one thread on one population of 30 points), with
no optimizer work at all:

- a method that hands whole populations to the objective pays the ``batch_<kernel>`` rate of the
  kernel the library picks on this CPU;
- a method whose reference code evaluates one candidate at a time (its next candidate depends on the
  last one's value) pays the ``point`` rate.

A second column prices every evaluation at the population rate, as if every method evaluated whole
populations: a floor no change of algorithm order could go under.

Which methods evaluate one point at a time is measured here, not listed: each method runs a short
problem object that counts its ``evaluate_batch`` calls. The UAV's rates (a Python/NumPy model) are
measured here the same way, on one and on 30 paths. Engineering problems are left at their measured
CPU time (under 1 % of the total).

    PYTHONPATH=python python bench/reproduce_floor.py --store results/full/runs.sqlite

writes bench/results/reproduce_floor.md.
"""

from __future__ import annotations

import argparse
import csv
import sqlite3
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from machine import loadavg  # this folder's (the script's own directory is on sys.path)

HERE = Path(__file__).resolve().parent
#: Points per call at or above which a method counts as evaluating populations.
BATCH_POINTS = 10


class CountingProblem:
    """A problem object that counts the calls and the points handed to ``evaluate_batch``."""

    def __init__(self, inner):
        self.inner = inner
        self.lower = np.asarray(inner.lower, dtype=float)
        self.upper = np.asarray(inner.upper, dtype=float)
        self.calls = 0
        self.points = 0

    def evaluate_batch(self, X):
        self.calls += 1
        self.points += len(X)
        return self.inner.evaluate_batch(X)


def points_per_call(method: str) -> float:
    import miso_cpp

    p = CountingProblem(miso_cpp.cec2017(1, 10))
    miso_cpp.minimize(p, method=method, pop_size=30, max_iter=60, seed=1)
    return p.points / p.calls


def uav_call_cost(n: int, seconds: float = 1.0) -> float:
    """Thread CPU seconds of one ``evaluate_batch`` call of the UAV model on ``n`` paths."""
    from miso_cpp.uav.model import paper_problem

    p = paper_problem()
    V = p.lower + (p.upper - p.lower) * np.random.default_rng(0).random((n, p.dim))
    best = float("inf")
    for _ in range(3):
        k, t0 = 0, time.thread_time()
        while time.thread_time() - t0 < seconds / 3:
            p.evaluate_batch(V)
            k += 1
        best = min(best, (time.thread_time() - t0) / k)
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", required=True, help="runs.sqlite of a finished reproduce --full")
    ap.add_argument("--rates", default=str(HERE / "results" / "cec_speed_cpp.csv"))
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--goal", type=float, default=1200.0, help="goal wall time, seconds")
    ap.add_argument("--out", default=str(HERE / "results" / "reproduce_floor.md"))
    a = ap.parse_args(argv)
    load_before = loadavg()

    rates = {}
    with open(a.rates, newline="") as fh:
        for r in csv.DictReader(fh):
            rates[(r["suite"], int(r["func"]), int(r["dim"]), r["method"])] = float(r["best_per_s"])
    kernels = sorted({m for (_, _, _, m) in rates if m.startswith("batch_")} - {"batch_generic"})
    batch = kernels[-1] if kernels else "batch_generic"  # the widest kernel measured: what the library picks

    db = sqlite3.connect(f"file:{a.store}?mode=ro", uri=True)
    methods = [m for (m,) in db.execute("select distinct algorithm from runs order by algorithm")]
    ppc = {m: points_per_call(m) for m in methods}
    sequential = {m for m, v in ppc.items() if v < BATCH_POINTS}
    # One call on n paths costs c0 + c1 n; a method handing ppc paths per call pays c1 + c0 / ppc per path.
    one, thirty = uav_call_cost(1), uav_call_cost(30)
    uav_c1 = (thirty - one) / 29
    uav_c0 = one - uav_c1

    floor: dict[str, float] = defaultdict(float)
    bound: dict[str, float] = defaultdict(float)
    measured: dict[str, float] = defaultdict(float)
    evals: dict[str, int] = defaultdict(int)
    q = "select suite, func, dim, algorithm, sum(nfev), sum(cpu_time) from runs group by suite, func, dim, algorithm"
    for suite, func, dim, alg, n, cpu in db.execute(q):
        block = f"{suite} D={dim}" if suite.startswith("cec") else suite
        measured[block] += cpu
        evals[block] += n
        if suite.startswith("cec"):
            path = "point" if alg in sequential else batch
            floor[block] += n / rates[(suite, int(func[1:]), int(dim), path)]
            bound[block] += n / rates[(suite, int(func[1:]), int(dim), batch)]
        elif suite == "uav":
            floor[block] += n * (uav_c1 + uav_c0 / min(ppc[alg], 30.0))
            bound[block] += n * (uav_c1 + uav_c0 / 30.0)
        else:
            floor[block] += cpu
            bound[block] += cpu
    total_floor, total_measured = sum(floor.values()), sum(measured.values())
    total_bound = sum(bound.values())
    load_after = loadavg()

    lines = [
        "# reproduce --full: the evaluation floor on this machine",
        "",
        f"Command: `python bench/reproduce_floor.py --store <reproduce --full store> --cores {a.cores}` "
        f"(CEC rates from {Path(a.rates).name}, best of its repetitions, kernel `{batch}` for populations).",
        f"Load (`/proc/loadavg`) before: `{load_before}`; after: `{load_after}`.",
        "",
        "Points per `evaluate_batch` call, measured (CEC2017 F1, D = 10, N = 30, T = 60): "
        + ", ".join(f"{m} {ppc[m]:.1f}" for m in methods)
        + f". Below {BATCH_POINTS}: {', '.join(sorted(sequential)) or 'none'} (one point at a time).",
        f"UAV model, thread CPU of one call: {one * 1e6:.0f} us on one path, {thirty * 1e6:.0f} us on 30 "
        f"({uav_c0 * 1e6:.0f} us per call + {uav_c1 * 1e6:.1f} us per path).",
        "",
        "| block | evaluations | measured CPU s | floor as the methods evaluate, CPU s | measured / floor "
        "| floor, every evaluation in a population, CPU s |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for b in sorted(floor, key=lambda k: -measured[k]):
        lines.append(f"| {b} | {evals[b]:,} | {measured[b]:.0f} | {floor[b]:.0f} | {measured[b] / floor[b]:.2f} "
                     f"| {bound[b]:.0f} |")
    lines += [
        f"| all | {sum(evals.values()):,} | {total_measured:.0f} | {total_floor:.0f} | "
        f"{total_measured / total_floor:.2f} | {total_bound:.0f} |",
        "",
        f"Floor of the wall time on {a.cores} cores (perfect parallelism, no optimizer work, no Python, no "
        f"tables): **{total_floor / a.cores:.0f} s** as the methods evaluate, **{total_bound / a.cores:.0f} s** "
        f"with every evaluation in a population; the goal is {a.goal:.0f} s.",
    ]
    Path(a.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
