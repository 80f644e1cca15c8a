"""Maps: a ROS occupancy map lands where its YAML says (origin with yaw, negate, thresholds,
trinary / scale / raw), the same obstacles from a ROS map, a polygon file and a DXF give the
same clearance to within the map's resolution, clearance and collision agree with an
independent numpy check, and every malformed file is refused with its file and field."""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import numpy as np
import pytest
import shapely
from PIL import Image

import collision_check
from mecatrail.core.errors import MecatrailError
from mecatrail.model.presets import preset
from mecatrail.world.maps import WorldMap, read_map
from mecatrail.world.outlines import outlines
from mecatrail.world.place import placed

RES = 0.05
ROWS, COLS = 60, 80


def world_of(u: float, v: float, origin: tuple[float, float, float]) -> tuple[float, float]:
    """A point of the map frame (metres from the image's lower-left corner) in the world."""
    x0, y0, yaw = origin
    return x0 + u * math.cos(yaw) - v * math.sin(yaw), y0 + u * math.sin(yaw) + v * math.cos(yaw)


def write_ros(tmp: Path, pixels: np.ndarray, origin, name: str = "map", suffix: str = "pgm",
              **keys: object) -> Path:  # fmt: skip
    image = tmp / f"{name}.{suffix}"
    Image.fromarray(pixels.astype(np.uint8)).save(image)
    lines = [f"image: {image.name}", f"resolution: {RES}", f"origin: {list(origin)}"]
    lines += [f"{key}: {value}" for key, value in keys.items()]
    path = tmp / f"{name}.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def corner_image(value: int = 0, background: int = 254) -> np.ndarray:
    """Free image with a marked block in the top-left corner: rows 0-4, columns 0-5."""
    pixels = np.full((ROWS, COLS), background)
    pixels[0:5, 0:6] = value
    return pixels


def corner_polygon(origin) -> shapely.Polygon:
    """Where the marked block must land: columns 0-6 and the top 5 rows of the image
    (image row 0 is the top: map-frame v from (ROWS - 5) RES to ROWS RES)."""
    u0, u1, v0, v1 = 0.0, 6 * RES, (ROWS - 5) * RES, ROWS * RES
    return shapely.Polygon(
        [world_of(u, v, origin) for u, v in ((u0, v0), (u1, v0), (u1, v1), (u0, v1))]
    )


@pytest.mark.parametrize("origin", [(0.0, 0.0, 0.0), (1.5, -2.0, 0.4)])
def test_ros_corner_lands_where_the_yaml_says(tmp_path: Path, origin) -> None:
    world = read_map(write_ros(tmp_path, corner_image(), origin))
    union = shapely.union_all(world.obstacles)
    expected = corner_polygon(origin)
    assert union.symmetric_difference(expected).area < 1e-9
    assert world.resolution == RES
    # the walls are the image, its lower-left corner at the origin
    assert world.walls is not None
    assert shapely.Point(world_of(0, 0, origin)).distance(world.walls.exterior) < 1e-12
    assert world.walls.area == pytest.approx(ROWS * COLS * RES**2)
    # a point just inside the image's far (top-right) corner is free, the marked one is not
    assert world.collides(shapely.Point(world_of(0.01, ROWS * RES - 0.01, origin)))
    assert not world.collides(shapely.Point(world_of(COLS * RES - 0.1, ROWS * RES - 0.1, origin)))


def test_ros_negate_swaps_black_and_white(tmp_path: Path) -> None:
    origin = (0.0, 0.0, 0.0)
    inverted = 255 - corner_image()  # the block white, the rest black
    world = read_map(write_ros(tmp_path, inverted, origin, negate=1))
    assert (
        shapely.union_all(world.obstacles).symmetric_difference(corner_polygon(origin)).area < 1e-9
    )
    plain = read_map(write_ros(tmp_path, inverted, origin, name="plain", negate=0))
    # without negate the black background is occupied and only the block is free
    assert shapely.union_all(plain.obstacles).area == pytest.approx((ROWS * COLS - 30) * RES**2)


