"""The kinematic equations as readable text and as LaTeX.

Names follow docs/design.md in text (``alpha_dot = ...``); in LaTeX they become the paper's
symbols: ``phi1_dot`` -> ``\\dot{\\varphi}_{1}``, ``x_S`` -> ``x_{S}``, ``rho`` -> ``\\rho``.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core import names


def latex_name(name: str) -> str:
    """LaTeX for a mecatrail name, from the name table (:func:`mecatrail.core.names.latex`).

    Examples
    --------
    >>> latex_name("phi1_dot"), latex_name("theta2_1"), latex_name("b_S"), latex_name("psi")
    ('\\\\dot{\\\\varphi}_{1}', '\\\\theta_{2,1}', 'b_{S}', '\\\\psi')
    """
    return names.latex(name)


def _names(expr: sp.Expr) -> dict[sp.Symbol, str]:
    return {s: latex_name(str(s)) for s in expr.free_symbols if isinstance(s, sp.Symbol)}


def substituted(kin: Kinematics, values: Mapping[str, sp.Expr] | None) -> list[sp.Eq]:
    """The equations with some parameters replaced (``{"delta": pi/4}``), each coefficient
    of an independent velocity simplified for reading."""
    equations = list(kin.equations)
    substitution = {sp.Symbol(k, real=True): v for k, v in (values or {}).items()}
    result = []
    for eq in equations:
        rhs = sp.expand(eq.rhs.subs(substitution))
        rhs = sum(
            (sp.factor_terms(sp.simplify(rhs.coeff(u))) * u for u in kin.independent),
            sp.Integer(0),
        )
        result.append(sp.Eq(eq.lhs, rhs))
    return result


def equations_text(kin: Kinematics, values: Mapping[str, sp.Expr] | None = None) -> str:
    """One line per dependent velocity: ``alpha_dot = ...``."""
    return "\n".join(f"{eq.lhs} = {sp.sstr(eq.rhs)}" for eq in substituted(kin, values))


def equations_latex(kin: Kinematics, values: Mapping[str, sp.Expr] | None = None) -> str:
    """A LaTeX ``align`` environment with one row per dependent velocity."""
    rows = []
    for eq in substituted(kin, values):
        names = _names(eq.lhs) | _names(eq.rhs)
        rhs = sp.latex(eq.rhs, symbol_names=names)
        rows.append(f"  {latex_name(str(eq.lhs))} &= {rhs}")
    return "\\begin{align}\n" + " \\\\\n".join(rows) + "\n\\end{align}"
