"""Statistics of stored runs, as the paper reports them (every test is scipy's).

- :func:`summary` — Best/Median/Worst/Ave/Std per (problem, algorithm). Std is the sample
  standard deviation (ddof = 1, MATLAB's ``std``).
- :func:`wtl` — the (W|T|L) row of Tables 4-8: per function, the algorithm(s) with the lowest
  Ave win, the one(s) with the highest Ave lose, every other one ties.
- :func:`ranksum` — Tables 9-13: Wilcoxon rank-sum p-values against a reference algorithm,
  ``scipy.stats.mannwhitneyu(method="asymptotic", use_continuity=True)``: the normal
  approximation with tie and continuity corrections, which is what MATLAB's ``ranksum`` prints
  for n = 30 (complete separation of 30 vs 30 gives the paper's 3.0199E-11; scipy's
  ``ranksums``, without the continuity correction, gives 2.8719E-11). Sign: ``+`` when the
  reference is significantly better (lower), ``-`` significantly worse, ``=`` otherwise.
- :func:`ranksum_floor` — the smallest p-value the rank-sum test can give for two sample sizes (at
  3 runs against 3 it is 0.081: no difference can be significant at 0.05, and the tables say so).
- :func:`ranksum_counts` — Table 14: +/=/- counts per algorithm and group.
- :func:`friedman` — Table 15: per group, algorithms ranked on each function by Ave
  (``scipy.stats.rankdata``, ties averaged), mean rank, overall rank, and
  ``scipy.stats.friedmanchisquare`` over the functions.
- :func:`friedman_runs` — Tables 17-23's Friedman column: one problem, runs as blocks.
- :func:`run_times` — Table 16: total wall time of the runs per (problem, algorithm).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..registry import BASELINE, REFERENCE
from .grid import problem_info

__all__ = [
    "ALPHA",
    "friedman",
    "friedman_runs",
    "ranksum",
    "ranksum_counts",
    "ranksum_floor",
    "ranksum_min_runs",
    "ranksum_test",
    "run_times",
    "sample_std",
    "summary",
    "wtl",
]

ALPHA = 0.05


def _pd():
    import pandas as pd

    return pd


def _sps():
    """scipy.stats, imported where a test needs it (it takes about a second, and drawing a figure
    rarely needs it)."""
    from scipy import stats

    return stats


def _with_groups(df: Any) -> Any:
    df = df.copy()
    infos = {k: problem_info(k) for k in df["problem"].unique()}
    # Engineering/UAV dims come from the run; CEC/classic from the key.
    df["group"] = [infos[p].group for p in df["problem"]]
    df["order"] = [infos[p].func_index for p in df["problem"]]
    # Groups in suite and dimension order (D = 30 before D = 100), whatever order the runs were stored in.
    rank = {k: (i.suite, i.dim if isinstance(i.dim, int) else 0) for k, i in infos.items()}
    keys = sorted(set(rank.values()))
    position = {k: keys.index(r) for k, r in rank.items()}
    df["_group_order"] = df["problem"].map(position)
    return df.sort_values("_group_order", kind="stable").drop(columns="_group_order")


def _algorithm_order(df: Any, order: Sequence[str] | None) -> list[str]:
    present = list(dict.fromkeys(df["algorithm"]))
    if order is None:
        return present
    return [a for a in order if a in present] + [a for a in present if a not in order]


def sample_std(values: Any) -> float:
    """Standard deviation with ddof = 1 that does not overflow: the values are scaled by their largest
    magnitude first, so runs near 1e160 (CEC2017 F2 at D = 100) give a finite Std instead of inf. Non-finite
    values give NaN, as numpy's std does."""
    v = np.asarray(values, dtype=float)
    if v.size < 2:
        return float("nan")
    if not np.all(np.isfinite(v)):
        return float("nan")
    scale = float(np.max(np.abs(v)))
    if scale == 0.0:
        return 0.0
    return scale * float(np.std(v / scale, ddof=1))


def summary(df: Any, value: str = "fun") -> Any:
    """Best, Median, Worst, Ave, Std (ddof = 1) and the number of runs per (problem, algorithm)."""
    g = df.groupby(["problem", "algorithm"], sort=False)[value]
    out = g.agg(best="min", median="median", worst="max", ave="mean", std=sample_std, runs="count")
    return out.reset_index()