@pytest.mark.parametrize(
    ("mode", "occupied", "free", "blocked"),
    [
        ("trinary", 0.65, 0.25, True),  # p = 1 - 100/255 = 0.608: unknown, an obstacle
        ("scale", 0.65, 0.25, False),  # in between is a cost in scale mode: free
        ("trinary", 0.60, 0.25, True),  # above occupied_thresh: occupied
        ("scale", 0.60, 0.25, True),
        ("trinary", 0.65, 0.61, False),  # below free_thresh: free
    ],
)
def test_ros_thresholds_and_modes(tmp_path: Path, mode, occupied, free, blocked) -> None:
    pixels = corner_image(value=100)
    world = read_map(write_ros(tmp_path, pixels, (0, 0, 0), mode=mode,
                               occupied_thresh=occupied, free_thresh=free))  # fmt: skip
    assert world.collides(shapely.Point(0.1, ROWS * RES - 0.1)) is blocked
    assert not world.collides(shapely.Point(2.0, 1.0))


def test_ros_scale_mode_transparent_is_unknown_and_raw_is_percent(tmp_path: Path) -> None:
    rgba = np.zeros((ROWS, COLS, 4))
    rgba[..., :3] = 254
    rgba[..., 3] = 255
    rgba[0:5, 0:6, 3] = 0  # transparent: unknown in scale mode
    image = tmp_path / "alpha.png"
    Image.fromarray(rgba.astype(np.uint8), "RGBA").save(image)
    (tmp_path / "alpha.yaml").write_text(
        f"image: alpha.png\nresolution: {RES}\norigin: [0, 0, 0]\nmode: scale\n"
    )
    world = read_map(tmp_path / "alpha.yaml")
    assert (
        shapely.union_all(world.obstacles).symmetric_difference(corner_polygon((0, 0, 0))).area
        < 1e-9
    )
    raw = np.zeros((ROWS, COLS))
    raw[0:5, 0:6] = 100  # occupancy 100 %
    raw[-1, -1] = 50  # 50 %: below occupied_thresh 0.65
    world = read_map(write_ros(tmp_path, raw, (0, 0, 0), name="raw", mode="raw"))
    assert (
        shapely.union_all(world.obstacles).symmetric_difference(corner_polygon((0, 0, 0))).area
        < 1e-9
    )


# --- the same obstacles in three formats ------------------------------------------------------

#: Two racks in cells (columns c0..c1, rows r0..r1 counted from the top) of a 80 x 60 map.
RACKS = [(10, 30, 20, 26), (40, 44, 8, 50)]
ORIGIN = (-1.0, 0.5, 0.25)


def rack_corners(rack, origin=ORIGIN) -> list[tuple[float, float]]:
    c0, c1, r0, r1 = rack
    u0, u1, v0, v1 = c0 * RES, c1 * RES, (ROWS - r1) * RES, (ROWS - r0) * RES
    return [world_of(u, v, origin) for u, v in ((u0, v0), (u1, v0), (u1, v1), (u0, v1))]


def three_maps(tmp: Path) -> list[WorldMap]:
    pixels = np.full((ROWS, COLS), 254)
    for c0, c1, r0, r1 in RACKS:
        pixels[r0:r1, c0:c1] = 0
    ros = read_map(write_ros(tmp, pixels, ORIGIN))
    toml = tmp / "racks.toml"
    toml.write_text("format = 1\n" + "".join(
        f"[[obstacles]]\nname = 'rack {k}'\npolygon = {[list(p) for p in rack_corners(r)]}\n"
        for k, r in enumerate(RACKS)
    ))  # fmt: skip
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 4  # millimetres
    doc.layers.add("RACKS")
    doc.layers.add("NOTES")
    for rack in RACKS:
        points = [(1000 * x, 1000 * y) for x, y in rack_corners(rack)]
        doc.modelspace().add_lwpolyline(points, close=True, dxfattribs={"layer": "RACKS"})
    doc.modelspace().add_lwpolyline([(0, 0), (5000, 5000)], dxfattribs={"layer": "NOTES"})
    doc.saveas(tmp / "racks.dxf")
    return [ros, read_map(toml), read_map(tmp / "racks.dxf", layers=["RACKS"])]


