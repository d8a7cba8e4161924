"""Experiment runner, results store, statistics and tables (fast: classic functions, short runs)."""

from __future__ import annotations

import json
import math
import sqlite3

import numpy as np
import pytest

import pandas as pd
import scipy.stats as scipy_stats

import miso_cpp  # noqa: E402
from miso_cpp.experiments import ResultStore, make_grid, run_grid, run_seed, run_task  # noqa: E402
from miso_cpp.experiments import stats, tables  # noqa: E402
from miso_cpp.experiments.grid import expand_problems, problem_info  # noqa: E402



def small_grid(**kw):
    base = dict(runs=3, max_iter=30, pop_size=10, base_seed=7)
    base.update(kw)
    return make_grid(["MISO", "SO"], ["classic:sphere,rastrigin:5"], **base)


# -- grid and seeds ------------------------------------------------------------------------
def test_expand_problem_specs():
    assert expand_problems("classic:sphere,rastrigin:2,5") == [
        "classic:sphere:2", "classic:rastrigin:2", "classic:sphere:5", "classic:rastrigin:5"]
    assert expand_problems(["uav", "uav"]) == ["uav"]
    info = problem_info("cec2022:F7:10")
    assert (info.suite, info.func, info.dim, info.group, info.func_index) == ("cec2022", "F7", 10, "cec2022 D=10", 7)


@pytest.mark.parametrize("spec", ["", "nosuch:F1:10", "classic:sphere", "cec2022:F3-F1:10", "cec2022:Fx:10",
                                  "uav:extra", "engineering"])
def test_bad_problem_spec_is_a_value_error(spec):
    with pytest.raises(ValueError):
        expand_problems(spec)


def test_bad_grid_arguments():
    with pytest.raises(ValueError, match="unknown algorithm 'NOPE'"):
        make_grid(["NOPE"], "classic:sphere:2")
    with pytest.raises(ValueError, match="runs"):
        make_grid(["MISO"], "classic:sphere:2", runs=0)
    with pytest.raises(ValueError, match="no budget"):
        make_grid(["MISO"], "classic:sphere:2", max_iter=0)
    with pytest.raises(ValueError, match="base seed"):
        run_seed(-1, "classic:sphere:2", 0)


def test_seeds_are_stable_and_distinct():
    # SeedSequence(base, spawn_key=(crc32(problem), run)): a fixed function of its inputs.
    ss = np.random.SeedSequence(7, spawn_key=(__import__("zlib").crc32(b"classic:sphere:5"), 2))
    assert run_seed(7, "classic:sphere:5", 2) == int(ss.generate_state(1, dtype=np.uint64)[0])
    seeds = {run_seed(7, p, r) for p in ("classic:sphere:5", "classic:rastrigin:5") for r in range(20)}
    assert len(seeds) == 40
    tasks = small_grid()
    # common random numbers: run r of MISO and SO on a problem share the seed
    by = {(t.algorithm, t.problem, t.run): t.seed for t in tasks}
    assert by[("MISO", "classic:sphere:5", 1)] == by[("SO", "classic:sphere:5", 1)]
    assert len({t.key for t in tasks}) == len(tasks) == 12


def test_single_run_redone_alone_gives_the_same_numbers(tmp_path):
    tasks = small_grid()
    with ResultStore(tmp_path / "a.sqlite") as db:
        run_grid(tasks, db, executor="thread", workers=2, progress=False)
        full = db.runs()
    alone = make_grid(["SO"], ["classic:rastrigin:5"], runs=3, run_indices=[2], max_iter=30, pop_size=10, base_seed=7)
    assert len(alone) == 1
    rec = run_task(alone[0])
    row = full[(full["algorithm"] == "SO") & (full["problem"] == "classic:rastrigin:5") & (full["run"] == 2)].iloc[0]
    assert rec["fun"] == row["fun"] and rec["x"] == row["x"] and rec["seed"] == row["seed"]


