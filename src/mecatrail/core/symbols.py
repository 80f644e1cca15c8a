"""One place that makes SymPy symbols, so the same name is the same symbol everywhere."""

from __future__ import annotations

import sympy as sp

DOT = "_dot"


def symbol(name: str) -> sp.Symbol:
    """The real SymPy symbol called ``name`` (coordinates, rates and parameters alike)."""
    return sp.Symbol(name, real=True)


def rate(name: str) -> sp.Symbol:
    """The symbol of the time derivative of coordinate ``name``: ``phi1`` -> ``phi1_dot``."""
    return symbol(name + DOT)
