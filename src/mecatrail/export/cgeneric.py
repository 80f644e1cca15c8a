r"""The C that is the same for every train: written once here, mirroring the Python it stands
for operation by operation.

* ``lstsq``: the least-squares solution of :math:`A x = b` (the twist fit of
  :meth:`~mecatrail.analysis.body.BodyMap.twist`, which takes the pseudo-inverse), by the
  normal equations :math:`x = (A^T A)^{-1} A^T b`, the 3 x 3 inverse by its adjugate (no
  loop over pivots, no square root, one division: about 80 flops). Rank < n where the Gram
  determinant of the columns scaled to unit length, :math:`\det(A^T A)/\prod_j |a_j|^2`, is
  at most ``1e-12``; :func:`~mecatrail.analysis.rank.numeric_rank` counts
  singular values above ``1e-9`` of the largest, so a geometry within about ``1e-6`` of
  singular is refused in C and fitted in Python (no preset or example comes near).
* ``v_entries``, ``se2_relative``: the SE(2) exponential's :math:`a = \sin\theta/\theta`,
  :math:`b = (1-\cos\theta)/\theta` (their Taylor series below ``1e-4``) and its inverse,
  the constant-twist increment between two poses (:mod:`mecatrail.estimation.se2`).
* ``sincos_near``, ``sincos_sum``: sines and cosines from known ones by the angle addition
  (of a small increment, its sine and cosine by their Taylor series; of a sum, corrected by
  its rounding error), within rounding of libm's at the rounded angle.
* ``rk4_step``: one classical Runge-Kutta step of :math:`\dot z = G(z)\,u` with ``u`` held
  (:mod:`mecatrail.estimation.compiled`), the stages' sines by ``sincos_near``.

Placeholders: ``@P@`` the prefix, ``@R@`` the lead body's row count, ``@K@`` the integrated
coordinates, ``@M@`` the inputs, ``@LSTSQ@`` :func:`lstsq` of the row count.
"""

from __future__ import annotations


def lstsq(rows: int) -> str:
    """The C of ``lstsq`` for ``rows`` rows, its sums written out (no loop)."""

    def dot(i: int, j: int) -> str:
        return " + ".join(f"a[{k}][{i}] * a[{k}][{j}]" for k in range(rows))

    def times_b(i: int) -> str:
        return " + ".join(f"a[{k}][{i}] * b[{k}]" for k in range(rows))

    gram = "\n".join(
        f"    const double g{i}{j} = {dot(i, j)};" for i in range(3) for j in range(i, 3)
    )
    h = "\n".join(f"    const double h{i} = {times_b(i)};" for i in range(3))
    return f"""/* Least squares: x minimizing |A x - b| over the first n (2 or 3) columns of the
   {rows} x 3 matrix a, by the normal equations: x = G^-1 A^T b, G = A^T A, the inverse by
   its adjugate. @P@_ERR_RANK where det(G) <= 1e-12 prod_j G_jj (rank < n; the Gram
   determinant of the columns scaled to unit length, 1 for orthogonal columns). */
static int lstsq(int n, const double a[{rows}][3], const double b[{rows}], double x[3])
{{
{gram}
{h}
    double det, r;
    if (n == 3) {{
        const double i00 = g11 * g22 - g12 * g12, i01 = g02 * g12 - g01 * g22;
        const double i02 = g01 * g12 - g02 * g11, i11 = g00 * g22 - g02 * g02;
        const double i12 = g01 * g02 - g00 * g12, i22 = g00 * g11 - g01 * g01;
        det = g00 * i00 + g01 * i01 + g02 * i02;
        if (!(g00 > 0.0 && g11 > 0.0 && g22 > 0.0) || !(det > 1e-12 * (g00 * g11 * g22)))
            return @P@_ERR_RANK;
        r = 1.0 / det;
        x[0] = (i00 * h0 + i01 * h1 + i02 * h2) * r;
        x[1] = (i01 * h0 + i11 * h1 + i12 * h2) * r;
        x[2] = (i02 * h0 + i12 * h1 + i22 * h2) * r;
    }} else {{
        det = g00 * g11 - g01 * g01;
        if (!(g00 > 0.0 && g11 > 0.0) || !(det > 1e-12 * (g00 * g11))) return @P@_ERR_RANK;
        r = 1.0 / det;
        x[0] = (g11 * h0 - g01 * h1) * r;
        x[1] = (g00 * h1 - g01 * h0) * r;
    }}
    return @P@_OK;
}}
"""

