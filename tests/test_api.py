"""The public names of ``mecatrail`` and what their docstrings promise (python-control's
"API policing" tests are the model).

* every name of ``__all__`` resolves, and ``dir(mecatrail)`` is exactly ``__all__``;
* ``mecatrail.parts`` is ``mecatrail.model.parts``, the same module object, before and after
  ``import mecatrail.parts``, without a warning;
* each 0.1 module path warns with its new path and the release that removes it, the one
  ``docs/design.md`` names;
* every public function documents each of its parameters in a numpy-style "Parameters"
  section, and documents none it does not have; every public class documents each
  constructor parameter (its own or a base class's "Parameters" or "Attributes"); a public
  method's "Parameters" section, where it has one, is complete and true;
* the docstring check can fail: functions with an undocumented, a ghost or no documented
  parameter are caught.
"""

from __future__ import annotations

import enum
import inspect
import json
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import mecatrail as mt

DESIGN = Path(__file__).resolve().parent.parent / "docs" / "design.md"


def _run(code: str) -> str:
    """``code`` in a fresh interpreter with every warning an error; its standard output."""
    done = subprocess.run(
        [sys.executable, "-W", "error", "-c", code], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


# --- names -------------------------------------------------------------------------------------


def test_every_public_name_resolves() -> None:
    assert len(set(mt.__all__)) == len(mt.__all__)
    for name in mt.__all__:
        assert getattr(mt, name) is not None, name


def test_dir_is_the_public_names() -> None:
    """Also after submodules were imported (which sets them as attributes of the package)."""
    found = json.loads(_run(
        "import json, mecatrail as mt\n"
        "before = dir(mt)\n"
        "import mecatrail.io.trainfile, mecatrail.simulation.simulator\n"
        "print(json.dumps([before, dir(mt), sorted(mt.__all__)]))"
    ))  # fmt: skip
    before, after, public = found
    assert before == after == public
    assert {"importlib", "types", "warnings", "annotations", "io"}.isdisjoint(before)


@pytest.mark.parametrize(
    "first",
    ["import mecatrail.parts", "from mecatrail import parts", "import mecatrail.model.parts"],
)
def test_parts_is_one_module_however_it_is_imported(first: str) -> None:
    found = _run(
        "import mecatrail as mt, sys\n"
        f"{first}\n"
        "import mecatrail.model.parts as real\n"
        "before = mt.parts is real\n"
        "import mecatrail.parts\n"
        "from mecatrail import parts\n"
        "from mecatrail.parts import four_mecanum\n"
        "print(before, mt.parts is real, mecatrail.parts is real, parts is real,\n"
        "      sys.modules['mecatrail.parts'] is real, four_mecanum is real.four_mecanum)"
    )
    assert found.split() == ["True"] * 6


def test_the_old_paths_name_the_release_that_removes_them() -> None:
    from mecatrail import _MOVED, _REMOVED_IN

    assert "parts" not in _MOVED  # the short name of model.parts, not an old path
    moved = {old: new for old, new in _MOVED.items() if new is not None}
    found = json.loads(_run(
        "import json, warnings\n"
        "messages = {}\n"
        f"for old in {sorted(moved)!r}:\n"
        "    with warnings.catch_warnings(record=True) as caught:\n"
        "        warnings.simplefilter('always')\n"
        "        __import__('mecatrail.' + old)\n"
        "    messages[old] = [(w.category.__name__, str(w.message)) for w in caught]\n"
        "print(json.dumps(messages))"
    ))  # fmt: skip
    for old, new in moved.items():
        message = (f"mecatrail.{old} moved to {new}; the old path will be removed in "
                   f"mecatrail {_REMOVED_IN}")  # fmt: skip
        assert ["DeprecationWarning", message] in found[old], (old, found[old])
    assert f"will be removed in mecatrail {_REMOVED_IN}" in " ".join(DESIGN.read_text().split())


# --- docstrings against signatures --------------------------------------------------------------


def sections(doc: str | None) -> dict[str, list[str]]:
    """A numpy-style docstring's sections: heading (a line underlined by dashes) -> lines."""
    lines = inspect.cleandoc(doc or "").splitlines()
    found: dict[str, list[str]] = {}
    current: list[str] | None = None
    for k, line in enumerate(lines):
        if re.fullmatch(r"-{3,}", line.strip()):
            continue
        if k + 1 < len(lines) and re.fullmatch(r"-{3,}", lines[k + 1].strip()) and line.strip():
            current = found.setdefault(line.strip(), [])
        elif current is not None:
            current.append(line)
    return found


def documented(doc: str | None, heading: str = "Parameters") -> list[str] | None:
    """The names a section documents (``a, b : type`` documents ``a`` and ``b``; stars are
    dropped), in order; ``None`` without the section."""
    section = sections(doc).get(heading)
    if section is None:
        return None
    names = []
    for line in section:
        if line.strip() and not line[0].isspace():
            names += [n.strip().lstrip("*") for n in line.split(" : ")[0].split(",")]
    return names


def _parameters(target: Callable[..., Any]) -> list[str]:
    return [n for n in inspect.signature(target).parameters if n not in ("self", "cls")]


def function_problems(name: str, function: Callable[..., Any]) -> list[str]:
    """What ``function``'s docstring gets wrong about its parameters."""
    names = documented(inspect.getdoc(function)) or []
    params = _parameters(function)
    return [f"{name}: parameter {p!r} is not documented" for p in params if p not in names] + [
        f"{name}: documents {d!r}, which it does not take" for d in names if d not in params
    ]


def class_problems(name: str, cls: type) -> list[str]:
    """Constructor parameters of ``cls`` that no "Parameters" or "Attributes" section of it
    or of a base class documents, and names its "Parameters" section has but it lacks; the
    same for each public method with a "Parameters" section."""
    docs = [vars(k).get("__doc__") for k in cls.__mro__]
    known = {n for d in docs for h in ("Parameters", "Attributes") for n in documented(d, h) or ()}
    params = _parameters(cls)
    bad = [f"{name}: parameter {p!r} is not documented" for p in params if p not in known]
    own = documented(vars(cls).get("__doc__")) or []
    bad += [f"{name}: documents {d!r}, which it does not take" for d in own if d not in params]
    for method, member in vars(cls).items():
        member = member.__func__ if isinstance(member, staticmethod | classmethod) else member
        public = not method.startswith("_") and inspect.isfunction(member)
        if public and documented(member.__doc__) is not None:
            bad += function_problems(f"{name}.{method}", member)
    return bad


def _public() -> list[tuple[str, Any]]:
    return [(n, getattr(mt, n)) for n in mt.__all__ if callable(getattr(mt, n))]


@pytest.mark.parametrize(("name", "obj"), _public(), ids=[n for n, _ in _public()])
def test_the_docstring_documents_every_parameter_and_no_other(name: str, obj: Any) -> None:
    if isinstance(obj, type) and issubclass(obj, enum.Enum):
        assert obj.__doc__ and list(obj)  # members, not a constructor: its docstring lists them
        return
    problems = class_problems(name, obj) if isinstance(obj, type) else function_problems(name, obj)
    assert problems == []


def _undocumented(source: Any, seed: int = 0) -> None:
    """A verb.

    Parameters
    ----------
    source
        A train.
    """


def _ghost(source: Any) -> None:
    """A verb.

    Parameters
    ----------
    source, t_end : float
        A train; an end time it does not take.
    """


def _bare(source: Any, *, seed: int = 0) -> None:
    """A verb that says what it does in words only."""


class _Result:
    """A result.

    Attributes
    ----------
    t
        Times.
    """

    def __init__(self, t: float, info: dict[str, float]) -> None:
        self.t, self.info = t, info

    def at(self, k: int, name: str) -> float:
        """A value.

        Parameters
        ----------
        k
            Sample.
        """
        return self.t


def test_the_check_can_fail() -> None:
    assert function_problems("f", _undocumented) == ["f: parameter 'seed' is not documented"]
    assert function_problems("f", _ghost) == ["f: documents 't_end', which it does not take"]
    assert function_problems("f", _bare) == [
        "f: parameter 'source' is not documented",
        "f: parameter 'seed' is not documented",
    ]
    assert class_problems("R", _Result) == [
        "R: parameter 'info' is not documented",
        "R.at: parameter 'name' is not documented",
    ]
