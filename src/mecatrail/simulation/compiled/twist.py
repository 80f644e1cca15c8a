r"""The position of a body moving with a constant body-frame twist: the SE(2) exponential.

A body with heading :math:`h(t) = h_0 + \omega t` and constant body-frame velocity
:math:`V = (V_\xi, V_\eta)` has :math:`\dot r = R(h)\,V`, hence

.. math::

    r(t) = r_0 + R(h_0) \begin{pmatrix} S & -C \\ C & S \end{pmatrix} V, \qquad
    S = \frac{\sin \omega t}{\omega}, \quad C = \frac{1 - \cos \omega t}{\omega}
      = \frac{2 \sin^2(\omega t / 2)}{\omega},

with, for :math:`|\omega t| < 0.1`, the series :math:`S = t\,(1 - \theta^2/6 + \theta^4/120
- \dots)` and :math:`C = t\,\theta\,(1/2 - \theta^2/24 + \dots)` (:math:`\theta = \omega t`,
terms up to :math:`\theta^8`, truncation below :math:`10^{-17}` relative), so that
:math:`\omega \to 0` needs no division by zero.

Compiled into the kernels and integrators that call it and cached with them in the user
cache (their keys cover this file), not on its own, so nothing is written beside the
package's source.
"""

from __future__ import annotations

import math

from numba import njit

#: Below this :math:`|\omega t|` the series are used.
SERIES = 0.1


@njit(error_model="numpy")
def se2_position(
    x0: float, y0: float, h0: float, v_xi: float, v_eta: float, omega: float, t: float
) -> tuple[float, float]:
    """``(x, y)`` at time ``t`` of a body that starts at ``(x0, y0)`` with heading ``h0`` and
    moves with the constant twist ``(v_xi, v_eta, omega)`` (see the module docstring)."""
    theta = omega * t
    if abs(theta) < SERIES:
        th2 = theta * theta
        s = t * (1.0 - th2 / 6.0 * (1.0 - th2 / 20.0 * (1.0 - th2 / 42.0 * (1.0 - th2 / 72.0))))
        c = (
            t
            * theta
            * 0.5
            * (1.0 - th2 / 12.0 * (1.0 - th2 / 30.0 * (1.0 - th2 / 56.0 * (1.0 - th2 / 90.0))))
        )
    else:
        half = math.sin(0.5 * theta)
        s = math.sin(theta) / omega
        c = 2.0 * half * half / omega
    d_xi = s * v_xi - c * v_eta
    d_eta = c * v_xi + s * v_eta
    ch = math.cos(h0)
    sh = math.sin(h0)
    return x0 + ch * d_xi - sh * d_eta, y0 + sh * d_xi + ch * d_eta
