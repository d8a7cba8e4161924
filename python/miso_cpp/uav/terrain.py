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
    computed once here.  Each element goes through the same IEEE operations in the same order as
    in `terrain_height`, so ``FixedXTerrain(sc, X)(Y)`` has the same bits as
    ``terrain_height(sc, X[None, :], Y)`` (numpy's float64 sin, cos and exp give an element the
    same result at any array size and layout; tests/python/test_uav_model_bits.py pins this).
    """

    #: Largest number of elements in one block of peaks (the peaks are evaluated a block at a time).
    BLOCK_ELEMENTS = 1 << 17

    def __init__(self, scenario: Any, X: np.ndarray) -> None:
        x = np.array(X, dtype=float).ravel()
        self._yx = scenario.terrain_args == "yx"
        a, b, c, d, e, f, g = (float(t) for t in scenario.surface_coefficients)
        self._b, self._c, self._d, self._f = b, c, d, f
        self._peak_base = float(scenario.peak_base)
        peaks = np.array(scenario.peaks, dtype=float).reshape(-1, 5)
        self._n_peaks = peaks.shape[0]
        # Per peak (as columns for broadcasting over (peak, row, sample)): the centre and slope of
        # the varying coordinate, its height, and the fixed coordinate's part of the exponent.
        if self._yx:  # u = Y varies, v = X fixed
            v = x
            self._sin_v_a = np.sin(v + a)
            cos_v = np.cos(v)
            self._e_cos_v, self._g_cos_v = e * cos_v, g * cos_v
            self._fixed_sq = v * v
            self._centre = peaks[:, 0, None, None].copy()
            # -(q) / (su * su) is q / -(su * su) exactly: IEEE rounding is symmetric in the sign
            self._slope_sq = np.array([-(su * su) for su in peaks[:, 3]])[:, None, None]
            # ((v - v0) ** 2) / (sv * sv), subtracted from the u part
            self._fixed_exp = np.stack([((v - v0) ** 2) / (sv * sv) for v0, sv in peaks[:, [1, 4]]]
                                       ).reshape(-1, 1, x.size) if self._n_peaks else None
        else:  # u = X fixed, v = Y varies
            u = x
            self._a, self._e, self._g = a, e, g
            self._b_sin_u = b * np.sin(u)
            self._fixed_sq = u * u
            self._centre = peaks[:, 1, None, None].copy()
            self._slope_sq = np.array([sv * sv for sv in peaks[:, 4]])[:, None, None]
            # -((u - u0) ** 2) / (su * su), from which the v part is subtracted
            self._fixed_exp = np.stack([-((u - u0) ** 2) / (su * su) for u0, su in peaks[:, [0, 3]]]
                                       ).reshape(-1, 1, x.size) if self._n_peaks else None
        self._height = peaks[:, 2, None, None].copy()

    def __call__(self, Y: np.ndarray, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Ground height (n, size) at (X, Y) for Y of shape (n, size); written into ``out`` if given."""
        w = Y  # the varying coordinate: u for "yx", v for "xy"
        shape = w.shape
        base = np.empty(shape) if out is None else out
        t = np.empty(shape)
        r2 = np.multiply(w, w)
        np.add(self._fixed_sq, r2, out=r2)  # r2 = v*v + u*u
        # base = sin(v + a) + b*sin(u) + c*cos(d*r2) + e*cos(v) + f*sin(f*r2) + g*cos(v), summed
        # left to right as in terrain_height.
        if self._yx:
            np.sin(w, out=t)
            np.multiply(self._b, t, out=t)
            np.add(self._sin_v_a, t, out=base)
            e_cos_v, g_cos_v = self._e_cos_v, self._g_cos_v
        else:
            cos_v = np.cos(w)
            np.add(w, self._a, out=t)
            np.sin(t, out=base)
            np.add(base, self._b_sin_u, out=base)
            e_cos_v = np.multiply(self._e, cos_v)
            g_cos_v = np.multiply(self._g, cos_v, out=cos_v)
        np.multiply(self._d, r2, out=t)
        np.cos(t, out=t)
        np.multiply(self._c, t, out=t)
        np.add(base, t, out=base)
        np.add(base, e_cos_v, out=base)
        np.multiply(self._f, r2, out=t)
        np.sin(t, out=t)
        np.multiply(self._f, t, out=t)
        np.add(base, t, out=base)
        np.add(base, g_cos_v, out=base)
        hills = np.zeros(shape)
        per_block = max(1, self.BLOCK_ELEMENTS // max(1, w.size))
        for lo in range(0, self._n_peaks, per_block):
            hi = min(lo + per_block, self._n_peaks)
            # one (peaks, n, size) block: exponent, exp, times height, then added peak by peak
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
            for k in range(hi - lo):
                np.add(hills, q[k], out=hills)
        np.add(hills, self._peak_base, out=hills)
        np.maximum(base, hills, out=base)
        return base
