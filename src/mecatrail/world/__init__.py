"""The train in the world: body outlines as geometry, their placement along a run, maps of
obstacles (ROS occupancy maps, polygon files, DXF floor plans), clearance and the swept
path. Shapely 2 does the geometry (the ``[world]`` extra).

Imports only the layers below (:mod:`mecatrail.core` to :mod:`mecatrail.simulation`).
"""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {
        "outlines": "mecatrail.world.outlines",
        "placed": "mecatrail.world.place",
        "footprints": "mecatrail.world.place",
        "WorldMap": "mecatrail.world.maps",
        "read_map": "mecatrail.world.maps",
        "Envelope": "mecatrail.world.envelope",
        "envelope": "mecatrail.world.envelope",
    },
)
