"""The figures against the runs they are drawn from, side by side in one run on this machine.

1. ``miso-cpp reproduce --quick --no-figures``: the quick plan's runs (and tables), wall time.
2. ``miso-cpp plot`` on that store: every figure of the quick store (the default format, PNG), wall time;
   the goal is at most half of (1).
3. The full reproduction's figures (goal: under 60 s), on a store of the full plan's size
   (``full_plan()``): the paper's 30 runs of the twelve algorithms on CEC2017 D = 30/50/100, CEC2022
   D = 10/20, the engineering problems and UAV, and the ablation variants on CEC2017 D = 100 and CEC2022
   D = 20, every run with its convergence curve and diagnostics. Running that grid takes days here, so the store is *sampled*:
   each of its runs is a copy (row, curve and diagnostics, byte for byte) of a run of the same algorithm
   in the quick store, so every curve has the real length (T + 1 = 501 points) and shape, and the figure
   code does exactly the work it does on real runs of that size. Then ``write_figures`` draws it as
   ``reproduce --full`` does (the full plan's report algorithms and diagnostic groups, every figure
   kind), in a fresh
   process, the store read included.

Each step runs in its own process, one after another; steps 1 and 2 alternate three times (``--repeat``)
and their medians are compared, since the machine is shared and its speed drifts between steps. The
machine's load is recorded before and after each.

    PYTHONPATH=python python bench/bench_plots.py                 # writes bench/results/plots.md
    PYTHONPATH=python python bench/bench_plots.py --quick-store results/quick/runs.sqlite   # reuse runs
    PYTHONPATH=python python bench/bench_plots.py --serial        # and plot --workers 1 beside the pool
"""

from __future__ import annotations

import argparse
import os
import shlex
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from machine import loadavg  # noqa: E402

#: CPU seconds (user + system) of each timed command and the processes it waited for, by log name: on a
#: shared machine the wall time depends on the others' load, the CPU time much less.
CPU: dict[str, float] = {}


