"""``Optimizer``: any registered method driven by ask/tell from the caller's own loop.

>>> opt = Optimizer("MISO", [(-5, 5)] * 3, seed=1, max_iter=20)
>>> while not opt.done:
...     X = opt.ask()                       # (k, D): the points the algorithm needs next
...     opt.tell(X, (X ** 2).sum(axis=1))   # their values, in the same order
>>> res = opt.result                        # the OptimizeResult minimize would return

The C++ ``miso::AskTell`` runs the unchanged algorithm (the one run loop, budget, history, polish)
on a worker thread whose evaluations are round trips to ``ask``/``tell``; with the same seed the
result is bit-identical to :func:`miso_cpp.minimize`. See docs/ask-tell.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core, adapters
from ._scipy_optimize import OptimizeResult as make_result
from ._scipy_optimize import is_instance
from .constraints import constraint_set
from .handlers import ConstraintHandler
from ._arguments import (bounds_arrays, check_flag, check_run_args, optimize_result, run_options,
                         split_equality_tol)
from .registry import DEFAULT_METHOD, RUN_DEFAULTS

if TYPE_CHECKING:
    from scipy.optimize import OptimizeResult

__all__ = ["Optimizer"]


def _problem_description(bounds: Any, n_constraints: int | None) -> dict[str, Any]:
    """Bounds, constraint count, integer variables and tolerance: from a problem object or given."""
    desc: dict[str, Any] = {"n_ineq": 0, "integer_variables": [], "feasibility_tolerance": 0.0, "name": "ask_tell"}
    obj = bounds
    if isinstance(obj, _core.Problem) or (
        hasattr(obj, "lower") and hasattr(obj, "upper") and not isinstance(obj, (Sequence, np.ndarray)) and not is_instance(obj, "Bounds")
    ):
        lo, hi = bounds_arrays(np.column_stack([np.asarray(obj.lower, float), np.asarray(obj.upper, float)]))
        desc["n_ineq"] = int(getattr(obj, "n_ineq", 0) or 0)
        desc["integer_variables"] = [int(i) for i in getattr(obj, "integer_variables", []) or []]
        desc["feasibility_tolerance"] = float(getattr(obj, "feasibility_tolerance", 0.0) or 0.0)
        desc["name"] = str(getattr(obj, "name", type(obj).__name__))
    else:
        foreign = adapters.adapt(obj) if not (isinstance(obj, (Sequence, np.ndarray)) or is_instance(obj, "Bounds")) else None
        if foreign is not None:
            lo, hi = adapters.bounds_for(foreign, None, bounds_arrays)
            desc["name"] = foreign.name
        else:
            lo, hi = bounds_arrays(obj)
    if n_constraints is not None:
        if isinstance(n_constraints, bool) or not isinstance(n_constraints, (int, np.integer)) or n_constraints < 0:
            raise ValueError(f"n_constraints must be an integer >= 0, got {n_constraints!r}")
        desc["n_ineq"] = int(n_constraints)
    desc["lower"], desc["upper"] = lo, hi
    return desc


class Optimizer:
    """A registered method driven by ``ask()`` / ``tell()``.

    Parameters
    ----------
    method
        A name from :func:`miso_cpp.methods` (case-insensitive).
    bounds
        What :func:`miso_cpp.minimize` accepts as bounds, or a problem object whose bounds, constraint
        count (``n_ineq``), integer variables and ``feasibility_tolerance`` are used (the object itself
        is never evaluated: you tell its values).
    n_constraints
        Number of inequality constraints g(x) <= 0 whose values you pass to :meth:`tell` (default: the
        problem object's ``n_ineq``, else 0).
    constraints
        Instead of telling g: constraints in scipy's forms, as in :func:`miso_cpp.minimize`, which
        :meth:`tell` evaluates at the told points (you tell f only).
    vectorized
        With ``constraints``: their functions take a (D, S) array and return (M, S), as with
        ``minimize(vectorized=True)``.
    pop_size, max_iter, max_evals, seed, polish, options, init, x0, sigma0, stopval, max_time, constraint_handling, record_diagnostics, record_positions
        As in :func:`miso_cpp.minimize`, with the same validation and budget rule (``max_evals`` alone
        is the budget; neither: T = 500). With ``stopval`` or ``max_time`` a whole asked batch counts
        before they stop the run (as for a vectorized objective in ``minimize``).

    Attributes
    ----------
    done
        True once the run has ended; :attr:`result` is then available.
    best
        The best point told so far (any time after the first tell): x, fun, nfev, violation, feasible.
    result
        The :class:`scipy.optimize.OptimizeResult` :func:`miso_cpp.minimize` returns.

    Notes
    -----
    An ``Optimizer`` can be pickled or copied at any point (checkpoint/resume): the state is the
    constructor's arguments and every told batch, and unpickling replays them through the
    deterministic algorithm, ending at the same pending ``ask``.
    """

    def __init__(
        self,
        method: str = DEFAULT_METHOD,
        bounds: Any = None,
        *,
        n_constraints: int | None = None,
        constraints: Any = None,
        vectorized: bool = False,
        pop_size: int = RUN_DEFAULTS["pop_size"],
        max_iter: int | None = None,
        max_evals: int | None = None,
        seed: int | np.random.Generator | None = None,
        polish: bool = False,
        options: dict[str, Any] | None = None,
        init: Any = None,
        x0: Any = None,
        sigma0: float | None = None,
        stopval: float | None = None,
        max_time: float | None = None,
        constraint_handling: str | dict[str, Any] | ConstraintHandler = RUN_DEFAULTS["constraint_handling"],
        record_diagnostics: bool = False,
        record_positions: bool = False,
    ) -> None:
        if bounds is None:
            raise ValueError("bounds are required: (low, high) pairs, scipy.optimize.Bounds or a problem object")
        name = check_run_args(method, pop_size, max_iter, max_evals, stopval, constraint_handling)
        desc = _problem_description(bounds, n_constraints)
        options, equality_tol = split_equality_tol(options, constraints)
        cs = constraint_set(constraints, desc["lower"], desc["upper"],
                            vectorized=check_flag("vectorized", vectorized), equality_tol=equality_tol)
        if cs is not None:
            if n_constraints is not None or desc["n_ineq"]:
                raise ValueError("constraints= and n_constraints (or a problem object's n_ineq) are both given: with "
                                 "constraints= the Optimizer evaluates g itself; give one of them")
            desc["n_ineq"] = cs.n
        run_opts = run_options(
            desc["lower"].size, bounds if hasattr(bounds, "initial_population") else None, name=name,
            pop_size=pop_size,
            max_iter=max_iter, max_evals=max_evals, seed=seed, polish=polish, options=options, init=init,
            stopval=stopval, max_time=max_time, constraint_handling=constraint_handling,
            record_diagnostics=record_diagnostics, record_positions=record_positions, x0=x0, sigma0=sigma0,
            lower=desc["lower"], upper=desc["upper"],
        )
        self._setup(name, desc, run_opts, cs)

    def _setup(self, name: str, desc: dict[str, Any], run_opts: dict[str, Any], constraints: Any = None) -> None:
        self._method = name
        self._desc = desc
        self._run_opts = run_opts
        self._constraints = constraints
        self._told: list[tuple[np.ndarray, np.ndarray, np.ndarray | None]] = []
        self._result: OptimizeResult | None = None
        self._stopped = False
        self._core = _core.AskTell(name, desc["lower"], desc["upper"], desc["n_ineq"], desc["integer_variables"],
                                   desc["feasibility_tolerance"], desc["name"], run_opts)

    # -- the loop ---------------------------------------------------------------------------------

    @property
    def dim(self) -> int:
        return int(self._desc["lower"].size)

    @property
    def n_constraints(self) -> int:
        return int(self._desc["n_ineq"])

    @property
    def method(self) -> str:
        return self._method

    @property
    def seed(self) -> int:
        return int(self._run_opts["seed"])

    @property
    def done(self) -> bool:
        return bool(self._core.done)

    @property
    def nfev(self) -> int:
        """Evaluations told so far."""
        return int(self._core.told)

    def ask(self) -> np.ndarray:
        """The points to evaluate next, a (k, D) array (k = 0 once done); asking again returns the same."""
        X = self._core.ask()
        return X if X.shape[0] else np.empty((0, self.dim))

    def tell(self, X: Any, f: Any, g: Any = None) -> None:
        """The values of the asked points.

        ``X``: the (k, D) array :meth:`ask` returned; ``f``: (k,) objective values (NaN ranks last and
        inf is a value, as in :func:`minimize`); ``g``: (k, n_constraints) constraint values, g <= 0
        feasible (required exactly when the problem has constraints).
        """
        if self._core.done:
            raise ValueError("tell(): the run is done; nothing was asked (see .result)")
        pending = self._core.ask()
        k, d = pending.shape
        Xa = np.asarray(X, dtype=float)
        if Xa.shape != (k, d):
            if self._told and Xa.shape == self._told[-1][0].shape and np.array_equal(Xa, self._told[-1][0]):
                raise ValueError("tell(): these points were already told; tell each ask() once")
            raise ValueError(f"tell(): X has shape {Xa.shape} but ask() returned shape {(k, d)} (one row per point)")
        if self._constraints is not None:
            if g is not None:
                raise ValueError("tell(): g given, but the Optimizer evaluates the constraints= itself; tell X and f")
            g = self._constraints.batch(Xa) if k else np.empty((0, self.n_constraints))
        fa = _core.objective_values(f, k, "tell(): f is")  # the rule of minimize's objectives
        m = self.n_constraints
        ga = None
        if m > 0:
            if g is None:
                raise ValueError(f"tell(): this problem has {m} constraints; pass g with shape ({k}, {m})")
            ga = np.asarray(g)
            ga = _core.objective_values(ga.reshape(-1), ga.size, "tell(): g is").reshape(ga.shape)
            if ga.shape == (k,) and m == 1:
                ga = ga.reshape(k, 1)
            if ga.shape != (k, m):
                raise ValueError(f"tell(): g has shape {ga.shape}; expected ({k}, {m}) (one row per point)")
        elif g is not None and np.size(g) > 0:
            raise ValueError("tell(): g given, but the problem has no constraints (set n_constraints)")
        self._core.tell(Xa, fa, ga)
        self._told.append((pending.copy(), fa.copy(), None if ga is None else ga.copy()))

    def stop(self) -> None:
        """Ends the run now (status FORCED_STOP unless it had already ended); the result keeps the best point."""
        self._stopped = True
        self._core.stop()

    @property
    def best(self) -> OptimizeResult:
        """The best point told so far: ``x``, ``fun``, ``nfev`` (evaluations told), ``violation`` and
        ``feasible``, ranked as the result ranks them (the constraint handler's order); once
        :attr:`done`, the result's own. Available after the first :meth:`tell` (ValueError before)."""
        raw = self._core.best()
        if raw is None:
            raise ValueError("best: nothing has been told yet; tell() the values of the first ask()")
        return make_result(**raw)

    @property
    def result(self) -> OptimizeResult:
        """The :class:`scipy.optimize.OptimizeResult` of the run, once :attr:`done` (else ValueError)."""
        if self._result is None:
            if not self._core.done:
                raise ValueError("result: the run is not done; keep asking and telling, or call stop() "
                                 "(.best is the best point so far)")
            self._result = optimize_result(self._core.result(), self._method)
        return self._result

    # -- checkpoint / resume ----------------------------------------------------------------------

    def __getstate__(self) -> dict[str, Any]:
        return {"method": self._method, "desc": self._desc, "run_opts": self._run_opts, "told": self._told,
                "stopped": self._stopped, "constraints": self._constraints}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._setup(state["method"], state["desc"], state["run_opts"], state.get("constraints"))
        for i, (X, f, g) in enumerate(state["told"]):
            pending = self._core.ask()
            if self._core.done or not np.array_equal(pending, X):
                raise ValueError(
                    f"cannot resume: replaying told batch {i} of {len(state['told'])}, the algorithm asked for other "
                    "points (a different miso_cpp build or platform, or a max_time that stopped the replay)"
                )
            self.tell(X, f, g if self._constraints is None else None)
        if state.get("stopped"):
            self.stop()

    def __repr__(self) -> str:
        state = "done" if self.done else f"{self.nfev} evaluations told, {self._core.ask().shape[0]} points asked"
        return f"<miso_cpp.Optimizer {self._method} dim={self.dim}: {state}>"

