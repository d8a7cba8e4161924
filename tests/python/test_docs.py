"""The reference documentation's sources in the code: CLI help, numpydoc Parameters, the methods() table."""

from __future__ import annotations

import argparse
import inspect
import re
from pathlib import Path

import pytest

import miso_cpp
from miso_cpp import __main__ as cli
from miso_cpp.optimize import MethodTable

# -- every command-line option says what it does -------------------------------------------------


def _parsers():
    """(command, parser) for the CLI and every subcommand, the ``uav`` command's own parser included."""
    from miso_cpp.uav import cli as uav_cli

    out = []
    todo = [("miso-cpp", cli.build_parser()), ("miso-cpp uav", uav_cli.build_parser())]
    while todo:
        name, parser = todo.pop(0)
        out.append((name, parser))
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub, subparser in action.choices.items():
                    todo.append((f"{name} {sub}", subparser))
    return out


def test_the_walk_reaches_every_subcommand():
    names = {name for name, _ in _parsers()}
    assert {"miso-cpp run", "miso-cpp report", "miso-cpp plot", "miso-cpp export", "miso-cpp reproduce",
            "miso-cpp uav"} <= names


def test_every_cli_option_and_subcommand_has_help():
    missing = []
    for name, parser in _parsers():
        for action in parser._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            if isinstance(action, argparse._SubParsersAction):
                for choice in action._choices_actions:
                    if not (choice.help or "").strip():
                        missing.append(f"{name} {choice.dest}")
                continue
            if action.help == argparse.SUPPRESS:
                continue
            if not (action.help or "").strip():
                missing.append(f"{name} {'/'.join(action.option_strings) or action.dest}")
    assert not missing, f"options without help text: {', '.join(missing)}"


def test_help_renders_for_every_command():
    for name, parser in _parsers():
        text = parser.format_help()
        assert "usage:" in text, name


# -- numpydoc Parameters sections match the signatures ---------------------------------------------

_HEADER = re.compile(r"^(\S[^\n]*)\n(-{3,})$", re.M)


def documented_parameters(doc: str) -> list[str]:
    """The names of a numpydoc ``Parameters`` section, in order (``a, b : type`` gives a and b)."""
    doc = inspect.cleandoc(doc or "")
    headers = list(_HEADER.finditer(doc))
    for i, h in enumerate(headers):
        if h.group(1).strip() != "Parameters" or len(h.group(2)) != len(h.group(1).strip()):
            continue
        end = headers[i + 1].start() if i + 1 < len(headers) else len(doc)
        body = doc[h.end():end]
        names: list[str] = []
        for line in body.splitlines():
            if not line.strip() or line[0].isspace():
                continue
            head = line.split(" : ", 1)[0].strip()
            names += [n.strip() for n in head.split(",") if n.strip()]
        return names
    return []


def signature_parameters(obj) -> list[str]:
    """The parameters a caller passes (``self`` left out; ``*args``/``**kw`` spelt so)."""
    sig = inspect.signature(obj)
    names = []
    for p in sig.parameters.values():
        if p.kind is p.VAR_POSITIONAL:
            names.append(f"*{p.name}")
        elif p.kind is p.VAR_KEYWORD:
            names.append(f"**{p.name}")
        else:
            names.append(p.name)
    return names


#: The namespaces whose functions and classes the check covers: the package's, its registry's and the
#: experiment pipeline's.
CHECKED_NAMESPACES = ("miso_cpp", "miso_cpp.registry", "miso_cpp.experiments")


def _public_callables():
    """Every function and class of the ``__all__`` of :data:`CHECKED_NAMESPACES` whose signature Python
    can read (the C++ classes bound by pybind11 describe themselves in their own docstrings)."""
    import importlib

    out = []
    for modname in CHECKED_NAMESPACES:
        module = importlib.import_module(modname)
        for name in module.__all__:
            obj = getattr(module, name)
            if not callable(obj):
                continue
            try:
                inspect.signature(obj)
            except (TypeError, ValueError):
                continue
            out.append(pytest.param(obj, id=f"{modname}.{name}"))
    return out


