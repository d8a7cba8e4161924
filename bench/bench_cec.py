#!/usr/bin/env python3
"""Speed of the CEC2017 / CEC2022 functions, side by side in one run.

Default (--package): the installed miso_cpp package as users get it (run it with the Python that
has the wheel installed; `pip install .` builds it). For every function: the organisers'-style
per-point loop (CecProblem.evaluate_plain) and evaluate_batch with every kernel the CPU has, chosen
in the process with miso_cpp._core.set_cec_kernel (the same as MISO_CEC_KERNEL=plain|generic|avx2|
avx512), on one population of N points. Thread CPU time per call including the Python call, best
and median of --reps interleaved repetitions. Writes bench/results/cec_speed.csv and cec_speed.md.

    python bench/bench_cec.py [--points 30] [--reps 7] [--min-seconds 0.02] [--dims 10,30,50,100]

--cpp: the same functions through a small C++ program compiled from the headers, with a roofline
(writes cec_speed_cpp.csv and cec_speed_cpp.md). Its methods (evaluations per second, per function and dimension, on one population of N points,
N = 30 by default as in the paper's protocol):
  plain          - per-point loop in the style of the organisers' code (their double loop for
                   the rotation, libm calls): CecKernel::Plain, compiled from the same sources
  point          - miso_cpp evaluate(x), one point at a time, default kernel
  batch_<kernel> - miso_cpp evaluate_batch with each kernel the CPU has (generic, avx2, avx512)
  opfunu         - opfunu 1.0.4 Problem.evaluate per point (Python), with --opfunu

Every C++ figure is thread CPU time, median and best of --reps interleaved repetitions. The
roofline part times, for every basic function at D = 100, the rotation alone and the whole
evaluation, next to the FMA peak and clock measured on the same core.

The C++ part (bench/bench_cec.cpp) is compiled here with the same flags as a Release build
(-O3 -DNDEBUG, no -march).

    python bench/bench_cec.py --cpp [--points 30] [--reps 7] [--min-seconds 0.02] [--dims 10,30,50,100] [--opfunu]
"""
from __future__ import annotations

import argparse
import csv
import io
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from machine import loadavg  # this folder's (the script's own directory is on sys.path)

ROOT = Path(__file__).resolve().parents[1]


def eigen_include() -> str:
    try:
        out = subprocess.run(["pkg-config", "--cflags-only-I", "eigen3"], capture_output=True, text=True, check=True)
        return out.stdout.strip().removeprefix("-I")
    except (OSError, subprocess.CalledProcessError):
        return "/usr/include/eigen3"


def build_cpp(workdir: Path) -> tuple[Path, str]:
    exe = workdir / "bench_cec"
    cxx = os.environ.get("CXX") or shutil.which("c++") or "g++"
    cmd = [cxx, "-O3", "-DNDEBUG", "-std=gnu++17", f"-I{ROOT / 'cpp' / 'include'}", f"-I{eigen_include()}",
           str(ROOT / "bench" / "bench_cec.cpp"), "-o", str(exe)]
    subprocess.run(cmd, check=True)
    version = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    return exe, version


def opfunu_problem(suite: str, func: int, dim: int):
    """opfunu's class for the official function number (its CEC2017 numbering skips F2)."""
    try:
        from opfunu.cec_based import cec2017, cec2022
    except ImportError:
        return None
    if suite == "cec2017":
        if func == 2:
            return None
        cls = getattr(cec2017, f"F{func if func == 1 else func - 1}2017", None)
    else:
        cls = getattr(cec2022, f"F{func}2022", None)
    if cls is None:
        return None
    try:
        return cls(ndim=dim)
    except Exception:  # opfunu refuses some dimensions
        return None