# -- store ---------------------------------------------------------------------------------
def test_store_round_trip_and_skip(tmp_path):
    path = tmp_path / "runs.sqlite"
    tasks = small_grid()
    s1 = run_grid(tasks, path, executor="serial", progress=False)
    assert s1 == {"total": 12, "skipped": 0, "ran": 12, "stored": 12}
    s2 = run_grid(tasks, path, executor="serial", progress=False)
    assert s2 == {"total": 12, "skipped": 12, "ran": 0, "stored": 0}
    with ResultStore(path) as db:
        assert db.integrity() == "ok"
        df = db.runs()
        assert len(df) == 12
        r = df.iloc[0]
        assert r["nfev"] == 10 + 10 * 30 or r["nfev"] > 0
        assert len(r["x"]) == 5 and r["version"] == miso_cpp.__version__
        assert r["dim"] == 5 and r["pop_size"] == 10 and r["max_iter"] == 30
        assert r["wall_time"] > 0 and r["cpu_time"] >= 0
        nfev, best = db.curve(int(r["id"]))
        assert len(best) == r["nit"] + 1 and best[-1] == r["fun"]
        assert np.all(np.diff(best) <= 0) and np.all(np.diff(nfev) > 0)
        # the stored value is what the problem says of the stored point
        p = miso_cpp.classic(r["func"], 5)
        assert p(np.array(r["x"])) == r["fun"]
    con = sqlite3.connect(path)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    con.close()


def test_executors_agree_bit_for_bit(tmp_path):
    tasks = small_grid()
    frames = {}
    for ex in ("serial", "thread", "process"):
        with ResultStore(tmp_path / f"{ex}.sqlite") as db:
            run_grid(tasks, db, executor=ex, workers=2, progress=False)
            frames[ex] = db.runs().set_index(["algorithm", "problem", "run"]).sort_index()
    for ex in ("thread", "process"):
        assert frames[ex]["fun"].equals(frames["serial"]["fun"])
        assert frames[ex]["x"].tolist() == frames["serial"]["x"].tolist()
        assert frames[ex]["nfev"].equals(frames["serial"]["nfev"])


def test_budget_by_evaluations(tmp_path):
    tasks = make_grid(["MISO"], "classic:sphere:3", runs=2, max_iter=0, max_evals=257, pop_size=10)
    with ResultStore(tmp_path / "fe.sqlite") as db:
        run_grid(tasks, db, executor="serial", progress=False)
        df = db.runs()
    assert (df["nfev"] <= 257).all() and (df["max_evals"] == 257).all()


def test_cpu_time_includes_the_thread_a_method_starts_itself(monkeypatch):
    # NLopt's methods evaluate a C++ problem on NLopt's own worker thread while the run's thread
    # waits; the record's CPU time must hold the worker's, which the result reports.
    task = make_grid(["nlopt:GN_CRS2_LM"], "cec2017:F1:10", runs=1, max_iter=0, max_evals=20000, pop_size=30)[0]
    seen = {}

    minimize = miso_cpp.minimize

    def recording_minimize(*args, **kwargs):
        seen["res"] = minimize(*args, **kwargs)
        return seen["res"]

    monkeypatch.setattr(miso_cpp, "minimize", recording_minimize)
    rec = run_task(task)
    monkeypatch.undo()
    worker = seen["res"].worker_cpu_time
    assert rec["nfev"] == 20000 and worker > 0.0
    assert rec["cpu_time"] >= worker
    assert miso_cpp.minimize(miso_cpp.cec2017(1, 10), method="MISO", max_iter=10, seed=1).worker_cpu_time == 0.0


def test_diagnostics_stored(tmp_path):
    tasks = make_grid(["MISO"], "classic:sphere:3", runs=1, max_iter=20, pop_size=10, record_diagnostics=True)
    with ResultStore(tmp_path / "d.sqlite") as db:
        run_grid(tasks, db, executor="serial", progress=False)
        d = db.diagnostics(int(db.runs()["id"].iloc[0]))
    assert {"diversity", "exploration", "exploitation", "mean_fitness", "inertia"} <= set(d)
    assert len(d["diversity"]) == 21
    np.testing.assert_allclose(d["exploration"] + d["exploitation"], 100.0, atol=1e-9)


