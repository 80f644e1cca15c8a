r"""The public functions of a train's C code (``NAME.c``): wheel rates, twist, ``q_dot`` and
the odometry step, each written around the generated pieces of :mod:`mecatrail.export.csource`
(``rows_k``, ``rhs``, ``close_q``, ``odo_rhs``) and the generic ones of
:mod:`mecatrail.export.cgeneric`, mirroring the Python it stands for operation by operation:
``BodyMap.wheel_rates`` and ``BodyMap.twist`` (:mod:`mecatrail.analysis.body`), and one
interval of :func:`~mecatrail.estimation.odometry.odometry` (method ``exact``).
"""

from __future__ import annotations

from mecatrail.export.cgeneric import ODOMETRY, ODOMETRY_STAGES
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


def _heading_texts(model: CModel, q: str) -> list[str]:
    """C text of each body's heading in the array ``q``, summed front to back."""
    texts = [f"{q}[{model.lead.angle}]"]
    for body in model.bodies[1:]:
        texts.append(f"({texts[-1]} + {q}[{body.angle}])")
    return texts


def _heading_trig(model: CModel, q: str) -> str:
    """``hs[k] = sin(heading_k); hc[k] = cos(heading_k);`` for every body, by libm."""
    return "\n".join(
        f"    hs[{k}] = sin({h}); hc[{k}] = cos({h});"
        for k, h in enumerate(_heading_texts(model, q))
    )


def _fit_normal(model: CModel, P: str) -> str:
    """``fit_normal``: ``fit_twist`` from the normal equations of ``odo_rhs_prep`` (``ls``:
    ``M = adj(G) A^T``, ``det(G)``, ``prod G_jj`` for 3 columns, then for 2)."""
    n = len(model.lead.labels)
    b = "\n".join(
        f"    b[{j}] = -(rates[{w}] * c[{j}]);" for j, w in enumerate(model.lead.wheel_of_row)
    )
    m3 = "\n".join(
        f"        nu[{i}] = ({' + '.join(f'ls[{i * n + j}] * b[{j}]' for j in range(n))}) * r;"
        for i in range(3)
    )
    o = 3 * n + 2
    bw = "\n".join(f"        bw[{j}] = b[{j}] - omega * a[{j}][2];" for j in range(n))
    m2 = "\n".join(
        f"        nu[{i}] = ({' + '.join(f'ls[{o + i * n + j}] * bw[{j}]' for j in range(n))}) * r;"
        for i in range(2)
    )
    return f"""/* fit_twist by the normal equations ls of odo_rhs_prep: nu = M b / det(G). */
static int fit_normal(const double ls[odo_ls_n], const double a[{n}][3], const double c[{n}],
                      const double rates[{P}_N_WHEELS], double omega, double nu[3])
{{
    double b[{n}], r;
{b}
    if (isnan(omega)) {{
        if (!(ls[{3 * n + 1}] > 0.0) || !(ls[{3 * n}] > 1e-12 * ls[{3 * n + 1}]))
            return {P}_ERR_RANK;
        r = 1.0 / ls[{3 * n}];
{m3}
    }} else {{
        double bw[{n}];
{bw}
        if (!(ls[{o + 2 * n + 1}] > 0.0) || !(ls[{o + 2 * n}] > 1e-12 * ls[{o + 2 * n + 1}]))
            return {P}_ERR_RANK;
        r = 1.0 / ls[{o + 2 * n}];
{m2}
        nu[2] = omega;
    }}
    return {P}_OK;
}}"""


