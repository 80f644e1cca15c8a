"""Collision-free plans on a map, forwards and in reverse (OMPL), built on ``motion/``.

``steer`` (the steering curve), ``poses`` (the flat map along a curve), ``field`` (the
search's distance field), ``check`` (poses and edges), ``omplib`` (OMPL, quiet), ``search``
(RRT-Connect and simplification), ``timed`` (the path in time), ``verify`` (the exact check
of a realised motion), ``inputs`` (checked inputs), ``plan`` (the verb).
"""
