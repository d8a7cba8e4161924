"""The Table 17 pipeline (seeds, statistics, files, figures, CLI), driven by a tiny stand-in optimizer
so it runs in a second; the real optimizers are exercised when miso_cpp.minimize exists."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from scipy import stats
from scipy.optimize import OptimizeResult

import miso_cpp
from miso_cpp.uav import experiment, paper_problem
from miso_cpp.uav.experiment import MethodResult, run_seeds, run_table17, summarize

import matplotlib  # noqa: F401


def local_search(problem, method, pop_size, max_iter, seed, init=None, **_):
    """A seeded (1+pop) local search standing in for miso_cpp.minimize; `method` sets its step."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.lower, problem.upper
    X = np.array(init) if init is not None else lo + (hi - lo) * rng.random((pop_size, lo.size))
    f = problem.evaluate_batch(X)
    nfev, best, history = len(X), [], []
    x, fx = X[np.argmin(f)], f.min()
    step = {"A": 0.05, "B": 0.01, "MISO": 0.02}.get(method, 0.03) * (hi - lo)
    for _ in range(max_iter):
        Y = np.clip(x + step * rng.normal(size=(pop_size, lo.size)), lo, hi)
        fy = problem.evaluate_batch(Y)
        nfev += pop_size
        if fy.min() < fx:
            x, fx = Y[np.argmin(fy)], fy.min()
        history.append(fx)
    return OptimizeResult(x=x, fun=fx, nfev=nfev, nit=max_iter, history={"best": np.array(history)})


def test_run_seeds_are_derived_from_one_seed():
    a, b = run_seeds(5, 4), run_seeds(5, 4)
    assert a == b and len(set(a)) == 4 and run_seeds(6, 4) != a
    assert run_seeds(5, 6)[:4] == a  # spawning more runs keeps the first ones


def test_pipeline_with_a_stand_in_optimizer(tmp_path):
    table = run_table17(["A", "B", "MISO"], runs=4, iters=15, pop=8, seed=1, minimize=local_search)
    assert table.methods == ["A", "B", "MISO"]
    for res in table.results.values():
        assert res.curves.shape == (4, 15) and np.all(np.diff(res.curves, axis=1) <= 0)
        assert np.all(res.best < 1e33)  # feasible start: every run ends feasible
        assert np.all(res.init_nfev >= 8) and np.all(res.nfev == 8 + 15 * 8)
        np.testing.assert_array_equal(res.curves[:, -1], res.best)
        assert res.feasible.all()
    # Same seed in run r -> the same feasible start for every method (paired comparison).
    again = run_table17(["A"], runs=4, iters=15, pop=8, seed=1, minimize=local_search)
    np.testing.assert_array_equal(again.results["A"].best, table.results["A"].best)
    np.testing.assert_array_equal(again.results["A"].init_nfev, table.results["MISO"].init_nfev)

    files = table.write(tmp_path)
    rows = list(csv.DictReader(files["table"].open()))
    assert [r["algorithm"] for r in rows] == ["A", "B", "MISO"]
    assert all(int(r["feasible_runs"]) == 4 for r in rows)
    runs = list(csv.DictReader(files["runs"].open()))
    assert len(runs) == 12 and {int(r["seed"]) for r in runs} == set(table.seeds)
    assert float(runs[0]["best"]) == table.results["A"].best[0]
    cfg = json.loads(files["config"].read_text())
    assert cfg["seeds"] == table.seeds and cfg["scenario"]["name"] == "paper"
    assert "Friedman" in table.format()

    from miso_cpp.uav.plotting import save_figures

    written = save_figures(table, tmp_path, grid_step=8.0)
    assert sorted(p.suffix for p in written) == [".pdf"] * 4 + [".png"] * 4
    assert all(p.stat().st_size > 10_000 for p in written)


def test_random_start_records_no_init_evaluations():
    table = run_table17(["A"], runs=2, iters=5, pop=6, seed=3, init="random", minimize=local_search)
    assert np.all(table.results["A"].init_nfev == 0)