def opfunu_rate(problem, X: np.ndarray, min_seconds: float, rounds: int = 3) -> float:
    problem.evaluate(X[0])
    best = 0.0
    for _ in range(rounds):
        n, t0 = 0, time.process_time()
        while True:
            for x in X:
                problem.evaluate(x)
            n += len(X)
            elapsed = time.process_time() - t0
            if elapsed >= min_seconds / rounds:
                break
        best = max(best, n / elapsed)
    return best


def geomean(values):
    v = [x for x in values if x and x > 0 and math.isfinite(x)]
    return math.exp(sum(math.log(x) for x in v) / len(v)) if v else float("nan")


def cpu_model() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_flags() -> set[str]:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=30, help="population size for the C++ timings")
    ap.add_argument("--reps", type=int, default=7, help="interleaved repetitions (median and best reported)")
    ap.add_argument("--min-seconds", type=float, default=0.02, help="CPU time per repetition and method")
    ap.add_argument("--dims", default="10,30,50,100", help="CEC2017 dimensions (CEC2022 runs at 10 and 20)")
    ap.add_argument("--opfunu", action="store_true", help="also time opfunu 1.0.4 (bench/requirements-cec.txt)")
    ap.add_argument("--opfunu-points", type=int, default=100)
    ap.add_argument("--exe", type=Path, help="a bench_cec already built (e.g. by the release preset) instead of compiling")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    ap.add_argument("--cpp", action="store_true", help="time the C++ program built from the headers (and the roofline)")
    args = ap.parse_args(argv)
    if not args.cpp:
        return package_main(args)

    load_before = loadavg()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    with tempfile.TemporaryDirectory() as tmp:
        if args.exe:
            exe, compiler = args.exe, "prebuilt bench_cec (see --exe), " + subprocess.run(
                [os.environ.get("CXX") or shutil.which("c++") or "g++", "--version"], capture_output=True,
                text=True).stdout.splitlines()[0]
        else:
            exe, compiler = build_cpp(Path(tmp))
        data = str(ROOT / "cpp" / "data")
        run = subprocess.run([str(exe), data, str(args.points), str(args.min_seconds), args.dims, str(args.reps)],
                             capture_output=True, text=True, check=True)
        roof = subprocess.run([str(exe), data, "--roofline", str(args.reps)], capture_output=True, text=True,
                              check=True)
    long_rows = list(csv.DictReader(io.StringIO(run.stdout)))
    rows: dict[tuple, dict] = {}
    methods: list[str] = []
    for r in long_rows:
        key = (r["suite"], int(r["func"]), int(r["dim"]))
        rows.setdefault(key, {})[r["method"]] = (float(r["median_per_s"]), float(r["best_per_s"]))
        if r["method"] not in methods:
            methods.append(r["method"])
    batch_methods = [m for m in methods if m.startswith("batch_")]
    best_batch = batch_methods[-1]  # the widest kernel the CPU has (what evaluate_batch uses)

    if args.opfunu:
        rng = np.random.default_rng(2024)
        for (suite, func, dim), r in rows.items():
            p = opfunu_problem(suite, func, dim)
            if p is not None:
                X = rng.uniform(-100, 100, (args.opfunu_points, dim))
                rate = opfunu_rate(p, X, 0.1)
                r["opfunu"] = (rate, rate)
        methods.append("opfunu")
    load_after = loadavg()

    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "cec_speed_cpp.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["suite", "func", "dim", "method", "median_per_s", "best_per_s"])
        for (suite, func, dim), r in rows.items():
            for m, (med, best) in r.items():
                w.writerow([suite, func, dim, m, f"{med:.6g}", f"{best:.6g}"])

    roof_rows = [line.split(",") for line in roof.stdout.splitlines()]
    clock = next((r for r in roof_rows if r[0] == "clock"), None)
    peak = next((r for r in roof_rows if r[0] == "peak"), None)
    flags = cpu_flags()

    def med(r, m):
        return r[m][0] if m in r else float("nan")

    def best(r, m):
        return r[m][1] if m in r else float("nan")

    shown = list(argv if argv is not None else sys.argv[1:])
    if "--exe" in shown:  # a local path: show only the file name
        i = shown.index("--exe")
        shown[i + 1] = Path(shown[i + 1]).name
    cmd = "python bench/bench_cec.py " + " ".join(shown)
    lines = [
        "# CEC function evaluation speed", "",
        f"Measured side by side in one run ({started}), population N = {args.points} (one population of the "
        f"paper's protocol), {args.reps} interleaved repetitions per method, each at least {args.min_seconds} s "
        f"of thread CPU time; figures are evaluations per second, **median** (best in the CSV and the last "
        f"table). Compiler: {compiler}, `-O3 -DNDEBUG`, no `-march` (the AVX2/AVX-512 kernels are chosen at run "
        f"time). CPU: {cpu_model()}, {os.cpu_count()} logical CPUs, "
        f"AVX2 {'yes' if 'avx2' in flags else 'no'}, FMA {'yes' if 'fma' in flags else 'no'}, "
        f"AVX-512F {'yes' if 'avx512f' in flags else 'no'}.", "",
        f"Command: `{cmd.strip()}`", "",
        f"Load (`/proc/loadavg`) before: `{load_before}`; after: `{load_after}`. The machine is shared "
        "(2 cores); CPU time rather than wall time keeps the figures comparable, and every method of a row "
        "was measured in the same interleaved rounds.", "",
        "Methods: plain = per-point loop in the style of the organisers' code (their double loop for the "
        "rotation, a libm call per element; `CecKernel::Plain`); point = `evaluate(x)` one point at a time; "
        + ", ".join(f"{m} = `evaluate_batch` with the {m[6:]} kernel" for m in batch_methods)
        + ("; opfunu = opfunu 1.0.4 `evaluate` per point (process CPU time, best of 3)" if args.opfunu else "")
        + ".", "",
        "## Geometric means over functions (ratios against the plain loop)", "",
    ]
    head = ["suite", "D", "plain/s", "point/s"] + [f"{m}/s" for m in batch_methods] + \
        [f"{m} / plain" for m in batch_methods] + [f"min {best_batch} / plain (F)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    groups = defaultdict(list)
    for key, r in rows.items():
        groups[(key[0], key[2])].append((key[1], r))
    summary = {}
    for (suite, dim), rs in sorted(groups.items()):
        g = {m: geomean([med(r, m) for _, r in rs]) for m in ["plain", "point"] + batch_methods}
        ratios = {m: geomean([med(r, m) / med(r, "plain") for _, r in rs]) for m in batch_methods}
        worst = min(((med(r, best_batch) / med(r, "plain")), f) for f, r in rs)
        summary[(suite, dim)] = ratios[best_batch]
        lines.append(f"| {suite} | {dim} | {g['plain']:.3g} | {g['point']:.3g} | "
                     + " | ".join(f"{g[m]:.3g}" for m in batch_methods) + " | "
                     + " | ".join(f"{ratios[m]:.2f}" for m in batch_methods)
                     + f" | {worst[0]:.2f} (F{worst[1]}) |")

    lines += ["", "## Roofline at D = 100 (N = 30, CEC2017 F1's shift and rotation for every basic function)", ""]
    if clock:
        lines.append(f"Core clock {float(clock[2]):.3g} GHz (median; best {float(clock[3]):.3g}), measured as the "
                     "rate of a chain of dependent integer additions (one cycle each on x86 cores; the nominal "
                     "`cpu MHz` of /proc/cpuinfo is the TSC rate under a hypervisor, not the running clock).")
    if peak:
        lines.append(f"AVX2 FMA peak measured on this core: {float(peak[2]):.3g} GFLOP/s (median; best "
                     f"{float(peak[3]):.3g}) with 12 independent chains of 256-bit FMAs, i.e. "
                     f"{float(peak[2]) / float(clock[2]):.1f} double-precision FLOP per cycle"
                     + (" (two 128-bit FMA pipes: a 256-bit FMA issues as two halves). AVX-512 is not available "
                        "on this CPU, so its peak is not defined here; the AVX-512 kernel is compiled but not run."
                        if "avx512f" not in flags else "."))
    lines += ["", "Rotation = the rotation kernel alone on a 30-point block (2·D² flops per point); whole = the "
              "complete evaluation (shift, rotation, basic function) counted as the same 2·D² flops per point, "
              "so whole / rotation is the share of the time spent in the rotation. GFLOP/s, median.", ""]
    kernels = sorted({r[1] for r in roof_rows if r[0] == "roofline"}, key=["generic", "avx2", "avx512"].index)
    head = ["basic function"] + [f"{k} rotation" for k in kernels] + [f"{k} whole" for k in kernels] + \
        [f"{k} rotation share" for k in kernels]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    by_base = defaultdict(dict)
    for r in roof_rows:
        if r[0] == "roofline":
            by_base[r[2]][r[1]] = (float(r[3]), float(r[4]), float(r[5]))
    for base, d in by_base.items():
        lines.append(f"| {base} | " + " | ".join(f"{d[k][0]:.3g}" for k in kernels) + " | "
                     + " | ".join(f"{d[k][1]:.3g}" for k in kernels) + " | "
                     + " | ".join("n/a (not rotated)" if base == "SchafferF7" else f"{d[k][2]:.2f}" for k in kernels)
                     + " |")

    lines += ["", "## Per function (median evaluations per second; best of the repetitions in brackets)", ""]
    head = ["suite", "F", "D"] + methods + [f"{best_batch} / plain"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (suite, func, dim), r in rows.items():
        cells = [f"{med(r, m):.3g} ({best(r, m):.3g})" if m in r else "n/a" for m in methods]
        lines.append(f"| {suite} | {func} | {dim} | " + " | ".join(cells) + f" | {med(r, best_batch) / med(r, 'plain'):.2f} |")
    (args.out / "cec_speed_cpp.md").write_text("\n".join(lines) + "\n")
    for (suite, dim), v in sorted(summary.items()):
        print(f"{suite} D={dim}: {best_batch} / plain = {v:.2f}")
    print(f"wrote {args.out / 'cec_speed_cpp.md'}")
    return 0


def package_main(args) -> int:
    """The installed package: evaluate_plain against evaluate_batch with every kernel."""
    import miso_cpp
    from miso_cpp import _core

    kernels = [k for k in _core.cec_kernels_available() if k != "plain"]
    saved = _core.cec_kernel()
    dims17 = [int(d) for d in args.dims.split(",")]
    cases = [("cec2017", f, d) for f, d in _core.cec2017_available() if d in dims17]
    cases += [("cec2022", f, d) for f, d in _core.cec2022_available() if d in (10, 20)]
    methods = ["plain"] + [f"batch_{k}" for k in kernels]
    rng = np.random.default_rng(1)

    def rate(fn, n_points: int) -> float:
        calls, t0 = 0, time.thread_time()
        while True:
            fn()
            calls += 1
            t = time.thread_time() - t0
            if t >= args.min_seconds:
                return calls * n_points / t

    load_before = loadavg()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    rows: dict = {}
    try:
        for suite, func, dim in cases:
            p = getattr(miso_cpp, suite)(func, dim)
            X = rng.uniform(-100.0, 100.0, (args.points, dim))
            got: dict = defaultdict(list)
            for _ in range(args.reps):  # interleaved: every method once per round
                got["plain"].append(rate(lambda: p.evaluate_plain(X), args.points))
                for k in kernels:
                    _core.set_cec_kernel(k)
                    got[f"batch_{k}"].append(rate(lambda: p.evaluate_batch(X), args.points))
            rows[(suite, func, dim)] = {m: (float(np.median(v)), max(v)) for m, v in got.items()}
    finally:
        _core.set_cec_kernel(saved)
    load_after = loadavg()

    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "cec_speed.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["suite", "func", "dim", "method", "median_per_s", "best_per_s"])
        for (suite, func, dim), r in rows.items():
            for m, (med, best) in r.items():
                w.writerow([suite, func, dim, m, f"{med:.6g}", f"{best:.6g}"])
    flags = cpu_flags()
    builds = _core.cec_kernel_builds()
    lines = [
        "# CEC function evaluation speed: the installed package",
        "",
        f"Measured side by side in one run ({started}) with miso_cpp {miso_cpp.__version__} installed from a wheel "
        "built by `pip wheel .` (the build users get: LTO, hidden visibility; the CEC kernels compiled in their own "
        "source, see docs/cec.md). Population N = " + str(args.points) + f", {args.reps} interleaved repetitions per "
        f"method, each at least {args.min_seconds} s of thread CPU time, including the Python call; figures are "
        "evaluations per second, **median** (best in the CSV).",
        "",
        f"CPU: {cpu_model()}, {os.cpu_count()} logical CPUs, AVX2 {'yes' if 'avx2' in flags else 'no'}, "
        f"FMA {'yes' if 'fma' in flags else 'no'}, AVX-512F {'yes' if 'avx512f' in flags else 'no'}. "
        "Kernels as built: " + ", ".join(f"{k}: {b['isa']} ({b['unit']})" for k, b in builds.items()) + ".",
        "",
        "Command: `python bench/bench_cec.py" + (f" --reps {args.reps}" if args.reps != 7 else "") + "`",
        "",
        f"Load (`/proc/loadavg`) before: `{load_before}`; after: `{load_after}`. The machine is shared (2 cores); "
        "thread CPU time rather than wall time keeps the figures comparable, and every method of a row was "
        "measured in the same interleaved rounds.",
        "",
        "Methods: plain = `evaluate_plain(X)`, the organisers'-style per-point loop (their double loop for the "
        "rotation, a libm call per element; `CecKernel::Plain`); batch_<kernel> = `evaluate_batch(X)` with that "
        "kernel (`set_cec_kernel`, the same as `MISO_CEC_KERNEL=<kernel>`).",
        "",
        "## Geometric means over functions (ratios against the plain loop)",
        "",
    ]
    head = ["suite", "D", "plain/s"] + [f"{m}/s" for m in methods[1:]] + [f"{m} / plain" for m in methods[1:]]
    head += [f"min {methods[-1]} / plain (F)"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    by_sd: dict = defaultdict(list)
    for (suite, func, dim), r in rows.items():
        by_sd[(suite, dim)].append((func, r))
    for (suite, dim), items in by_sd.items():
        gm = {m: geomean([r[m][0] for _, r in items]) for m in methods}
        ratios = [geomean([r[m][0] / r["plain"][0] for _, r in items]) for m in methods[1:]]
        worst = min(items, key=lambda fr: fr[1][methods[-1]][0] / fr[1]["plain"][0])
        cells = [f"{gm[m]:.3g}" for m in methods] + [f"{x:.2f}" for x in ratios]
        cells.append(f"{worst[1][methods[-1]][0] / worst[1]['plain'][0]:.2f} (F{worst[0]})")
        lines.append(f"| {suite} | {dim} | " + " | ".join(cells) + " |")
    lines += ["", "## Per function (median evaluations per second)", ""]
    head = ["suite", "F", "D"] + methods + [f"{methods[-1]} / plain"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (suite, func, dim), r in rows.items():
        cells = [f"{r[m][0]:.3g}" for m in methods]
        lines.append(f"| {suite} | {func} | {dim} | " + " | ".join(cells) + f" | {r[methods[-1]][0] / r['plain'][0]:.2f} |")
    (args.out / "cec_speed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[: lines.index("## Per function (median evaluations per second)")]))
    print(f"wrote {args.out / 'cec_speed.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
