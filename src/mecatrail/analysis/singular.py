r"""Singular configurations: where the admissible velocities :math:`\dot q = G(q)\,u` are
undefined, and wheel layouts whose constraints lose rank.

:func:`~mecatrail.kinematics.solve` solves the constraints at a *generic* configuration; the
entries of :math:`G` it returns are rational in the coordinates' sines and cosines and in the
parameters. Where a factor of a denominator vanishes, :math:`G` is undefined (the chosen
independent velocities stop determining the motion there, or some velocity grows without
bound). This module finds those factors:

* :func:`singular_factors` -- every factor of a denominator of :math:`G` that can vanish, as
  text (``"cos(psi)"``, ``"b_C + b_S*cos(alpha)"``, ``"sin(delta)"``);
* :func:`singularities` -- the same as :class:`Factor` objects, split into configuration
  factors (depend on coordinates: singular *configurations*) and parameter factors (vanish
  for some parameter values: singular *geometries*), plus :func:`layout_issues`;
* :func:`check` -- raises :class:`~mecatrail.errors.MecatrailError` if :math:`G` is undefined
  everywhere for the train's parameter values or a wheel layout loses rank everywhere;
* :func:`singular_at` -- the configuration factors that vanish at a given state, to explain
  where a simulation stopped; :func:`distance` -- a compiled scalar that is zero on the
  singular set, usable as a :func:`scipy.integrate.solve_ivp` event.

Examples
--------
>>> from mecatrail.analysis.kinematics import solve
>>> from mecatrail.model.presets import preset
>>> singular_factors(solve(preset("differential-trailer").train, ["x_C_dot", "psi_dot"]))
['cos(psi)']
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from mecatrail.analysis.kinematics import Kinematics, generic_point, numeric_rank
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train

_VANISH_TOL = 1e-9


@dataclass(frozen=True)
class Factor:
    """A factor of a denominator of :math:`G`; :math:`G` is undefined where it is zero.

    Attributes
    ----------
    expr
        The factor, in coordinates and parameters.
    coordinates
        The coordinates it depends on; empty if it depends on parameters only.
    rates
        The generalized velocities whose row of :math:`G` has it in a denominator.
    value
        For a parameter factor, its value at the train's parameter values; else ``None``.
    """

    expr: sp.Expr
    coordinates: tuple[str, ...]
    rates: tuple[str, ...]
    value: float | None

    @property
    def text(self) -> str:
        """The factor as text."""
        return str(self.expr)

    @property
    def vanishes(self) -> bool:
        """True for a parameter factor that is zero at the train's parameter values."""
        return self.value is not None and self.value == 0.0

    def __str__(self) -> str:
        return f"{self.expr} = 0"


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


@dataclass(frozen=True)
class Singularities:
    """Everything :func:`singularities` found.

    Attributes
    ----------
    configuration
        Factors in the coordinates: :math:`G` is undefined on the configurations where one
        vanishes.
    parameter
        Factors in the parameters only; those that vanish at the train's values make
        :math:`G` undefined everywhere.
    layout
        Bodies whose wheel constraints lose rank everywhere.
    """

    configuration: tuple[Factor, ...]
    parameter: tuple[Factor, ...]
    layout: tuple[LayoutIssue, ...]

    @property
    def vanishing(self) -> tuple[Factor, ...]:
        """Parameter factors that are zero at the train's parameter values."""
        return tuple(f for f in self.parameter if f.vanishes)

    @property
    def regular(self) -> bool:
        """True unless :math:`G` is undefined everywhere or a layout loses rank."""
        return not self.vanishing and not self.layout

    def messages(self) -> list[str]:
        """One line per problem: undefined everywhere, singular configurations, layouts."""
        lines = [
            f"G is undefined for these parameter values: {f.expr} = 0 (rows {', '.join(f.rates)})"
            for f in self.vanishing
        ]
        lines += [issue.message for issue in self.layout]
        lines += [
            f"singular configurations: {f.expr} = 0 (rows {', '.join(f.rates)})"
            for f in self.configuration
        ]
        return lines


