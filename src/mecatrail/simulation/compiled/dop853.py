"""Compiled DOP853 for ``y_dot = f(y)`` with a step-size guard, one trajectory or a batch.

This module is the *template* of every compiled integrator. Its text is rendered three ways,
one per run path, and all three do the same arithmetic in the same order (no ``fastmath``),
so they agree bit for bit:

- **linked** (the text as it is, :mod:`mecatrail.simulation.compiled.shared`): the
  integrator takes the train's kernel functions as its first argument ``kern``, a
  :class:`~mecatrail.simulation.compiled.pointers.KernelFunctions` of numba first-class
  function pointers, and calls them as its attributes. Its types do not depend on the
  train: it is compiled once and shared by every train, which compiles only its five small
  functions.
- **taped** (:func:`mecatrail.simulation.compiled.shared.taped_calls`): every call of a
  kernel function handed to the interpreter's entry point of that name, with ``kern``
  first (:mod:`mecatrail.simulation.compiled.tapevm`); ``kern`` is the train's
  :class:`~mecatrail.simulation.compiled.tapevm.Tape`. Also shared: nothing is compiled for
  the train.
- **inlined** (:func:`mecatrail.numeric.render.insert_block`): the block between the
  ``kernel`` markers replaced by the train's kernel (``prepare``, ``rhs``, ``close``,
  ``anchor``, ``complete``, and ``stages`` and ``finish`` unrolled with the tableau as
  literals) and ``kern`` removed, so that numba inlines the kinematics into the stages:
  the fastest per step, compiled per train.

Every function that calls the kernel takes ``kern`` as its first argument and calls the
kernel's functions as attributes of it, so that the renderings change exactly ``kern``
followed by a comma or a dot. Here the block's functions are stand-ins (a body at rest), so
that the template imports, lints and type-checks as ordinary code; its ``stages`` and
``finish`` are the loops over the tableau the linked and taped paths run.

The state integrated is the *active* part ``y`` of ``q``
(:func:`mecatrail.simulation.compiled.arguments.layout`), followed by ``cos, sin`` of each
lifted angle (set from the angle at the start, part of the error norm, not written to
``q``); coordinates advanced exactly, ``q_i(t) = q_i(0) + c_k t``, and those the kernel's
``complete`` sets are filled in at the output times.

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

Guard: once a hitch angle settles on its equilibrium the steps grow until ``h`` times the
rate of decay towards it nears the edge of the method's stability region, where the
embedded estimate under-reads the true error. The guard caps the step on the coordinates
``g`` that ``G(q)`` depends on (headings, hitch angles):

.. math::

    h \\le \\frac{\\mathrm{guard}}{\\max\\bigl(\\max_g |\\dot y_g|,\\; L\\bigr)}, \\qquad
    L = \\max_g \\frac{|\\dot y_g(t_n) - \\dot y_g(t_{n-1})|}{|y_g(t_n) - y_g(t_{n-1})|},

so that no such angle turns by more than ``guard`` radians per step and ``h L`` stays below
``guard``, with ``L`` a secant estimate over the last step of the rate of decay towards the
equilibrium (taken where the change exceeds rounding).

Every trajectory keeps its own adaptive steps. :func:`simulate_rows` releases the GIL, so
threads run chunks of a batch on all cores at once.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from mecatrail.simulation.compiled.tableau import E3, E5, N_STAGES, A, B
from mecatrail.simulation.compiled.twist import se2_position  # noqa: F401 - used by generated kernels


# >>> kernel
@njit(cache=True)
def prepare(p, u, c):
    """Per-trajectory constants ``c`` from parameters ``p`` and inputs ``u``."""
    c[0] = 0.0


@njit(cache=True)
def rhs(y, c, out):
    """``out = y_dot(y)`` for the constants ``c``."""
    out[:] = 0.0


@njit(cache=True, error_model="numpy")
def stages(kern, y, step, k, c, stage, f):
    """Stages 2 to 12: ``k[s] = f(y + step sum_j a_sj k[j])``, as loops."""
    for s in range(1, N_STAGES):  # no row views of k or A: each costs a refcount
        for i in range(y.shape[0]):
            acc = 0.0
            for j in range(s):
                acc += A[s, j] * k[j, i]
            stage[i] = y[i] + step * acc
        kern.rhs(stage, c, f)
        for i in range(y.shape[0]):
            k[s, i] = f[i]


@njit(cache=True, error_model="numpy")
def finish(kern, y, step, k, c, y_new, f, e5, e3):
    """End of a step: ``y_new``, ``k[12] = f(y_new)`` and the error estimates, as loops."""
    _combine(y_new, y, step, B, k, N_STAGES)
    kern.rhs(y_new, c, f)
    for i in range(y.shape[0]):
        k[N_STAGES, i] = f[i]
        a5 = 0.0
        a3 = 0.0
        for j in range(N_STAGES + 1):
            a5 += E5[j] * k[j, i]
            a3 += E3[j] * k[j, i]
        e5[i] = a5
        e3[i] = a3


@njit(cache=True)
def close(q, p):
    """Set the trailer positions in ``q`` from the hitch closure."""


@njit(cache=True)
def anchor(q, p, c):
    """Store the integral constants of the recovered coordinates in ``c`` (from ``q(0)``)."""


@njit(cache=True)
def complete(q, q0, p, c, t):
    """Set the closed-form poses and the recovered coordinates of ``q`` at time ``t``."""


# <<< kernel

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
def _initial_step(kern, y, f0, c, span, rtol, atol, work):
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
    kern.rhs(y1, c, f1)
    for i in range(n):
        f1[i] -= f0[i]
    d2 = _rms_scaled(f1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, span)


@njit(cache=True, error_model="numpy")
def _record(kern, q_out, y, q0, p, c, t, lay, q_max):
    """Full state at time ``t`` from the active part ``y``, the exact linear part and the
    kernel's ``complete`` (closed-form poses, recovered coordinates); ``q_max`` updated.
    Returns whether every entry is finite."""
    n_a = lay[1]
    n_l = lay[2]
    for i in range(n_a):
        q_out[lay[4 + i]] = y[i]
    for i in range(n_l):
        j = lay[4 + n_a + i]
        q_out[j] = q0[j] + c[lay[4 + n_a + n_l + i]] * t
    kern.complete(q_out, q0, p, c, t)
    finite = True
    for i in range(q_out.shape[0]):
        q_max[i] = max(q_max[i], abs(q_out[i]))
        finite = finite and math.isfinite(q_out[i])
    return finite


@njit(cache=True, error_model="numpy")
def integrate(kern, lay, q, p, c, t_eval, settings, q_out, q_max):
    """Integrate from ``t = 0`` to ``settings.t_end``; ``q`` is overwritten by the final state.

    Parameters
    ----------
    lay
        The kernel's layout (:func:`mecatrail.simulation.compiled.arguments.layout`).
    q, p, c
        Initial full state, parameters and the trajectory's constants (from ``prepare`` and
        ``anchor``).
    t_eval
        Increasing output times in ``[0, t_end]``; the steps land on each exactly.
    settings
        ``(t_end, rtol, atol, guard, max_steps)``: end time, tolerances, step guard and step
        limit (:data:`~mecatrail.simulation.compiled.arguments.Settings`).
    q_out
        ``(len(t_eval), n)``, filled with the states at ``t_eval``.
    q_max
        ``(n,)``, filled with the largest ``|q_i|``: over the accepted steps for the
        integrated coordinates, over ``t = 0``, the output times and ``t_end`` for the rest
        (advanced exactly or recovered).

    Returns
    -------
    (status, accepted steps, rejected steps)
    """
    t_end, rtol, atol, guard, max_steps = settings
    n_a = lay[1]
    n_l = lay[2]
    n_g = lay[3]
    g0 = 4 + n_a + 2 * n_l
    n_lift = lay[lay.shape[0] - 1]
    n_y = n_a + 2 * n_lift  # the state: the active coordinates, then (cos, sin) pairs
    q0 = q.copy()
    k = np.empty((N_STAGES + 1, n_y))
    work = np.zeros((9, n_y))
    y = work[3]
    stage = work[4]
    y_new = work[5]
    e5 = work[6]
    e3 = work[7]
    f = np.empty(n_y)
    for i in range(n_a):
        y[i] = q[lay[4 + i]]
    for m in range(n_lift):
        angle = y[lay[lay.shape[0] - 1 - n_lift + m]]
        y[n_a + 2 * m] = math.cos(angle)
        y[n_a + 2 * m + 1] = math.sin(angle)
    for i in range(q.shape[0]):
        q_max[i] = abs(q[i])
    n_out = t_eval.shape[0]
    j_out = 0
    while j_out < n_out and t_eval[j_out] <= 0.0:
        q_out[j_out, :] = q
        j_out += 1
    if t_end <= 0.0:
        return SUCCESS, 0, 0
    if n_a == 0:  # nothing to integrate: every coordinate in closed form
        status = SUCCESS
        while j_out < n_out:
            if not _record(kern, q_out[j_out], y, q0, p, c, t_eval[j_out], lay, q_max):
                status = NOT_FINITE
            j_out += 1
        if not _record(kern, q, y, q0, p, c, t_end, lay, q_max):
            status = NOT_FINITE
        return status, 0, 0
    kern.rhs(y, c, k[0])
    h = _initial_step(kern, y, k[0], c, t_end, rtol, atol, work)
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
        stages(kern, y, step, k, c, stage, f)
        finish(kern, y, step, k, c, y_new, f, e5, e3)
        err5 = 0.0
        err3 = 0.0
        finite = True
        for i in range(n_y):
            scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
            err5 += (e5[i] / scale) ** 2
            err3 += (e3[i] / scale) ** 2
            if not math.isfinite(y_new[i]):
                finite = False
        if not finite:
            status = NOT_FINITE
            break
        denom = err5 + 0.01 * err3
        error = step * err5 / math.sqrt(denom * n_y) if denom > 0.0 else 0.0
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
            for i in range(n_y):
                y[i] = y_new[i]
                k[0, i] = k[N_STAGES, i]
            for i in range(n_a):
                j = lay[4 + i]
                q_max[j] = max(q_max[j], abs(y[i]))
            if landing and j_out < n_out:
                while j_out < n_out and t_eval[j_out] <= t:
                    if not _record(kern, q_out[j_out], y, q0, p, c, t, lay, q_max):
                        status = NOT_FINITE
                    j_out += 1
                if status != SUCCESS:
                    break
            h = max(h, step * factor) if (landing and step < h) else step * factor
        else:
            h = step * max(_MIN_FACTOR, _SAFETY * error**_EXPONENT)
            rejected_now = True
            rejected += 1
    if not _record(kern, q, y, q0, p, c, t, lay, q_max) and status == SUCCESS:
        status = NOT_FINITE
    return status, accepted, rejected


@njit(cache=True, nogil=True, error_model="numpy")
def simulate_rows(kern, lay, q0, p, u, t_eval, settings, out, start, stop):
    """Rows ``start:stop`` of a batch: per row, constants from ``p[i]`` and ``u[i]``, the hitch
    closure on ``q0[i]``, then :func:`integrate`. Releases the GIL.

    ``q0`` (C-contiguous, ``(N, n)``) is overwritten by the final states; ``out`` holds the
    batch's :data:`~mecatrail.simulation.compiled.arguments.Outputs` ``(q_out, q_max,
    info)``: ``q_out[i]`` receives the states at ``t_eval``, ``q_max[i]`` the largest
    ``|q|``, ``info[i]`` (status, accepted, rejected).
    """
    q_out, q_max, info = out
    c = np.empty(lay[0])
    for i in range(start, stop):
        kern.prepare(p[i], u[i], c)
        kern.close(q0[i], p[i])
        kern.anchor(q0[i], p[i], c)
        status, accepted, rejected = integrate(
            kern, lay, q0[i], p[i], c, t_eval, settings, q_out[i], q_max[i]
        )
        info[i, 0] = status
        info[i, 1] = accepted
        info[i, 2] = rejected
