"""Figures of the UAV experiment: the terrain with its threats and the best paths (the paper's
Fig. 15), a top view with contours, and the convergence curves (Fig. 14).  Matplotlib, Agg backend;
every figure is saved as PNG and PDF."""

from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

from ..registry import REFERENCE
from .model import PathProblem
from .scenario import Scenario

__all__ = ["plot_paths_3d", "plot_top_view", "plot_convergence", "save_figures", "path_styles"]


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


# Distinct colours for the competitors; red is kept for MISO.
_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
           "#000000", "#7f7f7f", "#aec7e8", "#98df8a", "#c5b0d5", "#ffbb78", "#9edae5")
_DASHES = ("-", "--", "-.", ":")
_MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "h", "*", "p", "d", "H", "8")


def path_styles(names: Sequence[str]) -> Dict[str, dict]:
    """A distinct colour / line style / marker per algorithm; the reference method (MISO) is always the thick
    red line."""
    styles = {}
    k = 0
    for name in names:
        if name == REFERENCE:
            styles[name] = dict(color="#d62728", linestyle="-", linewidth=3.0, marker="o", zorder=10)
        else:
            styles[name] = dict(color=_COLORS[k % len(_COLORS)], linestyle=_DASHES[k % 4], linewidth=1.6,
                                marker=_MARKERS[k % len(_MARKERS)], zorder=5)
            k += 1
    return styles


def _outline(width: float):
    """A white halo so a path stays visible over any terrain colour."""
    import matplotlib.patheffects as pe

    return [pe.Stroke(linewidth=width + 2.0, foreground="white"), pe.Normal()]


def _grid(scenario: Scenario, step: float):
    problem = PathProblem(scenario)
    sx, sy = scenario.map_size
    X, Y = np.meshgrid(np.linspace(0.0, sx, int(round(sx / step)) + 1), np.linspace(0.0, sy, int(round(sy / step)) + 1))
    return X, Y, problem.ground(X, Y)


def _label(name: str, cost: float) -> str:
    return f"{name} ({cost:.3f})" if cost < 1e30 else f"{name} (infeasible)"


def plot_paths_3d(scenario: Scenario, paths: Mapping[str, np.ndarray], costs: Optional[Mapping[str, float]] = None,
                  nodes: Optional[Mapping[str, np.ndarray]] = None, title: str = "", ax=None, step: float = 2.5):
    """Terrain surface, threat cylinders, start/end and one path per algorithm, in 3-D."""
    plt = _plt()
    from matplotlib.lines import Line2D

    if ax is None:
        fig = plt.figure(figsize=(13, 8.5))
        ax = fig.add_subplot(projection="3d", computed_zorder=False)
    X, Y, Z = _grid(scenario, step)
    ax.plot_surface(X, Y, Z, cmap="terrain", linewidth=0, antialiased=True, alpha=0.45, rstride=1, cstride=1, zorder=1)
    zmax = max(float(Z.max()), max((float(p[:, 2].max()) for p in paths.values()), default=0.0), scenario.threat_plot_height)
    theta = np.linspace(0, 2 * np.pi, 60)
    for tx, ty, r in scenario.threats:
        height = max(scenario.threat_plot_height, zmax)  # the cylinder has no top: draw it past the paths
        th, hz = np.meshgrid(theta, np.linspace(0, height, 2))
        ax.plot_surface(tx + r * np.cos(th), ty + r * np.sin(th), hz, color="#7f7f7f", alpha=0.25, linewidth=0, zorder=2)
        ax.plot(tx + r * np.cos(theta), ty + r * np.sin(theta), np.zeros_like(theta), color="#404040", lw=1.2)
    styles = path_styles(list(paths))
    handles = []
    for name, p in paths.items():
        st = styles[name]
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=st["color"], linestyle=st["linestyle"], linewidth=st["linewidth"], zorder=st["zorder"])
        if nodes is not None and name in nodes:
            n = nodes[name]
            ax.scatter(n[1:-1, 0], n[1:-1, 1], n[1:-1, 2], color=st["color"], marker=st["marker"], s=30, depthshade=False, zorder=st["zorder"])
        label = _label(name, costs[name]) if costs and name in costs else name
        handles.append(Line2D([0], [0], color=st["color"], linestyle=st["linestyle"], linewidth=st["linewidth"], marker=st["marker"], label=label))
    s, e = scenario.start, scenario.end
    ax.scatter(*s, color="black", marker="o", s=70, depthshade=False, zorder=20)
    ax.scatter(*e, color="black", marker="*", s=140, depthshade=False, zorder=20)
    ax.text(s[0], s[1], s[2] + 6, "Start", fontsize=11)
    ax.text(e[0], e[1], e[2] + 6, "End", fontsize=11)
    handles.append(Line2D([0], [0], color="#7f7f7f", linewidth=8, alpha=0.4, label="threat cylinder"))
    ax.set_xlabel("X")
    ax.set_ylabel("Y")
    ax.set_zlabel("Z (altitude)")
    ax.set_xlim(0, scenario.map_size[0])
    ax.set_ylim(0, scenario.map_size[1])
    ax.set_zlim(0, zmax * 1.05)
    ax.view_init(elev=38, azim=-125)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 0.95), fontsize=9, framealpha=0.9)
    if title:
        ax.set_title(title)
    return ax


