r"""The choice of independent velocities: the default, its check, and why a choice fails.

All rows of the velocity system (frame relations, eq. 2, then the wheel and hitch rows) are
linear in the unknowns :math:`w = (V, \dot q)`, quasi-velocities and rates: :math:`M(q)\,w =
0`. With :math:`r = \operatorname{rank} M` (generic, :mod:`.rank`) the train has
:math:`m = n - (r - n_V)` degrees of freedom, and a set ``u`` of ``m`` rates is a valid
choice exactly when the columns of the other unknowns keep the rank:

.. math:: \operatorname{rank} M_{[:, w \setminus u]} = r.

If they do not, a nonzero :math:`w` with :math:`u = 0` solves the system: a motion the
chosen rates do not fix. :func:`check_independent` names that motion, the rank of the wheel
rows behind it and a set that works.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from mecatrail.analysis.rank import evaluate_at, generic_points, max_rank
from mecatrail.constraints.derive import Constraints
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT, symbol


def velocity_system(
    constraints: Constraints,
) -> tuple[sp.Matrix, tuple[sp.Symbol, ...], list[str]]:
    """All rows (frame relations first) as a matrix over ``quasi + rates``, with labels."""
    variables = constraints.quasi + constraints.rates
    exprs = list(constraints.frame) + [row.expr for row in constraints.rows]
    labels = ["frame relation (eq. 2)"] * len(constraints.frame) + [
        row.label for row in constraints.rows
    ]
    matrix = sp.Matrix([[sp.expand(e).coeff(v) for v in variables] for e in exprs])
    return matrix, variables, labels


@dataclass(frozen=True, eq=False)
class Sampled:
    """The velocity system at the generic points of :mod:`.rank`.

    Attributes
    ----------
    samples
        One float matrix per configuration.
    names
        The unknowns' names, ``quasi + rates``, in column order.
    rank
        The generic rank of the system.
    """

    samples: tuple[np.ndarray, ...]
    names: tuple[str, ...]
    rank: int

    def rank_of(self, rows: Sequence[int] | None = None, columns: Sequence[int] | None = None):
        """Generic rank of some rows and columns."""
        return max_rank(self.samples, rows, columns)


def sample(constraints: Constraints) -> Sampled:
    """:func:`velocity_system` evaluated at the generic points."""
    matrix, variables, _ = velocity_system(constraints)
    samples = tuple(evaluate_at(matrix, generic_points(constraints)))
    return Sampled(samples, tuple(str(v) for v in variables), max_rank(samples))


def _order(constraints: Constraints) -> list[str]:
    train = constraints.train
    order: list[str] = []
    for k, body in enumerate(train.bodies):
        order += [w.name + DOT for w in body.wheels]
        order.append(train.own_angle(k) + DOT)
        order += [p + DOT for p in body.position]
    return order


def default_independent(
    constraints: Constraints, prefer: Sequence[str] = (), sampled: Sampled | None = None
) -> tuple[str, ...]:
    """The paper's choice of independent velocities, generalized.

    Greedily, in this order, each rate is taken if the others can still be solved for:
    the names in ``prefer``, then the lead body's wheel rates, its heading rate, its
    position rates, then each trailer's wheel rates, hitch angle rate and position rates.
    For the paper's systems this gives ``phi1_dot, phi2_dot, phi3_dot`` (four wheels),
    ``phi1_dot, phi2_dot, psi_dot`` (two Mecanum wheels) and ``phi1_dot, phi2_dot``
    (differential drive).
    """
    sampled = sampled or sample(constraints)
    names = list(sampled.names)
    base = _order(constraints)
    order = list(dict.fromkeys([*(p for p in prefer if p in names), *base]))
    dof = len(names) - sampled.rank
    chosen: list[int] = []
    for name in order:
        if len(chosen) == dof:
            break
        j = names.index(name)
        rest = [i for i in range(len(names)) if i not in chosen and i != j]
        if sampled.rank_of(columns=rest) == sampled.rank:
            chosen.append(j)
    return tuple(names[j] for j in sorted(chosen, key=lambda j: order.index(names[j])))


def check_independent(
    constraints: Constraints, independent: Sequence[str], sampled: Sampled
) -> list[int]:
    """Check a choice of independent velocities; return a full-rank subset of the rows.

    Raises
    ------
    MecatrailError
        If a name is unknown or repeated, the count differs from the degrees of freedom, or
        the chosen velocities do not determine the others (the message names the motion they
        leave free, the rank of the wheel rows behind it and a set that works).
    """
    rate_names = [str(r) for r in constraints.rates]
    for name in independent:
        if name not in rate_names:
            raise unknown_name("independent velocity", name, rate_names)
    if len(set(independent)) != len(independent):
        raise MecatrailError(
            f"independent velocities: {list(independent)} has a repeated name",
            field="independent",
            value=list(independent),
            allowed="distinct names",
        )
    dof = len(constraints.rates) - (sampled.rank - len(constraints.quasi))
    if len(independent) != dof:
        raise MecatrailError(
            f"independent velocities: {list(independent)} has {len(independent)} names, but "
            f"the train has {dof} degrees of freedom; choose {dof} of {rate_names}",
            field="independent",
            value=list(independent),
            allowed=f"{dof} of {', '.join(rate_names)}",
        )
    unknown_idx = [i for i, n in enumerate(sampled.names) if n not in independent]
    if sampled.rank_of(columns=unknown_idx) < sampled.rank:
        raise _undetermined(constraints, tuple(independent), sampled, unknown_idx)
    # an independent subset of rows (duplicates such as two coaxial wheels' lateral
    # conditions are dropped), greedily in order
    keep: list[int] = []
    for i in range(sampled.samples[0].shape[0]):
        if sampled.rank_of(rows=[*keep, i]) == len(keep) + 1:
            keep.append(i)
    return keep


def _undetermined(
    constraints: Constraints,
    independent: tuple[str, ...],
    sampled: Sampled,
    unknown_idx: list[int],
) -> MecatrailError:
    """The error for a choice that leaves a motion free, with what and why."""
    matrix = sampled.samples[0][:, unknown_idx]
    norms = np.linalg.norm(matrix, axis=0).clip(1e-300)
    vt = np.linalg.svd(matrix / norms)[2]
    free = vt[-1] / norms  # the right singular vector of the smallest singular value
    free /= np.abs(free).max()
    motion = {sampled.names[j]: float(v) for j, v in zip(unknown_idx, free, strict=True)}
    parts = [_body_motion(constraints, k, motion) for k in range(len(constraints.train.bodies))]
    described = "; ".join(p for p in parts if p) or ", ".join(
        f"{n} = {v:.3g}" for n, v in motion.items() if abs(v) > 1e-9
    )
    suggestion = default_independent(constraints, independent, sampled)
    tied = _tie(constraints, independent, sampled)
    positions = [
        (body.name, body.position)
        for body in constraints.train.bodies
        if any(p + DOT in independent for p in body.position)
    ]
    follow = (
        "; to make a point go along a path, use mecatrail follow (e.g. "
        + " ".join(f"--path {p}=..." for p in positions[-1][1])
        + ", docs/motion.md), which finds the wheel rates"
        if positions
        else ""
    )
    return MecatrailError(
        f"independent velocities: {list(independent)} do not determine the motion: {tied}; "
        f"with them zero, {described}; choose another set, e.g. {','.join(suggestion)}"
        f"{follow}",
        field="independent",
        value=list(independent),
        allowed=f"a set that determines the motion, e.g. {', '.join(suggestion)}",
    )


def _tie(constraints: Constraints, independent: tuple[str, ...], sampled: Sampled) -> str:
    r"""The relation the constraints impose among the chosen velocities themselves, in words.

    The admissible motions at a sampled configuration are the null space :math:`N` of the
    velocity system (:math:`M N = 0`, one column per degree of freedom). The chosen
    velocities are independent exactly when their rows :math:`C = N_{[u, :]}` (square) are
    of full rank; otherwise a left null vector :math:`w` (:math:`w^T C = 0`) is a relation
    :math:`\sum_i w_i \dot q_{u_i} = 0` every admissible motion obeys. Where it is a body's
    missing sideways motion (its body-frame velocity :math:`V_\eta` is zero in every
    admissible motion and both its position rates are chosen) it is said so."""
    matrix = sampled.samples[0]
    norms = np.linalg.norm(matrix, axis=0)
    scaled = matrix / np.where(norms > 0, norms, 1.0)
    vt = np.linalg.svd(scaled)[2]
    null = (vt[sampled.rank :] / np.where(norms > 0, norms, 1.0)).T  # columns: motions
    null /= np.abs(null).max(axis=0).clip(1e-300)
    names = list(sampled.names)
    for k, body in enumerate(constraints.train.bodies):
        x, y = (p + DOT for p in body.position)
        lateral = names.index(str(constraints.quasi[2 * k + 1]))
        if x in independent and y in independent and np.abs(null[lateral]).max() < 1e-9:
            angle = str(constraints.headings[k])
            heading = body.heading if angle == body.heading else f"{body.heading} = {angle}"
            return (
                f"they are tied to each other: body {body.name} cannot move sideways (its "
                f"wheels do not slip laterally), so {x} and {y} always give a velocity along "
                f"its heading ({heading}), and one follows from the other"
            )
    rows = null[[names.index(n) for n in independent], :]
    left = np.linalg.svd(rows)[0][:, -1]
    left /= left[int(np.argmax(np.abs(left)))]
    terms = [
        f"{'-' if c < 0 else '+'} {n if abs(abs(c) - 1) < 1e-9 else f'{_number(abs(c))}*{n}'}"
        for c, n in zip(left, independent, strict=True)
        if abs(c) > 1e-9
    ]
    relation = " ".join(terms).removeprefix("+ ")
    return (
        f"they are tied to each other: every admissible motion has {relation} = 0 (at a "
        "sampled configuration)"
    )


def _body_motion(constraints: Constraints, k: int, motion: dict[str, float]) -> str:
    """Body ``k``'s part of a free motion in words, with the rank of its wheel rows."""
    train = constraints.train
    body = train.bodies[k]
    v_xi, v_eta = (motion.get(str(v), 0.0) for v in constraints.quasi[2 * k : 2 * k + 2])
    heading = constraints.headings[k]
    omega = sum(
        float(sp.diff(heading, q)) * motion.get(str(q) + DOT, 0.0) for q in constraints.coordinates
    )
    if max(abs(v_xi), abs(v_eta), abs(omega)) < 1e-9:
        return ""
    if abs(omega) < 1e-9:
        norm = math.hypot(v_xi, v_eta)
        sign = 1.0 if (v_xi if abs(v_xi) > 1e-9 * norm else v_eta) > 0 else -1.0
        direction = f"({_number(sign * v_xi / norm)}, {_number(sign * v_eta / norm)})"
        what = f"body {body.name} can still slide along (xi, eta) = {direction}"
    else:
        point = f"({_number(-v_eta / omega)}, {_number(v_xi / omega)})"
        what = f"body {body.name} can still turn about its point (xi, eta) = {point}"
    rank, rows = wheel_rank(constraints, k)
    expected = min(3, rows)
    if rank < expected:
        what += (
            f" (its {len(body.wheels)} wheels' rows have rank {rank}, not {expected}, in "
            "(V_xi, V_eta, Omega): their rates do not fix this motion)"
        )
    return what


def _number(value: float) -> str:
    """A number for a message: three digits, no ``-0``."""
    return f"{(value if abs(value) > 1e-9 else 0.0):.3g}"


def wheel_rank(constraints: Constraints, k: int) -> tuple[int, int]:
    """Generic rank of body ``k``'s wheel rows in its velocity :math:`(V_\\xi, V_\\eta,
    \\Omega)`, and how many rows there are (used by the layout check)."""
    train = constraints.train
    angle = train.own_angle(k)
    columns = [constraints.quasi[2 * k], constraints.quasi[2 * k + 1], symbol(angle + DOT)]
    rows = [r for r in constraints.rows if r.kind == "wheel" and r.body == k]
    if not rows:
        return 0, 0
    matrix = sp.Matrix([[sp.expand(r.expr).coeff(c) for c in columns] for r in rows])
    return max_rank(evaluate_at(matrix, generic_points(constraints))), len(rows)
