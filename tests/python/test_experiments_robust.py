"""Experiment CLI and runner under bad input, logs, read-only stores, Ctrl-C and kill -9."""

from __future__ import annotations

import io
import os
import shutil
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
from miso_cpp.experiments import runner  # noqa: E402
from miso_cpp import workers as worker_setup  # noqa: E402

PACKAGE_PARENT = str(Path(miso_cpp.__file__).resolve().parents[1])
LINUX = sys.platform.startswith("linux")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = PACKAGE_PARENT + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _count(db: Path) -> int:
    con = sqlite3.connect(db, timeout=5)
    try:
        return con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    finally:
        con.close()


def _tiny_grid(runs=50):
    return make_grid(["SO"], "classic:sphere:2", runs=runs, max_iter=3, pop_size=4, base_seed=1)


# -- 1. progress output ------------------------------------------------------------------------
def test_progress_in_a_log_is_a_few_plain_lines(tmp_path, capsys):
    """stderr is not a terminal here (as in CI or `> log 2>&1`): no carriage returns, and a line
    per 10 % of the grid at most (plus the first), whatever progress library is installed."""
    s = run_grid(_tiny_grid(50), tmp_path / "p.sqlite", executor="serial", progress=True)
    assert s["ran"] == 50
    err = capsys.readouterr().err
    assert "\r" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert 2 <= len(lines) <= 12, lines
    assert lines[0].startswith("runs 0/50") and lines[-1].startswith("runs 50/50 (100 %)")


def test_log_progress_prints_on_time_or_on_percent():
    clock = [0.0]
    out = io.StringIO()
    bar = runner._LogProgress(1000, 0, out, clock=lambda: clock[0])
    for _ in range(5):  # 0.5 % of the grid, a minute apart: one line each
        clock[0] += 60.0
        bar.update(1)
    assert len(out.getvalue().splitlines()) == 1 + 5
    out.truncate(0), out.seek(0)
    for _ in range(995):  # no time passes: a line per 10 %, and the last one
        bar.update(1)
    bar.close()
    lines = out.getvalue().splitlines()
    assert 9 <= len(lines) <= 11 and lines[-1].startswith("runs 1000/1000")


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_on_a_terminal_stays_a_live_bar(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)  # the fallback bar, without tqdm
    out = _Tty()
    bar = runner._progress_bar(3, 0, True, out)
    for _ in range(3):
        bar.update(1)
    bar.close()
    assert out.getvalue().count("\r") == 3
    assert isinstance(runner._progress_bar(3, 0, True, io.StringIO()), runner._LogProgress)
    assert runner._progress_bar(3, 0, False, out) is None


# -- 2. everything is checked before the first run ---------------------------------------------
GOOD = ["--problems", "classic:sphere:2", "--runs", "2", "--iters", "3", "--pop", "6", "--no-progress",
        "--executor", "serial"]


@pytest.mark.parametrize("extra, message", [
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"c1": true}}'], "'c1' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"egg_draw": 1}}'], "'egg_draw' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"egg_draw": "sideways"}}'], "'egg_draw' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"c1": -1}}'], "'c1' of MISO must be in [0"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"q_threshold": 1e400}}'], "'q_threshold' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"c2": 1' + "0" * 400 + '}}'], "'c2' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"c3": null}}'], "'c3' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"no_such": 1}}'], "unknown parameter 'no_such' of MISO"),
    (["--algorithms", "SO,MISO", "--params", '{"MISO": {"use_levy": 0.5}}'], "'use_levy' of MISO must be an integer"),
    (["--algorithms", "SO,GWO", "--params", '{"GWO": {"penalty": -1}}'], "penalty must be a real number in [0, inf), got -1"),
    (["--algorithms", "SO", "--params", '{"SO": 3}'], "--params must be a JSON object"),
    (["--algorithms", "SO", "--problems", "classic:sphere:2", "engineering:no_such_beam"],
     "unknown engineering problem 'no_such_beam'"),
    (["--algorithms", "SO", "--problems", "classic:sphere:2", "classic:no_such_fn:2"],
     "unknown classic function 'no_such_fn'"),
    (["--algorithms", "SO", "--problems", "classic:sphere:1000000000"], "dimension must be in [1, 100000]"),
    (["--algorithms", "SO", "--run-index", "5"], "run index 5 is outside the grid's 2 runs"),
    (["--algorithms", "SO", "--pop", str(10**30)], "pop_size must be an integer in [1, 1000000]"),
    (["--algorithms", "SO", "--iters", str(10**30)], "max_iter must be an integer in [0, "),
    (["--algorithms", "SO", "--max-evals", "-5"], "max_evals must be an integer in [0, "),
    (["--algorithms", "SO", "--workers", "0"], "--workers must be >= 1"),
    (["--algorithms", "SO", "--seed", "-1"], "base seed must be an integer in [0, 9223372036854775807]"),
    (["--algorithms", "GWO,SO", "--max-evals", "3", "--iters", "0"], "max_evals 3"),
])
def test_cli_run_refuses_bad_input_before_any_run(extra, message, tmp_path, capsys):
    db = tmp_path / "runs.sqlite"
    argv = ["run", *GOOD, *extra, "--db", str(db)]
    # (a later --problems replaces the good one: argparse keeps the last)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not db.exists() or _count(db) == 0