def test_the_check_covers_minimize_and_optimizer():
    ids = {p.id.rpartition(".")[2] for p in _public_callables()}
    assert {"minimize", "Optimizer", "methods", "classic", "cec2017", "engineering", "make_grid", "run_grid",
            "tagged"} <= ids


@pytest.mark.parametrize("obj", _public_callables())
def test_parameters_section_lists_every_parameter(obj):
    expected = signature_parameters(obj)
    documented = documented_parameters(obj.__doc__)
    if not expected:
        assert not documented, f"{obj.__name__} takes no parameters but documents {documented}"
        return
    missing = [n for n in expected if n not in documented]
    extra = [n for n in documented if n not in expected]
    assert not missing and not extra, (
        f"{obj.__name__}'s Parameters section: missing {missing}, not in the signature {extra}")
    assert documented == expected, f"{obj.__name__}: documented in the order {documented}, signature {expected}"


def test_parser_of_parameters_sections():
    doc = """Summary.

    Parameters
    ----------
    a : int
        first.
    b, c
        second and third,
        on two lines.
    **kw
        the rest.

    Returns
    -------
    int
    """
    assert documented_parameters(doc) == ["a", "b", "c", "**kw"]
    assert documented_parameters("No sections.") == []


# -- methods() reads as a table and works as a list ------------------------------------------------


def test_methods_is_the_list_of_dicts_of_the_registry():
    table = miso_cpp.methods()
    assert isinstance(table, list) and isinstance(table, MethodTable)
    assert table == miso_cpp._core.methods()
    assert [m["name"] for m in table] == miso_cpp.method_names()
    assert all(isinstance(m, dict) and {"name", "summary", "params"} <= set(m) for m in table)


def test_methods_prints_an_aligned_table_within_120_columns():
    table = miso_cpp.methods()
    text = str(table)
    assert repr(table) == text
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= MethodTable.WIDTH == 120
    starts = [line.split(" ", 1)[0] for line in lines]
    flat = " ".join(text.split())
    for m in table:
        assert m["name"] in starts, m["name"]
        for p in m["params"]:
            assert f"{p['name']}=" in flat, (m["name"], p["name"])
    # The summary column starts at the same place on every row.
    width = max(len(m["name"]) for m in table)
    summary_col = lines[0].index("summary")
    assert summary_col == width + 2
    for m in table:
        row = next(line for line in lines if line.split(" ", 1)[0] == m["name"])
        assert row[summary_col:].startswith(m["summary"].split()[0]), m["name"]


def test_methods_table_shows_defaults_and_narrower_widths():
    table = miso_cpp.methods()
    miso = next(m for m in table if m["name"] == "MISO")
    flat = " ".join(str(table).split())
    choice = next(p for p in miso["params"] if p.get("choices"))
    assert f"{choice['name']}={choice['default']}" in flat
    assert max(len(line) for line in table.format(80).splitlines()) <= 80


def test_the_worked_example_algorithm_on_the_architecture_page_is_the_tested_file():
    """docs/architecture.md shows examples/algorithm/random_search.hpp, which
    tests/cpp/test_worked_example.cpp registers and runs: the page's code is that file's."""
    root = Path(__file__).resolve().parents[2]
    page = (root / "docs" / "architecture.md").read_text(encoding="utf-8")
    marker = "<!-- worked-example: algorithm examples/algorithm/random_search.hpp -->"
    block = page[page.index(marker):].split("```cpp\n", 1)[1].split("```", 1)[0]
    shown = [line.strip() for line in block.splitlines() if line.strip()]
    source = (root / "examples" / "algorithm" / "random_search.hpp").read_text(encoding="utf-8")
    lines = [line.strip() for line in source.splitlines() if line.strip()]
    first = lines.index(shown[0])
    assert lines[first:first + len(shown)] == shown
    assert shown[-1] == "};" and lines[first + len(shown)].startswith("}  // namespace")
    test = (root / "tests" / "cpp" / "test_worked_example.cpp").read_text(encoding="utf-8")
    assert '#include "../../examples/algorithm/random_search.hpp"' in test and '{"sota"}' in test
