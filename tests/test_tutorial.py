"""The tutorial (``docs/tutorial.md``) runs as written: its train file is written, its Python
blocks run in order in one namespace and its shell blocks as commands, in an empty folder;
the blocks' own assertions check the figures the text states."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parent.parent / "docs" / "tutorial.md"
_BLOCK = re.compile(r'^```(\w+)(?: title="([^"]+)")?\n(.*?)^```', re.S | re.M)


def blocks() -> list[tuple[str, str | None, str]]:
    """``(language, title, text)`` of every fenced block of the tutorial, in order."""
    return [(m.group(1), m.group(2), m.group(3)) for m in _BLOCK.finditer(DOC.read_text())]


def test_the_tutorial_has_every_kind_of_block() -> None:
    kinds = [kind for kind, _, _ in blocks()]
    assert kinds.count("python") >= 4 and kinds.count("bash") >= 3 and "toml" in kinds


@pytest.mark.slow
def test_the_tutorial_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "tutorial"}
    env = dict(os.environ)
    for kind, title, text in blocks():
        if kind == "toml":
            assert title, "a train file block names its file"
            (tmp_path / title).write_text(text)
        elif kind == "python":
            exec(compile(text, f"{DOC.name}:python", "exec"), namespace)
        elif kind == "bash":
            for line in text.strip().splitlines():
                argv = shlex.split(line)
                assert argv[0] == "mecatrail", line
                done = subprocess.run(
                    [sys.executable, "-m", "mecatrail.cli", *argv[1:]],
                    capture_output=True, text=True, env=env, check=False,
                )  # fmt: skip
                assert done.returncode == 0, (line, done.stderr)
    for name in ("plan.csv", "run.csv", "run-cli.csv", "run.html", "odo.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