def test_cli_run_probe_catches_what_only_the_library_knows(tmp_path, capsys, monkeypatch):
    """Anything the library refuses for a configuration is found by the one-iteration probe."""
    real = miso_cpp.minimize

    def picky(*a, **kw):
        if kw.get("method") == "MISO":
            raise ValueError("MISO needs something this test refuses")
        return real(*a, **kw)

    monkeypatch.setattr(miso_cpp, "minimize", picky)
    db = tmp_path / "runs.sqlite"
    assert main(["run", *GOOD, "--algorithms", "SO,MISO", "--db", str(db)]) == 2
    assert "MISO needs something" in capsys.readouterr().err
    assert _count(db) == 0


def test_run_index_inside_the_grid_is_still_one_run_alone(tmp_path, capsys):
    db = tmp_path / "one.sqlite"
    assert main(["run", *GOOD, "--algorithms", "SO", "--runs", "6", "--run-index", "5", "--db", str(db)]) == 0
    with ResultStore(db) as s:
        assert s.runs()["run"].tolist() == [5]


def test_reproduce_checks_its_output_places_before_running(tmp_path, capsys):
    out = tmp_path / "q"
    out.mkdir()
    (out / "tables").write_text("a file where the tables directory goes")
    argv = ["reproduce", "--quick", "--runs", "1", "--iters", "2", "--no-progress", "--out", str(out), "--no-figures"]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert str(out / "tables") in err and "Traceback" not in err
    assert not (out / "runs.sqlite").exists()
    assert main(["reproduce", "--quick", "--out", str(tmp_path / "f" / "x"), "--format", "gif"]) == 2
    assert "unknown figure format 'gif'" in capsys.readouterr().err
    assert not (tmp_path / "f").exists()


@pytest.fixture()
def small_db(tmp_path):
    db = tmp_path / "small.sqlite"
    run_grid(make_grid(["SO", "MISO"], "classic:sphere:3", runs=2, max_iter=5, pop_size=6), db, executor="serial",
             progress=False)
    return db


