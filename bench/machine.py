"""What the benchmark scripts record about the machine next to their figures."""

from __future__ import annotations


def loadavg() -> str:
    """The line of /proc/loadavg (load averages, runnable/total tasks, last pid), or "n/a"."""
    try:
        with open("/proc/loadavg") as fh:
            return fh.read().strip()
    except OSError:
        return "n/a"
