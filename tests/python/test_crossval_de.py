"""Cross-validation of LSHADE and jSO against minionpy (an independent C++ implementation of both).

CEC2017 at D = 10 and the competition budget 10 000 D, a handful of functions with different
structure (F1 bent cigar, F4 Rosenbrock, F5 Rastrigin, F7 Lunacek bi-Rastrigin, F10 Schwefel),
RUNS seeded runs per side. Final errors below 1e-8 count as 0 and differences below 1e-8 are not
resolved (the CEC reporting rule). The two samples are
compared with a two-sided Mann-Whitney rank-sum test at level LEVEL: ours must be statistically
indistinguishable from minionpy or better. A pair where ours is significantly worse must be listed
in DEVIATES with the deviation responsible (none is today); most pairs must be unlisted.

minionpy differs from the reference codes in ways that can show up here: its default bound
handling is "reflect-random" (the reference codes, and ours, use the midpoint between the parent
and the violated bound); it stops a run early once the population has converged and may overshoot the budget by a few
evaluations (100 003 of 100 000 seen); its jSO reads the
last memory entry as 0.9 only after writing it, and truncates rather than rounds the planned
population size. docs/algorithms/lshade.md and jso.md record the measured medians and p-values.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import miso_cpp

from scipy import stats
import minionpy

D = 10
BUDGET = 10_000 * D
# The default is the small set; MISO_XVAL_FUNCS="1,3,4,..." and MISO_XVAL_RUNS widen it (the wider
# measurement in the docs was made that way).
RUNS = int(os.environ.get("MISO_XVAL_RUNS", "7"))
LEVEL = 0.01
FUNCS = tuple(int(f) for f in os.environ.get("MISO_XVAL_FUNCS", "1,4,5,7,10").split(","))
ALGORITHMS = ("LSHADE", "jSO")

# (algorithm, CEC2017 function) pairs where ours is significantly worse than minionpy, with the
# deviation responsible. Empty: every pair measured is indistinguishable or better.
DEVIATES: dict[tuple[str, int], str] = {}


def _errors_ours(method: str, func: int) -> np.ndarray:
    p = miso_cpp.cec2017(func, D)
    out = []
    for seed in range(1, RUNS + 1):
        r = miso_cpp.minimize(p, method=method, max_evals=BUDGET, max_iter=None, seed=seed)
        assert r.nfev == BUDGET
        out.append(r.fun - p.optimum)
    return _reported(out)


def _reported(errors) -> np.ndarray:
    """Errors as the CEC rules report them: below 1e-8 is 0, and differences below 1e-8 are not
    resolved (on a composition function's plateau the two sides differ in the 14th digit)."""
    e = np.asarray(errors, dtype=float)
    return np.round(np.where(e < 1e-8, 0.0, e), 8)


def _errors_minion(method: str, func: int) -> np.ndarray:
    p = miso_cpp.cec2017(func, D)
    def f(X):
        return list(p.evaluate_batch(np.asarray(X, dtype=float)))

    bounds = list(zip(p.lower, p.upper))
    out = []
    for seed in range(1, RUNS + 1):
        r = minionpy.Minimizer(f, bounds, algo=method, maxevals=BUDGET, seed=seed).optimize()
        out.append(r.fun - p.optimum)
    return _reported(out)


def compare(method: str, func: int) -> tuple[float, float, float, bool]:
    """(median ours, median minionpy, two-sided rank-sum p-value, whether ours ranks worse)."""
    ours, theirs = _errors_ours(method, func), _errors_minion(method, func)
    mo, mt = float(np.median(ours)), float(np.median(theirs))
    if np.all(ours == theirs[0]) and np.all(theirs == theirs[0]):
        return mo, mt, 1.0, False
    res = stats.mannwhitneyu(ours, theirs, alternative="two-sided")
    # U of the first sample above n1 n2 / 2: our errors tend to be the larger ones.
    return mo, mt, float(res.pvalue), bool(res.statistic > 0.5 * len(ours) * len(theirs))


@pytest.mark.slow
@pytest.mark.parametrize("method", ALGORITHMS)
def test_indistinguishable_or_better_than_minionpy(method):
    worse, rows = [], []
    for func in FUNCS:
        mo, mt, pval, ranks_worse = compare(method, func)
        tag = " (ours ranks worse)" if ranks_worse else ""
        rows.append(f"F{func}: ours {mo:.3g}, minionpy {mt:.3g}, p = {pval:.3g}{tag}")
        if pval < LEVEL and ranks_worse:
            worse.append(func)
    report = "; ".join(rows)
    unexplained = [f for f in worse if (method, f) not in DEVIATES]
    assert not unexplained, f"{method} significantly worse than minionpy on F{unexplained}: {report}"
    assert len(worse) <= len(FUNCS) // 2, report
    print(f"{method}: {report}")
