"""Checks of a batch's parameter rows: what :class:`~mecatrail.model.geometry.Train` checks
of one set of values, for every row at once, from the kernel's metadata alone (no SymPy).

The parameter-dependent roller angles and the parameter factors of :math:`G`'s denominators
come as one generated function ``checks(P)`` (:func:`mecatrail.numeric.kernel.checks_source`,
stored with the kernel), run here with NumPy's functions under the printer's ``math``
names (:func:`compile_checks`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.core.mathnames import MATH_NAMES, NUMPY_SPELLING

#: NumPy's functions under the names the code printer uses (``math``'s, and those of its
#: plain-Python namespace, :data:`mecatrail.numeric.printer.NAMESPACE`).
NUMPY_NAMES: dict[str, Any] = {
    name: getattr(np, NUMPY_SPELLING.get(name, name)) for name in MATH_NAMES
} | {"Abs": np.abs, "abs": np.abs, "E": np.e}

#: A parameter factor vanishes when ``|f(p)| <= _VANISH_TOL * s(p)`` (as
#: :func:`~mecatrail.analysis.factors.parameter_value`).
_VANISH_TOL = 1e-9


@lru_cache(maxsize=256)
def compile_checks(source: str) -> Callable[[np.ndarray], list[Any]]:
    """The function ``checks(P)`` of generated ``source``, over NumPy arrays (memoized)."""
    namespace = dict(NUMPY_NAMES)
    exec(compile(source, "<mecatrail checks>", "exec"), namespace)
    function: Callable[[np.ndarray], list[Any]] = namespace["checks"]
    return function


def check_rows(
    names: Sequence[str],
    values: np.ndarray,
    lengths: Sequence[str],
    roller_angles: Sequence[tuple[str, str]],
    angle_values: Sequence[Any],
) -> None:
    """Every row's lengths positive and roller angles in (-90 deg, 90 deg), as
    :class:`~mecatrail.model.geometry.Train` checks one set of values.

    ``lengths``: the names of the length parameters; ``roller_angles``: ``(wheel, angle as
    text)`` of each roller angle that depends on parameters, with ``angle_values`` its values
    per row (from ``checks``)."""
    for j, name in enumerate(names):
        if name in lengths and not (values[:, j] > 0).all():
            i = int(np.argmin(values[:, j] > 0))
            raise MecatrailError(
                f"parameter {name}: length {float(values[i, j])!r} m (row {i}) must be positive",
                field=f"parameters.{name}",
                value=float(values[i, j]),
                allowed="a positive length [m]",
            )
    for (wheel, text), angle in zip(roller_angles, angle_values, strict=True):
        row_values = np.broadcast_to(angle, (values.shape[0],))
        bad = ~(np.abs(row_values) < np.pi / 2)
        if bad.any():
            i = int(np.argmax(bad))
            raise MecatrailError(
                f"wheel {wheel}: roller_angle {text} = {row_values[i]:g} rad (row {i}) must "
                "lie in the open interval (-90 deg, 90 deg)",
                field=f"wheel {wheel}.roller_angle",
                value=float(row_values[i]),
                allowed="(-pi/2, pi/2)",
            )


def singular_rows(factor_values: Sequence[Any], scales: Sequence[Any], n: int) -> np.ndarray:
    r"""Rows where a parameter factor of :math:`G` vanishes:
    :math:`|f(p)| \le 10^{-9}\, s(p)` with :math:`s` the factor's scale
    (:func:`~mecatrail.analysis.singular.factor_scale`), so :math:`G` is undefined for every
    configuration (``l_C cos(delta) + rho sin(delta) = 0``); ``(n,)`` booleans from the
    factors' and scales' values per row (from ``checks``)."""
    bad = np.zeros(n, dtype=bool)
    for value, scale in zip(factor_values, scales, strict=True):
        f = np.broadcast_to(value, bad.shape)
        s = np.broadcast_to(scale, bad.shape)
        bad |= ~(np.abs(f) > _VANISH_TOL * np.maximum(s, 1e-300))
    return bad