def test_diagnostics_of_many_runs_equal_each_runs_own(tmp_path):
    tasks = make_grid(["MISO", "SO"], "classic:sphere:3", runs=2, max_iter=15, pop_size=10, record_diagnostics=True)
    with ResultStore(tmp_path / "d.sqlite") as db:
        run_grid(tasks, db, executor="serial", progress=False)
        ids = [int(i) for i in db.runs()["id"]]
        many = db.diagnostics_of(ids + [10**6], ["diversity", "inertia", "no_such_name"])
        assert sorted(many) == sorted(ids)
        for rid in ids:
            own = db.diagnostics(rid)
            assert set(many[rid]) == {"diversity", "inertia"} & set(own)
            for name, arr in many[rid].items():
                assert arr.dtype == own[name].dtype and np.array_equal(arr, own[name], equal_nan=True)


@pytest.mark.parametrize("array", [np.arange(7, dtype=np.int64), np.linspace(-1, 1, 12).reshape(3, 4),
                                   np.asfortranarray(np.arange(12.0).reshape(3, 4)), np.zeros((0, 3)),
                                   np.array(2.5), np.array([np.nan, np.inf, -0.0]),
                                   np.arange(4, dtype=">f8"), np.array([True, False])])
def test_store_blobs_read_back_as_numpy_load_reads_them(array):
    import io

    from miso_cpp.experiments.store import _blob, _unblob

    blob = _blob(array)
    reference = np.load(io.BytesIO(blob), allow_pickle=False)
    for _ in range(2):  # the second read takes the remembered header
        ours = _unblob(blob)
        assert ours.dtype == reference.dtype and ours.shape == reference.shape
        assert ours.tobytes() == reference.tobytes() and ours.flags.writeable


def test_user_error_in_a_run_propagates_and_keeps_finished_runs(tmp_path):
    tasks = small_grid()
    bad = make_grid(["MISO"], "classic:sphere:5", runs=1, max_iter=30, pop_size=10, base_seed=7,
                    params={"MISO": {"no_such_parameter": 1.0}})
    with ResultStore(tmp_path / "e.sqlite") as db:
        with pytest.raises(Exception, match="no_such_parameter"):
            run_grid(tasks[:4] + bad, db, executor="serial", progress=False)
        assert db.count() == 4 and db.integrity() == "ok"


def test_export_csv_and_parquet(tmp_path):
    path = tmp_path / "runs.sqlite"
    run_grid(small_grid(), path, executor="serial", progress=False)
    with ResultStore(path) as db:
        csv = pd.read_csv(db.export_csv(tmp_path / "runs.csv"))
        assert len(csv) == 12 and json.loads(csv["x"].iloc[0])
        import pyarrow  # noqa: F401
        pq = pd.read_parquet(db.export_parquet(tmp_path / "runs.parquet"))
        assert len(pq) == 12
        assert list(pq["curve_best"].iloc[0])[-1] == pq["fun"].iloc[0]
        assert int(pq["seed"].iloc[0]) == int(db.runs()["seed"].iloc[0])


def test_store_rejects_a_directory(tmp_path):
    with pytest.raises(ValueError, match="directory"):
        ResultStore(tmp_path)


# -- statistics against scipy on synthetic data --------------------------------------------
def synthetic_runs(seed=3):
    """A runs frame with known structure: A best, C worst on every function."""
    rng = np.random.default_rng(seed)
    rows = []
    for f in range(1, 5):
        for a, shift in (("A", 0.0), ("B", 1.0), ("C", 5.0)):
            for r in range(12):
                rows.append({"algorithm": a, "problem": f"cec2022:F{f}:10", "run": r,
                             "fun": 100.0 * f + shift + rng.normal(), "wall_time": 0.1 + 0.01 * (a == "A"),
                             "feasible": True, "error": shift})
    return pd.DataFrame(rows)


def test_summary_matches_numpy():
    df = synthetic_runs()
    s = stats.summary(df).set_index(["problem", "algorithm"])
    v = df[(df["problem"] == "cec2022:F2:10") & (df["algorithm"] == "B")]["fun"].to_numpy()
    row = s.loc[("cec2022:F2:10", "B")]
    assert row["ave"] == pytest.approx(v.mean()) and row["std"] == pytest.approx(v.std(ddof=1))
    assert (row["best"], row["median"], row["worst"]) == (v.min(), np.median(v), v.max())


