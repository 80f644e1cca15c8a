"""The recursive form of a train's kinematics (analysis/chain.py) against the whole-train
solution: the composed G equals the G of solve_uncached at random states."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import sympy as sp

from long_trains import varied
from mecatrail.analysis.chain import chain_of
from mecatrail.analysis.kinematics import solve, solve_uncached
from mecatrail.core.symbols import symbol
from mecatrail.model.geometry import Train
from mecatrail.model.presets import preset
from mecatrail.numeric.chainkernel import generate_chain_kernel
from mecatrail.simulation.simulator import simulate


def tug(n: int, lead: str = "four", on_axle: bool = False) -> Train:
    """``n`` carts behind a four-Mecanum robot or a differential drive (the README's names)."""
    return varied(n, lead, on_axle, f"tug-{lead}-{n}")


def worst_difference(train: Train, independent: list[str] | None = None) -> float:
    """The largest difference of the composed and the whole-train G over random states,
    relative to the largest entry, parameters at random positive values too."""
    chain = chain_of(train, independent)
    assert chain is not None
    whole = solve_uncached(train, independent)
    assert chain.independent == whole.independent
    symbols = [*whole.coordinates, *whole.constraints.parameter_symbols]
    composed = sp.lambdify(symbols, chain.G, "numpy")
    solved = sp.lambdify(symbols, whole.G, "numpy")
    rng = np.random.default_rng(23)
    worst = 0.0
    for _ in range(25):
        q = rng.uniform(-1.2, 1.2, len(whole.coordinates))
        p = rng.uniform(0.05, 0.4, len(whole.constraints.parameter_symbols))
        a = np.array(composed(*q, *p), dtype=float)
        b = np.array(solved(*q, *p), dtype=float)
        worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b))))))
    return worst


@pytest.mark.parametrize("n", [1, 2, 3])
def test_recursive_g_equals_whole_train_g(n: int) -> None:
    assert worst_difference(tug(n)) <= 1e-12


@pytest.mark.slow
def test_recursive_g_equals_whole_train_g_four_carts() -> None:
    assert worst_difference(tug(4)) <= 1e-12


@pytest.mark.parametrize("on_axle", [False, True])
def test_recursive_g_behind_a_differential_drive(on_axle: bool) -> None:
    assert worst_difference(tug(3, "differential", on_axle)) <= 1e-12


def test_recursive_g_with_the_lead_path_prescribed() -> None:
    """The lead's position and heading rates independent: the lead's frame relations (eq. 2)
    enter its block, which then depends on the heading."""
    assert worst_difference(tug(2), ["x_C_dot", "y_C_dot", "psi_dot"]) <= 1e-12


def test_paper_trains_are_chains() -> None:
    for name in ("four-mecanum-trailer", "two-mecanum-trailer", "differential-trailer"):
        assert worst_difference(preset(name).train) <= 1e-12


def test_a_trailer_rate_as_input_is_not_a_chain() -> None:
    """An independent velocity of a trailer: the recursion from the lead does not apply."""
    assert chain_of(tug(1), ["theta1_dot", "phi2_dot", "phi3_dot"]) is None


def test_each_cart_adds_one_bounded_link() -> None:
    """The link of cart k holds only its hitch angle and the parameters, and its size does
    not grow along the chain (cart 8's matrix is cart 2's with the names changed)."""
    chain = chain_of(tug(8))
    assert chain is not None and len(chain.links) == 9
    ops = [sp.count_ops(link.matrix) for link in chain.links[2:]]
    assert max(ops) == min(ops)
    for k, link in enumerate(chain.links[1:], start=1):
        coordinates = link.matrix.free_symbols & set(chain.constraints.coordinates)
        assert coordinates == {symbol(f"alpha{k}")}


@pytest.mark.slow
def test_ten_carts_keep_their_constraints_for_100_s() -> None:
    """A 10-cart train simulated from its recursive G (no whole-train solve): every
    Pfaffian row A(q) q_dot and every hitch closure (eq. 23) stays below 1e-8 along 100 s."""
    train = tug(10)
    kinematics = solve(train)
    assert kinematics.chain is not None  # composed from the links
    traj = simulate(
        train,
        {"phi1_dot": 2.0, "phi2_dot": 1.0, "phi3_dot": 1.5},
        initial={f"alpha{k}": 0.05 * (-1) ** k for k in range(1, 11)},
        t_end=100.0,
        dt=0.5,
    )
    c = kinematics.constraints
    names = [str(s) for s in c.coordinates]
    q = np.column_stack([traj[n] for n in names])
    qdot = np.column_stack([traj[n + "_dot"] for n in names])
    p = [train.parameter_values[str(s)] for s in c.parameter_symbols]
    args = [*c.coordinates, *c.parameter_symbols]
    pfaffian = sp.lambdify(args, c.expanded_pfaffian, "numpy", cse=True)
    closure = sp.lambdify(args, sp.Matrix(c.closures), "numpy", cse=True)
    worst_rows = max(
        float(np.max(np.abs(np.array(pfaffian(*qi, *p), dtype=float) @ vi)))
        for qi, vi in zip(q, qdot, strict=True)
    )
    worst_closure = max(float(np.max(np.abs(np.array(closure(*qi, *p), dtype=float)))) for qi in q)
    assert float(np.max(np.abs(qdot))) > 1.0  # it moved
    assert worst_rows <= 1e-8
    assert worst_closure <= 1e-8


@pytest.mark.slow
def test_compiled_kernel_of_a_chain_reduced_and_full_agree_with_scipy() -> None:
    """The compiled kernel printed from the links (numeric/chainkernel.py): the reduced run
    (lead pose in closed form, cart positions from the closures, hitch and wheel angles
    integrated) and the full run both match the SciPy run of the same G to 1e-8."""
    train = tug(4)
    inputs = {"phi1_dot": 1.0, "phi2_dot": 1.4, "phi3_dot": 0.6}
    initial = {f"alpha{k}": 0.1 * (-1) ** k for k in range(1, 5)}
    reference = simulate(train, inputs, initial=initial, t_end=8.0, dt=0.1)
    for reduce in (True, False):
        run = simulate(
            train, inputs, initial=initial, t_end=8.0, dt=0.1, backend="compiled", reduce=reduce
        )
        for name in train.coordinates:
            assert np.max(np.abs(run[name] - reference[name])) <= 1e-8, (reduce, name)
    kernel = generate_chain_kernel(solve(train))
    integrated = {kernel.coordinates[i] for i in kernel.active}
    assert integrated == {f"alpha{k}" for k in range(1, 5)} | {
        f"theta{k}_{w}" for k in range(1, 5) for w in (1, 2)
    }


def test_chain_kernel_source_grows_linearly() -> None:
    """Statements of the compiled right-hand side per cart: the same for every cart added
    (no expansion of the angle sums), so the kernel is O(N) per evaluation."""
    sizes = []
    for n in (4, 5, 6, 7):
        source = generate_chain_kernel(solve(tug(n))).source
        rhs = source.split("def rhs")[1].split("@njit")[0]
        sizes.append(len(rhs.splitlines()))
    steps = {b - a for a, b in itertools.pairwise(sizes)}
    assert len(steps) == 1 and steps.pop() <= 40
