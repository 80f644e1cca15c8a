"""The train as data (issue 14, part 4): a new train's kernel runs taped, nothing compiled
for it, with the compiled kernel's numbers bit for bit.

The interpreter must round as the compiled code does, so every check here is equality of
the bits, never a tolerance: against plain Python (IEEE double arithmetic and the same
``libm`` as numba's code) on random expressions, and against the compiled and inlined
paths on whole batches.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from mecatrail.io.trainfile import read
from mecatrail.numeric import tape as tape_module
from mecatrail.numeric.tape import TapeError, tape
from mecatrail.simulation.compiled import batch as batch_module
from mecatrail.simulation.compiled import dop853, tapevm
from mecatrail.simulation.compiled import loader as kernel_module
from mecatrail.simulation.compiled import paths as paths_module
from mecatrail.simulation.compiled import taped as taped_module
from mecatrail.simulation.compiled.batch import BatchResult, simulate_batch
from mecatrail.simulation.compiled.loader import load_kernel
from mecatrail.simulation.compiled.paths import LINKED_ROWS, Compiled, choose_path
from mecatrail.simulation.compiled.shared import taped_calls
from mecatrail.simulation.compiled.taped import kernel_tape
from mecatrail.simulation.compiled.tapevm import run

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FIELDS = ("q", "q_end", "q_abs_max", "status", "steps", "rejected")
NAMESPACE = {name: getattr(math, name) for name in tape_module.FUNCTIONS1 if name != "abs"}
NAMESPACE |= {"atan2": math.atan2, "pi": math.pi, "e": math.e}


def _run_source(source: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``f(a, b, out)`` of ``source`` run taped; returns ``out``."""
    program = tape(source, "f", ("a", "b", "out"))
    out = np.zeros(4)
    registers = np.zeros(program.registers + 1)
    spans = np.array([[0, len(program.code), 0, len(program.consts)]], dtype=np.int64)
    run(program.code, program.consts, spans[0], registers, a, b, out, np.zeros(0), 0.0)
    return out


