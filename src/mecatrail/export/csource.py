r"""The source ``NAME.c`` of a train's C code: the functions of ``NAME.h``.

The train's own mathematics -- the wheel rows' coefficients, ``G(q)``, the hitch closure --
is printed by SymPy's C printer from the derivation (:mod:`mecatrail.export.cmodel`,
:mod:`mecatrail.export.cprint`); the public functions around it are in
:mod:`mecatrail.export.cfunctions`; the rest is the same for every train and written once in
:mod:`mecatrail.export.cgeneric`: the least-squares fit, the SE(2) exponential and its
inverse, the Runge-Kutta step. Each function mirrors the Python it stands for operation by
operation (``mt.wheel_rates``, ``mt.twist``, the ``rhs`` of ``simulate``, one interval of
``mecatrail odometry``), so both give the same doubles up to rounding.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import sympy as sp

from mecatrail.export.cfunctions import odometry_functions, public_functions
from mecatrail.export.cgeneric import GENERIC, RELATIVE, lstsq
from mecatrail.export.cheader import ERRORS
from mecatrail.export.cmodel import CBody, CModel
from mecatrail.export.cprint import c_block, c_block_split, c_identifier, c_number


def _local(prefix: str, name: object) -> str:
    return f"{prefix}_{c_identifier(str(name))}"


def _unpack(
    symbols: Sequence[sp.Symbol],
    array: str,
    prefix: str,
    used: set[sp.Symbol],
    units: Sequence[str],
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


def _not_all_finite(values: Sequence[str]) -> str:
    """C test that one of ``values`` is infinite or NaN: the sum of ``0.0 * v`` is 0 when all
    are finite, NaN otherwise (one comparison, no branch per value)."""
    return f"!({' + '.join(f'0.0 * {v}' for v in values)} == 0.0)" if values else "0"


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
    out += _rows_store(body, printed, P)
    return "\n".join([*out, "}"])


def _rows_store(body: CBody, printed: Sequence[str], P: str) -> list[str]:
    """``a[j][i] = ...; c[j] = ...;`` of a body's rows printed (the ``A`` entries row by
    row, then ``c``), their test and the return."""
    n = len(body.labels)
    out = []
    for j in range(n):
        out += [f"    a[{j}][{i}] = {printed[3 * j + i]};" for i in range(3)]
    out += [f"    c[{j}] = {printed[3 * n + j]};" for j in range(n)]
    values = [f"a[{j}][{i}]" for j in range(n) for i in range(3)] + [f"c[{j}]" for j in range(n)]
    checks = [_not_all_finite(values)] + [f"c[{j}] == 0.0" for j in body.rolling]
    out.append(f"    if ({' || '.join(checks)}) return {P}_ERR_PARAMS;")
    out.append(f"    return {P}_OK;")
    return out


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
    trig = _state_trig(zs) if prepared else {}
    entries = [
        (i, j, sp.sympify(e).xreplace(trig))
        for i, row in enumerate(G)
        for j, e in enumerate(row)
        if e != 0
    ]
    exprs = [e for _, _, e in entries]
    used = _free(exprs) | {inputs[j] for _, j, _ in entries}
    names = _names(model)
    names.update({u: _local("u", u) for u in inputs})
    names.update({t: str(t) for t in trig.values()})
    units = [model.units[k] for k in state]
    prep: list[str] = []
    if prepared:
        prep, reads, lines, printed, n_c = _prepared(model, name, exprs, names, P)
        head = (
            f"static void {name}(const {P}_params *p, const double c[{n_c}], "
            f"const double z[{len(state)}], const double sz[{len(state)}], "
            f"const double cz[{len(state)}], "
        )
    else:
        lines, printed = c_block(exprs, names, "g")
        head = f"static void {name}(const {P}_params *p, const double z[{len(state)}], "
        reads = _params(model, used)
    body = [
        *prep,
        f"/* {comment} */",
        head + f"const double u[{len(inputs)}], double out[{len(state)}])",
        "{",
        *reads,
        *_unpack(zs, "z", "q", used, units),
        *_trig_unpack(zs, trig, used),
        *(
            f"    const double {_local('u', s)} = u[{k}]; /* {s} */"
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
        terms[i].append(f"({e})*{_local('u', inputs[j])}")
    body += [f"    out[{i}] = {' + '.join(t) if t else '0.0'};" for i, t in terms.items()]
    return "\n".join([*body, "}"])


def _prepared(
    model: CModel, name: str, exprs: Sequence[sp.Expr], names: dict[sp.Symbol, str], P: str
) -> tuple[list[str], list[str], list[str], list[str], int]:
    """``exprs`` printed with their subexpressions of the parameters alone split off into
    ``name_prep(p, a, c, g)``, which also writes the lead body's rows ``a``, ``c`` (as
    ``rows_0``, from the same subexpressions: the parameters' sines once per step):
    ``(prep function, reads of p and g, lines, printed, size of g)``."""
    parameters = {s for s, _, _ in model.parameters}
    lead = model.lead
    n = len(lead.labels)
    rows = [e for row in lead.A for e in row] + list(lead.c)
    constants, lines, printed, _, _ = c_block_split([*exprs, *rows], names, "g", parameters)
    printed, rows_printed = printed[: len(exprs)], printed[len(exprs) :]
    used_text = " ".join([*lines, *printed])  # what the rates read of the constants

    def used(name: str) -> bool:
        return re.search(rf"\b{name}\b", used_text) is not None

    needed = {x for x, _ in constants if used(x)}
    n_c = max(1, len(needed))
    slots = {n: k for k, n in enumerate(x for x, _ in constants if x in needed)}
    text = " ".join([*(t for _, t in constants), *rows_printed])
    const_used = {s for s in parameters if re.search(rf"\b{_local('p', s)}\b", text)}
    prep = [
        f"/* The parameters' part of {name} (g) and the lead body's rows (a, c; as rows_0),",
        "   computed once per step. */",
        f"enum {{ {name}_nc = {n_c} }};",
        f"static int {name}_prep(const {P}_params *p, double a[{n}][3], double c[{n}], "
        f"double g[{n_c}])",
        "{",
        *_params(model, const_used),
        *(f"    const double {x} = {t};" for x, t in constants),
        *(f"    g[{k}] = {x};" for x, k in slots.items()),
        *([] if slots else ["    g[0] = 0.0;"]),
        *_rows_store(lead, rows_printed, P),
        "}",
        "",
    ]
    reads = _params(model, {s for s in parameters if used(_local("p", s))})
    reads += [f"    const double {x} = c[{k}];" for x, k in slots.items()]
    if not slots:
        reads.append("    (void)c;")
    return prep, reads, lines, printed, n_c


def _polynomial_rates(model: CModel, P: str, comment: str) -> str | None:
    """The odometry's rates as polynomials in the sines and cosines of the integrated
    coordinates, ``out_i = sum_m k_m prod sin(z)^a cos(z)^b``, their coefficients ``k_m``
    (functions of the parameters and the inputs alone) computed once per step by
    ``odo_coef(p, c, u, k)``, so that each Runge-Kutta stage (``odo_rhs``) evaluates only
    the polynomial. ``None`` where a row is no such polynomial (a coefficient depends on a
    coordinate): then ``odo_rhs`` evaluates ``G(z) u`` whole."""
    q = model.coordinates
    state, inputs = model.odometry_state, model.odometry_inputs
    zs = [q[k] for k in state]
    trig = _state_trig(zs)
    gens = list(trig.values())
    allowed = {s for s, _, _ in model.parameters} | set(inputs)
    rows = []
    for row in model.odometry_G:
        products = zip(row, inputs, strict=True)
        total = sp.Add(*(sp.sympify(e).xreplace(trig) * u for e, u in products))
        try:
            poly = sp.Poly(total, *gens)
        except sp.PolynomialError:
            return None
        terms = poly.terms()
        if any(not sp.sympify(c).free_symbols <= allowed for _, c in terms):
            return None
        rows.append(terms)
    coefficients = [c for terms in rows for _, c in terms]
    names = _names(model)
    names.update({u: _local("u", u) for u in inputs})
    prep, reads, lines, printed, n_c = _prepared(model, "odo_rhs", coefficients, names, P)
    n_k = max(1, len(coefficients))
    used = _free(coefficients)
    coef = [
        "/* The coefficients k of the rates' polynomials below, from the parameters and the",
        "   inputs u (once per step). */",
        f"enum {{ odo_rhs_nk = {n_k} }};",
        f"static void odo_coef(const {P}_params *p, const double c[{n_c}], "
        f"const double u[{len(inputs)}], double k[{n_k}])",
        "{",
        *reads,
        *(
            f"    const double {_local('u', s)} = u[{j}]; /* {s} */"
            for j, s in enumerate(inputs)
            if s in used
        ),
        *lines,
        *(f"    k[{m}] = {e};" for m, e in enumerate(printed)),
        *([] if coefficients else ["    k[0] = 0.0;"]),
        *([] if set(inputs) & used else ["    (void)u;"]),
        "}",
        "",
    ]
    out, m, powers = [], 0, set()
    for i, terms in enumerate(rows):
        parts = []
        for monomial, _ in terms:
            factors = [f"k[{m}]"]
            for g, n in zip(gens, monomial, strict=True):
                factors += [str(g)] * n
                if n:
                    powers.add(g)
            parts.append("*".join(factors))
            m += 1
        out.append(f"    out[{i}] = {' + '.join(parts) or '0.0'};")
    unpack = [
        f"    const double {trig[f(z)]} = {array}[{k}]; /* {f.__name__}({z}) */"
        for k, z in enumerate(zs)
        for array, f in (("sz", sp.sin), ("cz", sp.cos))
        if trig[f(z)] in powers
    ]
    K = len(zs)
    rhs = [
        f"/* {comment}: sum_m k_m sin(z)^a cos(z)^b. */",
        f"static void odo_rhs(const {P}_params *p, const double c[{n_c}], const double z[{K}], "
        f"const double sz[{K}], const double cz[{K}], const double k[{n_k}], double out[{K}])",
        "{",
        *unpack,
        "    (void)p; (void)c; (void)z;",
        *([] if any(str(g).startswith("zsin") for g in powers) else ["    (void)sz;"]),
        *([] if any(str(g).startswith("zcos") for g in powers) else ["    (void)cz;"]),
        *out,
        "}",
    ]
    return "\n".join([*prep, *coef, *rhs])


def _state_trig(zs: Sequence[sp.Symbol]) -> dict[sp.Expr, sp.Symbol]:
    """``sin(z_k)``, ``cos(z_k)`` of each integrated coordinate as the symbols ``s_k``,
    ``c_k``: the Runge-Kutta stages pass them in (``sz``, ``cz``), each computed from the
    step's first by the angle addition rather than by libm."""
    trig: dict[sp.Expr, sp.Symbol] = {}
    for k, z in enumerate(zs):
        trig[sp.sin(z)] = sp.Symbol(f"zsin_{k}")
        trig[sp.cos(z)] = sp.Symbol(f"zcos_{k}")
    return trig


