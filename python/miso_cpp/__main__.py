"""``python -m miso_cpp`` / ``miso-cpp``: run experiment grids, report the paper's tables, plot its figures.

Examples::

    miso-cpp list
    miso-cpp run --algorithms MISO,SO --problems cec2022:F1-F12:10 --runs 30 --db results/runs.sqlite
    miso-cpp run --algorithms MISO --problems cec2022:F3:10 --run-index 7 --db redo.sqlite   # one run alone
    miso-cpp report --db results/runs.sqlite --reference MISO --out results/tables
    miso-cpp plot --db results/runs.sqlite --out results/figures
    miso-cpp export --db results/runs.sqlite --csv runs.csv --parquet runs.parquet
    miso-cpp export --db results/runs.sqlite --ioh ioh_data --coco coco_data   # IOHanalyzer, cocopp
    miso-cpp reproduce --quick            # a few minutes on 2 cores; tables printed, figures written
    miso-cpp reproduce --full             # the whole paper
    miso-cpp uav ...                      # the Table 17 experiment of miso_cpp.uav
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import miso_cpp

from ._arguments import option_help
from .experiments.grid import BASE_SEED, PAPER_BUDGET
from .experiments.plots import FORMATS as _PLOT_FORMATS
from .experiments.reproduce import FIGURE_KINDS as _FIGURE_KINDS
from .experiments.runner import EXECUTORS
from .experiments.tables import TERMINAL_WIDTH as _TERMINAL_WIDTH
from .registry import REFERENCE, RUN_DEFAULTS

__all__ = ["main", "build_parser"]

_DEFAULT_DB = "results/runs.sqlite"
_FIGURE_FORMATS = ",".join(_PLOT_FORMATS)
#: Where ``report`` and ``plot`` look for a store when no --db is given: ``run``'s default and every
#: store ``reproduce`` writes under results/.
_DISCOVER_ROOT = Path(_DEFAULT_DB).parent
_DISCOVER_HELP = (f"SQLite results file (default: the one store found as {_DEFAULT_DB} or as a runs.sqlite "
                  f"in a folder below {_DISCOVER_ROOT}/, where 'run' and 'reproduce' write; an error lists them "
                  "when there are several)")


def _csv(text: str) -> list[str]:
    return [s.strip() for s in text.split(",") if s.strip()]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="miso-cpp", description="Reproduce and extend the MISO paper's experiments.")
    _plugin_arg(p, None)
    sub = p.add_subparsers(dest="command", required=True)

    _plugin_arg(sub.add_parser("list", help="the registered algorithms and the problem suites of this build"),
                argparse.SUPPRESS)

    r = sub.add_parser("run", help="run a grid of algorithms x problems x runs into the results store")
    _plugin_arg(r, argparse.SUPPRESS)
    r.add_argument("--algorithms", default="all",
                   help="comma-separated names, or 'all' (default: every built-in method; plugins by name)")
    r.add_argument("--problems", nargs="+", required=True,
                   help="problem specs: cec2022:F1-F12:10, cec2017:all:30, engineering:all, uav, classic:sphere:10")
    r.add_argument("--runs", type=int, default=PAPER_BUDGET["runs"], help="independent runs (default %(default)s)")
    r.add_argument("--run-index", type=int, action="append", default=None,
                   help="run only this run index (repeatable); it gets the same seed as in the full grid")
    r.add_argument("--pop", type=int, default=RUN_DEFAULTS["pop_size"], help=option_help("pop_size"))
    r.add_argument("--iters", type=int, default=None,
                   help=option_help("max_iter").replace(
                       "%(default)s", f"{RUN_DEFAULTS['max_iter']}, or no limit with --max-evals"))
    r.add_argument("--max-evals", type=int, default=0,
                   help=option_help("max_evals", "strict evaluation budget per run, alone the whole budget"))
    r.add_argument("--seed", type=int, default=BASE_SEED, help="base seed (default %(default)s)")
    r.add_argument("--params", default=None, help='JSON {"ALG": {"param": value}} of algorithm parameters')
    from .handlers import constraint_handling_names

    r.add_argument("--constraint-handling", type=_constraint_handling, default=RUN_DEFAULTS["constraint_handling"],
                   metavar="NAME[:PARAM=VALUE,...]",
                   help="how constrained problems compare points: one of " + ", ".join(constraint_handling_names())
                        + ", optionally with parameters, e.g. epsilon:theta=0.5 (default %(default)s; "
                        "'list' shows their parameters)")
    r.add_argument("--diagnostics", action="store_true", help="also store diversity, I_C, exploration per iteration")
    r.add_argument("--db", default=_DEFAULT_DB, help=f"SQLite results file (default {_DEFAULT_DB})")
    _executor_args(r)

    rep = sub.add_parser("report", help="the paper's tables from stored runs (Markdown on stdout; files with --out)")
    rep.add_argument("--db", default=None, help=_DISCOVER_HELP)
    rep.add_argument("--reference", default=REFERENCE, help="the algorithm the Wilcoxon tests compare against")
    rep.add_argument("--algorithms", default=None, help="restrict the tables to these algorithms (comma-separated)")
    rep.add_argument("--out", default=None, help="directory for the table files")
    rep.add_argument("--format", default="md,csv,tex", help="file formats (md, csv, tex)")
    rep.add_argument("--paper", default=None,
                     help="directory of the paper's tables as CSV (default: the copy shipped with the package)")
    rep.add_argument("--width", type=int, default=_TERMINAL_WIDTH,
                     help="split the printed tables into column blocks at most this wide (default %(default)s; "
                          "0: one table each, however wide; the files are always whole)")

    pl = sub.add_parser("plot", help="the paper's figures from stored runs (PNG; PDF on request)")
    pl.add_argument("--db", default=None, help=_DISCOVER_HELP)
    pl.add_argument("--out", default=None, help="directory for the figures (default: figures/ beside the store)")
    pl.add_argument("--kind", default="all",
                    help=f"comma-separated: {', '.join(_FIGURE_KINDS)}, or all")
    pl.add_argument("--algorithms", default=None, help="restrict the comparison figures to these algorithms")
    pl.add_argument("--format", default=_FIGURE_FORMATS,
                    help="figure formats, comma-separated: png, pdf, svg (default %(default)s; png,pdf for a paper)")
    pl.add_argument("--workers", type=int, default=None,
                    help="processes drawing the figures (default: one per core; 1: in this process)")

    ex = sub.add_parser("export", help="stored runs to CSV, Parquet, IOHprofiler's or COCO's format")
    ex.add_argument("--db", default=None, help=_DISCOVER_HELP)
    ex.add_argument("--csv", default=None, help="write the runs to this CSV file")
    ex.add_argument("--parquet", default=None, help="write the runs to this Parquet file (needs pyarrow)")
    ex.add_argument("--ioh", default=None, metavar="DIR",
                    help="IOHprofiler's format (IOHanalyzer, iohinspector) into this new or empty directory")
    ex.add_argument("--coco", default=None, metavar="DIR",
                    help="COCO's format (cocopp) into this new or empty directory")

    rp = sub.add_parser("reproduce", help="run the paper's experiments, print the tables, write the figures")
    _plugin_arg(rp, argparse.SUPPRESS)
    mode = rp.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="CEC2022 D=10 + welded beam, every method of the paper, 5 runs")
    mode.add_argument("--full", action="store_true", help="the whole paper (30 runs of N=30, T=500)")
    rp.add_argument("--out", default=None, help="output directory (default results/quick or results/full)")
    rp.add_argument("--runs", type=int, default=None, help="override the runs per algorithm and problem")
    rp.add_argument("--iters", type=int, default=RUN_DEFAULTS["max_iter"], help=option_help("max_iter", "override T"))
    rp.add_argument("--seed", type=int, default=BASE_SEED, help="base seed (default %(default)s)")
    rp.add_argument("--no-figures", action="store_true", help="tables only: draw no figures")
    rp.add_argument("--format", default=_FIGURE_FORMATS,
                    help="figure formats, comma-separated: png, pdf, svg (default %(default)s; png,pdf for a paper)")
    rp.add_argument("--paper", default=None,
                     help="directory of the paper's tables as CSV (default: the copy shipped with the package)")
    rp.add_argument("--sota", action="store_true",
                    help="MISO and the paper's best against L-SHADE, jSO, CMA-ES and NLopt's global methods at "
                         "the paper's, equal and the competitions' budgets (with --quick or --full)")
    rp.add_argument("--blocks", default=None,
                    help="with --sota: only these blocks, e.g. competition/cec2017_d10,equal (a protocol) or "
                         "cec2022_d20 (every protocol)")
    rp.add_argument("--algorithms", default=None,
                    help="with --sota: only these methods (comma-separated; default: MISO, SO, the paper's best, "
                         "L-SHADE, jSO, CMA-ES and NLopt's global methods)")
    _executor_args(rp)

    sub.add_parser("uav", help="the Table 17 UAV experiment (options: miso-cpp uav --help)", add_help=False)
    return p


def _plugin_arg(p: argparse.ArgumentParser, default: object) -> None:
    # (Given before or after the command: a subcommand's absent option must not reset the main one's.)
    p.add_argument("--plugin", action="append", metavar="MODULE", default=default,
                   help="import MODULE first, which registers its methods (miso_cpp.register_method); repeatable. "
                        "Installed packages' methods (entry point group miso_cpp.methods) load by themselves")


def _load_plugins(a: argparse.Namespace) -> None:
    from . import plugins

    plugins.load_entry_points()
    for module in getattr(a, "plugin", None) or []:
        plugins.load_plugin(module)


def _executor_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--executor", default="auto", choices=EXECUTORS,
                   help="how the runs are spread: auto (threads for C++ problems, processes for Python "
                        "ones), thread, process, dask, serial (default %(default)s)")
    p.add_argument("--workers", type=int, default=None, help="parallel runs (default: all cores)")
    p.add_argument("--scheduler", default=None, help="dask scheduler address tcp://HOST:PORT (with --executor dask)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _constraint_handling(text: str) -> str:
    """--constraint-handling: a handler, optionally with parameters, in its checked text form."""
    from .handlers import as_handler

    try:
        return as_handler(text).text
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _algorithms(text: str) -> list[str]:
    if text.strip().lower() == "all":  # the built-in methods; plugins run when named
        return list(miso_cpp.registry.BUILTIN_METHODS)
    return _csv(text)


def _cmd_list() -> int:
    from .experiments.suites import get_suite, suite_names

    print("algorithms:")
    for m in miso_cpp.methods():
        print(f"  {m['name']:<8} {m['summary']}")
    print("constraint handlers (--constraint-handling NAME or NAME:PARAM=VALUE,...):")
    for line in miso_cpp.constraint_handlers().format(miso_cpp.handlers.HandlerTable.WIDTH - 2).splitlines()[:-1]:
        print(f"  {line}")
    print("problem suites:")
    for name in suite_names():
        suite = get_suite(name)
        print(f"  {suite.describe()}" if suite.available() else f"  {name}   (not in this build)")
    return 0


def _cmd_run(a: argparse.Namespace) -> int:
    _, s = run_command(a)
    print(f"{s['total']} runs in the grid: {s['skipped']} already stored, {s['ran']} ran, {s['stored']} stored in {a.db}")
    return 0


def run_command(a: argparse.Namespace, on_result=None):
    """``miso-cpp run`` from its parsed options (``build_parser().parse_args(["run", ...])``): the grid's
    tasks and the :func:`~miso_cpp.experiments.run_grid` summary. Presets (``miso-cpp uav``) run through
    here; ``on_result`` gets each run's record once it is stored."""
    from .experiments import make_grid, run_grid

    params = None
    if a.params:
        try:
            params = json.loads(a.params)
        except json.JSONDecodeError as exc:
            raise ValueError(f"--params is not valid JSON: {exc}") from None
        if not isinstance(params, dict) or not all(isinstance(v, dict) for v in params.values()):
            raise ValueError(f'--params must be a JSON object {{"ALG": {{"param": value}}}}, got {a.params}')
    _check_executor(a)
    tasks = make_grid(_algorithms(a.algorithms), a.problems, runs=a.runs, run_indices=a.run_index,
                      base_seed=a.seed, pop_size=a.pop, max_iter=a.iters, max_evals=a.max_evals, params=params,
                      constraint_handling=a.constraint_handling, record_diagnostics=a.diagnostics)
    _INTERRUPT_NOTE[0] = f"finished runs are stored in {a.db}; the same command resumes the grid"
    s = run_grid(tasks, a.db, executor=a.executor, workers=a.workers, scheduler=a.scheduler,
                 progress=not a.no_progress, on_result=on_result, validate=True)
    return tasks, s


