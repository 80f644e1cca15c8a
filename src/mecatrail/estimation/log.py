r"""Logs of wheel angles, hitch angles and heading: read, converted to radians, checked.

A log is a table with a column ``t`` [s] and one column per logged coordinate, named as the
train names them: the lead body's wheel angles (``phi1`` ... , all required), optionally its
heading from a gyro (``psi``), hitch angles (``alpha``, ``alpha2`` ...) and trailer wheel
angles (``theta1`` ...). Other columns are ignored. Options adapt a log to these names and
units (:class:`LogOptions`): a map from the log's own column names, encoder ticks per
revolution (counters read as integers, every tick kept: :mod:`~mecatrail.estimation.ticks`),
counters of ``wrap`` bits that overflow (each difference taken modulo
:math:`2^{\mathrm{bits}}`, in integers), encoders that count backwards.
Headings are unwrapped (a step larger than :math:`\pi` is a turn through :math:`\pm\pi`).

The checks refuse what cannot be replayed honestly and name the row and column: bad cells,
times that do not increase, a gap longer than ``max_gap``, a wheel angle that jumps further
than ``max_wheel_rate`` allows in one sample. With ``skip_bad_rows`` the rows with a bad
cell, a time that does not increase or a jump are dropped instead, and counted; a gap is
never bridged. Nothing is interpolated.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation.checks import check_gaps, check_steps, plain
from mecatrail.estimation.table import RawTable, read_file
from mecatrail.estimation.ticks import counts_to_angles
from mecatrail.formats.cells import BadCell
from mecatrail.model.geometry import Train


@dataclass(frozen=True)
class LogOptions:
    """How to read a log.

    Attributes
    ----------
    columns
        Coordinate name -> the log's column name (``{"phi1": "fl_enc"}``).
    ticks_per_rev
        Wheel angle columns count encoder ticks, this many per revolution.
    wrap
        Tick counters overflow after this many bits, 2 to 64 (needs ``ticks_per_rev``).
    flip
        Coordinates whose sign is reversed (an encoder counting backwards).
    max_gap
        Longest allowed interval between samples [s].
    max_wheel_rate
        Fastest a wheel can turn [rad/s]; a larger jump in one sample is an error.
    skip_bad_rows
        Drop bad rows (counted in :attr:`Log.skipped`) instead of refusing the log.
    topic, imu_topic, joints
        For ROS bags: the ``sensor_msgs/JointState`` topic, the ``sensor_msgs/Imu`` topic
        (heading), and coordinate name -> joint name.
    """

    columns: Mapping[str, str] = field(default_factory=dict)
    ticks_per_rev: float | None = None
    wrap: int | None = None
    flip: tuple[str, ...] = ()
    max_gap: float = 0.5
    max_wheel_rate: float = 200.0
    skip_bad_rows: bool = False
    topic: str = "/joint_states"
    imu_topic: str | None = None
    joints: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, value, low in (
            ("ticks_per_rev", self.ticks_per_rev, 0.0),
            ("max_gap", self.max_gap, 0.0),
            ("max_wheel_rate", self.max_wheel_rate, 0.0),
        ):
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise MecatrailError(
                    f"{name}: {plain(value)} is not a number", field=name, value=value
                )
            if not (math.isfinite(value) and value > low):
                raise MecatrailError(
                    f"{name}: {plain(value)} must be a positive number",
                    field=name,
                    value=value,
                    allowed="a positive number",
                )
        if self.wrap is not None:
            if isinstance(self.wrap, bool) or not isinstance(self.wrap, int):
                raise MecatrailError(f"wrap: {self.wrap!r} is not a whole number of bits")
            if not 2 <= self.wrap <= 64:
                raise MecatrailError(
                    f"wrap: {self.wrap} bits is not in 2 to 64", field="wrap", value=self.wrap
                )
            if self.ticks_per_rev is None:
                raise MecatrailError(
                    "wrap: counters that overflow count ticks; give ticks_per_rev too",
                    field="wrap",
                    value=self.wrap,
                    allowed="with ticks_per_rev",
                )
        object.__setattr__(self, "flip", tuple(self.flip))


@dataclass(frozen=True, eq=False)
class Log:
    """A checked log in the train's names and SI units.

    Attributes
    ----------
    t
        Sample times [s], increasing.
    values
        Coordinate name -> samples [rad]: the lead wheels always; ``psi``, hitch angles and
        trailer wheels where logged.
    source
        Where it came from.
    skipped
        Rows dropped by ``skip_bad_rows``.
    ticks_per_rev
        The encoders' ticks per revolution where the wheel angles were read as counts (the
        slip report's default thresholds follow from it), else ``None``.
    """

    t: np.ndarray
    values: dict[str, np.ndarray]
    source: str = ""
    skipped: int = 0
    ticks_per_rev: float | None = None

    def __contains__(self, name: str) -> bool:
        return name in self.values

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]


def log_columns(train: Train) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The coordinates a log must hold (lead wheels) and those it may hold."""
    lead = train.bodies[0]
    required = tuple(w.name for w in lead.wheels)
    optional = (lead.heading, *(h.angle for h in train.hitches))
    optional += tuple(w.name for body in train.bodies[1:] for w in body.wheels)
    return required, optional


