"""The run options are described once (the C++ table) and checked once: every entry point agrees."""

from __future__ import annotations

import inspect
import math
import re
from pathlib import Path

import numpy as np
import pytest

import miso_cpp
from miso_cpp import _arguments, _core
from miso_cpp.__main__ import build_parser
from miso_cpp.experiments.grid import make_grid, validate_params
from miso_cpp.registry import RUN_DEFAULTS

DOCS = Path(__file__).resolve().parents[2] / "docs" / "run-options.md"
BOUNDS = [(-1.0, 1.0)] * 2


def sphere(x):
    return float(np.sum(np.asarray(x) ** 2))


def test_the_table_lists_every_run_option_once_with_its_cpp_default():
    names = [o["name"] for o in _core.run_options()]
    assert len(names) == len(set(names))
    assert {"pop_size", "max_iter", "max_evals", "stopval", "max_time", "seed", "penalty", "penalty_power",
            "feasibility_tol", "record_diagnostics", "record_positions", "polish", "polish_method",
            "polish_fraction"} == set(names)
    for o in _core.run_options():
        assert RUN_DEFAULTS[o["name"]] == o["default"] or (math.isnan(o["default"]) and math.isnan(RUN_DEFAULTS[o["name"]]))
        assert o["doc"].strip() and o["range"].strip()
    assert RUN_DEFAULTS["pop_size"] == 30 and RUN_DEFAULTS["max_iter"] == 500


def test_the_docs_table_is_the_cpp_table():
    text = DOCS.read_text()
    start = text.index("<!-- run-options table")
    start = text.index("\n", start) + 1
    end = text.index("<!-- end of the run-options table -->")
    assert text[start:end] == _arguments.run_options_markdown(), (
        "docs/run-options.md is out of date: paste miso_cpp._arguments.run_options_markdown() between its markers")


def test_the_keyword_options_are_keywords_of_minimize_and_optimizer_and_the_rest_go_in_options():
    for entry in (miso_cpp.minimize, miso_cpp.Optimizer.__init__):
        params = inspect.signature(entry).parameters
        assert set(_arguments.KEYWORD_OPTIONS) <= set(params)
        assert not set(_arguments.OPTIONS_DICT_KEYS) & set(params)
    doc = miso_cpp.minimize.__doc__
    for name in _arguments.OPTIONS_DICT_KEYS:
        assert f"``{name}``" in doc, name


@pytest.mark.parametrize("spec", [o for o in _core.run_options() if o["kind"] == "real"], ids=lambda o: o["name"])
def test_each_real_option_is_accepted_exactly_inside_its_printed_range(spec):
    lo, hi = spec["min"], spec["max"]
    probes = {lo, hi, math.nan, -math.inf, math.inf, lo - 1, hi + 1, 0.5, 1e300, -1e300, -1.0}
    text = f"{spec['name']} must be {spec['range']}, got "
    for v in probes:
        ok_low = v > lo or (v == lo and not spec["min_open"])
        ok_high = v < hi or (v == hi and not spec["max_open"])
        if (ok_low and ok_high) or v == spec["unset"]:
            _core.check_run_options({spec["name"]: v})
        else:
            with pytest.raises(ValueError, match="^" + re.escape(text)):
                _core.check_run_options({spec["name"]: v})
    # The brackets printed are the rule applied.
    assert spec["range"].startswith(f"a real number in {'(' if spec['min_open'] else '['}")
    assert f"{']' if not spec['max_open'] else ')'}" in spec["range"]


@pytest.mark.parametrize("name", ["pop_size", "max_iter", "max_evals"])
def test_each_count_is_accepted_exactly_inside_its_range(name):
    spec = _arguments.RUN_OPTIONS[name]
    lo, hi = int(spec["min"]), int(spec["max"])
    for v in (lo, hi):
        _core.check_run_options({name: v})
    for v in (lo - 1, hi + 1, 2**64, 2.0, True, "3"):
        with pytest.raises(ValueError, match="^" + re.escape(f"{name} must be {spec['range']}, got ")):
            _core.check_run_options({name: v})