def public_functions(model: CModel, P: str) -> str:
    lead = model.lead
    n = len(lead.labels)
    fit_normal = _fit_normal(model, P) if model.odometry_state else ""
    lateral = ", ".join(str(j) for j in lead.lateral)
    driven = {lead.wheel_of_row[j]: j for j in lead.rolling}  # each wheel's rolling row
    rolling_lines = "\n".join(
        f"    rates[{w}] = (a[{j}][0] * nu[0] + a[{j}][1] * nu[1] + a[{j}][2] * nu[2])"
        f" * (-1.0 / c[{j}]);"
        if (j := driven.get(w)) is not None
        else f"    rates[{w}] = 0.0;"
        for w in range(len(lead.wheels))
    )
    return f"""/* The lead body's no-lateral-slip rows. */
static const int lead_lateral[] = {{{lateral or "-1"}}};
static const int n_lateral = {len(lead.lateral)};

/* phi_dot of the lead's rolling rows for the twist nu: -a_i . nu / c_i [rad/s] (1/c_i
   depends on the parameters alone: computed beside, not after, a_i . nu). */
static void rolling_rates(const double a[{n}][3], const double c[{n}], const double nu[3],
                          double rates[{P}_N_WHEELS])
{{
{rolling_lines}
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
static int fit_twist(const double a[{n}][3], const double c[{n}],
                     const double rates[{P}_N_WHEELS], double omega, double nu[3],
                     double *residual)
{{
    double b[{n}], x[3] = {{0.0, 0.0, 0.0}};
    int j, err;
{chr(10).join(f"    b[{j}] = -(rates[{w}] * c[{j}]);" for j, w in enumerate(lead.wheel_of_row))}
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

{fit_normal}

int {P}_twist(const {P}_params *p, const double rates[{P}_N_WHEELS], double twist[3],
              double *residual)
{{
    double a[{n}][3], c[{n}], nu[3], r[{n}];
    int j, err;
    if (!p || !rates || !twist || !all_finite(rates, {P}_N_WHEELS)) return {P}_ERR_INPUT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    err = rows_0(p, a, c);
    if (err) return err;
    err = fit_twist(a, c, rates, NAN, nu, r);
    if (err) return err;
    twist[0] = nu[0]; twist[1] = nu[1]; twist[2] = nu[2];
    if (residual)
        for (j = 0; j < {n}; ++j) residual[j] = r[j];
    return {P}_OK;
}}

int {P}_close(const {P}_params *p, double q[{P}_N_COORDS])
{{
    double qn[{P}_N_COORDS], hs[{len(model.bodies)}], hc[{len(model.bodies)}];
    int k;
    if (!p || !q || !all_finite(q, {P}_N_COORDS)) return {P}_ERR_INPUT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    for (k = 0; k < {P}_N_COORDS; ++k) qn[k] = q[k];
{_heading_trig(model, "qn")}
    close_q(p, qn, hs, hc);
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


def odometry_functions(model: CModel, P: str, integrate: bool, staged: bool = False) -> str:
    """``odometry_core`` and the public steps (:data:`~mecatrail.export.cgeneric.ODOMETRY`).

    The sines and cosines of the coordinates are computed by libm once per step where they
    are new (the lead's heading and each hitch angle at the start of the interval, a
    measured hitch angle at its end) and otherwise from those by the angle addition
    (``sincos_near``: the Runge-Kutta stages, the lead's heading at the end of the interval;
    ``sincos_sum``: each trailer's heading, the one in front plus its hitch angle)."""
    lead = model.lead
    q = model.coordinates
    state = model.odometry_state
    hitches = model.hitches
    nb, nh = len(model.bodies), max(1, len(hitches))
    m = len(model.odometry_inputs)
    if integrate:
        k = len(state)
        load = []
        for i, s_ in enumerate(state):
            if s_ in hitches:
                h = hitches.index(s_)
                trig = f"sz[{i}] = sa0[{h}]; cz[{i}] = ca0[{h}];"
            else:
                trig = f"sz[{i}] = sin(z[{i}]); cz[{i}] = cos(z[{i}]);"
            load.append(f"        z[{i}] = q[{s_}]; {trig} /* {q[s_]} */")
        keep = "\n".join(
            f"        qn[{s_}] = z[{i}]; sa1[{hitches.index(s_)}] = sz[{i}]; "
            f"ca1[{hitches.index(s_)}] = cz[{i}]; /* {q[s_]} */"
            for i, s_ in enumerate(state)
            if s_ in hitches
        )
        world = any(input_kind(u, model)[0] in ("x", "y") for u in model.odometry_inputs)
        middle = (  # the lead's velocity in the world at the interval's middle heading
            "        const double cm = cos(theta0 + 0.5 * nu[2] * dt), "
            "sm = sin(theta0 + 0.5 * nu[2] * dt);\n"
            if world
            else ""
        )
        hitch_block = f"""        double z[{k}], sz[{k}], cz[{k}], u[{m}], wr[{P}_N_WHEELS];
{middle}        rolling_rates(a, c, nu, wr);
{chr(10).join(_inputs_code(model))}
{chr(10).join(load)}
        if (!rk4_step(p, g, z, sz, cz, u, dt)) return {P}_ERR_SINGULAR;
{keep}"""
        rk4 = (
            (ODOMETRY_STAGES if staged else ODOMETRY)
            .replace("@P@", P).replace("@K@", str(k)).replace("@M@", str(m))
        )  # fmt: skip
    elif hitches:
        hitch_block = f"        return {P}_ERR_TRAILERS;"
        rk4 = ""
    else:
        hitch_block = "        (void)0;"
        rk4 = ""
    given = "\n".join(
        f"        qn[{s_}] = hitch[{i}]; sa1[{i}] = sin(hitch[{i}]); ca1[{i}] = cos(hitch[{i}]);"
        f" /* {q[s_]} */"
        for i, s_ in enumerate(hitches)
    )
    old_hitch = "\n".join(
        f"    sa0[{i}] = sin(q[{s_}]); ca0[{i}] = cos(q[{s_}]); /* {q[s_]} */"
        for i, s_ in enumerate(hitches)
    )
    chain = []
    trailers = []
    for k, body in enumerate(model.bodies[1:], 1):
        h = hitches.index(body.angle)
        for t, z in (("0", "q"), ("1", "qn")):
            chain.append(
                f"    h{t}[{k}] = h{t}[{k - 1}] + {z}[{body.angle}];\n"
                f"    sincos_sum(h{t}[{k - 1}], hs{t}[{k - 1}], hc{t}[{k - 1}], {z}[{body.angle}], "
                f"sa{t}[{h}], ca{t}[{h}], &hs{t}[{k}], &hc{t}[{k}]);"
            )
        n = len(body.labels)
        x, y = body.position
        owner = [body.wheels[body.wheel_of_row[j]] for j in range(n)]
        rolling = "\n".join(
            f"        qn[{owner[j]}] = q[{owner[j]}]"
            f" + (a[{j}][0] * d[0] + a[{j}][1] * d[1] + a[{j}][2] * d[2]) * (-1.0 / c[{j}]);"
            for j in body.rolling
        )
        trailers.append(f"""    {{ /* trailer {body.name}: its constant-twist increment
         d = log(pose_k^-1 pose_k+1), then its wheels' increments -a_i . d / c_i [rad] */
        double a[{n}][3], c[{n}], d[3];
        int err = rows_{k}(p, a, c);
        if (err) return err;
        se2_relative(q[{x}], q[{y}], h0[{k}], hs0[{k}], hc0[{k}], qn[{x}], qn[{y}], h1[{k}], d);
{rolling}
    }}""")
    if nb > 1:
        headings = f"""    /* the bodies' headings, their sines and cosines, at both ends */
    h0[0] = theta0; hs0[0] = st; hc0[0] = ct;
    h1[0] = qn[{lead.angle}];
    sincos_near(qn[{lead.angle}] - theta0, st, ct, qn[{lead.angle}], &hs1[0], &hc1[0]);
{chr(10).join(chain)}
    close_q(p, qn, hs1, hc1);"""
        trig_decl = (
            f"    double h0[{nb}], hs0[{nb}], hc0[{nb}], h1[{nb}], hs1[{nb}], hc1[{nb}];\n"
            f"    double sa0[{nh}], ca0[{nh}], sa1[{nh}], ca1[{nh}];\n"
        )
    else:
        headings = "    /* no trailer: nothing to close */"
        trig_decl = ""
        old_hitch = ""
    g_decl = "    double g[odo_rhs_nc], ls[odo_ls_n];\n" if integrate else ""
    fit, fit_tail = ("fit_normal(ls, ", ")") if integrate else ("fit_twist(", ", NULL)")
    wheel_angles = "\n".join(  # the lead's wheel angles
        f"    qn[{w}] = q[{w}] + dphi[{k}]; /* {q[w]} */" for k, w in enumerate(lead.wheels)
    )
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
{trig_decl}{g_decl}    const double theta0 = q[{lead.angle}];
    int k, err;
    if (!p || !q || !dphi || !q_out || !all_finite(q, {P}_N_COORDS)
        || !all_finite(dphi, {P}_N_WHEELS) || isinf(gyro_dpsi)) return {P}_ERR_INPUT;
    if (!isfinite(dt) || dt <= 0.0) return {P}_ERR_DT;
    if (!params_ok(p)) return {P}_ERR_PARAMS;
    if (hitch && !all_finite(hitch, {max(1, len(model.hitches))})) return {P}_ERR_INPUT;
    for (k = 0; k < {P}_N_WHEELS; ++k) rates[k] = dphi[k] / dt;
    /* the lead body's twist: A nu = -c * dphi/dt, least squares; Omega = gyro_dpsi/dt */
    err = {"odo_rhs_prep(p, a, c, g, ls)" if integrate else "rows_0(p, a, c)"};
    if (err) return err;
    err = {fit}a, c, rates, isnan(gyro_dpsi) ? NAN : gyro_dpsi / dt, nu{fit_tail};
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
{wheel_angles}
{old_hitch}
    if (hitch) {{
{given or "        (void)0;"}
    }} else {{
{hitch_block}
    }}
{headings}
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
    table = ""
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
