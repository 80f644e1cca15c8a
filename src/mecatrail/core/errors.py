"""The package's own exception."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class MecatrailError(ValueError):
    """Bad input to mecatrail: names the field, the value given and what is allowed.

    A subclass of :class:`ValueError`, so ``except ValueError`` still catches it.
    """


def unknown_name(field: str, value: str, known: Iterable[str]) -> MecatrailError:
    """An error for a name that is not one of ``known``, with a "did you mean" for near misses."""
    choices = sorted(set(known))
    folded = [c for c in choices if c.lower() == value.lower()]
    close = folded or difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    allowed = ", ".join(choices) if len(choices) <= 24 else ", ".join(choices[:24]) + ", ..."
    return MecatrailError(f"{field}: unknown name {value!r}{hint} (known: {allowed})")
