"""Terrain of the UAV scenarios: the base surface of Eq. (38) and the Gaussian peaks."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

__all__ = ["terrain_height", "FixedXTerrain"]


def terrain_height(scenario: Any, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Ground height at world points (X, Y) (broadcast), the max of the base surface of Eq. (38)
    and the Gaussian peaks, as the reference's map function F(u, v) evaluated at (u, v) = (Y, X)
    (``terrain_args = "yx"``, the reference) or (X, Y) (``"xy"``)."""
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    u, v = (Y, X) if scenario.terrain_args == "yx" else (X, Y)
    a, b, c, d, e, f, g = scenario.surface_coefficients
    r2 = v * v + u * u
    cos_v = np.cos(v)
    # Eq. (38) with the reference's constants (a = ... = g = 1 in the paper, "2cos" = e + g).
    base = np.sin(v + a) + b * np.sin(u) + c * np.cos(d * r2) + e * cos_v + f * np.sin(f * r2) + g * cos_v
    hills = np.zeros(np.broadcast(u, v).shape)
    for u0, v0, h, su, sv in scenario.peaks:
        hills = hills + h * np.exp(-((u - u0) ** 2) / (su * su) - ((v - v0) ** 2) / (sv * sv))
    hills = hills + scenario.peak_base
    return np.maximum(base, hills)


class FixedXTerrain:
    """``terrain_height(scenario, X, Y)`` at fixed world X samples and varying Y, cheaper per call.

    The path model asks for the ground under points whose X never changes (the node X and the
    spline's X samples), so every term of Eq. (38) and of the peaks that depends on X alone is
    computed once here, and the rest in few numpy calls over stacked arrays.  Each element goes
    through the same IEEE operations in the same order as in `terrain_height`, so
    ``FixedXTerrain(sc, X)(Y)`` has the same bits as ``terrain_height(sc, X[None, :], Y)``
    (numpy's float64 sin, cos and exp give an element the same result at any array size and
    layout; tests/python/test_uav_model_bits.py pins this).
    """

    #: Largest number of elements in one block of peaks (the peaks are evaluated a block at a time).
    BLOCK_ELEMENTS = 1 << 17

    def __init__(self, scenario: Any, X: np.ndarray) -> None:
        x = np.array(X, dtype=float).ravel()
        self._yx = scenario.terrain_args == "yx"
        a, b, c, d, e, f, g = (float(t) for t in scenario.surface_coefficients)
        self._a = a
        self._peak_base = float(scenario.peak_base)
        col = lambda values: np.array(values, dtype=float).reshape(-1, 1, 1)  # noqa: E731
        self._d_f = col([d, f])  # the factors of r2 inside cos and sin
        peaks = np.array(scenario.peaks, dtype=float).reshape(-1, 5)
        self._n_peaks = peaks.shape[0]
        # Per peak, as columns broadcast over (peak, row, sample): the centre and the slope of
        # the varying coordinate, the height, and the fixed coordinate's part of the exponent.
        if self._yx:  # u = Y varies, v = X fixed
            v = x
            self._sin_v_a = np.sin(v + a)
            cos_v = np.cos(v)
            self._e_cos_v, self._g_cos_v = e * cos_v, g * cos_v
            self._fixed_sq = v * v
            self._factors = col([b, c, f])  # of sin(u), cos(d*r2), sin(f*r2)
            self._centre = col(peaks[:, 0])
            # -(q) / (su * su) is q / -(su * su) exactly: IEEE rounding is symmetric in the sign
            self._slope_sq = col([-(su * su) for su in peaks[:, 3]])
            # ((v - v0) ** 2) / (sv * sv), subtracted from the u part
            parts = [((v - v0) ** 2) / (sv * sv) for v0, sv in peaks[:, [1, 4]]]
        else:  # u = X fixed, v = Y varies
            u = x
            self._b_sin_u = b * np.sin(u)
            self._fixed_sq = u * u
            self._factors = col([c, e, f, g])  # of cos(d*r2), cos(v), sin(f*r2), cos(v)
            self._centre = col(peaks[:, 1])
            self._slope_sq = col([sv * sv for sv in peaks[:, 4]])
            # -((u - u0) ** 2) / (su * su), from which the v part is subtracted
            parts = [-((u - u0) ** 2) / (su * su) for u0, su in peaks[:, [0, 3]]]
        self._fixed_exp = np.array(parts).reshape(-1, 1, x.size)
        self._height = col(peaks[:, 2])

    def __call__(self, Y: np.ndarray, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Ground height (n, size) at (X, Y) for Y of shape (n, size); written into ``out`` if given."""
        w = Y  # the varying coordinate: u for "yx", v for "xy"
        shape = w.shape
        base = np.empty(shape) if out is None else out
        r2 = np.multiply(w, w)
        np.add(self._fixed_sq, r2, out=r2)  # r2 = v*v + u*u
        # base = sin(v + a) + b*sin(u) + c*cos(d*r2) + e*cos(v) + f*sin(f*r2) + g*cos(v), summed
        # left to right as in terrain_height; each product of a coefficient is one multiply.
        if self._yx:
            t = np.empty((3,) + shape)  # sin(u), cos(d*r2), sin(f*r2)
            np.sin(w, out=t[0])
            np.multiply(self._d_f, r2, out=t[1:])
            np.cos(t[1], out=t[1])
            np.sin(t[2], out=t[2])
            np.multiply(self._factors, t, out=t)
            np.add(self._sin_v_a, t[0], out=base)
            np.add(base, t[1], out=base)
            np.add(base, self._e_cos_v, out=base)
            np.add(base, t[2], out=base)
            np.add(base, self._g_cos_v, out=base)
        else:
            t = np.empty((4,) + shape)  # cos(d*r2), cos(v), sin(f*r2), cos(v)
            np.multiply(self._d_f, r2, out=t[0::2])
            np.cos(t[0], out=t[0])
            np.sin(t[2], out=t[2])
            np.cos(w, out=t[1])
            t[3] = t[1]
            np.multiply(self._factors, t, out=t)
            np.add(w, self._a, out=base)
            np.sin(base, out=base)
            np.add(base, self._b_sin_u, out=base)
            for k in range(4):
                np.add(base, t[k], out=base)
        hills = np.zeros(shape)
        per_block = max(1, self.BLOCK_ELEMENTS // max(1, w.size))
        for lo in range(0, self._n_peaks, per_block):
            hi = min(lo + per_block, self._n_peaks)
            # one (peaks, n, size) block: the exponent, exp, times the height
            q = np.subtract(w[None], self._centre[lo:hi])
            np.multiply(q, q, out=q)  # (w - w0) ** 2
            if self._yx:  # -((u - u0) ** 2) / (su * su) - ((v - v0) ** 2) / (sv * sv)
                np.divide(q, self._slope_sq[lo:hi], out=q)  # by -(su * su)
                np.subtract(q, self._fixed_exp[lo:hi], out=q)
            else:
                np.divide(q, self._slope_sq[lo:hi], out=q)
                np.subtract(self._fixed_exp[lo:hi], q, out=q)
            np.exp(q, out=q)
            np.multiply(self._height[lo:hi], q, out=q)
            # hills = hills + q[0] + q[1] + ..., one peak after the other (an add.reduce over the
            # peaks would not keep this order for every shape, and add.accumulate is slow here)
            for k in range(hi - lo):
                np.add(hills, q[k], out=hills)
        np.add(hills, self._peak_base, out=hills)
        np.maximum(base, hills, out=base)
        return base
