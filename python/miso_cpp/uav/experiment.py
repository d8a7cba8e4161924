"""The paper's Table 17 protocol on the UAV problem: every algorithm, N = 30, T = 500, 30 runs.

The experiment is a preset of the common pipeline (``experiments``: grid, runner, store, stats):
its runs are the tasks of ``make_grid(methods, uav_key(...))``, so run r gets the seed
``experiments.grid.run_seed(seed, key, r)`` whichever command makes it, and ``miso-cpp uav`` (a
preset of ``miso-cpp run``) and ``miso-cpp run --problems uav`` store the same runs under the same
keys.  :func:`collect` reads a grid's runs back from the store (costs, points, curves, the start's
evaluations and feasibility as stored) and :meth:`Table17.table` is the report's application table
(``experiments.tables.application_table``).  Every algorithm gets
the same seed (and, with the feasible start, the same initial population) in run r, so the
comparison is paired.  Statistics (docs/uav.md), computed by ``experiments.stats``:

- Best / Median / Worst / Ave / Std of the final best costs over the runs (Std with ddof = 1, as
  MATLAB's ``std``).
- Friedman rank (``stats.friedman_runs``): in each run the algorithms' final costs are ranked with
  ``scipy.stats.rankdata`` (ties share the average rank); the mean over the runs is the Friedman
  mean rank, and the "Friedman ranking" column is the order of those means (1 = best).
- Feasible: the store's ``feasible`` column (the problem's own verdict on the returned path, the
  one every table uses).
- Wilcoxon: the rank-sum test of the reproduction tables (``experiments.stats.ranksum_test``:
  ``scipy.stats.mannwhitneyu``, two-sided, asymptotic with continuity correction, which reproduces the
  paper's printed p-values) of each algorithm's final costs against the reference algorithm's (MISO);
  "+" when p < alpha and the reference is better, "-" when p < alpha and it is worse, "=" otherwise.
"""

from __future__ import annotations

import csv
import json
import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

import miso_cpp

from ..experiments import stats, tables
from ..experiments.grid import BASE_SEED, MAX_RUNS, PAPER_BUDGET, Task, make_grid, run_seed
from ..experiments.runner import run_grid
from ..experiments.store import ResultStore
from .._arguments import check_run_option
from .. import registry
from .model import PathProblem
from .scenario import PRESETS, Scenario
from .suite import scenario_of, uav_key

__all__ = ["PAPER_ORDER", "MethodResult", "Table17", "collect", "run_table17", "available_methods", "summarize"]

#: Table 17's row order; methods not listed follow in the order ``miso_cpp.methods()`` gives.
PAPER_ORDER = registry.PAPER_ORDER
INIT_MODES = ("feasible", "random")


def available_methods() -> List[str]:
    """Methods ``miso_cpp.minimize`` offers, in Table 17's order (the paper's, then the registry's)."""
    names = [str(n) for n in miso_cpp.method_names()]
    ordered = [n for n in PAPER_ORDER if n in names]
    return ordered + [n for n in names if n not in ordered]


@dataclass
class MethodResult:
    """One algorithm's runs."""

    method: str
    best: np.ndarray  # (runs,) final best cost
    x: np.ndarray  # (runs, dim) final best decision vector
    curves: np.ndarray  # (runs, iters) best cost so far after each iteration
    nfev: np.ndarray  # (runs,) evaluations made by the optimizer
    init_nfev: np.ndarray  # (runs,) candidate paths tested by the feasible-start sampler (NaN: not recorded)
    seconds: np.ndarray  # (runs,) wall time of each run
    feasible: np.ndarray  # (runs,) final path feasible, as stored (matters under the graded penalty)

    @property
    def best_run(self) -> int:
        return int(np.argmin(self.best))


