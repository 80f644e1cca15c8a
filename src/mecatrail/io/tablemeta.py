"""What a trajectory table says about itself: its train, a reference path, a hitch limit.

The geometry comes from the caller (a train, a scenario, a preset name or a train file), or
else from the table: a JSON table written by
:meth:`~mecatrail.simulation.trajectory.Trajectory.to_json` names its train and parameter
values at its top level. A sidecar ``<stem>.meta.json`` beside any table may add, as JSON
keys (they win over the JSON table's own),

* ``train``: a preset name or a train file (relative to the sidecar), and ``parameters``;
* ``reference``: ``{"x": [...], "y": [...]}``, the reference path of a ``follow`` run [m];
* ``hitch_limit``: the hitch-angle limit [rad];
* ``masses``: the mass parameters of a dynamics run (``torques`` uses them).

Every command that writes a table writes its sidecar (:mod:`mecatrail.io.sidecar`), so that
``view``, ``torques``, ``figures`` and ``animate`` need no ``--train`` after it. A JSON
table and its sidecar that name the train differently (a train's own name, its file) agree
when the file's train has that name.

Both are hostile until checked, like the table (:mod:`mecatrail.formats`), and so is a
reference path given as its own file (:func:`read_reference`, ``view --reference``: CSV,
JSON or Parquet, read by :func:`mecatrail.formats.reader.read_columns`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mecatrail.core.errors import MecatrailError
from mecatrail.formats.cells import checked_columns, table_error
from mecatrail.formats.reader import parse_json, read_columns
from mecatrail.model.geometry import Train
from mecatrail.model.presets import PRESETS, preset
from mecatrail.model.source import Source, as_train
from mecatrail.model.tomlreader import read

#: The keys a JSON table or a sidecar may carry besides its columns.
KEYS = ("train", "parameters", "reference", "hitch_limit", "masses")


@dataclass(frozen=True)
class Meta:
    """The train of a table, and the reference path [m] and hitch limit [rad] it names.

    ``source`` is the preset name or the train file (resolved) the table names, ``None``
    when the caller gave the train; ``masses`` the mass parameters of the run, if named.
    """

    train: Train
    reference: tuple[np.ndarray, np.ndarray] | None = None
    hitch_limit: float | None = None
    source: str | Path | None = None
    masses: dict[str, float] | None = None


def read_meta(file: Path, given: Source | None, top: dict[str, Any]) -> Meta:
    """The train (``given``, else named by ``top`` or the sidecar), reference and limit of
    the table at ``file``; ``top`` holds a JSON table's keys besides its columns."""
    sidecar, sidecar_path = _sidecar(file)
    own = {k: top[k] for k in KEYS if k in top}
    if "train" in own and "train" in sidecar and own["train"] != sidecar["train"]:
        ours = _name_of(own["train"], file.parent)
        theirs = _name_of(sidecar["train"], (sidecar_path or file).parent)
        if ours != theirs:
            raise table_error(
                file, f"names the train {own['train']!r}, its sidecar {sidecar['train']!r}",
                field="train", value=sidecar["train"], allowed=str(own["train"]),
            )  # fmt: skip
    meta = own | sidecar
    base = (sidecar_path or file).parent
    train = _train(file, given, meta, base)
    source = None if given is not None else _source(meta.get("train"), base)
    reference = None
    ref = meta.get("reference")
    if ref is not None:
        if not (isinstance(ref, dict) and "x" in ref and "y" in ref):
            raise table_error(
                file,
                'reference must be {"x": [...], "y": [...]}',
                field="reference",
                allowed='{"x": [...], "y": [...]} [m]',
            )
        arrays = checked_columns(file, ["x", "y"], [ref["x"], ref["y"]])
        for name, values in arrays.items():
            if not np.isfinite(values).all():
                raise table_error(
                    file, f"reference {name!r} is not finite", field="reference", value=name
                )
        reference = (arrays["x"], arrays["y"])
    limit = _limit(file, meta.get("hitch_limit"))
    return Meta(train, reference, limit, source, _masses(file, meta.get("masses")))


def _sidecar(path: Path) -> tuple[dict[str, Any], Path | None]:
    meta = path.with_name(path.name.rsplit(".", 1)[0] + ".meta.json")
    if not meta.is_file():
        return {}, None
    try:
        text = meta.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise MecatrailError(
            f"sidecar {str(meta)!r}: is not UTF-8 text", source=str(meta), field="sidecar",
            value=str(meta), allowed="UTF-8 JSON",
        ) from None  # fmt: skip
    data = parse_json(meta, text, "sidecar")
    if not isinstance(data, dict):
        raise MecatrailError(
            f"sidecar {str(meta)!r}: must be a JSON object", source=str(meta), field="sidecar",
            value=type(data).__name__, allowed='a JSON object {"train": ..., ...}',
        )  # fmt: skip
    return data, meta


