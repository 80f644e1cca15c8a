"""The URDF of a train, read back by ``yourdfpy`` (as ``robot_state_publisher`` reads it),
checked against the train itself: the joint tree, the joint types and axes, the hitch
limits, the wheel positions and hitch offsets to 1e-12 from the train's parameters, the
forward kinematics against the hitch closure of the derivation (eq. 23) for several hitch
angles, and the inertia in closed form (parallel axes). Each check is a function that a
deliberately wrong file fails."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yourdfpy

from mecatrail.cli import main
from mecatrail.constraints.derive import derived
from mecatrail.core.errors import MecatrailError
from mecatrail.export.urdf import urdf, write_urdf
from mecatrail.model.catalogue import PRESET_NAMES
from mecatrail.model.geometry import Train
from mecatrail.model.presets import MASSES, preset
from mecatrail.model.scenario import Scenario
from mecatrail.model.source import as_scenario, as_train
from mecatrail.motion.limits import HITCH_LIMIT
from mecatrail.simulation.initial import initial_state

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.toml"))
SOURCES = [*PRESET_NAMES, *(str(p) for p in EXAMPLES)]
IDS = [*PRESET_NAMES, *(f"{p.stem}.toml" for p in EXAMPLES)]
THREE = str(Path(__file__).parent.parent / "examples" / "three-trailer.toml")
TOL = 1e-12


def load(text: str, tmp_path: Path) -> yourdfpy.URDF:
    """The URDF ``text`` as a file, read back; strict XML first (yourdfpy would recover
    from broken XML silently)."""
    ET.fromstring(text.encode("utf-8"))
    path = tmp_path / "train.urdf"
    path.write_text(text, encoding="utf-8")
    robot = yourdfpy.URDF.load(str(path), load_meshes=False)
    assert robot.validate(), robot.errors
    return robot


def value(train: Train, expr: object) -> float:
    """A geometric quantity of the train, evaluated from its parameters."""
    return float(sp.sympify(expr).subs(train.parameter_symbols))


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# -- the checks (each raises AssertionError on a wrong model) ------------------------------
def check_tree(robot: yourdfpy.URDF, train: Train) -> None:
    """Links and joints (name, type, parent, child) are those of the train, one root."""
    expected = {"base_link_joint": ("fixed", "base_link", train.bodies[0].name)}
    links = {"base_link"}
    for k, body in enumerate(train.bodies):
        links.add(body.name)
        for wheel in body.wheels:
            expected[wheel.name] = ("continuous", body.name, f"wheel_{wheel.name}")
            links.add(f"wheel_{wheel.name}")
        if k:
            hitch = train.hitches[k - 1]
            rod = f"hitch_{hitch.angle}"
            expected[hitch.angle] = ("revolute", train.bodies[k - 1].name, rod)
            expected[f"{hitch.angle}_rod"] = ("fixed", rod, body.name)
            links.add(rod)
    found = {j.name: (j.type, j.parent, j.child) for j in robot.robot.joints}
    assert found == expected
    assert {link.name for link in robot.robot.links} == links
    assert len(robot.robot.links) == len(links) and len(robot.robot.joints) == len(expected)
    assert robot.base_link == "base_link"
    children = [j.child for j in robot.robot.joints]
    assert sorted(children) == sorted(links - {"base_link"})  # each link has one parent


def check_wheels(robot: yourdfpy.URDF, train: Train) -> None:
    """Each wheel joint at the wheel centre (xi, eta, R) in its body's frame, turned by the
    wheel's heading; its axis the axle, with the sign that makes a positive rate roll the
    wheel forward along its plane (centre velocity R phi_dot e(heading) over the contact)."""
    joints = robot.joint_map
    for body in train.bodies:
        for wheel in body.wheels:
            joint = joints[wheel.name]
            xi, eta = value(train, wheel.position[0]), value(train, wheel.position[1])
            radius, heading = value(train, wheel.radius), value(train, wheel.heading)
            np.testing.assert_allclose(joint.origin[:3, 3], [xi, eta, radius], rtol=0, atol=TOL)
            np.testing.assert_allclose(joint.origin[:3, :3], rot_z(heading), rtol=0, atol=TOL)
            axis = joint.origin[:3, :3] @ joint.axis  # in the body frame
            assert abs(np.linalg.norm(axis) - 1) < TOL
            rolling = np.cross(axis, [0.0, 0.0, radius])  # omega x (centre - contact)
            forward = radius * np.array([math.cos(heading), math.sin(heading), 0.0])
            np.testing.assert_allclose(rolling, forward, rtol=0, atol=TOL)


def check_hitches(robot: yourdfpy.URDF, train: Train) -> None:
    """Each hitch: a revolute joint about z at Q, b_front behind the front body's reference
    point; the trailer's frame b_rear behind Q; limits +-HITCH_LIMIT."""
    joints = robot.joint_map
    for hitch in train.hitches:
        joint, rod = joints[hitch.angle], joints[f"{hitch.angle}_rod"]
        b_front, b_rear = value(train, hitch.b_front), value(train, hitch.b_rear)
        np.testing.assert_allclose(joint.origin, _translation(-b_front), rtol=0, atol=TOL)
        np.testing.assert_allclose(rod.origin, _translation(-b_rear), rtol=0, atol=TOL)
        np.testing.assert_array_equal(joint.axis, [0.0, 0.0, 1.0])
        assert (joint.limit.lower, joint.limit.upper) == (-HITCH_LIMIT, HITCH_LIMIT)


