"""The one reader of trajectory tables (:mod:`mecatrail.io.readback`): round trips of every
format, rates estimated to second order, and each hostile table's error (field, value,
allowed values and, in CSV, the line); the commands that read tables exit 2 with one line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.formats.reader import read_columns
from mecatrail.io.readback import read_reference, read_table, read_trajectory
from mecatrail.model import parts
from mecatrail.model.presets import preset
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

TRAIN = "four-mecanum-trailer"


@pytest.fixture(scope="module")
def traj() -> Trajectory:
    return simulate(TRAIN, t_end=1.0, dt=0.05)


def _write(traj: Trajectory, path: Path, extras: dict[str, np.ndarray] | None = None) -> Path:
    """``traj`` (and ``extras``) as a table at ``path``, by its suffix, the way the commands
    write them (CSV and JSON by the trajectory itself, Parquet by pyarrow)."""
    columns = {name: traj[name] for name in traj.columns} | (extras or {})
    if path.suffix == ".parquet":
        pq.write_table(pa.table(columns), path)
    elif path.suffix == ".json":
        data = json.loads(traj.to_json())
        data["columns"] = {k: np.asarray(v).tolist() for k, v in columns.items()}
        path.write_text(json.dumps(data))
    else:
        rows = np.column_stack(list(columns.values())).tolist()
        path.write_text("\n".join([",".join(columns), *(",".join(map(repr, r)) for r in rows)]))
    return path


@pytest.mark.parametrize("suffix", [".csv", ".json", ".parquet"])
def test_round_trip_gives_the_same_doubles(traj: Trajectory, tmp_path: Path, suffix: str) -> None:
    tau = np.sin(traj.t) / 3.0
    path = _write(traj, tmp_path / f"run{suffix}", {"tau1": tau, "x_ref": traj["x_S"]})
    table = read_table(path, TRAIN)
    np.testing.assert_array_equal(table.trajectory.table(), traj.table())
    assert list(table.extras) == ["tau1", "x_ref"]
    np.testing.assert_array_equal(table.extras["tau1"], tau)
    assert table.reference is None  # x_ref without y_ref is only an extra
    whole = read_trajectory(path, TRAIN)
    assert whole.columns == (*traj.columns, "tau1", "x_ref")
    np.testing.assert_array_equal(whole.table()[:, : len(traj.columns)], traj.table())
    assert table.path == path and whole.info["source"] == str(path)
    np.testing.assert_array_equal(table.with_extras().table(), whole.table())


def test_json_names_its_train_and_parameters(tmp_path: Path) -> None:
    traj = simulate(TRAIN, t_end=0.5, dt=0.1, parameters={"b_S": 0.9})
    assert traj.train.parameter_values["b_S"] == 0.9
    table = read_table(_write(traj, tmp_path / "run.json"))
    assert table.trajectory.train.parameter_values["b_S"] == 0.9
    np.testing.assert_array_equal(table.trajectory.table(), traj.table())


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    data=st.lists(st.floats(-1e300, 1e300), min_size=2 * 12, max_size=2 * 12),
    steps=st.lists(st.floats(1e-9, 1e3), min_size=1, max_size=3),
    suffix=st.sampled_from([".csv", ".json", ".parquet"]),
)
def test_any_finite_doubles_round_trip(
    tmp_path_factory: pytest.TempPathFactory, data: list[float], steps: list[float], suffix: str
) -> None:
    """Whatever finite doubles a table holds, they come back bit for bit."""
    train = preset(TRAIN).train
    n = len(train.coordinates)
    t = np.concatenate([[0.0], np.cumsum(steps)])
    assert np.all(np.diff(t) > 0)
    rows = np.resize(np.array(data), (t.size, 2 * n)) * np.arange(1, t.size + 1)[:, None]
    traj = Trajectory(train, t, rows[:, :n], rows[:, n:])
    path = _write(traj, tmp_path_factory.mktemp("any") / f"run{suffix}")
    np.testing.assert_array_equal(read_table(path, train).trajectory.table(), traj.table())


def test_estimated_rates_converge_at_second_order(tmp_path: Path) -> None:
    """Rates estimated from the coordinates alone approach the true ones as h**2: halving
    the step divides the error by about 4 (first-order differences would give 2)."""
    errors = []
    for dt in (0.02, 0.01):
        traj = simulate(TRAIN, t_end=1.0, dt=dt)
        names = ["t", *traj.coordinates]
        rows = np.column_stack([traj[n] for n in names]).tolist()
        path = tmp_path / f"poses-{dt}.csv"
        path.write_text("\n".join([",".join(names), *(",".join(map(repr, r)) for r in rows)]))
        with pytest.raises(MecatrailError, match="has no column 'x_C_dot'") as info:
            read_table(path, TRAIN)
        assert info.value.field == "x_C_dot"
        back = read_trajectory(path, TRAIN, estimate_rates=True)
        np.testing.assert_array_equal(back.q, traj.q)
        assert back.info["rates"] == "estimated by finite differences"
        errors.append(np.abs(back.qdot - traj.qdot).max())
    assert errors[1] < 1e-2  # of rates up to 22 rad/s
    assert 3.5 < errors[0] / errors[1] < 4.5, errors


def _hostile(tmp_path: Path, traj: Trajectory) -> dict[str, tuple[str, str, dict[str, object]]]:
    """name -> (file text, message part, the error's fields); the file is ``name``."""
    lines = traj.to_csv().splitlines()
    header = lines[0].split(",")
    cells = [line.split(",") for line in lines[1:]]

    def csv(head: list[str], body: list[list[str]]) -> str:
        return "\n".join([",".join(head), *(",".join(r) for r in body)]) + "\n"

    nan = [r[:] for r in cells[:4]]
    nan[2][3] = "nan"
    inf = [r[:] for r in cells[:4]]
    inf[1][header.index("alpha")] = "-inf"
    back = [cells[0], cells[2], cells[1]]
    drop = header.index("x_S")
    no_x_s = [[c for j, c in enumerate(r) if j != drop] for r in cells[:3]]
    return {
        "no-t.csv": (csv(header[1:], [r[1:] for r in cells[:3]]), "has no column 't'",
                     {"field": "t", "line": 1}),
        "back.csv": (csv(header, back), "line 4, row 3: t = 0.05 s does not increase",
                     {"field": "t", "value": 0.05, "line": 4}),
        "nan.csv": (csv(header, nan), "line 4, row 3, column 'psi': nan is not a finite number",
                    {"field": "psi", "line": 4, "column": 4, "allowed": "a finite number"}),
        "inf.csv": (csv(header, inf), "column 'alpha': -inf is not a finite number",
                    {"field": "alpha", "value": -np.inf, "line": 3}),
        "rate.csv": (csv([*header, "phi5_dot"], [[*r, "0"] for r in cells[:3]]),
                     "column 'phi5_dot' is a rate, but not of four-mecanum-trailer; did you "
                     "mean", {"field": "phi5_dot", "value": "phi5_dot"}),
        "foreign.csv": (csv([*header, "beta", "beta_dot"], [[*r, "0", "0"] for r in cells[:3]]),
                        "columns beta (with their rates) are coordinates, but not of",
                        {"field": "columns", "value": ["beta"]}),
        "missing.csv": (csv([h for h in header if h != "x_S"], no_x_s),
                        "has no column 'x_S'; its columns are not those of four-mecanum-trailer",
                        {"field": "x_S", "value": ["x_S"]}),
        "empty.csv": ("", "is empty (no header, no rows)", {"field": "header", "line": 1}),
        "blank.json": ("  \n", "is empty", {"field": "rows"}),
        "header.csv": (lines[0] + "\n", "is empty (a header and no rows)",
                       {"field": "rows", "value": 0}),
        "twice.csv": (csv([*header[:-1], "t"], cells[:2]),
                      "line 1: header: column 't' appears twice",
                      {"field": "t", "line": 1, "column": len(header)}),
        "noname.csv": (csv([*header, ""], [[*r, "1"] for r in cells[:2]]),
                       "line 1: header: column 26 name '' is not a name",
                       {"field": "header", "line": 1, "column": 26}),
        "ragged.csv": (csv(header, [cells[0], cells[1][:5]]), "line 3 has 5 cells for 25",
                       {"field": "row", "value": 5, "line": 3}),
        "word.csv": (csv(header, [cells[0], ["x", *cells[1][1:]]]),
                     "line 3, row 2, column 't': 'x' is not a number",
                     {"field": "t", "value": "x", "line": 3, "column": 1}),
        "nan.json": (json.dumps({"train": TRAIN, "columns": {
            n: [0.0, float("nan")] if n == "y_C" else [0.0, 1.0] for n in header}}),
                     "row 2, column 'y_C': nan is not a finite number",
                     {"field": "y_C", "line": None}),
        "short.json": (json.dumps({"columns": {"t": [0.0, 1.0], "x_C": [0.0]}}),
                       "columns have different lengths [1, 2]", {"field": "columns"}),
        "run.txt": ("t\n0\n", "has suffix '.txt'", {"field": "path",
                                                     "allowed": ".csv, .json, .parquet"}),
    }  # fmt: skip


def test_each_hostile_table_names_what_is_wrong(traj: Trajectory, tmp_path: Path) -> None:
    for name, (text, message, fields) in _hostile(tmp_path, traj).items():
        path = tmp_path / name
        path.write_text(text)
        with pytest.raises(MecatrailError) as info:
            read_table(path, TRAIN)
        error = info.value
        assert message in str(error), (name, str(error))
        assert str(error).startswith(f"table {str(path)!r}: ") and "\n" not in str(error)
        assert error.source == str(path)
        for key, value in fields.items():
            assert getattr(error, key) == value, (name, key, getattr(error, key))


def test_hostile_binary_and_parquet_tables(traj: Trajectory, tmp_path: Path) -> None:
    (tmp_path / "latin.csv").write_bytes(b"t,x_C\n0,\xe9\n")
    with pytest.raises(MecatrailError, match="is not UTF-8 text"):
        read_table(tmp_path / "latin.csv", TRAIN)
    (tmp_path / "junk.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(MecatrailError, match="is not a readable Parquet file"):
        read_table(tmp_path / "junk.parquet", TRAIN)
    bad = traj.q.copy()
    bad[5, 0] = np.inf
    path = _write(Trajectory(traj.train, traj.t, bad, traj.qdot), tmp_path / "inf.parquet")
    with pytest.raises(MecatrailError, match="row 6, column 'x_C': inf is not") as info:
        read_table(path, TRAIN)
    assert info.value.line is None and info.value.field == "x_C"
    one = tmp_path / "one.csv"
    one.write_text("t," + ",".join(traj.coordinates) + "\n0" + ",0" * 12 + "\n")
    with pytest.raises(MecatrailError, match="estimating the rates needs 2 rows"):
        read_table(one, TRAIN, estimate_rates=True)
    with pytest.raises(MecatrailError, match="does not exist") as info:
        read_table(tmp_path / "nowhere.csv", TRAIN)
    assert info.value.field == "path"


def test_the_wrong_train_is_refused(traj: Trajectory, tmp_path: Path) -> None:
    """A table read on another train fails: fewer coordinates (the trailer's are foreign),
    more coordinates (a second trailer's are missing)."""
    path = _write(traj, tmp_path / "run.csv")
    with pytest.raises(MecatrailError, match="are coordinates, but not of four-mecanum;"):
        read_table(path, "four-mecanum")
    values = {"R_C": 0.05, "rho": 0.15, "l_C": 0.15, "delta": 0.785, "b_C": 0.25, "b_T2": 0.1}
    values |= {f"{n}{k}": 0.1 for k in (1, 2) for n in ("l_S", "R_S", "b_S")}
    two = parts.train(parts.four_mecanum(), parts.trailers(2), values, "two-trailers")
    with pytest.raises(MecatrailError, match="has no column 'x_S1'; its columns are not those"):
        read_table(path, two)


def _bad_table(tmp_path: Path, traj: Trajectory) -> Path:
    lines = traj.to_csv().splitlines()
    cells = lines[3].split(",")
    cells[2] = "inf"
    lines[3] = ",".join(cells)
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize(
    "argv",
    [
        ["view", "BAD", "--train", TRAIN, "-o", "OUT/x.html"],
        ["animate", TRAIN, "--trajectory", "BAD", "-o", "OUT/x.gif"],
        ["figures", "--trajectory", "BAD", "--train", TRAIN, "--out", "OUT"],
        ["torques", TRAIN, "--trajectory", "BAD"],
    ],
)
def test_cli_commands_refuse_a_bad_table_in_one_line(
    traj: Trajectory, tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    bad = _bad_table(tmp_path, traj)
    out = tmp_path / "out"
    argv = [str(bad) if a == "BAD" else a.replace("OUT", str(out)) for a in argv]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and captured.err.startswith("mecatrail: error: ")
    assert "line 4, row 3, column 'y_C': inf is not a finite number" in captured.err
    assert captured.out == "" and "Traceback" not in captured.err
    assert not out.exists() or not any(out.iterdir())


def test_a_reference_path_is_checked_like_a_table(tmp_path: Path) -> None:
    path = tmp_path / "ref.csv"
    path.write_text("x,y\n0,0\n\n1,nan\n")
    with pytest.raises(MecatrailError, match="line 4, row 2, column 'y': nan is not") as info:
        read_reference(path)
    assert info.value.line == 4 and info.value.field == "y"
    path.write_text("x,y\n0,0\n1,2\n")
    x, y = read_reference(path)
    assert x.tolist() == [0.0, 1.0] and y.tolist() == [0.0, 2.0]


def test_the_fast_and_the_careful_csv_paths_agree(traj: Trajectory, tmp_path: Path) -> None:
    """A plain CSV file is read in one pass of pyarrow; one with a blank line among its rows
    cell by cell with NumPy. Both give the same doubles, and the lines of the file."""
    text = traj.to_csv().splitlines()
    plain = tmp_path / "plain.csv"
    plain.write_text("\n".join(text) + "\n")
    gappy = tmp_path / "gappy.csv"
    gappy.write_text("\n".join([*text[:3], "", *text[3:]]) + "\n")
    fast, careful = read_columns(plain), read_columns(gappy)
    assert isinstance(fast.lines, range) and not isinstance(careful.lines, range)
    assert fast.values.keys() == careful.values.keys()
    for name in fast.values:
        np.testing.assert_array_equal(fast.values[name], careful.values[name])
    assert fast.where(4) == "line 6, row 5" and careful.where(4) == "line 7, row 5"
    cells = text[5].split(",")
    cells[1] = "inf"
    gappy.write_text("\n".join([*text[:3], "", *text[3:5], ",".join(cells), *text[6:]]))
    with pytest.raises(MecatrailError, match="line 7, row 5, column 'x_C': inf is not"):
        read_table(gappy, TRAIN)


def test_commands_that_draw_estimate_missing_rates_the_others_refuse(
    traj: Trajectory, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``figures`` (like ``animate``) draws a table of poses alone; ``torques`` needs the
    rates a motion had and says which is missing."""
    names = ["t", *traj.coordinates]
    rows = np.column_stack([traj[n] for n in names]).tolist()
    path = tmp_path / "poses.csv"
    path.write_text("\n".join([",".join(names), *(",".join(map(repr, r)) for r in rows)]))
    argv = ["figures", "--trajectory", str(path), "--train", TRAIN, "--out", str(tmp_path / "f")]
    assert main([*argv, "--dpi", "20"]) == 0
    assert {p.name for p in (tmp_path / "f").iterdir()} == {
        "top-poses.png",
        "coordinates-poses.png",
    }
    capsys.readouterr()
    assert main(["torques", TRAIN, "--trajectory", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has no column 'x_C_dot'" in err
