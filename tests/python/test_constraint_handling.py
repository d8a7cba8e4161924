"""constraint_handling: the handlers and their parameters come from the C++ registry, every entry point
takes a name or a name with parameters, and bad input is refused before any evaluation."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import miso_cpp
from miso_cpp import ConstraintHandler, Optimizer, _core, constraint_handlers
from miso_cpp.__main__ import build_parser
from miso_cpp.engineering import engineering
from miso_cpp.experiments import make_grid, run_grid
from miso_cpp.experiments.store import ResultStore
from miso_cpp.handlers import as_handler, constraint_handling_names

FAST = dict(method="MISO", pop_size=20, max_iter=60, seed=7)


def test_names_are_the_registry_s():
    names = constraint_handling_names()
    assert names == [h["name"] for h in _core.constraint_handlers()]
    assert names[:4] == ["penalty", "deb", "epsilon", "adaptive"]
    assert miso_cpp.optimize.constraint_handling_names() == names


def test_table_lists_parameters_with_defaults_and_ranges():
    table = constraint_handlers()
    by_name = {h["name"]: h for h in table}
    eps = {p["name"]: p for p in by_name["epsilon"]["params"]}
    assert list(eps) == ["theta", "cp", "tc"]
    assert eps["theta"]["default"] == 0.2 and eps["theta"]["range"] == "(0, 1]" and eps["theta"]["min_open"]
    pen = {p["name"]: p for p in by_name["penalty"]["params"]}
    assert pen["penalty"]["default"] == miso_cpp.registry.RUN_DEFAULTS["penalty"]
    assert pen["penalty"]["range"] == "[0, inf)" and pen["penalty_power"]["range"] == "(0, inf)"
    assert by_name["deb"]["params"] == []
    text = str(table)
    assert all(len(line) <= table.WIDTH for line in text.splitlines())
    for h in table:
        assert re.search(rf"^{h['name']}\s", text, re.M)
        for p in h["params"]:
            assert p["name"] in text and p["range"] in text
    assert "theta = 0.2" in text
    assert repr(table) == text


def _printed_contains(rng: str, v: float) -> bool:
    lo_open, hi_open = rng[0] == "(", rng[-1] == ")"
    lo, hi = (float(t) for t in rng[1:-1].split(", "))
    return math.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)


def _accepted(name: str, param: str, v: float) -> bool:
    try:
        minimize_checks_only(name, {param: v})
        return True
    except ValueError as exc:
        assert repr(param) in str(exc) or f"'{param}'" in str(exc)
        return False


def minimize_checks_only(name, params):
    """The check minimize makes before any evaluation (as_handler asks the core)."""
    as_handler({"name": name, **params})


def test_every_parameter_accepted_exactly_when_in_its_printed_range():
    n = 0
    for h in constraint_handlers():
        for p in h["params"]:
            probes = [math.nan, math.inf, -math.inf, 0.0, -1.0, 1.0, 0.5, 1e300, -1e300, p["default"]]
            for edge in (p["min"], p["max"]):
                if math.isfinite(edge):
                    probes += [edge, np.nextafter(edge, -math.inf), np.nextafter(edge, math.inf)]
            for v in probes:
                assert _accepted(h["name"], p["name"], float(v)) == _printed_contains(p["range"], float(v)), \
                    (h["name"], p["name"], v, p["range"])
                n += 1
    assert n > 50


def test_the_forms_are_one_handler():
    a = ConstraintHandler("epsilon", theta=0.5, cp=3)
    assert as_handler("epsilon:theta=0.5,cp=3") == a
    assert as_handler("epsilon:cp=3,theta=0.5") == a  # table order
    assert as_handler({"name": "epsilon", "theta": 0.5, "cp": 3.0}) == a
    assert as_handler(a) is a
    assert str(a) == a.text == "epsilon:theta=0.5,cp=3"
    assert repr(a) == "ConstraintHandler('epsilon', theta=0.5, cp=3)"
    assert a.values() == {"theta": 0.5, "cp": 3.0, "tc": 0.2}
    assert as_handler("deb").text == "deb" and as_handler("deb").core_value() == "deb"
    assert as_handler(f"epsilon:theta={0.1 + 0.2!r}").params["theta"] == 0.1 + 0.2  # exact text


@pytest.mark.parametrize(
    "value, match",
    [
        ("lagrange", "unknown constraint_handling 'lagrange'; expected one of 'penalty', 'deb', 'epsilon'"),
        ({"name": "epsilon", "thetta": 0.5}, "unknown parameter 'thetta' for constraint handler 'epsilon'; "
                                              "known parameters: theta, cp, tc"),
        ("deb:theta=0.5", "unknown parameter 'theta' for constraint handler 'deb'"),
        ("epsilon:theta=1.5", re.escape("invalid value 1.5 for parameter 'theta' of constraint handler 'epsilon': "
                                        "expected (0, 1]")),
        ("epsilon:theta=nan", "invalid value nan for parameter 'theta'"),
        ({"name": "epsilon", "cp": True}, "parameter 'cp' of constraint handler 'epsilon' must be a real number"),
        ({"name": "epsilon", "cp": "3"}, "parameter 'cp' of constraint handler 'epsilon' must be a real number"),
        ("epsilon:theta", "expected 'name:param=value,param=value'"),
        ("epsilon:theta=abc", "the value of 'theta' must be a real number"),
        ("epsilon:cp=1,cp=2", "'cp' is given twice"),
        ({"theta": 0.5}, "needs a string 'name'"),
        (3, "constraint_handling must be a handler name"),
    ],
)
def test_bad_handlers_are_refused_before_any_evaluation(value, match):
    calls = []

    def f(x):
        calls.append(1)
        return float(x.sum())

    with pytest.raises(ValueError, match=match):
        miso_cpp.minimize(f, [(0, 1)] * 2, constraint_handling=value)
    with pytest.raises(ValueError, match=match):
        Optimizer("MISO", [(0, 1)] * 2, constraint_handling=value)
    with pytest.raises(ValueError, match=match):
        make_grid(["MISO"], "engineering:speed_reducer", runs=1, constraint_handling=value)
    assert calls == []


def test_a_non_default_theta_changes_the_run_and_its_default_does_not():
    p = engineering("speed_reducer")
    base = miso_cpp.minimize(p, **FAST, constraint_handling="epsilon")
    same = miso_cpp.minimize(p, **FAST, constraint_handling={"name": "epsilon", "theta": 0.2, "cp": 5, "tc": 0.2})
    assert same.fun == base.fun and np.array_equal(same.x, base.x)
    other = miso_cpp.minimize(p, **FAST, constraint_handling=ConstraintHandler("epsilon", theta=1.0, tc=0.9))
    assert other.fun != base.fun
    text = miso_cpp.minimize(p, **FAST, constraint_handling="epsilon:theta=1,tc=0.9")
    assert text.fun == other.fun and np.array_equal(text.x, other.x)


def test_penalty_parameters_and_the_run_options():
    p = engineering("speed_reducer")
    weak = miso_cpp.minimize(p, **FAST, constraint_handling={"name": "penalty", "penalty": 1e-3})
    assert weak.fun != miso_cpp.minimize(p, **FAST).fun
    # options["penalty"] is the handler's penalty when the handler does not give it; given, it wins.
    assert miso_cpp.minimize(p, **FAST, options={"penalty": 1e-3}).fun == weak.fun
    assert miso_cpp.minimize(p, **FAST, options={"penalty": 1e9},
                             constraint_handling="penalty:penalty=0.001").fun == weak.fun


def test_ask_tell_takes_parameters():
    p = engineering("speed_reducer")

    def drive(handling):
        opt = Optimizer("MISO", p, pop_size=20, max_iter=60, seed=7, constraint_handling=handling)
        while not opt.done:
            X = opt.ask()
            opt.tell(X, [p(x) for x in X], [p.constraints(x) for x in X])
        return opt.result

    base = drive("epsilon")
    wide = drive(ConstraintHandler("epsilon", theta=1.0, tc=0.9))
    assert wide.fun != base.fun
    assert drive({"name": "epsilon", "theta": 1.0, "tc": 0.9}).fun == wide.fun
    assert drive("epsilon:theta=0.2").fun == base.fun


def test_cli_takes_a_handler_with_parameters():
    parser = build_parser()
    a = parser.parse_args(["run", "--algorithms", "MISO", "--problems", "engineering:speed_reducer",
                           "--constraint-handling", "epsilon:cp=3,theta=0.5"])
    assert a.constraint_handling == "epsilon:theta=0.5,cp=3"
    for bad in ("lagrange", "epsilon:theta=2"):
        with pytest.raises(SystemExit):
            parser.parse_args(["run", "--algorithms", "MISO", "--problems", "uav", "--constraint-handling", bad])
    help_text = parser._subparsers._group_actions[0].choices["run"].format_help()
    for name in constraint_handling_names():
        assert name in help_text


def test_the_store_records_the_handler_and_its_parameters(tmp_path):
    db = tmp_path / "runs.db"
    handler = {"name": "epsilon", "theta": 1.0, "tc": 0.9}
    tasks = make_grid(["MISO"], "engineering:speed_reducer", runs=1, pop_size=20, max_iter=60,
                      constraint_handling=handler) + \
        make_grid(["MISO"], "engineering:speed_reducer", runs=1, pop_size=20, max_iter=60,
                  constraint_handling="epsilon")
    assert [t.constraint_handling for t in tasks] == ["epsilon:theta=1,tc=0.9", "epsilon"]
    run_grid(tasks, str(db), progress=False)
    with ResultStore(str(db), readonly=True) as store:
        rows = store.runs().sort_values("constraint_handling")
    assert list(rows["constraint_handling"]) == ["epsilon", "epsilon:theta=1,tc=0.9"]
    assert rows["fun"].iloc[0] != rows["fun"].iloc[1]
    seed = tasks[0].seed
    direct = miso_cpp.minimize(engineering("speed_reducer"), method="MISO", pop_size=20, max_iter=60, seed=seed,
                               constraint_handling=handler)
    assert rows["fun"].iloc[1] == direct.fun


@pytest.mark.parametrize("handling", ["epsilon", "adaptive"])
def test_new_handlers_reach_a_feasible_point(handling):
    p = engineering("speed_reducer")
    r = miso_cpp.minimize(p, method="MISO", seed=1, constraint_handling=handling)
    assert r.feasible and p.is_feasible(r.x)
    assert r.fun >= p.optimum * (1 - 1e-9)
    assert (r.fun - p.optimum) / abs(p.optimum) < 0.1
    again = miso_cpp.minimize(p, method="MISO", seed=1, constraint_handling=handling)
    assert again.fun == r.fun
