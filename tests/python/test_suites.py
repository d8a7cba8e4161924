"""The Suite registry: a toy suite registered from this file runs through the whole pipeline
(make_grid, run_grid, the store, stats, tables and the command line); executors as instances."""

from __future__ import annotations

import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import pandas  # noqa: F401

import miso_cpp  # noqa: E402
from miso_cpp.__main__ import main  # noqa: E402
from miso_cpp.experiments import ResultStore, make_grid, run_grid, stats, suites, tables  # noqa: E402
from miso_cpp.experiments.grid import expand_problems, make_problem, problem_info  # noqa: E402

PACKAGE_PARENT = str(Path(miso_cpp.__file__).resolve().parents[1])


class ShiftedSphere(suites.Suite):
    """``toy:SHIFT:DIMS``: the sphere shifted by SHIFT (an integer in hundredths) in every coordinate."""

    name = "toy"
    reference_tables = {"toy D=3": (98, 99)}

    def expand(self, spec, args):
        if len(args) != 2 or not args[0].isdigit():
            raise ValueError(f"toy spec must be 'toy:SHIFT:DIMS', got {spec!r}")
        return [f"toy:{int(args[0])}:{d}" for d in suites.int_list(args[1], "dimension", spec)]

    def info(self, key):
        _, shift, dim = key.split(":")
        return suites.ProblemInfo(key, self.name, shift, int(dim))

    def build(self, info):
        return miso_cpp.classic("sphere", info.dim, shift=int(info.func) / 100.0), {}


@pytest.fixture
def toy():
    suite = suites.register(ShiftedSphere())
    try:
        yield suite
    finally:
        suites.unregister("toy")


def test_toy_suite_specs_keys_and_problems(toy):
    assert "toy" in suites.suite_names()
    assert expand_problems(["toy:25:2,3", "toy:25:3"]) == ["toy:25:2", "toy:25:3"]
    info = problem_info("toy:25:3")
    assert (info.suite, info.func, info.dim, info.group) == ("toy", "25", 3, "toy D=3")
    problem, extra = make_problem("toy:25:3")
    assert extra == {} and problem.dim == 3
    assert problem(np.full(3, 0.25)) == pytest.approx(0.0, abs=1e-12) and problem(np.zeros(3)) > 0
    assert tables.PAPER_TABLES["toy D=3"] == (98, 99)
    with pytest.raises(ValueError, match="toy spec"):
        expand_problems("toy:x:3")
    with pytest.raises(ValueError, match="already registered"):
        suites.register(ShiftedSphere())


def test_toy_suite_runs_through_the_pipeline(toy, tmp_path, capsys):
    tasks = make_grid(["MISO", "SO"], "toy:25:3", runs=3, max_iter=15, pop_size=8, base_seed=4)
    with ResultStore(tmp_path / "api.sqlite") as db:
        s = run_grid(tasks, db, executor="serial", progress=False, validate=True)
        api = db.runs().set_index(["algorithm", "run"]).sort_index()
    assert s["stored"] == 6 and set(api["suite"]) == {"toy"}
    summary = stats.summary(api.reset_index())
    assert set(summary["algorithm"]) == {"MISO", "SO"} and (summary["runs"] == 3).all()
    problem, _ = make_problem("toy:25:3")
    assert all(problem(np.array(x)) == f for x, f in zip(api["x"], api["fun"]))  # the toy problem was run
    # The command line reaches the same suite (the registry is the one place it looks).
    db = tmp_path / "cli.sqlite"
    assert main(["run", "--algorithms", "MISO,SO", "--problems", "toy:25:3", "--runs", "3", "--iters", "15",
                 "--pop", "8", "--seed", "4", "--db", str(db), "--no-progress", "--executor", "serial"]) == 0
    assert "6 stored" in capsys.readouterr().out
    with ResultStore(db) as store:
        cli = store.runs().set_index(["algorithm", "run"]).sort_index()
    assert cli["fun"].equals(api["fun"]) and cli["seed"].equals(api["seed"])
    assert main(["list"]) == 0
    assert "toy" in capsys.readouterr().out


def test_suite_registry_rejects_bad_input():
    with pytest.raises(ValueError, match="Suite instance"):
        suites.register(object())
    bad = ShiftedSphere()
    bad.name = "Not a name"
    with pytest.raises(ValueError, match="lower-case identifier"):
        suites.register(bad)
    with pytest.raises(ValueError, match="unknown suite 'nope'"):
        expand_problems("nope:1:2")
    with pytest.raises(ValueError, match="not a canonical problem key"):
        problem_info("nope:1")


