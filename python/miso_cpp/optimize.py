"""``minimize``: scipy.optimize-style entry point to every registered method."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, adapters, parallel, plugins
from ._scipy_optimize import OptimizeResult as make_result
from ._arguments import (bounds_arrays, check_flag, check_real, check_run_args, is_bool, optimize_result,
                         run_options, split_equality_tol)
from .constraints import constraint_set
from .handlers import ConstraintHandler, constraint_handling_names
from .registry import DEFAULT_METHOD, RUN_DEFAULTS, PrintedTable, default_text, side_by_side

if TYPE_CHECKING:
    from scipy.optimize import Bounds, OptimizeResult

__all__ = ["constraint_handling_names", "methods", "minimize", "method_names"]

class MethodTable(PrintedTable):
    """The list of method dicts :func:`methods` returns, printed as an aligned table.

    It is a plain ``list`` of ``dict`` for code (iterate, index, filter, compare); ``str`` and ``repr``
    give one row per method (name, summary, parameters with their defaults) that fits :attr:`WIDTH`
    columns, so ``print(miso_cpp.methods())`` or ``miso_cpp.methods()`` at a prompt is readable.
    """

    def _lines(self, width: int) -> list[str]:
        import textwrap

        rows = [(m["name"], m["summary"],
                 ", ".join(f"{p['name']}={default_text(p['default'])}" for p in m["params"]) or "(none)")
                for m in self]
        header = ("method", "summary", "parameters (= default)")
        name_w = max(len(r[0]) for r in rows + [header])
        rest = width - name_w - 4
        summary_w = max(20, (rest * 2) // 5)
        params_w = rest - summary_w
        lines = [f"{header[0]:<{name_w}}  {header[1]:<{summary_w}}  {header[2]}",
                 f"{'-' * name_w}  {'-' * summary_w}  {'-' * params_w}"]
        for name, summary, params in rows:
            lines += side_by_side(([name], name_w), (textwrap.wrap(summary, summary_w) or [""], summary_w),
                                  (textwrap.wrap(params, params_w, break_on_hyphens=False) or [""], params_w))
        lines.append(f"{len(self)} methods; each entry is a dict (name, summary, params: name, default, doc, "
                     "min, max, integer, choices)")
        return lines


def methods() -> MethodTable:
    """The registered methods, in registry order (the first is the default of :func:`minimize`).

    Returns
    -------
    MethodTable
        A list with one dict per method: ``name``, ``summary`` (one line), ``randomized``, ``tags`` (the
        experiment lists it is in), ``paper_column`` and ``params``, a list of dicts (``name``,
        ``default``, ``doc``, ``min``, ``max``, ``integer``, and ``choices`` for a choice parameter).
        Printed, it is an aligned table of names, summaries and parameters with their defaults.
        The built-in methods come first, then those registered with :func:`miso_cpp.register_method`
        (tag ``"plugin"``), including the installed packages' (entry point group ``miso_cpp.methods``).
    """
    plugins.load_entry_points()
    return MethodTable(_core.methods())


def method_names() -> list[str]:
    """Names accepted by ``minimize(method=...)`` and ``miso::opt`` (case-insensitive)."""
    return [m["name"] for m in methods()]


def _is_problem_object(fun: Any) -> bool:
    return isinstance(fun, _core.Problem) or (
        hasattr(fun, "evaluate_batch") and hasattr(fun, "lower") and hasattr(fun, "upper")
    )


def _as_core_problem(fun: Any, bounds: Any, vectorized: bool, batched: bool = False, constraints: Any = None,
                     equality_tol: float | None = None) -> tuple[Any, Any]:
    """The C++ Problem to run, and the Python problem object (if any) for its extras.

    ``batched``: ``fun`` maps an (N, D) array to (N,) values (the ``workers`` path). ``constraints``:
    scipy's forms (:mod:`miso_cpp.constraints`), for a Python objective."""

    def callable_problem(f: Any, lo: np.ndarray, hi: np.ndarray, mode: str, name: str) -> Any:
        cs = constraint_set(constraints, lo, hi, vectorized=vectorized and not batched, equality_tol=equality_tol)
        if cs is None or cs.n == 0:
            return _core.callable_problem(f, lo, hi, mode, name)
        if cs.vectorized:
            return _core.callable_problem(f, lo, hi, mode, name, cs.batch, cs.n, "batch")
        return _core.callable_problem(f, lo, hi, mode, name, cs.point, cs.n, "point")

    foreign = adapters.adapt(fun)
    if foreign is not None:
        lo, hi = adapters.bounds_for(foreign, bounds, bounds_arrays)
        return callable_problem(foreign.fun, lo, hi, foreign.mode, foreign.name), fun
    if constraints is not None and (isinstance(fun, _core.Problem) or isinstance(getattr(fun, "core_problem", None),
                                                                                _core.Problem)):
        raise ValueError(f"constraints= applies to a Python objective; {getattr(fun, 'name', fun)!r} is a C++ problem "
                         "with its own constraints (wrap its objective and constraints as Python callables to add "
                         "others)")
    if isinstance(fun, _core.Problem):
        if bounds is not None:
            lo, hi = bounds_arrays(bounds)
            if lo.size != fun.dim:
                raise ValueError(f"bounds have {lo.size} entries but the problem has dimension {fun.dim}")
            if not (np.array_equal(lo, fun.lower) and np.array_equal(hi, fun.upper)):
                raise ValueError("bounds differ from the problem's own; C++ problems use their own bounds")
        return fun, fun
    inner = getattr(fun, "core_problem", None)
    if isinstance(inner, _core.Problem) and bounds is None:
        return inner, fun
    if _is_problem_object(fun):
        lo, hi = bounds_arrays(bounds) if bounds is not None else bounds_arrays(
            np.column_stack([np.asarray(fun.lower, float), np.asarray(fun.upper, float)])
        )
        name = str(getattr(fun, "name", type(fun).__name__))
        return callable_problem(adapters.checked_batch(fun.evaluate_batch), lo, hi, "batch", name), fun
    if not callable(fun):
        raise ValueError(f"fun must be callable or a problem object with lower, upper and evaluate_batch, got {fun!r}")
    if bounds is None:
        raise ValueError("bounds are required when fun is a plain callable")
    lo, hi = bounds_arrays(bounds)
    name = str(getattr(fun, "__name__", "function"))
    if batched:
        return callable_problem(fun, lo, hi, "batch", name), None
    if vectorized:
        return callable_problem(adapters.checked_vectorized(fun), lo, hi, "batch", name), None
    return callable_problem(fun, lo, hi, "point", name), None


