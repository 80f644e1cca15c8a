"""The ``reduce`` switch of the simulators, checked once for all of them."""

from __future__ import annotations

import numpy as np

from mecatrail.core.errors import MecatrailError


def check_reduce(value: object, *, none: bool = True, field: str = "reduce") -> bool | None:
    """``value`` as the ``reduce`` switch (or another called ``field``): ``True``, ``False``
    (or ``None`` when ``none``).

    Raises
    ------
    MecatrailError
        For anything else (``"no"``, ``1``): a string or a number is not read as a switch.
    """
    if value is None and none:
        return None
    if isinstance(value, bool | np.bool_):
        return bool(value)
    allowed = "True, False or None" if none else "True or False"
    raise MecatrailError(
        f"{field}: {value!r} is not {allowed}", field=field, value=value, allowed=allowed
    )
