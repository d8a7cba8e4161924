"""Interrupting a test's own run from a timer, as Ctrl-C would."""

from __future__ import annotations

import contextlib
import signal
import threading


@contextlib.contextmanager
def interrupt_after(seconds):
    """SIGINT to this process after ``seconds``, with Python's own handler installed meanwhile: a test run
    started in the background inherits SIGINT ignored, and Python then installs no handler, so the signal
    would be lost and the interrupted run would go on."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(seconds, lambda: signal.raise_signal(signal.SIGINT))
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, old)
