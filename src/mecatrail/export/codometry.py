r"""The right-hand side of the odometry's Runge-Kutta step in C: the rates of the hitch
angles (and what their rows depend on) for the lead body's velocities, printed from the
derivation (:attr:`~mecatrail.export.cmodel.CModel.odometry_G`).

* ``odo_rhs_prep(p, a, c, g)``: the subexpressions of the parameters alone, once per step,
  with the lead body's rows (the parameters' sines computed once).
* ``odo_coef(p, g, u, k)``: where each rate is a polynomial in the sines and cosines of the
  integrated coordinates, its coefficients from the inputs ``u``, once per step.
* ``odo_rhs(p, g, z, sz, cz, k, out)``: the rates at one stage, from the sines and cosines of
  ``z`` (computed by the angle addition, :mod:`mecatrail.export.cgeneric`).
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import sympy as sp

from mecatrail.export.cmodel import CModel
from mecatrail.export.cparts import c_names, free, local, param_reads, rows_store
from mecatrail.export.cprint import c_block, c_block_split


def prep_split(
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
    normal = normal_equations(lead.A)
    constants, lines, printed, _, _ = c_block_split(
        [*exprs, *rows, *normal], names, "g", parameters
    )
    printed, rows_printed, normal_printed = (
        printed[: len(exprs)],
        printed[len(exprs) : len(exprs) + len(rows)],
        printed[len(exprs) + len(rows) :],
    )
    used_text = " ".join([*lines, *printed])  # what the rates read of the constants

    def used(name: str) -> bool:
        return re.search(rf"\b{name}\b", used_text) is not None

    needed = {x for x, _ in constants if used(x)}
    n_c = max(1, len(needed))
    slots = {n: k for k, n in enumerate(x for x, _ in constants if x in needed)}
    text = " ".join([*(t for _, t in constants), *rows_printed, *normal_printed])
    const_used = {s for s in parameters if re.search(rf"\b{local('p', s)}\b", text)}
    prep = [
        f"/* The parameters' part of {name} (g) and the lead body's rows (a, c; as rows_0),",
        "   computed once per step; ls: the normal equations of the lead's rows for",
        "   fit_normal (their terms summed and cancelled in the derivation, not per step). */",
        f"enum {{ {name}_nc = {n_c}, odo_ls_n = {len(normal)} }};",
        f"static int {name}_prep(const {P}_params *p, double a[{n}][3], double c[{n}], "
        f"double g[{n_c}], double ls[{len(normal)}])",
        "{",
        *param_reads(model, const_used),
        *(f"    const double {x} = {t};" for x, t in constants),
        *(f"    g[{k}] = {x};" for x, k in slots.items()),
        *([] if slots else ["    g[0] = 0.0;"]),
        *(f"    ls[{k}] = {t};" for k, t in enumerate(normal_printed)),
        *rows_store(lead, rows_printed, P),
        "}",
        "",
    ]
    reads = param_reads(model, {s for s in parameters if used(local("p", s))})
    reads += [f"    const double {x} = c[{k}];" for x, k in slots.items()]
    if not slots:
        reads.append("    (void)c;")
    return prep, reads, lines, printed, n_c


def normal_equations(A: Sequence[Sequence[sp.Expr]]) -> list[sp.Expr]:
    """The least-squares solution's pieces for the lead's rows ``A`` (``R x 3``), for the first
    3 and the first 2 columns: ``M = adj(G) A^T`` (``n x R``, row by row), ``det(G)`` and
    ``prod_j G_jj``, ``G = A^T A`` (so that ``x = M b / det(G)``; rank < n where
    ``det(G) <= 1e-12 prod_j G_jj``, as ``lstsq``). ``G``'s entries are summed here, so the
    terms the rows' symmetry cancels are not computed in C."""
    out: list[sp.Expr] = []
    R = len(A)
    for n in (3, 2):
        g = [[sp.Add(*(A[k][i] * A[k][j] for k in range(R))) for j in range(n)] for i in range(n)]
        if n == 3:
            a00 = g[1][1] * g[2][2] - g[1][2] * g[1][2]
            a01 = g[0][2] * g[1][2] - g[0][1] * g[2][2]
            a02 = g[0][1] * g[1][2] - g[0][2] * g[1][1]
            a11 = g[0][0] * g[2][2] - g[0][2] * g[0][2]
            a12 = g[0][1] * g[0][2] - g[0][0] * g[1][2]
            a22 = g[0][0] * g[1][1] - g[0][1] * g[0][1]
            adj = [[a00, a01, a02], [a01, a11, a12], [a02, a12, a22]]
            det = g[0][0] * adj[0][0] + g[0][1] * adj[0][1] + g[0][2] * adj[0][2]
        else:
            adj = [[g[1][1], -g[0][1]], [-g[0][1], g[0][0]]]
            det = g[0][0] * g[1][1] - g[0][1] * g[0][1]
        for i in range(n):
            out += [sp.Add(*(adj[i][j] * A[k][j] for j in range(n))) for k in range(R)]
        out += [det, sp.Mul(*(g[j][j] for j in range(n)))]
    return out


