"""minimize(): the scipy-style API, for every registered method."""

from __future__ import annotations

import re
from fractions import Fraction

import numpy as np
import pytest
from scipy.optimize import Bounds, OptimizeResult

import miso_cpp
from interrupts import interrupt_after

# The built-in methods' contract (plugins choose their own batches: tests/python/test_plugins.py).
METHODS = list(miso_cpp.registry.BUILTIN_METHODS)
SHIFT = np.array([1.5, -2.0, 0.25, 3.0])
BOUNDS = [(-5.0, 5.0)] * 4


def shifted_sphere(x):
    return float(1.0 + ((x - SHIFT) ** 2).sum())


def test_version_and_methods():
    assert isinstance(miso_cpp.__version__, str) and miso_cpp.__version__.count(".") == 2
    names = miso_cpp.method_names()
    for required in ("MISO", "SO", "DSO", "LSO", "BSO"):
        assert required in names
    info = {m["name"]: m for m in miso_cpp.methods()}
    params = {p["name"]: p for p in info["MISO"]["params"]}
    assert params["branch_test"]["default"] == "temp"
    assert params["branch_test"]["choices"] == ["temp", "q"]
    assert params["c2"]["default"] == 0.05
    assert all(m["summary"] for m in info.values())


@pytest.mark.parametrize("method", METHODS)
def test_contract_python(method):
    a = miso_cpp.minimize(shifted_sphere, BOUNDS, method=method, seed=7, pop_size=20, max_iter=50)
    b = miso_cpp.minimize(shifted_sphere, BOUNDS, method=method.lower(), seed=7, pop_size=20, max_iter=50)
    c = miso_cpp.minimize(shifted_sphere, BOUNDS, method=method, seed=8, pop_size=20, max_iter=50)
    assert isinstance(a, OptimizeResult)
    assert a.fun == b.fun and np.array_equal(a.x, b.x) and a.nfev == b.nfev
    assert np.array_equal(a.history["best"], b.history["best"])
    if {m["name"]: m for m in miso_cpp.methods()}[method]["randomized"]:
        assert not np.array_equal(a.x, c.x)
    assert a.seed == 7 and a.success and a.status == 1 and a.nit == 50
    assert a.fun < 2.0
    assert np.all(np.diff(a.history["best"]) <= 0)
    assert a.history["best"][-1] == a.fun
    assert len(a.history["nfev"]) == a.nit + 1


@pytest.mark.parametrize("method", METHODS)
def test_budget_and_bounds(method):
    seen = []

    def f(x):
        seen.append(np.array(x))
        return shifted_sphere(x)

    lo, hi = np.array([-1.0, -3.0, 0.0, 2.5]), np.array([2.0, 0.0, 0.1, 9.0])
    r = miso_cpp.minimize(f, Bounds(lo, hi), method=method, seed=1, max_evals=257, pop_size=12)
    assert r.nfev == len(seen) <= 257
    if r.status == 5:
        assert r.nfev == 257
    pts = np.array(seen)
    assert np.all(pts >= lo) and np.all(pts <= hi)


def test_vectorized_matches_pointwise():
    def fv(X):
        assert X.shape[0] == 4
        return 1.0 + ((X - SHIFT[:, None]) ** 2).sum(axis=0)

    a = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=3, max_iter=40)
    b = miso_cpp.minimize(fv, BOUNDS, seed=3, max_iter=40, vectorized=True)
    assert a.fun == pytest.approx(b.fun, rel=1e-12)
    np.testing.assert_allclose(a.x, b.x, rtol=1e-12)


def test_problem_object_protocol():
    class Batch:
        lower = np.full(4, -5.0)
        upper = np.full(4, 5.0)
        calls = 0

        def evaluate_batch(self, X):
            self.calls += 1
            assert X.ndim == 2 and X.shape[1] == 4
            return 1.0 + ((X - SHIFT) ** 2).sum(axis=1)

    p = Batch()
    r = miso_cpp.minimize(p, seed=4, max_iter=30)
    assert p.calls == 31  # one call per population: initial + 30 iterations
    ref = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=4, max_iter=30)
    assert r.fun == pytest.approx(ref.fun, rel=1e-12)