#: What to tell the user on Ctrl-C (set by the command that runs).
_INTERRUPT_NOTE = [""]


def _check_executor(a: argparse.Namespace) -> None:
    if a.workers is not None and a.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {a.workers}")
    if a.scheduler and a.executor != "dask":
        raise ValueError("--scheduler needs --executor dask")
    if a.executor == "dask":
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            raise ValueError("--executor dask needs dask.distributed (pip install 'dask[distributed]')") from None


def _out_dir(path: str | Path, what: str) -> Path:
    """Create an output directory now (before any work) and check that it can be written."""
    import tempfile

    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=p).close()
    except OSError as exc:
        raise ValueError(f"{what} {p} cannot be created or written: {exc.strerror or exc}") from None
    return p


def _check_paper_dir(path: str | None) -> None:
    from .experiments.tables import paper_tables_dir

    try:
        paper_tables_dir(path)
    except ValueError as exc:
        raise ValueError(f"--paper: {exc}") from None


def _formats(text: str, allowed: Sequence[str], what: str) -> list[str]:
    formats = _csv(text)
    bad = [f for f in formats if f not in allowed]
    if bad or not formats:
        raise ValueError(f"unknown {what} format {bad[0] if bad else text!r}; use {', '.join(allowed)}")
    return formats


def _need_matplotlib(command: str) -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ValueError(f"{command} needs matplotlib for the figures (pip install matplotlib)") from None


