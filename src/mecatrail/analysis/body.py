r"""Inverse kinematics of one body: body twist to wheel rates and back, from the wheel rows.

Each wheel row of body ``k`` (rolling along the roller axis, eq. 9; for a conventional
wheel also no lateral slip, eq. 15) is linear in the body's twist
:math:`\nu = (V_\xi, V_\eta, \Omega)` and in its own wheel rate:

.. math:: a_i\cdot\nu + c_i\,\dot\varphi_i = 0,
          \qquad a_i = \frac{\partial\,\mathrm{row}_i}{\partial \nu},\quad
          c_i = \frac{\partial\,\mathrm{row}_i}{\partial \dot\varphi_i} = -R_i\cos\delta_i .

The coefficients are read off the derived rows (:mod:`mecatrail.constraints.derive`), never
typed in; they hold only parameters, since the rows are written in the body's own frame.
``Omega`` enters a trailer's rows through its heading rate (the lead heading's rate plus the
hitch angle rates in front of it, eq. 24), so its coefficient is that of the body's own
angle rate.

* Twist to wheel rates: :math:`\dot\varphi_i = -a_i\cdot\nu / c_i` for the rolling rows; a
  row with :math:`c_i = 0` (no lateral slip) is a condition on the twist, checked.
* Wheel rates to twist: :math:`A\nu = b` with :math:`b_i = -c_i\dot\varphi_i` over all rows,
  solved in least squares where the body is over-actuated; the residual
  :math:`r = A\nu - b` is the velocity along each roller axis (or sideways) that the rates
  leave unexplained, in m/s. For four Mecanum wheels it is the fourth wheel's relation.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from mecatrail.analysis.rank import numeric_rank
from mecatrail.constraints.derive import derived
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import rate, symbol
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_train

#: A twist is admissible when its no-lateral-slip residual is below this (m/s, relative to
#: the twist's size).
ADMISSIBLE_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class BodyRows:
    r"""The wheel rows of one body as :math:`a_i\cdot\nu + c_i\dot\varphi_i = 0`, symbolic.

    Attributes
    ----------
    train
        The train.
    body
        Index of the body (0: the lead body).
    wheels
        Names of the body's wheel angles, in the body's order.
    labels
        One label per row.
    A
        ``rows x 3`` coefficients of :math:`(V_\xi, V_\eta, \Omega)`.
    c
        Coefficient of the row's wheel rate (0 for a no-lateral-slip row).
    wheel_of_row
        Index into ``wheels`` of each row's wheel.
    """

    train: Train
    body: int
    wheels: tuple[str, ...]
    labels: tuple[str, ...]
    A: sp.Matrix
    c: tuple[sp.Expr, ...]
    wheel_of_row: tuple[int, ...]


@lru_cache(maxsize=64)
def body_rows(train: Train, body: int = 0) -> BodyRows:
    """The wheel rows of body ``body`` of ``train`` (memoized)."""
    if not 0 <= body < len(train.bodies):
        raise MecatrailError(
            f"body: {body!r} is not a body index of train {train.name!r} "
            f"(0 to {len(train.bodies) - 1})",
            field="body",
            value=body,
            allowed=f"0 to {len(train.bodies) - 1}",
        )
    constraints = derived(train)
    part = train.bodies[body]
    angle = train.own_angle(body)
    twist = (*constraints.quasi[2 * body : 2 * body + 2], rate(angle))
    wheels = tuple(w.name for w in part.wheels)
    labels, rows_a, rows_c, owner = [], [], [], []
    for row in constraints.rows:
        if row.body != body or row.kind != "wheel":
            continue
        expr = sp.expand(row.expr)
        coefficients = [expr.coeff(v) for v in twist]
        j = wheels.index(row.part)
        labels.append(row.label)
        rows_a.append(coefficients)
        rows_c.append(sp.simplify(expr.coeff(rate(wheels[j]))))
        owner.append(j)
    return BodyRows(
        train, body, wheels, tuple(labels), sp.Matrix(rows_a), tuple(rows_c), tuple(owner)
    )


@dataclass(frozen=True, eq=False)
class TwistFit:
    """Body twists fitted to wheel rates.

    Attributes
    ----------
    twist
        ``(..., 3)``: ``V_xi`` [m/s], ``V_eta`` [m/s], ``Omega`` [rad/s].
    residual
        ``(..., rows)``: the part of each row the twist leaves unexplained [m/s].
    labels
        The rows' labels.
    """

    twist: np.ndarray
    residual: np.ndarray
    labels: tuple[str, ...]

    @property
    def rms(self) -> np.ndarray:
        """Root mean square of the residual over the rows [m/s]."""
        return np.sqrt(np.mean(self.residual**2, axis=-1))


@dataclass(frozen=True, eq=False)
class BodyMap:
    r"""The numeric twist-rates map of one body at the train's parameter values.

    ``A`` (rows x 3), ``c`` (rows) and ``wheel_of_row`` as in :class:`BodyRows`, as floats.
    """

    rows: BodyRows
    A: np.ndarray
    c: np.ndarray
    wheel_of_row: np.ndarray

    @property
    def wheels(self) -> tuple[str, ...]:
        """The body's wheel angle names."""
        return self.rows.wheels

    def wheel_rates(self, twist: ArrayLike) -> np.ndarray:
        r"""Wheel rates ``(..., n_wheels)`` [rad/s] for twists ``(..., 3)``:
        :math:`\dot\varphi_i = -a_i\cdot\nu / c_i`.

        Raises
        ------
        MecatrailError
            If a twist violates a no-lateral-slip row (a conventional wheel cannot move
            sideways), naming the row and the residual.
        """
        nu = _finite(np.asarray(twist, dtype=float), "twist")
        if nu.shape[-1:] != (3,):
            raise MecatrailError(
                f"twist: shape {nu.shape} must end in 3 (V_xi, V_eta, Omega)",
                field="twist",
                value=nu.shape,
                allowed="(..., 3)",
            )
        along = _rows(nu, self.A)
        free = self.c == 0
        if free.any():
            size = np.maximum(1.0, np.abs(nu).max(axis=-1, keepdims=True))
            bad = np.abs(along[..., free]) > ADMISSIBLE_TOL * size
            if bad.any():
                row = np.array(self.rows.labels)[free][np.argwhere(bad)[0][-1]]
                worst = float(np.abs(along[..., free]).max())
                raise MecatrailError(
                    f"twist: violates {row} by {worst:.3g} m/s; this body cannot move so",
                    field="twist",
                    value=worst,
                    allowed="a twist the body's conventional wheels admit",
                )
        rates = np.zeros((*nu.shape[:-1], len(self.wheels)))
        rolling = ~free
        rates[..., self.wheel_of_row[rolling]] = -along[..., rolling] / self.c[rolling]
        return rates

    def twist(self, rates: ArrayLike, omega: ArrayLike | None = None) -> TwistFit:
        r"""Twists ``(..., 3)`` from wheel rates ``(..., n_wheels)`` [rad/s]: the least-squares
        solution of :math:`A\nu = b`, :math:`b_i = -c_i\dot\varphi_i`, with its residual.

        ``omega`` (rad/s, e.g. from a gyro) fixes :math:`\Omega`; then only
        :math:`(V_\xi, V_\eta)` are fitted. A body whose rows have rank < 3 (two Mecanum
        wheels) needs it.

        Raises
        ------
        MecatrailError
            For a shape that does not fit, a value that is not finite, or rates that do not
            determine the twist (the message names the motion left free).
        """
        phi = _finite(np.asarray(rates, dtype=float), "wheel rates")
        if phi.shape[-1:] != (len(self.wheels),):
            raise MecatrailError(
                f"wheel rates: shape {phi.shape} must end in {len(self.wheels)} "
                f"({', '.join(self.wheels)})",
                field="wheel rates",
                value=phi.shape,
                allowed=f"(..., {len(self.wheels)})",
            )
        b = -phi[..., self.wheel_of_row] * self.c
        if omega is None:
            self._require_rank(self.A, "the twist", "give the heading rate (a gyro)")
            nu = _rows(b, np.linalg.pinv(self.A))
        else:
            w = _finite(np.asarray(omega, dtype=float), "omega")
            planar = self.A[:, :2]
            self._require_rank(planar, "the body's velocity", "")
            v = _rows(b - w[..., None] * self.A[:, 2], np.linalg.pinv(planar))
            nu = np.concatenate([v, np.broadcast_to(w, v.shape[:-1])[..., None]], axis=-1)
        return TwistFit(nu, _rows(nu, self.A) - b, self.rows.labels)

    def _require_rank(self, a: np.ndarray, what: str, hint: str) -> None:
        rank = numeric_rank(a)  # the one rank helper: columns scaled, relative 1e-9
        if rank == a.shape[1]:
            return
        vh = np.linalg.svd(a)[2]
        free = vh[-1] / np.abs(vh[-1]).max()
        motion = ", ".join(
            f"{n}={v:+.3g}" for n, v in zip(("V_xi", "V_eta", "Omega"), free, strict=False)
        )
        body = self.rows.train.bodies[self.rows.body].name
        raise MecatrailError(
            f"body {body}: its wheel rows have rank {rank} < {a.shape[1]}, so the wheel rates "
            f"do not determine {what} (left free: {motion})" + (f"; {hint}" if hint else ""),
            field=f"bodies[{self.rows.body}].wheels",
            value=rank,
            allowed=f"wheel rows of rank {a.shape[1]}",
        )


