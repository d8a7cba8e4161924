"""miso_cpp.Optimizer: ask/tell gives exactly what minimize gives, for every registered method."""

from __future__ import annotations

import copy
import gc
import os
import pickle
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import miso_cpp
from miso_cpp import Optimizer


def sphere_plus(x):
    return float(np.sum((x - 0.3) ** 2) + np.cos(3.0 * x[0]))


BOUNDS = [(-2.0, 3.0), (-1.0, 1.0), (-4.0, 0.5)]

CASES = [
    pytest.param(dict(max_iter=5), id="max_iter"),
    pytest.param(dict(max_iter=None, max_evals=97), id="max_evals"),
    pytest.param(dict(max_iter=5, polish=True), id="max_iter-polish"),
    pytest.param(dict(max_iter=None, max_evals=131, polish=True), id="max_evals-polish"),
]


def drive(opt, fun, constraints=None):
    sizes = []
    while not opt.done:
        X = opt.ask()
        assert X.ndim == 2 and X.shape[0] > 0 and X.shape[1] == opt.dim
        sizes.append(X.shape[0])
        f = np.array([fun(x) for x in X])
        g = None if constraints is None else np.array([constraints(x) for x in X])
        opt.tell(X, f, g)
    assert opt.ask().shape == (0, opt.dim)
    return opt.result, sizes


def assert_same(a, b):
    np.testing.assert_array_equal(a.x, b.x)
    assert a.fun == b.fun or (np.isnan(a.fun) and np.isnan(b.fun))
    for key in ("nfev", "nit", "status", "message", "violation", "feasible", "success", "polish_nfev",
                "polish_method", "seed", "method"):
        assert a[key] == b[key], key
    assert a.history.keys() == b.history.keys()
    for key in a.history:
        np.testing.assert_array_equal(a.history[key], b.history[key], err_msg=key)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", miso_cpp.registry.BUILTIN_METHODS)
def test_ask_tell_equals_minimize_unconstrained(method, case):
    kw = dict(pop_size=10, seed=4242, record_diagnostics=True, **case)
    direct = miso_cpp.minimize(sphere_plus, BOUNDS, method, **kw)
    told, _ = drive(Optimizer(method, BOUNDS, **kw), sphere_plus)
    assert_same(direct, told)


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("method", miso_cpp.registry.BUILTIN_METHODS)
def test_ask_tell_equals_minimize_constrained(method, case):
    p = miso_cpp.engineering("rolling_bearing")  # 10 constraints, an integer variable, its own tolerance
    kw = dict(pop_size=10, seed=99, constraint_handling="deb", **case)
    if kw.get("max_evals"):
        try:
            direct = miso_cpp.minimize(p, method=method, **kw)
        except ValueError as e:
            # A budget below the method's real initial population (L-SHADE's 18 D, NLopt's own
            # population): both entry points refuse it, with the same message.
            assert "evaluations of" in str(e) and "initial population" in str(e)
            with pytest.raises(ValueError) as told_error:
                Optimizer(method, p, **kw)
            assert str(told_error.value) == str(e)
            return
    direct = miso_cpp.minimize(p, method=method, **kw)
    told, _ = drive(Optimizer(method, p, **kw), lambda x: p(x), p.constraints)
    assert_same(direct, told)
    assert told.history["nfev"][-1] == told.nfev


def test_batches_are_populations_or_points():
    # SO evaluates whole populations; the NLopt polish asks one point at a time.
    _, sizes = drive(Optimizer("SO", BOUNDS, pop_size=12, max_iter=None, max_evals=200, polish=True, seed=1),
                     sphere_plus)
    assert sizes[0] == 12
    assert sizes[-1] == 1
    assert sum(sizes) == 200 or sizes.count(1) > 0


