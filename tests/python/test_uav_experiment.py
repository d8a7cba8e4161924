"""The Table 17 pipeline (seeds, statistics, files, figures, CLI) with the real optimizers at tiny
budgets, and ``miso-cpp uav`` as a preset of ``miso-cpp run``."""

from __future__ import annotations

import csv
import json

import numpy as np
import pandas.testing as pandas_testing
import pytest
from scipy import stats

import miso_cpp
from miso_cpp.experiments.reproduce import QUICK_RUNS
from miso_cpp._arguments import initial_points as _initial_points
from miso_cpp.registry import PAPER_ALGORITHMS
from miso_cpp.uav import experiment, paper_problem
from miso_cpp.uav.experiment import MethodResult, run_seeds, run_table17, summarize

import matplotlib  # noqa: F401

TINY = dict(runs=3, iters=10, pop=8, seed=1, executor="serial")


def test_run_seeds_are_derived_from_one_seed():
    a, b = run_seeds(5, 4), run_seeds(5, 4)
    assert a == b and len(set(a)) == 4 and run_seeds(6, 4) != a
    assert run_seeds(5, 6)[:4] == a  # spawning more runs keeps the first ones


def test_pipeline_with_real_optimizers(tmp_path):
    table = run_table17(["MISO", "GWO", "SO"], **TINY)
    assert table.methods == ["GWO", "SO", "MISO"]  # the report's order (the paper's), whatever the order given
    for res in table.results.values():
        assert res.curves.shape == (3, 10) and np.all(np.diff(res.curves, axis=1) <= 0)
        assert np.all(res.best < 1e33)  # feasible start: every run ends feasible
        assert res.feasible.all() and np.all(res.nfev > 0)
        np.testing.assert_array_equal(res.curves[:, -1], res.best)
    # Same seed in run r -> the same feasible start for every method (paired comparison) ...
    starts = table.results["MISO"].init_nfev
    for res in table.results.values():
        np.testing.assert_array_equal(res.init_nfev, starts)
    # ... and the stored count is what the sampler counted when drawing that start.
    for r, seed in enumerate(table.seeds):
        problem = paper_problem()
        _initial_points("problem", problem, problem.dim, 8, seed)
        assert starts[r] == problem.last_init_evaluations >= 8
    # A run depends on its task only: alone, it gives the same bits.
    again = run_table17(["GWO"], **TINY)
    np.testing.assert_array_equal(again.results["GWO"].best, table.results["GWO"].best)
    np.testing.assert_array_equal(again.results["GWO"].init_nfev, starts)

    files = table.write(tmp_path)
    rows = list(csv.DictReader(files["table"].open()))
    assert [r["algorithm"] for r in rows] == ["GWO", "SO", "MISO"]
    assert all(int(r["feasible_runs"]) == 3 for r in rows)
    runs = list(csv.DictReader(files["runs"].open()))
    assert len(runs) == 9 and {int(r["seed"]) for r in runs} == set(table.seeds)
    assert float(runs[0]["best"]) == table.results["GWO"].best[0]
    assert [int(r["init_nfev"]) for r in runs[:3]] == list(starts)
    cfg = json.loads(files["config"].read_text())
    assert cfg["seeds"] == table.seeds and cfg["scenario"]["name"] == "paper"
    assert "| Algorithm" in table.table().to_markdown(120)
    assert files["report_md"].read_text() == table.table().to_markdown()

    from miso_cpp.uav.plotting import save_figures

    written = save_figures(table, tmp_path, grid_step=8.0)
    assert sorted(p.suffix for p in written) == [".pdf"] * 4 + [".png"] * 4
    assert all(p.stat().st_size > 10_000 for p in written)


def test_feasible_is_the_stored_verdict_of_every_table(tmp_path):
    """A graded penalty too weak to keep paths out of the threat: runs end infeasible at a cost far below
    the death penalty's. table17.csv, the Markdown table and the store count them the same way."""
    scenario = tmp_path / "weak.toml"
    scenario.write_text('preset = "paper"\ninfeasible = "graded"\ngraded_weight = 0.001\n')
    table = run_table17(["SO", "MISO"], runs=3, iters=10, pop=8, seed=5, init="random", scenario=str(scenario),
                        executor="serial")
    stored = table.frame.groupby("algorithm")["feasible"].sum()
    assert not table.frame["feasible"].all() and (table.frame["fun"] < 1e30).all()
    assert {r["algorithm"]: r["feasible_runs"] for r in table.rows()} == {a: int(stored[a]) for a in ("SO", "MISO")}
    problem = paper_problem().__class__(table.scenario)
    for res in table.results.values():
        assert [bool(problem.terms(x)["feasible"]) for x in res.x] == list(res.feasible)
    share = table.frame.groupby("algorithm")["feasible"].mean()
    assert f"Feasible runs: SO {share['SO']:.0%}, MISO {share['MISO']:.0%}." in table.table().note


