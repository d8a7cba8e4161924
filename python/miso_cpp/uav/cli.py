"""``python -m miso_cpp uav``: the paper's Table 17 experiment on the UAV path-planning problem.

A preset of ``miso-cpp run``: the options become a ``run`` command line (:func:`run_argv`) on the
UAV suite's problem key, run by the same code (``miso_cpp.__main__.run_command``) into
``--out/runs.sqlite`` (a temporary store without ``--out``); Table 17 is then the report's
application table of those runs, and the files and figures are written from the store.

Examples::

    python -m miso_cpp uav                                  # the full protocol, every method
    python -m miso_cpp uav --quick --out results/uav-quick  # the paper's twelve methods, 5 runs
    python -m miso_cpp uav --runs 3 --iters 50 --methods MISO,SO --out results/uav
    python -m miso_cpp uav --init random --infeasible graded --out results/uav-graded
    python -m miso_cpp uav --scenario my_map.toml --save-scenario used.toml
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path
from typing import List, Optional, Sequence

import miso_cpp

from ..experiments.grid import BASE_SEED, PAPER_BUDGET
from ..experiments.reproduce import QUICK_RUNS
from ..experiments.runner import EXECUTORS
from ..experiments.tables import TERMINAL_WIDTH
from ..registry import PAPER_ALGORITHMS, REFERENCE
from .suite import uav_key

__all__ = ["main", "build_parser", "run_argv"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m miso_cpp uav",
        description="Table 17 of the MISO paper: 3-D UAV path planning, every algorithm over several runs. "
                    "A preset of 'miso-cpp run' on the uav suite (with --out it prints that run command), "
                    "the table as 'miso-cpp report' prints it.",
    )
    p.add_argument("--quick", action="store_true",
                   help=f"a small real experiment, as 'reproduce --quick': the paper's twelve algorithms, "
                        f"{QUICK_RUNS} runs (unless --methods or --runs say otherwise)")
    p.add_argument("--methods", default=None, help="comma-separated algorithms (default: every built-in method; plugins by name; "
                                                   "with --quick the paper's twelve)")
    p.add_argument("--runs", type=int, default=None,
                   help=f"independent runs per algorithm (default {PAPER_BUDGET['runs']}; with --quick {QUICK_RUNS})")
    p.add_argument("--iters", type=int, default=PAPER_BUDGET["max_iter"], help="iterations T per run (default %(default)s)")
    p.add_argument("--pop", type=int, default=PAPER_BUDGET["pop_size"], help="population size N (default %(default)s)")
    p.add_argument("--seed", type=int, default=BASE_SEED,
                   help="base seed; run r's seed is experiments.grid.run_seed(seed, problem key, r), as in miso-cpp run")
    p.add_argument("--out", default=None, help="directory for the CSV files and the figures (default: print only)")
    p.add_argument("--init", choices=("feasible", "random"), default="feasible",
                   help="start from feasible paths (the reference template's start, default) or uniformly at random")
    p.add_argument("--scenario", default="paper", help="a preset name (paper, template) or a .toml/.json scenario file")
    p.add_argument("--infeasible", choices=("death", "graded"), default=None,
                   help="override the scenario's infeasibility handling (death penalty 1e33 or graded penalty)")
    p.add_argument("--reference", default=REFERENCE,
                   help=f"algorithm the Wilcoxon column compares against (default {REFERENCE})")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--save-scenario", default=None, help="also write the scenario used to this .toml/.json file")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--executor", default="serial", choices=EXECUTORS,
                   help="how the runs are spread, as in miso-cpp run (default serial: runs in order, in this "
                        "process; 'auto' or 'process' with --workers runs them in parallel)")
    p.add_argument("--workers", type=int, default=None, help="parallel runs (default: all cores)")
    p.add_argument("--width", type=int, default=TERMINAL_WIDTH,
                   help="split the printed table into column blocks at most this wide (default %(default)s; 0: no limit)")
    return p


def _scenario(spec: str):
    from . import scenario as scen

    if spec in scen.PRESETS:
        return scen.PRESETS[spec]
    path = Path(spec)
    if not path.exists():
        raise ValueError(f"--scenario: {spec!r} is neither a preset ({', '.join(scen.PRESETS)}) nor an existing file")
    return scen.load_scenario(path)


def _out_dir(path: str) -> Path:
    """Create --out now, before any run, and check that it can be written."""
    import tempfile

    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=out).close()
    except OSError as exc:
        raise ValueError(f"--out {out} cannot be created or written: {exc.strerror or exc}") from None
    return out


def run_argv(args: argparse.Namespace, methods: Optional[Sequence[str]], db: str | Path) -> List[str]:
    """The ``miso-cpp run`` command line that makes this experiment's runs (``args``: parsed options
    of this command, ``--runs`` resolved; ``methods`` None: the built-in ones, as ``run --algorithms all``)."""
    argv = ["run", "--algorithms", ",".join(methods) if methods else "all",
            "--problems", uav_key(args.scenario, args.init, args.infeasible),
            "--runs", str(args.runs), "--pop", str(args.pop), "--iters", str(args.iters), "--seed", str(args.seed),
            "--db", str(db), "--executor", args.executor]
    if args.workers is not None:
        argv += ["--workers", str(args.workers)]
    if args.quiet:
        argv.append("--no-progress")
    return argv


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(list(argv) if argv is not None else None)
    if args.runs is None:
        args.runs = QUICK_RUNS if args.quick else PAPER_BUDGET["runs"]
    runs_file = None
    writer = None
    out = None
    try:
        import csv
        import tempfile

        from .. import __main__ as cli
        from ..experiments.store import ResultStore
        from .experiment import collect, record_row, runs_csv_header
        from .scenario import save_scenario

        sc = _scenario(args.scenario)
        if args.infeasible is not None:
            sc = sc.replace(infeasible=args.infeasible)
        if args.out:
            out = _out_dir(args.out)
            if not args.no_plots:
                try:
                    import matplotlib  # noqa: F401
                except ImportError:
                    raise ValueError("the figures need matplotlib (pip install matplotlib), "
                                     "or give --no-plots") from None
        if args.save_scenario:
            try:
                save_scenario(sc, args.save_scenario)
            except OSError as exc:
                raise ValueError(f"--save-scenario {args.save_scenario}: {exc.strerror or exc}") from None
        if args.width < 0 or 0 < args.width < 20:
            raise ValueError(f"--width must be 0 (no limit) or at least 20, got {args.width}")
        methods: Optional[List[str]] = None
        if args.methods:
            methods = [m.strip() for m in args.methods.split(",") if m.strip()]
        elif args.quick:
            methods = [m for m in PAPER_ALGORITHMS if m in miso_cpp.method_names()]
        progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
        on_run = None
        if out is not None:
            # Each finished run goes to runs.csv at once: an interrupted experiment keeps its runs.
            def on_run(rec: dict) -> None:
                nonlocal runs_file, writer
                if runs_file is None:
                    runs_file = (out / "runs.csv").open("w", newline="")
                    writer = csv.writer(runs_file)
                    writer.writerow(runs_csv_header(2 * sc.n_nodes))
                writer.writerow(record_row(rec))
                runs_file.flush()

        if args.reference is not None and args.reference.lower() == "none":
            args.reference = None
        # With --out the runs go to out/runs.sqlite (the store miso-cpp run writes), so the same
        # command resumes an interrupted experiment.
        tmp = tempfile.TemporaryDirectory(prefix="miso-uav-") if out is None else None
        db = Path(tmp.name) / "runs.sqlite" if tmp is not None else out / "runs.sqlite"
        try:
            run = run_argv(args, methods, db)
            a = cli.build_parser().parse_args(run)
            cli._load_plugins(a)
            if args.reference is not None and args.reference not in miso_cpp.method_names():
                raise ValueError(f"--reference: unknown reference method {args.reference!r}; "
                                 f"available: {', '.join(miso_cpp.method_names())}")
            tasks, _ = cli.run_command(a, on_result=on_run)
            with ResultStore(db, readonly=True) as store:
                table = collect(store, tasks, reference=args.reference, progress=progress)
        finally:
            if tmp is not None:
                tmp.cleanup()
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        kept = (f": the finished runs are in {out / 'runs.csv'} (and {out / 'runs.sqlite'}, from which the same "
                f"command resumes)" if out is not None else "")
        print(f"\ninterrupted{kept}", file=sys.stderr)
        return 130
    finally:
        if runs_file is not None:
            runs_file.close()
    cfg = table.config
    print(f"UAV path planning ({sc.name}): {cfg['runs']} runs, N = {cfg['pop']}, T = {cfg['iters']}, "
          f"{cfg['init']} start, {sc.infeasible} penalty, base seed {cfg['seed']}")
    if out is not None:
        print("the runs of: " + shlex.join(["miso-cpp", *run]))
    print(table.table().to_markdown(args.width or None))
    if out is not None:
        try:
            files = table.write(out)
            if not args.no_plots:
                from .plotting import save_figures

                save_figures(table, out)
        except OSError as exc:
            print(f"error: writing the results to {out}: {exc}", file=sys.stderr)
            return 2
        print(f"results written to {out} ({', '.join(p.name for p in files.values())}"
              f"{'' if args.no_plots else ', figures'})")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
