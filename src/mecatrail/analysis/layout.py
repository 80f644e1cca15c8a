"""Wheel layouts whose constraints lose rank at every configuration.

A body's wheel rows (paper eqs. 9 and 15) are linear in its planar velocity
:math:`(V_\\xi, V_\\eta, \\Omega)`; where their rank is below ``min(3, rows)`` the wheel
rates cannot determine the body's motion (four Mecanum wheels of one hand, omni wheels all
parallel or all radial, two conventional wheels at one point).
"""

from __future__ import annotations

from dataclasses import dataclass

from mecatrail.analysis.independent import wheel_rank
from mecatrail.constraints.derive import derived
from mecatrail.model.geometry import Train


@dataclass(frozen=True)
class LayoutIssue:
    """A body whose wheel constraints lose rank at every configuration.

    Attributes
    ----------
    body
        The body's name.
    rank
        Rank of its wheels' rows with respect to its planar velocity
        :math:`(V_\\xi, V_\\eta, \\Omega)`.
    expected
        The rank a generic layout with as many rows has, ``min(3, rows)``.
    message
        What it means, in words.
    """

    body: str
    rank: int
    expected: int
    message: str


def layout_issues(train: Train) -> tuple[LayoutIssue, ...]:
    """Bodies whose wheels' constraint rows lose rank at every configuration.

    For each body the rows of its wheels (paper eqs. 9 and 15) are linear in its planar
    velocity :math:`(V_\\xi, V_\\eta, \\Omega)` and its wheel rates. If their rank in the
    planar velocity is below ``min(3, rows)`` -- all Mecanum rollers parallel, omni wheels all
    facing one way, roller angle 0 in a pattern that needs it -- the wheel rates no longer
    determine the body's motion, whatever the configuration. Evaluated at the train's
    parameter values; the rank is the generic one of :mod:`.rank`.
    """
    constraints = derived(train)
    issues = []
    for k, body in enumerate(train.bodies):
        rank, rows = wheel_rank(constraints, k)
        expected = min(3, rows)
        if rank < expected:
            issues.append(
                LayoutIssue(
                    body.name,
                    rank,
                    expected,
                    f"body {body.name}: the constraints of its {len(body.wheels)} wheels have "
                    f"rank {rank} in its velocity (V_xi, V_eta, Omega), not {expected}, at "
                    "every configuration: the wheel rates do not determine its motion "
                    "(rollers parallel, or omni wheels all facing one way?)",
                )
            )
    return tuple(issues)
