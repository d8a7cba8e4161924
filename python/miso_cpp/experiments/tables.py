"""The paper's tables from stored runs, in Markdown, CSV and LaTeX.

============================  ==========================================================
paper                         function here
============================  ==========================================================
Tables 4-8 (Ave/Std, W|T|L)   :func:`results_table` (one per suite and dimension)
Tables 9-13 (p-values)        :func:`pvalue_table`
Table 14 (+/=/- counts)       :func:`counts_table`
Table 15 (Friedman ranks)     :func:`friedman_table`
Table 16 (SO vs MISO time)    :func:`time_table`
Tables 17-23 (per problem)    :func:`application_table`
============================  ==========================================================

:func:`build_report` makes all that apply to the stored runs; :func:`paper_comparison` puts
our values next to the paper's (the CSV transcriptions shipped in ``miso_cpp/data/paper``).
"""

from __future__ import annotations

import dataclasses
import math
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import registry
from . import stats
from .grid import PAPER_BUDGET, problem_info
from .suites import is_application, reference_tables, suite_names

__all__ = [
    "PAPER_TABLES",
    "TERMINAL_WIDTH",
    "Table",
    "application_table",
    "build_report",
    "counts_table",
    "friedman_table",
    "paper_comparison",
    "pvalue_table",
    "results_table",
    "time_table",
]

def __getattr__(name: str) -> Any:
    # PAPER_TABLES: the paper's table numbers, as the suites declare them (group or func -> number,
    # or (results, p-values) per CEC group).
    if name == "PAPER_TABLES":
        return reference_tables()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: The paper's column order (Tables 4-23); algorithms not listed follow in registry order.
PAPER_ORDER = registry.PAPER_ORDER


def fmt(v: Any) -> str:
    """Numbers as the paper prints them (4 decimals in scientific notation); strings unchanged."""
    if isinstance(v, str):
        return v
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if math.isinf(v):
        return "Inf" if v > 0 else "-Inf"
    return f"{float(v):.4E}"


@dataclasses.dataclass
class Table:
    """A table: ``cells`` (a DataFrame of numbers or strings), ``bold`` (same shape, bool)."""

    name: str
    title: str
    cells: Any
    bold: Any = None
    note: str = ""

    def _bold(self, i: int, j: int) -> bool:
        return bool(self.bold is not None and self.bold.iat[i, j])

    def _header(self) -> list[str]:
        idx = self.cells.index.names
        return [" / ".join(str(n) for n in idx if n) or ""] + [str(c) for c in self.cells.columns]

    def _index_cells(self, i: int) -> str:
        key = self.cells.index[i]
        return " ".join(str(k) for k in key) if isinstance(key, tuple) else str(key)

    def _markdown_cells(self) -> tuple[list[str], list[list[str]]]:
        """The header and the rows as escaped Markdown cell texts (index first)."""
        def esc(s: str) -> str:
            return s.replace("|", "\\|")

        head = [esc(h) for h in self._header()]
        rows = []
        for i in range(len(self.cells)):
            row = [esc(self._index_cells(i))]
            for j in range(self.cells.shape[1]):
                s = esc(fmt(self.cells.iat[i, j]))
                row.append(f"**{s}**" if self._bold(i, j) else s)
            rows.append(row)
        return head, rows

    def to_markdown(self, width: int | None = None) -> str:
        """The table in Markdown. With ``width`` (characters) its columns are split into several
        Markdown tables of at most that width, each repeating the index column, so that a table printed
        on a terminal does not wrap; files are written whole (``width=None``)."""
        if width is not None and width < 20:
            raise ValueError(f"table width must be at least 20 characters, got {width}")
        head, rows = self._markdown_cells()
        title = f"**{self.title}**"
        lines = textwrap.wrap(title, width) if width else [title]
        widest = [max([len(head[c])] + [len(r[c]) for r in rows]) for c in range(len(head))]
        for cols in _column_blocks(widest, width):
            pick = [0] + cols
            # On a terminal the columns are aligned (still Markdown); files keep the compact form.
            pad = (lambda t, c: t.ljust(widest[c])) if width else (lambda t, c: t)
            rule = ("|" + "|".join("-" * (widest[c] + 2) for c in pick) + "|") if width else "|" + "---|" * len(pick)
            lines += ["", "| " + " | ".join(pad(head[c], c) for c in pick) + " |", rule]
            lines += ["| " + " | ".join(pad(r[c], c) for c in pick) + " |" for r in rows]
        if self.note:
            lines += [""] + (textwrap.wrap(self.note, width) if width else [self.note])
        return "\n".join(lines) + "\n"

    def to_latex(self) -> str:
        def esc(s: str) -> str:
            for a, b in (("\\", r"\textbackslash{}"), ("_", r"\_"), ("%", r"\%"), ("&", r"\&"), ("#", r"\#"),
                         ("|", r"\textbar{}")):
                s = s.replace(a, b)
            return s

        head = self._header()
        out = [r"\begin{table}[htbp]", r"\centering", rf"\caption{{{esc(self.title)}}}",
               r"\begin{tabular}{l" + "r" * (len(head) - 1) + "}", r"\hline",
               " & ".join(esc(h) for h in head) + r" \\", r"\hline"]
        for i in range(len(self.cells)):
            row = [esc(self._index_cells(i))]
            for j in range(self.cells.shape[1]):
                s = esc(fmt(self.cells.iat[i, j]))
                row.append(rf"\textbf{{{s}}}" if self._bold(i, j) else s)
            out.append(" & ".join(row) + r" \\")
        out += [r"\hline", r"\end{tabular}", r"\end{table}"]
        return "\n".join(out) + "\n"

    def to_csv(self) -> str:
        return self.cells.to_csv()

    def write(self, out_dir: str | Path, formats: Sequence[str] = ("md", "csv", "tex")) -> list[Path]:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        paths = []
        for f in formats:
            text = {"md": self.to_markdown, "csv": self.to_csv, "tex": self.to_latex}[f]()
            p = out_dir / f"{self.name}.{f}"
            p.write_text(text, encoding="utf-8")
            paths.append(p)
        return paths


