"""scipy.optimize's classes as the API uses them, without importing scipy.optimize at ``import miso_cpp``.

Importing scipy.optimize takes about a second (it loads scipy.linalg); the package needs it only to
build an :class:`~scipy.optimize.OptimizeResult` and to recognise the ``Bounds`` and constraint objects
a caller passes. An object of one of those classes exists only once scipy.optimize has been imported
(importing any of its submodules imports the package first), so recognising one needs no import.
"""

from __future__ import annotations

import sys
from typing import Any


def is_instance(obj: Any, *names: str) -> bool:
    """Whether ``obj`` is an instance of one of scipy.optimize's classes ``names`` (``"Bounds"``)."""
    module = sys.modules.get("scipy.optimize")
    return module is not None and isinstance(obj, tuple(getattr(module, n) for n in names))


def OptimizeResult(**fields: Any) -> Any:  # noqa: N802 (it builds the class of that name)
    """A :class:`scipy.optimize.OptimizeResult` with ``fields``."""
    from scipy.optimize import OptimizeResult as result

    return result(**fields)
