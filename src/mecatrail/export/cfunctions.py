r"""The public functions of a train's C code (``NAME.c``): wheel rates, twist, ``q_dot`` and
the odometry step, each written around the generated pieces of :mod:`mecatrail.export.csource`
(``rows_k``, ``rhs``, ``close_q``, ``odo_rhs``) and the generic ones of
:mod:`mecatrail.export.cgeneric`, mirroring the Python it stands for operation by operation:
``BodyMap.wheel_rates`` and ``BodyMap.twist`` (:mod:`mecatrail.analysis.body`), and one
interval of :func:`~mecatrail.estimation.odometry.odometry` (method ``exact``).
"""

from __future__ import annotations

from mecatrail.export.cgeneric import ODOMETRY
from mecatrail.export.cmodel import CModel, input_kind


def _inputs_code(model: CModel) -> list[str]:
    """The lead body's velocities u of the odometry's Runge-Kutta step, from its fitted
    twist ``nu``: wheel rates of the twist, its heading rate, or its world velocity at the
    interval's middle heading (as ``mecatrail odometry``)."""
    lines = []
    for k, u in enumerate(model.odometry_inputs):
        kind, w = input_kind(u, model)
        value = {
            "wheel": f"wr[{w}]",
            "heading": "nu[2]",
            "x": "cm * nu[0] - sm * nu[1]",
            "y": "sm * nu[0] + cm * nu[1]",
        }[kind]
        lines.append(f"        u[{k}] = {value}; /* {u} */")
    return lines


def public_functions(model: CModel, P: str) -> str:
    lead = model.lead
    n = len(lead.labels)
    lateral = ", ".join(str(j) for j in lead.lateral)
    rolling = ", ".join(str(j) for j in lead.rolling)
    wheel = ", ".join(str(w) for w in lead.wheel_of_row)
    return f"""/* The lead body's rows: no-lateral-slip ones, rolling ones, each row's wheel. */
static const int lead_wheel[{n}] = {{{wheel}}};
static const int lead_rolling[] = {{{rolling or "-1"}}};
static const int n_rolling = {len(lead.rolling)};
static const int lead_lateral[] = {{{lateral or "-1"}}};
static const int n_lateral = {len(lead.lateral)};

/* phi_dot of the lead's rolling rows for the twist nu: -a_i . nu / c_i [rad/s]. */
static void rolling_rates(const double a[{n}][3], const double c[{n}], const double nu[3],
                          double rates[{P}_N_WHEELS])
{{
    int k;
    for (k = 0; k < {P}_N_WHEELS; ++k) rates[k] = 0.0;
    for (k = 0; k < n_rolling; ++k) {{
        const int j = lead_rolling[k];
        rates[lead_wheel[j]] = -(a[j][0] * nu[0] + a[j][1] * nu[1] + a[j][2] * nu[2]) / c[j];
    }}
}}

int {P}_wheel_rates(const {P}_params *p, const double twist[3], double rates[{P}_N_WHEELS])
{{
    double a[{n}][3], c[{n}], size = 1.0;
    int k, err;
    if (!p || !twist || !rates || !all_finite(twist, 3)) return {P}_ERR_INPUT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    err = rows_0(p, a, c);
    if (err) return err;
    for (k = 0; k < 3; ++k) size = fmax(size, fabs(twist[k]));
    for (k = 0; k < n_lateral; ++k) {{ /* eq. 15: no lateral slip, a_i . nu = 0 */
        const int j = lead_lateral[k];
        const double along = a[j][0] * twist[0] + a[j][1] * twist[1] + a[j][2] * twist[2];
        if (fabs(along) > 1e-9 * size) return {P}_ERR_TWIST;
    }}
    rolling_rates(a, c, twist, rates);
    return {P}_OK;
}}

/* The lead's twist nu from its wheel rates, least squares; omega (rad/s) fixes Omega unless
   NaN. residual (or NULL): A nu - b per row. */
static int fit_twist(const {P}_params *p, const double rates[{P}_N_WHEELS], double omega,
                     double nu[3], double a[{n}][3], double c[{n}], double *residual)
{{
    double b[{n}], x[3] = {{0.0, 0.0, 0.0}};
    int j, err = rows_0(p, a, c);
    if (err) return err;
    for (j = 0; j < {n}; ++j) b[j] = -(rates[lead_wheel[j]] * c[j]);
    if (isnan(omega)) {{
        err = lstsq(3, a, b, x);
        if (err) return err;
        nu[0] = x[0]; nu[1] = x[1]; nu[2] = x[2];
    }} else {{
        double bw[{n}];
        for (j = 0; j < {n}; ++j) bw[j] = b[j] - omega * a[j][2];
        err = lstsq(2, a, bw, x);
        if (err) return err;
        nu[0] = x[0]; nu[1] = x[1]; nu[2] = omega;
    }}
    if (residual)
        for (j = 0; j < {n}; ++j)
            residual[j] = (a[j][0] * nu[0] + a[j][1] * nu[1] + a[j][2] * nu[2]) - b[j];
    return {P}_OK;
}}

int {P}_twist(const {P}_params *p, const double rates[{P}_N_WHEELS], double twist[3],
              double *residual)
{{
    double a[{n}][3], c[{n}], nu[3], r[{n}];
    int j, err;
    if (!p || !rates || !twist || !all_finite(rates, {P}_N_WHEELS)) return {P}_ERR_INPUT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    err = fit_twist(p, rates, NAN, nu, a, c, r);
    if (err) return err;
    twist[0] = nu[0]; twist[1] = nu[1]; twist[2] = nu[2];
    if (residual)
        for (j = 0; j < {n}; ++j) residual[j] = r[j];
    return {P}_OK;
}}

int {P}_close(const {P}_params *p, double q[{P}_N_COORDS])
{{
    double qn[{P}_N_COORDS];
    int k;
    if (!p || !q || !all_finite(q, {P}_N_COORDS)) return {P}_ERR_INPUT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    for (k = 0; k < {P}_N_COORDS; ++k) qn[k] = q[k];
    close_q(p, qn);
    if (!all_finite(qn, {P}_N_COORDS)) return {P}_ERR_SINGULAR;
    for (k = 0; k < {P}_N_COORDS; ++k) q[k] = qn[k];
    return {P}_OK;
}}

int {P}_qdot(const {P}_params *p, const double q[{P}_N_COORDS], const double *u,
             double qdot[{P}_N_COORDS])
{{
    double out[{P}_N_COORDS];
    int k;
    if (!p || !q || !u || !qdot || !all_finite(q, {P}_N_COORDS) || !all_finite(u, {P}_N_INPUTS))
        return {P}_ERR_INPUT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    rhs(p, q, u, out);
    if (!all_finite(out, {P}_N_COORDS)) return {P}_ERR_SINGULAR;
    for (k = 0; k < {P}_N_COORDS; ++k) qdot[k] = out[k];
    return {P}_OK;
}}"""


