"""Body outlines: the train file's ``[bodies.outline]`` (rectangle or polygon), the default
derived from the wheels, parts that take an outline, and every bad value refused with the
field at fault."""

from __future__ import annotations

import pytest

from mecatrail.core.errors import MecatrailError
from mecatrail.io.trainfile import dumps, loads
from mecatrail.model import parts
from mecatrail.model.outline import Outline, polygon, rectangle
from mecatrail.model.presets import preset

BASE = """
format = 1
[parameters.R_C]
value = 0.05
unit = "m"
[parameters.l_C]
value = 0.15
unit = "m"
[[bodies]]
name = "C"
heading = "psi"
[[bodies.wheels]]
name = "phi1"
kind = "conventional"
position = [0.1, "l_C"]
radius = "R_C"
[[bodies.wheels]]
name = "phi2"
kind = "conventional"
position = [-0.2, "-l_C"]
radius = 0.04
"""


def train_with(outline: str):
    return loads(BASE + outline).train


def test_rectangle_from_length_width_and_center() -> None:
    train = train_with("[bodies.outline]\nlength = 0.6\nwidth = 0.4\ncenter = [0.1, -0.05]\n")
    points = train.outline(0).points
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((-0.2, 0.4, -0.25, 0.15))
    assert train.outline(0).area == pytest.approx(0.24)
    assert not train.outline(0).derived


def test_rectangle_center_defaults_to_the_reference_point() -> None:
    points = train_with("[bodies.outline]\nlength = 0.5\nwidth = 0.3\n").outline(0).points
    assert sorted(points) == sorted([(0.25, 0.15), (-0.25, 0.15), (-0.25, -0.15), (0.25, -0.15)])


def test_concave_polygon() -> None:
    train = train_with("[bodies.outline]\npolygon = [[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], "
                       "[0.3, -0.2], [0.0, 0.0]]\n")  # fmt: skip
    # shoelace by hand: the 0.6 x 0.4 box less the triangle (0.3, 0.2), (0.3, -0.2), (0, 0)
    assert train.outline(0).area == pytest.approx(0.24 - 0.5 * 0.4 * 0.3)


def test_default_is_the_wheel_footprint_plus_the_radius() -> None:
    outline = train_with("").outline(0)
    assert outline.derived
    xs, ys = [p[0] for p in outline.points], [p[1] for p in outline.points]
    # wheel centres xi in [-0.2, 0.1], eta in [-0.15, 0.15]; the largest radius 0.05
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((-0.25, 0.15, -0.2, 0.2))


def test_outline_survives_a_round_trip_through_the_file() -> None:
    scenario = loads(BASE + "[bodies.outline]\nlength = 0.6\nwidth = 0.4\n")
    again = loads(dumps(scenario))
    assert again.train.bodies[0].outline == scenario.train.bodies[0].outline
    assert again == scenario


@pytest.mark.parametrize(
    ("text", "field", "words"),
    [
        ("length = -0.6\nwidth = 0.4\n", "bodies[0].outline.length", "not a size"),
        ("length = 0.6\nwidth = 0.0\n", "bodies[0].outline.width", "not a size"),
        ("length = 0.6\n", "bodies[0].outline", "missing required key 'width'"),
        ("length = 0.6\nwidth = 'wide'\n", "bodies[0].outline.width", "expected a number"),
        ("length = 0.6\nwidth = nan\n", "bodies[0].outline.width", "not a finite"),
        ("length = 0.6\nwidth = 0.4\ncenter = [0.1]\n", "bodies[0].outline.center", "[xi, eta]"),
        ("polygon = [[0, 0], [1, 0]]\n", "bodies[0].outline.polygon", "closed polygon"),
        ("polygon = [[0, 0], [1, 1], [1, 0], [0, 1]]\n", "bodies[0].outline.polygon",
         "self-intersecting"),
        ("polygon = [[0, 0], [1, 0], [2, 0]]\n", "bodies[0].outline.polygon", "no area"),
        ("polygon = [[0, 0], [1, 0], [1, inf]]\n", "bodies[0].outline.polygon[2]", "finite"),
        ("polygon = [[0, 0], [1, 0], [1, 1]]\nlength = 1.0\n", "bodies[0].outline.length",
         "not both"),
        ("size = 1.0\n", "bodies[0].outline", "unknown name 'size'"),
    ],
)  # fmt: skip
def test_bad_outlines_name_the_field(text: str, field: str, words: str) -> None:
    with pytest.raises(MecatrailError) as caught:
        train_with("[bodies.outline]\n" + text)
    assert caught.value.field == field
    assert words in str(caught.value)
    assert "line" in str(caught.value)


def test_parts_take_an_outline_and_presets_have_realistic_ones() -> None:
    box = rectangle(0.7, 0.6)
    assert parts.four_mecanum(outline=box).outline == box
    assert all(body.outline == box for _, body in parts.trailers(2, box))
    train = preset("four-mecanum-trailer").train
    lead, cart = train.outlines
    # the tug's plate covers every wheel's footprint; the cart stops short of the hitch
    for wheel in train.bodies[0].wheels:
        xi, eta = (float(v.subs(train.parameter_symbols)) for v in wheel.position)
        assert max(abs(p[0]) for p in lead.points) >= abs(xi) + 0.05
        assert max(abs(p[1]) for p in lead.points) >= abs(eta)
    b_s = train.parameter("b_S").value
    assert max(p[0] for p in cart.points) < b_s


def test_outline_rejects_what_is_not_one() -> None:
    with pytest.raises(MecatrailError, match="not an Outline"):
        parts.axle("S", "chi", wheels=("a", "b"), half_track=0.1, radius=0.03,
                   outline=[(0, 0), (1, 0), (1, 1)])  # type: ignore[arg-type]  # fmt: skip
    assert polygon([(0, 0), (1, 0), (1, 1), (0, 0)]).points == ((0, 0), (1, 0), (1, 1))
    assert isinstance(rectangle(1, 1), Outline)


def test_top_views_urdf_and_viewer_draw_the_outlines() -> None:
    """Every drawing takes its hull from :func:`mecatrail.present.topview.shapes`, which is
    the body's outline (the old drawing was its own rectangle about the wheels)."""
    from mecatrail.present.scene import spec
    from mecatrail.present.topview import shapes
    from mecatrail.simulation.simulator import simulate

    for name in ("four-mecanum-trailer", "differential-trailer"):
        train = preset(name).train
        for shape, outline in zip(shapes(train), train.outlines, strict=True):
            assert shape.hull.tolist() == [list(p) for p in outline.points]
    run = simulate("four-mecanum-trailer", t_end=0.2, dt=0.1)
    bodies = spec(run)["bodies"]
    assert bodies[1]["hull"] == [list(p) for p in rectangle(0.20, 0.26).points]  # type: ignore[index]
