"""The algorithm lists and run defaults, derived from the C++ registry (``algorithms/all.hpp``).

Every list of algorithm names the experiments use is a view of the registry's tags, so a name is
written once, in C++; likewise the run defaults come from ``RunOptions{}`` (``core/defaults.hpp``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Sequence
from typing import Any

from . import _core

__all__ = [
    "ABLATION",
    "BASELINE",
    "BUILTIN_METHODS",
    "DEFAULT_METHOD",
    "NLOPT_ALGORITHMS",
    "PAPER_ALGORITHMS",
    "PAPER_BEST",
    "PAPER_ORDER",
    "REFERENCE",
    "RUN_DEFAULTS",
    "SOTA_ALGORITHMS",
    "PrintedTable",
    "default_text",
    "find_name",
    "iteration_limit",
    "side_by_side",
    "tagged",
    "unknown_name",
]

_METHODS: list[dict[str, Any]] = _core.methods()

#: The run options' defaults (N, T, penalty, polish fraction, ...), as C++ has them.
RUN_DEFAULTS: dict[str, Any] = dict(_core.run_defaults())


def default_text(value: Any) -> str:
    """A parameter's default as the method and handler tables print it.

    Parameters
    ----------
    value
        The default: a number, or a choice parameter's name.

    Returns
    -------
    str
        A choice's name as it is; finite integral values below 10**6 exactly (``3``, not ``3.0``);
        other numbers to six significant digits.
    """
    if isinstance(value, str):
        return value
    x = float(value)
    return str(int(x)) if math.isfinite(x) and x == int(x) and abs(x) < 1e6 else f"{x:.6g}"


class PrintedTable(list):
    """A list of dicts that prints as an aligned text table (:func:`miso_cpp.methods`,
    :func:`miso_cpp.constraint_handlers`): a plain ``list`` for code, a table for a reader.

    Parameters
    ----------
    iterable
        The entries (dicts), as for ``list``.

    Notes
    -----
    A subclass gives the lines (``_lines(width)``); a line still longer than the width is shortened.
    """

    #: Columns of the table: a terminal's 120.
    WIDTH = 120

    def _lines(self, width: int) -> list[str]:
        raise NotImplementedError

    def format(self, width: int = WIDTH) -> str:
        """The table, every line at most ``width`` characters (at least 60)."""
        import textwrap

        width = max(int(width), 60)
        return "\n".join(textwrap.shorten(line, width, placeholder="...") if len(line) > width else line
                         for line in self._lines(width))

    def __str__(self) -> str:
        return self.format()

    __repr__ = __str__


def side_by_side(*columns: tuple[Sequence[str], int]) -> list[str]:
    """Columns of lines set side by side, two spaces apart.

    Parameters
    ----------
    *columns
        ``(lines, width)`` per column, left to right: the column's lines (already wrapped to its width)
        and its width. Every column but the last is padded to its width; a column with fewer lines is
        blank below them.

    Returns
    -------
    list of str
        The lines, trailing spaces dropped.
    """
    rows = max(len(lines) for lines, _ in columns)
    out = []
    for i in range(rows):
        cells = [lines[i] if i < len(lines) else "" for lines, _ in columns]
        padded = [f"{cell:<{width}}" for cell, (_, width) in zip(cells[:-1], columns[:-1])]
        out.append("  ".join([*padded, cells[-1]]).rstrip())
    return out


def find_name(name: Any, names: Iterable[str]) -> str | None:
    """The entry of ``names`` that ``name`` spells, up to case (method names are case-insensitive
    everywhere, as in C++), or None.

    Parameters
    ----------
    name
        The name asked for (anything that is not a string matches nothing).
    names
        The known names, spelled as they are registered.

    Returns
    -------
    str or None
        The registered spelling of ``name``.
    """
    if not isinstance(name, str):
        return None
    key = name.lower()
    return next((n for n in names if n.lower() == key), None)


def unknown_name(kind: str, name: Any, names: Sequence[str], note: str = "") -> ValueError:
    """The error for a name :func:`find_name` did not find: the known names, and the closest ones.

    Parameters
    ----------
    kind
        What the name names, for the message ("method", "algorithm").
    name
        The name asked for.
    names
        The known names, listed in the message.
    note
        Text appended to the list (e.g. why some methods failed to load).

    Returns
    -------
    ValueError
        ``unknown KIND 'name'; available: ...``, with "did you mean ...?" when names are close.
    """
    by_key = {n.lower(): n for n in names}
    close = difflib.get_close_matches(str(name).lower(), list(by_key), n=3) if isinstance(name, str) else []
    hint = f"; did you mean {' or '.join(repr(by_key[c]) for c in close)}?" if close else ""
    return ValueError(f"unknown {kind} {name!r}; available: {', '.join(names)}{note}{hint}")


def iteration_limit(max_iter: int | None, max_evals: int | None) -> int:
    """The iteration limit T of a run (0: none), the one budget rule of every Python entry point.

    ``max_iter`` when given (0 explicitly: no limit); otherwise no limit when an evaluation budget
    ``max_evals`` is given (the budget alone ends the run, as in scipy and NLopt; methods with a
    schedule derive its horizon from the budget), else the paper's T = ``RUN_DEFAULTS["max_iter"]``.
    With both given, whichever ends first. miso::opt applies the same rule to ``set_maxeval``.

    Parameters
    ----------
    max_iter
        The iteration limit asked for, or None when not given.
    max_evals
        The evaluation budget asked for, or None (or 0) when not given.

    Returns
    -------
    int
        T for the run options (0: no iteration limit).
    """
    if max_iter is not None:
        return int(max_iter)
    return 0 if max_evals else int(RUN_DEFAULTS["max_iter"])


#: The method the comparisons are made against (the paper's proposal) and the one it extends.
REFERENCE: str = next(m["name"] for m in _METHODS if "proposed" in m["tags"])
BASELINE: str = next(m["name"] for m in _METHODS if "baseline" in m["tags"])

#: Every built-in method, in registry order: the methods registered at run time
#: (:func:`miso_cpp.register_method`, tag ``"plugin"``) are listed by :func:`miso_cpp.methods` after these.
BUILTIN_METHODS: tuple[str, ...] = tuple(m["name"] for m in _METHODS if "plugin" not in m["tags"])

#: The registry's first entry: the method ``minimize`` and the CLI run by default.
DEFAULT_METHOD: str = _METHODS[0]["name"]


def tagged(tag: str, *, paper_order: bool = False) -> tuple[str, ...]:
    """The registry names carrying ``tag``.

    Parameters
    ----------
    tag : str
        ``paper``, ``ablation``, ``paper_best``, ``sota``, ``nlopt``, ``proposed`` or ``baseline``.
    paper_order : bool
        In the paper's column order rather than the registry's.

    Returns
    -------
    tuple of str
    """
    entries = [m for m in _METHODS if tag in m["tags"]]
    if paper_order:
        entries.sort(key=lambda m: m["paper_column"])
    return tuple(m["name"] for m in entries)


#: Every method of the paper's tables, in their column order (the twelve and the ablation variants).
PAPER_ORDER: tuple[str, ...] = tuple(
    m["name"] for m in sorted((m for m in _METHODS if m["paper_column"] > 0), key=lambda m: m["paper_column"]))
#: The paper's twelve algorithms, in its column order.
PAPER_ALGORITHMS: tuple[str, ...] = tagged("paper", paper_order=True)
#: The ablation of section 4.4: SO, one variant per strategy, MISO.
ABLATION: tuple[str, ...] = tagged("ablation", paper_order=True)
#: The paper's best five, compared with the state of the art: best (rightmost column) first.
PAPER_BEST: tuple[str, ...] = tuple(reversed(tagged("paper_best", paper_order=True)))
#: The state-of-the-art methods the comparison adds.
SOTA_ALGORITHMS: tuple[str, ...] = tagged("sota")
#: NLopt's global methods in the registry.
NLOPT_ALGORITHMS: tuple[str, ...] = tagged("nlopt")