def _train(path: Path, given: Source | None, meta: dict[str, Any], base: Path) -> Train:
    """The table's train: ``given`` or the one ``meta`` names, with the table's parameters.

    When both are there they must agree (the same preset, file or train name); the table's
    ``parameters`` then apply to ``given`` as well -- a table is never drawn on other geometry
    than it was written with without an error.
    """
    named = meta.get("train")
    if given is None:
        train = _named(path, named, base)
    else:
        train = as_train(given, "train")
        if named is not None and named != "" and named != given:
            other = _name_of(named, base)
            if other != train.name:
                raise table_error(
                    path,
                    f"was written for the train {named!r}, but the train given is "
                    f"{train.name!r}; give the table's train (or none)",
                    field="train",
                    value=train.name,
                    allowed=str(named),
                )
    return _with_parameters(path, train, meta.get("parameters"))


def _file(named: str, base: Path) -> Path | None:
    """The train file a table's ``train`` entry names (relative to ``base``), ``None`` for a
    name (a preset or a train's own name)."""
    if named in PRESETS:
        return None
    file = Path(named) if Path(named).is_absolute() else base / named
    looks = named.endswith(".toml") or bool(Path(named).suffix) or "/" in named or "\\" in named
    return file if looks or file.is_file() else None


def _source(named: Any, base: Path) -> str | Path | None:
    """The source a table names: a preset name, or its train file resolved."""
    if not isinstance(named, str) or named == "":
        return None
    file = _file(named, base)
    return named if file is None else file


def _name_of(named: Any, base: Path) -> Any:
    """The train name a table's ``train`` entry stands for (a file's own train name)."""
    if isinstance(named, str):
        file = _file(named, base)
        if file is not None and file.is_file():
            return read(file).train.name
    return named


def _with_parameters(path: Path, train: Train, parameters: Any) -> Train:
    if parameters is None or parameters == {}:
        return train
    if not isinstance(parameters, dict):
        raise table_error(
            path, "parameters must be an object {name: value}", field="parameters",
            value=parameters, allowed="an object {name: number}",
        )  # fmt: skip
    for name, value in parameters.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise table_error(
                path, f"parameter {name!r}: {value!r} is not a number", field="parameters",
                value={name: value}, allowed="a number for each parameter",
            )  # fmt: skip
    try:
        return train.with_parameters(parameters)
    except MecatrailError as exc:
        allowed = ", ".join(p.name for p in train.parameters)
        raise table_error(
            path, f"parameters: {exc}", field="parameters", value=parameters,
            allowed=exc.allowed or f"valid values of {allowed}",
        ) from None  # fmt: skip


def _named(path: Path, name: Any, base: Path) -> Train:
    """The train a table's entry stands for: a preset or a train file (relative to
    ``base``, the folder of the sidecar or the JSON table)."""
    if name is None or name == "":
        raise table_error(
            path,
            "does not name its train (missing geometry); give the train "
            f"(--train PRESET_OR_FILE: {', '.join(PRESETS)} or a .toml file)",
            field="train",
            allowed="a preset or a train file",
        )
    if not isinstance(name, str):
        raise table_error(
            path, f"train {name!r} is not a preset name or a file", field="train",
            value=name, allowed=f"{', '.join(PRESETS)} or a .toml file",
        )  # fmt: skip
    if name in PRESETS:
        return preset(name).train
    file = _file(name, base)
    if file is not None:
        if not file.is_file():
            raise table_error(
                path, f"train file {str(file)!r} does not exist", field="train",
                value=str(file), allowed="an existing .toml train file",
            )  # fmt: skip
        return read(file).train
    raise table_error(
        path,
        f"names the train {name!r}, which is not a preset; give its train file "
        "(--train FILE.toml)",
        field="train",
        value=name,
        allowed=", ".join(PRESETS),
    )


def _masses(path: Path, value: Any) -> dict[str, float] | None:
    if value is None:
        return None
    if not isinstance(value, dict) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        for v in value.values()
    ):
        raise table_error(
            path, "masses must be an object {name: number}", field="masses",
            value=str(value)[:60], allowed="an object {name: finite number}",
        )  # fmt: skip
    return {str(k): float(v) for k, v in value.items()}


def _limit(path: Path, value: Any) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise table_error(
            path,
            f"hitch_limit {value!r} must be a positive angle [rad]",
            field="hitch_limit",
            value=value,
            allowed="a positive number [rad]",
        )
    if not math.isfinite(value):
        raise table_error(path, f"hitch_limit {value!r} is not finite", field="hitch_limit")
    return float(value)


def read_reference(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """A reference path from a CSV file with columns ``x`` and ``y`` [m] (the waypoint
    format of ``mecatrail follow``), checked like any table."""
    file = Path(path)
    if not file.is_file():
        raise table_error(file, "is not a file", field="reference", value=str(file))
    columns = read_columns(file, suffixes=None).values  # a .txt of x, y is CSV too
    if "x" not in columns or "y" not in columns:
        raise table_error(
            file,
            f"needs columns x and y (has {', '.join(columns)})",
            field="reference",
            allowed="x, y",
            line=1,
        )
    return columns["x"], columns["y"]
