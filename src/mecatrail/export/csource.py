r"""The source ``NAME.c`` of a train's C code: the functions of ``NAME.h``.

The train's own mathematics -- the wheel rows' coefficients, ``G(q)``, the hitch closure --
is printed by SymPy's C printer from the derivation (:mod:`mecatrail.export.cmodel`,
:mod:`mecatrail.export.cprint`); the rest is the same for every train and written once in
:mod:`mecatrail.export.cgeneric`: the least-squares fit, the SE(2) exponential and its
inverse, the Runge-Kutta step. Each function mirrors the Python it stands for operation by
operation (``mt.wheel_rates``, ``mt.twist``, the ``rhs`` of ``simulate``, one interval of
``mecatrail odometry``), so both give the same doubles up to rounding.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from mecatrail.export.cgeneric import GENERIC, ODOMETRY, RELATIVE
from mecatrail.export.cheader import ERRORS
from mecatrail.export.cmodel import CModel, input_kind
from mecatrail.export.cprint import c_block, c_identifier, c_number


def _local(prefix: str, name: object) -> str:
    return f"{prefix}_{c_identifier(str(name))}"


def _unpack(
    symbols: Sequence[sp.Symbol], array: str, prefix: str, used: set[sp.Symbol], units: Sequence[str]
) -> list[str]:
    return [
        f"    const double {_local(prefix, s)} = {array}[{k}]; /* {s} [{units[k]}] */"
        for k, s in enumerate(symbols)
        if s in used
    ]


def _params(model: CModel, used: set[sp.Symbol]) -> list[str]:
    lines = [
        f"    const double {_local('p', s)} = p->{s}; /* [{unit}] */"
        for s, _, unit in model.parameters
        if s in used
    ]
    return lines or ["    (void)p;"]


def _names(model: CModel) -> dict[sp.Symbol, str]:
    names = {s: _local("p", s) for s, _, _ in model.parameters}
    names.update({s: _local("q", s) for s in model.coordinates})
    return names


def _free(exprs: Sequence[sp.Expr]) -> set[sp.Symbol]:
    return set().union(*(sp.sympify(e).free_symbols for e in exprs)) if exprs else set()


def _rows_function(model: CModel, k: int, P: str) -> str:
    """``rows_k(p, a, c)``: body ``k``'s row coefficients from the parameters."""
    body = model.bodies[k]
    n = len(body.labels)
    exprs = [e for row in body.A for e in row] + list(body.c)
    lines, printed = c_block(exprs, _names(model), "t")
    out = [
        f"/* Wheel rows of body {body.name}: a_i . (V_xi, V_eta, Omega) + c_i phi_i_dot = 0",
        "   (eq. 9 rolling along the roller axis; eq. 15 no lateral slip, c_i = 0), their",
        "   coefficients from the parameters [a: 1, 1, m; c: m]. Rows: "
        + ", ".join(body.labels) + ". */",
        f"static int rows_{k}(const {P}_params *p, double a[{n}][3], double c[{n}])",
        "{",
        *_params(model, _free(exprs)),
        *lines,
    ]
    for j in range(n):
        out += [f"    a[{j}][{i}] = {printed[3 * j + i]};" for i in range(3)]
    out += [f"    c[{j}] = {printed[3 * n + j]};" for j in range(n)]
    checks = [f"!isfinite(a[{j}][{i}])" for j in range(n) for i in range(3)]
    checks += [f"!isfinite(c[{j}])" for j in range(n)]
    checks += [f"c[{j}] == 0.0" for j in body.rolling]
    out.append(f"    if ({' || '.join(checks)}) return {P}_ERR_PARAMS;")
    out += [f"    return {P}_OK;", "}"]
    return "\n".join(out)


