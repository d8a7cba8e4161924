"""The paper's figures from stored runs (matplotlib, Agg backend; PNG and PDF).

==============================  ===================================================
paper                           function here
==============================  ===================================================
Figs 7, 10 (convergence)        :func:`convergence` (median best-so-far error, IQR band)
Fig 13 (ablation curves)        :func:`convergence` with SO, DSO, LSO, BSO, MISO
Figs 9, 12 (box plots)          :func:`boxplots`
Fig 8 (ranking Sankey)          :func:`ranking_sankey`
Fig 11 (Friedman stacked bars)  :func:`friedman_bars`
Fig 22 (radar of ranks)         :func:`radar`
Fig 5 (exploration/exploit.)    :func:`exploration`
Fig 6 (SO vs MISO diversity)    :func:`diversity`
Fig 4 (2-D qualitative panels)  :func:`qualitative` (runs its own 2-D problems)
==============================  ===================================================

Errors are f - F* where F* is known (CEC); the y axis is logarithmic when the values are
positive and span more than two decades.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import miso_cpp

from ..registry import BASELINE, REFERENCE, RUN_DEFAULTS
from .grid import problem_info
from .store import ResultStore
from .tables import _order

__all__ = ["boxplots", "convergence", "convergence_evaluations", "diversity", "ecdf_targets", "exploration",
           "friedman_bars", "qualitative", "radar", "ranking_sankey", "save"]


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _colors(algs: Sequence[str]) -> dict[str, Any]:
    """One colour per algorithm; MISO alone is red so the proposed method stands out everywhere."""
    plt = _plt()
    red = "#d62728"
    palette = [c for c in plt.get_cmap("tab20").colors[::2] + plt.get_cmap("tab20").colors[1::2]
               if matplotlib_hex(c) != red and matplotlib_hex(c) != "#ff9896"]
    others = [a for a in algs if a != REFERENCE]
    out = {a: palette[i % len(palette)] for i, a in enumerate(others)}
    if REFERENCE in algs:
        out[REFERENCE] = red
    return out


def matplotlib_hex(c: Any) -> str:
    from matplotlib.colors import to_hex

    return to_hex(c)


_MARKERS = "osD^v<>ph*Xd+x"

#: The colours of ranks 1, 2, 3, ...: distinct hues for the top ranks (Okabe and Ito's colour-blind safe
#: set), so that first, second and third places are told apart at a glance; later ranks in greys.
TOP_RANK_COLORS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00")


def rank_colors(n: int) -> list[Any]:
    """``n`` colours for ranks 1..n: :data:`TOP_RANK_COLORS` first, then greys from dark to light."""
    rest = max(0, n - len(TOP_RANK_COLORS))
    greys = [str(round(v, 3)) for v in np.linspace(0.35, 0.85, rest)] if rest > 1 else ["0.55"] * rest
    return list(TOP_RANK_COLORS[:n]) + greys


#: The formats :func:`save` writes unless told otherwise (and ``plot``/``reproduce``'s ``--format``
#: default): PNG is what the docs and a reader look at; PDF, for a paper, costs more to write than
#: the PNG and is written on request (``--format png,pdf``).
FORMATS = ("png",)

#: The resolution of the PNG files (figures are created at it, so nothing is measured twice).
SAVE_DPI = 130

#: zlib's level for the PNG files: 1 writes a 30-panel figure in half the time of the default 6, for
#: files about a quarter larger (these are plots of a few flat colours: they compress well at any level).
PNG_COMPRESS_LEVEL = 1


def save(fig: Any, out_dir: str | Path, name: str, formats: Sequence[str] = FORMATS) -> list[Path]:
    """Write ``fig`` as ``out_dir/name.{format}`` for each format and close it.

    The figures lay themselves out once, at a geometry computed from their panels (:func:`place`), so a
    file is one drawing pass: no tight box measured, no layout repeated per format."""
    plt = _plt()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    try:
        _ticks_in_view(fig)
        for f in formats:
            p = out_dir / f"{name}.{f}"
            if f == "png":
                _save_png(fig, p)
            else:
                fig.savefig(p, dpi=SAVE_DPI)
            paths.append(p)
    finally:
        plt.close(fig)
    return paths


def _save_png(fig: Any, path: Path) -> None:
    """``fig.savefig(path)`` as PNG, written as RGB where the drawing is opaque (every figure here):
    the same pixels, and a quarter less for zlib to compress than matplotlib's RGBA."""
    from PIL import Image

    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba())
    image = Image.fromarray(np.ascontiguousarray(rgba[..., :3]) if rgba[..., 3].min() == 255 else rgba)
    image.save(path, format="png", compress_level=PNG_COMPRESS_LEVEL, dpi=(SAVE_DPI, SAVE_DPI))


