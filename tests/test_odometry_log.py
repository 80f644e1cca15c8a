"""Logs for odometry: formats (CSV, Parquet, ROS 1 and ROS 2 bags), options (ticks, wrap,
column map, flip) and bad logs, each refused with one line naming the row and column and
exit status 2; garbage CSV files never raise anything but the package's error."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.estimation import LogOptions, odometry, read_log
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate

TRAIN = preset("four-mecanum").train
WHEELS = ("phi1", "phi2", "phi3", "phi4")


@pytest.fixture(scope="module")
def traj():  # type: ignore[no-untyped-def]
    return simulate("four-mecanum", {"phi3_dot": "15 - 2*t"}, t_end=2.0, dt=0.01)


def _write(path: Path, header: list[str], rows: list[list[object]]) -> Path:
    lines = [",".join(header)] + [",".join(str(c) for c in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _csv(traj, path: Path, names=("t", *WHEELS)) -> Path:  # type: ignore[no-untyped-def]
    rows = [[repr(float(traj[n][k])) for n in names] for k in range(traj.t.size)]
    return _write(path, list(names), rows)


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    status = main(list(argv))
    err = capsys.readouterr().err
    return status, err


def test_cli_replays_a_csv_log(traj, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    log = _csv(traj, tmp_path / "log.csv")
    out, report = tmp_path / "poses.csv", tmp_path / "report.json"
    status = main(
        [
            "odometry",
            "four-mecanum",
            "--log",
            str(log),
            "--output",
            str(out),
            "--report",
            str(report),
        ]
    )
    assert status == 0
    assert "0 intervals flagged" in capsys.readouterr().out
    header = out.read_text().splitlines()[0].split(",")
    assert header == list(traj.columns)
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.abs(data[:, 1] - traj["x_C"]).max() < 1e-6
    assert '"flagged_intervals": 0' in report.read_text()


BAD = {
    "time repeats": ([0.0, 0.01, 0.01], None, "row 3 (line 4), column 't' repeats the time"),
    "time goes back": ([0.0, 0.02, 0.01], None, "row 3 (line 4), column 't' goes back in time"),
    "NaN": ([0.0, 0.01, 0.02], ("phi2", 2, "nan"), "row 2 (line 3), column 'phi2' is NaN"),
    "empty": ([0.0, 0.01, 0.02], ("phi3", 3, ""), "row 3 (line 4), column 'phi3' is empty"),
    "text": ([0.0, 0.01, 0.02], ("phi1", 1, "abc"), "row 1 (line 2), column 'phi1' is not a nu"),
    "gap": ([0.0, 0.01, 0.9], None, "row 3 (line 4), column 't': a gap of 0.89 s"),
    "jump": ([0.0, 0.01, 0.02], ("phi4", 2, "50"), "row 2 (line 3), column 'phi4' jumps by"),
}


@pytest.mark.parametrize("case", BAD, ids=list(BAD))
def test_a_bad_log_is_one_line_and_exit_2(case: str, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    times, cell, message = BAD[case]
    rows: list[list[object]] = [
        [t, 0.1 * k, 0.1 * k, 0.1 * k, 0.1 * k] for k, t in enumerate(times)
    ]
    if cell is not None:
        name, row, value = cell
        rows[row - 1][1 + WHEELS.index(name)] = value
    log = _write(tmp_path / "bad.csv", ["t", *WHEELS], rows)
    out = str(tmp_path / "o.csv")
    status, err = _run(capsys, "odometry", "four-mecanum", "--log", str(log), "--output", out)
    assert status == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert message in err, err


def test_a_missing_wheel_column_is_named(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    log = _write(
        tmp_path / "bad.csv", ["t", "phi1", "phi2", "phi4"], [[0, 0, 0, 0], [0.1, 1, 1, 1]]
    )
    status, err = _run(capsys, "odometry", "four-mecanum", "--log", str(log), "-o", "x.csv")
    assert status == 2 and "no column 'phi3'" in err and "t, phi1, phi2, phi4" in err


def test_skip_bad_rows_drops_and_counts(traj, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = _csv(traj, tmp_path / "log.csv")
    lines = path.read_text().splitlines()
    lines[10] = lines[10].replace(lines[10].split(",")[2], "oops")  # a bad cell
    lines[20] = lines[19]  # a repeated time
    cells = lines[30].split(",")
    cells[1] = "99"  # a spike
    lines[30] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "o.csv"
    assert main(["odometry", "four-mecanum", "--log", str(path), "-o", str(out)]) == 2
    capsys.readouterr()
    assert (
        main(["odometry", "four-mecanum", "--log", str(path), "-o", str(out), "--skip-bad-rows"])
        == 0
    )
    assert "3 bad rows skipped" in capsys.readouterr().out
    est = odometry("four-mecanum", path, options=LogOptions(skip_bad_rows=True))
    assert est.t.size == traj.t.size - 3
    assert abs(float(est["x_C"][-1] - traj["x_C"][-1])) < 1e-4


def test_ticks_wrap_column_map_and_flip(traj, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    ticks = 4096
    header = ["t", "fl", "fr", "rl", "rr"]
    rows = []
    for k in range(traj.t.size):
        counts = [round(float(traj[w][k]) * ticks / (2 * math.pi)) for w in WHEELS]
        counts[1] = -counts[1]  # counts backwards
        rows.append([repr(float(traj.t[k])), *((c + 60000) % 2**16 for c in counts)])
    path = _write(tmp_path / "ticks.csv", header, rows)
    options = LogOptions(
        columns=dict(zip(WHEELS, header[1:], strict=True)),
        ticks_per_rev=ticks,
        wrap=16,
        flip=("phi2",),
    )
    log = read_log(path, TRAIN, options)
    for w in WHEELS:
        steps = np.diff(log[w]) - np.diff(traj[w])
        assert np.abs(steps).max() < 2 * (2 * math.pi / ticks)  # quantisation only
    est = odometry("four-mecanum", log)
    assert abs(float(est["x_C"][-1] - traj["x_C"][-1])) < 1e-3
    unwrapped = read_log(
        path,
        TRAIN,
        LogOptions(
            columns=options.columns, ticks_per_rev=ticks, flip=("phi2",), max_wheel_rate=1e9
        ),
    )
    assert np.abs(unwrapped["phi1"] - log["phi1"]).max() > 1.0  # without --wrap it is wrong
    with pytest.raises(MecatrailError, match="jumps by"):
        read_log(path, TRAIN, LogOptions(columns=options.columns, ticks_per_rev=ticks))
    with pytest.raises(MecatrailError, match="give ticks_per_rev"):
        LogOptions(wrap=16)


def test_cli_options_reach_the_reader(traj, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    names = ("t", *WHEELS)
    rows = [[repr(float(traj[n][k])) * 1 for n in names] for k in range(traj.t.size)]
    for row in rows:
        row[2] = repr(-float(row[2]))
    path = _write(tmp_path / "renamed.csv", ["time", "a", "b", "c", "d"], rows)
    out = tmp_path / "o.csv"
    argv = [
        "odometry",
        "four-mecanum",
        "--log",
        str(path),
        "-o",
        str(out),
        "--flip",
        "phi2",
        "--column",
        "t=time",
        "--column",
        "phi1=a",
        "--column",
        "phi2=b",
        "--column",
        "phi3=c",
        "--column",
        "phi4=d",
    ]
    assert main(argv) == 0
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.abs(data[:, 1] - traj["x_C"]).max() < 1e-6
    capsys.readouterr()
    assert main([*argv[:6], "--flip", "phi9"]) == 2
    assert "flip: 'phi9'" in capsys.readouterr().err


def test_parquet_log(traj, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({n: np.asarray(traj[n]) for n in ("t", *WHEELS)})
    pq.write_table(table, tmp_path / "log.parquet")
    est = odometry("four-mecanum", tmp_path / "log.parquet")
    same = odometry("four-mecanum", {n: traj[n] for n in ("t", *WHEELS)})
    assert np.abs(est.q - same.q).max() < 1e-12
    bad = pa.table({"t": [0.0, 0.1], **{w: pa.array(["a", "b"]) for w in WHEELS}})
    pq.write_table(bad, tmp_path / "bad.parquet")
    with pytest.raises(MecatrailError, match="holds string, not numbers"):
        odometry("four-mecanum", tmp_path / "bad.parquet")


def _bag(traj, path: Path, version: int, joints: dict[str, str], storage: str = "sqlite3"):  # type: ignore[no-untyped-def]
    from rosbags.typesys import Stores, get_typestore

    ros1 = version == 1
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    joint_state = store.types["sensor_msgs/msg/JointState"]
    imu_type = store.types["sensor_msgs/msg/Imu"]
    header_t = store.types["std_msgs/msg/Header"]
    time_t = store.types["builtin_interfaces/msg/Time"]
    quat, vec = (
        store.types["geometry_msgs/msg/Quaternion"],
        store.types["geometry_msgs/msg/Vector3"],
    )
    if ros1:
        from rosbags.rosbag1 import Writer as Writer1

        writer = Writer1(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer(path, version=9, storage_plugin=plugin)
    t0 = 1_700_000_000.0
    with writer:
        js = writer.add_connection("/joint_states", joint_state.__msgtype__, typestore=store)
        imu = writer.add_connection("/imu", imu_type.__msgtype__, typestore=store)
        for k in range(traj.t.size):
            stamp = t0 + float(traj.t[k])
            sec = int(stamp)
            ns = round((stamp - sec) * 1e9)
            head = (
                header_t(seq=k, stamp=time_t(sec=sec, nanosec=ns), frame_id="base")
                if ros1
                else header_t(stamp=time_t(sec=sec, nanosec=ns), frame_id="base")
            )
            names = list(joints.values())
            msg = joint_state(
                header=head,
                name=names,
                position=np.array([float(traj[w][k]) for w in joints]),
                velocity=np.array([], dtype=float),
                effort=np.array([], dtype=float),
            )
            psi = float(traj["psi"][k])
            q = quat(x=0.0, y=0.0, z=math.sin(psi / 2), w=math.cos(psi / 2))
            zero = np.zeros(9)
            imu_msg = imu_type(
                header=head,
                orientation=q,
                orientation_covariance=zero,
                angular_velocity=vec(x=0.0, y=0.0, z=0.0),
                angular_velocity_covariance=zero,
                linear_acceleration=vec(x=0.0, y=0.0, z=0.0),
                linear_acceleration_covariance=zero,
            )
            stamp_ns = sec * 10**9 + ns
            ser = store.serialize_ros1 if ros1 else store.serialize_cdr
            writer.write(js, stamp_ns, ser(msg, joint_state.__msgtype__))
            writer.write(imu, stamp_ns, ser(imu_msg, imu_type.__msgtype__))
    return path


@pytest.mark.parametrize("kind", ["ros2-sqlite3", "ros2-mcap", "ros1"])
def test_ros_bag_replays(kind: str, traj, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    joints = {w: f"{w}_wheel_joint" for w in WHEELS}
    version, storage = (1, "") if kind == "ros1" else (2, kind.split("-")[1])
    path = _bag(traj, tmp_path / ("log.bag" if version == 1 else "log"), version, joints, storage)
    flags = [a for w, j in joints.items() for a in ("--joint", f"{w}={j}")]
    out = tmp_path / "o.csv"
    argv = ["odometry", "four-mecanum", "--log", str(path), "-o", str(out), *flags]
    assert main([*argv, "--imu-topic", "/imu"]) == 0, capsys.readouterr().err
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.abs(data[:, 0] - traj.t).max() < 1e-6
    assert np.abs(data[:, 1] - traj["x_C"]).max() < 1e-6
    assert np.abs(data[:, 3] - traj["psi"]).max() < 1e-6
    capsys.readouterr()
    assert main([*argv, "--topic", "/nothing"]) == 2
    assert "no topic '/nothing'" in capsys.readouterr().err
    assert main(argv[:6]) == 2  # joints not mapped
    assert "no column 'phi1'" in capsys.readouterr().err


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    data=st.one_of(
        st.binary(max_size=300),
        st.text(
            alphabet=st.sampled_from("t,phi1234\n\r\"' .-+e0123456789naif_x\x00"), max_size=300
        ),
        st.lists(
            st.lists(
                st.one_of(
                    st.floats(allow_nan=True, allow_infinity=True).map(repr), st.text(max_size=4)
                ),
                min_size=4,
                max_size=6,
            ),
            max_size=8,
        ).map(lambda rows: "t,phi1,phi2,phi3,phi4\n" + "\n".join(",".join(r) for r in rows)),
    )
)
def test_garbage_csv_raises_only_the_package_error(data: bytes | str, tmp_path: Path) -> None:
    path = tmp_path / "garbage.csv"
    if isinstance(data, str):
        path.write_text(data, encoding="utf-8", errors="surrogatepass")
    else:
        path.write_bytes(data)
    try:
        est = odometry("four-mecanum", path)
    except MecatrailError:
        return
    assert np.all(np.isfinite(est.q)) and np.all(np.isfinite(est.qdot))


def test_the_example_log_replays_and_its_poses_read_back(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from mecatrail.io.readback import read_trajectory

    example = Path(__file__).parent.parent / "examples" / "odometry-log.csv"
    out = tmp_path / "poses.csv"
    argv = ["odometry", "four-mecanum-trailer", "--log", str(example), "-o", str(out)]
    assert main(argv) == 0
    assert "0 intervals flagged" in capsys.readouterr().out
    est = odometry("four-mecanum-trailer", example)
    back = read_trajectory(out, "four-mecanum-trailer")
    assert np.array_equal(back.q, est.q) and np.array_equal(back.qdot, est.qdot)
    assert main(["figures", "--trajectory", str(out), "--train", "four-mecanum-trailer",
                 "--out", str(tmp_path / "figs"), "--dpi", "40"]) == 0  # fmt: skip
    assert {p.name for p in (tmp_path / "figs").iterdir()} == {
        "top-poses.png",
        "coordinates-poses.png",
    }
    (tmp_path / "short.csv").write_text("t,x_C\n0,0\n1,1\n")
    with pytest.raises(MecatrailError, match="no column 'y_C'"):
        read_trajectory(tmp_path / "short.csv", "four-mecanum-trailer")


def test_a_hitch_joint_from_the_same_joint_state(tmp_path: Path) -> None:
    traj = simulate("four-mecanum-trailer", t_end=1.0, dt=0.01)
    joints = {**{w: f"{w}_wheel_joint" for w in WHEELS}, "alpha": "hitch_joint"}
    path = _bag(traj, tmp_path / "log", 2, joints)
    est = odometry("four-mecanum-trailer", path, options=LogOptions(joints=joints))
    for name in ("x_C", "y_C", "psi", "x_S", "y_S", "alpha"):
        assert np.abs(est[name] - traj[name]).max() < 1e-8, name
