"""Shared pieces of the CLI: a parser that reports errors on one line, train sources."""

from __future__ import annotations

import argparse
import hashlib
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from mecatrail.model.catalogue import PRESET_NAMES, train_file

if TYPE_CHECKING:
    from mecatrail.model.scenario import Scenario
    from mecatrail.simulation.compiled.problem import Problem


class OneLineParser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` whose errors are one line on stderr, status 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        raise SystemExit(2)


_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`(~?)([^`<]*?)\s*(?:<[^>]*>)?`")
_LINK = re.compile(r"`([^`<]*?)\s*<[^>]*>`_+")
_LITERAL = re.compile(r"``(.+?)``", re.DOTALL)
_QUOTED = re.compile(r"`([^`]+)`")


def plain(text: str | None) -> str | None:
    r"""``text`` (a module docstring, reST) as plain text for ``--help``.

    ``code`` and `x` lose their back-quotes; a role, :func:`~a.b.c`, becomes its target
    (``c`` with ``~``, else ``a.b.c``); a link `text <url>`_ its text; a literal block (the
    indented paragraphs after ``::``, the usage line again) and a ``.. directive::`` are
    dropped, and ``text::`` ends in one colon.

    Examples
    --------
    >>> plain("``mecatrail view``: see :func:`~mecatrail.io.readback.read_table`.")
    'mecatrail view: see read_table.'
    >>> plain("Usage::\n\n    mecatrail view SOURCE\n\nThe page.")
    'Usage:\n\nThe page.'
    """
    if text is None:
        return None
    kept: list[str] = []
    literal = False
    for paragraph in re.split(r"\n\s*\n", text.strip("\n")):
        indented = paragraph[:1].isspace()
        if literal and indented:
            continue  # inside a literal block
        literal = False
        stripped = paragraph.strip()
        if stripped.startswith(".. ") or stripped == "::":
            literal = True
            continue
        if stripped.endswith("::"):
            paragraph = paragraph.rstrip()[:-1]
            literal = True
        kept.append(paragraph)
    result = "\n\n".join(kept)
    result = _ROLE.sub(lambda m: m.group(2).rsplit(".", 1)[-1] if m.group(1) else m.group(2),
                       result)  # fmt: skip
    result = _LINK.sub(r"\1", result)
    result = _LITERAL.sub(r"\1", result)
    return _QUOTED.sub(r"\1", result)


def add_source(parser: argparse.ArgumentParser, optional: bool = False) -> None:
    """Add the positional ``PRESET_OR_FILE`` argument (``optional``: it may be left out,
    then ``None``: a command that reads a table takes the train the table names)."""
    parser.add_argument(
        "source",
        metavar="PRESET_OR_FILE",
        nargs="?" if optional else None,
        help=f"a preset ({', '.join(PRESET_NAMES)}) or a train file (.toml)"
        + ("; default: the train the table names (its sidecar or JSON)" if optional else ""),
    )


def _train_file(source: str) -> Path | None:
    """The path of a train file source (checked to be a file), ``None`` for a preset name
    (the rule of every verb, :func:`mecatrail.model.catalogue.train_file`)."""
    return train_file(source)


def load_source(source: str) -> Scenario:
    """The scenario of a preset name or a train file path
    (:func:`mecatrail.model.source.as_scenario`)."""
    from mecatrail.model.source import as_scenario

    return as_scenario(source)


def load_problem(source: str) -> Problem:
    """The compiled path's problem (:class:`~mecatrail.simulation.compiled.problem.Problem`) of a
    preset name or a train file path: recalled from the cache without building the train
    (no SymPy) when the same preset or the same file bytes were run before, else built from
    the scenario (checked as :func:`load_source` checks it) and remembered. A train file is
    read once: the bytes hashed are the bytes parsed."""
    from mecatrail.core.textfile import read_text
    from mecatrail.simulation.compiled.problem import problem, recall, remember

    path = _train_file(source)
    if path is None:  # an unknown name: load_source says so before anything is stored
        identity = "preset:" + source
        known = source in PRESET_NAMES

        def scenario() -> Scenario:
            return load_source(source)
    else:
        text = read_text(path)
        identity = "file:" + hashlib.sha256(text.encode("utf-8")).hexdigest()
        known = True

        def scenario() -> Scenario:
            from mecatrail.model.tomlreader import loads

            return loads(text, source=str(path))

    recalled = recall(identity) if known else None
    if recalled is not None:
        return recalled
    built, _ = problem(scenario())
    remember(identity, built)
    return built


def note_estimated(trajectory: Any, path: str) -> None:
    """One line on stderr (a note, not an error) when the rates of the table at ``path``
    were estimated by finite differences rather than read."""
    if getattr(trajectory, "info", {}).get("rates") == "estimated by finite differences":
        print(
            f"note: {path}: rates not in the table, estimated from the coordinates by finite "
            "differences",
            file=sys.stderr,
        )


def add_mcap_option(parser: argparse.ArgumentParser) -> None:
    """``--mcap FILE.mcap``: the run as MCAP for Foxglove (:mod:`mecatrail.export.mcap`)."""
    parser.add_argument(
        "--mcap",
        metavar="FILE.mcap",
        help="write the run as MCAP for Foxglove (beside --output, or instead of it)",
    )


def check_mcap(args: argparse.Namespace) -> None:
    """Refuse a ``--mcap`` path that cannot be written, or a missing ``[export]`` extra,
    before the run starts."""
    if args.mcap is not None:
        from mecatrail.export.mcap import mcap_path, require_libraries

        mcap_path(args.mcap)
        require_libraries()


def write_mcap_option(args: argparse.Namespace, run: Any, command: str) -> None:
    """Write ``run`` (a trajectory) to ``--mcap`` where it is given."""
    if args.mcap is not None:
        from mecatrail.export.mcap import write_mcap

        write_mcap(run, args.mcap, metadata={"command": command, "source": str(args.source)})
