"""A run as an MCAP file for Foxglove: every body's frame at every sample, the outlines and
the paths, and every column as a plottable message.

Channels (topic: schema, encoding):

* ``/mecatrail/tf``: ``foxglove.FrameTransforms`` (protobuf), one message per sample with
  the frame of every body in ``world`` and of every wheel in its body
  (:mod:`mecatrail.export.frames`);
* ``/mecatrail/scene``: ``foxglove.SceneUpdate`` (protobuf), one message at the first
  sample: each body's outline in its frame, the path of every body and the reference path
  of a run that followed one (``x_ref``, ``y_ref``) in ``world``;
* ``/mecatrail/state``: ``mecatrail.State`` (JSON, with a JSON schema), one message per
  sample with ``t``, every coordinate, every rate, every trailer heading (``chi``) and every
  extra column of the table by name, so that Foxglove's plot panel finds
  ``/mecatrail/state.x_C``.

Log times: a sample at time ``t`` [s] is logged at ``start + round(t * 1e9)`` ns, ``start``
being the Unix time of ``t = 0`` in nanoseconds (default 0: ``t = 0`` is the Unix epoch, so
a log whose ``t`` is Unix time keeps its dates). A metadata record ``mecatrail`` names the
train, ``start`` and what wrote the file.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.io.readback import Table
from mecatrail.simulation.trajectory import REFERENCE_COLUMNS, Trajectory

#: The topics written, by what they carry.
TF_TOPIC = "/mecatrail/tf"
SCENE_TOPIC = "/mecatrail/scene"
STATE_TOPIC = "/mecatrail/state"
#: The schema of the state messages (JSON).
STATE_SCHEMA = "mecatrail.State"
#: The metadata record's name.
METADATA = "mecatrail"
#: Log times are unsigned 64-bit nanoseconds.
_LAST_NS = 2**63 - 1


def mcap_path(path: str | Path, field: str = "--mcap") -> Path:
    """``path`` checked as a file to write: it ends in ``.mcap``, is not a folder and its
    folder exists."""
    file = Path(path)
    if file.suffix.lower() != ".mcap":
        raise MecatrailError(
            f"{field}: {str(path)!r} must end in .mcap",
            field=field,
            value=str(path),
            allowed="a file name ending in .mcap",
        )
    if not os.path.isdir(file.parent):  # os.path: False, never an OSError
        raise MecatrailError(
            f"{field}: cannot write {str(path)!r}: folder {str(file.parent)!r} does not exist",
            field=field,
            value=str(path),
            allowed="a file in an existing folder",
        )
    if os.path.isdir(file):
        raise MecatrailError(
            f"{field}: cannot write {str(path)!r}: it is a folder",
            field=field,
            value=str(path),
            allowed="a file name ending in .mcap",
        )
    return file


def require_libraries() -> None:
    """Refuse to go on without the ``[export]`` extra (``mcap``, ``mcap-protobuf-support``,
    ``foxglove-schemas-protobuf``), naming the missing library."""
    try:
        import foxglove_schemas_protobuf.FrameTransforms_pb2
        import foxglove_schemas_protobuf.SceneUpdate_pb2  # noqa: F401
        import mcap.writer  # noqa: F401
        import mcap_protobuf.schema  # noqa: F401
    except ImportError as err:
        raise MecatrailError(
            f"mcap: {err.name or 'a library'} is not installed; pip install 'mecatrail[export]'",
            field="mcap",
            value=err.name,
            allowed="the [export] extra installed",
        ) from None


def _run(
    run: Table | Trajectory, reference: np.ndarray | None
) -> tuple[Trajectory, dict[str, np.ndarray], np.ndarray | None]:
    """The trajectory, the extra columns and the reference path ``(M, 2)`` of ``run``."""
    if isinstance(run, Table):
        trajectory, extras = run.trajectory, dict(run.extras)
        if reference is None and run.reference is not None:
            reference = np.column_stack(run.reference)
    elif isinstance(run, Trajectory):
        trajectory = run
        extras = {n: np.asarray(v) for n, v in getattr(run, "extras", {}).items()}
        if run.reference is not None:
            extras |= {n: run.reference[:, k] for k, n in enumerate(REFERENCE_COLUMNS)}
            if reference is None:
                reference = run.reference
    else:
        raise MecatrailError(
            f"mcap: the run is a {type(run).__name__}, not a trajectory or a table",
            field="run",
            value=type(run).__name__,
            allowed="a Trajectory or a Table (mecatrail.io.readback.read_table)",
        )
    if reference is not None:
        reference = np.asarray(reference, dtype=float)
        if reference.ndim != 2 or reference.shape[1] != 2 or not np.isfinite(reference).all():
            raise MecatrailError(
                f"mcap: the reference path has shape {reference.shape}; it must be (M, 2) "
                "finite values x, y [m]",
                field="reference",
                value=reference.shape,
                allowed="(M, 2) finite values",
            )
    return trajectory, extras, reference


def _extra_unit(name: str) -> str:
    """The unit of an extra column other commands write: the reference [m], energy, power,
    torques; ``""`` where none is known."""
    from mecatrail.present.scene import EXTRA_UNITS

    if name in REFERENCE_COLUMNS:
        return "m"
    return EXTRA_UNITS.get(name, "N m" if name.startswith("tau") else "")


def _state_columns(
    trajectory: Trajectory, extras: Mapping[str, np.ndarray]
) -> dict[str, tuple[np.ndarray, str]]:
    """Every column of the state messages with its unit, each checked finite."""
    from mecatrail.present.plotting import unit

    t = trajectory.t
    columns = {"t": (t, "s")}
    columns |= {n: (trajectory[n], unit(trajectory, n)) for n in trajectory.columns[1:]}
    columns |= {n: (trajectory[n], "rad") for n in trajectory.train.derived_angles}
    for name, values in extras.items():
        if name not in columns:
            columns[name] = (np.asarray(values, dtype=float), _extra_unit(name))
    for name, (values, _) in columns.items():
        if values.shape != t.shape:
            raise MecatrailError(
                f"mcap: column {name!r} has {values.size} values for {t.size} samples",
                field=name,
                value=int(values.size),
                allowed=f"{t.size} values",
            )
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argmax(bad))
            raise MecatrailError(
                f"mcap: column {name!r} is {float(values[k])} at row {k + 1}; every value "
                "must be a finite number",
                field=name,
                value=float(values[k]),
                allowed="finite numbers",
            )
    return columns


def log_times(t: np.ndarray, start: int = 0) -> np.ndarray:
    """The log time [ns] of each sample: ``start + round(t * 1e9)`` (module docstring)."""
    if isinstance(start, bool) or not isinstance(start, int | np.integer):
        raise MecatrailError(
            f"mcap: start {start!r} is not a whole number of nanoseconds",
            field="start",
            value=start,
            allowed="an integer [ns], the Unix time of t = 0",
        )
    first, last = float(t[0]) * 1e9 + int(start), float(t[-1]) * 1e9 + int(start)
    if not (math.isfinite(first) and math.isfinite(last)) or first < 0 or last > _LAST_NS:
        bad = float(t[0]) if not (math.isfinite(first) and first >= 0) else float(t[-1])
        raise MecatrailError(
            f"mcap: t = {bad:g} s with start = {int(start)} ns is outside the log times an "
            "MCAP file holds (0 to 9.2e18 ns from the Unix epoch); pass start to shift it",
            field="t",
            value=bad,
            allowed="start + t * 1e9 between 0 and 9.2e18 ns",
        )
    return int(start) + np.rint(np.asarray(t, dtype=float) * 1e9).astype(np.int64)


def _state_schema(columns: Mapping[str, tuple[np.ndarray, str]], train: str) -> bytes:
    properties = {
        name: {"type": "number", "description": f"[{unit}]" if unit else ""}
        for name, (_, unit) in columns.items()
    }
    schema = {
        "title": STATE_SCHEMA,
        "description": f"one sample of a run of {train or 'a train'}",
        "type": "object",
        "properties": properties,
    }
    return json.dumps(schema).encode()


def write_mcap(
    run: Table | Trajectory,
    path: str | Path,
    *,
    reference: np.ndarray | None = None,
    start: int = 0,
    wheels: bool = True,
    metadata: Mapping[str, str] | None = None,
) -> Path:
    """Write ``run`` to ``path`` as MCAP (module docstring); returns the path.

    Parameters
    ----------
    run
        A trajectory (of ``simulate``, ``follow``, ``odometry``...) or a table read back
        (:func:`mecatrail.io.readback.read_table`): its extras and reference come along.
    path
        The file to write, ``.mcap``.
    reference
        The reference path ``(M, 2)`` [m] to draw; default: the run's (a follow run's
        ``x_ref``, ``y_ref``, or the path its table's sidecar names).
    start
        The Unix time of ``t = 0`` [ns].
    wheels
        Also a frame per wheel, turned by its wheel angle.
    metadata
        More text for the ``mecatrail`` metadata record (``command``, ``source``).

    Raises
    ------
    MecatrailError
        For a path that does not end in ``.mcap`` or cannot be written, a value that is not
        finite, times outside the MCAP range, a missing ``[export]`` extra.
    """
    file = mcap_path(path, "path")
    trajectory, extras, reference = _run(run, reference)
    if trajectory.t.size == 0:
        raise MecatrailError("mcap: the run has no samples", field="t", value=0, allowed=">= 1")
    columns = _state_columns(trajectory, extras)
    stamps = log_times(trajectory.t, start)
    require_libraries()
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from mcap.writer import Writer
    from mcap_protobuf.schema import register_schema

    from mecatrail.export.frames import frame_messages, frame_rows, scene_message

    rows = frame_rows(trajectory, wheels)
    scene = scene_message(trajectory, reference, int(stamps[0]))
    names = list(columns)
    table = np.column_stack([values for values, _ in columns.values()]).tolist()
    record = {
        "train": trajectory.train.name,
        "start_ns": str(int(start)),
        "frames": ", ".join(child for _, child, _, _ in rows),
        **{str(k): str(v) for k, v in (metadata or {}).items()},
    }
    try:
        stream = open(file, "wb")  # noqa: SIM115 -- closed below, removed on failure
    except OSError as err:
        raise MecatrailError(
            f"path: cannot write {str(file)!r}: {err.strerror or err}",
            field="path",
            value=str(file),
            allowed="a writable file",
        ) from None
    try:
        with stream:
            writer = Writer(stream)
            writer.start(profile="", library="mecatrail")
            tf_channel = writer.register_channel(
                TF_TOPIC, "protobuf", register_schema(writer, FrameTransforms)
            )
            scene_channel = writer.register_channel(
                SCENE_TOPIC, "protobuf", register_schema(writer, type(scene))
            )
            state_schema = writer.register_schema(
                STATE_SCHEMA, "jsonschema", _state_schema(columns, trajectory.train.name)
            )
            state_channel = writer.register_channel(STATE_TOPIC, "json", state_schema)
            writer.add_metadata(METADATA, record)
            first = int(stamps[0])
            writer.add_message(scene_channel, first, scene.SerializeToString(), first)  # type: ignore[attr-defined]
            for k, message in enumerate(frame_messages(rows, stamps)):
                stamp = int(stamps[k])
                data = message.SerializeToString()  # type: ignore[attr-defined]
                writer.add_message(tf_channel, stamp, data, stamp, sequence=k)
                state = json.dumps(dict(zip(names, table[k], strict=True))).encode()
                writer.add_message(state_channel, stamp, state, stamp, sequence=k)
            writer.finish()
    except BaseException:
        file.unlink(missing_ok=True)
        raise
    return file