def test_cpp_problem_runs_in_cpp():
    p = miso_cpp.classic("sphere", 10, shift=2.0)
    assert p.dim == 10 and p.optimum == 0.0
    assert p(np.full(10, 2.0)) == 0.0
    np.testing.assert_allclose(p(np.zeros((3, 10))), [40.0, 40.0, 40.0])
    r = miso_cpp.minimize(p, seed=1)
    assert r.nfev == 15030 and r.fun < 1e-6


def test_same_seed_same_result_as_cpp_problem():
    p = miso_cpp.classic("rastrigin", 5, shift=0.5)

    def f(x):
        return p(x)

    a = miso_cpp.minimize(p, seed=11, max_iter=80)
    b = miso_cpp.minimize(f, list(zip(p.lower, p.upper)), seed=11, max_iter=80)
    assert a.fun == b.fun and np.array_equal(a.x, b.x)


def test_seed_generator_and_none():
    g = np.random.default_rng(5)
    r1 = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=g, max_iter=5)
    g = np.random.default_rng(5)
    r2 = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=g, max_iter=5)
    assert r1.seed == r2.seed and r1.fun == r2.fun
    r3 = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=None, max_iter=5)
    r4 = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=r3.seed, max_iter=5)
    assert r3.fun == r4.fun


def test_callback_stops():
    seen = []

    def cb(state):
        seen.append((state.nit, state.fun))
        return state.nit >= 4

    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, callback=cb)
    assert r.nit == 4 and len(seen) == 4 and r.status == -5 and not r.success

    def cb2(state):
        if state.nit == 2:
            raise StopIteration

    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, callback=cb2)
    assert r.nit == 2


def test_exceptions_propagate_as_themselves():
    class Boom(Exception):
        pass

    calls = {"n": 0}

    def f(x):
        calls["n"] += 1
        if calls["n"] == 40:
            raise Boom("objective failed at call 40")
        return shifted_sphere(x)

    with pytest.raises(Boom, match="call 40"):
        miso_cpp.minimize(f, BOUNDS, seed=1)

    def cb(state):
        raise KeyError("from callback")

    with pytest.raises(KeyError):
        miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, callback=cb)




def test_keyboard_interrupt_stops_a_long_cpp_run():
    p = miso_cpp.classic("rastrigin", 50)
    # max_time ends the run if the interrupt is lost, so a failure fails instead of hanging.
    with interrupt_after(0.3), pytest.raises(KeyboardInterrupt):
        miso_cpp.minimize(p, seed=1, max_iter=10**8, max_time=120)


def test_stopval_polish_and_init():
    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, stopval=1.5)
    assert r.status == 2 and r.fun <= 1.5 and r.nfev < 15030
    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, max_evals=2000, max_iter=None, polish=True)
    assert r.nfev <= 2000 and r.polish_nfev > 0 and r.fun < 1.0 + 1e-10
    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, max_iter=3, init=SHIFT[None, :])
    assert r.fun == 1.0
    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, max_iter=3, init=lambda rng, n: np.tile(SHIFT, (n, 1)))
    assert r.fun == 1.0