def test_summary_statistics_definitions():
    rng = np.random.default_rng(0)
    runs = 12
    best = {"X": 230 + rng.random(runs), "Y": 300 + rng.random(runs), "MISO": 228.6 + 0.01 * rng.random(runs)}
    best["Z"] = best["MISO"] + 1e-4 * rng.normal(size=runs)
    results = {m: MethodResult(m, b, np.zeros((runs, 4)), b[:, None], np.ones(runs), np.zeros(runs), np.zeros(runs)) for m, b in best.items()}
    rows = {r["algorithm"]: r for r in summarize(results)}
    b = best["X"]
    assert rows["X"]["best"] == b.min() and rows["X"]["worst"] == b.max()
    assert rows["X"]["median"] == np.median(b) and rows["X"]["std"] == pytest.approx(np.std(b, ddof=1))
    # Friedman mean ranks: per-run ranks averaged; they sum to k(k+1)/2.
    ranks = np.mean([stats.rankdata(r) for r in np.column_stack(list(best.values()))], axis=0)
    assert [rows[m]["friedman_mean_rank"] for m in best] == pytest.approx(list(ranks))
    assert sum(r["friedman_mean_rank"] for r in rows.values()) == pytest.approx(10.0)
    assert rows["Y"]["friedman_rank"] == 4 and rows["X"]["friedman_rank"] == 3
    assert rows["X"]["wilcoxon"] == "+" and rows["Y"]["wilcoxon"] == "+"
    expected = stats.mannwhitneyu(best["MISO"], b, alternative="two-sided", method="asymptotic", use_continuity=True)
    assert rows["X"]["wilcoxon_p"] == pytest.approx(expected.pvalue)
    assert rows["MISO"]["wilcoxon"] == "—" and rows["MISO"]["wilcoxon_p"] is None
    assert rows["Z"]["wilcoxon"] in ("=", "+", "-")
    worse = {"MISO": results["Y"], "Y": results["MISO"]}
    assert {r["algorithm"]: r["wilcoxon"] for r in summarize(worse)}["Y"] == "-"


def test_bad_protocol_arguments():
    with pytest.raises(ValueError, match="runs"):
        run_table17(["A"], runs=0, minimize=local_search)
    with pytest.raises(ValueError, match="pop"):
        run_table17(["A"], pop=0, minimize=local_search)
    with pytest.raises(ValueError, match="init"):
        run_table17(["A"], init="lhs", minimize=local_search)


def test_cli_reports_bad_input_without_a_traceback(capsys, tmp_path):
    from miso_cpp.uav.cli import main

    assert main(["--scenario", str(tmp_path / "missing.toml"), "--runs", "1"]) == 2
    assert "neither a preset" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text('preset = "paper"\nn_nodes = 0\n')
    assert main(["--scenario", str(bad)]) == 2
    assert "'n_nodes'" in capsys.readouterr().err


def test_real_optimizers_solve_the_paper_problem_from_a_feasible_start():
    problem = paper_problem()
    x0 = problem.initial_population(np.random.default_rng(0), 30)
    res = miso_cpp.minimize(problem, method="MISO", pop_size=30, max_iter=60, seed=0, init=x0)
    assert res.fun < 1e33 and problem.cost(res.x) == pytest.approx(res.fun, rel=1e-12)
    res2 = miso_cpp.minimize(problem, method="MISO", pop_size=30, max_iter=60, seed=0, init=problem.initial_population)
    assert res2.fun < 1e33


def test_cli_quick_run(tmp_path, capsys):
    from miso_cpp.uav.cli import main

    methods = experiment.available_methods()[:2]
    assert main(["--runs", "2", "--iters", "10", "--methods", ",".join(methods), "--out", str(tmp_path), "--quiet", "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert all(m in out for m in methods)
    assert (tmp_path / "table17.csv").exists() and not (tmp_path / "uav_paths_3d.png").exists()
    assert main(["--methods", "NOPE", "--runs", "1"]) == 2


def test_uav_command_and_run_command_give_the_same_numbers(tmp_path, capsys):
    """``miso-cpp uav`` is a preset of ``miso-cpp run --problems uav``: same seeds, same runs."""
    from miso_cpp.__main__ import main as cli
    from miso_cpp.experiments import ResultStore

    common = ["--runs", "2", "--iters", "6", "--pop", "8", "--seed", "11", "--executor", "serial"]
    assert cli(["uav", "--methods", "MISO,SO", "--out", str(tmp_path / "uav"), "--quiet", "--no-plots", *common]) == 0
    assert cli(["run", "--algorithms", "MISO,SO", "--problems", "uav", "--db", str(tmp_path / "run.sqlite"),
                "--no-progress", *common]) == 0
    capsys.readouterr()
    with ResultStore(tmp_path / "run.sqlite") as db:
        df = db.runs()
    ours = {(r["algorithm"], int(r["run"])): (float(r["best"]), int(r["seed"]))
            for r in csv.DictReader((tmp_path / "uav" / "runs.csv").open())}
    theirs = {(r.algorithm, int(r.run)): (float(r.fun), int(r.seed)) for r in df.itertuples()}
    assert len(ours) == 4 and ours == theirs
    assert {s for _, s in ours.values()} == set(run_seeds(11, 2))