def wtl(ave: Any) -> Any:
    """(W|T|L) counts from a functions x algorithms table of mean values (lower is better).

    Exact equality decides ties for the best and the worst. Functions where every algorithm has
    the same Ave count as a tie for all. NaN entries are never best nor worst.
    """
    pd = _pd()
    counts = {a: [0, 0, 0] for a in ave.columns}
    for _, row in ave.iterrows():
        vals = row.to_numpy(dtype=float)
        ok = ~np.isnan(vals)
        lo, hi = np.min(vals[ok]), np.max(vals[ok])
        for a, v, good in zip(ave.columns, vals, ok):
            if good and lo != hi and v == lo:
                counts[a][0] += 1
            elif good and lo != hi and v == hi:
                counts[a][2] += 1
            else:
                counts[a][1] += 1
    return pd.DataFrame(counts, index=["W", "T", "L"])


def ranksum_test(reference: Sequence[float], other: Sequence[float], alpha: float = ALPHA) -> tuple[float, str]:
    """(p, sign) of the two-sided Wilcoxon rank-sum test of the reference's runs against another's."""
    a = np.asarray(reference, dtype=float)
    b = np.asarray(other, dtype=float)
    if a.size < 1 or b.size < 1:
        raise ValueError(f"rank-sum test needs runs on both sides, got {a.size} and {b.size}")
    if np.all(a == a[0]) and np.all(b == a[0]):
        return 1.0, "="  # identical samples: scipy returns NaN for a zero-variance statistic
    res = _sps().mannwhitneyu(a, b, alternative="two-sided", method="asymptotic", use_continuity=True)
    p = float(res.pvalue)
    if not p < alpha:
        return p, "="
    # U counts pairs where the reference is larger: below n1*n2/2 the reference tends to be lower.
    return p, "+" if res.statistic < a.size * b.size / 2 else "-"


@functools.lru_cache(maxsize=None)
def ranksum_floor(n1: int, n2: int) -> float:
    """The smallest two-sided p-value :func:`ranksum_test` can return for samples of ``n1`` and ``n2``
    runs: that of two completely separated samples."""
    if n1 < 1 or n2 < 1:
        raise ValueError(f"rank-sum test needs runs on both sides, got {n1} and {n2}")
    p, _ = ranksum_test(np.arange(n1, dtype=float), np.arange(n1, n1 + n2, dtype=float), alpha=0.0)
    return p


def ranksum_min_runs(alpha: float = ALPHA) -> int:
    """The fewest runs per algorithm (equal on both sides) at which the rank-sum test can reach p < ``alpha``."""
    n = 1
    while ranksum_floor(n, n) >= alpha:
        n += 1
    return n


def ranksum(df: Any, reference: str, value: str = "fun", alpha: float = ALPHA) -> Any:
    """Long table: problem, group, algorithm, p, sign for every algorithm other than ``reference``, and
    ``decidable``: whether these sample sizes (``reference_runs`` against ``runs``) can reach p < ``alpha``
    at all (:func:`ranksum_floor`)."""
    pd = _pd()
    if reference not in set(df["algorithm"]):
        raise ValueError(f"reference algorithm {reference!r} has no stored runs; present: {sorted(set(df['algorithm']))}")
    df = _with_groups(df)
    rows = []
    for (problem, group, order), sub in df.groupby(["problem", "group", "order"], sort=False):
        ref = sub.loc[sub["algorithm"] == reference, value].to_numpy()
        if ref.size == 0:
            continue
        for alg, s in sub.groupby("algorithm", sort=False):
            if alg == reference:
                continue
            other = s[value].to_numpy()
            p, sign = ranksum_test(ref, other, alpha)
            rows.append({"problem": problem, "group": group, "order": order, "algorithm": alg, "p": p, "sign": sign,
                         "decidable": ranksum_floor(ref.size, other.size) < alpha, "runs": other.size,
                         "reference_runs": ref.size})
    return pd.DataFrame(rows, columns=["problem", "group", "order", "algorithm", "p", "sign", "decidable", "runs",
                                       "reference_runs"])


