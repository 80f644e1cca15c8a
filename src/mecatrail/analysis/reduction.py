r"""Which coordinates need an ODE solver: the integration reduced by the holonomic integrals.

From the integrals of :func:`~mecatrail.analysis.integrals.find_integrals` (never per train)
the coordinates split into four classes:

* **recovered** -- each integral :math:`E(q) = \text{const}` is linear with a constant
  coefficient in some coordinate :math:`r` (a trailer position from the hitch closure, a
  heading or a wheel angle from the wheel relations), so

  .. math::

      r = \underbrace{r - E(q)/\partial_r E}_{\text{recovery } \rho_r(q)} + k_r, \qquad
      k_r = r(0) - \rho_r(q(0)),

  with the constant :math:`k_r` fixed by the initial state;
* **linear** (constant inputs only) -- a rate :math:`\dot q_i = c_i(p, u)` that is constant:
  :math:`q_i(t) = q_i(0) + c_i t`;
* **pose** (constant inputs only) -- a body whose body-frame twist
  :math:`(V_\xi, V_\eta, \omega)` does not depend on the configuration (the lead robot driven
  by constant wheel rates) has the closed-form pose
  :math:`g(t) = g(0)\exp(t\,\hat\xi)` in SE(2) (:mod:`mecatrail.simulation.compiled.twist`);
* **integrated** -- the rest. With constant inputs their rates must depend on integrated
  coordinates only (an autonomous ODE of the compiled kernel); a coordinate they depend on
  is moved to this class until that holds. With inputs that vary in time the right-hand
  side recovers the full state from the integrated one and evaluates :math:`G(q)\,u(t)`.

For the Figs. 8-10 problem (four-mecanum-trailer, constant wheel rates) this leaves the
hitch angle ``alpha`` and one trailer wheel angle ``theta1`` in the ODE; with inputs that
vary in time the wheel angles and the lead's position are integrated and the rest is still
recovered.
"""

from __future__ import annotations

import cmath
import random
from dataclasses import dataclass

import sympy as sp

from mecatrail.analysis.integrals import find_integrals
from mecatrail.analysis.kinematics import Kinematics
from mecatrail.core.symbols import symbol

#: Relative tolerance of the numeric test that a body's twist does not depend on ``q``.
_TWIST_TOL = 1e-11


@dataclass(frozen=True)
class Recovery:
    """A coordinate given by an integral: ``coordinate = expr(q) + k`` (``expr`` is free of it).

    Attributes
    ----------
    coordinate
        The recovered coordinate.
    expr
        :math:`\\rho_r(q)`, in the coordinates of the other classes and of recoveries
        listed before it.
    origin
        ``"hitch"`` or ``"wheels"``, as the integral's.
    """

    coordinate: sp.Symbol
    expr: sp.Expr
    origin: str


@dataclass(frozen=True)
class Pose:
    """A body whose position follows in closed form from a constant body-frame twist.

    Attributes
    ----------
    x, y
        The position coordinates of the body's reference point.
    heading
        The body's heading as an expression in the coordinates.
    v_xi, v_eta, omega
        The twist in the parameters and inputs: :math:`V = R(-h)\\,(\\dot x, \\dot y)`,
        :math:`\\omega = \\dot h`.
    """

    x: sp.Symbol
    y: sp.Symbol
    heading: sp.Expr
    v_xi: sp.Expr
    v_eta: sp.Expr
    omega: sp.Expr


@dataclass(frozen=True)
class Reduction:
    """The classes of the coordinates (see the module docstring), in coordinate order except
    ``recovered``, which is in evaluation order."""

    integrated: tuple[sp.Symbol, ...]
    linear: tuple[sp.Symbol, ...]
    poses: tuple[Pose, ...]
    recovered: tuple[Recovery, ...]


def reduce_kinematics(kin: Kinematics, *, constant_inputs: bool = True) -> Reduction:
    """Split the coordinates of ``kin`` into integrated, linear, pose and recovered ones.

    Parameters
    ----------
    kin
        The solved kinematics.
    constant_inputs
        Whether the independent velocities are constant along a trajectory (then constant
        rates are advanced exactly and constant twists in closed form); otherwise only the
        recovery by the integrals applies.
    """
    q = kin.coordinates
    G = kin.G
    state = set().union(*(G[i, j].free_symbols for i in range(G.rows) for j in range(G.cols)))
    state &= set(q)
    rows = {s: list(G[i, :]) for i, s in enumerate(q)}
    inputs = set(kin.independent)
    input_coordinates = {s for s, r in zip(q, kin.rates, strict=True) if r in inputs}
    recovered = _recoveries(kin, state, input_coordinates)
    targets = {r.coordinate for r in recovered}
    linear: list[sp.Symbol] = []
    poses: list[Pose] = []
    if constant_inputs:
        linear = [s for s in q if s not in targets and not (_free(rows[s]) & set(q))]
        for pose in _poses(kin, rows):
            if not ({pose.x, pose.y} & (targets | set(linear))):
                poses.append(pose)
    while True:
        fixed = targets | set(linear) | {c for p in poses for c in (p.x, p.y)}
        integrated = [s for s in q if s not in fixed]
        if not constant_inputs:  # the right-hand side recovers the full state from y
            break
        needed = _free([g for s in integrated for g in rows[s]]) & set(q)
        needed -= set(integrated)
        if not needed:
            break
        linear = [s for s in linear if s not in needed]
        poses = [p for p in poses if not ({p.x, p.y} & needed)]
        recovered = [r for r in recovered if r.coordinate not in needed]
        recovered = _ordered(recovered)
        targets = {r.coordinate for r in recovered}
    return Reduction(tuple(integrated), tuple(linear), tuple(poses), tuple(recovered))