def test_diagnostics():
    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=2, max_iter=20, record_diagnostics=True, record_positions=True)
    h = r.history
    assert h["diversity"].shape == (21,) and h["inertia"].shape == (21,)
    assert h["exploration"].max() == pytest.approx(100.0)
    np.testing.assert_allclose(h["exploration"] + h["exploitation"], 100.0)
    assert h["positions"].shape == (21, 30, 4)
    pos = h["positions"][5]
    med = np.median(pos, axis=0)
    assert h["diversity"][5] == pytest.approx(np.mean(np.abs(pos - med)))  # Eq. (29)
    assert h["inertia"][5] == pytest.approx(np.sqrt(((pos - pos.mean(axis=0)) ** 2).sum()))  # Eq. (30)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"bounds": [(1.0, -1.0)]}, r"lower bound 0 \(1.0\) > upper bound \(-1.0\)"),
        ({"bounds": [(0.0, np.nan)]}, "upper bound 0 is not finite"),
        ({"bounds": [(-np.inf, 1.0)]}, "lower bound 0 is not finite"),
        ({"bounds": []}, "dimension must be >= 1"),
        ({"bounds": [(0, 1, 2)]}, "sequence of"),
        ({"bounds": [(0, 1)], "method": "nope"}, "unknown method 'nope'"),
        ({"bounds": [(0, 1)], "pop_size": 1}, "pop_size 1 is too small"),
        ({"bounds": [(0, 1)], "pop_size": 2.5}, "pop_size must be an integer"),
        ({"bounds": [(0, 1)], "max_evals": -3}, r"max_evals must be an integer in \[0, 1000000000000\], got -3"),
        ({"bounds": [(0, 1)], "max_iter": 0}, "no stopping rule"),
        ({"bounds": [(0, 1)], "options": {"nope": 1}}, "unknown parameter 'nope'"),
        ({"bounds": [(0, 1)], "options": {"branch_test": "x"}}, "expected one of: temp, q"),
        ({"bounds": [(0, 1)], "options": {"c2": -1.0}}, "invalid value -1 for parameter 'c2'"),
        ({"bounds": [(0, 1)], "seed": -1}, r"seed must be an integer in \[0, 2\*\*64\), got -1"),
        ({"bounds": [(0, 1)], "seed": "abc"}, "seed must be an int"),
        ({"bounds": [(0, 1)], "init": np.zeros((1, 3))}, r"init must have shape \(k, 1\)"),
        ({"bounds": [(0, 1)], "constraint_handling": "x"}, "unknown constraint_handling 'x'; expected one of 'penalty'"),
    ],
)
def test_bad_inputs(kwargs, match):
    bounds = kwargs.pop("bounds")
    with pytest.raises(ValueError, match=match):
        miso_cpp.minimize(lambda x: float(x.sum()), bounds, **kwargs)


def test_bad_objective_values():
    with pytest.raises(ValueError, match="real scalar"):
        miso_cpp.minimize(lambda x: "a", [(0, 1)], max_iter=2)
    with pytest.raises(ValueError, match="expected an array of shape"):
        miso_cpp.minimize(lambda X: np.zeros(3), [(0, 1)], max_iter=2, vectorized=True)
    with pytest.raises(ValueError, match="bounds are required"):
        miso_cpp.minimize(lambda x: 0.0)


@pytest.mark.parametrize("method", METHODS)
def test_the_listed_defaults_are_the_defaults(method):
    """methods() reports each algorithm's own defaults (DSO/LSO/BSO differ from MISO's struct):
    passing them explicitly is the same run as passing nothing, bit for bit."""
    spec = next(m for m in miso_cpp.methods() if m["name"] == method)
    defaults = {p["name"]: p["default"] for p in spec["params"]}
    f = lambda x: float(np.sum((x - 0.3) ** 2)) + 1.0  # noqa: E731
    a = miso_cpp.minimize(f, [(-1, 1)] * 4, method=method, seed=5, max_iter=30, pop_size=12)
    b = miso_cpp.minimize(f, [(-1, 1)] * 4, method=method, seed=5, max_iter=30, pop_size=12, options=defaults)
    assert a.fun == b.fun and np.array_equal(a.x, b.x) and a.nfev == b.nfev


def test_ablation_variants_list_their_switched_off_strategies():
    uses = {m["name"]: {p["name"]: p["default"] for p in m["params"] if p["name"].startswith("use_")}
            for m in miso_cpp.methods() if m["name"] in ("MISO", "DSO", "LSO", "BSO")}
    assert uses["MISO"] == {"use_disturbance": 1, "use_levy": 1, "use_brownian": 1}
    assert uses["DSO"] == {"use_disturbance": 1, "use_levy": 0, "use_brownian": 0}
    assert uses["LSO"] == {"use_disturbance": 0, "use_levy": 1, "use_brownian": 0}
    assert uses["BSO"] == {"use_disturbance": 0, "use_levy": 0, "use_brownian": 1}


