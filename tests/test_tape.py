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

from mecatrail.io.trainfile import read
from mecatrail.numeric.kernel import taped_calls
from mecatrail.numeric.tape import TapeError, tape
from mecatrail.simulation import batch as batch_module
from mecatrail.simulation import dop853, dop853_taped
from mecatrail.simulation import kernel as kernel_module
from mecatrail.simulation.batch import BatchResult, simulate_batch
from mecatrail.simulation.kernel import TAPE_ROWS, choose_tape, kernel_tape, load_kernel
from mecatrail.simulation.tapevm import run

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FIELDS = ("q", "q_end", "q_abs_max", "status", "steps", "rejected")
NAMESPACE = {name: getattr(math, name) for name in ("cos", "sin", "tan", "sqrt", "atan2")}


def _run_source(source: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``f(a, b, out)`` of ``source`` run taped; returns ``out``."""
    program = tape(source, "f", ("a", "b", "out"))
    out = np.zeros(4)
    registers = np.zeros(program.registers + 1)
    run(program.code, program.consts, registers, a, b, out, np.zeros(0), 0.0)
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


def test_the_taped_integrator_is_its_template_rendered() -> None:
    """``dop853_taped.py`` is generated; a change of the template must be written again
    (``python -m mecatrail.numeric.kernel``)."""
    template = Path(dop853.__file__).read_text(encoding="utf-8")
    assert Path(dop853_taped.__file__).read_text(encoding="utf-8") == taped_calls(template)


def _batch(source: object, n: int, **options: object) -> BatchResult:
    rng = np.random.default_rng(21)
    return simulate_batch(
        source,  # type: ignore[arg-type]
        n,
        initial={"psi": rng.uniform(-3.0, 3.0, n)},
        t_eval=np.linspace(0.0, 4.0, 5),
        **options,  # type: ignore[arg-type]
    )


def _paths(source: object, n: int, monkeypatch: pytest.MonkeyPatch) -> dict[str, BatchResult]:
    results = {}
    for taped in (True, False):
        monkeypatch.setattr(batch_module, "choose_tape", lambda kernel, rows, t=taped: t)
        results["taped" if taped else "compiled"] = _batch(source, n, inline=False)
    return results


@pytest.mark.slow
@pytest.mark.parametrize(
    "source",
    [
        "four-mecanum-trailer",
        "two-mecanum-trailer",
        "differential-trailer",
        "four-mecanum",
        "two-mecanum",
        "differential",
        "omni-cart.toml",
        "three-trailer.toml",
        "kiwi-mecanum.toml",
    ],
)
def test_taped_and_compiled_batches_agree_bit_for_bit(
    source: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    scenario = read(EXAMPLES / source) if source.endswith(".toml") else source
    results = _paths(scenario, 12, monkeypatch)
    taped, compiled = results["taped"], results["compiled"]
    assert taped.ok.all()
    for field in FIELDS:
        assert np.array_equal(getattr(taped, field), getattr(compiled, field)), field


def test_a_new_train_runs_taped_until_its_functions_are_compiled(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    for memo in ("_LOADED", "_POINTERS", "_TAPES"):
        monkeypatch.setattr(kernel_module, memo, {})
    kernel = load_kernel(read(EXAMPLES / "four-mecanum-trailer.toml").train)
    assert kernel_tape(kernel) is not None
    assert choose_tape(kernel, TAPE_ROWS - 1) and not choose_tape(kernel, TAPE_ROWS)
    kernel_module.kernel_pointers(kernel)  # compiled now: later runs take the functions
    assert not choose_tape(kernel, 1)


def test_a_kernel_that_does_not_tape_is_compiled(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    for memo in ("_LOADED", "_POINTERS", "_TAPES"):
        monkeypatch.setattr(kernel_module, memo, {})
    kernel = load_kernel(read(EXAMPLES / "four-mecanum-trailer.toml").train)
    text = kernel.path.read_text(encoding="utf-8")
    kernel.path.write_text(
        text.replace("def rhs(y, c, out):\n", "def rhs(y, c, out):\n    out[0] = y[0]**3\n", 1)
    )
    assert kernel_tape(kernel) is None  # the run falls back to the compiled functions
