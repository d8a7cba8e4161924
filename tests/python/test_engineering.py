"""Python interface of the engineering problems, checked against the reference vectors (tests/reference/problems)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from miso_cpp import _core
from miso_cpp.engineering import engineering, engineering_problems, engineering_variants
from reference_data import REFERENCE as REFERENCE_DIR

REFERENCE = REFERENCE_DIR / "problems"

NAMES = {
    "WBD": "welded_beam",
    "TCSD": "spring",
    "CBD": "cantilever_beam",
    "REBD": "rolling_bearing",
    "SRD": "speed_reducer",
    "TBTD": "three_bar_truss",
}


def load(abbrev: str) -> dict:
    return json.loads((REFERENCE / f"{abbrev}.json").read_text())


def close(a, b, rel=1e-9):
    """1e-9 relative with the magnitude floored at 1 (constraint values near zero)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.all(np.abs(a - b) <= rel * np.maximum(1.0, np.abs(b)))


def test_listing_is_the_paper_order():
    assert engineering_problems() == list(NAMES.values())


@pytest.mark.parametrize("abbrev", list(NAMES))
def test_reference_vectors(abbrev):
    ref = load(abbrev)
    p = engineering(NAMES[abbrev])
    assert p.name == NAMES[abbrev]
    if hasattr(_core, "Problem"):  # the generic class, once bind_core binds it
        assert isinstance(p, _core.Problem)
    np.testing.assert_allclose(p.lower, [b[0] for b in ref["bounds"]], rtol=0, atol=0)
    np.testing.assert_allclose(p.upper, [b[1] for b in ref["bounds"]], rtol=0, atol=0)
    points = [{"x": ref["xstar"], "f": ref["f_xstar"], "g": ref["g_xstar"]}] + ref["points"]
    for pt in points:
        x = np.array(pt["x"])
        assert abs(p.objective(x) - pt["f"]) <= 1e-9 * abs(pt["f"])
        assert abs(p(x) - pt["f"]) <= 1e-9 * abs(pt["f"])
        g = p.constraints(x)
        assert g.shape == (p.n_ineq,)
        assert close(g, pt["g"]), (g, pt["g"])
        if "feasible" in pt:
            # The reference's flag is about the constraints; outside the box a point is infeasible.
            in_box = bool(np.all(x >= p.lower) and np.all(x <= p.upper))
            assert p.is_feasible(x) == (pt["feasible"] and in_box)


@pytest.mark.parametrize("abbrev", list(NAMES))
def test_optimum(abbrev):
    ref = load(abbrev)
    p = engineering(abbrev)  # the paper's abbreviations are accepted too
    assert abs(p.optimum - ref["f_ref"]) <= 1e-10 * abs(ref["f_ref"])
    np.testing.assert_allclose(p.optimum_x, ref["xstar"], rtol=0, atol=1e-9)
    assert abs(p.objective(p.optimum_x) - ref["f_ref"]) <= 1e-9 * abs(ref["f_ref"])
    assert p.is_feasible(p.optimum_x)
    assert p.optimum_source
    best = np.array(ref["search"]["best_x"])
    assert p.is_feasible(best)
    assert p.objective(best) >= ref["f_ref"] * (1 - 1e-7)


def test_welded_beam_tolerance_is_documented_value():
    p = engineering("welded_beam")
    assert p.feasibility_tolerance == 1e-5
    assert 1e-6 < p.max_violation(p.optimum_x) < 3.6e-6
    # One step beyond the tolerance on the shear stress is infeasible.
    x = p.optimum_x.copy()
    x[0] *= 0.999
    assert not p.is_feasible(x)


def test_evaluate_batch_matches_objective():
    rng = np.random.default_rng(3)
    for name in engineering_problems():
        p = engineering(name)
        X = p.lower + (p.upper - p.lower) * rng.uniform(0.05, 1.0, size=(8, p.dim))  # one row per point
        f = p.evaluate_batch(X)
        np.testing.assert_array_equal(f, [p.objective(x) for x in X])


def test_variants():
    assert engineering_variants("welded_beam") == ["cec2020", "textbook", "coello"]
    assert engineering_variants("REBD") == ["min", "max"]
    for name in engineering_problems():
        assert engineering(name).variant == engineering_variants(name)[0]
    bearing_max = engineering("rolling_bearing", "max")
    x = bearing_max.optimum_x
    assert bearing_max.objective(x) == pytest.approx(-81859.7416, rel=1e-9)
    assert engineering("rolling_bearing").objective(x) == -bearing_max.objective(x)
    assert engineering("speed_reducer", "golinski").optimum == pytest.approx(2994.4710661, rel=1e-10)


