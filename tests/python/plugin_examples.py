"""Plugin methods for test_plugins.py, registered on import (as ``--plugin plugin_examples`` does).

Module-level factories, so that the grid's worker processes can register them too.
"""

from __future__ import annotations

import numpy as np

import miso_cpp


class OnePlusOneES:
    """A (1+1)-ES with the 1/5th success rule, asking ``batch`` mutants of the parent at a time."""

    def __init__(self, bounds, rng, sigma=0.3, batch=1, budget=None):
        self.lo, self.hi, self.rng, self.batch = bounds[:, 0], bounds[:, 1], rng, batch
        self.x = rng.uniform(self.lo, self.hi)
        self.fx = np.inf
        self.sigma = sigma * (self.hi - self.lo)
        self.budget = budget

    def ask(self):
        return self.x + self.sigma * self.rng.standard_normal((self.batch, self.x.size))

    def tell(self, X, f):
        i = int(np.argmin(f))
        success = f[i] < self.fx
        if success:
            self.x, self.fx = np.clip(X[i], self.lo, self.hi), float(f[i])
        self.sigma *= np.exp((1.0 if success else -0.25) / 3.0)


class Greedy:
    """Asks far more points than any budget in the tests, some outside the box."""

    def __init__(self, bounds, rng):
        self.lo, self.hi, self.rng = bounds[:, 0], bounds[:, 1], rng

    def ask(self):
        width = self.hi - self.lo
        return self.rng.uniform(self.lo - width, self.hi + width, size=(64, self.lo.size))

    def tell(self, X, f):
        pass


ES_PARAMS = {
    "sigma": {"default": 0.3, "min": 1e-9, "max": 10.0, "doc": "initial step as a fraction of the range"},
    "batch": {"default": 1, "min": 1, "max": 1000, "doc": "mutants per iteration"},
}

miso_cpp.register_method("test:ES", OnePlusOneES, params=ES_PARAMS, doc="a (1+1)-ES with the 1/5th rule")
miso_cpp.register_method("test:greedy", Greedy, doc="asks 64 points per iteration")
# A factory that cannot be pickled: worker processes register it by importing this module.
miso_cpp.register_method("test:lambda", lambda bounds, rng: OnePlusOneES(bounds, rng, batch=4))
