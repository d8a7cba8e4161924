"""Limits seen through minimize() and Optimizer: the real initial population, the sizing rule, boxes and
parameter ranges that are refused early and name themselves, and Ctrl-C while NLopt works."""

from __future__ import annotations

import time

import numpy as np
import pytest

import miso_cpp
from interrupts import interrupt_after


def sphere(x):
    return float(np.dot(x, x))




@pytest.mark.parametrize(
    ("method", "dim", "options", "n_init", "source"),
    [
        ("LSHADE", 10, {}, 180, "N_init = round(r_Ninit * D) = round(18 * 10)"),
        ("LSHADE", 3, {}, 54, "N_init = round(r_Ninit * D) = round(18 * 3)"),
        ("jSO", 10, {}, 182, "N_init = round(r_Ninit * ln(D) * sqrt(D)) with r_Ninit = 25, D = 10"),
        ("CMAES", 30, {}, 30, "pop_size 30"),
        ("nlopt:GN_ISRES", 10, {}, 220, "NLopt's default population 20 (D + 1) = 220"),
        ("nlopt:GN_ESCH", 5, {"population": 10**7}, 10**7, "population 10000000"),
    ],
)
def test_a_budget_below_the_real_initial_population_is_refused_naming_it(method, dim, options, n_init, source):
    calls = []

    def f(x):
        calls.append(1)
        return sphere(x)

    bounds = [(-5.0, 5.0)] * dim
    for budget in (1, n_init // 2, n_init - 1):
        with pytest.raises(ValueError) as e:
            miso_cpp.minimize(f, bounds, method=method, max_evals=budget, max_iter=None, options=options)
        msg = str(e.value)
        assert f"max_evals {budget} is smaller than the {n_init} evaluations of" in msg
        assert source in msg
        with pytest.raises(ValueError) as e:
            miso_cpp.Optimizer(method, bounds, max_evals=budget, max_iter=None, options=options)
        assert source in str(e.value)
    assert calls == []
    if n_init <= 1000:
        r = miso_cpp.minimize(f, bounds, method=method, max_evals=n_init, max_iter=None, options=options, seed=1)
        assert r.nfev == n_init == len(calls)


@pytest.mark.parametrize("method", ["nlopt:GN_ESCH", "nlopt:GN_CRS2_LM", "nlopt:GN_ISRES"])
def test_an_nlopt_population_the_budget_cannot_use_is_capped_or_refused(method):
    bounds = [(-5.0, 5.0)] * 10
    # Under max_iter alone, 10^7 is capped at the 120 evaluations the run can make (no 10^7-point allocation).
    r = miso_cpp.minimize(sphere, bounds, method=method, pop_size=10, max_iter=12, options={"population": 1e7})
    assert r.nfev == 120 and np.isfinite(r.fun)
    # A population the budget could use, whose memory is beyond the limit: refused before any evaluation.
    with pytest.raises(ValueError, match=r"population of 5000000 members needs about .* lower population"):
        miso_cpp.minimize(sphere, [(-1.0, 1.0)] * 100, method=method, max_iter=10**6,
                          options={"population": 5e6})


@pytest.mark.parametrize("width", [1e308, np.finfo(float).max, 9e307])
@pytest.mark.parametrize("method", ["nlopt:GN_ESCH", "MISO", "LSHADE"])
def test_a_box_whose_width_overflows_is_refused_naming_the_bounds(width, method):
    bounds = [(-width, width)] * 3
    with pytest.raises(ValueError, match=r"bounds 0 \[.*\]: the range upper - lower overflows"):
        miso_cpp.minimize(sphere, bounds, method=method, max_iter=5)
    with pytest.raises(ValueError, match="overflows"):
        miso_cpp.Optimizer(method, bounds, max_iter=5)


@pytest.mark.parametrize(("name", "value"), [("tolfun", np.inf), ("tolx", np.inf), ("tolupsigma", np.inf),
                                             ("tolfun", -1.0), ("incpopsize", 0.5)])
def test_a_parameter_outside_its_printed_range_is_refused_and_the_range_says_so(name, value):
    with pytest.raises(ValueError) as e:
        miso_cpp.minimize(sphere, [(-1.0, 1.0)] * 2, method="CMAES", max_iter=3, options={name: value})
    msg = str(e.value)
    assert f"parameter '{name}' of CMAES" in msg
    spec = next(p for m in miso_cpp.methods() if m["name"] == "CMAES" for p in m["params"] if p["name"] == name)
    close = ")" if spec["max"] == np.inf else "]"
    assert msg.endswith(close), msg
    # The bound printed is accepted (a finite one), and a large finite value under an open bound too.
    inside = spec["max"] if np.isfinite(spec["max"]) else 1e300
    miso_cpp.minimize(sphere, [(-1.0, 1.0)] * 2, method="CMAES", max_iter=3, options={name: inside})


@pytest.mark.parametrize("problem_kind", ["python", "cpp"])
def test_ctrl_c_is_honoured_while_nlopt_draws_a_large_population(problem_kind):
    """ESCH draws 2.5 x 2 x 10^5 points of 50 coordinates before it asks for its first point; the interrupt
    comes meanwhile and must be seen there, not after NLopt's first iteration. A Python objective is
    evaluated on the run's thread, a C++ one on NLopt's worker thread."""
    dim = 50
    calls = []

    def f(x):
        calls.append(1)
        return sphere(x)

    args = (miso_cpp.classic("sphere", dim),) if problem_kind == "cpp" else (f, [(-1.0, 1.0)] * dim)
    start = time.monotonic()
    with interrupt_after(0.2), pytest.raises(KeyboardInterrupt):
        miso_cpp.minimize(*args, method="nlopt:GN_ESCH", max_iter=10**6, max_time=120, options={"population": 2e5})
    assert calls == []  # interrupted inside NLopt's first step: no point was evaluated
    # A correctness bound, not a benchmark: the run ends at the worker's next point after the interrupt.
    assert time.monotonic() - start < 30.0