def _restrict(df, text: str):
    """The runs of the algorithms named in ``text``; each must have stored runs."""
    names = _csv(text)
    present = sorted(set(df["algorithm"]))
    missing = [n for n in names if n not in present]
    if missing or not names:
        raise ValueError(f"--algorithms: no stored runs of {missing[0] if missing else text!r}; "
                         f"present: {', '.join(present) or 'none'}")
    return df[df["algorithm"].isin(names)]


def _open_db(path: str):
    from .experiments import ResultStore

    if not Path(path).is_file():
        raise ValueError(f"no results store at {path} (run 'miso-cpp run' first)")
    return ResultStore(path, readonly=True)


def discover_store(root: str | Path = _DISCOVER_ROOT) -> Path:
    """The results store ``report`` and ``plot`` read without --db: the only ``runs.sqlite`` under
    ``root`` (``run``'s default file and ``reproduce``'s output directories). None or several is a
    ValueError that lists where it looked or what it found (newest first), so the choice is never a guess."""
    root = Path(root)
    found = sorted((p for p in root.glob("**/runs.sqlite") if p.is_file()), key=lambda p: p.stat().st_mtime,
                   reverse=True) if root.is_dir() else []
    if len(found) == 1:
        return found[0]
    if not found:
        raise ValueError(f"no results store found as {root}/**/runs.sqlite (run 'miso-cpp run' or "
                         "'miso-cpp reproduce' first, or give --db PATH)")
    import datetime

    def line(p: Path) -> str:
        when = datetime.datetime.fromtimestamp(p.stat().st_mtime).strftime("%Y-%m-%d %H:%M")
        return f"  {p}  (modified {when})"

    raise ValueError("several results stores found; choose one with --db (newest first):\n"
                     + "\n".join(line(p) for p in found))