def ranksum_counts(tests: Any) -> Any:
    """Table 14: ``"+/=/-"`` strings, algorithms x groups, with an ``Overall`` row. Tests whose sample
    sizes cannot reach significance (``decidable`` False) are not counted; a cell with none that can is
    ``"-"``."""
    pd = _pd()
    groups = list(dict.fromkeys(tests["group"]))
    algs = list(dict.fromkeys(tests["algorithm"]))
    table: dict[str, dict[str, str]] = {}
    totals = {g: [0, 0, 0] for g in groups}
    for g in groups:
        col = {}
        for a in algs:
            sel = (tests["group"] == g) & (tests["algorithm"] == a)
            if "decidable" in tests.columns:
                sel &= tests["decidable"].astype(bool)
            s = tests.loc[sel, "sign"]
            c = [int((s == "+").sum()), int((s == "=").sum()), int((s == "-").sum())]
            totals[g] = [t + x for t, x in zip(totals[g], c)]
            col[a] = "/".join(map(str, c)) if len(s) else "-"
        col["Overall"] = "/".join(map(str, totals[g])) if sum(totals[g]) else "-"
        table[g] = col
    return pd.DataFrame(table)


def friedman(df: Any, value: str = "fun", order: Sequence[str] | None = None) -> dict[str, Any]:
    """Table 15, per group: mean rank and overall rank of each algorithm, and Friedman's test.

    Returns ``{group: {"ranks": DataFrame(algorithm, mean_rank, overall_rank),
    "per_function": DataFrame (functions x algorithms of ranks), "statistic", "pvalue"}}``.
    Only algorithms with runs on every function of the group are ranked.
    """
    pd = _pd()
    df = _with_groups(df)
    out: dict[str, Any] = {}
    for group, sub in df.groupby("group", sort=False):
        ave = sub.groupby(["order", "problem", "algorithm"])[value].mean().unstack("algorithm")
        ave = ave.dropna(axis=1, how="any")
        ave = ave[_algorithm_order(ave.T.reset_index(), order)] if order else ave
        if ave.shape[1] < 2:
            continue
        ranks = pd.DataFrame(_sps().rankdata(ave.to_numpy(), axis=1), index=ave.index, columns=ave.columns)
        mean = ranks.mean(axis=0)
        overall = _sps().rankdata(mean.to_numpy(), method="min").astype(int)
        stat = pval = float("nan")
        if ave.shape[1] >= 3 and ave.shape[0] >= 2:
            r = _sps().friedmanchisquare(*[ave[c].to_numpy() for c in ave.columns])
            stat, pval = float(r.statistic), float(r.pvalue)
        out[group] = {
            "ranks": pd.DataFrame({"algorithm": list(ave.columns), "mean_rank": mean.to_numpy(),
                                   "overall_rank": overall}),
            "per_function": ranks.droplevel("order"),
            "statistic": stat,
            "pvalue": pval,
        }
    return out


def friedman_runs(df: Any, problem: str, value: str = "fun") -> Any:
    """Friedman ranks on one problem with the runs as blocks (run r of every algorithm shares a seed).

    Returns a DataFrame (algorithm, mean_rank, overall_rank); only run indices every algorithm has.
    """
    pd = _pd()
    sub = df[df["problem"] == problem]
    table = sub.pivot_table(index="run", columns="algorithm", values=value, aggfunc="first").dropna(axis=0)
    if table.shape[0] == 0:
        raise ValueError(f"no run index of {problem!r} is shared by every algorithm")
    ranks = _sps().rankdata(table.to_numpy(), axis=1)
    mean = ranks.mean(axis=0)
    return pd.DataFrame({"algorithm": list(table.columns), "mean_rank": mean,
                         "overall_rank": _sps().rankdata(mean, method="min").astype(int)})


def run_times(df: Any, algorithms: Sequence[str] = (BASELINE, REFERENCE)) -> Any:
    """Table 16: total and mean wall time (s) of the runs per problem for the given algorithms."""
    sub = df[df["algorithm"].isin(list(algorithms))]
    g = sub.groupby(["problem", "algorithm"], sort=False)["wall_time"]
    out = g.agg(total="sum", mean="mean", runs="count").reset_index()
    return out
