r"""A normal form for polynomials in sines and cosines: :math:`\cos^2 x = 1 - \sin^2 x`.

Exact linear algebra over the rational functions in :math:`\sin x, \cos x` (see
:mod:`mecatrail.analysis.staged`) and rotations composed along a train leave the identity
:math:`\sin^2 x + \cos^2 x = 1` unused: a denominator :math:`3(\sin^2\delta + \cos^2\delta)`,
a hitch row still depending on the heading of the body in front. Reducing each polynomial
modulo :math:`\sin^2 x + \cos^2 x - 1` (every even power of a cosine written in sines) is
cheap, exact and canonical, which ``simplify`` and ``trigsimp`` are not.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["pythagorean"]


def _is_square_cosine(e: sp.Basic) -> bool:
    return bool(e.is_Pow and isinstance(e.base, sp.cos) and e.exp.is_Integer and int(e.exp) >= 2)


def _lower(e: sp.Pow) -> sp.Expr:
    k = int(e.exp)
    x = e.base.args[0]
    return (1 - sp.sin(x) ** 2) ** (k // 2) * sp.cos(x) ** (k % 2)


def pythagorean(polynomial: sp.Expr) -> sp.Expr:
    r"""``polynomial`` with every :math:`\cos^k x` (:math:`k \ge 2`) written with sines,
    expanded:

    .. math:: \cos^{k} x = (1 - \sin^2 x)^{\lfloor k/2 \rfloor}\,\cos^{k \bmod 2} x

    Examples
    --------
    >>> import sympy as sp
    >>> d = sp.Symbol("delta")
    >>> pythagorean(3 * sp.sin(d) ** 2 + 3 * sp.cos(d) ** 2)
    3
    """
    expanded = sp.expand(polynomial)
    if not expanded.has(sp.cos):
        return expanded
    return sp.expand(expanded.replace(_is_square_cosine, _lower))
