"""Each class of bad input or failure is closed on every entry point, not only on ``minimize``'s own:

1. values that are not real numbers are refused by the one rule of ``minimize`` (``_core.objective_value``
   and ``_core.objective_values``) on ``minimize``, ``Optimizer.tell``, ``workers=n``, ``workers=map`` and
   the adapters of COCO-, ioh- and pygmo-style objects;
2. a process pool has no more processes than the CPUs and the batch can use, and none outlives its parent;
4. errors say what and where (interactive ``__main__``, dead workers, half or mismatched bounds);
5. the CLI and the store check before they run or write (seeds, counts, foreign databases, concurrent
   creation, a ranking of one method).
"""

from __future__ import annotations

import functools
import hashlib
import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import threading
import time
from fractions import Fraction
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import miso_cpp
from miso_cpp import _core, parallel
from miso_cpp.__main__ import main
from miso_cpp.experiments import ResultStore
from miso_cpp.experiments.store import SCHEMA_VERSION
from worker_objectives import (CannotBeUnpickled, crashes_in_native_code, exits_at_once, killed_by_a_signal,
                               logs_its_pid, returns, rosen)

HERE = Path(__file__).resolve().parent
PACKAGE_PARENT = str(Path(miso_cpp.__file__).resolve().parents[1])
BOUNDS = [(-2.0, 2.0)] * 3
LO, HI = np.full(3, -2.0), np.full(3, 2.0)


def _env(**extra):
    env = dict(os.environ, **extra)
    env["PYTHONPATH"] = os.pathsep.join([PACKAGE_PARENT, str(HERE), env.get("PYTHONPATH", "")])
    return env


# ---- 1. values that are not real numbers ---------------------------------------------------------------

class _Obj:
    pass


#: Values no objective may return, with what the message names: the value's type (one point), and
#: the dtype of N of them (a batch).
NOT_REAL3 = [(None, "NoneType", "dtype object"), ("0.3", "str", "dtype <U3"), ("1.5", "str", "dtype <U3"),
             (True, "bool", "dtype bool"), (np.True_, "bool", "dtype bool"), (1j, "complex", "dtype complex128"),
             (np.complex128(2.0), "complex", "dtype complex128"), (_Obj(), "_Obj", "dtype object")]
NOT_REAL = [(v, named) for v, named, _ in NOT_REAL3]
BATCH_NAMED = [(v, named) for v, _, named in NOT_REAL3]
#: Real numbers of other types than float, with the float they stand for.
REAL = [(np.float32(0.5), 0.5), (np.int64(2), 2.0), (3, 3.0), (Fraction(1, 4), 0.25), (np.array([1.5]), 1.5)]


def test_the_one_rule_refuses_what_is_not_a_real_number():
    for value, named in NOT_REAL:
        with pytest.raises(ValueError, match=f"real scalar.*{named}"):
            _core.objective_value(value)
    for value, expected in REAL:
        assert _core.objective_value(value) == expected
    np.testing.assert_array_equal(_core.objective_values([1, 2.5, np.float32(3)], 3), [1.0, 2.5, 3.0])
    np.testing.assert_array_equal(_core.objective_values(np.arange(3, dtype=np.int8), 3), [0.0, 1.0, 2.0])
    for values, named in ((["0.5", "1"], "dtype <U"), ([None, 1.0], "dtype object"), ([True, False], "dtype bool"),
                          ([True, 2.0], "a bool among its values"), (np.array([1.0, 2.0], dtype=object), "dtype object"),
                          (np.ones(2, dtype=complex), "dtype complex128"), ([Fraction(1, 2)] * 2, "dtype object")):
        with pytest.raises(ValueError, match=named):
            _core.objective_values(values, 2)


@pytest.mark.parametrize(("value", "named"), NOT_REAL)
def test_minimize_refuses_them_in_process(value, named):
    with pytest.raises(ValueError, match=f"real scalar.*{named}"):
        miso_cpp.minimize(lambda x: value, BOUNDS, max_iter=2, seed=1)