# ---- results that are not a success, and clear errors (see docs/architecture.md)


class _Obj:
    pass


@pytest.mark.parametrize(
    ("value", "named"),
    [(None, "NoneType"), (True, "bool"), (np.True_, "bool"), ("1.5", "str"), (_Obj(), "_Obj"), (1j, "complex"),
     ([1.0], "list"), (np.array([1.0, 2.0]), r"shape \(2,\)"), (np.array(["1.5"]), "dtype <U3"),
     (np.array([None]), "dtype object"), (2**2000, "too large")],
)
def test_non_numbers_from_a_point_objective_are_refused(value, named):
    with pytest.raises(ValueError, match=rf"objective must return a real scalar.*{named}"):
        miso_cpp.minimize(lambda x: value, [(0, 1)] * 2, max_iter=2, seed=1)


@pytest.mark.parametrize(
    ("make", "named"),
    [(lambda S: [None] * S, "dtype object"), (lambda S: np.ones(S, dtype=bool), "dtype bool"),
     (lambda S: np.array(["1.5"] * S), "dtype <U3"), (lambda S: [_Obj()] * S, "dtype object"),
     (lambda S: None, "dtype object"), (lambda S: np.ones(S, dtype=complex), "dtype complex128")],
)
def test_non_numbers_from_a_vectorized_objective_are_refused(make, named):
    with pytest.raises(ValueError, match=f"objective .*returned .*{named}"):
        miso_cpp.minimize(lambda X: make(X.shape[1]), [(0, 1)] * 2, max_iter=2, seed=1, vectorized=True)

    class Batch:
        lower, upper = np.zeros(2), np.ones(2)

        def evaluate_batch(self, X):
            return make(X.shape[0])

    with pytest.raises(ValueError, match=f"objective .*returned .*{named}"):
        miso_cpp.minimize(Batch(), max_iter=2, seed=1)


@pytest.mark.parametrize(
    "value", [np.float32(0.5), np.int64(3), 7, Fraction(1, 3), np.array(0.25), np.array([0.5]), np.uint8(2)]
)
def test_real_numbers_of_every_kind_are_accepted(value):
    r = miso_cpp.minimize(lambda x: value, [(0, 1)] * 2, max_iter=2, seed=1, pop_size=4)
    assert r.success and r.fun == float(np.asarray(value).reshape(-1)[0])


@pytest.mark.parametrize("vectorized", [False, True])
@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_no_finite_value_is_not_a_success(vectorized, value):
    fun = (lambda X: np.full(X.shape[1], value)) if vectorized else (lambda x: value)
    for kwargs in ({"max_iter": 5}, {"max_iter": None, "max_evals": 200}, {"max_iter": None, "max_evals": 200,
                                                                            "polish": True}):
        r = miso_cpp.minimize(fun, [(0, 1)] * 3, seed=1, vectorized=vectorized, **kwargs)
        assert not r.success and r.status == -1
        assert "no finite objective value was seen" in r.message
    # One finite value is enough.
    calls = {"n": 0}

    def mostly(x):
        calls["n"] += 1
        return 2.0 if calls["n"] == 9 else value

    r = miso_cpp.minimize(mostly, [(0, 1)] * 3, seed=1, max_iter=5)
    assert r.success and r.fun == 2.0


def test_nothing_evaluated_is_not_a_success():
    r = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=1, max_time=1e-300)
    assert r.nfev == 0 and not r.success and r.status == -1 and "no point was evaluated" in r.message


