"""Singular configurations as integration events: a run of :func:`~mecatrail.simulation.
simulator.simulate` stops where a configuration factor of :math:`G` (a denominator,
:mod:`mecatrail.analysis.singular`) nearly vanishes, and names it."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mecatrail.analysis.chain.factors import singularities_of
from mecatrail.analysis.singular import factor_scale
from mecatrail.numeric.printer import compile_expressions
from mecatrail.simulation.request import Request

#: A run stops where a singular factor's relative size falls below this.
NEAR = 1e-4


def singular_events(
    request: Request, state: Callable[[Request, float, np.ndarray], np.ndarray]
) -> tuple[list[str], list[Callable[[float, np.ndarray], float]]]:
    r"""One terminal event per configuration factor :math:`f` of :math:`G`: its relative
    size :math:`|f(q)| / s(q)` (:func:`~mecatrail.analysis.singular.factor_scale`) falling
    through :data:`NEAR`. Where :math:`G` blows up (a rate like :math:`\tan\psi`) the
    solution cannot be continued to the crossing itself, so the run stops this close to it.
    """
    kin = request.kinematics
    factors = singularities_of(kin).configuration
    if not factors:
        return [], []
    exprs = [f.expr for f in factors] + [factor_scale(f.expr) for f in factors]
    values = compile_expressions(
        exprs,
        {"q": kin.coordinates, "p": kin.constraints.parameter_symbols},
        f"singular factors of {request.train.name or 'train'}",
    )
    n = len(factors)

    def event_of(k: int) -> Callable[[float, np.ndarray], float]:
        def event(t: float, y: np.ndarray) -> float:
            v = values(state(request, t, y), request.p)
            return float(abs(v[k]) / max(abs(v[n + k]), 1e-300) - NEAR)

        event.terminal = True  # type: ignore[attr-defined]
        event.direction = -1  # type: ignore[attr-defined]
        return event

    return [str(f) for f in factors], [event_of(k) for k in range(n)]
