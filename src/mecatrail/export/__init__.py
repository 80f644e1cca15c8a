"""Hand the derived model to the robot and to the ROS tools: C code for a controller
(:mod:`mecatrail.export.c`), a URDF of the train (:mod:`mecatrail.export.urdf`) and runs as
MCAP for Foxglove (:mod:`mecatrail.export.mcap`).

Everything written here comes from the same derivation the other verbs use: no expression
is typed per robot.
"""
