r"""The source ``NAME.c`` of a train's C code: the functions of ``NAME.h``.

The train's own mathematics -- the wheel rows' coefficients, ``G(q)``, the hitch closure --
is printed by SymPy's C printer from the derivation (:mod:`mecatrail.export.cmodel`,
:mod:`mecatrail.export.cprint`; the odometry's Runge-Kutta rates by
:mod:`mecatrail.export.codometry`); the public functions around it are in
:mod:`mecatrail.export.cfunctions`; the rest is the same for every train and written once in
:mod:`mecatrail.export.cgeneric`: the least-squares fit, the SE(2) exponential and its
inverse, the Runge-Kutta step. Each function mirrors the Python it stands for operation by
operation (``mt.wheel_rates``, ``mt.twist``, the ``rhs`` of ``simulate``, one interval of
``mecatrail odometry``), so both give the same doubles up to rounding.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from mecatrail.export.cfunctions import odometry_functions, public_functions
from mecatrail.export.cgeneric import GENERIC, RELATIVE, lstsq
from mecatrail.export.cheader import ERRORS
from mecatrail.export.cmodel import CModel
from mecatrail.export.codometry import polynomial_rates, prep_split, state_trig, trig_unpack
from mecatrail.export.cparts import (
    c_names,
    free,
    local,
    not_all_finite,
    param_reads,
    rows_store,
    unpack,
)
from mecatrail.export.cprint import c_block, c_number


def _rows_function(model: CModel, k: int, P: str) -> str:
    """``rows_k(p, a, c)``: body ``k``'s row coefficients from the parameters."""
    body = model.bodies[k]
    n = len(body.labels)
    exprs = [e for row in body.A for e in row] + list(body.c)
    lines, printed = c_block(exprs, c_names(model), "t")
    out = [
        f"/* Wheel rows of body {body.name}: a_i . (V_xi, V_eta, Omega) + c_i phi_i_dot = 0",
        "   (eq. 9 rolling along the roller axis; eq. 15 no lateral slip, c_i = 0), their",
        "   coefficients from the parameters [a: 1, 1, m; c: m]. Rows: "
        + ", ".join(body.labels) + ". */",
        f"static int rows_{k}(const {P}_params *p, double a[{n}][3], double c[{n}])",
        "{",
        *param_reads(model, free(exprs)),
        *lines,
    ]
    out += rows_store(body, printed, P)
    return "\n".join([*out, "}"])


def _rates_function(
    model: CModel, name: str, state: Sequence[int], G: Sequence[Sequence[sp.Expr]],
    inputs: Sequence[sp.Symbol], P: str, comment: str, prepared: bool = False,
) -> str:  # fmt: skip
    """``name(p, z, u, out)``: ``out_i = sum_j G_ij(z) u_j`` over the coordinates ``state``
    (each row printed as ``simulate``'s ``rhs`` prints it: ``(G_i0)*u0 + (G_i1)*u1``).

    ``prepared``: the subexpressions of the parameters alone are computed once by
    ``name_prep(p, c)`` and read from ``c`` by ``name(c, z, u, out)`` (the Runge-Kutta step
    evaluates the rates four times at the same parameters)."""
    q = model.coordinates
    zs = [q[k] for k in state]
    trig = state_trig(zs) if prepared else {}
    entries = [
        (i, j, sp.sympify(e).xreplace(trig))
        for i, row in enumerate(G)
        for j, e in enumerate(row)
        if e != 0
    ]
    exprs = [e for _, _, e in entries]
    used = free(exprs) | {inputs[j] for _, j, _ in entries}
    names = c_names(model)
    names.update({u: local("u", u) for u in inputs})
    names.update({t: str(t) for t in trig.values()})
    units = [model.units[k] for k in state]
    prep: list[str] = []
    if prepared:
        prep, reads, lines, printed, n_c = prep_split(model, name, exprs, names, P)
        head = (
            f"static void {name}(const {P}_params *p, const double c[{n_c}], "
            f"const double z[{len(state)}], const double sz[{len(state)}], "
            f"const double cz[{len(state)}], "
        )
    else:
        lines, printed = c_block(exprs, names, "g")
        head = f"static void {name}(const {P}_params *p, const double z[{len(state)}], "
        reads = param_reads(model, used)
    body = [
        *prep,
        f"/* {comment} */",
        head + f"const double u[{len(inputs)}], double out[{len(state)}])",
        "{",
        *reads,
        *unpack(zs, "z", "q", used, units),
        *trig_unpack(zs, trig, used),
        *(
            f"    const double {local('u', s)} = u[{k}]; /* {s} */"
            for k, s in enumerate(inputs)
            if s in used
        ),
        *lines,
    ]
    if not set(zs) & used:
        body.append("    (void)z;")
    if prepared:
        for array, f in (("sz", sp.sin), ("cz", sp.cos)):
            if not {trig[f(z)] for z in zs} & used:
                body.append(f"    (void){array};")
    if not set(inputs) & used:
        body.append("    (void)u;")
    terms: dict[int, list[str]] = {i: [] for i in range(len(state))}
    for (i, j, _), e in zip(entries, printed, strict=True):
        terms[i].append(f"({e})*{local('u', inputs[j])}")
    body += [f"    out[{i}] = {' + '.join(t) if t else '0.0'};" for i, t in terms.items()]
    return "\n".join([*body, "}"])