def _ticks_in_view(fig: Any) -> None:
    """Give every axis of ``fig`` its own tick locator, less the ticks outside the view: matplotlib
    makes a tick object (two lines, two texts, copied from the first tick) for every location a
    locator returns, one step beyond each end included, and draws only those in the view. The
    drawing is the same."""
    from matplotlib.ticker import Locator

    class InView(Locator):
        def __init__(self, inner: Any) -> None:
            self.inner = inner

        def set_axis(self, axis: Any) -> None:
            super().set_axis(axis)
            self.inner.set_axis(axis)

        def __call__(self) -> Any:
            locs = np.asarray(self.inner(), dtype=float)
            if locs.size == 0:
                return locs
            transform = self.axis.get_transform()
            a, b = transform.transform(np.asarray(self.axis.get_view_interval(), dtype=float))
            lo, hi = min(a, b), max(a, b)
            t = transform.transform(locs)
            tol = 1e-10 * (hi - lo)  # matplotlib's own test of a tick in the view
            return locs[(t >= lo - tol) & (t <= hi + tol)]

        def tick_values(self, vmin: float, vmax: float) -> Any:
            return self.inner.tick_values(vmin, vmax)

        def nonsingular(self, v0: float, v1: float) -> Any:
            return self.inner.nonsingular(v0, v1)

        def view_limits(self, vmin: float, vmax: float) -> Any:
            return self.inner.view_limits(vmin, vmax)

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            locator = axis.get_major_locator()
            if not isinstance(locator, InView):
                axis.set_major_locator(InView(locator))


def place(fig: Any, rows: int, cols: int, *, left: float = 0.8, right: float = 0.2, top: float = 0.6,
          bottom: float = 0.55, wgap: float = 0.8, hgap: float = 0.8) -> None:
    """Lay out a ``rows`` x ``cols`` grid of panels with margins and gaps given in inches (room for the
    tick labels, axis labels, titles and legends around the panels). One arithmetic step in place of
    ``tight_layout`` and a tight bounding box, which measure every text of the figure, each of them
    in a layout pass of their own."""
    width, height = fig.get_size_inches()
    panel_w = (width - left - right - wgap * (cols - 1)) / cols
    panel_h = (height - top - bottom - hgap * (rows - 1)) / rows
    if panel_w <= 0 or panel_h <= 0:
        raise ValueError(f"a {width:.1f} x {height:.1f} in figure has no room for {rows} x {cols} panels")
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height, top=1 - top / height,
                        wspace=wgap / panel_w, hspace=hgap / panel_h)
    # The figure's title hangs a fixed 0.08 in below the top edge: matplotlib places it at a fraction
    # of the height, which in a tall grid of panels falls among the first row's titles.
    title = getattr(fig, "_suptitle", None)
    if title is not None:
        title.set(y=1 - 0.08 / height, verticalalignment="top")


def _grid(n: int, width: float = 3.6, height: float = 2.9):
    """``n`` panels, four to a row. Their titles are placed at ``y=1.0`` (the gaps leave room above
    each panel): a title without a fixed place is moved clear of the axis, measured at every draw."""
    plt = _plt()
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(width * cols, height * rows + 0.8), squeeze=False, dpi=SAVE_DPI)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, list(axes.flat[:n])


def _label_outer(axes: Sequence[Any], xlabel: str, ylabel: str | Sequence[str], share_x: bool = True) -> None:
    """Axis labels on the outer panels of a :func:`_grid` (fewer texts to lay out, the same reading):
    the x label on the lowest panel of each column, the y label on the first of each row. ``ylabel``
    may be one per panel; when they differ, every panel gets its own."""
    if not axes:
        return
    ylabels = [ylabel] * len(axes) if isinstance(ylabel, str) else list(ylabel)
    cols = axes[0].get_subplotspec().get_gridspec().ncols
    same = len(set(ylabels)) == 1
    # Panels over the same x range (the iterations of one plan) have their x tick labels on the
    # lowest panel of each column only, like their x label: most of a large grid's text.
    shared_x = share_x and len({(ax.get_xscale(), ax.get_xlim()) for ax in axes}) == 1
    for i, ax in enumerate(axes):
        if i + cols >= len(axes):
            ax.set_xlabel(xlabel)
        elif shared_x:
            ax.tick_params(axis="x", labelbottom=False)
        if i % cols == 0 or not same:
            ax.set_ylabel(ylabels[i])


def _log_ticks(axis: Any) -> None:
    """At most six labelled decades on a log axis, no minor ticks, labels as plain text ``10⁻⁸`` rather
    than mathtext: matplotlib's defaults lay out a mathtext label per decade and a tick per minor step
    (eight a decade, each a tick object of two lines and two texts), most of the cost of a figure of
    thirty log panels; the grid lines at the decades give the scale."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

    axis.set_major_locator(LogLocator(base=10, numticks=6))
    axis.set_minor_locator(NullLocator())
    axis.set_major_formatter(FuncFormatter(_decade_label))
    axis.set_minor_formatter(NullFormatter())


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _decade_label(value: float, pos: Any = None) -> str:
    """``10³``, ``10⁻⁸``: the power of ten ``value`` is, as plain text (empty between powers)."""
    if not value > 0:
        return ""
    exponent = math.log10(value)
    if abs(exponent - round(exponent)) > 1e-9:
        return ""
    return "10" + str(int(round(exponent))).translate(_SUPERSCRIPT)


def _log_if_decades(ax: Any, values: np.ndarray) -> None:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size and np.all(v > 0) and v.max() / v.min() > 100:
        ax.set_yscale("log")
        _log_ticks(ax.yaxis)


def _value_label(df: Any) -> tuple[str, str]:
    """Plot errors f - F* when every run knows F*, else raw f."""
    if df["error"].notna().all():
        return "error", "f - F*"
    return "fun", "f"


def _legend(fig: Any, axes: Sequence[Any], ncol: int) -> None:
    """The legend of a :func:`_grid` figure under its panels (the figure grows by its height), and the
    figure's layout."""
    ncol = max(1, ncol)
    per_row = min(ncol, 8)
    legend_h = 0.25 * math.ceil(ncol / per_row) + 0.1
    width, height = fig.get_size_inches()
    fig.set_size_inches(width, height + legend_h - 0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=per_row, frameon=False, bbox_to_anchor=(0.5, 0.0))
    rows, cols = axes[0].get_subplotspec().get_gridspec().get_geometry()
    place(fig, rows, cols, bottom=0.5 + legend_h)


