"""The six constrained engineering design problems of the MISO paper (section 5.2).

Each problem is a C++ object (``miso_cpp._core.EngineeringProblem``, a subclass of the generic
``miso_cpp._core.Problem``), so ``miso_cpp.minimize`` runs it entirely in C++. Besides the
generic interface (``dim``, ``lower``, ``upper``, ``name``, ``optimum``, ``__call__``,
``evaluate_batch``, ``n_ineq``) it offers:

- ``objective(x)`` and ``constraints(x)`` (an array g with g <= 0 feasible),
- ``is_feasible(x)``: x inside the box and every g_k(x) <= ``feasibility_tolerance`` (1e-9, or
  1e-5 for the welded beam whose stress and load constraints are in psi and lb: its best-known x*
  violates g2 by 3.5e-6 psi, 3e-10 relative); a point outside the box is never feasible,
- ``total_violation(x)`` (the sum of max(0, g_k) plus the distance outside the box, what Deb's
  rules compare), ``max_violation(x)`` (the largest constraint or bound violation),
- ``repair(x)``: the point actually evaluated (the rolling bearing's ball count Z = round(x[2])),
- ``optimum_x``, ``optimum_source``, ``variant``, ``abbreviation``, ``integer_variables``.

Formulations, sources and the paper's defects: docs/problems.md.
"""

from __future__ import annotations

from typing import List, Optional

from . import _core

__all__ = ["engineering", "engineering_problems", "engineering_variants"]


def engineering_problems() -> List[str]:
    """Names accepted by :func:`engineering`, in the paper's order.

    Returns
    -------
    list of str
    """
    return list(_core.engineering_problem_names())


def engineering_variants(name: str) -> List[str]:
    """Formulation variants of a problem; the first is the default (it reproduces the paper).

    Parameters
    ----------
    name : str
        A name from :func:`engineering_problems` or the paper's abbreviation.

    Returns
    -------
    list of str
    """
    return list(_core.engineering_variants(_check_name(name)))


def engineering(name: str, variant: Optional[str] = None) -> "_core.EngineeringProblem":
    """An engineering design problem of the paper, evaluated in C++.

    Parameters
    ----------
    name : str
        welded_beam, spring, cantilever_beam, rolling_bearing, speed_reducer, three_bar_truss, or the
        paper's abbreviations WBD, TCSD, CBD, REBD, SRD, TBTD.
    variant : str, optional
        A formulation from :func:`engineering_variants` (None: the default, which reproduces the paper's
        tables).

    Returns
    -------
    miso_cpp._core.EngineeringProblem
        The problem (see the module's description for its methods).

    Raises
    ------
    ValueError
        For an unknown name or variant, listing the valid ones.
    """
    name = _check_name(name)
    if variant is not None and not isinstance(variant, str):
        raise ValueError(f"variant must be a string or None, got {variant!r}")
    if variant == "":
        raise ValueError(f"variant must be one of {engineering_variants(name)} or None, got ''")
    return _core.make_engineering(name, variant or "")


def _check_name(name: str) -> str:
    if not isinstance(name, str):
        raise ValueError(
            f"engineering problem name must be a string, got {name!r}; known: {', '.join(engineering_problems())}"
        )
    return name