def test_random_start_records_no_init_evaluations():
    table = run_table17(["SO"], runs=2, iters=5, pop=6, seed=3, init="random", executor="serial")
    assert np.all(table.results["SO"].init_nfev == 0)


def test_summary_statistics_definitions():
    rng = np.random.default_rng(0)
    runs = 12
    best = {"X": 230 + rng.random(runs), "Y": 300 + rng.random(runs), "MISO": 228.6 + 0.01 * rng.random(runs)}
    best["Z"] = best["MISO"] + 1e-4 * rng.normal(size=runs)
    results = {m: MethodResult(m, b, np.zeros((runs, 4)), b[:, None], np.ones(runs), np.zeros(runs), np.zeros(runs),
                               np.ones(runs, dtype=bool)) for m, b in best.items()}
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
        run_table17(["SO"], runs=0)
    with pytest.raises(ValueError, match="pop"):
        run_table17(["SO"], pop=0)
    with pytest.raises(ValueError, match="init"):
        run_table17(["SO"], init="lhs")
    with pytest.raises(ValueError, match="unknown method 'NOPE'"):
        run_table17(["NOPE"])
    with pytest.raises(ValueError, match="unknown reference method 'NOPE'"):
        run_table17(["SO"], reference="NOPE")


def test_method_names_are_case_insensitive_as_everywhere():
    table = run_table17(["so", "miso"], runs=1, iters=2, pop=10, reference="Miso")
    assert set(table.methods) == {"MISO", "SO"} and table.reference == "MISO"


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


def test_uav_quick_is_a_preset_of_run(tmp_path, capsys):
    """``miso-cpp uav --quick`` and ``miso-cpp run`` on the UAV suite with the same settings store the
    same rows, bit for bit, and print the same Table 17 (the report's application table)."""
    from miso_cpp.__main__ import main as cli
    from miso_cpp.experiments import ResultStore

    budget = ["--pop", "8", "--iters", "3", "--seed", "11"]
    assert cli(["uav", "--quick", "--out", str(tmp_path / "uav"), "--quiet", "--no-plots", *budget]) == 0
    printed = capsys.readouterr().out
    algorithms = ",".join(m for m in PAPER_ALGORITHMS if m in miso_cpp.method_names())
    run = ["run", "--algorithms", algorithms, "--problems", "uav", "--runs", str(QUICK_RUNS), *budget,
           "--db", str(tmp_path / "run.sqlite"), "--no-progress"]
    assert f"the runs of: miso-cpp {' '.join(run[:-3])} --db {tmp_path / 'uav' / 'runs.sqlite'}" in printed
    assert cli(run) == 0  # run's own default executor (processes for UAV), uav's serial: the same bits
    capsys.readouterr()

    def rows(path):
        with ResultStore(path, readonly=True) as db:
            df = db.runs()
            curves = db.curves(df["id"])  # in the rows' order (problem, algorithm, run), not the runs' finish order
            return (df.drop(columns=["id", "wall_time", "cpu_time", "finished_at"]),
                    [(curves[i][0].tobytes(), curves[i][1].tobytes()) for i in df["id"]])

    ours, ours_curves = rows(tmp_path / "uav" / "runs.sqlite")
    theirs, theirs_curves = rows(tmp_path / "run.sqlite")
    assert len(ours) == QUICK_RUNS * len(algorithms.split(","))
    assert (ours["init_nfev"] > 0).all()
    assert [x.hex() for x in ours["fun"]] == [x.hex() for x in theirs["fun"]]
    pandas_testing.assert_frame_equal(ours, theirs, check_exact=True)
    assert ours_curves == theirs_curves
    assert {int(s) for s in ours["seed"]} == set(run_seeds(11, QUICK_RUNS))

    assert cli(["report", "--db", str(tmp_path / "run.sqlite")]) == 0
    report = capsys.readouterr().out
    table = printed[printed.index("**Results on uav"):]
    table = table[:table.index("results written to")].rstrip("\n") + "\n"
    assert table in report
    assert max(len(line) for line in table.splitlines()) <= 120