def _problems(df: Any, problems: Sequence[str] | None) -> list[str]:
    keys = list(problems) if problems else list(df["problem"].unique())
    keys.sort(key=lambda k: (problem_info(k).group, problem_info(k).func_index, k))
    return keys


def _by_problem_and_algorithm(values: Any, df: Any) -> dict[tuple[str, str], list[Any]]:
    """``values`` (one per row of ``df``) grouped per (problem, algorithm), in ``df``'s order: one pass
    over the frame rather than a boolean mask per panel and method."""
    out: dict[tuple[str, str], list[Any]] = {}
    for key, v in zip(zip(df["problem"], df["algorithm"]), values):
        out.setdefault(key, []).append(v)
    return out


def convergence(store: ResultStore, df: Any, problems: Sequence[str] | None = None,
                algorithms: Sequence[str] | None = None, title: str = "Convergence") -> Any:
    """Median best-so-far (error) per iteration over the runs, with the inter-quartile band."""
    plt = _plt()
    keys = _problems(df, problems)
    sub = df[df["problem"].isin(keys)]
    if algorithms:
        sub = sub[sub["algorithm"].isin(algorithms)]
    algs = _order(sub["algorithm"])
    colors = _colors(algs)
    curves = store.curves(sub["id"])
    ids_of = _by_problem_and_algorithm(sub["id"].astype(int).tolist(), sub)
    fig, axes = _grid(len(keys))
    ylabels = []
    for ax, k in zip(axes, keys):
        pk = sub[sub["problem"] == k]
        offset = pk["optimum"].iloc[0] if pk["optimum"].notna().all() else 0.0
        allv, bands, band_colors = [], [], []
        for i, a in enumerate(algs):
            ids = ids_of.get((k, a), [])
            if len(ids) == 0:
                continue
            length = min(len(curves[j][1]) for j in ids)
            Y = np.array([curves[j][1][:length] for j in ids], dtype=float) - offset
            # Methods that evaluate at the top of their loop have no best before iteration 1 (+inf).
            # They are left out of the curve (NaN is not drawn).
            Y[~np.isfinite(Y)] = np.nan
            med, q1, q3 = _median_band(Y)
            every = max(1, length // 6)
            keep = drawn_points((med, q1, q3), np.arange(0, length, every))
            t = np.arange(length)[keep]
            ax.plot(t, med[keep], color=colors[a], lw=2.0 if a == REFERENCE else 1.2, label=a,
                    marker=_MARKERS[i % len(_MARKERS)], markevery=list(np.flatnonzero(t % every == 0)), ms=4)
            pieces = band_polygons(t, q1[keep], q3[keep])
            bands += pieces
            band_colors += [colors[a]] * len(pieces)
            allv.append(med)
        if bands:  # the bands of every method as one collection, as fill_between would draw each
            from matplotlib.collections import PolyCollection

            ax.add_collection(PolyCollection(bands, facecolors=band_colors, alpha=0.12, linewidths=0))
        _log_if_decades(ax, np.concatenate(allv) if allv else np.array([]))
        ax.set_title(k, fontsize=10, y=1.0)
        ylabels.append("best f - F*" if offset else "best f")
        ax.grid(alpha=0.3)
    _label_outer(axes, "iteration", ylabels)
    fig.suptitle(title, fontsize=12)
    _legend(fig, axes, len(algs))
    return fig


def band_polygons(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[np.ndarray]:
    """The polygons ``fill_between(x, lo, hi)`` fills: one per stretch where both bounds are finite
    (a NaN ends a stretch), each the upper bound forwards and the lower bound back."""
    ok = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi))
    if ok.size == 0:
        return []
    out = []
    for seg in np.split(ok, np.flatnonzero(np.diff(ok) > 1) + 1):
        out.append(np.column_stack([np.concatenate([x[seg], x[seg][::-1]]), np.concatenate([hi[seg], lo[seg][::-1]])]))
    return out


def drawn_points(curves: Sequence[np.ndarray], marked: Sequence[int] = ()) -> np.ndarray:
    """The indices of the points that shape the polylines through ``curves`` (equal-length arrays drawn
    against the same x): the first and last, every ``marked`` one, and each point where some curve
    changes on either side. A point inside a flat stretch of every curve lies on the segment between
    its neighbours, so leaving it out draws the same lines and bands; best-so-far curves are flat for
    most of a run, and the files get that much smaller and faster to write."""
    Y = np.vstack([np.asarray(c, dtype=float) for c in curves])
    n = Y.shape[1]
    keep = np.zeros(n, dtype=bool)
    if n:
        keep[[0, n - 1]] = True
        same = (Y[:, 1:] == Y[:, :-1]).all(axis=0)  # NaN never equals: kept, so gaps stay where they are
        keep[1:] |= ~same
        keep[:-1] |= ~same
        keep[np.asarray(marked, dtype=int)] = True
    return np.flatnonzero(keep)