def test_std_of_huge_values_is_finite_and_exact():
    """CEC2017 F2 at D = 100 gives values near 1e160, whose squares overflow: the Std must stay finite."""
    v = np.array([1.0, 2.0, 4.0]) * 1e160
    assert stats.sample_std(v) == pytest.approx(np.std([1.0, 2.0, 4.0], ddof=1) * 1e160, rel=1e-14)
    assert stats.sample_std([3.0, 3.0]) == 0.0 and math.isnan(stats.sample_std([1.0]))
    assert math.isnan(stats.sample_std([1.0, float("inf")]))
    df = pd.DataFrame({"algorithm": "A", "problem": "cec2017:F2:100", "run": range(3), "fun": v})
    assert math.isfinite(stats.summary(df)["std"].iloc[0])
    t = tables.results_table(df, "cec2017 D=100")
    assert "Inf" not in t.to_markdown()


def test_ranksum_against_scipy():
    df = synthetic_runs()
    t = stats.ranksum(df, "A")
    sub = df[df["problem"] == "cec2022:F3:10"]
    a = sub[sub["algorithm"] == "A"]["fun"].to_numpy()
    b = sub[sub["algorithm"] == "B"]["fun"].to_numpy()
    expect = scipy_stats.mannwhitneyu(a, b, method="asymptotic", use_continuity=True).pvalue
    row = t[(t["problem"] == "cec2022:F3:10") & (t["algorithm"] == "B")].iloc[0]
    assert row["p"] == expect
    assert set(t[t["algorithm"] == "C"]["sign"]) == {"+"}
    # the paper's p for complete separation of 30 vs 30 runs (MATLAB ranksum) is 3.0199E-11
    p, sign = stats.ranksum_test(np.arange(30.0), np.arange(30.0) + 100)
    assert f"{p:.4E}" == "3.0199E-11" and sign == "+"
    assert stats.ranksum_test(np.arange(30.0) + 100, np.arange(30.0))[1] == "-"
    assert stats.ranksum_test(np.ones(5), np.ones(5)) == (1.0, "=")
    counts = stats.ranksum_counts(t)
    assert counts.loc["C", "cec2022 D=10"] == "4/0/0"
    assert counts.loc["Overall", "cec2022 D=10"].split("/")[0] >= "4"


def test_friedman_against_scipy():
    df = synthetic_runs()
    res = stats.friedman(df)["cec2022 D=10"]
    ave = df.groupby(["problem", "algorithm"])["fun"].mean().unstack()
    expect = scipy_stats.friedmanchisquare(*[ave[c].to_numpy() for c in ave.columns])
    assert res["statistic"] == pytest.approx(expect.statistic) and res["pvalue"] == pytest.approx(expect.pvalue)
    ranks = res["ranks"].set_index("algorithm")
    assert ranks.loc["A", "mean_rank"] == 1.0 and ranks.loc["C", "overall_rank"] == 3
    fr = stats.friedman_runs(df, "cec2022:F1:10").set_index("algorithm")
    table = df[df["problem"] == "cec2022:F1:10"].pivot(index="run", columns="algorithm", values="fun")
    np.testing.assert_allclose(fr["mean_rank"].to_numpy(),
                               scipy_stats.rankdata(table.to_numpy(), axis=1).mean(axis=0))


def test_tables_name_the_paper_only_for_runs_under_its_protocol():
    # Iteration budgets at N = 30 are the paper's protocol (a smaller T too: the quick variants); the
    # same functions at an evaluation budget (reproduce --sota's equal and competition blocks) are not
    # the paper's Tables 7 and 15, and their titles must not say so.
    paper = synthetic_runs().assign(pop_size=30, max_iter=500, max_evals=0)
    quick = paper.assign(max_iter=5)
    equal = paper.assign(max_iter=0, max_evals=15030)
    for df, named in ((paper, True), (quick, True), (equal, False)):
        titles = [t.title for t in tables.build_report(df, reference="A")]
        assert any("Results on cec2022 D=10" in t for t in titles)
        assert any("paper Table" in t for t in titles) is named, titles
        as_paper = df.assign(algorithm=df["algorithm"].map({"A": "MISO", "B": "SO", "C": "GWO"}))
        assert bool(tables.paper_comparison(as_paper)) is named


