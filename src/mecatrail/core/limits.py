"""The ranges of values a train and a run may have (docs/trainfile.md), without SymPy, so the
compiled path checks its times without importing the derivation.

A length lies in [:data:`MIN_SIZE`, :data:`MAX_LENGTH`] m (1e-15 m to 1e15 m), an angle is
0 or of size in [:data:`MIN_SIZE`, :data:`MAX_ANGLE`] rad, a dimensionless value 0 or of
size in [:data:`MIN_SIZE`, :data:`MAX_LENGTH`]. Values beyond them are typos, not trains
(``R_C = 1e308`` overflowed the rank decisions and was reported as a wrong count of degrees
of freedom). An end time lies in [0, :data:`MAX_T_END`] s.
"""

from __future__ import annotations

from mecatrail.core.errors import MecatrailError

MIN_SIZE = 1e-15
"""The smallest size of a nonzero parameter value or length (SI)."""

MAX_LENGTH = 1e15
"""The largest length [m] (and dimensionless value)."""

MAX_ANGLE = 1e3
"""The largest size of an angle [rad]; beyond it a sine in doubles has lost its digits."""

MAX_T_END = 1e6
"""The largest end time of a simulation [s] (11.6 days)."""

MAX_DYNAMIC_CARTS = 10
"""The longest train whose dynamics are simulated and inverted [carts]
(:func:`~mecatrail.simulation.dynamic.forward.simulate_dynamics`,
:func:`~mecatrail.simulation.dynamic.inverse.inverse_dynamics`, ``mecatrail dynamics``,
``mecatrail torques``). Trains longer than :data:`MAX_SYMBOLIC_CARTS` use the per-link form
(:mod:`mecatrail.dynamics.perlink`), whose symbolic work is bounded per cart; the limit is
the length it is tested at (``tests/test_chain_dynamics.py``)."""

MAX_SYMBOLIC_CARTS = 3
"""The longest train whose equations of motion are derived whole, as symbolic expressions
[carts] (:func:`~mecatrail.dynamics.equations.derive_dynamics`, ``mecatrail equations
--dynamics``, the compiled dynamics backend): the whole-train projection on the composed
``G`` grows roughly geometrically with the carts (3 carts: 204 s; 5 did not finish in 240 s
on 2 cores). Longer trains get the per-link form, numbers per state, no printed equations."""


def check_dynamic_carts(carts: int, name: str, verb: str = "dynamics") -> None:
    """Refuse a train of more than :data:`MAX_DYNAMIC_CARTS` carts (``carts`` hitches,
    ``name`` the train's) with a :class:`MecatrailError` naming its length and the limit."""
    if carts > MAX_DYNAMIC_CARTS:
        raise MecatrailError(
            f"{verb}: train {name!r} has {carts} carts; the dynamics are simulated for "
            f"trains of at most {MAX_DYNAMIC_CARTS} carts (the length the per-link equations "
            "of motion are tested at; see docs/dynamics.md)",
            field="train",
            value=carts,
            allowed=f"at most {MAX_DYNAMIC_CARTS} carts",
        )


def check_symbolic_carts(carts: int, name: str, verb: str = "dynamics") -> None:
    """Refuse to derive the whole-train symbolic equations of motion of a train of more than
    :data:`MAX_SYMBOLIC_CARTS` carts with a :class:`MecatrailError` naming its length and
    the limit, rather than a derivation that does not end."""
    if carts > MAX_SYMBOLIC_CARTS:
        raise MecatrailError(
            f"{verb}: train {name!r} has {carts} carts; the symbolic equations of motion "
            f"are derived for trains of at most {MAX_SYMBOLIC_CARTS} carts (the whole-train "
            "projection grows too fast beyond; simulate_dynamics, inverse_dynamics, "
            f"'mecatrail dynamics' and 'mecatrail torques' work up to {MAX_DYNAMIC_CARTS} "
            "carts with the per-link form; see docs/dynamics.md)",
            field="train",
            value=carts,
            allowed=f"at most {MAX_SYMBOLIC_CARTS} carts",
        )