def footprint(x: float, y: float, heading: float) -> shapely.Polygon:
    return placed(outlines(preset("four-mecanum-trailer").train)["C"], x, y, heading)


def test_same_obstacles_from_ros_toml_and_dxf_give_the_same_clearance(tmp_path: Path) -> None:
    maps = three_maps(tmp_path)
    assert [len(m.obstacles) for m in maps] == [2, 2, 2]
    assert maps[2].names[0].startswith("RACKS #")
    # beside each rack, nearer to it than to the image's border (the ROS map's walls)
    for u, v, heading in [(1.0, 1.2, 0.3), (2.7, 1.5, -1.0), (1.0, 2.35, 2.0)]:
        values = [m.clearance(footprint(*world_of(u, v, ORIGIN), heading)) for m in maps]
        assert min(values) > 0.05, values
        assert max(values) - min(values) <= RES, values
        # the exact polygons agree with each other far better (mm-drawn DXF, floats)
        assert values[1] == pytest.approx(values[2], abs=1e-9)


# --- an independent check of clearance and collision ------------------------------------------


def ring(polygon: shapely.Polygon) -> np.ndarray:
    return np.asarray(polygon.exterior.coords)[:-1]


def independent_clearance(shape: shapely.Polygon, obstacles: list[np.ndarray]) -> float:
    """:func:`collision_check.clearance` of the footprint's vertices, each rack one ring."""
    return collision_check.clearance([ring(shape)], [[o] for o in obstacles])


def test_clearance_agrees_with_an_independent_check_and_a_wall_is_caught(tmp_path: Path) -> None:
    world = three_maps(tmp_path)[1]
    racks = [np.array(rack_corners(r)) for r in RACKS]
    rng = np.random.default_rng(7)
    seen_collision = seen_free = 0
    for _ in range(60):
        pose = (rng.uniform(-1, 3), rng.uniform(0.5, 3.5), rng.uniform(-math.pi, math.pi))
        shape = footprint(*pose)
        expected = independent_clearance(shape, racks)
        assert world.clearance(shape) == pytest.approx(expected, abs=1e-12)
        assert world.collides(shape) is (expected == 0.0)
        seen_collision += expected == 0.0
        seen_free += expected > 0.0
    assert seen_collision and seen_free
    # a footprint straight through the thin rack (its corners on both sides, none inside)
    c0, c1, r0, r1 = RACKS[1]
    mid = rack_corners((c0, c1, r0, r1))
    centre = np.mean(mid, axis=0)
    through = footprint(float(centre[0]), float(centre[1]), ORIGIN[2])
    assert not collision_check.inside(ring(through), [np.array(mid)]).any()
    assert independent_clearance(through, racks) == 0.0
    assert world.collides(through) and world.clearance(through) == 0.0
    distance, name, point = world.nearest(through)
    assert (distance, name) == (0.0, "rack 1")
    assert shapely.Point(point).distance(shapely.Polygon(mid)) < 1e-9


def test_walls_bound_the_free_region(tmp_path: Path) -> None:
    path = tmp_path / "room.toml"
    path.write_text("format = 1\n[walls]\npolygon = [[0, 0], [4, 0], [4, 3], [0, 3]]\n")
    world = read_map(path)
    assert world.bounds == (0.0, 0.0, 4.0, 3.0)
    box = shapely.box(1, 1, 2, 1.5)
    assert world.clearance(box) == pytest.approx(1.0)  # 1 m to the left and to the bottom wall
    assert world.nearest(box)[1] == "walls"
    assert (
        world.collides(shapely.box(3.5, 1, 4.5, 2))
        and world.clearance(shapely.box(3.5, 1, 4.5, 2)) == 0.0
    )
    assert world.collides(shapely.box(5, 5, 6, 6))


# --- malformed maps ---------------------------------------------------------------------------


