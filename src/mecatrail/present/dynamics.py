r"""The equations of motion :math:`M(q)\,\dot u + h(q, u) = B(q)\,\tau` as text and LaTeX.

Entries of ``M`` and ``B`` are simplified for reading where that is cheap; ``h`` is printed
with its common subexpressions (``x_0``, ``x_1``, ...) named first, since for a train with a
trailer its entries run to hundreds of operations.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from mecatrail.core import names
from mecatrail.dynamics.equations import Dynamics

_SIMPLIFY_OPS = 200


def _readable(expr: sp.Expr) -> sp.Expr:
    if expr == 0 or expr.is_number:
        return expr
    if sp.count_ops(expr) > _SIMPLIFY_OPS:
        return sp.factor_terms(expr)
    return sp.factor_terms(sp.simplify(expr))


def substituted(
    dyn: Dynamics, values: Mapping[str, sp.Expr] | None = None
) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """``(M, h, B)`` with some parameters replaced (``{"delta": pi/4}``), simplified."""
    substitution = {sp.Symbol(k, real=True): v for k, v in (values or {}).items()}
    M = dyn.M.subs(substitution).applyfunc(_readable)
    B = dyn.B.subs(substitution).applyfunc(_readable)
    h = dyn.h.subs(substitution).applyfunc(_readable)
    return M, h, B


def _cse(h: sp.Matrix) -> tuple[list[tuple[sp.Symbol, sp.Expr]], sp.Matrix]:
    replacements, reduced = sp.cse(list(h), symbols=sp.numbered_symbols("x_"))
    return replacements, sp.Matrix(reduced)


def dynamics_text(dyn: Dynamics, values: Mapping[str, sp.Expr] | None = None) -> str:
    """``M``, ``h`` and ``B`` entry by entry, plain text."""
    M, h, B = substituted(dyn, values)
    u = ", ".join(map(str, dyn.independent))
    tau = ", ".join(map(str, dyn.torques))
    lines = [f"M(q) u_dot + h(q, u) = B(q) tau,  u = ({u}),  tau = ({tau})", ""]
    lines += [f"M[{i},{j}] = {sp.sstr(M[i, j])}" for i in range(M.rows) for j in range(i, M.cols)]
    lines.append("(M is symmetric)")
    replacements, reduced = _cse(h)
    lines += [f"{s} = {sp.sstr(e)}" for s, e in replacements]
    lines += [f"h[{i}] = {sp.sstr(reduced[i])}" for i in range(reduced.rows)]
    lines += [f"B[{i},{j}] = {sp.sstr(B[i, j])}" for i in range(B.rows) for j in range(B.cols)]
    return "\n".join(lines)


def _latex(expr: sp.Expr) -> str:
    symbols = {s: names.latex(str(s)) for s in expr.free_symbols if isinstance(s, sp.Symbol)}
    return str(sp.latex(expr, symbol_names=symbols))


def dynamics_latex(dyn: Dynamics, values: Mapping[str, sp.Expr] | None = None) -> str:
    """LaTeX: the equation, then ``align`` environments for ``M``, ``h`` and ``B``."""
    M, h, B = substituted(dyn, values)
    u = ", ".join(names.latex(str(s)) for s in dyn.independent)
    tau = ", ".join(names.latex(str(s)) for s in dyn.torques)
    parts = [
        r"M(q)\,\dot u + h(q, u) = B(q)\,\tau, \quad u = (" + u + r"), \quad \tau = (" + tau + ")",
        "\\begin{align}\n"
        + " \\\\\n".join(
            f"  M_{{{i + 1}{j + 1}}} &= {_latex(M[i, j])}"
            for i in range(M.rows)
            for j in range(i, M.cols)
        )
        + "\n\\end{align}",
    ]
    replacements, reduced = _cse(h)
    rows = [f"  {_latex(s)} &= {_latex(e)}" for s, e in replacements]
    rows += [f"  h_{{{i + 1}}} &= {_latex(reduced[i])}" for i in range(reduced.rows)]
    parts.append("\\begin{align}\n" + " \\\\\n".join(rows) + "\n\\end{align}")
    parts.append("B = " + _latex(B))
    return "\n\n".join(parts)