@pytest.mark.parametrize(("value", "named"), NOT_REAL)
def test_workers_map_refuses_them(value, named):
    with pytest.raises(ValueError, match=f"real scalar.*{named}"):
        miso_cpp.minimize(lambda x: value, BOUNDS, max_iter=2, seed=1, workers=map)


@pytest.mark.parametrize(("value", "named"), [("1.5", "str"), (None, "NoneType"), (True, "bool"), (1j, "complex")])
def test_a_process_pool_refuses_them(value, named):
    with pytest.raises(ValueError, match=f"real scalar.*{named}"):
        miso_cpp.minimize(functools.partial(returns, value), BOUNDS, max_iter=2, pop_size=4, seed=1, workers=2)


@pytest.mark.parametrize(("value", "named"), NOT_REAL)
def test_optimizer_tell_refuses_them(value, named):
    opt = miso_cpp.Optimizer("SO", BOUNDS, pop_size=4, max_iter=3, seed=1)
    X = opt.ask()
    for f in ([value] * len(X), [value] + [0.0] * (len(X) - 1)):
        with pytest.raises(ValueError, match=r"tell\(\): f is"):
            opt.tell(X, f)
    opt.tell(X, np.sum(X**2, axis=1))  # nothing was told by the refusals


def test_optimizer_tell_refuses_non_numbers_as_constraint_values():
    opt = miso_cpp.Optimizer("SO", BOUNDS, pop_size=4, max_iter=3, seed=1, n_constraints=1)
    X = opt.ask()
    for g in ([["0.1"]] * len(X), [[None]] * len(X), [[True]] * len(X), np.ones((len(X), 1), dtype=complex)):
        with pytest.raises(ValueError, match=r"tell\(\): g is"):
            opt.tell(X, np.zeros(len(X)), g)


def _pygmo(value):
    return SimpleNamespace(get_bounds=lambda: (LO, HI), fitness=lambda x: [value], get_nobj=lambda: 1)


class _Ioh:
    def __init__(self, value):
        self.value = value
        self.meta_data = SimpleNamespace(n_variables=3, name="ioh_like", instance=1, optimization_type="MIN")
        self.bounds = SimpleNamespace(lb=LO, ub=HI)

    def __call__(self, X):
        return [self.value] * len(X)


class _Coco:
    lower_bounds, upper_bounds, number_of_variables = LO, HI, 3

    def __init__(self, value):
        self.value = value

    def __call__(self, x):
        return self.value


class _LowerUpper:
    lower, upper = LO, HI

    def __init__(self, value):
        self.value = value

    def __call__(self, x):
        return self.value


class _Batch:
    lower, upper = LO, HI

    def __init__(self, value):
        self.value = value

    def evaluate_batch(self, X):
        return [self.value] * len(X)


ADAPTED = {"pygmo": _pygmo, "ioh": _Ioh, "coco": _Coco, "lower/upper": _LowerUpper, "evaluate_batch": _Batch}


@pytest.mark.parametrize("kind", list(ADAPTED))
@pytest.mark.parametrize(("value", "named", "batch_named"), NOT_REAL3)
def test_adapted_objects_refuse_them(kind, value, named, batch_named):
    # pygmo's fitness returns [f], a batch of one
    expected = batch_named if kind in ("ioh", "evaluate_batch", "pygmo") else f"real scalar.*{named}"
    with pytest.raises(ValueError, match=expected):
        miso_cpp.minimize(ADAPTED[kind](value), method="SO", pop_size=4, max_iter=2, seed=1)


def test_vectorized_objectives_refuse_them():
    for value, named in BATCH_NAMED:
        with pytest.raises(ValueError, match=named):
            miso_cpp.minimize(lambda X: [value] * X.shape[1], BOUNDS, vectorized=True, pop_size=4, max_iter=2)


def _f32(x):
    return np.float32(rosen(x))


