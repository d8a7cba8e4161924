"""Problem objects of other libraries, bounds forms and the two batch conventions."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.optimize import Bounds

import miso_cpp


class CocoLike:
    """The attributes of cocoex.Problem that minimize relies on."""

    def __init__(self, d):
        self.lower_bounds = np.full(d, -5.0)
        self.upper_bounds = np.full(d, 5.0)
        self.number_of_variables = d
        self.number_of_constraints = 0
        self.number_of_objectives = 1
        self.id = f"fake_d{d}"
        self.evaluations = 0

    def __call__(self, x):
        self.evaluations += 1
        assert np.shape(x) == (self.number_of_variables,)
        return float(np.sum((np.asarray(x) - 1.0) ** 2))


class _Bounds:
    def __init__(self, lb, ub):
        self.lb, self.ub = lb, ub


class _Meta:
    def __init__(self, n):
        self.n_variables = n
        self.name = "FakeIOH"
        self.instance = 1
        self.optimization_type = "OptimizationType.MIN"


class _State:
    evaluations = 0


class IohLike:
    def __init__(self, d):
        self.bounds = _Bounds(np.full(d, -5.0), np.full(d, 5.0))
        self.meta_data = _Meta(d)
        self.state = _State()

    def __call__(self, x):
        x = np.asarray(x)
        rows = x if x.ndim == 2 else x[None, :]
        self.state.evaluations += len(rows)
        f = np.sum(rows**2, axis=1)
        return f if x.ndim == 2 else float(f[0])


class PygmoLike:
    calls = 0

    def get_bounds(self):
        return ([-1.0, -2.0, -3.0], [1.0, 2.0, 3.0])

    def fitness(self, x):
        PygmoLike.calls += 1
        return [float(np.sum(np.abs(x)))]

    def get_name(self):
        return "pygmo-like"


class LowerUpper:
    def __init__(self):
        self.lower = [0.0, 1.0]
        self.upper = [2.0, 3.0]
        self.n = 0

    def __call__(self, x):
        self.n += 1
        return float(x[0] * x[1])


@pytest.mark.parametrize("budget", [57, 200])
def test_coco_like_object_without_adapter_and_strict_budget(budget):
    p = CocoLike(3)
    res = miso_cpp.minimize(p, method="SO", pop_size=10, max_iter=None, max_evals=budget, polish=True, seed=1)
    assert p.evaluations == res.nfev == budget
    assert res.fun < 60.0


def test_ioh_like_object_is_evaluated_by_populations_with_a_strict_budget():
    p = IohLike(4)
    res = miso_cpp.minimize(p, method="MISO", pop_size=10, max_iter=None, max_evals=133, seed=2)
    assert p.state.evaluations == res.nfev == 133
    maximise = IohLike(2)
    maximise.meta_data.optimization_type = "OptimizationType.MAX"
    with pytest.raises(ValueError, match="maximisation"):
        miso_cpp.minimize(maximise, max_iter=2)


def test_pygmo_like_and_lower_upper_objects():
    PygmoLike.calls = 0
    res = miso_cpp.minimize(PygmoLike(), method="GWO", pop_size=8, max_iter=5, seed=1)
    assert PygmoLike.calls == res.nfev
    assert np.all(np.abs(res.x) <= [1, 2, 3])
    p = LowerUpper()
    res = miso_cpp.minimize(p, method="GWO", pop_size=8, max_iter=5, seed=1)
    assert p.n == res.nfev and 0.0 <= res.x[0] <= 2.0 and 1.0 <= res.x[1] <= 3.0
    with pytest.raises(ValueError, match="dimension 2"):
        miso_cpp.minimize(LowerUpper(), [(0, 1)] * 3, max_iter=2)


def test_degenerate_bounds_warn():
    with pytest.warns(UserWarning, match="fix every variable"):
        res = miso_cpp.minimize(lambda x: float(x.sum()), ([0.0, 0.0], [1.0, 1.0]), "GWO", pop_size=5, max_iter=1)
    np.testing.assert_array_equal(res.x, [0.0, 1.0])  # read as pairs (0, 0) and (1, 1), as scipy reads it
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = miso_cpp.minimize(lambda x: float(x.sum()), Bounds([0.0, 0.0], [1.0, 1.0]), "GWO", pop_size=5,
                                max_iter=3, seed=1)
        miso_cpp.minimize(lambda x: float(x.sum()), [(0.0, 0.0), (0.0, 1.0)], "GWO", pop_size=5, max_iter=1)
    assert res.x.shape == (2,)


def test_vectorized_and_evaluate_batch_conventions_and_their_errors():
    seen = []

    def vec(X):
        seen.append(X.shape)
        return np.sum(X**2, axis=0)

    res = miso_cpp.minimize(vec, [(-1, 1)] * 3, "SO", vectorized=True, pop_size=7, max_iter=2, seed=1)
    assert seen[0] == (3, 7)  # (D, S), as scipy
    assert res.nfev == sum(s[1] for s in seen)
    # (S, 1) is accepted, as scipy accepts it
    res2 = miso_cpp.minimize(lambda X: np.sum(X**2, axis=0)[:, None], [(-1, 1)] * 3, "SO", vectorized=True,
                             pop_size=7, max_iter=2, seed=1)
    assert res2.fun == res.fun
    with pytest.raises(ValueError, match=r"received an array of shape \(D, S\) = \(3, 7\) and returned an array of shape \(3,\)"):
        miso_cpp.minimize(lambda X: np.sum(X**2, axis=1), [(-1, 1)] * 3, "SO", vectorized=True, pop_size=7,
                          max_iter=2)

    class Batch:
        lower = np.full(3, -1.0)
        upper = np.full(3, 1.0)

        def evaluate_batch(self, X):
            return np.sum(X**2, axis=0)  # wrong axis: gets (N, D)

    with pytest.raises(ValueError, match=r"received an array of shape \(N, D\) = \(7, 3\) and returned an array of shape \(3,\)"):
        miso_cpp.minimize(Batch(), method="SO", pop_size=7, max_iter=2)


def test_docstrings_state_both_conventions():
    doc = miso_cpp.minimize.__doc__
    assert "(D, S)" in doc and "(N, D)" in doc and "Bounds" in doc and "cocoex" in doc and "workers" in doc


def test_errors_stay_value_errors_after_importing_other_extension_modules():
    """minionpy registers a global pybind11 translator (std::exception -> RuntimeError) when it is imported
    after miso_cpp; ours is local, so it is tried first."""
    import miso_cpp

    import minionpy  # noqa: F401
    import minionpy  # noqa: F401

    with pytest.raises(ValueError, match="function number must be in 1..30, got 0"):
        miso_cpp.cec2017(0, 10)
    with pytest.raises(ValueError, match="pop_size"):
        miso_cpp.minimize(lambda x: float(x[0]), [(0, 1)], pop_size=1, max_iter=2)
