"""The swept path: a train driving a circle at constant wheel rates (the lead with a constant
body twist, the trailer in its steady state) sweeps two concentric annuli; the area,
off-tracking, overhang and corridor of :func:`mecatrail.world.envelope.envelope` match the
closed forms derived here from the geometry alone, and the clearance on a map matches an
obstacle placed at a known distance."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import shapely

import collision_check
import mecatrail as mt
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.simulation.poses import poses
from mecatrail.simulation.simulator import simulate
from mecatrail.world.envelope import envelope
from mecatrail.world.maps import WorldMap

RATES = {"phi1_dot": 10.0, "phi2_dot": 13.0, "phi3_dot": 8.0}


def rectangle_radii(corners: np.ndarray, centre: np.ndarray) -> tuple[float, float]:
    """Smallest and largest distance of an axis-aligned rectangle (its corners) from a point
    outside it: the largest at a corner, the smallest by clamping the point to the box."""
    low, high = corners.min(axis=0), corners.max(axis=0)
    nearest = np.clip(centre, low, high)
    return float(np.hypot(*(centre - nearest))), float(np.hypot(*(corners - centre).T).max())


@functools.cache
def circle_run(samples: int = 4000):
    """The lead's circle from its (constant) body twist, the trailer's steady hitch angle
    from the geometry (its axle points at the circle's centre, so the triangle centre, S, Q
    has a right angle at S: R_S = sqrt(R_Q^2 - b_S^2)), and the run from there."""
    scenario = preset("four-mecanum-trailer")
    train = scenario.train
    p = train.parameter_values
    probe = simulate(scenario, inputs=RATES, initial={"psi": 0.0, "alpha": 0.0}, t_end=0.1, dt=0.1)
    omega = float(probe["psi_dot"][0])
    v = np.array([probe["x_C_dot"][0], probe["y_C_dot"][0]])  # body frame at psi = 0
    centre = np.array([-v[1], v[0]]) / omega  # the ICR in the lead's frame: v = omega J (C - c)
    q = np.array([-p["b_C"], 0.0])
    r_q = float(np.hypot(*(q - centre)))
    r_s = math.sqrt(r_q**2 - p["b_S"] ** 2)
    beta = math.atan2(p["b_S"], r_s)
    for sign in (1.0, -1.0):  # the towed solution: S moves towards Q
        c, s = math.cos(sign * beta), math.sin(sign * beta)
        s_point = centre + (r_s / r_q) * np.array([[c, -s], [s, c]]) @ (q - centre)
        forward = (q - s_point) / p["b_S"]
        velocity = omega * np.array([-(s_point - centre)[1], (s_point - centre)[0]])
        if velocity @ forward > 0:
            break
    alpha = math.atan2(forward[1], forward[0])
    period = 2 * math.pi / abs(omega)
    run = simulate(scenario, inputs=RATES, initial={"psi": 0.0, "alpha": alpha},
                   t_end=1.02 * period, dt=period / samples)  # fmt: skip
    return train, run, centre, s_point, alpha, r_s


def test_circle_area_off_tracking_overhang_and_corridor_match_closed_forms() -> None:
    train, run, centre, s_point, alpha, r_s = circle_run()
    assert np.ptp(run["alpha"]) < 1e-6  # the trailer is in its steady state
    lead, cart = (np.array(o.points) for o in train.outlines)
    r_c = float(np.hypot(*centre))  # the lead point's circle
    in_c, out_c = rectangle_radii(lead, centre)
    # the centre in the trailer's frame: rotate (centre - S) by -alpha
    c, s = math.cos(alpha), math.sin(alpha)
    centre_s = np.array([[c, s], [-s, c]]) @ (centre - s_point)
    assert abs(centre_s[0]) < 1e-9 and abs(abs(centre_s[1]) - r_s) < 1e-9
    in_s, out_s = rectangle_radii(cart, centre_s)
    intervals = sorted([(in_c, out_c), (in_s, out_s)])
    merged = [list(intervals[0])]
    for a, b in intervals[1:]:
        if a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    area = sum(math.pi * (b**2 - a**2) for a, b in merged)
    result = envelope(run)
    assert result.area == pytest.approx(area, rel=1e-3)
    assert result.off_tracking["C"] == pytest.approx(0.0, abs=1e-9)
    assert result.off_tracking["S"] == pytest.approx(abs(r_c - r_s), abs=1e-3)
    assert result.overhang["C"] == pytest.approx(max(out_c - r_c, r_c - in_c), abs=1e-3)
    assert result.overhang["S"] == pytest.approx(max(out_s - r_c, r_c - in_s), abs=1e-3)
    assert len(merged) == 1  # one band: the corridor is its width
    assert result.corridor == pytest.approx(merged[0][1] - merged[0][0], rel=1e-3)
    assert 0 < result.bound < 1e-3


def test_clearance_on_a_map_names_the_body_and_the_obstacle() -> None:
    # 800 samples: the sliver on the turn's inner side is ~ 0.4 mm deep, within 2 mm
    train, run, centre, s_point, alpha, _ = circle_run(800)
    lead, cart = (np.array(o.points) for o in train.outlines)
    in_c, out_c = rectangle_radii(lead, centre)
    c, s = math.cos(alpha), math.sin(alpha)
    in_s, out_s = rectangle_radii(cart, np.array([[c, s], [-s, c]]) @ (centre - s_point))
    # the circle's centre in the world is ``centre``: the run starts at psi = 0, C at 0
    outer, inner = max(out_c, out_s), min(in_c, in_s)
    gap, post_radius = 0.3, inner - 0.2
    around = shapely.Point(*centre)
    ring = around.buffer(outer + gap + 1.0, quad_segs=128).difference(
        around.buffer(outer + gap, quad_segs=128)
    )
    post = around.buffer(post_radius, quad_segs=128)
    world = WorldMap((ring, post), ("outer ring", "post"))
    result = envelope(run, world)
    assert result.clearance == pytest.approx(0.2, abs=2e-3)
    assert result.obstacle == "post"
    assert result.body == ("C" if in_c < in_s else "S")
    assert result.where is not None and 0 <= result.where[0] <= run.t[-1]
    assert abs(math.hypot(*(np.array(result.where[1]) - centre)) - post_radius) < 1e-3
    far = envelope(run, WorldMap((ring,), ("outer ring",)))
    assert far.clearance == pytest.approx(gap, abs=2e-3)
    assert far.body == ("C" if out_c > out_s else "S") and far.obstacle == "outer ring"
    data = result.to_dict()
    assert data["collision"] is False and data["obstacle"] == "post"
    # a wall the run drives through: clearance 0, a collision
    wall = shapely.box(-0.1, -0.1, 0.1, 3.0)
    hit = envelope(run, WorldMap((wall,), ("wall",)))
    assert hit.clearance == 0.0 and hit.obstacle == "wall"


def test_envelope_is_exported_and_refuses_what_is_not_a_run() -> None:
    assert mt.envelope is envelope
    with pytest.raises(MecatrailError, match="expected a Trajectory"):
        envelope("run.csv")  # type: ignore[arg-type]
    _, run, *_ = circle_run(800)
    with pytest.raises(MecatrailError, match="not a WorldMap"):
        envelope(run, "map.yaml")  # type: ignore[arg-type]


@pytest.mark.slow
def test_envelope_clearance_agrees_with_the_independent_check() -> None:
    """The run's clearance from :mod:`collision_check` (numpy, per sample and bounded between
    samples) brackets the envelope's: the envelope is conservative (not above the per-sample
    minimum) and within the independent between-sample bound plus 2 mm."""
    train, run, centre, *_ = circle_run(800)
    lead = np.array(train.outlines[0].points)
    in_c, _ = rectangle_radii(lead, centre)
    post = shapely.Point(*centre).buffer(in_c - 0.25, quad_segs=16)
    wall = shapely.box(centre[0] - 0.05, centre[1] + 0.9, centre[0] + 0.05, centre[1] + 3.5)
    outlines = {
        b.name: np.array(o.points) for b, o in zip(train.bodies, train.outlines, strict=True)
    }
    for obstacles in ([post], [post, wall]):
        rings = [[np.asarray(o.exterior.coords)[:-1]] for o in obstacles]
        lower, per_sample, body = collision_check.run_clearance(outlines, poses(run), rings)
        result = envelope(run, WorldMap(tuple(obstacles)))
        assert result.clearance is not None
        assert result.clearance <= per_sample + 1e-9
        assert result.clearance >= lower - 2e-3
        if len(obstacles) == 2:  # the wall crosses the circle: both see the collision
            assert lower == 0.0 and result.clearance == 0.0
        else:
            assert lower > 0.2 and result.body == body


@pytest.mark.parametrize("speed", [10.0, -10.0])  # forwards, and in reverse (the cart ahead)
def test_straight_run_has_no_off_tracking_and_the_overhang_is_the_half_width(speed) -> None:
    """Driving straight at heading psi, the train stays on one line: every reference point is
    on the lead's path (off-tracking 0), every outline reaches its largest |eta| across it
    (the overhang): closed forms from the outlines alone, not distances along the path from
    its start and end points."""
    scenario = preset("four-mecanum-trailer")
    rates = dict.fromkeys(("phi1_dot", "phi2_dot", "phi3_dot"), speed)
    run = simulate(scenario, inputs=rates, initial={"psi": 0.3, "alpha": 0.0}, t_end=5.0, dt=0.05)
    assert np.ptp(run["psi"]) < 1e-12 and np.ptp(run["alpha"]) < 1e-12
    result = envelope(run)
    for body, outline in zip(scenario.train.bodies, scenario.train.outlines, strict=True):
        half = max(abs(eta) for _, eta in outline.points)
        assert result.off_tracking[body.name] == pytest.approx(0.0, abs=1e-9)
        assert result.overhang[body.name] == pytest.approx(half, abs=1e-9)


@pytest.mark.parametrize("turn", [0.5, 1.5, 2.0])  # heading change per step, in turns
def test_swept_area_holds_the_finely_sampled_one_however_coarse_the_steps(turn) -> None:
    """Turning in place at a constant rate, sampled once per ``turn`` revolutions: the
    rates at both samples are equal for whole turns, yet the body sweeps a disc of its
    outline's reach. The coarse envelope must hold the one sampled 1000 times finer."""
    scenario = preset("four-mecanum")
    rates = {"phi1_dot": -10.0, "phi2_dot": 10.0, "phi3_dot": -10.0}
    omega = float(simulate(scenario, inputs=rates, t_end=0.1, dt=0.1)["psi_dot"][0])
    step = 2 * math.pi * turn / abs(omega)
    fine = envelope(simulate(scenario, inputs=rates, t_end=step, dt=step / 1000))
    coarse = envelope(simulate(scenario, inputs=rates, t_end=step, dt=step))
    reach = max(math.hypot(*p) for p in scenario.train.outlines[0].points)
    assert fine.area == pytest.approx(math.pi * reach**2, rel=1e-3)  # the disc, turn >= 0.5
    assert fine.swept.difference(coarse.swept).area < 1e-6 * fine.area


