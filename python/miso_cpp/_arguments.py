"""The argument handling of every entry point: minimize, Optimizer, the experiment grid, the CLI.

The run options (pop_size, max_iter, penalty, polish_fraction, ...) are described once, in C++
(``detail::run_option_table``, read here as :data:`RUN_OPTIONS`), and checked there: every value a
caller gives goes through ``_core.check_run_options``, so a value is refused with the same message
whichever entry point it came through. What is checked here is only what the table does not
describe (a method's name, ``init``, ``x0``, ``sigma0``, ``equality_tol``, the algorithm parameters
from their own specs).
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, plugins
from ._scipy_optimize import OptimizeResult as make_result
from ._scipy_optimize import is_instance
from .handlers import as_handler
from .registry import find_name, iteration_limit, unknown_name

if TYPE_CHECKING:
    from scipy.optimize import OptimizeResult

#: The run options, in the C++ table's order: name -> dict(name, kind, default, min, max, min_open,
#: max_open, unset, range, doc).
RUN_OPTIONS: dict[str, dict[str, Any]] = {o["name"]: o for o in _core.run_options()}

#: The run options minimize and Optimizer take as keyword arguments of their own; the table's other
#: options are given in ``options`` next to the algorithm parameters.
KEYWORD_OPTIONS = ("pop_size", "max_iter", "max_evals", "stopval", "max_time", "seed", "record_diagnostics",
                   "record_positions", "polish")
#: The run options of ``options``, and those of them that apply only with ``polish=True``.
OPTIONS_DICT_KEYS = tuple(n for n in RUN_OPTIONS if n not in KEYWORD_OPTIONS)
POLISH_ONLY = tuple(n for n in OPTIONS_DICT_KEYS if n.startswith("polish_"))


def check_run_option(name: str, value: Any, label: str | None = None) -> None:
    """The C++ check of run option ``name`` (the table's range and kind); ``label`` names the value
    in the refusal when the caller calls it otherwise (a CLI flag)."""
    if value is None:
        refuse_run_option(name, value, label)
    try:
        _core.check_run_options({name: value})
    except ValueError as exc:
        if label is None:
            raise
        raise ValueError(label + str(exc)[len(name):]) from None


def refuse_run_option(name: str, value: Any, label: str | None = None) -> None:
    """The refusal check_run_option gives, for a value the conversion does not see (None)."""
    raise ValueError(f"{label or name} must be {RUN_OPTIONS[name]['range']}, got {value!r}")


def option_help(name: str, what: str | None = None) -> str:
    """A CLI flag's help for run option ``name``: its doc (or ``what``), accepted values and default."""
    spec = RUN_OPTIONS[name]
    return f"{what or spec['doc']}: {spec['range']} (default %(default)s)"


def run_options_markdown() -> str:
    """The run options as the Markdown table of docs/run-options.md (between its markers)."""
    rows = ["| option | kind | accepted values | default | meaning |", "|---|---|---|---|---|"]
    for o in RUN_OPTIONS.values():
        default = o["default"]
        shown = fmt(default) if isinstance(default, float) else repr(default) if isinstance(default, str) else default
        rows.append(f"| `{o['name']}` | {o['kind']} | {o['range']} | `{shown}` | {o['doc']} |")
    return "\n".join(rows) + "\n"


def fmt(x: float) -> str:
    """A number as the C++ core prints it: integral values without a decimal point."""
    x = float(x)
    if math.isfinite(x) and x == int(x) and abs(x) < 1e16:
        return str(int(x))
    return repr(x)


def is_bool(value: Any) -> bool:
    return isinstance(value, (bool, np.bool_))


def is_real(value: Any) -> bool:
    """A real number: Python or numpy int/float, not bool (nor str, None, complex, arrays)."""
    return not is_bool(value) and isinstance(value, (int, float, np.integer, np.floating))


def check_real(label: str, value: Any, *, low: float = -math.inf, high: float = math.inf,
                low_open: bool = False, high_open: bool = False, allow: tuple[float, ...] = ()) -> float:
    """``value`` as a float, or ValueError naming ``label`` and the allowed range."""
    lo_b, hi_b = ("(" if low_open else "["), (")" if high_open else "]")
    allowed = f"a real number in {lo_b}{fmt(low)}, {fmt(high)}{hi_b}"
    if not is_real(value):
        raise ValueError(f"{label} must be {allowed}, got {value!r} of type {type(value).__name__}")
    x = float(value)
    if x in allow:
        return x
    if math.isnan(x) or (x < low or (low_open and x == low)) or (x > high or (high_open and x == high)):
        raise ValueError(f"{label} must be {allowed}, got {value!r}")
    return x


def check_flag(label: str, value: Any) -> bool:
    if not is_bool(value):
        raise ValueError(f"{label} must be True or False, got {value!r}")
    return bool(value)


def param_range_text(lo: float, hi: float) -> str:
    """A parameter's accepted values as the C++ refusal writes them (detail::range_text): finite values
    only, so an infinite bound is open, "[0, inf)"."""
    return f"{'[' if math.isfinite(lo) else '('}{fmt(lo)}, {fmt(hi)}{']' if math.isfinite(hi) else ')'}"


def check_param(method: str, spec: dict[str, Any], value: Any) -> Any:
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
    if is_bool(value):
        if switch:  # a 0/1 switch such as use_levy
            return bool(value)
        raise ValueError(f"{where} is a real number in {param_range_text(lo, hi)}, not a bool; got {value!r}")
    if not is_real(value):
        raise ValueError(f"{where} must be a real number in {param_range_text(lo, hi)}"
                         f"{' (integer)' if integer else ''}, got {value!r} of type {type(value).__name__}")
    x = float(value)
    if not math.isfinite(x) or x < lo or x > hi or (integer and x != math.floor(x)):
        raise ValueError(f"invalid value {fmt(x)} for {where}: expected {param_range_text(lo, hi)}"
                         f"{' (integer)' if integer else ''}")
    return x


def split_options(options: Any, method: str, polish: bool, *, allowed: tuple[str, ...] = OPTIONS_DICT_KEYS,
                  owner: str | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """Splits ``options`` into run options (``allowed``, checked by the table) and algorithm parameters
    (checked against the method's specs); ``owner`` names the dict in the refusals."""
    if options is None:
        return {}, {}
    if not isinstance(options, dict):
        raise ValueError(f"{owner or 'options'} must be a dict of parameter values, got {options!r}")
    specs = {p["name"]: p for p in next(m for m in _core.methods() if m["name"] == method)["params"]}
    run: dict[str, Any] = {}
    params: dict[str, Any] = {}
    for key, value in options.items():
        if not isinstance(key, str):
            raise ValueError(f"option names must be strings, got {key!r}")
        if key in POLISH_ONLY and key in allowed and not polish:
            raise ValueError(f"options[{key!r}] is set but polish=False: pass polish=True, or drop {key!r}")
        if key in allowed:
            check_run_option(key, value)
            run[key] = value
        elif key in specs:
            params[key] = check_param(method, specs[key], value)
        else:
            known = ", ".join(specs) or "(none)"
            raise ValueError(f"unknown parameter {key!r} for {method}; known parameters: {known}; run options: "
                             + ", ".join(allowed))
    return run, params


def canonical_method(method: str) -> str:
    """The registered name of ``method`` (case-insensitive), or ValueError listing the names."""
    if not isinstance(method, str):
        raise ValueError(f"method must be a string, got {method!r}")
    plugins.load_entry_points()
    names = [m["name"] for m in _core.methods()]
    found = find_name(method, names)
    if found is not None:
        return found
    raise unknown_name("method", method, names, "".join(f" ({e})" for e in plugins.entry_point_errors()))


def bounds_arrays(bounds: Any) -> tuple[np.ndarray, np.ndarray]:
    if is_instance(bounds, "Bounds"):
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


def seed_of(seed: Any) -> int:
    """The run's seed: an int checked by the table, drawn from a Generator, or fresh entropy for None."""
    if seed is None:
        return int(np.random.SeedSequence().generate_state(1, dtype=np.uint64)[0])
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(0, 2**63))
    check_run_option("seed", seed)
    return int(seed)


def initial_points(init: Any, problem_obj: Any, dim: int, pop_size: int, seed: int) -> np.ndarray | None:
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


def split_equality_tol(options: Any, constraints: Any) -> tuple[Any, float | None]:
    """``options`` without ``equality_tol`` (an option of ``constraints=``, read in Python), and its value."""
    if not isinstance(options, dict) or "equality_tol" not in options:
        return options, None
    if constraints is None:
        raise ValueError("options['equality_tol'] is set but there are no constraints= to apply it to")
    rest = dict(options)
    tol = check_real("equality_tol", rest.pop("equality_tol"), low=0.0, high=math.inf, high_open=True)
    return rest, tol


def check_run_args(method: str, pop_size: Any, max_iter: Any, max_evals: Any, stopval: Any,
                   constraint_handling: Any) -> str:
    """The canonical method name, after the checks that need no problem."""
    name = canonical_method(method)
    as_handler(constraint_handling)
    check_run_option("pop_size", pop_size)
    for label, value in (("max_iter", max_iter), ("max_evals", max_evals), ("stopval", stopval)):
        if value is not None:
            check_run_option(label, value)
    if iteration_limit(max_iter, max_evals) == 0 and not max_evals:
        raise ValueError("no stopping rule: max_iter=0 (no iteration limit) needs max_evals")
    return name


def run_options(dim: int, problem_obj: Any, *, name: str, pop_size: int, max_iter: Any, max_evals: Any,
                seed: Any, polish: Any, options: Any, init: Any, stopval: Any, max_time: Any,
                constraint_handling: Any, record_diagnostics: Any, record_positions: Any, x0: Any = None,
                sigma0: Any = None, lower: Any = None, upper: Any = None) -> dict[str, Any]:
    """The options dict the C++ run (and miso::AskTell) reads, every value checked; the seed is resolved
    here."""
    for label, flag in (("polish", polish), ("record_diagnostics", record_diagnostics),
                        ("record_positions", record_positions)):
        check_run_option(label, flag)
    polish, record_diagnostics, record_positions = bool(polish), bool(record_diagnostics), bool(record_positions)
    if record_positions and plugins.is_plugin(name):
        raise ValueError(f"record_positions is not available for the plugin method {name}: its batches are "
                         "the plugin's own, not a population")
    if max_time is not None:
        check_run_option("max_time", max_time)
    run_extra, params = split_options(options, name, polish)
    if sigma0 is not None:
        params = _with_sigma0(name, params, sigma0)
    if x0 is not None:
        if init is not None:
            raise ValueError("x0 and init are both given: x0 is the initial individual init=[x0]; give one of them")
        init = _checked_x0(x0, lower, upper)
    run_seed = seed_of(seed)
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
    points = initial_points(init, problem_obj, dim, int(pop_size), run_seed)
    if points is not None:
        run_opts["init"] = points
    return run_opts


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
    value = check_real("sigma0 (absolute initial step size)", sigma0, low=0.0, high=math.inf, low_open=True,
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


def optimize_result(raw: dict[str, Any], name: str) -> OptimizeResult:
    status = raw["status"]
    return make_result(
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
