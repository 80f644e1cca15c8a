"""Runs as MCAP for Foxglove, read back with the MCAP reader and the protobuf decoder.

Every body's frame at every sample against the table's coordinates, the trailer's heading
computed here from the table's columns (eq. 24: the lead heading plus the hitch angles up
to the trailer), every wheel's angle from its rotation matrix; the scene's reference path
against the follow table's ``x_ref``, ``y_ref``; the channels as docs/export.md names them;
the CLI's ``--mcap`` on simulate, follow, odometry and export; bad input.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import mecatrail as mt
from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.export import frames
from mecatrail.export.mcap import write_mcap
from mecatrail.io.readback import read_table
from mecatrail.simulation.trajectory import Trajectory

TOL = 1e-12
PATH = ["--path", "x_S=0.3*t", "--path", "y_S=0.5*sin(0.4*t)"]


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _read(path: Path) -> dict[str, Any]:
    """Everything in the file: the frames by child (times, parent, translation, quaternion),
    the scene, the state rows, the channels and schemas, the metadata."""
    tf: dict[str, dict[str, list[Any]]] = {}
    scenes, states, stamps = [], [], []
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        channels = {
            c.topic: (c.message_encoding, summary.schemas[c.schema_id])
            for c in summary.channels.values()
        }
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for _, channel, message, decoded in reader.iter_decoded_messages(
            topics=["/mecatrail/tf", "/mecatrail/scene"]
        ):
            if channel.topic == "/mecatrail/scene":
                scenes.append(decoded)
                continue
            stamps.append(message.log_time)
            for frame in decoded.transforms:
                rows = tf.setdefault(
                    frame.child_frame_id, {"parent": [], "t": [], "xyz": [], "q": []}
                )
                rows["parent"].append(frame.parent_frame_id)
                rows["t"].append(frame.timestamp.seconds * 10**9 + frame.timestamp.nanos)
                rows["xyz"].append([frame.translation.x, frame.translation.y, frame.translation.z])
                r = frame.rotation
                rows["q"].append([r.x, r.y, r.z, r.w])
        stream.seek(0)
        for _, _, message in make_reader(stream).iter_messages(topics=["/mecatrail/state"]):
            states.append((message.log_time, json.loads(message.data)))
    return {
        "tf": {
            k: {n: np.array(v) if n != "parent" else v for n, v in d.items()} for k, d in tf.items()
        },
        "scenes": scenes,
        "states": states,
        "stamps": np.array(stamps),
        "channels": channels,
        "metadata": metadata,
    }


def _matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of quaternions ``(x, y, z, w)``, shape ``(N, 3, 3)``."""
    x, y, z, w = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def pose_error(path: Path, trajectory: Trajectory) -> float:
    """The largest difference between the file's frames and the table: every body's x, y
    and heading (a trailer's: the lead heading plus the hitch angles up to it, summed
    here), every wheel's angle about its axle; every log time."""
    content = _read(path)
    tf = content["tf"]
    train = trajectory.train
    t_ns = np.rint(trajectory.t * 1e9).astype(np.int64)
    assert np.array_equal(content["stamps"], t_ns)
    heading = trajectory[train.bodies[0].heading].copy()
    worst = 0.0
    for k, body in enumerate(train.bodies):
        if k > 0:
            heading = heading + trajectory[train.hitches[k - 1].angle]
        rows = tf[body.name]
        assert set(rows["parent"]) == {"world"} and np.array_equal(rows["t"], t_ns)
        x, y = (trajectory[n] for n in body.position)
        q = rows["q"]
        got = 2 * np.arctan2(q[:, 2], q[:, 3])
        worst = max(
            worst,
            float(np.abs(rows["xyz"][:, 0] - x).max()),
            float(np.abs(rows["xyz"][:, 1] - y).max()),
            float(np.abs(rows["xyz"][:, 2]).max()),
            float(np.abs(_wrap(got - heading)).max()),
            float(np.abs(q[:, :2]).max()),
        )
        values = train.parameter_symbols
        for wheel in body.wheels:
            rows = tf[f"{body.name}/{wheel.name}"]
            assert set(rows["parent"]) == {body.name}
            centre = [float(e.subs(values)) for e in (*wheel.position, wheel.radius)]
            matrix = _matrix(rows["q"])
            gamma = float(wheel.heading.subs(values))
            axle = np.array([-math.sin(gamma), math.cos(gamma), 0.0])  # the wheel's y
            angle = np.arctan2(-matrix[:, 2, 0], matrix[:, 2, 2])  # about the axle
            worst = max(
                worst,
                float(np.abs(rows["xyz"] - centre).max()),
                float(np.abs(matrix[:, :, 1] - axle).max()),
                float(np.abs(_wrap(angle - trajectory[wheel.name])).max()),
            )
    return worst