def plot_top_view(scenario: Scenario, paths: Mapping[str, np.ndarray], costs: Optional[Mapping[str, float]] = None,
                  nodes: Optional[Mapping[str, np.ndarray]] = None, title: str = "", ax=None, step: float = 1.0):
    """Terrain contours seen from above, the threat discs and every path's ground track."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(12, 8))
    X, Y, Z = _grid(scenario, step)
    cf = ax.contourf(X, Y, Z, levels=24, cmap="terrain")
    ax.contour(X, Y, Z, levels=12, colors="k", linewidths=0.3, alpha=0.5)
    ax.figure.colorbar(cf, ax=ax, label="ground height", shrink=0.85)
    for tx, ty, r in scenario.threats:
        ax.add_patch(plt.Circle((tx, ty), r, facecolor="#7f7f7f", alpha=0.45, edgecolor="k", hatch="//", label="threat"))
    styles = path_styles(list(paths))
    for name, p in paths.items():
        st = styles[name]
        label = _label(name, costs[name]) if costs and name in costs else name
        ax.plot(p[:, 0], p[:, 1], color=st["color"], linestyle=st["linestyle"], linewidth=st["linewidth"], label=label,
                zorder=st["zorder"], path_effects=_outline(st["linewidth"]))
        if nodes is not None and name in nodes:
            n = nodes[name]
            ax.plot(n[1:-1, 0], n[1:-1, 1], linestyle="none", marker=st["marker"], color=st["color"], markeredgecolor="k", zorder=st["zorder"])
    ax.plot(*scenario.start[:2], "ko", ms=9)
    ax.plot(*scenario.end[:2], "k*", ms=14)
    ax.annotate("Start", scenario.start[:2], textcoords="offset points", xytext=(8, 4))
    ax.annotate("End", scenario.end[:2], textcoords="offset points", xytext=(-30, -14))
    pad = 0.03 * max(scenario.map_size)
    ax.set_xlim(-pad, scenario.map_size[0] + pad)
    ax.set_ylim(-pad, scenario.map_size[1] + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("X")
    ax.set_ylabel("Y")
    ax.legend(loc="upper left", bbox_to_anchor=(1.25, 1.0), fontsize=9, framealpha=0.9)
    if title:
        ax.set_title(title)
    return ax


def plot_convergence(curves: Mapping[str, np.ndarray], title: str = "", ax=None, statistic: str = "median"):
    """Best cost so far against the iteration, the ``statistic`` ("median" or "mean") over the runs
    of each algorithm; the y axis is logarithmic.  Iterations where that statistic is still the
    death penalty (no feasible path yet) are left out rather than squashing the axis to 1e33."""
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 6))
    styles = path_styles(list(curves))
    for name, c in curves.items():
        c = np.atleast_2d(np.asarray(c, dtype=float))
        y = np.median(c, axis=0) if statistic == "median" else np.mean(c, axis=0)
        y = np.where(y < 1e30, y, np.nan)  # death-penalised (no feasible path yet): not drawn
        st = styles[name]
        ax.plot(np.arange(1, y.size + 1), y, color=st["color"], linestyle=st["linestyle"], linewidth=st["linewidth"], label=f"{name} ({y[-1]:.2f})")
    ax.set_yscale("log")
    ax.set_xlabel("Iteration")
    ax.set_ylabel(f"{statistic} best cost so far")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    if title:
        ax.set_title(title)
    return ax


def save_figures(table, out: str | Path, stem: str = "uav", grid_step: Optional[float] = None) -> List[Path]:
    """Fig. 15 (3-D paths), the top view and Fig. 14 (convergence) of a `Table17`, PNG and PDF.
    ``grid_step`` coarsens the terrain grid (default 2.5 in 3-D, 1 in the top view)."""
    plt = _plt()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sc = table.scenario
    problem = PathProblem(sc)
    paths, nodes, costs = {}, {}, {}
    for m, res in table.results.items():
        x = res.x[res.best_run]
        paths[m] = problem.path(x)
        nodes[m] = problem.control_points(x)
        costs[m] = float(res.best[res.best_run])
    cfg = table.config
    what = f"{cfg.get('runs')} runs, N = {cfg.get('pop')}, T = {cfg.get('iters')}, {cfg.get('init')} start"
    written = []

    def save(fig, name):
        for ext in ("png", "pdf"):
            p = out / f"{stem}_{name}.{ext}"
            fig.savefig(p, dpi=150 if ext == "png" else None, bbox_inches="tight")
            written.append(p)
        plt.close(fig)

    fig = plt.figure(figsize=(13, 8.5))
    plot_paths_3d(sc, paths, costs, nodes, title=f"Best path of each algorithm ({what})",
                  ax=fig.add_subplot(projection="3d", computed_zorder=False), step=grid_step or 2.5)
    save(fig, "paths_3d")
    fig, ax = plt.subplots(figsize=(12, 8))
    plot_top_view(sc, paths, costs, nodes, title=f"Top view: terrain, threat and best paths ({what})", ax=ax,
                  step=grid_step or 1.0)
    save(fig, "top_view")
    # Best paths often coincide (many algorithms reach 228.57): one small panel per algorithm.
    k = len(paths)
    cols = min(4, k)
    rows_ = -(-k // cols)
    fig, axes = plt.subplots(rows_, cols, figsize=(4.2 * cols, 4.0 * rows_), squeeze=False)
    X, Y, Z = _grid(sc, grid_step or 2.0)
    styles = path_styles(list(paths))
    for ax, (m, p) in zip(axes.ravel(), paths.items()):
        ax.contourf(X, Y, Z, levels=16, cmap="terrain")
        for tx, ty, r in sc.threats:
            ax.add_patch(plt.Circle((tx, ty), r, facecolor="#7f7f7f", alpha=0.5, edgecolor="k", hatch="//"))
        ax.plot(p[:, 0], p[:, 1], color=styles[m]["color"], linewidth=2.5, path_effects=_outline(2.5))
        ax.plot(nodes[m][1:-1, 0], nodes[m][1:-1, 1], "o", color=styles[m]["color"], markeredgecolor="k")
        ax.plot(*sc.start[:2], "ko")
        ax.plot(*sc.end[:2], "k*", ms=12)
        ax.set_title(_label(m, costs[m]), fontsize=11)
        ax.set_aspect("equal")
        ax.set_xlim(0, sc.map_size[0])
        ax.set_ylim(0, sc.map_size[1])
    for ax in axes.ravel()[k:]:
        ax.axis("off")
    fig.suptitle(f"Best path of each algorithm, top view ({what})")
    fig.tight_layout()
    save(fig, "paths_grid")
    fig, ax = plt.subplots(figsize=(9, 6))
    plot_convergence({m: r.curves for m, r in table.results.items()}, title=f"Convergence on the UAV problem ({what})", ax=ax)
    save(fig, "convergence")
    return written