def test_nan_and_inf_are_treated_as_minimize_treats_them():
    def f(x):
        if x[0] > 1.0:
            return float("nan")
        if x[1] > 0.5:
            return float("inf")
        return sphere_plus(x)

    for method in ("MISO", "GWO"):
        kw = dict(pop_size=8, max_iter=6, seed=5)
        assert_same(miso_cpp.minimize(f, BOUNDS, method, **kw), drive(Optimizer(method, BOUNDS, **kw), f)[0])


def test_same_validation_as_minimize():
    for kw in (dict(pop_size=1), dict(max_iter=0), dict(max_iter=-1), dict(options={"nope": 1}),
               dict(constraint_handling="x"), dict(seed=-3)):
        with pytest.raises(ValueError):
            miso_cpp.minimize(sphere_plus, BOUNDS, "MISO", **kw)
        with pytest.raises(ValueError):
            Optimizer("MISO", BOUNDS, **kw)
    with pytest.raises(ValueError, match="unknown method"):
        Optimizer("nope", BOUNDS)
    with pytest.raises(ValueError, match="bounds are required"):
        Optimizer("MISO")
    with pytest.raises(ValueError, match="n_constraints"):
        Optimizer("MISO", BOUNDS, n_constraints=-1)


def test_tell_errors_are_clear():
    opt = Optimizer("GWO", BOUNDS, pop_size=6, max_iter=2, seed=3, n_constraints=2)
    X = opt.ask()
    assert X.shape == (6, 3)
    np.testing.assert_array_equal(opt.ask(), X)  # asking again returns the same points
    f = np.arange(6.0)
    g = np.zeros((6, 2))
    with pytest.raises(ValueError, match="not done"):
        opt.result
    with pytest.raises(ValueError, match=r"X has shape \(5, 3\) but ask\(\) returned shape \(6, 3\)"):
        opt.tell(X[:5], f[:5], g[:5])
    with pytest.raises(ValueError, match=r"X has shape \(3, 6\)"):
        opt.tell(X.T, f, g)
    with pytest.raises(ValueError, match=r"f is an array of shape \(5,\) for a population of 6 points; expected an array of shape \(6,\)"):
        opt.tell(X, f[:5], g)
    with pytest.raises(ValueError, match="pass g with shape"):
        opt.tell(X, f)
    with pytest.raises(ValueError, match=r"g has shape \(2, 6\)"):
        opt.tell(X, f, g.T)
    moved = X.copy()
    moved[4, 1] = np.nextafter(moved[4, 1], np.inf)
    with pytest.raises(ValueError, match="point 4 is not the point ask"):
        opt.tell(moved, f, g)
    opt.tell(X, f, g)
    with pytest.raises(ValueError, match="already told"):
        opt.tell(X, f, g)
    while not opt.done:
        Y = opt.ask()
        opt.tell(Y, Y.sum(axis=1), np.zeros((len(Y), 2)))
    with pytest.raises(ValueError, match="the run is done"):
        opt.tell(X, f, g)
    assert opt.result.nfev == opt.nfev
    unconstrained = Optimizer("GWO", BOUNDS, pop_size=6, max_iter=2, seed=3)
    with pytest.raises(ValueError, match="no constraints"):
        unconstrained.tell(unconstrained.ask(), f, g)


def test_stop_keeps_the_best_point_and_abandoned_optimizers_are_joined():
    opt = Optimizer("MISO", BOUNDS, pop_size=8, seed=1)
    X = opt.ask()
    f = np.array([sphere_plus(x) for x in X])
    opt.tell(X, f)
    opt.stop()
    assert opt.done
    res = opt.result
    assert res.status == -5 and not res.success
    assert res.nfev == 8
    np.testing.assert_array_equal(res.x, X[np.argmin(f)])
    opt.stop()
    del opt
    gc.collect()
    threads_before = _os_threads()
    alive = [Optimizer("SO", BOUNDS, pop_size=8, seed=2) for _ in range(5)]
    if threads_before is not None:
        assert _os_threads() == threads_before + 5  # one waiting worker thread each
    for o in alive:
        o.tell(o.ask(), np.ones(8))
    del alive, o  # dropped mid-run: the destructor stops and joins each worker
    gc.collect()
    if threads_before is not None:
        assert _os_threads() == threads_before