def _trig_unpack(
    zs: Sequence[sp.Symbol], trig: dict[sp.Expr, sp.Symbol], used: set[sp.Symbol]
) -> list[str]:
    return [
        f"    const double {trig[f(z)]} = {array}[{k}]; /* {f.__name__}({z}) */"
        for k, z in enumerate(zs)
        for array, f in (("sz", sp.sin), ("cz", sp.cos))
        if f(z) in trig and trig[f(z)] in used
    ]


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
    used = _free(exprs)
    names = _names(model)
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
        *_params(model, used),
        *_unpack(q, "q", "q", used, model.units),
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
    if integrate:
        comment = (
            "G(q) u of the hitch angles and what their rows depend on, u the lead "
            "body's velocities (mecatrail odometry)"
        )
        m = len(model.odometry_inputs)
        parts.append(
            _polynomial_rates(model, P, comment)
            or _rates_function(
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
    parts.append(odometry_functions(model, P, integrate))
    return "\n\n".join(parts) + "\n"


def _defaults(model: CModel, P: str) -> str:
    lines = [f"    p->{s} = {c_number(v)}; /* [{unit}] */" for s, v, unit in model.parameters]
    checks = _not_all_finite([f"p->{s}" for s, _, _ in model.parameters])
    return (
        f"void {P}_default_params({P}_params *p)\n{{\n    if (!p) return;\n"
        + "\n".join(lines)
        + "\n}\n\n/* Whether every parameter is finite. */\n"
        + f"static int params_ok(const {P}_params *p)\n{{\n    return !({checks});\n}}"
    )


def _errors(P: str) -> str:
    cases = "\n".join(
        f'    case {P}_{name}: return "{text.replace("NAME", P)}";' for name, text in ERRORS
    )
    return (
        f"const char *{P}_error_text(int code)\n{{\n    switch (code) {{\n{cases}\n"
        '    default: return "unknown error code";\n    }\n}'
    )
