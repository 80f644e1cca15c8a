r"""The slip and consistency report: per sample interval, the residual of every constraint the
log over-determines, in physical units, with a summary and the intervals that pass a
threshold.

The residuals come from :mod:`mecatrail.estimation.odometry`:

* **lead rows** -- :math:`r = A\nu - b` of the lead body's wheel rows for the least-squares
  twist (:meth:`~mecatrail.analysis.body.BodyMap.twist`) [m/s]: for four Mecanum wheels
  the fourth wheel's relation; zero for a body its wheels determine exactly;
* **gyro** -- the heading rate the wheels give minus the gyro's [rad/s];
* **trailer rows** -- a trailer's wheel rows for its constant-twist increment between
  samples (:func:`~mecatrail.estimation.se2.relative`) [m/s]: its no-lateral-slip rows when
  the hitch angles are logged, its rolling rows when its wheel angles are logged.

An interval is *flagged* when any residual's magnitude passes its threshold (m/s or
rad/s); each residual has its own (the defaults follow from the sensors' resolution:
:mod:`~mecatrail.estimation.thresholds`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


@dataclass(frozen=True, eq=False)
class Residual:
    """One residual along the log.

    Attributes
    ----------
    name
        What it checks (``"wheel phi1: rolling along the roller axis"``, ``"gyro psi_dot"``).
    values
        One value per sample interval.
    unit
        ``"m/s"`` or ``"rad/s"``.
    threshold
        The magnitude that flags an interval.
    """

    name: str
    values: np.ndarray
    unit: str
    threshold: float

    def summary(self, t: np.ndarray) -> dict[str, Any]:
        """RMS, largest magnitude, when, and how many intervals pass the threshold."""
        if self.values.size == 0:
            return {"unit": self.unit, "rms": 0.0, "max": 0.0, "t_max": None, "flagged": 0}
        k = int(np.argmax(np.abs(self.values)))
        return {
            "unit": self.unit,
            "rms": float(np.sqrt(np.mean(self.values**2))),
            "max": float(np.abs(self.values[k])),
            "t_max": float(t[k]),
            "threshold": self.threshold,
            "flagged": int(np.count_nonzero(np.abs(self.values) > self.threshold)),
        }


@dataclass(frozen=True, eq=False)
class SlipReport:
    """Residuals of the over-determined constraints along a log.

    Attributes
    ----------
    t
        Start time of each sample interval [s].
    t_end
        End time of each sample interval [s].
    residuals
        The residuals (:class:`Residual`).
    skipped
        Rows of the log dropped by ``skip_bad_rows``.
    method
        The integration scheme (``exact`` or ``euler``).
    info
        How the thresholds were chosen (``lead_threshold``, ``trailer_threshold``: "given"
        or the rule that set them) and the median sample interval [s].
    """

    t: np.ndarray
    t_end: np.ndarray
    residuals: tuple[Residual, ...] = ()
    skipped: int = 0
    method: str = "exact"
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def flags(self) -> np.ndarray:
        """Per interval: whether any residual passes its threshold."""
        flagged = np.zeros(self.t.size, dtype=bool)
        for r in self.residuals:
            flagged |= np.abs(r.values) > r.threshold
        return flagged

    def intervals(self) -> list[tuple[float, float]]:
        """The flagged stretches as ``(start, end)`` times [s]."""
        flags = self.flags.astype(np.int8)
        edges = np.diff(np.concatenate([[0], flags, [0]]))
        starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        return [
            (float(self.t[a]), float(self.t_end[b - 1])) for a, b in zip(starts, ends, strict=True)
        ]

    def __getitem__(self, name: str) -> Residual:
        for r in self.residuals:
            if r.name == name:
                return r
        raise KeyError(name)

    def summary(self) -> dict[str, Any]:
        """Everything as plain data: per residual RMS, max and when; the flagged stretches."""
        return {
            "method": self.method,
            "samples": int(self.t.size + 1),
            "skipped_rows": self.skipped,
            "flagged_intervals": int(np.count_nonzero(self.flags)),
            "flagged": [{"start": a, "end": b} for a, b in self.intervals()],
            "residuals": {r.name: r.summary(self.t) for r in self.residuals},
            **{k: v for k, v in self.info.items() if isinstance(v, str | int | float)},
        }

    def to_json(self, path: str | Path | None = None) -> str:
        """:meth:`summary` as JSON, written to ``path`` when given."""
        text = json.dumps(self.summary(), indent=1)
        if path is not None:
            Path(path).write_text(text)
        return text

    def text(self, stretches: int = 10, more: str = "see summary()") -> str:
        """A few lines for a terminal: per residual its RMS, largest value, threshold and
        flagged intervals; the first ``stretches`` flagged stretches, and how many more
        (``... and 281 more stretches, <more>``)."""
        lines = [
            f"odometry ({self.method}): {self.t.size + 1} samples, "
            f"{np.count_nonzero(self.flags)} intervals flagged"
            + (f", {self.skipped} bad rows skipped" if self.skipped else "")
        ]
        for r in self.residuals:
            s = r.summary(self.t)
            when = f" at t = {s['t_max']:.6g} s" if s["t_max"] is not None else ""
            lines.append(
                f"  {r.name}: rms {s['rms']:.3g} {r.unit}, max {s['max']:.3g} {r.unit}{when} "
                f"(threshold {r.threshold:.3g} {r.unit}, {s['flagged']} flagged)"
            )
        found = self.intervals()
        for a, b in found[:stretches]:
            lines.append(f"  flagged: {a:.6g} s to {b:.6g} s")
        if len(found) > stretches:
            lines.append(f"  ... and {len(found) - stretches} more stretches, {more}")
        return "\n".join(lines)
