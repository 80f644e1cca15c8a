"""The cold start of a new train (issue 14, three-trailer target): faster, same results.

The derivation was made cheaper (frame relations by one ``xreplace``, the singular factors
memoized per denominator, no second ``cancel`` of a cancelled coefficient, the
quasi-velocities simplified only when asked for). None of it may change a result: the
constraint rows, ``G``, the quasi-velocities, the singular factors and the generated kernel
source of the example trains must be the ones the code before the change produced,
expression for expression (``srepr``). The digests below were made at commit 60cc9fe
(before the change) with SymPy 1.14.0; another SymPy may print other forms, then regenerate
them from that commit.
"""

from __future__ import annotations

import hashlib
import pickle
from pathlib import Path

import pytest
import sympy as sp

from mecatrail.analysis import singular
from mecatrail.analysis.kinematics import Kinematics, solve_uncached
from mecatrail.constraints.derive import derive
from mecatrail.io.trainfile import read
from mecatrail.model.source import as_scenario
from mecatrail.numeric.kernel import generate_kernel

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: sha256 (first 16 hex digits) of each result at commit 60cc9fe, SymPy 1.14.0.
REFERENCE = {
    "three-trailer.toml": {
        "rows": "40269e767a1e3f7c",
        "G": "59842a21d5b0572d",
        "quasi": "89d746eae7fc4962",
        "singular": "a66ed6965fd7854d",
        "kernel": "d14edc146fb07025",
    },
    "four-mecanum-trailer": {
        "rows": "2805492b867b3275",
        "G": "1f4741e81f26710e",
        "quasi": "d692c436e8e70535",
        "singular": "118d5491e0e2a6a6",
        "kernel": "05f48abbe9f9b1cc",
    },
    "omni-cart.toml": {
        "rows": "80bf50064b1d06b2",
        "G": "67166d24403dac65",
        "quasi": "e4cab72ca26af223",
        "singular": "e3b0c44298fc1c14",
        "kernel": "53f6487694fb0d1c",
    },
    "kiwi-mecanum.toml": {
        "rows": "a088c3e81a8c5389",
        "G": "5ff256de04b7c8b9",
        "quasi": "a4af7eb819210bce",
        "singular": "e3b0c44298fc1c14",
        "kernel": "b93adf50327ecdf6",
    },
}


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _digests(kin: Kinematics) -> dict[str, str]:
    found = singular._singularities(kin)
    rows = kin.constraints.rows
    return {
        "rows": _digest("\n".join(f"{r.label} {r.body} {r.kind} {sp.srepr(r.expr)}" for r in rows)),
        "G": _digest(sp.srepr(kin.G)),
        "quasi": _digest(
            "\n".join(
                f"{k}: {sp.srepr(v)}"
                for k, v in sorted(kin.quasi.items(), key=lambda kv: str(kv[0]))
            )
        ),
        "singular": _digest(
            "\n".join(
                f"{sp.srepr(f.expr)} {f.coordinates} {f.rates} {f.value}"
                for f in found.configuration + found.parameter
            )
        ),
        "kernel": _digest(generate_kernel(kin).source),
    }


def _kinematics(source: str) -> Kinematics:
    scenario = read(EXAMPLES / source) if source.endswith(".toml") else as_scenario(source, "t")
    return solve_uncached(derive(scenario.train), scenario.drives or None)


@pytest.mark.slow
@pytest.mark.parametrize("source", list(REFERENCE))
def test_derivation_and_kernel_are_those_before_the_change(source: str) -> None:
    assert _digests(_kinematics(source)) == REFERENCE[source]


def test_the_check_is_sharp() -> None:
    kin = _kinematics("omni-cart.toml")
    same = Kinematics(kin.constraints, kin.independent, kin.G.copy(), kin.solved)
    assert _digests(same) == REFERENCE["omni-cart.toml"]
    other = kin.G.copy()
    other[0, 0] = sp.Add(other[0, 0], 0, evaluate=False)  # the same value, another form
    changed = Kinematics(kin.constraints, kin.independent, other, kin.solved)
    assert _digests(changed)["G"] != REFERENCE["omni-cart.toml"]["G"]


def test_quasi_velocities_are_simplified_when_asked_for() -> None:
    kin = _kinematics("omni-cart.toml")
    assert "quasi" not in kin.__dict__  # solve did not simplify them
    first = kin.quasi
    assert "quasi" in kin.__dict__ and kin.quasi is first  # once, then kept
    assert set(first) == set(kin.constraints.quasi)
    back = pickle.loads(pickle.dumps(kin))  # as the disk cache stores it
    assert {str(k): sp.srepr(v) for k, v in back.quasi.items()} == {
        str(k): sp.srepr(v) for k, v in first.items()
    }


def test_simplify_linear_keeps_a_rest_and_drops_a_zero_one() -> None:
    """Both branches of :func:`~mecatrail.constraints.derive.simplify_linear`: a rest free of
    the variables is kept (simplified), a rest that expands to 0 is dropped."""
    from mecatrail.constraints.derive import simplify_linear

    x, y, a = sp.symbols("x y a")
    kept = simplify_linear((sp.sin(a) ** 2 + sp.cos(a) ** 2) * x + a * (a + 1) - a**2, (x,))
    assert sp.expand(kept - (x + a)) == 0
    zero_rest = (a + 1) ** 2 - a**2 - 2 * a - 1  # 0, not written as 0
    dropped = simplify_linear(2 * y + zero_rest, (x, y))
    assert dropped == 2 * y
