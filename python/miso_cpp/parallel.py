"""``minimize(..., workers=...)``: a point-wise objective mapped over a pool, one population at a time.

The run sees an ordinary batch objective: each batch the algorithm evaluates (a whole population
where it evaluates populations, see docs/ask-tell.md) becomes one ``map`` over the workers, whose
results come back in order. The values are those of ``fun`` itself, checked by the same rule as
``workers=1`` (:func:`miso_cpp._core.objective_value`), so the result equals ``workers=1`` bit for
bit and a value that is not a real number is refused the same way.

``workers=n`` (an int > 1) is an upper bound: the pool has at most as many processes as the CPUs
this process may run on (:func:`~miso_cpp.workers.usable_cpus`), and never more than the points of the
largest batch so far (it starts at the first batch and grows when a later batch is larger). More processes than
CPUs or points cannot evaluate more points at once; for an objective that mostly waits (a
simulation in another program, a network call) pass a map of your own, such as
``ThreadPoolExecutor(32).map``. The processes use the ``spawn`` start method (safe with threads
and on every platform; the calling script needs the usual ``if __name__ == "__main__":`` guard,
and a function defined in an interactive ``__main__``, which spawned processes cannot import, is
refused before any process starts). They ignore SIGINT, so Ctrl-C reaches only the parent, which
then terminates the pool; on Linux each worker also asks the kernel (``prctl(PR_SET_PDEATHSIG)``)
to be killed when its parent dies, and one whose parent died while it was starting exits at once,
so even a ``kill -9`` of the parent leaves no process behind. An exception in a worker (raised by
``fun``, or by unpickling it there) reaches the parent with the worker's traceback; a worker that
dies without one is reported with its exit code or signal, whether it died while starting, and the
Python traceback of a crash in native code (faulthandler writes it into a pipe the parent reads).
"""

from __future__ import annotations

import faulthandler
import io
import multiprocessing
import multiprocessing.connection as mp_connection
import os
import pickle
import sys
import traceback
import types
from collections.abc import Callable
from typing import Any

import numpy as np

from . import _core
from .workers import PidWatchdog, RemoteTraceback, exit_description, init_worker, usable_cpus, worker_count

__all__ = ["batch_objective", "BatchObjective", "usable_cpus"]


#: The write end of the worker's crash pipe, kept open for faulthandler.
_crash_pipe: Any = None


def _worker_main(conn: Any, parent: int, payload: bytes, crash_pipe: Any) -> None:
    global _crash_pipe
    init_worker(parent)
    # A fatal signal (a crash in native code) writes the Python traceback into this pipe, for the parent.
    _crash_pipe = crash_pipe
    faulthandler.enable(crash_pipe.fileno())
    try:
        fun = pickle.loads(payload)
    except BaseException as exc:  # noqa: BLE001 (the parent re-raises it at the first point it sends)
        conn.send(("err", -1, RuntimeError(
            f"a worker process could not unpickle the objective: {type(exc).__name__}: {exc} (a worker imports "
            "the objective's module again: define it at module level, not under if __name__ == '__main__':)"),
            traceback.format_exc()))
        return
    conn.send(("ready",))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        i, x = msg
        try:
            conn.send(("ok", i, fun(x)))
        except BaseException as exc:  # noqa: BLE001 (sent back to the parent, which re-raises it)
            tb = traceback.format_exc()
            try:
                conn.send(("err", i, exc, tb))
            except Exception:  # an unpicklable exception: its text still reaches the parent
                conn.send(("err", i, RuntimeError(f"{type(exc).__name__}: {exc}"), tb))


