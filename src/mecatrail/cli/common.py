"""Shared pieces of the CLI: a parser that reports errors on one line, train sources."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from typing import Any, NoReturn

from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import PRESETS, Scenario, preset


class OneLineParser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are one line on stderr, status 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


def add_source(parser: argparse.ArgumentParser) -> None:
    """Add the positional ``PRESET_OR_FILE`` argument."""
    parser.add_argument(
        "source",
        metavar="PRESET_OR_FILE",
        help=f"a preset ({', '.join(PRESETS)}) or a train file (.toml)",
    )


def load_source(source: str) -> Scenario:
    """The scenario of a preset name or a train file path."""
    if source.endswith(".toml") or Path(source).suffix or "/" in source:
        path = Path(source)
        if not path.exists():
            raise MecatrailError(f"train file: {source!r} does not exist")
        if not path.is_file():
            raise MecatrailError(f"train file: {source!r} is not a file")
        trainfile = importlib.import_module("mecatrail.io.trainfile")
        scenario: Scenario = trainfile.read(path)
        return scenario
    return preset(source)


def note_estimated(trajectory: Any, path: str) -> None:
    """One line on stderr (a note, not an error) when the rates of the table at ``path``
    were estimated by finite differences rather than read."""
    if getattr(trajectory, "info", {}).get("rates") == "estimated by finite differences":
        print(
            f"note: {path}: rates not in the table, estimated from the coordinates by finite "
            "differences",
            file=sys.stderr,
        )
