"""Built-in problems implemented in C++ (each runs entirely in C++ under ``minimize``)."""

from __future__ import annotations

import numpy as np

from . import _core

__all__ = ["classic", "classic_names"]


def classic_names() -> list[str]:
    """Names of the classic test functions :func:`classic` accepts.

    Returns
    -------
    list of str
    """
    return list(_core.classic_names())


def classic(function: str, dim: int, shift: np.ndarray | float | None = None, bound: float = 0.0) -> _core.Problem:
    """A classic test function, evaluated in C++.

    Parameters
    ----------
    function : str
        sphere, rastrigin, rosenbrock, ackley, griewank, schwefel or zakharov (:func:`classic_names`).
    dim : int
        The dimension, >= 1.
    shift : float or array_like, optional
        Moves the optimum (a scalar is used for every coordinate).
    bound : float, optional
        Sets the box [-bound, bound]^dim (0: the function's usual box).

    Returns
    -------
    miso_cpp.Problem
    """
    if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or dim < 1:
        raise ValueError(f"dim must be a positive integer, got {dim!r}")
    s = None if shift is None else np.broadcast_to(np.asarray(shift, dtype=float), (int(dim),)).copy()
    return _core.classic_problem(function, int(dim), s, float(bound))