@pytest.mark.parametrize("shape", ["column", "row"])
def test_vectorized_objective_may_return_a_column_or_a_row(shape):
    def fv(X):
        f = 1.0 + ((X - SHIFT[:, None]) ** 2).sum(axis=0)
        return f[:, None] if shape == "column" else f[None, :]

    a = miso_cpp.minimize(shifted_sphere, BOUNDS, seed=3, max_iter=20)
    b = miso_cpp.minimize(fv, BOUNDS, seed=3, max_iter=20, vectorized=True)
    assert a.fun == pytest.approx(b.fun, rel=1e-12) and a.nfev == b.nfev


@pytest.mark.parametrize(
    ("make", "returned"),
    [(lambda S: np.zeros((S, 2)), r"\(30, 2\)"), (lambda S: np.zeros((2, S)), r"\(2, 30\)"),
     (lambda S: np.zeros(S + 1), r"\(31,\)"), (lambda S: np.zeros((S, 1, 1)), r"\(30, 1, 1\)"),
     (lambda S: 1.0, r"\(\)")],
)
def test_wrong_vectorized_shapes_say_what_was_returned_and_expected(make, returned):
    with pytest.raises(ValueError, match=rf"returned an array of shape {returned} for a population of 30 points; "
                                         r"expected an array of shape \(30,\)"):
        miso_cpp.minimize(lambda X: make(X.shape[1]), BOUNDS, seed=1, max_iter=2, vectorized=True)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"pop_size": 2**70}, r"pop_size must be an integer in \[1, 1000000\]"),
        ({"pop_size": 10**7}, r"pop_size must be an integer in \[1, 1000000\]"),
        ({"max_evals": 10**30, "max_iter": None}, r"max_evals must be an integer in \[0, 1000000000000\]"),
        ({"max_iter": 2**64}, r"max_iter must be an integer in \[0, 1000000000000\]"),
        ({"max_iter": np.uint64(2**63 + 5)}, r"max_iter must be an integer in \[0, "),
        ({"seed": 2**70}, r"seed must be an integer in \[0, 2\*\*64\)"),
        ({"seed": 1.5}, "seed must be an int"),
        ({"pop_size": None}, "pop_size must be an integer"),
        ({"options": {"egg_draw": 1}}, r"parameter 'egg_draw' of MISO is a choice: expected one of: scalar, per_dim"),
        ({"options": {"c1": True}}, r"parameter 'c1' of MISO is a real number in \[0, 1000000\], not a bool"),
        ({"options": {"c1": "0.5"}}, r"parameter 'c1' of MISO must be a real number .* got '0.5' of type str"),
        ({"options": {"c1": np.nan}}, r"invalid value nan for parameter 'c1' of MISO"),
        ({"options": {"c1": np.inf}}, r"invalid value inf for parameter 'c1' of MISO"),
        ({"options": {"c1": [0.5]}}, r"parameter 'c1' of MISO must be a real number"),
        ({"options": {"use_levy": 0.5}}, r"invalid value 0.5 for parameter 'use_levy' of MISO: expected \[0, 1\] "
                                         r"\(integer\)"),
        ({"options": {"nope": 1}}, "unknown parameter 'nope' for MISO; known parameters: c1, c2"),
        ({"options": [("c1", 1)]}, "options must be a dict"),
        ({"max_time": -1}, r"max_time must be a real number in \[0, inf\], got -1"),
        ({"max_time": np.nan}, r"max_time .* got nan"),
        ({"max_time": "10"}, r"max_time .* got '10' of type str"),
        ({"stopval": np.nan}, "stopval must be .* got nan"),
        ({"stopval": np.inf}, "stopval must be .* got inf"),
        ({"stopval": "1"}, "stopval must be .* got '1' of type str"),
        ({"stopval": True}, "stopval must be .* got True of type bool"),
        ({"options": {"polish_method": "foo"}}, r"options\['polish_method'\] is set but polish=False"),
        ({"options": {"polish_fraction": 0.2}}, r"options\['polish_fraction'\] is set but polish=False"),
        ({"polish": True, "options": {"polish_method": 3}}, "polish_method must be a string"),
        ({"polish": True, "options": {"polish_fraction": 1.0}}, r"polish_fraction must be a real number in \(0, 1\)"),
        ({"polish": True, "options": {"polish_method": "foo"}}, "unknown polish_method 'foo'"),
        ({"options": {"penalty": -1.0}}, r"penalty must be a real number in \[0, inf\)"),
        ({"options": {"penalty": np.inf}}, r"penalty must be a real number in \[0, inf\)"),
        ({"options": {"penalty_power": 0}}, r"penalty_power must be a real number in \(0, inf\)"),
        ({"options": {"feasibility_tol": np.nan}}, "feasibility_tol must be"),
        ({"polish": "yes"}, "polish must be True or False"),
        ({"vectorized": 1}, "vectorized must be True or False"),
        ({"record_diagnostics": None}, "record_diagnostics must be True or False"),
        ({"callback": 3}, "callback must be callable"),
        ({"constraint_handling": 1}, "constraint_handling must be a handler name"),
    ],
)
def test_options_of_the_wrong_kind_name_the_parameter(kwargs, match):
    calls = {"n": 0}

    def f(x):
        calls["n"] += 1
        return float(x.sum())

    with pytest.raises(ValueError, match=match) as info:
        miso_cpp.minimize(f, [(0, 1)] * 2, **kwargs)
    assert "Unable to cast" not in str(info.value)
    assert calls["n"] == 0  # refused before any evaluation