def odometry_functions(model: CModel, P: str, integrate: bool) -> str:
    """``odometry_core`` and the public steps (:data:`~mecatrail.export.cgeneric.ODOMETRY`)."""
    lead = model.lead
    q = model.coordinates
    state = model.odometry_state
    m = len(model.odometry_inputs)
    if integrate:
        k = len(state)
        load = "\n".join(f"        z[{i}] = q[{s}]; /* {q[s]} */" for i, s in enumerate(state))
        keep = "\n".join(
            f"        qn[{s}] = z[{i}]; /* {q[s]} */"
            for i, s in enumerate(state)
            if s in model.hitches
        )
        world = any(input_kind(u, model)[0] in ("x", "y") for u in model.odometry_inputs)
        middle = (  # the lead's velocity in the world at the interval's middle heading
            "        const double cm = cos(theta0 + 0.5 * nu[2] * dt), "
            "sm = sin(theta0 + 0.5 * nu[2] * dt);\n"
            if world
            else ""
        )
        hitch_block = f"""        double z[{k}], u[{m}], wr[{P}_N_WHEELS];
{middle}        rolling_rates(a, c, nu, wr);
{chr(10).join(_inputs_code(model))}
{load}
        if (!rk4_step(p, z, u, dt)) return {P}_ERR_SINGULAR;
{keep}"""
        rk4 = (
            ODOMETRY.replace("@P@", P).replace("@K@", str(k)).replace("@M@", str(m))
        )
    elif model.hitches:
        hitch_block = f"        return {P}_ERR_TRAILERS;"
        rk4 = ""
    else:
        hitch_block = "        (void)0;"
        rk4 = ""
    given = "\n".join(
        f"        qn[{s}] = hitch[{i}]; /* {q[s]} */" for i, s in enumerate(model.hitches)
    )
    trailers = []
    heading = f"q[{lead.angle}]"
    heading_new = f"qn[{lead.angle}]"
    for k, body in enumerate(model.bodies[1:], 1):
        heading = f"({heading} + q[{body.angle}])"
        heading_new = f"({heading_new} + qn[{body.angle}])"
        n = len(body.labels)
        x, y = body.position
        owner = [body.wheels[body.wheel_of_row[j]] for j in range(n)]
        rolling = "\n".join(
            f"        qn[{owner[j]}] = q[{owner[j]}]"
            f" + (-(a[{j}][0] * d[0] + a[{j}][1] * d[1] + a[{j}][2] * d[2]) / c[{j}]);"
            for j in body.rolling
        )
        trailers.append(f"""    {{ /* trailer {body.name}: its constant-twist increment
         d = log(pose_k^-1 pose_k+1), then its wheels' increments -a_i . d / c_i [rad] */
        double a[{n}][3], c[{n}], d[3];
        int err = rows_{k}(p, a, c);
        if (err) return err;
        se2_relative(q[{x}], q[{y}], {heading}, qn[{x}], qn[{y}], {heading_new}, d);
{rolling}
    }}""")
    hitched_arg = f", const double hitch[{P}_N_HITCHES]" if model.hitches else ""
    hitched_use = "hitch" if model.hitches else "NULL"
    core = f"""{rk4}
/* One interval of mecatrail odometry (method exact); hitch: measured hitch angles at the
   end of the interval, or NULL to integrate them. */
static int odometry_core(const {P}_params *p, const double q[{P}_N_COORDS],
                         const double dphi[{P}_N_WHEELS], double dt, double gyro_dpsi,
                         const double *hitch, double q_out[{P}_N_COORDS])
{{
    double a[{len(lead.labels)}][3], c[{len(lead.labels)}], rates[{P}_N_WHEELS], nu[3], d[3];
    double qn[{P}_N_COORDS], va, vb, lx, ly, ct, st;
    const double theta0 = q[{lead.angle}];
    int k, err;
    if (!p || !q || !dphi || !q_out || !all_finite(q, {P}_N_COORDS)
        || !all_finite(dphi, {P}_N_WHEELS) || isinf(gyro_dpsi)) return {P}_ERR_INPUT;
    if (!isfinite(dt) || dt <= 0.0) return {P}_ERR_DT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    if (hitch && !all_finite(hitch, {max(1, len(model.hitches))})) return {P}_ERR_INPUT;
    for (k = 0; k < {P}_N_WHEELS; ++k) rates[k] = dphi[k] / dt;
    /* the lead body's twist: A nu = -c * dphi/dt, least squares; Omega = gyro_dpsi/dt */
    err = fit_twist(p, rates, isnan(gyro_dpsi) ? NAN : gyro_dpsi / dt, nu, a, c, NULL);
    if (err) return err;
    for (k = 0; k < {P}_N_COORDS; ++k) qn[k] = q[k];
    for (k = 0; k < 3; ++k) d[k] = nu[k] * dt;
    /* its pose by the SE(2) exponential: (dx, dy) = R(theta) V(d_theta) (d_xi, d_eta) */
    v_entries(d[2], &va, &vb);
    lx = va * d[0] - vb * d[1];
    ly = vb * d[0] + va * d[1];
    ct = cos(theta0);
    st = sin(theta0);
    qn[{lead.position[0]}] = q[{lead.position[0]}] + (ct * lx - st * ly);
    qn[{lead.position[1]}] = q[{lead.position[1]}] + (st * lx + ct * ly);
    qn[{lead.angle}] = theta0 + (isnan(gyro_dpsi) ? d[2] : gyro_dpsi);
    for (k = 0; k < {P}_N_WHEELS; ++k) qn[lead_wheels_q[k]] = q[lead_wheels_q[k]] + dphi[k];
    if (hitch) {{
{given or "        (void)0;"}
    }} else {{
{hitch_block}
    }}
    close_q(p, qn);
{chr(10).join(trailers)}
    if (!all_finite(qn, {P}_N_COORDS)) return {P}_ERR_SINGULAR;
    for (k = 0; k < {P}_N_COORDS; ++k) q_out[k] = qn[k];
    return {P}_OK;
}}

int {P}_odometry_step(const {P}_params *p, const double q[{P}_N_COORDS],
                      const double dphi[{P}_N_WHEELS], double dt, double gyro_dpsi,
                      double q_out[{P}_N_COORDS])
{{
    return odometry_core(p, q, dphi, dt, gyro_dpsi, NULL, q_out);
}}"""
    wheels_q = ", ".join(str(w) for w in lead.wheels)
    table = (
        "/* Index in q of each lead wheel. */\n"
        f"static const int lead_wheels_q[{P}_N_WHEELS] = {{{wheels_q}}};\n"
    )
    if model.hitches:
        core += f"""

int {P}_odometry_step_hitched(const {P}_params *p, const double q[{P}_N_COORDS],
                              const double dphi[{P}_N_WHEELS], double dt,
                              double gyro_dpsi{hitched_arg}, double q_out[{P}_N_COORDS])
{{
    if (!{hitched_use}) return {P}_ERR_INPUT;
    return odometry_core(p, q, dphi, dt, gyro_dpsi, {hitched_use}, q_out);
}}"""
    return table + core