def headings(model: CModel) -> list[sp.Expr]:
    """Each body's heading: the lead's angle, then each trailer's, the one in front plus the
    hitch angle (``psi``, ``psi + alpha``, ...)."""
    q = model.coordinates
    out = [q[model.lead.angle]]
    for body in model.bodies[1:]:
        out.append(out[-1] + q[body.angle])
    return out


def _closure_function(model: CModel, P: str) -> str:
    """``close_q(p, q, hs, hc)``: the trailers' positions in ``q`` from the hitch closure,
    ``hs``, ``hc`` the sines and cosines of the bodies' headings (any other sine is computed
    here)."""
    trig: dict[sp.Expr, sp.Symbol] = {}
    for k, h in enumerate(headings(model)):
        trig[sp.sin(h)] = sp.Symbol(f"hsin_{k}")
        trig[sp.cos(h)] = sp.Symbol(f"hcos_{k}")
    exprs = [sp.sympify(e).xreplace(trig) for _, e in model.closure]
    used = free(exprs)
    names = c_names(model)
    names.update({t: str(t) for t in trig.values()})
    lines, printed = c_block(exprs, names, "h")
    q = model.coordinates
    nb = len(model.bodies)
    reads = [
        f"    const double {t} = {'hs' if str(t).startswith('hsin') else 'hc'}"
        f"[{str(t).rsplit('_', 1)[1]}]; /* {f} */"
        for f, t in trig.items()
        if t in used
    ]
    body = [
        "/* The trailers' positions from the hitch closure (eq. 23):",
        "   OS = OC - b_C e(psi) - b_S e(chi), front to back [m]; hs, hc: the sines and",
        "   cosines of the bodies' headings (psi, chi = psi + alpha, ...). */",
        f"static void close_q(const {P}_params *p, double q[{P}_N_COORDS], "
        f"const double hs[{nb}], const double hc[{nb}])",
        "{",
        *param_reads(model, used),
        *unpack(q, "q", "q", used, model.units),
        *reads,
        *lines,
        *(
            f"    q[{k}] = {e}; /* {q[k]} [m] */"
            for (k, _), e in zip(model.closure, printed, strict=True)
        ),
    ]
    if not model.closure:
        body.append("    (void)q;")
    if not any(str(t).startswith("hsin") for t in used):
        body.append("    (void)hs;")
    if not any(str(t).startswith("hcos") for t in used):
        body.append("    (void)hc;")
    return "\n".join([*body, "}"])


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
        GENERIC.replace("@LSTSQ@", lstsq(n_rows)).replace("@P@", P).replace("@R@", str(n_rows)),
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
    staged = False
    if integrate:
        comment = (
            "G(q) u of the hitch angles and what their rows depend on, u the lead "
            "body's velocities (mecatrail odometry)"
        )
        m = len(model.odometry_inputs)
        polynomial = polynomial_rates(model, P, comment)
        staged = polynomial is not None and polynomial[1]
        parts.append(
            polynomial[0] if polynomial is not None
            else _rates_function(
                model, "odo_rhs", model.odometry_state, model.odometry_G,
                model.odometry_inputs, P, comment, prepared=True,
            ) + f"""

/* The inputs u as odo_rhs reads them. */
enum {{ odo_rhs_nk = {m} }};
static void odo_coef(const {P}_params *p, const double c[odo_rhs_nc], const double u[{m}],
                     double k[{m}])
{{
    int j;
    (void)p; (void)c;
    for (j = 0; j < {m}; ++j) k[j] = u[j];
}}"""
        )  # fmt: skip
    parts.append(public_functions(model, P))
    parts.append(odometry_functions(model, P, integrate, staged))
    return "\n\n".join(parts) + "\n"


def _defaults(model: CModel, P: str) -> str:
    lines = [f"    p->{s} = {c_number(v)}; /* [{unit}] */" for s, v, unit in model.parameters]
    checks = not_all_finite([f"p->{s}" for s, _, _ in model.parameters])
    # every length positive, as the train's own check of its parameters (a negative wheel
    # radius would flip the wheel rates' signs without a word)
    lengths = "".join(f" && p->{s} > 0.0" for s, _, unit in model.parameters if unit == "m")
    return (
        f"void {P}_default_params({P}_params *p)\n{{\n    if (!p) return;\n"
        + "\n".join(lines)
        + "\n}\n\n/* Whether every parameter is finite and every length [m] positive. */\n"
        + f"static int params_ok(const {P}_params *p)\n{{\n    return !({checks}){lengths};\n}}"
    )


def _errors(P: str) -> str:
    cases = "\n".join(
        f'    case {P}_{name}: return "{text.replace("NAME", P)}";' for name, text in ERRORS
    )
    return (
        f"const char *{P}_error_text(int code)\n{{\n    switch (code) {{\n{cases}\n"
        '    default: return "unknown error code";\n    }\n}'
    )