def _rows(x: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``x @ matrix.T`` over the last axis; einsum, not BLAS, which is slow for the tall,
    thin arrays of a long log (hundreds of thousands of 3-vectors)."""
    return np.einsum("...j,ij->...i", x, matrix)


def _finite(values: np.ndarray, field: str) -> np.ndarray:
    if not np.all(np.isfinite(values)):
        raise MecatrailError(
            f"{field}: contains a value that is not finite", field=field, allowed="finite numbers"
        )
    return values


def body_map(
    source: Source, body: int = 0, parameters: Mapping[str, float] | None = None
) -> BodyMap:
    """The numeric twist-rates map of body ``body`` at the train's parameter values
    (``source``: a train, a scenario or a preset name), or at ``parameters`` where given:
    the rows are derived once per geometry, whatever the values."""
    train = as_train(source)
    given = dict(parameters or {})
    values = tuple((p.name, given.get(p.name, p.value)) for p in train.parameters)
    return _body_map(train, body, values)


@lru_cache(maxsize=256)
def _body_map(train: Train, body: int, parameters: tuple[tuple[str, float], ...]) -> BodyMap:
    rows = body_rows(train, body)
    values = {symbol(name): value for name, value in parameters}
    a = np.array(rows.A.subs(values).evalf(), dtype=float).reshape(len(rows.labels), 3)
    c = np.array([float(sp.sympify(x).subs(values)) for x in rows.c])
    a.setflags(write=False)
    c.setflags(write=False)
    return BodyMap(rows, a, c, np.array(rows.wheel_of_row, dtype=int))


def wheel_rates(train: Source, twist: ArrayLike, body: int = 0) -> np.ndarray:
    r"""Wheel rates [rad/s] that give body ``body`` the twist ``(V_xi, V_eta, Omega)``:
    :math:`\dot\varphi_i = -a_i\cdot\nu / c_i` from each wheel's derived rolling row
    :math:`a_i\cdot\nu + c_i\dot\varphi_i = 0` (:func:`body_map`).

    Parameters
    ----------
    train
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    twist
        ``(V_xi, V_eta, Omega)`` in the body's own frame [m/s, m/s, rad/s]; shape
        ``(..., 3)`` for many.
    body
        Index of the body (0: the lead body; ``k``: the ``k``-th trailer).

    Returns
    -------
    numpy.ndarray
        One rate per wheel of the body, in the body's wheel order [rad/s]: shape
        ``(..., n_wheels)``.

    Raises
    ------
    MecatrailError
        For a twist a conventional axle cannot have (sideways at the axle).

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> train = preset("four-mecanum").train
    >>> wheel_rates(train, [0.1, 0.0, 0.0]).round(6).tolist()  # straight ahead, R_C = 0.05
    [2.0, 2.0, 2.0, 2.0]
    """
    return body_map(train, body).wheel_rates(twist)


def twist(
    train: Source, rates: ArrayLike, body: int = 0, omega: ArrayLike | None = None
) -> TwistFit:
    """Twist of body ``body`` from its wheel rates, least squares, with the residual
    (:meth:`BodyMap.twist`).

    Parameters
    ----------
    train
        A preset name, a train file (``str`` or path), a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`.
    rates
        One rate per wheel of the body, in its wheel order [rad/s]; shape
        ``(..., n_wheels)`` for many samples.
    body
        Index of the body (0: the lead body; ``k``: the ``k``-th trailer).
    omega
        The body's yaw rate [rad/s] where it is known (a gyro): it fixes ``Omega`` and only
        ``(V_xi, V_eta)`` are fitted (a body of rank < 3, two Mecanum wheels, needs it);
        ``None``: fitted with the rest.

    Returns
    -------
    TwistFit
        ``(V_xi, V_eta, Omega)`` and the residual of the fit.

    Raises
    ------
    MecatrailError
        For a shape that does not fit, a value that is not finite, or rates that do not
        determine the twist (the message names the motion left free).
    """
    return body_map(train, body).twist(rates, omega)
