"""ROS map images of every pixel format nav2 reads: a 1-bit image's white is free, a 16-bit
image's shade is its value over 65535, a transparent pixel counts in trinary mode as nav2
averages it (R + G + B + alpha) / 4, and an image too large for Pillow is refused with the
package's error. Each map marks one known cell; the expected obstacles are computed here from
nav2's rules by hand."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from PIL import Image

from mecatrail.core.errors import MecatrailError
from mecatrail.world.maps import read_map

RES = 0.1


def yaml_for(tmp: Path, image: str, extra: str = "") -> Path:
    path = tmp / f"{image}.yaml"
    path.write_text(f"image: {image}\nresolution: {RES}\norigin: [0, 0, 0]\n{extra}")
    return path


def cell(row: int, col: int, rows: int) -> shapely.Polygon:
    """Cell (row from the top, column) of an image ``rows`` high, in metres."""
    return shapely.box(col * RES, (rows - 1 - row) * RES, (col + 1) * RES, (rows - row) * RES)


def blocked_area(path: Path) -> float:
    return float(shapely.union_all(read_map(path).obstacles).area)


def test_one_bit_image_white_is_free(tmp_path: Path) -> None:
    pixels = np.ones((10, 10), dtype=bool)  # white
    pixels[2, 3] = False  # one black cell
    for name in ("bw.png", "bw.pbm"):
        Image.fromarray(pixels).save(tmp_path / name)
        with Image.open(tmp_path / name) as opened:
            assert opened.mode == "1"
        union = shapely.union_all(read_map(yaml_for(tmp_path, name)).obstacles)
        assert union.symmetric_difference(cell(2, 3, 10)).area < 1e-12


def test_sixteen_bit_shade_is_the_value_over_65535(tmp_path: Path) -> None:
    pixels = np.full((10, 10), 65535, dtype=np.uint16)  # white: free
    pixels[1, 1] = 200  # shade 0.003, p = 0.997: occupied
    pixels[4, 4] = 30000  # shade 0.458, p = 0.542: unknown (between 0.25 and 0.65)
    pixels[7, 7] = 60000  # shade 0.916, p = 0.084: free
    Image.fromarray(pixels).save(tmp_path / "g16.png")
    expected = shapely.union_all([cell(1, 1, 10), cell(4, 4, 10)])
    union = shapely.union_all(read_map(yaml_for(tmp_path, "g16.png")).obstacles)
    assert union.symmetric_difference(expected).area < 1e-12
    # the same as a 16-bit PGM (big-endian, maxval 65535)
    header = b"P5\n10 10\n65535\n"
    (tmp_path / "g16.pgm").write_bytes(header + pixels.astype(">u2").tobytes())
    union = shapely.union_all(read_map(yaml_for(tmp_path, "g16.pgm")).obstacles)
    assert union.symmetric_difference(expected).area < 1e-12


def test_trinary_averages_alpha_in_as_nav2(tmp_path: Path) -> None:
    rgba = np.zeros((6, 6, 4), dtype=np.uint8)
    rgba[..., :3] = 254
    rgba[..., 3] = 255
    rgba[2, 2, 3] = 0  # transparent white: s = 3 * 254 / (4 * 255) = 0.747, p = 0.253: unknown
    Image.fromarray(rgba, "RGBA").save(tmp_path / "rgba.png")
    union = shapely.union_all(read_map(yaml_for(tmp_path, "rgba.png")).obstacles)
    assert union.symmetric_difference(cell(2, 2, 6)).area < 1e-12
    # free_thresh 0.26 > 0.253: that pixel is free
    extra = "free_thresh: 0.26\n"
    assert read_map(yaml_for(tmp_path, "rgba.png", extra)).obstacles == ()
    # a palette image without transparency has no alpha to average: white stays free
    palette = Image.fromarray(np.where(np.eye(6, dtype=bool), 0, 254).astype(np.uint8))
    palette.convert("P").save(tmp_path / "pal.png")
    with Image.open(tmp_path / "pal.png") as opened:
        assert opened.mode == "P"
    assert blocked_area(yaml_for(tmp_path, "pal.png")) == pytest.approx(6 * RES**2)


# 2500 pixels: above twice the limit Pillow raises, above it Pillow warns
@pytest.mark.parametrize("limit", [1000, 2000])
def test_an_image_too_large_for_pillow_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, limit: int
) -> None:
    Image.fromarray(np.full((50, 50), 254, dtype=np.uint8)).save(tmp_path / "big.png")
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", limit)
    with pytest.raises(MecatrailError, match=r"image: .*too large"):
        read_map(yaml_for(tmp_path, "big.png"))


def test_exponent_without_a_dot_is_a_number_as_in_ros(tmp_path: Path) -> None:
    """PyYAML (YAML 1.1) reads ``5e-2`` as a string; yaml-cpp, which ROS uses, as 0.05."""
    Image.fromarray(np.full((4, 4), 254, dtype=np.uint8)).save(tmp_path / "w.pgm")
    (tmp_path / "w.yaml").write_text("image: w.pgm\nresolution: 5e-2\norigin: [1e0, 0, 0]\n")
    world = read_map(tmp_path / "w.yaml")
    assert world.resolution == 0.05
    assert world.bounds == pytest.approx((1.0, 0.0, 1.2, 0.2))
    (tmp_path / "x.yaml").write_text("image: w.pgm\nresolution: fine\n")
    with pytest.raises(MecatrailError, match="resolution: expected a number, got 'fine'"):
        read_map(tmp_path / "x.yaml")
