"""Constraints in scipy's forms, as the core's inequality constraints g(x) <= 0.

:func:`miso_cpp.minimize` and :class:`miso_cpp.Optimizer` take ``constraints=`` as
``scipy.optimize.minimize`` and ``differential_evolution`` do: a
:class:`scipy.optimize.NonlinearConstraint` (``lb <= fun(x) <= ub``, vector-valued), a
:class:`scipy.optimize.LinearConstraint` (``lb <= A x <= ub``), the dict form
``{"type": "ineq" | "eq", "fun": fun, "args": (...)}`` (scipy's sign: ``ineq`` means
``fun(x) >= 0``), or a list of them. :class:`ConstraintSet` turns them into the rows g_k(x) <= 0
every constraint handler works on, component by component in the order given:

- a finite lower bound ``lb_i`` gives ``lb_i - c_i(x)``, a finite upper bound ``ub_i`` gives
  ``c_i(x) - ub_i`` (a component with both gives both rows, lower first; one with neither none);
- an equality (``lb_i == ub_i``, or ``"type": "eq"``) gives ``|c_i(x) - lb_i| - equality_tol``: it
  counts as satisfied within the band ``equality_tol`` (default :data:`EQUALITY_TOL`, settable as
  ``options={"equality_tol": ...}``), since a population method never hits ``c_i(x) = lb_i`` exactly.

So ``NonlinearConstraint(g, -numpy.inf, 0)`` passes ``g`` through unchanged, bit for bit. With
``vectorized=True`` every constraint function gets a (D, S) array, one column per point, and
returns (M, S) (or (S,) when M = 1), as in scipy's ``differential_evolution``. docs/constraints.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ._scipy_optimize import is_instance

__all__ = ["EQUALITY_TOL", "ConstraintSet", "constraint_set"]

#: The default half-width δ of the band ``|h(x)| <= δ`` within which an equality ``h(x) = 0`` counts as met:
#: the value the CEC constrained benchmarks (2006, 2010, 2017, 2020) use.
EQUALITY_TOL = 1e-4

_DICT_KEYS = ("type", "fun", "jac", "args")


def _real_values(values: Any, label: str) -> np.ndarray:
    """``values`` as a float array, refusing what is not real numbers (as the objective's values)."""
    raw = np.asarray(values)
    if raw.dtype.kind not in "iuf":
        what = "an array" if isinstance(values, np.ndarray) else type(values).__name__
        raise ValueError(f"{label} returned {what} of dtype {raw.dtype}; expected real numbers (float or int)")
    return raw.astype(float, copy=False)


class _Part:
    """One constraint as given: c(x) with bounds lb <= c(x) <= ub on its M components."""

    def __init__(self, label: str, fun: Callable[..., Any], lb: Any, ub: Any, args: tuple[Any, ...] = ()):
        self.label = label
        self.fun = fun
        self.args = args
        self.lb_given, self.ub_given = lb, ub
        self.m = 0

    def values(self, x: np.ndarray) -> Any:
        return self.fun(x, *self.args)

    def size_from(self, c: np.ndarray, vectorized: bool) -> None:
        """M from the values at the probe point (one point, or one column when vectorised)."""
        if vectorized:
            if c.ndim == 2 and c.shape[1] == 1:
                m = c.shape[0]
            elif c.ndim <= 1:
                m = c.size
            else:
                raise ValueError(f"{self.label} returned an array of shape {c.shape} for a (D, 1) array; expected "
                                 "(M, 1) (vectorized=True: one column per point)")
        else:
            if c.ndim > 1:
                raise ValueError(f"{self.label} returned an array of shape {c.shape} for one point; expected a "
                                 "number or a 1-D array of M values")
            m = c.size
        if m == 0:
            raise ValueError(f"{self.label} returned no values")
        lb = self._bound(self.lb_given, m, "lb")
        ub = self._bound(self.ub_given, m, "ub")
        bad = np.flatnonzero(lb > ub)
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"{self.label}: lb[{i}] = {float(lb[i])!r} > ub[{i}] = {float(ub[i])!r}")
        infinite_eq = np.flatnonzero((lb == ub) & np.isinf(lb))
        if infinite_eq.size:
            i = int(infinite_eq[0])
            raise ValueError(f"{self.label}: lb[{i}] = ub[{i}] = {float(lb[i])!r} can never hold")
        self.m, self.lb, self.ub = m, lb, ub

    def _bound(self, value: Any, m: int, name: str) -> np.ndarray:
        try:
            b = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{self.label}: {name} must be real numbers, got {value!r}") from None
        if b.ndim == 0:
            b = np.full(m, float(b))
        b = b.reshape(-1)
        if b.size != m:
            raise ValueError(f"{self.label}: {name} has {b.size} entries but the constraint returned {m} values")
        if np.isnan(b).any():
            raise ValueError(f"{self.label}: {name} contains NaN")
        return b