def _as_sin_cos(expr: sp.Expr) -> sp.Expr:
    return (
        expr.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
        .replace(sp.cot, lambda a: sp.cos(a) / sp.sin(a))
        .replace(sp.sec, lambda a: 1 / sp.cos(a))
        .replace(sp.csc, lambda a: 1 / sp.sin(a))
    )


def _normalized(factor: sp.Expr) -> sp.Expr:
    return -factor if factor.could_extract_minus_sign() else factor


def denominator_factors(entry: sp.Expr) -> list[sp.Expr]:
    """The irreducible factors of the denominator of one entry of :math:`G` that are not
    numbers, sign-normalized (tangents are written as sines over cosines first)."""
    if entry.is_number:
        return []
    _, denominator = sp.fraction(sp.cancel(sp.together(_as_sin_cos(entry))))
    if denominator.is_number:
        return []
    result: list[sp.Expr] = []
    for factor in _irreducible(denominator):
        for part in _split_trig(factor):
            tidy = _irreducible(sp.trigsimp(part)) or [part]
            for piece in tidy:
                if _normalized(piece) not in result:
                    result.append(_normalized(piece))
    return result


def _scale(factor: sp.Expr) -> sp.Expr:
    """A size of ``factor`` to compare its value with: the sum of the absolute values of its
    terms with every sine and cosine replaced by 1."""
    terms = sp.Add.make_args(sp.expand(factor))
    bounded = [
        sp.Abs(t.replace(sp.sin, lambda a: sp.Integer(1)).replace(sp.cos, lambda a: sp.Integer(1)))
        for t in terms
    ]
    return sum(bounded, sp.Integer(0))


def _irreducible(expr: sp.Expr) -> list[sp.Expr]:
    return [f for f, _ in sp.factor_list(expr)[1] if not f.is_number]


