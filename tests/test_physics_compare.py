"""The ideal model against the MuJoCo contact model: low speed, high friction, they agree;
low friction, they do not (the comparison can fail)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mujoco
import pytest

from mecatrail.cli import main
from mecatrail.model.presets import preset
from mecatrail.validation.compare import Comparison, compare
from mecatrail.validation.options import PhysicsOptions

_RUNS: dict[str, Comparison] = {}


def _run(motion: str, friction: float = 1.0) -> Comparison:
    key = f"{motion}-{friction}"
    if key not in _RUNS:
        options = PhysicsOptions(friction=friction)
        _RUNS[key] = compare(preset("four-mecanum"), motion, options, t_end=4.0)
    return _RUNS[key]


@pytest.mark.slow
@pytest.mark.parametrize("motion", ["forward", "sideways", "diagonal", "rotation"])
def test_robot_follows_the_kinematic_model_within_two_percent(motion: str) -> None:
    c = _run(motion)
    assert c.distance == pytest.approx(0.2 * (4.0 - 0.25), rel=0.02)  # 0.2 m/s after the ramp
    assert c.deviation("C").percent is not None
    assert c.deviation("C").percent < 2.0
    turned = abs(float(c.ideal["psi"][-1] - c.ideal["psi"][0]))
    if motion == "rotation":
        assert 100 * c.deviation("psi").max / turned < 2.0
    else:
        assert turned < 1e-9
        assert c.deviation("psi").max < 0.01


@pytest.mark.slow
def test_low_friction_slips_and_the_comparison_fails() -> None:
    good, bad = _run("sideways"), _run("sideways", friction=0.05)
    assert bad.deviation("C").percent > 10.0  # type: ignore[operator]
    assert bad.deviation("C").max > 5 * good.deviation("C").max
    slip_good = max(s["rms"] for s in good.slip.values())
    slip_bad = max(s["rms"] for s in bad.slip.values())
    assert slip_bad > 2 * slip_good


@pytest.mark.slow
def test_hitch_angle_follows_with_the_trailer() -> None:
    """The paper's Figs. 8-10 example at 0.37 of its speed (wheel centres at 0.2 m/s): the
    hitch angle stays within 0.06 rad of the kinematic one. The largest deviation is at the
    end of the start ramp (the robot's start-up offset, amplified while the trailer swings
    round) and decays; docs/validation.md has the measured 0.042 rad and the figures."""
    c = compare(preset("four-mecanum-trailer"), "paper", PhysicsOptions(rollers=8), t_end=4.0)
    assert c.motion.scale == pytest.approx(0.372, abs=0.002)
    assert c.deviation("alpha").max < 0.06
    assert c.deviation("alpha").final < 0.02
    assert c.deviation("S").percent < 3.0  # type: ignore[operator]
    assert c.deviation("C").percent < 3.0  # type: ignore[operator]


def test_cli_exports_the_model(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "robot.xml"
    assert (
        main(["validate", "four-mecanum-trailer", "--rollers", "7", "--export-mjcf", str(out)]) == 0
    )
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 4
    assert (
        sum(1 for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH) == 28
    )


def test_cli_runs_writes_the_report_and_plots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    report = tmp_path / "report.json"
    args = ["validate", "four-mecanum", "--motion", "forward", "--t-end", "1", "--rollers", "6"]
    assert main([*args, "--output", str(report), "--plot", str(tmp_path / "fig")]) == 0
    printed = capsys.readouterr().out
    assert "max deviation" in printed and "psi" in printed
    data = json.loads(report.read_text())
    (entry,) = data["comparisons"]
    assert entry["motion"]["name"] == "forward"
    quantities = {d["quantity"]: d for d in entry["deviations"]}
    assert set(quantities) == {"C", "psi"}
    assert math.isfinite(quantities["C"]["max"])
    assert len(list((tmp_path / "fig").glob("*.png"))) == 2


@pytest.mark.parametrize(
    ("extra", "word"),
    [
        (["--rollers", "1"], "rollers"),
        (["--friction", "nan"], "--friction"),
        (["--output", "report.txt"], "--output"),
        (["--motion", "forward", "--export-mjcf", "x.xml"], "--export-mjcf"),
        (["--speed", "-1"], "speed"),
    ],
)
def test_cli_bad_input_is_one_line(
    extra: list[str], word: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert main(["validate", "four-mecanum", "--t-end", "0.5", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and word in err


@pytest.mark.slow
def test_paper_plan_keeps_the_path_and_runs_past_the_example_end() -> None:
    """The example slowed to 0.2 m/s takes 1/scale as long: same path, longer time; a run
    longer than the example's own 10 s works (differential-trailer: casters, cylinders)."""
    from mecatrail.validation.motions import plan

    slow = plan(preset("four-mecanum-trailer"), "paper")
    assert slow.t_end == pytest.approx(10.0 / slow.scale)
    c = compare(preset("differential-trailer"), "paper", t_end=11.0, speed=0.1, dt=0.05)
    assert c.ideal.t[-1] == pytest.approx(11.0)
    assert c.deviation("C").percent < 5.0  # type: ignore[operator]
    assert c.deviation("alpha").max < 0.1


def test_api_verb() -> None:
    import mecatrail as mt
    from mecatrail.core.errors import MecatrailError

    (c,) = mt.validate("four-mecanum", "forward", mt.PhysicsOptions(rollers=4), t_end=0.5)
    assert c.motion.name == "forward" and c.ideal.t[-1] == pytest.approx(0.5)
    with pytest.raises(MecatrailError) as info:
        mt.validate(42)  # type: ignore[arg-type]
    assert info.value.field == "source"
    with pytest.raises(MecatrailError, match="motion"):
        mt.validate("four-mecanum", "backflip")
