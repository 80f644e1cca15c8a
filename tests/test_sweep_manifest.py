"""A sweep's description on disk (``_sweep.json`` of a Parquet dataset, the ``.partial.json``
of a CSV file) names its train so that a reader can run it again: a preset by its name, a
train file by its path and its TOML text -- never a Python repr of the train's dataclasses.
Resuming compares what decides the rows (a digest of the train and its motion), so a preset
and the same train from a file are the same sweep."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import mecatrail as mt
from mecatrail.cli import main
from mecatrail.io.trainfile import loads

VARY = ["--vary", "b_S=0.08:0.16", "--t-end", "0.5", "--chunk", "4"]


def _sweep(source: str, out: Path, *extra: str) -> int:
    return main(["sweep", source, "--samples", "8", *VARY, "--output", str(out), *extra])


def test_the_manifest_holds_the_train_file_text(tmp_path: Path) -> None:
    file = tmp_path / "cart.toml"
    mt.write("differential-trailer", file)
    out = tmp_path / "s.parquet"
    assert _sweep(str(file), out) == 0
    manifest = json.loads((out / "_sweep.json").read_text())
    assert manifest["train"] == {"file": str(file), "text": file.read_text()}
    assert loads(manifest["train"]["text"]) == mt.read(file)  # enough to run it again
    assert "Body(" not in (out / "_sweep.json").read_text()
    # the same train by its preset name: the same sweep, resumed (nothing left to do)
    assert _sweep("differential-trailer", out, "--resume") == 0
    manifest = json.loads((out / "_sweep.json").read_text())
    assert manifest["train"] == {"preset": "differential-trailer"}


def test_another_train_is_another_sweep(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "s.parquet"
    assert _sweep("differential-trailer", out) == 0
    file = tmp_path / "other.toml"
    mt.write(mt.preset("differential-trailer").train.with_parameters({"l_S": 0.2}), file)
    assert _sweep(str(file), out, "--resume") == 2
    assert "differs in identity" in capsys.readouterr().err
