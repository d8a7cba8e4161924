"""Your own optimizer as a method of the library: :func:`register_method`.

A Python optimizer that speaks ask/tell becomes a registered method, run by the library's one run
loop (``Optimizer::run_into`` through the C++ ``ExternalAlgorithm``, ``core/external.hpp``): the
Evaluator clips its points to the box, counts them, cuts the last batch at the budget, applies
stopval, max_time and the constraint handling, keeps the best point and the curves, exactly as for
the built-in methods. It then works wherever they do: :func:`miso_cpp.minimize`,
:class:`miso_cpp.Optimizer`, the experiment grid and its store, tables and figures, ``reproduce
--sota --algorithms`` and the command line (``--plugin MODULE``, or the ``miso_cpp.methods`` entry
point group of an installed package). See docs/plugins.md.

>>> import numpy as np, miso_cpp
>>> class RandomSearch:
...     def __init__(self, bounds, rng, batch=10):
...         self.lo, self.hi, self.rng, self.batch = bounds[:, 0], bounds[:, 1], rng, batch
...     def ask(self):
...         return self.rng.uniform(self.lo, self.hi, size=(self.batch, self.lo.size))
...     def tell(self, X, f):
...         pass
>>> miso_cpp.register_method("RS", RandomSearch, params={"batch": {"default": 10, "min": 1, "max": 1000}})
>>> res = miso_cpp.minimize(lambda x: float((x ** 2).sum()), [(-5, 5)] * 3, method="RS", max_evals=500, seed=1)
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import math
import pickle
import sys
import threading
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from . import _core
from .registry import find_name

__all__ = [
    "ENTRY_POINT_GROUP",
    "is_plugin",
    "load_entry_points",
    "load_plugin",
    "plugin_names",
    "register_method",
    "unregister_method",
]

#: The entry point group an installed package declares its methods in (pyproject.toml:
#: ``[project.entry-points."miso_cpp.methods"]``, ``name = "module"`` or ``name = "module:register"``).
ENTRY_POINT_GROUP = "miso_cpp.methods"

#: Keyword the factory gets the run's evaluation budget through, when its signature names it.
_BUDGET = "budget"
#: Keyword a ``tell`` gets the violations through, when its signature names it.
_VIOLATION = "violation"
#: Options minimize() takes next to a method's parameters: a plugin parameter may not shadow one.
_RUN_OPTION_NAMES = ("penalty", "penalty_power", "feasibility_tol", "polish_method", "polish_fraction")


@dataclasses.dataclass(frozen=True)
class _Param:
    name: str
    kind: str  # "float", "int", "bool" or "choice"
    default: Any
    low: float
    high: float
    doc: str
    choices: tuple[str, ...] = ()

    def core_spec(self) -> dict[str, Any]:
        default = float(self.choices.index(self.default)) if self.kind == "choice" else float(self.default)
        return {"name": self.name, "doc": self.doc, "default": default, "min": self.low, "max": self.high,
                "integer": self.kind in ("int", "bool", "choice"), "choices": list(self.choices)}

    def value(self, core_value: Any) -> Any:
        """The value the factory gets, from what the core holds (a number, or a choice name)."""
        if self.kind == "choice":
            return str(core_value)
        if self.kind == "bool":
            return bool(core_value)
        if self.kind == "int":
            return int(core_value)
        return float(core_value)


@dataclasses.dataclass(frozen=True)
class _Plugin:
    name: str
    factory: Callable[..., Any]
    params_spec: Any  # as given to register_method (re-registration in worker processes)
    params: tuple[_Param, ...]
    doc: str
    tags: tuple[str, ...]
    module: str  # the module that registered it
    takes_budget: bool


_lock = threading.RLock()
_plugins: dict[str, _Plugin] = {}
_entry_points_loaded = False
_entry_point_errors: dict[str, str] = {}


def _where(name: str) -> str:
    return f"plugin method {name!r}"


def _describe(factory: Any) -> str:
    mod = getattr(factory, "__module__", None)
    qual = getattr(factory, "__qualname__", None) or type(factory).__name__
    return f"{mod}.{qual}" if mod else qual


def _is_real(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _parse_param(method: str, pname: Any, spec: Any) -> _Param:
    where = f"parameter {pname!r} of {_where(method)}"
    if not isinstance(pname, str) or not pname.isidentifier():
        raise ValueError(f"{where}: a parameter name must be a Python identifier (it is passed as a keyword)")
    if pname == _BUDGET or pname in _RUN_OPTION_NAMES:
        raise ValueError(f"{where}: {pname!r} is reserved (the library passes or takes it itself)")
    if not isinstance(spec, Mapping):
        spec = {"default": spec}
    unknown = set(spec) - {"default", "min", "max", "doc", "integer", "choices"}
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)}; use default, min, max, doc, integer, choices")
    doc = spec.get("doc", "")
    if not isinstance(doc, str):
        raise ValueError(f"{where}: doc must be a string, got {doc!r}")
    if "choices" in spec:
        choices = spec["choices"]
        if (isinstance(choices, str) or not isinstance(choices, Sequence) or not choices
                or not all(isinstance(c, str) for c in choices) or len(set(choices)) != len(choices)):
            raise ValueError(f"{where}: choices must be a non-empty list of distinct strings, got {choices!r}")
        default = spec.get("default", choices[0])
        if default not in choices:
            raise ValueError(f"{where}: default {default!r} is not one of its choices {list(choices)}")
        if set(spec) & {"min", "max", "integer"}:
            raise ValueError(f"{where}: a choice parameter takes no min, max or integer")
        return _Param(pname, "choice", default, 0.0, float(len(choices) - 1), doc, tuple(choices))
    if "default" not in spec:
        raise ValueError(f"{where}: a default is needed")
    default = spec["default"]
    if isinstance(default, (bool, np.bool_)):
        if set(spec) & {"min", "max", "integer"}:
            raise ValueError(f"{where}: a True/False parameter takes no min, max or integer")
        return _Param(pname, "bool", bool(default), 0.0, 1.0, doc)
    if not _is_real(default) or not math.isfinite(float(default)):
        raise ValueError(f"{where}: the default must be a finite number, True/False, or a choice; got {default!r}")
    integer = spec.get("integer", isinstance(default, (int, np.integer)))
    if not isinstance(integer, (bool, np.bool_)):
        raise ValueError(f"{where}: integer must be True or False, got {integer!r}")
    bounds = []
    for key, fallback in (("min", -math.inf), ("max", math.inf)):
        b = spec.get(key, fallback)
        if not _is_real(b) or math.isnan(float(b)):
            raise ValueError(f"{where}: {key} must be a number, got {b!r}")
        bounds.append(float(b))
    low, high = bounds
    if not low <= float(default) <= high:
        raise ValueError(f"{where}: the default {default!r} is outside [{low:g}, {high:g}]")
    if integer and float(default) != math.floor(float(default)):
        raise ValueError(f"{where}: the default {default!r} of an integer parameter is not an integer")
    kind = "int" if integer else "float"
    return _Param(pname, kind, int(default) if integer else float(default), low, high, doc)


def _accepts_keyword(fn: Any, keyword: str) -> bool:
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return False
    p = sig.parameters.get(keyword)
    return p is not None and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)


def _builtin_names() -> list[str]:
    return [m["name"] for m in _core.methods() if "plugin" not in m["tags"]]


def register_method(name: str, factory: Callable[..., Any], *, params: Mapping[str, Any] | None = None,
                    doc: str = "", tags: Sequence[str] = ()) -> None:
    """Register a Python ask/tell optimizer as method ``name``.

    Parameters
    ----------
    name
        The method's name (case-insensitive, as every method's). A built-in method's name is refused;
        so is one another plugin has, unless the same factory (same module and name, e.g. a module
        imported again) registers it again.
    factory
        ``factory(bounds, rng, **options)`` starts one run: ``bounds`` is the box as a (D, 2) array of
        (low, high) rows, ``rng`` a :class:`numpy.random.Generator` seeded from the run's seed (its only
        source of randomness, so that a seed fixes the run), ``options`` the method's parameters (every
        one, defaults filled in). If the factory names a ``budget`` parameter it also gets the run's
        evaluation budget (an int, or None when the run has none). It returns an object with

        - ``ask()``: the next points, a (k, D) array of real numbers (k >= 1, finite);
        - ``tell(X, f)``: ``X`` the object ``ask`` returned, ``f`` the (k,) values of its points, as
          the run's constraint handler gives them (the default penalty folds any violation into f).
          A ``tell`` naming a ``violation`` parameter also gets the (k,) violations the handler pairs
          with f (nonzero under ``deb``/``epsilon``, which compare (violation, f) pairs);
        - optionally ``done``: True (an attribute, or a method returning it) once the optimizer has
          stopped by its own rule; the run then ends with status SUCCESS.

        The library evaluates every asked point at its projection onto the box, and cuts the last
        batch at the budget (that batch is not told).
    params
        The parameters, ``{name: spec}``: a spec is a default value (a number, True/False), or a dict
        with ``default``, ``min``, ``max``, ``integer``, ``doc``, or ``choices`` (a list of names; the
        default is the first unless given). :func:`miso_cpp.methods` lists them and every run checks
        its options against them, as for the built-in methods.
    doc
        A description; its first line is the summary :func:`miso_cpp.methods` shows.
    tags
        Extra tags for :func:`miso_cpp.methods` (every plugin has the tag ``"plugin"``).

    Notes
    -----
    Plugins registered by importing a module are registered again in the grid's worker processes
    (by the factory itself, which is sent to them, or by importing that module again).
    """
    if not isinstance(name, str) or not name.strip() or name != name.strip():
        raise ValueError(f"a method name must be a non-empty string without surrounding spaces, got {name!r}")
    if not callable(factory):
        raise ValueError(f"the factory of {_where(name)} must be callable, got {factory!r}")
    if not isinstance(doc, str):
        raise ValueError(f"doc of {_where(name)} must be a string, got {doc!r}")
    if isinstance(tags, str) or not all(isinstance(t, str) for t in tags):
        raise ValueError(f"tags of {_where(name)} must be a list of strings, got {tags!r}")
    if params is None:
        params = {}
    if not isinstance(params, Mapping):
        raise ValueError(f"params of {_where(name)} must be a dict of name: spec, got {params!r}")
    _register(name, factory, params, doc, tuple(tags), str(sys._getframe(1).f_globals.get("__name__", "__main__")))


def _register(name: str, factory: Callable[..., Any], params: Mapping[str, Any], doc: str, tags: tuple[str, ...],
              module: str) -> None:
    parsed = tuple(_parse_param(name, k, v) for k, v in params.items())
    with _lock:
        builtin = find_name(name, _builtin_names())
        if builtin is not None:
            raise ValueError(f"method name {name!r} is taken by the built-in method {builtin}; choose another "
                             "(e.g. prefixed with your package's name, 'mypkg:...')")
        old = _plugin(name)
        if old is not None:
            if _describe(old.factory) != _describe(factory):
                raise ValueError(f"method name {name!r} is already registered by {old.module} "
                                 f"(factory {_describe(old.factory)}); unregister_method({old.name!r}) first")
            _unregister(old.name)
        summary = (doc.strip().splitlines() or [f"Python optimizer {_describe(factory)}"])[0]
        plugin = _Plugin(name, factory, dict(params), parsed, doc, tags, module, _accepts_keyword(factory, _BUDGET))
        _core.register_external(name, summary, [p.core_spec() for p in parsed],
                                lambda lo, hi, seed, budget, values: _start(plugin, lo, hi, seed, budget, values),
                                ["plugin", *tags])
        _plugins[name] = plugin


def _plugin(name: Any) -> _Plugin | None:
    """The plugin ``name`` spells (case-insensitive), or None; the caller holds ``_lock``."""
    found = find_name(name, _plugins)
    return None if found is None else _plugins[found]


def _unregister(name: str) -> None:
    _core.unregister_external(name)
    del _plugins[name]


def unregister_method(name: str) -> None:
    """Remove a method :func:`register_method` registered.

    Parameters
    ----------
    name
        The plugin method's name (case-insensitive); any other name is a ValueError.
    """
    with _lock:
        p = _plugin(name)
        if p is None:
            raise ValueError(f"no plugin method {name!r}; plugin methods: {', '.join(_plugins) or '(none)'}")
        _unregister(p.name)


def plugin_names() -> list[str]:
    """The methods registered with :func:`register_method`, in registration order."""
    with _lock:
        return list(_plugins)


def is_plugin(name: str) -> bool:
    with _lock:
        return find_name(name, _plugins) is not None


def _with_note(exc: BaseException, note: str) -> BaseException:
    if hasattr(exc, "add_note"):  # Python >= 3.11
        exc.add_note(note)
    return exc


def _start(plugin: _Plugin, lower: np.ndarray, upper: np.ndarray, seed: int, budget: int | None,
           values: dict[str, Any]) -> "_Search":
    """One run's search: the factory called with the box, a generator seeded from the run and the options."""
    bounds = np.column_stack([lower, upper])
    rng = np.random.default_rng(seed)
    options = {p.name: p.value(values[p.name]) for p in plugin.params}
    if plugin.takes_budget:
        options[_BUDGET] = budget
    try:
        obj = plugin.factory(bounds, rng, **options)
    except Exception as exc:
        raise _with_note(exc, f"(in the factory {_describe(plugin.factory)} of {_where(plugin.name)})")
    missing = [m for m in ("ask", "tell") if not callable(getattr(obj, m, None))]
    if missing:
        raise ValueError(f"the factory {_describe(plugin.factory)} of {_where(plugin.name)} returned "
                         f"{type(obj).__name__!s} object without {' and '.join(f'{m}()' for m in missing)}; "
                         "it must return an object with ask() -> (k, D) array and tell(X, f)")
    return _Search(plugin.name, obj, int(bounds.shape[0]))


