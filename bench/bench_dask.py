"""A competition block on a real dask cluster against one worker, and what each method costs at the
competitions' budgets (to size a cluster before starting it).

1. ``miso-cpp reproduce --sota --full --blocks BLOCK --runs R --executor serial``: the block in one
   process, wall time.
2. A dask scheduler and a dask worker started as separate processes on this machine
   (``dask scheduler --port P``, ``dask worker tcp://127.0.0.1:P --nworkers 2 --nthreads 1``), then the
   same command with ``--executor dask --scheduler tcp://127.0.0.1:P``, wall time. Both stores are compared
   row by row (every column but the timings and the finishing time; the curves byte for byte): they
   must be identical. The scheduler and workers are stopped at the end, whatever happens.
3. The cost table: every method of ``reproduce --sota`` on the competition blocks' problems (CEC2017
   D = 10, 30, 50; CEC2022 D = 10, 20), one run of ``--cost-evals`` evaluations each on ``--cost-functions``
   functions of the suite, as the block's tasks define them (population, seed) but for the budget:
   CPU time per evaluation, and projected CPU hours of the block at 30 runs at the competition's budget.

    PYTHONPATH=python python bench/bench_dask.py                     # writes bench/results/dask.md
    PYTHONPATH=python python bench/bench_dask.py --block competition/cec2017_d10 --runs 1
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import shlex
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from machine import loadavg  # noqa: E402

#: Store columns that differ between two runs of the same task (timings, when it finished).
_TIMING = {"id", "wall_time", "cpu_time", "finished_at"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _timed(cmd: list[str], log: Path) -> float:
    start = time.perf_counter()
    with log.open("w") as fh:
        rc = subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        raise SystemExit(f"{shlex.join(cmd)} failed ({rc}); see {log}")
    return time.perf_counter() - start


def _rows(db: Path) -> dict[str, tuple]:
    """Each run of the store by its key: its columns but the timings, and its curve's bytes."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
    keep = [c for c in cols if c not in _TIMING]
    curves = {key: (nfev, best) for key, nfev, best in
              con.execute("SELECT runs.key, curves.nfev, curves.best FROM runs JOIN curves ON curves.run_id = runs.id")}
    out = {row[keep.index("key")]: (*row, curves.get(row[keep.index("key")]))
           for row in con.execute(f"SELECT {', '.join(keep)} FROM runs")}
    con.close()
    return out


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    deadline = time.monotonic() + 10
    for p in procs:
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def cluster_run(py: str, block: str, runs: int, nworkers: int, work: Path) -> dict:
    base = [py, "-m", "miso_cpp", "reproduce", "--sota", "--full", "--blocks", block, "--runs", str(runs),
            "--no-figures", "--no-progress"]
    serial_cmd = [*base, "--executor", "serial", "--out", str(work / "serial")]
    print("serial:", shlex.join(serial_cmd), flush=True)
    load_serial = loadavg()
    serial_s = _timed(serial_cmd, work / "serial.log")
    print(f"  {serial_s:.1f} s", flush=True)

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bindir = Path(py).parent
    dask = str(bindir / "dask") if (bindir / "dask").exists() else "dask"
    scheduler_cmd = [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"]
    worker_cmd = [dask, "worker", address, "--nworkers", str(nworkers), "--nthreads", "1", "--no-dashboard"]
    procs: list[subprocess.Popen] = []
    try:
        for cmd, name in ((scheduler_cmd, "scheduler"), (worker_cmd, "worker")):
            procs.append(subprocess.Popen(cmd, stdout=(work / f"{name}.log").open("w"), stderr=subprocess.STDOUT,
                                          start_new_session=True))
        from dask.distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(nworkers, timeout=120)
        dask_cmd = [*base, "--executor", "dask", "--scheduler", address, "--out", str(work / "dask")]
        print("dask:", shlex.join(dask_cmd), flush=True)
        load_dask = loadavg()
        dask_s = _timed(dask_cmd, work / "dask.log")
        print(f"  {dask_s:.1f} s", flush=True)
    finally:
        _stop(procs)
    stores = {}
    for name in ("serial", "dask"):
        found = list((work / name).rglob("runs.sqlite"))
        if len(found) != 1:
            raise SystemExit(f"expected one store under {work / name}, found {found}")
        stores[name] = _rows(found[0])
    same = stores["serial"] == stores["dask"]
    return {"port": str(port), "serial_cmd": serial_cmd, "dask_cmd": dask_cmd, "scheduler_cmd": scheduler_cmd, "worker_cmd": worker_cmd,
            "serial_s": serial_s, "dask_s": dask_s, "runs": len(stores["serial"]), "same": same,
            "load_serial": load_serial, "load_dask": load_dask, "load_after": loadavg()}


def cost_table(evals: int, n_functions: int) -> list[dict]:
    from miso_cpp.experiments.runner import run_task
    from miso_cpp.experiments.sota import sota_algorithms, sota_blocks
    from miso_cpp.experiments.suites import get_suite

    algorithms = sota_algorithms()
    rows = []
    for block in [b for b in sota_blocks(quick=False) if b.protocol == "competition"]:
        tasks = block.plan(algorithms, runs=1, base_seed=2024).tasks()
        funcs = list(dict.fromkeys(t.problem for t in tasks))  # in the suite's order
        chosen = [funcs[round(i * (len(funcs) - 1) / max(1, n_functions - 1))] for i in range(n_functions)]
        budget = get_suite(block.suite).competition_budget(block.dim)
        for t in tasks:  # each problem's data read and its code run once before the timing
            if t.algorithm == algorithms[0] and t.problem in chosen:
                run_task(dataclasses.replace(t, max_evals=200))
        for alg in algorithms:
            cpu = nfev = 0.0
            for t in tasks:
                if t.algorithm == alg and t.problem in chosen:
                    rec = run_task(dataclasses.replace(t, max_evals=evals))
                    cpu += rec["cpu_time"]
                    nfev += rec["nfev"]
            per_eval = cpu / nfev
            hours = per_eval * budget * len(funcs) * 30 / 3600
            rows.append({"block": block.directory, "algorithm": alg, "us_per_eval": per_eval * 1e6,
                         "budget": budget, "functions": len(funcs), "cpu_hours_30": hours})
            print(f"  {block.directory:26s} {alg:18s} {per_eval * 1e6:9.2f} us/eval {hours:8.2f} CPU h", flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--block", default="competition/cec2022_d10", help="the block run on the cluster")
    ap.add_argument("--runs", type=int, default=2, help="runs per method and problem on the cluster")
    ap.add_argument("--nworkers", type=int, default=2, help="dask worker processes")
    ap.add_argument("--cost-evals", type=int, default=20000, help="evaluations of each cost measurement")
    ap.add_argument("--cost-functions", type=int, default=3, help="functions of each suite in the cost table")
    ap.add_argument("--work", default=None)
    ap.add_argument("--out", default=str(HERE / "results" / "dask.md"))
    a = ap.parse_args(argv)
    work = Path(a.work) if a.work else Path(tempfile.mkdtemp(prefix="bench_dask_"))
    work.mkdir(parents=True, exist_ok=True)
    py = sys.executable
    load_start = loadavg()
    c = cluster_run(py, a.block, a.runs, a.nworkers, work)
    print("cost table ...", flush=True)
    load_cost = loadavg()
    costs = cost_table(a.cost_evals, a.cost_functions)
    load_end = loadavg()

    def short(cmd: list[str]) -> str:
        """The command as a user types it: miso-cpp, the work directory as WORK, the port as PORT."""
        words = cmd[cmd.index("-m") + 1:] if "-m" in cmd else [Path(cmd[0]).name, *cmd[1:]]
        text = shlex.join(["miso-cpp" if w == "miso_cpp" else w for w in words])
        return text.replace(str(work), "WORK").replace(c["port"], "PORT")

    lines = ["# A competition block on a dask cluster, and the cost of each method", "",
             f"Command: `PYTHONPATH=python python bench/bench_dask.py --block {a.block} --runs {a.runs}`", "",
             f"Machine: {os.cpu_count()} CPUs, shared. Load (/proc/loadavg) at the start `{load_start}`, before the "
             f"serial run `{c['load_serial']}`, before the dask run `{c['load_dask']}`, after it `{c['load_after']}`.",
             "", "## One block, one worker against a dask cluster of separate processes", "",
             f"- scheduler: `{short(c['scheduler_cmd'])}`",
             f"- workers: `{short(c['worker_cmd'])}`", "",
             "| executor | command | runs | wall time (s) |", "|---|---|---:|---:|",
             f"| serial (one process) | `{short(c['serial_cmd'])}` | {c['runs']} | {c['serial_s']:.1f} |",
             f"| dask, {a.nworkers} worker processes | `{short(c['dask_cmd'])}` | {c['runs']} | {c['dask_s']:.1f} |",
             "",
             f"Speed-up: {c['serial_s'] / c['dask_s']:.2f} on {a.nworkers} workers. The two stores are "
             + ("**identical**" if c["same"] else "**different**")
             + " row by row (every column but the run and CPU times and the finishing time; the curves byte "
             "for byte).", "",
             "## What each method costs at the competitions' budgets", "",
             f"Each method's CPU time per evaluation, from one run of {a.cost_evals} evaluations on each of "
             f"{a.cost_functions} functions of the suite spread over its numbering (the block's tasks: seed, "
             "population; only the budget differs), in this process, one after another, each problem evaluated "
             "a few times before. The projection is "
             "that cost times the competition's budget, times the suite's functions, times 30 runs: the CPU "
             "hours a cluster spends on the block (objective included; add about 10 % for the store and the "
             "scheduling). A method whose cost per evaluation changes over a run (a population that shrinks "
             "with the budget, local searches that grow) is measured at the start of its run only.", "",
             f"Load before `{load_cost}`, after `{load_end}`.", ""]
    blocks = list(dict.fromkeys(r["block"] for r in costs))
    algs = list(dict.fromkeys(r["algorithm"] for r in costs))
    by = {(r["block"], r["algorithm"]): r for r in costs}
    head = "| method | " + " | ".join(f"{b} µs/eval | CPU h" for b in blocks) + " |"
    lines += [head, "|---|" + "---:|---:|" * len(blocks)]
    for alg in algs:
        cells = [f"{by[(b, alg)]['us_per_eval']:.2f} | {by[(b, alg)]['cpu_hours_30']:.2f}" for b in blocks]
        lines.append(f"| {alg} | " + " | ".join(cells) + " |")
    totals = [sum(by[(b, alg)]["cpu_hours_30"] for alg in algs) for b in blocks]
    lines.append("| all methods | " + " | ".join(f" | {t:.1f}" for t in totals) + " |")
    lines += ["", "Budgets: " + ", ".join(f"{b}: {by[(b, algs[0])]['budget']} evaluations x "
                                          f"{by[(b, algs[0])]['functions']} functions" for b in blocks) + ".", ""]
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(f"written {out}")
    return 0 if c["same"] else 1


if __name__ == "__main__":
    sys.exit(main())
