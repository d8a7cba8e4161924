"""``reproduce --sota``: MISO and the paper's best methods against the state of the art, at fair budgets.

The paper compares MISO with ten metaphor-based algorithms at equal *iterations* (N = 30, T = 500), so
the methods spend different numbers of evaluations (SO 15 030, AO 30 000, ...). This experiment adds the
methods the field actually uses — L-SHADE, jSO, CMA-ES (IPOP) and NLopt's global methods — and runs
every method under three protocols:

``paper``
    N = 30, T = 500 iterations, each method spending what its own loop spends;
``equal``
    every method exactly 15 030 evaluations (SO's and MISO's cost under the paper's protocol);
``competition``
    the competitions' own budgets, as each suite states them (``Suite.competition_budget``): CEC2017
    10 000·D, CEC2022 200 000 (D = 10) and 1 000 000 (D = 20).

Each (protocol, suite, D) is one :class:`~miso_cpp.experiments.reproduce.Plan` with its own results store
under ``out/<protocol>/<suite>_d<D>/`` (so tables never mix budgets), reproduced with the common pipeline.
The ranking table (Friedman mean rank of every method in every block) and the figures that compare the
blocks (convergence against evaluations, ECDF of reached targets in the COCO style) are written to ``out``.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import miso_cpp

from .. import registry
from .grid import BASE_SEED
from .reproduce import Plan
from .suites import get_suite

__all__ = ["PAPER_BEST", "PROTOCOLS", "SOTA_ALGORITHMS", "SotaBlock", "parse_blocks", "sota_algorithms",
           "sota_blocks", "reproduce_sota"]

#: MISO, SO and the paper's best competitors (its Table 15 and ours: CSA, AVOA, GWO).
PAPER_BEST = registry.PAPER_BEST
#: The state-of-the-art methods of the core.
SOTA_ALGORITHMS = registry.SOTA_ALGORITHMS
#: Budget protocols, in the order the tables show them.
PROTOCOLS = ("paper", "equal", "competition")
#: The evaluations every method gets under ``equal``: SO's and MISO's N (T + 1) at N = 30, T = 500.
EQUAL_EVALS = registry.RUN_DEFAULTS["pop_size"] * (registry.RUN_DEFAULTS["max_iter"] + 1)


def sota_algorithms() -> list[str]:
    """The methods compared: :data:`PAPER_BEST`, :data:`SOTA_ALGORITHMS` and the registry's NLopt methods
    (those of them this build has)."""
    names = miso_cpp.method_names()
    wanted = list(PAPER_BEST) + list(SOTA_ALGORITHMS) + [n for n in names if n.startswith("nlopt:")]
    return [a for a in dict.fromkeys(wanted) if a in names]


@dataclasses.dataclass(frozen=True)
class SotaBlock:
    """One (protocol, suite, D) block: its label, problem spec and budget."""

    protocol: str
    suite: str
    dim: int

    @property
    def label(self) -> str:
        return f"{self.protocol} {self.suite} D={self.dim}"

    @property
    def directory(self) -> str:
        return f"{self.protocol}/{self.suite}_d{self.dim}"

    @property
    def spec(self) -> str:
        return f"{self.suite}:all:{self.dim}"

    def budget(self) -> dict[str, int]:
        if self.protocol == "paper":
            return {"pop_size": 30, "max_iter": 500, "max_evals": 0}
        if self.protocol == "equal":
            return {"pop_size": 30, "max_iter": 0, "max_evals": EQUAL_EVALS}
        if self.protocol == "competition":
            return {"pop_size": 30, "max_iter": 0, "max_evals": get_suite(self.suite).competition_budget(self.dim)}
        raise ValueError(f"unknown protocol {self.protocol!r}; expected one of {', '.join(PROTOCOLS)}")

    def plan(self, algorithms: Sequence[str], runs: int, base_seed: int) -> Plan:
        b = self.budget()
        return Plan(f"sota {self.label}", [(list(algorithms), [self.spec])], runs, pop_size=b["pop_size"],
                    max_iter=b["max_iter"], max_evals=b["max_evals"], base_seed=base_seed,
                    record_diagnostics=False)


def sota_blocks(quick: bool) -> list[SotaBlock]:
    """The quick variant: CEC2017 and CEC2022 at D = 10 under the equal-evaluations protocol (the
    competitions' budgets are 7 to 13 times larger: the full variant). The full variant: CEC2017
    D = 10, 30, 50 and CEC2022 D = 10, 20 under all three protocols."""
    if quick:
        suites = [("cec2017", 10), ("cec2022", 10)]
        protocols: Sequence[str] = ("equal",)
    else:
        suites = [("cec2017", 10), ("cec2017", 30), ("cec2017", 50), ("cec2022", 10), ("cec2022", 20)]
        protocols = PROTOCOLS
    return [SotaBlock(p, s, d) for p in protocols for s, d in suites]


def parse_blocks(text: str) -> list[SotaBlock]:
    """Blocks named as their directories, comma-separated: ``competition/cec2017_d10,equal/cec2022_d20``.

    A name may leave out the suite and dimension (``competition``: every block of that protocol in the
    full variant) or the protocol (``cec2017_d30``: that suite and dimension under every protocol).
    Raises ValueError naming the first name no block of the full variant matches."""
    every = sota_blocks(quick=False)
    chosen: list[SotaBlock] = []
    names = [t.strip() for t in text.split(",") if t.strip()]
    if not names:
        raise ValueError(f"no block named in {text!r}; blocks: {', '.join(b.directory for b in every)}")
    for name in names:
        hit = [b for b in every if name in (b.directory, b.protocol, f"{b.suite}_d{b.dim}")]
        if not hit:
            raise ValueError(f"unknown block {name!r}; blocks are PROTOCOL/SUITE_dD of "
                             f"{', '.join(b.directory for b in every)} (or a protocol, or SUITE_dD alone)")
        chosen += [b for b in hit if b not in chosen]
    return chosen


def ranking_table(frames: dict[str, Any]) -> Any:
    """Friedman mean rank (over the functions, on the mean error) of every method in every block.

    ``frames`` maps a block label to its runs. Rows are the methods, ordered by their mean over the
    blocks; a last column holds that mean. A block ranks the methods with runs on all its functions;
    a ValueError when no block has 2 such methods (there is nothing to rank)."""
    import pandas as pd

    from . import stats

    cols = {}
    for label, df in frames.items():
        ranked = stats.friedman(df)
        if not ranked:
            continue
        (_, res), = ranked.items()
        cols[label] = res["ranks"].set_index("algorithm")["mean_rank"]
    if not cols:
        raise ValueError(f"no block could be ranked ({', '.join(frames) or 'no blocks'}): a ranking needs at least 2 "
                         "methods with a finite mean error on every function of a block")
    table = pd.DataFrame(cols)
    table["mean"] = table.mean(axis=1)
    table = table.sort_values("mean")
    table.index.name = "algorithm"
    return table


def reproduce_sota(quick: bool, out_dir: str | Path, *, runs: int | None = None, base_seed: int = BASE_SEED,
                   algorithms: Sequence[str] | None = None, blocks: Sequence[SotaBlock] | None = None,
                   executor: str = "auto", workers: int | None = None, scheduler: str | None = None,
                   progress: bool = True, figures: bool = True, formats: Sequence[str] = ("png", "pdf"),
                   stream: Any = None) -> dict[str, Any]:
    """Runs every block into its own store under ``out_dir`` (resuming), prints each block's tables and the
    ranking table, and writes the comparison figures. Returns the ranking table and the wall time."""
    from . import plots, tables
    from .reproduce import reproduce
    from .store import ResultStore

    stream = stream or sys.stdout
    algs = list(algorithms) if algorithms else sota_algorithms()
    if len(set(algs)) < 2:
        raise ValueError(f"a ranking compares methods: give at least 2, got {len(set(algs))} "
                         f"({', '.join(dict.fromkeys(algs)) or 'none'})")
    blocks = list(blocks) if blocks else sota_blocks(quick)
    runs = runs if runs is not None else (3 if quick else 30)
    out = Path(out_dir)
    plans = [(b, b.plan(algs, runs, base_seed)) for b in blocks]
    # Every plan's tasks are built (and so every name and spec checked) before the first run.
    for _, plan in plans:
        plan.tasks()
    start = time.perf_counter()
    frames: dict[str, Any] = {}
    stores: dict[str, Path] = {}
    for block, plan in plans:
        print(f"\n## {block.label}\n", file=stream, flush=True)
        reproduce(plan, out / block.directory, executor=executor, workers=workers, scheduler=scheduler,
                  progress=progress, figures=False, formats=formats, reference=registry.REFERENCE, stream=stream,
                  paper_comparison=False)
        with ResultStore(out / block.directory / "runs.sqlite") as store:
            frames[block.label] = store.runs()
        stores[block.label] = out / block.directory / "runs.sqlite"
    wall = time.perf_counter() - start
    ranking = ranking_table(frames)
    table = tables.Table("sota_ranking", "Friedman mean rank per block (lower is better)",
                         ranking.apply(lambda col: col.map(lambda v: f"{v:.2f}" if v == v else "-")),
                         note=f"{runs} runs per method and function, base seed {base_seed}; "
                              f"measured wall time {wall:.0f} s")
    print("\n" + table.to_markdown(), file=stream)
    table.write(out)
    files: list[Path] = []
    if figures:
        for label, path in stores.items():
            with ResultStore(path) as store:
                df = frames[label]
                slug = label.replace(" ", "_").replace("=", "")
                files += plots.save(plots.ecdf_targets(store, df, title=f"ECDF of targets, {label}"),
                                    out / "figures", f"ecdf_{slug}", formats)
                files += plots.save(plots.convergence_evaluations(store, df, title=f"Convergence, {label}"),
                                    out / "figures", f"convergence_{slug}", formats)
        print(f"figures: {len(files)} files in {out / 'figures'}", file=stream)
    (out / "wall_time.txt").write_text(f"reproduce --sota {'--quick' if quick else '--full'}: {wall:.1f} s "
                                      f"for {len(blocks)} blocks ({', '.join(b.directory for b in blocks)}) x "
                                      f"{len(algs)} methods x {runs} runs\n")
    return {"ranking": ranking, "wall_time": wall, "figures": files}