class _Search:
    """What the C++ ExternalAlgorithm calls: the plugin's object, its answers checked."""

    def __init__(self, name: str, obj: Any, dim: int) -> None:
        self.name, self.obj, self.dim = name, obj, dim
        self.asked: Any = None
        self.tell_violation = _accepts_keyword(obj.tell, _VIOLATION)

    def _call(self, what: str, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except Exception as exc:
            raise _with_note(exc, f"(in {what} of {_where(self.name)})")

    def ask(self) -> np.ndarray:
        raw = self._call("ask()", self.obj.ask)
        expected = f"expected a (k, {self.dim}) array of real numbers, one row per point"
        try:
            X = np.asarray(raw)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"ask() of {_where(self.name)} returned {type(raw).__name__}, which is not an array "
                             f"({exc}); {expected}") from None
        if X.dtype.kind not in "fiu":
            raise ValueError(f"ask() of {_where(self.name)} returned {type(raw).__name__} of dtype {X.dtype}; "
                             f"{expected}")
        if X.ndim != 2 or X.shape[1] != self.dim or X.shape[0] < 1:
            raise ValueError(f"ask() of {_where(self.name)} returned an array of shape {X.shape}; {expected}")
        if not np.all(np.isfinite(X)):
            bad = int(np.argwhere(~np.isfinite(X))[0][0])
            raise ValueError(f"ask() of {_where(self.name)} returned a non-finite coordinate in point {bad}: "
                             f"{X[bad].tolist()}")
        self.asked = raw
        return np.ascontiguousarray(X, dtype=float)

    def tell(self, f: np.ndarray, v: np.ndarray) -> None:
        if self.tell_violation:
            self._call("tell()", self.obj.tell, self.asked, f, **{_VIOLATION: v})
        else:
            self._call("tell()", self.obj.tell, self.asked, f)

    def done(self) -> bool:
        d = getattr(self.obj, "done", False)
        if callable(d):
            d = self._call("done()", d)
        if not isinstance(d, (bool, np.bool_)):
            raise ValueError(f"done of {_where(self.name)} must be True or False, got {d!r}")
        return bool(d)