def _children_cpu() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(cmd: list[str], env: dict[str, str], log: Path, timeout: float | None = None) -> float | None:
    """Wall time of ``cmd`` (its output to ``log``); None when it was stopped after ``timeout`` seconds."""
    cpu = _children_cpu()
    start = time.perf_counter()
    with log.open("w") as fh:
        try:
            rc = subprocess.run(cmd, env=env, stdout=fh, stderr=subprocess.STDOUT, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            return None
    took = time.perf_counter() - start
    CPU[log.name] = _children_cpu() - cpu
    if rc != 0:
        raise SystemExit(f"{shlex.join(cmd)} failed ({rc}); see {log}")
    return took


def build_sampled_store(source: Path, path: Path, runs: int) -> int:
    """A store of the full grid's size whose runs are copies of ``source``'s runs (same algorithm;
    CEC problems from CEC runs, the others from the others). Returns the number of runs."""
    from miso_cpp.experiments import ResultStore
    from miso_cpp.experiments.grid import expand_problems, problem_info
    from miso_cpp.experiments.reproduce import full_plan

    ResultStore(path).close()  # the schema, written by the store itself
    src = sqlite3.connect(f"file:{source}?mode=ro", uri=True)
    cols = [r[1] for r in src.execute("PRAGMA table_info(runs)")]
    rows = {r[0]: r for r in src.execute(f"SELECT {', '.join(cols)} FROM runs")}
    curves = {r[0]: r[1:] for r in src.execute("SELECT run_id, nfev, best FROM curves")}
    diags: dict[int, list[tuple[str, bytes]]] = {}
    for rid, name, data in src.execute("SELECT run_id, name, data FROM diagnostics"):
        diags.setdefault(rid, []).append((name, data))
    at = {c: i for i, c in enumerate(cols)}
    pool: dict[tuple[str, bool], list[int]] = {}
    for rid, r in rows.items():
        pool.setdefault((r[at["algorithm"]], r[at["suite"]].startswith("cec")), []).append(rid)
    blocks = []  # the full plan's blocks, each (algorithm, problem) once
    seen: set[tuple[str, str]] = set()
    for algs, specs in full_plan().blocks:
        pairs = [(a, p) for a in algs for p in expand_problems(specs) if (a, p) not in seen]
        seen.update(pairs)
        blocks.append(pairs)
    db = sqlite3.connect(str(path))
    db.execute("PRAGMA synchronous=OFF")
    n = 0
    new_id = 0
    with db:
        for pairs in blocks:
            for alg, problem in pairs:
                info = problem_info(problem)
                candidates = pool.get((alg, info.suite.startswith("cec"))) or pool[(alg, True)]
                for run in range(runs):
                    rid = candidates[(zlib.crc32(problem.encode()) + run) % len(candidates)]
                    row = list(rows[rid])
                    new_id += 1
                    row[at["id"]] = new_id
                    row[at["key"]] = f"sampled|{alg}|{problem}|{run}"
                    row[at["problem"]], row[at["suite"]], row[at["func"]] = problem, info.suite, info.func
                    if info.dim is not None:
                        row[at["dim"]] = info.dim
                    row[at["run"]] = run
                    db.execute(f"INSERT INTO runs ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})", row)
                    db.execute("INSERT INTO curves VALUES (?,?,?)", (new_id, *curves[rid]))
                    db.executemany("INSERT INTO diagnostics VALUES (?,?,?)",
                                   [(new_id, name, data) for name, data in diags.get(rid, [])])
                    n += 1
    db.close()
    return n


_FULL_FIGURES = """
import sys, time
from miso_cpp.experiments import ResultStore
from miso_cpp.experiments.reproduce import write_figures
from miso_cpp.experiments.reproduce import full_plan
plan = full_plan()
start = time.perf_counter()
with ResultStore(sys.argv[1], readonly=True) as store:
    df = store.runs()
    print(f"read {len(df)} runs in {time.perf_counter() - start:.1f} s", flush=True)
    files = write_figures(store, df, sys.argv[2], report_algorithms=plan.report_algorithms,
                          log=lambda s: print(s, flush=True), diagnostic_groups=plan.diagnostic_groups)
print(f"{len(files)} files", flush=True)
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", default=None, help="directory for the stores and figures (default: a temporary one)")
    ap.add_argument("--quick-store", default=None,
                    help="use this quick store instead of running reproduce --quick (then step 1 is not measured)")
    ap.add_argument("--runs", type=int, default=30, help="runs per algorithm and problem of the sampled full store")
    ap.add_argument("--full-timeout", type=float, default=None,
                    help="stop the full figures after this many seconds and record the kinds finished by then")
    ap.add_argument("--serial", action="store_true",
                    help="also time plot --workers 1 on the quick store (is the drawing pool worth it?)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="pairs of quick runs and quick figures, alternating (the medians are compared)")
    ap.add_argument("--out", default=str(HERE / "results" / "plots.md"))
    a = ap.parse_args(argv)

    work = Path(a.work) if a.work else Path(tempfile.mkdtemp(prefix="bench_plots_"))
    work.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    py = sys.executable
    lines: list[str] = []
    loads = [("start", loadavg())]

    # The runs and the figures alternate, `repeat` pairs, so that a change in the machine's speed (it is
    # shared) falls on both; the ratio is of the medians.
    runs_all: list[float] = []
    plot_all: list[float] = []
    runs_cpu: list[float] = []
    plot_cpu: list[float] = []
    quick_db = Path(a.quick_store) if a.quick_store else work / "quick" / "runs.sqlite"
    for rep in range(a.repeat):
        if not a.quick_store:
            out_dir = work / ("quick" if rep == 0 else f"quick_{rep}")
            cmd = [py, "-m", "miso_cpp", "reproduce", "--quick", "--no-figures", "--no-progress", "--out", str(out_dir)]
            print("runs:", shlex.join(cmd), flush=True)
            runs_all.append(_timed(cmd, env, work / "reproduce_quick.log"))
            runs_cpu.append(CPU["reproduce_quick.log"])
            loads.append((f"after the quick runs ({rep + 1})", loadavg()))
            print(f"  {runs_all[-1]:.1f} s", flush=True)
        cmd = [py, "-m", "miso_cpp", "plot", "--db", str(quick_db), "--out", str(work / "quick_figures")]
        print("quick figures:", shlex.join(cmd), flush=True)
        plot_all.append(_timed(cmd, env, work / "plot_quick.log"))
        plot_cpu.append(CPU["plot_quick.log"])
        loads.append((f"after the quick figures ({rep + 1})", loadavg()))
        print(f"  {plot_all[-1]:.1f} s", flush=True)
    runs_s = statistics.median(runs_all) if runs_all else None
    plot_s = statistics.median(plot_all)
    quick_files = len(list((work / "quick_figures").iterdir()))
    quick_log = [s for s in (work / "plot_quick.log").read_text().splitlines() if s.startswith("figures ")]
    serial_s = None
    if a.serial:
        cmd = [py, "-m", "miso_cpp", "plot", "--db", str(quick_db), "--out", str(work / "quick_figures_serial"),
               "--workers", "1"]
        print("quick figures, one process:", shlex.join(cmd), flush=True)
        serial_s = _timed(cmd, env, work / "plot_quick_serial.log")
        loads.append(("after the quick figures in one process", loadavg()))
        print(f"  {serial_s:.1f} s", flush=True)

    full_db = work / "full_sampled" / "runs.sqlite"
    if full_db.exists():
        full_db.unlink()
    print("building the sampled full-size store ...", flush=True)
    n_full = build_sampled_store(quick_db, full_db, a.runs)
    cmd = [py, "-c", _FULL_FIGURES, str(full_db), str(work / "full_figures")]
    print(f"full figures ({n_full} runs) ...", flush=True)
    full_s = _timed(cmd, env, work / "plot_full.log", a.full_timeout)
    loads.append(("after the full figures", loadavg()))
    print(f"  {full_s:.1f} s" if full_s is not None else f"  stopped after {a.full_timeout:.0f} s", flush=True)
    full_log = (work / "plot_full.log").read_text().strip().splitlines()

    lines += ["# Figures against runs, side by side", "",
              "Command: `PYTHONPATH=python python bench/bench_plots.py" + (f" --quick-store {a.quick_store}"
                                                                         if a.quick_store else "")
              + (f" --repeat {a.repeat}" if a.repeat != 3 else "")
              + (" --serial" if a.serial else "") + "`", "",
              f"Machine: {os.cpu_count()} CPUs, shared; load (/proc/loadavg):", ""]
    lines += [f"- {when}: `{load}`" for when, load in loads]
    def each(values: list[float]) -> str:
        return ", ".join(f"{v:.1f}" for v in values)

    lines += ["", f"The quick runs and the quick figures alternated {a.repeat} times; medians, and each run in order.",
              "", "| step | command | wall time (s), median | wall time (s), each | CPU time (s), median |",
              "|---|---|---|---|---|"]
    if runs_s is not None:
        lines.append(f"| quick runs | `miso-cpp reproduce --quick --no-figures` | {runs_s:.1f} | {each(runs_all)} | "
                     f"{statistics.median(runs_cpu):.1f} |")
    lines.append(f"| quick figures ({quick_files} files) | `miso-cpp plot --db QUICK/runs.sqlite` | {plot_s:.1f} | "
                 f"{each(plot_all)} | {statistics.median(plot_cpu):.1f} |")
    if serial_s is not None:
        lines.append(f"| quick figures, one process | `miso-cpp plot --db QUICK/runs.sqlite --workers 1` | {serial_s:.1f} | "
                     f"{serial_s:.1f} | {CPU['plot_quick_serial.log']:.1f} |")
    full_text = f"{full_s:.1f}" if full_s is not None else f"stopped after {a.full_timeout:.0f}"
    lines.append(f"| full figures, sampled store of {n_full} runs | `write_figures` as `reproduce --full` calls it | "
                 f"{full_text} | {full_text} | {CPU.get('plot_full.log', float('nan')):.1f} |")
    lines.append("")
    if runs_s is not None:
        pairs = ", ".join(f"{p / r:.2f}" for p, r in zip(plot_all, runs_all))
        lines.append(f"Quick figures / quick runs: {plot_s / runs_s:.2f} (medians; each pair: {pairs}; goal: at most 0.5).")
    lines.append(f"Full figures: {full_text} s (goal: under 60 s).")
    lines += ["", "The quick figures' log (a line per figure kind):", "", "```"] + quick_log + ["```", ""]
    lines += ["The full figures' log (a line per figure kind):", "", "```"] + full_log + ["```", ""]
    lines += ["The sampled store: every run of the full plan (the twelve algorithms x 30 runs on CEC2017 "
              "D = 30/50/100, CEC2022 D = 10/20, the engineering problems and UAV; SO, DSO, LSO, BSO, MISO "
              "on CEC2017 D = 100 and CEC2022 D = 20) is a byte-for-byte copy of a quick run of the same "
              "algorithm (row, 501-point curve, diagnostics), so the figure code reads and draws as much as on "
              "the real store.", ""]
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines))
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
