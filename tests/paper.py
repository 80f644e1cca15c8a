"""The paper's printed equations, transcribed as they are printed (misprints included).

Zeidis, Zimmermann, Greiser, Marx, Appl. Sci. 2023, 13, 7449. These are the independent
check of the derivation and live only in the tests. Each entry maps a rate (or a
body-frame velocity) to its printed right-hand side; ``delta = pi/4`` throughout.
"""

from __future__ import annotations

import sympy as sp

from mecatrail.core.symbols import symbol

x_C, y_C, psi, alpha, chi = (symbol(n) for n in ("x_C", "y_C", "psi", "alpha", "chi"))
R_C, R_S, rho, l_C, l_S, b_C, b_S = (
    symbol(n) for n in ("R_C", "R_S", "rho", "l_C", "l_S", "b_C", "b_S")
)
V_xi, V_eta = symbol("V_xi_C"), symbol("V_eta_C")
V_xi_S, V_eta_S = symbol("V_xi_S"), symbol("V_eta_S")
p1, p2, p3, p4 = (symbol(f"phi{i}_dot") for i in range(1, 5))
t1, t2 = symbol("theta1_dot"), symbol("theta2_dot")
psi_d, chi_d = symbol("psi_dot"), symbol("chi_dot")
x_S_d, y_S_d = symbol("x_S_dot"), symbol("y_S_dot")
x_C_d, y_C_d = symbol("x_C_dot"), symbol("y_C_dot")
pi4 = sp.pi / 4
s2 = sp.sqrt(2)
k = b_C / (rho + l_C)  # shorthand used only to transcribe (27)-(29) faithfully
r = rho + l_C

#: Eq. (10): residuals lhs - rhs of the four wheel conditions, wheels 1..4.
EQ10 = [
    V_xi - V_eta - r * psi_d - R_C * p1,
    V_xi + V_eta + r * psi_d - R_C * p2,
    V_xi + V_eta - r * psi_d - R_C * p3,
    V_xi - V_eta + r * psi_d - R_C * p4,
]
#: Eq. (11).
EQ11 = {V_xi: R_C / 2 * (p1 + p2), V_eta: R_C / 2 * (p3 - p1)}
#: Eq. (12).
EQ12 = {psi_d: R_C / (2 * r) * (p2 - p3), p4: p1 + p2 - p3}
#: Eq. (13).
EQ13 = {
    x_C_d: R_C / s2 * sp.cos(psi - pi4) * p1 + R_C / 2 * (sp.cos(psi) * p2 - sp.sin(psi) * p3),
    y_C_d: R_C / s2 * sp.sin(psi - pi4) * p1 + R_C / 2 * (sp.sin(psi) * p2 + sp.cos(psi) * p3),
}
#: Eq. (15), trailer wheels: residuals.
EQ15 = [V_xi_S - l_S * chi_d - R_S * t1, V_xi_S + l_S * chi_d - R_S * t2, V_eta_S]
#: Eq. (17), the trailer on its own (independent: theta1_dot, theta2_dot).
EQ17 = {
    x_S_d: R_S / 2 * (t1 + t2) * sp.cos(chi),
    y_S_d: R_S / 2 * (t1 + t2) * sp.sin(chi),
    chi_d: R_S / (2 * l_S) * (t2 - t1),
}
#: Eq. (18), the differential-drive robot.
EQ18 = {
    x_C_d: R_C / 2 * (p1 + p2) * sp.cos(psi),
    y_C_d: R_C / 2 * (p1 + p2) * sp.sin(psi),
    psi_d: R_C / (2 * l_C) * (p2 - p1),
}
#: Eq. (19): residuals.
EQ19 = [V_xi - V_eta - l_C * psi_d - R_C * p1, V_xi + V_eta + l_C * psi_d - R_C * p2]
#: Eq. (20), as printed.
EQ20 = {V_xi: R_C / 2 * (p1 + p2), V_eta: R_C / 2 * (p2 - p1) + l_C * psi_d}
#: Eq. (21).
EQ21 = {
    x_C_d: R_C / s2 * sp.cos(psi - pi4) * p1
    + R_C / s2 * sp.cos(psi + pi4) * p2
    + l_C * sp.sin(psi) * psi_d,
    y_C_d: R_C / s2 * sp.sin(psi - pi4) * p1
    + R_C / s2 * sp.sin(psi + pi4) * p2
    - l_C * sp.cos(psi) * psi_d,
}

