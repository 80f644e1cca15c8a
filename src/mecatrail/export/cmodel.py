r"""What the C code of a train is generated from: the one derivation every verb uses.

* Each body's wheel rows :math:`a_i\cdot\nu + c_i\,\dot\varphi_i = 0` (eqs. 9, 15), as
  :func:`~mecatrail.analysis.body.body_rows` reads them off the derived constraints: the
  coefficients of ``mt.wheel_rates``, ``mt.twist`` and the odometry.
* :math:`\dot q = G(q)\,u` for the scenario's independent velocities, as ``simulate``
  integrates it (:func:`~mecatrail.analysis.kinematics.solve`).
* The hitch closure (eq. 23), each trailer's position from the other coordinates
  (:attr:`~mecatrail.constraints.derive.Constraints.hitched_positions`).
* For the odometry of trailers without logged hitch angles, :math:`G` with the lead body's
  velocities as inputs (:func:`~mecatrail.estimation.trailers.lead_inputs`, the choice
  ``mecatrail odometry`` makes), restricted to the hitch angles and the coordinates their
  rows depend on: the only part of the Runge-Kutta step whose result is kept; sines and
  cosines of sums expanded (the same values to rounding, fewer calls per stage).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from mecatrail.analysis.body import body_rows
from mecatrail.analysis.kinematics import Kinematics, solve
from mecatrail.constraints.derive import derived
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.scenario import Scenario


@dataclass(frozen=True, eq=False)
class CBody:
    """One body's wheel rows as the C code uses them.

    Attributes
    ----------
    name
        The body's name.
    wheels
        Indices in ``q`` of the body's wheel angles, in the body's order.
    labels
        One label per row.
    A, c
        Row coefficients of :math:`(V_\\xi, V_\\eta, \\Omega)` and of the row's wheel rate,
        expressions in the parameters (``c`` is 0 for a no-lateral-slip row).
    wheel_of_row
        Index into ``wheels`` of each row's wheel.
    position, angle
        Indices in ``q`` of the body's position and of its own angle (the lead heading, or
        the hitch angle in front of the trailer).
    """

    name: str
    wheels: tuple[int, ...]
    labels: tuple[str, ...]
    A: tuple[tuple[sp.Expr, sp.Expr, sp.Expr], ...]
    c: tuple[sp.Expr, ...]
    wheel_of_row: tuple[int, ...]
    position: tuple[int, int]
    angle: int

    @property
    def rolling(self) -> tuple[int, ...]:
        """The rows with a wheel rate (rolling along the roller axis)."""
        return tuple(j for j, c in enumerate(self.c) if c != 0)

    @property
    def lateral(self) -> tuple[int, ...]:
        """The no-lateral-slip rows (no wheel rate): conditions on the twist."""
        return tuple(j for j, c in enumerate(self.c) if c == 0)


@dataclass(frozen=True, eq=False)
class CModel:
    """A train's derived model, as the C code is printed from it.

    Attributes
    ----------
    name
        The train's name.
    parameters
        ``(symbol, value, unit)`` of every parameter, in the train's order.
    coordinates
        The coordinates, in the order of ``mecatrail simulate``'s columns.
    units
        The unit of each coordinate (``m`` or ``rad``).
    inputs
        The independent velocities of ``simulate`` (``u`` of ``NAME_qdot``).
    G
        ``q_dot = G(q) u`` for :attr:`inputs`.
    bodies
        Each body's wheel rows, the lead body first.
    hitches
        Indices in ``q`` of the hitch angles, front to back.
    closure
        ``(index in q, expression)`` of each trailer position (eq. 23).
    odometry_inputs
        The lead body's velocities the odometry integrates the hitch angles with; empty
        where the lead body does not determine them (:attr:`lead_error` says why).
    odometry_state
        Indices in ``q`` of the coordinates the Runge-Kutta step integrates.
    odometry_G
        The rows of ``G`` of those coordinates, for :attr:`odometry_inputs`.
    lead_error
        Why the lead body does not determine the trailers' motion, else ``""``.
    """

    name: str
    parameters: tuple[tuple[sp.Symbol, float, str], ...]
    coordinates: tuple[sp.Symbol, ...]
    units: tuple[str, ...]
    inputs: tuple[sp.Symbol, ...]
    G: sp.Matrix
    bodies: tuple[CBody, ...]
    hitches: tuple[int, ...]
    closure: tuple[tuple[int, sp.Expr], ...]
    odometry_inputs: tuple[sp.Symbol, ...]
    odometry_state: tuple[int, ...]
    odometry_G: tuple[tuple[sp.Expr, ...], ...]
    lead_error: str

    @property
    def lead(self) -> CBody:
        """The lead body's rows."""
        return self.bodies[0]