#: The width of tables printed on a terminal (``report`` and ``reproduce`` print at this width).
TERMINAL_WIDTH = 120


def _column_blocks(widest: Sequence[int], width: int | None) -> list[list[int]]:
    """The data columns (1..) in consecutive blocks whose Markdown lines, with the index column (0)
    in front and every column as wide as ``widest`` says, are at most ``width`` characters wide (one
    block with every column when ``width`` is None; a column too wide for any block gets a block of
    its own)."""
    cols = list(range(1, len(widest)))
    if width is None or not cols:
        return [cols]
    blocks: list[list[int]] = []
    block: list[int] = []
    used = 2 + widest[0] + 2  # "| " + index + " |"
    for c in cols:
        extra = 1 + widest[c] + 2  # " " + cell + " |"
        if block and used + extra > width:
            blocks.append(block)
            block, used = [], 2 + widest[0] + 2
        block.append(c)
        used += extra
    blocks.append(block)
    return blocks


def _order(algs: Sequence[str]) -> list[str]:
    algs = list(dict.fromkeys(algs))
    return [a for a in PAPER_ORDER if a in algs] + [a for a in algs if a not in PAPER_ORDER]


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text).strip("_").lower()


def runs_text(counts: Any) -> str:
    """The runs actually made, from run counts (one per algorithm and problem): "5 runs each", or
    "3 to 5 runs each" when they differ."""
    c = [int(v) for v in np.asarray(counts).ravel()]
    if not c:
        return "no runs"
    lo, hi = min(c), max(c)
    if lo == hi:
        return f"{lo} run{'s' if lo != 1 else ''} each"
    return f"{lo} to {hi} runs each"


def _func_label(problem: str) -> str:
    info = problem_info(problem)
    return info.func


def _group_frame(df: Any, group: str) -> Any:
    keys = [k for k in df["problem"].unique() if problem_info(k).group == group]
    keys.sort(key=lambda k: (problem_info(k).func_index, k))
    return df[df["problem"].isin(keys)], keys


