"""Fig. 8, the ranking Sankey: what it ranks, what it refuses, and that `plot` draws it from a store."""

import subprocess
import sys

import numpy as np
import pytest

import pandas as pd
import matplotlib  # noqa: F401

from miso_cpp.experiments import plots  # noqa: E402
from miso_cpp.experiments.reproduce import FIGURE_KINDS  # noqa: E402

from test_experiments_cli import _env  # noqa: E402

GROUPS = ["cec2017 D=30", "cec2017 D=50", "cec2017 D=100"]


def _frame(order_by_dim):
    """Runs where the algorithms' quality order at each dimension is given (best first)."""
    rng = np.random.default_rng(7)
    rows = []
    for d, order in order_by_dim.items():
        for f in (1, 3, 4, 5, 6):
            for quality, a in enumerate(order):
                for r in range(3):
                    rows.append({"algorithm": a, "problem": f"cec2017:F{f}:{d}", "run": r,
                                 "fun": 100.0 * (quality + 1) + rng.random()})
    return pd.DataFrame(rows)


def _texts(fig):
    return [t.get_text() for ax in fig.axes for t in ax.texts]


def test_sankey_labels_follow_the_friedman_order_per_dimension():
    df = _frame({30: ["A", "B", "C"], 50: ["B", "A", "C"], 100: ["C", "B", "A"]})
    fig = plots.ranking_sankey(df, GROUPS)
    texts = _texts(fig)
    # First column labels on the left (D = 30), last on the right (D = 100); the middle shows positions.
    assert "1. A (1.00)" in texts and "3. C (3.00)" in texts
    assert "1. C (1.00)" in texts and "3. A (3.00)" in texts
    # Every algorithm took its rank on all five functions: rank r receives five function-ranks.
    assert texts.count("rank 1 (5)") == 3 and texts.count("rank 3 (5)") == 3
    assert len(fig.axes) == 1 + len(GROUPS)


def test_sankey_counts_ties_at_the_lower_rank():
    df = _frame({30: ["A", "B", "C"], 50: ["A", "B", "C"]})
    df.loc[df["algorithm"] == "B", "fun"] = df.loc[df["algorithm"] == "A", "fun"].to_numpy()
    texts = _texts(plots.ranking_sankey(df, GROUPS[:2]))
    # A and B tie on every function (rank 1.5 each): both count as rank 1, no function has rank 2.
    assert texts.count("rank 1 (10)") == 2 and texts.count("rank 2 (0)") == 2


@pytest.mark.parametrize("groups, match", [(["cec2017 D=30"], "at least two groups"),
                                           (["cec2017 D=30", "cec2017 D=20"], "cec2017 D=20")])
def test_sankey_refuses_what_it_cannot_draw(groups, match):
    df = _frame({30: ["A", "B", "C"], 50: ["A", "B", "C"]})
    with pytest.raises(ValueError, match=match):
        plots.ranking_sankey(df, groups)


def test_plot_command_draws_the_sankey_from_a_store(tmp_path):
    assert "sankey" in FIGURE_KINDS
    db = str(tmp_path / "runs.sqlite")
    run = [sys.executable, "-m", "miso_cpp", "run", "--algorithms", "MISO,SO,GWO", "--problems", "cec2022:F1-F3:10",
           "cec2022:F1-F3:20", "--runs", "2", "--iters", "5", "--db", db, "--no-progress"]
    res = subprocess.run(run, env=_env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    out = tmp_path / "figures"
    plot = [sys.executable, "-m", "miso_cpp", "plot", "--db", db, "--out", str(out), "--kind", "sankey",
            "--format", "png"]
    res = subprocess.run(plot, env=_env(), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    files = [p.name for p in out.glob("*.png")]
    assert files == ["ranking_sankey_cec2022.png"], files
    assert (out / files[0]).stat().st_size > 20_000
