"""Module-level objectives for the workers tests (a process pool needs picklable functions)."""

from __future__ import annotations

import os
import time

import numpy as np


def rosen(x):
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1.0 - x[:-1]) ** 2))


def fails_far_out(x):
    if x[0] > 1.5:
        raise ArithmeticError(f"simulation diverged at x0={x[0]:.3f}")
    return rosen(x)


def slow_logging(x, log=os.environ.get("MISO_WORKER_LOG", "")):
    if log:
        with open(log, "a") as fh:
            fh.write(f"{os.getpid()}\n")
    time.sleep(0.05)
    return rosen(x)


def returns(value, x):
    """``value`` whatever ``x`` is (bind it with functools.partial)."""
    return value


def exits_at_once(x):
    os._exit(3)


def killed_by_a_signal(x):
    os.kill(os.getpid(), 9)


def _rebuilt_in_a_worker():
    raise RuntimeError("this objective cannot be rebuilt in another process")


class CannotBeUnpickled:
    """Pickles in the parent; unpickling it (in a worker) raises."""

    def __call__(self, x):
        return rosen(x)

    def __reduce__(self):
        return (_rebuilt_in_a_worker, ())


def logs_its_pid(x):
    with open(os.environ["MISO_WORKER_LOG"], "a") as fh:
        fh.write(f"{os.getpid()}\n")
    return rosen(x)


def crashes_in_native_code(x):
    import faulthandler

    faulthandler._sigsegv()
