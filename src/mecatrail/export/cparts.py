"""Pieces every generated C function of a train uses: the C names of its symbols, the reads
of the parameters and coordinates into locals, the finiteness test and the lead rows'
stores (:mod:`mecatrail.export.csource`, :mod:`mecatrail.export.codometry`)."""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from mecatrail.export.cmodel import CBody, CModel
from mecatrail.export.cprint import c_identifier


def local(prefix: str, name: object) -> str:
    return f"{prefix}_{c_identifier(str(name))}"


def unpack(
    symbols: Sequence[sp.Symbol],
    array: str,
    prefix: str,
    used: set[sp.Symbol],
    units: Sequence[str],
) -> list[str]:
    return [
        f"    const double {local(prefix, s)} = {array}[{k}]; /* {s} [{units[k]}] */"
        for k, s in enumerate(symbols)
        if s in used
    ]


def param_reads(model: CModel, used: set[sp.Symbol]) -> list[str]:
    lines = [
        f"    const double {local('p', s)} = p->{s}; /* [{unit}] */"
        for s, _, unit in model.parameters
        if s in used
    ]
    return lines or ["    (void)p;"]


def c_names(model: CModel) -> dict[sp.Symbol, str]:
    names = {s: local("p", s) for s, _, _ in model.parameters}
    names.update({s: local("q", s) for s in model.coordinates})
    return names


def free(exprs: Sequence[sp.Expr]) -> set[sp.Symbol]:
    return set().union(*(sp.sympify(e).free_symbols for e in exprs)) if exprs else set()


def not_all_finite(values: Sequence[str]) -> str:
    """C test that one of ``values`` is infinite or NaN: ``0.0 * v_1 * v_2 ...`` is 0 (or -0)
    when all are finite, NaN otherwise (one comparison, no branch per value)."""
    return f"!({' * '.join(['0.0', *values])} == 0.0)" if values else "0"


def rows_store(body: CBody, printed: Sequence[str], P: str) -> list[str]:
    """``a[j][i] = ...; c[j] = ...;`` of a body's rows printed (the ``A`` entries row by
    row, then ``c``), their test and the return."""
    n = len(body.labels)
    out = []
    for j in range(n):
        out += [f"    a[{j}][{i}] = {printed[3 * j + i]};" for i in range(3)]
    out += [f"    c[{j}] = {printed[3 * n + j]};" for j in range(n)]
    values = [f"a[{j}][{i}]" for j in range(n) for i in range(3)] + [f"c[{j}]" for j in range(n)]
    checks = [not_all_finite(values)] + [f"c[{j}] == 0.0" for j in body.rolling]
    out.append(f"    if ({' || '.join(checks)}) return {P}_ERR_PARAMS;")
    out.append(f"    return {P}_OK;")
    return out
