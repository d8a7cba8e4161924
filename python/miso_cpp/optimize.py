"""``minimize``: scipy.optimize-style entry point to every registered method."""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy.optimize import Bounds, OptimizeResult

from . import _core, adapters, parallel, plugins
from .constraints import constraint_set
from .handlers import ConstraintHandler, as_handler, constraint_handling_names
from .registry import DEFAULT_METHOD, RUN_DEFAULTS, find_name, iteration_limit, unknown_name

__all__ = ["constraint_handling_names", "methods", "minimize", "method_names"]

# Run options that may be given in ``options`` next to the algorithm's own parameters: name ->
# (check, description of the allowed values). The algorithm parameters are checked from the specs
# the registry exports (``_core.methods()``), so a parameter added in C++ is checked here too.
_POLISH_ONLY = ("polish_method", "polish_fraction")


def _fmt(x: float) -> str:
    """A number as the C++ core prints it: integral values without a decimal point."""
    x = float(x)
    if math.isfinite(x) and x == int(x) and abs(x) < 1e16:
        return str(int(x))
    return repr(x)


def _is_bool(value: Any) -> bool:
    return isinstance(value, (bool, np.bool_))


def _is_real(value: Any) -> bool:
    """A real number: Python or numpy int/float, not bool (nor str, None, complex, arrays)."""
    return not _is_bool(value) and isinstance(value, (int, float, np.integer, np.floating))


def _check_real(label: str, value: Any, *, low: float = -math.inf, high: float = math.inf,
                low_open: bool = False, high_open: bool = False, allow: tuple[float, ...] = ()) -> float:
    """``value`` as a float, or ValueError naming ``label`` and the allowed range."""
    lo_b, hi_b = ("(" if low_open else "["), (")" if high_open else "]")
    allowed = f"a real number in {lo_b}{_fmt(low)}, {_fmt(high)}{hi_b}"
    if not _is_real(value):
        raise ValueError(f"{label} must be {allowed}, got {value!r} of type {type(value).__name__}")
    x = float(value)
    if x in allow:
        return x
    if math.isnan(x) or (x < low or (low_open and x == low)) or (x > high or (high_open and x == high)):
        raise ValueError(f"{label} must be {allowed}, got {value!r}")
    return x


def _check_flag(label: str, value: Any) -> bool:
    if not _is_bool(value):
        raise ValueError(f"{label} must be True or False, got {value!r}")
    return bool(value)


def _range_text(lo: float, hi: float) -> str:
    """A parameter's accepted values as the C++ refusal writes them (detail::range_text): finite values
    only, so an infinite bound is open, "[0, inf)"."""
    return f"{'[' if math.isfinite(lo) else '('}{_fmt(lo)}, {_fmt(hi)}{']' if math.isfinite(hi) else ')'}"


