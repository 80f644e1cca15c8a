# mecatrail kernel {"coordinates": ["x_C", "y_C", "psi", "phi1", "phi2", "phi3", "phi4", "x_S", "y_S", "alpha", "theta1", "theta2"], "independent": ["phi1_dot", "phi2_dot", "phi3_dot"], "parameters": ["R_C", "R_S", "rho", "l_C", "l_S", "b_C", "b_S", "delta"], "hitched": ["x_S", "y_S"], "guarded": ["psi", "alpha"], "n_const": 24, "active": [0, 1, 2, 7, 8, 9, 10, 11], "linear": [3, 4, 5, 6], "linear_const": [5, 6, 7, 8]}
# generated for train 'four-mecanum-trailer' by mecatrail.fast.codegen; do not edit
"""Compiled DOP853 for ``y_dot = f(y)`` with a step-size guard, one trajectory or a batch.

This module is a *template*: :mod:`mecatrail.fast.codegen` copies its text into the module it
generates for a train, with the block between the ``kernel`` markers replaced by the train's
kernel (``prepare``, ``rhs``, ``close``), so that numba inlines the kinematics into the
stages. Here those names are stand-ins (a body at rest) so that the template imports, lints
and type-checks as ordinary code. The state integrated is the *active* part ``y`` of ``q``
(see :func:`layout`): coordinates whose rate is a per-trajectory constant and on which ``G``
does not depend (wheel angles driven at constant rates) are advanced exactly,
``q_i(t) = q_i(0) + c_k t``.

Method
------
DOP853 (Hairer, Norsett, Wanner, *Solving ODE I*, Sec. II.10): an explicit Runge-Kutta pair
of order 8 with the combined 5th/3rd-order error estimate

.. math::

    \\mathrm{err} = h\\,\\frac{\\|e_5\\|^2}{\\sqrt{n\\,(\\|e_5\\|^2 + 0.01\\,\\|e_3\\|^2)}},
    \\qquad \\|e\\|^2 = \\sum_i \\Bigl(\\frac{e_i}{\\mathrm{atol} + \\mathrm{rtol}\\,
    \\max(|y_i|, |y_i^{new}|)}\\Bigr)^2,

step acceptance for ``err < 1``, the next step ``h min(10, max(0.2, 0.9 err^(-1/8)))`` (no
growth right after a rejection) and Hairer's initial step: the choices of SciPy's
``DOP853``.

Guard: once the hitch angle settles on its equilibrium the solution looks smooth to the
estimate and the steps grow until ``h`` times the rate of decay towards it nears the edge of
the method's stability region, where the embedded estimate under-reads the true error
(measured at rtol 1e-10: worst error 5e-8 where 1e-10 is due). The guard caps the step on
the coordinates ``g`` that ``G(q)`` depends on (headings, hitch angles):

.. math::

    h \\le \\frac{\\mathrm{guard}}{\\max\\bigl(\\max_g |\\dot y_g|,\\; L\\bigr)}, \\qquad
    L = \\max_g \\frac{|\\dot y_g(t_n) - \\dot y_g(t_{n-1})|}{|y_g(t_n) - y_g(t_{n-1})|},

so that no such angle turns by more than ``guard`` radians per step and ``h L`` stays below
``guard``, with ``L`` a secant estimate over the last step of the rate of decay towards the
equilibrium (taken where the change exceeds rounding). With ``guard = 2`` the worst error
over a random batch drops from 5e-8 to 1e-10 for 16 % more steps.

Every trajectory keeps its own adaptive steps. :func:`simulate_rows` releases the GIL, so
threads run chunks of a batch on all cores at once.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mecatrail.fast.tableau import E3, E5, N_STAGES, A, B


from math import acos, asin, atan, atan2, cos, cosh, exp, log, sin, sinh, sqrt, tan, tanh, pi, e

Abs = abs


@njit(cache=True, error_model="numpy")
def prepare(p, u, c):
    R_C = p[0]
    R_S = p[1]
    rho = p[2]
    l_C = p[3]
    l_S = p[4]
    b_C = p[5]
    b_S = p[6]
    delta = p[7]
    phi1_dot = u[0]
    phi2_dot = u[1]
    phi3_dot = u[2]
    _x0 = phi1_dot + phi2_dot
    _x1 = (1/2)*R_C
    _x2 = _x0*_x1
    _x3 = cos(delta)
    _x4 = sin(delta)
    _x5 = (1.0/_x4)
    _x6 = _x3*_x5*phi1_dot
    _x7 = _x6 - phi3_dot/tan(delta)
    _x8 = -phi3_dot
    _x9 = _x8 + phi2_dot
    _x10 = _x3*l_C
    _x11 = _x4*rho
    _x12 = (1.0/(_x10 + _x11))
    _x13 = _x1*_x3
    _x14 = _x12*_x13
    _x15 = _x12*phi2_dot
    _x16 = _x10*_x15
    _x17 = _x11*_x15
    _x18 = _x16 + _x17 + phi1_dot
    _x19 = _x1*_x18
    _x20 = _x12*b_C
    _x21 = _x20*phi3_dot
    _x22 = _x12*phi3_dot
    _x23 = _x22*rho
    _x24 = _x22*_x5
    _x25 = _x10*_x24 - _x12*b_C*phi2_dot + _x21 + _x23 - _x5*phi1_dot
    _x26 = _x13*_x25
    _x27 = (1.0/b_S)
    _x28 = _x27*l_S
    _x29 = _x28*_x6
    _x30 = _x20*_x3*phi2_dot
    _x31 = _x28*_x30
    _x32 = _x21*_x3
    _x33 = _x28*_x32
    _x34 = _x23*_x3
    _x35 = _x28*_x34
    _x36 = (_x3*_x3)
    _x37 = _x24*_x36*l_C
    _x38 = _x28*_x37
    _x39 = _x1/R_S
    _x40 = _x16*_x28 + _x17*_x28 + _x28*phi1_dot
    c[0] = _x2
    c[1] = _x1*_x7
    c[2] = -_x1*_x7
    c[3] = _x2
    c[4] = _x14*_x9
    c[5] = phi1_dot
    c[6] = phi2_dot
    c[7] = phi3_dot
    c[8] = _x0 + _x8
    c[9] = _x19
    c[10] = -_x13*_x25
    c[11] = _x26
    c[12] = -_x19
    c[13] = _x26
    c[14] = _x19
    c[15] = _x19
    c[16] = _x26
    c[17] = _x26*_x27
    c[18] = -_x19*_x27
    c[19] = -_x14*_x9
    c[20] = _x39*(_x18 + _x29 + _x31 - _x33 - _x35 - _x38)
    c[21] = _x39*(-_x30 + _x32 + _x34 + _x37 + _x40 - _x6)
    c[22] = _x39*(_x18 - _x29 - _x31 + _x33 + _x35 + _x38)
    c[23] = _x39*(_x12*_x3*b_C*phi3_dot + _x12*_x3*phi3_dot*rho + _x12*_x36*_x5*l_C*phi3_dot - _x30 - _x40 - _x6)


@njit(cache=True, error_model="numpy")
def rhs(y, c, out):
    psi = y[2]
    alpha = y[5]
    _s_psi = sin(psi)
    _c_psi = cos(psi)
    _s_alpha = sin(alpha)
    _c_alpha = cos(alpha)
    _m0 = (_c_alpha*_c_alpha)
    _m1 = _c_alpha*_s_alpha
    _m2 = (_s_alpha*_s_alpha)
    out[0] = c[0]*(_c_psi) + c[1]*(_s_psi)
    out[1] = c[2]*(_c_psi) + c[3]*(_s_psi)
    out[2] = c[4]
    out[3] = c[9]*(_c_psi*_m0) + c[10]*(_m2*_s_psi) + c[11]*(_c_psi*_m1) + c[12]*(_m1*_s_psi)
    out[4] = c[13]*(_c_psi*_m2) + c[14]*(_m0*_s_psi) + c[15]*(_c_psi*_m1) + c[16]*(_m1*_s_psi)
    out[5] = c[17]*(_c_alpha) + c[18]*(_s_alpha) + c[19]
    out[6] = c[20]*(_c_alpha) + c[21]*(_s_alpha)
    out[7] = c[22]*(_c_alpha) + c[23]*(_s_alpha)


@njit(cache=True, error_model="numpy")
def close(q, p):
    x_C = q[0]
    y_C = q[1]
    psi = q[2]
    alpha = q[9]
    b_C = p[5]
    b_S = p[6]
    _h0 = alpha + psi
    q[7] = -b_C*cos(psi) - b_S*cos(_h0) + x_C
    q[8] = -b_C*sin(psi) - b_S*sin(_h0) + y_C


#: Status codes of :func:`integrate`.
SUCCESS = 0
TOO_MANY_STEPS = 1
STEP_TOO_SMALL = 2
NOT_FINITE = 3

_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 10.0
_EXPONENT = -1.0 / 8.0  # error estimator of order 7
_EPS = np.finfo(np.float64).eps


def layout(
    n_const: int,
    active: list[int],
    linear: list[int],
    linear_const: list[int],
    guarded: list[int],
) -> np.ndarray:
    """Pack a kernel's layout into one int64 vector for the compiled functions.

    ``[n_const, n_active, n_linear, n_guard, *active, *linear, *linear_const, *guarded]``:
    ``active`` are the indices in ``q`` of the integrated coordinates (in ``y`` order),
    ``linear`` those advanced exactly with rates ``c[linear_const]``, ``guarded`` the
    indices in ``y`` of the coordinates the step guard watches.
    """
    head = [n_const, len(active), len(linear), len(guarded)]
    return np.array(head + active + linear + linear_const + guarded, dtype=np.int64)


@njit(cache=True, error_model="numpy")
def _rms_scaled(v, scale):
    total = 0.0
    for i in range(v.shape[0]):
        total += (v[i] / scale[i]) ** 2
    return math.sqrt(total / v.shape[0])


@njit(cache=True, error_model="numpy")
def _combine(out, base, step, weights, k, stages):
    """``out = base + step * sum_j weights[j] k[j]`` over the first ``stages`` rows of ``k``."""
    n = out.shape[0]
    for i in range(n):
        out[i] = 0.0
    for j in range(stages):
        w = weights[j]
        if w != 0.0:
            for i in range(n):
                out[i] += w * k[j, i]
    for i in range(n):
        out[i] = base[i] + step * out[i]


@njit(cache=True, error_model="numpy")
def _initial_step(y, f0, c, span, rtol, atol, work):
    """Hairer's initial step (as SciPy's ``select_initial_step``, error order 7)."""
    n = y.shape[0]
    scale = work[0]
    y1 = work[1]
    f1 = work[2]
    for i in range(n):
        scale[i] = atol + abs(y[i]) * rtol
    d0 = _rms_scaled(y, scale)
    d1 = _rms_scaled(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, span)
    for i in range(n):
        y1[i] = y[i] + h0 * f0[i]
    rhs(y1, c, f1)
    for i in range(n):
        f1[i] -= f0[i]
    d2 = _rms_scaled(f1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, span)


@njit(cache=True, error_model="numpy")
def _record(q_out, y, q0, c, t, lay):
    """Full state at time ``t`` from the active part ``y`` and the exact linear part."""
    n_a = lay[1]
    n_l = lay[2]
    for i in range(n_a):
        q_out[lay[4 + i]] = y[i]
    for i in range(n_l):
        j = lay[4 + n_a + i]
        q_out[j] = q0[j] + c[lay[4 + n_a + n_l + i]] * t


@njit(cache=True, error_model="numpy")
def integrate(lay, q, c, t_end, t_eval, rtol, atol, guard, max_steps, q_out, q_max):
    """Integrate from ``t = 0`` to ``t_end``; ``q`` is overwritten by the final state.

    Parameters
    ----------
    lay
        The kernel's layout (:func:`layout`).
    q, c
        Initial full state and the trajectory's constants (from ``prepare``).
    t_eval
        Increasing output times in ``[0, t_end]``; the steps land on each exactly.
    guard
        Largest turn [rad] of a guarded coordinate in one step; ``<= 0`` for none.
    q_out
        ``(len(t_eval), n)``, filled with the states at ``t_eval``.
    q_max
        ``(n,)``, filled with the largest ``|q_i|`` over the accepted steps.

    Returns
    -------
    (status, accepted steps, rejected steps)
    """
    n_a = lay[1]
    n_l = lay[2]
    n_g = lay[3]
    g0 = 4 + n_a + 2 * n_l
    q0 = q.copy()
    k = np.empty((N_STAGES + 1, n_a))
    work = np.zeros((9, n_a))
    y = work[3]
    stage = work[4]
    y_new = work[5]
    e5 = work[6]
    e3 = work[7]
    zero = work[8]
    for i in range(n_a):
        y[i] = q[lay[4 + i]]
    for i in range(q.shape[0]):
        q_max[i] = abs(q[i])
    n_out = t_eval.shape[0]
    j_out = 0
    while j_out < n_out and t_eval[j_out] <= 0.0:
        q_out[j_out, :] = q
        j_out += 1
    if t_end <= 0.0:
        return SUCCESS, 0, 0
    rhs(y, c, k[0])
    h = _initial_step(y, k[0], c, t_end, rtol, atol, work)
    t = 0.0
    accepted = 0
    rejected = 0
    rejected_now = False
    lipschitz = 0.0
    status = SUCCESS
    while t < t_end:
        if accepted + rejected >= max_steps:
            status = TOO_MANY_STEPS
            break
        if guard > 0.0:
            rate = lipschitz
            for g in range(n_g):
                rate = max(rate, abs(k[0, lay[g0 + g]]))
            if rate * h > guard:
                h = guard / rate
        if h < 10.0 * _EPS * max(abs(t), 1.0):
            status = STEP_TOO_SMALL
            break
        target = t_eval[j_out] if j_out < n_out else t_end
        landing = t + h >= target
        step = target - t if landing else h
        for s in range(1, N_STAGES):
            _combine(stage, y, step, A[s], k, s)
            rhs(stage, c, k[s])
        _combine(y_new, y, step, B, k, N_STAGES)
        rhs(y_new, c, k[N_STAGES])
        _combine(e5, zero, 1.0, E5, k, N_STAGES + 1)
        _combine(e3, zero, 1.0, E3, k, N_STAGES + 1)
        err5 = 0.0
        err3 = 0.0
        finite = True
        for i in range(n_a):
            scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
            err5 += (e5[i] / scale) ** 2
            err3 += (e3[i] / scale) ** 2
            if not math.isfinite(y_new[i]):
                finite = False
        if not finite:
            status = NOT_FINITE
            break
        denom = err5 + 0.01 * err3
        error = step * err5 / math.sqrt(denom * n_a) if denom > 0.0 else 0.0
        if error < 1.0:
            factor = _MAX_FACTOR if error == 0.0 else min(_MAX_FACTOR, _SAFETY * error**_EXPONENT)
            if rejected_now:
                factor = min(1.0, factor)
            rejected_now = False
            accepted += 1
            t = target if landing else t + step
            lipschitz = 0.0
            for g in range(n_g):
                j = lay[g0 + g]
                dy = abs(y_new[j] - y[j])
                if dy > 100.0 * _EPS * max(1.0, abs(y[j])):
                    lipschitz = max(lipschitz, abs(k[N_STAGES, j] - k[0, j]) / dy)
            for i in range(n_a):
                y[i] = y_new[i]
                k[0, i] = k[N_STAGES, i]
                j = lay[4 + i]
                q_max[j] = max(q_max[j], abs(y[i]))
            if landing and j_out < n_out:
                while j_out < n_out and t_eval[j_out] <= t:
                    _record(q_out[j_out], y, q0, c, t, lay)
                    j_out += 1
            h = max(h, step * factor) if (landing and step < h) else step * factor
        else:
            h = step * max(_MIN_FACTOR, _SAFETY * error**_EXPONENT)
            rejected_now = True
            rejected += 1
    _record(q, y, q0, c, t, lay)
    for i in range(n_l):
        j = lay[4 + n_a + i]
        q_max[j] = max(q_max[j], abs(q[j]))
    return status, accepted, rejected


@njit(cache=True, nogil=True, error_model="numpy")
def simulate_rows(
    lay, q0, p, u, t_end, t_eval, rtol, atol, guard, max_steps, q_out, q_max, info, start, stop
):
    """Rows ``start:stop`` of a batch: per row, constants from ``p[i]`` and ``u[i]``, the hitch
    closure on ``q0[i]``, then :func:`integrate`. Releases the GIL.

    ``q0`` (C-contiguous, ``(N, n)``) is overwritten by the final states; ``q_out`` is
    ``(N, len(t_eval), n)``, ``q_max`` ``(N, n)``; ``info[i]`` receives (status, accepted,
    rejected).
    """
    c = np.empty(lay[0])
    for i in range(start, stop):
        prepare(p[i], u[i], c)
        close(q0[i], p[i])
        status, accepted, rejected = integrate(
            lay, q0[i], c, t_end, t_eval, rtol, atol, guard, max_steps, q_out[i], q_max[i]
        )
        info[i, 0] = status
        info[i, 1] = accepted
        info[i, 2] = rejected