def minimize(
    fun: Callable[..., Any] | Any,
    bounds: Sequence[tuple[float, float]] | Bounds | None = None,
    method: str = DEFAULT_METHOD,
    *,
    pop_size: int = RUN_DEFAULTS["pop_size"],
    max_iter: int | None = None,
    max_evals: int | None = None,
    seed: int | np.random.Generator | None = None,
    vectorized: bool = False,
    callback: Callable[[OptimizeResult], Any] | None = None,
    polish: bool = False,
    options: dict[str, Any] | None = None,
    init: Any = None,
    stopval: float | None = None,
    max_time: float | None = None,
    constraint_handling: str | dict[str, Any] | ConstraintHandler = RUN_DEFAULTS["constraint_handling"],
    record_diagnostics: bool = False,
    record_positions: bool = False,
    workers: int | Callable[..., Any] = 1,
    constraints: Any = None,
    disp: bool | float = False,
    x0: Any = None,
    sigma0: float | None = None,
) -> OptimizeResult:
    """Minimise ``fun`` over a box with a population method (default: MISO).

    Parameters
    ----------
    fun
        ``fun(x) -> float`` for a (D,) array; with ``vectorized=True``, ``fun(X) -> (S,)`` for a **(D, S)**
        array, one *column* per point, as in scipy (a return of shape (S, 1) or (1, S) is accepted too).
        The values must be real numbers (float, int, numpy real scalars or arrays): ``None``, ``bool``,
        ``str``, complex numbers and other objects are refused with a ValueError naming the returned type;
        NaN ranks last. Or a problem object: CEC, engineering, UAV, or anything with ``lower``, ``upper``
        and ``evaluate_batch(X)``, which gets an **(N, D)** array, one *row* per point (the two conventions
        differ on purpose: scipy's for callables, the problem libraries' for objects; a return of the wrong
        shape is an error that names the shapes it saw). Problem objects of other libraries are accepted as
        they are, without an adapter (their bounds are used when ``bounds`` is omitted, and each evaluation
        is one call of theirs, so their own counters see the budget exactly): COCO's ``cocoex.Problem``
        (``lower_bounds``, ``upper_bounds``, callable on one point), IOHexperimenter's ``ioh`` problems
        (``bounds.lb``, ``bounds.ub``), pygmo-style objects (``get_bounds()``, ``fitness(x) -> [f]``), and
        any callable with ``lower``/``upper`` or ``lb``/``ub``.
    bounds
        Finite; the forms scipy accepts: a sequence of ``(low, high)`` pairs, one per variable, or
        :class:`scipy.optimize.Bounds` ``(lower_array, upper_array)`` (scalars broadcast). A plain
        2-sequence of arrays ``(lower, upper)`` is read as pairs, as scipy reads it: for D = 2,
        ``([0, 0], [1, 1])`` means x0 in [0, 0] and x1 in [1, 1]; a warning is given when the bounds fix
        every variable. Omitted for problem objects (their own bounds).
    method
        A name from :func:`methods` (case-insensitive).
    pop_size, max_iter
        N and T of the paper's protocol (30, 500). ``max_iter`` not given means T = 500 without
        ``max_evals`` and no iteration limit with it (the budget alone ends the run, as in scipy and
        NLopt); ``max_iter=0`` is no iteration limit (``max_evals`` is then required).
    max_evals
        Strict evaluation budget: the run stops mid-iteration when it is spent. Given alone (or with
        ``max_iter=0``) the run spends exactly ``max_evals`` (unless stopval, max_time or the callback
        stops it), for every method; methods with a schedule (MISO's, L-SHADE's population reduction)
        derive its horizon from the budget. With ``max_iter`` too, whichever ends first. It must cover
        the initial population (``pop_size`` evaluations).
    seed
        int, ``numpy.random.Generator`` or None (fresh entropy); the seed used is in ``result.seed``.
    vectorized
        ``fun`` takes a (D, S) array and returns S values, one call per population (see ``fun``).
    callback
        ``callback(intermediate_result)``, called after every iteration (not after the initial
        population) with an OptimizeResult holding the best point so far: ``x`` (a copy), ``fun``
        (its objective value), ``nit`` (iterations done) and ``nfev`` (evaluations so far).
        Returning True or raising StopIteration stops the run (status FORCED_STOP, the best point
        kept); any other exception propagates. Example: ``minimize(f, b, callback=lambda r: r.fun < 1e-8)``
        stops at the first iteration whose best value is below 1e-8 (docs/ask-tell.md).
    polish
        Polish the best point with a local NLopt method inside the same budget: LN_BOBYQA on a box,
        LN_COBYLA given the constraints themselves on a constrained problem (``options`` may set
        ``polish_method`` to another derivative-free NLopt name, and ``polish_fraction``, default 0.1).
        Above D = 1000 only LN_SBPLX (memory linear in D) runs, and ``"auto"`` chooses it.
    options
        Algorithm parameters by name (see :func:`methods`); choice parameters take their choice name.
        Also ``penalty``, ``penalty_power``, ``feasibility_tol``, ``polish_method``, ``polish_fraction``
        (the last two only with ``polish=True``), ``equality_tol`` (only with ``constraints``). Every
        value is checked against the parameter's spec (:func:`methods`: range, integer, choices) before
        the run: an unknown name, a number for a choice, a bool for a real parameter or a non-finite
        value is a ValueError naming the parameter.
    init
        Initial individuals: a (k, D) array (k <= pop_size) that replaces the first k random ones, a
        callable ``init(rng, n) -> (n, D)``, or ``"problem"`` for the problem's own
        ``initial_population(rng, n)``. They are evaluated as part of the initial population.
    stopval
        Stop at the first feasible point with ``f <= stopval`` (status STOPVAL_REACHED). None or
        ``-inf``: off; NaN and ``+inf`` are refused.
    max_time
        Wall-clock limit in seconds, checked after every evaluation (status MAXTIME_REACHED; None or 0:
        no limit).
    constraint_handling
        For problems with constraints, a handler of :func:`miso_cpp.constraint_handlers`: ``"penalty"``
        (static penalty), ``"deb"`` (Deb's feasibility rules), ``"epsilon"`` (Takahama & Sakai's
        ε-constraint method), ``"adaptive"`` (Lemonge & Barbosa's adaptive penalty); by name, or with
        values for its parameters: ``{"name": "epsilon", "theta": 0.5}``, ``"epsilon:theta=0.5"`` or
        ``miso_cpp.ConstraintHandler("epsilon", theta=0.5)``. The penalty handler's ``penalty`` and
        ``penalty_power`` override ``options["penalty"]`` and ``options["penalty_power"]``;
        docs/constraints.md.
    record_diagnostics, record_positions
        Keep mean fitness, diversity Div(t), I_C and exploration/exploitation per iteration, and the
        population's positions, in ``result.history``.
    workers
        Parallel evaluation of a point-wise callable ``fun``, as scipy's ``workers``: ``1`` (default, in
        this process), an int ``n`` for a pool of at most ``n`` spawned processes, and no more than the
        usable CPUs or the points of a batch (``-1``: one per CPU; ``fun`` must be picklable and importable,
        e.g. a module-level function of a file), or a map-like callable ``workers(fun, points)`` such
        as ``multiprocessing.Pool.map``, ``concurrent.futures.Executor.map`` or a function wrapping
        ``dask.distributed.Client.map`` and ``gather``. Each population batch is mapped over the workers;
        the result equals ``workers=1`` bit for bit (with ``stopval``/``max_time`` a whole batch is
        evaluated before they stop the run). Exceptions in a worker propagate with its traceback.
    constraints
        Constraints in scipy's forms: :class:`scipy.optimize.NonlinearConstraint` (``lb <= fun(x) <=
        ub``, vector-valued), :class:`scipy.optimize.LinearConstraint`, the dict ``{"type": "ineq" |
        "eq", "fun": fun, "args": ...}`` (``ineq``: ``fun(x) >= 0``), or a list of them; with
        ``vectorized=True`` their functions get (D, S) arrays too and return (M, S). They become the
        core's g(x) <= 0 and run through ``constraint_handling``; an equality holds within
        ``options["equality_tol"]`` (default 1e-4). For Python objectives (callables and problem
        objects); the result's ``violation`` and ``feasible`` say how the best point stands.
        docs/constraints.md.
    disp
        True prints one line per iteration (method, iteration, evaluations, best f, as scipy's
        ``differential_evolution(disp=True)``) and a last line with the outcome; a number ``s`` prints
        at most one line every ``s`` seconds (and the last).
    x0
        A starting point (D,) inside the bounds, evaluated first as one member of the initial
        population (``init=[x0]``); CMA-ES takes it as its first mean, as pycma's ``x0``.
    sigma0
        CMA-ES's absolute initial step size, the same in every coordinate, as pycma's ``sigma0``
        (the parameter ``sigma0_abs``); without it the step is ``options["sigma0"]`` (0.3) times each
        coordinate's range. ``minimize(f, b, method="CMAES", x0=x0, sigma0=0.5)`` is
        ``cma.fmin2(f, x0, 0.5, {"bounds": ...})``; docs/algorithms/cmaes.md.

    Returns
    -------
    scipy.optimize.OptimizeResult
        ``success`` is true when the status is positive and the best point feasible; a run that saw no
        finite objective value (or evaluated nothing) has status -1 and says so in ``message``, and so
        does a polish that NLopt could not run (its NLopt code as status).
        ``x, fun, nfev, nit, success, status, message, seed, violation, feasible, polish_nfev,
        polish_method`` (the NLopt method the polish ran, "" without polish), ``elapsed`` (wall seconds),
        ``worker_cpu_time`` (CPU seconds of threads the method started itself, which the caller's thread
        time does not include: NLopt's methods run NLopt on one; 0 for the others), ``history`` (a dict
        of per-iteration arrays: ``nfev``, ``best``, and the diagnostics when recorded).
    """
    # Every argument is checked before any evaluation: a wrong type or value is a ValueError naming it
    # (the counts' upper limits and the method-specific minimums come from the C++ core, which names
    # them too). Optimizer (ask/tell) shares these checks.
    name = check_run_args(method, pop_size, max_iter, max_evals, stopval, constraint_handling)
    vectorized = check_flag("vectorized", vectorized)
    if callback is not None and not callable(callback):
        raise ValueError(f"callback must be callable or None, got {callback!r}")
    show = _progress(name, disp)
    options, equality_tol = split_equality_tol(options, constraints)
    batch_fun = parallel.batch_objective(fun, workers, vectorized, _is_problem_object(fun) or adapters.is_foreign(fun))
    try:
        core_problem, problem_obj = _as_core_problem(fun if batch_fun is None else batch_fun, bounds, vectorized,
                                                     batched=batch_fun is not None, constraints=constraints,
                                                     equality_tol=equality_tol)
        run_opts = run_options(
            core_problem.dim, problem_obj, name=name, pop_size=pop_size, max_iter=max_iter, max_evals=max_evals,
            seed=seed, polish=polish, options=options, init=init, stopval=stopval, max_time=max_time,
            constraint_handling=constraint_handling, record_diagnostics=record_diagnostics,
            record_positions=record_positions, x0=x0, sigma0=sigma0, lower=core_problem.lower,
            upper=core_problem.upper,
        )
        if callback is not None or show is not None:

            def _cb(nit: int, nfev: int, best_f: float, best_x: np.ndarray) -> bool:
                if show is not None:
                    show(nit, nfev, best_f)
                if callback is None:
                    return False
                state = make_result(x=best_x, fun=best_f, nit=nit, nfev=nfev)
                return bool(callback(state))

            run_opts["callback"] = _cb

        raw = _core.run(name, core_problem, run_opts)
    finally:
        if batch_fun is not None:
            batch_fun.close()
    result = optimize_result(raw, name)
    if show is not None:
        print(f"{name}: {result.message}; {result.nit} iterations, nfev {result.nfev}, best f {result.fun:.10g}"
              + ("" if result.feasible else f" (infeasible, violation {result.violation:.3g})"), flush=True)
    return result


def _progress(name: str, disp: Any) -> Callable[[int, int, float], None] | None:
    """What ``disp`` prints after an iteration: None (off), or a function of (nit, nfev, best f)."""
    if is_bool(disp):
        if not disp:
            return None
        every = 0.0
    else:
        every = check_real("disp (True, False or seconds between lines)", disp, low=0.0, high=math.inf,
                            low_open=True, high_open=True)
    last = [-math.inf]

    def show(nit: int, nfev: int, best_f: float) -> None:
        now = time.monotonic()
        if now - last[0] >= every:
            last[0] = now
            print(f"{name} iteration {nit}: nfev {nfev}, best f {best_f:.10g}", flush=True)

    return show