class _ProcessPool:
    """n spawned processes, one pipe each; a point goes to whichever worker is free.

    Deliberately small instead of multiprocessing.Pool: no shared queue locks, so terminating it
    after an interrupt or an error can never block."""

    def __init__(self, payload: bytes):
        self._payload = payload
        self._workers: list[tuple[Any, Any, Any]] = []  # (process, its pipe, the read end of its crash pipe)
        self._ready: set[Any] = set()  # the pipes of the workers that started the objective
        self._watchdog = PidWatchdog()

    def ensure(self, n: int) -> None:
        """At least ``n`` processes (started now if fewer are running)."""
        ctx = multiprocessing.get_context("spawn")
        try:
            while len(self._workers) < n:
                parent_end, child_end = ctx.Pipe()
                crash_read, crash_write = ctx.Pipe(duplex=False)
                proc = ctx.Process(target=_worker_main, args=(child_end, os.getpid(), self._payload, crash_write),
                                   daemon=True)
                self._watchdog.start()
                proc.start()
                self._watchdog.add(proc.pid)
                child_end.close()
                crash_write.close()
                self._workers.append((proc, parent_end, crash_read))
        except BaseException:
            self.close()
            raise

    def map(self, rows: list[np.ndarray]) -> list[Any]:
        results: list[Any] = [None] * len(rows)
        idle = [conn for _, conn, _ in self._workers]
        busy: dict[Any, int] = {}
        nxt = done = 0
        while done < len(rows):
            while idle and nxt < len(rows):
                conn = idle.pop()
                conn.send((nxt, rows[nxt]))
                busy[conn] = nxt
                nxt += 1
            for conn in mp_connection.wait(list(busy)):
                try:
                    msg = conn.recv()
                except (EOFError, OSError):
                    raise self._death(conn, busy[conn]) from None
                if msg[0] == "ready":
                    self._ready.add(conn)
                    continue
                del busy[conn]
                if msg[0] == "err":
                    _, _, exc, tb = msg
                    raise exc from RemoteTraceback(tb)
                results[msg[1]] = msg[2]
                idle.append(conn)
                done += 1
        return results

    def _death(self, conn: Any, point: int) -> RuntimeError:
        """What the parent knows of a worker that died without sending an error."""
        proc, _, crash_read = next(w for w in self._workers if w[1] is conn)
        proc.join(1)
        how = exit_description(proc.exitcode)
        if conn not in self._ready:
            return RuntimeError(
                f"a worker process died while starting ({how}), before it could run the objective: a new Python "
                "process imports the main module and the objective's module again, and that failed (the worker's "
                "traceback is on stderr; a script needs its work under if __name__ == '__main__':)")
        crashed = b""
        try:
            while crash_read.poll(0.1):  # the writer is gone: what it wrote, then end of file
                chunk = os.read(crash_read.fileno(), 65536)
                if not chunk:
                    break
                crashed += chunk
        except OSError:
            pass
        tail = crashed.decode(errors="replace")[-3000:].strip()
        return RuntimeError(
            f"a worker process died ({how}) while evaluating point {point}, without reporting an error (a crash in "
            "native code, os._exit or an out-of-memory kill)" + (f"; its last Python traceback:\n{tail}" if tail else ""))

    def close(self) -> None:
        for proc, conn, _ in self._workers:
            if proc.is_alive():
                proc.terminate()
        for proc, conn, crash_read in self._workers:
            proc.join(5)
            if proc.is_alive():
                proc.kill()
                proc.join()
            conn.close()
            crash_read.close()
        self._workers = []
        self._ready = set()
        self._watchdog.close()  # every worker is reaped: nothing for it to kill


class BatchObjective:
    """``X (N, D) -> (N,)``: ``fun`` on every row, mapped by ``mapper``; ``close()`` ends an owned pool."""

    def __init__(self, fun: Callable[[np.ndarray], Any], mapper: Callable[..., Any] | None, processes: int = 0,
                 payload: bytes = b""):
        self._fun = fun
        self._mapper = mapper
        self._processes = processes
        self._payload = payload
        self._pool: _ProcessPool | None = None
        self.__name__ = getattr(fun, "__name__", "function")

    def __call__(self, X: np.ndarray) -> np.ndarray:
        rows = [np.array(x) for x in X]
        if self._mapper is not None:
            values = list(self._mapper(self._fun, rows))
        else:
            if self._pool is None:  # started at the first batch, so that bad inputs never spawn anything
                self._pool = _ProcessPool(self._payload)
            self._pool.ensure(min(self._processes, len(rows)))
            values = self._pool.map(rows)
        if len(values) != len(rows):
            raise ValueError(f"workers returned {len(values)} values for {len(rows)} points")
        return np.array([_core.objective_value(v) for v in values], dtype=float).reshape(len(rows))

    def close(self) -> None:
        """Terminates an owned pool (after a normal end, an exception or Ctrl-C alike)."""
        pool, self._pool = self._pool, None
        if pool is not None:
            pool.close()


