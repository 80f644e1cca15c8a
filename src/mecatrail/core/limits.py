"""The ranges of values a train and a run may have (docs/trainfile.md), without SymPy, so the
compiled path checks its times without importing the derivation.

A length lies in [:data:`MIN_SIZE`, :data:`MAX_LENGTH`] m (1e-15 m to 1e15 m), an angle is
0 or of size in [:data:`MIN_SIZE`, :data:`MAX_ANGLE`] rad, a dimensionless value 0 or of
size in [:data:`MIN_SIZE`, :data:`MAX_LENGTH`]. Values beyond them are typos, not trains
(``R_C = 1e308`` overflowed the rank decisions and was reported as a wrong count of degrees
of freedom). An end time lies in [0, :data:`MAX_T_END`] s.
"""

from __future__ import annotations

MIN_SIZE = 1e-15
"""The smallest size of a nonzero parameter value or length (SI)."""

MAX_LENGTH = 1e15
"""The largest length [m] (and dimensionless value)."""

MAX_ANGLE = 1e3
"""The largest size of an angle [rad]; beyond it a sine in doubles has lost its digits."""

MAX_T_END = 1e6
"""The largest end time of a simulation [s] (11.6 days)."""
