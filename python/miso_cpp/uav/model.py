"""The 3-D UAV path-planning cost (paper section 5.1, Eqs. (32)-(38)) as a vectorized problem.

The model is the one that reproduces the paper's Table 17 (see docs/uav.md for where it differs
from the printed equations): the intermediate nodes sit at fixed X, the decision vector holds their
Y and their clearance over the ground, and X, Y and Z are each a not-a-knot cubic spline through the
control points against the parameter t_k = linspace(0, 1, K), sampled at n_samples parameter values.
For fixed parameter knots the spline is linear in the control values, so sampling it is one matrix
product with a precomputed (n_samples x K) basis, and a whole population is evaluated at once.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Optional

import numpy as np
from scipy.interpolate import CubicSpline

from .scenario import Scenario, paper_scenario
from .terrain import FixedXTerrain, terrain_height

__all__ = ["PathProblem", "paper_problem", "terrain_height", "spline_basis", "PAPER_BEST_COST"]

#: Best cost known for the paper's scenario (docs/uav.md; Table 17's best is 228.568619).
PAPER_BEST_COST = 228.5649410733544
PAPER_BEST_X = (115.02062638979459, 140.63507862907295, 9.154687498735829, 19.02644406627936)


def spline_basis(n_knots: int, n_samples: int) -> np.ndarray:
    """(n_samples x n_knots) matrix B with B @ values = the spline through (t_k, values_k) at the
    samples, for t = linspace(0, 1, n_knots) and samples linspace(0, 1, n_samples).

    MATLAB's ``spline`` (the reference) is not-a-knot; with 2 knots it is the line, with 3 the
    parabola, with 4 the interpolating cubic — scipy's not-a-knot CubicSpline agrees in all cases.
    """
    t = np.linspace(0.0, 1.0, n_knots)
    s = np.linspace(0.0, 1.0, n_samples)
    return CubicSpline(t, np.eye(n_knots), bc_type="not-a-knot", axis=0)(s)


class PathProblem:
    """The UAV path-planning problem of a scenario, minimised over ``v = [y_1..y_N, dz_1..dz_N]``.

    Works like the C++ problems: ``lower``, ``upper``, ``dim``, ``name``, ``optimum``, ``cost(v)``
    (also ``problem(v)``), ``evaluate_batch(V)`` for an (n, dim) population, plus ``path(v)``,
    ``control_points(v)``, ``terms(v)`` and the feasible-start hook ``initial_population(rng, n)``.
    Every path costed (by any of these, or tested by the hook) is counted in ``n_evaluations`` /
    ``n_init_evaluations``.
    """

    def __init__(self, scenario: Optional[Scenario] = None, *, check_bounds: bool = True) -> None:
        self.scenario = scenario if scenario is not None else paper_scenario()
        if not isinstance(self.scenario, Scenario):
            raise ValueError(f"scenario: expected a miso_cpp.uav.Scenario, got {type(scenario).__name__}")
        sc = self.scenario
        self.n_nodes = sc.n_nodes
        self.dim = 2 * sc.n_nodes
        self.check_bounds = bool(check_bounds)
        n = sc.n_nodes
        self.lower = np.array([sc.y_bounds[0]] * n + [sc.dz_bounds[0]] * n)
        self.upper = np.array([sc.y_bounds[1]] * n + [sc.dz_bounds[1]] * n)
        self.lower.flags.writeable = False
        self.upper.flags.writeable = False
        xs, xe = sc.start[0], sc.end[0]
        self.node_x = np.array([xs + (xe - xs) * i / (n + 1) for i in range(1, n + 1)])
        self._knot_x = np.concatenate(([xs], self.node_x, [xe]))
        self._basis_T = np.ascontiguousarray(spline_basis(n + 2, sc.n_samples).T)  # (K, g)
        # The X samples do not depend on v (the node X are fixed).
        self._path_x = self._knot_x @ self._basis_T
        self._path_dx = np.diff(self._path_x)
        self._threats = np.array(sc.threats, dtype=float).reshape(-1, 3)
        self._cos_phi = math.cos(sc.phi)
        # Everything below depends on the scenario only; _terms reuses it for every population.
        self._basis_rows = [row for row in self._basis_T]  # (g,) each, the spline weights of knot k
        self._path_dx_sq = self._path_dx * self._path_dx
        # the ground is evaluated at the node X and the path's X samples in one call
        self._ground = FixedXTerrain(sc, np.concatenate((self.node_x, self._path_x)))
        knot_dx = np.diff(self._knot_x)
        self._knot_dx_dot = knot_dx[:-1] * knot_dx[1:]
        self._knot_dx_sq = knot_dx * knot_dx
        self._path_dx_dot = self._path_dx[:-1] * self._path_dx[1:]
        self._threat_dx_sq = [((self._path_x - tx) ** 2, ty, r) for tx, ty, r in self._threats]
        self.n_evaluations = 0
        self.n_init_evaluations = 0

    # -- identity ---------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return f"UAV-{self.scenario.name}"

    @property
    def bounds(self) -> np.ndarray:
        """(dim, 2) array of [lower, upper] rows (scipy's bounds layout)."""
        return np.column_stack([self.lower, self.upper])

    @property
    def optimum(self) -> Optional[float]:
        """Best cost known (not proven optimal) — only for the paper's scenario; else None."""
        return PAPER_BEST_COST if self.scenario == paper_scenario() else None

    @property
    def optimum_x(self) -> Optional[np.ndarray]:
        return np.array(PAPER_BEST_X) if self.scenario == paper_scenario() else None

    def __repr__(self) -> str:
        return f"PathProblem({self.name!r}, dim={self.dim}, infeasible={self.scenario.infeasible!r})"

    # -- input checking ---------------------------------------------------------------------------
    def _as_population(self, V: Any, what: str) -> np.ndarray:
        if type(V) is not np.ndarray or V.dtype != np.float64:
            try:
                V = np.asarray(V, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{what}: expected numbers, got {type(V).__name__}") from exc
        if V.ndim != 2 or V.shape[1] != self.dim:
            raise ValueError(f"{what}: expected shape (n, {self.dim}), got {V.shape}")
        # The common case in few operations: inside the (finite) bounds means finite too.
        if self.check_bounds:
            inside = V >= self.lower
            inside &= V <= self.upper
            if inside.all():
                return V
        elif np.isfinite(V).all():
            return V
        bad = ~np.isfinite(V)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(f"{what}: non-finite value {V[i, j]} at row {i}, variable {self._var_name(j)}")
        if self.check_bounds:
            out = (V < self.lower) | (V > self.upper)
            if out.any():
                i, j = np.argwhere(out)[0]
                raise ValueError(
                    f"{what}: variable {self._var_name(j)} = {V[i, j]!r} (row {i}) is outside its bounds "
                    f"[{self.lower[j]}, {self.upper[j]}]"
                )
        return V

    def _as_vector(self, v: Any) -> np.ndarray:
        try:
            v = np.asarray(v, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"decision vector: expected numbers, got {type(v).__name__}") from exc
        if v.ndim != 1 or v.size != self.dim:
            raise ValueError(f"decision vector: expected length {self.dim}, got shape {v.shape}")
        return self._as_population(v[None, :], "decision vector")[0]

    def _var_name(self, j: int) -> str:
        n = self.n_nodes
        return f"x[{j}] (y_{j + 1})" if j < n else f"x[{j}] (dz_{j - n + 1})"

    # -- geometry ---------------------------------------------------------------------------------
    def _geometry(self, V: np.ndarray):
        """For a checked population: control-point Y and Z (n, K), path Y and Z (n, g) and the
        ground (n, N + g) under the nodes (first N columns) and under the path samples."""
        sc = self.scenario
        n, N = V.shape[0], self.n_nodes
        y_nodes = V[:, :N]
        cy = np.empty((n, N + 2))
        cy[:, 0], cy[:, -1], cy[:, 1:-1] = sc.start[1], sc.end[1], y_nodes
        # the Y where the ground is needed: the nodes', then the path's (written by the spline)
        ys = np.empty((n, N + sc.n_samples))
        ys[:, :N] = y_nodes
        Y = self._spline(cy, out=ys[:, N:])
        ground = self._ground(ys)
        cz = np.empty((n, N + 2))
        cz[:, 0], cz[:, -1] = sc.start[2], sc.end[2]
        np.add(V[:, N:], ground[:, :N], out=cz[:, 1:-1])  # node altitude = clearance + ground
        Z = self._spline(cz)
        return cy, cz, Y, Z, ground

    def control_points(self, v: Any) -> np.ndarray:
        """(K, 3) control points: start, the N nodes, end."""
        cy, cz, _, _, _ = self._geometry(self._as_vector(v)[None, :])
        return np.column_stack([self._knot_x, cy[0], cz[0]])

    def path(self, v: Any) -> np.ndarray:
        """(n_samples, 3) sampled spline path."""
        _, _, Y, Z, _ = self._geometry(self._as_vector(v)[None, :])
        return np.column_stack([self._path_x, Y[0], Z[0]])

    def ground(self, X: Any, Y: Any) -> np.ndarray:
        """Terrain height at world (X, Y)."""
        return terrain_height(self.scenario, X, Y)

    def _spline(self, c: np.ndarray, out: Optional[np.ndarray] = None) -> np.ndarray:
        """(n, g) spline samples of the (n, K) knot values c: c @ basis_T, summed over the knots in a
        fixed order. A BLAS product's rounding depends on how many rows it gets, so a path on a
        constraint boundary could be feasible in one population and not in another (the death
        penalty turns that last bit into 1e33); this way every row's value is the same in a batch
        of any size and in cost(v)."""
        K = c.shape[1]
        if c.shape[0] == 1:
            # one path (the common call of the sequential methods): the K products
            # c[0, k] * basis_T[k] in one call, then summed in knot order
            terms = np.multiply(c.reshape(K, 1), self._basis_T)
            if out is None:
                out = np.empty((1, terms.shape[1]))
            row = out[0]
            np.add(terms[0], terms[1], out=row)  # K = n_nodes + 2 >= 3
            for k in range(2, K):
                np.add(row, terms[k], out=row)
            return out
        rows = self._basis_rows
        out = np.multiply(c[:, :1], rows[0], out=out)
        t = np.empty(out.shape)
        for k in range(1, K):
            np.multiply(c[:, k : k + 1], rows[k], out=t)
            np.add(out, t, out=out)
        return out

    # -- cost ---------------------------------------------------------------------------------------
    def _terms(self, V: np.ndarray, want: str = "terms") -> Any:
        """The terms dict of a checked population (``want="terms"``), or only its costs
        (``"cost"``) or only its feasibility (``"feasible"``), each skipping what it does not need.

        Every value is computed elementwise with the operations of Eqs. (32)-(37) in a fixed order,
        and every sum runs over a fresh C-ordered (n, ...) array, so a row gets the same bits in a
        population of any size (tests/python/test_uav_model_bits.py pins them)."""
        sc = self.scenario
        n, N = V.shape[0], self.n_nodes
        death = sc.infeasible == "death"
        need_feasible = want != "cost" or death
        need_violation = want == "terms" or (want == "cost" and not death)
        cy, cz, Y, Z, ground = self._geometry(V)

        # Eq. (37): the path must stay on or above the ground and outside every threat cylinder.
        above = np.subtract(Z, ground[:, N:])
        if need_feasible:
            clearance = np.minimum.reduce(above, axis=1)
        if need_violation:
            np.negative(above, out=above)
            np.maximum(above, 0.0, out=above)
            penetration = np.add.reduce(above, axis=1)
        threat_margin = np.full(n, np.inf)
        intrusion = np.zeros(n)
        if self._threat_dx_sq:
            gap = np.empty(Z.shape)
        for dx_sq, ty, r in self._threat_dx_sq:
            # sqrt((X - tx) ** 2 + (Y - ty) ** 2) - r
            np.subtract(Y, ty, out=gap)
            np.multiply(gap, gap, out=gap)
            np.add(dx_sq, gap, out=gap)
            np.sqrt(gap, out=gap)
            np.subtract(gap, r, out=gap)
            if need_feasible:
                threat_margin = np.minimum(threat_margin, np.minimum.reduce(gap, axis=1))
            if need_violation:
                np.negative(gap, out=gap)
                np.maximum(gap, 0.0, out=gap)
                intrusion = intrusion + np.add.reduce(gap, axis=1)
        if need_feasible:
            feasible = (clearance >= 0.0) & (threat_margin >= 0.0)
            if want == "feasible":
                return feasible

        # Eq. (34): polyline length over the samples.
        dY = np.subtract(Y[:, 1:], Y[:, :-1])
        dZ = np.subtract(Z[:, 1:], Z[:, :-1])
        seg = np.multiply(dY, dY)
        np.add(self._path_dx_sq, seg, out=seg)
        t = np.multiply(dZ, dZ)
        np.add(seg, t, out=seg)
        np.sqrt(seg, out=seg)  # the length of each segment
        length = np.add.reduce(seg, axis=1)

        # Eq. (35): spread of the altitude around its mean.
        mean = np.add.reduce(Z, axis=1, keepdims=True)
        np.divide(mean, Z.shape[1], out=mean)
        dev = np.subtract(Z, mean)
        if sc.height_term == "sum_abs":
            np.abs(dev, out=dev)
            height = np.add.reduce(dev, axis=1)  # the reference's sum(((Z-mean(Z)).^2).^0.5)
        else:
            np.multiply(dev, dev, out=dev)
            height = np.sqrt(np.add.reduce(dev, axis=1))  # as printed in Eq. (35)

        # Eq. (36): sum over consecutive segments of cos(phi) - cos(turning angle), the cosine being
        # (sx sx' + sy sy' + sz sz') / (|s| |s'|) of consecutive segments s, s'.
        if sc.smoothness_points == "control":
            sy = np.subtract(cy[:, 1:], cy[:, :-1])
            sz = np.subtract(cz[:, 1:], cz[:, :-1])
            sx_dot, sx_sq = self._knot_dx_dot, self._knot_dx_sq
            norm = None
        else:
            sy, sz = dY, dZ
            sx_dot = self._path_dx_dot
            norm = seg  # the same sqrt(sx*sx + sy*sy + sz*sz) as the segment lengths
        dot = np.multiply(sy[:, :-1], sy[:, 1:])
        np.add(sx_dot, dot, out=dot)
        t = np.multiply(sz[:, :-1], sz[:, 1:])
        np.add(dot, t, out=dot)
        if norm is None:
            norm = np.multiply(sy, sy)
            np.add(sx_sq, norm, out=norm)
            t = np.multiply(sz, sz)
            np.add(norm, t, out=norm)
            np.sqrt(norm, out=norm)
        den = np.multiply(norm[:, :-1], norm[:, 1:])
        np.divide(dot, den, out=dot)
        np.subtract(self._cos_phi, dot, out=dot)
        smooth = np.add.reduce(dot, axis=1)

        w1, w2, w3 = sc.weights
        unpenalised = w1 * length + w2 * height + w3 * smooth  # Eq. (32)
        if need_violation:
            violation = penetration + intrusion
        if death:
            cost = np.where(feasible, unpenalised, sc.death_penalty)
        else:
            cost = unpenalised + sc.graded_weight * violation
        if want == "cost":
            return cost
        return {
            "cost": cost,
            "unpenalised_cost": unpenalised,
            "length": length,
            "height": height,
            "smoothness": smooth,
            "feasible": feasible,
            "clearance": clearance,
            "threat_margin": threat_margin,
            "terrain_penetration": penetration,
            "threat_intrusion": intrusion,
            "violation": violation,
        }

    def evaluate_batch(self, V: Any) -> np.ndarray:
        """Costs (n,) of an (n, dim) population, one row per decision vector."""
        V = self._as_population(V, "population")
        self.n_evaluations += V.shape[0]
        return self._terms(V, "cost")

    def cost(self, v: Any) -> float:
        """Cost of one decision vector (Eq. (32), with the scenario's infeasibility handling)."""
        v = self._as_vector(v)
        self.n_evaluations += 1
        return float(self._terms(v[None, :], "cost")[0])

    __call__ = cost

    def terms(self, v: Any) -> Dict[str, Any]:
        """Cost and each term for one decision vector: cost, unpenalised_cost, length (F_pc),
        height (F_hc), smoothness (F_sc), feasible, clearance (min height over the ground),
        threat_margin (min distance to a threat cylinder minus its radius), terrain_penetration,
        threat_intrusion and violation (their sum, what the graded penalty charges)."""
        v = self._as_vector(v)
        self.n_evaluations += 1
        t = self._terms(v[None, :])
        return {k: (bool(a[0]) if k == "feasible" else float(a[0])) for k, a in t.items()}

    def terms_batch(self, V: Any) -> Dict[str, np.ndarray]:
        """`terms` for an (n, dim) population, each entry an (n,) array."""
        V = self._as_population(V, "population")
        self.n_evaluations += V.shape[0]
        return self._terms(V)

    def is_feasible(self, V: Any) -> np.ndarray:
        V = np.atleast_2d(np.asarray(V, dtype=float))
        return self.terms_batch(V)["feasible"]

    # -- initialisation -----------------------------------------------------------------------------
    def initial_population(self, rng: Any, n: int, max_candidates: Optional[int] = None) -> np.ndarray:
        """n feasible decision vectors, drawn uniformly in the bounds and kept only if the path is
        feasible (the reference template's rejection sampling).  Every candidate tested counts as
        one evaluation in ``n_init_evaluations``; ``last_init_evaluations`` holds this call's count.

        ``rng`` is a numpy Generator or a seed.  Raises ValueError if ``max_candidates`` (default
        1000·n + 10000) are tested without finding n feasible paths.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"initial_population: n must be a positive integer, got {n!r}")
        n = int(n)
        rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        limit = 1000 * n + 10000 if max_candidates is None else int(max_candidates)
        chosen = []
        found = tested = 0
        while found < n:
            if tested >= limit:
                self.last_init_evaluations = tested
                raise ValueError(
                    f"initial_population: only {found} of {n} feasible paths among {tested} random "
                    f"candidates of scenario {self.scenario.name!r}; is any path feasible?"
                )
            k = min(n - found, limit - tested)
            cand = self.lower + (self.upper - self.lower) * rng.random((k, self.dim))
            ok = self._terms(cand, "feasible")
            tested += k
            chosen.append(cand[ok])
            found += int(ok.sum())
        self.n_init_evaluations += tested
        self.last_init_evaluations = tested
        return np.concatenate(chosen)[:n]

    def feasible_init(self) -> Callable[[np.random.Generator, int], np.ndarray]:
        """The hook ``init(rng, n)`` for ``miso_cpp.minimize(..., init=...)``."""
        return self.initial_population


def paper_problem(**changes: Any) -> PathProblem:
    """The paper's scenario as a problem object; keyword arguments change scenario fields,
    e.g. ``paper_problem(infeasible="graded")`` or ``paper_problem(height_term="sqrt_sum_sq")``."""
    return PathProblem(paper_scenario(**changes))