def batch_objective(fun: Any, workers: Any, vectorized: bool, is_problem: bool) -> BatchObjective | None:
    """None for ``workers=1``; otherwise the batch objective that maps ``fun`` over the workers.

    Validates before anything starts: an int must be >= 1 or -1, a non-int must be callable, and a
    process pool needs a picklable ``fun`` that its processes can import. An int is capped at
    :func:`~miso_cpp.workers.usable_cpus` (and, batch by batch, at the points to evaluate; see the module
    docstring)."""
    if isinstance(workers, bool):
        raise ValueError(f"workers must be an int or a map-like callable, got {workers!r}")
    if isinstance(workers, (int, np.integer)):
        n = int(workers)
        if n < 1 and n != -1:
            raise ValueError(f"workers must be >= 1, -1 (one per CPU) or a map-like callable, got {workers}")
        n = worker_count(n)
        if n == 1 and int(workers) in (1, -1):
            return None
        mapper = None
    elif callable(workers):
        n, mapper = 0, workers
    else:
        raise ValueError(f"workers must be an int or a map-like callable such as Pool.map, got {workers!r}")
    if is_problem:
        raise ValueError("workers applies to a callable objective evaluated point by point; a problem object "
                         "evaluates its own batches (or counts its evaluations itself) in this process")
    if vectorized:
        raise ValueError("workers and vectorized=True exclude each other: a vectorized objective gets the whole "
                         "population in one call already")
    if not callable(fun):
        raise ValueError(f"fun must be callable, got {fun!r}")
    payload = b""
    if mapper is None:
        try:
            payload, in_main = _pickled(fun)
        except Exception as exc:
            raise ValueError(
                f"workers={workers} runs the objective in other processes, so it must be picklable (a function "
                f"defined at module level, not a lambda or a local function): {type(exc).__name__}: {exc}"
            ) from None
        if in_main and not _main_is_importable():
            raise ValueError(
                f"workers={workers} runs the objective in spawned processes, which find {', '.join(in_main)} by "
                "importing the main module again; this main module is interactive (a REPL, a notebook or "
                "python -c) and cannot be imported, so every worker would fail. Define it in a module file and "
                "import it, or pass a map of your own, e.g. workers=concurrent.futures.ThreadPoolExecutor(4).map"
            )
    return BatchObjective(fun, mapper, n, payload)


def _pickled(fun: Any) -> tuple[bytes, list[str]]:
    """``fun`` pickled, and the names of the functions and classes of ``__main__`` it refers to."""
    in_main: list[str] = []

    class _Pickler(pickle.Pickler):
        def reducer_override(self, obj: Any) -> Any:
            if isinstance(obj, (type, types.FunctionType)) and getattr(obj, "__module__", None) == "__main__":
                in_main.append(repr(getattr(obj, "__qualname__", obj)))
            return NotImplemented

    buf = io.BytesIO()
    _Pickler(buf, protocol=pickle.HIGHEST_PROTOCOL).dump(fun)
    return buf.getvalue(), in_main


def _main_is_importable() -> bool:
    """Whether a spawned process can import this ``__main__`` again (as multiprocessing's spawn does:
    by its module name under ``python -m``, else by its file)."""
    main = sys.modules.get("__main__")
    if getattr(getattr(main, "__spec__", None), "name", None) is not None:
        return True
    path = getattr(main, "__file__", None)
    return path is not None and os.path.isfile(path)