@pytest.mark.parametrize("method", METHODS)
def test_every_registered_parameter_is_checked_from_its_spec(method):
    """The checks are driven by the specs the registry exports, so they hold for every method."""
    spec = next(m for m in miso_cpp.methods() if m["name"] == method)
    for p in spec["params"]:
        name = p["name"]
        bad = [np.nan, np.inf, "x", None, [1]]
        if p.get("choices"):
            bad += [0, 1.0]
        elif not (p["integer"] and p["min"] == 0 and p["max"] == 1):
            bad += [True]
        for value in bad:
            with pytest.raises(ValueError, match=f"'{name}' of {method}"):
                miso_cpp.minimize(shifted_sphere, BOUNDS, method=method, max_iter=2, options={name: value})


def test_run_binding_refuses_unknown_keys_and_wrong_types():
    p = miso_cpp.classic("sphere", 3)
    with pytest.raises(ValueError, match="unknown run option 'max_evalz'"):
        miso_cpp._core.run("MISO", p, {"max_evalz": 100, "max_iter": 2})
    with pytest.raises(ValueError, match=r"pop_size must be an integer in \[1, 1000000\], got 'a'"):
        miso_cpp._core.run("MISO", p, {"pop_size": "a"})
    with pytest.raises(ValueError, match="polish must be True or False"):
        miso_cpp._core.run("MISO", p, {"polish": 1})
    with pytest.raises(ValueError, match="parameter 'c1' of MISO must be a real number"):
        miso_cpp._core.run("MISO", p, {"params": {"c1": [1]}})


@pytest.mark.parametrize("shift", [np.nan, [0.0, np.inf, 0.0]])
def test_classic_problems_refuse_non_finite_shifts(shift):
    with pytest.raises(ValueError, match="shift.* is not finite"):
        miso_cpp.classic("sphere", 3, shift=shift)
    with pytest.raises(ValueError, match="bound must be a finite number >= 0"):
        miso_cpp.classic("sphere", 3, bound=-1.0)


@pytest.mark.parametrize("method", METHODS)
def test_max_evals_rule_for_every_method(method):
    """With max_evals = B and max_iter=None every method spends exactly B; a B below the initial
    population (pop_size, or the method's own initial population when larger) is refused, with or
    without max_iter."""
    with pytest.raises(ValueError, match=r"max_evals 1 is smaller than the (\d+) evaluations") as e:
        miso_cpp.minimize(shifted_sphere, BOUNDS, method=method, pop_size=12, max_iter=None, max_evals=1)
    need = int(re.search(r"smaller than the (\d+) evaluations", str(e.value)).group(1))
    assert 12 <= need <= 257
    for budget in sorted({need, need + 1, 257, 1001}):
        seen = []
        r = miso_cpp.minimize(lambda x: seen.append(1) or shifted_sphere(x), BOUNDS, method=method, seed=2,
                              pop_size=12, max_iter=None, max_evals=budget)
        assert r.nfev == len(seen) == budget and r.status == 5, (budget, r.nfev, r.message)
    for max_iter in (None, 10):
        with pytest.raises(ValueError, match=rf"max_evals 3 is smaller than the {need} evaluations of .*initial population"):
            miso_cpp.minimize(shifted_sphere, BOUNDS, method=method, pop_size=12, max_iter=max_iter, max_evals=3)


