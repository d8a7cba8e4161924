"""The UAV model's numbers: costs and terms of fixed populations under every scenario option, at several
batch sizes and through cost/terms/initial_population.

Two claims, each tested where it holds:

* On one machine the model gives a row the same IEEE bits at every batch size, in a one-point call,
  from a Fortran-ordered copy, nested lists or a strided view. The committed reproduction tables rest
  on this (under the death penalty one last-bit change on a constraint boundary turns into 1e33), and
  the test computes both sides itself, so it holds on any CPU.
* Against the golden file (data/uav_model_bits.json, hex floats written by ``write_golden`` below with
  the model of commit e3f4578, before its evaluation was optimised) the values agree within
  GOLDEN_ULPS units in the last place of the term's scale, and the feasibility flags exactly. Bits
  cannot be compared across machines: numpy's own vectorised functions (exp, sin, hypot, ... with
  their AVX2 / AVX-512 paths) differ in the last bits between CPUs and numpy versions. The scale of a
  term is its largest magnitude among the rows of the same feasibility, and at least the largest
  bound of the box: clearance, penetration and threat margin are differences of heights and distances
  of that size, so their error is bounded in ulps of those magnitudes, not of the (possibly tiny)
  result. Measured on an Intel Xeon with AVX-512 against the file written elsewhere: worst 131 ulp of
  the scale (a clearance), most differences 1-4 ulp; GOLDEN_ULPS = 256 leaves 2x room and still
  catches any change of the model's formulas.
  Do not rewrite the file unless the model is meant to change (and then the reproduction tables must
  be redone as well).
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from miso_cpp.uav import PathProblem, paper_scenario
from miso_cpp.uav.terrain import FixedXTerrain, terrain_height

GOLDEN = Path(__file__).resolve().parent / "data" / "uav_model_bits.json"
BATCH_SIZES = (1, 2, 7, 30, 64)
N_ROWS = 64
N_SINGLE = 7  # rows also costed one by one through cost(v) and terms(v)
GOLDEN_ULPS = 256  # see the module docstring

_MANY_PEAKS = (
    (60.0, 60.0, 50.0, 20.0, 20.0),
    (100.0, 100.0, 60.0, 35.0, 25.0),
    (180.0, 160.0, 80.0, 20.0, 30.0),
    (50.0, 140.0, 70.0, 20.0),
    (150.0, 45.0, 65.0, 15.0, 15.0),
    (110.0, 150.0, -4.0, 19.0, 9.0),
    (170.0, 120.0, 50.0, 15.0, 15.0),
    (20.0, 90.0, 40.0, 11.0, 17.0),
    (130.0, 10.0, 30.0, 25.0, 12.0),
)
_MANY_THREATS = ((50.0, 140.0, 30.0), (120.0, 60.0, 18.0), (160.0, 150.0, 12.5))

#: name -> (scenario changes, check_bounds); together they take every option of the model.
CASES = {
    "paper": ({}, True),
    "graded": ({"infeasible": "graded"}, True),
    "sqrt_sum_sq": ({"height_term": "sqrt_sum_sq"}, True),
    "path_smoothness": ({"smoothness_points": "path"}, True),
    "xy": ({"terrain_args": "xy"}, True),
    "many_death": ({"n_nodes": 3, "peaks": _MANY_PEAKS, "threats": _MANY_THREATS, "peak_base": 1.5,
                    "surface_coefficients": (1.0, 0.5, 2.0, 0.3, 1.5, 0.7, 1.0), "n_samples": 57,
                    "end": (200.0, 200.0, 40.0)}, True),
    "many_graded_xy": ({"n_nodes": 3, "peaks": _MANY_PEAKS, "threats": _MANY_THREATS,
                        "infeasible": "graded", "terrain_args": "xy", "height_term": "sqrt_sum_sq",
                        "smoothness_points": "path", "n_samples": 31, "phi": 1.0,
                        "weights": (0.5, 0.3, 0.2), "end": (200.0, 200.0, 40.0)}, False),
    "one_node_unbounded": ({"n_nodes": 1, "graded_weight": 7.0, "infeasible": "graded"}, False),
}


def _problem(case: str) -> PathProblem:
    changes, check_bounds = CASES[case]
    return PathProblem(paper_scenario(name=case, **changes), check_bounds=check_bounds)


def _hex(a) -> str:
    """The float64 values of a, flattened, as space-separated float.hex strings."""
    return " ".join(float(x).hex() for x in np.asarray(a, dtype=float).ravel())


def _unhex(text: str, shape=None) -> np.ndarray:
    a = np.array([float.fromhex(s) for s in text.split()])
    return a.reshape(shape) if shape is not None else a


def _rows(text: str, rows: slice) -> str:
    return " ".join(text.split()[rows])


def _population(p: PathProblem, seed: int) -> np.ndarray:
    """N_ROWS rows: feasible starts, uniform draws, the bound corners (and, without bound checks,
    points outside the bounds), shuffled so that every prefix mixes them."""
    rng = np.random.default_rng(seed)
    lo, hi = p.lower, p.upper
    rows = [p.initial_population(rng, 28), lo + (hi - lo) * rng.random((28, p.dim)),
            np.array([lo, hi, (lo + hi) / 2])]
    if p.check_bounds:
        rows.append(lo + (hi - lo) * rng.random((N_ROWS - 59, p.dim)))
    else:
        rows.append(lo - 0.5 * (hi - lo) + 2.0 * (hi - lo) * rng.random((N_ROWS - 59, p.dim)))
    V = np.concatenate(rows)
    return V[rng.permutation(N_ROWS)]


def _terms_hex(t: dict) -> dict:
    return {k: ("".join("1" if x else "0" for x in a) if k == "feasible" else _hex(a)) for k, a in t.items()}


def _path_digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()


def _record(case: str, seed: int) -> dict:
    p = _problem(case)
    V = _population(p, seed)
    full = p.terms_batch(V)
    for k in BATCH_SIZES:  # the model must already give every row the same bits at any batch size
        part = p.terms_batch(V[:k])
        for key, a in part.items():
            assert np.array_equal(a, full[key][:k]), (case, k, key)
    for i, v in enumerate(V[:N_SINGLE]):  # and a one-point call the bits of its row in a batch
        assert p.cost(v) == full["cost"][i], (case, i)
        for key, x in p.terms(v).items():
            assert x == full[key][i], (case, i, key)
    ip_rng = np.random.default_rng(seed + 1)
    init = p.initial_population(ip_rng, 5)
    return {
        "population": _hex(V),
        "terms": _terms_hex(full),
        "single_cost": _hex([p.cost(v) for v in V[:N_SINGLE]]),
        "control_points_sha256": [_path_digest(p.control_points(v)) for v in V[:3]],
        "path_sha256": [_path_digest(p.path(v)) for v in V[:3]],
        "initial_population": _hex(init),
        "initial_population_tested": p.last_init_evaluations,
        "initial_population_seed": seed + 1,
    }


def write_golden() -> None:
    cases = {case: _record(case, 1000 + i) for i, case in enumerate(CASES)}
    doc = {
        "about": "UAV model bits: see tests/python/test_uav_model_bits.py (written by its write_golden; "
                 "floats are float.hex strings, path and control points as SHA-256 of little-endian float64)",
        "numpy": np.__version__,
        "cases": cases,
    }
    GOLDEN.write_text(json.dumps(doc, indent=1) + "\n")


@pytest.fixture(scope="module")
def golden():
    return json.loads(GOLDEN.read_text())["cases"]


def _assert_terms_equal(got: dict, want: dict, what: str) -> None:
    """Bit for bit (both computed here)."""
    assert set(got) == set(want), what
    for key, a in got.items():
        assert _hex(a) == _hex(want[key]), (what, key)


WORST_ULPS = [0.0]  # the largest error seen, in ulps of the scale (reported by the last test)


def _assert_near_golden(got: dict, want: dict, rows: slice, what: str, box: float) -> None:
    """Feasibility exactly; every other term within GOLDEN_ULPS of its scale (see the docstring)."""
    assert set(got) == set(want), what
    assert "".join("1" if x else "0" for x in got["feasible"]) == want["feasible"][rows], (what, "feasible")
    for key, a in got.items():
        if key == "feasible":
            continue
        a = np.asarray(a, dtype=float)
        w = _unhex(want[key])
        scale = np.empty(w.size)
        for flag in (True, False):
            group = np.array([c == "1" for c in want["feasible"]]) == flag
            scale[group] = max(np.abs(w[group]).max(initial=0.0), box)
        w, scale = w[rows], scale[rows]
        assert np.array_equal(np.isfinite(a), np.isfinite(w)), (what, key)
        fin = np.isfinite(w)
        assert np.array_equal(a[~fin], w[~fin]), (what, key)
        err = np.abs(a[fin] - w[fin])
        ulps = err / np.spacing(np.maximum(scale[fin], np.abs(w[fin])))
        WORST_ULPS[0] = max(WORST_ULPS[0], float(ulps.max(initial=0.0)))
        assert (ulps <= GOLDEN_ULPS).all(), (what, key, float(ulps.max()))


@pytest.mark.parametrize("case", list(CASES))
def test_batches_of_every_size_give_the_bits_of_the_full_batch(golden, case):
    g = golden[case]
    p = _problem(case)
    V = _unhex(g["population"], (N_ROWS, p.dim))
    full = p.terms_batch(V)
    for k in BATCH_SIZES:
        _assert_terms_equal(p.terms_batch(V[:k]), {key: a[:k] for key, a in full.items()}, f"{case} terms_batch n={k}")
        want = _hex(full["cost"][:k])
        assert _hex(p.evaluate_batch(V[:k])) == want, f"{case} evaluate_batch n={k}"
        # the same rows handed over as a Fortran-ordered copy and as nested lists
        assert _hex(p.evaluate_batch(np.asfortranarray(V[:k]))) == want, case
        assert _hex(p.evaluate_batch(V[:k].tolist())) == want, case
    wide = np.zeros((N_ROWS, 2 * p.dim))
    wide[:, ::2] = V
    assert _hex(p.evaluate_batch(wide[:, ::2])) == _hex(full["cost"]), f"{case} strided view"


@pytest.mark.parametrize("case", list(CASES))
def test_the_golden_values_within_a_few_ulp(golden, case):
    g = golden[case]
    p = _problem(case)
    V = _unhex(g["population"], (N_ROWS, p.dim))
    box = float(np.abs(np.concatenate([p.lower, p.upper])).max())
    _assert_near_golden(p.terms_batch(V), g["terms"], slice(None), f"{case} terms_batch", box)
    assert g["single_cost"] == _rows(g["terms"]["cost"], slice(0, N_SINGLE))  # one-point costs = batch rows
    single = {"cost": [p.cost(v) for v in V[:N_SINGLE]], "feasible": [p.terms(v)["feasible"] for v in V[:N_SINGLE]]}
    _assert_near_golden(single, {"cost": g["terms"]["cost"], "feasible": g["terms"]["feasible"]},
                        slice(0, N_SINGLE), f"{case} cost(v)", box)
    print(f"worst difference to the golden file so far: {WORST_ULPS[0]:.0f} ulp of the scale")


@pytest.mark.parametrize("case", ["paper", "many_death", "many_graded_xy"])
def test_a_large_population_gives_the_bits_of_a_small_one(case):
    # so many rows that the terrain takes its peaks one at a time instead of in one block
    p = _problem(case)
    V = _population(p, 7)
    small = p.terms_batch(V)
    reps = FixedXTerrain.BLOCK_ELEMENTS // (N_ROWS * (p.n_nodes + p.scenario.n_samples)) + 1
    got = p.terms_batch(np.tile(V, (reps, 1)))
    for key, a in got.items():
        rows = a.reshape(reps, N_ROWS)
        assert all(np.array_equal(r, small[key]) for r in rows), key


@pytest.mark.parametrize("terrain_args", ["yx", "xy"])
def test_fixed_x_terrain_has_the_bits_of_terrain_height(terrain_args):
    changes, _ = CASES["many_death"]
    sc = paper_scenario(**dict(changes, terrain_args=terrain_args))
    rng = np.random.default_rng(11)
    X = rng.uniform(-50.0, 250.0, 37)
    for n in (1, 5, 400):  # 400 rows: more than one block of peaks
        Y = rng.uniform(-50.0, 250.0, (n, X.size))
        want = terrain_height(sc, X[None, :], Y)
        got = FixedXTerrain(sc, X)(Y)
        assert got.shape == want.shape and _hex(got) == _hex(want)


@pytest.mark.parametrize("case", list(CASES))
def test_one_point_calls_give_the_bits_of_their_batch_row(golden, case):
    g = golden[case]
    p = _problem(case)
    V = _unhex(g["population"], (N_ROWS, p.dim))
    full = p.terms_batch(V)
    assert _hex([p.cost(v) for v in V[:N_SINGLE]]) == _hex(full["cost"][:N_SINGLE])
    assert _hex([p(list(v)) for v in V[:N_SINGLE]]) == _hex(full["cost"][:N_SINGLE])
    for i, v in enumerate(V[:N_SINGLE]):
        t = p.terms(v)
        assert isinstance(t["feasible"], bool)
        assert all(type(x) is float for k, x in t.items() if k != "feasible")
        _assert_terms_equal({k: [x] for k, x in t.items()}, {k: a[i:i + 1] for k, a in full.items()}, f"{case} row {i}")
    # the path of a row does not depend on how the row is handed over
    for v in V[:3]:
        assert _path_digest(p.control_points(v)) == _path_digest(p.control_points(list(v)))
        assert _path_digest(p.path(v)) == _path_digest(p.path(np.asfortranarray(v[None, :])[0]))


@pytest.mark.parametrize("case", list(CASES))
def test_initial_population_gives_the_golden_bits(golden, case):
    g = golden[case]
    p = _problem(case)
    init = p.initial_population(np.random.default_rng(g["initial_population_seed"]), 5)
    assert _hex(init) == g["initial_population"]
    assert p.last_init_evaluations == g["initial_population_tested"]
    assert p.n_init_evaluations == g["initial_population_tested"]


def test_evaluation_counts_are_kept(golden):
    p = _problem("paper")
    V = _unhex(golden["paper"]["population"], (N_ROWS, p.dim))
    p.evaluate_batch(V[:30])
    p.cost(V[0])
    p.terms(V[1])
    p.terms_batch(V[:7])
    assert p.n_evaluations == 30 + 1 + 1 + 7


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    write_golden()
