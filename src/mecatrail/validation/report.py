"""The result of :func:`mecatrail.validate`: one comparison per motion, as a table, as JSON
and as figures.

A :class:`Validation` holds the :class:`~mecatrail.validation.compare.Comparison` of each
motion run, in order, and behaves as their sequence (``len``, indexing, iteration), which is
what ``validate`` returned before it had a result object. The JSON report is
``{"comparisons": [...]}``, each entry
:meth:`~mecatrail.validation.compare.Comparison.to_dict`; ``mecatrail validate --output``
writes the same text. The figures are drawn by :mod:`mecatrail.present.comparison`.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mecatrail.core.errors import MecatrailError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from mecatrail.validation.compare import Comparison


@dataclass(frozen=True, eq=False)
class Validation:
    """The comparisons of one validation, one per motion (see the module docstring).

    Attributes
    ----------
    comparisons
        The ideal and the contact model along each motion, in the order they ran.
    """

    comparisons: tuple[Comparison, ...]

    def __len__(self) -> int:
        return len(self.comparisons)

    def __iter__(self) -> Iterator[Comparison]:
        return iter(self.comparisons)

    def __getitem__(self, index: int) -> Comparison:
        return self.comparisons[index]

    def comparison(self, motion: str) -> Comparison:
        """The comparison along the motion named ``motion`` (``"sideways"``)."""
        for c in self.comparisons:
            if c.motion.name == motion:
                return c
        raise MecatrailError(
            f"comparison: no motion {motion!r} was run",
            field="motion",
            value=motion,
            allowed=", ".join(c.motion.name for c in self.comparisons),
        )

    def table(self) -> str:
        """The text table of each motion (:meth:`Comparison.table`), a blank line apart."""
        return "\n\n".join(c.table() for c in self.comparisons)

    def to_dict(self) -> dict[str, Any]:
        """The report as plain data: ``{"comparisons": [...]}``."""
        return {"comparisons": [c.to_dict() for c in self.comparisons]}

    def to_json(self, path: str | Path | None = None) -> str:
        """The report as JSON text (:meth:`to_dict`; no NaN, which JSON lacks).

        Parameters
        ----------
        path
            Where to write it as well (``None``: only return it).
        """
        text = json.dumps(self.to_dict(), indent=1, allow_nan=False)
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    def plot(self, directory: str | Path | None = None) -> dict[str, Figure]:
        """Two figures per motion, by file name: ``<train>-<motion>-path.png`` (both runs
        from above) and ``<train>-<motion>-time.png`` (the compared angles and every
        deviation against time); see :func:`mecatrail.present.comparison.figures`.

        Parameters
        ----------
        directory
            Where to write them as well (created if missing; ``None``: only return them).
        """
        from mecatrail.present.comparison import figures, save

        drawn: dict[str, Figure] = {}
        for c in self.comparisons:
            drawn.update(figures(c))
        if directory is not None:
            save(drawn, directory)
        return drawn
