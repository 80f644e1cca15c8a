"""Constraints of a train, derived from its geometry by applying each law of :mod:`laws`.

For every body ``b`` with heading :math:`\\theta_b` the derivation introduces the body-frame
velocity :math:`(V_{\\xi b}, V_{\\eta b})` of its reference point as quasi-velocities, and
its angular velocity :math:`\\Omega_b = \\dot\\theta_b` (the lead heading's rate plus the rates
of the hitch angles in front of it, eq. 24). Then

* each Mecanum or omni wheel gives one row of eq. (9), each conventional wheel two (eq. 15);
* each hitch gives the time derivative of its closure (eq. 23), in the trailer's frame;
* each body gives the frame relations (eq. 2) between its world rates and quasi-velocities.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import sympy as sp

from mecatrail.constraints import laws
from mecatrail.core.symbols import rate, symbol
from mecatrail.core.trig import pythagorean
from mecatrail.model.geometry import Train, WheelKind
from mecatrail.model.source import Source, as_train


@dataclass(frozen=True)
class Row:
    """One velocity constraint ``expr = 0``, linear in quasi-velocities and rates.

    Attributes
    ----------
    label
        Which wheel or hitch it comes from and which law, for reports.
    expr
        The residual.
    body
        Index of the body it belongs to (a hitch row belongs to the trailer behind it).
    kind
        ``"wheel"`` or ``"hitch"``.
    part
        The name of the wheel (its angle, ``"phi1"``) or hitch (its angle, ``"alpha"``).
    """

    label: str
    expr: sp.Expr
    body: int = 0
    kind: str = "wheel"
    part: str = ""


#: Coefficients up to this many operations are simplified; longer ones (the Pfaffian rows of
#: a third trailer, whose heading is a sum of four angles) are left expanded, exact: their
#: simplification took tens of seconds and serves only the printed form.
SIMPLIFY_OPS = 40


def _tidy(coefficient: sp.Expr) -> sp.Expr:
    """``simplify`` for short coefficients (see :data:`SIMPLIFY_OPS`), the expanded
    coefficient otherwise."""
    if coefficient == 0 or sp.count_ops(coefficient) > SIMPLIFY_OPS:
        return coefficient
    return sp.simplify(coefficient)


def _simplified_coefficient(coefficient: sp.Expr) -> sp.Expr:
    """``trigsimp(factor_terms(simplify(coefficient)))``, memoized up to the names of its
    symbols: the hitch rows of a train share coefficients (``-b_S3 - b_T3*cos(alpha3)`` in
    six rows of three trailers), and every cart of a chain has its front cart's coefficients
    with its own names (``-b_S4 - b_T4*cos(alpha4)``), so each kind of coefficient is
    simplified once, in placeholder symbols, and renamed back."""
    names = sorted(coefficient.free_symbols, key=str)
    placeholders = tuple(sp.Symbol(f"_c{k}", **s.assumptions0) for k, s in enumerate(names))
    canonical = coefficient.xreplace(dict(zip(names, placeholders, strict=True)))
    simple = _simplified_canonical(canonical)
    return simple.xreplace(dict(zip(placeholders, names, strict=True)))


@lru_cache(maxsize=1024)
def _simplified_canonical(coefficient: sp.Expr) -> sp.Expr:
    return sp.trigsimp(sp.factor_terms(sp.simplify(coefficient)))


def simplify_linear(expr: sp.Expr, variables: tuple[sp.Symbol, ...]) -> sp.Expr:
    """Simplify ``expr``, linear in ``variables``, coefficient by coefficient (the terms
    free of ``variables`` simplified together)."""
    expanded = sp.expand(expr)
    result = sp.Integer(0)
    for variable in variables:
        coefficient = expanded.coeff(variable)
        if coefficient != 0:
            result += _simplified_coefficient(coefficient) * variable
    rest = expanded - sum((expanded.coeff(v) * v for v in variables), sp.Integer(0))
    if sp.expand(rest) == 0:
        # the usual case (a hitch row is homogeneous in the velocities): the rest is 0 as
        # a polynomial in its symbols and functions, so it is 0 (simplify, at a cost,
        # returns 0 for it on every example train; tests/test_cold_derivation.py)
        return result
    return result + sp.simplify(rest)


@dataclass(frozen=True, eq=False)
class Constraints:
    """The derived constraint system of a train.

    Attributes
    ----------
    train
        The geometry it was derived from.
    coordinates, rates
        Generalized coordinates ``q`` and velocities ``q_dot``, as symbols.
    quasi
        Body-frame velocities ``V_xi_<body>, V_eta_<body>`` of each body.
    headings
        Each body's heading as an expression in the coordinates.
    frame
        Frame relations (eq. 2), ``x_dot - (V_xi cos - V_eta sin) = 0`` and so on.
    rows
        Wheel and hitch velocity constraints, in quasi-velocities and rates.
    closures
        Position-level hitch closures (eq. 23), each component ``= 0``.
    """

    train: Train
    coordinates: tuple[sp.Symbol, ...]
    rates: tuple[sp.Symbol, ...]
    quasi: tuple[sp.Symbol, ...]
    headings: tuple[sp.Expr, ...]
    frame: tuple[sp.Expr, ...]
    rows: tuple[Row, ...]
    closures: tuple[sp.Expr, ...]

    @cached_property
    def pfaffian(self) -> sp.Matrix:
        r"""The constraints in generalized velocities only, :math:`A(q)\,\dot q = 0`.

        The quasi-velocities are replaced by eq. (1); one row per entry of :attr:`rows`.
        Each entry is :attr:`expanded_pfaffian`'s, simplified where short.
        """
        return self.expanded_pfaffian.applyfunc(_tidy)

    @cached_property
    def expanded_pfaffian(self) -> sp.Matrix:
        """:attr:`pfaffian` with its entries expanded, not simplified: the same matrix, for
        numbers (ranks, residuals), where simplification only costs time."""
        substitution = self.quasi_in_rates
        matrix = []
        for row in self.rows:
            expr = sp.expand(row.expr.xreplace(substitution))
            matrix.append([expr.coeff(r) for r in self.rates])
        return sp.Matrix(matrix)

    @cached_property
    def quasi_in_rates(self) -> dict[sp.Symbol, sp.Expr]:
        """Eq. (1): each quasi-velocity in terms of the world rates of its body."""
        result: dict[sp.Symbol, sp.Expr] = {}
        for k, body in enumerate(self.train.bodies):
            xdot, ydot = (rate(name) for name in body.position)
            v = laws.body_velocity(sp.Matrix([xdot, ydot]), self.headings[k])
            result[self.quasi[2 * k]] = v[0]
            result[self.quasi[2 * k + 1]] = v[1]
        return result

    @cached_property
    def hitched_positions(self) -> dict[sp.Symbol, sp.Expr]:
        """Each trailer's position from its hitch closure (eq. 23), in the other coordinates:
        ``x_S = x_C - b_C cos(psi) - b_S cos(psi + alpha)`` and so on, front to back."""
        result: dict[sp.Symbol, sp.Expr] = {}
        for k, body in enumerate(self.train.bodies[1:]):
            for axis, name in enumerate(body.position):
                target = symbol(name)
                closure = self.closures[2 * k + axis]
                # the closure is linear in the trailer's position with coefficient -1
                result[target] = sp.expand(closure + target).subs(result)
        return result

    @property
    def parameter_symbols(self) -> tuple[sp.Symbol, ...]:
        """The train's parameters, as symbols, in the train's order."""
        return tuple(symbol(p.name) for p in self.train.parameters)


#: A hitch's closure, angle, the headings and quasi-velocities so far, and the body index.
_HitchArgs = tuple[sp.Matrix, str, tuple[sp.Expr, ...], tuple[sp.Symbol, ...], int]


def derive(source: Source) -> Constraints:
    """Derive the constraints of ``source`` from its geometry: each wheel's rolling law
    (eq. 9; eq. 15 for a conventional wheel), the frame relations (eqs. 1-2) and each
    hitch's closure (eq. 23), as rows linear in the rates.

    Parameters
    ----------
    source
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.

    Returns
    -------
    Constraints
        The rows, the coordinates and the train.

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> c = derive(preset("four-mecanum").train)
    >>> len(c.rows), len(c.coordinates)
    (4, 7)
    """
    train = as_train(source, "derive")
    coordinates = tuple(symbol(name) for name in train.coordinates)
    rates = tuple(rate(name) for name in train.coordinates)
    quasi: list[sp.Symbol] = []
    headings: list[sp.Expr] = []
    omegas: list[sp.Expr] = []
    frame: list[sp.Expr] = []
    rows: list[Row] = []
    closures: list[sp.Expr] = []
    hitch_rows: list[tuple[int, _HitchArgs]] = []  # where each hitch's rows go, and what

    for k, body in enumerate(train.bodies):
        if k == 0:
            heading: sp.Expr = symbol(body.heading)
            omega: sp.Expr = rate(body.heading)
        else:
            angle = train.own_angle(k)
            heading = headings[k - 1] + symbol(angle)
            omega = omegas[k - 1] + rate(angle)
        headings.append(heading)
        omegas.append(omega)
        v = sp.Matrix([symbol(f"V_xi_{body.name}"), symbol(f"V_eta_{body.name}")])
        quasi += [v[0], v[1]]
        world = laws.world_velocity(v, heading)
        for axis, name in enumerate(body.position):
            frame.append(rate(name) - world[axis])

        for wheel in body.wheels:
            wheel_v = laws.point_velocity(v, omega, sp.Matrix(wheel.position))
            wheel_rate = rate(wheel.name)
            if wheel.kind is WheelKind.CONVENTIONAL:
                laws_applied = [("rolling", sp.Integer(0)), ("no lateral slip", sp.pi / 2)]
            else:
                laws_applied = [("rolling along the roller axis", wheel.roller_angle)]
            for label, angle_of_roller in laws_applied:
                residual = laws.roller_constraint(
                    wheel_v, wheel.heading, angle_of_roller, wheel.radius, wheel_rate
                )
                rows.append(
                    Row(f"wheel {wheel.name}: {label}", sp.expand(residual), k, "wheel", wheel.name)
                )

        if k > 0:
            hitch = train.hitches[k - 1]
            front = train.bodies[k - 1]
            closure = laws.hitch_closure(
                sp.Matrix([symbol(n) for n in front.position]),
                headings[k - 1],
                hitch.b_front,
                sp.Matrix([symbol(n) for n in body.position]),
                heading,
                hitch.b_rear,
            )
            closures += list(closure)
            hitch_rows.append((len(rows), (closure, hitch.angle, tuple(headings), tuple(quasi), k)))

    # each hitch's rows are simplified on their own, once the frame rows are all known
    solved = [
        _hitch_rows(a[0], a[1], rates, list(a[2]), list(a[3]), train, a[4], omegas)
        for _, a in hitch_rows
    ]
    for (at, _), found in reversed(list(zip(hitch_rows, solved, strict=True))):
        rows[at:at] = found

    return Constraints(
        train=train,
        coordinates=coordinates,
        rates=rates,
        quasi=tuple(quasi),
        headings=tuple(headings),
        frame=tuple(frame),
        rows=tuple(rows),
        closures=tuple(closures),
    )


@lru_cache(maxsize=64)
def derived(train: Train) -> Constraints:
    """:func:`derive`, memoized per train: body maps and odometry ask for it often."""
    return derive(train)


def _hitch_rows(
    closure: sp.Matrix,
    angle: str,
    rates: tuple[sp.Symbol, ...],
    headings: list[sp.Expr],
    quasi: list[sp.Symbol],
    train: Train,
    k: int,
    omegas: list[sp.Expr],
) -> list[Row]:
    """Time derivative of a hitch closure, world rates replaced by eq. (2), in the trailer's
    frame (rotated by :math:`R(\\theta_k)^T`), so its coefficients depend on the hitch angle
    only.

    The closure depends on the two bodies' positions and on their headings
    :math:`\\theta_{k-1}, \\theta_k` only, so by the chain rule its derivative is taken in
    those, with :math:`\\dot\\theta_j = \\Omega_j` (the sums of rates of eq. 24) put in
    at the end: the work per hitch does not grow with the number of angles in front.
    """
    front_h, rear_h = sp.Dummy("front"), sp.Dummy("rear")
    omega_front, omega_rear = sp.Dummy("omega_front"), sp.Dummy("omega_rear")
    local = closure.xreplace({headings[k]: rear_h, headings[k - 1]: front_h})
    derivative = local.diff(front_h) * omega_front + local.diff(rear_h) * omega_rear
    for j, h in ((k - 1, front_h), (k, rear_h)):
        body = train.bodies[j]
        v = sp.Matrix(quasi[2 * j : 2 * j + 2])
        world = laws.world_velocity(v, h)
        for axis, name in enumerate(body.position):
            derivative += local.diff(symbol(name)) * world[axis]
    in_trailer = laws.rotation(rear_h).T * derivative
    alpha = symbol(angle)
    variables = tuple(quasi) + rates
    axes = ("xi", "eta")
    result = []
    for i in range(2):
        # theta_k = theta_{k-1} + alpha_k: the front heading cancels (see
        # _without_front_heading), then the heading rates are put in
        reduced = _without_front_heading(
            in_trailer[i].xreplace({rear_h: front_h + alpha}), [front_h, front_h + alpha], 1, angle
        )
        row = reduced.xreplace(
            {front_h: headings[k - 1], omega_front: omegas[k - 1], omega_rear: omegas[k]}
        )
        result.append(
            Row(
                f"hitch {angle}: closure along {axes[i]} (eq. 23)",
                simplify_linear(row, variables),
                k,
                "hitch",
                angle,
            )
        )
    return result


def _without_front_heading(expr: sp.Expr, headings: list[sp.Expr], k: int, angle: str) -> sp.Expr:
    r"""``expr`` with the heading :math:`\theta_{k-1}` of the body in front eliminated.

    A hitch row in the trailer's frame depends on the headings only through
    :math:`\theta_k - \theta_{k-1} = \alpha_k`. With :math:`h = \theta_{k-1}` and
    :math:`\theta_k = h + \alpha_k`, the angle sums expanded and every :math:`\cos^2 h`
    written as :math:`1 - \sin^2 h` (:func:`~mecatrail.core.trig.pythagorean`), ``h``
    cancels exactly; ``simplify`` on the unreduced row took minutes for three trailers.
    Returns ``expr`` unchanged if ``h`` does not cancel (then ``simplify`` does the work).
    """
    h = sp.Dummy("h")
    alpha = symbol(angle)
    replaced = expr.xreplace({headings[k]: h + alpha, headings[k - 1]: h})
    reduced = pythagorean(sp.expand_trig(replaced))
    return expr if reduced.has(h) else reduced