@pytest.fixture(scope="module")
def run() -> Trajectory:
    """The paper's train turning hard: the hitch angle reaches pi/2."""
    return mt.simulate("four-mecanum-trailer", t_end=6.0, dt=0.05)


def test_every_pose_reads_back_to_1e_12(run: Trajectory, tmp_path: Path) -> None:
    assert float(np.abs(run["alpha"]).max()) > 1.0  # the alpha sum matters
    path = write_mcap(run, tmp_path / "run.mcap")
    assert pose_error(path, run) <= TOL
    assert sorted(_read(path)["tf"]) == ["C", "C/phi1", "C/phi2", "C/phi3", "C/phi4", "S",
                                         "S/theta1", "S/theta2"]  # fmt: skip


def test_a_heading_without_the_alpha_sum_is_caught(
    run: Trajectory, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def wrong(trajectory: Trajectory) -> dict[str, tuple[np.ndarray, ...]]:
        psi = trajectory[trajectory.train.bodies[0].heading]
        return {
            b.name: (trajectory[b.position[0]], trajectory[b.position[1]], psi)
            for b in trajectory.train.bodies
        }

    monkeypatch.setattr(frames, "poses", wrong)
    path = write_mcap(run, tmp_path / "wrong.mcap")
    assert pose_error(path, run) > 0.5


def test_a_wrong_wheel_order_is_caught(
    run: Trajectory, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    original = frames.frame_rows

    def swapped(trajectory: Trajectory, wheels: bool = True) -> list[Any]:
        rows = original(trajectory, wheels)
        swap = {"C/phi1": "C/phi2", "C/phi2": "C/phi1"}  # phi1's frame named phi2's
        return [(parent, swap.get(child, child), *rest) for parent, child, *rest in rows]

    monkeypatch.setattr(frames, "frame_rows", swapped)
    path = write_mcap(run, tmp_path / "swapped.mcap")
    assert pose_error(path, run) > 0.1


def test_channels_schemas_state_and_metadata_as_documented(run: Trajectory, tmp_path: Path) -> None:
    path = write_mcap(run, tmp_path / "run.mcap", metadata={"command": "test"})
    content = _read(path)
    channels = {t: (enc, s.name, s.encoding) for t, (enc, s) in content["channels"].items()}
    assert channels == {
        "/mecatrail/tf": ("protobuf", "foxglove.FrameTransforms", "protobuf"),
        "/mecatrail/scene": ("protobuf", "foxglove.SceneUpdate", "protobuf"),
        "/mecatrail/state": ("json", "mecatrail.State", "jsonschema"),
    }
    schema = json.loads(content["channels"]["/mecatrail/state"][1].data)
    names = [*run.columns, "chi"]
    assert list(schema["properties"]) == names
    assert schema["properties"]["x_C_dot"]["description"] == "[m/s]"
    states = content["states"]
    assert len(states) == run.t.size
    assert [stamp for stamp, _ in states] == np.rint(run.t * 1e9).astype(np.int64).tolist()
    table = np.array([[row[n] for n in names] for _, row in states])
    expected = np.column_stack([run[n] for n in run.columns[1:]])
    assert np.array_equal(table[:, 0], run.t) and np.array_equal(table[:, 1:-1], expected)
    np.testing.assert_allclose(table[:, -1], run["psi"] + run["alpha"], rtol=0, atol=TOL)
    meta = content["metadata"]["mecatrail"]
    assert meta["train"] == run.train.name and meta["start_ns"] == "0"
    assert meta["command"] == "test"
    (scene,) = content["scenes"]
    ids = [e.id for e in scene.entities]
    assert ids == ["C", "S", "path/C", "path/S"]  # no reference: a simulated run
    lead = scene.entities[0]
    assert lead.frame_id == "C" and lead.frame_locked
    assert len(lead.lines) == 1 + 4 + 1 + 1  # hull, wheels, stripes, the rod to Q


def test_start_shifts_the_log_times(run: Trajectory, tmp_path: Path) -> None:
    start = 1_700_000_000 * 10**9
    path = write_mcap(run, tmp_path / "run.mcap", start=start)
    stamps = _read(path)["stamps"]
    assert np.array_equal(stamps - start, np.rint(run.t * 1e9).astype(np.int64))


def test_the_outline_is_the_top_views(run: Trajectory, tmp_path: Path) -> None:
    from mecatrail.present.topview import shapes

    path = write_mcap(run, tmp_path / "run.mcap")
    (scene,) = _read(path)["scenes"]
    for entity, shape in zip(scene.entities[:2], shapes(run.train), strict=True):
        hull = np.array([[p.x, p.y] for p in entity.lines[0].points])
        assert np.array_equal(hull, shape.hull)


@pytest.mark.slow
def test_a_60_s_run_at_100_hz_reads_back_under_10_mb(tmp_path: Path) -> None:
    traj = mt.simulate("four-mecanum-trailer", t_end=60.0, dt=0.01)
    path = write_mcap(traj, tmp_path / "long.mcap")
    assert path.stat().st_size < 10 * 2**20
    assert traj.t.size == 6001
    assert pose_error(path, traj) <= TOL


def _follow_reference(scene: Any) -> np.ndarray:
    (entity,) = [e for e in scene.entities if e.id == "reference"]
    assert entity.frame_id == "world"
    return np.array([[p.x, p.y] for p in entity.lines[0].points])


def test_follow_mcap_draws_the_reference_path(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    out, table = tmp_path / "f.mcap", tmp_path / "f.csv"
    argv = ["follow", "four-mecanum-trailer", *PATH, "--t-end", "4", "--dt", "0.1"]
    assert main([*argv, "--mcap", str(out), "-o", str(table)]) == 0
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out.count("\n") == 1  # the summary alone
    back = read_table(table)
    reference = np.column_stack(back.reference) if back.reference else None
    assert reference is not None
    t = back.trajectory.t
    np.testing.assert_allclose(
        reference, np.column_stack([0.3 * t, 0.5 * np.sin(0.4 * t)]), atol=TOL
    )
    content = _read(out)
    assert np.array_equal(_follow_reference(content["scenes"][0]), reference)
    assert pose_error(out, back.trajectory) <= TOL
    rows = [row for _, row in content["states"]]
    assert [r["x_ref"] for r in rows] == reference[:, 0].tolist()
    again = tmp_path / "again.mcap"  # the table, exported
    assert main(["export", str(table), "--mcap", str(again)]) == 0
    captured = capfd.readouterr()
    assert captured.out == f"wrote {again}\n" and captured.err == ""
    assert np.array_equal(_follow_reference(_read(again)["scenes"][0]), reference)
    assert pose_error(again, back.trajectory) <= TOL
    only = tmp_path / "only.mcap"  # --mcap instead of --output
    assert main([*argv, "--mcap", str(only)]) == 0
    assert pose_error(only, back.trajectory) <= TOL


def test_simulate_mcap_instead_of_stdout(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    out, table = tmp_path / "s.mcap", tmp_path / "s.csv"
    argv = ["simulate", "four-mecanum-trailer", "--t-end", "2", "--dt", "0.1"]
    assert main([*argv, "--mcap", str(out)]) == 0
    captured = capfd.readouterr()
    assert captured.out == "" and captured.err == ""
    assert main([*argv, "--mcap", str(tmp_path / "both.mcap"), "-o", str(table)]) == 0
    assert capfd.readouterr().err == ""
    back = read_table(table).trajectory
    assert pose_error(out, back) <= TOL and pose_error(tmp_path / "both.mcap", back) <= TOL
    json_table, again = tmp_path / "s.json", tmp_path / "again.mcap"
    assert main([*argv, "-o", str(json_table)]) == 0
    assert main(["export", str(json_table), "--mcap", str(again)]) == 0
    assert capfd.readouterr().out == f"wrote {again}\n"
    assert pose_error(again, read_table(json_table).trajectory) <= TOL


def test_odometry_mcap(run: Trajectory, tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "log.csv"
    names = ["t", "phi1", "phi2", "phi3", "phi4", "alpha"]
    rows = np.column_stack([run[n] for n in names]).tolist()
    log.write_text(",".join(names) + "\n" + "".join(",".join(map(repr, r)) + "\n" for r in rows))
    out, poses = tmp_path / "o.mcap", tmp_path / "o.csv"
    argv = ["odometry", "four-mecanum-trailer", "--log", str(log)]
    assert main([*argv, "--mcap", str(out), "-o", str(poses)]) == 0
    assert capfd.readouterr().err == ""
    assert pose_error(out, read_table(poses).trajectory) <= TOL
    assert main([*argv, "--mcap", str(tmp_path / "only.mcap")]) == 0
    assert pose_error(tmp_path / "only.mcap", read_table(poses).trajectory) <= TOL


def _one_line(capfd: pytest.CaptureFixture[str], argv: list[str], *words: str) -> None:
    assert main(argv) == 2
    captured = capfd.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    for word in words:
        assert word in lines[0], lines[0]


def test_bad_input_is_one_line(
    run: Trajectory, tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    bare = tmp_path / "bare.csv"
    run.to_csv(bare)  # no sidecar: the table names no train
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x_C\n0,oops\n")
    out = str(tmp_path / "x.mcap")
    _one_line(capfd, ["export", str(tmp_path / "none.csv"), "--mcap", out], "does not exist")
    _one_line(capfd, ["export", str(bad), "--train", "four-mecanum", "--mcap", out], "'oops'")
    _one_line(capfd, ["export", str(bare), "--mcap", out], "does not name its train", "--train")
    missing = str(tmp_path / "no" / "x.mcap")
    _one_line(capfd, ["export", str(bare), "--train", "four-mecanum-trailer", "--mcap", missing],
              "--mcap", "does not exist")  # fmt: skip
    folder = tmp_path / "folder.mcap"
    folder.mkdir()
    _one_line(capfd, ["simulate", "four-mecanum", "--mcap", str(folder)], "--mcap", "folder")
    _one_line(capfd, ["simulate", "four-mecanum", "--mcap", str(tmp_path / "x.bag")], ".mcap")
    _one_line(capfd, ["follow", "four-mecanum-trailer", *PATH, "--t-end", "1"], "--mcap")
    assert not (tmp_path / "x.mcap").exists()


def test_bad_input_to_the_api_names_field_value_allowed(run: Trajectory, tmp_path: Path) -> None:
    with pytest.raises(MecatrailError) as err:
        write_mcap(run, tmp_path / "run.txt")
    assert (err.value.field, err.value.value) == ("path", str(tmp_path / "run.txt"))
    assert err.value.allowed and ".mcap" in err.value.allowed
    q = run.q.copy()
    q[3, 1] = math.nan
    broken = Trajectory(run.train, run.t, q, run.qdot)
    with pytest.raises(MecatrailError, match=r"'y_C' is nan at row 4") as err:
        write_mcap(broken, tmp_path / "nan.mcap")
    assert err.value.field == "y_C" and err.value.allowed == "finite numbers"
    assert not (tmp_path / "nan.mcap").exists()
    with pytest.raises(MecatrailError, match="start = 0 ns is outside") as err:
        write_mcap(Trajectory(run.train, run.t - 1.0, run.q, run.qdot), tmp_path / "neg.mcap")
    assert err.value.field == "t" and err.value.value == -1.0
    with pytest.raises(MecatrailError, match="not a trajectory or a table") as err:
        write_mcap("run.csv", tmp_path / "s.mcap")  # type: ignore[arg-type]
    assert err.value.field == "run"
    long = tmp_path / ("r" * 300 + ".mcap")  # a name no file system takes
    with pytest.raises(MecatrailError, match="cannot write") as err:
        write_mcap(run, long)
    assert (err.value.field, err.value.allowed) == ("path", "a writable file")


def test_without_the_export_extra_the_cli_says_what_to_install(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "mcap_protobuf.schema", None)  # as if not installed
    out = tmp_path / "s.mcap"
    argv = ["simulate", "four-mecanum", "--t-end", "1", "--mcap", str(out)]
    _one_line(capfd, argv, "mcap_protobuf.schema is not installed", "mecatrail[export]")
    assert not out.exists()