def _store_path(given: str | None) -> str:
    if given is not None:
        return given
    path = discover_store()
    print(f"reading {path}", file=sys.stderr)
    return str(path)


def _width(value: int) -> int | None:
    if value < 0 or 0 < value < 20:
        raise ValueError(f"--width must be 0 (no limit) or at least 20, got {value}")
    return value or None


def _cmd_report(a: argparse.Namespace) -> int:
    from .experiments import tables

    formats = _formats(a.format, ("md", "csv", "tex"), "table")
    _check_paper_dir(a.paper)
    width = _width(a.width)
    a.db = _store_path(a.db)
    with _open_db(a.db) as store:
        if a.out:
            _out_dir(a.out, "--out")
        df = store.runs()
    if a.algorithms:
        df = _restrict(df, a.algorithms)
    ref = a.reference if a.reference and a.reference.lower() != "none" else None
    built = tables.build_report(df, ref) + tables.paper_comparison(df, a.paper)
    for t in built:
        print(t.to_markdown(width))
        if a.out:
            t.write(a.out, formats)
    if a.out:
        print(f"{len(built)} tables written to {a.out}")
    return 0


def _cmd_plot(a: argparse.Namespace) -> int:
    from .experiments.reproduce import write_figures

    formats = _formats(a.format, ("png", "pdf", "svg"), "figure")
    kinds = None if a.kind == "all" else _csv(a.kind)
    bad = [k for k in kinds or () if k not in _FIGURE_KINDS]
    if bad or kinds == []:
        raise ValueError(f"unknown figure kind {bad[0] if bad else a.kind!r}; use {', '.join(_FIGURE_KINDS)} or all")
    _need_matplotlib("plot")
    if a.workers is not None and a.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {a.workers}")
    a.db = _store_path(a.db)
    if a.out is None:
        a.out = str(Path(a.db).parent / "figures")
    with _open_db(a.db) as store:
        df = store.runs()
        if a.algorithms:
            _restrict(df, a.algorithms)
        _out_dir(a.out, "--out")
        files = write_figures(store, df, a.out, formats, kinds, _csv(a.algorithms) if a.algorithms else None,
                              log=lambda s: print(s, file=sys.stderr, flush=True), workers=a.workers)
    for f in files:
        print(f)
    return 0


