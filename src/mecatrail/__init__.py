"""mecatrail: kinematics of Mecanum, omni and conventional wheeled robots with trailers."""