def _check_param(method: str, spec: dict[str, Any], value: Any) -> Any:
    """An algorithm parameter checked against its spec (choices, range, integrality, finiteness)."""
    name = spec["name"]
    where = f"parameter '{name}' of {method}"
    choices = spec.get("choices")
    if choices:
        if not isinstance(value, str):
            raise ValueError(f"{where} is a choice: expected one of: {', '.join(choices)}; got {value!r}")
        if value not in choices:
            raise ValueError(f"invalid choice {value!r} for {where}; expected one of: {', '.join(choices)}")
        return value
    lo, hi, integer = float(spec["min"]), float(spec["max"]), bool(spec["integer"])
    switch = integer and lo == 0.0 and hi == 1.0
    if _is_bool(value):
        if switch:  # a 0/1 switch such as use_levy
            return bool(value)
        raise ValueError(f"{where} is a real number in {_range_text(lo, hi)}, not a bool; got {value!r}")
    if not _is_real(value):
        raise ValueError(f"{where} must be a real number in {_range_text(lo, hi)}"
                         f"{' (integer)' if integer else ''}, got {value!r} of type {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x) or x < lo or x > hi or (integer and x != math.floor(x)):
        raise ValueError(f"invalid value {_fmt(x)} for {where}: expected {_range_text(lo, hi)}"
                         f"{' (integer)' if integer else ''}")
    return x


def _run_options_from(options: Any, method: str, polish: bool) -> tuple[dict[str, Any], dict[str, Any]]:
    """Splits ``options`` into run options and algorithm parameters, every value checked."""
    if options is None:
        return {}, {}
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict of parameter values, got {options!r}")
    specs = {p["name"]: p for p in next(m for m in _core.methods() if m["name"] == method)["params"]}
    run: dict[str, Any] = {}
    params: dict[str, Any] = {}
    for key, value in options.items():
        if not isinstance(key, str):
            raise ValueError(f"option names must be strings, got {key!r}")
        if key in _POLISH_ONLY and not polish:
            raise ValueError(f"options[{key!r}] is set but polish=False: pass polish=True, or drop {key!r}")
        if key == "penalty":
            run[key] = _check_real("penalty", value, low=0.0, high=math.inf, high_open=True)
        elif key == "penalty_power":
            run[key] = _check_real("penalty_power", value, low=0.0, high=math.inf, low_open=True, high_open=True)
        elif key == "feasibility_tol":
            run[key] = _check_real("feasibility_tol", value, low=0.0, high=math.inf, high_open=True)
        elif key == "polish_fraction":
            run[key] = _check_real("polish_fraction", value, low=0.0, high=1.0, low_open=True, high_open=True)
        elif key == "polish_method":
            if not isinstance(value, str):
                raise ValueError(f"polish_method must be a string (an NLopt name such as 'LN_BOBYQA', or 'auto'), "
                                 f"got {value!r}")
            run[key] = value
        elif key in specs:
            params[key] = _check_param(method, specs[key], value)
        else:
            known = ", ".join(specs) or "(none)"
            raise ValueError(f"unknown parameter {key!r} for {method}; known parameters: {known}; run options: "
                             "penalty, penalty_power, feasibility_tol, polish_method, polish_fraction")
    return run, params


class MethodTable(list):
    """The list of method dicts :func:`methods` returns, printed as an aligned table.

    It is a plain ``list`` of ``dict`` for code (iterate, index, filter, compare); ``str`` and ``repr``
    give one row per method (name, summary, parameters with their defaults) that fits :attr:`WIDTH`
    columns, so ``print(miso_cpp.methods())`` or ``miso_cpp.methods()`` at a prompt is readable.
    """

    #: Columns of the table: a terminal's 120.
    WIDTH = 120

    def format(self, width: int = WIDTH) -> str:
        """The table, every line at most ``width`` characters (at least 60)."""
        import textwrap

        width = max(int(width), 60)
        rows = [(m["name"], m["summary"],
                 ", ".join(f"{p['name']}={_default_text(p['default'])}" for p in m["params"]) or "(none)")
                for m in self]
        header = ("method", "summary", "parameters (= default)")
        name_w = max(len(r[0]) for r in rows + [header])
        rest = width - name_w - 4
        summary_w = max(20, (rest * 2) // 5)
        params_w = rest - summary_w
        lines = [f"{header[0]:<{name_w}}  {header[1]:<{summary_w}}  {header[2]}",
                 f"{'-' * name_w}  {'-' * summary_w}  {'-' * params_w}"]
        for name, summary, params in rows:
            left = textwrap.wrap(summary, summary_w) or [""]
            right = textwrap.wrap(params, params_w, break_on_hyphens=False) or [""]
            for i in range(max(len(left), len(right))):
                a = name if i == 0 else ""
                b = left[i] if i < len(left) else ""
                c = right[i] if i < len(right) else ""
                lines.append(f"{a:<{name_w}}  {b:<{summary_w}}  {c}".rstrip())
        lines.append(f"{len(self)} methods; each entry is a dict (name, summary, params: name, default, doc, "
                     "min, max, integer, choices)")
        return "\n".join(textwrap.shorten(line, width, placeholder="...") if len(line) > width else line
                         for line in lines)

    def __str__(self) -> str:
        return self.format()

    __repr__ = __str__


def _default_text(value: Any) -> str:
    """A parameter default as the table shows it: a choice's name, small integers exact, else 6 digits."""
    if isinstance(value, str):
        return value
    x = float(value)
    return _fmt(x) if x == int(x) and abs(x) < 1e6 else f"{x:.6g}"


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


def _canonical_method(method: str) -> str:
    if not isinstance(method, str):
        raise ValueError(f"method must be a string, got {method!r}")
    names = method_names()
    found = find_name(method, names)
    if found is not None:
        return found
    raise unknown_name("method", method, names, "".join(f" ({e})" for e in plugins.entry_point_errors()))


def _bounds_arrays(bounds: Any) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(bounds, Bounds):
        lo = np.asarray(bounds.lb, dtype=float)
        hi = np.asarray(bounds.ub, dtype=float)
        if lo.ndim == 0 or hi.ndim == 0:
            n = max(lo.size if lo.ndim else 1, hi.size if hi.ndim else 1)
            lo = np.broadcast_to(lo, (n,)).copy()
            hi = np.broadcast_to(hi, (n,)).copy()
    else:
        try:
            arr = np.asarray(bounds, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"bounds must be a sequence of (low, high) pairs or scipy.optimize.Bounds: {exc}") from None
        if arr.size == 0:
            lo = hi = np.empty(0)  # the C++ check names it (dimension must be >= 1)
        elif arr.ndim != 2 or arr.shape[1] != 2:
            raise ValueError(f"bounds must be a sequence of (low, high) pairs, got an array of shape {arr.shape}")
        else:
            lo, hi = arr[:, 0].copy(), arr[:, 1].copy()
    if lo.ndim != 1 or hi.ndim != 1:
        raise ValueError(f"bounds must be one-dimensional, got lower of shape {lo.shape} and upper of shape {hi.shape}")
    # The library's one bounds check (dimension, lengths, finiteness, order), with its messages.
    _core.check_bounds(lo, hi)
    if np.array_equal(lo, hi):
        warnings.warn(
            f"the bounds fix every variable (lower == upper == {lo.tolist()}): every evaluation is at that one "
            "point. A sequence is read as (low, high) pairs, one per variable, as in scipy; for separate lower "
            "and upper arrays pass scipy.optimize.Bounds(lower, upper)",
            UserWarning,
            stacklevel=4,
        )
    return lo, hi


def _seed_of(seed: Any) -> int:
    if seed is None:
        return int(np.random.SeedSequence().generate_state(1, dtype=np.uint64)[0])
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(0, 2**63))
    if isinstance(seed, (bool, np.bool_)):
        raise ValueError(f"seed must be an int, a numpy Generator or None, got {seed!r}")
    if isinstance(seed, (int, np.integer)):
        if seed < 0 or seed >= 2**64:
            raise ValueError(f"seed must be in [0, 2**64), got {seed}")
        return int(seed)
    raise ValueError(f"seed must be an int, a numpy Generator or None, got {seed!r}")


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
        lo, hi = adapters.bounds_for(foreign, bounds, _bounds_arrays)
        return callable_problem(foreign.fun, lo, hi, foreign.mode, foreign.name), fun
    if constraints is not None and (isinstance(fun, _core.Problem) or isinstance(getattr(fun, "core_problem", None),
                                                                                _core.Problem)):
        raise ValueError(f"constraints= applies to a Python objective; {getattr(fun, 'name', fun)!r} is a C++ problem "
                         "with its own constraints (wrap its objective and constraints as Python callables to add "
                         "others)")
    if isinstance(fun, _core.Problem):
        if bounds is not None:
            lo, hi = _bounds_arrays(bounds)
            if lo.size != fun.dim:
                raise ValueError(f"bounds have {lo.size} entries but the problem has dimension {fun.dim}")
            if not (np.array_equal(lo, fun.lower) and np.array_equal(hi, fun.upper)):
                raise ValueError("bounds differ from the problem's own; C++ problems use their own bounds")
        return fun, fun
    inner = getattr(fun, "core_problem", None)
    if isinstance(inner, _core.Problem) and bounds is None:
        return inner, fun
    if _is_problem_object(fun):
        lo, hi = _bounds_arrays(bounds) if bounds is not None else _bounds_arrays(
            np.column_stack([np.asarray(fun.lower, float), np.asarray(fun.upper, float)])
        )
        name = str(getattr(fun, "name", type(fun).__name__))
        return callable_problem(adapters.checked_batch(fun.evaluate_batch), lo, hi, "batch", name), fun
    if not callable(fun):
        raise ValueError(f"fun must be callable or a problem object with lower, upper and evaluate_batch, got {fun!r}")
    if bounds is None:
        raise ValueError("bounds are required when fun is a plain callable")
    lo, hi = _bounds_arrays(bounds)
    name = str(getattr(fun, "__name__", "function"))
    if batched:
        return callable_problem(fun, lo, hi, "batch", name), None
    if vectorized:
        return callable_problem(adapters.checked_vectorized(fun), lo, hi, "batch", name), None
    return callable_problem(fun, lo, hi, "point", name), None


def _initial_points(init: Any, problem_obj: Any, dim: int, pop_size: int, seed: int) -> np.ndarray | None:
    if init is None:
        return None
    if isinstance(init, str):
        if init != "problem":
            raise ValueError(f"init must be None, 'problem', an array or a callable, got {init!r}")
        if problem_obj is None or not hasattr(problem_obj, "initial_population"):
            raise ValueError("init='problem' needs a problem object with an initial_population(rng, n) method")
        init = problem_obj.initial_population
    if callable(init):
        # The hook gets its own generator, derived from the run's seed, so a seed still fixes everything.
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0x1217,)))
        points = np.asarray(init(rng, pop_size), dtype=float)
    else:
        points = np.asarray(init, dtype=float)
    if points.ndim == 1:
        points = points[None, :]
    if points.ndim != 2 or points.shape[1] != dim:
        raise ValueError(f"init must have shape (k, {dim}) with k <= pop_size, got {points.shape}")
    if points.shape[0] > pop_size:
        raise ValueError(f"init has {points.shape[0]} points, more than pop_size={pop_size}")
    if not np.all(np.isfinite(points)):
        raise ValueError("init contains non-finite values")
    return np.ascontiguousarray(points)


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
    name = _check_run_args(method, pop_size, max_iter, max_evals, stopval, constraint_handling)
    vectorized = _check_flag("vectorized", vectorized)
    if callback is not None and not callable(callback):
        raise ValueError(f"callback must be callable or None, got {callback!r}")
    show = _progress(name, disp)
    options, equality_tol = _split_equality_tol(options, constraints)
    batch_fun = parallel.batch_objective(fun, workers, vectorized, _is_problem_object(fun) or adapters.is_foreign(fun))
    try:
        core_problem, problem_obj = _as_core_problem(fun if batch_fun is None else batch_fun, bounds, vectorized,
                                                     batched=batch_fun is not None, constraints=constraints,
                                                     equality_tol=equality_tol)
        run_opts = _run_options(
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
                state = OptimizeResult(x=best_x, fun=best_f, nit=nit, nfev=nfev)
                return bool(callback(state))

            run_opts["callback"] = _cb

        raw = _core.run(name, core_problem, run_opts)
    finally:
        if batch_fun is not None:
            batch_fun.close()
    result = _optimize_result(raw, name)
    if show is not None:
        print(f"{name}: {result.message}; {result.nit} iterations, nfev {result.nfev}, best f {result.fun:.10g}"
              + ("" if result.feasible else f" (infeasible, violation {result.violation:.3g})"), flush=True)
    return result


def _progress(name: str, disp: Any) -> Callable[[int, int, float], None] | None:
    """What ``disp`` prints after an iteration: None (off), or a function of (nit, nfev, best f)."""
    if _is_bool(disp):
        if not disp:
            return None
        every = 0.0
    else:
        every = _check_real("disp (True, False or seconds between lines)", disp, low=0.0, high=math.inf,
                            low_open=True, high_open=True)
    last = [-math.inf]

    def show(nit: int, nfev: int, best_f: float) -> None:
        now = time.monotonic()
        if now - last[0] >= every:
            last[0] = now
            print(f"{name} iteration {nit}: nfev {nfev}, best f {best_f:.10g}", flush=True)

    return show


def _split_equality_tol(options: Any, constraints: Any) -> tuple[Any, float | None]:
    """``options`` without ``equality_tol`` (an option of ``constraints=``, read in Python), and its value."""
    if not isinstance(options, dict) or "equality_tol" not in options:
        return options, None
    if constraints is None:
        raise ValueError("options['equality_tol'] is set but there are no constraints= to apply it to")
    rest = dict(options)
    tol = _check_real("equality_tol", rest.pop("equality_tol"), low=0.0, high=math.inf, high_open=True)
    return rest, tol


def _check_run_args(method: str, pop_size: Any, max_iter: Any, max_evals: Any, stopval: Any,
                    constraint_handling: Any) -> str:
    """The canonical method name, after the checks that need no problem."""
    name = _canonical_method(method)
    as_handler(constraint_handling)
    for label, value in (("pop_size", pop_size), ("max_iter", max_iter), ("max_evals", max_evals)):
        if value is None and label != "pop_size":
            continue
        if _is_bool(value) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"{label} must be an integer, got {value!r}")
        if value < 0:
            raise ValueError(f"{label} must be >= 0, got {value}")
    if iteration_limit(max_iter, max_evals) == 0 and not max_evals:
        raise ValueError("no stopping rule: max_iter=0 (no iteration limit) needs max_evals")
    if stopval is not None:
        # -inf is "off"; +inf would stop at the first point, NaN never.
        _check_real("stopval", stopval, high=math.inf, high_open=True, allow=(-math.inf,))
    return name