def _cmd_export(a: argparse.Namespace) -> int:
    from .experiments.export import EXPORT_FORMATS, check_dir
    from .experiments.store import _output_file

    dirs = {name: getattr(a, name) for name in EXPORT_FORMATS if getattr(a, name)}
    if not a.csv and not a.parquet and not dirs:
        raise ValueError("give --csv PATH, --parquet PATH, " + ", ".join(f"--{n} DIR" for n in EXPORT_FORMATS))
    for root in dirs.values():
        check_dir(root)
    if a.parquet and importlib.util.find_spec("pyarrow") is None:
        raise ValueError("export --parquet needs pyarrow: pip install 'miso_cpp[parquet]'")
    a.db = _store_path(a.db)
    with _open_db(a.db) as store:
        for path in (a.csv, a.parquet):
            if path:
                _output_file(path)
        if a.csv:
            print(store.export_csv(a.csv))
        if a.parquet:
            print(store.export_parquet(a.parquet))
        for name, root in dirs.items():
            for path in EXPORT_FORMATS[name](store, root):
                print(path)
    return 0


def _cmd_reproduce(a: argparse.Namespace) -> int:
    from .experiments.reproduce import QUICK_RUNS, full_plan, quick_plan, reproduce

    full = bool(a.full)
    runs = a.runs if a.runs is not None else (PAPER_BUDGET["runs"] if full else QUICK_RUNS)
    formats = _formats(a.format, ("png", "pdf", "svg"), "figure")
    _check_paper_dir(a.paper)
    _check_executor(a)
    if not a.no_figures:
        _need_matplotlib("reproduce (without --no-figures)")
    for flag, value in (("--blocks", a.blocks), ("--algorithms", a.algorithms)):
        if value is not None and not a.sota:
            raise ValueError(f"{flag} applies to --sota only")
    if a.sota:
        return _cmd_reproduce_sota(a, full, formats)
    plan = full_plan(runs, a.iters, a.seed) if full else quick_plan(runs, a.iters, a.seed)
    out = a.out or ("results/full" if full else "results/quick")
    _INTERRUPT_NOTE[0] = f"finished runs are stored in {Path(out) / 'runs.sqlite'}; the same command resumes"
    reproduce(plan, out, executor=a.executor, workers=a.workers, scheduler=a.scheduler, progress=not a.no_progress,
              figures=not a.no_figures, formats=formats, paper_dir=a.paper)
    return 0


