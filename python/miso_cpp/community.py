"""The community's implementations beside ours: pycma's CMA-ES and nevergrad's optimizers as methods.

When the packages are installed (``pip install 'miso_cpp[community]'``, or ``[pycma]``/``[nevergrad]``),
:func:`register_installed` (called on ``import miso_cpp``) registers, through
:func:`miso_cpp.register_method` like any plugin:

- ``pycma:CMA-ES``: pycma's ``CMAEvolutionStrategy``, one run, ended by pycma's own termination
  criteria (the library's run then ends with status SUCCESS);
- ``pycma:IPOP-CMA-ES``: the same with IPOP restarts as pycma's ``cma.fmin2(..., restarts=...,
  incpopsize=2)`` makes them: whenever a termination criterion other than the budget fires, a new
  run from a new uniform start with the population multiplied by ``incpopsize``;
- ``nevergrad:NGOpt``, ``nevergrad:TwoPointsDE``, ``nevergrad:CMA``, ``nevergrad:PSO``: nevergrad's
  optimizers of those names on an ``ng.p.Array`` bounded by the box.

Both get the same start as our ``CMAES``: a uniform random mean in the box (pycma's x0) and sigma0 =
0.3 of each coordinate's range (pycma's ``CMA_stds = ub - lb``), pycma's default ``BoundTransform``.
Both are told the run's evaluation budget (pycma's ``maxfevals``, nevergrad's ``budget``); the
library cuts the last batch at it anyway. Neither package is imported before its first run.

Seeding: pycma through its ``seed`` option, nevergrad through its parametrization's
``random_state``, both drawn from the run's generator, so a seed fixes the run. Both packages draw
from numpy's *global* random state (pycma's sampling always, nevergrad's when it runs pycma inside),
which threads running in parallel would share: each search therefore keeps its own global state and
swaps it in, under a lock, for every call into the package (``_OwnGlobalRandom``), so the bits do not
depend on the executor or the number of workers.
"""

from __future__ import annotations

import importlib.util
import threading
from typing import Any

import numpy as np

from .plugins import is_plugin, register_method

__all__ = ["NEVERGRAD_OPTIMIZERS", "PYCMA_METHODS", "register_installed"]

#: Initial step size as a fraction of each coordinate's range: our CMAES's default (docs/algorithms/cmaes.md).
SIGMA0 = 0.3

_global_random_lock = threading.Lock()


class _OwnGlobalRandom:
    """A private copy of numpy's global random state, swapped in for the duration of a ``with``."""

    def __init__(self, seed: int) -> None:
        self._state = np.random.RandomState(seed).get_state()
        self._saved: Any = None

    def __enter__(self) -> "_OwnGlobalRandom":
        _global_random_lock.acquire()
        self._saved = np.random.get_state()
        np.random.set_state(self._state)
        return self

    def __exit__(self, *exc: Any) -> None:
        self._state = np.random.get_state()
        np.random.set_state(self._saved)
        self._saved = None
        _global_random_lock.release()


def _seed(rng: np.random.Generator) -> int:
    return int(rng.integers(1, 2**31 - 1))  # pycma reads 0 and None as "seed from the clock"