# -- loading plugins: modules, entry points, worker processes --------------------------------------


def load_plugin(module: str) -> None:
    """Import ``module`` (``--plugin MODULE``), which registers its methods; errors name the module."""
    if not isinstance(module, str) or not module:
        raise ValueError(f"a plugin is a module name, got {module!r}")
    try:
        importlib.import_module(module)
    except Exception as exc:
        raise ValueError(f"plugin module {module!r} could not be loaded: {type(exc).__name__}: {exc}") from exc


def _entry_points() -> list[Any]:
    from importlib.metadata import entry_points

    eps = entry_points()
    if hasattr(eps, "select"):
        return list(eps.select(group=ENTRY_POINT_GROUP))
    return list(eps.get(ENTRY_POINT_GROUP, []))  # Python 3.9


def load_entry_points(*, strict: bool = False) -> dict[str, str]:
    """Load the installed packages' plugins (entry point group ``miso_cpp.methods``), once per process.

    An entry point names a module (importing it registers its methods) or a callable in one, called
    with no arguments. A plugin that fails is reported with a RuntimeWarning naming it (a ValueError
    with ``strict=True``) and skipped; the others still load. Returns the failures, by entry point name.
    """
    global _entry_points_loaded
    with _lock:
        if not _entry_points_loaded:
            _entry_points_loaded = True
            for ep in _entry_points():
                try:
                    obj = ep.load()
                    if callable(obj) and not inspect.ismodule(obj):
                        obj()
                except Exception as exc:  # noqa: BLE001 - one broken plugin must not hide the others
                    _entry_point_errors[ep.name] = (f"plugin entry point {ep.name!r} ({ep.value}) of group "
                                                    f"{ENTRY_POINT_GROUP} failed: {type(exc).__name__}: {exc}")
                    warnings.warn(_entry_point_errors[ep.name], RuntimeWarning, stacklevel=2)
        if strict and _entry_point_errors:
            raise ValueError("; ".join(_entry_point_errors.values()))
        return dict(_entry_point_errors)