def _os_threads():
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return None


def test_copy_and_pickle_mid_run_resume_identically():
    kw = dict(pop_size=9, max_iter=None, max_evals=150, polish=True, seed=11)
    full, _ = drive(Optimizer("MISO", BOUNDS, **kw), sphere_plus)
    opt = Optimizer("MISO", BOUNDS, **kw)
    for _ in range(4):
        X = opt.ask()
        opt.tell(X, [sphere_plus(x) for x in X])
    clone = copy.deepcopy(opt)
    np.testing.assert_array_equal(clone.ask(), opt.ask())
    assert clone.nfev == opt.nfev
    restored = pickle.loads(pickle.dumps(opt))
    assert_same(drive(opt, sphere_plus)[0], full)
    assert_same(drive(clone, sphere_plus)[0], full)
    assert_same(drive(restored, sphere_plus)[0], full)
    done = pickle.loads(pickle.dumps(opt))
    assert done.done
    assert_same(done.result, full)


def test_checkpoint_restart_in_another_process(tmp_path):
    kw = dict(pop_size=10, max_iter=12, seed=2026)
    full, _ = drive(Optimizer("SO", BOUNDS, **kw), sphere_plus)
    opt = Optimizer("SO", BOUNDS, **kw)
    for _ in range(5):
        X = opt.ask()
        opt.tell(X, [sphere_plus(x) for x in X])
    ckpt = tmp_path / "opt.pkl"
    ckpt.write_bytes(pickle.dumps(opt))
    del opt
    script = textwrap.dedent(
        f"""
        import pickle, sys
        import numpy as np
        def sphere_plus(x):
            return float(np.sum((x - 0.3) ** 2) + np.cos(3.0 * x[0]))
        opt = pickle.loads(open({str(ckpt)!r}, "rb").read())
        while not opt.done:
            X = opt.ask()
            opt.tell(X, [sphere_plus(x) for x in X])
        r = opt.result
        np.save({str(tmp_path / "x.npy")!r}, r.x)
        print(repr(float(r.fun)), r.nfev, r.nit)
        """
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True)
    fun, nfev, nit = out.stdout.split()
    assert float(fun) == full.fun
    assert (int(nfev), int(nit)) == (full.nfev, full.nit)
    np.testing.assert_array_equal(np.load(tmp_path / "x.npy"), full.x)


def test_problem_objects_and_foreign_objects_give_bounds():
    p = miso_cpp.engineering("spring")
    opt = Optimizer("MISO", p)
    assert opt.n_constraints == p.n_ineq and opt.dim == p.dim

    class LbUb:
        lb = [0.0, 0.0]
        ub = [1.0, 2.0]

        def __call__(self, x):
            return float(x.sum())

    o = Optimizer("MISO", LbUb(), pop_size=5, max_iter=1)
    assert (o.ask()[:, 1] <= 2.0).all() and o.dim == 2


