r"""Numeric code generated once from the equations of motion: no SymPy past this module.

From :class:`~mecatrail.dynamics.equations.Dynamics` the printer of
:mod:`mecatrail.numeric.printer` writes, with common subexpressions eliminated,

* plain Python ``terms(q, u, p, tau, M, f, qdot)``: ``M(q)``, the right-hand side
  :math:`f = B(q)\,\tau - h(q, u)` and :math:`\dot q = G(q) u`; ``B(q, p, out)``;
  ``close(q, p)``, the trailer positions from the hitch closure (eq. 23);
* the kernel block (``prepare``, ``rhs``, ``close``) that :mod:`mecatrail.numeric.kernel`
  inserts into the compiled DOP853 template, for the state :math:`y = (q, u)` and

  .. math:: \dot y = \bigl(G(q)\,u,\; M(q)^{-1}(B(q)\,\tau - h(q, u))\bigr),

  with :math:`M^{-1}` applied by Gaussian elimination with partial pivoting (``M`` is
  symmetric positive definite, ``m x m`` with ``m`` the degrees of freedom).

``p`` holds the train's parameters in :attr:`Train.parameters` order, then the mass
parameters in :attr:`Dynamics.masses` order; ``tau`` the torques in
:attr:`Dynamics.torques` order.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp

from mecatrail.constraints.derive import Constraints
from mecatrail.dynamics.equations import Dynamics
from mecatrail.numeric.printer import cse_lines, free, unpack


def _arguments(dyn: Dynamics) -> tuple[tuple[sp.Symbol, ...], ...]:
    kin = dyn.kinematics
    p = (*kin.constraints.parameter_symbols, *dyn.masses)
    return kin.coordinates, kin.independent, p, dyn.torques


def _body(
    outputs: list[tuple[str, sp.Expr]], arrays: dict[str, tuple[sp.Symbol, ...]], prefix: str
) -> list[str]:
    """Statements computing ``target = expr`` for each output, after unpacking the arrays
    (the printer and CSE of :mod:`mecatrail.numeric.printer`)."""
    exprs = [sp.sympify(e) for _, e in outputs]
    used = free(exprs)
    lines = [line for array, names in arrays.items() for line in unpack(names, array, used)]
    common, printed = cse_lines(exprs, prefix)
    return lines + common + [f"    {t} = {e}" for (t, _), e in zip(outputs, printed, strict=True)]


def _outputs(dyn: Dynamics, force: str, mass: str, velocity: str) -> list[tuple[str, sp.Expr]]:
    m = dyn.M.rows
    G, u = dyn.kinematics.G, sp.Matrix(dyn.kinematics.independent)
    f = dyn.B * sp.Matrix(dyn.torques) - dyn.h
    outputs = [(f"{mass}[{i}, {j}]", dyn.M[i, j]) for i in range(m) for j in range(m)]
    outputs += [(f"{force}[{i}]", f[i]) for i in range(m)]
    outputs += [(velocity.format(i), (G[i, :] * u)[0]) for i in range(G.rows)]
    return outputs


def generate_source(dyn: Dynamics) -> str:
    """Python source of ``terms(q, u, p, tau, M, f, qdot)`` and ``B(q, p, out)``."""
    q, u, p, tau = _arguments(dyn)
    arrays = {"q": q, "u": u, "p": p, "tau": tau}
    terms = ["def terms(q, u, p, tau, M, f, qdot):"]
    terms += _body(_outputs(dyn, "f", "M", "qdot[{}]"), arrays, "_x")
    k = dyn.B.cols
    b_out = [(f"out[{i}, {j}]", dyn.B[i, j]) for i in range(dyn.B.rows) for j in range(k)]
    b_lines = ["def B(q, p, out):", *_body(b_out, {"q": q, "p": p}, "_b")]
    blocks = (terms, b_lines, _close(dyn), _constraint_terms(dyn))
    return "\n\n\n".join("\n".join(x) for x in blocks) + "\n"


def constraint_names(dyn: Dynamics) -> tuple[str, ...]:
    """Names of the constraint forces of ``dyn`` (:func:`row_names`)."""
    return row_names(dyn.kinematics.constraints)


def row_names(constraints: Constraints) -> tuple[str, ...]:
    """Names of the constraint forces, one per derived row: ``lambda_phi1`` (a Mecanum or
    omni wheel), ``lambda_theta1_roll`` and ``lambda_theta1_lat`` (a conventional wheel),
    ``lambda_alpha_xi`` and ``lambda_alpha_eta`` (a hitch, in the trailer's frame)."""
    rows = constraints.rows
    names = []
    for row in rows:
        head, _, law = row.label.partition(": ")
        owner = head.split()[1]
        if row.kind == "hitch":
            names.append(f"lambda_{owner}_{'xi' if 'along xi' in law else 'eta'}")
        elif sum(r.label.startswith(head + ":") for r in rows) > 1:
            names.append(f"lambda_{owner}_{'lat' if 'lateral' in law else 'roll'}")
        else:
            names.append(f"lambda_{owner}")
    return tuple(names)


def _constraint_terms(dyn: Dynamics) -> list[str]:
    r"""``constraint_terms(q, qdot, u, p, Mq, bias, Gdu, A)``: :math:`M_q`, the bias
    :math:`c + c_w W\dot q`, :math:`\dot G u` and the Pfaffian :math:`A(q)`."""
    q, u, p, _ = _arguments(dyn)
    qdot = dyn.kinematics.rates
    A = dyn.kinematics.constraints.pfaffian
    n = len(q)
    outputs = [(f"Mq[{i}, {j}]", dyn.M_q[i, j]) for i in range(n) for j in range(n)]
    outputs += [(f"bias[{i}]", dyn.bias[i]) for i in range(n)]
    outputs += [(f"Gdu[{i}]", dyn.G_dot_u[i]) for i in range(n)]
    outputs += [(f"A[{i}, {j}]", A[i, j]) for i in range(A.rows) for j in range(n)]
    arrays = {"q": q, "qdot": qdot, "u": u, "p": p}
    return [
        "def constraint_terms(q, qdot, u, p, Mq, bias, Gdu, A):",
        *_body(outputs, arrays, "_c"),
    ]


def _close(dyn: Dynamics, decorator: str = "") -> list[str]:
    """``close(q, p)``: the trailer positions in ``q`` from the hitch closure (eq. 23)."""
    q, _, p, _ = _arguments(dyn)
    hitched = dyn.kinematics.constraints.hitched_positions
    closure = [(f"q[{q.index(s)}]", e) for s, e in hitched.items()]
    lines = [decorator] if decorator else []
    lines.append("def close(q, p):")
    lines += _body(closure, {"q": q, "p": p}, "_h") if closure else ["    return"]
    return lines


def generate_kernel_block(dyn: Dynamics) -> str:
    """The kernel block (``prepare``, ``rhs``, ``close``) for the compiled template."""
    q, u, p, tau = _arguments(dyn)
    n, m = len(q), len(u)
    options = '@njit(cache=True, error_model="numpy")'
    prepare = [
        options,
        "def prepare(p, u, c):",
        f"    for i in range({len(p)}):",
        "        c[i] = p[i]",
        f"    for i in range({len(tau)}):",
        f"        c[{len(p)} + i] = u[i]",
    ]
    # in rhs, parameters and torques come from c, the state from y
    state = (*q, *u)
    consts = (*p, *tau)
    body = _body(_outputs(dyn, "_f", "_M", "out[{}]"), {"y": state, "c": consts}, "_x")
    rhs = [
        options,
        "def rhs(y, c, out):",
        f"    _M = np.empty(({m}, {m}))",
        f"    _f = np.empty({m})",
        *body,
        # Gaussian elimination with partial pivoting: M u_dot = f
        f"    for _k in range({m}):",
        "        _p = _k",
        f"        for _i in range(_k + 1, {m}):",
        "            if abs(_M[_i, _k]) > abs(_M[_p, _k]):",
        "                _p = _i",
        "        if _p != _k:",
        f"            for _j in range({m}):",
        "                _M[_k, _j], _M[_p, _j] = _M[_p, _j], _M[_k, _j]",
        "            _f[_k], _f[_p] = _f[_p], _f[_k]",
        f"        for _i in range(_k + 1, {m}):",
        "            _r = _M[_i, _k] / _M[_k, _k]",
        f"            for _j in range(_k, {m}):",
        "                _M[_i, _j] -= _r * _M[_k, _j]",
        "            _f[_i] -= _r * _f[_k]",
        f"    for _k in range({m - 1}, -1, -1):",
        "        _s = _f[_k]",
        f"        for _j in range(_k + 1, {m}):",
        f"            _s -= _M[_k, _j] * out[{n} + _j]",
        f"        out[{n} + _k] = _s / _M[_k, _k]",
    ]
    close = _close(dyn, options)
    return "\n\n\n".join("\n".join(block) for block in (prepare, rhs, close)) + "\n"


class Solved:
    """What both numeric forms of the equations of motion (the whole train's,
    :class:`NumericDynamics`, and the per-link one,
    :class:`~mecatrail.numeric.chaindynamics.ChainNumericDynamics`) do with their
    ``terms``: the accelerations, and the hitch closure of their generated ``close``."""

    _namespace: dict[str, Any]

    def terms(
        self, q: np.ndarray, u: np.ndarray, p: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover - each form has its own
        raise NotImplementedError

    def close(self, q: np.ndarray, p: np.ndarray) -> None:
        """Set the trailer positions in ``q`` from the hitch closure (in place)."""
        self._namespace["close"](q, p)

    def accelerations(
        self, q: np.ndarray, u: np.ndarray, p: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        r"""``(q_dot, u_dot)`` with :math:`\dot u = M^{-1}(B\tau - h)`."""
        M, f, qdot = self.terms(q, u, p, tau)
        return qdot, np.linalg.solve(M, f)


@dataclass(frozen=True, eq=False)
class NumericDynamics(Solved):
    """The equations of motion as plain Python functions of float arrays.

    Attributes
    ----------
    coordinates, independent, parameters, torques
        Names, in the order the arrays ``q``, ``u``, ``p``, ``tau`` use (``parameters``: the
        train's, then the mass parameters).
    source
        The generated source (see :func:`generate_source`).
    """

    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    parameters: tuple[str, ...]
    torques: tuple[str, ...]
    source: str
    _namespace: dict[str, Any] = field(repr=False)

    def terms(
        self, q: np.ndarray, u: np.ndarray, p: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M(q), B(q) tau - h(q, u), G(q) u)``."""
        m = len(self.independent)
        M, f, qdot = np.empty((m, m)), np.empty(m), np.empty(len(self.coordinates))
        self._namespace["terms"](q, u, p, tau, M, f, qdot)
        return M, f, qdot

    def B(self, q: np.ndarray, p: np.ndarray) -> np.ndarray:
        """``B(q)``, shape ``(m, k)``."""
        out = np.empty((len(self.independent), len(self.torques)))
        self._namespace["B"](q, p, out)
        return out

    def constraint_terms(
        self, q: np.ndarray, qdot: np.ndarray, u: np.ndarray, p: np.ndarray, rows: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(M_q, c + c_w W q_dot, G_dot u, A(q))`` with ``rows`` constraint rows."""
        n = len(self.coordinates)
        Mq, bias, Gdu, A = np.empty((n, n)), np.empty(n), np.empty(n), np.empty((rows, n))
        self._namespace["constraint_terms"](q, qdot, u, p, Mq, bias, Gdu, A)
        return Mq, bias, Gdu, A