#: Each route's objective returning np.float32 (or a float32 array), the numbers of _f32.
REAL_ROUTES = {
    "pygmo": lambda: SimpleNamespace(get_bounds=lambda: (LO, HI), fitness=lambda x: np.array([_f32(x)])),
    "ioh": lambda: type("IohReal", (_Ioh,), {"__call__": lambda self, X: np.array([_f32(x) for x in X])})(0),
    "coco": lambda: type("CocoReal", (_Coco,), {"__call__": lambda self, x: _f32(x)})(0),
    "lower/upper": lambda: type("LUReal", (_LowerUpper,), {"__call__": lambda self, x: _f32(x)})(0),
    "evaluate_batch": lambda: type("BReal", (_Batch,), {"evaluate_batch": lambda self, X: [_f32(x) for x in X]})(0),
}


@pytest.mark.parametrize("kind", list(REAL_ROUTES))
def test_real_numbers_of_any_type_give_the_same_run_on_every_route(kind):
    """np.float32 values (scalars, arrays, lists of them) are numbers everywhere, and a run through
    any route is the run of the plain function."""
    kw = dict(method="SO", pop_size=6, max_iter=4, seed=3)
    plain = miso_cpp.minimize(lambda x: float(_f32(x)), BOUNDS, **kw)
    res = miso_cpp.minimize(REAL_ROUTES[kind](), **kw)
    assert res.fun == plain.fun and np.array_equal(res.x, plain.x) and res.nfev == plain.nfev
    assert miso_cpp.minimize(_f32, BOUNDS, workers=map, **kw).fun == plain.fun


def test_optimizer_accepts_real_arrays_of_any_real_dtype():
    runs = []
    # multiples of 1/8 below 2**20 are the same number in float32 and float64
    for cast in (lambda f: f, lambda f: list(f), lambda f: f.astype(np.float32), lambda f: f.reshape(-1, 1),
                 lambda f: [np.float32(v) for v in f]):
        opt = miso_cpp.Optimizer("SO", BOUNDS, pop_size=4, max_iter=3, seed=1)
        while not opt.done:
            X = opt.ask()
            opt.tell(X, cast(np.floor(np.sum(X**2, axis=1) * 8) / 8))
        runs.append(opt.result.fun)
    assert len(set(runs)) == 1 and np.isfinite(runs[0])


# ---- 2. processes bounded by the CPUs and the batch, none outliving its parent ----------------------

def test_a_huge_worker_count_starts_no_more_processes_than_a_batch_and_the_cpus_can_use(tmp_path, monkeypatch):
    log = tmp_path / "pids.txt"
    monkeypatch.setenv("MISO_WORKER_LOG", str(log))
    kw = dict(method="SO", pop_size=3, max_iter=2, seed=2)
    one = miso_cpp.minimize(rosen, BOUNDS, **kw)
    many = miso_cpp.minimize(logs_its_pid, BOUNDS, workers=2**40, **kw)
    assert many.fun == one.fun and np.array_equal(many.x, one.x)
    pids = set(log.read_text().split())
    assert 1 <= len(pids) <= min(3, parallel.usable_cpus())
    assert not [p for p in pids if Path(f"/proc/{p}").exists() and "Z" not in Path(f"/proc/{p}/stat").read_text()]


_SPAWNING_PARENT = textwrap.dedent(
    """
    import miso_cpp
    from worker_objectives import slow_logging
    if __name__ == "__main__":
        miso_cpp.minimize(slow_logging, [(-2, 2)] * 3, workers=2, pop_size=8, max_iter=10**6, seed=1)
    """
)


