"""Stored runs in the formats of the field's analysis tools: IOHprofiler's (IOHanalyzer, iohinspector) and
COCO's (cocopp).

Both formats describe a run by when (in evaluations) its best-so-far value reached which precision
f - f*; a store holds, per run, the best-so-far f at the end of each iteration (``curves``) and the
problem's f*. The mapping, and what it cannot carry, is in docs/integrations/export.md. In short:

- one *algorithm* is one configuration of the store (algorithm, parameters, population, budget,
  constraint handling); its label is the algorithm's name, with the settings that tell apart two
  configurations of the same algorithm appended;
- one *problem* is (suite, function, dimension); CEC functions keep their number (F7 -> 7), others are
  numbered in sorted order within their suite; every run is instance 1 (the store's runs repeat one
  problem instance);
- a row is written at the first evaluation (where nothing is known yet unless the curve starts at
  evaluation 1: the precision written is NOT_YET_KNOWN, finite because cocopp cannot step its targets
  down from infinity) and at the end of every iteration whose best-so-far improved, and
  at the run's last evaluation. An improvement is credited at the end of its iteration: every hit time
  written is an upper bound of the true one, by less than one iteration's evaluations.
"""

from __future__ import annotations

import json
import re
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_ioh", "write_coco", "EXPORT_FORMATS", "NOT_YET_KNOWN"]

#: The precision written at evaluation 1 when the store's curve starts later (after the first
#: iteration): above every target either tool uses, so no target counts as reached before the first
#: stored iteration ends.
NOT_YET_KNOWN = 1e300

# The settings that make two runs of one algorithm different configurations (the store's key without
# the problem and the run).
_CONFIG_FIELDS = ("params", "pop_size", "max_iter", "max_evals", "constraint_handling")
_CONFIG_SHORT = {"pop_size": "N", "max_iter": "T", "max_evals": "FE", "constraint_handling": "ch"}


def _version() -> str:
    from .. import __version__

    return str(__version__)


def _runs_with_optimum(store: Any) -> tuple[Any, list[str]]:
    """The runs whose problem has a known f* (the formats need precisions), and the problems without one."""
    df = store.runs()
    if df.empty:
        raise ValueError(f"results store {store.path} holds no runs to export")
    unknown = df["optimum"].isna()
    skipped = sorted(df.loc[unknown, "problem"].unique())
    df = df.loc[~unknown]
    if df.empty:
        raise ValueError(f"no run of {store.path} has a problem with a known optimum f* (the precision f - f* "
                         f"is what both formats store); problems without one: {', '.join(skipped)}")
    return df, skipped


def _labels(df: Any) -> dict[tuple, str]:
    """One label per configuration: the algorithm's name, plus the settings that differ when one
    algorithm has several configurations in the store."""
    configs = df[["algorithm", *_CONFIG_FIELDS]].drop_duplicates()
    out: dict[tuple, str] = {}
    for alg, group in configs.groupby("algorithm", sort=True):
        varying = [c for c in _CONFIG_FIELDS if group[c].nunique() > 1]
        for row in group.itertuples(index=False):
            key = tuple(row)
            parts = []
            for c in varying:
                v = getattr(row, c)
                if c == "params":
                    parts.append(",".join(f"{k}={v2}" for k, v2 in sorted(json.loads(v).items())) or "defaults")
                else:
                    parts.append(f"{_CONFIG_SHORT[c]}={v}")
            label = alg if not parts else f"{alg}_{'_'.join(parts)}"
            out[key] = re.sub(r"[^A-Za-z0-9_.=,+-]", "-", label)
    return out


def _function_ids(df: Any) -> dict[tuple[str, str], int]:
    """(suite, func) -> function number: CEC's F<k> keep k, other suites number their functions in order."""
    out: dict[tuple[str, str], int] = {}
    for suite, group in df.groupby("suite", sort=True):
        names = sorted(group["func"].unique())
        numbered = {n: int(m.group(1)) for n in names if (m := re.fullmatch(r"[Ff](\d+)", n))}
        if len(numbered) == len(names):
            out.update({(suite, n): k for n, k in numbered.items()})
        else:
            out.update({(suite, n): i for i, n in enumerate(names, 1)})
    return out


