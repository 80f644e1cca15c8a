r"""The recursive form of a train's kinematics: one small linear map per body, applied in a
loop along the chain (the recursive form of Altafini's general n-trailer).

A train is a lead body and a chain of hitches. Write each body's *twist* in its own frame,
:math:`T_k = (V_{\xi k}, V_{\eta k}, \Omega_k)`, with :math:`\Omega_k = \dot\theta_k` its
angular velocity. The derived rows of body :math:`k \ge 1` (its wheel rows, eqs. 9 and 15,
and its hitch rows, eq. 23 in the trailer's frame) hold only its own twist and wheel rates,
the twist :math:`T_{k-1}` of the body in front, and the hitch angle :math:`\alpha_k`: the
rates of the angles enter through :math:`\Omega_k = \Omega_{k-1} + \dot\alpha_k` alone
(:mod:`mecatrail.constraints.derive`). With the rates written in the twists,

.. math:: \dot\psi = \Omega_0, \qquad \dot\alpha_k = \Omega_k - \Omega_{k-1},

the rows of body :math:`k` are a small linear system solved once, symbolically, for

.. math:: (T_k, \dot w_k) = M_k(\alpha_k; p)\, T_{k-1},

and the lead's rows (with its frame relations, eq. 2, when a position rate is independent)
give :math:`(T_0, \dot w_0) = M_0(q_0; p)\, u`. Composed, front to back,

.. math:: T_k = M_k^{T}\cdots M_1^{T} M_0^{T}\,u, \qquad
          (\dot x_k, \dot y_k) = R(\theta_k)\,(V_{\xi k}, V_{\eta k}),

(:math:`M^T`: the twist rows of :math:`M`) this is the unique solution of the whole
velocity system, because the system is block lower triangular in this order of bodies and
each block determines its own unknowns: every row of the train is a row of exactly one
block, and each block's solution satisfies its rows for every value of the front twist.
Hence the composed :math:`G` equals the whole-train :math:`G` of
:func:`~mecatrail.analysis.kinematics.solve_uncached` wherever both are defined (checked
numerically in ``tests/test_chain.py`` for up to four carts).

Each body adds one block of bounded size: the symbolic work is :math:`O(N)` for :math:`N`
carts, and nothing of cart :math:`k` is expanded into the lead's inputs.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np
import sympy as sp

from mecatrail.analysis.staged import solve_linear
from mecatrail.constraints import laws
from mecatrail.constraints.derive import Constraints, derived
from mecatrail.core.symbols import DOT, rate, symbol
from mecatrail.model.geometry import Train

#: Rows are chosen and the solution checked at this many random points.
_CHECKS = 3
#: A row is dependent on those kept when its rank adds less than this (relative).
_RANK_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Link:
    r"""One body's block: :math:`\mathit{unknown} = M\,\mathit{known}`.

    Attributes
    ----------
    body
        Index of the body in the train.
    known
        What the block takes: the independent velocities for the lead; the twist
        ``(V_xi, V_eta, Omega)`` of the body in front for a trailer.
    unknown
        What it gives: the body's twist ``(V_xi, V_eta, Omega)`` first, then the rates of
        its own coordinates that are not independent and not position rates (wheel rates;
        the lead's position rates too when one of them is independent).
    matrix
        ``M``, ``len(unknown) x len(known)``; entries in the parameters and the body's own
        coordinates (the hitch angle for a trailer).
    rows
        The labels of the constraint rows the block was solved from.
    """

    body: int
    known: tuple[sp.Symbol, ...]
    unknown: tuple[sp.Symbol, ...]
    matrix: sp.Matrix
    rows: tuple[str, ...]

    @property
    def twist(self) -> sp.Matrix:
        """The rows of :attr:`matrix` that give the body's twist (``3 x len(known)``)."""
        return self.matrix[:3, :]


def twist_symbols(train: Train, k: int) -> tuple[sp.Symbol, sp.Symbol, sp.Symbol]:
    """``(V_xi_<body>, V_eta_<body>, Omega_<body>)`` of body ``k``."""
    name = train.bodies[k].name
    return symbol(f"V_xi_{name}"), symbol(f"V_eta_{name}"), symbol(f"Omega_{name}")


@dataclass(frozen=True, eq=False)
class Chain:
    """A train's kinematics as a chain of links (see the module docstring).

    Attributes
    ----------
    constraints
        The derived constraints.
    independent
        The independent velocities ``u`` (rates of the lead body).
    links
        One per body, front to back.
    """

    constraints: Constraints
    independent: tuple[sp.Symbol, ...]
    links: tuple[Link, ...]

    @property
    def train(self) -> Train:
        """The train."""
        return self.constraints.train

    @cached_property
    def G(self) -> sp.Matrix:
        r"""The composed :math:`G(q)`, the products left unexpanded: row ``i`` is
        :math:`\dot q_i` per unit of each input. Exact; each entry shares the twists of the
        bodies in front as subexpressions (its size as a tree grows with :math:`N`, as a
        graph it does not)."""
        return sp.Matrix([[e for e in row] for row in self.rate_columns()])

    def rate_columns(self) -> list[list[sp.Expr]]:
        """Each rate of the train as its row of coefficients of ``u`` (see :attr:`G`): the
        straight-line :meth:`program` with its assignments substituted in turn."""
        return self._columns()[0]

    def twist_columns(self) -> dict[sp.Symbol, list[sp.Expr]]:
        """Each body-frame velocity ``V_xi_<body>``, ``V_eta_<body>`` as its coefficients
        of ``u``, composed as :meth:`rate_columns`."""
        return self._columns()[1]

    @lru_cache(maxsize=1)  # noqa: B019 - one chain, kept alive by its kinematics anyway
    def _columns(self) -> tuple[list[list[sp.Expr]], dict[sp.Symbol, list[sp.Expr]]]:
        blocks, rates = self.program()
        assignments = [a for block in blocks for a in block]
        m = len(self.independent)
        columns, twists = [], []
        for j in range(m):
            values: dict[sp.Symbol, sp.Expr] = {
                w: sp.Integer(int(i == j)) for i, w in enumerate(self.independent)
            }
            for target, expr in assignments:
                values[target] = expr.xreplace(values)
            columns.append([r.xreplace(values) for r in rates])
            twists.append(values)
        quasi = self.constraints.quasi
        return (
            [[columns[j][i] for j in range(m)] for i in range(len(rates))],
            {v: [twists[j][v] for j in range(m)] for v in quasi},
        )

    def program(self) -> tuple[list[list[tuple[sp.Symbol, sp.Expr]]], list[sp.Expr]]:
        r""":math:`\dot q = G(q)\,u` as a straight-line program, front to back.

        Returns the assignments ``(symbol, expr)`` in order, one block per body -- the
        cosine and sine of its heading (``_c_<body>``, ``_s_<body>``: the lead's from its
        heading, each trailer's from the one in front by the addition theorem, :math:`\theta_k =
        \theta_{k-1} + \alpha_k`), then its link's unknowns from the twist in front (or
        from ``u``) -- and each rate of :attr:`Constraints.rates` as an expression in the
        assigned symbols, the coordinates and ``u``: position rates by eq. (2),
        :math:`\dot\alpha_k = \Omega_k - \Omega_{k-1}`. Every expression is of bounded
        size: the work is :math:`O(N)`.
        """
        train, c = self.train, self.constraints
        blocks: list[list[tuple[sp.Symbol, sp.Expr]]] = []
        rates: dict[sp.Symbol, sp.Expr] = {w: w for w in self.independent}
        cos_sin: list[tuple[sp.Symbol, sp.Symbol]] = []
        for link in self.links:
            k = link.body
            body = train.bodies[k]
            cs = (symbol(f"_c_{body.name}"), symbol(f"_s_{body.name}"))
            if k > 0 and sp.expand(c.headings[k] - c.headings[k - 1]) == symbol(train.own_angle(k)):
                h = sp.Dummy("h")
                front = {sp.cos(h): cos_sin[-1][0], sp.sin(h): cos_sin[-1][1]}
                angle = symbol(train.own_angle(k))
                heading = (
                    sp.expand_trig(sp.cos(h + angle)).xreplace(front),
                    sp.expand_trig(sp.sin(h + angle)).xreplace(front),
                )
            else:
                heading = (sp.cos(c.headings[k]), sp.sin(c.headings[k]))
            cos_sin.append(cs)
            known = self.independent if k == 0 else twist_symbols(train, k - 1)
            values = link.matrix * sp.Matrix(known)
            blocks.append(
                [
                    *zip(cs, heading, strict=True),
                    *((w, values[r]) for r, w in enumerate(link.unknown)),
                ]
            )
            for w in link.unknown[3:]:
                rates[w] = w
            v_xi, v_eta, omega = twist_symbols(train, k)
            h = sp.Dummy("h")
            world = laws.world_velocity(sp.Matrix([v_xi, v_eta]), h).xreplace(
                {sp.cos(h): cs[0], sp.sin(h): cs[1]}
            )
            for axis, name in enumerate(body.position):
                rates.setdefault(rate(name), world[axis])
            if k == 0:
                rates.setdefault(rate(body.heading), omega)
            else:
                rates[rate(train.own_angle(k))] = omega - twist_symbols(train, k - 1)[2]
        return blocks, [rates[r] for r in c.rates]

    def evaluate(self, q: Sequence[float], p: Sequence[float]) -> np.ndarray:
        """:math:`G(q)` as numbers (``q`` in coordinate order, ``p`` in parameter order),
        by :meth:`program`: :math:`O(N)`."""
        c = self.constraints
        env: dict[sp.Symbol, sp.Expr] = {
            s: sp.Float(float(v)) for s, v in zip(c.coordinates, q, strict=True)
        }
        env |= {s: sp.Float(float(v)) for s, v in zip(c.parameter_symbols, p, strict=True)}
        blocks, rates = self.program()
        assignments = [a for block in blocks for a in block]
        g = np.empty((len(rates), len(self.independent)))
        for j in range(len(self.independent)):
            values = dict(env)
            values |= {w: sp.Integer(int(i == j)) for i, w in enumerate(self.independent)}
            for target, expr in assignments:
                values[target] = sp.sympify(expr.xreplace(values)).evalf()
            g[:, j] = [float(sp.sympify(r.xreplace(values)).evalf()) for r in rates]
        return g


def chain_of(source: Train | Constraints, independent: Sequence[str] | None = None) -> Chain | None:
    """The chain of ``source`` for the independent velocities ``independent`` (names such
    as ``"phi1_dot"``; default: the lead's rates chosen by
    :func:`~mecatrail.analysis.independent.default_independent`), or ``None`` where the
    recursive form does not apply: an independent velocity of a trailer, a row that holds
    more than the body and the one in front, or a block that does not determine its
    unknowns."""
    constraints = source if isinstance(source, Constraints) else derived(source)
    if independent is None:
        from mecatrail.analysis.independent import default_independent

        independent = default_independent(constraints)
    return _chain(constraints, tuple(independent))


@lru_cache(maxsize=64)
def _chain(constraints: Constraints, independent: tuple[str, ...]) -> Chain | None:
    train = constraints.train
    lead = train.bodies[0]
    lead_rates = {n + DOT for n in (*lead.position, lead.heading, *(w.name for w in lead.wheels))}
    if not set(independent) <= lead_rates:
        return None
    u = tuple(symbol(n) for n in independent)
    twists = [twist_symbols(train, k) for k in range(len(train.bodies))]
    # the rates of the headings in the twists: psi_dot = Omega_0, alpha_k_dot = Omega_k -
    # Omega_{k-1}; the lead keeps psi_dot itself (it may be an independent velocity)
    in_twists: dict[sp.Symbol, sp.Expr] = {}
    for k in range(1, len(train.bodies)):
        front = rate(lead.heading) if k == 1 else twists[k - 1][2]
        in_twists[rate(train.own_angle(k))] = twists[k][2] - front
    links = []
    for k, body in enumerate(train.bodies):
        rows = [row for row in constraints.rows if row.body == k]
        exprs = [sp.expand(row.expr.xreplace(in_twists)) for row in rows]
        labels = [row.label for row in rows]
        wheels = tuple(rate(w.name) for w in body.wheels)
        omega = twists[k][2]
        quasi = constraints.quasi[2 * k : 2 * k + 2]
        if k == 0:
            heading = rate(body.heading)
            exprs = [e.xreplace({heading: omega}) for e in exprs]
            positions = tuple(rate(n) for n in body.position)
            own = (heading, *positions, *wheels)
            if set(independent) & {str(p) for p in positions}:
                frame = [sp.expand(e.xreplace({heading: omega})) for e in constraints.frame[:2]]
                exprs += frame
                labels += ["frame relation (eq. 2)"] * 2
                rest = tuple(w for w in own if w not in u)
            else:
                rest = tuple(w for w in (heading, *wheels) if w not in u)
            exprs.append(omega - heading)
            labels.append("Omega = heading rate")
            unknown = (*quasi, omega, *(w for w in rest if w != heading))
            variables = (*unknown, *((heading,) if heading in rest else ()))
            known = u
        else:
            unknown = (*quasi, omega, *wheels)
            variables = unknown
            front = twists[k - 1] if k > 1 else (*constraints.quasi[:2], rate(lead.heading))
            known = tuple(front)
        allowed = set(variables) | set(known) | _own_coordinates(constraints, k)
        allowed |= set(constraints.parameter_symbols)
        if k == 1:
            allowed.add(rate(lead.heading))
        if any(not e.free_symbols <= allowed for e in exprs):
            return None
        link = _solve_block(k, exprs, labels, variables, known, unknown)
        if link is None:
            return None
        if k == 1:  # the lead's heading rate is its Omega
            link = Link(1, twists[0], link.unknown, link.matrix, link.rows)
        links.append(link)
    return Chain(constraints, u, tuple(links))


def _own_coordinates(constraints: Constraints, k: int) -> set[sp.Symbol]:
    """The coordinates body ``k``'s block may depend on: the lead's own for the lead (its
    heading, in the frame relations), the hitch angle for a trailer."""
    train = constraints.train
    if k == 0:
        body = train.bodies[0]
        return {symbol(n) for n in (*body.position, body.heading)}
    return {symbol(train.own_angle(k))}


def _solve_block(
    k: int,
    exprs: list[sp.Expr],
    labels: list[str],
    variables: tuple[sp.Symbol, ...],
    known: tuple[sp.Symbol, ...],
    unknown: tuple[sp.Symbol, ...],
) -> Link | None:
    """Solve the rows ``exprs`` (linear in ``variables`` and ``known``) for ``variables``;
    the link keeps the ``unknown`` among them. ``None`` if the rows do not determine them
    or their redundant rows are not satisfied."""
    a = sp.Matrix([[e.coeff(v) for v in variables] for e in exprs])
    b = sp.Matrix([[e.coeff(w) for w in known] for e in exprs])
    rest = sp.Matrix(exprs) - a * sp.Matrix(variables) - b * sp.Matrix(known)
    if any(sp.expand(e) != 0 for e in rest):
        return None  # not linear and homogeneous in the velocities
    points = [_point(a, b, seed) for seed in range(_CHECKS)]
    keep = _independent_rows(a, points[0])
    if len(keep) != len(variables):
        return None
    x = solve_linear(a.extract(keep, list(range(a.cols))), -b.extract(keep, list(range(b.cols))))
    if x is None:
        return None
    for point in points:
        residual = (a * x + b).xreplace(point).evalf()
        scale = max(1.0, *(abs(float(v)) for v in b.xreplace(point).evalf()))
        if any(abs(float(v)) > 1e-9 * scale for v in residual):
            return None
    index = [variables.index(v) for v in unknown]
    return Link(k, known, unknown, x.extract(index, list(range(x.cols))), tuple(labels))


def _point(a: sp.Matrix, b: sp.Matrix, seed: int) -> dict[sp.Symbol, sp.Float]:
    """Random values of every symbol of ``a`` and ``b`` (a generic point)."""
    rng = random.Random(1009 + seed)
    symbols = sorted(a.free_symbols | b.free_symbols, key=str)
    return {s: sp.Float(rng.uniform(0.3, 1.3)) for s in symbols}


def _independent_rows(a: sp.Matrix, point: dict[sp.Symbol, sp.Float]) -> list[int]:
    """A maximal set of rows of ``a`` independent at ``point``, greedily front to back."""
    values = np.array(a.xreplace(point).evalf(), dtype=float)
    keep: list[int] = []
    rank = 0
    for i in range(values.shape[0]):
        trial = values[[*keep, i], :]
        s = np.linalg.svd(trial, compute_uv=False)
        new_rank = int(np.sum(s > _RANK_TOL * max(1.0, float(s[0]))))
        if new_rank > rank:
            keep.append(i)
            rank = new_rank
    return keep
