r"""A run as Foxglove messages: the frame of every body and wheel at each sample
(``foxglove.FrameTransforms``) and the outlines and paths to draw in them
(``foxglove.SceneUpdate``).

Frames (``parent -> child``), all in the plane :math:`z = 0` unless said:

* ``world -> B`` for every body ``B`` (the lead body and each trailer, by the body's name):
  the translation :math:`(x_B, y_B, 0)` from the table's coordinates, the rotation by the
  body's heading about :math:`z`, the quaternion :math:`(0, 0, \sin\frac{h}{2},
  \cos\frac{h}{2})`; the lead body's heading is its coordinate (``psi``), a trailer's is
  derived, :math:`\chi = \psi + \sum_k \alpha_k` (eq. 24, summed along the train up to the
  trailer: :attr:`~mecatrail.simulation.trajectory.Trajectory.headings`);
* ``B -> B/phi`` for every wheel ``phi`` of body ``B``: the wheel's centre
  :math:`(\xi, \eta, R)` in the body frame (its axle at the height of its radius), turned by
  the wheel's heading :math:`\gamma` about :math:`z`, then by the wheel angle :math:`\varphi`
  about the wheel's axle (its :math:`y`): :math:`q = q_z(\gamma) \otimes q_y(\varphi)`.

The scene has one entity per body, drawn in (and moving with) the body's frame: its hull,
its wheels and roller stripes (:func:`mecatrail.present.topview.shapes`, the outline every
top view draws) and its rod of each hitch to the joint Q (eq. 23: ``b_front`` behind the
front body, ``b_rear`` ahead of the trailer); in ``world``, the path of every body's
reference point and, for a run that followed one, the reference path.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import sympy as sp

from mecatrail.core.errors import MecatrailError
from mecatrail.present.style import body_color
from mecatrail.present.topview import shapes
from mecatrail.simulation.poses import poses
from mecatrail.simulation.trajectory import Trajectory

__all__ = ["WORLD", "frame_messages", "frame_rows", "poses", "scene_message", "wheel_frame"]

#: The fixed frame every body's pose is given in.
WORLD = "world"


def wheel_frame(body: str, wheel: str) -> str:
    """The frame id of ``wheel`` on ``body``: ``C/phi1``."""
    return f"{body}/{wheel}"


def _quaternion_z(angle: np.ndarray) -> np.ndarray:
    """Rotations by ``angle`` about z as quaternions ``(x, y, z, w)``, shape ``(N, 4)``."""
    half = 0.5 * np.asarray(angle, dtype=float)
    zero = np.zeros_like(half)
    return np.column_stack([zero, zero, np.sin(half), np.cos(half)])


def _quaternion_zy(heading: float, angle: np.ndarray) -> np.ndarray:
    """:math:`q_z(\\gamma) \\otimes q_y(\\varphi)` as ``(x, y, z, w)``, shape ``(N, 4)``."""
    c1, s1 = math.cos(heading / 2), math.sin(heading / 2)
    half = 0.5 * np.asarray(angle, dtype=float)
    c2, s2 = np.cos(half), np.sin(half)
    return np.column_stack([-s1 * s2, c1 * s2, s1 * c2, c1 * c2])


def _number(expr: sp.Expr, values: dict[sp.Symbol, float], what: str) -> float:
    value = expr.subs(values)
    if not value.is_number:
        raise MecatrailError(
            f"mcap: {what} is {value}, not a number of the train's parameters",
            field=what,
            value=str(value),
            allowed="an expression of the train's parameters",
        )
    return float(value)


def frame_rows(
    trajectory: Trajectory, wheels: bool = True
) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """Every frame's ``(parent, child, translation (N, 3), rotation (N, 4) as x, y, z, w)``:
    the bodies in ``world``, then (``wheels``) each wheel in its body (module docstring)."""
    train = trajectory.train
    n = trajectory.t.size
    if any(body.name == WORLD for body in train.bodies):
        raise MecatrailError(
            f"mcap: a body is named {WORLD!r}, the name of the fixed frame",
            field="bodies",
            value=WORLD,
            allowed=f"body names other than {WORLD!r}",
        )
    rows = []
    for name, (x, y, heading) in poses(trajectory).items():
        translation = np.column_stack([x, y, np.zeros(n)])
        rows.append((WORLD, name, translation, _quaternion_z(heading)))
    if wheels:
        values = train.parameter_symbols
        for body in train.bodies:
            for wheel in body.wheels:
                where = f"wheel {wheel.name}"
                centre = [
                    _number(e, values, f"{where} position") for e in (*wheel.position, wheel.radius)
                ]
                gamma = _number(wheel.heading, values, f"{where} heading")
                translation = np.tile(centre, (n, 1))
                rotation = _quaternion_zy(gamma, trajectory[wheel.name])
                rows.append((body.name, wheel_frame(body.name, wheel.name), translation, rotation))
    return rows


def frame_messages(
    rows: list[tuple[str, str, np.ndarray, np.ndarray]], log_times: np.ndarray
) -> Iterator[object]:
    """One ``foxglove.FrameTransforms`` per sample (at ``log_times`` [ns]) with every frame of
    ``rows`` (:func:`frame_rows`)."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    for k, stamp in enumerate(log_times.tolist()):
        message = FrameTransforms()
        for parent, child, translation, rotation in rows:
            frame = message.transforms.add()
            frame.timestamp.FromNanoseconds(stamp)
            frame.parent_frame_id = parent
            frame.child_frame_id = child
            tx, ty, tz = translation[k].tolist()
            frame.translation.x, frame.translation.y, frame.translation.z = tx, ty, tz
            qx, qy, qz, qw = rotation[k].tolist()
            frame.rotation.x, frame.rotation.y, frame.rotation.z = qx, qy, qz
            frame.rotation.w = qw
        yield message


