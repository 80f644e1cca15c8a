"""Fuzzing the train-file reader and the expression parser (``--prescribe``, geometry):
whatever the input, only :class:`MecatrailError` comes out, and no input runs code."""

from __future__ import annotations

import builtins
from pathlib import Path
from typing import Any

import pytest
import sympy as sp
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mecatrail.core.errors import MecatrailError
from mecatrail.core.expressions import parse_expression
from mecatrail.io import trainfile
from mecatrail.model.presets import preset

FUZZ = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
SENTINEL = Path("mecatrail-fuzz-sentinel")
NAMES = ["t", "rho", "l_C", "delta", "x", "os", "sys", "__import__", "open", "eval", "sin", "pi"]

# -- expressions -----------------------------------------------------------------------

atoms = st.one_of(
    st.sampled_from(NAMES),
    st.integers(-(10**30), 10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["1e308", "1e-400", "0", "0.0", "''", "b''", "None", "True", "...", "[]"]),
)
operators = ["+", "-", "*", "/", "**", "%", "//", "@", "<", "==", " and ", " if 1 else ", ","]


def _combine(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(children, st.sampled_from(operators), children).map("".join),
        st.tuples(st.sampled_from(["-", "+", "~", "not ", "*", "lambda: "]), children).map("".join),
        st.tuples(
            st.sampled_from(
                [
                    "sin",
                    "atan2",
                    "sqrt",
                    "log",
                    "exp",
                    "abs",
                    "open",
                    "__import__",
                    "getattr",
                    "x.__class__",
                    "(lambda: 0)",
                    "eval",
                    "exec",
                ]
            ),
            st.lists(children, max_size=3),
        ).map(lambda p: f"{p[0]}({', '.join(p[1])})"),
        children.map(lambda c: f"({c})"),
        children.map(lambda c: f"{c}.__class__.__bases__"),
        children.map(lambda c: f"{c}[0]"),
        children.map(lambda c: f"[{c} for _ in ()]"),
        children.map(lambda c: f"f'{{{c}}}'"),
    )


expressions = st.recursive(atoms, _combine, max_leaves=12)
DANGEROUS = [
    f"__import__('pathlib').Path('{SENTINEL}').touch()",
    f"open('{SENTINEL}', 'w')",
    f"eval(\"open('{SENTINEL}', 'w')\")",
    "().__class__.__bases__[0].__subclasses__()",
    "sin.__globals__",
    "(lambda: 1)()",
    "[x for x in ()]",
    "sin(1)(2)",
    "10**10**10",
    "2**64**2",
    "9" * 5000,
    "(" * 500 + "1" + ")" * 500,
    "-" * 100_000 + "1",
    "1/(1-1)",
    "log(0)",
    "x\x00",
    "\ud800",
]


def _only_own_error(call: Any) -> None:
    try:
        call()
    except MecatrailError as exc:
        assert str(exc) and "\n" not in str(exc)


@pytest.fixture(autouse=True)
def _no_code_runs(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Any:
    """Run in a scratch directory, with ``eval``/``exec``/``open`` replaced by tripwires."""
    monkeypatch.chdir(tmp_path)
    ran: list[str] = []

    def tripwire(name: str) -> Any:
        original = getattr(builtins, name)

        def wrapped(*args: Any, **kwargs: Any) -> Any:
            if any(isinstance(a, str) and str(SENTINEL) in a for a in args):
                ran.append(name)
            return original(*args, **kwargs)

        return wrapped

    for name in ("eval", "exec", "open"):
        monkeypatch.setattr(builtins, name, tripwire(name))
    yield
    assert not ran, f"input ran code: {ran}"
    assert not (tmp_path / SENTINEL).exists()


@FUZZ
@given(expressions, st.sampled_from([None, ["t"], ["rho", "l_C", "delta"]]))
def test_parse_expression_raises_only_its_own_error(text: str, names: list[str] | None) -> None:
    def call() -> None:
        result = parse_expression(text, names, "fuzz")
        assert isinstance(result, sp.Expr)
        assert not result.has(sp.zoo, sp.nan, sp.oo)
        if names is not None:
            assert {str(s) for s in result.free_symbols} <= set(names)

    _only_own_error(call)


@FUZZ
@given(st.text(max_size=200))
def test_parse_expression_on_arbitrary_text(text: str) -> None:
    _only_own_error(lambda: parse_expression(text, ["t"], "fuzz"))


@pytest.mark.parametrize("text", DANGEROUS)
def test_dangerous_expressions_are_refused(text: str) -> None:
    with pytest.raises(MecatrailError):
        parse_expression(text, ["t", "x"], "fuzz")


@pytest.mark.parametrize("value", [None, [], {}, True, b"1", object(), float("nan")])
def test_non_text_values_are_refused(value: object) -> None:
    with pytest.raises(MecatrailError):
        parse_expression(value, ["t"], "fuzz")


# -- train files -----------------------------------------------------------------------

VALID = trainfile.dumps(preset("four-mecanum-trailer"))
LINES = VALID.splitlines()

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    expressions,
    st.text(max_size=20),
)
toml_values = st.recursive(
    scalars.filter(lambda v: v is not None),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)