def _rates_function(
    model: CModel, name: str, state: Sequence[int], G: Sequence[Sequence[sp.Expr]],
    inputs: Sequence[sp.Symbol], P: str, comment: str,
) -> str:  # fmt: skip
    """``name(p, z, u, out)``: ``out_i = sum_j G_ij(z) u_j`` over the coordinates ``state``
    (each row printed as ``simulate``'s ``rhs`` prints it: ``(G_i0)*u0 + (G_i1)*u1``)."""
    q = model.coordinates
    entries = [(i, j, e) for i, row in enumerate(G) for j, e in enumerate(row) if e != 0]
    exprs = [e for _, _, e in entries]
    used = _free(exprs) | {inputs[j] for _, j, _ in entries}
    names = _names(model)
    names.update({u: _local("u", u) for u in inputs})
    lines, printed = c_block(exprs, names, "g")
    zs = [q[k] for k in state]
    units = [model.units[k] for k in state]
    body = [
        f"/* {comment} */",
        f"static void {name}(const {P}_params *p, const double z[{len(state)}], "
        f"const double u[{len(inputs)}], double out[{len(state)}])",
        "{",
        *_params(model, used),
        *_unpack(zs, "z", "q", used, units),
        *(
            f"    const double {_local('u', s)} = u[{k}]; /* {s} */"
            for k, s in enumerate(inputs)
            if s in used
        ),
        *lines,
    ]
    if not set(zs) & used:
        body.append("    (void)z;")
    if not set(inputs) & used:
        body.append("    (void)u;")
    terms: dict[int, list[str]] = {i: [] for i in range(len(state))}
    for (i, j, _), e in zip(entries, printed, strict=True):
        terms[i].append(f"({e})*{_local('u', inputs[j])}")
    body += [f"    out[{i}] = {' + '.join(t) if t else '0.0'};" for i, t in terms.items()]
    return "\n".join([*body, "}"])


def _closure_function(model: CModel, P: str) -> str:
    """``close(p, q)``: the trailers' positions in ``q`` from the hitch closure."""
    exprs = [e for _, e in model.closure]
    used = _free(exprs)
    lines, printed = c_block(exprs, _names(model), "h")
    q = model.coordinates
    body = [
        "/* The trailers' positions from the hitch closure (eq. 23):",
        "   OS = OC - b_C e(psi) - b_S e(chi), front to back [m]. */",
        f"static void close_q(const {P}_params *p, double q[{P}_N_COORDS])",
        "{",
        *_params(model, used),
        *_unpack(q, "q", "q", used, model.units),
        *lines,
        *(f"    q[{k}] = {e}; /* {q[k]} [m] */" for (k, _), e in zip(model.closure, printed)),
    ]
    if not model.closure:
        body.append("    (void)q;")
    return "\n".join([*body, "}"])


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
        lines.append(f"    u[{k}] = {value}; /* {u} */")
    return lines


def source(model: CModel, prefix: str, version: str) -> str:
    """The text of ``NAME.c``."""
    P = prefix
    lead = model.lead
    q = model.coordinates
    n_rows = len(lead.labels)
    parts = [
        f"/* {P}.c -- the kinematics of train '{model.name}', generated by mecatrail "
        f"{version}\n   from its derivation (do not edit). See {P}.h. */",
        f'#include "{P}.h"\n\n#include <math.h>\n#include <stddef.h>',
        _defaults(model, P),
        _errors(P),
        GENERIC.replace("@P@", P).replace("@R@", str(n_rows)),
    ]
    if len(model.bodies) > 1:
        parts.append(RELATIVE)
    parts += [_rows_function(model, k, P) for k in range(len(model.bodies))]
    parts.append(
        _rates_function(
            model, "rhs", range(len(q)), [list(model.G.row(i)) for i in range(len(q))],
            model.inputs, P, "q_dot = G(q) u for simulate's independent velocities",
        )
    )  # fmt: skip
    parts.append(_closure_function(model, P))
    integrate = bool(model.odometry_state)
    if integrate:
        parts.append(
            _rates_function(
                model, "odo_rhs", model.odometry_state, model.odometry_G,
                model.odometry_inputs, P,
                "G(q) u of the hitch angles and what their rows depend on, u the lead "
                "body's velocities (mecatrail odometry)",
            )
        )  # fmt: skip
    parts.append(_public(model, P))
    parts.append(_odometry(model, P, integrate))
    return "\n\n".join(parts) + "\n"


