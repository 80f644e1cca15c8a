"""The result of a simulation: times, every generalized coordinate and every rate, by name."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mecatrail.core.errors import MecatrailError, unknown_name
from mecatrail.core.symbols import DOT
from mecatrail.formats.csvwriter import csv_text
from mecatrail.formats.writer import json_text
from mecatrail.model.geometry import Train

#: Extra columns of a table ``mecatrail follow`` writes, after the rates: the reference path
#: (read back as such by :mod:`mecatrail.io.readback`).
REFERENCE_COLUMNS = ("x_ref", "y_ref")

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Trajectory:
    r"""Sampled motion of a train: :math:`q(t_k)` and :math:`\dot q(t_k) = G(q(t_k))\,u(t_k)`.

    Attributes
    ----------
    train
        The train that moved (geometry and parameter values).
    t
        Sample times [s], shape ``(N,)``.
    q
        Generalized coordinates, shape ``(N, n)``, columns in ``train.coordinates`` order
        [m, rad].
    qdot
        Generalized velocities, shape ``(N, n)``, columns in ``train.rates`` order
        [m/s, rad/s].
    independent
        Names of the velocities that drove the motion (inputs or prescribed rates).
    info
        How it was computed: integrator, tolerances, number of right-hand-side calls.
    reference
        The reference of the followed point at the sample times, shape ``(N, 2)`` [m] (the
        columns ``x_ref``, ``y_ref`` of every table written), or ``None``: a trajectory of
        :func:`~mecatrail.motion.follow.follow` has one.

    Examples
    --------
    >>> from mecatrail.simulation.simulator import simulate
    >>> traj = simulate("two-mecanum-trailer", t_end=1.0, dt=0.5)
    >>> traj["alpha"].shape, traj.columns[:3]
    ((3,), ('t', 'x_C', 'y_C'))
    """

    train: Train
    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    independent: tuple[str, ...] = ()
    info: dict[str, Any] = field(default_factory=dict)
    reference: np.ndarray | None = field(default=None, kw_only=True)

    def __post_init__(self) -> None:
        t, q, qdot = _frozen(self.t), _frozen(self.q), _frozen(self.qdot)
        n = len(self.train.coordinates)
        if t.ndim != 1 or q.shape != (t.size, n) or qdot.shape != (t.size, n):
            raise MecatrailError(
                f"trajectory: shapes t {t.shape}, q {q.shape}, qdot {qdot.shape} do not fit "
                f"{t.size} samples of {n} coordinates"
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "qdot", qdot)
        if self.reference is not None:
            reference = _frozen(self.reference)
            if reference.shape != (t.size, 2) or not np.all(np.isfinite(reference)):
                raise MecatrailError(
                    f"trajectory: the reference has shape {reference.shape}, not "
                    f"({t.size}, 2) finite values (x_ref, y_ref at each sample)",
                    field="reference",
                    value=reference.shape,
                    allowed=f"({t.size}, 2) finite values",
                )
            object.__setattr__(self, "reference", reference)

    # -- access ------------------------------------------------------------------------
    @property
    def coordinates(self) -> tuple[str, ...]:
        """Coordinate names, in column order."""
        return self.train.coordinates

    @property
    def rates(self) -> tuple[str, ...]:
        """Rate names (``_dot`` suffix), in column order."""
        return self.train.rates

    @property
    def columns(self) -> tuple[str, ...]:
        """``t``, then every coordinate, then every rate."""
        return ("t", *self.coordinates, *self.rates)

    @property
    def table_columns(self) -> tuple[str, ...]:
        """The columns of a table written (:meth:`to_csv`, :meth:`to_json`):
        :attr:`columns`, then ``x_ref``, ``y_ref`` when there is a :attr:`reference`."""
        extra = REFERENCE_COLUMNS if self.reference is not None else ()
        return (*self.columns, *extra)

    @property
    def headings(self) -> dict[str, np.ndarray]:
        r"""Every body's heading by name; a trailer's is derived (eq. 24,
        :math:`\chi = \psi + \alpha`, summed along the train)."""
        train = self.train
        result: dict[str, np.ndarray] = {}
        heading = self[train.bodies[0].heading]
        result[train.bodies[0].heading] = heading
        for body, hitch in zip(train.bodies[1:], train.hitches, strict=True):
            heading = heading + self[hitch.angle]
            result[body.heading] = heading
        return result

    def __getitem__(self, name: str) -> np.ndarray:
        """The samples of ``name``: ``t``, a coordinate, a rate, or a trailer heading
        (``chi``)."""
        if name == "t":
            return self.t
        if name in self.coordinates:
            return self.q[:, self.coordinates.index(name)]
        if name in self.rates:
            return self.qdot[:, self.rates.index(name)]
        if name in self.train.derived_angles:
            return self.headings[name]
        if name in REFERENCE_COLUMNS and self.reference is not None:
            return self.reference[:, REFERENCE_COLUMNS.index(name)]
        known = [*self.table_columns, *self.train.derived_angles]
        raise unknown_name("trajectory column", name, known)

    def table(self) -> np.ndarray:
        """Every column of :attr:`table_columns` side by side, shape ``(N, columns)``."""
        return np.column_stack([self[name] for name in self.table_columns])

    def at(self, k: int) -> dict[str, float]:
        """Coordinates at sample ``k`` by name (``-1``: the end state)."""
        return {name: float(v) for name, v in zip(self.coordinates, self.q[k], strict=True)}

    def is_linear(self, name: str) -> bool:
        """Whether ``name`` (a coordinate or rate) is a position [m] rather than an angle."""
        base = name[: -len(DOT)] if name.endswith(DOT) else name
        return any(base in body.position for body in self.train.bodies)

    # -- export ------------------------------------------------------------------------
    def to_csv(self, path: str | Path | None = None) -> str:
        """The samples as CSV (header: :attr:`table_columns`; shortest round-trip decimals,
        lossless: the one spelling of :mod:`mecatrail.formats.csvwriter`).

        Written to ``path`` when given; the text is returned either way.
        """
        text = csv_text({name: self[name] for name in self.table_columns})
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    def to_json(self, path: str | Path | None = None) -> str:
        """The samples as JSON: ``{"train", "independent", "info", "columns": {name: [...]}}``
        (:func:`mecatrail.formats.writer.json_text`).

        Written to ``path`` when given; the text is returned either way.
        """
        top = {
            "train": self.train.name,
            "parameters": self.train.parameter_values,
            "independent": list(self.independent),
            "info": {k: v for k, v in self.info.items() if isinstance(v, str | int | float)},
        }
        text = json_text({name: self[name] for name in self.table_columns}, top)
        if path is not None:
            Path(path).write_text(text, encoding="utf-8")
        return text

    def to_pandas(self) -> Any:
        """The samples as a :class:`pandas.DataFrame` indexed by ``t`` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - depends on the environment
            raise MecatrailError(
                "to_pandas needs pandas, which is not installed (pip install pandas); "
                "to_csv() and to_json() work without it"
            ) from None
        frame = pd.DataFrame(self.table()[:, 1:], columns=self.table_columns[1:], index=self.t)
        frame.index.name = "t"
        return frame

    def plot(self, names: list[str] | None = None, ax: Axes | None = None) -> Axes:
        """Plot ``names`` against time (default: the coordinates); see
        :func:`mecatrail.present.plotting.plot_trajectory`."""
        from mecatrail.present.plotting import plot_trajectory

        return plot_trajectory(self, names, ax)

    def view(self, **options: Any) -> Any:
        """The interactive viewer of this trajectory (a
        :class:`mecatrail.present.viewer.Page`: shown inline in Jupyter, ``.save(path)``
        writes it); ``options`` are those of :func:`mecatrail.present.viewer.render`."""
        from mecatrail.present.viewer import view

        return view(self, **options)

    def _repr_html_(self) -> str:
        """Jupyter shows a trajectory as the viewer, in an ``<iframe srcdoc>`` (a run longer
        than :data:`mecatrail.present.viewer.NOTEBOOK_SAMPLES` samples is thinned evenly)."""
        from mecatrail.present.viewer import NOTEBOOK_SAMPLES, embed

        return embed(self, max_samples=NOTEBOOK_SAMPLES)