def polynomial_rates(model: CModel, P: str, comment: str) -> tuple[str, bool] | None:
    """The odometry's rates as polynomials in the sines and cosines of the integrated
    coordinates, ``out_i = sum_m k_m prod sin(z)^a cos(z)^b``, their coefficients ``k_m``
    (functions of the parameters and the inputs alone) computed once per step by
    ``odo_coef(p, c, u, k)``, so that each Runge-Kutta stage (``odo_rhs``) evaluates only
    the polynomial. ``None`` where a row is no such polynomial (a coefficient depends on a
    coordinate): then ``odo_rhs`` evaluates ``G(z) u`` whole.

    With the text, whether the stages' form (:func:`_stages`) is written too."""
    q = model.coordinates
    state, inputs = model.odometry_state, model.odometry_inputs
    zs = [q[k] for k in state]
    trig = state_trig(zs)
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
    names = c_names(model)
    names.update({u: local("u", u) for u in inputs})
    prep, reads, lines, printed, n_c = prep_split(model, "odo_rhs", coefficients, names, P)
    n_k = max(1, len(coefficients))
    used = free(coefficients)
    coef = [
        "/* The coefficients k of the rates' polynomials below, from the parameters and the",
        "   inputs u (once per step). */",
        f"enum {{ odo_rhs_nk = {n_k} }};",
        f"static void odo_coef(const {P}_params *p, const double c[{n_c}], "
        f"const double u[{len(inputs)}], double k[{n_k}])",
        "{",
        *reads,
        *(
            f"    const double {local('u', s)} = u[{j}]; /* {s} */"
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
    stages = _stages(rows, gens, K, n_k)
    if stages:  # the stages replace odo_rhs
        return "\n".join([*prep, *coef[:-1], *stages]), True
    return "\n".join([*prep, *coef, *rhs]), False


def _stages(
    rows: list[list[tuple[tuple[int, ...], sp.Expr]]], gens: list[sp.Symbol], K: int, n_k: int
) -> list[str]:
    """The rates at ``z0 + e`` (a Runge-Kutta stage) as polynomials in ``sin(e)``, ``cos(e)``:
    the angle addition ``sin(z0 + e) = sin(z0) cos(e) + cos(z0) sin(e)``,
    ``cos(z0 + e) = cos(z0) cos(e) - sin(z0) sin(e)`` put into the rates' polynomials, their
    coefficients ``w`` from ``k`` and the sines and cosines of ``z0`` once per step
    (``odo_stage_coef``), so that a stage (``odo_stage``) needs neither libm nor the
    addition. Empty where that would make the polynomials longer than the rates' by more
    than one term per coordinate (several hitches: their products multiply the terms)."""
    S = [sp.Symbol(f"zsin_{j}") for j in range(K)]
    C = [sp.Symbol(f"zcos_{j}") for j in range(K)]
    se = [sp.Symbol(f"se_{j}") for j in range(K)]
    ce = [sp.Symbol(f"ce_{j}") for j in range(K)]
    ks = [sp.Symbol(f"k_{m}") for m in range(n_k)]
    added = {}
    for j in range(K):
        added[gens[2 * j]] = S[j] * ce[j] + C[j] * se[j]
        added[gens[2 * j + 1]] = C[j] * ce[j] - S[j] * se[j]
    stage_gens = [g for j in range(K) for g in (se[j], ce[j])]
    polys, m = [], 0
    for terms in rows:
        total = sp.Integer(0)
        for monomial, _ in terms:
            term = ks[m]
            for g, n in zip(gens, monomial, strict=True):
                term *= added[g] ** n
            total += term
            m += 1
        polys.append(sp.Poly(sp.expand(total), *stage_gens).terms())
    if sum(map(len, polys)) > sum(map(len, rows)) + K:
        return []
    coefficients = [c for terms in polys for _, c in terms]
    names = {x: str(x) for x in [*S, *C, *ks]}
    lines, printed = c_block(coefficients, names, "w")
    used = free(coefficients)
    n_w = max(1, len(coefficients))
    reads = [f"    const double {x} = k[{m}];" for m, x in enumerate(ks) if x in used]
    reads += [f"    const double {x} = sz[{j}];" for j, x in enumerate(S) if x in used]
    reads += [f"    const double {x} = cz[{j}];" for j, x in enumerate(C) if x in used]
    coef = [
        "",
        "/* The rates at z0 + e (one Runge-Kutta stage) as polynomials in sin(e), cos(e):",
        "   their coefficients w from k and the sines and cosines of z0, once per step. */",
        f"enum {{ odo_stage_nw = {n_w} }};",
        f"static void odo_stage_coef(const double k[{n_k}], const double sz[{K}], "
        f"const double cz[{K}], double w[{n_w}])",
        "{",
        *reads,
        *lines,
        *(f"    w[{n}] = {e};" for n, e in enumerate(printed)),
        *([] if coefficients else ["    w[0] = 0.0;"]),
        "    (void)k; (void)sz; (void)cz;",
        "}",
    ]
    out, n, powers = [], 0, set()
    for i, terms in enumerate(polys):
        parts = []
        for monomial, _ in terms:
            factors = [f"w[{n}]"]
            for g, e in zip(stage_gens, monomial, strict=True):
                factors += [str(g)] * e
                if e:
                    powers.add(g)
            parts.append("*".join(factors))
            n += 1
        out.append(f"    out[{i}] = {' + '.join(parts) or '0.0'};")
    unpack = [
        f"    const double {x} = {array}[{j}];"
        for j in range(K)
        for array, x in (("se", se[j]), ("ce", ce[j]))
        if x in powers
    ]
    stage = [
        "",
        "/* The rates at one stage, from the sines and cosines of its increments e. */",
        f"static void odo_stage(const double w[{n_w}], const double se[{K}], "
        f"const double ce[{K}], double out[{K}])",
        "{",
        *unpack,
        "    (void)se; (void)ce;",
        *out,
        "}",
    ]
    return [*coef, *stage]


def state_trig(zs: Sequence[sp.Symbol]) -> dict[sp.Expr, sp.Symbol]:
    """``sin(z_k)``, ``cos(z_k)`` of each integrated coordinate as the symbols ``s_k``,
    ``c_k``: the Runge-Kutta stages pass them in (``sz``, ``cz``), each computed from the
    step's first by the angle addition rather than by libm."""
    trig: dict[sp.Expr, sp.Symbol] = {}
    for k, z in enumerate(zs):
        trig[sp.sin(z)] = sp.Symbol(f"zsin_{k}")
        trig[sp.cos(z)] = sp.Symbol(f"zcos_{k}")
    return trig


def trig_unpack(
    zs: Sequence[sp.Symbol], trig: dict[sp.Expr, sp.Symbol], used: set[sp.Symbol]
) -> list[str]:
    return [
        f"    const double {trig[f(z)]} = {array}[{k}]; /* {f.__name__}({z}) */"
        for k, z in enumerate(zs)
        for array, f in (("sz", sp.sin), ("cz", sp.cos))
        if f(z) in trig and trig[f(z)] in used
    ]