def _document_paths(document: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    paths = [prefix]
    if isinstance(document, dict):
        for key, value in document.items():
            paths += _document_paths(value, (*prefix, key))
    elif isinstance(document, list):
        for k, value in enumerate(document):
            paths += _document_paths(value, (*prefix, k))
    return paths


DOCUMENT = trainfile.document(preset("four-mecanum-trailer"))
PATHS = _document_paths(DOCUMENT)[1:]


def _mutate(document: Any, path: tuple[Any, ...], action: str, value: Any) -> Any:
    import copy

    result = copy.deepcopy(document)
    node = result
    for key in path[:-1]:
        node = node[key]
    last = path[-1]
    if action == "delete":
        del node[last]
    elif action == "replace":
        node[last] = value
    elif isinstance(node, dict):
        node[str(value)[:12] or "k"] = value
    else:
        node.append(value)
    return result


@FUZZ
@given(
    st.lists(
        st.tuples(
            st.sampled_from(PATHS), st.sampled_from(["delete", "replace", "add"]), toml_values
        ),
        min_size=1,
        max_size=3,
    )
)
def test_mutated_documents_give_a_scenario_or_our_error(
    mutations: list[tuple[tuple[Any, ...], str, Any]],
) -> None:
    document: Any = DOCUMENT
    for path, action, value in mutations:
        try:
            document = _mutate(document, path, action, value)
        except (KeyError, IndexError, TypeError):
            continue
    try:
        text = tomli_w.dumps(document)
    except (TypeError, ValueError):
        return
    _only_own_error(lambda: trainfile.loads(text, source="fuzz.toml"))


@FUZZ
@given(st.lists(st.tuples(st.integers(0, len(LINES) - 1), st.text(max_size=30)), max_size=4))
def test_edited_lines_give_a_scenario_or_our_error(edits: list[tuple[int, str]]) -> None:
    lines = list(LINES)
    for number, text in edits:
        lines[number] = text
    _only_own_error(lambda: trainfile.loads("\n".join(lines), source="fuzz.toml"))


@FUZZ
@given(st.text(max_size=300))
def test_arbitrary_text_gives_our_error(text: str) -> None:
    _only_own_error(lambda: trainfile.loads(text, source="fuzz.toml"))


@pytest.mark.parametrize(
    "text",
    [
        "a = " + "[" * 3000 + "]" * 3000,
        "a = " + "{b = " * 3000 + "1" + "}" * 3000,
        "bodies = \"__import__('os')\"",
        "[[bodies]]\n" * 50,
        "\x00",
    ],
)
def test_pathological_files(text: str) -> None:
    with pytest.raises(MecatrailError):
        trainfile.loads(text, source="fuzz.toml")


def test_expression_fields_in_a_file_run_no_code() -> None:
    bad = VALID.replace('radius = "R_C"', f"radius = \"open('{SENTINEL}', 'w')\"", 1)
    with pytest.raises(MecatrailError, match="unknown name 'open'"):
        trainfile.loads(bad)