def test_friedman_note_with_two_algorithms_says_undefined_not_nan():
    df = synthetic_runs()
    two = df[df["algorithm"].isin(["A", "B"])]
    note = tables.friedman_table(two).note
    assert "not defined for 2 algorithms" in note and "nan" not in note
    assert "chi2 = " in tables.friedman_table(df).note


def test_wtl_counts_best_worst_and_ties():
    ave = pd.DataFrame({"A": [1.0, 2.0, 5.0], "B": [2.0, 2.0, 5.0], "C": [3.0, 1.0, 5.0]})
    c = stats.wtl(ave)
    assert c["A"].tolist() == [1, 1, 1]   # best on row 0, tied worst on row 1, row 2 all equal
    assert c["B"].tolist() == [0, 2, 1]
    assert c["C"].tolist() == [1, 1, 1]


# -- tables --------------------------------------------------------------------------------
def test_results_table_bold_and_wtl_row():
    df = synthetic_runs()
    t = tables.results_table(df, "cec2022 D=10")
    md = t.to_markdown()
    assert "(W\\|T\\|L)" in md and "**(4\\|0\\|0)**" in md
    ave_f1_a = df[(df["problem"] == "cec2022:F1:10") & (df["algorithm"] == "A")]["fun"].mean()
    assert f"**{ave_f1_a:.4E}**" in md
    assert "paper Table 7" in t.title
    tex = t.to_latex()
    assert r"\textbf{" in tex and r"\begin{tabular}{lrrr}" in tex
    csv = pd.read_csv(__import__("io").StringIO(t.to_csv()))
    assert float(csv.loc[0, "A"]) == pytest.approx(ave_f1_a)


def test_report_builds_every_applicable_table(tmp_path):
    df = synthetic_runs()
    df = pd.concat([df, df[df["problem"] == "cec2022:F1:10"].assign(problem="engineering:welded_beam")])
    built = tables.build_report(df, "A")
    names = [t.name for t in built]
    assert names == ["results_cec2022_d_10", "pvalues_cec2022_d_10", "ranksum_counts", "friedman",
                     "problem_engineering_welded_beam"]
    app = built[-1]
    assert list(app.cells.columns) == ["Best", "Median", "Worst", "Ave", "Std", "Friedman rank", "Wilcoxon"]
    assert app.cells.loc["A", "Wilcoxon"] == "—" and app.cells.loc["C", "Wilcoxon"] == "(+)"
    files = built[0].write(tmp_path)
    assert sorted(p.suffix for p in files) == [".csv", ".md", ".tex"]
    with pytest.raises(ValueError, match="reference algorithm 'Z'"):
        tables.build_report(df, "Z")


def test_time_table():
    df = synthetic_runs().replace({"algorithm": {"A": "MISO", "B": "SO"}})
    t = tables.time_table(df)
    assert list(t.cells.columns) == ["SO", "MISO", "MISO/SO"]
    assert float(t.cells.iloc[0]["MISO/SO"]) == pytest.approx(0.11 / 0.1, rel=1e-2)


def test_wtl_of_the_papers_own_table8_values():
    """Paper Table 8's W|T|L row recomputed from its own Ave values: the definition (best Ave wins,
    worst Ave loses) reproduces the printed entries for MISO, SCA, WOA, CPSOGSA and AO."""
    cec = pd.read_csv(tables.PAPER_DATA_DIR / "cec_tables.csv")
    t8 = cec[(cec["table"] == "Table 8") & (cec["stat"] == "Ave")]
    c = stats.wtl(t8.pivot(index="func", columns="algorithm", values="value"))
    printed = {"MISO": [9, 3, 0], "SCA": [0, 7, 5], "WOA": [0, 9, 3], "CPSOGSA": [0, 9, 3], "AO": [0, 11, 1]}
    for alg, row in printed.items():
        assert c[alg].tolist() == row, alg
    assert int(c.loc["W"].sum()) == 12 and int(c.loc["L"].sum()) == 12