def paper_protocol(df: Any) -> bool:
    """True when every run of ``df`` is budgeted as the paper's are: N = 30 and a number of iterations
    (no evaluation cap; T may be smaller, as in the quick variants). Only then does a table name the
    paper's table it corresponds to: runs at other budgets (``reproduce --sota``'s equal and competition
    protocols) answer another question. A frame without the budget columns counts as the paper's."""
    if not {"pop_size", "max_evals"} <= set(getattr(df, "columns", ())):
        return True
    return bool(((df["pop_size"] == PAPER_BUDGET["pop_size"]) & (df["max_evals"] == PAPER_BUDGET["max_evals"])).all())


def _paper_ref(text: str, paper: bool) -> str:
    return f" ({text})" if paper else ""


def _paper_no(group: str, which: int, paper: bool = True) -> str:
    t = reference_tables().get(group)
    if isinstance(t, tuple):
        return _paper_ref(f"paper Table {t[which]}", paper)
    return ""


def results_table(df: Any, group: str) -> Table:
    """Tables 4-8: Ave and Std per function and algorithm, the best of each row bold, and W|T|L."""
    pd = _pd()
    sub, keys = _group_frame(df, group)
    algs = _order(sub["algorithm"])
    g = sub.groupby(["problem", "algorithm"])["fun"]
    ave = g.mean().unstack("algorithm").reindex(index=keys, columns=algs)
    std = g.agg(stats.sample_std).unstack("algorithm").reindex(index=keys, columns=algs)
    rows, bold_rows, index = [], [], []
    for k in keys:
        for label, frame in (("Ave", ave), ("Std", std)):
            vals = frame.loc[k].to_numpy(dtype=float)
            rows.append(list(vals))
            best = np.nanmin(vals) if np.any(~np.isnan(vals)) else np.nan
            bold_rows.append([bool(v == best) for v in vals])
            index.append((_func_label(k), label))
    counts = stats.wtl(ave.rename(index=_func_label))
    rows.append([f"({counts[a]['W']}|{counts[a]['T']}|{counts[a]['L']})" for a in algs])
    wins = max(counts.loc["W"]) if len(algs) else 0
    bold_rows.append([bool(counts[a]["W"] == wins and wins > 0) for a in algs])
    index.append(("(W|T|L)", ""))
    cells = pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(index, names=["ID", ""]), columns=algs, dtype=object)
    bold = pd.DataFrame(bold_rows, index=cells.index, columns=algs)
    return Table(f"results_{_slug(group)}", f"Results on {group}{_paper_no(group, 0, paper_protocol(sub))}, "
                 f"{runs_text(sub.groupby(['problem', 'algorithm']).size())}", cells, bold,
                 "Ave/Std of the final best f; bold: the lowest in the row. W|T|L: functions with the best Ave, "
                 "neither best nor worst, the worst Ave.")


def pvalue_table(tests: Any, group: str, reference: str, paper: bool = True) -> Table:
    """Tables 9-13: rank-sum p-values of ``reference`` against each algorithm; p >= 0.05 bold."""
    pd = _pd()
    sub = tests[tests["group"] == group].sort_values(["order", "problem"])
    algs = _order(sub["algorithm"])
    keys = list(dict.fromkeys(sub["problem"]))
    p = sub.pivot_table(index="problem", columns="algorithm", values="p", aggfunc="first").reindex(index=keys, columns=algs)
    sign = sub.pivot_table(index="problem", columns="algorithm", values="sign", aggfunc="first").reindex(
        index=keys, columns=algs)
    decidable = _decidable(sub).pivot_table(index="problem", columns="algorithm", values="decidable",
                                            aggfunc="first").reindex(index=keys, columns=algs)
    cells = pd.DataFrame([[_pvalue_cell(p.iat[i, j], sign.iat[i, j], decidable.iat[i, j])
                           for j in range(len(algs))] for i in range(len(keys))],
                         index=pd.Index([_func_label(k) for k in keys], name="ID"), columns=algs)
    bold = pd.DataFrame(~(p.to_numpy() < stats.ALPHA), index=cells.index, columns=algs)
    return Table(f"pvalues_{_slug(group)}", f"Wilcoxon rank-sum p-values, {reference} vs others, {group}"
                 f"{_paper_no(group, 1, paper)}", cells, bold,
                 f"(+) {reference} significantly better, (-) significantly worse, (=) no significant difference "
                 f"(bold, p >= {stats.ALPHA}).{_undecidable_note(sub)}")