def test_off_tracking_and_overhang_equal_a_plain_per_sample_distance() -> None:
    """The fast farthest-distance (k-d bound, exact distances only where they can win) gives
    what Shapely's plain distance does, sample by sample, from each outline point (boundary
    at SPACING, placed here by its own rotation) to the lead's path (the lead point's
    polyline, extended by one train length straight back and on), to 1e-9: the outline
    on a coarse circle, the reference points on the fine one and on the same run started
    straight (the cart swinging out), whose 1.02 turns bring the path back onto itself (there
    the nearest path vertex's two segments missed the nearest segment by 8e-4 m)."""
    from mecatrail.world.envelope import SPACING, _length
    from mecatrail.world.outlines import outlines

    def lead_path(run):
        xy = np.column_stack(poses(run)[run.train.bodies[0].name][:2])
        length = _length(run.train, outlines(run.train))
        first, last = xy[1] - xy[0], xy[-1] - xy[-2]
        return shapely.LineString(np.vstack([
            xy[0] - length * first / np.hypot(*first), xy,
            xy[-1] + length * last / np.hypot(*last),
        ]))  # fmt: skip

    fine = circle_run()[1]
    dt = float(fine.t[1] - fine.t[0])
    straight = simulate(preset("four-mecanum-trailer"), inputs=RATES, t_end=float(fine.t[-1]),
                        initial={"psi": 0.0, "alpha": 0.0}, dt=dt)  # fmt: skip
    for each in (fine, straight):
        path = lead_path(each)
        got = envelope(each).off_tracking
        for name, (x, y, _) in poses(each).items():
            points = shapely.points(np.column_stack([x, y]))
            assert got[name] == pytest.approx(float(shapely.distance(points, path).max()), abs=1e-9)
    train, run, *_ = circle_run(300)
    shapes = outlines(train)
    where = poses(run)
    path = lead_path(run)
    result = envelope(run)
    for name, shape in shapes.items():
        x, y, h = where[name]
        ring = np.asarray(shapely.segmentize(shape, SPACING).exterior.coords)[:-1]
        reference_point, reference_outline = 0.0, 0.0
        for k in range(len(x)):
            c, s = math.cos(h[k]), math.sin(h[k])
            placed = np.column_stack([x[k] + c * ring[:, 0] - s * ring[:, 1],
                                      y[k] + s * ring[:, 0] + c * ring[:, 1]])  # fmt: skip
            reference_outline = max(
                reference_outline, float(shapely.distance(shapely.points(placed), path).max())
            )
            reference_point = max(reference_point, shapely.Point(x[k], y[k]).distance(path))
        assert result.off_tracking[name] == pytest.approx(reference_point, abs=1e-9)
        assert result.overhang[name] == pytest.approx(reference_outline, abs=1e-9)