def _translation(x: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[0, 3] = x
    return matrix


def check_kinematics(robot: yourdfpy.URDF, train: Train, seed: int = 0) -> None:
    """Forward kinematics of the URDF, from the lead's pose, puts every body where the hitch
    closure of the derivation (eq. 23) and eq. 24 put it, for random hitch angles."""
    constraints = derived(train)
    rng = np.random.default_rng(seed)
    names = [str(q) for q in constraints.coordinates]
    symbols = dict(zip(names, constraints.coordinates, strict=True))
    for _ in range(5):
        pose = {"x_C": rng.uniform(-3, 3), "y_C": rng.uniform(-3, 3), "psi": rng.uniform(-4, 4)}
        angles = {h.angle: rng.uniform(-HITCH_LIMIT, HITCH_LIMIT) for h in train.hitches}
        state = dict(zip(names, initial_state(constraints, pose | angles), strict=True))
        point = {symbols[n]: v for n, v in state.items()}
        robot.update_cfg(angles)
        lead = np.eye(4)
        lead[:3, :3] = rot_z(pose["psi"])
        lead[:3, 3] = [pose["x_C"], pose["y_C"], 0.0]
        for k, body in enumerate(train.bodies):
            world = lead @ robot.get_transform(body.name, "base_link")
            x, y = (state[n] for n in body.position)
            heading = float(constraints.headings[k].subs(point))
            np.testing.assert_allclose(world[:3, 3], [x, y, 0.0], rtol=0, atol=TOL)
            np.testing.assert_allclose(world[:3, :3], rot_z(heading), rtol=0, atol=TOL)


def check_inertia(robot: yourdfpy.URDF, scenario: Scenario) -> None:
    """Masses at the centres of mass, yaw inertia about them (J_B - m_B d^2), the wheels' spin
    inertia about their axles, the wheels' damping c_w; none without masses."""
    train = scenario.train
    links, joints = robot.link_map, robot.joint_map
    masses = dict(scenario.masses)
    if not masses:
        assert all(link.inertial is None for link in robot.robot.links)
        return
    assert links["base_link"].inertial is None
    for body in train.bodies:
        name = body.name
        m, j = masses[f"m_{name}"], masses[f"J_{name}"]
        xi, eta = masses.get(f"xi_m{name}", 0.0), masses.get(f"eta_m{name}", 0.0)
        inertial = links[name].inertial
        radius = max(value(train, w.radius) for w in body.wheels)
        assert abs(inertial.mass - m) < TOL
        np.testing.assert_allclose(inertial.origin[:3, 3], [xi, eta, radius], rtol=0, atol=TOL)
        izz = j - m * (xi**2 + eta**2)
        np.testing.assert_allclose(
            inertial.inertia, np.diag([izz / 2, izz / 2, izz]), rtol=0, atol=TOL
        )
        for wheel in body.wheels:
            spin = links[f"wheel_{wheel.name}"].inertial
            axis = joints[wheel.name].axis
            assert spin.mass == 0.0
            assert abs(axis @ spin.inertia @ axis - masses[f"J_w{name}"]) < TOL
            assert abs(np.trace(spin.inertia) - 2 * masses[f"J_w{name}"]) < TOL
            assert float(joints[wheel.name].dynamics.damping) == masses.get("c_w", 0.0)


def check_all(robot: yourdfpy.URDF, scenario: Scenario) -> None:
    check_tree(robot, scenario.train)
    check_wheels(robot, scenario.train)
    check_hitches(robot, scenario.train)
    check_inertia(robot, scenario)


# -- the tests -----------------------------------------------------------------------------
@pytest.mark.parametrize("source", SOURCES, ids=IDS)
def test_every_preset_and_example_exports_and_matches_its_train(
    source: str, tmp_path: Path
) -> None:
    scenario = as_scenario(source)
    path = write_urdf(source, tmp_path / "out.urdf")
    assert path == tmp_path / "out.urdf"
    check_all(load(path.read_text(encoding="utf-8"), tmp_path), scenario)


@pytest.mark.parametrize(
    "source", ["four-mecanum-trailer", "examples/omni-cart.toml", "examples/warehouse-tug.toml"]
)
def test_forward_kinematics_is_the_hitch_closure(source: str, tmp_path: Path) -> None:
    root = Path(__file__).parent.parent
    source = str(root / source) if source.endswith(".toml") else source
    check_kinematics(load(urdf(source), tmp_path), as_train(source))


def test_three_carts(tmp_path: Path) -> None:
    """Three trailers: the chain C - S1 - S2 - S3, each hitch on the body in front (the
    second and third hitch behind a trailer's axle centre, b_T2 and b_T3)."""
    train = as_train(THREE)
    robot = load(urdf(THREE), tmp_path)
    check_all(robot, as_scenario(THREE))
    check_kinematics(robot, train, seed=1)
    chain = [robot.joint_map[h.angle].parent for h in train.hitches]
    assert chain == ["C", "S1", "S2"]
    # angle 0: S3 lies b_C + b_S1 + b_T2 + b_S2 + b_T3 + b_S3 behind C
    robot.update_cfg({h.angle: 0.0 for h in train.hitches})
    names = ("b_C", "b_S1", "b_T2", "b_S2", "b_T3", "b_S3")
    behind = sum(train.parameter(n).value for n in names)
    np.testing.assert_allclose(
        robot.get_transform("S3", "base_link")[:3, 3], [-behind, 0, 0], rtol=0, atol=TOL
    )


def test_inertia_with_an_offset_centre_of_mass(tmp_path: Path) -> None:
    """Parallel axes: J_C about the reference point, the centre of mass at (xi_mC, eta_mC);
    the URDF's izz about the centre of mass plus m d^2 gives J_C back."""
    train = preset("four-mecanum-trailer").train
    masses = MASSES | {"xi_mC": 0.03, "eta_mC": -0.02, "xi_mS": -0.01, "c_w": 0.004}
    scenario = Scenario(train, masses=tuple(masses.items()))
    robot = load(urdf(scenario), tmp_path)
    check_all(robot, scenario)
    inertial = robot.link_map["C"].inertial
    d2 = 0.03**2 + 0.02**2
    assert abs(inertial.inertia[2, 2] + 8.0 * d2 - MASSES["J_C"]) < TOL
    assert abs(inertial.inertia[2, 2] - (8.0 * (0.4**2 + 0.4**2) / 12 - 8.0 * d2)) < TOL
    total = sum(link.inertial.mass for link in robot.robot.links if link.inertial is not None)
    assert total == MASSES["m_C"] + MASSES["m_S"]


def test_a_bare_train_has_no_inertia(tmp_path: Path) -> None:
    train = preset("four-mecanum-trailer").train
    robot = load(urdf(train), tmp_path)
    check_all(robot, Scenario(train))


def test_numbers_are_printed_exactly() -> None:
    """Every number in the file is the repr of its float, so it reads back bit for bit."""
    root = ET.fromstring(urdf(THREE).encode("utf-8"))
    count = 0
    for element in root.iter():
        for key, text in element.attrib.items():
            if key not in ("name", "link", "type"):
                for word in text.split():
                    assert repr(float(word)) == word, (element.tag, key, text)
                    count += 1
    assert count > 100


def _broken(text: str, old: str, new: str) -> str:
    """``text`` with the first ``old`` replaced by ``new``; with ``new`` starting with
    ``<->``, the first ``old`` and the first ``new`` swapped."""
    assert old in text
    if not new.startswith("<->"):
        return text.replace(old, new, 1)
    new = new[3:]
    assert new in text
    return text.replace(old, "\0", 1).replace(new, old, 1).replace("\0", new, 1)


@pytest.mark.parametrize(
    ("old", "new", "check"),
    [
        ('<axis xyz="0.0 1.0 0.0" />', '<axis xyz="0.0 -1.0 0.0" />', check_wheels),  # backwards
        ('xyz="0.15 0.15 0.05" rpy="0.0 0.0 0.0"', 'xyz="0.15 0.15 0.05" rpy="0.0 0.0 0.1"',
         check_wheels),  # a wheel turned
        ('xyz="-0.25 0.0 0.0"', 'xyz="-0.26 0.0 0.0"', check_hitches),  # b_front off by 1 cm
        ('xyz="-0.12 0.0 0.0"', 'xyz="-0.12 0.000001 0.0"', check_hitches),  # b_rear off axis
        ('lower="-1.4"', 'lower="-1.5"', check_hitches),  # the limit
        ('xyz="-0.12 0.0 0.0"', 'xyz="-0.13 0.0 0.0"', check_kinematics),  # the closure
        ('<axis xyz="0.0 0.0 1.0" />', '<axis xyz="0.0 0.0 -1.0" />', check_kinematics),  # sign
        ('name="phi2"', '<->name="phi3"', check_tree),  # two wheel joints swapped
        ('xyz="0.15 -0.15 0.05"', '<->xyz="-0.15 0.15 0.05"', check_wheels),  # two wheels
        ('izz="0.21333333333333337"', 'izz="0.2"', check_inertia),
    ],
    ids=["wheel axis", "wheel heading", "b_front", "b_rear", "limit", "closure",
         "hitch axis", "wheel names", "wheel places", "inertia"],
)  # fmt: skip
def test_a_wrong_model_fails_the_checks(old: str, new: str, check: object, tmp_path: Path) -> None:
    """The checks can fail: each one rejects a file with one number or name changed (and
    accepts the file as written)."""
    scenario = preset("four-mecanum-trailer")
    text = urdf(scenario)
    target = scenario if check is check_inertia else scenario.train
    check(load(text, tmp_path), target)  # type: ignore[operator]
    with pytest.raises(AssertionError):
        check(load(_broken(text, old, new), tmp_path), target)  # type: ignore[operator]


@pytest.mark.parametrize(
    ("source", "field", "allowed"),
    [(42, "source", "a preset name"), ("no-such-train", "source", "a preset name"),
     ("missing.toml", "source", "must exist")],
)  # fmt: skip
def test_a_source_that_is_not_a_train(source: object, field: str, allowed: str) -> None:
    with pytest.raises(MecatrailError) as info:
        urdf(source)  # type: ignore[arg-type]
    assert info.value.field == field and allowed in str(info.value.allowed)
    assert info.value.value is not None and str(info.value).startswith("urdf:")


def test_an_unwritable_path(tmp_path: Path) -> None:
    for path, words in ((tmp_path, "is a directory"), (tmp_path / "no" / "x.urdf", "cannot")):
        with pytest.raises(MecatrailError) as info:
            write_urdf("four-mecanum", path)
        error = info.value
        assert error.field == "urdf" and error.value == str(path) and error.allowed
        assert words in str(error) and str(path) in str(error)
    with pytest.raises(MecatrailError) as info:
        write_urdf("four-mecanum", 42)  # type: ignore[arg-type]
    assert info.value.field == "urdf" and "not a file path" in str(info.value)


@pytest.mark.parametrize(
    ("argv", "words"),
    [(["export", "four-mecanum", "--urdf", "/nonexistent/dir/x.urdf"], "cannot write"),
     (["export", "no-such-train", "--urdf", "x.urdf"], "no-such-train"),
     (["export", "four-mecanum", "--urdf", "/"], "is a directory")],
)  # fmt: skip
def test_cli_errors_are_one_line_and_status_2(
    argv: list[str], words: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "Traceback" not in lines[0]


def test_cli_writes_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "tug.urdf"
    assert main(["export", THREE, "--urdf", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    assert out.read_text(encoding="utf-8") == urdf(THREE)
