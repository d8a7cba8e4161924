"""Constraint handlers with parameters: the C++ registry's handlers (``core/constraint_handler.hpp``) as
Python sees them.

A run's ``constraint_handling`` is a handler's name, or a name with values for some of its parameters:
``"epsilon"``, ``"epsilon:theta=0.5,cp=3"``, ``{"name": "epsilon", "theta": 0.5}`` or
``ConstraintHandler("epsilon", theta=0.5)`` are accepted wherever a run is described (``minimize``,
``Optimizer``, the experiment grid, the ``--constraint-handling`` flag of the command line). Every form
is checked by the C++ core, against the handler's own parameter table (:func:`constraint_handlers`), so
an unknown handler or parameter, a value outside its range or NaN is a ValueError naming it, before any
evaluation. The text form is what the result store records.
"""

from __future__ import annotations

import textwrap
from typing import Any

from . import _core
from .registry import PrintedTable, default_text, side_by_side

__all__ = ["ConstraintHandler", "HandlerTable", "as_handler", "constraint_handlers", "constraint_handling_names"]


def _number_text(x: float) -> str:
    """A parameter value in the text form: exact (repr), integral values without ".0"."""
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


class ConstraintHandler:
    """A registered constraint handler by name, with values for some of its parameters.

    ``ConstraintHandler("epsilon", theta=0.5)``; the parameters not given keep their defaults
    (:func:`constraint_handlers` lists them). The handler and its values are checked when the object
    is made (ValueError naming an unknown handler or parameter or a value outside its range). ``str``
    gives the text form ``"epsilon:theta=0.5"`` that :func:`as_handler` reads back.

    Parameters
    ----------
    name
        A registered handler's name (:func:`constraint_handlers`).
    **params
        Values for some of its parameters, real numbers in their printed ranges.
    """

    __slots__ = ("name", "params")

    def __init__(self, name: str, **params: float) -> None:
        if not isinstance(name, str):
            raise ValueError(f"a constraint handler's name must be a string, got {name!r}")
        values = _core.constraint_handling_values({"name": name, **params})  # the core's checks
        #: The handler's name, as registered.
        self.name: str = name
        #: The parameters given, in the order of the handler's table, as floats.
        self.params: dict[str, float] = {k: float(params[k]) for k in values if k in params}

    def core_value(self) -> str | dict[str, Any]:
        """What the C++ run options take: the name, or a dict of the name and the parameters given."""
        return {"name": self.name, **self.params} if self.params else self.name

    def values(self) -> dict[str, float]:
        """Every parameter of the handler with the value a run uses (given, or the default)."""
        return dict(_core.constraint_handling_values(self.core_value()))

    @property
    def text(self) -> str:
        """``"name"`` or ``"name:param=value,..."`` (exact values): the form the result store records."""
        return self.name + ("" if not self.params else
                            ":" + ",".join(f"{k}={_number_text(v)}" for k, v in self.params.items()))

    def __str__(self) -> str:
        return self.text

    def __repr__(self) -> str:
        args = "".join(f", {k}={_number_text(v)}" for k, v in self.params.items())
        return f"ConstraintHandler({self.name!r}{args})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ConstraintHandler) and (self.name, self.params) == (other.name, other.params)

    def __hash__(self) -> int:
        return hash((self.name, tuple(self.params.items())))


def _from_text(text: str) -> ConstraintHandler:
    name, sep, rest = text.partition(":")
    params: dict[str, float] = {}
    if sep:
        for item in rest.split(","):
            key, eq, value = item.partition("=")
            key = key.strip()
            if not eq or not key:
                raise ValueError(f"constraint_handling {text!r}: expected 'name:param=value,param=value', "
                                 f"got the item {item!r}")
            if key in params:
                raise ValueError(f"constraint_handling {text!r}: parameter {key!r} is given twice")
            try:
                params[key] = float(value)
            except ValueError:
                raise ValueError(f"constraint_handling {text!r}: the value of {key!r} must be a real number, "
                                 f"got {value.strip()!r}") from None
    return ConstraintHandler(name.strip(), **params)


