"""Experiment grids: problem specs, tasks (one task = one complete run) and per-run seeds.

A problem spec is a string:

- ``cec2022:F1-F12:10`` / ``cec2017:F1,F3,F5:30,50`` / ``cec2017:all:30`` (functions and dims
  may be lists and ranges; ``all`` = every function with data at that dimension),
- ``engineering:welded_beam`` / ``engineering:welded_beam,spring`` / ``engineering:all``,
- ``uav`` (the paper's 3-D path-planning scenario, started from feasible paths),
- ``classic:sphere:10`` / ``classic:sphere,rastrigin:2,10``.

A spec expands into canonical problem keys (``cec2022:F1:10``, ``engineering:welded_beam``,
``uav``, ``classic:sphere:10``), one per concrete problem; the key is what the store records.
What each suite's specs and keys mean is defined by its :class:`~miso_cpp.experiments.suites.Suite`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import zlib
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

import miso_cpp

from .suites import ENGINEERING_ORDER, MAX_DIM, ProblemInfo, expand_spec, get_suite, key_info
from .._arguments import OPTIONS_DICT_KEYS, POLISH_ONLY, check_run_option
from ..handlers import as_handler
from ..optimize import method_names, methods
from ..registry import RUN_DEFAULTS, find_name, iteration_limit, unknown_name

__all__ = [
    "PAPER_BUDGET",
    "ENGINEERING_ORDER",
    "ProblemInfo",
    "Task",
    "expand_problems",
    "make_grid",
    "make_problem",
    "problem_info",
    "run_seed",
    "validate_params",
    "validate_tasks",
]

#: The paper's protocol (section 4.1): N = 30, T = 500, 30 independent runs.
PAPER_BUDGET = {"pop_size": RUN_DEFAULTS["pop_size"], "max_iter": RUN_DEFAULTS["max_iter"], "max_evals": 0, "runs": 30}
#: The base seed of the experiment commands (``miso-cpp run``, ``reproduce``, ``uav``): run r of a
#: problem gets ``run_seed(BASE_SEED, key, r)``.
BASE_SEED = 2024

#: Largest run count a grid accepts (N, T and the budget are the run options' own: _arguments).
MAX_RUNS = 1_000_000
#: Largest base seed: the results store keeps it in a signed 64-bit INTEGER column.
MAX_BASE_SEED = 2**63 - 1


def expand_problems(specs: str | Iterable[str]) -> list[str]:
    """Canonical problem keys of one spec or a list of specs, in order, without duplicates.

    Parameters
    ----------
    specs : str or iterable of str
        Problem specs such as ``cec2022:F1-F12:10``, ``cec2017:all:30``, ``engineering:all``, ``uav``,
        ``classic:sphere:10``.

    Returns
    -------
    list of str
    """
    if isinstance(specs, str):
        specs = [specs]
    keys: list[str] = []
    for spec in specs:
        keys.extend(expand_spec(spec))
    return list(dict.fromkeys(keys))


def problem_info(key: str) -> ProblemInfo:
    """Parse a canonical problem key (no problem is built)."""
    return key_info(key)


def make_problem(key: str) -> tuple[Any, dict[str, Any]]:
    """Build the problem of a canonical key.

    Parameters
    ----------
    key : str
        A key :func:`expand_problems` returns, e.g. ``cec2022:F1:10``.

    Returns
    -------
    tuple
        The problem object and the extra :func:`miso_cpp.minimize` keywords its suite needs.
    """
    info = key_info(key)
    return get_suite(info.suite).build(info)


def _stable_id(text: str) -> int:
    """A process- and version-independent integer for a name (CRC-32; Python's hash() is salted)."""
    return zlib.crc32(text.encode("utf-8"))


def _check_base_seed(base_seed: Any) -> None:
    if (isinstance(base_seed, bool) or not isinstance(base_seed, (int, np.integer))
            or not 0 <= base_seed <= MAX_BASE_SEED):
        raise ValueError(f"base seed must be an integer in [0, {MAX_BASE_SEED}] (2**63 - 1), got {base_seed!r}")


def run_seed(base_seed: int, problem: str, run: int) -> int:
    """Seed of run ``run`` on ``problem``: SeedSequence(base_seed, spawn_key=(crc32(problem), run)).

    The algorithm is deliberately not part of the key: run r of every algorithm on a problem
    gets the same seed (common random numbers), so paired comparisons see the same luck in the
    shared parts (e.g. UAV's feasible start), and one run is redone alone from (base, problem, r).

    Parameters
    ----------
    base_seed : int
        The grid's base seed (>= 0).
    problem : str
        The problem key.
    run : int
        The run index (>= 0).

    Returns
    -------
    int
    """
    _check_base_seed(base_seed)
    if isinstance(run, bool) or not isinstance(run, (int, np.integer)) or run < 0:
        raise ValueError(f"run index must be a non-negative integer, got {run!r}")
    ss = np.random.SeedSequence(int(base_seed), spawn_key=(_stable_id(problem), int(run)))
    return int(ss.generate_state(1, dtype=np.uint64)[0])


def resolved_params(algorithm: str, params: dict[str, Any] | None) -> dict[str, Any]:
    """Every parameter of ``algorithm`` with its value in this run: the library's defaults, then ``params``.

    The store keys runs by these, so a run made under other defaults (an older version of the
    library) is not mistaken for a finished one. Unknown names are kept: the run reports them.
    """
    if params is not None and not isinstance(params, dict):
        raise ValueError(f"algorithm parameters must be a dict, got {params!r}")
    spec = _find_spec(algorithm)
    out = {q["name"]: q["default"] for q in (spec["params"] if spec else [])}
    out.update(params or {})
    return out


#: Run options ``minimize`` takes in ``options`` next to an algorithm's own parameters. The grid never
#: polishes, so the polish options are not among them.
_RUN_OPTIONS = tuple(n for n in OPTIONS_DICT_KEYS if n not in POLISH_ONLY)


def _find_spec(algorithm: Any) -> dict[str, Any] | None:
    table = methods()
    name = find_name(algorithm, [m["name"] for m in table])
    return next((m for m in table if m["name"] == name), None)


def _method_spec(algorithm: str) -> dict[str, Any]:
    spec = _find_spec(algorithm)
    if spec is None:
        raise unknown_name("algorithm", algorithm, method_names())
    return spec


def _finite(v: Any) -> float | None:
    """``v`` as a finite float, or None when it is not a number (bools are not), or not finite."""
    if not isinstance(v, (int, float, np.integer, np.floating)) or isinstance(v, (bool, np.bool_)):
        return None
    try:
        x = float(v)
    except OverflowError:  # an integer beyond the doubles
        return None
    return x if math.isfinite(x) else None


def validate_params(algorithm: str, params: dict[str, Any] | None) -> None:
    """Check every parameter of ``algorithm`` against its spec in ``miso_cpp.methods()``.

    Names must be the algorithm's own (or a run option of ``options``: penalty, penalty_power,
    feasibility_tol, checked as minimize checks them);
    a choice parameter takes one of its choice names, an integer parameter an integral number, a
    real parameter a finite number, each inside its [min, max]. Raises ValueError naming the
    algorithm, the parameter and what is allowed.
    """
    spec = _method_spec(algorithm)
    name = spec["name"]
    if params is None:
        return
    if not isinstance(params, dict):
        raise ValueError(f"parameters of {name} must be a JSON object of name: value, got {params!r}")
    specs = {q["name"]: q for q in spec["params"]}
    for key, value in params.items():
        where = f"parameter {key!r} of {name}"
        if key in _RUN_OPTIONS:
            check_run_option(key, value)
            continue
        q = specs.get(key)
        if q is None:
            known = sorted(specs) + sorted(_RUN_OPTIONS)
            raise ValueError(f"unknown {where}; its parameters are: {', '.join(known)}")
        choices = q.get("choices")
        if choices:
            if not isinstance(value, str) or value not in choices:
                raise ValueError(f"{where} must be one of {', '.join(map(repr, choices))}, got {value!r}")
            continue
        lo, hi = float(q["min"]), float(q["max"])
        x = _finite(value)
        if x is None:
            raise ValueError(f"{where} must be a finite number in [{lo:g}, {hi:g}], got {value!r}")
        if q.get("integer") and x != int(x):
            raise ValueError(f"{where} must be an integer in [{lo:g}, {hi:g}], got {value!r}")
        if not lo <= x <= hi:
            raise ValueError(f"{where} must be in [{lo:g}, {hi:g}], got {value!r}")


def validate_tasks(tasks: Sequence["Task"]) -> None:
    """Everything a grid's runs need, checked before the first run is spent.

    Checks each algorithm's parameters against its spec, builds every problem once, and runs each
    distinct algorithm configuration for one iteration on one of its problems, so that anything the
    library itself refuses (a population too small for a method, a parameter combination) is
    reported now and not after hours of runs. Raises ValueError naming the bad value.
    """
    problems: dict[str, Any] = {}
    for t in tasks:
        if t.problem not in problems:
            try:
                problems[t.problem] = make_problem(t.problem)
            except ValueError as exc:
                raise ValueError(f"problem {t.problem!r}: {exc}") from None
    probed: set[tuple[Any, ...]] = set()
    for t in tasks:
        # A small evaluation budget is probed as it is (a method may refuse one smaller than its
        # initialisation needs); otherwise one iteration.
        small = 0 < t.max_evals <= 10 * t.pop_size
        budget = {"max_iter": (1 if t.max_iter else None) if small else 1, "max_evals": t.max_evals if small else None}
        config = (t.algorithm, t.params, t.pop_size, t.constraint_handling, problem_info(t.problem).suite,
                  tuple(budget.values()))
        if config in probed:
            continue
        probed.add(config)
        validate_params(t.algorithm, json.loads(t.params))
        problem, extra = problems[t.problem]
        try:
            miso_cpp.minimize(problem, method=t.algorithm, pop_size=t.pop_size, seed=0, **budget,
                              options=json.loads(t.params), constraint_handling=t.constraint_handling, **extra)
        except (ValueError, TypeError, OverflowError) as exc:
            raise ValueError(f"{t.algorithm} with parameters {t.params} on {t.problem}: {exc}") from None


def canonical_params(params: dict[str, Any] | None) -> str:
    """Parameters as a canonical JSON string (sorted keys): part of a run's identity."""
    if params is None:
        return "{}"
    if not isinstance(params, dict):
        raise ValueError(f"algorithm parameters must be a dict, got {params!r}")
    return json.dumps(params, sort_keys=True, separators=(",", ":"))


@dataclasses.dataclass(frozen=True)
class Task:
    """One complete run: algorithm x problem x budget x run index (picklable: plain values only).

    Parameters
    ----------
    algorithm : str
        A registered method.
    problem : str
        A problem key.
    run : int
        The run index; the seed is :func:`run_seed` ``(base_seed, problem, run)``.
    base_seed : int
        The grid's base seed.
    pop_size, max_iter, max_evals
        N, T and the strict evaluation budget (0: none), as in :func:`miso_cpp.minimize`.
    params : str
        The algorithm's parameters as JSON.
    constraint_handling : str
        The handler and the parameters given, in the text form ``"epsilon:theta=0.5"``
        (:class:`miso_cpp.ConstraintHandler`); ``minimize`` takes it as it is.
    record_diagnostics : bool
        Store diversity, I_C and exploration per iteration.
    """

    algorithm: str
    problem: str
    run: int
    base_seed: int
    pop_size: int = RUN_DEFAULTS["pop_size"]
    max_iter: int = RUN_DEFAULTS["max_iter"]
    max_evals: int = 0
    params: str = "{}"
    constraint_handling: str = RUN_DEFAULTS["constraint_handling"]
    record_diagnostics: bool = False

    @property
    def seed(self) -> int:
        return run_seed(self.base_seed, self.problem, self.run)

    @property
    def budget(self) -> str:
        """A readable budget label: ``N=30,T=500`` or ``N=30,FE=20000``."""
        parts = [f"N={self.pop_size}"]
        if self.max_iter:
            parts.append(f"T={self.max_iter}")
        if self.max_evals:
            parts.append(f"FE={self.max_evals}")
        return ",".join(parts)

    @property
    def key(self) -> str:
        """The identity the store keeps unique (what makes a re-run skip a finished run)."""
        return json.dumps(
            [self.algorithm, self.params, self.problem, self.pop_size, self.max_iter, self.max_evals,
             self.constraint_handling, self.run, self.base_seed],
            separators=(",", ":"),
        )


def make_grid(
    algorithms: Sequence[str],
    problems: str | Sequence[str],
    *,
    runs: int = PAPER_BUDGET["runs"],
    run_indices: Sequence[int] | None = None,
    base_seed: int = 0,
    pop_size: int = PAPER_BUDGET["pop_size"],
    max_iter: int | None = None,
    max_evals: int | None = None,
    params: dict[str, dict[str, Any]] | None = None,
    constraint_handling: Any = RUN_DEFAULTS["constraint_handling"],
    record_diagnostics: bool = False,
) -> list[Task]:
    """Every (algorithm, problem, run) task of a grid, problems outermost.

    The budget follows :func:`miso_cpp.registry.iteration_limit`: ``max_evals`` alone is the
    budget (no iteration limit), neither gives the paper's T = 500, both end at whichever comes
    first.

    Parameters
    ----------
    algorithms : sequence of str
        Registered method names (case-insensitive).
    problems : str or sequence of str
        Problem specs (:func:`expand_problems`).
    runs : int
        Independent runs per algorithm and problem.
    run_indices : sequence of int, optional
        Only these runs (e.g. ``[7]`` to redo run 7 alone; it gets the same seed as inside the full
        grid).
    base_seed : int
        Run r of a problem gets :func:`run_seed` ``(base_seed, problem, r)``.
    pop_size, max_iter, max_evals
        N, T and the strict evaluation budget, as in :func:`miso_cpp.minimize`.
    params : dict, optional
        Maps an algorithm name to its parameters, e.g. ``{"MISO": {"branch_test": "q"}}``.
    constraint_handling : str, dict or ConstraintHandler
        As in :func:`miso_cpp.minimize`: a name or a name with parameters; the tasks (and the store's
        rows) hold its text form, ``"epsilon:theta=0.5"``.
    record_diagnostics : bool
        Store diversity, I_C and exploration per iteration (for the Figs. 5-6 plots).

    Returns
    -------
    list of Task
    """
    known = method_names()
    algs: list[str] = []
    for a in algorithms:
        match = find_name(str(a), known)
        if match is None:
            raise unknown_name("algorithm", a, known)
        if match not in algs:
            algs.append(match)
    if not algs:
        raise ValueError("no algorithms given")
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or not 1 <= runs <= MAX_RUNS:
        raise ValueError(f"runs must be an integer in [1, {MAX_RUNS}], got {runs!r}")
    check_run_option("pop_size", pop_size)
    for label, value in (("max_iter", max_iter), ("max_evals", max_evals)):
        if value is not None:
            check_run_option(label, value)
    max_evals = int(max_evals or 0)
    max_iter = iteration_limit(max_iter, max_evals)
    if not max_iter and not max_evals:
        raise ValueError("no budget: max_iter=0 (no iteration limit) needs max_evals")
    constraint_handling = as_handler(constraint_handling).text
    _check_base_seed(base_seed)
    if run_indices is None:
        indices = list(range(runs))
    else:
        indices = []
        for r in run_indices:
            if isinstance(r, bool) or not isinstance(r, (int, np.integer)):
                raise ValueError(f"run index must be an integer, got {r!r}")
            if not 0 <= r < runs:
                raise ValueError(f"run index {r} is outside the grid's {runs} runs (0..{runs - 1}); "
                                 f"give runs > {r} to redo run {r}")
            if int(r) not in indices:
                indices.append(int(r))
    params = params or {}
    for name in params:
        if find_name(name, algs) is None:
            raise ValueError(f"parameters given for {name!r}, which is not in the grid's algorithms {algs}")
    keys = expand_problems(problems)
    run_params = {
        a: canonical_params(resolved_params(a, next((v for k, v in params.items() if find_name(k, [a])), None)))
        for a in algs
    }
    tasks = []
    for key in keys:
        for a in algs:
            for r in indices:
                tasks.append(Task(a, key, r, int(base_seed), int(pop_size), max_iter, max_evals,
                                  run_params[a], constraint_handling, bool(record_diagnostics)))
    return tasks