def _decidable(tests: Any) -> Any:
    """``tests`` with its ``decidable`` column (True for every test of a long table made without one)."""
    if "decidable" in tests.columns:
        return tests
    return tests.assign(decidable=True)


def _pvalue_cell(p: float, sign: str, decidable: Any) -> str:
    if p != p:
        return "-"
    return f"{fmt(p)} ({sign if decidable is True or bool(decidable) else 'n/a'})"


def _undecidable_note(tests: Any) -> str:
    """A sentence saying that some (or all) of ``tests`` could not reach significance at their sample sizes."""
    t = _decidable(tests)
    if len(t) == 0 or t["decidable"].astype(bool).all():
        return ""
    n = stats.ranksum_min_runs()
    which = "No test is decided" if not t["decidable"].astype(bool).any() else "Tests marked n/a (counted as -)"
    bad = t[~t["decidable"].astype(bool)]
    if {"runs", "reference_runs"} <= set(bad.columns):
        n1, n2 = int(bad["reference_runs"].max()), int(bad["runs"].max())
        where = f"at {n1} runs against {n2} the smallest p the rank-sum test can give is {stats.ranksum_floor(n1, n2):.3f}"
    else:
        where = "these numbers of runs cannot reach it"
    return (f" {which}: {where}, not below {stats.ALPHA}; a decision needs at least {n} runs per algorithm.")


def counts_table(tests: Any, reference: str, paper: bool = True) -> Table:
    """Table 14: +/=/- counts of ``reference`` against each algorithm, per group."""
    counts = stats.ranksum_counts(tests)
    counts = counts.reindex(index=_order([a for a in counts.index if a != "Overall"]) + ["Overall"])
    counts.index.name = f"{reference} vs."
    note = "+/=/-: functions where it is significantly better / not significantly different / worse."
    return Table("ranksum_counts", f"Wilcoxon rank-sum results, {reference} vs others"
                 f"{_paper_ref('paper Table 14', paper)}", counts, note=note + _undecidable_note(tests))


def friedman_table(df: Any) -> Table | None:
    """Table 15: Friedman mean rank and overall rank per group (the best bold)."""
    pd = _pd()
    res = stats.friedman(df)
    if not res:
        return None
    groups = list(res)
    algs = _order([a for g in groups for a in res[g]["ranks"]["algorithm"]])
    cols, data, bold = [], {}, {}
    for g in groups:
        r = res[g]["ranks"].set_index("algorithm").reindex(algs)
        for c, label in (("mean_rank", "Ave. Rank"), ("overall_rank", "Overall Rank")):
            col = f"{g} {label}"
            cols.append(col)
            data[col] = [round(float(v), 2) if c == "mean_rank" and not pd.isna(v) else
                         (int(v) if not pd.isna(v) else float("nan")) for v in r[c]]
            bold[col] = list(r[c] == r[c].min())
    cells = pd.DataFrame(data, index=pd.Index(algs, name="Algorithm"), columns=cols, dtype=object)
    for col in cols:
        if col.endswith("Ave. Rank"):
            cells[col] = [f"{v:.2f}" if not pd.isna(v) else "-" for v in cells[col]]
    def test_text(g: str) -> str:
        if pd.isna(res[g]["statistic"]):  # friedmanchisquare needs three algorithms and two functions
            return f"{g}: not defined for {len(res[g]['ranks'])} algorithms"
        return f"{g}: chi2 = {res[g]['statistic']:.4g}, p = {res[g]['pvalue']:.4g}"

    note = "Friedman test over the functions: " + "; ".join(test_text(g) for g in groups)
    title = f"Friedman mean rank on each suite{_paper_ref('paper Table 15', paper_protocol(df))}"
    return Table("friedman", title, cells, pd.DataFrame(bold, index=cells.index), note)