def _children(pid: int) -> set[int]:
    try:
        return {int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()}
    except FileNotFoundError:
        return set()


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("when", ["while the workers start", "while they evaluate"])
def test_kill_9_of_the_parent_leaves_no_worker(tmp_path, when):
    """Killed as soon as its first child exists (still importing), or once the workers evaluate."""
    script = tmp_path / "parent.py"
    script.write_text(_SPAWNING_PARENT)
    log = tmp_path / "pids.txt"
    proc = subprocess.Popen([sys.executable, str(script)], env=_env(MISO_WORKER_LOG=str(log)),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    kids: set[int] = set()
    try:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            kids |= _children(proc.pid)
            if when == "while the workers start" and kids:
                break
            if when == "while they evaluate" and log.exists() and len(set(log.read_text().split())) >= 2:
                kids |= _children(proc.pid)
                break
            time.sleep(0.005)
        assert kids, "the parent started no worker"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and any(_alive(k) for k in kids):
        time.sleep(0.1)
    assert not [k for k in kids if _alive(k)]


# ---- 4. errors that say what and where --------------------------------------------------------------

_INTERACTIVE = textwrap.dedent(
    """
    import miso_cpp
    def f(x):
        return float((x**2).sum())
    try:
        miso_cpp.minimize(f, [(-1, 1)] * 2, workers=2, max_iter=2)
    except ValueError as exc:
        print("REFUSED", exc)
    """
)


@pytest.mark.parametrize("how", ["python -c", "stdin (a REPL)"])
def test_a_function_of_an_interactive_main_is_refused_before_any_worker_starts(how):
    args = [sys.executable, "-c", _INTERACTIVE] if how == "python -c" else [sys.executable, "-"]
    r = subprocess.run(args, input=None if how == "python -c" else _INTERACTIVE, env=_env(), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "REFUSED" in r.stdout and "'f'" in r.stdout and "interactive" in r.stdout
    assert "Traceback" not in r.stderr  # no worker was started, so none failed


def test_a_function_of_a_script_main_still_runs_in_workers(tmp_path):
    script = tmp_path / "script.py"
    script.write_text(textwrap.dedent(
        """
        import miso_cpp
        def f(x):
            return float((x**2).sum())
        if __name__ == "__main__":
            a = miso_cpp.minimize(f, [(-1, 1)] * 2, workers=2, max_iter=3, pop_size=4, seed=1)
            b = miso_cpp.minimize(f, [(-1, 1)] * 2, max_iter=3, pop_size=4, seed=1)
            print("SAME" if a.fun == b.fun else "DIFFERENT")
        """))
    r = subprocess.run([sys.executable, str(script)], env=_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "SAME", r.stderr


def test_a_dead_worker_is_reported_with_how_it_died():
    with pytest.raises(RuntimeError, match="exit code 3"):
        miso_cpp.minimize(exits_at_once, BOUNDS, workers=2, pop_size=4, max_iter=2)
    with pytest.raises(RuntimeError, match="killed by signal SIGKILL"):
        miso_cpp.minimize(killed_by_a_signal, BOUNDS, workers=2, pop_size=4, max_iter=2)


def test_a_worker_crash_in_native_code_brings_its_python_traceback():
    with pytest.raises(RuntimeError, match="killed by signal SIGSEGV") as info:
        miso_cpp.minimize(crashes_in_native_code, BOUNDS, workers=2, pop_size=4, max_iter=2)
    assert "last Python traceback" in str(info.value) and "crashes_in_native_code" in str(info.value)


def test_a_worker_that_dies_while_starting_is_reported_as_such(tmp_path):
    script = tmp_path / "script.py"
    script.write_text(textwrap.dedent(
        """
        import miso_cpp
        from worker_objectives import rosen
        if __name__ == "__mp_main__":
            raise RuntimeError("this module refuses to be imported by a worker")
        if __name__ == "__main__":
            try:
                miso_cpp.minimize(rosen, [(-1, 1)] * 2, workers=2, max_iter=3, pop_size=4, seed=1)
            except RuntimeError as exc:
                print("ERROR", exc)
        """))
    r = subprocess.run([sys.executable, str(script)], env=_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "ERROR a worker process died while starting (exit code 1)" in r.stdout
    assert "refuses to be imported" in r.stderr  # the worker's own traceback, where it said it would be


def test_a_worker_that_cannot_rebuild_the_objective_sends_its_error():
    with pytest.raises(RuntimeError, match="could not unpickle the objective.*cannot be rebuilt") as info:
        miso_cpp.minimize(CannotBeUnpickled(), BOUNDS, workers=2, pop_size=4, max_iter=2)
    assert "_rebuilt_in_a_worker" in str(info.value.__cause__)  # the worker's traceback


def _callable(**attrs):
    return type("Obj", (), dict(attrs, __call__=lambda self, x: 0.0))()


@pytest.mark.parametrize(("obj", "message"), [
    (_callable(lower=LO), "has lower but no upper"),
    (_callable(upper=HI), "has upper but no lower"),
    (_callable(lb=LO), "has lb but no ub"),
    (_callable(lower_bounds=LO, number_of_variables=3), "has lower_bounds but no upper_bounds"),
    (type("B", (), {"lower": LO, "evaluate_batch": lambda self, X: np.zeros(len(X))})(), "has lower but no upper"),
    (_callable(meta_data=SimpleNamespace(n_variables=3), bounds=SimpleNamespace(lb=LO)), "has bounds.lb but no bounds.ub"),
    (_callable(lower=LO, upper=HI[:2]), "lower has 3 entries but upper has 2"),
    (_callable(lb=LO[:1], ub=HI), "lb has 1 entries but ub has 3"),
    (_callable(lower_bounds=LO, upper_bounds=HI[:2], number_of_variables=3), "lower_bounds has 3 entries but upper_bounds has 2"),
    (_callable(meta_data=SimpleNamespace(n_variables=3), bounds=SimpleNamespace(lb=LO, ub=HI[:1])),
     "bounds.lb has 3 entries but bounds.ub has 1"),
    (SimpleNamespace(get_bounds=lambda: (LO, HI[:2]), fitness=lambda x: [0.0]), r"get_bounds\(\)\[0\] has 3 entries"),
    (SimpleNamespace(get_bounds=lambda: LO, fitness=lambda x: [0.0]), r"get_bounds\(\) of .* must return \(lb, ub\)"),
    (_callable(lower=["a", "b"], upper=HI[:2]), "lower must be real numbers"),
    (_callable(lower=[None, 0], upper=[1, 1]), "lower must be real numbers"),
])
def test_half_or_mismatched_bounds_of_a_problem_object_are_named(obj, message):
    with pytest.raises(ValueError, match=message):
        miso_cpp.minimize(obj, max_iter=2)


# ---- 5. the CLI and the store check before they run or write -----------------------------------------

GOOD = ["--problems", "classic:sphere:2", "--runs", "1", "--iters", "2", "--pop", "4", "--no-progress",
        "--executor", "serial", "--algorithms", "SO"]


@pytest.mark.parametrize(("extra", "message"), [
    (["--seed", str(2**63)], "base seed must be an integer in [0, 9223372036854775807]"),
    (["--seed", str(2**64 + 5)], "base seed must be an integer in [0, "),
    (["--seed", "-1"], "base seed must be an integer in [0, "),
    (["--iters", str(10**12 + 1)], "max_iter must be an integer in [0, 1000000000000]"),
    (["--max-evals", str(2**63)], "max_evals must be an integer in [0, 1000000000000]"),
    (["--pop", str(2**63)], "pop_size must be an integer in [1, 1000000]"),
    (["--runs", "0"], "runs must be an integer in [1, "),
    (["--runs", str(2**63)], "runs must be an integer in [1, "),
    (["--run-index", str(2**63)], "run index 9223372036854775808 is outside"),
    (["--workers", "-3"], "--workers must be >= 1"),
])
def test_every_cli_number_is_checked_before_any_run(extra, message, tmp_path, capsys):
    db = tmp_path / "runs.sqlite"
    assert main(["run", *GOOD, *extra, "--db", str(db)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not db.exists() or ResultStore(db, readonly=True).count() == 0


def test_the_largest_seeds_and_counts_are_stored_as_given(tmp_path):
    db = tmp_path / "runs.sqlite"
    assert main(["run", *GOOD, "--seed", str(2**63 - 1), "--workers", str(10**6), "--db", str(db)]) == 0
    with ResultStore(db, readonly=True) as store:
        runs = store.runs()
    assert list(runs["base_seed"]) == [2**63 - 1] and len(runs) == 1


def _foreign(path: Path, *statements: str) -> str:
    con = sqlite3.connect(path)
    for s in statements:
        con.execute(s)
    con.commit()
    con.close()
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("schema", [
    ("CREATE TABLE runs (id INTEGER PRIMARY KEY, name TEXT)", "INSERT INTO runs (name) VALUES ('x')"),
    ("CREATE TABLE runs (id INTEGER)", "CREATE TABLE meta (name TEXT, value TEXT)"),
    ("CREATE TABLE meta (name TEXT, value TEXT)", "CREATE TABLE runs (key TEXT)", "CREATE TABLE curves (a)",
     "CREATE TABLE diagnostics (b)"),
    ("CREATE TABLE people (name TEXT)",),
])
def test_another_programs_database_is_refused_and_left_unchanged(schema, tmp_path, capsys):
    path = tmp_path / "other.sqlite"
    digest = _foreign(path, *schema)
    for argv in (["run", *GOOD, "--db", str(path)], ["report", "--db", str(path)]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert str(path) in err and "not a results store" in err and "Traceback" not in err
    with pytest.raises(ValueError, match="not a results store"):
        ResultStore(path)
    assert hashlib.sha256(path.read_bytes()).hexdigest() == digest
    assert not Path(str(path) + "-wal").exists()


def test_a_new_store_opened_by_many_at_once_is_created_once(tmp_path):
    for trial in range(60):
        path = tmp_path / f"new{trial}.sqlite"
        barrier = threading.Barrier(6)
        errors: list[BaseException] = []

        def open_it():
            barrier.wait()
            try:
                ResultStore(path).close()
            except BaseException as exc:  # noqa: BLE001
                errors.append(exc)

        threads = [threading.Thread(target=open_it) for _ in range(6)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors, errors
        con = sqlite3.connect(path)
        assert con.execute("SELECT value FROM meta WHERE name='schema_version'").fetchall() == [(str(SCHEMA_VERSION),)]
        con.close()


def test_concurrent_cli_runs_on_a_new_store_both_succeed(tmp_path):
    db = tmp_path / "runs.sqlite"
    cmd = [sys.executable, "-m", "miso_cpp", "run", *GOOD, "--runs", "2", "--db", str(db)]
    procs = [subprocess.Popen([*cmd, "--run-index", str(i)], env=_env(), stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for i in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], outs
    assert ResultStore(db, readonly=True).count() == 2


def test_a_ranking_of_one_method_is_refused_before_any_run(tmp_path, capsys):
    out = tmp_path / "sota"
    argv = ["reproduce", "--quick", "--sota", "--no-figures", "--no-progress", "--runs", "1", "--out", str(out),
            "--blocks", "equal/cec2022_d10"]
    for algorithms in ("MISO", "MISO,MISO"):
        assert main([*argv, "--algorithms", algorithms]) == 2
        err = capsys.readouterr().err
        assert "at least 2" in err and "MISO" in err and "Traceback" not in err
    assert not any(out.rglob("*.sqlite"))


def test_a_ranking_with_nothing_to_rank_is_an_error_not_an_empty_table():
    import pandas as pd

    from miso_cpp.experiments.sota import ranking_table

    one = pd.DataFrame({"algorithm": ["MISO"] * 2, "problem": ["cec2022:F1:10", "cec2022:F2:10"],
                        "suite": ["cec2022"] * 2, "func": ["F1", "F2"], "dim": [10, 10], "fun": [1.0, 2.0]})
    with pytest.raises(ValueError, match="at least 2 methods"):
        ranking_table({"equal cec2022 D=10": one})
