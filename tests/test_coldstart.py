"""Cold start (issue 14, part 4): a new train runs on a shared integrator, compiled once for
every train, and gets the same numbers, bit for bit, as on its inlined module.

Every path comes from the one template :mod:`mecatrail.simulation.compiled.dop853`; with the
same arithmetic in the same order (no ``fastmath``) nothing may differ, so the checks are
``np.array_equal``, not a tolerance.
"""

from __future__ import annotations

import ast
import math
import types
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.io.trainfile import read
from mecatrail.numeric.render import insert_block
from mecatrail.simulation.compiled import dop853, paths
from mecatrail.simulation.compiled import loader as kernel_module
from mecatrail.simulation.compiled import taped as taped_module
from mecatrail.simulation.compiled.batch import BatchResult, simulate_batch
from mecatrail.simulation.compiled.loader import FastKernel, load_kernel
from mecatrail.simulation.compiled.paths import (
    INLINED_ROWS,
    LINKED_ROWS,
    Compiled,
    choose_path,
)
from mecatrail.simulation.compiled.shared import integrator

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FIELDS = ("q", "q_end", "q_abs_max", "status", "steps", "rejected")


@pytest.fixture
def fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """An empty cache directory and no kernel loaded in this process: a brand-new train."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    monkeypatch.setattr(paths, "_POINTERS", {})
    monkeypatch.setattr(taped_module, "_TAPES", {})
    yield tmp_path / "cache"


def _batch(source: object, n: int, path: str = "auto", **options: object) -> BatchResult:
    rng = np.random.default_rng(14)
    return simulate_batch(
        source,  # type: ignore[arg-type]
        n,
        parameters={"b_S": rng.uniform(0.08, 0.16, n)},
        inputs={"phi1_dot": rng.uniform(2.0, 8.0, n), "phi3_dot": rng.uniform(10.0, 20.0, n)},
        initial={"alpha": rng.uniform(-1.5, 1.5, n), "psi": rng.uniform(-3.0, 3.0, n)},
        t_eval=np.linspace(0.0, 10.0, 11),
        options=Compiled(path=path),
        **options,  # type: ignore[arg-type]
    )


def _same(a: BatchResult, b: BatchResult) -> bool:
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)


@pytest.mark.slow
def test_new_train_runs_taped_and_agrees_bit_for_bit_with_inlined(fresh: Path) -> None:
    source = read(EXAMPLES / "four-mecanum-trailer.toml")
    kernel = load_kernel(source.train, source.drives or None)
    assert kernel.origin == "generated" and kernel.path.is_relative_to(fresh)
    assert choose_path(kernel, 50) == "taped"  # nothing compiled for this train yet
    taped = _batch(source, 50)
    assert taped.ok.all()
    assert kernel.module.simulate_rows.signatures == []  # the inlined module never compiled
    inlined = _batch(source, 50, "inlined")
    assert kernel.module.simulate_rows.signatures  # now it did
    assert _same(taped, inlined)
    assert choose_path(kernel, 1) == "inlined"  # and later runs of this train take it
    # the check is sharp: a slightly different integration is not equal
    assert not _same(taped, _batch(source, 50, "taped", rtol=1.1e-10))


@pytest.mark.slow
def test_one_shared_integrator_serves_every_train(fresh: Path) -> None:
    taped = integrator("taped")
    before = len(taped.simulate_rows.signatures)
    cart = read(EXAMPLES / "omni-cart.toml")
    result = simulate_batch(cart, 8, t_eval=np.linspace(0.0, 5.0, 6))
    assert result.ok.all() and np.isfinite(result.q).all()
    paper = _batch("four-mecanum-trailer", 8)
    assert paper.ok.all()
    # two new trains, different state sizes, both taped: one compiled integrator (at most
    # the first call), nothing compiled per train
    assert len(taped.simulate_rows.signatures) == max(before, 1)
    assert not list((fresh / "kernels").glob("*.linked"))
    assert not list((fresh / "kernels").glob("*.inlined"))


def test_inlined_rendering_has_no_kernel_argument() -> None:
    template = Path(dop853.__file__).read_text(encoding="utf-8")
    tree = ast.parse(insert_block("", template))
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    names |= {a.arg for n in ast.walk(tree) if isinstance(n, ast.arguments) for a in n.args}
    assert "kern" not in names
    functions = {n.name: n for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
    assert [a.arg for a in functions["simulate_rows"].args.args][:2] == ["lay", "q0"]
    calls = {
        n.func.id for n in ast.walk(functions["integrate"]) if isinstance(n, ast.Call)
        if isinstance(n.func, ast.Name)
    }  # fmt: skip
    assert {"rhs", "_initial_step", "_record"} <= calls
    # the linked form (the template as it is) takes the kernel first
    linked = {n.name: n for n in ast.walk(ast.parse(template)) if isinstance(n, ast.FunctionDef)}
    for name in ("simulate_rows", "integrate", "_record", "_initial_step"):
        assert linked[name].args.args[0].arg == "kern"


def _stub(path: Path) -> FastKernel:
    return FastKernel(
        (), (), (), (), (), np.zeros(4, dtype=np.int64), path, "cache", types.ModuleType("k")
    )


def test_choice_of_path(tmp_path: Path) -> None:
    stub = _stub(tmp_path / "k.py")
    assert choose_path(stub, 1) == "taped"
    assert choose_path(stub, LINKED_ROWS - 1) == "taped"
    assert choose_path(stub, LINKED_ROWS) == "linked"
    assert choose_path(stub, INLINED_ROWS - 1) == "linked"
    assert choose_path(stub, INLINED_ROWS) == "inlined"
    for path in ("taped", "linked", "inlined"):  # asked for: taken, whatever the size
        assert choose_path(stub, 1, path) == path and choose_path(stub, 10**9, path) == path
    paths.mark(stub, "linked")
    assert choose_path(stub, 1) == "linked"  # its functions compiled once: taken from then on
    paths.mark(stub, "inlined")
    assert choose_path(stub, 1) == "inlined"
    assert choose_path(stub, 1, "taped") == "taped"


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("path", "generic"), ("path", "compiled"), ("path", True), ("lift", "no"), ("lift", 1),
        ("guard", -0.5), ("guard", math.nan), ("guard", math.inf), ("guard", "2"),
        ("guard", True), ("max_steps", 0), ("max_steps", 1.5), ("max_steps", True),
        ("threads", 0), ("threads", 2.0),
    ],
)  # fmt: skip
def test_bad_options_name_the_field_and_value(field: str, value: object) -> None:
    with pytest.raises(MecatrailError) as error:
        Compiled(**{field: value})  # type: ignore[arg-type]
    assert error.value.field == field and error.value.allowed
    assert repr(value) in str(error.value) and "np." not in str(error.value)


def test_options_are_checked_and_kept() -> None:
    options = Compiled(path="linked", lift=np.bool_(False), guard=np.float64(0.5),
                       max_steps=np.int64(7), threads=2)  # fmt: skip
    assert (options.path, options.lift, options.guard, options.max_steps, options.threads) == (
        "linked",
        False,
        0.5,
        7,
        2,
    )
    assert type(options.lift) is bool and type(options.guard) is float
    assert type(options.max_steps) is int
    with pytest.raises(MecatrailError) as error:
        simulate_batch("four-mecanum-trailer", options={"path": "taped"})  # type: ignore[arg-type]
    assert error.value.field == "options" and "dict" in str(error.value)
    with pytest.raises(TypeError):
        simulate_batch("four-mecanum-trailer", inline=True)  # type: ignore[call-arg]
