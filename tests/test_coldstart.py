"""Cold start (issue 14, part 4): a new train runs on the generic integrator, compiled once
for every train, and gets the same numbers, bit for bit, as on its inlined module.

Both paths come from the one template :mod:`mecatrail.simulation.compiled.dop853`; with the same
arithmetic in the same order (no ``fastmath``) nothing may differ, so the checks are
``np.array_equal``, not a tolerance.
"""

from __future__ import annotations

import ast
import types
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.io.trainfile import read
from mecatrail.numeric.render import insert_block
from mecatrail.simulation.compiled import dop853, dop853_taped
from mecatrail.simulation.compiled import loader as kernel_module
from mecatrail.simulation.compiled import taped as taped_module
from mecatrail.simulation.compiled.batch import BatchResult, simulate_batch
from mecatrail.simulation.compiled.loader import (
    INLINE_ENV,
    INLINE_ROWS,
    FastKernel,
    choose_inline,
    load_kernel,
    precompile,
)

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FIELDS = ("q", "q_end", "q_abs_max", "status", "steps", "rejected")


@pytest.fixture
def fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """An empty cache directory and no kernel loaded in this process: a brand-new train."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv(INLINE_ENV, raising=False)
    monkeypatch.setattr(kernel_module, "_LOADED", {})
    monkeypatch.setattr(kernel_module, "_POINTERS", {})
    monkeypatch.setattr(taped_module, "_TAPES", {})
    yield tmp_path / "cache"


def _batch(source: object, n: int, **options: object) -> BatchResult:
    rng = np.random.default_rng(14)
    return simulate_batch(
        source,  # type: ignore[arg-type]
        n,
        parameters={"b_S": rng.uniform(0.08, 0.16, n)},
        inputs={"phi1_dot": rng.uniform(2.0, 8.0, n), "phi3_dot": rng.uniform(10.0, 20.0, n)},
        initial={"alpha": rng.uniform(-1.5, 1.5, n), "psi": rng.uniform(-3.0, 3.0, n)},
        t_eval=np.linspace(0.0, 10.0, 11),
        **options,  # type: ignore[arg-type]
    )


def _same(a: BatchResult, b: BatchResult) -> bool:
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)


@pytest.mark.slow
def test_new_train_runs_generic_and_agrees_bit_for_bit_with_inlined(fresh: Path) -> None:
    source = read(EXAMPLES / "four-mecanum-trailer.toml")
    kernel = load_kernel(source.train, source.drives or None)
    assert kernel.origin == "generated" and kernel.path.is_relative_to(fresh)
    assert not choose_inline(kernel, 50)  # nothing compiled for this train yet
    generic = _batch(source, 50)
    assert generic.ok.all()
    assert kernel.module.simulate_rows.signatures == []  # the inlined module never compiled
    inlined = _batch(source, 50, inline=True)
    assert kernel.module.simulate_rows.signatures  # now it did
    assert _same(generic, inlined)
    assert choose_inline(kernel, 1)  # and later runs of this train take it
    # the check is sharp: a slightly different integration is not equal
    assert not _same(generic, _batch(source, 50, inline=False, rtol=1.1e-10))


@pytest.mark.slow
def test_one_generic_integrator_serves_every_train(fresh: Path) -> None:
    before = len(dop853_taped.simulate_rows.signatures)
    cart = read(EXAMPLES / "omni-cart.toml")
    result = simulate_batch(cart, 8, inline=False, t_eval=np.linspace(0.0, 5.0, 6))
    assert result.ok.all() and np.isfinite(result.q).all()
    paper = _batch("four-mecanum-trailer", 8, inline=False)
    assert paper.ok.all()
    # two new trains, different state sizes, both taped: one compiled integrator (at most
    # the first call), nothing compiled per train
    assert len(dop853_taped.simulate_rows.signatures) == max(before, 1)
    assert not list((fresh / "kernels").glob("*.compiled"))


def test_precompile_uses_the_types_of_every_run(fresh: Path) -> None:
    precompile()
    assert len(dop853.simulate_rows.signatures) == 1
    assert len(dop853_taped.simulate_rows.signatures) == 1
    precompile()  # nothing new
    for taped in (True, False):  # a new train, on either generic path
        _batch("four-mecanum-trailer", 2, inline=False, taped=taped, rtol=1e-9)
    assert len(dop853.simulate_rows.signatures) == 1
    assert len(dop853_taped.simulate_rows.signatures) == 1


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
    # the generic form (the module itself) takes the kernel first
    generic = {n.name: n for n in ast.walk(ast.parse(template)) if isinstance(n, ast.FunctionDef)}
    for name in ("simulate_rows", "integrate", "_record", "_initial_step"):
        assert generic[name].args.args[0].arg == "kern"


def _stub(path: Path) -> FastKernel:
    return FastKernel(
        (), (), (), (), (), np.zeros(4, dtype=np.int64), path, "cache", types.ModuleType("k")
    )


def test_choice_of_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(INLINE_ENV, raising=False)
    stub = _stub(tmp_path / "k.py")
    assert not choose_inline(stub, INLINE_ROWS - 1)
    assert choose_inline(stub, INLINE_ROWS)
    assert choose_inline(stub, 1, True) and not choose_inline(stub, 10**9, False)
    monkeypatch.setenv(INLINE_ENV, "1")
    assert choose_inline(stub, 1)
    monkeypatch.setenv(INLINE_ENV, "0")
    assert not choose_inline(stub, 10**9)
    kernel_module.mark_inlined(stub)
    monkeypatch.delenv(INLINE_ENV)
    assert choose_inline(stub, 1)  # compiled once: always taken
    monkeypatch.setenv(INLINE_ENV, "yes")
    with pytest.raises(MecatrailError) as error:
        choose_inline(stub, 1)
    assert error.value.field == INLINE_ENV and "yes" in str(error.value)


def test_cli_bad_path_choice_is_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from mecatrail.cli import main

    monkeypatch.setenv(INLINE_ENV, "yes")
    out = tmp_path / "s.csv"
    code = main(["sweep", "four-mecanum-trailer", "--samples", "4", "--vary", "b_S=0.1:0.2",
                 "--output", str(out)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and f"{INLINE_ENV}='yes'" in err