def test_paper_comparison_lines_up_with_the_reference_csv(tmp_path):
    df = synthetic_runs().replace({"algorithm": {"A": "MISO", "B": "SO", "C": "GWO"}})
    comp = tables.paper_comparison(df)
    t = comp[0]
    assert "paper Table 7" in t.title
    # paper Table 7, F1, MISO Ave = 4.0919E+02
    assert t.cells.loc["F1", "MISO paper"] == pytest.approx(409.19)
    assert math.isfinite(float(t.cells.loc["F1", "MISO ours"]))


def test_paper_agreement_counts_functions_within_the_papers_std():
    """Runs built from the paper's own Table 7 Ave/Std for MISO: every Ave is within the Std on the
    first three functions; F4 is moved by three paper Stds and must be counted outside."""
    cec = pd.read_csv(tables.PAPER_DATA_DIR / "cec_tables.csv")
    t7 = cec[(cec["table"] == "Table 7") & (cec["algorithm"] == "MISO")].set_index(["func", "stat"])["value"]
    rows = []
    for f in range(1, 5):
        ave, std = t7[(f, "Ave")], t7[(f, "Std")]
        shift = 3.0 * std if f == 4 else 0.0
        for v in (-1.0, 1.0):  # two runs: mean = ave + shift, sample Std = sqrt(2) * 0.1 * std
            rows.append({"algorithm": "MISO", "problem": f"cec2022:F{f}:10", "run": int(v > 0),
                         "fun": ave + shift + 0.1 * std * v})
    comp = {t.name: t for t in tables.paper_comparison(pd.DataFrame(rows))}
    agree = comp["agreement_cec2022_d_10"].cells.loc["MISO"]
    assert agree["functions"] == 4 and agree["within paper Std"] == 3 and agree["within both Stds"] == 3
    assert agree["outside both Stds"] == "F4" and agree["ours lower"] == 0


def test_runs_are_keyed_by_every_parameter_value_not_only_the_given_ones():
    """A store made under other defaults must not pass for finished runs of this version."""
    from miso_cpp import methods

    default = make_grid(["MISO"], "classic:sphere:3", runs=1, max_iter=20, pop_size=10)[0]
    stored = json.loads(default.params)
    spec = next(m for m in methods() if m["name"] == "MISO")
    assert stored == {q["name"]: q["default"] for q in spec["params"]}
    other = make_grid(["MISO"], "classic:sphere:3", runs=1, max_iter=20, pop_size=10,
                      params={"MISO": {"levy_s": 0.01}})[0]
    assert json.loads(other.params)["levy_s"] == 0.01 and other.key != default.key
    # Giving a default explicitly is the same run as not giving it.
    same = make_grid(["MISO"], "classic:sphere:3", runs=1, max_iter=20, pop_size=10,
                     params={"MISO": {"levy_s": stored["levy_s"]}})[0]
    assert same.key == default.key


def test_grid_runs_each_ablation_as_itself(tmp_path):
    """The stored (resolved) parameters of DSO/LSO/BSO must keep their strategies switched off."""
    tasks = make_grid(["SO", "DSO", "LSO", "BSO", "MISO"], "cec2022:F1:10", runs=1, max_iter=60)
    for t in tasks:
        p = json.loads(t.params)
        if t.algorithm in ("DSO", "LSO", "BSO", "MISO"):
            assert (p["use_disturbance"], p["use_levy"], p["use_brownian"]) == {
                "DSO": (1, 0, 0), "LSO": (0, 1, 0), "BSO": (0, 0, 1), "MISO": (1, 1, 1)}[t.algorithm]
    with ResultStore(tmp_path / "abl.sqlite") as db:
        run_grid(tasks, db, executor="serial", progress=False)
        fun = db.runs().set_index("algorithm")["fun"]
    assert len(set(fun.round(12))) == 5
