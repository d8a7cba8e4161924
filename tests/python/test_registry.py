"""The algorithm lists and run defaults of the Python side are views of the C++ registry."""

from __future__ import annotations

import inspect

import miso_cpp
from miso_cpp import _core, registry
from miso_cpp.experiments import reproduce, sota, tables
from miso_cpp.experiments.grid import PAPER_BUDGET, Task


def test_paper_lists_in_the_papers_column_order():
    assert registry.PAPER_ALGORITHMS == ("GWO", "SCA", "WOA", "HHO", "MFO", "AVOA", "CSA", "CPSOGSA", "AO", "DBO",
                                         "SO", "MISO")
    assert registry.PAPER_ORDER == ("GWO", "SCA", "WOA", "HHO", "MFO", "AVOA", "CSA", "CPSOGSA", "AO", "DBO", "SO",
                                    "DSO", "LSO", "BSO", "MISO")
    assert registry.ABLATION == ("SO", "DSO", "LSO", "BSO", "MISO")
    assert registry.PAPER_BEST == ("MISO", "SO", "CSA", "AVOA", "GWO")
    assert registry.SOTA_ALGORITHMS == ("LSHADE", "jSO", "CMAES")
    assert registry.REFERENCE == "MISO" and registry.BASELINE == "SO"
    assert registry.DEFAULT_METHOD == "MISO"
    assert all(n.startswith("nlopt:") for n in registry.NLOPT_ALGORITHMS) and registry.NLOPT_ALGORITHMS


def test_experiment_modules_use_the_registry_lists():
    assert reproduce.PAPER_ALGORITHMS is registry.PAPER_ALGORITHMS
    assert reproduce.ABLATION is registry.ABLATION
    assert tables.PAPER_ORDER is registry.PAPER_ORDER
    assert sota.PAPER_BEST is registry.PAPER_BEST
    assert sota.SOTA_ALGORITHMS is registry.SOTA_ALGORITHMS


def test_every_method_has_tags_and_a_paper_column():
    names = miso_cpp.method_names()
    for m in _core.methods():
        assert isinstance(m["tags"], list)
        assert isinstance(m["paper_column"], int) and m["paper_column"] >= 0
    columns = [m["paper_column"] for m in _core.methods() if m["paper_column"] > 0]
    assert sorted(columns) == list(range(1, len(columns) + 1))  # no gaps, no repeats
    for lst in (registry.PAPER_ORDER, registry.SOTA_ALGORITHMS, registry.NLOPT_ALGORITHMS):
        assert set(lst) <= set(names)


def test_run_defaults_are_the_cpp_ones_everywhere():
    d = _core.run_defaults()
    assert (d["pop_size"], d["max_iter"], d["penalty"], d["polish_fraction"]) == (30, 500, 1e15, 0.1)
    assert d["constraint_handling"] == "penalty" and d["polish_method"] == "auto" and d["penalty_power"] == 2.0
    sig = inspect.signature(miso_cpp.minimize).parameters
    assert sig["pop_size"].default == d["pop_size"]
    # max_iter not given: the paper's T, or no iteration limit with max_evals (registry.iteration_limit)
    assert sig["max_iter"].default is None and registry.iteration_limit(None, None) == d["max_iter"]
    assert sig["constraint_handling"].default == d["constraint_handling"]
    assert sig["method"].default == registry.DEFAULT_METHOD
    ask = inspect.signature(miso_cpp.Optimizer.__init__).parameters
    assert ask["pop_size"].default == d["pop_size"] and ask["max_iter"].default is None
    assert PAPER_BUDGET["pop_size"] == d["pop_size"] and PAPER_BUDGET["max_iter"] == d["max_iter"]
    assert Task("MISO", "classic:sphere:2", 0, 0).pop_size == d["pop_size"]
    assert reproduce.Plan("p", [], 1).max_iter == d["max_iter"]
    assert sota.EQUAL_EVALS == d["pop_size"] * (d["max_iter"] + 1)
