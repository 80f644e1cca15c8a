"""The names of the presets (:mod:`mecatrail.model.presets`), known without building any
preset or importing SymPy: the command line lists them and tells a preset from a file."""

from __future__ import annotations

#: Every preset's name, in the order the presets list them.
PRESET_NAMES = (
    "four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer", "four-mecanum",
    "two-mecanum", "differential",
)  # fmt: skip
