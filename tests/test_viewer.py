"""The viewer page as text and the ``view`` command: what the page holds, bad input.

The page in a real browser is tested in ``test_viewer_browser.py``.
"""

from __future__ import annotations

import base64
import html
import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mecatrail.cli import main
from mecatrail.core.errors import MecatrailError
from mecatrail.io.readback import read_table
from mecatrail.present.viewer import Page, embed, render, spec, view
from mecatrail.simulation.simulator import simulate


@pytest.fixture(scope="module")
def trajectory():
    return simulate("four-mecanum-trailer", t_end=2.0, dt=0.1)


def _data(page: str) -> dict:
    block = re.search(r'<script type="application/json" id="mecatrail-data">(.*?)</script>', page)
    assert block is not None
    return json.loads(block.group(1))


def test_page_carries_every_sample_exactly(trajectory):
    data = _data(render(trajectory))
    flat = np.frombuffer(base64.b64decode(data["data"]), dtype="<f8")
    table = flat.reshape(len(data["columns"]), data["samples"]).T
    assert data["columns"] == list(trajectory.columns)
    np.testing.assert_array_equal(table, trajectory.table())  # bit for bit


def test_page_is_self_contained(trajectory):
    page = render(trajectory)
    assert not re.search(r"\b(src|href)\s*=\s*[\"'](?!data:)", page)  # nothing to load
    assert "http://" not in page and "https://" not in page
    assert "<script src" not in page and "@import" not in page


def test_geometry_comes_from_the_train(trajectory):
    data = _data(render(trajectory))
    lead, trailer = data["bodies"]
    assert len(lead["wheels"]) == 4 and len(trailer["wheels"]) == 2
    assert len(lead["stripes"]) == 12 and trailer["stripes"] == []  # Mecanum rollers only
    assert (lead["angle"], trailer["angle"]) == ("psi", "alpha")
    hitch = data["hitches"][0]
    values = trajectory.train.parameter_values
    assert (hitch["b_front"], hitch["b_rear"]) == (values["b_C"], values["b_S"])
    # the roller stripes turn with the roller angle: another delta, other stripes
    other = simulate("four-mecanum-trailer", t_end=0.2, dt=0.1, parameters={"delta": 0.3})
    assert _data(render(other))["bodies"][0]["stripes"] != lead["stripes"]


def test_wheels_sit_where_the_geometry_puts_them(trajectory):
    """Each drawn wheel is centred on its wheel's position: (+-rho, +-l_C) for the robot,
    (0, +-l_S) for the trailer; a swapped layout would fail."""
    values = trajectory.train.parameter_values
    rho, l_c, l_s = values["rho"], values["l_C"], values["l_S"]
    want = [
        [(rho, l_c), (rho, -l_c), (-rho, l_c), (-rho, -l_c)],  # wheels 1 FL, 2 FR, 3 RL, 4 RR
        [(0.0, l_s), (0.0, -l_s)],
    ]
    for body, centres in zip(_data(render(trajectory))["bodies"], want, strict=True):
        drawn = [tuple(np.mean(w, axis=0)) for w in body["wheels"]]
        np.testing.assert_allclose(drawn, centres, atol=1e-12)


def test_omni_wheels_show_their_rollers():
    from mecatrail.io.trainfile import read

    scenario = read(Path(__file__).parents[1] / "examples" / "omni-cart.toml")
    traj = simulate(scenario, t_end=0.2, dt=0.1)
    bodies = _data(render(traj))["bodies"]
    assert len(bodies[0]["stripes"]) == 3 * len(bodies[0]["wheels"])


def test_title_and_names_are_escaped(trajectory):
    page = render(trajectory, title="</script><b>x</b>")
    assert "</script><b>" not in page
    assert _data(page)["title"] == "</script><b>x</b>"


def test_defaults_plot_hitch_angles_and_wheel_rates(trajectory):
    assert spec(trajectory)["plots"] == ["alpha", "phi1_dot", "phi2_dot", "phi3_dot", "phi4_dot"]
    assert spec(trajectory, columns=["x_C"])["plots"] == ["x_C"]


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"columns": ["nope"]}, "unknown name 'nope'"),
        ({"extras": {"T": [1.0, 2.0]}}, "has 2 values for 21 samples"),
        ({"extras": {"alpha": np.zeros(21)}}, "already a column"),
        ({"extras": {"T": np.full(21, np.nan)}}, "'T' is nan at t = 0 s"),
        ({"hitch_limit": -1.0}, "must be a positive number"),
        ({"reference": ([0.0], [1.0])}, "reference path needs"),
    ],
)
def test_bad_options_are_refused(trajectory, options, message):
    with pytest.raises(MecatrailError, match=re.escape(message)):
        render(trajectory, **options)


