r"""A train as URDF, for ``robot_state_publisher``, RViz and every tool that reads URDF.

The tree is the train's, built by one loop over its bodies, wheels and hitches:

* ``base_link`` -- the root, with no geometry and no inertia (KDL, which
  ``robot_state_publisher`` uses, ignores a root link's inertia), at the lead body's
  reference point **on the ground plane**; a fixed joint ``base_link_joint`` (identity)
  holds the lead body's link under it. z points up; x and y are the body frame's xi
  (forward) and eta (left).
* one link per body, named after the body (``C``, ``S``, ``S1``, ...), its frame at the
  body's reference point on the ground (z = 0), x along xi, y along eta. Every body frame
  lies on the ground because the bodies' wheel radii differ (``R_C``, ``R_S``): the ground
  is the one plane they share, the hitches turn in it, and the lead's pose
  ``(x_C, y_C, psi)`` is the planar ``odom -> base_link`` transform with z = 0 (REP 105's
  ``base_footprint``; a robot that wants ``base_link`` at the axle adds a fixed joint).
* one link per wheel, ``wheel_<name>``, under a **continuous** joint named after the wheel's
  angle (``phi1``, ``theta1_1``: mecatrail's coordinate names, so a ``JointState`` with those
  names moves the model). The joint frame is at the wheel centre ``(xi, eta, R)`` in the body
  frame, turned by the wheel's heading :math:`\beta` about z; its axis is y (``0.0 1.0 0.0``), the
  axle, which is :math:`e(\beta + \pi/2) = (-\sin\beta, \cos\beta, 0)` in the body frame, so
  a positive angle rolls the wheel forward along its plane (the sign of mecatrail's wheel
  rates).
* per hitch, a **revolute** joint named after the hitch angle (``alpha``, ``alpha1``) about
  z at the joint Q, ``b_front`` behind the front body's reference point on its xi axis
  (eq. 23), with the limit :math:`\pm` :data:`~mecatrail.motion.limits.HITCH_LIMIT`; its
  child ``hitch_<angle>`` is the rear rod, and a fixed joint ``<angle>_rod`` puts the
  trailer's frame ``b_rear`` behind Q along the rod. So the trailer's reference point is
  :math:`\overrightarrow{OC} - b_{front}\,e(\psi) - b_{rear}\,e(\psi + \alpha)` and its
  heading :math:`\psi + \alpha` (eqs. 23-24), for any angle; at angle 0 it lies
  ``b_front + b_rear`` behind the front body's.

Geometry: each body's outline is the top view's (:func:`mecatrail.present.topview.shapes`:
the body's own outline, else the one derived from its wheels), written as a box of its
bounding rectangle in the body frame, ``R`` thick and centred
at the axle height ``R`` (``R`` the body's largest wheel radius). A wheel is a cylinder of
its radius and of the width the top view draws (0.7 R). The rods are thin cylinders
(visual only) at the trailer's axle height. Visual and collision geometry are the same.

Inertia (only when the scenario has ``[masses]``; a link without ``<inertial>`` is valid
URDF): a body link carries ``m_B`` (wheels included, as in mecatrail's model) at its centre
of mass ``(xi_mB, eta_mB, R)`` with
:math:`I_{zz} = J_B - m_B (\xi_{mB}^2 + \eta_{mB}^2)` (parallel axes: ``J_B`` is about the
reference point), and :math:`I_{xx} = I_{yy} = I_{zz}/2`, a placeholder (a thin plate's,
the least that keeps the tensor valid) since the planar model has no roll or pitch. A wheel
link carries mass 0 (its mass is in ``m_B``) and its spin inertia ``J_wB`` about the axle
(y), ``J_wB / 2`` about the other two axes (a thin disc's); its joint's damping is ``c_w``
(torque ``-c_w phi_dot``). Numbers are printed exactly (``repr`` of the float).
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from pathlib import Path

from matplotlib.colors import to_rgba

from mecatrail.core.errors import MecatrailError
from mecatrail.model import inertia
from mecatrail.model.geometry import Train
from mecatrail.model.source import Source, as_scenario
from mecatrail.motion.limits import HITCH_LIMIT
from mecatrail.present.style import body_color
from mecatrail.present.topview import shapes

__all__ = ["BASE_LINK", "urdf", "write_urdf"]

#: The root link's name.
BASE_LINK = "base_link"

#: A wheel's width, as a fraction of its radius (the top view draws it so).
_WIDTH = 0.7

#: Radius of the drawn rods, as a fraction of the trailer's wheel radius.
_ROD = 0.1

_WHEEL_RGBA = "0.2 0.2 0.2 1.0"
_ROD_RGBA = "0.25 0.25 0.25 1.0"


def _num(value: float) -> str:
    """A number, exactly (``repr`` of the float; ``-0.0`` as ``0.0``)."""
    return repr(float(value) + 0.0)


def _vec(values: Iterable[float]) -> str:
    return " ".join(_num(v) for v in values)


def _origin(parent: ET.Element, xyz: Iterable[float], rpy: Iterable[float] = (0, 0, 0)) -> None:
    ET.SubElement(parent, "origin", xyz=_vec(xyz), rpy=_vec(rpy))


def _shape(
    link: ET.Element,
    kind: str,
    size: dict[str, str],
    xyz: Iterable[float],
    rpy: Iterable[float],
    material: str,
    collide: bool = True,
) -> None:
    """A visual (and the same collision) of ``kind`` (``box``, ``cylinder``) on ``link``."""
    xyz, rpy = tuple(xyz), tuple(rpy)
    for tag in ("visual", "collision") if collide else ("visual",):
        element = ET.SubElement(link, tag)
        _origin(element, xyz, rpy)
        ET.SubElement(ET.SubElement(element, "geometry"), kind, size)
        if tag == "visual":
            ET.SubElement(element, "material", name=material)


def _inertial(
    link: ET.Element, xyz: Iterable[float], mass: float, diagonal: tuple[float, float, float]
) -> None:
    element = ET.SubElement(link, "inertial")
    _origin(element, xyz)
    ET.SubElement(element, "mass", value=_num(mass))
    ixx, iyy, izz = diagonal
    ET.SubElement(
        element, "inertia", ixx=_num(ixx), ixy="0.0", ixz="0.0", iyy=_num(iyy), iyz="0.0",
        izz=_num(izz),
    )  # fmt: skip


def _joint(
    robot: ET.Element,
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: Iterable[float],
    rpy: Iterable[float] = (0, 0, 0),
) -> ET.Element:
    joint = ET.SubElement(robot, "joint", name=name, type=kind)
    _origin(joint, xyz, rpy)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    return joint


def _names(train: Train) -> None:
    """Refuse a train whose link or joint names would clash in the URDF."""
    links = [BASE_LINK]
    joints = ["base_link_joint"]
    for k, body in enumerate(train.bodies):
        links.append(body.name)
        for wheel in body.wheels:
            links.append(f"wheel_{wheel.name}")
            joints.append(wheel.name)
        if k:
            angle = train.hitches[k - 1].angle
            links.append(f"hitch_{angle}")
            joints += [angle, f"{angle}_rod"]
    for kind, names in (("link", links), ("joint", joints)):
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise MecatrailError(
                f"urdf: the {kind} name {twice[0]!r} would be used twice (a body, wheel or "
                f"hitch name clashes with {BASE_LINK!r} or another part's)",
                field="source",
                value=twice[0],
                allowed=f"{kind} names used once",
            )


def _document(train: Train, masses: dict[str, float] | None) -> ET.Element:
    """The URDF tree of ``train``, with inertia from ``masses`` (checked) when given."""
    _names(train)
    values = train.parameter_symbols

    def num(expr: object) -> float:
        return float(expr.subs(values))  # type: ignore[attr-defined]

    robot = ET.Element("robot", name=train.name or "train")
    robot.append(ET.Comment(" written by mecatrail (export, URDF); the frames: docs/export.md "))
    outlines = shapes(train)
    for k in range(len(train.bodies)):
        rgba = " ".join(_num(round(c, 6)) for c in to_rgba(body_color(k)))
        ET.SubElement(ET.SubElement(robot, "material", name=f"body_{k}"), "color", rgba=rgba)
    ET.SubElement(ET.SubElement(robot, "material", name="wheel"), "color", rgba=_WHEEL_RGBA)
    ET.SubElement(ET.SubElement(robot, "material", name="rod"), "color", rgba=_ROD_RGBA)
    ET.SubElement(robot, "link", name=BASE_LINK)
    _joint(robot, "base_link_joint", "fixed", BASE_LINK, train.bodies[0].name, (0, 0, 0))
    heights = [max(num(w.radius) for w in body.wheels) for body in train.bodies]
    for k, (body, outline) in enumerate(zip(train.bodies, outlines, strict=True)):
        link = ET.SubElement(robot, "link", name=body.name)
        height = heights[k]
        if masses is not None:
            m, j, _ = inertia.body_names(train, k)
            xi_m, eta_m = (masses[n] for n in inertia.offset_names(train, k))
            izz = masses[j] - masses[m] * (xi_m**2 + eta_m**2)
            _inertial(link, (xi_m, eta_m, height), masses[m], (izz / 2, izz / 2, izz))
        xs, ys = outline.hull[:, 0], outline.hull[:, 1]
        x0, x1, y0, y1 = float(xs.min()), float(xs.max()), float(ys.min()), float(ys.max())
        size = {"size": _vec((x1 - x0, y1 - y0, height))}
        _shape(link, "box", size, ((x0 + x1) / 2, (y0 + y1) / 2, height), (0, 0, 0), f"body_{k}")
        if k + 1 < len(train.bodies):
            _hitch(robot, link, train, k, heights[k + 1])
        for wheel in body.wheels:
            radius, heading = num(wheel.radius), num(wheel.heading)
            joint = _joint(
                robot, wheel.name, "continuous", body.name, f"wheel_{wheel.name}",
                (num(wheel.position[0]), num(wheel.position[1]), radius), (0, 0, heading),
            )  # fmt: skip
            ET.SubElement(joint, "axis", xyz=_vec((0, 1, 0)))
            wheel_link = ET.SubElement(robot, "link", name=f"wheel_{wheel.name}")
            if masses is not None:
                ET.SubElement(
                    joint, "dynamics", damping=_num(masses[inertia.FRICTION]), friction="0.0"
                )
                spin = masses[inertia.body_names(train, k)[2]]
                _inertial(wheel_link, (0, 0, 0), 0.0, (spin / 2, spin, spin / 2))
            _shape(
                wheel_link, "cylinder", {"radius": _num(radius), "length": _num(_WIDTH * radius)},
                (0, 0, 0), (math.pi / 2, 0, 0), "wheel",
            )  # fmt: skip
    return robot


def _hitch(robot: ET.Element, front_link: ET.Element, train: Train, k: int, height: float) -> None:
    """The revolute joint at Q behind body ``k`` (link ``front_link``), the rod link and the
    fixed joint to the trailer (eq. 23); the rods drawn at ``height``, the trailer's axle
    height."""
    values = train.parameter_symbols
    hitch = train.hitches[k]
    front, rear = float(hitch.b_front.subs(values)), float(hitch.b_rear.subs(values))
    rod = {"radius": _num(_ROD * height)}
    if front > 0:
        _shape(
            front_link, "cylinder", rod | {"length": _num(front)}, (-front / 2, 0, height),
            (0, math.pi / 2, 0), "rod", collide=False,
        )  # fmt: skip
    rod_link = f"hitch_{hitch.angle}"
    joint = _joint(robot, hitch.angle, "revolute", train.bodies[k].name, rod_link, (-front, 0, 0))
    ET.SubElement(joint, "axis", xyz=_vec((0, 0, 1)))
    ET.SubElement(
        joint, "limit", lower=_num(-HITCH_LIMIT), upper=_num(HITCH_LIMIT), effort="0.0",
        velocity="0.0",
    )  # fmt: skip
    link = ET.SubElement(robot, "link", name=rod_link)
    _shape(
        link, "cylinder", rod | {"length": _num(rear)}, (-rear / 2, 0, height),
        (0, math.pi / 2, 0), "rod", collide=False,
    )  # fmt: skip
    _joint(robot, f"{hitch.angle}_rod", "fixed", rod_link, train.bodies[k + 1].name, (-rear, 0, 0))


def urdf(source: Source) -> str:
    """The URDF text of a train (frames, joints and inertia: see the module docstring).

    Parameters
    ----------
    source
        A preset name, a train file, a :class:`~mecatrail.Scenario` or a
        :class:`~mecatrail.Train`; the scenario's ``[masses]`` give the inertia (a bare
        train has none, and its links no ``<inertial>``).

    Returns
    -------
    str
        The URDF document (UTF-8 XML).

    Raises
    ------
    MecatrailError
        If ``source`` is no train (field ``source``), or the train's names would clash in
        the URDF.

    Examples
    --------
    >>> text = urdf("four-mecanum-trailer")
    >>> text.count('type="continuous"'), text.count('type="revolute"')
    (6, 1)
    """
    scenario = as_scenario(source, "urdf")
    train = scenario.train
    masses = inertia.check_masses(train, dict(scenario.masses)) if scenario.masses else None
    robot = _document(train, masses)
    ET.indent(robot, "  ")
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(robot, "unicode") + "\n"


def write_urdf(source: Source, path: str | os.PathLike[str]) -> Path:
    """Write :func:`urdf` of ``source`` to ``path`` (an existing file is replaced).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    MecatrailError
        If ``source`` is no train, or ``path`` is a directory or cannot be written (field
        ``urdf``).
    """
    if not isinstance(path, str | os.PathLike):
        raise MecatrailError(
            f"--urdf: {path!r} is not a file path", field="urdf", value=repr(path),
            allowed="a file path (str or Path)",
        )  # fmt: skip
    text = urdf(source)
    file = Path(path)
    if file.is_dir():
        raise MecatrailError(
            f"--urdf {str(file)!r}: is a directory; give a file name (robot.urdf)",
            field="urdf", value=str(file), allowed="a file path in an existing directory",
        )  # fmt: skip
    try:
        file.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise MecatrailError(
            f"--urdf {str(file)!r}: cannot write it: {exc.strerror or exc}",
            field="urdf", value=str(file), allowed="a file path in an existing, writable directory",
        ) from None  # fmt: skip
    return file
