"""The names of the presets (:mod:`mecatrail.model.presets`), known without building any
preset or importing SymPy: the command line lists them and tells a preset from a file
(:func:`train_file`, the one rule every verb uses, :mod:`mecatrail.model.source`)."""

from __future__ import annotations

import os
from pathlib import Path

from mecatrail.core.errors import MecatrailError

#: Every preset's name, in the order the presets list them.
PRESET_NAMES = (
    "four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer", "four-mecanum",
    "two-mecanum", "differential",
)  # fmt: skip

#: What a source may be, for messages.
ALLOWED = "a preset name, a train file (.toml, str or Path), a Scenario or a Train"


def train_file(source: str | os.PathLike[str], verb: str = "source") -> Path | None:
    """The path of a train-file source (checked to be an existing file), ``None`` for a
    string that is a preset name or does not look like a path.

    Raises
    ------
    MecatrailError
        If ``source`` looks like a path (or is one) but names no existing file (the
        message names ``verb``, the error's field is ``source``).
    """
    if isinstance(source, str):
        if source in PRESET_NAMES:
            return None
        path = Path(source)
        looks = source.endswith(".toml") or path.suffix or os.sep in source or "/" in source
        if not looks and not path.is_file():
            return None
    else:
        path = Path(source)
    if not path.exists():
        raise MecatrailError(
            f"{verb}: the train file {str(path)!r} does not exist", field="source",
            value=str(path), allowed=f"{ALLOWED}; a file must exist",
        )  # fmt: skip
    if not path.is_file():
        raise MecatrailError(
            f"{verb}: the train file {str(path)!r} is not a file", field="source",
            value=str(path), allowed=f"{ALLOWED}; a file must exist",
        )  # fmt: skip
    return path