def _cmd_reproduce_sota(a: argparse.Namespace, full: bool, formats: list[str]) -> int:
    from .experiments.sota import parse_blocks, reproduce_sota

    if a.iters != RUN_DEFAULTS["max_iter"]:
        raise ValueError("--iters does not apply to --sota: its budgets are the protocols' own")
    blocks = parse_blocks(a.blocks) if a.blocks is not None else None
    algorithms = _algorithms(a.algorithms) if a.algorithms is not None else None
    if algorithms is not None and not algorithms:
        raise ValueError(f"--algorithms names no method: {a.algorithms!r}")
    out = a.out or ("results/sota-full" if full else "results/sota-quick")
    _INTERRUPT_NOTE[0] = f"finished runs are stored under {out}; the same command resumes"
    reproduce_sota(not full, out, runs=a.runs, base_seed=a.seed, executor=a.executor, workers=a.workers,
                   scheduler=a.scheduler, progress=not a.no_progress, figures=not a.no_figures, formats=formats,
                   blocks=blocks, algorithms=algorithms)
    return 0


def _exit_now_if_runs_remain(code: int) -> None:
    """After a second Ctrl-C, threads may still be inside runs that are no longer wanted (everything
    finished is already stored): leave without waiting for them, as a command-line process."""
    import os
    import threading

    if any(t.is_alive() and not t.daemon for t in threading.enumerate() if t is not threading.main_thread()):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def main(argv: Sequence[str] | None = None) -> int:
    args_list = list(sys.argv[1:] if argv is None else argv)
    if args_list and args_list[0] == "uav":
        try:
            from .uav import cli as uav_cli
        except ImportError:
            print("error: the UAV experiment (miso_cpp.uav) is not in this build", file=sys.stderr)
            return 2
        return int(uav_cli.main(args_list[1:]) or 0)
    parser = build_parser()
    a = parser.parse_args(args_list)
    try:
        _load_plugins(a)
        if a.command == "list":
            return _cmd_list()
        if a.command == "run":
            return _cmd_run(a)
        if a.command == "report":
            return _cmd_report(a)
        if a.command == "plot":
            return _cmd_plot(a)
        if a.command == "export":
            return _cmd_export(a)
        if a.command == "reproduce":
            return _cmd_reproduce(a)
    except (ValueError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        note = _INTERRUPT_NOTE[0]
        print(f"\ninterrupted{': ' + note if note else ''}", file=sys.stderr)
        if argv is None:
            _exit_now_if_runs_remain(130)
        return 130
    parser.error(f"unknown command {a.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
