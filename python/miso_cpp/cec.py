"""CEC2017 and CEC2022 benchmark suites, evaluated in C++ (exact to the organisers' code).

    >>> import miso_cpp
    >>> p = miso_cpp.cec2017(5, 30)
    >>> p(p.shift) == p.optimum
    True

The data files ship inside the package (``miso_cpp/data/cec``). ``data_dir`` overrides them;
so does the ``MISO_CEC_DATA`` environment variable when no ``data_dir`` is given.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from . import _core

__all__ = ["cec2017", "cec2022", "cec_available", "cec_data_dir"]


def cec_data_dir() -> str:
    """The directory the data are read from when neither ``data_dir`` nor ``MISO_CEC_DATA`` is given.

    Returns
    -------
    str
        The package's own data directory, else a source checkout's ``cpp/data``, else ``""``.
    """
    packaged = Path(str(resources.files("miso_cpp"))) / "data"
    if (packaged / "cec" / "cec2017.bin").is_file():
        return str(packaged)
    # Source checkout (plain CMake build): python/miso_cpp -> cpp/data
    source = Path(__file__).resolve().parents[2] / "cpp" / "data"
    if (source / "cec" / "cec2017.bin").is_file():
        return str(source)
    return ""


def _resolve(data_dir) -> str:
    if data_dir is not None:
        return os.fspath(data_dir)
    if os.environ.get("MISO_CEC_DATA"):
        return ""  # the C++ side reads the variable
    return cec_data_dir()


def _check_int(name: str, value) -> int:
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    return int(value.__index__())


def cec2017(func: int, dim: int, data_dir=None):
    """CEC2017 function ``func`` (1..30, F2 included) at dimension ``dim``, evaluated in C++.

    Parameters
    ----------
    func : int
        The function number, 1..30.
    dim : int
        The dimension. Defined: F1-F10 and F21-F28 at D = 2, 10, 20, 30, 50, 100; F11-F19, F29, F30 at
        D = 10, 30, 50, 100; F20 at D = 10, 20, 30, 50, 100. Others raise ValueError.
    data_dir : str or path, optional
        Where the organisers' data are read (default: :func:`cec_data_dir`, or ``MISO_CEC_DATA``).

    Returns
    -------
    miso_cpp.Problem
        The problem: ``dim``, ``lower``, ``upper`` ([-100, 100]), ``optimum`` (F* = 100 func),
        ``shift``, ``__call__`` and ``evaluate_batch``.
    """
    return _core.cec2017(_check_int("func", func), _check_int("dim", dim), _resolve(data_dir))


def cec2022(func: int, dim: int, data_dir=None):
    """CEC2022 function ``func`` (1..12) at dimension ``dim``, evaluated in C++.

    Parameters
    ----------
    func : int
        The function number, 1..12.
    dim : int
        The dimension. Defined: F1-F5 and F9-F12 at D = 2, 10, 20; F6-F8 at D = 10, 20. Others raise
        ValueError.
    data_dir : str or path, optional
        Where the organisers' data are read (default: :func:`cec_data_dir`, or ``MISO_CEC_DATA``).

    Returns
    -------
    miso_cpp.Problem
        The problem, with the interface of :func:`cec2017`'s (``optimum`` is the suite's F*, 300 for
        F1 up to 2700 for F12).
    """
    return _core.cec2022(_check_int("func", func), _check_int("dim", dim), _resolve(data_dir))


def cec_available(suite: str | int) -> list[tuple[int, int]]:
    """The ``(func, dim)`` pairs with official data.

    Parameters
    ----------
    suite : {2017, 2022, "cec2017", "cec2022"}
        The suite.

    Returns
    -------
    list of tuple of int
    """
    key = str(suite).lower().removeprefix("cec")
    if key == "2017":
        return [tuple(p) for p in _core.cec2017_available()]
    if key == "2022":
        return [tuple(p) for p in _core.cec2022_available()]
    raise ValueError(f"suite must be 2017 or 2022, got {suite!r}")