@dataclass
class Table17:
    scenario: Scenario
    config: Dict[str, Any]
    seeds: List[int]
    results: Dict[str, MethodResult] = field(default_factory=dict)
    reference: Optional[str] = registry.REFERENCE
    alpha: float = 0.05
    frame: Any = None  # the grid's rows of the results store (ResultStore.runs)

    @property
    def methods(self) -> List[str]:
        return list(self.results)

    def rows(self) -> List[Dict[str, Any]]:
        return summarize(self.results, reference=self.reference, alpha=self.alpha)

    def table(self) -> tables.Table:
        """Table 17 as the report prints it: ``experiments.tables.application_table`` of the stored runs."""
        return tables.application_table(self.frame, self.config["problem"], self.reference)

    # -- files --------------------------------------------------------------------------------
    def write(self, out: str | Path) -> Dict[str, Path]:
        """Write table17.csv (every column of :meth:`rows`), the report's table files (``problem_uav.md``,
        ``.csv``, ``.tex``, as ``miso-cpp report --out`` writes them), runs.csv, convergence.csv and
        config.json into ``out``."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        files = {"table": out / "table17.csv", "runs": out / "runs.csv", "convergence": out / "convergence.csv", "config": out / "config.json"}
        rows = self.rows()
        with files["table"].open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
        dim = next(iter(self.results.values())).x.shape[1]
        with files["runs"].open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(runs_csv_header(dim))
            for m, res in self.results.items():
                for r in range(len(res.best)):
                    w.writerow(runs_csv_row(m, r, self.seeds[r], res.best[r], res.nfev[r], res.init_nfev[r],
                                            res.seconds[r], res.x[r]))
        with files["convergence"].open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["iteration"] + [f"{m}_median" for m in self.results] + [f"{m}_mean" for m in self.results])
            curves = [res.curves for res in self.results.values()]
            for it in range(curves[0].shape[1]):
                w.writerow([it + 1] + [repr(float(np.median(c[:, it]))) for c in curves] + [repr(float(np.mean(c[:, it]))) for c in curves])
        config = dict(self.config, seeds=self.seeds, scenario=self.scenario.to_dict())
        files["config"].write_text(json.dumps(config, indent=1) + "\n")
        for path in self.table().write(out):
            files[f"report_{path.suffix[1:]}"] = path
        return files


def runs_csv_header(dim: int) -> List[str]:
    """Columns of runs.csv (one row per run)."""
    return ["algorithm", "run", "seed", "best", "nfev", "init_nfev", "seconds"] + [f"x{j}" for j in range(dim)]


def runs_csv_row(method: str, run: int, seed: int, best: float, nfev: int, init_nfev: int, seconds: float,
                 x: Sequence[float]) -> List[Any]:
    """One row of runs.csv (exact values: repr of the doubles; an empty init_nfev: not recorded)."""
    start = "" if init_nfev is None or math.isnan(float(init_nfev)) else int(init_nfev)
    return [method, run, seed, repr(float(best)), int(nfev), start, f"{seconds:.4f}"] + [repr(float(v)) for v in x]


def summarize(results: Dict[str, MethodResult], reference: Optional[str] = registry.REFERENCE, alpha: float = 0.05) -> List[Dict[str, Any]]:
    """Table 17's columns for each algorithm (see the module docstring for the definitions)."""
    import pandas as pd

    names = list(results)
    df = pd.DataFrame([{"problem": "uav", "algorithm": m, "run": r, "fun": float(v)}
                       for m in names for r, v in enumerate(results[m].best)])
    summ = stats.summary(df).set_index("algorithm")
    ranks = stats.friedman_runs(df, "uav").set_index("algorithm")
    ref = results[reference].best if reference in results else None
    rows = []
    for m in names:
        b = results[m].best
        p, sign = None, "n/a"
        if ref is not None and m == reference:
            sign = "—"
        elif ref is not None:
            p, sign = stats.ranksum_test(ref, b, alpha)
        rows.append(
            {
                "algorithm": m,
                "best": float(summ.loc[m, "best"]),
                "median": float(summ.loc[m, "median"]),
                "worst": float(summ.loc[m, "worst"]),
                "ave": float(summ.loc[m, "ave"]),
                "std": float(summ.loc[m, "std"]) if len(b) > 1 else 0.0,
                "friedman_mean_rank": float(ranks.loc[m, "mean_rank"]),
                "friedman_rank": int(ranks.loc[m, "overall_rank"]),
                "wilcoxon_p": p,
                "wilcoxon": sign,
                "feasible_runs": int(np.sum(results[m].feasible)),
                "mean_nfev": float(np.mean(results[m].nfev + results[m].init_nfev)),
            }
        )
    return rows


