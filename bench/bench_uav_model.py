"""Cost of one call of the UAV model (paper scenario): ``evaluate_batch`` of 1, 30 and 300 paths and
``cost(v)``, as CPU time (time.process_time, best of 5 rounds), and optionally the CPU time of one
HHO and one AO run on the paper problem, whose reference codes cost 1-2 paths per call.

    PYTHONPATH=python python bench/bench_uav_model.py           # per-call times only
    PYTHONPATH=python python bench/bench_uav_model.py --runs    # and one HHO and one AO run
"""

from __future__ import annotations

import argparse
import timeit
import time

import numpy as np
from machine import loadavg  # this folder's (the script's own directory is on sys.path)

import miso_cpp
from miso_cpp.uav import paper_problem


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", action="store_true", help="also time one HHO and one AO run (seed 1)")
    args = parser.parse_args()
    print("loadavg before:", loadavg())
    p = paper_problem()
    rng = np.random.default_rng(0)
    for n, inner in ((1, 500), (30, 100), (300, 10)):
        V = p.lower + (p.upper - p.lower) * rng.random((n, p.dim))
        t = min(timeit.Timer(lambda: p.evaluate_batch(V), timer=time.process_time).repeat(5, inner)) / inner
        print(f"evaluate_batch n={n:3d}: {t * 1e6:8.1f} us per call, {t * 1e6 / n:6.1f} us per path")
    v = V[0]
    t = min(timeit.Timer(lambda: p.cost(v), timer=time.process_time).repeat(5, 500)) / 500
    print(f"cost(v):              {t * 1e6:8.1f} us per call")
    if args.runs:
        for method in ("HHO", "AO"):
            q = paper_problem()
            t0 = time.process_time()
            r = miso_cpp.minimize(q, method=method, seed=1, init="problem")
            cpu = time.process_time() - t0
            print(f"{method}: {cpu:.2f} s CPU, {q.n_evaluations} evaluations, best {float(r.fun)!r}")
    print("loadavg after:", loadavg())


if __name__ == "__main__":
    main()