class _Linear:
    """x -> A x for a (D,) point or a (D, S) array (a class, so that an Optimizer with it pickles)."""

    def __init__(self, A: Any):
        self.A = np.atleast_2d(np.asarray(A, dtype=float))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.A @ x


def _parts(constraints: Any) -> list[_Part]:
    items = list(constraints) if isinstance(constraints, (list, tuple)) else [constraints]
    parts = []
    for i, c in enumerate(items):
        where = f"constraints[{i}]" if isinstance(constraints, (list, tuple)) else "constraints"
        if is_instance(c, "NonlinearConstraint"):
            if not callable(c.fun):
                raise ValueError(f"{where} (NonlinearConstraint): fun must be callable, got {c.fun!r}")
            parts.append(_Part(f"{where} (NonlinearConstraint)", c.fun, c.lb, c.ub))
        elif is_instance(c, "LinearConstraint"):
            A = c.A.toarray() if hasattr(c.A, "toarray") else np.asarray(c.A, dtype=float)
            parts.append(_Part(f"{where} (LinearConstraint)", _Linear(A), c.lb, c.ub))
        elif isinstance(c, dict):
            unknown = [k for k in c if k not in _DICT_KEYS]
            if unknown:
                raise ValueError(f"{where}: unknown key {unknown[0]!r}; a constraint dict has the keys "
                                 f"{', '.join(_DICT_KEYS)} (jac is not used)")
            kind = c.get("type")
            if kind not in ("ineq", "eq"):
                raise ValueError(f"{where}: 'type' must be 'ineq' (fun(x) >= 0) or 'eq' (fun(x) == 0), got {kind!r}")
            fun = c.get("fun")
            if not callable(fun):
                raise ValueError(f"{where} ({kind}): 'fun' must be callable, got {fun!r}")
            args = c.get("args", ())
            args = args if isinstance(args, tuple) else (args,)
            lb, ub = (0.0, math.inf) if kind == "ineq" else (0.0, 0.0)
            parts.append(_Part(f"{where} ({kind})", fun, lb, ub, args))
        else:
            raise ValueError(f"{where} must be a scipy.optimize.NonlinearConstraint, a LinearConstraint or a dict "
                             f"{{'type': 'ineq' | 'eq', 'fun': ...}}, got {type(c).__name__}")
    return parts


