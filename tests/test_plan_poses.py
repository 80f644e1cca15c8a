"""The search's flat map in the curve's parameter (planning/poses.py) and ``follow``'s
reference in time (motion/reference.py) are two derivations of the same train along the
same path: they agree; and a train that is not flat is planned through the closed loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from constraint_check import residuals
from mecatrail.core.errors import MecatrailError
from mecatrail.model.source import as_train
from mecatrail.motion.flatness import structure
from mecatrail.motion.reference import Reference
from mecatrail.planning.poses import along, order_for
from mecatrail.planning.steer import edge
from mecatrail.planning.timed import timed


@pytest.mark.parametrize("source", ["four-mecanum-trailer", "two-mecanum-trailer", "on-axle"])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_poses_along_a_curve_agree_with_the_reference(source: str, sign: float) -> None:
    # "on-axle": the differential-drive lead with its joint on its axle (b_C ~ 0), flat
    train = (as_train("differential-trailer").with_parameters({"b_C": 1e-12})
             if source == "on-axle" else as_train(source))  # fmt: skip
    st = structure(train)
    assert st.flat
    a, b = (0.0, 0.0, 0.3), (1.2, 0.5, 1.1) if sign > 0 else (-1.2, -0.5, 1.1)
    e = edge(a, b, sign, 2)
    schedule = timed([e], [1.0], 0.3, 0.8)
    reference = Reference(st, schedule.path(st.followed), schedule.t_end, sign < 0)
    t = np.linspace(0.05, 0.95, 19) * schedule.t_end
    tau = t / schedule.t_end
    s = 3 * tau**2 - 2 * tau**3
    mine = along(st, e.derivatives(s, order_for(st) + 1), sign, a[2])
    theirs = reference.at(t)
    assert np.abs(mine.poses[:, :, :2] - theirs.P).max() < 1e-9
    assert np.abs(mine.poses[:, :, 2] - theirs.theta).max() < 1e-9


def test_poses_can_disagree() -> None:  # the comparison above can fail: another curve
    st = structure("four-mecanum-trailer")
    e = edge((0.0, 0.0, 0.3), (1.2, 0.5, 1.1), 1.0, 2)
    other = edge((0.0, 0.0, 0.3), (1.2, 0.5, 1.0), 1.0, 2)
    s = np.linspace(0.1, 0.9, 9)
    a = along(st, e.derivatives(s, 2), 1.0, 0.3).poses
    b = along(st, other.derivatives(s, 2), 1.0, 0.3).poses
    assert np.abs(a - b).max() > 1e-3


@pytest.mark.slow
def test_a_train_that_is_not_flat_is_planned_in_closed_loop() -> None:
    from mecatrail.planning.plan import plan
    from mecatrail.world.maps import WorldMap
    from plan_check import smallest_clearance

    walls = np.array([[0, 0], [3, 0], [3, 1.2], [1.2, 1.2], [1.2, 3], [0, 3]], dtype=float)
    hall = WorldMap((), walls=shapely.Polygon(walls), source="L")
    run = plan("differential-trailer", hall, (0.6, 2.5, -math.pi / 2), (2.4, 0.6, 0.0),
               time_limit=30.0, seed=1)  # fmt: skip
    assert run.info["mode"] == "closed loop"
    assert smallest_clearance(run, [], walls) >= 0.05 - 1e-9
    assert np.abs(run["alpha"]).max() <= 1.4
    rate, closure = residuals(run)
    assert rate <= 1e-8 and closure <= 1e-7
    assert math.hypot(run["x_S"][-1] - 2.4, run["y_S"][-1] - 0.6) < 0.02


def test_an_edge_that_needs_too_many_samples_is_refused_without_exploding() -> None:
    """The refinement of an edge once asked for billions of samples (a benchmark run ran out
    of memory on a curve whose heading turned on the spot); it stops at MAX_SAMPLES and
    refuses the edge. Here a spacing of 1e-7 m asks for ~1e7 samples."""
    from mecatrail.planning.check import MAX_SAMPLES, Checker
    from mecatrail.planning.field import build, samples

    st = structure("four-mecanum-trailer")
    box = shapely.box(-0.2, -0.2, 0.2, 0.2)
    field = build((), shapely.box(-1, -1, 2, 2), (-1.0, -1.0, 2.0, 2.0), 1e-7)
    checker = Checker(st, (samples(box, 0.1), samples(box, 0.1)), field, 0.0, 1.4, "both", 2)
    e = checker.curve((0.0, 0.0, 0.0), (1.0, 0.5, 0.5))
    assert e is not None
    poses = checker.sampled(e, 8)
    assert poses.poses.shape[1] <= MAX_SAMPLES + 1 and poses.slowest == 0.0
    assert not checker.edge_ok((0.0, 0.0, 0.0), (1.0, 0.5, 0.5))


def test_initial_hitch_angle_keeps_the_followed_point_at_the_start() -> None:
    """Review of issue 22: ``--initial alpha=...`` on a lead that is not omnidirectional
    once turned the trailers about the straight lead, so the plan's followed point started
    2.4 cm and 0.2 rad away from ``--start`` (documented as the followed point's pose)."""
    from mecatrail.planning.plan import plan
    from mecatrail.world.maps import WorldMap

    hall = WorldMap((), walls=shapely.box(0.0, 0.0, 6.0, 3.0), source="hall")
    run = plan("differential-trailer", hall, (1.5, 1.5, 0.0), (4.5, 1.5, 0.0),
               initial={"alpha": 0.2}, time_limit=120.0, seed=1)  # fmt: skip
    assert run["alpha"][0] == pytest.approx(0.2, abs=1e-12)
    assert run["x_S"][0] == pytest.approx(1.5, abs=1e-9)
    assert run["y_S"][0] == pytest.approx(1.5, abs=1e-9)
    assert run["psi"][0] + run["alpha"][0] == pytest.approx(0.0, abs=1e-9)


def test_a_start_whose_turned_lead_collides_is_refused_naming_the_body() -> None:
    """Review of issue 22: the start was checked with the train straight, whatever
    ``--initial``; a lead turned by the offset into the wall surfaced only later as an
    unrelated tracking error."""
    from mecatrail.core.errors import MecatrailError
    from mecatrail.planning.plan import plan
    from mecatrail.world.maps import WorldMap

    aisle = WorldMap((), walls=shapely.box(0.0, 1.0, 6.0, 2.0), source="aisle")
    with pytest.raises(MecatrailError, match=r"start: body C is 0.035[0-9]* m from walls"):
        plan("differential-trailer", aisle, (1.5, 1.3, 0.0), (4.5, 1.3, 0.0),
             initial={"alpha": 1.2}, time_limit=5.0)  # fmt: skip


def test_the_closed_loop_of_a_plan_stops_at_the_time_limit(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The time limit bounds the closed-loop run too (a review found a 5 s limit ending after
    14.6 s): the run is given what is left of the limit and stops there, and `plan` says
    that a path was found but the closed loop ran out of time. The tracker's clock is a fake
    one that advances 1 s at every reading, and the limit is 4 readings away: the run stops
    after a few steps, whatever the machine's speed."""
    import itertools
    import types

    from mecatrail.motion import tracking
    from mecatrail.planning import plan as plan_module
    from mecatrail.world.maps import WorldMap

    clock = itertools.count()
    monkeypatch.setattr(tracking, "time", types.SimpleNamespace(perf_counter=lambda: next(clock)))
    real = plan_module.track
    seen: list[str] = []

    def hurried(*args: object, **kwargs: object) -> object:
        kwargs["deadline"] = next(clock) + 4
        try:
            return real(*args, **kwargs)  # type: ignore[arg-type]
        except MecatrailError as exc:
            seen.append(str(exc))
            raise

    monkeypatch.setattr(plan_module, "track", hurried)
    walls = np.array([[0, 0], [3, 0], [3, 1.2], [1.2, 1.2], [1.2, 3], [0, 3]], dtype=float)
    hall = WorldMap((), walls=shapely.Polygon(walls), source="L")
    with pytest.raises(MecatrailError, match="a path was found, but tracking: out of time at") as e:
        plan_module.plan("differential-trailer", hall, (0.6, 2.5, -math.pi / 2), (2.4, 0.6, 0.0),
                         time_limit=30.0, seed=1)  # fmt: skip
    assert e.value.field == "time_limit"
    assert len(seen) == 1 and seen[0].startswith("tracking: out of time at t = ")
    t_stop = float(seen[0].split("t = ")[1].split(" s")[0])
    assert 0.0 < t_stop < 1.0  # a few steps into a run of several seconds