def test_thread_safety_is_the_suites_word():
    assert suites.get_suite("classic").thread_safe and suites.get_suite("cec2017").thread_safe
    assert not suites.get_suite("uav").thread_safe  # Python evaluations hold the GIL


def test_experiments_does_not_import_uav():
    code = ("import sys, miso_cpp.experiments.grid, miso_cpp.experiments.runner, miso_cpp.experiments.tables, "
            "miso_cpp.experiments.reproduce; print('miso_cpp.uav' in sys.modules)")
    env = dict(os.environ, PYTHONPATH=PACKAGE_PARENT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
    # ... and uav imports experiments normally, from a fresh interpreter.
    out = subprocess.run([sys.executable, "-c", "import miso_cpp.uav.experiment"], env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr


def _frame(db):
    with ResultStore(db) as store:
        return store.runs().set_index(["algorithm", "problem", "run"]).sort_index()


def test_an_executor_instance_is_an_executor(tmp_path):
    tasks = make_grid(["MISO", "SO"], "classic:griewank:4", runs=3, max_iter=15, pop_size=8, base_seed=2)
    run_grid(tasks, tmp_path / "serial.sqlite", executor="serial", progress=False)
    with ThreadPoolExecutor(max_workers=2) as pool:
        s = run_grid(tasks, tmp_path / "pool.sqlite", executor=pool, workers=2, progress=False)
        # The caller's executor is the caller's: still usable after the grid.
        assert pool.submit(lambda: 7).result() == 7
    assert s["stored"] == 6
    serial, pooled = _frame(tmp_path / "serial.sqlite"), _frame(tmp_path / "pool.sqlite")
    assert pooled["fun"].equals(serial["fun"]) and pooled["x"].tolist() == serial["x"].tolist()


def test_a_dask_client_executor(tmp_path, monkeypatch):
    from dask import distributed
    monkeypatch.setenv("PYTHONPATH", PACKAGE_PARENT + os.pathsep + os.environ.get("PYTHONPATH", ""))
    tasks = make_grid(["MISO"], "classic:sphere:3", runs=3, max_iter=10, pop_size=8, base_seed=6)
    run_grid(tasks, tmp_path / "serial.sqlite", executor="serial", progress=False)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, host="127.0.0.1", dashboard_address=None,
                                  protocol="tcp") as cluster, distributed.Client(cluster) as client:
        s = run_grid(tasks, tmp_path / "dask.sqlite", executor=client.get_executor(), workers=2, progress=False)
    assert s["stored"] == 3
    serial, dask = _frame(tmp_path / "serial.sqlite"), _frame(tmp_path / "dask.sqlite")
    assert dask["fun"].equals(serial["fun"]) and dask["x"].tolist() == serial["x"].tolist()


def _worked_example(tag):
    """The Python block after ``<!-- worked-example: TAG -->`` in docs/architecture.md."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "architecture.md").read_text(encoding="utf-8")
    marker = f"<!-- worked-example: {tag} -->"
    assert text.count(marker) == 1, marker
    block = text.split(marker, 1)[1]
    return block.split("```python\n", 1)[1].split("\n```", 1)[0]


def test_the_worked_example_suite_runs_through_the_pipeline(tmp_path, capsys):
    exec(compile(_worked_example("suite"), "architecture.md", "exec"), {})
    try:
        assert "rastrigin" in suites.suite_names()
        assert expand_problems(["rastrigin:2,3"]) == ["rastrigin:2", "rastrigin:3"]
        assert problem_info("rastrigin:3").group == "rastrigin D=3"
        assert suites.get_suite("rastrigin").competition_budget(10) == 50_000
        from miso_cpp.experiments.sota import SotaBlock

        assert SotaBlock("competition", "rastrigin", 4).budget()["max_evals"] == 20_000
        db = tmp_path / "runs.sqlite"
        summary = run_grid(make_grid(["MISO", "SO"], ["rastrigin:2"], runs=2, pop_size=6, max_iter=4), str(db),
                           executor="serial", progress=False, validate=True)
        assert summary["stored"] == 4
        with ResultStore(db) as store:
            built = tables.build_report(store.runs(), "MISO")
        assert any(t.title.startswith("Results on rastrigin D=2") for t in built)
        assert main(["list"]) == 0 and "rastrigin:DIMS" in capsys.readouterr().out
    finally:
        suites.unregister("rastrigin")