def _free(exprs: list[sp.Expr]) -> set[sp.Symbol]:
    return set().union(*(sp.sympify(e).free_symbols for e in exprs)) if exprs else set()


def _recoveries(
    kin: Kinematics, state: set[sp.Symbol], input_coordinates: set[sp.Symbol]
) -> list[Recovery]:
    """One recovered coordinate per integral, in evaluation order."""
    q = kin.coordinates
    used: set[sp.Symbol] = set()
    result: list[Recovery] = []
    for integral in find_integrals(kin):
        expr = sp.expand(integral.expr)
        candidates = []
        for s in q:
            if s in used or s not in expr.free_symbols:
                continue
            coefficient = sp.diff(expr, s)
            if coefficient.free_symbols & set(q) or coefficient == 0:
                continue
            candidates.append((s, coefficient))
        if not candidates:
            continue

        solved_for = integral.solved_for
        target, coefficient = max(
            candidates,
            key=lambda item: (
                item[0] == solved_for,
                item[0] not in state,
                item[0] not in input_coordinates,
                q.index(item[0]),
            ),
        )
        used.add(target)
        solution = sp.expand(target - expr / coefficient)
        result.append(Recovery(target, solution, integral.origin))
    return _ordered(result)


def _ordered(recovered: list[Recovery]) -> list[Recovery]:
    """``recovered`` with each recovery after those it uses; recoveries on a cycle dropped."""
    pending = list(recovered)
    done: list[Recovery] = []
    while pending:
        known = {r.coordinate for r in pending}
        ready = [r for r in pending if not (r.expr.free_symbols & (known - {r.coordinate}))]
        if not ready:  # a cycle: integrate those coordinates instead
            break
        done += ready
        pending = [r for r in pending if r not in ready]
    return done


def _poses(kin: Kinematics, rows: dict[sp.Symbol, list[sp.Expr]]) -> list[Pose]:
    """Bodies whose body-frame twist is free of the configuration."""
    q = kin.coordinates
    u = sp.Matrix(kin.independent)
    result = []
    for k, body in enumerate(kin.train.bodies):
        x, y = (symbol(n) for n in body.position)
        if x not in rows or y not in rows:
            continue
        heading = kin.constraints.headings[k]
        slopes = [(s, sp.diff(heading, s)) for s in q]
        # the coordinates the heading does not depend on add nothing: 0 times a finite
        # rate is 0 (G is finite, check_solution), so their rates are not formed
        rate = sum((d * (sp.Matrix([rows[s]]) * u)[0] for s, d in slopes if d != 0), sp.Integer(0))
        vx = (sp.Matrix([rows[x]]) * u)[0]
        vy = (sp.Matrix([rows[y]]) * u)[0]
        v_xi = sp.cos(heading) * vx + sp.sin(heading) * vy
        v_eta = -sp.sin(heading) * vx + sp.cos(heading) * vy
        twist = _constant([v_xi, v_eta, sp.sympify(rate)], q)
        if twist is not None:
            result.append(Pose(x, y, heading, *twist))
    return result


def _constant(exprs: list[sp.Expr], q: tuple[sp.Symbol, ...]) -> list[sp.Expr] | None:
    r"""``exprs`` as expressions free of ``q`` if each is constant in ``q``, else ``None``.

    A cheap numeric filter first: :math:`e(q_1, p, u) = e(q_2, p, u)` at random points, every
    value finite (``not (|a - b| <= tol)`` rejects NaN). Then the decision is symbolic: the
    expanded, trigonometrically simplified expression must be free of ``q`` and finite (no
    ``nan``, ``zoo``, ``oo``); that expression is the constant. A twist that is constant but
    not shown so symbolically is integrated instead (slower, never wrong).
    """
    symbols = sorted(_free(exprs) - set(q), key=str)
    rng = random.Random(14)
    for _ in range(4):
        point = {s: sp.Float(rng.uniform(0.2, 1.3)) for s in symbols}
        first = point | {s: sp.Float(rng.uniform(-3.0, 3.0)) for s in q}
        second = point | {s: sp.Float(rng.uniform(-3.0, 3.0)) for s in q}
        for e in exprs:
            va, vb = complex(e.evalf(subs=first)), complex(e.evalf(subs=second))
            finite = cmath.isfinite(va) and cmath.isfinite(vb)
            if not (finite and abs(va - vb) <= _TWIST_TOL * max(1.0, abs(va))):
                return None
    result = []
    for e in exprs:
        simple = sp.trigsimp(sp.expand(e))
        if simple.free_symbols & set(q) or simple.has(sp.nan, sp.zoo, sp.oo, -sp.oo):
            return None
        result.append(sp.expand(simple))
    return result