def _split_trig(factor: sp.Expr) -> list[sp.Expr]:
    """``factor`` split further where trigonometric identities allow: multiple angles
    expanded and even powers of cosines written in sines, so that ``-l sin(2d) + r cos(2d)
    - r`` gives ``sin(d)`` and ``l cos(d) + r sin(d)``. Unsplit if that gives one factor."""
    if not factor.has(sp.sin, sp.cos):
        return [factor]
    expanded = sp.expand(sp.expand_trig(factor)).replace(
        lambda x: x.is_Pow and isinstance(x.base, sp.cos) and x.exp.is_even and x.exp > 0,
        lambda x: (1 - sp.sin(x.base.args[0]) ** 2) ** (x.exp // 2),
    )
    parts = _irreducible(sp.expand(expanded))
    return parts if len(parts) > 1 else [factor]


def _parameter_value(factor: sp.Expr, train: Train) -> float:
    """The factor at the train's parameter values, 0.0 if it vanishes to rounding."""
    values = {symbol(p.name): p.value for p in train.parameters}
    value = float(factor.subs(values))
    scale = float(_scale(factor).subs(values))
    return 0.0 if abs(value) <= _VANISH_TOL * max(scale, 1e-300) else value


@lru_cache(maxsize=64)
def _factors(kinematics: Kinematics) -> tuple[Factor, ...]:
    coordinates = {str(q) for q in kinematics.coordinates}
    found: dict[sp.Expr, list[str]] = {}
    for i, rate in enumerate(kinematics.rates):
        for j in range(kinematics.G.shape[1]):
            for factor in denominator_factors(kinematics.G[i, j]):
                rows = found.setdefault(factor, [])
                if str(rate) not in rows:
                    rows.append(str(rate))
    # a length parameter is positive by validation (geometry.Parameter), so it cannot vanish
    positive = {symbol(p.name) for p in kinematics.train.parameters if p.unit == "m"}
    result = []
    for factor, rows in found.items():
        if factor in positive:
            continue
        depends = tuple(str(q) for q in kinematics.coordinates if q in factor.free_symbols)
        unknown = {str(s) for s in factor.free_symbols} - coordinates
        unknown -= {p.name for p in kinematics.train.parameters}
        if unknown:  # pragma: no cover - G holds only coordinates and parameters
            raise MecatrailError(f"singular: factor {factor} has unknown names {unknown}")
        value = None if depends else _parameter_value(factor, kinematics.train)
        result.append(Factor(factor, depends, tuple(rows), value))
    return tuple(
        sorted(result, key=lambda f: (len(f.coordinates) == 0, sp.default_sort_key(f.expr)))
    )


def singular_factors(kinematics: Kinematics) -> list[str]:
    """Every factor of a denominator of :math:`G` that can vanish, as text.

    Configuration factors (in the coordinates) come first, then parameter factors. A
    train's analysis can report ``f = 0`` for each; see :func:`singularities` for which
    rows each affects and whether a parameter factor vanishes at the train's values.
    """
    return [f.text for f in _factors(kinematics)]


def layout_issues(train: Train) -> tuple[LayoutIssue, ...]:
    """Bodies whose wheels' constraint rows lose rank at every configuration.

    For each body the rows of its wheels (paper eqs. 9 and 15) are linear in its planar
    velocity :math:`(V_\\xi, V_\\eta, \\Omega)` and its wheel rates. If their rank in the
    planar velocity is below ``min(3, rows)`` -- all Mecanum rollers parallel, omni wheels all
    facing one way, roller angle 0 in a pattern that needs it -- the wheel rates no longer
    determine the body's motion, whatever the configuration. Evaluated at the train's
    parameter values.
    """
    from mecatrail.constraints.derive import derive

    constraints = derive(train)
    point = generic_point(constraints)
    issues = []
    for k, body in enumerate(train.bodies):
        angle = body.heading if k == 0 else train.hitches[k - 1].angle
        columns = [
            constraints.quasi[2 * k],
            constraints.quasi[2 * k + 1],
            symbol(angle + "_dot"),
        ]
        rows = [r for r in constraints.rows if r.kind == "wheel" and r.body == k]
        matrix = np.array(
            [[float(sp.expand(r.expr).coeff(c).subs(point)) for c in columns] for r in rows],
            dtype=float,
        ).reshape(len(rows), 3)
        rank = numeric_rank(matrix)
        expected = min(3, len(rows))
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


def singularities(kinematics: Kinematics) -> Singularities:
    """The singular factors of :math:`G` and the layout issues of the train."""
    factors = _factors(kinematics)
    return Singularities(
        configuration=tuple(f for f in factors if f.coordinates),
        parameter=tuple(f for f in factors if not f.coordinates),
        layout=layout_issues(kinematics.train),
    )


def check(kinematics: Kinematics) -> Singularities:
    """:func:`singularities`, raising if :math:`G` is undefined everywhere.

    Raises
    ------
    MecatrailError
        If a denominator of :math:`G` vanishes at the train's parameter values (for example
        ``sin(delta)`` with ``delta = 0``, or ``b_C`` with ``b_C = 0`` when the trailer's
        wheels drive), or a wheel layout loses rank everywhere.
    """
    found = singularities(kinematics)
    if not found.regular:
        independent = ", ".join(str(u) for u in kinematics.independent)
        raise MecatrailError(
            f"singular train {kinematics.train.name or ''}".rstrip()
            + f" (independent velocities {independent}): "
            + "; ".join(found.messages()[: len(found.vanishing) + len(found.layout)])
        )
    return found


def _point(kinematics: Kinematics, state: Mapping[str, float] | Sequence[float] | np.ndarray):
    names = [str(q) for q in kinematics.coordinates]
    if isinstance(state, Mapping):
        for name in state:
            if name not in names:
                raise unknown_name("state", name, names)
        values = [float(state.get(n, 0.0)) for n in names]
    else:
        values = [float(v) for v in np.asarray(state, dtype=float).ravel()]
        if len(values) != len(names):
            raise MecatrailError(
                f"state: {len(values)} values given, the train has {len(names)} coordinates"
            )
    return np.array(values)


def check_parameters(kinematics: Kinematics, train: Train) -> None:
    """Raise if a parameter factor of ``kinematics``' :math:`G` vanishes at ``train``'s
    parameter values (``G`` derived once, simulated with other values: for example
    ``l_C cos(delta) + rho sin(delta) = 0`` for ``delta = -pi/4`` and ``rho = l_C``).

    Raises
    ------
    MecatrailError
        Naming the factor and the rows of ``G`` it makes undefined.
    """
    for factor in singularities(kinematics).parameter:
        if _parameter_value(factor.expr, train) == 0.0:
            raise MecatrailError(
                f"parameters: {factor.expr} = 0 at these values, so G is undefined everywhere "
                f"(rows {', '.join(factor.rates)}); change the parameters"
            )


def singular_at(
    kinematics: Kinematics,
    state: Mapping[str, float] | Sequence[float] | np.ndarray,
    tol: float = 1e-6,
) -> list[str]:
    """The configuration factors that vanish (to ``tol``, relative) at ``state``.

    ``state`` is a full coordinate vector in coordinate order or a mapping by name (names
    left out are 0). Returns ``["cos(psi) = 0", ...]``; empty at a regular configuration.
    """
    q = _point(kinematics, state)
    p = np.array([p.value for p in kinematics.train.parameters])
    return [
        str(factor)
        for factor, (value, scale) in zip(
            _configuration(kinematics), _evaluators(kinematics)(q, p), strict=True
        )
        if abs(value) <= tol * max(scale, 1e-300)
    ]


def distance(kinematics: Kinematics) -> Callable[[np.ndarray, np.ndarray], float]:
    """A function ``d(q, p)``: the smallest relative size of a configuration factor.

    ``d`` is positive at regular configurations and zero on the singular set, so a
    simulation can stop at (or warn near) a singular configuration, e.g. as a
    :func:`scipy.integrate.solve_ivp` event. Without configuration factors ``d`` is
    ``inf``.
    """
    evaluate = _evaluators(kinematics)

    def d(q: np.ndarray, p: np.ndarray) -> float:
        values = evaluate(q, p)
        if not values:
            return math.inf
        return min(abs(v) / max(s, 1e-300) for v, s in values)

    return d


def _configuration(kinematics: Kinematics) -> tuple[Factor, ...]:
    return tuple(f for f in _factors(kinematics) if f.coordinates)


@lru_cache(maxsize=64)
def _evaluators(
    kinematics: Kinematics,
) -> Callable[[np.ndarray, np.ndarray], list[tuple[float, float]]]:
    """Compiled ``(value, scale)`` of each configuration factor (see :func:`_scale`)."""
    q = list(kinematics.coordinates)
    p = list(kinematics.constraints.parameter_symbols)
    compiled = []
    for factor in _configuration(kinematics):
        value = sp.lambdify([q, p], factor.expr, modules="math")
        scale = sp.lambdify([q, p], _scale(factor.expr), modules="math")
        compiled.append((value, scale))

    def evaluate(qv: np.ndarray, pv: np.ndarray) -> list[tuple[float, float]]:
        ql, pl = list(map(float, qv)), list(map(float, pv))
        return [(float(v(ql, pl)), float(s(ql, pl))) for v, s in compiled]

    return evaluate


def closest(
    kinematics: Kinematics, state: Mapping[str, float] | Sequence[float] | np.ndarray
) -> tuple[str, float] | None:
    """The configuration factor nearest to vanishing at ``state`` and its relative size
    (value over :func:`_scale`), or ``None`` without configuration factors.

    For a message when a simulation stops: ``closest(kin, q)`` gives e.g.
    ``("cos(psi) = 0", 8e-4)``.
    """
    q = _point(kinematics, state)
    p = np.array([p.value for p in kinematics.train.parameters])
    sizes = [abs(v) / max(s, 1e-300) for v, s in _evaluators(kinematics)(q, p)]
    if not sizes:
        return None
    k = int(np.argmin(sizes))
    return str(_configuration(kinematics)[k]), float(sizes[k])


def factor_scale(factor: sp.Expr) -> sp.Expr:
    """The size a factor's value is compared with (see :func:`closest`): the sum of the
    absolute values of its terms, every sine and cosine replaced by 1."""
    return _scale(factor)
