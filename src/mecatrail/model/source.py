"""What the verbs accept as their first argument: a preset name, a train file (a path, as
``str`` or :class:`os.PathLike`), a :class:`Scenario` or a :class:`Train`, turned into a
scenario or a train by one function each (:func:`as_scenario`, :func:`as_train`).

A string is a preset name if it is one; else a train file if it looks like a path (it ends
in ``.toml``, has a suffix or a directory part, or names an existing file); anything else is
an unknown preset name (the message has a "did you mean" and the alternative of a file).
The train file is read by :func:`mecatrail.model.tomlreader.read`, in this layer.
"""

from __future__ import annotations

import os

from mecatrail.core.errors import MecatrailError
from mecatrail.model.catalogue import ALLOWED, train_file
from mecatrail.model.geometry import Train
from mecatrail.model.presets import preset
from mecatrail.model.scenario import Scenario
from mecatrail.model.tomlreader import read

Source = Train | Scenario | str | os.PathLike[str]


def as_scenario(source: Source, verb: str = "source") -> Scenario:
    """The scenario of a preset name, a train file, a scenario (itself) or a train (no
    example motion).

    Examples
    --------
    >>> as_scenario("four-mecanum").train.name
    'four-mecanum'

    Raises
    ------
    MecatrailError
        If ``source`` is none of these (the message names ``verb``; the error's field is
        ``source``), names no preset and no
        existing file, or the file is not a valid train file (its line and field named).
    """
    if isinstance(source, Scenario):
        return source
    if isinstance(source, Train):
        return Scenario(source)
    if isinstance(source, str | os.PathLike):
        path = train_file(source, verb)
        if path is not None:
            return read(path)
        try:
            return preset(str(source))
        except MecatrailError as exc:
            raise MecatrailError(
                f"{verb}: {exc}; or give a train file (.toml)", field="source", value=source,
                allowed=ALLOWED,
            ) from None  # fmt: skip
    raise MecatrailError(
        f"{verb}: {_show(source)} is not {ALLOWED}",
        field="source",
        value=_show(source),
        allowed=ALLOWED,
    )


def as_train(source: Source, verb: str = "source") -> Train:
    """The train of a preset name, a train file, a scenario or a train (itself)."""
    return source if isinstance(source, Train) else as_scenario(source, verb).train


def _show(value: object) -> str:
    """``value`` for a message: its type and a short repr."""
    text = repr(value)
    return f"{type(value).__name__} {text[:40] + '...' if len(text) > 40 else text}"