def _trajectory(nfev: np.ndarray, best: np.ndarray, optimum: float, total: int,
                every: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(evaluations, best-so-far precision) rows of one run: evaluation 1, each stored iteration (``every``)
    or each one that improved, the last evaluation."""
    ev = np.asarray(nfev, dtype=np.int64)
    if len(ev) == 0:
        raise ValueError("a stored run has an empty convergence curve")
    pr = np.minimum.accumulate(np.asarray(best, dtype=float) - optimum)
    if not every:
        keep = np.ones(len(pr), dtype=bool)
        keep[1:] = pr[1:] < pr[:-1]
        ev, pr = ev[keep], pr[keep]
    if ev[0] != 1:
        ev, pr = np.concatenate(([1], ev)), np.concatenate(([NOT_YET_KNOWN], pr))
    if ev[-1] < total:
        ev, pr = np.concatenate((ev, [total])), np.concatenate((pr, [pr[-1]]))
    return ev, pr


def _groups(store: Any) -> tuple[Any, dict, dict]:
    df, skipped = _runs_with_optimum(store)
    if skipped:
        warnings.warn(f"export leaves out the runs of problems without a known optimum f*: {', '.join(skipped)}",
                      stacklevel=3)
    labels = _labels(df)
    df = df.assign(label=[labels[tuple(r)] for r in df[["algorithm", *_CONFIG_FIELDS]].itertuples(index=False)])
    fids = _function_ids(df)
    return df, store.curves(df["id"]), fids


def check_dir(root: str | Path) -> Path:
    """``root`` if it can be an export directory (absent, or an empty directory); a ValueError otherwise."""
    root = Path(root)
    if root.exists() and not root.is_dir():
        raise ValueError(f"export directory {root} is a file")
    if root.is_dir() and any(root.iterdir()):
        raise ValueError(f"export directory {root} is not empty (the tools read every file under it)")
    return root


def _open_dir(root: str | Path) -> Path:
    root = check_dir(root)
    try:
        root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"cannot create export directory {root}: {exc.strerror or exc}") from None
    return root


def write_ioh(store: Any, root: str | Path) -> list[Path]:
    """IOHprofiler's format (what IOHanalyzer and iohinspector load) under ``root``: one folder per
    algorithm, in it one ``IOHprofiler_f<id>_<name>.json`` per function and a
    ``data_f<id>_<name>/IOHprofiler_f<id>_DIM<D>.dat`` per dimension (columns ``evaluations raw_y``,
    raw_y being the precision f - f* as ioh's logger writes it). Returns the JSON files written."""
    root = _open_dir(root)
    df, curves, fids = _groups(store)
    version = _version()
    written: list[Path] = []
    for (label, suite, func), g in df.groupby(["label", "suite", "func"], sort=True):
        fid = fids[(suite, func)]
        name = re.sub(r"[^A-Za-z0-9_.-]", "-", f"{suite}_{func}")
        folder = root / label
        scenarios = []
        for dim, gd in g.groupby("dim", sort=True):
            rel = f"data_f{fid}_{name}/IOHprofiler_f{fid}_DIM{int(dim)}.dat"
            path = folder / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            runs = []
            with open(path, "w", encoding="ascii") as fh:
                for r in gd.itertuples(index=False):
                    ev, pr = _trajectory(*curves[r.id], r.optimum, int(r.nfev))
                    fh.write("evaluations raw_y\n")
                    fh.writelines(f"{e} {p:.10e}\n" for e, p in zip(ev.tolist(), pr.tolist()))
                    i = int(np.argmin(pr))
                    runs.append({"instance": 1, "evals": int(r.nfev),
                                 "best": {"evals": int(ev[i]), "y": float(pr[i]), "x": [float(v) for v in r.x]}})
            scenarios.append({"dimension": int(dim), "path": rel, "runs": runs})
        first = g.iloc[0]
        info = {
            "version": "0.3.18",  # the IOH JSON layout this follows (what ioh >= 0.3.18 writes)
            "suite": suite,
            "function_id": fid,
            "function_name": name,
            "maximization": False,
            "algorithm": {"name": label, "info": f"miso_cpp {version} {first.algorithm} {first.params}"},
            "experiment_attributes": [{"pop_size": str(first.pop_size)}, {"max_evals": str(first.max_evals)},
                                      {"constraint_handling": first.constraint_handling}],
            "attributes": ["evaluations", "raw_y"],
            "scenarios": scenarios,
        }
        js = folder / f"IOHprofiler_f{fid}_{name}.json"
        js.write_text(json.dumps(info, indent=1) + "\n", encoding="ascii")
        written.append(js)
    return written


_COCO_HEADER = ("% f evaluations | g evaluations | best noise-free fitness - Fopt ({fopt:.12e}) + sum g_i+ | "
                "measured fitness | best measured fitness or single-digit g-values\n")


def write_coco(store: Any, root: str | Path) -> list[Path]:
    """COCO's format (what cocopp post-processes) under ``root/<suite>``: one folder per algorithm (a suite
    apart, since cocopp identifies a problem by function number and dimension only), in it one
    ``<suite>exp_f<id>.info`` per function (a header line per dimension naming the runs' final
    evaluations and precisions) and ``data_f<id>/<suite>exp_f<id>_DIM<D>.dat`` (rows at improvements)
    and ``.tdat`` (rows at every stored iteration), each row ``evaluations 0 precision f best-f``.
    The header names suite 'bbob', the testbed cocopp needs to read a single-objective file: its
    targets 1e2..1e-8 apply to any precision. Returns the .info files written."""
    root = _open_dir(root)
    df, curves, fids = _groups(store)
    version = _version()
    written: list[Path] = []
    for (label, suite, func), g in df.groupby(["label", "suite", "func"], sort=True):
        fid = fids[(suite, func)]
        prefix = re.sub(r"[^A-Za-z0-9_-]", "-", f"{suite}exp")
        folder = root / re.sub(r"[^A-Za-z0-9_.-]", "-", suite) / label
        (folder / f"data_f{fid}").mkdir(parents=True, exist_ok=True)
        lines = []
        for dim, gd in g.groupby("dim", sort=True):
            rel = f"data_f{fid}/{prefix}_f{fid}_DIM{int(dim)}"
            finals = []
            with open(folder / f"{rel}.dat", "w", encoding="ascii") as dat, \
                    open(folder / f"{rel}.tdat", "w", encoding="ascii") as tdat:
                for r in gd.itertuples(index=False):
                    nfev, best = curves[r.id]
                    header = _COCO_HEADER.format(fopt=r.optimum)
                    ev, pr = _trajectory(nfev, best, r.optimum, int(r.nfev))
                    dat.write(header)
                    dat.writelines(_coco_row(e, p, r.optimum) for e, p in zip(ev.tolist(), pr.tolist()))
                    tev, tpr = _trajectory(nfev, best, r.optimum, int(r.nfev), every=True)
                    tdat.write(header)
                    tdat.writelines(_coco_row(e, p, r.optimum) for e, p in zip(tev.tolist(), tpr.tolist()))
                    finals.append(f"1:{int(r.nfev)}|{pr[-1]:.1e}")
            lines.append(f"suite = 'bbob', funcId = {fid}, DIM = {int(dim)}, Precision = 1.000e-08, "
                         f"algId = '{label}', coco_version = 'miso_cpp {version}', logger = 'bbob', "
                         f"data_format = 'bbob-new2', settings = 'problem {suite}:{func}'\n"
                         f"% exported from a miso_cpp results store ({suite} {func}, D = {int(dim)})\n"
                         f"{rel}.dat, {', '.join(finals)}")
        info = folder / f"{prefix}_f{fid}.info"
        info.write_text("\n".join(lines) + "\n", encoding="ascii")
        written.append(info)
    return written


def _coco_row(e: int, p: float, optimum: float) -> str:
    f = p + optimum
    return f"{e} 0 {p:+.9e} {f:+.9e} {f:+.9e}\n"


#: ``export`` formats that write a directory: name -> writer(store, root).
EXPORT_FORMATS: dict[str, Callable[[Any, str | Path], list[Path]]] = {"ioh": write_ioh, "coco": write_coco}