def run_seeds(seed: int, runs: int, key: str = "uav") -> List[int]:
    """Per-run seeds of the UAV problem ``key``: ``experiments.grid.run_seed(seed, key, r)``, the
    seeds every grid gives it."""
    return [run_seed(seed, key, r) for r in range(runs)]


def _scenario_name(scenario: Optional[Scenario | str]) -> tuple[str, Optional[str]]:
    """A scenario as the key names it: (preset name or file, infeasibility override or None)."""
    if scenario is None:
        return "paper", None
    if isinstance(scenario, str):
        return scenario, None
    for name, sc in PRESETS.items():
        if scenario == sc:
            return name, None
        for mode in ("death", "graded"):
            if scenario == sc.replace(infeasible=mode):
                return name, mode
    raise ValueError("a scenario other than a preset must be given as its .toml/.json file, so that every "
                     "run (in any worker) rebuilds it from the problem key")


def run_table17(
    methods: Optional[Sequence[str]] = None,
    *,
    runs: int = PAPER_BUDGET["runs"],
    iters: int = PAPER_BUDGET["max_iter"],
    pop: int = PAPER_BUDGET["pop_size"],
    seed: int = BASE_SEED,
    init: str = "feasible",
    scenario: Optional[Scenario | str] = None,
    infeasible: Optional[str] = None,
    reference: Optional[str] = registry.REFERENCE,
    progress: Optional[Callable[[str], None]] = None,
    on_run: Optional[Callable[[List[Any]], None]] = None,
    store: Optional[ResultStore | str | Path] = None,
    executor: Any = "auto",
    workers: Optional[int] = None,
) -> Table17:
    """Run the protocol through the common pipeline and return the results (no files; see `Table17.write`).

    ``init="feasible"`` starts every run from ``pop`` feasible paths found by the problem's
    rejection sampler (the reference template's start; the paths it tested are stored with the run
    as ``init_nfev``); ``init="random"`` lets the optimizer draw its usual uniform start.
    ``scenario`` is a preset name, a scenario file, or a preset's Scenario (``infeasible`` overrides
    its infeasibility handling). The runs go to ``store`` (a temporary one when None; a finished
    run already there is not run again) through ``run_grid`` with ``executor``/``workers``.
    ``on_run(row)`` gets each run finished now as a :func:`runs_csv_row`.
    """
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or not 1 <= runs <= MAX_RUNS:
        raise ValueError(f"runs must be an integer in [1, {MAX_RUNS}], got {runs!r}")
    check_run_option("max_iter", iters, label="iters")
    check_run_option("pop_size", pop, label="pop")
    if iters == 0:
        raise ValueError("iters must be >= 1: the UAV protocol has no evaluation budget to end a run")
    if init not in INIT_MODES:
        raise ValueError(f"init must be one of {INIT_MODES}, got {init!r}")
    name, mode = _scenario_name(scenario)
    key = uav_key(name, init, infeasible if infeasible is not None else mode)
    known = available_methods()
    # By default the built-in methods; plugins (miso_cpp.register_method) when named.
    methods = list(methods) if methods else [n for n in known if n in registry.BUILTIN_METHODS]
    if not methods:
        raise ValueError("no methods given")
    for i, x in enumerate(methods):  # case-insensitive, as every method lookup
        found = registry.find_name(x, known)
        if found is None:
            raise registry.unknown_name("method", x, known)
        methods[i] = found
    if reference is not None:
        found = registry.find_name(reference, known)
        if found is None:
            raise registry.unknown_name("reference method", reference, known)
        reference = found
    tasks = make_grid(methods, key, runs=runs, base_seed=seed, pop_size=pop, max_iter=iters)
    tmp = tempfile.TemporaryDirectory(prefix="miso-uav-") if store is None else None
    db = ResultStore(Path(tmp.name) / "runs.sqlite") if tmp is not None else (
        store if isinstance(store, ResultStore) else ResultStore(store))
    try:
        run_grid(tasks, db, executor=executor, workers=workers, progress=False,
                 on_result=(lambda rec: on_run(record_row(rec))) if on_run is not None else None, validate=True)
        return collect(db, tasks, reference=reference, progress=progress)
    finally:
        if store is None or not isinstance(store, ResultStore):
            db.close()
        if tmp is not None:
            tmp.cleanup()


