"""The API reference pages, one per public module, derived from the package's ``__all__`` lists.

Each public object is documented once, in the shortest public module that exports it (``miso_cpp.minimize``
rather than ``miso_cpp.optimize.minimize``); a module page lists the names it re-exports with a link to
that page. A module without ``__all__`` contributes the public functions and classes defined in it.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import shutil
from pathlib import Path
from types import ModuleType
from typing import Any

PACKAGE = "miso_cpp"
#: A value longer than this is not printed after a constant's name (its docstring says what it is).
MAX_VALUE_REPR = 100


def public_modules(package: str = PACKAGE) -> list[ModuleType]:
    """The package and its submodules whose dotted names have no component starting with ``_``."""
    root = importlib.import_module(package)
    names = [package] + sorted(
        info.name for info in pkgutil.walk_packages(root.__path__, package + ".")
        if not any(part.startswith("_") for part in info.name.split("."))
    )
    return [importlib.import_module(n) for n in names]


def public_names(module: ModuleType) -> list[str]:
    """``__all__``, or the public functions and classes the module defines."""
    names = getattr(module, "__all__", None)
    if names is not None:
        return [n for n in names if not n.startswith("__")]
    return [n for n, obj in vars(module).items()
            if not n.startswith("_") and (inspect.isfunction(obj) or inspect.isclass(obj))
            and getattr(obj, "__module__", None) == module.__name__]


def _kind(obj: Any) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


def canonical_homes(modules: list[ModuleType]) -> dict[int, str]:
    """id(object) -> the module it is documented in: the shortest dotted path exporting it."""
    homes: dict[int, str] = {}
    for module in sorted(modules, key=lambda m: (m.__name__.count("."), modules.index(m))):
        for name in public_names(module):
            obj = getattr(module, name)
            if _kind(obj) == "data" and isinstance(obj, (int, float, str, bool)):
                continue  # equal small values may share an id without being the same constant
            homes.setdefault(id(obj), module.__name__)
    return homes


def _title(text: str, char: str) -> str:
    return f"{text}\n{char * len(text)}\n"


def module_page(module: ModuleType, homes: dict[int, str]) -> str:
    modname = module.__name__
    own: dict[str, list[str]] = {"class": [], "exception": [], "function": [], "data": []}
    elsewhere: list[tuple[str, str]] = []
    for name in public_names(module):
        obj = getattr(module, name)
        home = homes.get(id(obj), modname)
        if home == modname:
            own[_kind(obj)].append(name)
        else:
            elsewhere.append((name, home))
    # A module shadowed by an attribute of its package (the function miso_cpp.engineering hides the
    # module miso_cpp.engineering) is not declared under that name, which the attribute owns: its
    # description is the module docstring's text.
    parent, _, last = modname.rpartition(".")
    shadowed = bool(parent) and getattr(importlib.import_module(parent), last, module) is not module
    intro = (inspect.cleandoc(module.__doc__ or "") + "\n" if shadowed
             else f".. automodule:: {modname}\n   :no-members:\n")
    lines = [_title(modname, "="), intro, f".. currentmodule:: {modname}\n"]
    listed = [n for kind in ("class", "exception", "function", "data") for n in own[kind]]
    if listed:
        lines.append(".. autosummary::\n\n" + "".join(f"   {n}\n" for n in listed))
    if elsewhere:
        refs = ", ".join(f":{_role(getattr(module, n))}:`{home}.{n}`" for n, home in elsewhere)
        lines.append(f"Also exported here: {refs}.\n")
    sections = (("class", "Classes", "autoclass", "   :members:\n"),
                ("exception", "Exceptions", "autoexception", ""),
                ("function", "Functions", "autofunction", ""),
                ("data", "Constants", "autodata", None))
    for kind, heading, directive, options in sections:
        if not own[kind]:
            continue
        lines.append(_title(heading, "-"))
        for name in own[kind]:
            if options is None:
                value = repr(getattr(module, name))
                options = "" if len(value) <= MAX_VALUE_REPR else "   :no-value:\n"
                lines.append(f".. {directive}:: {name}\n{options}")
                options = None
            else:
                lines.append(f".. {directive}:: {name}\n{options}")
    return "\n".join(lines)


def _role(obj: Any) -> str:
    kind = _kind(obj)
    return {"class": "class", "exception": "exc", "function": "func"}.get(kind, "data")


def write_api_pages(out_dir: Path) -> list[Path]:
    """Writes one page per public module into ``out_dir`` (emptied first); returns the pages."""
    if out_dir.exists():
        shutil.rmtree(out_dir)
    out_dir.mkdir(parents=True)
    modules = public_modules()
    homes = canonical_homes(modules)
    pages = []
    for module in modules:
        page = out_dir / f"{module.__name__}.rst"
        page.write_text(module_page(module, homes))
        pages.append(page)
    return pages