def as_handler(value: Any) -> ConstraintHandler:
    """``value`` as a checked :class:`ConstraintHandler`: a name, the text ``"name:param=value,..."``, a
    dict ``{"name": name, param: value, ...}`` or a ConstraintHandler; ValueError otherwise."""
    if isinstance(value, ConstraintHandler):
        return value
    if isinstance(value, str):
        return _from_text(value)
    if isinstance(value, dict):
        params = dict(value)
        name = params.pop("name", None)
        if not isinstance(name, str):
            raise ValueError(f"a constraint_handling dict needs a string 'name', got {value!r}")
        bad = [k for k in params if not isinstance(k, str)]
        if bad:
            raise ValueError(f"constraint handler parameter names must be strings, got {bad[0]!r}")
        return ConstraintHandler(name, **params)
    raise ValueError("constraint_handling must be a handler name, the text 'name:param=value,...', a dict "
                     f"{{'name': name, param: value, ...}} or a ConstraintHandler, got {value!r}")


class HandlerTable(PrintedTable):
    """The list of handler dicts :func:`constraint_handlers` returns, printed as an aligned table.

    A plain ``list`` of ``dict`` for code; ``str`` and ``repr`` give one line per handler (name and
    description) followed by one line per parameter (name, default, accepted values, doc), at most
    :attr:`WIDTH` columns wide.
    """

    def _lines(self, width: int) -> list[str]:
        name_w = max([len("handler")] + [len(h["name"]) for h in self])
        rows: list[tuple[str, str, str, str]] = []
        for h in self:
            rows.append((h["name"], "", "", h["doc"]))
            for p in h["params"] or [{"name": "(no parameters)", "default": None, "range": "", "doc": ""}]:
                default = "" if p["default"] is None else default_text(p["default"])
                rows.append(("", f"{p['name']} = {default}" if default else p["name"], p["range"], p["doc"]))
        param_w = max([len("parameter = default")] + [len(r[1]) for r in rows])
        range_w = max([len("accepts")] + [len(r[2]) for r in rows])
        doc_w = max(20, width - name_w - param_w - range_w - 6)
        lines = [f"{'handler':<{name_w}}  {'parameter = default':<{param_w}}  {'accepts':<{range_w}}  doc",
                 f"{'-' * name_w}  {'-' * param_w}  {'-' * range_w}  {'-' * min(doc_w, 40)}"]
        for name, param, accepted, doc in rows:
            if name:  # the handler's own line: its description spans the columns after the name
                lines += side_by_side(([name], name_w), (textwrap.wrap(doc, width - name_w - 2) or [""], 0))
            else:
                lines += side_by_side(([""], name_w), ([param], param_w), ([accepted], range_w),
                                      (textwrap.wrap(doc, doc_w) or [""], doc_w))
        lines.append(f"{len(self)} constraint handlers; each entry is a dict (name, doc, params: name, default, "
                     "doc, min, max, min_open, integer, range)")
        return lines


def constraint_handlers() -> HandlerTable:
    """The registered constraint handlers, in registry order (the first is the run default).

    Returns
    -------
    HandlerTable
        A list with one dict per handler: ``name``, ``doc`` (one line) and ``params``, a list of dicts
        (``name``, ``default``, ``doc``, ``min``, ``max``, ``min_open`` (``min`` itself refused),
        ``integer`` and ``range``, the accepted values as the refusal writes them). Printed, an aligned
        table. The built-in ``penalty``, ``deb``, ``epsilon`` and ``adaptive`` come first, then those
        registered in C++ with ``register_constraint_handler``.
    """
    return HandlerTable(_core.constraint_handlers())


def constraint_handling_names() -> list[str]:
    """Names accepted by ``constraint_handling``: the C++ registry's handlers."""
    return [h["name"] for h in _core.constraint_handlers()]
