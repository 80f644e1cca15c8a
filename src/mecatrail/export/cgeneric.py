r"""The C that is the same for every train: written once here, mirroring the Python it stands
for operation by operation.

* ``lstsq``: the least-squares solution of :math:`A x = b` (the twist fit of
  :meth:`~mecatrail.analysis.body.BodyMap.twist`, which takes the pseudo-inverse), by the
  normal equations of :math:`A` with its columns scaled to unit length, the 3 x 3 inverse
  by its adjugate (no loop over pivots: about 100 flops). Rank < n where the scaled Gram
  determinant is at most ``1e-12``; :func:`~mecatrail.analysis.rank.numeric_rank` counts
  singular values above ``1e-9`` of the largest, so a geometry within about ``1e-6`` of
  singular is refused in C and fitted in Python (no preset or example comes near).
* ``v_entries``, ``se2_relative``: the SE(2) exponential's :math:`a = \sin\theta/\theta`,
  :math:`b = (1-\cos\theta)/\theta` (their Taylor series below ``1e-4``) and its inverse,
  the constant-twist increment between two poses (:mod:`mecatrail.estimation.se2`).
* ``rk4_step``: one classical Runge-Kutta step of :math:`\dot z = G(z)\,u` with ``u`` held
  (:mod:`mecatrail.estimation.compiled`).

Placeholders: ``@P@`` the prefix, ``@R@`` the lead body's row count, ``@K@`` the integrated
coordinates, ``@M@`` the inputs.
"""

from __future__ import annotations

GENERIC = r"""/* Whether the n values are finite. */
static int all_finite(const double *v, int n)
{
    int k;
    for (k = 0; k < n; ++k)
        if (!isfinite(v[k])) return 0;
    return 1;
}

/* Least squares: x minimizing |A x - b| over the first n (2 or 3) columns of the @R@ x 3
   matrix a, by the normal equations of A with its columns scaled to unit length
   (As = A S, S = diag(1/|a_j|)): x = S (As^T As)^-1 As^T b, the 3 x 3 inverse by its
   adjugate. @P@_ERR_RANK where det(As^T As) <= 1e-12 (rank < n; the columns' Gram
   determinant, 1 for orthogonal columns). */
static int lstsq(int n, const double a[@R@][3], const double b[@R@], double x[3])
{
    double s[3] = {0.0, 0.0, 0.0}, g[3][3] = {{0.0}}, h[3] = {0.0, 0.0, 0.0};
    double inv[3][3] = {{0.0}}, det;
    int i, j, k;
    for (j = 0; j < n; ++j) {
        double sum = 0.0;
        for (i = 0; i < @R@; ++i) sum += a[i][j] * a[i][j];
        if (!(sum > 0.0)) return @P@_ERR_RANK;
        s[j] = 1.0 / sqrt(sum);
    }
    for (j = 0; j < n; ++j) {
        double hb = 0.0;
        for (i = 0; i < @R@; ++i) hb += a[i][j] * b[i];
        h[j] = s[j] * hb;
        for (k = 0; k <= j; ++k) {
            double sum = 0.0;
            for (i = 0; i < @R@; ++i) sum += a[i][j] * a[i][k];
            g[j][k] = g[k][j] = s[j] * s[k] * sum;
        }
    }
    if (n == 3) {
        inv[0][0] = g[1][1] * g[2][2] - g[1][2] * g[1][2];
        inv[0][1] = g[0][2] * g[1][2] - g[0][1] * g[2][2];
        inv[0][2] = g[0][1] * g[1][2] - g[0][2] * g[1][1];
        inv[1][1] = g[0][0] * g[2][2] - g[0][2] * g[0][2];
        inv[1][2] = g[0][1] * g[0][2] - g[0][0] * g[1][2];
        inv[2][2] = g[0][0] * g[1][1] - g[0][1] * g[0][1];
        det = g[0][0] * inv[0][0] + g[0][1] * inv[0][1] + g[0][2] * inv[0][2];
    } else {
        inv[0][0] = g[1][1];
        inv[0][1] = -g[0][1];
        inv[1][1] = g[0][0];
        det = g[0][0] * g[1][1] - g[0][1] * g[0][1];
    }
    if (!(det > 1e-12)) return @P@_ERR_RANK;
    inv[1][0] = inv[0][1];
    inv[2][0] = inv[0][2];
    inv[2][1] = inv[1][2];
    for (j = 0; j < n; ++j) {
        double sum = 0.0;
        for (k = 0; k < n; ++k) sum += inv[j][k] * h[k];
        x[j] = s[j] * (sum / det);
    }
    return @P@_OK;
}

/* The SE(2) exponential's a = sin(t)/t and b = (1 - cos(t))/t, from their Taylor series
   below |t| = 1e-4 (mecatrail.estimation.se2.v_entries). */
static void v_entries(double t, double *a, double *b)
{
    if (fabs(t) < 1e-4) {
        const double t2 = t * t;
        *a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
        *b = t / 2.0 - t * t2 / 24.0 + t * t2 * t2 / 720.0;
    } else {
        *a = sin(t) / t;
        *b = (1.0 - cos(t)) / t;
    }
}
"""

