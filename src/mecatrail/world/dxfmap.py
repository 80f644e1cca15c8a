"""DXF floor plans: the closed polylines of the model space as obstacles (``ezdxf``).

Every closed ``LWPOLYLINE`` and 2D ``POLYLINE`` on the chosen layers (all layers by default)
is an obstacle named ``LAYER #HANDLE``; arcs (bulges) are flattened to within 1 mm. Open
polylines and other entities are ignored. Drawing units come from the header's
``$INSUNITS`` (millimetres, centimetres, metres, inches, feet...), converted to metres;
a unitless drawing is taken to be in metres.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from mecatrail.core.errors import MecatrailError
from mecatrail.world.maps import WorldMap, check_polygon
from mecatrail.world.shapelib import require

__all__ = ["read_dxf"]

#: How far a flattened arc may stray from the true one [m].
FLATTENING = 1e-3

#: Metres per drawing unit, by ``$INSUNITS`` (0 unitless: metres).
_UNITS = {0: 1.0, 1: 0.0254, 2: 0.3048, 4: 1e-3, 5: 1e-2, 6: 1.0, 7: 1e3, 14: 0.1}


def read_dxf(path: str | Path, *, layers: Sequence[str] | None = None) -> WorldMap:
    """The obstacles of the DXF floor plan at ``path`` (module docstring).

    Parameters
    ----------
    path
        The DXF file.
    layers
        The layers to read (``None``: every layer).

    Raises
    ------
    MecatrailError
        A file ezdxf cannot read, a layer the file does not have, units it cannot convert,
        no closed polyline on the chosen layers, or a closed polyline that crosses itself
        (naming its layer and handle).
    """
    require("ezdxf", "a DXF map")
    import ezdxf
    from ezdxf import path as dxfpath

    source = str(path)

    def fail(key: str, message: str, value: object, allowed: str) -> MecatrailError:
        return MecatrailError(
            f"map {source}: {key}: {message}", field=key, value=value, allowed=allowed,
            source=source,
        )  # fmt: skip

    try:
        document = ezdxf.readfile(str(path))
    except (OSError, ezdxf.DXFError) as exc:
        reason = str(exc).replace("\n", " ") or type(exc).__name__
        raise fail("file", f"not a readable DXF file ({reason})", source, "a DXF file") from None
    units = int(document.header.get("$INSUNITS", 0))
    if units not in _UNITS:
        raise fail("$INSUNITS", f"drawing units {units} cannot be converted to metres", units,
                   "unitless, mm, cm, m, km, inches or feet")  # fmt: skip
    scale = _UNITS[units]
    known = sorted({layer.dxf.name for layer in document.layers})
    chosen = None if layers is None else list(layers)
    if chosen is not None:
        missing = [name for name in chosen if name not in known]
        if missing or not chosen:
            have = "layers of the file: " + ", ".join(known)
            what = f"no layer {missing[0]!r} in the file ({have})" if missing else "empty"
            raise fail("layers", what, chosen, have)
    obstacles, names, open_count = [], [], 0
    for found in document.modelspace().query("LWPOLYLINE POLYLINE"):
        entity: Any = found  # an LWPolyline or a Polyline
        layer = entity.dxf.layer
        if chosen is not None and layer not in chosen:
            continue
        if entity.dxftype() == "POLYLINE" and not entity.is_2d_polyline:
            continue
        closed = entity.closed if entity.dxftype() == "LWPOLYLINE" else entity.is_closed
        if not closed:
            open_count += 1
            continue
        name = f"{layer} #{entity.dxf.handle}"
        points = np.array(
            [(v.x, v.y) for v in dxfpath.make_path(entity).flattening(FLATTENING / scale)]
        )
        points = points * scale
        if len(points) > 1 and np.allclose(points[0], points[-1]):
            points = points[:-1]
        if len(points) < 3:
            raise fail(name, f"{len(points)} distinct points do not make a closed polygon",
                       len(points), "at least 3 vertices")  # fmt: skip
        try:
            obstacles.append(check_polygon(shapely.Polygon(points), name))
        except MecatrailError as exc:
            raise fail(name, str(exc).removeprefix(f"{name}: "), exc.value,
                       exc.allowed or "a simple closed polyline") from None  # fmt: skip
        names.append(name)
    if not obstacles:
        where = "any layer" if chosen is None else "layers " + ", ".join(chosen)
        raise fail("polylines", f"no closed polyline on {where} ({open_count} open ones)",
                   open_count, "closed LWPOLYLINE or POLYLINE entities")  # fmt: skip
    return WorldMap(tuple(obstacles), tuple(names), None, 0.0, (), source)
