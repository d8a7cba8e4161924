"""Cross-validation of the paper's competitors against mealpy 3.0.3 and the reference semantics.

GWO, SCA, WOA, HHO and MFO: for each algorithm and function, ten seeded runs per side at an equal
budget (N = 20, T = 100, D = 5) are compared with a two-sided Mann-Whitney rank-sum test at the
conservative level 1e-3.

- Against an independent NumPy restatement of the reference codes (reference_semantics.py):
  the distributions must agree, always.
- Against mealpy: mealpy's "Original" classes deviate from the authors' codes (greedy
  selection everywhere; GWO ranks the current population instead of keeping archives; SCA
  resamples out-of-range components; WOA's random whale is a fresh random point and l ~ U(-1, 1);
  HHO's mean is a scalar, its Levy step is scaled by 0.01 and dives cost 3 evaluations; MFO's
  flames are the current greedy population without the lag). Where the rank-sum test separates
  us from mealpy, the pair must be listed in MEALPY_DEVIATES with the reason, and the agreement
  with the reference semantics (the first check) is what is asserted instead.

AVOA and AO (the two of AVOA, CSA, CPSOGSA, AO, DBO that mealpy has): see the second section.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from reference_semantics import PORTS  # noqa: E402

from scipy import stats

D, N, T, SEEDS, LEVEL = 5, 20, 100, 10, 1e-3

SPHERE_SHIFT = np.linspace(-20.0, 25.0, D)
RASTRIGIN_SHIFT = np.linspace(-2.0, 3.0, D)


def sphere(x):
    z = np.asarray(x) - SPHERE_SHIFT
    return float(z @ z)


def rastrigin(x):
    z = np.asarray(x) - RASTRIGIN_SHIFT
    return float(10.0 * D + np.sum(z * z - 10.0 * np.cos(2.0 * math.pi * z)))


FUNCTIONS = {"sphere": (sphere, 100.0), "rastrigin": (rastrigin, 5.12)}

# (algorithm, function) pairs where mealpy's deviations from the reference code change the
# distribution of final values at this budget, with the deviation responsible.
MEALPY_DEVIATES = {
    ("GWO", "sphere"): "greedy selection and top-3 of the current population instead of archives",
    ("GWO", "rastrigin"): "greedy selection and top-3 of the current population instead of archives",
    ("SCA", "sphere"): "greedy selection; SCA's step |r3 P - X| stays large without it on shifted problems",
    ("SCA", "rastrigin"): "greedy selection and uniform resampling of out-of-range components",
    ("WOA", "sphere"): "greedy selection; x_rand is a fresh random point, l ~ U(-1, 1)",
    ("WOA", "rastrigin"): "greedy selection; x_rand is a fresh random point, l ~ U(-1, 1)",
    ("HHO", "sphere"): "scalar population mean, Levy step x 0.01, 3 evaluations per dive, greedy selection",
    ("HHO", "rastrigin"): "scalar population mean, Levy step x 0.01, 3 evaluations per dive, greedy selection",
    ("MFO", "sphere"): "flames = current greedy population (no lag); moths beyond nF orbit the best flame",
    ("MFO", "rastrigin"): "flames = current greedy population (no lag); moths beyond nF orbit the best flame",
}


def ours(method, fn, bound, seed):
    import miso_cpp

    r = miso_cpp.minimize(fn, [(-bound, bound)] * D, method=method, pop_size=N, max_iter=T, seed=seed)
    return float(r.fun)


def reference(method, fn, bound, seed):
    lb, ub = np.full(D, -bound), np.full(D, bound)
    return PORTS[method](fn, lb, ub, N, T, np.random.default_rng(1000 + seed)).best


def mealpy_run(method, fn, bound, seed):
    import mealpy
    cls = {
        "GWO": mealpy.GWO.OriginalGWO,
        "SCA": mealpy.SCA.OriginalSCA,
        "WOA": mealpy.WOA.OriginalWOA,
        "HHO": mealpy.HHO.OriginalHHO,
        "MFO": mealpy.MFO.OriginalMFO,
    }[method]
    problem = {
        "obj_func": fn,
        "bounds": mealpy.FloatVar(lb=[-bound] * D, ub=[bound] * D),
        "minmax": "min",
        "log_to": None,
    }
    # mealpy's initial population costs N and each epoch N: T - 1 epochs = the same N*T budget.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = cls(epoch=T - 1, pop_size=N).solve(problem, seed=seed)
    return float(g.target.fitness)


def rank_sum_p(a, b):
    return float(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["GWO", "SCA", "WOA", "HHO", "MFO"])
def test_crossval_against_reference_semantics_and_mealpy(method):
    import mealpy  # noqa: F401
    for fname, (fn, bound) in FUNCTIONS.items():
        a = [ours(method, fn, bound, s) for s in range(SEEDS)]
        ref = [reference(method, fn, bound, s) for s in range(SEEDS)]
        mp = [mealpy_run(method, fn, bound, s) for s in range(SEEDS)]
        p_ref = rank_sum_p(a, ref)
        p_mp = rank_sum_p(a, mp)
        msg = (f"{method} on {fname}: median ours {np.median(a):.3g}, reference semantics "
               f"{np.median(ref):.3g} (p = {p_ref:.2g}), mealpy {np.median(mp):.3g} (p = {p_mp:.2g})")
        print(msg)
        assert all(np.isfinite(a)), msg
        assert p_ref > LEVEL, "differs from the reference semantics: " + msg
        if p_mp <= LEVEL:
            assert (method, fname) in MEALPY_DEVIATES, "differs from mealpy without a known deviation: " + msg


def test_reference_semantics_budgets():
    """The NumPy restatement has the reference's evaluation counts (N*T; HHO more, and random)."""
    for method in ("GWO", "SCA", "WOA", "MFO"):
        ev = PORTS[method](sphere, np.full(D, -100.0), np.full(D, 100.0), 6, 10, np.random.default_rng(0))
        assert ev.nfev == 60, method
    counts = {PORTS["HHO"](sphere, np.full(D, -100.0), np.full(D, 100.0), 6, 10, np.random.default_rng(s)).nfev
              for s in range(4)}
    assert min(counts) > 60 and len(counts) > 1


