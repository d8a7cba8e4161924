"""Wall time of ``minimize(..., workers=...)`` for an objective that sleeps 20 ms per evaluation.

MISO, N = 32, T = 10 (352 evaluations, D = 5 Rosenbrock plus a 20 ms sleep): workers = 1 (in the
calling process); workers = 2 and 4 (process pools that minimize spawns, start-up included); the
same pools started beforehand (``workers=ProcessPoolExecutor(n).map``, warm); and a
dask.distributed LocalCluster with 4 single-threaded worker processes (``workers=`` a function
wrapping ``Client.map`` + ``gather``, cluster started beforehand), side by side in one run. Every variant must give the same bits as workers = 1 (checked). The
objective mostly sleeps, so the figures show the parallel speed-up even on a busy machine; the
load average before and after is recorded with the table.

Usage: python bench/bench_workers.py [--out bench/results/workers.md] [--no-dask]
"""

from __future__ import annotations

import argparse
import concurrent.futures
import logging
import multiprocessing
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import miso_cpp

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from machine import loadavg  # noqa: E402
from workers_objective import slow_rosen  # noqa: E402  (module-level, so a process pool can pickle it)

D, N, T = 5, 32, 10
BOUNDS = [(-2.0, 2.0)] * D


def run(workers) -> tuple[float, object]:
    t0 = time.perf_counter()
    res = miso_cpp.minimize(slow_rosen, BOUNDS, "MISO", pop_size=N, max_iter=T, seed=1, workers=workers)
    return time.perf_counter() - t0, res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(HERE / "results" / "workers.md"))
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    logging.getLogger("distributed").setLevel(logging.ERROR)  # the nanny's shutdown chatter

    load_before = loadavg()
    rows = []
    base_t, base = run(1)
    rows.append(("workers=1", base_t, base))
    for n in (2, 4):
        t, r = run(n)
        rows.append((f"workers={n} (pool spawned by minimize, start-up included)", t, r))
    ctx = multiprocessing.get_context("spawn")
    for n in (2, 4):
        with concurrent.futures.ProcessPoolExecutor(n, mp_context=ctx) as ex:
            list(ex.map(abs, range(4 * n)))  # start the processes before timing
            t, r = run(ex.map)
        rows.append((f"ProcessPoolExecutor({n}).map (started beforehand)", t, r))
    if not args.no_dask:
        from dask.distributed import Client, LocalCluster

        with LocalCluster(n_workers=4, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as client:

            def dask_map(f, xs):
                return client.gather(client.map(f, list(xs), pure=False))

            t, r = run(dask_map)
            rows.append(("dask LocalCluster, 4 processes (started beforehand)", t, r))
    load_after = loadavg()

    lines = [
        "# minimize(..., workers=...): wall time for a 20 ms objective",
        "",
        f"Command: `python bench/bench_workers.py` · Python {platform.python_version()} · "
        f"{os.cpu_count()} CPUs · {platform.machine()}",
        "",
        f"MISO, N = {N}, T = {T}, D = {D}: {base.nfev} evaluations of 20 ms each "
        f"(serial sleep alone: {base.nfev * 0.02:.2f} s) on {os.cpu_count()} cores shared with other work; "
        "an ideal pool of n workers would take 1/n of it.",
        "",
        f"Load average before: `{load_before}`; after: `{load_after}`",
        "",
        "| workers | wall time (s) | speed-up vs workers=1 | same result bits |",
        "|---|---:|---:|---|",
    ]
    for label, t, r in rows:
        same = bool(np.array_equal(r.x, base.x) and r.fun == base.fun and r.nfev == base.nfev)
        lines.append(f"| {label} | {t:.2f} | {base_t / t:.2f} | {'yes' if same else 'NO'} |")
    lines += [
        "",
        "A pool that minimize spawns pays its start-up inside the run: each spawned worker imports the",
        "calling script's modules (numpy, scipy, miso_cpp) before its first evaluation, which takes seconds",
        "on a loaded machine. A long run amortises it; for short runs, or many of them, pass the map of a",
        "pool started once (the rows \"started beforehand\").",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