def test_notebook_frame(trajectory):
    frame = trajectory._repr_html_()
    assert frame.startswith("<iframe srcdoc=") and "&lt;!DOCTYPE html&gt;" in frame
    assert '"' not in frame.split('srcdoc="', 1)[1].split('" style=', 1)[0]
    page = trajectory.view(columns=["x_C"])
    assert isinstance(page, Page) and page._repr_html_().startswith("<iframe")
    assert _data(page.html)["plots"] == ["x_C"]
    assert isinstance(view(trajectory), Page)
    few = html.unescape(embed(trajectory, max_samples=8).split('srcdoc="', 1)[1].split('" ')[0])
    assert _data(few)["samples"] == 8  # samples 0, 3, ..., 18 and the last, 20


def test_write_and_read_back(trajectory, tmp_path):
    trajectory.to_csv(tmp_path / "run.csv")
    table = read_table(tmp_path / "run.csv", "four-mecanum-trailer")
    np.testing.assert_array_equal(table.trajectory.table(), trajectory.table())
    trajectory.to_json(tmp_path / "run.json")
    table = read_table(tmp_path / "run.json")  # the JSON names its train
    np.testing.assert_array_equal(table.trajectory.table(), trajectory.table())


def test_parquet_table(trajectory, tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    names = [*trajectory.columns, "tau1"]
    arrays = [*trajectory.table().T, np.linspace(0, 1, trajectory.t.size)]
    pq.write_table(pa.table(dict(zip(names, arrays, strict=True))), tmp_path / "run.parquet")
    table = read_table(tmp_path / "run.parquet", "four-mecanum-trailer")
    np.testing.assert_array_equal(table.trajectory.table(), trajectory.table())
    assert list(table.extras) == ["tau1"]


def test_sidecar_gives_train_reference_and_limit(trajectory, tmp_path):
    trajectory.to_csv(tmp_path / "run.csv")
    meta = {"train": "four-mecanum-trailer", "reference": {"x": [0, 1, 2], "y": [0, 0.5, 0]},
            "hitch_limit": 1.2}  # fmt: skip
    (tmp_path / "run.meta.json").write_text(json.dumps(meta))
    table = read_table(tmp_path / "run.csv")
    assert table.hitch_limit == 1.2 and table.reference is not None
    np.testing.assert_array_equal(table.reference[1], [0, 0.5, 0])


def test_reference_columns(trajectory, tmp_path):
    text = trajectory.to_csv().splitlines()
    rows = [text[0] + ",x_ref,y_ref"] + [f"{r},{k},{-k}" for k, r in enumerate(text[1:])]
    (tmp_path / "run.csv").write_text("\n".join(rows) + "\n")
    table = read_table(tmp_path / "run.csv", "four-mecanum-trailer")
    assert table.reference is not None and table.reference[0][3] == 3.0


_CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(alphabet="0123456789.-+eEnaNix, \t\"'", max_size=6),
)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(rows=st.lists(st.lists(_CELLS, min_size=0, max_size=27), max_size=4), cut=st.integers(0, 30))
def test_hostile_tables_raise_only_the_package_error(trajectory, tmp_path_factory, rows, cut):
    """Whatever a CSV holds, reading it succeeds or raises MecatrailError, never another
    exception, and never yields a value that is not finite."""
    header = ",".join(trajectory.columns[: len(trajectory.columns) - cut])
    path = tmp_path_factory.mktemp("hostile") / "run.csv"
    path.write_text("\n".join([header, *(",".join(r) for r in rows)]))
    try:
        table = read_table(path, "four-mecanum-trailer")
    except MecatrailError as exc:
        assert "\n" not in str(exc)
    else:
        assert np.isfinite(table.trajectory.table()).all()


def _cli(capsys, *argv: str) -> tuple[int, str, str]:
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_writes_a_page_from_a_preset_and_a_table(tmp_path, capsys, trajectory):
    status, out, _ = _cli(capsys, "view", "two-mecanum-trailer", "--t-end", "1", "-o",
                          str(tmp_path / "a.html"))  # fmt: skip
    assert status == 0 and out.strip().endswith("a.html")
    assert _data((tmp_path / "a.html").read_text())["samples"] == 101
    trajectory.to_csv(tmp_path / "run.csv")
    (tmp_path / "ref.csv").write_text("x,y\n0,0\n1,1\n2,0\n")
    status, _, _ = _cli(capsys, "view", str(tmp_path / "run.csv"), "--train",
                        "four-mecanum-trailer", "--columns", "alpha,x_S", "--reference",
                        str(tmp_path / "ref.csv"), "--hitch-limit", "1", "-o",
                        str(tmp_path / "b.html"))  # fmt: skip
    data = _data((tmp_path / "b.html").read_text())
    assert status == 0 and data["plots"] == ["alpha", "x_S"]
    assert data["hitchLimit"] == 1.0 and data["reference"]["y"] == [0.0, 1.0, 0.0]