def _defaults(model: CModel, P: str) -> str:
    lines = [f"    p->{s} = {c_number(v)}; /* [{unit}] */" for s, v, unit in model.parameters]
    checks = " || ".join(f"!isfinite(p->{s})" for s, _, _ in model.parameters) or "0"
    return (
        f"void {P}_default_params({P}_params *p)\n{{\n    if (!p) return;\n"
        + "\n".join(lines)
        + f"\n}}\n\n/* Whether every parameter is finite. */\nstatic int params_ok(const {P}_params *p)"
        + f"\n{{\n    return !({checks});\n}}"
    )


def _errors(P: str) -> str:
    cases = "\n".join(
        f'    case {P}_{name}: return "{text.replace("NAME", P)}";' for name, text in ERRORS
    )
    return (
        f"const char *{P}_error_text(int code)\n{{\n    switch (code) {{\n{cases}\n"
        '    default: return "unknown error code";\n    }\n}'
    )


def _public(model: CModel, P: str) -> str:
    lead = model.lead
    n = len(lead.labels)
    lateral = ", ".join(str(j) for j in lead.lateral)
    rolling = ", ".join(str(j) for j in lead.rolling)
    wheel = ", ".join(str(w) for w in lead.wheel_of_row)
    return f"""/* The lead body's rows: which are no-lateral-slip rows, which roll, each row's wheel. */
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
    double b[{n}], x[3];
    int j, err = rows_0(p, a, c);
    if (err) return err;
    for (j = 0; j < {n}; ++j) b[j] = -(rates[lead_wheel[j]] * c[j]);
    if (isnan(omega)) {{
        err = lstsq({n}, 3, a, b, x);
        if (err) return err;
        nu[0] = x[0]; nu[1] = x[1]; nu[2] = x[2];
    }} else {{
        double bw[{n}];
        for (j = 0; j < {n}; ++j) bw[j] = b[j] - omega * a[j][2];
        err = lstsq({n}, 2, a, bw, x);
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


def _odometry(model: CModel, P: str, integrate: bool) -> str:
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
        hitch_block = f"""        double z[{k}], u[{m}], wr[{P}_N_WHEELS];
        const double cm = cos(theta0 + 0.5 * nu[2] * dt), sm = sin(theta0 + 0.5 * nu[2] * dt);
        rolling_rates(a, c, nu, wr);
{chr(10).join(_inputs_code(model))}
        (void)cm; (void)sm; (void)wr;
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
        rolling = "\n".join(
            f"        qn[{body.wheels[body.wheel_of_row[j]]}] = q[{body.wheels[body.wheel_of_row[j]]}]"
            f" + (-(a[{j}][0] * d[0] + a[{j}][1] * d[1] + a[{j}][2] * d[2]) / c[{j}]);"
            for j in body.rolling
        )
        trailers.append(f"""    {{ /* trailer {body.name}: its constant-twist increment d = log(pose_k^-1 pose_k+1),
         then its wheels' increments -a_i . d / c_i [rad] */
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
    double qn[{P}_N_COORDS], va, vb, lx, ly;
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
    qn[{lead.position[0]}] = q[{lead.position[0]}] + (cos(theta0) * lx - sin(theta0) * ly);
    qn[{lead.position[1]}] = q[{lead.position[1]}] + (sin(theta0) * lx + cos(theta0) * ly);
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
    table = f"/* Index in q of each lead wheel. */\nstatic const int lead_wheels_q[{P}_N_WHEELS] = {{{wheels_q}}};\n"
    if model.hitches:
        core += f"""

int {P}_odometry_step_hitched(const {P}_params *p, const double q[{P}_N_COORDS],
                              const double dphi[{P}_N_WHEELS], double dt, double gyro_dpsi{hitched_arg},
                              double q_out[{P}_N_COORDS])
{{
    if (!{hitched_use}) return {P}_ERR_INPUT;
    return odometry_core(p, q, dphi, dt, gyro_dpsi, {hitched_use}, q_out);
}}"""
    return table + core