def _run_options(dim: int, problem_obj: Any, *, name: str, pop_size: int, max_iter: Any, max_evals: Any,
                 seed: Any, polish: Any, options: Any, init: Any, stopval: Any, max_time: Any,
                 constraint_handling: Any, record_diagnostics: Any, record_positions: Any, x0: Any = None,
                 sigma0: Any = None, lower: Any = None, upper: Any = None) -> dict[str, Any]:
    """The options dict the C++ run (and miso::AskTell) reads, every value checked; the seed is resolved
    here."""
    polish = _check_flag("polish", polish)
    record_diagnostics = _check_flag("record_diagnostics", record_diagnostics)
    record_positions = _check_flag("record_positions", record_positions)
    if record_positions and plugins.is_plugin(name):
        raise ValueError(f"record_positions is not available for the plugin method {name}: its batches are "
                         "the plugin's own, not a population")
    if max_time is not None:
        max_time = _check_real("max_time (seconds; None for no limit)", max_time, low=0.0, high=math.inf)
    run_extra, params = _run_options_from(options, name, polish)
    if sigma0 is not None:
        params = _with_sigma0(name, params, sigma0)
    if x0 is not None:
        if init is not None:
            raise ValueError("x0 and init are both given: x0 is the initial individual init=[x0]; give one of them")
        init = _checked_x0(x0, lower, upper)
    run_seed = _seed_of(seed)
    run_opts: dict[str, Any] = {
        "pop_size": int(pop_size),
        "max_iter": iteration_limit(max_iter, max_evals),
        "max_evals": int(max_evals or 0),
        "seed": run_seed,
        "constraint_handling": as_handler(constraint_handling).core_value(),
        "record_diagnostics": record_diagnostics,
        "record_positions": record_positions,
        "polish": polish,
    }
    run_opts.update(run_extra)
    if stopval is not None:
        run_opts["stopval"] = float(stopval)
    if max_time is not None:
        run_opts["max_time"] = float(max_time)
    run_opts["params"] = params
    points = _initial_points(init, problem_obj, dim, int(pop_size), run_seed)
    if points is not None:
        run_opts["init"] = points
    return run_opts