def _bad_tables(tmp_path: Path, trajectory) -> dict[str, tuple[list[str], str]]:
    csv = trajectory.to_csv().splitlines()
    files = {
        "foreign.csv": "a,b,c\n1,2,3\n",
        "notrain.csv": "t,x,y\n0,1,2\n1,2,3\n",
        "empty.csv": "",
        "header.csv": csv[0] + "\n",
        "nan.csv": "\n".join([csv[0], csv[1], csv[2].replace(csv[2].split(",")[3], "nan", 1)]),
        "word.csv": "\n".join([csv[0], csv[1], "0.1," + "x," * 23 + "1"]),
        "ragged.csv": "\n".join([csv[0], csv[1], "0.1,2"]),
        "back.csv": "\n".join([csv[0], csv[2], csv[1]]),
        "broken.json": '{"columns": {"t": [0, 1]',
        "list.json": "[1, 2]",
        "noname.json": json.dumps({"columns": {"t": [0.0]}}),
    }
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    t = ["--train", "four-mecanum-trailer"]
    return {
        "foreign.csv": (t, "has no column 't'"),
        "notrain.csv": (t, "columns are not a train's: missing x_C, y_C"),
        "empty.csv": (t, "is empty"),
        "header.csv": (t, "is empty (a header and no rows)"),
        "nan.csv": (t, "row 2, column 'psi': nan is not a finite number"),
        "word.csv": (t, "line 3, row 2, column 'x_C': 'x' is not a number"),
        "ragged.csv": (t, "line 3 has 2 cells for 25 columns"),
        "back.csv": (t, "row 2: t = 0 s does not increase"),
        "broken.json": ([], "line 1, column 25"),
        "list.json": ([], 'must be an object with "columns"'),
        "noname.json": ([], "does not name its train (missing geometry)"),
        "nogeometry.csv": ([], "does not name its train (missing geometry)"),
    }


def test_cli_bad_input_is_one_line_and_status_2(tmp_path, capsys, trajectory):
    trajectory.to_csv(tmp_path / "nogeometry.csv")
    for name, (options, message) in _bad_tables(tmp_path, trajectory).items():
        status, out, err = _cli(capsys, "view", str(tmp_path / name), *options, "-o",
                                str(tmp_path / "x.html"))  # fmt: skip
        assert status == 2, name
        assert err.count("\n") == 1 and err.startswith("mecatrail: error: "), (name, err)
        assert message in err, (name, err)
        assert out == ""
    assert not (tmp_path / "x.html").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["missing.csv", "--train", "four-mecanum"], "does not exist"),
        (["four-mecanum", "--train", "four-mecanum"], "--train is for tables"),
        (["RUN.csv", "--t-end", "3"], "--t-end: simulation options do not apply"),
        (["four-mecanum", "--columns", ","], "give at least one name"),
        (["four-mecanum", "--columns", "psi_dott"], "did you mean 'psi_dot'"),
        (["RUN.csv", "--train", "four-mecanum"], "are coordinates, but not of four-mecanum"),
        (["RUN.csv", "--train", "nonesuch"], "unknown name 'nonesuch'"),
    ],
)
def test_cli_mistakes(tmp_path, capsys, trajectory, argv, message):
    trajectory.to_csv(tmp_path / "RUN.csv")
    argv = [str(tmp_path / a) if a.endswith(".csv") else a for a in argv]
    status, _, err = _cli(capsys, "view", *argv, "-o", str(tmp_path / "x.html"))
    assert status == 2 and err.count("\n") == 1 and message in err, err


def test_cli_every_keeps_every_nth_sample_and_the_last(tmp_path, capsys, trajectory):
    trajectory.to_csv(tmp_path / "run.csv")
    options = ["--train", "four-mecanum-trailer", "--every", "3", "-o", str(tmp_path / "a.html")]
    status, _, _ = _cli(capsys, "view", str(tmp_path / "run.csv"), *options)
    data = _data((tmp_path / "a.html").read_text())
    flat = np.frombuffer(base64.b64decode(data["data"]), dtype="<f8")
    table = flat.reshape(len(data["columns"]), data["samples"]).T
    np.testing.assert_array_equal(table, trajectory.table()[[0, 3, 6, 9, 12, 15, 18, 20]])
    status, _, err = _cli(capsys, "view", "four-mecanum", "--every", "0", "-o",
                          str(tmp_path / "b.html"))  # fmt: skip
    assert status == 2 and "--every: 0 must be" in err


def test_cli_output_must_be_html(tmp_path, capsys):
    status, _, err = _cli(capsys, "view", "four-mecanum", "-o", str(tmp_path / "x.png"))
    assert status == 2 and "must end in .html" in err
