"""miso_cpp: the Snake Optimizer, MISO and competitors in C++, with CEC and engineering problems.

>>> import miso_cpp
>>> res = miso_cpp.minimize(lambda x: float((x**2).sum()), [(-5, 5)] * 3, seed=1)
"""

from __future__ import annotations

from ._core import Problem, __version__
from .ask_tell import Optimizer
from .cec import cec2017, cec2022, cec_available
from .engineering import engineering, engineering_problems, engineering_variants
from .handlers import ConstraintHandler, constraint_handlers
from .optimize import method_names, methods, minimize
from .plugins import register_method, unregister_method
from .problems import classic

__all__ = [
    "ConstraintHandler",
    "Optimizer",
    "Problem",
    "__version__",
    "cec2017",
    "cec2022",
    "cec_available",
    "classic",
    "constraint_handlers",
    "engineering",
    "engineering_problems",
    "engineering_variants",
    "method_names",
    "methods",
    "minimize",
    "register_method",
    "unregister_method",
]

from . import community as _community  # noqa: E402 - registers pycma's and nevergrad's methods when installed

_community.register_installed()