def _refusal(call):
    with pytest.raises(ValueError) as info:
        call()
    return str(info.value)


@pytest.mark.parametrize("option, value, message", [
    ("max_iter", 10**12 + 1, "max_iter must be an integer in [0, 1000000000000], got 1000000000001"),
    ("max_evals", -3, "max_evals must be an integer in [0, 1000000000000], got -3"),
    ("pop_size", 10**6 + 1, "pop_size must be an integer in [1, 1000000], got 1000001"),
])
def test_a_count_out_of_range_is_refused_with_one_message_everywhere(option, value, message):
    budget = {"max_iter": 5, option: value}
    assert _refusal(lambda: miso_cpp.minimize(sphere, BOUNDS, "SO", seed=0, **budget)) == message
    assert _refusal(lambda: miso_cpp.Optimizer("SO", BOUNDS, seed=0, **budget)) == message
    assert _refusal(lambda: make_grid(["SO"], "classic:sphere:2", runs=1, **budget)) == message
    assert _refusal(lambda: _core.check_run_options({option: value})) == message


@pytest.mark.parametrize("option, value, message", [
    ("penalty_power", 0, "penalty_power must be a real number in (0, inf), got 0"),
    ("penalty", -1.0, "penalty must be a real number in [0, inf), got -1"),
    ("feasibility_tol", math.inf, "feasibility_tol must be a real number in [0, inf), or -1 (the problem's own "
                                  "tolerance), got inf"),
])
def test_a_real_option_out_of_range_is_refused_with_one_message_everywhere(option, value, message):
    # The same text is asserted for miso::opt's set_param in tests/cpp/test_limits.cpp.
    options = {option: value}
    assert _refusal(lambda: miso_cpp.minimize(sphere, BOUNDS, "SO", seed=0, max_iter=5, options=options)) == message
    assert _refusal(lambda: miso_cpp.Optimizer("SO", BOUNDS, seed=0, max_iter=5, options=options)) == message
    assert _refusal(lambda: validate_params("SO", options)) == message


def test_the_polish_fraction_and_max_time_are_refused_alike_by_minimize_and_optimizer():
    for kwargs, message in (({"polish": True, "options": {"polish_fraction": 1.0}},
                             "polish_fraction must be a real number in (0, 1), got 1"),
                            ({"max_time": -1.0}, "max_time must be a real number in [0, inf], got -1"),
                            ({"stopval": math.inf}, "stopval must be a real number in [-inf, inf), got inf"),
                            ({"polish": 1}, "polish must be True or False, got 1"),
                            ({"seed": -1}, "seed must be an integer in [0, 2**64), got -1")):
        assert _refusal(lambda: miso_cpp.minimize(sphere, BOUNDS, "SO", max_iter=5, **kwargs)) == message
        assert _refusal(lambda: miso_cpp.Optimizer("SO", BOUNDS, max_iter=5, **kwargs)) == message


def test_the_limits_agree_with_the_uav_protocol():
    from miso_cpp.uav.experiment import run_table17

    top = int(_arguments.RUN_OPTIONS["max_iter"]["max"])
    assert _refusal(lambda: run_table17(["SO"], runs=1, iters=top + 1)) == (
        f"iters must be an integer in [0, {top}], got {top + 1}")
    assert _refusal(lambda: run_table17(["SO"], runs=1, pop=10**6 + 1)).startswith("pop must be an integer in [1, ")


def test_the_cli_help_shows_the_tables_ranges():
    run = next(a for a in build_parser()._actions if a.dest == "command").choices["run"]
    helps = {a.dest: a.help for a in run._actions}
    assert _arguments.RUN_OPTIONS["pop_size"]["range"] in helps["pop"]
    assert _arguments.RUN_OPTIONS["max_iter"]["range"] in helps["iters"]
    assert _arguments.RUN_OPTIONS["max_evals"]["range"] in helps["max_evals"]
