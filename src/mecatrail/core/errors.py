"""The package's own exception, which carries the place of the mistake as fields."""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Sequence


class MecatrailError(ValueError):
    """Bad input to mecatrail: names the field, the value given and what is allowed.

    A subclass of :class:`ValueError`, so ``except ValueError`` still catches it. The message
    is the one line the CLI prints; the keyword fields carry the same facts for programs
    (``None`` where they do not apply).

    Parameters
    ----------
    message
        The one line that says what is wrong (``str(err)``).

    Attributes
    ----------
    field
        What was wrong: a parameter, coordinate, option or file key (``"b_S"``,
        ``"bodies[1].wheels[0].radius"``).
    value
        The value given.
    allowed
        What would have been accepted, in words (``"a positive length"``).
    source, line, column
        For files: the file and the 1-based line and column of the field, where known.

    Examples
    --------
    >>> err = MecatrailError("b_S: -1 must be positive", field="b_S", value=-1)
    >>> err.field, err.value, str(err)
    ('b_S', -1, 'b_S: -1 must be positive')
    """

    def __init__(
        self,
        message: str,
        *,
        field: str | None = None,
        value: object = None,
        allowed: str | None = None,
        source: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        super().__init__(message)
        self.field = field
        self.value = value
        self.allowed = allowed
        self.source = source
        self.line = line
        self.column = column


def unknown_name(field: str, value: str, known: Iterable[str]) -> MecatrailError:
    """An error for a name that is not one of ``known``, with a "did you mean" for near misses."""
    choices = sorted(set(known))
    folded = [c for c in choices if c.lower() == value.lower()]
    close = folded or difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    allowed = ", ".join(choices) if len(choices) <= 24 else ", ".join(choices[:24]) + ", ..."
    return MecatrailError(
        f"{field}: unknown name {value!r}{hint} (known: {allowed})",
        field=field,
        value=value,
        allowed=allowed,
    )


def check_choice(field: str, value: object, allowed: Sequence[str]) -> None:
    """Raise the package's error naming ``field`` unless ``value`` is one of ``allowed``."""
    if value not in allowed:
        raise MecatrailError(
            f"{field}: {value!r} is not one of {', '.join(allowed)}", field=field, value=value,
            allowed=", ".join(allowed),
        )  # fmt: skip


class MecatrailWarning(UserWarning):
    """A result mecatrail returns but cannot vouch for in full (the message says why);
    filter with ``warnings.simplefilter("error", MecatrailWarning)`` to make it an error."""