def bad_files(tmp: Path) -> dict[str, tuple[Path, str, str]]:
    """name -> (file, the field the error names, words of the message)."""
    Image.fromarray(np.full((4, 4), 254, dtype=np.uint8)).save(tmp / "ok.pgm")
    img = "image: ok.pgm\nresolution: 0.1\n"
    obstacle = "format = 1\n[[obstacles]]\npolygon = "
    square = obstacle + "[[0, 0], [1, 0], [1, 1]]\n"
    files = {
        "no resolution": ("a.yaml", "image: ok.pgm\n", "resolution", "missing"),
        "no image file": ("b.yaml", "image: gone.pgm\nresolution: 0.1\n", "image", "not exist"),
        "bad resolution": ("c.yaml", "image: ok.pgm\nresolution: -1\n", "resolution", "positive"),
        "bad origin": ("d.yaml", img + "origin: [0, 0]\n", "origin", "[x, y, yaw]"),
        "bad mode": ("e.yaml", img + "mode: fancy\n", "mode", "unknown mode"),
        "bad threshold": ("f.yaml", img + "free_thresh: 0.9\n", "free_thresh", "above"),
        "bad negate": ("g.yaml", img + "negate: 2\n", "negate", "not 0 or 1"),
        "not yaml": ("h.yaml", "image: [unclosed\n", None, "not valid YAML"),
        "unclosed polygon": ("a.toml", obstacle + "[[0, 0], [1, 0]]\n", "obstacles[0].polygon",
                             "closed polygon"),
        "self-intersecting": ("b.toml", obstacle + "[[0, 0], [1, 1], [1, 0], [0, 1]]\n",
                              "obstacles[0].polygon", "Self-intersection"),
        "bad point": ("c.toml", obstacle + "[[0, 0], [1, 0], [1, 'x']]\n",
                      "obstacles[0].polygon[2]", "two finite numbers"),
        "bad format": ("d.toml", square.replace("format = 1", "format = 2"), "format",
                       "not supported"),
        "unknown key": ("e.toml", square + "colour = 1\n", "obstacles[0].colour", "unknown key"),
        "empty map": ("f.toml", "format = 1\n", "obstacles", "neither obstacles nor walls"),
        "unknown suffix": ("map.png", "", "map", "unknown suffix"),
    }  # fmt: skip
    result = {}
    for name, (file, text, field, words) in files.items():
        (tmp / file).write_text(text)
        result[name] = (tmp / file, field, words)
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1)], dxfattribs={"layer": "WALLS"})
    doc.saveas(tmp / "open.dxf")
    result["dxf without closed polylines"] = (tmp / "open.dxf", "polylines", "no closed polyline")
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline([(0, 0), (1, 1), (1, 0), (0, 1)], close=True)
    doc.saveas(tmp / "cross.dxf")
    result["dxf self-intersecting"] = (tmp / "cross.dxf", "0 #", "not simple")
    (tmp / "junk.dxf").write_text("this is not a dxf\n")
    result["not a dxf"] = (tmp / "junk.dxf", "file", "not a readable DXF")
    result["missing file"] = (tmp / "nowhere.yaml", "map", "no such file")
    return result


NAMES = [
    "no resolution", "no image file", "bad resolution", "bad origin", "bad mode", "bad threshold",
    "bad negate", "not yaml", "unclosed polygon", "self-intersecting", "bad point", "bad format",
    "unknown key", "empty map", "unknown suffix", "dxf without closed polylines",
    "dxf self-intersecting", "not a dxf", "missing file",
]  # fmt: skip


@pytest.mark.parametrize("name", NAMES)
def test_malformed_maps_name_file_and_field(tmp_path: Path, name: str) -> None:
    path, field, words = bad_files(tmp_path)[name]
    with pytest.raises(MecatrailError) as caught:
        read_map(path)
    message = str(caught.value)
    assert words in message
    assert str(path) in message
    if field is not None:
        assert caught.value.field is not None and caught.value.field.startswith(field)
    assert "np.float64" not in message and "\n" not in message


def test_dxf_unknown_layer_lists_the_layers(tmp_path: Path) -> None:
    three_maps(tmp_path)
    with pytest.raises(MecatrailError, match=r"no layer 'SHELVES'.*RACKS") as caught:
        read_map(tmp_path / "racks.dxf", layers=["SHELVES"])
    assert caught.value.field == "layers"
    with pytest.raises(MecatrailError, match="no closed polyline on layers NOTES"):
        read_map(tmp_path / "racks.dxf", layers=["NOTES"])