def record_row(rec: Dict[str, Any]) -> List[Any]:
    """A run's record (``experiments.runner.run_task``) as a row of runs.csv."""
    return runs_csv_row(rec["algorithm"], rec["run"], rec["seed"], rec["fun"], rec["nfev"], rec["init_nfev"],
                        rec["wall_time"], rec["x"])


def collect(db: ResultStore, tasks: Sequence[Task], reference: Optional[str] = registry.REFERENCE,
            progress: Optional[Callable[[str], None]] = None) -> Table17:
    """Table 17 of a UAV grid (``tasks``: one problem, one budget, runs 0..R-1) from its stored runs.

    Every task must be in ``db``. Each returned point is costed again and must be what the store says.
    """
    problems = sorted({t.problem for t in tasks})
    if len(problems) != 1:
        raise ValueError(f"a UAV table is one problem's, got {', '.join(problems) or 'no tasks'}")
    key = problems[0]
    sc, init = scenario_of(key)
    methods = tables._order(t.algorithm for t in tasks)  # the report's order: the paper's, then the registry's
    runs = max(t.run for t in tasks) + 1
    first = tasks[0]
    df = db.runs("problem = ?", (key,))
    # The store may hold other runs of the problem (other budgets, parameters): keep this grid's.
    ident = ["algorithm", "params", "pop_size", "max_iter", "max_evals", "constraint_handling", "base_seed", "run"]
    mine = {(t.algorithm, t.params, t.pop_size, t.max_iter, t.max_evals, t.constraint_handling, t.base_seed, t.run)
            for t in tasks}
    df = df[np.array([tuple(r) in mine for r in df[ident].itertuples(index=False)], dtype=bool)].reset_index(drop=True)
    curves = db.curves(df["id"].tolist())
    seeds = run_seeds(first.base_seed, runs, key)
    table = Table17(
        scenario=sc,
        config=dict(methods=methods, runs=runs, iters=first.max_iter, pop=first.pop_size, seed=first.base_seed,
                    init=init, reference=reference, problem=key),
        seeds=seeds,
        reference=reference,
        frame=df,
    )
    dim = 2 * sc.n_nodes
    problem = PathProblem(sc)
    for method in methods:
        sub = df[df["algorithm"] == method].sort_values("run")
        if len(sub) != runs:
            raise RuntimeError(f"{method}: {len(sub)} of {runs} runs are in the store")
        best = sub["fun"].to_numpy(dtype=float)
        xs = np.array([np.asarray(x, dtype=float) for x in sub["x"]]).reshape(runs, dim)
        curves_m = np.array([_curve(curves[i][1] if i in curves else None, first.max_iter, best[k])
                             for k, i in enumerate(sub["id"])])
        for r in range(runs):
            # A result must be what the problem says it is: re-cost the returned point.
            cost = problem.terms(xs[r])["cost"]
            if not np.isclose(cost, best[r], rtol=1e-9, atol=0):
                raise RuntimeError(f"{method} run {r}: reported {best[r]!r} but x costs {cost!r}")
        table.results[method] = MethodResult(method, best, xs, curves_m, sub["nfev"].to_numpy(dtype=np.int64),
                                             sub["init_nfev"].to_numpy(dtype=float),
                                             sub["wall_time"].to_numpy(dtype=float),
                                             sub["feasible"].to_numpy(dtype=bool))
        if progress is not None:
            progress(f"{method}: best {best.min():.6f}  median {np.median(best):.6f}  "
                     f"({table.results[method].seconds.sum():.1f} s)")
    return table


def _curve(values: Any, iters: int, final: float) -> np.ndarray:
    """Best cost so far after each iteration, padded to ``iters`` with the last value."""
    if values is None:
        return np.full(iters, final)
    c = np.minimum.accumulate(np.asarray(values, dtype=float).ravel())
    if c.size >= iters:
        return c[-iters:] if c.size > iters else c
    return np.concatenate([c, np.full(iters - c.size, c[-1] if c.size else final)])
