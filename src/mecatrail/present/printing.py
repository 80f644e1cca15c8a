"""The kinematic equations as readable text and as LaTeX.

Names follow DESIGN.md in text (``alpha_dot = ...``); in LaTeX they become the paper's
symbols: ``phi1_dot`` -> ``\\dot{\\varphi}_{1}``, ``x_S`` -> ``x_{S}``, ``rho`` -> ``\\rho``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

import sympy as sp

from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core.symbols import DOT

_GREEK = {
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "zeta",
    "eta",
    "theta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "rho",
    "sigma",
    "tau",
    "upsilon",
    "phi",
    "chi",
    "psi",
    "omega",
}
_VARIANTS = {"phi": r"\varphi"}


def latex_name(name: str) -> str:
    """LaTeX for a mecatrail name.

    Examples
    --------
    >>> latex_name("phi1_dot"), latex_name("theta2_1"), latex_name("b_S"), latex_name("psi")
    ('\\\\dot{\\\\varphi}_{1}', '\\\\theta_{2,1}', 'b_{S}', '\\\\psi')
    """
    if name.endswith(DOT):
        inner = latex_name(name[: -len(DOT)])
        base, sep, sub = inner.partition("_")
        return rf"\dot{{{base}}}{sep}{sub}"
    head, _, tail = name.partition("_")
    match = re.fullmatch(r"([A-Za-z]+?)(\d*)", head)
    letters, digits = (match.group(1), match.group(2)) if match else (head, "")
    if letters in _GREEK:
        base = _VARIANTS.get(letters, "\\" + letters)
    elif len(letters) > 1 and letters.startswith("V"):
        base = "V"
        tail = letters[1:] + ("_" + tail if tail else "")
    else:
        base = letters
    parts = [p for p in (digits, tail.replace("_", ",")) if p]
    if tail.startswith(("xi", "eta")) and not digits:
        word, _, rest = tail.partition("_")
        parts = ["\\" + word + (" " + rest if rest else "")]
    return base + ("_{" + ",".join(parts) + "}" if parts else "")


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