def test_documented_ask_sizes_are_current():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "tools" / "ask_tell_table.py"
    spec = importlib.util.spec_from_file_location("ask_tell_table", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.current_doc_table() == mod.table(), "regenerate with: python tools/ask_tell_table.py --write"


# ---- watching a run: Optimizer.best, disp, the callback -------------------------------------------

@pytest.mark.parametrize("method", miso_cpp.method_names())
def test_best_is_the_best_told_so_far_and_the_result_at_the_end(method):
    opt = Optimizer(method, BOUNDS, pop_size=10, max_evals=150, seed=6, polish=True)
    with pytest.raises(ValueError, match="nothing has been told yet"):
        opt.best
    with pytest.raises(ValueError, match=r"\.best is the best point so far"):
        opt.result
    lowest = np.inf
    while not opt.done:
        X = opt.ask()
        f = np.array([sphere_plus(x) for x in X])
        opt.tell(X, f)
        lowest = min(lowest, f.min())
        best = opt.best
        assert best.fun == lowest and best.nfev == opt.nfev and best.feasible and best.violation == 0.0
        assert sphere_plus(best.x) == best.fun
    res = opt.result
    assert (best.fun, best.nfev) == (res.fun, res.nfev) and best.x.tobytes() == res.x.tobytes()


@pytest.mark.parametrize("handler", miso_cpp.optimize.constraint_handling_names())
def test_best_ranks_as_the_result_under_every_handler(handler):
    p = miso_cpp.engineering("rolling_bearing")  # integer variable: best.x is rounded as result.x is
    opt = Optimizer("MISO", p, pop_size=10, max_evals=400, seed=12, constraint_handling=handler)
    seen = []
    while not opt.done:
        X = opt.ask()
        opt.tell(X, [p(x) for x in X], [p.constraints(x) for x in X])
        seen.append(opt.best)
    res = opt.result
    assert seen[-1].x.tobytes() == res.x.tobytes()
    assert (seen[-1].fun, seen[-1].violation, seen[-1].feasible) == (res.fun, res.violation, res.feasible)
    assert all(b.x[2] == np.round(b.x[2]) for b in seen)


def test_disp_prints_a_line_per_iteration(capsys):
    miso_cpp.minimize(sphere_plus, BOUNDS, "SO", pop_size=6, max_iter=4, seed=1, disp=True)
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in lines[:4]] == [f"SO iteration {t}" for t in (1, 2, 3, 4)]
    assert "nfev 12, best f" in lines[0]
    assert lines[-1].startswith("SO: maximum number of iterations reached; 4 iterations, nfev 30, best f")
    assert len(lines) == 5
    miso_cpp.minimize(sphere_plus, BOUNDS, "SO", pop_size=6, max_iter=4, seed=1, disp=3600)
    assert len(capsys.readouterr().out.splitlines()) == 2  # the first iteration and the outcome
    miso_cpp.minimize(sphere_plus, BOUNDS, "SO", pop_size=6, max_iter=4, seed=1)
    assert capsys.readouterr().out == ""
    for bad in ("yes", -1.0, 0, None):
        with pytest.raises(ValueError, match="disp"):
            miso_cpp.minimize(sphere_plus, BOUNDS, "SO", max_iter=2, disp=bad)


def test_callback_contract():
    states = []
    r = miso_cpp.minimize(sphere_plus, BOUNDS, "MISO", pop_size=8, max_iter=6, seed=2, callback=states.append)
    assert [s.nit for s in states] == [1, 2, 3, 4, 5, 6]
    assert [s.nfev for s in states] == [8 * (t + 1) for t in range(1, 7)]
    assert all(sphere_plus(s.x) == s.fun for s in states)
    assert states[-1].fun == r.fun and all(a.fun >= b.fun for a, b in zip(states, states[1:]))
    stopped = miso_cpp.minimize(sphere_plus, BOUNDS, "MISO", pop_size=8, max_iter=6, seed=2,
                                callback=lambda s: s.nit == 3)
    assert stopped.nit == 3 and stopped.status == -5 and "callback" in stopped.message

    def raise_stop(s):
        raise StopIteration

    assert miso_cpp.minimize(sphere_plus, BOUNDS, "MISO", pop_size=8, max_iter=6, seed=2,
                             callback=raise_stop).nit == 1


# ---- CMA-ES: x0 and an absolute sigma0, as pycma takes them --------------------------------------

CMA_BOX = [(-4.0, 4.0)] * 5
X0 = np.array([1.0, -2.0, 0.5, 3.0, -0.25])