class _Pycma:
    """pycma's CMAEvolutionStrategy inside the library's run; ``restarts`` makes it IPOP-CMA-ES."""

    restarts = False

    def __init__(self, bounds: np.ndarray, rng: np.random.Generator, *, sigma0: float = SIGMA0, popsize: int = 0,
                 incpopsize: float = 2.0, budget: int | None = None) -> None:
        import cma

        self._cma = cma
        self.lo, self.hi = bounds[:, 0].copy(), bounds[:, 1].copy()
        self.rng, self.sigma0, self.incpopsize, self.budget = rng, float(sigma0), float(incpopsize), budget
        self.random = _OwnGlobalRandom(_seed(rng))
        self.used = 0
        self.finished = False
        self.es = self._start(int(popsize) or None)

    def _start(self, popsize: int | None) -> Any:
        opts: dict[str, Any] = {
            "bounds": [self.lo.tolist(), self.hi.tolist()],
            "CMA_stds": (self.hi - self.lo).tolist(),
            "seed": _seed(self.rng),
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        if self.budget is not None:
            opts["maxfevals"] = max(1, self.budget - self.used)
        if popsize:
            opts["popsize"] = popsize
        x0 = self.rng.uniform(self.lo, self.hi)
        with self.random:
            return self._cma.CMAEvolutionStrategy(x0, self.sigma0, opts)

    def _stopped(self) -> bool:
        with self.random:
            why = self.es.stop()
        return bool(why)

    def ask(self) -> list[np.ndarray]:
        if self._stopped():
            # Only IPOP gets here (done ends the plain run first): the next run, a larger population.
            self.es = self._start(int(np.ceil(self.es.popsize * self.incpopsize - 1e-9)))
        with self.random:
            return self.es.ask()

    def tell(self, X: list[np.ndarray], f: np.ndarray) -> None:
        self.used += len(X)
        with self.random:
            self.es.tell(X, [float(v) for v in f])

    @property
    def done(self) -> bool:
        return not self.restarts and self._stopped()


class PycmaCMAES(_Pycma):
    """pycma's CMA-ES (CMAEvolutionStrategy), one run."""


class PycmaIPOP(_Pycma):
    """pycma's CMA-ES with IPOP restarts."""

    restarts = True


class _Nevergrad:
    """A nevergrad optimizer (``optimizer``: its registry name) on the box."""

    optimizer = ""

    def __init__(self, bounds: np.ndarray, rng: np.random.Generator, *, batch: int = 1,
                 budget: int | None = None) -> None:
        if budget is None and self.optimizer == "NGOpt":
            raise ValueError("nevergrad's NGOpt chooses its algorithm from the evaluation budget, and this run has "
                             "none: give max_evals")
        import nevergrad as ng

        lo, hi = bounds[:, 0], bounds[:, 1]
        self.random = _OwnGlobalRandom(_seed(rng))
        param = ng.p.Array(init=(lo + hi) / 2.0).set_bounds(lo, hi)
        param.random_state = np.random.RandomState(_seed(rng))
        self.batch = int(batch)
        with self.random:
            self.opt = ng.optimizers.registry[self.optimizer](parametrization=param, budget=budget,
                                                              num_workers=self.batch)
        self.candidates: list[Any] = []

    def ask(self) -> np.ndarray:
        with self.random:
            before = _messaging_threads()
            try:
                self.candidates = [self.opt.ask() for _ in range(self.batch)]
            except BaseException:
                _stop_threads(self.opt, before)
                raise
        return np.array([c.value for c in self.candidates], dtype=float)

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        with self.random:
            before = _messaging_threads()
            try:
                for c, v in zip(self.candidates, f):
                    self.opt.tell(c, float(v))
            except BaseException:
                _stop_threads(self.opt, before)
                raise


def _messaging_threads() -> set[Any]:
    """The running threads of nevergrad's recast optimizers."""
    return {t for t in threading.enumerate() if type(t).__name__ == "_MessagingThread"
            and type(t).__module__.startswith("nevergrad.")}


def _stop_threads(optimizer: Any, before: set[Any]) -> None:
    """After an error in a call into ``optimizer``: stop the threads of its recast optimizers, those
    of the optimizers inside it (a portfolio's) and those started during the call (``before``: the ones
    running before it) by optimizers it made for itself, such as a meta-model's inner search.

    nevergrad runs a recast optimizer in a thread of its own, not a daemon, stopped when the optimizer
    is garbage-collected. After an error the traceback keeps the optimizer alive, and its thread,
    waiting for an answer, would keep the interpreter from exiting. Calls into nevergrad are made under
    one lock (:class:`_OwnGlobalRandom`), so the threads started meanwhile are this call's."""
    threads = _messaging_threads() - before
    seen: set[int] = set()
    todo = [optimizer]
    while todo:
        obj = todo.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        inner = getattr(obj, "_thread", None) if type(obj).__name__ == "MessagingThread" else None
        if inner is not None:
            threads.add(inner)
        elif isinstance(obj, (list, tuple)):
            todo.extend(obj)
        elif isinstance(obj, dict):
            todo.extend(obj.values())
        elif type(obj).__module__.startswith("nevergrad.optimization") and hasattr(obj, "__dict__"):
            todo.extend(vars(obj).values())
    for thread in threads:
        thread.stop()


class NevergradNGOpt(_Nevergrad):
    optimizer = "NGOpt"


class NevergradTwoPointsDE(_Nevergrad):
    optimizer = "TwoPointsDE"


class NevergradCMA(_Nevergrad):
    optimizer = "CMA"


class NevergradPSO(_Nevergrad):
    optimizer = "PSO"


_PYCMA_PARAMS = {
    "sigma0": {"default": SIGMA0, "min": 1e-12, "max": 10.0,
               "doc": "initial step size as a fraction of each coordinate's range (pycma's CMA_stds = ub - lb)"},
    "popsize": {"default": 0, "min": 0, "max": 1_000_000,
                "doc": "the (first) population size; 0 = pycma's default 4 + floor(3 ln D)"},
}
_IPOP_PARAMS = dict(_PYCMA_PARAMS, incpopsize={"default": 2.0, "min": 1.0, "max": 100.0,
                                               "doc": "factor of the population size at each restart"})
_NEVERGRAD_PARAMS = {"batch": {"default": 1, "min": 1, "max": 100_000,
                               "doc": "points asked per iteration (nevergrad's num_workers)"}}

#: name -> (factory, parameters, doc)
PYCMA_METHODS: dict[str, tuple[Any, dict[str, Any], str]] = {
    "pycma:CMA-ES": (PycmaCMAES, _PYCMA_PARAMS,
                     "pycma's CMA-ES (CMAEvolutionStrategy), ended by its termination criteria"),
    "pycma:IPOP-CMA-ES": (PycmaIPOP, _IPOP_PARAMS,
                          "pycma's CMA-ES with IPOP restarts (population x incpopsize at each restart)"),
}
NEVERGRAD_OPTIMIZERS: dict[str, tuple[Any, dict[str, Any], str]] = {
    f"nevergrad:{cls.optimizer}": (cls, _NEVERGRAD_PARAMS, f"nevergrad's {cls.optimizer} optimizer")
    for cls in (NevergradNGOpt, NevergradTwoPointsDE, NevergradCMA, NevergradPSO)
}


def register_installed() -> list[str]:
    """Register the methods of the packages that are installed (without importing them); returns their names."""
    out = []
    for package, table in (("cma", PYCMA_METHODS), ("nevergrad", NEVERGRAD_OPTIMIZERS)):
        if importlib.util.find_spec(package) is None:
            continue
        for name, (factory, params, doc) in table.items():
            if not is_plugin(name):
                register_method(name, factory, params=params, doc=doc, tags=("community",))
            out.append(name)
    return out