def time_table(df: Any, algorithms: Sequence[str] = (registry.BASELINE, registry.REFERENCE)) -> Table | None:
    """Table 16: total wall time (s) of all runs per problem, SO vs MISO, and their ratio."""
    pd = _pd()
    t = stats.run_times(df, algorithms)
    present = [a for a in algorithms if a in set(t["algorithm"])]
    if len(present) < 2:
        return None
    wide = t.pivot_table(index="problem", columns="algorithm", values="total").reindex(columns=present).dropna()
    keys = sorted(wide.index, key=lambda k: (problem_info(k).group, problem_info(k).func_index, k))
    wide = wide.reindex(keys)
    wide[f"{present[1]}/{present[0]}"] = wide[present[1]] / wide[present[0]]
    runs = int(t["runs"].min())
    cells = pd.DataFrame(
        [[f"{v:.3f}" for v in row] for row in wide.to_numpy()],
        index=pd.Index(keys, name="problem"), columns=list(wide.columns))
    return Table("run_time", f"Wall time of {runs} runs (s), {' vs '.join(present)}"
                 f"{_paper_ref('paper Table 16', paper_protocol(df))}", cells,
                 note="Measured in one grid, so both algorithms shared the machine's load.")


def application_table(df: Any, problem: str, reference: str | None) -> Table:
    """Tables 17-23: Best, Median, Worst, Ave, Std, Friedman rank and Wilcoxon sign per algorithm."""
    pd = _pd()
    sub = df[df["problem"] == problem]
    algs = _order(sub["algorithm"])
    s = stats.summary(sub).set_index("algorithm").reindex(algs)
    fr = stats.friedman_runs(sub, problem).set_index("algorithm").reindex(algs)
    signs = {a: "" for a in algs}
    if reference is not None and reference in algs:
        for a in algs:
            if a == reference:
                signs[a] = "—"
            else:
                p, sign = stats.ranksum_test(sub.loc[sub["algorithm"] == reference, "fun"],
                                             sub.loc[sub["algorithm"] == a, "fun"])
                signs[a] = f"({sign})"
    cells = pd.DataFrame({
        "Best": s["best"], "Median": s["median"], "Worst": s["worst"], "Ave": s["ave"], "Std": s["std"],
        "Friedman rank": [int(v) if not pd.isna(v) else float("nan") for v in fr["overall_rank"]],
        "Wilcoxon": [signs[a] for a in algs]}, index=pd.Index(algs, name="Algorithm"), dtype=object)
    bold = pd.DataFrame(False, index=cells.index, columns=cells.columns)
    for c in ("Best", "Median", "Worst", "Ave", "Std"):
        v = cells[c].astype(float)
        bold[c] = v == v.min()
    fv = cells["Friedman rank"].astype(float)
    bold["Friedman rank"] = fv == fv.min()
    feas = sub.groupby("algorithm")["feasible"].mean().reindex(algs)
    note = ""
    if not bool(np.all(feas.to_numpy() == 1.0)):
        note = "Feasible runs: " + ", ".join(f"{a} {feas[a]:.0%}" for a in algs) + "."
    runs = sub.groupby("algorithm").size()
    if reference is not None and reference in algs and len(algs) > 1:
        n1, n2 = int(runs[reference]), int(runs.drop(reference).max())
        if stats.ranksum_floor(n1, n2) >= stats.ALPHA:
            note += ((" " if note else "") + f"Wilcoxon against {reference}: at {n1} runs against {n2} the smallest "
                     f"p the rank-sum test can give is {stats.ranksum_floor(n1, n2):.3f}, not below {stats.ALPHA}, "
                     f"so no difference can be significant (that needs at least {stats.ranksum_min_runs()} runs).")
    no = problem_info(problem).paper_table
    paper_no = _paper_ref(f"paper Table {no}", paper_protocol(sub)) if no else ""
    return Table(f"problem_{_slug(problem)}", f"Results on {problem}{paper_no}, {runs_text(runs)}", cells, bold, note)