class ConstraintSet:
    """Constraints in scipy's forms as the rows g(x) <= 0 of the core (see the module's docstring).

    Each constraint function is called once at the centre of the box, to learn its number of
    components and check its values, before any evaluation of the run (scipy's
    ``differential_evolution`` does the same at x0). Values that are not real numbers, or of the
    wrong shape, are a ValueError naming the constraint; an exception raised by a constraint
    function propagates.
    """

    def __init__(self, constraints: Any, lower: np.ndarray, upper: np.ndarray, *, vectorized: bool = False,
                 equality_tol: float = EQUALITY_TOL):
        if not (isinstance(equality_tol, (int, float, np.integer, np.floating)) and not isinstance(equality_tol, bool)
                and math.isfinite(equality_tol) and equality_tol >= 0):
            raise ValueError(f"equality_tol must be a real number in [0, inf), got {equality_tol!r}")
        self.vectorized = bool(vectorized)
        self.equality_tol = float(equality_tol)
        self.dim = int(np.size(lower))
        self._parts = _parts(constraints)
        centre = (np.asarray(lower, dtype=float) + np.asarray(upper, dtype=float)) / 2.0
        probe = centre[:, None] if self.vectorized else centre
        for p in self._parts:
            p.size_from(_real_values(p.values(probe.copy()), p.label), self.vectorized)
        # The rows of g, component by component: which component, and sign * c + offset, or
        # |c - offset| - equality_tol for an equality.
        n = 0
        for p in self._parts:
            rows: list[tuple[int, float, float, bool]] = []
            for i in range(p.m):
                if p.lb[i] == p.ub[i]:
                    rows.append((i, 1.0, p.lb[i], True))
                    continue
                if p.lb[i] > -math.inf:
                    rows.append((i, -1.0, p.lb[i], False))
                if p.ub[i] < math.inf:
                    rows.append((i, 1.0, -p.ub[i], False))
            p.sel = np.array([r[0] for r in rows], dtype=np.intp)
            p.sign = np.array([r[1] for r in rows], dtype=float)
            p.offset = np.array([r[2] for r in rows], dtype=float)
            p.is_eq = np.array([r[3] for r in rows], dtype=bool)
            n += len(rows)
        self.n = n

    def _g(self, p: _Part, c: np.ndarray) -> np.ndarray:
        """The part's rows from its values c: (M,) for a point or (M, S) for S points."""
        csel = c[p.sel]
        sign = p.sign.reshape((-1,) + (1,) * (c.ndim - 1))
        offset = p.offset.reshape(sign.shape)
        is_eq = p.is_eq.reshape(sign.shape)
        # sign * c + offset: lb - c and c - ub, exactly (negation is exact).
        return np.where(is_eq, np.abs(csel - offset) - self.equality_tol, sign * csel + offset)

    def point(self, x: np.ndarray) -> np.ndarray:
        """g(x), shape (n,), for one point x of shape (D,)."""
        if self.vectorized:
            return self.batch(np.asarray(x, dtype=float).reshape(1, -1))[0]
        out = []
        for p in self._parts:
            c = _real_values(p.values(np.array(x, dtype=float)), p.label).reshape(-1)
            if c.size != p.m:
                raise ValueError(f"{p.label} returned {c.size} values; it returned {p.m} at the first point")
            out.append(self._g(p, c))
        return np.concatenate(out) if out else np.empty(0)

    def batch(self, X: np.ndarray) -> np.ndarray:
        """g of every row of X (N, D), shape (N, n)."""
        X = np.asarray(X, dtype=float)
        if not self.vectorized:
            return np.array([self.point(x) for x in X]).reshape(X.shape[0], self.n)
        S = X.shape[0]
        out = []
        for p in self._parts:
            c = _real_values(p.values(np.ascontiguousarray(X.T)), p.label)
            if c.shape != (p.m, S):
                if c.ndim == 1 and ((p.m == 1 and c.size == S) or (S == 1 and c.size == p.m)):
                    c = c.reshape(p.m, S)
                else:
                    raise ValueError(f"{p.label} returned an array of shape {c.shape} for a (D, S) = "
                                     f"({X.shape[1]}, {S}) array; expected ({p.m}, {S}) (vectorized=True: one "
                                     "column per point)")
            out.append(self._g(p, c))
        return np.concatenate(out, axis=0).T.copy() if out else np.empty((S, 0))

    def __repr__(self) -> str:
        return f"<ConstraintSet: {len(self._parts)} constraints, {self.n} rows g(x) <= 0>"


def constraint_set(constraints: Any, lower: np.ndarray, upper: np.ndarray, *, vectorized: bool = False,
                   equality_tol: float | None = None) -> ConstraintSet | None:
    """The :class:`ConstraintSet` of ``constraints`` (None, or an empty list: none)."""
    if constraints is None or (isinstance(constraints, (list, tuple)) and len(constraints) == 0):
        if equality_tol is not None:
            raise ValueError("options['equality_tol'] is set but there are no constraints= to apply it to")
        return None
    return ConstraintSet(constraints, lower, upper, vectorized=vectorized,
                         equality_tol=EQUALITY_TOL if equality_tol is None else equality_tol)