def entry_point_errors() -> list[str]:
    """The messages of the entry points that failed to load (for an unknown method's error)."""
    with _lock:
        return list(_entry_point_errors.values())


def portable() -> tuple[tuple[Any, ...], ...]:
    """The registrations a worker process needs to register the same methods: (name, factory or None,
    params, doc, tags, module); the factory is None when it cannot be pickled (the module is imported
    then)."""
    out = []
    with _lock:
        for p in _plugins.values():
            try:
                pickle.dumps(p.factory)
                factory = p.factory
            except Exception:  # noqa: BLE001 - a lambda or a local class: the module registers it again
                factory = None
            out.append((p.name, factory, p.params_spec, p.doc, p.tags, p.module))
    return tuple(out)


def ensure(registrations: Sequence[tuple[Any, ...]]) -> None:
    """Register, in this process, the methods of :func:`portable` that it does not have yet."""
    for name, factory, params, doc, tags, module in registrations:
        if is_plugin(name):
            continue
        if factory is not None:
            _register(name, factory, params, doc, tags, module)
            continue
        if module != "__main__":
            load_plugin(module)
        if not is_plugin(name):
            raise ValueError(f"{_where(name)} is not registered in this worker process: its factory cannot be "
                             f"pickled, and importing {module!r} did not register it. Register it at the top level "
                             "of an importable module (not under `if __name__ == '__main__':`), with a module-level "
                             "factory")
