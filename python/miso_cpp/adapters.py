"""Problem objects of other libraries, accepted by :func:`miso_cpp.minimize` as they are.

Recognised (in this order), by their attributes rather than their types, so that none of these
libraries is a dependency:

- COCO's ``cocoex.Problem``: ``lower_bounds``, ``upper_bounds``, ``number_of_variables``, callable
  on one point (each evaluation is one call, so the observer and ``problem.evaluations`` see
  exactly the run's budget);
- IOHexperimenter's ``ioh`` problems: ``bounds.lb``, ``bounds.ub``, ``meta_data.n_variables``,
  callable on one point or on an (N, D) array (one call per population; ``problem.state.evaluations``
  counts every point);
- pygmo-style objects: ``get_bounds() -> (lb, ub)`` and ``fitness(x) -> [f]``;
- any callable with ``lower``/``upper`` or ``lb``/``ub`` (called on one point).

Objects with ``lower``, ``upper`` and ``evaluate_batch`` (this package's own convention) and the
C++ problems are handled by :mod:`miso_cpp.optimize` itself.

The values these objects return obey the one rule of every objective (``_core.objective_value``
for one point, ``_core.objective_values`` for a batch, both in bindings/bind_core.cpp): real
numbers only; None, bools, strings (even ``'0.5'``), complex numbers and object arrays are refused
with a ValueError naming what was returned. Bounds are real numbers too, with both of a pair
present and of one length.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core

__all__ = ["Foreign", "adapt", "is_foreign", "checked_batch", "checked_vectorized"]


@dataclass
class Foreign:
    """A foreign problem seen as the C++ core needs it."""

    fun: Callable[[np.ndarray], Any]
    mode: str  # "point": fun(x) for a (D,) array; "batch": fun(X) for an (N, D) array
    lower: np.ndarray
    upper: np.ndarray
    name: str
    source: str  # which convention was recognised, for error messages


def _has(obj: Any, *names: str) -> bool:
    return all(hasattr(obj, n) for n in names)


def _n_or_zero(obj: Any, name: str) -> int:
    try:
        value = getattr(obj, name)
        return int(value() if callable(value) else value)
    except Exception:
        return 0


def _pygmo_fitness(obj: Any, name: str) -> Callable[[np.ndarray], float]:
    def fitness(x: np.ndarray) -> float:
        out = obj.fitness(x)
        if np.size(out) != 1:
            raise ValueError(f"fitness(x) of {name} returned {np.size(out)} values; expected [f]")
        return float(_core.objective_values(out, 1, f"fitness(x) of {name} returned")[0])

    return fitness


#: The attribute pairs that hold a problem object's bounds, each in the conventions above.
_BOUND_PAIRS = (("lower_bounds", "upper_bounds"), ("lower", "upper"), ("lb", "ub"))


def _check_bound_pairs(obj: Any, name: str) -> None:
    """One bound of a pair without the other is a mistake, not a different convention."""
    for owner, prefix in ((obj, ""), (getattr(obj, "bounds", None), "bounds.")):
        if owner is None:
            continue
        for lo_name, hi_name in _BOUND_PAIRS:
            has_lo, has_hi = hasattr(owner, lo_name), hasattr(owner, hi_name)
            if has_lo != has_hi:
                there, missing = (lo_name, hi_name) if has_lo else (hi_name, lo_name)
                raise ValueError(f"{name} has {prefix}{there} but no {prefix}{missing}: a problem object needs "
                                 "both its lower and its upper bounds")


def adapt(obj: Any) -> Foreign | None:
    """The :class:`Foreign` view of ``obj``, or None when ``obj`` is none of the recognised kinds."""
    if isinstance(obj, _core.Problem) or isinstance(obj, type):
        return None
    name = type(obj).__name__
    if callable(obj) or hasattr(obj, "evaluate_batch"):
        _check_bound_pairs(obj, name)
    if hasattr(obj, "evaluate_batch"):
        return None
    if _has(obj, "lower_bounds", "upper_bounds", "number_of_variables") and callable(obj):
        if _n_or_zero(obj, "number_of_constraints") > 0:
            raise ValueError(f"{getattr(obj, 'id', name)} has constraints; constrained COCO suites are not supported")
        if _n_or_zero(obj, "number_of_objectives") > 1:
            raise ValueError(f"{getattr(obj, 'id', name)} is multi-objective; minimize is single-objective")
        lo, hi = _bound_arrays(obj, "lower_bounds", "upper_bounds", name)
        _check_dim(lo, hi, int(obj.number_of_variables), "number_of_variables", name)
        return Foreign(obj, "point", lo, hi, str(getattr(obj, "id", name)), "cocoex")
    meta = getattr(obj, "meta_data", None)
    bnds = getattr(obj, "bounds", None)
    if meta is not None and bnds is not None and _has(bnds, "lb", "ub") and callable(obj):
        kind = str(getattr(meta, "optimization_type", "MIN"))
        if "MAX" in kind.upper():
            raise ValueError(
                f"{getattr(meta, 'name', name)} is a maximisation problem ({kind}); minimize minimises: wrap it as "
                "lambda x: -problem(x) with bounds=scipy.optimize.Bounds(problem.bounds.lb, problem.bounds.ub)"
            )
        lo, hi = _bound_arrays(bnds, "lb", "ub", name, "bounds.")
        _check_dim(lo, hi, int(getattr(meta, "n_variables", lo.size)), "meta_data.n_variables", name)
        label = f"{getattr(meta, 'name', name)}_i{getattr(meta, 'instance', '')}_d{getattr(meta, 'n_variables', '')}"
        return Foreign(_ioh_batch(obj, label), "batch", lo, hi, label, "ioh")
    if _has(obj, "get_bounds", "fitness"):
        for attr, what in (("get_nobj", "objectives"), ("get_nec", "equality constraints"),
                           ("get_nic", "inequality constraints")):
            n = _n_or_zero(obj, attr)
            if (attr == "get_nobj" and n > 1) or (attr != "get_nobj" and n > 0):
                raise ValueError(f"{name} has {n} {what}; only single-objective box-bounded pygmo problems are supported")
        bounds = obj.get_bounds()
        if not isinstance(bounds, (tuple, list)) or len(bounds) != 2:
            raise ValueError(f"get_bounds() of {name} must return (lb, ub), got {bounds!r}")
        lo, hi = _pair(bounds[0], bounds[1], "get_bounds()[0]", "get_bounds()[1]", name)
        label = str(getattr(obj, "get_name", lambda: name)())
        return Foreign(_pygmo_fitness(obj, label), "point", lo, hi, label, "pygmo")
    for lo_name, hi_name in (("lower", "upper"), ("lb", "ub")):
        if _has(obj, lo_name, hi_name) and callable(obj):
            lo, hi = _bound_arrays(obj, lo_name, hi_name, name)
            return Foreign(obj, "point", lo, hi, str(getattr(obj, "name", name)), lo_name)
    return None


def is_foreign(obj: Any) -> bool:
    """True when ``obj`` is a problem object of another library (see :func:`adapt`)."""
    try:
        return adapt(obj) is not None
    except ValueError:
        return True


def bounds_for(foreign: Foreign, bounds: Any, parse: Callable[[Any], tuple[np.ndarray, np.ndarray]]):
    """The object's own bounds, or the user's (which must have its dimension)."""
    if bounds is None:
        return parse(np.column_stack([foreign.lower, foreign.upper]))
    lo, hi = parse(bounds)
    if lo.size != foreign.lower.size:
        raise ValueError(f"bounds have {lo.size} entries but the {foreign.source} problem {foreign.name} "
                         f"has dimension {foreign.lower.size}")
    return lo, hi


def _arr(v: Any, what: str, name: str) -> np.ndarray:
    try:
        raw = np.asarray(v)
    except (TypeError, ValueError):
        raw = None
    if raw is None or raw.dtype.kind not in "iuf":
        raise ValueError(f"{name}: {what} must be real numbers, got {v!r}")
    return raw.astype(float).reshape(-1)


def _pair(lo: Any, hi: Any, lo_name: str, hi_name: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    """The two bound arrays of a problem object, of one length."""
    lo_a, hi_a = _arr(lo, lo_name, name), _arr(hi, hi_name, name)
    if lo_a.size != hi_a.size:
        raise ValueError(f"{name}: {lo_name} has {lo_a.size} entries but {hi_name} has {hi_a.size}; "
                         "both bounds need one entry per variable")
    return lo_a, hi_a


def _bound_arrays(owner: Any, lo_name: str, hi_name: str, name: str,
                  prefix: str = "") -> tuple[np.ndarray, np.ndarray]:
    return _pair(getattr(owner, lo_name), getattr(owner, hi_name), prefix + lo_name, prefix + hi_name, name)


def _check_dim(lo: np.ndarray, hi: np.ndarray, n: int, what: str, name: str) -> None:
    if lo.size != n:
        raise ValueError(f"{name}: {what} = {n} but the bounds have {lo.size} entries")


def _ioh_batch(obj: Any, label: str) -> Callable[[np.ndarray], np.ndarray]:
    def batch(X: np.ndarray) -> np.ndarray:
        return _core.objective_values(obj(X), len(X), f"{label} returned")

    return batch


def _returned(values: Any, n: int, received: str, convention: str) -> np.ndarray:
    """``values`` by the one rule of batch objectives (:func:`miso_cpp._core.objective_values`),
    with what the objective received and its convention in the message."""
    try:
        return _core.objective_values(values, n, "returned")
    except ValueError as exc:
        raise ValueError(f"the objective received {received} and {exc} ({convention})") from None


def checked_vectorized(fun: Callable[[np.ndarray], Any]) -> Callable[[np.ndarray], np.ndarray]:
    """A ``vectorized=True`` callable seen row-wise: the core passes (N, D), ``fun`` gets (D, N) as in scipy."""

    def batch(X: np.ndarray) -> np.ndarray:
        n, d = X.shape
        return _returned(fun(X.T), n, f"an array of shape (D, S) = ({d}, {n})",
                         "vectorized=True passes one column per point, as scipy does")

    batch.__name__ = getattr(fun, "__name__", "function")
    return batch


def checked_batch(evaluate_batch: Callable[[np.ndarray], Any]) -> Callable[[np.ndarray], np.ndarray]:
    """A problem object's ``evaluate_batch``, whose (N, D) input has one row per point."""

    def batch(X: np.ndarray) -> np.ndarray:
        n, d = X.shape
        return _returned(evaluate_batch(X), n, f"an array of shape (N, D) = ({n}, {d})",
                         "evaluate_batch gets one row per point")

    return batch
