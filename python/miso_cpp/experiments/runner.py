"""Running a grid: each task is one complete run; finished runs go to the store one by one.

Executors: ``run_grid`` takes any :class:`concurrent.futures.Executor` (a dask
``Client.get_executor()`` included) and runs every task through its ``submit``. The names are
presets of that one path:

- ``thread`` (the default for C++ problems): a ThreadPoolExecutor; every run is C++ with the
  GIL released, so threads scale over cores without pickling.
- ``process``: a ProcessPoolExecutor (the default when the grid holds a problem of a suite that is
  not thread-safe, such as UAV, whose evaluations hold the GIL).
- ``dask``: the executor of a dask.distributed client (``scheduler="tcp://HOST:PORT"``, or a
  LocalCluster when no scheduler is given).
- ``serial``: in this thread, in order.

The result of a task depends only on the task (its seed comes from the base seed, the problem
and the run index), so every executor gives the same numbers.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, ThreadPoolExecutor, wait
from typing import Any

import numpy as np

import miso_cpp

from .grid import Task, make_problem, problem_info, validate_tasks
from .suites import get_suite
from .store import ResultStore
from .. import plugins as plugin_registry
from .._arguments import initial_points as _initial_points
from ..workers import init_worker, stop_process_pool, worker_count

__all__ = ["EXECUTORS", "GridSummary", "run_task", "run_grid"]

EXECUTORS = ("auto", "thread", "process", "dask", "serial")

_DIAGNOSTICS = ("mean_fitness", "diversity", "inertia", "exploration", "exploitation")


def run_task(task: Task, plugins: Sequence[tuple[Any, ...]] = ()) -> dict[str, Any]:
    """Run one task and return its record (what the store keeps).

    Parameters
    ----------
    task : Task
        The run.
    plugins : list, optional
        The parent's plugin registrations (:func:`miso_cpp.plugins.portable`), registered here first
        when this process lacks them (a spawned worker).

    Returns
    -------
    dict
    """
    plugin_registry.ensure(plugins)

    problem, extra = make_problem(task.problem)
    info = problem_info(task.problem)
    seed = task.seed
    wall0, cpu0 = time.perf_counter(), time.thread_time()
    init_nfev = 0
    if isinstance(extra.get("init"), str):
        # The problem's own start, drawn here exactly as minimize() would draw it, so that the
        # evaluations its sampler spent can be recorded.
        extra = dict(extra, init=_initial_points(extra["init"], problem, int(problem.dim), task.pop_size, seed))
        init_nfev = int(getattr(problem, "last_init_evaluations", 0))
    res = miso_cpp.minimize(
        problem,
        method=task.algorithm,
        pop_size=task.pop_size,
        max_iter=task.max_iter or None,
        max_evals=task.max_evals or None,
        seed=seed,
        options=json.loads(task.params),
        constraint_handling=task.constraint_handling,
        record_diagnostics=task.record_diagnostics,
        **extra,
    )
    # The run's CPU: this thread's, plus the threads the method started itself (NLopt's worker).
    wall = time.perf_counter() - wall0
    cpu = time.thread_time() - cpu0 + float(getattr(res, "worker_cpu_time", 0.0))
    optimum = getattr(problem, "optimum", None)
    optimum = None if optimum is None else float(optimum)
    fun = float(res.fun)
    feasible, violation = bool(res.feasible), float(res.violation)
    if hasattr(problem, "terms"):
        # A problem that knows its own feasibility (UAV: terrain and threats are in the cost, not
        # constraints) says whether the returned point is feasible, whatever its cost.
        terms = problem.terms(res.x)
        feasible, violation = bool(terms["feasible"]), float(terms.get("violation", 0.0))
    hist = res.history
    diagnostics = {k: np.asarray(hist[k]) for k in _DIAGNOSTICS if k in hist} if task.record_diagnostics else {}
    return {
        "key": task.key,
        "algorithm": task.algorithm,
        "params": task.params,
        "problem": task.problem,
        "suite": info.suite,
        "func": info.func,
        "dim": int(problem.dim),
        "pop_size": task.pop_size,
        "max_iter": task.max_iter,
        "max_evals": task.max_evals,
        "constraint_handling": task.constraint_handling,
        "run": task.run,
        "base_seed": task.base_seed,
        "seed": seed,
        "fun": fun,
        "optimum": optimum,
        "error": None if optimum is None else fun - optimum,
        "x": np.asarray(res.x, dtype=float).tolist(),
        "nfev": int(res.nfev),
        "init_nfev": init_nfev,  # evaluations of the problem's own start (not in nfev)
        "nit": int(res.nit),
        "status": int(res.status),
        "message": str(res.message),
        "feasible": feasible,
        "violation": violation,
        "wall_time": wall,
        "cpu_time": cpu,
        "version": str(miso_cpp.__version__),
        "curve_nfev": np.asarray(hist["nfev"], dtype=np.int64),
        "curve_best": np.asarray(hist["best"], dtype=float),
        "diagnostics": diagnostics,
    }


class GridSummary(dict):
    """Counts of a grid run: total, skipped (already stored), ran, stored."""


def _progress_bar(total: int, initial: int, enabled: bool, stream: Any = None):
    """A live bar on a terminal (tqdm when installed); on anything else (a log file, a pipe, CI)
    one plain line every ``_LogProgress.interval`` seconds or every ``_LogProgress.step`` of the grid."""
    if not enabled:
        return None
    stream = stream if stream is not None else sys.stderr
    try:
        interactive = bool(stream.isatty())
    except (AttributeError, ValueError):
        interactive = False
    if not interactive:
        return _LogProgress(total, initial, stream)
    try:
        from tqdm import tqdm
    except ImportError:
        return _PlainProgress(total, initial, stream)
    return tqdm(total=total, initial=initial, unit="run", desc="runs", file=stream, dynamic_ncols=True)


def _eta(done: int, elapsed: float, left: int) -> str:
    if done <= 0:
        return "ETA unknown"
    return f"ETA {elapsed / done * left:.0f} s"


class _PlainProgress:
    """A minimal live bar on a terminal when tqdm is absent: runs done/total and an ETA."""

    def __init__(self, total: int, initial: int, stream: Any) -> None:
        self.total, self.n, self.start, self.first, self.stream = total, initial, time.monotonic(), initial, stream

    def update(self, k: int = 1) -> None:
        self.n += k
        elapsed = time.monotonic() - self.start
        print(f"\rruns {self.n}/{self.total}  {_eta(self.n - self.first, elapsed, self.total - self.n)}   ", end="",
              file=self.stream, flush=True)

    def close(self) -> None:
        print(file=self.stream, flush=True)


class _LogProgress:
    """Progress for logs: a full line (no carriage returns) when ``interval`` seconds or ``step``
    of the grid have passed since the last line, and one at the end."""

    interval = 30.0  # seconds
    step = 0.1  # of the grid

    def __init__(self, total: int, initial: int, stream: Any, clock: Callable[[], float] = time.monotonic) -> None:
        self.total, self.n, self.first, self.stream, self.clock = total, initial, initial, stream, clock
        self.start = self.last_time = clock()
        self.last_n = initial
        self._line()

    def _line(self) -> None:
        elapsed = self.clock() - self.start
        pct = 100.0 * self.n / self.total if self.total else 100.0
        print(f"runs {self.n}/{self.total} ({pct:.0f} %), {elapsed:.0f} s, "
              f"{_eta(self.n - self.first, elapsed, self.total - self.n)}", file=self.stream, flush=True)
        self.last_time, self.last_n = self.clock(), self.n

    def update(self, k: int = 1) -> None:
        self.n += k
        if (self.n - self.last_n >= self.step * self.total or self.clock() - self.last_time >= self.interval
                or self.n >= self.total):
            self._line()

    def close(self) -> None:
        if self.n != self.last_n:
            self._line()


def _dask_executor(scheduler: str | None, workers: int):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ValueError("executor 'dask' needs dask.distributed (pip install 'dask[distributed]')") from None
    if scheduler:
        client = Client(scheduler)
        return client, [client]
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1", dashboard_address=None)
    client = Client(cluster)
    return client, [client, cluster]


def run_grid(
    tasks: Sequence[Task],
    store: ResultStore | str,
    *,
    executor: str | Executor = "auto",
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    on_result: Callable[[dict[str, Any]], None] | None = None,
    validate: bool = False,
) -> GridSummary:
    """Run the tasks not yet in ``store`` and store each as soon as it finishes.

    Parameters
    ----------
    tasks : sequence of Task
        The grid (:func:`make_grid`).
    store : ResultStore or str
        The results store, or the path of its SQLite file.
    executor : str or concurrent.futures.Executor
        A name from :data:`EXECUTORS` or any Executor.
    workers : int, optional
        Parallel runs (default: every core).
    scheduler : str, optional
        A dask scheduler address (with ``executor="dask"``).
    progress : bool
        A progress bar on a terminal, a line every 10 % or 30 s in a log.
    on_result : callable, optional
        Called with each run's record once it is stored.
    validate : bool
        Check every task first (:func:`~miso_cpp.experiments.grid.validate_tasks`), so that a bad
        parameter or problem is reported before any run is spent (the command line always does).

    Returns
    -------
    GridSummary
        The counts ``total``, ``skipped``, ``ran`` and ``stored``.

    Notes
    -----
    An exception raised by a run stops the grid (after storing what finished) and propagates.
    On Ctrl-C (KeyboardInterrupt) no further run starts and every finished run is stored: a
    process pool's workers are stopped at once (their runs in progress are abandoned), a thread
    pool's runs in progress are finished and stored (a second Ctrl-C abandons them); then the
    KeyboardInterrupt propagates.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    if isinstance(executor, str) and executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {EXECUTORS} or a concurrent.futures.Executor, got {executor!r}")
    if scheduler and executor != "dask":
        raise ValueError("a scheduler address needs executor='dask'")
    own_store = not isinstance(store, ResultStore)
    db = ResultStore(store) if own_store else store
    try:
        keys = db.finished_keys()
        seen: set[str] = set()
        todo = []
        for t in tasks:
            if t.key in keys or t.key in seen:
                continue
            seen.add(t.key)
            todo.append(t)
        total = len({t.key for t in tasks})
        summary = GridSummary(total=total, skipped=total - len(todo), ran=0, stored=0)
        if not todo:
            return summary
        if validate:
            validate_tasks(todo)
        n_workers = worker_count(workers, len(todo), local=not (executor == "dask" and scheduler))
        if executor == "auto":
            python_problem = any(not get_suite(problem_info(t.problem).suite).thread_safe for t in todo)
            executor = "process" if python_problem and n_workers > 1 else "thread"
        bar = _progress_bar(total, summary["skipped"], progress)

        handled: set[str] = set()

        def store_one(rec: dict[str, Any]) -> None:
            # (After a Ctrl-C inside on_result the pool hands the same run over once more.)
            if rec["key"] in handled:
                return
            stored = db.add(rec)
            handled.add(rec["key"])
            summary["ran"] += 1
            if stored:
                summary["stored"] += 1
            if on_result is not None:
                on_result(rec)
            if bar is not None:
                bar.update(1)

        try:
            if executor == "thread" and n_workers == 1:
                executor = "serial"
            if executor == "dask":
                client, closers = _dask_executor(scheduler, n_workers)
                try:
                    # A remote cluster may have more threads than this machine has cores: keep them busy.
                    slots = max(n_workers, sum(client.nthreads().values()))
                    _run_pool(client.get_executor(pure=False), slots, todo, store_one)
                finally:
                    for c in closers:
                        c.close()
            else:
                _run_pool(executor, n_workers, todo, store_one)
        finally:
            if bar is not None:
                bar.close()
        return summary
    finally:
        if own_store:
            db.close()