def test_dxf_polyline_drawn_closed_without_the_flag_is_an_obstacle(tmp_path: Path) -> None:
    """A rack drawn by snapping the last vertex onto the first (no closed flag) is as closed
    as one with the flag: both are obstacles, none silently dropped."""
    doc = ezdxf.new(units=4)  # millimetres
    space = doc.modelspace()
    space.add_lwpolyline([(0, 0), (1000, 0), (1000, 500), (0, 500)], close=True)
    space.add_lwpolyline([(3000, 0), (4000, 0), (4000, 500), (3000, 500), (3000, 0)])
    space.add_polyline2d([(6000, 0), (7000, 0), (7000, 500), (6000, 500), (6000, 0)])
    space.add_lwpolyline([(0, 2000), (1000, 2000), (1000, 2500)])  # open: ignored
    doc.saveas(tmp_path / "snapped.dxf")
    world = read_map(tmp_path / "snapped.dxf")
    expected = [shapely.box(x, 0.0, x + 1.0, 0.5) for x in (0.0, 3.0, 6.0)]
    assert len(world.obstacles) == 3
    for got, want in zip(world.obstacles, expected, strict=True):
        assert got.symmetric_difference(want).area < 1e-12
    assert world.collides(shapely.Point(3.5, 0.25))


def test_dxf_racks_as_block_references_and_pillars_as_circles(tmp_path: Path) -> None:
    """Floor plans draw racks as inserted blocks and pillars as circles: both are obstacles,
    a block placed by its reference's insertion point, rotation and scale, its contents on
    layer 0 taking the reference's layer (the DXF rule), so a layer filter finds them."""
    doc = ezdxf.new(units=6)
    for layer in ("RACKS", "PILLARS", "OTHER"):
        doc.layers.add(layer)
    block = doc.blocks.new("RACK")
    block.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True)  # on layer 0
    space = doc.modelspace()
    space.add_blockref("RACK", (5, 1), dxfattribs={"layer": "RACKS", "rotation": 90,
                                                    "xscale": 0.5, "yscale": 0.5})  # fmt: skip
    space.add_circle((0, 4), 0.3, dxfattribs={"layer": "PILLARS"})
    space.add_lwpolyline([(9, 9), (10, 9), (10, 10), (9, 10)], close=True,
                         dxfattribs={"layer": "OTHER"})  # fmt: skip
    doc.saveas(tmp_path / "plan.dxf")
    # the block (0..2 x 0..1), halved, turned by 90 degrees about (0, 0), then moved to (5, 1)
    rack = shapely.box(4.5, 1.0, 5.0, 2.0)
    world = read_map(tmp_path / "plan.dxf", layers=["RACKS", "PILLARS"])
    assert len(world.obstacles) == 2
    assert world.obstacles[0].symmetric_difference(rack).area < 1e-9
    assert world.names[0].startswith("RACKS #")
    pillar = world.obstacles[1]
    assert shapely.Point(0, 4).buffer(0.3 - 1e-3).within(pillar)
    vertices = np.asarray(pillar.exterior.coords)
    assert np.hypot(vertices[:, 0], vertices[:, 1] - 4).max() < 0.3 + 1e-3  # flattened to 1 mm


def test_unitless_dxf_wider_than_ten_km_is_refused_naming_the_fix(tmp_path: Path) -> None:
    """A floor plan drawn in millimetres without ``$INSUNITS`` is read as metres: a 40 m hall
    becomes 40 km. Refused with the fix named (set $INSUNITS or pass units); with
    ``units=0.001`` it reads as the 40 m hall, and a unitless 40 m drawing still reads."""
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = 0  # unitless
    doc.modelspace().add_lwpolyline([(0, 0), (40000, 0), (40000, 500), (0, 500)], close=True)
    doc.saveas(tmp_path / "mm.dxf")
    with pytest.raises(MecatrailError, match=r"40000 m.*set \$INSUNITS.*pass units") as caught:
        read_map(tmp_path / "mm.dxf")
    assert caught.value.field == "$INSUNITS"
    world = read_map(tmp_path / "mm.dxf", units=0.001)
    assert world.obstacles[0].symmetric_difference(shapely.box(0, 0, 40, 0.5)).area < 1e-12
    small = ezdxf.new()
    small.header["$INSUNITS"] = 0
    small.modelspace().add_lwpolyline([(0, 0), (40, 0), (40, 0.5), (0, 0.5)], close=True)
    small.saveas(tmp_path / "m.dxf")
    assert read_map(tmp_path / "m.dxf").obstacles[0].area == pytest.approx(20.0, abs=1e-12)
    with pytest.raises(MecatrailError, match="units"):
        read_map(tmp_path / "m.dxf", units=-1.0)


