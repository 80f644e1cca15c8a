"""A table remembers its train: every command that writes a table writes a sidecar
``<stem>.meta.json`` (and a JSON table the same keys), and every command that reads one
(``view``, ``torques``, ``figures``, ``animate``, :func:`mecatrail.read_table`) needs no
``--train`` after it.

The train here is a train file in another folder than the tables, with a name that is no
preset's (``my-cart``): what a user's own train is, and what the old JSON form refused.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import mecatrail as mt
from mecatrail.cli import main
from mecatrail.io.readback import read_table
from mecatrail.io.sidecar import meta_path

PATH = ["--path", "x_S=0.2*t", "--path", "y_S=0.3*sin(0.5*t)", "--t-end", "3", "--dt", "0.1"]


def _train_file(root: Path) -> Path:
    scenario = mt.preset("differential-trailer")
    own = dataclasses.replace(scenario.train, name="my-cart")
    renamed = dataclasses.replace(scenario, train=own)
    file = root / "trains" / "cart.toml"
    file.parent.mkdir(parents=True)
    mt.write(renamed, file)
    return file


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_a_follow_table_serves_every_later_command(tmp_path: Path, suffix: str) -> None:
    train = _train_file(tmp_path)
    runs = tmp_path / "runs"
    runs.mkdir()
    table = runs / f"fwd{suffix}"
    assert main(["follow", str(train), *PATH, "--hitch-limit", "1.2", "-o", str(table)]) == 0
    meta = json.loads(meta_path(table).read_text())
    assert meta["train"] == "../trains/cart.toml" and meta["hitch_limit"] == 1.2
    assert meta["command"] == "follow"
    if suffix == ".json":  # the JSON table names the same, not the train's bare name
        assert json.loads(table.read_text())["train"] == "../trains/cart.toml"

    back = read_table(table)  # no train given
    assert back.trajectory.train == mt.read(train).train and back.hitch_limit == 1.2
    assert back.reference is not None
    t = back.trajectory.t
    np.testing.assert_allclose(back.reference[0], 0.2 * t, atol=1e-12)  # the path itself
    np.testing.assert_allclose(back.reference[1], 0.3 * np.sin(0.5 * t), atol=1e-12)

    assert main(["view", str(table), "-o", str(runs / "page.html")]) == 0
    assert main(["figures", "--trajectory", str(table), "--out", str(runs / "figs"),
                 "--format", "png"]) == 0  # fmt: skip
    torques = runs / f"tau{suffix}"
    assert main(["torques", "--trajectory", str(table), "-o", str(torques)]) == 0
    again = read_table(torques)  # the torques table names the train and the limit on
    assert again.hitch_limit == 1.2 and again.trajectory.train == back.trajectory.train
    assert again.reference is not None  # x_ref, y_ref kept
    np.testing.assert_array_equal(again.reference[0], back.reference[0])
    np.testing.assert_array_equal(again.reference[1], back.reference[1])
    assert main(["view", str(torques), "-o", str(runs / "tau.html")]) == 0

    moved = tmp_path / "elsewhere"  # the train file and the tables move together
    shutil.copytree(tmp_path / "trains", moved / "trains")
    shutil.copytree(runs, moved / "runs")
    shutil.rmtree(tmp_path / "trains")
    assert read_table(moved / "runs" / f"fwd{suffix}").trajectory.train == back.trajectory.train


def test_simulate_and_dynamics_tables_name_their_train_and_masses(tmp_path: Path) -> None:
    train = _train_file(tmp_path)
    sim = tmp_path / "sim.csv"
    args = ["simulate", str(train), "--t-end", "0.5", "--param", "b_S=0.2", "-o", str(sim)]
    assert main(args) == 0
    back = read_table(sim)
    assert back.trajectory.train == mt.read(train).train.with_parameters({"b_S": 0.2})

    dyn = tmp_path / "dyn.json"
    args = ["dynamics", str(train), "--torque", "tau1=0.02", "--param", "m_C=9", "--t-end", "0.5",
            "--dt", "0.05", "-o", str(dyn)]  # fmt: skip
    assert main(args) == 0
    assert read_table(dyn).masses is not None and read_table(dyn).masses["m_C"] == 9.0  # type: ignore[index]
    out = tmp_path / "tau.csv"
    assert main(["torques", "--trajectory", str(dyn), "-o", str(out)]) == 0
    found = mt.read_table(out).extras["tau1"]
    # the torques with the run's mass m_C = 9 reproduce the torque that drove it; the file's
    # m_C (8) would not
    np.testing.assert_allclose(found, 0.02, atol=1e-8)


def test_odometry_names_its_train_and_its_log(tmp_path: Path) -> None:
    train = _train_file(tmp_path)
    truth = mt.simulate(train, t_end=0.5, dt=0.05)
    log = tmp_path / "log.csv"
    log.write_text(
        "t,phi1,phi2,alpha\n"
        + "".join(f"{r[0]!r},{r[1]!r},{r[2]!r},{r[3]!r}\n" for r in np.column_stack(
            [truth.t, truth["phi1"], truth["phi2"], truth["alpha"]]).tolist())
    )  # fmt: skip
    out = tmp_path / "poses" / "odo.csv"
    out.parent.mkdir()
    assert main(["odometry", str(train), "--log", str(log), "-o", str(out)]) == 0
    meta = json.loads(meta_path(out).read_text())
    assert meta["train"] == "../trains/cart.toml" and meta["inputs"] == {"log": "../log.csv"}
    assert read_table(out).trajectory.train == mt.read(train).train


def test_a_json_table_naming_its_train_by_name_agrees_with_a_sidecar_naming_the_file(
    tmp_path: Path,
) -> None:
    """``Trajectory.to_json`` names the train by its name; a sidecar naming the file with
    that train is no contradiction, one naming another train is."""
    train = _train_file(tmp_path)
    table = tmp_path / "trains" / "run.json"
    mt.simulate(train, t_end=0.2, dt=0.1).to_json(table)
    sidecar = meta_path(table)
    sidecar.write_text(json.dumps({"train": "cart.toml"}))
    assert read_table(table).trajectory.train.name == "my-cart"
    sidecar.write_text(json.dumps({"train": "differential-trailer"}))
    with pytest.raises(mt.MecatrailError, match="names the train 'my-cart', its sidecar"):
        read_table(table)
