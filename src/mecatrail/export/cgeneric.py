r"""The C that is the same for every train: written once here, mirroring the Python it stands
for operation by operation.

* ``lstsq``: the least-squares solution of :math:`A x = b` (the twist fit of
  :meth:`~mecatrail.analysis.body.BodyMap.twist`), by Householder QR of :math:`A` with its
  columns scaled to unit length; a scaled diagonal entry of :math:`R` below ``1e-9`` of the
  largest is rank < n (the tolerance of :func:`~mecatrail.analysis.rank.numeric_rank`).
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

/* Least squares: x minimizing |A x - b| over the first n columns of the m x 3 matrix a,
   by Householder QR with the columns scaled to unit length. @P@_ERR_RANK where a scaled
   diagonal entry of R is below 1e-9 of the largest (rank < n). */
static int lstsq(int m, int n, const double a[][3], const double b[], double x[])
{
    double r[@R@][3], y[@R@], norm[3], diag[3], big = 0.0;
    int i, j, k;
    if (m < n) return @P@_ERR_RANK;
    for (j = 0; j < n; ++j) {
        double s = 0.0;
        for (i = 0; i < m; ++i) s += a[i][j] * a[i][j];
        norm[j] = sqrt(s);
        if (!(norm[j] > 0.0)) return @P@_ERR_RANK;
    }
    for (i = 0; i < m; ++i) {
        y[i] = b[i];
        for (j = 0; j < n; ++j) r[i][j] = a[i][j] / norm[j];
    }
    for (k = 0; k < n; ++k) {
        double s = 0.0, alpha, vv;
        for (i = k; i < m; ++i) s += r[i][k] * r[i][k];
        alpha = r[k][k] > 0.0 ? -sqrt(s) : sqrt(s);
        r[k][k] -= alpha; /* v = column - alpha e_k, kept in column k */
        vv = 0.0;
        for (i = k; i < m; ++i) vv += r[i][k] * r[i][k];
        diag[k] = alpha;
        if (vv > 0.0) {
            for (j = k + 1; j < n; ++j) { /* H = I - 2 v v^T / (v^T v) on the other columns */
                double f = 0.0;
                for (i = k; i < m; ++i) f += r[i][k] * r[i][j];
                f = 2.0 * f / vv;
                for (i = k; i < m; ++i) r[i][j] -= f * r[i][k];
            }
            {
                double f = 0.0;
                for (i = k; i < m; ++i) f += r[i][k] * y[i];
                f = 2.0 * f / vv;
                for (i = k; i < m; ++i) y[i] -= f * r[i][k];
            }
        }
        big = fmax(big, fabs(alpha));
    }
    for (k = 0; k < n; ++k)
        if (!(fabs(diag[k]) > 1e-9 * big)) return @P@_ERR_RANK;
    for (k = n - 1; k >= 0; --k) { /* R x' = Q^T b, then x = x' / norm */
        double s = y[k];
        for (j = k + 1; j < n; ++j) s -= r[k][j] * x[j];
        x[k] = s / diag[k];
    }
    for (j = 0; j < n; ++j) x[j] /= norm[j];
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
   pose (x0, y0, h0) into (x1, y1, h1) [m, m, rad]: d_theta = h1 - h0,
   (d_xi, d_eta) = V(d_theta)^-1 R(h0)^T (dx, dy) (mecatrail.estimation.se2.relative). */
static void se2_relative(double x0, double y0, double h0, double x1, double y1, double h1,
                         double d[3])
{
    const double dx = x1 - x0, dy = y1 - y0, dtheta = h1 - h0;
    const double c = cos(h0), s = sin(h0);
    const double bx = c * dx + s * dy, by = -s * dx + c * dy;
    double a, b, det;
    v_entries(dtheta, &a, &b);
    det = a * a + b * b;
    d[0] = (a * bx + b * by) / det;
    d[1] = (-b * bx + a * by) / det;
    d[2] = dtheta;
}
"""

ODOMETRY = r"""
/* One classical Runge-Kutta step of z_dot = G(z) u over h, u held:
   k1 = f(z), k2 = f(z + h/2 k1), k3 = f(z + h/2 k2), k4 = f(z + h k3),
   z <- z + h/6 (k1 + 2 k2 + 2 k3 + k4) (mecatrail.estimation.compiled). 0 if not finite. */
static int rk4_step(const @P@_params *p, double z[@K@], const double u[@M@], double h)
{
    double k1[@K@], k2[@K@], k3[@K@], k4[@K@], y[@K@];
    int j;
    odo_rhs(p, z, u, k1);
    for (j = 0; j < @K@; ++j) y[j] = z[j] + 0.5 * h * k1[j];
    odo_rhs(p, y, u, k2);
    for (j = 0; j < @K@; ++j) y[j] = z[j] + 0.5 * h * k2[j];
    odo_rhs(p, y, u, k3);
    for (j = 0; j < @K@; ++j) y[j] = z[j] + h * k3[j];
    odo_rhs(p, y, u, k4);
    for (j = 0; j < @K@; ++j) z[j] += (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    return all_finite(z, @K@);
}
"""
