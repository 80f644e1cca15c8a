"""The ideal dynamics against the MuJoCo contact model under the same wheel torques: the
masses are split so the lumped sums agree (checked in the compiled model), the runs agree
within a measured tolerance, and an ideal model with doubled masses fails it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.dynamic.start import split_parameters
from mecatrail.validation.dynamics import DYNAMIC_OPTIONS, compare_dynamics
from mecatrail.validation.engine import compile_model
from mecatrail.validation.inertial import split_masses
from mecatrail.validation.options import PhysicsOptions

# Measured (docs/validation.md): plan "equal", tau0 = 0.1 N m, 1 s, four-mecanum: the contact
# model's wheel rates and speed lag the ideal model's by 7.2-8.1 % of their peak with every
# roller touching (two rollers on the floor at the changeover), 0.4-0.7 % with one roller
# per wheel (DYNAMIC_OPTIONS since issue 24); with doubled masses in the ideal model by
# 84-87 %. The tolerance sits at 1.5 times the measured
# deviation, and the wrong model must exceed three times the tolerance.
_TOLERANCE_PERCENT = 12.0


@pytest.fixture(scope="module")
def split() -> tuple[object, dict[str, float]]:
    return split_parameters(preset("four-mecanum-trailer"), None)


def test_compiled_model_has_the_ideal_models_masses(split: tuple[object, dict[str, float]]) -> None:
    train, masses = split
    pm = compile_model(train, DYNAMIC_OPTIONS, masses=split_masses(train, masses, DYNAMIC_OPTIONS))  # type: ignore[arg-type]
    model = pm.model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    lead = pm.body_id("C")
    trailer = pm.body_id("S")
    total = model.body_subtreemass[lead]
    assert total == pytest.approx(masses["m_C"] + masses["m_S"], rel=1e-9)
    assert model.body_subtreemass[trailer] == pytest.approx(masses["m_S"], rel=1e-9)
    # yaw inertia of the lead body and its wheels (not the trailer) about C
    yaw = 0.0
    centre = data.xpos[lead]
    for b in range(model.nbody):
        if b == lead or (
            b != trailer and _descends(model, b, lead) and not _descends(model, b, trailer)
        ):
            rot = data.ximat[b].reshape(3, 3)
            inertia = rot @ np.diag(model.body_inertia[b]) @ rot.T
            arm = data.xipos[b] - centre
            yaw += inertia[2, 2] + model.body_mass[b] * (arm[0] ** 2 + arm[1] ** 2)
    assert yaw == pytest.approx(masses["J_C"], rel=1e-9)
    # spin inertia of a hub with its rollers about the axle
    hub = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "hub_phi1")
    axle = data.xmat[hub].reshape(3, 3)[:, 1]
    spin = 0.0
    for b in range(model.nbody):
        if _descends(model, b, hub):
            rot = data.ximat[b].reshape(3, 3)
            inertia = rot @ np.diag(model.body_inertia[b]) @ rot.T
            arm = data.xipos[b] - data.xpos[hub]
            arm = arm - axle * float(arm @ axle)
            spin += float(axle @ inertia @ axle) + model.body_mass[b] * float(arm @ arm)
    assert spin == pytest.approx(masses["J_wC"], rel=1e-9)


def _descends(model: object, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])  # type: ignore[attr-defined]
    return False


def test_too_heavy_rollers_are_refused(split: tuple[object, dict[str, float]]) -> None:
    train, masses = split
    heavy = PhysicsOptions(mass_roller=0.1)
    with pytest.raises(MecatrailError, match="J_wC"):
        split_masses(train, masses, heavy)  # type: ignore[arg-type]


def test_equal_torques_agree_and_doubled_masses_do_not() -> None:
    scenario = preset("four-mecanum")
    right = compare_dynamics(scenario, "equal")
    doubled = {"m_C": 16.0, "J_C": 2 * 0.21333333333333337, "J_wC": 2 * 0.000375}
    wrong = compare_dynamics(scenario, "equal", ideal_parameters=doubled)
    for quantity in ("phi1_dot", "phi2_dot", "phi3_dot", "phi4_dot", "v", "C"):
        assert right.deviation(quantity).percent < _TOLERANCE_PERCENT, quantity
        assert wrong.deviation(quantity).percent > 3 * _TOLERANCE_PERCENT, quantity
    assert right.deviation("psi").max < 1e-2
    assert right.ideal["phi1_dot"][-1] > 15.0  # it did accelerate


def test_cli_dynamics_prints_both_tables(capsys: pytest.CaptureFixture[str]) -> None:
    """The ideal model's table and the one with the contact model's resistance (issue 24)."""
    assert main(["validate", "four-mecanum", "--dynamics", "equal", "--t-end", "0.3"]) == 0
    out = capsys.readouterr().out
    assert "dynamics-equal:" in out and "dynamics-equal+resistance:" in out and "phi1_dot" in out


def test_cli_dynamics_with_the_default_timestep_keeps_the_documented_contacts(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """``--timestep`` set the contact time constant to the kinematic comparison's 0.01 s
    before the ``--dynamics`` branch, so ``--timestep 0.001`` (the default step) ran the
    torque comparison on contacts five times softer than ``DYNAMIC_OPTIONS`` (review of
    issue 24): the same options whether the default step is given or not."""
    import mecatrail.validation.dynamics as dynamics

    seen: list[PhysicsOptions] = []

    class Stop(Exception):  # stop before the runs
        pass

    def record(scenario: object, plan: str, options: PhysicsOptions, **kwargs: object) -> None:
        seen.append(options)
        raise Stop

    monkeypatch.setattr(dynamics, "compare_dynamics", record)
    base = ["validate", "four-mecanum", "--dynamics", "equal", "--t-end", "0.1"]
    for argv in (base, [*base, "--timestep", "0.001"], [*base, "--timestep", "0.002"]):
        with pytest.raises(Stop):
            main(argv)
    plain, given, coarse = seen
    assert plain.solref == given.solref == DYNAMIC_OPTIONS.solref
    assert given.timestep == plain.timestep == 0.001
    assert coarse.solref == (0.004, 1.0)  # two steps, as MuJoCo asks


def test_cli_dynamics_refuses_a_motion(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "four-mecanum", "--dynamics", "equal", "--motion", "forward"]) == 2
    assert "--dynamics" in capsys.readouterr().err


@pytest.mark.parametrize("value", [4, 1000, 16.5, True])
def test_mesh_resolution_is_checked(value: object) -> None:
    with pytest.raises(MecatrailError, match="mesh_around"):
        PhysicsOptions(mesh_around=value)  # type: ignore[arg-type]
