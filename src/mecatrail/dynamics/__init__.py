"""Dynamics: equations of motion ``M(q) u_dot + h(q, u) = B(q) tau`` of a train driven by
wheel torques, from the same derived constraints and ``q_dot = G(q) u`` (symbolic only)."""

from mecatrail.dynamics.equations import Dynamics, derive_dynamics, torque_name

__all__ = ["Dynamics", "derive_dynamics", "torque_name"]
