"""Constraints from Python in scipy's forms (docs/constraints.md).

The built-in engineering problems are the reference: their own objective and constraint
functions, wrapped as a Python callable with ``constraints=``, give the built-in problem's result
bit for bit under every method, constraint handler and seed tried. The cantilever beam is left out:
its objective's last bit depends on where x is stored (docs/constraints.md).
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from scipy.optimize import LinearConstraint, NonlinearConstraint

import miso_cpp
from miso_cpp import Optimizer
from miso_cpp.constraints import EQUALITY_TOL, ConstraintSet

HANDLERS = ["penalty", "deb", "epsilon", "adaptive"]


def _wrapped(p, form: str, vectorized: bool = False):
    """(fun, constraints) of an engineering problem, as a user would write them."""
    if vectorized:
        fun = lambda X: p.evaluate_batch(np.ascontiguousarray(X.T))  # noqa: E731
        g = lambda X: np.array([p.constraints(x) for x in X.T]).T  # noqa: E731
    else:
        fun, g = p.objective, p.constraints
    if form == "nonlinear":
        return fun, NonlinearConstraint(g, -np.inf, 0.0)
    return fun, {"type": "ineq", "fun": lambda x: -g(x)}


def _same(a, b, p) -> None:
    xa = p.repair(np.asarray(a.x)) if p.integer_variables else np.asarray(a.x)  # the built-in reports x rounded
    assert xa.tobytes() == np.asarray(b.x).tobytes()
    assert (a.fun, a.nfev, a.nit, a.violation, a.feasible, a.status) == (b.fun, b.nfev, b.nit, b.violation,
                                                                         b.feasible, b.status)
    assert a.history["best"].tobytes() == b.history["best"].tobytes()


CASES = [
    # problem, method, handler, form
    ("welded_beam", "MISO", h, "nonlinear") for h in HANDLERS
] + [
    ("spring", "SO", h, "dict") for h in HANDLERS
] + [
    ("speed_reducer", "LSHADE", "deb", "nonlinear"),
    ("speed_reducer", "CMAES", "epsilon", "dict"),
    ("rolling_bearing", "MISO", "adaptive", "nonlinear"),
    ("rolling_bearing", "GWO", "penalty", "dict"),
    ("welded_beam", "HHO", "deb", "dict"),
    ("spring", "AO", "epsilon", "nonlinear"),
    ("three_bar_truss", "jSO", "penalty", "nonlinear"),
    ("three_bar_truss", "nlopt:GN_ISRES", "adaptive", "dict"),
]


@pytest.mark.parametrize("name, method, handler, form", CASES)
def test_wrapped_engineering_problem_is_the_builtin_bit_for_bit(name, method, handler, form):
    p = miso_cpp.engineering(name)
    kw = dict(method=method, pop_size=12, max_evals=600, seed=5, constraint_handling=handler,
              options={"feasibility_tol": p.feasibility_tolerance})
    builtin = miso_cpp.minimize(p, **kw)
    fun, cons = _wrapped(p, form)
    bounds = list(zip(p.lower, p.upper))
    _same(miso_cpp.minimize(fun, bounds, constraints=cons, **kw), builtin, p)


@pytest.mark.parametrize("name, handler", [("welded_beam", "epsilon"), ("speed_reducer", "penalty"),
                                           ("spring", "adaptive")])
def test_wrapped_vectorized_and_polished(name, handler):
    p = miso_cpp.engineering(name)
    bounds = list(zip(p.lower, p.upper))
    kw = dict(method="MISO", pop_size=10, max_evals=700, seed=2, constraint_handling=handler,
              options={"feasibility_tol": p.feasibility_tolerance})
    builtin = miso_cpp.minimize(p, **kw)
    fun, cons = _wrapped(p, "nonlinear", vectorized=True)
    _same(miso_cpp.minimize(fun, bounds, constraints=cons, vectorized=True, **kw), builtin, p)
    polished = miso_cpp.minimize(p, polish=True, **kw)
    fun, cons = _wrapped(p, "dict")
    _same(miso_cpp.minimize(fun, bounds, constraints=cons, polish=True, **kw), polished, p)


def test_optimizer_with_constraints_is_minimize():
    p = miso_cpp.engineering("spring")
    bounds = list(zip(p.lower, p.upper))
    kw = dict(pop_size=10, max_evals=400, seed=8, constraint_handling="deb")
    cons = NonlinearConstraint(p.constraints, -np.inf, 0.0)
    ref = miso_cpp.minimize(p.objective, bounds, "MISO", constraints=cons, **kw)
    opt = Optimizer("MISO", bounds, constraints=cons, **kw)
    assert opt.n_constraints == p.n_ineq
    with pytest.raises(ValueError, match="best: nothing has been told yet"):
        opt.best
    while not opt.done:
        X = opt.ask()
        opt.tell(X, [p.objective(x) for x in X])
        best = opt.best
        assert best.violation >= 0.0 and best.nfev == opt.nfev
    res = opt.result
    assert (res.fun, res.nfev, res.violation, res.feasible) == (ref.fun, ref.nfev, ref.violation, ref.feasible)
    assert res.x.tobytes() == ref.x.tobytes()
    assert (best.fun, best.violation, best.feasible) == (res.fun, res.violation, res.feasible)
    assert best.x.tobytes() == res.x.tobytes()
    fresh = Optimizer("MISO", bounds, constraints=cons, **kw)
    X = fresh.ask()
    with pytest.raises(ValueError, match="evaluates the constraints= itself"):
        fresh.tell(X, np.zeros(len(X)), np.zeros((len(X), 4)))


def test_optimizer_with_constraints_pickles_mid_run():
    cons = {"type": "ineq", "fun": _sum_at_least_one}
    opt = Optimizer("SO", [(-2, 2)] * 3, constraints=cons, pop_size=8, max_iter=6, seed=1)
    for _ in range(3):
        X = opt.ask()
        opt.tell(X, (X**2).sum(axis=1))
    clone = pickle.loads(pickle.dumps(opt))
    for o in (opt, clone):
        while not o.done:
            X = o.ask()
            o.tell(X, (X**2).sum(axis=1))
    assert opt.result.x.tobytes() == clone.result.x.tobytes() and opt.result.fun == clone.result.fun


def _sum_at_least_one(x):
    return x.sum() - 1.0


# ---- what the forms mean -------------------------------------------------------------------------

def sphere(x):
    return float((x**2).sum())


BOX = [(-3, 3)] * 2
FAST = dict(method="MISO", pop_size=20, max_evals=6000, seed=1, constraint_handling="deb")


def test_ineq_means_fun_at_least_zero():
    r = miso_cpp.minimize(sphere, BOX, constraints={"type": "ineq", "fun": lambda x: x[0] + x[1] - 1.0}, **FAST)
    assert r.feasible and r.violation == 0.0
    assert r.x.sum() >= 1.0 and r.fun == pytest.approx(0.5, abs=1e-4)


def test_equality_within_its_band():
    r = miso_cpp.minimize(sphere, BOX, constraints={"type": "eq", "fun": lambda x: x[0] - 2 * x[1] - 1.0}, **FAST)
    assert r.feasible and abs(r.x[0] - 2 * r.x[1] - 1.0) <= EQUALITY_TOL
    wide = miso_cpp.minimize(sphere, BOX, constraints={"type": "eq", "fun": lambda x: x[0] - 2 * x[1] - 1.0},
                             **{**FAST, "options": {"equality_tol": 0.1}})
    assert wide.feasible and abs(wide.x[0] - 2 * wide.x[1] - 1.0) <= 0.1 and wide.fun < r.fun


def test_rows_of_each_form():
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    x = np.array([0.25, -0.5])
    two_sided = NonlinearConstraint(lambda x: [x[0], x[1], x[0] * x[1]], [0.0, -np.inf, -1.0], [1.0, 0.5, np.inf])
    cs = ConstraintSet(two_sided, lo, hi)
    # x0 in [0, 1]: two rows; x1 <= 0.5: one; x0 x1 >= -1: one
    assert cs.n == 4
    np.testing.assert_array_equal(cs.point(x), [0.0 - 0.25, 0.25 - 1.0, -0.5 - 0.5, -1.0 - (-0.125)])
    lin = LinearConstraint([[1.0, 1.0]], 0.5, 0.5)
    cs = ConstraintSet([lin, {"type": "ineq", "fun": lambda x, a: a - x[0], "args": (0.1,)}], lo, hi,
                       equality_tol=0.01)
    assert cs.n == 2
    np.testing.assert_allclose(cs.point(x), [abs(-0.25 - 0.5) - 0.01, -(0.1 - 0.25)])
    # every row of a batch is its point's
    X = np.array([[0.1, 0.2], [-0.3, 0.9], [1.0, -1.0]])
    np.testing.assert_array_equal(cs.batch(X), np.array([cs.point(xx) for xx in X]))


def test_vectorized_constraints_get_columns():
    seen = []

    def g(X):
        seen.append(X.shape)
        return np.vstack([X[0] + X[1] - 1.0])  # (1, S)

    def f(X):
        return (X**2).sum(axis=0)

    r = miso_cpp.minimize(f, BOX, vectorized=True, constraints={"type": "ineq", "fun": g}, **FAST)
    assert r.feasible and r.fun == pytest.approx(0.5, abs=1e-4)
    assert seen[0] == (2, 1) and max(s[1] for s in seen) == FAST["pop_size"]
    assert len(seen) < r.nfev / 5  # one call per population, not per point


def test_infeasible_result_says_so():
    r = miso_cpp.minimize(sphere, BOX, constraints=NonlinearConstraint(lambda x: x[0], 10.0, np.inf), **FAST)
    assert not r.feasible and not r.success and r.violation == pytest.approx(10.0 - 3.0)


@pytest.mark.parametrize("handler", HANDLERS)
def test_every_handler_runs_python_constraints(handler):
    cons = [{"type": "ineq", "fun": lambda x: x[0] + x[1] - 1.0}, NonlinearConstraint(lambda x: x[0], -np.inf, 2.0)]
    r = miso_cpp.minimize(sphere, BOX, constraints=cons, **{**FAST, "constraint_handling": handler})
    assert r.feasible and r.fun == pytest.approx(0.5, abs=1e-3)


# ---- bad input: the errors a bad objective gets ---------------------------------------------------

class Counted:
    def __init__(self):
        self.calls = 0

    def __call__(self, x):
        self.calls += 1
        return sphere(x)


@pytest.mark.parametrize("value, match", [
    ("abc", "dtype <U3; expected real numbers"),
    (None, "NoneType of dtype object"),
    (1 + 2j, "dtype complex128"),
    (True, "dtype bool"),
    ([[0.0, 1.0], [2.0, 3.0]], r"shape \(2, 2\) for one point"),
    ([], "returned no values"),
])
def test_bad_constraint_values_are_refused_before_the_run(value, match):
    f = Counted()
    with pytest.raises(ValueError, match=match):
        miso_cpp.minimize(f, BOX, constraints={"type": "ineq", "fun": lambda x: value}, **FAST)
    assert f.calls == 0


def test_constraint_values_that_go_bad_during_the_run():
    calls = [0]

    def changes(x):
        calls[0] += 1
        return [0.0] if calls[0] < 50 else "x"

    with pytest.raises(ValueError, match="returned str"):
        miso_cpp.minimize(sphere, BOX, constraints={"type": "ineq", "fun": changes}, **FAST)
    calls[0] = 0

    def grows(x):
        calls[0] += 1
        return [0.0] if calls[0] < 50 else [0.0, 1.0]

    with pytest.raises(ValueError, match="returned 2 values; it returned 1 at the first point"):
        miso_cpp.minimize(sphere, BOX, constraints={"type": "ineq", "fun": grows}, **FAST)


def test_an_exception_in_a_constraint_propagates():
    class Boom(RuntimeError):
        pass

    def at_once(x):
        raise Boom("at once")

    with pytest.raises(Boom, match="at once"):
        miso_cpp.minimize(sphere, BOX, constraints={"type": "eq", "fun": at_once}, **FAST)
    calls = [0]

    def later(x):
        calls[0] += 1
        if calls[0] > 30:
            raise Boom("later")
        return 0.0

    with pytest.raises(Boom, match="later"):
        miso_cpp.minimize(sphere, BOX, constraints=NonlinearConstraint(later, -1.0, 1.0), **FAST)


@pytest.mark.parametrize("constraints, match", [
    ("x >= 0", "must be a scipy.optimize.NonlinearConstraint, a LinearConstraint or a dict"),
    ({"type": "le", "fun": sphere}, "'type' must be 'ineq'"),
    ({"type": "ineq"}, "'fun' must be callable"),
    ({"type": "ineq", "fun": sphere, "tol": 1.0}, "unknown key 'tol'"),
    (NonlinearConstraint(lambda x: x, [1.0, 0.0], [0.0, 1.0]), r"lb\[0\] = 1.0 > ub\[0\] = 0.0"),
    (NonlinearConstraint(lambda x: x, [0.0, 0.0, 0.0], 1.0), "lb has 3 entries but the constraint returned 2"),
    ([{"type": "ineq", "fun": sphere}, 3], r"constraints\[1\] must be"),
])
def test_bad_constraint_specifications(constraints, match):
    with pytest.raises(ValueError, match=match):
        miso_cpp.minimize(sphere, BOX, constraints=constraints, **FAST)
    with pytest.raises(ValueError, match=match):
        Optimizer("MISO", BOX, constraints=constraints)


def test_bad_equality_tol_and_misplaced_constraints():
    eq = {"type": "eq", "fun": lambda x: x[0]}
    with pytest.raises(ValueError, match="equality_tol must be"):
        miso_cpp.minimize(sphere, BOX, constraints=eq, **{**FAST, "options": {"equality_tol": -1.0}})
    with pytest.raises(ValueError, match="no constraints= to apply it to"):
        miso_cpp.minimize(sphere, BOX, **{**FAST, "options": {"equality_tol": 1e-3}})
    with pytest.raises(ValueError, match="C\\+\\+ problem with its own constraints"):
        miso_cpp.minimize(miso_cpp.engineering("spring"), constraints=eq, **FAST)
    with pytest.raises(ValueError, match="both given"):
        Optimizer("MISO", BOX, constraints=eq, n_constraints=1)


def test_linear_constraint_and_optimizer_pickle():
    cons = [LinearConstraint([[1.0, 1.0]], 1.0, np.inf), {"type": "eq", "fun": _sum_at_least_one}]
    r = miso_cpp.minimize(sphere, BOX, constraints=cons, **FAST)
    assert r.feasible and abs(r.x.sum() - 1.0) <= EQUALITY_TOL
    opt = Optimizer("MISO", BOX, constraints=cons, pop_size=8, max_iter=4, seed=3)
    X = opt.ask()
    opt.tell(X, (X**2).sum(axis=1))
    clone = pickle.loads(pickle.dumps(opt))
    assert clone.ask().tobytes() == opt.ask().tobytes() and clone.best.fun == opt.best.fun
