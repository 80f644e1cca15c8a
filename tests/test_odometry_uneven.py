"""Odometry on uneven time stamps, and its rates against the true ones.

* 300 random intervals from 1e-5 s to 0.13 s, constant wheel rates: the lead body's pose is
  exact (the SE(2) exponential of a constant twist, whatever the interval), to 1e-9 against
  ``simulate`` (DOP853, rtol 1e-10); the trailer integrated without its hitch column is
  within the Runge-Kutta scheme's error, which falls at fourth order: four substeps per
  interval cut it by more than 100 (4**4 = 256);
* the rates (second-order finite differences on the uneven grid) against the true rates
  ``G(q) u`` that ``simulate`` computes: halving every interval of a random grid divides the
  error at the old interior samples by 4 (3.5 to 4.5), and rates that are constant (the
  lead's heading rate, its wheel rates) come out exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from mecatrail.estimation import odometry
from mecatrail.simulation.simulator import simulate
from mecatrail.simulation.trajectory import Trajectory

TRAIN = "four-mecanum-trailer"
WHEELS = ("phi1", "phi2", "phi3", "phi4")


def _times(seed: int, n: int, largest: float, smallest: float) -> np.ndarray:
    steps = np.random.default_rng(seed).uniform(0.0, 1.0, n) ** 3 * largest + smallest
    return np.concatenate([[0.0], np.cumsum(steps)])


def _truth(times: np.ndarray) -> Trajectory:
    return simulate(TRAIN, t_eval=times, t_end=float(times[-1]))


def _log(traj: Trajectory, *extra: str) -> dict[str, np.ndarray]:
    return {n: np.array(traj[n]) for n in ("t", *WHEELS, *extra)}


def _error(a: Trajectory, b: Trajectory, names: tuple[str, ...]) -> float:
    return max(float(np.abs(a[n] - b[n]).max()) for n in names)


@pytest.fixture(scope="module")
def uneven() -> Trajectory:
    times = _times(11, 300, 0.13, 1e-5)
    steps = np.diff(times)
    assert steps.min() < 1e-4 and steps.max() > 0.1 and steps.max() / steps.min() > 1e3
    return _truth(times)


def test_the_lead_pose_is_exact_on_uneven_time_stamps(uneven: Trajectory) -> None:
    est = odometry(TRAIN, _log(uneven))
    assert _error(est, uneven, ("x_C", "y_C", "psi")) < 1e-9
    logged = odometry(TRAIN, _log(uneven, "alpha"))
    assert _error(logged, uneven, ("x_S", "y_S", "alpha")) < 1e-9  # eq. 23, no integration


def test_the_trailer_is_integrated_at_fourth_order_on_uneven_time_stamps(
    uneven: Trajectory,
) -> None:
    trailer = ("x_S", "y_S", "alpha")
    one = _error(odometry(TRAIN, _log(uneven)), uneven, trailer)
    four = _error(odometry(TRAIN, _log(uneven), substeps=4), uneven, trailer)
    assert 1e-7 < one < 1e-3  # integrated, not copied; within the scheme's error
    assert four < one / 100
    assert four < 1e-6


def test_rates_converge_at_second_order_to_the_true_rates() -> None:
    coarse = _times(5, 200, 0.05, 1e-4)
    fine = np.sort(np.concatenate([coarse, 0.5 * (coarse[1:] + coarse[:-1])]))
    errors = []
    for times in (coarse, fine):
        truth = _truth(times)
        est = odometry(TRAIN, _log(truth, "alpha"))
        old = np.searchsorted(times, coarse)[1:-1]  # the coarse grid's interior samples
        errors.append({n: float(np.abs(est[n] - truth[n])[old].max()) for n in _RATES})
        # constant rates are differenced exactly
        for n in ("psi_dot", *(w + "_dot" for w in WHEELS)):
            np.testing.assert_allclose(est[n], truth[n], rtol=0, atol=1e-8)
    for n in _RATES:
        ratio = errors[0][n] / errors[1][n]
        assert 3.5 < ratio < 4.5, f"{n}: error ratio {ratio} for halved intervals"
        assert errors[0][n] < 1e-2


_RATES = ("x_C_dot", "y_C_dot", "x_S_dot", "y_S_dot", "alpha_dot")