RELATIVE = r"""
/* The constant-twist increment d = (d_xi, d_eta, d_theta) of the body frame that carries the
   pose (x0, y0, h0) into (x1, y1, h1) [m, m, rad], given s0 = sin(h0), c0 = cos(h0):
   d_theta = h1 - h0, (d_xi, d_eta) = V(d_theta)^-1 R(h0)^T (dx, dy)
   (mecatrail.estimation.se2.relative). */
static void se2_relative(double x0, double y0, double h0, double s0, double c0, double x1,
                         double y1, double h1, double d[3])
{
    const double dx = x1 - x0, dy = y1 - y0, dtheta = h1 - h0;
    const double bx = c0 * dx + s0 * dy, by = -s0 * dx + c0 * dy;
    double a, b, det;
    v_entries(dtheta, &a, &b);
    det = a * a + b * b;
    d[0] = (a * bx + b * by) / det;
    d[1] = (-b * bx + a * by) / det;
    d[2] = dtheta;
}

/* sin and cos of t1 from those (s0, c0) of a nearby t0, by the angle addition
   sin(t0 + e) = s0 cos(e) + c0 sin(e), cos(t0 + e) = c0 cos(e) - s0 sin(e), e = t1 - t0
   (its rounding is below ulp(e)), sin(e) and cos(e) from their Taylor series to e^7 and
   e^8 where |e| <= 1/32 (the remainders below 1e-19), evaluated in pairs (Estrin's
   scheme, a short chain of dependent operations); else libm at t1. */
static void sincos_near(double t0, double s0, double c0, double t1, double *s1, double *c1)
{
    const double e = t1 - t0, e2 = e * e, e3 = e * e2, e4 = e2 * e2;
    double se, ce;
    if (!(fabs(e) <= 0.03125)) {
        *s1 = sin(t1);
        *c1 = cos(t1);
        return;
    }
    se = e + e3 * ((-1.0 / 6.0 + e2 * (1.0 / 120.0)) + e4 * (-1.0 / 5040.0));
    ce = (1.0 - 0.5 * e2) + e4 * ((1.0 / 24.0 - e2 * (1.0 / 720.0)) + e4 * (1.0 / 40320.0));
    *s1 = s0 * ce + c0 * se;
    *c1 = c0 * ce - s0 * se;
}

/* sin and cos of t = a + b (rounded) from those of a and b: the angle addition gives them at
   the exact sum a + b = t + r (r its rounding error, by Knuth's TwoSum), then
   sin(t) = sin(a + b) - r cos(a + b), cos(t) = cos(a + b) + r sin(a + b) (|r| <= ulp(t)). */
static void sincos_sum(double a, double sa, double ca, double b, double sb, double cb,
                       double *s, double *c)
{
    const double t = a + b, bb = t - a, r = (a - (t - bb)) + (b - bb);
    const double sab = sa * cb + ca * sb, cab = ca * cb - sa * sb;
    *s = sab - r * cab;
    *c = cab + r * sab;
}
"""

ODOMETRY = r"""
/* One classical Runge-Kutta step of z_dot = G(z) u over h, u held:
   k1 = f(z), k2 = f(z + h/2 k1), k3 = f(z + h/2 k2), k4 = f(z + h k3),
   z <- z + h/6 (k1 + 2 k2 + 2 k3 + k4) (mecatrail.estimation.compiled); f reads the sines
   and cosines of z (sz, cz on entry), those of each stage from them by sincos_near; on
   return sz, cz are those of the new z. g: the parameters' part (odo_rhs_prep). 0 if not
   finite. */
static int rk4_step(const @P@_params *p, const double g[odo_rhs_nc], double z[@K@],
                    double sz[@K@], double cz[@K@], const double u[@M@], double h)
{
    double k1[@K@], k2[@K@], k3[@K@], k4[@K@], y[@K@], sy[@K@], cy[@K@], k[odo_rhs_nk];
    int j;
    odo_coef(p, g, u, k);
    odo_rhs(p, g, z, sz, cz, k, k1);
    for (j = 0; j < @K@; ++j) {
        y[j] = z[j] + 0.5 * h * k1[j];
        sincos_near(z[j], sz[j], cz[j], y[j], &sy[j], &cy[j]);
    }
    odo_rhs(p, g, y, sy, cy, k, k2);
    for (j = 0; j < @K@; ++j) {
        y[j] = z[j] + 0.5 * h * k2[j];
        sincos_near(z[j], sz[j], cz[j], y[j], &sy[j], &cy[j]);
    }
    odo_rhs(p, g, y, sy, cy, k, k3);
    for (j = 0; j < @K@; ++j) {
        y[j] = z[j] + h * k3[j];
        sincos_near(z[j], sz[j], cz[j], y[j], &sy[j], &cy[j]);
    }
    odo_rhs(p, g, y, sy, cy, k, k4);
    for (j = 0; j < @K@; ++j) {
        y[j] = z[j] + (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        sincos_near(z[j], sz[j], cz[j], y[j], &sz[j], &cz[j]);
        z[j] = y[j];
    }
    return all_finite(z, @K@);
}
"""
