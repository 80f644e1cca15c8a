"""The viewer of a 10-cart run (issue 23, item 4): the page is written, by the API and by
``mecatrail view``, and it draws every body -- the lead and ten carts, each with its own
wheels and heading, every hitch with its lengths from the train -- and carries every sample
of every body's coordinates exactly."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest

from long_trains import tug
from mecatrail.cli import main
from mecatrail.io.writer import write
from mecatrail.present.viewer import view
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

N = 10


@pytest.fixture(scope="module")
def run() -> Trajectory:
    inputs = {"phi1_dot": 2.0, "phi2_dot": 1.5, "phi3_dot": 2.0}
    return simulate(tug(N), inputs, t_end=1.0, dt=0.1)


def _data(page: str) -> dict:
    block = re.search(r'<script type="application/json" id="mecatrail-data">(.*?)</script>', page)
    assert block is not None
    data: dict = json.loads(block.group(1))
    return data


def _holds_every_body(page: str, run: Trajectory) -> None:
    data = _data(page)
    train = run.train
    assert len(data["bodies"]) == N + 1 and len(data["hitches"]) == N
    assert [len(b["wheels"]) for b in data["bodies"]] == [4] + [2] * N
    assert [b["angle"] for b in data["bodies"]] == ["psi"] + [f"alpha{k}" for k in range(1, N + 1)]
    values = train.parameter_values
    lengths = [(h["b_front"], h["b_rear"]) for h in data["hitches"]]
    want = [(values["b_C"], values["b_S1"])]
    want += [(values[f"b_T{k}"], values[f"b_S{k}"]) for k in range(2, N + 1)]
    assert lengths == want
    flat = np.frombuffer(base64.b64decode(data["data"]), dtype="<f8")
    table = flat.reshape(len(data["columns"]), data["samples"]).T
    for k in range(1, N + 1):
        for name in (f"x_S{k}", f"y_S{k}", f"alpha{k}"):
            np.testing.assert_array_equal(table[:, data["columns"].index(name)], run[name])


@pytest.mark.slow
def test_the_page_of_a_ten_cart_run_holds_every_body(run: Trajectory, tmp_path: Path) -> None:
    path = view(run).save(tmp_path / "run.html")
    _holds_every_body(path.read_text(encoding="utf-8"), run)


@pytest.mark.slow
def test_mecatrail_view_writes_the_page_of_a_ten_cart_table(run: Trajectory, tmp_path) -> None:
    write(run.train, tmp_path / "tug.toml")
    run.to_csv(tmp_path / "run.csv")
    out = tmp_path / "run.html"
    status = main(["view", str(tmp_path / "run.csv"), "--train", str(tmp_path / "tug.toml"),
                   "-o", str(out)])  # fmt: skip
    assert status == 0
    _holds_every_body(out.read_text(encoding="utf-8"), run)