def test_report_plot_export_check_outputs_first(small_db, tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    assert main(["report", "--db", str(small_db), "--out", str(blocker / "tables")]) == 2
    err = capsys.readouterr().err
    assert str(blocker / "tables") in err and "Traceback" not in err
    assert main(["report", "--db", str(small_db), "--format", "md,docx"]) == 2
    assert "unknown table format 'docx'" in capsys.readouterr().err
    assert main(["report", "--db", str(small_db), "--paper", str(tmp_path)]) == 2
    assert "cec_tables.csv" in capsys.readouterr().err
    csv = tmp_path / "runs.csv"
    assert main(["export", "--db", str(small_db), "--csv", str(csv), "--parquet", str(blocker / "r.parquet")]) == 2
    err = capsys.readouterr().err
    assert "r.parquet" in err and "Traceback" not in err and not csv.exists()
    assert main(["report", "--db", str(small_db), "--algorithms", "MISO,NOPE"]) == 2
    assert "no stored runs of 'NOPE'; present: MISO, SO" in capsys.readouterr().err
    figs = tmp_path / "figs"
    assert main(["plot", "--db", str(small_db), "--out", str(figs), "--kind", "box", "--algorithms", "NOPE"]) == 2
    assert "no stored runs of 'NOPE'" in capsys.readouterr().err
    assert main(["plot", "--db", str(small_db), "--out", str(figs), "--kind", "box,nonsense"]) == 2
    assert "unknown figure kind 'nonsense'" in capsys.readouterr().err
    assert not figs.exists()


# -- 3. store errors name the file ---------------------------------------------------------------
def test_a_file_that_is_not_a_store_is_named(tmp_path, capsys):
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(bytes(range(256)) * 20)
    for argv in (["run", *GOOD, "--algorithms", "SO", "--db", str(junk)], ["report", "--db", str(junk)],
                 ["export", "--db", str(junk), "--csv", str(tmp_path / "x.csv")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert str(junk) in err and "not a readable results store" in err and "Traceback" not in err
    foreign = tmp_path / "foreign.sqlite"
    con = sqlite3.connect(foreign)
    con.execute("CREATE TABLE people (name TEXT)")
    con.commit()
    con.close()
    assert main(["run", *GOOD, "--algorithms", "SO", "--db", str(foreign)]) == 2
    assert "not a results store (its tables are people)" in capsys.readouterr().err
    con = sqlite3.connect(foreign)
    assert [r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")] == ["people"]
    con.close()


def test_a_corrupted_store_is_named(small_db, tmp_path, capsys):
    bad = tmp_path / "cut.sqlite"
    data = small_db.read_bytes()
    bad.write_bytes(data[: len(data) // 2])
    assert main(["report", "--db", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "Traceback" not in err


def test_a_store_that_cannot_be_created_is_named(tmp_path, capsys):
    blocker = tmp_path / "plain_file"
    blocker.write_text("x")
    db = blocker / "sub" / "runs.sqlite"
    assert main(["run", *GOOD, "--algorithms", "SO", "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert str(db) in err and "cannot create the directory" in err and "Traceback" not in err
    with pytest.raises(ValueError, match="plain_file"):
        ResultStore(db)


def test_read_only_store_reads_and_refuses_writes(small_db):
    with ResultStore(small_db, readonly=True) as s:
        assert s.count() == 4 and len(s.runs()) == 4
        with pytest.raises(ValueError, match="read-only"):
            s.add({})
    con = sqlite3.connect(f"file:{small_db}?mode=ro", uri=True)
    with pytest.raises(sqlite3.OperationalError):
        con.execute("INSERT INTO meta VALUES ('x', 'y')")
    con.close()
    with pytest.raises(ValueError, match="no results store"):
        ResultStore(small_db.with_name("absent.sqlite"), readonly=True)


def test_report_and_export_open_the_store_read_only(small_db, tmp_path, monkeypatch, capsys):
    modes = []
    real = ResultStore.__init__

    def spy(self, path, *, readonly=False):
        modes.append(readonly)
        real(self, path, readonly=readonly)

    monkeypatch.setattr(ResultStore, "__init__", spy)
    assert main(["report", "--db", str(small_db)]) == 0
    assert main(["export", "--db", str(small_db), "--csv", str(tmp_path / "x.csv")]) == 0
    assert modes == [True, True]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root ignores file permissions")
def test_read_only_file_and_directory(small_db, tmp_path, capsys):
    ro_dir = tmp_path / "ro"
    ro_dir.mkdir()
    db = ro_dir / "runs.sqlite"
    shutil.copy(small_db, db)
    db.chmod(0o444)
    ro_dir.chmod(0o555)
    try:
        assert main(["report", "--db", str(db)]) == 0
        assert main(["export", "--db", str(db), "--csv", str(tmp_path / "x.csv")]) == 0
        capsys.readouterr()
        assert main(["run", *GOOD, "--algorithms", "SO", "--db", str(db)]) == 2
        err = capsys.readouterr().err
        assert str(db) in err and "Traceback" not in err
    finally:
        ro_dir.chmod(0o755)
        db.chmod(0o644)


def _unshare_ok() -> bool:
    if not LINUX or shutil.which("unshare") is None or shutil.which("mount") is None:
        return False
    r = subprocess.run(["unshare", "-m", "true"], capture_output=True)
    return r.returncode == 0


@pytest.mark.skipif(not _unshare_ok(), reason="needs a private mount namespace (unshare -m) for a read-only mount")
def test_store_on_a_read_only_file_system(small_db, tmp_path):
    """report and export work on a store on read-only media; run says the file is read-only."""
    src, mnt = tmp_path / "src", tmp_path / "mnt"
    src.mkdir()
    mnt.mkdir()
    shutil.copy(small_db, src / "runs.sqlite")
    py = sys.executable
    db = mnt / "runs.sqlite"
    script = (
        f"mount --bind {src} {mnt} && mount -o remount,bind,ro {mnt} && "
        f"{py} -m miso_cpp report --db {db} > {tmp_path}/report.txt 2>&1; echo $? > {tmp_path}/report.rc; "
        f"{py} -m miso_cpp export --db {db} --csv {tmp_path}/out.csv > /dev/null 2>&1; echo $? > {tmp_path}/export.rc; "
        f"{py} -m miso_cpp run --algorithms SO --problems classic:sphere:2 --runs 3 --iters 3 --pop 6 "
        f"--no-progress --db {db} > {tmp_path}/run.txt 2>&1; echo $? > {tmp_path}/run.rc"
    )
    r = subprocess.run(["unshare", "-m", "sh", "-c", script], env=_env(), capture_output=True, text=True, timeout=120)
    if not (tmp_path / "report.rc").exists():
        pytest.skip(f"read-only bind mount not possible here: {r.stderr.strip()}")
    assert (tmp_path / "report.rc").read_text().strip() == "0", (tmp_path / "report.txt").read_text()
    assert "Results on classic D=3" in (tmp_path / "report.txt").read_text()
    assert (tmp_path / "export.rc").read_text().strip() == "0"
    assert (tmp_path / "out.csv").read_text().count("\n") == 5
    assert (tmp_path / "run.rc").read_text().strip() == "2"
    text = (tmp_path / "run.txt").read_text()
    assert str(db) in text and "Traceback" not in text


# -- 5. processes: kill -9 and Ctrl-C --------------------------------------------------------------
def _proc_state(pid: int) -> tuple[str, int] | None:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat.rsplit(")", 1)[1].split()
    return fields[0], int(fields[1])


def _children(pid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            st = _proc_state(int(d))
            if st is not None and st[1] == pid and st[0] != "Z":
                out.append(int(d))
    return out


def _gone(pid: int) -> bool:
    st = _proc_state(pid)
    return st is None or st[0] in ("Z", "X")


LONG_GRID = ["--algorithms", "SO,GWO", "--problems", "classic:rastrigin,ackley:10", "--runs", "400", "--iters", "600",
             "--pop", "20", "--seed", "3", "--no-progress"]


def _start_grid(db: Path, executor: str, workers: int = 2):
    cmd = [sys.executable, "-m", "miso_cpp", "run", *LONG_GRID, "--db", str(db), "--executor", executor,
           "--workers", str(workers)]
    # A test run started in the background inherits SIGINT ignored; the CLI must see Ctrl-C.
    return subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for_runs(proc, db: Path, n: int, workers: int | None = None) -> tuple[int, list[int]]:
    deadline = time.time() + 90
    stored, kids = 0, []
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
        if workers:
            kids = _children(proc.pid)
        if db.exists():
            try:
                stored = _count(db)
            except sqlite3.OperationalError:
                continue
        if stored >= n and (not workers or len(kids) >= workers):
            break
    assert proc.poll() is None, f"the grid ended before the test could interrupt it: {proc.communicate()}"
    return stored, kids


@pytest.mark.skipif(not LINUX, reason="reads /proc")
def test_kill_9_of_the_cli_takes_its_worker_processes_with_it(tmp_path):
    db = tmp_path / "k.sqlite"
    proc = _start_grid(db, "process")
    _, workers = _wait_for_runs(proc, db, 4, workers=2)
    assert len(workers) >= 2
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    deadline = time.time() + 10
    while time.time() < deadline and not all(_gone(w) for w in workers):
        time.sleep(0.1)
    alive = [w for w in workers if not _gone(w)]
    for w in alive:  # do not leave them behind even when the test fails
        os.kill(w, signal.SIGKILL)
    assert not alive, f"worker processes {alive} outlived their killed parent"


@pytest.mark.skipif(not LINUX, reason="reads /proc")
@pytest.mark.parametrize("executor", ["process", "thread"])
def test_ctrl_c_stops_the_grid_and_keeps_finished_runs(tmp_path, executor):
    db = tmp_path / "c.sqlite"
    proc = _start_grid(db, executor)
    before, workers = _wait_for_runs(proc, db, 6, workers=2 if executor == "process" else None)
    os.kill(proc.pid, signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError("the grid did not stop within 30 s of Ctrl-C")
    assert proc.returncode == 130, err
    assert "interrupted" in err and str(db) in err and "Traceback" not in err
    deadline = time.time() + 10
    while time.time() < deadline and not all(_gone(w) for w in workers):
        time.sleep(0.1)
    assert all(_gone(w) for w in workers)
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    done = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    # Only complete runs are stored: every one ran its 600 iterations.
    short = con.execute("SELECT COUNT(*) FROM runs WHERE nit != 600").fetchone()[0]
    con.close()
    assert before <= done < 2 * 2 * 400 and short == 0


def test_worker_watchdog_ends_a_worker_whose_parent_died(tmp_path):
    """The portable fallback (where prctl is missing): a worker polls its parent and exits when it
    is re-parented. A real child of a process that is then killed checks it."""
    code = (
        "import os, sys, time\n"
        "from miso_cpp import workers\n"
        "pid = os.fork()\n"
        "if pid == 0:\n"
        "    start = os.getppid()\n"
        f"    open({str(tmp_path / 'child.pid')!r}, 'w').write(str(os.getpid()))\n"
        "    workers.watch_parent(start, start, interval=0.05)\n"
        "    os._exit(0)\n"
        "time.sleep(60)\n"
    )
    assert not worker_setup.parent_gone(os.getppid(), os.getppid())
    assert worker_setup.parent_gone(os.getppid() + 1, os.getppid())
    if not LINUX:
        return
    proc = subprocess.Popen([sys.executable, "-c", code], env=_env())
    pid_file = tmp_path / "child.pid"
    deadline = time.time() + 30
    while time.time() < deadline and not pid_file.exists():
        time.sleep(0.05)
    time.sleep(0.1)
    child = int(pid_file.read_text())
    assert not _gone(child)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    deadline = time.time() + 10
    while time.time() < deadline and not _gone(child):
        time.sleep(0.05)
    if not _gone(child):
        os.kill(child, signal.SIGKILL)
        raise AssertionError("the watchdog did not end the orphaned child")


@pytest.mark.skipif(not LINUX, reason="reads /proc")
def test_second_ctrl_c_abandons_thread_runs_in_progress(tmp_path):
    """Threads cannot be stopped: the first Ctrl-C lets the runs in progress finish (and stores
    them), a second one leaves at once without storing anything unfinished."""
    db = tmp_path / "t.sqlite"
    cmd = [sys.executable, "-m", "miso_cpp", "run", "--algorithms", "SO", "--problems", "classic:rastrigin:200",
           "--runs", "4", "--iters", "200000", "--pop", "50", "--no-progress", "--db", str(db), "--executor",
           "thread", "--workers", "2"]
    proc = subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 60
    while time.time() < deadline and not db.exists():
        time.sleep(0.05)
    time.sleep(3.0)  # the runs (minutes each) are under way
    os.kill(proc.pid, signal.SIGINT)
    time.sleep(1.0)
    assert proc.poll() is None  # still finishing the runs in progress
    os.kill(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError("a second Ctrl-C did not end the grid")
    assert proc.returncode == 130, err
    assert "finishing the 2 runs in progress" in err and "Traceback" not in err
    assert _count(db) == 0
