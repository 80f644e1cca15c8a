r"""ROS 1 and ROS 2 bags (``.bag``, ``.mcap``, ``.db3`` or a bag directory) as raw log tables,
read with the pure-Python `rosbags` library (the optional extra ``ros``; no ROS install).

* Each ``sensor_msgs/JointState`` message on the topic (default ``/joint_states``) is one
  row: ``t`` from its header stamp (the bag's receive time where the stamp is zero),
  counted from the first message, and one column per joint holding its position. A
  coordinate is read from the joint of its own name unless ``joints`` maps it to another
  (``{"phi1": "front_left_wheel_joint"}``); a hitch joint comes from the same message.
* A ``sensor_msgs/Imu`` topic, if given, supplies the heading: the yaw of its orientation
  quaternion, :math:`\psi = \operatorname{atan2}(2(wz + xy),\, 1 - 2(y^2 + z^2))`,
  unwrapped and taken linearly between IMU samples at each JointState stamp (the sensors are
  not synchronous). A JointState stamp outside the IMU's samples, or an IMU gap longer than
  ``max_gap``, is reported, not bridged.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.estimation.table import RawTable
from mecatrail.formats.cells import BadCell
from mecatrail.model.geometry import Train

if TYPE_CHECKING:  # pragma: no cover
    from mecatrail.estimation.log import LogOptions

JOINT_STATE = ("sensor_msgs/msg/JointState", "sensor_msgs/JointState")
IMU = ("sensor_msgs/msg/Imu", "sensor_msgs/Imu")


def imu_column(topic: str) -> str:
    """The raw column that holds the IMU's yaw."""
    return f"{topic}:yaw"


def _stamp(msg: Any, fallback: int) -> float:
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is not None:
        sec = getattr(stamp, "sec", getattr(stamp, "secs", 0))
        nsec = getattr(stamp, "nanosec", getattr(stamp, "nsecs", 0))
        if sec or nsec:
            return int(sec) + int(nsec) * 1e-9
    return fallback * 1e-9


def read_bag(path: Path, train: Train, options: LogOptions) -> RawTable:
    """The JointState (and Imu) messages of the bag at ``path`` as a raw table."""
    source = str(path)
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - rosbags is installed with the test extra
        raise MecatrailError(
            f"{source}: reading ROS bags needs rosbags (pip install 'mecatrail[ros]')",
            source=source,
        ) from None
    joint_t: list[float] = []
    joint_rows: list[dict[str, float]] = []
    imu_t: list[float] = []
    imu_yaw: list[float] = []
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            topics = {c.topic: c.msgtype for c in reader.connections}
            _require_topic(source, options.topic, topics, JOINT_STATE)
            if options.imu_topic is not None:
                _require_topic(source, options.imu_topic, topics, IMU)
            wanted = [
                c for c in reader.connections if c.topic in (options.topic, options.imu_topic)
            ]
            for connection, timestamp, raw in reader.messages(connections=wanted):
                msg: Any = reader.deserialize(raw, connection.msgtype)
                if connection.topic == options.topic:
                    names = list(msg.name)
                    positions = list(np.asarray(msg.position, dtype=float))
                    joint_t.append(_stamp(msg, timestamp))
                    joint_rows.append(dict(zip(names, positions, strict=False)))
                else:
                    o = msg.orientation
                    imu_t.append(_stamp(msg, timestamp))
                    imu_yaw.append(
                        math.atan2(2 * (o.w * o.z + o.x * o.y), 1 - 2 * (o.y * o.y + o.z * o.z))
                    )
    except MecatrailError:
        raise
    except Exception as exc:  # rosbags raises its own errors for damaged bags
        raise MecatrailError(
            f"{source}: is not a readable ROS bag ({type(exc).__name__}: {exc})", source=source
        ) from None
    if not joint_rows:
        raise MecatrailError(f"{source}: topic {options.topic} has no messages", source=source)
    t0 = joint_t[0]
    columns: dict[str, np.ndarray] = {"t": np.array(joint_t) - t0}
    joints = sorted({name for row in joint_rows for name in row})
    problems: list[BadCell] = []
    for joint in joints:
        values = np.array([row.get(joint, math.nan) for row in joint_rows])
        for i in np.flatnonzero(~np.isfinite(values))[:100]:
            problems.append(BadCell(int(i), joint, "missing", "has no position in this message"))
        columns[joint] = values
    if options.imu_topic is not None:
        columns[imu_column(options.imu_topic)] = _yaw_at(
            np.array(imu_t) - t0, np.array(imu_yaw), columns["t"], options, source, problems
        )
    problems.sort(key=lambda p: p.row)
    return RawTable(source, columns, tuple(problems), None, {"t0": t0})


def _require_topic(source: str, topic: str, topics: dict[str, str], types: tuple[str, ...]) -> None:
    if topic not in topics:
        raise MecatrailError(
            f"{source}: no topic {topic!r}; the bag has: {', '.join(sorted(topics)) or 'none'}",
            field="topic",
            value=topic,
            allowed=", ".join(sorted(topics)),
            source=source,
        )
    if topics[topic] not in types:
        raise MecatrailError(
            f"{source}: topic {topic} carries {topics[topic]}, not {types[0]}",
            field="topic",
            value=topics[topic],
            allowed=types[0],
            source=source,
        )


def _yaw_at(
    t_imu: np.ndarray,
    yaw: np.ndarray,
    t: np.ndarray,
    options: LogOptions,
    source: str,
    problems: list[BadCell],
) -> np.ndarray:
    """The unwrapped IMU yaw at the times ``t``, linear between IMU samples."""
    column = imu_column(str(options.imu_topic))
    if t_imu.size < 2 or np.any(np.diff(t_imu) <= 0):
        raise MecatrailError(
            f"{source}: topic {options.imu_topic} needs at least 2 messages with increasing stamps",
            source=source,
        )
    gaps = np.flatnonzero(np.diff(t_imu) > options.max_gap)
    if gaps.size:
        k = int(gaps[0])
        raise MecatrailError(
            f"{source}: topic {options.imu_topic}: a gap of {t_imu[k + 1] - t_imu[k]:.6g} s "
            f"after t = {t_imu[k]:.6g} s, longer than max_gap = {options.max_gap:g} s",
            source=source,
        )
    values = np.interp(t, t_imu, np.unwrap(yaw))
    outside = np.flatnonzero((t < t_imu[0]) | (t > t_imu[-1]))
    values[outside] = math.nan
    for i in outside[:100]:
        problems.append(BadCell(int(i), column, "missing", "has no IMU sample around its stamp"))
    return values