def read_log(path: str | Path, train: Train, options: LogOptions | None = None) -> Log:
    """Read and check the log at ``path`` for ``train``: CSV (``.csv``, or any text file),
    JSON, Parquet (``.parquet``), or a ROS 1 / ROS 2 bag (``.bag``, ``.mcap``, a bag
    directory)."""
    options = options or LogOptions()
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".bag", ".mcap", ".db3") or p.is_dir():
        from mecatrail.estimation.bag import imu_column, read_bag

        raw = read_bag(p, train, options)
        mapped = {**options.joints, **options.columns}
        if options.imu_topic is not None:
            mapped.setdefault(train.bodies[0].heading, imu_column(options.imu_topic))
        options = replace(options, columns=mapped)
    else:
        raw = read_file(p)
    return check_log(raw, train, options)


def from_table(
    columns: Mapping[str, object], train: Train, options: LogOptions | None = None
) -> Log:
    """A checked log from arrays by column name (``{"t": ..., "phi1": ...}``)."""
    arrays: dict[str, np.ndarray] = {}
    for name, values in columns.items():
        try:
            arrays[str(name)] = _column(values)
        except (TypeError, ValueError, OverflowError):
            raise MecatrailError(
                f"log column {name!r}: not an array of numbers", field=str(name)
            ) from None
    lengths = {len(v) for v in arrays.values()}
    if len(lengths) > 1:
        raise MecatrailError(f"log: columns have different lengths {sorted(lengths)}")
    problems = []
    for name, v in arrays.items():
        for i in np.flatnonzero(~np.isfinite(v))[:100].tolist():
            problems.append(BadCell(i, name, "nan" if np.isnan(v[i]) else "inf"))
    problems.sort(key=lambda p: p.row)
    return check_log(RawTable("log", arrays, tuple(problems)), train, options or LogOptions())


def _looks_like_time(column: str) -> bool:
    """``time``, ``timestamp``, ``stamp_ns``, ``T [s]``, ``secs``, ...: a column named as
    times usually are."""
    key = re.sub("[^a-z]", "", column.lower())
    return "time" in key or "stamp" in key or key in ("t", "ts", "tsec", "sec", "secs", "seconds")


def _suggest(name: str, unmapped: list[str]) -> str:
    """How to map a missing column: the log's column that looks like the times, if one does
    (``map it: --column t=time``), else the form of the option."""
    if name == "t":
        for column in unmapped:
            if _looks_like_time(column):
                return f"if {column!r} holds the times [s], map it: --column t={column}"
    return f"map the log's column to it: --column {name}=COLUMN"


def _column(values: object) -> np.ndarray:
    """A column as a flat array: integers stay integers (``int64``, or ``uint64`` beyond
    it: tick counters, exactly), anything else becomes ``float64``."""
    array = np.asarray(values)
    if array.dtype.kind == "u":
        return array.astype(np.uint64).reshape(-1)
    if array.dtype.kind == "i":
        return array.astype(np.int64).reshape(-1)
    if isinstance(values, list | tuple):
        whole = bool(values) and all(
            isinstance(v, int | np.integer) and not isinstance(v, bool) for v in values
        )
        if whole and all(0 <= int(v) < 2**64 for v in values):
            # Python ints beyond int64, which NumPy would have turned into floats
            return np.array([int(v) for v in values], dtype=np.uint64)
    return np.array(values, dtype=float).reshape(-1)


