"""``--help`` is plain text: the modules' reST (``code``, roles, ``::`` literal blocks) is
turned into prose for every subcommand, its description and each option's help."""

from __future__ import annotations

import argparse
import re

import pytest

from mecatrail.cli import COMMANDS, build_parser
from mecatrail.cli.common import plain

MARKUP = re.compile(r"``|::|:(?:func|mod|class|meth|attr|data|math):|`")


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    (action,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_every_command_is_listed() -> None:
    assert set(_subcommands()) == {c.replace("_", "-") for c in COMMANDS}


@pytest.mark.parametrize("name", sorted(_subcommands()))
def test_help_has_no_rest_markup(name: str) -> None:
    text = _subcommands()[name].format_help()
    assert MARKUP.search(text) is None, MARKUP.search(text)


def test_plain_keeps_the_prose_and_drops_literal_blocks() -> None:
    doc = (
        "``mecatrail x``: do it.\n\n::\n\n    mecatrail x FILE\n        [--y]\n\n"
        "Then :func:`~mecatrail.io.readback.read_table` and :mod:`mecatrail.io` read it::\n\n"
        "    code\n\nThe end, `see here <https://e.org>`_."
    )
    assert plain(doc) == (
        "mecatrail x: do it.\n\nThen read_table and mecatrail.io read it:\n\nThe end, see here."
    )