def c_model(scenario: Scenario) -> CModel:
    """The :class:`CModel` of a scenario's train (its independent velocities as
    ``simulate`` chooses them)."""
    from mecatrail.estimation.trailers import lead_inputs

    train = scenario.train
    constraints = derived(train)
    q = constraints.coordinates
    index = {str(s): k for k, s in enumerate(q)}
    kinematics = solve(scenario)
    bodies = []
    for k, body in enumerate(train.bodies):
        rows = body_rows(train, k)
        bodies.append(
            CBody(
                name=body.name,
                wheels=tuple(index[w] for w in rows.wheels),
                labels=rows.labels,
                A=tuple(tuple(rows.A[i, j] for j in range(3)) for i in range(rows.A.rows)),
                c=tuple(sp.sympify(c) for c in rows.c),
                wheel_of_row=rows.wheel_of_row,
                position=(index[body.position[0]], index[body.position[1]]),
                angle=index[train.own_angle(k)],
            )
        )
    hitches = tuple(index[h.angle] for h in train.hitches)
    odometry: Kinematics | None = None
    lead_error = ""
    if hitches:
        try:
            odometry = lead_inputs(train, scenario.independent)
        except MecatrailError as exc:
            lead_error = str(exc)
    state, rates = _odometry_rows(odometry, hitches)
    units = tuple(
        "m" if any(str(s) in b.position for b in train.bodies) else "rad" for s in q
    )
    return CModel(
        name=train.name,
        parameters=tuple((symbol(p.name), float(p.value), p.unit) for p in train.parameters),
        coordinates=q,
        units=units,
        inputs=kinematics.independent,
        G=kinematics.G,
        bodies=tuple(bodies),
        hitches=hitches,
        closure=tuple((index[str(s)], e) for s, e in constraints.hitched_positions.items()),
        odometry_inputs=() if odometry is None else odometry.independent,
        odometry_state=state,
        odometry_G=rates,
        lead_error=lead_error,
    )


def _odometry_rows(
    kinematics: Kinematics | None, hitches: tuple[int, ...]
) -> tuple[tuple[int, ...], tuple[tuple[sp.Expr, ...], ...]]:
    """The hitch angles and every coordinate their rows of ``G`` depend on (closed under
    that dependence), and those rows of ``G``."""
    if kinematics is None:
        return (), ()
    q = kinematics.coordinates
    G = kinematics.G
    chosen = set(hitches)
    while True:
        grown = set(chosen)
        for i in chosen:
            used = set().union(*(sp.sympify(G[i, j]).free_symbols for j in range(G.cols)))
            grown |= {q.index(s) for s in used if s in q}
        if grown == chosen:
            break
        chosen = grown
    state = tuple(sorted(chosen))
    rates = tuple(tuple(_expand(G[i, j]) for j in range(G.cols)) for i in state)
    return state, rates


def _expand(entry: sp.Expr) -> sp.Expr:
    """``entry`` with sines and cosines of sums expanded (``cos(delta - alpha)`` as
    ``cos(delta) cos(alpha) + sin(delta) sin(alpha)``) where that does not double its size:
    the parameters' sines are computed once per step and the state's once per stage."""
    expanded = sp.expand_trig(entry)
    return expanded if sp.count_ops(expanded) <= 2 * sp.count_ops(entry) else entry


def input_kind(name: sp.Symbol, model: CModel) -> tuple[str, int]:
    """What an odometry input is: ``("wheel", k)`` (the lead's ``k``-th wheel rate),
    ``("heading", 0)``, ``("x", 0)`` or ``("y", 0)`` (the lead's world velocity)."""
    base = str(name)[: -len(DOT)]
    lead = model.lead
    coordinates = [str(s) for s in model.coordinates]
    k = coordinates.index(base)
    if k in lead.wheels:
        return "wheel", lead.wheels.index(k)
    if k == lead.angle:
        return "heading", 0
    if k == lead.position[0]:
        return "x", 0
    if k == lead.position[1]:
        return "y", 0
    raise MecatrailError(  # lead_inputs gives only the lead body's velocities
        f"C export: odometry input {name} is no velocity of the lead body", field="independent"
    )
