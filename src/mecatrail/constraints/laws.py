"""The physical laws, each written once. Everything else applies them in loops.

All vectors are planar, as 2x1 SymPy matrices; ``e(theta) = (cos theta, sin theta)``.
"""

from __future__ import annotations

import sympy as sp


def unit(angle: sp.Expr) -> sp.Matrix:
    r"""Unit vector at ``angle``: :math:`e(\theta) = (\cos\theta, \sin\theta)`."""
    return sp.Matrix([sp.cos(angle), sp.sin(angle)])


def rotation(angle: sp.Expr) -> sp.Matrix:
    r"""Rotation by ``angle``: body-frame components to world components.

    .. math:: R(\psi) = \begin{pmatrix}\cos\psi & -\sin\psi\\ \sin\psi & \cos\psi\end{pmatrix}
    """
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


def world_velocity(body_velocity: sp.Matrix, heading: sp.Expr) -> sp.Matrix:
    r"""World velocity from body-frame components (paper eq. 2).

    .. math::
        \dot x = V_\xi\cos\psi - V_\eta\sin\psi,\qquad
        \dot y = V_\xi\sin\psi + V_\eta\cos\psi
    """
    return rotation(heading) * body_velocity


def body_velocity(world: sp.Matrix, heading: sp.Expr) -> sp.Matrix:
    r"""Body-frame components of a world velocity (paper eq. 1).

    .. math::
        V_\xi = \dot x\cos\psi + \dot y\sin\psi,\qquad
        V_\eta = -\dot x\sin\psi + \dot y\cos\psi
    """
    return rotation(heading).T * world


def point_velocity(velocity: sp.Matrix, omega: sp.Expr, offset: sp.Matrix) -> sp.Matrix:
    r"""Velocity of a point of a rigid body, in the body frame (paper eq. 7).

    .. math:: \mathbf V_K = \mathbf V_C + \boldsymbol\Omega\times\mathbf r_C
              = (V_\xi - \Omega\, r_\eta,\; V_\eta + \Omega\, r_\xi)
    """
    return velocity + omega * sp.Matrix([-offset[1], offset[0]])


def roller_constraint(
    wheel_velocity: sp.Matrix,
    wheel_heading: sp.Expr,
    roller_angle: sp.Expr,
    radius: sp.Expr,
    wheel_rate: sp.Expr,
) -> sp.Expr:
    r"""Rolling without slip along the roller axis (paper eqs. 6 and 9); returns the residual.

    The roller axis :math:`\gamma = e(\beta + \delta)` makes the angle :math:`\delta` with
    the wheel plane :math:`e(\beta)`; the contact point's velocity has no component along it:

    .. math:: \mathbf V_K\cdot\boldsymbol\gamma - R\,\dot\varphi\cos\delta = 0

    With :math:`\delta = 0` this is plain rolling along the wheel plane (eq. 15, first two
    rows); with :math:`\delta = \pi/2` it is the no-lateral-slip condition of a conventional
    wheel (eq. 15, third row), the rate dropping out since :math:`\cos(\pi/2) = 0`.

    The axis is built as :math:`\boldsymbol\gamma = R(\beta)\,e(\delta)`, which is
    :math:`e(\beta + \delta)` with the angle sum expanded: a wheel heading such as
    :math:`7\pi/6` then enters through the numbers :math:`\cos\beta, \sin\beta` and the
    rows are polynomials in :math:`\cos\delta, \sin\delta` alone. Left as
    :math:`\cos(\delta + \pi/6)`, each wheel adds new trigonometric generators that
    cancellation cannot relate, and solving the rows of a three-wheel robot took minutes.
    """
    gamma = rotation(wheel_heading) * unit(roller_angle)
    return (wheel_velocity.T * gamma)[0] - radius * wheel_rate * sp.cos(roller_angle)


def hitch_closure(
    front_position: sp.Matrix,
    front_heading: sp.Expr,
    b_front: sp.Expr,
    rear_position: sp.Matrix,
    rear_heading: sp.Expr,
    b_rear: sp.Expr,
) -> sp.Matrix:
    r"""Closure of the two-rod hitch (paper eqs. 22-23); returns the residual vector.

    The joint Q reached from the front body equals Q reached from the trailer:

    .. math:: \overrightarrow{OC} - b_C\,e(\psi) - \overrightarrow{OS} - b_S\,e(\chi) = 0
    """
    return (
        front_position - b_front * unit(front_heading) - rear_position - b_rear * unit(rear_heading)
    )