# --- four-wheel Mecanum robot with trailer, eqs. (25)-(29) -------------------------------
_bracket28 = (
    s2 * sp.cos(alpha + pi4) * p1
    + (sp.cos(alpha) - b_C * sp.sin(alpha) / r) * p2
    + sp.sin(alpha) * (1 + k) * p3
)
EQ25_29 = {
    **EQ13,
    **EQ12,
    symbol("alpha_dot"): -R_C
    / (2 * b_S)
    * (
        s2 * sp.sin(alpha + pi4) * p1
        + (sp.sin(alpha) + (b_C * sp.cos(alpha) + b_S) / r) * p2
        - (sp.cos(alpha) + (b_C * sp.cos(alpha) + b_S) / r) * p3
    ),
    x_S_d: R_C / 2 * _bracket28 * sp.cos(psi + alpha),
    y_S_d: R_C / 2 * _bracket28 * sp.sin(psi + alpha),
    t1: R_C
    / (2 * R_S)
    * (
        s2 * (sp.cos(alpha + pi4) + l_S / b_S * sp.sin(alpha + pi4)) * p1
        + ((1 + l_S * b_C / (b_S * r)) * sp.cos(alpha) + (l_S / b_S - k) * sp.sin(alpha)) * p2
        + ((1 + k) * sp.sin(alpha) - l_S / b_S * (1 + k) * sp.cos(alpha)) * p3
    ),
    t2: R_C
    / (2 * R_S)
    * (
        s2 * (sp.cos(alpha + pi4) - l_S / b_S * sp.sin(alpha + pi4)) * p1
        + ((1 - l_S * b_C / (b_S * r)) * sp.cos(alpha) - (l_S / b_S + k) * sp.sin(alpha)) * p2
        + ((1 + k) * sp.sin(alpha) + l_S / b_S * (1 + k) * sp.cos(alpha)) * p3
    ),
}

# --- two-wheel Mecanum robot with trailer, eqs. (30)-(33) --------------------------------
_bracket32 = (
    R_C / s2 * (sp.cos(alpha + pi4) * p1 + sp.cos(alpha - pi4) * p2)
    - (l_C + b_C) * sp.sin(alpha) * psi_d
)
EQ30_33 = {
    **EQ21,
    symbol("alpha_dot"): -R_C / (b_S * s2) * (sp.sin(alpha + pi4) * p1 + sp.sin(alpha - pi4) * p2)
    - (1 + (b_C + l_C) * sp.cos(alpha) / b_S) * psi_d,
    x_S_d: _bracket32 * sp.cos(psi + alpha),
    y_S_d: _bracket32 * sp.sin(psi + alpha),
    t1: R_C
    / (R_S * s2)
    * (
        (sp.cos(alpha + pi4) + l_S / b_S * sp.sin(alpha + pi4)) * p1
        + (sp.cos(alpha - pi4) + l_S / b_S * sp.sin(alpha - pi4)) * p2
    )
    + (l_C + b_C) / R_S * (l_C / b_S * sp.cos(alpha) - sp.sin(alpha)) * psi_d,
    t2: R_C
    / (R_S * s2)
    * (
        (sp.cos(alpha + pi4) - l_S / b_S * sp.sin(alpha + pi4)) * p1
        + (sp.cos(alpha - pi4) - l_S / b_S * sp.sin(alpha - pi4)) * p2
    )
    - (l_C + b_C) / R_S * (l_C / b_S * sp.cos(alpha) + sp.sin(alpha)) * psi_d,
}

# --- differential-drive robot with trailer, eqs. (34)-(38) -------------------------------
_bracket37 = (sp.cos(alpha) + b_C / l_C * sp.sin(alpha)) * p1 + (
    sp.cos(alpha) - b_C / l_C * sp.sin(alpha)
) * p2
EQ34_38 = {
    **EQ18,
    symbol("alpha_dot"): R_C
    / (2 * l_C)
    * (
        (1 + b_C / b_S * sp.cos(alpha) - l_C / b_S * sp.sin(alpha)) * p1
        - (1 + b_C / b_S * sp.cos(alpha) + l_C / b_S * sp.sin(alpha)) * p2
    ),
    x_S_d: R_C / 2 * _bracket37 * sp.cos(psi + alpha),
    y_S_d: R_C / 2 * _bracket37 * sp.sin(psi + alpha),
    t1: R_C
    / (2 * R_S)
    * (
        ((1 - l_S * b_C / (l_C * b_S)) * sp.cos(alpha) + (b_C / l_C + l_S / b_S) * sp.sin(alpha))
        * p1
        + ((1 + l_S * b_C / (l_C * b_S)) * sp.cos(alpha) - (b_C / l_C - l_S / b_S) * sp.sin(alpha))
        * p2
    ),
    t2: R_C
    / (2 * R_S)
    * (
        ((1 + l_S * b_C / (l_C * b_S)) * sp.cos(alpha) + (b_C / l_C - l_S / b_S) * sp.sin(alpha))
        * p1
        + ((1 - l_S * b_C / (l_C * b_S)) * sp.cos(alpha) - (b_C / l_C + l_S / b_S) * sp.sin(alpha))
        * p2
    ),
}
