"""``python -m miso_cpp uav``: the paper's Table 17 experiment on the UAV path-planning problem.

Examples::

    python -m miso_cpp uav                                  # the full protocol, every method
    python -m miso_cpp uav --runs 3 --iters 50 --methods MISO,SO --out results/uav
    python -m miso_cpp uav --init random --infeasible graded --out results/uav-graded
    python -m miso_cpp uav --scenario my_map.toml --save-scenario used.toml
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import List, Optional, Sequence

from ..experiments.grid import BASE_SEED, PAPER_BUDGET
from ..experiments.runner import EXECUTORS
from ..registry import REFERENCE

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m miso_cpp uav",
        description="Table 17 of the MISO paper: 3-D UAV path planning, every algorithm over several runs.",
    )
    p.add_argument("--methods", default=None, help="comma-separated algorithms (default: every built-in method; plugins by name)")
    p.add_argument("--runs", type=int, default=PAPER_BUDGET["runs"],
                   help="independent runs per algorithm (default %(default)s)")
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


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = build_parser().parse_args(list(argv) if argv is not None else None)
    runs_file = None
    writer = None
    out = None
    try:
        import csv

        from .experiment import run_table17, runs_csv_header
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
        methods: Optional[List[str]] = None
        if args.methods:
            methods = [m.strip() for m in args.methods.split(",") if m.strip()]
        progress = None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
        on_run = None
        if out is not None:
            # Each finished run goes to runs.csv at once: an interrupted experiment keeps its runs.
            def on_run(row: List[object]) -> None:
                nonlocal runs_file, writer
                if runs_file is None:
                    runs_file = (out / "runs.csv").open("w", newline="")
                    writer = csv.writer(runs_file)
                    writer.writerow(runs_csv_header(2 * sc.n_nodes))
                writer.writerow(row)
                runs_file.flush()

        if args.workers is not None and args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
        # With --out the runs go to out/runs.sqlite (the same store miso-cpp run writes), so the
        # same command resumes an interrupted experiment.
        table = run_table17(methods, runs=args.runs, iters=args.iters, pop=args.pop, seed=args.seed, init=args.init,
                            scenario=args.scenario, infeasible=args.infeasible, reference=args.reference,
                            progress=progress, on_run=on_run, store=None if out is None else out / "runs.sqlite",
                            executor=args.executor, workers=args.workers)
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
    print(table.format())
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