def fragmented_mask() -> np.ndarray:
    """Blocked cells of a 30 x 40 image: a checkerboard band (cells meeting only at corners),
    a ring with an island in its hole, and a staircase of cells meeting diagonally."""
    mask = np.zeros((30, 40), dtype=bool)
    mask[0:10] = np.indices((10, 40)).sum(axis=0) % 2 == 1
    mask[14:26, 4:18] = True
    mask[16:24, 6:16] = False
    mask[19:21, 10:12] = True
    for k in range(8):
        mask[14 + k, 24 + k] = mask[14 + k, 25 + k] = True
    mask[22, 24] = True  # touches the staircase at a corner only
    return mask


def test_fragmented_ros_map_has_the_exact_area_and_the_clearances_of_its_cells(
    tmp_path: Path,
) -> None:
    """The merged polygons of a fragmented map cover exactly its blocked cells: the area is
    the cell count times RES^2, the parts do not overlap, and the clearance of footprints
    equals that of the map made of one box per blocked cell (placed here from the YAML's
    origin and yaw), to 1e-9 m."""
    origin = (1.5, -2.0, 0.4)
    mask = fragmented_mask()
    world = read_map(write_ros(tmp_path, np.where(mask, 0, 254), origin))
    rows = mask.shape[0]
    cells = [
        shapely.Polygon([world_of(u * RES, v * RES, origin)
                         for u, v in ((c, rows - 1 - r), (c + 1, rows - 1 - r),
                                      (c + 1, rows - r), (c, rows - r))])
        for r, c in zip(*np.nonzero(mask), strict=True)
    ]  # fmt: skip
    reference = WorldMap(tuple(cells), tuple(f"cell {k}" for k in range(len(cells))),
                         world.walls, RES, world.bounds)  # fmt: skip
    area = sum(o.area for o in world.obstacles)
    assert area == pytest.approx(mask.sum() * RES**2, rel=1e-12)
    assert shapely.union_all(world.obstacles).area == pytest.approx(area, rel=1e-12)
    assert all(o.is_valid for o in world.obstacles)
    rng = np.random.default_rng(3)
    probes = [
        shapely.Point(world_of(u, v, origin)).buffer(radius)
        for u, v, radius in zip(rng.uniform(0.1, 1.9, 40), rng.uniform(0.1, 1.4, 40),
                                rng.uniform(0.005, 0.05, 40), strict=True)
    ]  # fmt: skip
    got = world.clearances(probes)
    want = reference.clearances(probes)
    assert np.allclose(got, want, rtol=0.0, atol=1e-9)
    assert (got == 0).any() and (got > 0).any()


def test_ros_map_over_the_run_cap_is_refused_with_the_count(tmp_path: Path) -> None:
    """A 6 x 6 checkerboard has 18 blocked cells meeting only at corners: each of their
    4 edges is a boundary run of its own, 72 in all; a cap of 71 refuses it, naming both
    numbers, and a cap of 72 reads it."""
    from mecatrail.world.rosmap import read_ros_map

    board = np.indices((6, 6)).sum(axis=0) % 2 == 1
    path = write_ros(tmp_path, np.where(board, 0, 254), (0.0, 0.0, 0.0))
    with pytest.raises(MecatrailError, match=r"72 boundary runs.*more than 71") as caught:
        read_ros_map(path, max_runs=71)
    assert caught.value.field == "image"
    assert len(read_ros_map(path, max_runs=72).obstacles) == 18
