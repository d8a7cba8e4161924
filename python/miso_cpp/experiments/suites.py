"""Benchmark suites: what a problem spec means, and how a problem key becomes a problem.

A :class:`Suite` parses the specs that start with its name (``cec2022:F1-F12:10``), expands them
into canonical problem keys (``cec2022:F1:10``), parses a key back (:class:`ProblemInfo`), builds
the problem of a key, says whether its problems may run on threads (C++ problems release the GIL;
a Python problem does not), and names the paper's table of each problem group.

Adding a suite is one subclass and one :func:`register` call, next to the suite's own code::

    class BBOB(Suite):
        name = "bbob"
        def expand(self, spec, args): ...
        def info(self, key): ...
        def build(self, info): ...
    register(BBOB())

A suite that lives in another package of miso_cpp (the UAV suite, in :mod:`miso_cpp.uav.suite`)
is registered by module name (:func:`register_module`) and imported on first use, so this package
does not import that one.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Sequence
from typing import Any

import miso_cpp

from ..problems import classic_names

__all__ = [
    "ENGINEERING_ORDER",
    "MAX_DIM",
    "ProblemInfo",
    "Suite",
    "get_suite",
    "register",
    "register_module",
    "suite_names",
]

#: The engineering problems in the paper's order (Tables 18-23).
ENGINEERING_ORDER = ("welded_beam", "spring", "cantilever_beam", "rolling_bearing", "speed_reducer", "three_bar_truss")

#: Largest dimension a spec accepts (far above any experiment's needs).
MAX_DIM = 100_000


@dataclasses.dataclass(frozen=True)
class ProblemInfo:
    """What a canonical problem key stands for."""

    key: str
    suite: str  # the suite's registered name: cec2017, cec2022, engineering, uav, classic, ...
    func: str  # "F7", "welded_beam", "uav", "sphere"
    dim: int | None  # None until the problem is built (engineering, uav)

    @property
    def group(self) -> str:
        """The table a problem belongs to (``cec2022 D=10``, ``engineering``)."""
        return get_suite(self.suite).group(self)

    @property
    def func_index(self) -> int:
        """Sort key inside a group (the function number, or the paper's order)."""
        return get_suite(self.suite).order(self)

    @property
    def paper_table(self) -> int | None:
        """The paper's table of this problem when it has one of its own (Tables 17-23), else None."""
        return get_suite(self.suite).paper_table(self)


class Suite:
    """One benchmark suite. Subclasses set ``name`` and implement expand, info and build."""

    name: str = ""
    #: Problems are C++ (evaluations release the GIL): a thread pool runs them in parallel.
    thread_safe: bool = True
    #: The paper's table numbers: group or func -> table number, or (results, p-values) per group.
    reference_tables: dict[str, Any] = {}
    #: One line for ``miso-cpp list``: the spec's form.
    usage: str = ""
    #: Application problems get one table each (Tables 17-23: Best, Median, ..., Friedman over the
    #: runs); benchmark functions one table per group (Tables 4-8: Ave and Std per function).
    application: bool = False

    def available(self) -> bool:
        """Whether this build of miso_cpp has the suite's problems."""
        return True

    def expand(self, spec: str, args: list[str]) -> list[str]:
        """Canonical keys of ``spec`` (``args`` are its ``:``-separated parts after the suite name)."""
        raise NotImplementedError

    def info(self, key: str) -> ProblemInfo:
        """Parse one of this suite's canonical keys (no problem is built)."""
        raise NotImplementedError

    def build(self, info: ProblemInfo) -> tuple[Any, dict[str, Any]]:
        """The problem of a key: (problem object, extra ``minimize()`` keywords)."""
        raise NotImplementedError

    def group(self, info: ProblemInfo) -> str:
        """One table per suite and dimension when the key has a dimension, else one per suite."""
        return self.name if info.dim is None else f"{self.name} D={info.dim}"

    def order(self, info: ProblemInfo) -> int:
        return 0

    def paper_table(self, info: ProblemInfo) -> int | None:
        """The paper's table of an application problem (``reference_tables[func]``); the report
        prints the application tables in this order, the problems the paper has not after them."""
        number = self.reference_tables.get(info.func)
        return number if isinstance(number, int) else None

    def competition_budget(self, dim: int) -> int:
        """The evaluations one run gets at dimension ``dim`` under the suite's own competition
        (``reproduce --sota``'s competition protocol); a ValueError when it defines none."""
        raise ValueError(f"no competition budget for {self.name} at D = {dim}")

    def describe(self) -> str:
        """The line ``miso-cpp list`` prints."""
        return self.usage or self.name


_REGISTRY: dict[str, Suite] = {}
_MODULES: dict[str, str] = {}
_ORDER: list[str] = []  # registration order (what error messages and ``miso-cpp list`` show)


def register(suite: Suite, *, replace: bool = False) -> Suite:
    """Make ``suite`` known under ``suite.name`` (ValueError if the name is taken, unless ``replace``)."""
    if not isinstance(suite, Suite):
        raise ValueError(f"a suite must be a Suite instance, got {suite!r}")
    name = suite.name
    if not isinstance(name, str) or not name or not name.isidentifier() or name != name.lower():
        raise ValueError(f"a suite name must be a lower-case identifier, got {name!r}")
    # (A name registered by module is taken by the suite that module registers.)
    if not replace and name in _REGISTRY:
        raise ValueError(f"a suite named {name!r} is already registered")
    _MODULES.pop(name, None)
    _REGISTRY[name] = suite
    if name not in _ORDER:
        _ORDER.append(name)
    return suite


def unregister(name: str) -> None:
    """Forget a suite (tests register toy suites and remove them again)."""
    _REGISTRY.pop(name, None)
    _MODULES.pop(name, None)
    if name in _ORDER:
        _ORDER.remove(name)


def register_module(name: str, module: str) -> None:
    """Make suite ``name`` known; importing ``module`` registers it (on first use)."""
    if name in _REGISTRY or name in _MODULES:
        raise ValueError(f"a suite named {name!r} is already registered")
    _MODULES[name] = module
    _ORDER.append(name)


def suite_names() -> list[str]:
    """Every registered suite name, in registration order."""
    return list(_ORDER)


class _Unavailable(Suite):
    """A suite whose module cannot be imported in this build."""

    def __init__(self, name: str, reason: str) -> None:
        self.name, self.reason = name, reason

    def available(self) -> bool:
        return False

    def _fail(self, *_: Any) -> Any:
        raise ValueError(f"the {self.name} suite is not available in this build of miso_cpp ({self.reason})")

    expand = info = build = _fail


def get_suite(name: str) -> Suite:
    """The suite registered as ``name`` (ValueError naming the known ones otherwise)."""
    suite = _REGISTRY.get(name)
    if suite is not None:
        return suite
    module = _MODULES.get(name)
    if module is None:
        raise ValueError(f"unknown suite {name!r}; known: {', '.join(suite_names())}")
    try:
        importlib.import_module(module)
    except ImportError as exc:
        return _Unavailable(name, str(exc))
    if name not in _REGISTRY:
        raise ValueError(f"module {module} did not register the suite {name!r}")
    return _REGISTRY[name]


# -- helpers the suites share ----------------------------------------------------------------
def int_list(text: str, what: str, spec: str) -> list[int]:
    """``1,3,5-7`` (an optional ``F`` before each number) as a list of integers."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip().upper().removeprefix("F")
        if "-" in part:
            a, b = part.split("-", 1)
            a, b = a.strip().upper().removeprefix("F"), b.strip().upper().removeprefix("F")
            if not (a.isdigit() and b.isdigit()) or int(a) > int(b):
                raise ValueError(f"bad {what} range {part!r} in problem spec {spec!r}")
            out.extend(range(int(a), int(b) + 1))
        elif part.isdigit():
            out.append(int(part))
        else:
            raise ValueError(f"bad {what} {part!r} in problem spec {spec!r}")
    return out


# -- the built-in suites -----------------------------------------------------------------------
class CECSuite(Suite):
    """``cecYYYY:FUNCS:DIMS``: functions and dimensions as lists or ranges; ``all`` = every function
    with official data at that dimension."""

    def __init__(self, name: str, reference_tables: dict[str, Any], *, competition_evals: dict[int, int] | None = None,
                 competition_evals_per_dim: int | None = None) -> None:
        self.name = name
        self.reference_tables = reference_tables
        self.usage = f"{name}:FUNCS:DIMS"
        # The competition's rules: a budget per dimension (CEC2022), or a multiple of D (CEC2017).
        self.competition_evals = dict(competition_evals or {})
        self.competition_evals_per_dim = competition_evals_per_dim

    def competition_budget(self, dim: int) -> int:
        if dim in self.competition_evals:
            return self.competition_evals[dim]
        if self.competition_evals_per_dim is not None and not self.competition_evals:
            return self.competition_evals_per_dim * dim
        return super().competition_budget(dim)

    def expand(self, spec: str, args: list[str]) -> list[str]:
        if len(args) != 2:
            raise ValueError(f"CEC spec must be '{self.name}:FUNCS:DIMS' (e.g. {self.name}:F1-F12:10), got {spec!r}")
        avail = [tuple(p) for p in miso_cpp.cec_available(self.name)]
        keys = []
        for d in int_list(args[1], "dimension", spec):
            if args[0].lower() == "all":
                funcs = sorted(f for f, dd in avail if dd == d)
                if not funcs:
                    raise ValueError(f"{self.name} has no function with data at dimension {d}")
            else:
                funcs = int_list(args[0], "function", spec)
            for f in funcs:
                if (f, d) not in avail:
                    raise ValueError(f"{self.name} F{f} has no official data at dimension {d} (spec {spec!r})")
                keys.append(f"{self.name}:F{f}:{d}")
        return keys

    def info(self, key: str) -> ProblemInfo:
        parts = key.split(":")
        if len(parts) != 3 or not parts[1].startswith("F") or not parts[1][1:].isdigit() or not parts[2].isdigit():
            raise ValueError(f"not a canonical problem key: {key!r}")
        return ProblemInfo(key, self.name, parts[1], int(parts[2]))

    def build(self, info: ProblemInfo) -> tuple[Any, dict[str, Any]]:
        return getattr(miso_cpp, self.name)(int(info.func[1:]), info.dim), {}

    def order(self, info: ProblemInfo) -> int:
        return int(info.func[1:])

    def describe(self) -> str:
        dims = sorted({d for _, d in miso_cpp.cec_available(self.name)})
        return f"{self.usage}   e.g. {self.name}:all:{dims[-1] if dims else 10}  (dims {dims})"


class EngineeringSuite(Suite):
    """``engineering:NAME[,NAME...]`` or ``engineering:all`` (the paper's order first)."""

    name = "engineering"
    application = True
    reference_tables = {"welded_beam": 18, "spring": 19, "cantilever_beam": 20, "rolling_bearing": 21,
                        "speed_reducer": 22, "three_bar_truss": 23}
    usage = "engineering:NAME|all"

    @staticmethod
    def names() -> list[str]:
        known = list(miso_cpp.engineering_problems())
        return [n for n in ENGINEERING_ORDER if n in known] + [n for n in known if n not in ENGINEERING_ORDER]

    def expand(self, spec: str, args: list[str]) -> list[str]:
        if len(args) != 1:
            raise ValueError(f"engineering spec must be 'engineering:NAME[,NAME...]' or 'engineering:all', got {spec!r}")
        known = self.names()
        if args[0].lower() == "all":
            return [f"engineering:{n}" for n in known]
        names = [n.strip() for n in args[0].split(",")]
        for n in names:
            if n not in known:
                raise ValueError(f"unknown engineering problem {n!r} in problem spec {spec!r}; known: {', '.join(known)}")
        return [f"engineering:{n}" for n in names]

    def info(self, key: str) -> ProblemInfo:
        parts = key.split(":")
        if len(parts) != 2:
            raise ValueError(f"not a canonical problem key: {key!r}")
        return ProblemInfo(key, self.name, parts[1], None)

    def build(self, info: ProblemInfo) -> tuple[Any, dict[str, Any]]:
        return miso_cpp.engineering(info.func), {}

    def order(self, info: ProblemInfo) -> int:
        return ENGINEERING_ORDER.index(info.func) if info.func in ENGINEERING_ORDER else 0

    def describe(self) -> str:
        return f"{self.usage}   ({', '.join(self.names())})"


class ClassicSuite(Suite):
    """``classic:NAME[,NAME...]:DIMS``: the classic test functions at any dimension."""

    name = "classic"
    usage = "classic:NAMES:DIMS"

    def expand(self, spec: str, args: list[str]) -> list[str]:
        if len(args) != 2:
            raise ValueError(f"classic spec must be 'classic:NAME[,NAME...]:DIMS', got {spec!r}")
        known = classic_names()
        keys = []
        for d in int_list(args[1], "dimension", spec):
            if not 1 <= d <= MAX_DIM:
                raise ValueError(f"dimension must be in [1, {MAX_DIM}], got {d} in {spec!r}")
            for n in args[0].split(","):
                n = n.strip()
                if n not in known:
                    raise ValueError(f"unknown classic function {n!r} in problem spec {spec!r}; known: {', '.join(known)}")
                keys.append(f"classic:{n}:{d}")
        return keys

    def info(self, key: str) -> ProblemInfo:
        parts = key.split(":")
        if len(parts) != 3 or not parts[2].isdigit():
            raise ValueError(f"not a canonical problem key: {key!r}")
        return ProblemInfo(key, self.name, parts[1], int(parts[2]))

    def build(self, info: ProblemInfo) -> tuple[Any, dict[str, Any]]:
        return miso_cpp.classic(info.func, info.dim), {}

    def describe(self) -> str:
        return f"{self.usage}   ({', '.join(classic_names())})"


register(CECSuite("cec2017", {"cec2017 D=30": (4, 9), "cec2017 D=50": (5, 10), "cec2017 D=100": (6, 11)},
                  competition_evals_per_dim=10_000))
register(CECSuite("cec2022", {"cec2022 D=10": (7, 12), "cec2022 D=20": (8, 13)},
                  competition_evals={10: 200_000, 20: 1_000_000}))
register(EngineeringSuite())
register_module("uav", "miso_cpp.uav.suite")
register(ClassicSuite())


# -- what the grid uses ------------------------------------------------------------------------
def expand_spec(spec: Any) -> list[str]:
    """Canonical keys of one spec string."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"a problem spec must be a non-empty string, got {spec!r}")
    parts = [p.strip() for p in spec.strip().split(":")]
    name = parts[0].lower()
    if name not in suite_names():
        raise ValueError(f"unknown suite {parts[0]!r} in problem spec {spec!r}; known: {', '.join(suite_names())}")
    return get_suite(name).expand(spec, parts[1:])


def key_info(key: str) -> ProblemInfo:
    """Parse a canonical problem key (no problem is built)."""
    name = key.split(":", 1)[0] if isinstance(key, str) else ""
    if name not in suite_names():
        raise ValueError(f"not a canonical problem key: {key!r}")
    return get_suite(name).info(key)


def reference_tables() -> dict[str, Any]:
    """Every available suite's paper table numbers, in one mapping (group or func -> number)."""
    out: dict[str, Any] = {}
    for name in suite_names():
        out.update(get_suite(name).reference_tables)
    return out


def is_application(info: ProblemInfo) -> bool:
    """Whether a problem gets a table of its own (see :attr:`Suite.application`)."""
    return get_suite(info.suite).application


def available(names: Sequence[str] | None = None) -> dict[str, bool]:
    """Which suites this build has."""
    return {n: get_suite(n).available() for n in (names or suite_names())}