def _pd():
    import pandas as pd

    return pd


def build_report(df: Any, reference: str | None = registry.REFERENCE) -> list[Table]:
    """Every table that applies to the runs in ``df`` (a :meth:`ResultStore.runs` frame)."""
    if len(df) == 0:
        raise ValueError("no stored runs to report on")
    if reference is not None and reference not in set(df["algorithm"]):
        raise ValueError(f"reference algorithm {reference!r} has no stored runs; present: "
                         f"{', '.join(sorted(set(df['algorithm'])))}")
    infos = {k: problem_info(k) for k in df["problem"].unique()}
    # The suites in their registration order, each group by dimension.
    group_order: dict[str, tuple[int, int]] = {}
    for i in infos.values():
        if not is_application(i):
            group_order.setdefault(i.group, (suite_names().index(i.suite), i.dim or 0))
    suite_groups = sorted(group_order, key=lambda g: (group_order[g], g))
    tables: list[Table] = []
    tests = stats.ranksum(df, reference) if reference is not None else None
    for g in suite_groups:
        tables.append(results_table(df, g))
        if tests is not None and len(tests[tests["group"] == g]):
            # the same runs decide the p-value table's title as the results table's
            tables.append(pvalue_table(tests, g, reference, paper_protocol(_group_frame(df, g)[0])))
    suite_df = df[df["problem"].isin([k for k, i in infos.items() if i.group in suite_groups])]
    if tests is not None and len(tests):
        tables.append(counts_table(tests[tests["group"].isin(suite_groups)], reference,
                                   paper_protocol(suite_df))) if suite_groups else None
    if len(suite_df):
        ft = friedman_table(suite_df)
        if ft is not None:
            tables.append(ft)
    tt = time_table(df)
    if tt is not None:
        tables.append(tt)
    apps = [k for k, i in infos.items() if is_application(i)]
    # In the paper's order (its table numbers, as the suites state them), then the problems it lacks.
    apps.sort(key=lambda k: (infos[k].paper_table is None, infos[k].paper_table or 0, k))
    for k in apps:
        tables.append(application_table(df, k, reference))
    return tables


# -- the comparison with the paper ---------------------------------------------------------
#: The paper's Tables 4-8 and 17-23 as CSV (see the README beside them), shipped with the package.
PAPER_DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "paper"


def paper_tables_dir(reference_dir: str | Path | None = None) -> Path:
    """The directory of the paper's tables: ``reference_dir`` if given, else the packaged copy.

    Raises ValueError unless it holds cec_tables.csv and application_tables.csv.
    """
    ref = PAPER_DATA_DIR if reference_dir is None else Path(reference_dir)
    if not (ref / "cec_tables.csv").is_file() or not (ref / "application_tables.csv").is_file():
        raise ValueError(f"{ref} does not hold cec_tables.csv and application_tables.csv")
    return ref


def _agreement(t: Any, algs: Sequence[str], group: str, table_no: Any) -> Table:
    """Per algorithm: on how many functions our Ave is within the paper's Std of the paper's Ave, within
    the sum of both Stds, lower than the paper's, the median ratio, and the functions outside both Stds."""
    pd = _pd()
    rows = {}
    for a in algs:
        ta = t[t["algorithm"] == a]
        gap = (ta["ours"] - ta["paper"]).abs()
        within_paper = gap <= ta["paper_std"]
        within_both = gap <= ta["paper_std"] + ta["ours_std"]
        outside = ta.loc[~within_both, "func"].tolist()
        rows[a] = {"functions": len(ta), "within paper Std": int(within_paper.sum()),
                   "within both Stds": int(within_both.sum()), "ours lower": int((ta["ours"] < ta["paper"]).sum()),
                   "median ours/paper": f"{float(np.nanmedian(ta['ratio'])):.3f}",
                   "outside both Stds": ", ".join(outside) if outside else "-"}
    cells = pd.DataFrame(rows).T
    cells.index.name = "algorithm"
    return Table(f"agreement_{_slug(group)}", f"Agreement with paper Table {table_no} on {group} (Ave, |ours - paper|)",
                 cells.astype(object),
                 note="within paper Std: |ours Ave - paper Ave| <= the paper's Std; within both Stds: <= the sum of "
                      f"the paper's Std ({PAPER_BUDGET['runs']} runs each) and ours ({runs_text(t['ours_runs'])}); "
                      "median ours/paper: ratio of raw f values (F* included)")


