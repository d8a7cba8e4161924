"""Python optimizers as registered methods (miso_cpp.register_method), and pycma's and nevergrad's."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import venv
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import pytest

import miso_cpp
from miso_cpp import plugins
from miso_cpp.experiments import ResultStore, make_grid, run_grid, tables
from miso_cpp.experiments.runner import run_task

import plugin_examples  # noqa: F401 - registers test:ES, test:greedy, test:lambda

HERE = Path(__file__).resolve().parent
PYTHON_DIR = Path(miso_cpp.__file__).resolve().parent.parent
BOUNDS = [(-5.0, 5.0)] * 4
SHIFT = np.array([1.5, -2.0, 0.25, 3.0])


def sphere(x):
    return float(1.0 + ((np.asarray(x) - SHIFT) ** 2).sum())


@pytest.fixture
def registered():
    """register_method for one test: every name it registers is removed afterwards."""
    names = []

    def register(name, factory, **kw):
        miso_cpp.register_method(name, factory, **kw)
        names.append(name)

    yield register
    for n in names:
        if plugins.is_plugin(n):
            miso_cpp.unregister_method(n)


def same(a, b):
    assert a.fun == b.fun and np.array_equal(a.x, b.x) and a.nfev == b.nfev and a.nit == b.nit
    for key in ("nfev", "best"):
        np.testing.assert_array_equal(a.history[key], b.history[key])


# -- the method everywhere a C++ method is ------------------------------------------------------------


def test_listed_with_its_parameters():
    info = {m["name"]: m for m in miso_cpp.methods()}
    es = info["test:ES"]
    assert "plugin" in es["tags"] and es["summary"] == "a (1+1)-ES with the 1/5th rule"
    params = {p["name"]: p for p in es["params"]}
    assert params["sigma"]["default"] == 0.3 and params["sigma"]["min"] == 1e-9 and not params["sigma"]["integer"]
    assert params["batch"]["default"] == 1 and params["batch"]["integer"]
    assert "test:ES" in miso_cpp.method_names() and "test:ES" not in miso_cpp.registry.BUILTIN_METHODS
    assert list(miso_cpp.registry.BUILTIN_METHODS) == miso_cpp.method_names()[:len(miso_cpp.registry.BUILTIN_METHODS)]


def test_minimize_same_seed_same_bits_and_the_run_loops_result():
    a = miso_cpp.minimize(sphere, BOUNDS, method="test:ES", max_iter=None, max_evals=300, seed=3)
    b = miso_cpp.minimize(sphere, BOUNDS, method="TEST:es", max_iter=None, max_evals=300, seed=3)
    c = miso_cpp.minimize(sphere, BOUNDS, method="test:ES", max_iter=None, max_evals=300, seed=4)
    same(a, b)
    assert not np.array_equal(a.x, c.x)
    assert a.method == "test:ES" and a.success and a.status == 5 and a.nfev == 300 and a.nit == 299
    assert a.fun < 1.5 and a.history["best"][-1] == a.fun and np.all(np.diff(a.history["best"]) <= 0)
    assert a.history["nfev"][0] == 1 and a.history["nfev"][-1] == 300
    # Options reach the factory, checked against the spec first.
    d = miso_cpp.minimize(sphere, BOUNDS, method="test:ES", max_iter=20, seed=3, options={"batch": 5})
    assert d.nfev == 5 * 21 and d.nit == 20 and d.status == 1
    for bad, match in (({"batch": 0}, r"invalid value 0 for parameter 'batch' of test:ES"),
                       ({"batch": 2.5}, r"'batch' of test:ES"), ({"sigma": "x"}, r"'sigma' of test:ES"),
                       ({"sigmaa": 1.0}, r"unknown parameter 'sigmaa' for test:ES")):
        with pytest.raises(ValueError, match=match):
            miso_cpp.minimize(sphere, BOUNDS, method="test:ES", max_iter=5, options=bad)


@pytest.mark.parametrize("polish", [False, True])
@pytest.mark.parametrize("method, options", [("test:ES", {"batch": 3}), ("pycma:IPOP-CMA-ES", {})])
def test_optimizer_ask_tell_equals_minimize(method, options, polish):
    if not plugins.is_plugin(method):
        pytest.skip(f"{method} is not installed")
    kw = dict(max_iter=None, max_evals=397, seed=11, options=options, polish=polish)
    direct = miso_cpp.minimize(sphere, BOUNDS, method=method, **kw)
    assert direct.nfev == 397 and (direct.polish_nfev > 0) == polish
    opt = miso_cpp.Optimizer(method, BOUNDS, **kw)
    while not opt.done:
        X = opt.ask()
        opt.tell(X, [sphere(x) for x in X])
    same(direct, opt.result)


def test_budget_is_exact_when_the_plugin_asks_more():
    seen = []

    def f(x):
        seen.append(np.array(x))
        return sphere(x)

    for budget in (1, 63, 64, 100, 257):
        seen.clear()
        r = miso_cpp.minimize(f, BOUNDS, method="test:greedy", max_iter=None, max_evals=budget, seed=1)
        assert r.nfev == len(seen) == budget and r.status == 5, (budget, r.message)
        pts = np.array(seen)
        assert np.all(pts >= -5.0) and np.all(pts <= 5.0)  # asked outside the box, evaluated on it
    # A vectorized objective sees the last batch cut at the budget too.
    sizes = []
    r = miso_cpp.minimize(lambda X: sizes.append(X.shape[1]) or ((X - 1.0) ** 2).sum(axis=0), BOUNDS,
                          method="test:greedy", max_iter=None, max_evals=100, vectorized=True, seed=1)
    assert r.nfev == 100 and sizes == [64, 36]


def test_stopval_max_time_and_done_come_from_the_run_loop(registered):
    r = miso_cpp.minimize(sphere, BOUNDS, method="test:greedy", max_iter=None, max_evals=10_000, stopval=20.0, seed=2)
    assert r.status == 2 and r.fun <= 20.0 and r.nfev < 10_000

    class Stops:
        def __init__(self, bounds, rng):
            self.rng, self.lo, self.hi, self.n = rng, bounds[:, 0], bounds[:, 1], 0

        def ask(self):
            return self.rng.uniform(self.lo, self.hi, size=(2, self.lo.size))

        def tell(self, X, f):
            self.n += 1

        @property
        def done(self):
            return self.n >= 3

    registered("test:stops", Stops)
    r = miso_cpp.minimize(sphere, BOUNDS, method="test:stops", max_iter=100, seed=2)
    assert r.status == 1 and r.success and r.nfev == 6 and "test:stops reported that it is done" in r.message


def test_constraints_through_the_handlers(registered):
    told = {}

    class Records(plugin_examples.OnePlusOneES):
        def tell(self, X, f, violation):
            told.setdefault("v", []).extend(np.asarray(violation).tolist())
            super().tell(X, np.where(np.asarray(violation) > 0, np.inf, f))

    registered("test:constrained", Records)
    p = miso_cpp.engineering("welded_beam")
    deb = miso_cpp.minimize(p, method="test:constrained", max_iter=None, max_evals=2000, seed=5,
                            constraint_handling="deb")
    assert max(told["v"]) > 0.0  # deb pairs the violation with f
    assert deb.nfev == 2000 and deb.violation == pytest.approx(float(np.maximum(p.constraints(deb.x), 0).sum()))
    told.clear()
    pen = miso_cpp.minimize(p, method="test:constrained", max_iter=None, max_evals=2000, seed=5)
    assert max(told["v"]) == 0.0  # the penalty folds it into f
    assert pen.feasible == (pen.violation <= 1e-4 or pen.violation == 0.0) or pen.violation > 0


def test_record_positions_is_refused():
    with pytest.raises(ValueError, match="record_positions is not available for the plugin method test:ES"):
        miso_cpp.minimize(sphere, BOUNDS, method="test:ES", max_iter=5, record_positions=True)


# -- bad plugins: clear errors that name the plugin ------------------------------------------------------


def test_registration_errors(registered):
    with pytest.raises(ValueError, match="taken by the built-in method MISO"):
        miso_cpp.register_method("miso", plugin_examples.OnePlusOneES)
    with pytest.raises(ValueError, match="already registered by plugin_examples"):
        miso_cpp.register_method("TEST:es", plugin_examples.Greedy)
    with pytest.raises(ValueError, match="must be callable"):
        miso_cpp.register_method("test:x", 3)
    for params, match in (({"s": {"default": "a"}}, "finite number"), ({"s": {"min": 0}}, "a default is needed"),
                          ({"s": {"default": 5, "max": 1}}, "outside"), ({"budget": 1}, "reserved"),
                          ({"s": {"choices": ["a", "b"], "default": "c"}}, "not one of its choices"),
                          ({"1s": 1.0}, "identifier"), ({"s": {"default": 1.0, "bogus": 1}}, "unknown keys")):
        with pytest.raises(ValueError, match=match):
            miso_cpp.register_method("test:x", plugin_examples.OnePlusOneES, params=params)
    assert not plugins.is_plugin("test:x")
    with pytest.raises(ValueError, match="no plugin method 'MISO'"):
        miso_cpp.unregister_method("MISO")


class _Asks:
    """A plugin whose ask returns ``answer``."""

    answer = None

    def __init__(self, bounds, rng):
        pass

    def ask(self):
        return type(self).answer

    def tell(self, X, f):
        pass


@pytest.mark.parametrize("answer, match", [
    (np.zeros((3, 2)), r"an array of shape \(3, 2\); expected a \(k, 4\) array"),
    (np.zeros(4), r"shape \(4,\)"),
    (np.zeros((0, 4)), r"shape \(0, 4\)"),
    (np.full((2, 4), np.nan), "non-finite coordinate in point 0"),
    (np.array([[0.0, 0.0, 0.0, np.inf]]), "non-finite coordinate in point 0"),
    (np.array([["a", "b", "c", "d"]]), "dtype <U1"),
    (np.zeros((2, 4), dtype=bool), "dtype bool"),
    (None, "dtype object"),
    ([[0.0, 1.0], [0.0]], "not an array|dtype object"),
])
def test_bad_ask_output(registered, answer, match):
    cls = type("Bad", (_Asks,), {"answer": answer})
    registered("test:bad", cls)
    calls = []
    with pytest.raises(ValueError, match=f"ask\\(\\) of plugin method 'test:bad' returned.*{match}"):
        miso_cpp.minimize(lambda x: calls.append(1) or 0.0, BOUNDS, method="test:bad", max_iter=5, seed=1)
    assert not calls


def test_bad_factories(registered):
    registered("test:noask", lambda bounds, rng: object())
    with pytest.raises(ValueError, match=r"factory .* of plugin method 'test:noask' returned object object without "
                                         r"ask\(\) and tell\(\)"):
        miso_cpp.minimize(sphere, BOUNDS, method="test:noask", max_iter=5)

    def raises(bounds, rng):
        raise RuntimeError("no licence")

    registered("test:raises", raises)
    with pytest.raises(RuntimeError, match="no licence") as info:
        miso_cpp.minimize(sphere, BOUNDS, method="test:raises", max_iter=5)
    if sys.version_info >= (3, 11):
        assert any("plugin method 'test:raises'" in n for n in info.value.__notes__)

    registered("test:kwargs", lambda bounds, rng: plugin_examples.OnePlusOneES(bounds, rng), params={"s": 1.0})
    with pytest.raises(TypeError, match="unexpected keyword argument 's'") as info:
        miso_cpp.minimize(sphere, BOUNDS, method="test:kwargs", max_iter=5)

    class BadDone(plugin_examples.OnePlusOneES):
        done = "no"

    registered("test:baddone", BadDone)
    with pytest.raises(ValueError, match="done of plugin method 'test:baddone' must be True or False, got 'no'"):
        miso_cpp.minimize(sphere, BOUNDS, method="test:baddone", max_iter=5)

    class TellRaises(plugin_examples.OnePlusOneES):
        def tell(self, X, f):
            raise KeyError("boom")

    registered("test:tellraises", TellRaises)
    with pytest.raises(KeyError, match="boom"):
        miso_cpp.minimize(sphere, BOUNDS, method="test:tellraises", max_iter=5)
    opt = miso_cpp.Optimizer("test:tellraises", BOUNDS, max_iter=5)
    X = opt.ask()
    with pytest.raises(KeyError, match="boom"):
        opt.tell(X, [sphere(x) for x in X])


def test_the_budget_reaches_a_factory_that_names_it(registered):
    seen = []

    def factory(bounds, rng, budget):
        seen.append(budget)
        return plugin_examples.OnePlusOneES(bounds, rng)

    registered("test:budget", factory)
    miso_cpp.minimize(sphere, BOUNDS, method="test:budget", max_iter=None, max_evals=123, seed=1)
    miso_cpp.minimize(sphere, BOUNDS, method="test:budget", max_iter=4, seed=1)
    assert seen == [123, None]


# -- the grid, its store, tables and figures; workers ---------------------------------------------------


def _grid(algorithms=("test:ES", "MISO"), runs=3):
    return make_grid(list(algorithms), "classic:sphere,rastrigin:3", runs=runs, base_seed=7, max_iter=None,
                     max_evals=600, pop_size=10)


def test_grid_rows_stored_reported_and_plotted(tmp_path):
    pytest.importorskip("matplotlib")
    from miso_cpp.experiments import plots

    db = tmp_path / "runs.sqlite"
    s = run_grid(_grid(), str(db), executor="serial", progress=False, validate=True)
    assert s["stored"] == 12
    with ResultStore(str(db), readonly=True) as store:
        df = store.runs()
        rows = df[df["algorithm"] == "test:ES"]
        assert len(rows) == 6 and set(rows["nfev"]) == {600}
        assert json.loads(rows["params"].iloc[0]) == {"batch": 1, "sigma": 0.3}
        built = tables.build_report(df, "MISO")
        assert built and any("test:ES" in t.to_markdown() for t in built)
        curves = store.curves(rows["id"])
        assert len(curves) == 6 and all(nfev[-1] == 600 for nfev, _ in curves.values())
        fig = plots.convergence_evaluations(store, df, ["classic:sphere:3"])
        labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
        labels += [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
        assert "test:ES" in labels and "MISO" in labels
        assert plots.save(fig, tmp_path / "figs", "convergence", ["png"])
    # The same rows in a thread pool and a process pool.
    for executor in ("thread", "process"):
        other = tmp_path / f"{executor}.sqlite"
        run_grid(_grid(), str(other), executor=executor, workers=2, progress=False)
        with ResultStore(str(other), readonly=True) as store:
            o = store.runs()
        d = df
        assert list(o["fun"]) == list(d["fun"]) and list(o["nfev"]) == list(d["nfev"]), executor


def test_spawned_workers_register_the_plugins_again():
    tasks = [t for t in _grid(("test:ES", "test:lambda"), runs=1) if t.problem == "classic:sphere:3"]
    here = [run_task(t) for t in tasks]
    ctx = get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        there = [pool.submit(run_task, t, plugins.portable()).result() for t in tasks]
    for a, b in zip(here, there):
        assert a["algorithm"] == b["algorithm"] and a["fun"] == b["fun"] and a["x"] == b["x"]
        np.testing.assert_array_equal(a["curve_best"], b["curve_best"])
    # Without the registrations a spawned worker does not know the method.
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        with pytest.raises(ValueError, match="unknown method 'test:ES'"):
            pool.submit(run_task, tasks[0]).result()


# -- the command line: --plugin and entry points ---------------------------------------------------------


def _env(*paths):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(p) for p in paths] + [env.get("PYTHONPATH", "")])
    return env


def test_cli_plugin_module(tmp_path):
    env = _env(PYTHON_DIR, HERE)
    out = subprocess.run([sys.executable, "-m", "miso_cpp", "--plugin", "plugin_examples", "list"], env=env,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "test:ES" in out.stdout and "a (1+1)-ES with the 1/5th rule" in out.stdout
    db = tmp_path / "cli.sqlite"
    out = subprocess.run([sys.executable, "-m", "miso_cpp", "run", "--plugin", "plugin_examples", "--algorithms",
                          "test:ES,MISO", "--problems", "classic:sphere:3", "--runs", "2", "--iters", "0",
                          "--max-evals", "300", "--pop", "10", "--db", str(db), "--no-progress", "--workers", "1"],
                         env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    with ResultStore(str(db), readonly=True) as store:
        df = store.runs()
    assert sorted(set(df["algorithm"])) == ["MISO", "test:ES"] and set(df["nfev"]) == {300}
    out = subprocess.run([sys.executable, "-m", "miso_cpp", "--plugin", "no_such_plugin_module", "list"], env=env,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "plugin module 'no_such_plugin_module' could not be loaded" in out.stderr


def test_entry_point_plugin_in_a_temporary_venv(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "rs_plugin").mkdir(parents=True)
    (pkg / "pyproject.toml").write_text(textwrap.dedent("""\
        [build-system]
        requires = ["setuptools>=61"]
        build-backend = "setuptools.build_meta"

        [project]
        name = "rs-plugin"
        version = "0.1"

        [project.entry-points."miso_cpp.methods"]
        rs = "rs_plugin:register"
        broken = "rs_plugin.missing"
        """))
    (pkg / "rs_plugin" / "__init__.py").write_text(textwrap.dedent("""\
        import miso_cpp


        class RandomSearch:
            def __init__(self, bounds, rng, batch=8):
                self.lo, self.hi, self.rng, self.batch = bounds[:, 0], bounds[:, 1], rng, batch

            def ask(self):
                return self.rng.uniform(self.lo, self.hi, size=(self.batch, self.lo.size))

            def tell(self, X, f):
                pass


        def register():
            miso_cpp.register_method("rs:random", RandomSearch, params={"batch": 8}, doc="uniform random search")
        """))
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=False).create(env_dir)
    vpy = env_dir / "bin" / "python"
    # The new environment sees this one's packages (numpy, pip, setuptools, ...) and this miso_cpp.
    site = subprocess.run([str(vpy), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                          capture_output=True, text=True, check=True).stdout.strip()
    import sysconfig

    Path(site, "outer.pth").write_text(f"{PYTHON_DIR}\n{sysconfig.get_path('purelib')}\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    pip = subprocess.run([str(vpy), "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                          "--no-index", str(pkg)], env=env, capture_output=True, text=True, timeout=600)
    assert pip.returncode == 0, pip.stderr
    out = subprocess.run([str(vpy), "-m", "miso_cpp", "list"], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "rs:random" in out.stdout and "uniform random search" in out.stdout
    assert "plugin entry point 'broken' (rs_plugin.missing)" in out.stderr  # named, and the others still load
    db = tmp_path / "ep.sqlite"
    out = subprocess.run([str(vpy), "-m", "miso_cpp", "run", "--algorithms", "rs:random", "--problems",
                          "classic:sphere:2", "--runs", "2", "--iters", "0", "--max-evals", "100", "--db", str(db),
                          "--no-progress", "--workers", "1"], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    # The Python API finds it lazily too.
    code = ("import miso_cpp; r = miso_cpp.minimize(lambda x: float((x**2).sum()), [(-1, 1)] * 2, "
            "method='rs:random', max_iter=None, max_evals=50, seed=1); print(r.nfev, r.method)")
    out = subprocess.run([str(vpy), "-W", "ignore", "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.split() == ["50", "rs:random"], out.stderr


# -- pycma and nevergrad -----------------------------------------------------------------------------------


def _twice_same(method, **kw):
    a = miso_cpp.minimize(sphere, BOUNDS, method=method, seed=21, **kw)
    b = miso_cpp.minimize(sphere, BOUNDS, method=method, seed=21, **kw)
    same(a, b)
    return a


def test_pycma_registered_same_seed_same_bits():
    pytest.importorskip("cma")
    names = miso_cpp.method_names()
    assert {"pycma:CMA-ES", "pycma:IPOP-CMA-ES"} <= set(names)
    r = _twice_same("pycma:IPOP-CMA-ES", max_iter=None, max_evals=3000)
    assert r.nfev == 3000 and r.status == 5 and r.fun < 1.0 + 1e-8
    c = miso_cpp.minimize(sphere, BOUNDS, method="pycma:IPOP-CMA-ES", seed=22, max_iter=None, max_evals=3000)
    assert not np.array_equal(r.history["best"], c.history["best"])
    one = _twice_same("pycma:CMA-ES", max_iter=None, max_evals=20000)
    assert one.status == 1 and "reported that it is done" in one.message and one.nfev < 20000
    assert _twice_same("pycma:CMA-ES", max_iter=30, options={"popsize": 12}).nfev == 12 * 31


def test_nevergrad_registered_same_seed_same_bits():
    pytest.importorskip("nevergrad")
    assert {"nevergrad:NGOpt", "nevergrad:TwoPointsDE", "nevergrad:CMA", "nevergrad:PSO"} <= set(
        miso_cpp.method_names())
    for method in ("nevergrad:TwoPointsDE", "nevergrad:CMA"):
        r = _twice_same(method, max_iter=None, max_evals=400)
        assert r.nfev == 400 and r.status == 5
    # (At D = 4 from about 300 evaluations NGOpt 1.0.12 picks its MetaModel, whose float() of a (1,) array
    # numpy >= 2 refuses; docs/plugins.md.)
    assert _twice_same("nevergrad:NGOpt", max_iter=None, max_evals=100).nfev == 100
    with pytest.raises(ValueError, match="NGOpt chooses its algorithm from the evaluation budget") as info:
        miso_cpp.minimize(sphere, BOUNDS, method="nevergrad:NGOpt", max_iter=10)
    if sys.version_info >= (3, 11):
        assert any("plugin method 'nevergrad:NGOpt'" in n for n in info.value.__notes__)
    assert _twice_same("nevergrad:PSO", max_iter=None, max_evals=100, options={"batch": 10}).nit == 9


def test_a_nevergrad_error_does_not_keep_the_script_from_exiting():
    # NGOpt's meta-model fails under numpy 2 (docs/plugins.md) while the inner search it started runs in
    # a recaster thread of nevergrad's, not a daemon: a script that does not catch the error must
    # still exit (with the error) rather than wait for that thread.
    pytest.importorskip("nevergrad")
    code = "import miso_cpp\nmiso_cpp.minimize(miso_cpp.cec2017(1, 10), method='nevergrad:NGOpt', max_evals=1500, seed=1)\n"
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        pytest.fail("the script did not exit after nevergrad's error")
    assert done.returncode == 0 or "plugin method 'nevergrad:NGOpt'" in done.stderr, done.stderr[-2000:]


@pytest.mark.parametrize("algorithms", [["pycma:IPOP-CMA-ES", "pycma:CMA-ES"], ["nevergrad:CMA", "nevergrad:TwoPointsDE"],
                                        ["pycma:CMA-ES", "nevergrad:CMA", "pycma:IPOP-CMA-ES", "nevergrad:PSO"]])
def test_community_methods_same_bits_in_parallel_threads(tmp_path, algorithms):
    if not all(plugins.is_plugin(a) for a in algorithms):
        pytest.skip(f"{algorithms} not installed")
    tasks = make_grid(algorithms, "classic:sphere,rastrigin:3", runs=2, base_seed=3, max_iter=None, max_evals=500)
    frames = []
    for executor, workers in (("serial", 1), ("thread", 2)):
        db = tmp_path / f"{executor}.sqlite"
        run_grid(tasks, str(db), executor=executor, workers=workers, progress=False)
        with ResultStore(str(db), readonly=True) as store:
            frames.append(store.runs())
    assert list(frames[0]["fun"]) == list(frames[1]["fun"])
    assert set(frames[0]["nfev"][frames[0]["status"] == 5]) == {500}
