"""Estimation: odometry and replay of logged wheel, hitch and gyro data; the slip report.

Layer above :mod:`mecatrail.simulation`; it uses the analysis (wheel rows), the numeric
kernels and the simulation's kinematics, never anything above it.
"""

from mecatrail.estimation.log import Log, LogOptions, from_table, read_log
from mecatrail.estimation.odometry import Odometry, odometry
from mecatrail.estimation.slip import Residual, SlipReport

__all__ = [
    "Log",
    "LogOptions",
    "Odometry",
    "Residual",
    "SlipReport",
    "from_table",
    "odometry",
    "read_log",
]