def test_cmaes_x0_is_the_first_mean():
    opt = Optimizer("CMAES", CMA_BOX, x0=X0, sigma0=1e-3, seed=1, max_iter=3)
    first = opt.ask()
    np.testing.assert_array_equal(first, X0[None, :])  # x0 itself, evaluated first
    opt.tell(first, (first**2).sum(axis=1))
    second = opt.ask()
    assert second.shape[0] > 1 and np.abs(second - X0).max() < 1e-2  # the first generation, centred on x0
    free = Optimizer("CMAES", CMA_BOX, sigma0=1e-3, seed=1, max_iter=3).ask()
    assert np.abs(free - X0).max() > 0.5


def test_cmaes_sigma0_is_the_absolute_initial_step():
    steps = []
    for s in (1e-3, 2e-2):
        opt = Optimizer("CMAES", CMA_BOX, x0=X0, sigma0=s, seed=7, max_iter=3)
        opt.tell(opt.ask(), [0.0])
        steps.append((opt.ask() - X0) / s)
    np.testing.assert_allclose(steps[0], steps[1], rtol=1e-9)  # the same draws, scaled by sigma0
    assert 0.3 < np.std(steps[0]) < 3.0


def test_cmaes_absolute_sigma0_is_the_relative_one_on_an_even_box():
    box = [(-4.0, 4.0)] * 5  # range 8, a power of two: sigma0_abs = 8 * sigma0 exactly
    f = lambda x: float(((x - 1.0) ** 2).sum())  # noqa: E731
    rel = miso_cpp.minimize(f, box, "CMAES", max_evals=2000, seed=5, options={"sigma0": 0.25})
    ab = miso_cpp.minimize(f, box, "CMAES", max_evals=2000, seed=5, sigma0=2.0)
    via_options = miso_cpp.minimize(f, box, "CMAES", max_evals=2000, seed=5, options={"sigma0_abs": 2.0})
    for r in (ab, via_options):
        assert r.x.tobytes() == rel.x.tobytes() and r.fun == rel.fun and r.nfev == rel.nfev
        assert r.history["best"].tobytes() == rel.history["best"].tobytes()


def test_cmaes_defaults_keep_their_bits():
    # Measured before x0/sigma0 existed: the relative default and init's first mean are unchanged.
    p = miso_cpp.classic("sphere", 5, shift=1.0)
    r = miso_cpp.minimize(p, method="CMAES", max_iter=20, seed=3)
    assert (r.fun.hex(), r.nfev, r.x[0].hex()) == ("0x1.0e69adde59ffbp-12", 630, "0x1.024d8a33eda80p+0")
    r = miso_cpp.minimize(p, method="CMAES", max_evals=3000, seed=4, init=np.full((1, 5), 0.5))
    assert (r.fun.hex(), r.nfev, r.x[0].hex()) == ("0x1.e63a77d4d2444p-47", 3000, "0x1.fffffd15e5fe3p-1")
    same = miso_cpp.minimize(p, method="CMAES", max_evals=3000, seed=4, x0=np.full(5, 0.5))
    assert same.x.tobytes() == r.x.tobytes() and same.fun == r.fun


@pytest.mark.parametrize("kwargs, match", [
    (dict(method="MISO", sigma0=0.5), "sigma0 .* applies to CMAES, not MISO"),
    (dict(method="CMAES", sigma0=0.5, options={"sigma0": 0.3}), "both given"),
    (dict(method="CMAES", sigma0=0.0), "sigma0"),
    (dict(method="CMAES", sigma0="big"), "sigma0"),
    (dict(method="CMAES", x0=[9.0, 0, 0, 0, 0]), r"x0\[0\] = 9.0 is outside the bounds"),
    (dict(method="CMAES", x0=[0.0, 0.0]), r"x0 must have shape \(5,\)"),
    (dict(method="CMAES", x0=X0, init=X0[None, :]), "x0 and init are both given"),
])
def test_x0_sigma0_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        miso_cpp.minimize(sphere_plus, CMA_BOX, max_iter=3, **kwargs)
    method = kwargs.pop("method")
    with pytest.raises(ValueError, match=match):
        Optimizer(method, CMA_BOX, max_iter=3, **kwargs)
