"""Worker processes, set up one way for every pool of the package.

``minimize(..., workers=n)`` (:mod:`miso_cpp.parallel`), the grid's process executor
(:mod:`miso_cpp.experiments.runner`) and the figure workers of :mod:`miso_cpp.experiments.reproduce`
all start their processes through this module:

- :func:`worker_count`: how many processes, at most one per usable CPU and per job (each job is
  CPU-bound, so more would only add processes).
- :func:`init_worker`: the initializer of every worker. A worker ignores SIGINT (Ctrl-C reaches the
  parent, which stops its workers), asks the kernel on Linux to kill it when its parent dies
  (``prctl(PR_SET_PDEATHSIG)``, which covers ``kill -9`` of the parent), exits at once when its parent
  died before that took effect, and everywhere runs a daemon thread that ends it once its parent is
  gone (the portable fallback where prctl is missing).
- :class:`PidWatchdog`: a tiny separate process that kills the pids it holds when the parent dies, for
  the time between a worker's start and its own initializer.
- :func:`exit_description`, :class:`RemoteTraceback`: what the parent reports of a worker that died or
  raised.
- :func:`stop_process_pool`: ends a ``ProcessPoolExecutor``'s workers at once (after Ctrl-C).

No worker draws a random number of its own: every seed is chosen in the parent, so a result does not
depend on the number of workers.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from typing import Any

__all__ = ["usable_cpus", "worker_count", "init_worker", "parent_gone", "watch_parent", "exit_description",
           "RemoteTraceback", "PidWatchdog", "stop_process_pool"]


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def worker_count(requested: int | None, jobs: int | None = None, local: bool = True) -> int:
    """Processes (or threads) for ``jobs`` CPU-bound jobs: ``requested`` (None or -1: one per usable
    CPU), on this machine (``local``) at most :func:`usable_cpus`, never more than ``jobs``, at least 1.
    A remote cluster (``local=False``) is sized by its own workers instead."""
    n = usable_cpus() if requested is None or requested == -1 else int(requested)
    if local:
        n = min(n, usable_cpus())
    if jobs is not None:
        n = min(n, jobs)
    return max(1, n)


def init_worker(parent_pid: int, direct_child: bool = True) -> None:
    """Initializer of a worker process: it never outlives ``parent_pid`` (see the module docstring).

    ``direct_child``: the worker is forked or spawned by ``parent_pid`` itself (not by a fork server),
    so a different parent at start means that the parent already died."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    start_parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            import ctypes  # only here: a worker on Linux is the one user

            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass  # the watching thread below still ends the worker
    # The parent may have died before the line above ran.
    if parent_gone(start_parent, parent_pid) or (direct_child and start_parent != parent_pid):
        os._exit(1)
    threading.Thread(target=watch_parent, args=(start_parent, parent_pid), name="miso-parent-watchdog",
                     daemon=True).start()


def parent_gone(start_parent: int, parent_pid: int) -> bool:
    """True when this process was re-parented (its parent died) or ``parent_pid`` is gone."""
    return os.getppid() != start_parent or not _alive(parent_pid)


def watch_parent(start_parent: int, parent_pid: int, interval: float = 1.0) -> None:
    """Ends this process once :func:`parent_gone` (checked every ``interval`` seconds)."""
    while not parent_gone(start_parent, parent_pid):
        time.sleep(interval)
    os._exit(1)


def _alive(pid: int) -> bool:
    if os.name != "posix":
        return True  # os.kill(pid, 0) would terminate the process on Windows; getppid() still watches
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def exit_description(code: int | None) -> str:
    """A dead worker's exit code in words (``Process.exitcode``: negative for a signal)."""
    if code is None:
        return "still running after its pipe closed"
    if code < 0:
        try:
            return f"killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"killed by signal {-code}"
    return f"exit code {code}"


class RemoteTraceback(Exception):
    """The formatted traceback of an exception raised in a worker process (set as its __cause__)."""

    def __str__(self) -> str:
        return "\n" + str(self.args[0])


#: The watchdog process: a Python without site packages that reads "+pid" / "-pid" lines and kills
#: the pids it still holds when its stdin closes without a "q" line, which is how it sees the parent
#: die (kill -9 included). It starts in milliseconds, so it covers the workers' start-up, before
#: their own parent-death signal is set.
_WATCHDOG = """
import os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)
pids = set()
for line in sys.stdin:
    if line.startswith("q"):
        sys.exit(0)
    (pids.add if line.startswith("+") else pids.discard)(int(line[1:]))
for pid in pids:
    try:
        os.kill(pid, getattr(signal, "SIGKILL", signal.SIGTERM))
    except OSError:
        pass
"""


class PidWatchdog:
    """The watchdog process of a pool; started at the first :meth:`add`, ended by :meth:`close`."""

    def __init__(self) -> None:
        self._proc: subprocess.Popen[str] | None = None

    def start(self) -> None:
        """Starts it now (before the first worker, so that it watches every worker from its start)."""
        if self._proc is None:
            self._proc = subprocess.Popen([sys.executable, "-I", "-S", "-c", _WATCHDOG], stdin=subprocess.PIPE,
                                          text=True)

    def add(self, pid: int) -> None:
        self._send(f"+{pid}")

    def _send(self, line: str) -> None:
        self.start()
        assert self._proc is not None and self._proc.stdin is not None
        self._proc.stdin.write(line + "\n")
        self._proc.stdin.flush()

    def close(self) -> None:
        """Ends it without killing anything (every worker is reaped)."""
        proc, self._proc = self._proc, None
        if proc is not None and proc.stdin is not None:
            try:
                proc.stdin.write("q\n")
                proc.stdin.close()
            except OSError:
                pass
            proc.wait()


def stop_process_pool(pool: Any) -> None:
    """Ends a ``concurrent.futures.ProcessPoolExecutor``'s workers now (running jobs are abandoned)
    and reaps them."""
    terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
    procs = list(getattr(pool, "_processes", {}).values())
    if terminate is not None:
        terminate()
    else:
        for p in procs:
            try:
                p.terminate()
            except Exception:  # noqa: BLE001 - already gone
                pass
    for p in procs:
        p.join(timeout=5)
        if p.is_alive():
            p.kill()
            p.join(timeout=5)
