"""The ``math`` names generated code may use (:mod:`mecatrail.numeric.printer` prints
them), known without SymPy to whatever runs that code over NumPy arrays."""

from __future__ import annotations

#: ``math`` names the generated source may use.
MATH_NAMES = (
    "acos", "asin", "atan", "atan2", "cos", "cosh", "exp", "log", "sin", "sinh", "sqrt", "tan",
    "tanh", "pi", "e",
)  # fmt: skip

#: NumPy's name for each of :data:`MATH_NAMES` that NumPy spells differently.
NUMPY_SPELLING = {"acos": "arccos", "asin": "arcsin", "atan": "arctan", "atan2": "arctan2"}
