"""export to IOHprofiler's and COCO's formats, loaded back by the real tools (iohinspector, cocopp)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

pd = pytest.importorskip("pandas")

import miso_cpp  # noqa: E402,F401
from miso_cpp.__main__ import main as cli  # noqa: E402
from miso_cpp.experiments import ResultStore, make_grid, run_grid  # noqa: E402
from miso_cpp.experiments.export import NOT_YET_KNOWN, write_coco, write_ioh  # noqa: E402

RUNS = 3


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    path = tmp_path_factory.mktemp("export") / "runs.sqlite"
    tasks = make_grid(["MISO", "CMAES"], ["cec2022:F1,F3:10", "cec2017:F5:2"], runs=RUNS, max_iter=15,
                      pop_size=10, base_seed=7)
    run_grid(tasks, path, executor="serial", progress=False)
    return path


def _runs(path):
    with ResultStore(path, readonly=True) as db:
        df = db.runs()
        return df, db.curves(df["id"])


def _expected_rows(df, curves):
    """Per run: the evaluations at which the best-so-far precision improved, and the precisions."""
    out = {}
    for r in df.itertuples():
        nfev, best = curves[r.id]
        prec = np.minimum.accumulate(best - r.optimum)
        keep = np.r_[True, prec[1:] < prec[:-1]]
        out[r.id] = (nfev[keep], prec[keep])
    return out


def test_ioh_output_loads_in_iohinspector(store, tmp_path):
    iohinspector = pytest.importorskip("iohinspector")
    df, curves = _runs(store)
    with ResultStore(store, readonly=True) as db:
        files = db.export_ioh(tmp_path / "ioh")
    assert len(files) == 6  # 2 algorithms x 3 functions
    dm = iohinspector.DataManager()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a file it cannot read is only a warning there
        dm.add_folder(str(tmp_path / "ioh"))
    ov = dm.overview.to_pandas()
    assert sorted(ov["algorithm_name"].unique()) == ["CMAES", "MISO"]
    assert len(ov) == len(df)
    assert sorted(set(zip(ov["suite"], ov["function_id"], ov["dimension"]))) == [
        ("cec2017", 5, 2), ("cec2022", 1, 10), ("cec2022", 3, 10)]
    # best_y of the JSON is the run's final error, evals its evaluations
    mine = sorted(zip(df["algorithm"], df["func"], df["nfev"], df["error"]))
    theirs = sorted(zip(ov["algorithm_name"], ov["function_name"].str.split("_").str[1], ov["evals"], ov["best_y"]))
    for (a, f, n, e), (a2, f2, n2, e2) in zip(mine, theirs):
        assert (a, f, n) == (a2, f2, n2) and e2 == pytest.approx(e, rel=1e-9, abs=1e-12)
    # every run's trajectory as iohinspector reads it: evaluation 1 with nothing known, then our rows
    data = dm.load(monotonic=True).to_pandas()
    expected = _expected_rows(df, curves)
    assert data["data_id"].nunique() == len(df)
    for _, g in data.groupby("data_id"):
        assert g["evaluations"].iloc[0] == 1 and g["raw_y"].iloc[0] == NOT_YET_KNOWN
        ev, y = g["evaluations"].to_numpy()[1:], g["raw_y"].to_numpy()[1:]
        match = [rid for rid, (e2, p2) in expected.items()
                 if len(e2) == len(ev) and np.array_equal(e2, ev) and np.allclose(p2, y, rtol=1e-9, atol=1e-12)]
        assert match, f"an iohinspector run matches no stored run: {list(zip(ev, y))[:5]}"


def test_ioh_json_has_the_keys_ioh_writes(store, tmp_path):
    ioh = pytest.importorskip("ioh")
    logger = ioh.logger.Analyzer(root=str(tmp_path / "ref"), folder_name="ref", algorithm_name="ref")
    p = ioh.get_problem(1, instance=1, dimension=2)
    p.attach_logger(logger)
    for x in ([1.0, 2.0], [0.5, 0.5]):
        p(x)
    p.reset()
    logger.close()
    ref = json.loads(next((tmp_path / "ref" / "ref").glob("*.json")).read_text())
    with ResultStore(store, readonly=True) as db:
        ours = json.loads(write_ioh(db, tmp_path / "ioh")[0].read_text())
    assert set(ref) <= set(ours)
    assert ours["attributes"] == ref["attributes"] == ["evaluations", "raw_y"]
    assert set(ref["scenarios"][0]) == set(ours["scenarios"][0])
    assert set(ref["scenarios"][0]["runs"][0]) == set(ours["scenarios"][0]["runs"][0])
    assert set(ref["scenarios"][0]["runs"][0]["best"]) == set(ours["scenarios"][0]["runs"][0]["best"])


def test_coco_output_is_post_processed_by_cocopp(store, tmp_path):
    pytest.importorskip("cocoex")
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cocopp warns when it cannot reach its online archive
        cocopp = pytest.importorskip("cocopp")
    df, curves = _runs(store)
    root = tmp_path / "coco"
    assert cli(["export", "--db", str(store), "--coco", str(root)]) == 0
    folders = sorted(str(p) for p in (root / "cec2022").iterdir())
    assert [p.rsplit("/", 1)[1] for p in folders] == ["CMAES", "MISO"]
    cocopp.genericsettings.interactive_mode = False
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cocopp.main(["--no-svg", "--no-rld-single-fcts", "-o", str(tmp_path / "pp"), *folders])
        assert (tmp_path / "pp" / "index.html").is_file()
        dsl = cocopp.pproc.DataSetList([str(p) for p in root.glob("*/*/*.info")])
    seen = set()
    sub = df.set_index(["algorithm", "suite", "func"])
    for ds in dsl:
        suite = "cec2017" if ds.dim == 2 else "cec2022"
        runs = sub.loc[(ds.algId, suite, f"F{ds.funcId}")]
        seen.add((ds.algId, ds.funcId, ds.dim))
        assert ds.nbRuns() == RUNS == len(runs)
        assert sorted(ds.maxevals) == sorted(runs["nfev"])
        assert np.allclose(sorted(ds.finalfunvals), sorted(runs["error"]), rtol=1e-9)
        # the evaluations to reach 10 (a target every run of this short budget meets or not):
        # cocopp's value per run equals the first stored iteration whose best is within it
        target = 1e1
        row = ds.detEvals([target])[0]
        mine = []
        for r in runs.itertuples():
            nfev, best = curves[r.id]
            hit = np.nonzero(best - r.optimum <= target)[0]
            mine.append(float(nfev[hit[0]]) if len(hit) else np.nan)
        assert sorted(np.nan_to_num(row, nan=-1)) == sorted(np.nan_to_num(mine, nan=-1))
    assert seen == {(a, f, d) for a in ("CMAES", "MISO") for f, d in ((1, 10), (3, 10), (5, 2))}


def test_export_refuses_a_non_empty_directory_and_a_store_without_optima(store, tmp_path, capsys):
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("")
    with ResultStore(store, readonly=True) as db:
        with pytest.raises(ValueError, match="not empty"):
            write_coco(db, tmp_path / "full")
    assert cli(["export", "--db", str(store), "--ioh", str(tmp_path / "full")]) == 2
    assert "not empty" in capsys.readouterr().err
    # a store whose problems have no known f* (as a user's own objective): nothing to write
    import shutil
    import sqlite3

    path = tmp_path / "no_optimum.sqlite"
    shutil.copy(store, path)
    with sqlite3.connect(path) as con:
        con.execute("UPDATE runs SET optimum = NULL, error = NULL")
    with ResultStore(path, readonly=True) as db:
        with pytest.raises(ValueError, match="known optimum"):
            write_ioh(db, tmp_path / "none")


def test_runs_without_an_optimum_are_left_out_with_a_warning(store, tmp_path):
    import shutil
    import sqlite3

    path = tmp_path / "part.sqlite"
    shutil.copy(store, path)
    with sqlite3.connect(path) as con:
        con.execute("UPDATE runs SET optimum = NULL, error = NULL WHERE problem = 'cec2017:F5:2'")
    with ResultStore(path, readonly=True) as db:
        with pytest.warns(UserWarning, match="cec2017:F5:2"):
            files = write_ioh(db, tmp_path / "ioh")
    assert sorted(f.name for f in files) == sorted(["IOHprofiler_f1_cec2022_F1.json", "IOHprofiler_f3_cec2022_F3.json"] * 2)
