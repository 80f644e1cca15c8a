"""The generated MuJoCo model is the train: rolling radius R_C along every roller and roller
axes at the train's roller angle, both read back from the compiled model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.model import parts
from mecatrail.model.presets import preset
from mecatrail.validation.engine import compile_model
from mecatrail.validation.inspect import check_wheels
from mecatrail.validation.mjcf import mjcf, wheel_specs
from mecatrail.validation.options import PhysicsOptions
from mecatrail.validation.rollers import mesh_vertices, profile, rolling_radius


@pytest.mark.parametrize("rollers", [6, 12])
def test_rolling_radius_and_roller_angles_of_the_paper_robot(rollers: int) -> None:
    train = preset("four-mecanum-trailer").train
    pm = compile_model(train, PhysicsOptions(rollers=rollers))
    checks = {c.name: c for c in check_wheels(pm)}
    specs = {s.name: s for s in wheel_specs(train)}
    for wheel in train.bodies[0].wheels:
        check = checks[wheel.name]
        assert check.rolling.size == 720
        assert check.ripple < 0.005  # within 0.5 % of R_C over a whole turn
        assert check.roller_angles.size == rollers
        nominal = specs[wheel.name].roller_angle
        assert abs(nominal) == pytest.approx(math.pi / 4)
        assert nominal == pytest.approx(check.roller_angle)
        np.testing.assert_allclose(check.roller_angles, nominal, atol=1e-9)
    # the trailer's wheels are plain cylinders, without rollers
    assert checks["theta1"].roller_angles.size == 0


@pytest.mark.parametrize("delta", [0.3, -0.9, 0.0])
def test_any_roller_angle_and_radius(delta: float) -> None:
    body = parts.four_mecanum(roller_angle="delta")
    train = parts.train(body, [], {"R_C": 0.04, "rho": 0.2, "l_C": 0.12, "delta": delta})
    pm = compile_model(train, PhysicsOptions(rollers=8))
    for check in check_wheels(pm):
        assert check.ripple < 0.005
        assert abs(check.roller_angles).max() == pytest.approx(abs(delta), abs=1e-9)
    first = check_wheels(pm)[0]
    np.testing.assert_allclose(first.roller_angles, -delta, atol=1e-9)  # wheel 1 at -delta


def test_the_radius_measurement_can_fail() -> None:
    """A cylindrical roller (constant radius) instead of the barrel: ripple far above 0.5 %."""
    radius, r0, delta, n = 0.05, 0.035, math.pi / 4, 10
    s_max = r0 * math.tan(math.pi / n) / math.cos(delta)
    sigma, r = profile(radius, r0, delta, s_max, 21)
    wrong = mesh_vertices(sigma, np.full_like(r, r[len(r) // 2]), 24)
    gamma = np.array([0.0, math.cos(delta), math.sin(delta)])  # hub frame: z is the hub axis
    # the roller's local z is its axis: map it to gamma, its local x to the radial x
    ex, ez = np.array([1.0, 0.0, 0.0]), gamma
    ey = np.cross(ez, ex)
    rotation = np.column_stack([ex, ey, ez])
    points = []
    for k in range(n):
        c, s = math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        points.append((wrong @ rotation.T + [r0, 0.0, 0.0]) @ turn.T)
    measured = rolling_radius(np.concatenate(points), np.array([0.0, 0.0, 1.0]))
    assert np.max(np.abs(measured - radius)) / radius > 0.02
    # and the barrel itself passes the same measurement
    good = mesh_vertices(sigma, r, 48)
    points = []
    for k in range(n):
        c, s = math.cos(2 * math.pi * k / n), math.sin(2 * math.pi * k / n)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        points.append((good @ rotation.T + [r0, 0.0, 0.0]) @ turn.T)
    measured = rolling_radius(np.concatenate(points), np.array([0.0, 0.0, 1.0]))
    assert np.max(np.abs(measured - radius)) / radius < 0.005


def test_model_structure() -> None:
    text = mjcf(preset("four-mecanum-trailer").train, PhysicsOptions(rollers=10))
    assert text.count('class="roller" type="mesh"') == 40
    assert text.count("<velocity ") == 4  # the robot's wheels; the trailer's turn freely
    assert 'type="ball"' in text and "<freejoint" in text
    two = mjcf(preset("two-mecanum-trailer").train, yaw_servo=True)
    assert two.count('class="caster" type="sphere"') == 2 and 'name="drive_yaw"' in two


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"rollers": 2}, "rollers"),
        ({"rollers": 4.5}, "rollers"),
        ({"friction": -1.0}, "friction"),
        ({"timestep": 0.0}, "timestep"),
        ({"cone": "round"}, "cone"),
        ({"solref": (0.001, 1.0)}, "solref"),
        ({"mass_lead": math.nan}, "mass_lead"),
    ],
)
def test_bad_options_name_the_field(change: dict[str, object], field: str) -> None:
    with pytest.raises(MecatrailError) as info:
        PhysicsOptions(**change)  # type: ignore[arg-type]
    assert info.value.field == field
    assert field in str(info.value)