#: The parameter ``sigma0=`` sets: an absolute initial step size (CMA-ES's, as pycma's sigma0).
_SIGMA0_PARAM = "sigma0_abs"


def _with_sigma0(method: str, params: dict[str, Any], sigma0: Any) -> dict[str, Any]:
    specs = next(m for m in _core.methods() if m["name"] == method)["params"]
    if not any(p["name"] == _SIGMA0_PARAM for p in specs):
        having = [m["name"] for m in _core.methods() if any(p["name"] == _SIGMA0_PARAM for p in m["params"])]
        raise ValueError(f"sigma0 (an absolute initial step size) applies to {', '.join(having)}, not {method}")
    for clash in (_SIGMA0_PARAM, "sigma0"):
        if clash in params:
            raise ValueError(f"sigma0={sigma0!r} and options[{clash!r}] are both given: sigma0 is the absolute "
                             "initial step (options['sigma0_abs']), options['sigma0'] the step relative to each "
                             "range; give one")
    value = _check_real("sigma0 (absolute initial step size)", sigma0, low=0.0, high=math.inf, low_open=True,
                        high_open=True)
    return {**params, _SIGMA0_PARAM: value}


def _checked_x0(x0: Any, lower: Any, upper: Any) -> np.ndarray:
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    try:
        x = np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"x0 must be a point of {lo.size} real numbers, got {x0!r}") from None
    if x.shape != lo.shape:
        raise ValueError(f"x0 must have shape ({lo.size},), got {x.shape}")
    outside = np.flatnonzero(~((x >= lo) & (x <= hi)))
    if outside.size:
        i = int(outside[0])
        raise ValueError(f"x0[{i}] = {float(x[i])!r} is outside the bounds [{float(lo[i])!r}, {float(hi[i])!r}]")
    return x[None, :].copy()


def _optimize_result(raw: dict[str, Any], name: str) -> OptimizeResult:
    status = raw["status"]
    return OptimizeResult(
        x=raw["x"],
        fun=raw["fun"],
        nfev=raw["nfev"],
        nit=raw["nit"],
        status=status,
        success=status > 0 and raw["feasible"],
        message=raw["message"],
        seed=raw["seed"],
        violation=raw["violation"],
        feasible=raw["feasible"],
        method=name,
        polish_nfev=raw["polish_nfev"],
        polish_method=raw["polish_method"],
        elapsed=raw["elapsed"],
        worker_cpu_time=raw["worker_cpu_time"],
        history=raw["history"],
    )