def check_log(raw: RawTable, train: Train, options: LogOptions) -> Log:
    """Map, convert and check a raw table (see the module's description)."""
    source = raw.source
    required, optional = log_columns(train)
    known = set(required) | set(optional)
    for name in options.columns:
        if name not in known and name != "t":
            raise MecatrailError(
                f"column map: {name!r} is not a coordinate a log can hold "
                f"({', '.join(['t', *required, *optional])})",
                field="columns",
                value=name,
                allowed=", ".join(["t", *required, *optional]),
            )
    for name in options.flip:
        if name not in known:
            raise MecatrailError(
                f"flip: {name!r} is not a logged coordinate ({', '.join([*required, *optional])})",
                field="flip",
                value=name,
            )
    column_of = {n: options.columns.get(n, n) for n in ("t", *required, *optional)}
    available = ", ".join(raw.columns) or "none"
    for name in ("t", *required):
        if column_of[name] not in raw.columns:
            what = "times" if name == "t" else "a wheel angle of the lead body"
            mapped = f" (mapped to {column_of[name]!r})" if column_of[name] != name else ""
            raise MecatrailError(
                f"{source}: no column {name!r}{mapped}, {what}; the log has: {available}; "
                + _suggest(name, [c for c in raw.columns if c not in column_of.values()]),
                field=name,
                allowed="a column for t and for every wheel of the lead body",
                source=source,
            )
    names = ["t", *required, *(n for n in optional if column_of[n] in raw.columns)]
    wheels = {w.name for w in train.wheels}

    def label(name: str) -> str:
        """``'fr_ticks' (phi2)`` for a coordinate read from another column, else ``'phi2'``."""
        column = column_of[name]
        return repr(column) if column == name else f"{column!r} ({name})"

    ticks = options.ticks_per_rev is not None
    # read-only views: every step below makes new arrays; counters stay integers
    data = {
        n: raw.columns[column_of[n]]
        if ticks and n in wheels
        else np.asarray(raw.columns[column_of[n]], dtype=float)
        for n in names
    }
    bad = np.zeros(raw.rows, dtype=bool)
    for problem in raw.problems:
        reads = any(column_of[n] == problem.column for n in names)
        if not reads:
            continue  # a column the replay does not read
        if not options.skip_bad_rows:
            coordinate = next(n for n in names if column_of[n] == problem.column)
            raise MecatrailError(
                f"{source}: {raw.where(problem.row + 1)}, column {label(coordinate)} "
                f"{problem.what}",
                field=problem.column,
                source=source,
                line=raw.line(problem.row + 1),
            )
        bad[problem.row] = True
    keep = np.flatnonzero(~bad)
    rows = keep + 1  # 1-based data rows, for messages
    if bad.any():
        data = {n: v[keep] for n, v in data.items()}
    for name in names[1:]:
        v = data[name]
        if name in wheels and options.ticks_per_rev is not None:
            where = f"{source}: column {label(name)}"
            v = counts_to_angles(v, options.ticks_per_rev, options.wrap, where)
        if name not in wheels:
            v = np.unwrap(v) if v.size else v
        if name in options.flip:
            v = -v
        data[name] = v
    keep_rows = check_steps(data, rows, raw, options, [n for n in names if n in wheels], label)
    skipped = int(bad.sum()) + (len(rows) - len(keep_rows))
    if len(keep_rows) != len(rows):
        index = np.searchsorted(rows, keep_rows)
        data = {n: v[index] for n, v in data.items()}
        rows = keep_rows
    if data["t"].size < 2:
        raise MecatrailError(
            f"{source}: has {data['t'].size} usable rows; odometry needs at least 2",
            field="t",
            source=source,
        )
    check_gaps(data["t"], rows, raw, options, label)
    t = data.pop("t")
    return Log(t, data, source, skipped, options.ticks_per_rev)
