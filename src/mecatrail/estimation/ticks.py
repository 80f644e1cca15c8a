r"""Encoder counts to wheel angles, every tick kept: counters are integers, and so is the
arithmetic on them.

A column of counts :math:`n_k` becomes the angle

.. math:: \varphi_k = \frac{2\pi}{N}\,(n_0 \bmod N) + \frac{2\pi}{N}\,(n_k - n_0),

that is, the first sample's angle within one revolution plus every tick counted since, with
:math:`N` ticks per revolution. :math:`n_k - n_0` is exact: the counts are read as integers
(``int64`` or ``uint64``) and differenced in integers; with ``wrap`` bits each difference is
taken modulo :math:`2^{\mathrm{bits}}` into :math:`[-2^{\mathrm{bits}-1}, 2^{\mathrm{bits}-1})`
(a counter that overflowed in between), also in integers, so a 64-bit counter near
:math:`2^{62}` loses no tick. Counts that come as floating-point numbers are exact only up to
:math:`2^{53}`; above that they are refused, never rounded silently. Fractional counts (an
interpolating encoder interface) are taken as they are, in floating point.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from mecatrail.core.errors import MecatrailError

#: Floating-point numbers hold every whole number up to this, and no further.
EXACT_FLOAT = 2**53


def counts_to_angles(
    values: np.ndarray, ticks_per_rev: float, wrap: int | None, where: str
) -> np.ndarray:
    """Wheel angles [rad] from the counts ``values`` (see the module docstring).

    ``where`` names the column for messages (``"log.csv: column 'fl' (phi1)"``).

    Raises
    ------
    MecatrailError
        For floating-point counts beyond :data:`EXACT_FLOAT`, or integer counts that span
        :math:`2^{63}` ticks or more without ``wrap``.
    """
    v = np.asarray(values)
    if v.size == 0:
        return np.zeros(0)
    if v.dtype.kind == "f":
        whole = bool(np.all(v == np.floor(v)))
        largest = float(np.abs(v).max())
        if largest > EXACT_FLOAT:
            raise MecatrailError(
                f"{where}: tick count {largest:.17g} is above 2**53 and stored as a "
                "floating-point number, which cannot hold every tick there; store the "
                "counter as whole numbers (int64 or uint64)",
                field="ticks",
                value=largest,
                allowed="integer counts, or floating-point counts up to 2**53",
            )
        if not whole:
            return _fractional(v, ticks_per_rev, wrap)
        v = v.astype(np.int64)
    counts, first = _integer_counts(v, wrap, where)
    scale = 2 * math.pi / ticks_per_rev
    return _within_turn(first, ticks_per_rev) * scale + counts * scale


def _integer_counts(v: np.ndarray, wrap: int | None, where: str) -> tuple[np.ndarray, int]:
    """Ticks since the first sample (``int64``, exact) and the first count (a Python int)."""
    # unsigned as it is; signed as its two's complement: arithmetic modulo 2**64 either way
    u = v.astype(np.uint64) if v.dtype.kind == "u" else v.astype(np.int64).view(np.uint64)
    first = int(v[0])
    if wrap is None:
        span = int(v.max()) - int(v.min())
        if span >= 2**63:
            raise MecatrailError(
                f"{where}: the counts span {span} ticks, 2**63 or more; a counter that "
                "overflows needs --wrap BITS",
                field="wrap",
                value=span,
                allowed="counts within 2**63 of each other, or a wrap width",
            )
        return (u - u[0]).view(np.int64), first  # exact: the true difference fits
    d = np.diff(u) & np.uint64(2**wrap - 1)  # each difference modulo 2**wrap
    if wrap == 64:
        steps = d.view(np.int64)  # [2**63, 2**64) -> negative, as two's complement does
    else:
        steps = d.astype(np.int64)
        over = d >= np.uint64(2 ** (wrap - 1))
        half = np.int64(2 ** (wrap - 1))
        steps[over] -= half  # subtract 2**wrap in two halves: 2**63 does not fit int64
        steps[over] -= half
    if float(np.abs(steps.astype(float)).sum()) >= 2.0**62:
        raise MecatrailError(
            f"{where}: the wrapped counts add up to 2**62 ticks or more; check --wrap",
            field="wrap",
            value=wrap,
        )
    return np.concatenate([np.zeros(1, dtype=np.int64), np.cumsum(steps)]), first


def _within_turn(first: int, ticks_per_rev: float) -> float:
    """``first mod N`` exactly (``N`` may be fractional: a float is a rational)."""
    if float(ticks_per_rev).is_integer():
        return float(first % int(ticks_per_rev))
    return float(Fraction(first) % Fraction(ticks_per_rev))


def _fractional(v: np.ndarray, ticks_per_rev: float, wrap: int | None) -> np.ndarray:
    """Fractional counts, in floating point (exact enough: below 2**53)."""
    steps = np.diff(v)
    if wrap is not None:
        modulus = 2.0**wrap  # no rounding of the steps that did not overflow
        steps = np.where(steps >= modulus / 2, steps - modulus, steps)
        steps = np.where(steps < -modulus / 2, steps + modulus, steps)
    counts = np.concatenate([[0.0], np.cumsum(steps)])
    scale = 2 * math.pi / ticks_per_rev
    return (float(v[0]) % ticks_per_rev) * scale + counts * scale
