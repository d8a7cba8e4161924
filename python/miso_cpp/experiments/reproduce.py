"""``reproduce --quick`` and ``reproduce --full``: the paper's experiments as grids, then tables and figures.

The quick plan is a small real experiment (CEC2022 D = 10, every method of the paper, 5 runs of
the paper's N = 30, T = 500, plus the welded beam) that finishes in a few minutes on 2 cores.
The full plan is the paper's protocol (section 4.1): 30 runs of N = 30, T = 500 on CEC2017
D = 30/50/100, CEC2022 D = 10/20, the six engineering problems and UAV for the twelve algorithms
of Tables 4-23, and the ablation variants (SO, DSO, LSO, BSO, MISO) on CEC2017 D = 100 and
CEC2022 D = 20 (Fig. 13). Problems or algorithms this build lacks are left out and listed.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import miso_cpp

from .. import registry
from .grid import BASE_SEED, PAPER_BUDGET, Task, expand_problems, make_grid, problem_info

__all__ = ["ABLATION", "FIGURE_KINDS", "PAPER_ALGORITHMS", "QUICK_RUNS", "Plan", "full_plan", "quick_plan", "reproduce", "write_figures"]

#: The twelve algorithms of Tables 4-23, in the paper's column order.
PAPER_ALGORITHMS = registry.PAPER_ALGORITHMS
#: The ablation of section 4.6 (Fig. 13).
ABLATION = registry.ABLATION

_CLASSIC_SUITE = "classic:sphere,rastrigin,rosenbrock,ackley,griewank,schwefel,zakharov"

#: The runs per algorithm and problem of the quick plans (``reproduce --quick``, ``uav --quick``).
QUICK_RUNS = 5


@dataclasses.dataclass
class Plan:
    """A list of (algorithms, problem specs) blocks sharing one budget; what is missing is listed."""

    name: str
    blocks: list[tuple[list[str], list[str]]]
    runs: int
    pop_size: int = registry.RUN_DEFAULTS["pop_size"]
    max_iter: int = registry.RUN_DEFAULTS["max_iter"]
    max_evals: int = 0  # a strict evaluation budget (0: none; max_iter=0 then derives T from it)
    base_seed: int = BASE_SEED
    record_diagnostics: bool = True
    missing: list[str] = dataclasses.field(default_factory=list)
    report_algorithms: list[str] | None = None  # the tables' algorithms (None: all stored)
    #: The problem groups of the exploration and diversity figures (None: every group that has
    #: the diagnostics); the paper draws them for one dimension per suite (Figs. 5 and 6).
    diagnostic_groups: list[str] | None = None

    def tasks(self) -> list[Task]:
        out: list[Task] = []
        seen: set[str] = set()
        for algs, specs in self.blocks:
            for t in make_grid(algs, specs, runs=self.runs, base_seed=self.base_seed, pop_size=self.pop_size,
                               max_iter=self.max_iter, max_evals=self.max_evals,
                               record_diagnostics=self.record_diagnostics):
                if t.key not in seen:
                    seen.add(t.key)
                    out.append(t)
        return out


def _available() -> dict[str, Any]:
    """The algorithms of this build, and per suite whether it is available (the engineering
    suite: the names of its problems)."""
    from .suites import EngineeringSuite, available

    avail: dict[str, Any] = {"methods": list(miso_cpp.method_names())}
    avail.update(available())
    avail["engineering"] = EngineeringSuite.names() if avail.get("engineering") else []
    return avail


def quick_plan(runs: int = QUICK_RUNS, max_iter: int = registry.RUN_DEFAULTS["max_iter"], base_seed: int = BASE_SEED) -> Plan:
    """CEC2022 D = 10 (or the classic functions at D = 10 without CEC) and the welded beam, every method of
    the paper (the twelve of Tables 4-23 and the ablation variants; ``--sota`` compares the others)."""
    av = _available()
    methods = [a for a in dict.fromkeys(PAPER_ALGORITHMS + ABLATION) if a in av["methods"]]
    missing = [f"algorithm {a}" for a in dict.fromkeys(PAPER_ALGORITHMS + ABLATION) if a not in av["methods"]]
    specs = []
    if av["cec2022"]:
        specs.append("cec2022:F1-F12:10")
    else:
        specs.append(f"{_CLASSIC_SUITE}:10")
        missing.append("CEC2022 (classic functions at D = 10 used instead)")
    if "welded_beam" in av["engineering"]:
        specs.append("engineering:welded_beam")
    else:
        missing.append("engineering problems")
    return Plan("quick", [(methods, specs)], runs, max_iter=max_iter, base_seed=base_seed, missing=missing)


def full_plan(runs: int = PAPER_BUDGET["runs"], max_iter: int = registry.RUN_DEFAULTS["max_iter"],
              base_seed: int = BASE_SEED) -> Plan:
    """The whole paper (see the module docstring)."""
    av = _available()
    methods = av["methods"]
    main = [a for a in PAPER_ALGORITHMS if a in methods]
    ablation = [a for a in ABLATION if a in methods]
    missing = [f"algorithm {a}" for a in PAPER_ALGORITHMS + ABLATION if a not in methods]
    missing = list(dict.fromkeys(missing))
    blocks: list[tuple[list[str], list[str]]] = []
    main_specs, ablation_specs, diagnostic_specs = [], [], []
    if av["cec2017"]:
        main_specs += ["cec2017:all:30", "cec2017:all:50", "cec2017:all:100"]
        ablation_specs.append("cec2017:all:100")
        diagnostic_specs.append("cec2017:all:30")  # Figs. 5 and 6: CEC2017 at D = 30 ...
    else:
        missing.append("CEC2017")
    if av["cec2022"]:
        main_specs += ["cec2022:all:10", "cec2022:all:20"]
        ablation_specs.append("cec2022:all:20")
        diagnostic_specs.append("cec2022:all:20")  # ... and CEC2022 at D = 20
    else:
        missing.append("CEC2022")
    if av["uav"]:
        main_specs.append("uav")
    else:
        missing.append("UAV")
    if av["engineering"]:
        main_specs.append("engineering:all")
    else:
        missing.append("engineering problems")
    if not main_specs:
        main_specs = [f"{_CLASSIC_SUITE}:30"]
        ablation_specs = [f"{_CLASSIC_SUITE}:30"]
    blocks.append((main, main_specs))
    if ablation_specs and len(ablation) > 2:
        blocks.append((ablation, ablation_specs))
    groups = [problem_info(expand_problems(spec)[0]).group for spec in diagnostic_specs]
    return Plan("full", blocks, runs, max_iter=max_iter, base_seed=base_seed, missing=missing,
                report_algorithms=main, diagnostic_groups=groups or None)


#: The figure kinds :func:`write_figures` draws, in order (``miso-cpp plot --kind`` takes these names).
FIGURE_KINDS = ("convergence", "box", "friedman", "sankey", "radar", "exploration", "diversity", "ablation",
                "qualitative")


def write_figures(store: Any, df: Any, out_dir: str | Path, formats: Sequence[str] | None = None,
                  kinds: Sequence[str] | None = None, report_algorithms: Sequence[str] | None = None,
                  log: Callable[[str], None] | None = None, workers: int | None = None,
                  diagnostic_groups: Sequence[str] | None = None) -> list[Path]:
    """Every figure that applies to the runs in ``df``; returns the files written.

    ``diagnostic_groups`` limits the exploration and diversity figures to these problem groups
    (``"cec2017 D=30"``; default: every group; a plan's :attr:`Plan.diagnostic_groups`).

    ``log`` gets a line per figure kind as it is finished (its files and seconds), and one per figure
    kind that does not apply to these runs. The figures are independent, so ``workers`` processes draw
    them (default: one per core; 1: all in this process); each worker reads the store for itself,
    and the files are the same whatever the number. ``formats``: default :data:`plots.FORMATS` (PNG)."""
    import time

    from . import plots, stats
    from .suites import is_application

    log = log or (lambda s: None)
    formats = tuple(formats) if formats else plots.FORMATS
    kinds = list(kinds) if kinds else list(FIGURE_KINDS)
    unknown = [k for k in kinds if k not in FIGURE_KINDS]
    if unknown:
        raise ValueError(f"unknown figure kind {unknown[0]!r}; use {', '.join(FIGURE_KINDS)}")
    if workers is not None and workers < 1:
        raise ValueError(f"figure workers must be >= 1, got {workers}")
    out = Path(out_dir)
    main = df if not report_algorithms else df[df["algorithm"].isin(list(report_algorithms))]
    groups: dict[str, list[str]] = {}
    for k in main["problem"].unique():
        groups.setdefault(problem_info(k).group, []).append(k)
    suite_groups = {g: ks for g, ks in groups.items() if not is_application(problem_info(ks[0]))}
    apps = [k for g, ks in groups.items() if is_application(problem_info(ks[0])) for k in ks]
    diagnostic_suite_groups = {g: ks for g, ks in suite_groups.items()
                               if diagnostic_groups is None or g in set(diagnostic_groups)}

    def slug(s: str) -> str:
        return "".join(c if c.isalnum() else "_" for c in s).strip("_").lower()

    # Fig 8 and Fig 11 draw the same Friedman ranking: computed once, before the workers start, when
    # both are drawn; when one is, by its worker (the other figures do not wait for scipy.stats).
    sdf = main[main["problem"].isin([k for ks in suite_groups.values() for k in ks])]
    known: list[dict[str, Any]] = []

    def ranking() -> dict[str, Any]:
        if not known:
            known.append(stats.friedman(sdf))
        return known[0]

    # (kind, file name, the figure from a store); a kind with nothing to draw has no job.
    jobs: list[tuple[str, str, Callable[[Any], Any]]] = []
    for kind in kinds:
        if kind == "convergence":
            for g, ks in suite_groups.items():
                jobs.append((kind, f"convergence_{slug(g)}",
                             lambda st, ks=ks, g=g: plots.convergence(st, main, ks, title=f"Convergence on {g}")))
            if apps:
                jobs.append((kind, "convergence_applications",
                             lambda st: plots.convergence(st, main, apps, title="Convergence on applications")))
        elif kind == "box":
            for g, ks in suite_groups.items():
                jobs.append((kind, f"box_{slug(g)}", lambda st, ks=ks, g=g: plots.boxplots(main, ks,
                                                                                          title=f"Final results on {g}")))
            if apps:
                jobs.append((kind, "box_applications",
                             lambda st: plots.boxplots(main, apps, title="Final results on applications")))
        elif kind == "friedman":
            if len(sdf):
                jobs.append((kind, "friedman_bars", lambda st: plots.friedman_bars(sdf, ranking=ranking())))
        elif kind == "sankey":
            by_suite: dict[str, list[str]] = {}
            for g, ks in suite_groups.items():
                by_suite.setdefault(problem_info(ks[0]).suite, []).append(g)
            for suite, gs in by_suite.items():
                if len(gs) >= 2:
                    gs = sorted(gs, key=lambda g: problem_info(suite_groups[g][0]).dim)
                    jobs.append((kind, f"ranking_sankey_{slug(suite)}",
                                 lambda st, gs=gs, suite=suite: plots.ranking_sankey(
                                     main, gs, title=f"Friedman ranking on {suite} across dimensions",
                                     ranking=ranking())))
        elif kind == "radar":
            if len(apps) >= 3:
                jobs.append((kind, "radar_applications", lambda st: plots.radar(main, apps)))
        elif kind == "exploration":
            for g, ks in diagnostic_suite_groups.items():
                jobs.append((kind, f"exploration_{slug(g)}",
                             lambda st, ks=ks: plots.exploration(st, df, registry.REFERENCE, ks)))
        elif kind == "diversity":
            for g, ks in diagnostic_suite_groups.items():
                jobs.append((kind, f"diversity_{slug(g)}",
                             lambda st, ks=ks: plots.diversity(st, df, (registry.BASELINE, registry.REFERENCE), ks)))
        elif kind == "ablation":
            abl = [a for a in ABLATION if a in set(df["algorithm"])]
            if len(abl) >= 3:
                for g, ks in suite_groups.items():
                    ok = [k for k in ks if set(abl) <= set(df.loc[df["problem"] == k, "algorithm"])]
                    if ok:
                        jobs.append((kind, f"ablation_{slug(g)}",
                                     lambda st, ok=ok, g=g, abl=abl: plots.convergence(st, df, ok, abl,
                                                                                       title=f"Ablation on {g}")))
        elif kind == "qualitative":
            jobs.append((kind, "qualitative_2d", lambda st: qualitative_figure()))

    if sum(1 for j in jobs if j[0] in ("friedman", "sankey")) > 1:
        ranking()  # here, once, rather than in each worker that draws one of them
    start = time.perf_counter()
    left = {k: sum(1 for j in jobs if j[0] == k) for k in kinds}
    files: dict[str, list[Path]] = {k: [] for k in kinds}
    skipped: dict[str, list[str]] = {k: [] for k in kinds}
    number = {k: i for i, k in enumerate(kinds, 1)}

    def done(kind: str) -> None:
        head = f"figures {number[kind]}/{len(kinds)} {kind}: "
        if skipped[kind] and not files[kind]:
            log(head + "skipped: " + "; ".join(dict.fromkeys(skipped[kind])))
        elif not files[kind]:
            log(head + "none apply to these runs")
        else:
            log(head + f"{len(files[kind])} files ({time.perf_counter() - start:.1f} s since the first figure)")

    told = 0

    def tell() -> None:  # every finished kind, in the order of the kinds (the jobs finish in that order)
        nonlocal told
        while told < len(kinds) and not left[kinds[told]]:
            done(kinds[told])
            told += 1

    tell()
    for index, result in _draw(jobs, store, out, formats, workers):
        kind = jobs[index][0]
        if isinstance(result, str):
            skipped[kind].append(result)
        else:
            files[kind] += result
        left[kind] -= 1
        tell()
    return [p for k in kinds for p in files[k]]


#: The order in which the drawing pool starts the figure kinds: the costliest first (the 2-D runs and
#: landscapes of Fig. 4, then the grids of curves), the single small figures last.
_DRAW_ORDER = {kind: rank for rank, kind in enumerate(
    ("qualitative", "convergence", "ablation", "box", "exploration", "diversity", "friedman", "sankey", "radar"))}

#: The figure jobs of the running :func:`write_figures`, for the forked workers that draw them.
_JOBS: list[tuple[str, str, Callable[[Any], Any]]] = []
_WORKER_STORE: list[Any] = []


def _draw_one(index: int, store: Any, out: Path, formats: Sequence[str]) -> list[Path] | str:
    """Draw and save job ``index``; a ValueError (the figure does not apply) is returned as its message."""
    from . import plots

    _, name, make = _JOBS[index]
    try:
        fig = make(store)
    except ValueError as exc:
        return str(exc)
    return plots.save(fig, out, name, formats)


def _worker_draw(args: tuple[int, str, Path, Sequence[str]]) -> tuple[int, list[Path] | str]:
    index, path, out, formats = args
    if not _WORKER_STORE:
        from .store import ResultStore

        _WORKER_STORE.append(ResultStore(path, readonly=True))
    return index, _draw_one(index, _WORKER_STORE[0], out, formats)


def _draw(jobs: list[tuple[str, str, Callable[[Any], Any]]], store: Any, out: Path, formats: Sequence[str],
          workers: int | None) -> Any:
    """Yield (job index, files or skip message) as the jobs finish, in job order."""
    import multiprocessing
    import os

    from ..workers import init_worker, worker_count
    from . import plots

    n = worker_count(workers, len(jobs))
    path = getattr(store, "path", None)
    # Workers are forked so that they inherit the runs and the jobs (a spawned one would have to be sent
    # them, and import everything again); where fork is not available they are drawn here.
    if n <= 1 or path is None or "fork" not in multiprocessing.get_all_start_methods():
        _JOBS[:] = jobs
        try:
            for i in range(len(jobs)):
                yield i, _draw_one(i, store, out, formats)
        finally:
            _JOBS.clear()
        return
    _JOBS[:] = jobs
    plots._plt()  # matplotlib imported once, here, and inherited by every worker
    ctx = multiprocessing.get_context("fork")
    pool = ctx.Pool(n, initializer=init_worker, initargs=(os.getpid(),))
    try:
        # The longest jobs first, so that the pool does not end on one of them alone; the results
        # are still yielded in job order.
        order = sorted(range(len(jobs)), key=lambda i: (_DRAW_ORDER.get(jobs[i][0], len(_DRAW_ORDER)), i))
        tasks = [(i, str(path), out, tuple(formats)) for i in order]
        done: dict[int, Any] = {}
        following = 0
        for index, result in pool.imap_unordered(_worker_draw, tasks):
            done[index] = result
            while following in done:
                yield following, done.pop(following)
                following += 1
        pool.close()
    except BaseException:
        pool.terminate()  # Ctrl-C or an error: the workers stop at once
        raise
    finally:
        pool.join()
        _JOBS.clear()


def qualitative_figure(algorithm: str = registry.REFERENCE, max_iter: int = 200, seed: int = 0) -> Any:
    """Fig 4 on 2-D versions of unimodal and multimodal functions of CEC2022."""
    from . import plots

    probs, labels = [], []
    for f in (1, 4, 9, 11):
        probs.append(miso_cpp.cec2022(f, 2))
        labels.append(f"CEC2022 F{f} (D=2)")
    return plots.qualitative(probs, algorithm, max_iter=max_iter, seed=seed, labels=labels)


def reproduce(plan: Plan, out_dir: str | Path, *, executor: str = "auto", workers: int | None = None,
              scheduler: str | None = None, progress: bool = True, figures: bool = True,
              formats: Sequence[str] | None = None, reference: str = registry.REFERENCE,
              paper_dir: str | Path | None = None, paper_comparison: bool = True,
              stream: Any = None) -> dict[str, Any]:
    """Run a plan into ``out_dir/runs.sqlite`` (resuming), print its tables, write tables and figures.

    With ``paper_comparison`` the paper's own numbers are set next to ours (for plans under its protocol)."""
    from . import tables
    from .runner import run_grid
    from .store import ResultStore

    stream = stream or sys.stdout
    paper = tables.paper_tables_dir(paper_dir)
    out = Path(out_dir)
    # Every output place is made (and so known to be writable) before the first run is spent.
    for d in [out, out / "tables"] + ([out / "figures"] if figures else []):
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"output directory {d} cannot be created: {exc.strerror or exc}") from None
    for m in plan.missing:
        print(f"not in this build, left out: {m}", file=stream)
    tasks = plan.tasks()
    budget = tasks[0].budget if tasks else f"N={plan.pop_size}"
    print(f"{plan.name}: {len(tasks)} runs ({budget}, {plan.runs} runs per algorithm and problem, base seed "
          f"{plan.base_seed}) -> {out / 'runs.sqlite'}", file=stream, flush=True)
    with ResultStore(out / "runs.sqlite") as store:
        summary = run_grid(tasks, store, executor=executor, workers=workers, scheduler=scheduler, progress=progress,
                           validate=True)
        print(f"runs: {summary['ran']} ran, {summary['skipped']} already stored", file=stream)
        df = store.runs()
        keys = {t.key for t in tasks}
        main = df if not plan.report_algorithms else df[df["algorithm"].isin(plan.report_algorithms)]
        ref = reference if reference in set(main["algorithm"]) else None
        built = tables.build_report(main, ref)
        tdir = out / "tables"
        for t in built:
            t.write(tdir)
            print(t.to_markdown(tables.TERMINAL_WIDTH), file=stream)
        for t in tables.paper_comparison(main, paper) if paper_comparison else []:
            t.write(tdir)
            print(t.to_markdown(tables.TERMINAL_WIDTH), file=stream)
        files: list[Path] = []
        if figures:
            files = write_figures(store, df, out / "figures", formats, report_algorithms=plan.report_algorithms,
                                  log=lambda s: print(s, file=stream, flush=True), workers=workers,
                                  diagnostic_groups=plan.diagnostic_groups)
            print(f"figures: {len(files)} files in {out / 'figures'}", file=stream)
        return {"summary": summary, "tables": built, "figures": files, "expected": len(keys)}