def paper_comparison(df: Any, reference_dir: str | Path | None = None) -> list[Table]:
    """Our Ave (and Best/Median for applications) next to the paper's, for what both have.

    ``reference_dir`` holds cec_tables.csv and application_tables.csv; the default is the packaged copy
    of the paper's tables. Ratio = ours / paper; on CEC it is the ratio of raw f values (F* included),
    as printed. Only runs under the paper's protocol (:func:`paper_protocol`) are compared: there are
    none to compare otherwise.
    """
    pd = _pd()
    if not paper_protocol(df):
        return []
    ref = paper_tables_dir(reference_dir)
    tables: list[Table] = []
    cec_path, app_path = ref / "cec_tables.csv", ref / "application_tables.csv"
    cec = pd.read_csv(cec_path)
    ours = stats.summary(df)
    ours["info"] = ours["problem"].map(problem_info)
    cec_ours = ours[[i.suite.startswith("cec") for i in ours["info"]]]
    for group, sub in cec_ours.groupby(ours["info"].map(lambda i: i.group), sort=False):
        suite = sub["info"].iloc[0].suite
        dim = sub["info"].iloc[0].dim
        block = cec[(cec["suite"] == suite) & (cec["dim"] == dim)]
        paper = block[block["stat"] == "Ave"]
        paper_std = block[block["stat"] == "Std"].set_index(["func", "algorithm"])["value"]
        rows = []
        for _, r in sub.iterrows():
            fnum = int(r["info"].func[1:])
            pv = paper[(paper["func"] == fnum) & (paper["algorithm"] == r["algorithm"])]["value"]
            if len(pv) == 0:
                continue
            pval = float(pv.iloc[0])
            rows.append({"func": r["info"].func, "algorithm": r["algorithm"], "ours": r["ave"], "paper": pval,
                         "ours_std": r["std"], "ours_runs": r["runs"], "paper_std": float(paper_std.get((fnum, r["algorithm"]), float("nan"))),
                         "ratio": r["ave"] / pval if pval not in (0.0,) else float("nan"), "order": fnum})
        if not rows:
            continue
        t = pd.DataFrame(rows).sort_values(["order", "algorithm"])
        algs = _order(t["algorithm"])
        wide = {}
        for a in algs:
            ta = t[t["algorithm"] == a].set_index("func")
            wide[f"{a} ours"] = ta["ours"]
            wide[f"{a} paper"] = ta["paper"]
        funcs = list(dict.fromkeys(t["func"]))
        cells = pd.DataFrame(wide).reindex(funcs)
        cells.index.name = "ID"
        no = reference_tables().get(group, (None,))[0]
        tables.append(Table(f"compare_{_slug(group)}", f"Ave on {group}: ours vs paper Table {no}", cells.astype(object)))
        tables.append(_agreement(t, algs, group, no))
    app = pd.read_csv(app_path)
    rows = []
    for _, r in ours[[is_application(i) for i in ours["info"]]].iterrows():
        name = r["info"].func
        pv = app[(app["problem"] == name) & (app["algorithm"] == r["algorithm"])]
        if len(pv) == 0:
            continue
        pv = pv.iloc[0]
        rows.append({"problem": name, "algorithm": r["algorithm"], "best ours": r["best"], "best paper": pv["best"],
                     "median ours": r["median"], "median paper": pv["median"], "ave ours": r["ave"],
                     "ave paper": pv["ave"]})
    if rows:
        t = pd.DataFrame(rows).set_index(["problem", "algorithm"])
        tables.append(Table("compare_applications", "Engineering and UAV problems: ours vs paper Tables 17-23",
                            t.astype(object)))
    return tables
