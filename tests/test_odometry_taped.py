"""A first ``odometry`` of a train runs its trailers' right-hand side on the tape interpreter
(:mod:`mecatrail.estimation.taped`); a later one, once the train's own loop is compiled (its
marker), the compiled loop. Through the whole replay (log options, gyro, encoder ticks,
integrated trailers) both give the same poses, bit for bit; a logged hitch angle integrates
nothing, so both agree there too."""

from __future__ import annotations

import numpy as np
import pytest

from mecatrail.estimation import odometry, taped
from mecatrail.estimation.compiled import odometry_code
from mecatrail.estimation.log import LogOptions
from mecatrail.model.source import as_scenario
from mecatrail.simulation.simulator import simulate

TICKS = 1024.0


def _log(name: str, gyro: bool, ticks: bool, hitch: bool) -> dict[str, np.ndarray]:
    traj = simulate(name, t_end=0.6, dt=0.01)
    lead = traj.train.bodies[0]
    log = {"t": traj.t}
    for w in lead.wheels:  # ticks: whole counts, as an encoder gives them
        log[w.name] = np.round(traj[w.name] * TICKS / (2 * np.pi)) if ticks else traj[w.name]
    if gyro:
        log[lead.heading] = traj[lead.heading]
    if hitch:
        log.update({h.angle: traj[h.angle] for h in traj.train.hitches})
    return log


@pytest.mark.parametrize(
    ("name", "gyro", "ticks", "hitch"),
    [("four-mecanum-trailer", False, False, False), ("four-mecanum-trailer", True, True, False),
     ("differential-trailer", True, False, False), ("differential-trailer", False, True, True)],
)  # fmt: skip
def test_a_taped_replay_gives_the_compiled_poses(
    name: str, gyro: bool, ticks: bool, hitch: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    train = as_scenario(name, "test").train
    code = odometry_code(train, as_scenario(name, "test").independent)
    marker = taped.marker(code.path)
    log = _log(name, gyro, ticks, hitch)
    options = LogOptions(ticks_per_rev=TICKS) if ticks else None
    used: list[str] = []
    real = taped.integrate

    def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        used.append("taped")
        return real(*args, **kwargs)

    monkeypatch.setattr(taped, "integrate", spy)
    marker.unlink(missing_ok=True)
    first = odometry(name, log, options=options)
    assert used == ([] if hitch else ["taped"])  # a logged hitch integrates nothing
    marker.touch()
    again = odometry(name, log, options=options)
    assert used == ([] if hitch else ["taped"])  # the marker: the compiled loop
    for c in train.coordinates:
        np.testing.assert_array_equal(first[c], again[c])
    swing = np.ptp(first[train.hitches[0].angle])
    assert swing > 1e-3  # the trailer moved: the comparison compares something
