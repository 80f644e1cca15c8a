"""Driving a train: its last trailer along a path, forwards and in reverse.

``flatness`` (which trains are flat), ``jet`` (Taylor arithmetic), ``path`` (expressions and
waypoints), ``reference`` (every body along the path), ``plan`` (the exact plan, limits,
retiming), ``tracking`` (closed-loop LQR), ``follow`` (the verb). The body's inverse
kinematics lives in :mod:`mecatrail.analysis.body`.
"""
