"""DXF floor plans: the closed outlines of the model space as obstacles (``ezdxf``).

Every closed ``LWPOLYLINE`` and 2D ``POLYLINE``, and every ``CIRCLE`` (a pillar), on the
chosen layers (all layers by default), also inside block references (``INSERT``: the
reference's transform applied, block contents on layer ``0`` taking the reference's layer),
is an obstacle named ``LAYER #HANDLE`` (inside a block, the outermost reference's handle);
so is an open polyline whose last vertex is its first (within a micrometre: drawn closed by
snapping, the closed flag not set). Arcs (bulges) are flattened to within 1 mm. Other open
polylines and other entities are ignored. Drawing units come from the header's
``$INSUNITS`` (millimetres, centimetres, metres, inches, feet...), converted to metres; a
unitless drawing (no ``$INSUNITS``, or 0) is taken to be in metres, unless ``units`` (metres
per drawing unit) says otherwise. A unitless drawing whose obstacles span more than
:data:`PLAUSIBLE` metres is refused (most likely millimetres read as metres), naming the fix:
set ``$INSUNITS`` in the drawing or pass ``units``.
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

#: The largest extent [m] accepted from a unitless drawing read as metres (10 km).
PLAUSIBLE = 10_000.0

#: Metres per drawing unit, by ``$INSUNITS`` (0 unitless: metres).
_UNITS = {0: 1.0, 1: 0.0254, 2: 0.3048, 4: 1e-3, 5: 1e-2, 6: 1.0, 7: 1e3, 14: 0.1}


def read_dxf(
    path: str | Path, *, layers: Sequence[str] | None = None, units: float | None = None
) -> WorldMap:
    """The obstacles of the DXF floor plan at ``path`` (module docstring).

    Parameters
    ----------
    path
        The DXF file.
    layers
        The layers to read (``None``: every layer).
    units
        Metres per drawing unit (e.g. ``0.001`` for millimetres), instead of ``$INSUNITS``
        (``None``: from ``$INSUNITS``, metres when the drawing is unitless).

    Raises
    ------
    MecatrailError
        A file ezdxf cannot read, a layer the file does not have, units it cannot convert
        or that are not a positive number, a unitless drawing wider than :data:`PLAUSIBLE`,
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
    code = int(document.header.get("$INSUNITS", 0))
    if units is not None:
        if isinstance(units, bool) or not isinstance(units, int | float) or not units > 0 \
                or not np.isfinite(units):
            raise fail("units", f"{units!r} is not a positive number of metres per unit",
                       units, "metres per drawing unit > 0, e.g. 0.001 for mm")  # fmt: skip
        scale = float(units)
    elif code not in _UNITS:
        raise fail("$INSUNITS", f"drawing units {code} cannot be converted to metres", code,
                   "unitless, mm, cm, m, km, inches or feet")  # fmt: skip
    else:
        scale = _UNITS[code]
    known = sorted({layer.dxf.name for layer in document.layers})
    chosen = None if layers is None else list(layers)
    if chosen is not None:
        missing = [name for name in chosen if name not in known]
        if missing or not chosen:
            have = "layers of the file: " + ", ".join(known)
            what = f"no layer {missing[0]!r} in the file ({have})" if missing else "empty"
            raise fail("layers", what, chosen, have)
    obstacles, names, open_count = [], [], 0
    for entity, layer, handle in _entities(document.modelspace(), None, None, 0):
        if chosen is not None and layer not in chosen:
            continue
        kind = entity.dxftype()
        if kind == "POLYLINE" and not entity.is_2d_polyline:
            continue
        closed = kind == "CIRCLE" or (entity.closed if kind == "LWPOLYLINE" else entity.is_closed)
        points = np.array(
            [(v.x, v.y) for v in dxfpath.make_path(entity).flattening(FLATTENING / scale)]
        )
        points = points * scale
        if not closed and not (len(points) > 3 and _same(points[0], points[-1])):
            open_count += 1
            continue
        name = f"{layer} #{handle}"
        if len(points) > 1 and _same(points[0], points[-1]):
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
    if units is None and code == 0:
        low_x, low_y, high_x, high_y = shapely.total_bounds(obstacles)
        span = float(max(high_x - low_x, high_y - low_y))
        if span > PLAUSIBLE:
            raise fail("$INSUNITS", f"the drawing has no units and spans {span:g} m read as "
                       f"metres, more than {PLAUSIBLE:g} m: set $INSUNITS in the drawing "
                       "(4 for millimetres) or pass units (metres per drawing unit)", span,
                       f"a unitless drawing at most {PLAUSIBLE:g} m wide")  # fmt: skip
    return WorldMap(tuple(obstacles), tuple(names), None, 0.0, (), source)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two vertices [m] coincide: within a micrometre."""
    return bool(np.hypot(*(a - b)) <= 1e-6)


#: The entities read as outlines; block references (``INSERT``) are expanded.
_KINDS = ("LWPOLYLINE", "POLYLINE", "CIRCLE")


def _entities(space: Any, layer: str | None, handle: str | None, depth: int) -> Any:
    """``(entity, layer, handle)`` of every outline entity of ``space``, the contents of
    each block reference in world coordinates (its transform applied), on the reference's
    layer where drawn on layer ``0`` (the DXF rule) and named by the outermost reference's
    handle, nested references to a depth of 8."""
    for entity in space:
        kind = entity.dxftype()
        own = entity.dxf.layer
        on = layer if layer is not None and own == "0" else own
        if kind == "INSERT" and depth < 8:
            yield from _entities(entity.virtual_entities(), on, handle or entity.dxf.handle,
                                 depth + 1)  # fmt: skip
        elif kind in _KINDS:
            yield entity, on, handle or entity.dxf.handle
