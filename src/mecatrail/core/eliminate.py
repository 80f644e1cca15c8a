r"""Eliminations ``c = e_c`` resolved into each other, each only when it is asked for.

An elimination's expression may contain other eliminated coordinates; resolving it replaces
them by their own resolved expressions, recursively, and expands:

.. math:: \bar e_c = \operatorname{expand}\bigl(e_c\,[d := \bar e_d
    \ \text{for every eliminated } d \text{ in } e_c]\bigr).

Eliminations that contain each other in a cycle are one system: the rows
:math:`c - e_c = 0` of the cycle's coordinates are solved together when they are linear in
them (the Jacobian free of them); if that system is singular the eliminations cannot all be
made (:class:`Invalid`), if it is not linear they are not resolved here (:class:`Tangled`).
Each resolution computed is charged to a :class:`~mecatrail.core.work.Work`
(:data:`RESOLVE_COST`), so a search that resolves many choices stays within a counted bound.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from mecatrail.core.work import Work

__all__ = ["RESOLVE_COST", "Eliminations", "Invalid", "Tangled"]

RESOLVE_COST = 10
"""Operations charged for each elimination resolved (once per expression and resolution of
the coordinates it contains) and for each coordinate of a cycle solved."""


class Invalid(Exception):
    """The eliminations of a cycle cannot all be made: their rows depend on the cycle's
    coordinates through fewer combinations than there are coordinates."""


class Tangled(Exception):
    """Eliminations in a cycle that is not linear in its coordinates (not resolved)."""


class Eliminations:
    """``eliminated`` (coordinate -> expression), resolved lazily (module docstring).

    ``memo`` maps ``(expression, resolved inner eliminations)`` to the resolved expression;
    pass the same dictionary to the eliminations of many choices that share them."""

    def __init__(
        self,
        eliminated: dict[sp.Symbol, sp.Expr],
        work: Work,
        memo: dict[tuple[sp.Expr, frozenset], sp.Expr] | None = None,
    ) -> None:
        self.eliminated = dict(eliminated)
        self.work = work
        self.memo = {} if memo is None else memo
        self._done: dict[sp.Symbol, sp.Expr] = {}
        self._untangled = False

    def __contains__(self, c: object) -> bool:
        return c in self.eliminated

    def names(self) -> list[sp.Symbol]:
        """The eliminated coordinates, in the given order."""
        return list(self.eliminated)

    def value(self, c: sp.Symbol) -> sp.Expr:
        """The resolved expression that eliminates ``c``; raises :class:`Invalid` or
        :class:`Tangled` for a cycle that cannot be resolved."""
        try:
            return self._visit(c, set())
        except _Cycle:
            if self._untangled:  # pragma: no cover - a solved cycle leaves none behind
                raise Tangled from None
            self.eliminated, self._done, self._untangled = _untangled(self), {}, True
            return self._visit(c, set())

    def restricted(self, own: frozenset[sp.Symbol] | set[sp.Symbol]) -> dict[sp.Symbol, sp.Expr]:
        """The resolved eliminations of the coordinates in ``own`` only."""
        return {c: self.value(c) for c in self.eliminated if c in own}

    def _visit(self, c: sp.Symbol, path: set[sp.Symbol]) -> sp.Expr:
        if c in self._done:
            return self._done[c]
        if c in path:
            raise _Cycle
        path.add(c)
        inner = {d: self._visit(d, path) for d in _inside(self.eliminated, c)}
        path.discard(c)
        expr = self.eliminated[c]
        key = (expr, frozenset(inner.items()))
        if key not in self.memo:
            self.work.charge(RESOLVE_COST)
            self.memo[key] = sp.expand(expr.xreplace(inner) if inner else expr)
        self._done[c] = self.memo[key]
        return self._done[c]


class _Cycle(Exception):  # eliminations that contain each other
    pass


def _inside(eliminated: dict[sp.Symbol, sp.Expr], c: sp.Symbol) -> list[sp.Symbol]:
    """The eliminated coordinates in the expression that eliminates ``c``."""
    symbols = _symbols(eliminated[c])
    return [d for d in eliminated if d != c and d in symbols]


@lru_cache(maxsize=4096)
def _symbols(expr: sp.Expr) -> frozenset[sp.Basic]:
    """``expr.free_symbols``, once per expression (SymPy walks the tree on every call; a
    search asks for the same eliminations' symbols choice after choice)."""
    return frozenset(expr.free_symbols)


def _untangled(found: Eliminations) -> dict[sp.Symbol, sp.Expr]:
    """The eliminations with those on a cycle solved together, so that none contains another
    of its cycle (module docstring)."""
    eliminated = found.eliminated

    def reach(c: sp.Symbol) -> set[sp.Symbol]:
        seen: set[sp.Symbol] = set()
        stack = list(_inside(eliminated, c))
        while stack:
            d = stack.pop()
            if d not in seen:
                seen.add(d)
                stack.extend(_inside(eliminated, d))
        return seen

    cyclic = [c for c in eliminated if c in reach(c)]
    found.work.charge(RESOLVE_COST * len(cyclic))
    rows = [c - eliminated[c] for c in cyclic]
    jacobian = sp.Matrix([[sp.diff(r, d) for d in cyclic] for r in rows])
    if jacobian.free_symbols & set(cyclic):
        raise Tangled(", ".join(str(c) for c in cyclic))
    if jacobian.rank(simplify=True) < len(cyclic):
        raise Invalid(", ".join(str(c) for c in cyclic))
    solution = sp.solve(rows, cyclic, dict=True)
    if len(solution) != 1:  # pragma: no cover - a regular linear system has one solution
        raise Tangled(", ".join(str(c) for c in cyclic))
    return {c: sp.expand(solution[0][c]) if c in cyclic else e for c, e in eliminated.items()}
