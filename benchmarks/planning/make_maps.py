"""Write the planning benchmark's maps (run from the repository root):

    python benchmarks/planning/make_maps.py

Each map is a box (the free region's walls) with obstacle polygons in it, written in one of
the three formats ``mecatrail`` reads: a polygon file (``.toml``: ``[walls]`` and
``[[obstacles]]``), a ROS ``map_server`` map (``.yaml`` + ``.pgm``, 2 cm cells, the box
is the image) or a DXF floor plan (``.dxf``: closed polylines, the box as four wall bars
outside it). ``scenarios.toml`` names the map, start and goal of every scenario.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely

HERE = Path(__file__).parent
RESOLUTION = 0.02


def box(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def corner(w: float) -> tuple[tuple[float, ...], list]:
    """A 90 deg corner: a vertical aisle down into a horizontal one, both ``w`` wide."""
    return (0.0, 0.0, 5.0, 5.0), [box(w, w, 5.0, 5.0)]


def aisles(w: float) -> tuple[tuple[float, ...], list]:
    """Racks in a row, aisles ``w`` wide between them, a cross aisle ``w`` wide below."""
    racks, x = [], w
    while x + 0.6 <= 6.0 - w:
        racks.append(box(x, w, x + 0.6, 5.0))
        x += 0.6 + w
    return (0.0, 0.0, x, 5.0), racks


def doorway(d: float) -> tuple[tuple[float, ...], list]:
    """Two rooms 3 m x 3 m, a wall 0.2 m thick between them with a door ``d`` wide."""
    y0 = 1.5 - d / 2
    return (0.0, 0.0, 6.2, 3.0), [box(3.0, 0.0, 3.2, y0), box(3.0, y0 + d, 3.2, 3.0)]


def bays(w: float, depth: float = 0.6) -> tuple[tuple[float, ...], list]:
    """An aisle 1.6 m wide along racks with three bays ``w`` wide and ``depth`` deep."""
    racks, x = [], 0.0
    for k in range(3):
        right = 1.0 + k * (w + 0.8)
        racks.append(box(x, 1.6, right, 1.6 + depth))
        x = right + w
    racks.append(box(x, 1.6, max(x + 0.5, 5.0), 1.6 + depth))
    return (0.0, 0.0, max(x + 0.5, 5.0), 1.6 + depth), racks


def dead_end(w: float) -> tuple[tuple[float, ...], list]:
    """A dead-end corridor ``w`` wide and 4 m long opening on a 2 m square at its left."""
    return (0.0, 0.0, 6.0, 2.0), [box(2.0, 0.0, 6.0, 1.0 - w / 2), box(2.0, 1.0 + w / 2, 6.0, 2.0)]


def pillars() -> tuple[tuple[float, ...], list]:
    """An open hall 6 m x 5 m with square pillars 0.4 m wide."""
    out = []
    for x in (1.5, 3.0, 4.5):
        for y in (1.2, 2.5, 3.8):
            shift = 0.3 if y == 2.5 else 0.0
            out.append(box(x - 0.2 + shift, y - 0.2, x + 0.2 + shift, y + 0.2))
    return (0.0, 0.0, 6.0, 5.0), out


def closed_room() -> tuple[tuple[float, ...], list]:
    """A hall with a closed room: its walls 0.2 m thick, no door."""
    return (0.0, 0.0, 6.0, 4.0), [box(3.5, 1.0, 5.5, 1.2), box(3.5, 2.8, 5.5, 3.0),
                                  box(3.5, 1.2, 3.7, 2.8), box(5.3, 1.2, 5.5, 2.8)]


def dock() -> tuple[tuple[float, ...], list]:
    """A larger hall for the two-cart tug, a bay 1.5 m wide and 3 m deep."""
    return (0.0, 0.0, 12.0, 8.0), [box(0.0, 5.0, 5.0, 8.0), box(6.5, 5.0, 12.0, 8.0)]


def side_bay(w: float, bay: float = 0.6, depth: float = 0.9) -> tuple[tuple[float, ...], list]:
    """An aisle ``w`` wide, 6 m long, with one bay ``bay`` wide and ``depth`` deep at right
    angles off its top side, its left edge at x = 3."""
    top = w + depth
    return (0.0, 0.0, 6.0, top), [box(0.0, w, 3.0, top), box(3.0 + bay, w, 6.0, top)]


def parallel_dock(
    w: float, slot: float = 1.2, depth: float = 0.55
) -> tuple[tuple[float, ...], list]:
    """An aisle ``w`` wide, 6 m long, with a slot ``slot`` long and ``depth`` deep in its
    bottom side, its left end at x = 3 (a dock parallel to the aisle)."""
    return (0.0, 0.0, 6.0, depth + w), [box(0.0, 0.0, 3.0, depth), box(3.0 + slot, 0.0, 6.0, depth)]


def pocket(w: float, room: float = 1.38) -> tuple[tuple[float, ...], list]:
    """A narrow dead-end aisle ``w`` wide, 4 m long, ending in a square room ``room`` wide:
    the only place to turn (a car-like train of the presets needs a little more to turn
    round, the omnidirectional lead pivots its trailer there)."""
    y0 = (room - w) / 2
    return (0.0, 0.0, 4.0 + room, room), [box(0.0, 0.0, 4.0, y0), box(0.0, y0 + w, 4.0, room)]


def turn_bay(w: float, length: float = 1.4) -> tuple[tuple[float, ...], list]:
    """A closed bay ``length`` long and ``w`` wide, nothing in it: the train stands in its
    middle and turns round on the spot (the omnidirectional lead's crab turn)."""
    return (0.0, 0.0, length, w), []


MAPS = {
    "corner-1.0": (corner(1.0), "toml"),
    "corner-1.3": (corner(1.3), "yaml"),
    "corner-1.6": (corner(1.6), "dxf"),
    "aisles-1.3": (aisles(1.3), "toml"),
    "aisles-1.7": (aisles(1.7), "yaml"),
    "doorway-0.8": (doorway(0.8), "dxf"),
    "doorway-1.0": (doorway(1.0), "toml"),
    "bays-0.55": (bays(0.55), "toml"),
    "bays-0.65": (bays(0.65), "yaml"),
    "bays-0.8": (bays(0.8), "dxf"),
    "dead-end-1.0": (dead_end(1.0), "toml"),
    "dead-end-1.4": (dead_end(1.4), "dxf"),
    "pillars": (pillars(), "yaml"),
    "closed-room": (closed_room(), "toml"),
    "dock": (dock(), "toml"),
    "corner-1.1": (corner(1.1), "dxf"),
    "side-bay-1.4": (side_bay(1.4), "dxf"),
    "parallel-dock-1.4": (parallel_dock(1.4), "toml"),
    "pocket-0.8": (pocket(0.8), "dxf"),
    "pocket-0.9": (pocket(0.9), "yaml"),
    "turn-bay-1.3": (turn_bay(1.3), "toml"),
}


def write_toml(path: Path, bbox: tuple[float, ...], obstacles: list) -> None:
    lines = ["format = 1", "", "[walls]", f"polygon = {box(*bbox)}", ""]
    for polygon in obstacles:
        lines += ["[[obstacles]]", f"polygon = {polygon}", ""]
    path.write_text("\n".join(lines))


def write_ros(path: Path, bbox: tuple[float, ...], obstacles: list) -> None:
    x0, y0, x1, y1 = bbox
    cols, rows = round((x1 - x0) / RESOLUTION), round((y1 - y0) / RESOLUTION)
    xs = x0 + RESOLUTION * (np.arange(cols) + 0.5)
    ys = y1 - RESOLUTION * (np.arange(rows) + 0.5)  # image row 0 is the top
    gx, gy = np.meshgrid(xs, ys)
    union = shapely.union_all([shapely.Polygon(p) for p in obstacles])
    occupied = shapely.intersects_xy(union, gx, gy) if obstacles else np.zeros(gx.shape, bool)
    pixels = np.where(occupied, 0, 254).astype(np.uint8)
    image = path.with_suffix(".pgm")
    image.write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + pixels.tobytes())
    path.write_text(
        f"image: {image.name}\nresolution: {RESOLUTION}\norigin: [{x0}, {y0}, 0.0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n"
    )


def write_dxf(path: Path, bbox: tuple[float, ...], obstacles: list) -> None:
    import ezdxf

    document = ezdxf.new()
    document.header["$INSUNITS"] = 6
    space = document.modelspace()
    x0, y0, x1, y1 = bbox
    frame = [box(x0 - 0.2, y0 - 0.2, x1 + 0.2, y0), box(x0 - 0.2, y1, x1 + 0.2, y1 + 0.2),
             box(x0 - 0.2, y0, x0, y1), box(x1, y0, x1 + 0.2, y1)]  # fmt: skip
    for polygon in obstacles:
        space.add_lwpolyline(polygon, close=True, dxfattribs={"layer": "racks"})
    for polygon in frame:
        space.add_lwpolyline(polygon, close=True, dxfattribs={"layer": "walls"})
    document.saveas(path)


def main() -> None:
    for name, ((bbox, obstacles), kind) in MAPS.items():
        path = HERE / "maps" / f"{name}.{kind}"
        path.parent.mkdir(exist_ok=True)
        {"toml": write_toml, "yaml": write_ros, "dxf": write_dxf}[kind](path, bbox, obstacles)
        print(path)


if __name__ == "__main__":
    main()