def test_polish_on_a_large_problem_is_bounded_and_reported():
    D = 1200  # above the documented limit of D = 1000 for methods with D^2 memory
    p = miso_cpp.classic("sphere", D, shift=0.5)
    r = miso_cpp.minimize(p, seed=1, pop_size=4, max_iter=None, max_evals=3000, polish=True,
                          options={"polish_fraction": 0.5})
    assert r.polish_method == "LN_SBPLX" and r.polish_nfev > 0 and r.nfev <= 3000
    assert "LN_SBPLX" in r.message and r.status == 5 and r.success
    with pytest.raises(ValueError, match="above D = 1000 the polish runs only LN_SBPLX"):
        miso_cpp.minimize(p, seed=1, pop_size=4, max_iter=None, max_evals=3000, polish=True,
                          options={"polish_method": "LN_BOBYQA"})


def test_a_failed_polish_is_reported_not_a_success():
    # NLopt's GN_AGS refuses more than 10 dimensions (INVALID_ARGS) before evaluating anything.
    r = miso_cpp.minimize(lambda x: float(1.0 + (x**2).sum()), [(-5, 5)] * 12, seed=1, pop_size=10, max_iter=None,
                          max_evals=400,
                          polish=True, options={"polish_method": "GN_AGS"})
    assert not r.success and r.status == -2 and r.polish_nfev == 0 and r.polish_method == "GN_AGS"
    assert "GN_AGS" in r.message and "INVALID_ARGS after 0 evaluations" in r.message
    assert np.isfinite(r.fun) and r.x.shape == (12,)


def test_keyboard_interrupt_arrives_during_the_polish_of_a_cpp_problem():
    """The polish of a C++ problem runs in NLopt's loop; Ctrl-C must still arrive within a poll.
    The polish here has 10^9 evaluations (minutes to hours); the interrupt comes after 0.5 s."""
    import time

    p = miso_cpp.classic("rastrigin", 10)
    start = time.monotonic()
    with interrupt_after(0.5), pytest.raises(KeyboardInterrupt):
        miso_cpp.minimize(p, seed=1, pop_size=10, max_iter=2, max_evals=10**9, polish=True, max_time=120,
                          options={"polish_method": "GN_ISRES", "polish_fraction": 0.999})
    assert time.monotonic() - start < 10.0  # a correctness bound (not a benchmark): the old code took minutes


def test_import_leaves_scipy_optimize_and_stats_until_they_are_needed():
    # scipy.optimize takes about a second to import: the package loads it only to build a result,
    # and still recognises scipy's Bounds and constraints made after it was imported.
    import subprocess
    import sys

    code = (
        "import sys, numpy as np, miso_cpp\n"
        "print(sorted(m for m in ('scipy.optimize', 'scipy.stats') if m in sys.modules))\n"
        "from scipy.optimize import Bounds, NonlinearConstraint\n"
        "r = miso_cpp.minimize(lambda x: float(x @ x), Bounds([-1, -1], [1, 2]), max_evals=300, seed=1,\n"
        "                      constraints=NonlinearConstraint(lambda x: x[0] + x[1], 0.5, np.inf))\n"
        "print(type(r).__module__, r.x.shape, bool(r.x[0] + r.x[1] >= 0.5 - 1e-9))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "[]"
    assert out[1] == "scipy.optimize._optimize (2,) True"