def _run_python(source: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    namespace = dict(NAMESPACE, abs=abs)
    exec(source, namespace)
    out = np.zeros(4)
    namespace["f"](a, b, out)
    return out


def test_the_order_of_evaluation_is_kept() -> None:
    """``(x + y) + z`` and ``x + (y + z)`` differ in floating point; each is kept."""
    a = np.array([1e16, -1e16, 1.0])
    left = "def f(a, b, out):\n    out[0] = (a[0] + a[1]) + a[2]\n"
    right = "def f(a, b, out):\n    out[0] = a[0] + (a[1] + a[2])\n"
    assert _run_source(left, a, a)[0] == 1.0
    assert _run_source(right, a, a)[0] == 0.0  # the check can fail: the orders differ


def test_the_interpreter_knows_the_codes_the_tape_writes() -> None:
    """The interpreter spells the codes out (numba freezes them into the machine code, and
    the taped integrator's key covers ``tapevm.py``, not ``numeric/tape.py``)."""
    names = ("MUL", "ADD", "LOAD", "STORE", "SUB", "DIV", "NEG", "COPY", "CALL1", "CALL2", "SE2")
    assert [getattr(tapevm, n) for n in names] == [getattr(tape_module, n) for n in names]
    assert tapevm.FUNCTIONS1 == tape_module.FUNCTIONS1
    assert tapevm.FUNCTIONS2 == tape_module.FUNCTIONS2
    assert tuple(taped_module.TAPE_ARGUMENTS) == tapevm.NAMES  # the order of the spans


@pytest.mark.parametrize("name", [*tape_module.FUNCTIONS1, *tape_module.FUNCTIONS2])
def test_every_function_is_the_one_named(name: str) -> None:
    """Each function code calls its own function (a swapped pair would fail here)."""
    a = np.array([0.37, -0.61, 1.0])
    call = f"{name}(a[0], a[1])" if name in tape_module.FUNCTIONS2 else f"{name}(a[0])"
    source = f"def f(a, b, out):\n    out[0] = {call}\n    out[1] = -e*{call} + pi\n"
    assert np.array_equal(_run_source(source, a, a), _run_python(source, a, a))


def test_integers_fold_as_numba_types_them() -> None:
    source = (
        "def f(a, b, out):\n"
        "    x = (1/2)*a[0]\n"
        "    out[0] = 2*x - 3\n"
        "    out[1] = -x/7 + pi\n"
        "    out[2] = out[0]*out[1]\n"
    )
    a = np.array([0.3, 0.0, 0.0])
    assert np.array_equal(
        _run_source(source, a, a), _run_python(source.replace("pi", "3.141592653589793"), a, a)
    )


@st.composite
def expressions(draw: st.DrawFn, depth: int = 0) -> str:
    """Random expressions of the printer's kinds over ``a[0..2]`` and ``b[0..1]``."""
    leaves = st.sampled_from(["a[0]", "a[1]", "a[2]", "b[0]", "b[1]", "2", "0.5", "(1/3)"])
    if depth >= 4 or draw(st.booleans()):
        return draw(leaves)
    kind = draw(st.sampled_from(["+", "-", "*", "/", "neg", "cos", "sin", "sqrt", "atan2"]))
    left = draw(expressions(depth + 1))
    if kind == "neg":
        return f"(-{left})"
    if kind in ("cos", "sin"):
        return f"{kind}({left})"
    if kind == "sqrt":
        return f"sqrt(abs({left}))"
    right = draw(expressions(depth + 1))
    if kind == "atan2":
        return f"atan2({left}, {right})"
    return f"({left} {kind} {right})"


@settings(max_examples=200, deadline=None)
@given(
    st.lists(expressions(), min_size=1, max_size=4),
    st.lists(st.floats(-5, 5, allow_nan=False), min_size=5, max_size=5),
)
def test_random_expressions_round_as_python_does(exprs: list[str], values: list[float]) -> None:
    body = "".join(f"    x{k} = {e}\n    out[{k}] = x{k}\n" for k, e in enumerate(exprs))
    source = "def f(a, b, out):\n" + body
    a, b = np.array(values[:3]), np.array(values[3:])
    with np.errstate(all="ignore"):
        try:
            expected = _run_python(source, a, b)
        except (ZeroDivisionError, ValueError):
            return  # Python raises where numba's numpy error model gives inf or nan
        got = _run_source(source, a, b)
    assert np.array_equal(got, expected, equal_nan=True), source


@pytest.mark.parametrize(
    "source",
    [
        "def f(a, b, out):\n    for i in range(2):\n        out[i] = a[i]\n",
        "def f(a, b, out):\n    if a[0] > 0:\n        out[0] = 1.0\n",
        "def f(a, b, out):\n    out[0] = a[0]**3\n",
        "def f(a, b, out):\n    out[0] = np.cos(a[0])\n",
        "def f(a, b, out):\n    out[a[0]] = 1.0\n",
        "def f(a, b, out):\n    a = b\n",
    ],
)
def test_what_is_not_straight_line_arithmetic_is_refused(source: str) -> None:
    with pytest.raises(TapeError, match="tape: f"):
        tape(source, "f", ("a", "b", "out"))


def test_the_taped_integrator_changes_only_the_kernel_calls() -> None:
    """The taped rendering hands every call of a kernel function to the interpreter and
    changes nothing else: undoing the calls and the import gives the template back."""
    template = Path(dop853.__file__).read_text(encoding="utf-8")
    taped = taped_calls(template)
    assert "kern." not in taped  # no kernel function is called as an attribute any more
    called = {name for name in tapevm.NAMES if f"kernel_{name}(kern, " in taped}
    assert called == set(tapevm.NAMES)
    undone = taped
    for name in tapevm.NAMES:
        undone = undone.replace(f"kernel_{name}(kern, ", f"kern.{name}(")
    start = undone.index("\nfrom mecatrail.simulation.compiled.tapevm import (")
    undone = undone[:start] + undone[undone.index(")", start) + 1 :]
    assert undone == template


def _batch(
    source: object, n: int, path: str = "auto", threads: int | None = None,
    lift: bool | None = None, **options: object,
) -> BatchResult:  # fmt: skip
    rng = np.random.default_rng(21)
    return simulate_batch(
        source,  # type: ignore[arg-type]
        n,
        initial={"psi": rng.uniform(-3.0, 3.0, n)},
        t_eval=np.linspace(0.0, 4.0, 5),
        options=Compiled(path=path, threads=threads, lift=lift),
        **options,  # type: ignore[arg-type]
    )


def _same(a: BatchResult, b: BatchResult) -> None:
    for field in FIELDS:
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


def _taped_kernel(monkeypatch: pytest.MonkeyPatch) -> list[tuple[object, str]]:
    """The kernels the runs take and the path asked for (to check that they tape)."""
    seen: list[tuple[object, str]] = []
    rows_function = paths_module.rows_function

    def spy(kernel: object, path: str) -> object:
        seen.append((kernel, path))
        return rows_function(kernel, path)  # type: ignore[arg-type]

    monkeypatch.setattr(batch_module, "rows_function", spy)
    return seen


@pytest.mark.slow
@pytest.mark.parametrize(
    ("source", "options"),
    [
        ("four-mecanum-trailer", {}),
        ("four-mecanum-trailer", {"reduce": False}),
        ("four-mecanum-trailer", {"lift": False}),
        ("two-mecanum-trailer", {}),
        ("differential-trailer", {}),
        ("four-mecanum", {}),
        ("two-mecanum", {}),
        ("differential", {}),
        ("omni-cart.toml", {}),
        ("three-trailer.toml", {}),
        ("kiwi-mecanum.toml", {}),
        ("six-mecanum.toml", {}),
        ("warehouse-tug.toml", {}),
    ],
)
def test_taped_and_linked_batches_agree_bit_for_bit(
    source: str, options: dict[str, bool], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every preset and example, the full and the unlifted integration too: the taped run
    (on two threads, several chunks) equals the linked one bit for bit."""
    scenario = read(EXAMPLES / source) if source.endswith(".toml") else source
    seen = _taped_kernel(monkeypatch)
    taped = _batch(scenario, 80, "taped", threads=2, **options)
    # the kernel tapes (else the "taped" run silently took the linked functions)
    assert seen[0][1] == "taped" and kernel_tape(seen[0][0]) is not None  # type: ignore[arg-type]
    linked = _batch(scenario, 80, "linked", threads=1, **options)
    assert taped.ok.all()
    _same(taped, linked)


@pytest.mark.slow
def test_taped_runs_equal_the_inlined_module() -> None:
    taped = _batch("four-mecanum-trailer", 40, "taped")
    _same(taped, _batch("four-mecanum-trailer", 40, "inlined"))
    # the check is sharp: a slightly different integration is not equal
    different = _batch("four-mecanum-trailer", 40, "taped", rtol=1.1e-10)
    assert not np.array_equal(taped.q_end, different.q_end)


@settings(max_examples=30, deadline=None)
@given(st.lists(expressions(), min_size=1, max_size=3), st.integers(0, 2**32 - 1))
def test_random_expressions_round_as_numba_compiles_them(exprs: list[str], seed: int) -> None:
    """The same source compiled by numba (``error_model="numpy"``, as the kernels are)."""
    body = "".join(f"    out[{k}] = {e}\n" for k, e in enumerate(exprs))
    source = "def f(a, b, out):\n" + body
    namespace = dict(NAMESPACE, abs=abs)
    exec(source, namespace)
    compiled = njit(error_model="numpy")(namespace["f"])
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 2)
    expected = np.zeros(4)
    with np.errstate(all="ignore"):
        compiled(a, b, expected)
        got = _run_source(source, a, b)
    assert np.array_equal(got, expected, equal_nan=True), source


def _fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    monkeypatch.setattr(paths_module, "_POINTERS", {})
    monkeypatch.setattr(taped_module, "_TAPES", {})


@pytest.mark.slow
def test_a_new_train_runs_taped_until_its_functions_are_compiled(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _fresh(tmp_path, monkeypatch)
    kernel = load_kernel(read(EXAMPLES / "four-mecanum-trailer.toml").train)
    assert kernel_tape(kernel) is not None
    assert choose_path(kernel, LINKED_ROWS - 1) == "taped"
    assert choose_path(kernel, LINKED_ROWS) == "linked"
    paths_module.kernel_pointers(kernel)  # compiled now: later runs take the functions
    assert choose_path(kernel, 1) == "linked"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("old", "new"),
    [
        ("def rhs(y, c, out):\n", "def rhs(y, c, out):\n    out[0] = y[0]**3\n"),  # a power
        ("def close(q, p):\n", "def close(q, p):\n    q[999] = 1.0\n"),  # outside q
        ("def prepare(p, u, c):\n", "def prepare(p, u, c):\n    x = u[99]\n"),  # outside u
        ("def rhs(y, c, out):\n", "def rhs(y, c, out):\n    out[0] = (\n"),  # damaged
    ],
)
def test_a_kernel_that_does_not_tape_is_compiled(
    old: str, new: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _fresh(tmp_path, monkeypatch)
    kernel = load_kernel(read(EXAMPLES / "four-mecanum-trailer.toml").train)
    text = kernel.path.read_text(encoding="utf-8")
    assert old in text
    kernel.path.write_text(text.replace(old, new, 1), encoding="utf-8")
    assert kernel_tape(kernel) is None
    seen = _taped_kernel(monkeypatch)
    result = _batch(read(EXAMPLES / "four-mecanum-trailer.toml"), 4)
    assert seen[0][1] == "taped" and result.ok.all()  # asked for the tape, ran linked


def test_packed_programs_run_from_their_own_rows_and_constants() -> None:
    """A tape packs the five programs one after the other: each runs from its own rows and
    constants (an offset forgotten would run another program's or read the wrong
    constant)."""
    first = "def f(a, b, out):\n    out[0] = 2.5*a[0] + 1.25\n"
    second = "def f(a, b, out):\n    out[1] = a[1]*0.75 - 3.5\n"
    programs = {name: tape(first, "f", ("a", "b", "out")) for name in tapevm.NAMES}
    programs["rhs"] = tape(second, "f", ("a", "b", "out"))
    packed = tapevm.Tape.of(programs)
    assert packed.spans[1, 0] > 0 and packed.spans[1, 2] > 0  # rhs is not first
    a, out = np.array([0.3, 0.7, 0.0]), np.zeros(4)
    run(packed.code, packed.consts, packed.spans[1], packed.registers, a, a, out, packed.empty, 0.0)
    assert out[1] == 0.7 * 0.75 - 3.5 and out[0] == 0.0
    run(packed.code, packed.consts, packed.spans[4], packed.registers, a, a, out, packed.empty, 0.0)
    assert out[0] == 2.5 * 0.3 + 1.25
