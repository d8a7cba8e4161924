"""Cross-validation of CMAES (IPOP-CMA-ES) against pycma (the ``cma`` package on PyPI).

Both sides run IPOP restarts inside the same strict budget on the same functions: a uniform
random initial mean in the box, sigma0 = 0.3 of the range, pycma's default BoundTransform, and a
restart with the population doubled whenever a termination criterion fires. pycma is driven
through its ask/tell interface so that its budget is exact too (a last, partial generation is
evaluated and not told). Final errors f - f* below 1e-8 count as 0 (the CEC convention).

For each function, ten seeded runs per side are compared with a two-sided Mann-Whitney
rank-sum test: ours must be statistically indistinguishable (p >= LEVEL) or better (lower
median). A function where that fails must be listed in DEVIATES with the documented deviation
responsible (docs/algorithms/cmaes.md); at least most functions must pass without exception.

pycma costs about a millisecond of Python per generation (tens on a loaded machine), so both tests are
``slow``: 1 000·D evaluations, and the CEC budget 10 000·D, which runs only with MISO_CROSSVAL_FULL=1. The medians and p-values measured are in docs/algorithms/cmaes.md.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import miso_cpp
import cma
from scipy import stats

D, SEEDS, LEVEL = 10, 10, 0.01

# Functions where our medians differ significantly from pycma's, with the deviation responsible.
DEVIATES: dict[str, str] = {}


def _rotation(d, seed):
    q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((d, d)))
    return q * np.sign(np.diag(r))


_Q = _rotation(D, 11)
_ELLI_SHIFT = np.linspace(-2.0, 3.0, D)
_ELLI_COEF = 10.0 ** (6.0 * np.arange(D) / (D - 1))


def rotated_ellipsoid(x):
    z = _Q @ (np.asarray(x, dtype=float) - _ELLI_SHIFT)
    return float(_ELLI_COEF @ (z * z))


def problems():
    out = {}
    for f in (1, 4, 6, 10):
        p = miso_cpp.cec2017(f, D)
        out[f"cec2017_F{f}"] = (p, lambda x, p=p: float(p(x)), float(p.optimum), -100.0, 100.0)
    out["rotated_ellipsoid"] = (rotated_ellipsoid, rotated_ellipsoid, 0.0, -5.0, 5.0)
    return out


def ours(problem, lo, hi, budget, seed):
    bounds = None if hasattr(problem, "evaluate_batch") else [(lo, hi)] * D
    r = miso_cpp.minimize(problem, bounds, method="CMAES", max_iter=None, max_evals=budget, seed=seed)
    assert r.nfev == budget
    return float(r.fun)


def pycma_ipop(fun, lo, hi, budget, seed):
    """IPOP-CMA-ES with pycma inside an exact budget; returns the best f seen."""
    rng = np.random.default_rng(10_000 + seed)
    lb, ub = np.full(D, lo), np.full(D, hi)
    lam = 4 + int(3 * math.log(D))
    used, best, k = 0, math.inf, 0
    while used < budget:
        x0 = rng.uniform(lb, ub)
        opts = {
            "bounds": [list(lb), list(ub)],
            "popsize": lam * 2**k,
            "seed": 1 + 1000 * seed + k,
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
        }
        es = cma.CMAEvolutionStrategy(x0, 0.3 * (hi - lo), opts)
        while not es.stop() and used < budget:
            X = es.ask()
            n = min(len(X), budget - used)
            F = [fun(x) for x in X[:n]]
            used += n
            best = min(best, min(F))
            if n < len(X):
                break
            es.tell(X, F)
        k += 1
    return best


def compare(budget):
    rows, failures = [], []
    for name, (problem, fun, fstar, lo, hi) in problems().items():
        a = np.array([ours(problem, lo, hi, budget, s) - fstar for s in range(1, SEEDS + 1)])
        b = np.array([pycma_ipop(fun, lo, hi, budget, s) - fstar for s in range(1, SEEDS + 1)])
        a[a < 1e-8] = 0.0
        b[b < 1e-8] = 0.0
        if np.all(a == b):
            p = 1.0
        else:
            p = float(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)
        ok = p >= LEVEL or np.median(a) < np.median(b)
        rows.append((name, float(np.median(a)), float(np.median(b)), p, ok))
        if not ok:
            failures.append(name)
    for name, ma, mb, p, ok in rows:
        print(f"{name:20s} ours median {ma:10.4g}  pycma median {mb:10.4g}  p = {p:.3g}  {'ok' if ok else 'DIFFERS'}")
    return rows, failures


def check(budget):
    rows, failures = compare(budget)
    unexplained = [f for f in failures if f not in DEVIATES]
    assert not unexplained, f"differs from pycma without a documented deviation: {unexplained}"
    assert len(failures) <= len(rows) // 2, f"most functions must agree with pycma, got {failures}"


@pytest.mark.slow
def test_cmaes_matches_pycma_at_1000D():
    check(1000 * D)


@pytest.mark.slow
@pytest.mark.skipif(not os.environ.get("MISO_CROSSVAL_FULL"), reason="set MISO_CROSSVAL_FULL=1 (about an hour)")
def test_cmaes_matches_pycma_at_cec_budget():
    check(10_000 * D)