def test_rolling_bearing_rounds_z():
    p = engineering("rolling_bearing")
    assert p.integer_variables == [2]
    x = p.optimum_x.copy()
    x[2] = 5.3
    assert p.repair(x)[2] == 5.0
    assert p.objective(x) == p.objective(p.repair(x))
    x[2] = 5.5
    assert p.repair(x)[2] == 6.0


def test_bad_input():
    with pytest.raises(ValueError, match="pressure_vessel.*welded_beam.*three_bar_truss"):
        engineering("pressure_vessel")
    with pytest.raises(ValueError, match="textbook"):
        engineering("welded_beam", "classic")
    with pytest.raises(ValueError):
        engineering(3)
    p = engineering("spring")
    with pytest.raises(ValueError, match="length 2, expected 3"):
        p.objective([0.1, 0.3])
    with pytest.raises(ValueError, match="length 4, expected 3"):
        p.constraints([0.1, 0.3, 5.0, 1.0])
    with pytest.raises(ValueError, match="length"):
        p.is_feasible([0.1])
    with pytest.raises(ValueError, match=r"x\[0\] is not finite"):
        p.objective([np.nan, 0.3, 5.0])


def test_minimize_reports_objective_violation_and_feasibility():
    import miso_cpp

    p = engineering("speed_reducer")
    r = miso_cpp.minimize(p, method="MISO", seed=1, constraint_handling="deb")
    assert r.feasible and p.is_feasible(r.x)
    assert r.violation <= p.feasibility_tolerance
    assert r.fun >= p.optimum * (1 - 1e-9)
    assert abs(r.fun - p.objective(r.x)) <= 1e-12 * abs(r.fun)


@pytest.mark.parametrize("name", ["spring", "welded_beam"])
def test_constrained_polish_reaches_the_optimum(name):
    """MISO + polish: COBYLA is handed g(x) <= 0 and slides along the active constraints."""
    import miso_cpp

    p = engineering(name)
    for seed in (3, 4):
        plain = miso_cpp.minimize(p, method="MISO", seed=seed)
        r = miso_cpp.minimize(p, method="MISO", seed=seed, polish=True)
        assert r.polish_method == "LN_COBYLA" and plain.polish_method == ""
        assert 0 < r.polish_nfev and r.nfev <= 15030
        assert r.feasible and p.is_feasible(r.x)
        assert abs(r.fun - p.optimum) <= 1e-7 * abs(p.optimum)
        assert r.fun <= plain.fun * (1 + 1e-12)


def test_polish_method_errors_name_the_method_before_any_evaluation():
    import miso_cpp

    calls = []

    def f(x):
        calls.append(1)
        return float(np.sum(x * x))

    for bad in ("LD_MMA", "LN_AUGLAG", "NOT_A_METHOD"):
        with pytest.raises(ValueError, match=bad):
            miso_cpp.minimize(f, [(-1, 1)] * 3, method="SO", polish=True, options={"polish_method": bad})
    assert calls == []
    r = miso_cpp.minimize(f, [(-1, 1)] * 3, method="SO", seed=0, polish=True, max_iter=20)
    assert r.polish_method == "LN_BOBYQA"


@pytest.mark.parametrize("name", engineering_problems())
def test_points_outside_the_box_are_infeasible(name):
    """Every problem: outside its box a design is infeasible, and the violation counts the distance."""
    p = engineering(name)
    xstar = np.asarray(p.optimum_x, float)
    assert p.is_feasible(xstar)
    below = np.asarray(p.lower) - 5.0  # the cantilever beam here had a negative weight and was "feasible"
    assert not p.is_feasible(below)
    for i in range(p.dim):
        span = p.upper[i] - p.lower[i]
        x = xstar.copy()
        x[i] = p.upper[i] + 0.5 * span
        assert not p.is_feasible(x)
        try:
            mv, tv = p.max_violation(x), p.total_violation(x)
        except ValueError:  # a formula undefined out there (REBD with Db > Dm) is refused: fine
            continue
        assert mv >= 0.5 * span * (1 - 1e-12)
        assert tv >= 0.5 * span * (1 - 1e-12)
