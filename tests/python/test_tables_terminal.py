"""Tables as a reader sees them: 120 columns on a terminal, the runs actually made, rank-sum tests that
cannot decide at so few runs, the UAV table in the same Markdown, and where report/plot find a store."""

from __future__ import annotations

import os
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

pd = pytest.importorskip("pandas")

from miso_cpp.__main__ import discover_store, main  # noqa: E402
from miso_cpp.experiments import ResultStore, stats, tables  # noqa: E402

ALGS = ["MISO", "SO", "GWO", "WOA", "SCA", "HHO", "MFO", "AVOA", "CSA", "AO", "DBO", "CPSOGSA"]


def _runs(n_runs, funcs=(1, 2, 3), algs=ALGS, seed=0):
    rng = np.random.default_rng(seed)
    rows = []
    for f in funcs:
        for q, a in enumerate(algs):
            for r in range(n_runs):
                rows.append({"algorithm": a, "problem": f"cec2022:F{f}:10", "run": r,
                             "fun": 100.0 * f + q + rng.random(), "wall_time": 0.1, "feasible": True})
    return pd.DataFrame(rows)


def test_wide_tables_are_split_into_blocks_of_at_most_the_terminal_width():
    built = tables.build_report(_runs(5), "MISO")
    wide = [t for t in built if max(map(len, t.to_markdown().splitlines())) > tables.TERMINAL_WIDTH]
    assert wide, "a table of twelve algorithms is wider than a terminal"
    for t in built:
        text = t.to_markdown(tables.TERMINAL_WIDTH)
        assert max(len(line) for line in text.splitlines()) <= tables.TERMINAL_WIDTH, t.name
        # every column is still there, each block repeating the index column
        header_cells = [c.strip() for line in text.splitlines() if line.startswith("| ") and "---" not in line
                        for c in line.strip("|").split("|")]
        for col in t.cells.columns:
            assert str(col) in header_cells
    # the files are whole: one header line per table
    md = wide[0].to_markdown()
    assert sum(1 for line in md.splitlines() if line.startswith("|---")) == 1


def test_a_too_small_width_is_refused():
    t = tables.build_report(_runs(3), "MISO")[0]
    with pytest.raises(ValueError, match="at least 20"):
        t.to_markdown(5)


def test_titles_and_notes_state_the_runs_actually_made():
    df = _runs(5)
    res = tables.results_table(df, "cec2022 D=10")
    assert "5 runs each" in res.title
    uneven = df[~((df["algorithm"] == "SO") & (df["run"] >= 3))]
    assert "3 to 5 runs each" in tables.results_table(uneven, "cec2022 D=10").title
    agreement = [t for t in tables.paper_comparison(df) if t.name.startswith("agreement_")]
    assert agreement
    assert "ours (5 runs each)" in agreement[0].note and "(30 runs each)" in agreement[0].note  # the paper's 30
    assert tables.runs_text([1]) == "1 run each"


def test_rank_sum_floor_and_the_fewest_runs_that_can_decide():
    assert stats.ranksum_floor(3, 3) > stats.ALPHA > stats.ranksum_floor(4, 4)
    assert stats.ranksum_min_runs() == 4
    with pytest.raises(ValueError):
        stats.ranksum_floor(0, 3)


def test_rank_sum_tables_at_too_few_runs_say_so_instead_of_counting():
    built = {t.name: t for t in tables.build_report(_runs(3), "MISO")}
    counts = built["ranksum_counts"]
    assert (counts.cells.to_numpy() == "-").all()  # not 0/3/0 for every algorithm
    assert "No test is decided" in counts.note and "at 3 runs against 3" in counts.note
    assert "at least 4 runs" in counts.note
    pv = built["pvalues_cec2022_d_10"]
    assert all(str(v).endswith("(n/a)") for v in pv.cells.to_numpy().ravel())
    # at 5 runs the test decides: counts, no such note
    built5 = {t.name: t for t in tables.build_report(_runs(5), "MISO")}
    assert "No test" not in built5["ranksum_counts"].note
    assert built5["ranksum_counts"].cells.loc["SO", "cec2022 D=10"] == "3/0/0"


def _store(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    ResultStore(path).close()
    return path


def test_discover_store_finds_the_only_store_and_lists_several(tmp_path):
    root = tmp_path / "results"
    with pytest.raises(ValueError, match="no results store found"):
        discover_store(root)
    quick = _store(root / "quick" / "runs.sqlite")
    assert discover_store(root) == quick
    full = _store(root / "full" / "runs.sqlite")
    os.utime(quick, (time.time() - 100, time.time() - 100))
    with pytest.raises(ValueError, match="several results stores") as err:
        discover_store(root)
    text = str(err.value)
    assert str(full) in text and str(quick) in text and text.index(str(full)) < text.index(str(quick))


def test_report_without_db_reads_the_store_reproduce_wrote(tmp_path, monkeypatch, capsys):
    from miso_cpp.experiments import make_grid, run_grid

    monkeypatch.chdir(tmp_path)
    db = tmp_path / "results" / "quick" / "runs.sqlite"
    run_grid(make_grid(["MISO", "SO"], ["classic:sphere:2"], runs=2, pop_size=6, max_iter=5), str(db),
             executor="serial", progress=False)
    assert main(["report", "--reference", "MISO"]) == 0
    captured = capsys.readouterr()
    assert str(Path("results") / "quick" / "runs.sqlite") in captured.err
    assert "Results on" in captured.out
    _store(tmp_path / "results" / "runs.sqlite")
    assert main(["report"]) == 2
    assert "choose one with --db" in capsys.readouterr().err


def test_uav_table_is_markdown_through_the_shared_table_code():
    from miso_cpp.uav.experiment import run_table17

    table = run_table17(["MISO", "SO", "GWO"], runs=3, iters=2, pop=8, seed=4, executor="serial")
    t = table.table()
    assert t.name == tables.application_table(table.frame, "uav", "MISO").name == "problem_uav"
    text = t.to_markdown(tables.TERMINAL_WIDTH)
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= tables.TERMINAL_WIDTH
    assert any(line.startswith("| Algorithm") for line in lines)
    best = min(r["best"] for r in table.rows())
    assert f"**{tables.fmt(best)}**" in text  # the best of a column bold, numbers as every table prints them
    assert "3 runs each" in text and "no difference can be significant" in t.note
