"""reproduce --sota: the blocks and budgets, equal evaluations really equal, the ranking table and figures."""

from __future__ import annotations

import io

import pytest

import pandas as pd

import miso_cpp  # noqa: E402
from miso_cpp.__main__ import main  # noqa: E402
from miso_cpp.experiments import sota  # noqa: E402
from miso_cpp.experiments.store import ResultStore  # noqa: E402
from miso_cpp.experiments.suites import get_suite  # noqa: E402


def test_budgets_are_the_protocols_own():
    # The competitions' budgets are the suites' own (Suite.competition_budget).
    assert get_suite("cec2017").competition_budget(10) == 100_000
    assert get_suite("cec2017").competition_budget(50) == 500_000
    assert get_suite("cec2022").competition_budget(10) == 200_000
    assert get_suite("cec2022").competition_budget(20) == 1_000_000
    with pytest.raises(ValueError, match="no competition budget for cec2022 at D = 30"):
        get_suite("cec2022").competition_budget(30)
    with pytest.raises(ValueError, match="no competition budget for engineering at D = 4"):
        get_suite("engineering").competition_budget(4)
    assert sota.SotaBlock("competition", "cec2017", 30).budget()["max_evals"] == 300_000
    assert sota.SotaBlock("equal", "cec2017", 30).budget() == {"pop_size": 30, "max_iter": 0, "max_evals": 15030}
    assert sota.SotaBlock("paper", "cec2022", 20).budget()["max_iter"] == 500
    with pytest.raises(ValueError, match="unknown protocol 'fast'"):
        sota.SotaBlock("fast", "cec2017", 10).budget()


def test_blocks_and_methods():
    quick = sota.sota_blocks(quick=True)
    assert {(b.protocol, b.suite, b.dim) for b in quick} == {("equal", "cec2017", 10), ("equal", "cec2022", 10)}
    full = sota.sota_blocks(quick=False)
    assert len(full) == 15 and {b.protocol for b in full} == set(sota.PROTOCOLS)
    methods = sota.sota_algorithms()
    assert methods[:2] == ["MISO", "SO"]
    assert set(methods) >= {n for n in miso_cpp.method_names() if n.startswith("nlopt:")}
    for name in sota.SOTA_ALGORITHMS:
        if name in miso_cpp.method_names():
            assert name in methods


def test_equal_evaluations_are_equal_and_the_ranking_is_printed(tmp_path):
    algs = ["SO", "GWO", "nlopt:GN_CRS2_LM"]
    blocks = [sota.SotaBlock("equal", "cec2022", 10), sota.SotaBlock("paper", "cec2022", 10)]
    out = io.StringIO()
    res = sota.reproduce_sota(True, tmp_path, runs=1, algorithms=algs, blocks=blocks, executor="serial",
                              progress=False, formats=("png",), stream=out)
    text = out.getvalue()
    assert "Friedman mean rank per block" in text
    ranking = res["ranking"]
    assert set(ranking.index) == set(algs)
    assert list(ranking.columns) == ["equal cec2022 D=10", "paper cec2022 D=10", "mean"]
    assert ranking["mean"].is_monotonic_increasing
    with ResultStore(tmp_path / "equal" / "cec2022_d10" / "runs.sqlite", readonly=True) as store:
        df = store.runs()
    assert len(df) == 12 * len(algs)
    assert set(df["nfev"]) == {sota.EQUAL_EVALS}  # every method, every function: the same evaluations
    with ResultStore(tmp_path / "paper" / "cec2022_d10" / "runs.sqlite", readonly=True) as store:
        paper = store.runs()
    spent = paper.groupby("algorithm")["nfev"].first().to_dict()
    assert spent["SO"] == 15030 and spent["GWO"] == 15000  # the paper's protocol: each method's own cost
    md = (tmp_path / "sota_ranking.md").read_text()
    best = ranking.index[0]
    assert f"| {best} | {ranking.iloc[0, 0]:.2f} |" in md  # ranks printed as ranks, not 2.0000E+00
    figures = {p.name for p in (tmp_path / "figures").iterdir()}
    assert {"ecdf_equal_cec2022_D10.png", "convergence_equal_cec2022_D10.png"} <= figures
    assert "reproduce --sota --quick" in (tmp_path / "wall_time.txt").read_text()


def test_cli_refuses_iters_with_sota(tmp_path, capsys):
    assert main(["reproduce", "--sota", "--quick", "--iters", "50", "--out", str(tmp_path)]) == 2
    assert "--iters does not apply to --sota" in capsys.readouterr().err


def test_blocks_by_name_protocol_or_suite():
    names = [b.directory for b in sota.parse_blocks("competition/cec2017_d10, equal/cec2022_d20")]
    assert names == ["competition/cec2017_d10", "equal/cec2022_d20"]
    assert {b.protocol for b in sota.parse_blocks("competition")} == {"competition"}
    assert len(sota.parse_blocks("competition")) == 5
    assert [b.protocol for b in sota.parse_blocks("cec2017_d30")] == list(sota.PROTOCOLS)
    assert len(sota.parse_blocks("equal,equal/cec2017_d10")) == 5  # a block named twice runs once
    for bad in ("competition/cec2017_d20", "fast", ",", ""):
        with pytest.raises(ValueError, match="unknown block|no block named"):
            sota.parse_blocks(bad)


def test_cli_blocks_are_checked_before_any_run(tmp_path, capsys):
    assert main(["reproduce", "--sota", "--full", "--blocks", "equal/cec2017_d20", "--out", str(tmp_path)]) == 2
    assert "unknown block 'equal/cec2017_d20'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
    assert main(["reproduce", "--quick", "--blocks", "equal", "--out", str(tmp_path)]) == 2
    assert "--blocks applies to --sota only" in capsys.readouterr().err


def test_cli_methods_are_checked_before_any_run(tmp_path, capsys):
    assert main(["reproduce", "--sota", "--quick", "--algorithms", "MISO,NoSuchMethod", "--out", str(tmp_path)]) == 2
    assert "NoSuchMethod" in capsys.readouterr().err
    assert not any(tmp_path.rglob("runs.sqlite"))
    assert main(["reproduce", "--quick", "--algorithms", "MISO", "--out", str(tmp_path)]) == 2
    assert "--algorithms applies to --sota only" in capsys.readouterr().err
    assert main(["reproduce", "--sota", "--quick", "--algorithms", " , ", "--out", str(tmp_path)]) == 2
    assert "--algorithms names no method" in capsys.readouterr().err