def _median_band(Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``Y`` (runs x points, NaN where a run has no value): the median and the quartiles
    over the runs that have one, NaN where none has; the same numbers as ``np.nanmedian`` and
    ``np.nanpercentile(Y, [25, 75], axis=0)``. nanpercentile goes column by column in Python (a
    quarter of a second per curve of 500 points) and nanmedian masks every column; here the columns
    without NaN, nearly all of them, go to ``np.median`` and ``np.percentile`` at once and only the
    others one by one."""
    nan = np.isnan(Y)
    med = np.full(Y.shape[1], np.nan)
    q = np.full((2, Y.shape[1]), np.nan)
    full = ~nan.any(axis=0)
    if full.any():
        med[full] = np.median(Y[:, full], axis=0)
        q[:, full] = np.percentile(Y[:, full], [25, 75], axis=0)
    for j in np.flatnonzero(~full & ~nan.all(axis=0)):
        column = Y[~nan[:, j], j]
        med[j] = np.median(column)
        q[:, j] = np.percentile(column, [25, 75])
    return med, q[0], q[1]


def _error_curves(store: ResultStore, sub: Any) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Per run: (evaluations, best error so far) as a step function, +inf before the first evaluation."""
    curves = store.curves(sub["id"])
    out = {}
    for rid, opt in zip(sub["id"], sub["optimum"]):
        nfev, best = curves[int(rid)]
        out[int(rid)] = (np.asarray(nfev, dtype=float), np.asarray(best, dtype=float) - (opt if opt == opt else 0.0))
    return out


def _best_at(nfev: np.ndarray, best: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """The best error after each grid number of evaluations (inf where nothing was evaluated yet)."""
    idx = np.searchsorted(nfev, grid, side="right") - 1
    values = np.where(idx >= 0, best[np.clip(idx, 0, None)], np.inf)
    return values


def convergence_evaluations(store: ResultStore, df: Any, problems: Sequence[str] | None = None,
                            algorithms: Sequence[str] | None = None, title: str = "Convergence",
                            max_panels: int = 8) -> Any:
    """Median best error against *evaluations* (not iterations), so that methods with different costs per
    iteration compare at equal budgets; the band is the inter-quartile range over the runs."""
    plt = _plt()
    keys = _problems(df, problems)
    if len(keys) > max_panels:  # a readable figure: evenly spaced functions of the suite
        keys = [keys[i] for i in np.linspace(0, len(keys) - 1, max_panels).round().astype(int)]
    sub = df[df["problem"].isin(keys)]
    if algorithms:
        sub = sub[sub["algorithm"].isin(algorithms)]
    algs = _order(sub["algorithm"])
    colors = _colors(algs)
    curves = _error_curves(store, sub)
    fig, axes = _grid(len(keys))
    for ax, k in zip(axes, keys):
        pk = sub[sub["problem"] == k]
        top = max(curves[int(r)][0][-1] for r in pk["id"])
        grid = np.unique(np.geomspace(1, max(top, 1), 200).round())
        for i, a in enumerate(algs):
            ids = [int(r) for r in pk.loc[pk["algorithm"] == a, "id"]]
            if not ids:
                continue
            Y = np.array([_best_at(*curves[r], grid) for r in ids])
            Y[~np.isfinite(Y)] = np.nan
            med, q1, q3 = _median_band(Y)
            ax.plot(grid, np.maximum(med, 1e-8), color=colors[a], lw=2.0 if a == REFERENCE else 1.1, label=a,
                    marker=_MARKERS[i % len(_MARKERS)], markevery=max(1, len(grid) // 6), ms=3)
            ax.fill_between(grid, np.maximum(q1, 1e-8), np.maximum(q3, 1e-8), color=colors[a], alpha=0.10, lw=0)
        ax.set_xscale("log")
        ax.set_yscale("log")
        _log_ticks(ax.xaxis)
        _log_ticks(ax.yaxis)
        ax.set_title(k, fontsize=10, y=1.0)
        ax.grid(alpha=0.3)
    _label_outer(axes, "evaluations", "best f - F* (floored at 1e-8)")
    fig.suptitle(title, fontsize=12)
    _legend(fig, axes, len(algs))
    return fig


#: COCO's targets: errors 10^2 .. 10^-8, 51 of them evenly spaced in log.
ECDF_TARGETS = np.logspace(2, -8, 51)


def ecdf_targets(store: ResultStore, df: Any, algorithms: Sequence[str] | None = None,
                 title: str = "ECDF of reached targets", targets: np.ndarray = ECDF_TARGETS) -> Any:
    """COCO's runtime ECDF: for each method, the fraction of (function, run, target) triples whose target
    error was reached within a number of evaluations, against evaluations / D, over every function in
    ``df`` (one suite and dimension). Requires F* (errors)."""
    plt = _plt()
    sub = df if not algorithms else df[df["algorithm"].isin(algorithms)]
    if sub["optimum"].isna().any():
        raise ValueError("ecdf_targets needs problems with a known optimum F*")
    algs = _order(sub["algorithm"])
    colors = _colors(algs)
    curves = _error_curves(store, sub)
    dims = {problem_info(k).dim for k in sub["problem"]}
    dim = dims.pop() if len(dims) == 1 else 1
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=SAVE_DPI)
    top = max(c[0][-1] for c in curves.values())
    # The axis starts at the first stored evaluation count (after the initial population): before it no
    # method has a value, and a stretch of zeros from 1 evaluation on would only be empty axis.
    first = min(c[0][0] for c in curves.values() if len(c[0])) if curves else 1.0
    first = max(first, 1.0)
    grid = np.unique(np.geomspace(first, max(top, first), 300).round())
    for i, a in enumerate(algs):
        ids = [int(r) for r in sub.loc[sub["algorithm"] == a, "id"]]
        reached = np.zeros(len(grid))
        for r in ids:
            best = _best_at(*curves[r], grid)
            reached += (best[None, :] <= targets[:, None]).sum(axis=0)
        frac = reached / (len(ids) * len(targets)) if ids else reached
        ax.step(grid / dim, frac, where="post", color=colors[a], lw=2.2 if a == REFERENCE else 1.3, label=a)
    ax.set_xscale("log")
    _log_ticks(ax.xaxis)
    ax.set_xlim(grid[0] / dim, grid[-1] / dim)
    ax.set_ylim(0, 1)
    ax.set_xlabel("evaluations / D")
    ax.set_ylabel("fraction of (function, run, target) reached")
    ax.set_title(title, fontsize=11)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2, frameon=False, loc="upper left")
    place(fig, 1, 1, top=0.4)
    return fig


def _boxes(ax: Any, data: Sequence[np.ndarray], colors: Sequence[Any], width: float = 0.6) -> None:
    """Box plots of ``data`` at x = 1, 2, ... as matplotlib's ``boxplot`` draws them (its statistics:
    quartile box, median, whiskers to the furthest point within 1.5 IQR, caps, the other points as
    open circles), as four collections per panel instead of half a dozen artists per box: a panel
    of twelve methods is then four things to draw, not seventy-two."""
    from matplotlib.cbook import boxplot_stats
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.colors import to_rgba

    stats = boxplot_stats([np.asarray(d, dtype=float) for d in data], whis=1.5)
    half, cap = width / 2, width / 4
    boxes, medians, whiskers, fx, fy = [], [], [], [], []
    for x, st in enumerate(stats, 1):
        boxes.append([(x - half, st["q1"]), (x + half, st["q1"]), (x + half, st["q3"]), (x - half, st["q3"])])
        medians.append([(x - half, st["med"]), (x + half, st["med"])])
        whiskers += [[(x, st["q1"]), (x, st["whislo"])], [(x, st["q3"]), (x, st["whishi"])],
                     [(x - cap, st["whislo"]), (x + cap, st["whislo"])], [(x - cap, st["whishi"]), (x + cap, st["whishi"])]]
        fx += [x] * len(st["fliers"])
        fy += list(st["fliers"])
    ax.add_collection(PolyCollection(boxes, facecolors=[to_rgba(c, 0.6) for c in colors],
                                     edgecolors=to_rgba("black", 0.6), linewidths=1.0, zorder=2))
    ax.add_collection(LineCollection(whiskers, colors="black", linewidths=1.0, zorder=2))
    ax.add_collection(LineCollection(medians, colors="C1", linewidths=1.0, zorder=3))
    ax.plot(fx, fy, ls="none", marker="o", mfc="none", mec="black", ms=6, zorder=3)
    ax.set_xlim(0.5, len(data) + 0.5)


def boxplots(df: Any, problems: Sequence[str] | None = None, title: str = "Final results") -> Any:
    """Box plots of the final best value (error) over the runs, one panel per problem."""
    keys = _problems(df, problems)
    col, label = _value_label(df[df["problem"].isin(keys)])
    fig, axes = _grid(len(keys), width=4.0, height=3.1)
    algs_all = _order(df["algorithm"])
    colors = _colors(algs_all)
    per_panel = []
    values = _by_problem_and_algorithm(df[col].to_numpy(dtype=float), df)
    for ax, k in zip(axes, keys):
        algs = [a for a in algs_all if (k, a) in values]
        per_panel.append(algs)
        data = [np.asarray(values[(k, a)]) for a in algs]
        _boxes(ax, data, [colors[a] for a in algs])
        _log_if_decades(ax, np.concatenate(data) if data else np.array([]))
        ax.set_title(k, fontsize=10, y=1.0)
        ax.grid(alpha=0.3, axis="y")
    # The algorithms' names, turned 60 degrees, under the lowest panel of each column when every
    # panel shows the same algorithms (the boxes of a column line up under them), else under each.
    rows, cols = axes[0].get_subplotspec().get_gridspec().get_geometry()
    same = all(algs == per_panel[0] for algs in per_panel)
    for i, (ax, algs) in enumerate(zip(axes, per_panel)):
        if not same or i + cols >= len(axes):
            ax.set_xticks(range(1, len(algs) + 1), algs, rotation=60, fontsize=8)
        else:  # no tick objects at all: each costs two lines and two texts to make and draw
            ax.set_xticks([])
    _label_outer(axes, "", label, share_x=False)
    fig.suptitle(title, fontsize=12)
    name_h = 0.09 * max((len(a) for a in algs_all), default=4) * 0.87 + 0.15
    place(fig, rows, cols, bottom=name_h + 0.1, hgap=(name_h if not same else 0.0) + 0.35)
    return fig


def friedman_bars(df: Any, title: str = "Ranks per function", ranking: dict[str, Any] | None = None) -> Any:
    """Fig 11: for each algorithm, on how many functions it ranked 1st, 2nd, ... (by Ave), stacked.
    ``ranking``: ``stats.friedman(df)`` when already computed."""
    from . import stats

    plt = _plt()
    res = stats.friedman(df) if ranking is None else ranking
    if not res:
        raise ValueError("no suite group with at least two algorithms to rank")
    groups = list(res)
    fig, axes = plt.subplots(1, len(groups), figsize=(6.9 * len(groups) + 1.6, 4.6), squeeze=False,
                             dpi=SAVE_DPI)
    for ax, g in zip(axes[0], groups):
        ranks = res[g]["per_function"]
        algs = _order(list(ranks.columns))
        n = len(algs)
        shades = rank_colors(n)
        bottom = np.zeros(n)
        for r in range(1, n + 1):
            counts = np.array([(np.floor(ranks[a].to_numpy()) == r).sum() for a in algs], dtype=float)
            ax.bar(algs, counts, bottom=bottom, color=shades[r - 1], label=f"rank {r}", edgecolor="white", lw=0.5)
            bottom += counts
        ax.set_title(f"{g} ({len(ranks)} functions)")
        ax.set_ylabel("number of functions")
        ax.tick_params(axis="x", rotation=60)
        ax.legend(fontsize=7, ncol=2, loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    fig.suptitle(title + " (ties share the lower rank)")
    # the legend right of each panel; the algorithms' names, turned 60 degrees, under it
    longest = max((len(a) for g in groups for a in res[g]["per_function"].columns), default=4)
    place(fig, 1, len(groups), right=1.6, wgap=2.3, bottom=0.09 * longest * 0.87 + 0.35, top=0.7)
    return fig


def _ribbon(ax: Any, x0: float, y0: tuple[float, float], x1: float, y1: tuple[float, float], color: Any,
            alpha: float = 0.55) -> None:
    """A band from the interval y0 at x0 to the interval y1 at x1 with smoothstep edges."""
    x = np.linspace(x0, x1, 40)
    s = (x - x0) / (x1 - x0)
    s = s * s * (3.0 - 2.0 * s)
    lo = y0[0] + (y1[0] - y0[0]) * s
    hi = y0[1] + (y1[1] - y0[1]) * s
    ax.fill_between(x, lo, hi, color=color, alpha=alpha, lw=0)


def ranking_sankey(df: Any, groups: Sequence[str] | None = None,
                   title: str = "Friedman ranking across dimensions", ranking: dict[str, Any] | None = None) -> Any:
    """Fig 8: how each algorithm's Friedman rank flows across the dimensions of one suite.

    Top: one column per group (e.g. CEC2017 at D = 30, 50, 100), the algorithms stacked by overall
    Friedman rank (1 at the top) and each algorithm a band from column to column, so a crossing band
    is a change of rank. Bottom, per group: the Sankey of per-function ranks, a band from each
    algorithm to each rank position whose width is the number of functions on which it took that rank
    (ties share the lower rank, as in :func:`friedman_bars`). The paper draws the flows without saying
    what the widths are; counting functions per rank is what its text reads off the figure ("MISO
    obtains the highest number of first places"). ``ranking``: ``stats.friedman(df)`` when already computed."""
    from . import stats

    plt = _plt()
    res = stats.friedman(df) if ranking is None else ranking
    names = list(groups) if groups else list(res)
    missing = [g for g in names if g not in res]
    if missing:
        raise ValueError(f"no Friedman ranking for {', '.join(missing)}; groups with rankings: {', '.join(res)}")
    if len(names) < 2:
        raise ValueError(f"a ranking flow needs at least two groups, got {names}")
    algs = sorted(set.intersection(*[set(res[g]["per_function"].columns) for g in names]))
    if len(algs) < 2:
        raise ValueError("fewer than two algorithms are ranked in every group")
    algs = _order(algs)
    colors = _colors(algs)
    n = len(algs)
    fig = plt.figure(figsize=(max(9.0, 4.2 * len(names)), 11.5), dpi=SAVE_DPI)
    gs = fig.add_gridspec(2, len(names), height_ratios=(1.0, 1.15), hspace=0.28, wspace=0.35)
    top = fig.add_subplot(gs[0, :])
    width = 0.12
    positions: list[dict[str, int]] = []
    for gi, g in enumerate(names):
        ranks = res[g]["ranks"].set_index("algorithm").loc[algs]
        order = ranks.sort_values(["mean_rank"]).index.tolist()
        positions.append({a: i for i, a in enumerate(order)})
        for a, i in positions[-1].items():
            y = n - 1 - i
            top.add_patch(plt.Rectangle((gi - width / 2, y + 0.08), width, 0.84, color=colors[a], lw=0))
            label = f"{i + 1}. {a} ({ranks.loc[a, 'mean_rank']:.2f})"
            if gi == len(names) - 1:
                top.text(gi + width / 2 + 0.03, y + 0.5, label, va="center", ha="left", fontsize=8)
            elif gi == 0:
                top.text(gi - width / 2 - 0.03, y + 0.5, label, va="center", ha="right", fontsize=8)
            else:
                top.text(gi, y + 0.5, f"{i + 1}", va="center", ha="center", fontsize=7, color="white")
    for gi in range(len(names) - 1):
        for a in algs:
            y0 = n - 1 - positions[gi][a]
            y1 = n - 1 - positions[gi + 1][a]
            _ribbon(top, gi + width / 2, (y0 + 0.08, y0 + 0.92), gi + 1 - width / 2, (y1 + 0.08, y1 + 0.92),
                    colors[a], alpha=0.85 if a == REFERENCE else 0.35)
    top.set_xlim(-0.9, len(names) - 0.1)
    top.set_ylim(-0.2, n + 0.2)
    top.set_xticks(range(len(names)))
    top.set_xticklabels(names)
    top.set_yticks([])
    for side in ("left", "right", "top", "bottom"):
        top.spines[side].set_visible(False)
    top.tick_params(axis="x", length=0)
    top.set_title("overall Friedman rank (mean rank over the functions)", fontsize=10)
    for gi, g in enumerate(names):
        ax = fig.add_subplot(gs[1, gi])
        per = res[g]["per_function"][algs]
        nf = len(per)
        nr = res[g]["per_function"].shape[1]
        counts = {a: np.bincount(np.floor(per[a].to_numpy()).astype(int) - 1, minlength=nr) for a in algs}
        gap = nf * 0.02
        by_rank = positions[gi]
        stacked = sorted(algs, key=lambda a: by_rank[a])
        left_y, y = {}, 0.0
        for a in reversed(stacked):
            left_y[a] = y
            y += nf + gap
        right_total = np.sum([counts[a] for a in algs], axis=0)
        right_y, y = {}, 0.0
        for r in reversed(range(nr)):
            right_y[r] = y
            y += right_total[r] + gap
        fill = {r: 0.0 for r in range(nr)}
        for a in algs:
            ax.add_patch(plt.Rectangle((-0.06, left_y[a]), 0.06, nf, color=colors[a], lw=0))
            ax.text(-0.09, left_y[a] + nf / 2, a, ha="right", va="center", fontsize=7)
            y_a = left_y[a]
            for r in range(nr):
                c = counts[a][r]
                if not c:
                    continue
                y_r = right_y[r] + fill[r]
                _ribbon(ax, 0.0, (y_a, y_a + c), 1.0, (y_r, y_r + c), colors[a],
                        alpha=0.8 if a == REFERENCE else 0.4)
                y_a += c
                fill[r] += c
        for r in range(nr):
            h = right_total[r]
            ax.add_patch(plt.Rectangle((1.0, right_y[r]), 0.06, max(h, 1e-9), color="0.35", lw=0))
            ax.text(1.09, right_y[r] + h / 2, f"rank {r + 1} ({int(right_total[r])})", ha="left", va="center",
                    fontsize=7)
        ax.set_xlim(-0.55, 1.5)
        ax.set_ylim(0, max(left_y[stacked[0]] + nf, y) + gap)
        ax.axis("off")
        ax.set_title(f"{g}: functions per rank", fontsize=9)
    fig.suptitle(title, fontsize=12)
    return fig


def radar(df: Any, problems: Sequence[str] | None = None, title: str = "Friedman rank per problem") -> Any:
    """Fig 22: every algorithm's Friedman rank (runs as blocks) on each problem, on a radar."""
    from . import stats

    plt = _plt()
    keys = _problems(df, problems)
    if len(keys) < 3:
        raise ValueError(f"a radar needs at least 3 problems, got {len(keys)}")
    algs = _order(df[df["problem"].isin(keys)]["algorithm"])
    ranks = {a: [] for a in algs}
    for k in keys:
        r = stats.friedman_runs(df, k).set_index("algorithm")["overall_rank"]
        for a in algs:
            ranks[a].append(float(r.get(a, np.nan)))
    angles = np.linspace(0, 2 * np.pi, len(keys), endpoint=False)
    fig = plt.figure(figsize=(9.0, 6.5), dpi=SAVE_DPI)
    ax = fig.add_subplot(111, polar=True)
    place(fig, 1, 1, left=0.6, right=2.4, top=0.9, bottom=0.5)
    colors = _colors(algs)
    for a in algs:
        v = np.array(ranks[a] + ranks[a][:1])
        ax.plot(np.append(angles, angles[0]), v, color=colors[a], lw=2.2 if a == REFERENCE else 1.2, label=a)
    ax.set_xticks(angles, [problem_info(k).func for k in keys], fontsize=9)
    ax.set_ylim(0, len(algs) + 0.5)
    ax.set_title(title + " (1 = best, centre)", pad=20)
    ax.legend(loc="upper left", bbox_to_anchor=(1.08, 1.0), fontsize=8, frameon=False)
    return fig


def _diag_runs(store: ResultStore, df: Any, *names: str) -> list[dict[int, np.ndarray]]:
    """Per name, the stored diagnostic of each run of ``df`` that has it (each run read once)."""
    found = store.diagnostics_of(df["id"], names)
    return [{rid: d[name] for rid, d in found.items() if name in d} for name in names]


def exploration(store: ResultStore, df: Any, algorithm: str = REFERENCE, problems: Sequence[str] | None = None) -> Any:
    """Fig 5: exploration and exploitation percentages (Eqs. 27-28) per iteration, median over runs."""
    keys = _problems(df, problems)
    sub = df[(df["algorithm"] == algorithm) & df["problem"].isin(keys)]
    xpl, xpt = _diag_runs(store, sub, "exploration", "exploitation")
    keys = [k for k in keys if any(int(i) in xpl for i in sub.loc[sub["problem"] == k, "id"])]
    if not keys:
        raise ValueError(f"no stored diagnostics for {algorithm}; run the grid with record_diagnostics")
    fig, axes = _grid(len(keys))
    for ax, k in zip(axes, keys):
        ids = [int(i) for i in sub.loc[sub["problem"] == k, "id"] if int(i) in xpl]
        for data, label, color in ((xpl, "exploration %", "#1f77b4"), (xpt, "exploitation %", "#ff7f0e")):
            length = min(len(data[i]) for i in ids)
            ax.plot(np.median([data[i][:length] for i in ids], axis=0), label=label, color=color, lw=1.5)
        ax.set_ylim(-2, 102)
        ax.set_title(k, fontsize=10, y=1.0)
        ax.grid(alpha=0.3)
    _label_outer(axes, "iteration", "%")
    fig.suptitle(f"{algorithm}: exploration vs exploitation (Eqs. 27-28)")
    _legend(fig, axes, 2)
    return fig


def diversity(store: ResultStore, df: Any, algorithms: Sequence[str] = (BASELINE, REFERENCE),
              problems: Sequence[str] | None = None) -> Any:
    """Fig 6: population diversity Div(t) (Eq. 29) per iteration, median over runs, per algorithm."""
    keys = _problems(df, problems)
    sub = df[df["algorithm"].isin(list(algorithms)) & df["problem"].isin(keys)]
    div, = _diag_runs(store, sub, "diversity")
    keys = [k for k in keys if any(int(i) in div for i in sub.loc[sub["problem"] == k, "id"])]
    if not keys:
        raise ValueError("no stored diversity; run the grid with record_diagnostics")
    colors = _colors(list(algorithms))
    fig, axes = _grid(len(keys))
    for ax, k in zip(axes, keys):
        allv = []
        for a in algorithms:
            ids = [int(i) for i in sub.loc[(sub["problem"] == k) & (sub["algorithm"] == a), "id"] if int(i) in div]
            if not ids:
                continue
            length = min(len(div[i]) for i in ids)
            med = np.median([div[i][:length] for i in ids], axis=0)
            ax.plot(med, label=a, color=colors[a], lw=1.5)
            allv.append(med)
        _log_if_decades(ax, np.concatenate(allv) if allv else np.array([]))
        ax.set_title(k, fontsize=10, y=1.0)
        ax.grid(alpha=0.3)
    _label_outer(axes, "iteration", "diversity Div(t)")
    fig.suptitle("Population diversity (Eq. 29)")
    _legend(fig, axes, len(algorithms))
    return fig


def qualitative(problems: Sequence[Any], algorithm: str = REFERENCE, *, pop_size: int = RUN_DEFAULTS["pop_size"], max_iter: int = 200,
                seed: int = 0, labels: Sequence[str] | None = None) -> Any:
    """Fig 4: per 2-D problem, its landscape, the search history, the mean fitness, the trajectory
    of the first individual's first coordinate and the convergence curve (one run, recorded)."""
    plt = _plt()
    if not problems:
        raise ValueError("qualitative() needs at least one 2-D problem")
    fig, axes = plt.subplots(len(problems), 5, figsize=(17, 3.1 * len(problems) + 0.3), squeeze=False, dpi=SAVE_DPI)
    for row, prob in enumerate(problems):
        if prob.dim != 2:
            raise ValueError(f"qualitative panels need 2-D problems, got dim {prob.dim} for {prob.name}")
        res = miso_cpp.minimize(prob, method=algorithm, pop_size=pop_size, max_iter=max_iter, seed=seed,
                                record_positions=True, record_diagnostics=True)
        h = res.history
        lo, hi = np.asarray(prob.lower), np.asarray(prob.upper)
        gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 120), np.linspace(lo[1], hi[1], 120))
        Z = np.asarray(prob.evaluate_batch(np.column_stack([gx.ravel(), gy.ravel()]))).reshape(gx.shape)
        opt = prob.optimum if prob.optimum is not None else float(Z.min())
        name = labels[row] if labels else prob.name
        a0, a1, a2, a3, a4 = axes[row]
        zshow = Z - opt + 1.0
        a0.contourf(gx, gy, np.log10(np.maximum(zshow, 1e-12)), levels=30, cmap="viridis")
        a0.set_title(f"{name}: landscape (log10 f - F* + 1)", fontsize=9, y=1.0)
        a1.contour(gx, gy, np.log10(np.maximum(zshow, 1e-12)), levels=15, cmap="Greys", linewidths=0.6)
        P = h["positions"]
        a1.scatter(P[:, :, 0].ravel(), P[:, :, 1].ravel(), s=2, c="#1f77b4", alpha=0.25)
        a1.scatter([res.x[0]], [res.x[1]], s=60, c="#d62728", marker="*", label="best")
        a1.set_xlim(lo[0], hi[0])
        a1.set_ylim(lo[1], hi[1])
        a1.set_title("search history", fontsize=9, y=1.0)
        a1.legend(fontsize=7, loc="upper right")
        mf = np.asarray(h["mean_fitness"]) - opt
        a2.plot(mf, color="#2ca02c")
        _log_if_decades(a2, mf)
        a2.set_title("mean fitness - F*", fontsize=9, y=1.0)
        a3.plot(P[:, 0, 0], color="#9467bd")
        a3.set_title("trajectory of x1 (1st individual)", fontsize=9, y=1.0)
        best = np.asarray(h["best"]) - opt
        a4.plot(best, color="#d62728")
        _log_if_decades(a4, best)
        a4.set_title("convergence (best f - F*)", fontsize=9, y=1.0)
        for ax in (a2, a3, a4):
            ax.set_xlabel("iteration", fontsize=8)
            ax.grid(alpha=0.3)
    fig.suptitle(f"{algorithm} on 2-D problems (seed {seed})")
    place(fig, len(problems), 5, left=0.5, right=0.15, top=0.6, bottom=0.45, wgap=0.55, hgap=0.65)
    return fig