class _InlineExecutor(Executor):
    """The ``serial`` preset: ``submit`` runs the task at once, in this thread."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - handed to the caller through the future
            fut.set_exception(exc)
        return fut


#: Runs of Python plugin methods in a thread pool take this lock for the whole run: they hold the GIL
#: anyway, and libraries such as pycma and nevergrad keep process-wide state (numpy's global
#: generator among it), so interleaving two runs' steps could change their bits; one at a time, each
#: run is what it is in a serial grid.
_PLUGIN_RUN_LOCK = threading.Lock()


def _run_plugin_alone(task: Task, registrations: Sequence[tuple[Any, ...]]) -> dict[str, Any]:
    with _PLUGIN_RUN_LOCK:
        return run_task(task, registrations)


def _run_pool(executor: str | Executor, n_workers: int, todo: Sequence[Task],
              store_one: Callable[[dict[str, Any]], None]) -> None:
    own = isinstance(executor, str)
    if executor == "serial":
        pool: Executor = _InlineExecutor()
    elif executor == "thread":
        pool = ThreadPoolExecutor(max_workers=n_workers)
    elif executor == "process":
        import multiprocessing

        direct = multiprocessing.get_start_method() in ("fork", "spawn")
        pool = ProcessPoolExecutor(max_workers=n_workers, initializer=init_worker, initargs=(os.getpid(), direct))
    else:
        pool = executor  # type: ignore[assignment]
    processes = own and isinstance(pool, ProcessPoolExecutor)
    registrations = plugin_registry.portable() if not isinstance(pool, (_InlineExecutor, ThreadPoolExecutor)) else ()
    pending: set[Any] = set()
    interrupted = False
    try:
        # A bounded window of submitted runs: results are stored as they arrive and a failure
        # stops the grid without first running everything else.
        it = iter(todo)
        window = 1 if isinstance(pool, _InlineExecutor) else 4 * n_workers  # serial: in order
        exhausted = False
        while True:
            while not exhausted and len(pending) < window:
                t = next(it, None)
                if t is None:
                    exhausted = True
                    break
                threaded = isinstance(pool, ThreadPoolExecutor) and plugin_registry.is_plugin(t.algorithm)
                pending.add(pool.submit(_run_plugin_alone if threaded else run_task, t, registrations))
            if not pending:
                break
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                store_one(fut.result())
                pending.discard(fut)  # only once stored: an interrupt before that still keeps it
    except KeyboardInterrupt:
        interrupted = True
        if not processes:
            # (A process pool's futures are left alone: the pool fails them itself when its
            # workers are stopped, and Python 3.11 breaks on failing a cancelled one.)
            for fut in pending:
                fut.cancel()
        # Keep every run that finished; threads cannot be stopped, so their runs in progress
        # are finished and kept too.
        running = {f for f in pending if not f.cancelled()} if not processes else set()
        if running:
            print(f"\ninterrupted: finishing the {len(running)} runs in progress (Ctrl-C again to abandon them)",
                  file=sys.stderr, flush=True)
            wait(running)
        for fut in pending:
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                store_one(fut.result())
        raise
    except BaseException:
        for fut in pending:
            fut.cancel()
        raise
    finally:
        if own:
            if interrupted and processes:
                stop_process_pool(pool)  # type: ignore[arg-type]
                pool.shutdown(wait=True)
            elif interrupted:
                pool.shutdown(wait=False, cancel_futures=True)
            else:
                pool.shutdown(wait=True, cancel_futures=True)
