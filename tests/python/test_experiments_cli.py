"""The command line, kill -9 mid-grid, dask, and a reduced ``reproduce --quick`` with its figures."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

import pandas  # noqa: F401

import miso_cpp  # noqa: E402
from miso_cpp.__main__ import main  # noqa: E402
from miso_cpp.experiments import ResultStore, make_grid, run_grid  # noqa: E402

PACKAGE_PARENT = str(Path(miso_cpp.__file__).resolve().parents[1])


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = PACKAGE_PARENT + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_cli_run_report_export(tmp_path, capsys):
    db = str(tmp_path / "runs.sqlite")
    args = ["run", "--algorithms", "MISO,SO", "--problems", "classic:sphere,rastrigin:4", "--runs", "3",
            "--iters", "20", "--pop", "10", "--db", db, "--no-progress", "--executor", "serial"]
    assert main(args) == 0
    assert "0 already stored, 12 ran, 12 stored" in capsys.readouterr().out
    assert main(args) == 0
    assert "12 already stored, 0 ran" in capsys.readouterr().out
    out = tmp_path / "tables"
    assert main(["report", "--db", db, "--out", str(out), "--reference", "MISO"]) == 0
    text = capsys.readouterr().out
    assert "Results on classic D=4" in text and "(W\\|T\\|L)" in text and "Friedman" in text
    assert (out / "results_classic_d_4.tex").is_file() and (out / "pvalues_classic_d_4.csv").is_file()
    assert main(["export", "--db", db, "--csv", str(tmp_path / "r.csv")]) == 0
    assert (tmp_path / "r.csv").read_text().count("\n") == 13


@pytest.mark.parametrize("argv, message", [
    (["run", "--algorithms", "NOPE", "--problems", "classic:sphere:2", "--db", "x.sqlite"], "unknown algorithm 'NOPE'"),
    (["run", "--problems", "bogus:1", "--db", "x.sqlite"], "unknown suite 'bogus'"),
    (["run", "--problems", "classic:sphere:2", "--params", "{bad", "--db", "x.sqlite"], "--params is not valid JSON"),
    (["report", "--db", "does/not/exist.sqlite"], "no results store"),
    (["export", "--db", "x.sqlite"], "give --csv"),
])
def test_cli_errors_are_clear(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_cli_list(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in miso_cpp.method_names():
        assert name in out
    assert "classic:NAMES:DIMS" in out


def test_kill_9_mid_grid_then_resume(tmp_path):
    """A real subprocess runs a grid and is SIGKILLed mid-way: the file stays consistent, the
    resume runs only the missing runs, and the result equals an uninterrupted run."""
    db = tmp_path / "killed.sqlite"
    grid = ["--algorithms", "MISO,SO", "--problems", "classic:rastrigin,ackley:10", "--runs", "40",
            "--iters", "150", "--pop", "20", "--seed", "11"]
    total = 2 * 2 * 40
    cmd = [sys.executable, "-m", "miso_cpp", "run", *grid, "--db", str(db), "--no-progress", "--workers", "2"]
    proc = subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    stored = 0
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
        if db.exists():
            try:
                con = sqlite3.connect(db, timeout=1)
                stored = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
                con.close()
            except sqlite3.OperationalError:
                continue
            if stored >= 20:
                break
    assert proc.poll() is None, f"the grid finished before it could be killed ({stored} runs stored)"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    done = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    orphans = con.execute("SELECT COUNT(*) FROM runs WHERE id NOT IN (SELECT run_id FROM curves)").fetchone()[0]
    con.close()
    assert 20 <= done < total and orphans == 0
    res = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert f"{done} already stored, {total - done} ran" in res.stdout
    fresh = tmp_path / "fresh.sqlite"
    assert main(["run", *grid, "--db", str(fresh), "--no-progress"]) == 0
    with ResultStore(db) as a, ResultStore(fresh) as b:
        assert a.integrity() == "ok"
        ra = a.runs().set_index(["algorithm", "problem", "run"]).sort_index()
        rb = b.runs().set_index(["algorithm", "problem", "run"]).sort_index()
    assert len(ra) == total
    assert ra["fun"].equals(rb["fun"]) and ra["x"].tolist() == rb["x"].tolist()


def test_dask_local_cluster_matches_serial(tmp_path, monkeypatch):
    from dask import distributed
    monkeypatch.setenv("PYTHONPATH", _env()["PYTHONPATH"])  # worker processes import miso_cpp
    tasks = make_grid(["MISO", "SO"], "classic:griewank:5", runs=3, max_iter=20, pop_size=10, base_seed=5)
    with ResultStore(tmp_path / "serial.sqlite") as db:
        run_grid(tasks, db, executor="serial", progress=False)
        serial = db.runs().set_index(["algorithm", "run"]).sort_index()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  protocol="tcp") as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        with ResultStore(tmp_path / "dask.sqlite") as db:
            s = run_grid(tasks, db, executor="dask", scheduler=cluster.scheduler_address, progress=False)
            dask = db.runs().set_index(["algorithm", "run"]).sort_index()
    assert s["stored"] == 6
    assert dask["fun"].equals(serial["fun"]) and dask["x"].tolist() == serial["x"].tolist()


def test_reproduce_quick_reduced_prints_tables_and_writes_figures(tmp_path):
    import matplotlib  # noqa: F401
    out = tmp_path / "quick"
    cmd = [sys.executable, "-m", "miso_cpp", "reproduce", "--quick", "--runs", "2", "--iters", "15", "--out", str(out),
           "--no-progress", "--format", "png"]
    res = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "Results on" in res.stdout and "Friedman mean rank" in res.stdout
    figs = sorted(p.name for p in (out / "figures").glob("*.png"))
    for prefix in ("convergence_", "box_", "friedman_bars", "diversity_", "exploration_", "qualitative_2d"):
        assert any(f.startswith(prefix) for f in figs), (prefix, figs)
    assert all((out / "figures" / f).stat().st_size > 10_000 for f in figs)
    assert (out / "runs.sqlite").is_file() and any((out / "tables").glob("*.tex"))


def test_a_version_1_store_is_read_and_upgraded_with_its_runs_kept(tmp_path, capsys):
    """Schema 2 added init_nfev: a store written before reads as 'not recorded' there, read-only, and
    is upgraded in place by the next run, which records it; its earlier runs are kept (not re-run)."""
    from miso_cpp.experiments.store import SCHEMA_VERSION

    db = tmp_path / "runs.sqlite"
    run = ["run", "--algorithms", "SO", "--problems", "uav", "--pop", "8", "--iters", "2", "--db", str(db),
           "--no-progress", "--executor", "serial"]
    assert main([*run, "--runs", "2"]) == 0
    with ResultStore(db, readonly=True) as store:
        recorded = store.runs()["init_nfev"].tolist()
    assert all(n >= 8 for n in recorded)
    con = sqlite3.connect(db)
    con.execute("ALTER TABLE runs DROP COLUMN init_nfev")
    con.execute("UPDATE meta SET value = '1' WHERE name = 'schema_version'")
    con.commit()
    con.close()
    with ResultStore(db, readonly=True) as store:
        assert store.runs()["init_nfev"].isna().all()
    capsys.readouterr()
    assert main([*run, "--runs", "3"]) == 0
    assert "2 already stored, 1 ran" in capsys.readouterr().out
    with ResultStore(db, readonly=True) as store:
        df = store.runs()
    assert df["init_nfev"].isna().tolist() == [True, True, False] and df["init_nfev"].iloc[2] >= 8
    con = sqlite3.connect(db)
    assert con.execute("SELECT value FROM meta WHERE name='schema_version'").fetchone() == (str(SCHEMA_VERSION),)
    con.close()
    assert main(["report", "--db", str(db), "--reference", "none"]) == 0
    assert "Results on uav" in capsys.readouterr().out
