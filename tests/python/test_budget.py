"""A budget that means what it says: ``max_evals`` alone is the budget, on every entry point.

With ``max_evals`` given and ``max_iter`` not, the iterations are unlimited and the run spends
exactly ``max_evals``; with neither, the paper's T = 500; with both, whichever ends first
(docs/architecture.md, "Budgets and stopping").
"""

from __future__ import annotations

import pytest

import miso_cpp
from miso_cpp import Optimizer
from miso_cpp.registry import RUN_DEFAULTS, iteration_limit

T_PAPER = RUN_DEFAULTS["max_iter"]
N = RUN_DEFAULTS["pop_size"]
# More than the paper's N(T + 1) = 15 030, which a silent T = 500 would stop at.
BUDGET = 20_000
METHODS = ["SO", "MISO", "LSHADE", "CMAES", "nlopt:GN_ISRES", "HHO"]
MAXEVAL_REACHED = 5


def sphere(dim: int = 10):
    return miso_cpp.classic("sphere", dim, shift=1.0)


def test_the_rule():
    assert iteration_limit(None, None) == T_PAPER == 500
    assert iteration_limit(None, 0) == T_PAPER
    assert iteration_limit(None, BUDGET) == 0
    assert iteration_limit(7, BUDGET) == 7
    assert iteration_limit(0, BUDGET) == 0


@pytest.mark.parametrize("method", METHODS)
def test_max_evals_alone_is_the_budget(method):
    r = miso_cpp.minimize(sphere(), method=method, max_evals=BUDGET, seed=3)
    assert r.nfev == BUDGET
    assert r.status == MAXEVAL_REACHED
    # the same as max_iter=0 (no iteration limit) with that budget, bit for bit
    r0 = miso_cpp.minimize(sphere(), method=method, max_evals=BUDGET, max_iter=0, seed=3)
    assert (r0.fun, r0.nfev, r0.nit) == (r.fun, r.nfev, r.nit) and (r0.x == r.x).all()


@pytest.mark.parametrize("method", ["SO", "MISO", "HHO", "CMAES"])
def test_neither_is_the_papers_protocol(method):
    r = miso_cpp.minimize(sphere(), method=method, seed=3)
    assert r.nit == T_PAPER
    explicit = miso_cpp.minimize(sphere(), method=method, seed=3, max_iter=T_PAPER)
    assert (explicit.fun, explicit.nfev) == (r.fun, r.nfev)
    if method in ("SO", "MISO"):
        assert r.nfev == N * (T_PAPER + 1)


def test_both_whichever_ends_first():
    by_iterations = miso_cpp.minimize(sphere(), method="SO", max_iter=10, max_evals=BUDGET, seed=1)
    assert by_iterations.nit == 10 and by_iterations.nfev == N * 11
    by_evaluations = miso_cpp.minimize(sphere(), method="SO", max_iter=T_PAPER, max_evals=1000, seed=1)
    assert by_evaluations.nfev == 1000 and by_evaluations.status == MAXEVAL_REACHED


def test_no_iteration_limit_needs_a_budget():
    with pytest.raises(ValueError, match="no stopping rule"):
        miso_cpp.minimize(sphere(), method="SO", max_iter=0)


@pytest.mark.parametrize("method", ["MISO", "CMAES"])
def test_optimizer_max_evals_alone(method):
    opt = Optimizer(method, [(-5, 5)] * 4, max_evals=3000, seed=2)
    while not opt.done:
        X = opt.ask()
        opt.tell(X, (X**2).sum(axis=1))
    assert opt.result.nfev == 3000 and opt.result.nit > 0
    assert Optimizer("SO", [(-5, 5)] * 4, seed=2)._run_opts["max_iter"] == T_PAPER


def test_grid_max_evals_alone():
    from miso_cpp.experiments import make_grid

    tasks = make_grid(["SO"], "classic:sphere:4", runs=1, max_evals=BUDGET)
    assert [(t.max_iter, t.max_evals) for t in tasks] == [(0, BUDGET)]
    assert [(t.max_iter, t.max_evals) for t in make_grid(["SO"], "classic:sphere:4", runs=1)] == [(T_PAPER, 0)]
    both = make_grid(["SO"], "classic:sphere:4", runs=1, max_iter=9, max_evals=BUDGET)
    assert [(t.max_iter, t.max_evals) for t in both] == [(9, BUDGET)]
    with pytest.raises(ValueError, match="no budget"):
        make_grid(["SO"], "classic:sphere:4", runs=1, max_iter=0)


def test_cli_run_max_evals_alone(tmp_path, capsys):
    pytest.importorskip("pandas")
    from miso_cpp.__main__ import main
    from miso_cpp.experiments import ResultStore

    db = str(tmp_path / "runs.sqlite")
    assert main(["run", "--algorithms", "SO,LSHADE", "--problems", "classic:sphere:4", "--runs", "1",
                 "--max-evals", "16000", "--db", db, "--no-progress", "--executor", "serial"]) == 0
    capsys.readouterr()
    with ResultStore(db, readonly=True) as store:
        runs = store.runs()
    assert sorted(runs["nfev"]) == [16000, 16000] and set(runs["max_iter"]) == {0}
