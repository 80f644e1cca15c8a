r"""Which trains are flat, and how each hitch passes the reference forward along the train.

A trailer on a conventional axle through its reference point :math:`S` moves along its
heading: :math:`\dot S \parallel e(\chi)`, so :math:`\chi = \operatorname{atan2}(\dot y_S,
\dot x_S)` (plus :math:`\pi` in reverse). Its hitch joint :math:`Q = S + b_S e(\chi)`
(eq. 23). Going forward along the train, each hitch is one of

``"given"``
    the front body is the lead body and omnidirectional (Mecanum or omni wheels: every twist
    admissible); its heading is the extra flat output (``psi``, or the hitch angle), and its
    centre :math:`C = Q + b_C e(\psi)`.
``"on-axle"``
    the joint sits on the front body's axle (:math:`b_{front} = 0`, or below
    :data:`ON_AXLE` = 1e-9 of the hitch's length :math:`|b_{front}| + |b_{rear}|`, where the
    closure it leaves out is below the plans' 1e-8 m and the ODE below would be too stiff to
    give rates): the front body's reference point *is* :math:`Q`, its heading that of
    :math:`\dot Q` -- algebraic again.
``"off-axle"``
    the joint is :math:`b > 0` behind the axle of a body that cannot move sideways: its
    heading obeys :math:`\dot\theta = -e^\perp(\theta)\cdot\dot Q / b`, an ODE, not an
    algebraic function of the reference: the train is not flat in the last trailer's axle
    centre (Rouchon et al., 1993).

The train is **flat** (the last trailer's axle centre, plus the lead heading when the lead is
omnidirectional, is a flat output) when no hitch is off-axle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mecatrail.analysis.body import body_map
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_train

#: A joint closer to the front axle than this fraction of the hitch length is on the axle.
ON_AXLE = 1e-9


@dataclass(frozen=True)
class Link:
    """Hitch ``index`` (joining bodies ``index`` and ``index + 1``) as the reference sees it.

    Attributes
    ----------
    index
        Index into ``train.hitches``.
    b_front, b_rear
        Joint distances behind the front body and ahead of the rear body [m].
    kind
        ``"given"``, ``"on-axle"`` or ``"off-axle"`` (see the module doc).
    """

    index: int
    b_front: float
    b_rear: float
    kind: str


@dataclass(frozen=True)
class Structure:
    """How a train follows a reference with its last body.

    Attributes
    ----------
    train
        The train.
    omnidirectional
        Whether the lead body admits every twist (no wheel forbids sideways motion).
    links
        One :class:`Link` per hitch, front to back.
    """

    train: Train
    omnidirectional: bool
    links: tuple[Link, ...]

    @property
    def flat(self) -> bool:
        """No hitch is off-axle: the reference gives every state algebraically."""
        return all(link.kind != "off-axle" for link in self.links)

    @property
    def why(self) -> str:
        """Why the train is flat or not, in one sentence."""
        off = [self.train.hitches[k.index].angle for k in self.links if k.kind == "off-axle"]
        if off:
            return (
                f"not flat: hitch {', '.join(off)} is off-axle behind a body that cannot move "
                "sideways, so its heading follows an ODE, not the path's derivatives"
            )
        lead = "an omnidirectional lead (its heading is a second flat output)"
        return "flat: " + (lead if self.omnidirectional else "every hitch on-axle")

    @property
    def followed(self) -> tuple[str, str]:
        """Names of the followed point: the last body's position."""
        return self.train.bodies[-1].position


def _value(expr: object, values: dict[object, float]) -> float:
    return float(np.float64(expr.subs(values)))  # type: ignore[attr-defined]


def structure(source: Source, base: Train | None = None) -> Structure:
    """The :class:`Structure` of ``source`` (a train, a scenario or a preset name);
    ``base``: the same geometry with other parameter values, whose derivation to reuse.

    Raises
    ------
    MecatrailError
        If the train has no trailer, or a trailer's reference point is not on an axle that
        forbids sideways motion (then its heading does not follow from its path).
    """
    train = as_train(source)
    if not train.hitches:
        raise MecatrailError(
            f"train {train.name!r}: has no trailer; follow needs a trailer to follow with",
            field="source",
            value=train.name,
            allowed="a train with at least one trailer",
        )
    given = train.parameter_values
    maps = [body_map(base or train, k, given) for k in range(len(train.bodies))]
    for k, m in enumerate(maps[1:], start=1):
        fixed = m.A[m.c == 0]
        ok = len(fixed) > 0 and np.allclose(fixed[:, [0, 2]], 0.0) and np.all(fixed[:, 1] != 0)
        if not ok:
            body = train.bodies[k]
            raise MecatrailError(
                f"body {body.name}: its reference point is not on an axle of conventional "
                "wheels, so its heading does not follow from its path",
                field=f"bodies[{k}]",
                value=body.name,
                allowed="a trailer on a conventional axle through its reference point",
            )
    omnidirectional = bool(np.all(maps[0].c != 0))
    if not omnidirectional:
        fixed = maps[0].A[maps[0].c == 0]
        if not (np.allclose(fixed[:, [0, 2]], 0.0) and np.all(fixed[:, 1] != 0)):
            raise MecatrailError(
                f"body {train.bodies[0].name}: its reference point is not on its axle; "
                "follow needs an omnidirectional lead or one whose axle passes its centre",
                field="bodies[0]",
                value=train.bodies[0].name,
                allowed="an omnidirectional lead or an axle through the reference point",
            )
    values = {symbol(p.name): p.value for p in train.parameters}
    links = []
    for k, hitch in enumerate(train.hitches):
        front, rear = _value(hitch.b_front, values), _value(hitch.b_rear, values)
        if k == 0 and omnidirectional:
            kind = "given"
        elif abs(front) <= ON_AXLE * (abs(front) + abs(rear)):
            kind = "on-axle"
        else:
            kind = "off-axle"
        links.append(Link(k, front, rear, kind))
    return Structure(train, omnidirectional, tuple(links))
