"""The front-door verbs on a tug with ten carts (issue 23): ``analyze`` answers with the
counts whose pattern the short trains prove (and the review checked against the whole train
at four and five carts), ``simulate_batch`` runs the recursive kernel and agrees with
``simulate``, and ``sweep`` gathers its table; the Chaplygin test stops at a counted bound
with its reason, never a traceback."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import mecatrail as mt
from long_trains import tug
from mecatrail.analysis.liealgebra import RankUncertainWarning
from mecatrail.model.scenario import Scenario

N = 10
INPUTS = {"phi1_dot": 2.0, "phi2_dot": 1.0, "phi3_dot": 1.5}
INITIAL = {f"alpha{k}": 0.05 * (-1) ** k for k in range(1, N + 1)}


@pytest.mark.slow
def test_analyze_ten_carts() -> None:
    """Per cart: five coordinates (x_S, y_S, alpha, two wheels) and three holonomic
    integrals (the two hitch closures, the cart's heading from its wheels); the lead: seven
    coordinates, two integrals (psi from the wheels, the fourth wheel): 57 coordinates,
    3 degrees of freedom, 2 + 3 N = 32 holonomic, closure rank 57 - 32 = 25, an upper bound."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RankUncertainWarning)
        report = mt.analyze(tug(N))
    assert len(report.coordinates) == 7 + 5 * N
    assert report.dof == 3 and report.equations == len(report.coordinates) - 3
    assert report.holonomic == 2 + 3 * N and report.closure_rank == 5 + 2 * N
    assert len(report.integrals) == report.holonomic  # every integral in closed form
    assert report.rank_certain is False and report.rank_bound == "upper"
    assert report.chaplygin is None
    assert report.chaplygin_reason.startswith("undetermined: the search stopped after")


@pytest.mark.slow
def test_a_batch_and_a_sweep_of_ten_carts() -> None:
    """Two runs of the compiled batch equal ``simulate`` (SciPy) to 1e-8; a sweep of eight
    draws gathers every row, each finite."""
    train = tug(N)
    scenario = Scenario(train, tuple(INPUTS), tuple(INPUTS.items()), tuple(INITIAL.items()),
                        3.0, "ten carts")  # fmt: skip
    b_s = np.array([0.22, 0.31])
    batch = mt.simulate_batch(scenario, 2, parameters={"b_S3": b_s})
    assert batch.ok.all()
    for row, value in enumerate(b_s):
        one = mt.simulate(scenario, dt=3.0, parameters={"b_S3": float(value)})
        end = np.array([one[n][-1] for n in batch.coordinates])
        assert np.max(np.abs(batch.q_end[row] - end)) <= 1e-8, row
    table = mt.sweep(scenario, 8, {"b_S5": (0.2, 0.3)}).to_arrays()
    assert len(table["b_S5"]) == 8
    assert all(np.isfinite(np.asarray(v, dtype=float)).all() for v in table.values())
