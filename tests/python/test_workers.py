"""minimize(..., workers=...): the same bits as workers=1, worker errors with their traceback, no stray process."""

from __future__ import annotations

import concurrent.futures
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import miso_cpp
from worker_objectives import fails_far_out, rosen

BOUNDS = [(-2.0, 2.0)] * 4
HERE = Path(__file__).resolve().parent


def assert_same(a, b):
    np.testing.assert_array_equal(a.x, b.x)
    assert (a.fun, a.nfev, a.nit, a.status, a.polish_nfev) == (b.fun, b.nfev, b.nit, b.status, b.polish_nfev)
    np.testing.assert_array_equal(a.history["best"], b.history["best"])
    np.testing.assert_array_equal(a.history["nfev"], b.history["nfev"])


@pytest.mark.parametrize("method, workers", [("MISO", 4), ("HHO", 2), ("GWO", 2)])
def test_process_pool_gives_the_same_bits(method, workers):
    kw = dict(pop_size=12, max_iter=None, max_evals=300, polish=True, seed=7)
    one = miso_cpp.minimize(rosen, BOUNDS, method, **kw)
    assert_same(one, miso_cpp.minimize(rosen, BOUNDS, method, workers=workers, **kw))


def test_map_like_workers_give_the_same_bits():
    kw = dict(pop_size=10, max_iter=8, seed=3)
    one = miso_cpp.minimize(rosen, BOUNDS, "SO", **kw)
    assert_same(one, miso_cpp.minimize(rosen, BOUNDS, "SO", workers=map, **kw))
    with concurrent.futures.ThreadPoolExecutor(3) as ex:
        assert_same(one, miso_cpp.minimize(lambda x: rosen(x), BOUNDS, "SO", workers=ex.map, **kw))


def test_bad_workers_are_refused_before_any_work():
    with pytest.raises(ValueError, match="picklable"):
        miso_cpp.minimize(lambda x: float(x @ x), BOUNDS, workers=2, max_iter=2)
    for bad in (0, -2, True, "4", 2.5):
        with pytest.raises(ValueError, match="workers"):
            miso_cpp.minimize(rosen, BOUNDS, workers=bad, max_iter=2)
    with pytest.raises(ValueError, match="vectorized"):
        miso_cpp.minimize(rosen, BOUNDS, workers=2, vectorized=True, max_iter=2)
    with pytest.raises(ValueError, match="problem object"):
        miso_cpp.minimize(miso_cpp.classic("sphere", 3), workers=2, max_iter=2)


def test_worker_exception_propagates_with_its_traceback():
    with pytest.raises(ArithmeticError, match="simulation diverged") as info:
        miso_cpp.minimize(fails_far_out, BOUNDS, "MISO", workers=2, pop_size=10, max_iter=20, seed=1)
    chain = "".join(str(e) for e in (info.value, info.value.__cause__) if e is not None)
    assert "fails_far_out" in chain and "worker_objectives.py" in chain  # the worker's own traceback


_CHILD = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {here!r})
    import miso_cpp
    from worker_objectives import slow_logging
    if __name__ == "__main__":
        print("start", flush=True)
        try:
            miso_cpp.minimize(slow_logging, [(-2, 2)] * 3, workers=2, pop_size=8, max_iter=10000, seed=1)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
    """
)


def _worker_pids(log: Path, timeout: float = 60.0) -> set[int]:
    t0 = time.time()
    while time.time() - t0 < timeout:
        if log.exists():
            pids = {int(p) for p in log.read_text().split()}
            if len(pids) >= 2:
                return pids
        time.sleep(0.2)
    raise AssertionError("the workers never started")


def _gone(pids: set[int], timeout: float = 20.0) -> bool:
    t0 = time.time()
    while time.time() - t0 < timeout:
        alive = set()
        for pid in pids:
            try:
                os.kill(pid, 0)
                stat = Path(f"/proc/{pid}/stat").read_text().split()[2] if Path(f"/proc/{pid}/stat").exists() else "X"
                if stat != "Z":
                    alive.add(pid)
            except ProcessLookupError:
                pass
        if not alive:
            return True
        time.sleep(0.2)
    return False


@pytest.mark.parametrize("how", ["sigint", "sigkill"])
def test_interrupt_or_death_of_the_parent_leaves_no_worker(tmp_path, how):
    if how == "sigkill" and not sys.platform.startswith("linux"):
        pytest.skip("parent-death signal is Linux-only")
    script = tmp_path / "child.py"
    script.write_text(_CHILD.format(here=str(HERE)))
    log = tmp_path / "pids.txt"
    env = dict(os.environ, MISO_WORKER_LOG=str(log))
    # A test run started in the background inherits SIGINT ignored; the child must see the interrupt.
    proc = subprocess.Popen([sys.executable, str(script)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        pids = _worker_pids(log)
        proc.send_signal(signal.SIGINT if how == "sigint" else signal.SIGKILL)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    if how == "sigint":
        assert proc.returncode == 3, err
        assert "interrupted" in out
    assert _gone(pids), f"workers {pids} still alive after {how}"