def _rgba(color: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    """``#rrggbb`` as ``(r, g, b, a)`` in [0, 1]."""
    text = color.lstrip("#")
    r, g, b = (int(text[i : i + 2], 16) / 255 for i in (0, 2, 4))
    return r, g, b, alpha


def _line(entity: object, kind: str, points: np.ndarray, rgba: tuple, thickness: float) -> None:
    from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive

    line = entity.lines.add()  # type: ignore[attr-defined]
    line.type = getattr(LinePrimitive, kind)
    line.pose.orientation.w = 1.0
    line.thickness = thickness
    line.scale_invariant = True
    for px, py in np.asarray(points, dtype=float).tolist():
        point = line.points.add()
        point.x, point.y = px, py
    line.color.r, line.color.g, line.color.b, line.color.a = rgba


def scene_message(trajectory: Trajectory, reference: np.ndarray | None, stamp: int) -> object:
    """The ``foxglove.SceneUpdate`` of the run at ``stamp`` [ns] (module docstring):
    ``reference``, shape ``(M, 2)`` [m], the path a run followed, or ``None``."""
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    train = trajectory.train
    values = train.parameter_symbols
    update = SceneUpdate()

    def entity(name: str, frame: str, label: str) -> object:
        item = update.entities.add()
        item.timestamp.FromNanoseconds(stamp)
        item.frame_id = frame
        item.id = name
        item.frame_locked = frame != WORLD
        meta = item.metadata.add()
        meta.key, meta.value = "label", label
        return item

    for k, (body, shape) in enumerate(zip(train.bodies, shapes(train), strict=True)):
        color = _rgba(body_color(k))
        item = entity(body.name, body.name, "robot" if k == 0 else "trailer")
        _line(item, "LINE_LOOP", shape.hull, color, 2.0)
        for outline in shape.wheels:
            _line(item, "LINE_LOOP", outline, (0.15, 0.15, 0.15, 1.0), 1.5)
        if shape.stripes:
            _line(item, "LINE_LIST", np.vstack(shape.stripes), (0.6, 0.6, 0.6, 1.0), 1.0)
        rods = []
        if k > 0:  # to Q, b_rear ahead of this trailer's reference point
            rods.append(_number(train.hitches[k - 1].b_rear, values, "hitch b_rear"))
        if k < len(train.hitches):  # to Q, b_front behind this body's reference point
            rods.append(-_number(train.hitches[k].b_front, values, "hitch b_front"))
        for end in rods:
            _line(item, "LINE_STRIP", np.array([[0.0, 0.0], [end, 0.0]]), (0.25,) * 3 + (1.0,), 2.0)
    for k, (name, (x, y, _)) in enumerate(poses(trajectory).items()):
        path = entity(f"path/{name}", WORLD, f"path of {name}")
        _line(path, "LINE_STRIP", np.column_stack([x, y]), _rgba(body_color(k), 0.6), 1.0)
    if reference is not None:
        item = entity("reference", WORLD, "reference path")
        _line(item, "LINE_STRIP", reference, (0.0, 0.0, 0.0, 1.0), 1.5)
    return update
