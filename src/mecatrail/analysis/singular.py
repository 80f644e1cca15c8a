r"""Singular configurations: where the admissible velocities :math:`\dot q = G(q)\,u` are
undefined, and wheel layouts whose constraints lose rank.

:func:`~mecatrail.analysis.kinematics.solve` solves the constraints at a *generic*
configuration; the entries of :math:`G` it returns are rational in the coordinates' sines
and cosines and in the parameters. Where a factor of a denominator vanishes, :math:`G` is
undefined (the chosen independent velocities stop determining the motion there, or some
velocity grows without bound). The factors are found by :mod:`.factors` and the layouts
checked by :mod:`.layout`; this module brings them together and answers questions about
them:

* :func:`singular_factors` -- every factor of a denominator of :math:`G` that can vanish, as
  text (``"cos(psi)"``, ``"b_C + b_S*cos(alpha)"``, ``"sin(delta)"``);
* :func:`singularities` -- the same as :class:`Factor` objects, split into configuration
  factors (depend on coordinates: singular *configurations*) and parameter factors (vanish
  for some parameter values: singular *geometries*), plus :func:`layout_issues`;
* :func:`check` -- raises :class:`~mecatrail.core.errors.MecatrailError` if :math:`G` is undefined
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
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
import sympy as sp

from mecatrail.analysis.factors import (
    Factor,
    denominator_factors,
    factors,
    parameter_value,
    scale,
    search,
)
from mecatrail.analysis.kinematics import Kinematics
from mecatrail.analysis.layout import LayoutIssue, layout_issues

__all__ = [
    "Factor",
    "LayoutIssue",
    "Singularities",
    "check",
    "check_parameters",
    "closest",
    "denominator_factors",
    "distance",
    "factor_scale",
    "layout_issues",
    "singular_at",
    "singular_factors",
    "singularities",
]
from mecatrail.core.cache import DERIVATION, digest_key, remembered
from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.model.geometry import Train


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
    unsearched
        Entries of :math:`G` whose denominators were not factored, with the bound that
        stopped it (:func:`~mecatrail.analysis.factors.search`); empty when all were.
    clocked
        True if the search's wall-clock guard stopped it: the result depends on the
        machine's speed and is not cached.
    """

    configuration: tuple[Factor, ...]
    parameter: tuple[Factor, ...]
    layout: tuple[LayoutIssue, ...]
    unsearched: tuple[str, ...] = ()
    clocked: bool = False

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
        lines += [f"singular configurations not searched in {why}" for why in self.unsearched]
        return lines


def singular_factors(kinematics: Kinematics) -> list[str]:
    """Every factor of a denominator of :math:`G` that can vanish, as text.

    Configuration factors (in the coordinates) come first, then parameter factors. A
    train's analysis can report ``f = 0`` for each; see :func:`singularities` for which
    rows each affects and whether a parameter factor vanishes at the train's values.
    """
    return [f.text for f in factors(kinematics)]


def singularities(kinematics: Kinematics) -> Singularities:
    """The singular factors of :math:`G` and the layout issues of the train.

    Memoized in the process and on disk like the kinematics (:mod:`mecatrail.core.cache`,
    keyed by the train's fingerprint with the independent velocities and the derivation's
    source), so a second ``simulate`` of a train does not factor ``G`` again; not a result
    the wall-clock guard decided (``clocked``).
    """
    return remembered(
        "singularities", _key(kinematics), _MEMO, Singularities,
        lambda: _singularities(kinematics), keep=lambda found: not found.clocked,
    )  # fmt: skip


_MEMO: dict[str, Singularities] = {}


def _key(kinematics: Kinematics) -> str:
    content = kinematics.train.fingerprint([str(u) for u in kinematics.independent])
    return digest_key(content, DERIVATION, "singularities")


def _singularities(kinematics: Kinematics) -> Singularities:
    searched = search(kinematics)
    found, unsearched = searched
    return Singularities(
        configuration=tuple(f for f in found if f.coordinates),
        parameter=tuple(f for f in found if not f.coordinates),
        layout=layout_issues(kinematics.train),
        unsearched=unsearched,
        clocked=searched.clocked,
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
    refuse_vanishing(singularities(kinematics).parameter, train)


def refuse_vanishing(factors: Iterable[Any], train: Train) -> None:
    """Refuse ``train``'s values if one of the parameter-only ``factors`` is 0 there."""
    for factor in factors:
        if parameter_value(factor.expr, train) == 0.0:
            used = {str(s): train.parameter_values[str(s)] for s in factor.expr.free_symbols}
            raise MecatrailError(
                f"parameters: {factor.expr} = 0 at these values, so G is undefined everywhere "
                f"(rows {', '.join(factor.rates)}); change the parameters",
                field="parameters",
                value=used,
                allowed=f"values with {factor.expr} != 0",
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
    return tuple(f for f in factors(kinematics) if f.coordinates)


@lru_cache(maxsize=64)
def _evaluators(
    kinematics: Kinematics,
) -> Callable[[np.ndarray, np.ndarray], list[tuple[float, float]]]:
    """Compiled ``(value, scale)`` of each configuration factor (see
    :func:`~mecatrail.analysis.factors.scale`)."""
    q = list(kinematics.coordinates)
    p = list(kinematics.constraints.parameter_symbols)
    compiled = []
    for factor in _configuration(kinematics):
        value = sp.lambdify([q, p], factor.expr, modules="math", docstring_limit=0)
        size = sp.lambdify([q, p], scale(factor.expr), modules="math", docstring_limit=0)
        compiled.append((value, size))

    def evaluate(qv: np.ndarray, pv: np.ndarray) -> list[tuple[float, float]]:
        ql, pl = list(map(float, qv)), list(map(float, pv))
        return [(float(v(ql, pl)), float(s(ql, pl))) for v, s in compiled]

    return evaluate


def closest(
    kinematics: Kinematics, state: Mapping[str, float] | Sequence[float] | np.ndarray
) -> tuple[str, float] | None:
    """The configuration factor nearest to vanishing at ``state`` and its relative size
    (value over :func:`factor_scale`), or ``None`` without configuration factors.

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
    return scale(factor)