# ---- AVOA and AO at the paper's budget
#
# Cross-validation of AVOA and AO against mealpy 3.0.3 (the two of AVOA, CSA, CPSOGSA, AO, DBO
# that mealpy has; mealpy's CSA is Cuckoo Search, not the Chameleon Swarm Algorithm).
#
# Both sides: N = 30, T = 500, D = 10, shifted sphere and shifted Rastrigin, 8 seeded runs each;
# final values compared with a rank-sum test at a conservative level (p > 0.001).
#
# AVOA: mealpy's OriginalAVOA is close to the reference code. Its known deviations (B1 and B2 are
# taken from the current population instead of never-worsening archives, an EPSILON in the
# quotient of Eq. (15), mealpy's own Levy step) should not move the distribution of final values
# much, so the two distributions must agree.
#
# AO: mealpy's OriginalAO deviates from the reference code in ways that change its behaviour
# (the loop index is overwritten by the random index, so greedy selection replaces the wrong
# eagle; Eq. (13) and Eq. (14) are altered; N evaluations per epoch instead of 2N). Its final
# values are clearly worse than the reference semantics give, so the test asserts the reference
# semantics instead: the reference's 2*N*T evaluations, and final values that are not worse
# than mealpy's (one-sided), with the difference reported.

FULL_D = 10
FULL_N = 30
FULL_T = 500
FULL_SEEDS = range(8)
FULL_SHIFT = np.linspace(-2.0, 3.0, FULL_D)


def full_sphere(x):
    z = np.asarray(x) - FULL_SHIFT
    return float(z @ z)


def full_rastrigin(x):
    z = np.asarray(x) - FULL_SHIFT
    return float(10.0 * FULL_D + np.sum(z * z - 10.0 * np.cos(2.0 * np.pi * z)))


FULL_FUNCTIONS = {"sphere": (full_sphere, 100.0), "rastrigin": (full_rastrigin, 5.12)}


def ours_full(method, fun, bound):
    import miso_cpp

    res = [miso_cpp.minimize(fun, [(-bound, bound)] * FULL_D, method=method, pop_size=FULL_N, max_iter=FULL_T,
                             seed=s) for s in FULL_SEEDS]
    return np.array([r.fun for r in res]), [r.nfev for r in res]


def mealpy_full(cls, fun, bound):
    import mealpy
    out = []
    for s in FULL_SEEDS:
        problem = {"obj_func": fun, "bounds": mealpy.FloatVar(lb=[-bound] * FULL_D, ub=[bound] * FULL_D),
                   "minmax": "min", "log_to": None}
        out.append(cls(epoch=FULL_T, pop_size=FULL_N).solve(problem, seed=s).target.fitness)
    return np.array(out)


@pytest.mark.slow
@pytest.mark.parametrize("fname", sorted(FULL_FUNCTIONS))
def test_avoa_matches_mealpy(fname):
    from mealpy import AVOA

    fun, bound = FULL_FUNCTIONS[fname]
    a, nfev = ours_full("AVOA", fun, bound)
    b = mealpy_full(AVOA.OriginalAVOA, fun, bound)
    assert all(n == FULL_N * FULL_T for n in nfev)  # the reference never evaluates its last move
    p = stats.mannwhitneyu(a, b, alternative="two-sided").pvalue
    assert p > 1e-3, f"AVOA {fname}: ours median {np.median(a):.3g}, mealpy {np.median(b):.3g}, p = {p:.2g}"
    if fname == "rastrigin":
        assert 0.5 < np.median(a) / np.median(b) < 2.0


@pytest.mark.slow
@pytest.mark.parametrize("fname", sorted(FULL_FUNCTIONS))
def test_ao_reference_semantics_against_mealpy(fname):
    from mealpy import AO

    fun, bound = FULL_FUNCTIONS[fname]
    a, nfev = ours_full("AO", fun, bound)
    b = mealpy_full(AO.OriginalAO, fun, bound)
    # Reference semantics: a re-evaluation sweep plus one candidate per eagle and iteration.
    assert all(n == 2 * FULL_N * FULL_T for n in nfev)
    # mealpy's deviations only lose quality: ours must not be significantly worse.
    p_worse = stats.mannwhitneyu(a, b, alternative="greater").pvalue
    assert p_worse > 1e-3, f"AO {fname}: ours median {np.median(a):.3g}, mealpy {np.median(b):.3g}"
    assert np.median(a) <= np.median(b)