GENERIC = r"""/* Whether the n values are finite: 0 times each stays 0 (or -0), or becomes NaN at an
   infinite or NaN value and stays NaN (one test, no branch per value). */
static inline int all_finite(const double *v, int n)
{
    double zero = 0.0;
    int k;
    for (k = 0; k < n; ++k) zero *= v[k];
    return zero == 0.0;
}

@LSTSQ@
/* The SE(2) exponential's a = sin(t)/t and b = (1 - cos(t))/t, from their Taylor series
   below |t| = 1e-4 (mecatrail.estimation.se2.v_entries). */
static inline void v_entries(double t, double *a, double *b)
{
    if (fabs(t) < 1e-4) {
        const double t2 = t * t;
        *a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
        *b = t / 2.0 - t * t2 / 24.0 + t * t2 * t2 / 720.0;
    } else {
        const double r = 1.0 / t;
        *a = sin(t) * r;
        *b = (1.0 - cos(t)) * r;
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

/* sin and cos of t1 = t0 + e from those (s0, c0) of a nearby t0, by the angle addition
   sin(t0 + e) = s0 cos(e) + c0 sin(e), cos(t0 + e) = c0 cos(e) - s0 sin(e) (e = t1 - t0
   computed is within ulp(e) of the exact difference: the sines of the rounded t1);
   sin(e), cos(e) from their Taylor series to e^7 and e^8 where |e| <= 1/32 (remainders
   below 1e-19), evaluated in pairs (Estrin's scheme: a short chain of dependent
   operations); else libm at t1. */
static inline void sincos_taylor(double e, double *s, double *c)
{
    const double e2 = e * e, e3 = e * e2, e4 = e2 * e2;
    *s = e + e3 * ((-1.0 / 6.0 + e2 * (1.0 / 120.0)) + e4 * (-1.0 / 5040.0));
    *c = (1.0 - 0.5 * e2) + e4 * ((1.0 / 24.0 - e2 * (1.0 / 720.0)) + e4 * (1.0 / 40320.0));
}

static inline void sincos_near(double e, double s0, double c0, double t1, double *s1,
                               double *c1)
{
    double se, ce;
    if (!(fabs(e) <= 0.03125)) {
        *s1 = sin(t1);
        *c1 = cos(t1);
        return;
    }
    sincos_taylor(e, &se, &ce);
    *s1 = s0 * ce + c0 * se;
    *c1 = c0 * ce - s0 * se;
}

/* sin(e) and cos(e): by sincos_taylor where |e| <= 1/32, else libm. */
static inline void sincos_small(double e, double *s, double *c)
{
    if (fabs(e) <= 0.03125) {
        sincos_taylor(e, s, c);
    } else {
        *s = sin(e);
        *c = cos(e);
    }
}

/* sin and cos of t = a + b (rounded) from those of a and b: the angle addition gives them at
   the exact sum a + b = t + r (r its rounding error, by Knuth's TwoSum), then
   sin(t) = sin(a + b) - r cos(a + b), cos(t) = cos(a + b) + r sin(a + b) (|r| <= ulp(t)). */
static inline void sincos_sum(double a, double sa, double ca, double b, double sb,
                              double cb, double *s, double *c)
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
   and cosines of z (sz, cz on entry), those of each stage from them by sincos_near (of
   z + e, e the stage's increment: within rounding of those of the rounded sum); on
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
        const double e = 0.5 * h * k1[j];
        y[j] = z[j] + e;
        sincos_near(e, sz[j], cz[j], y[j], &sy[j], &cy[j]);
    }
    odo_rhs(p, g, y, sy, cy, k, k2);
    for (j = 0; j < @K@; ++j) {
        const double e = 0.5 * h * k2[j];
        y[j] = z[j] + e;
        sincos_near(e, sz[j], cz[j], y[j], &sy[j], &cy[j]);
    }
    odo_rhs(p, g, y, sy, cy, k, k3);
    for (j = 0; j < @K@; ++j) {
        const double e = h * k3[j];
        y[j] = z[j] + e;
        sincos_near(e, sz[j], cz[j], y[j], &sy[j], &cy[j]);
    }
    odo_rhs(p, g, y, sy, cy, k, k4);
    for (j = 0; j < @K@; ++j) {
        y[j] = z[j] + (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        sincos_near(y[j] - z[j], sz[j], cz[j], y[j], &sz[j], &cz[j]);
        z[j] = y[j];
    }
    return all_finite(z, @K@);
}
"""

ODOMETRY_STAGES = r"""
/* One classical Runge-Kutta step of z_dot = G(z) u over h, u held:
   k1 = f(z), k2 = f(z + h/2 k1), k3 = f(z + h/2 k2), k4 = f(z + h k3),
   z <- z + h/6 (k1 + 2 k2 + 2 k3 + k4) (mecatrail.estimation.compiled); each stage's rates
   from the sines and cosines of its increment e (odo_stage: the angle addition done once,
   in odo_stage_coef); sz, cz: those of z on entry, of the new z on return; g: the
   parameters' part (odo_rhs_prep). 0 if not finite. */
static int rk4_step(const @P@_params *p, const double g[odo_rhs_nc], double z[@K@],
                    double sz[@K@], double cz[@K@], const double u[@M@], double h)
{
    double k1[@K@], k2[@K@], k3[@K@], k4[@K@], se[@K@], ce[@K@], k[odo_rhs_nk];
    double w[odo_stage_nw];
    int j;
    odo_coef(p, g, u, k);
    odo_stage_coef(k, sz, cz, w);
    for (j = 0; j < @K@; ++j) {
        se[j] = 0.0;
        ce[j] = 1.0;
    }
    odo_stage(w, se, ce, k1);
    for (j = 0; j < @K@; ++j) sincos_small(0.5 * h * k1[j], &se[j], &ce[j]);
    odo_stage(w, se, ce, k2);
    for (j = 0; j < @K@; ++j) sincos_small(0.5 * h * k2[j], &se[j], &ce[j]);
    odo_stage(w, se, ce, k3);
    for (j = 0; j < @K@; ++j) sincos_small(h * k3[j], &se[j], &ce[j]);
    odo_stage(w, se, ce, k4);
    for (j = 0; j < @K@; ++j) {
        const double y = z[j] + (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        sincos_near(y - z[j], sz[j], cz[j], y, &sz[j], &cz[j]);
        z[j] = y;
    }
    return all_finite(z, @K@);
}
"""
