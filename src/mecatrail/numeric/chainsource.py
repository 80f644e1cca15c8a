r"""Numeric code of ``G(q)`` generated from the recursive form of a train
(:class:`~mecatrail.analysis.chain.Chain`): :math:`O(N)` statements for :math:`N` carts.

The same two functions as :func:`mecatrail.numeric.evaluate.generate_source`::

    G(q, p, out)        # out[i, j] = G_ij(q; p)
    rhs(q, u, p, out)   # out[i] = sum_j G_ij(q; p) u_j

printed from :meth:`Chain.program <mecatrail.analysis.chain.Chain.program>`: per body the
cosine and sine of its heading from those of the body in front (the addition theorem), its
twist and wheel rates from the twist in front (its link, common subexpressions eliminated
within the link), then every rate. Nothing is expanded into the lead's inputs: each cart
adds a bounded number of statements. ``G`` runs the program once per input with that input
1 and the others 0.
"""

from __future__ import annotations

from mecatrail.analysis.chain import Chain
from mecatrail.numeric.printer import Printer, cse_lines, free, unpack


def generate_chain_source(chain: Chain) -> str:
    """Python source of ``G(q, p, out)`` and ``rhs(q, u, p, out)`` for ``chain``."""
    c = chain.constraints
    q, p, u = c.coordinates, c.parameter_symbols, chain.independent
    blocks, rates = chain.program()
    body: list[str] = []
    for k, block in enumerate(blocks):
        lines, printed = cse_lines([e for _, e in block], f"_x{k}_")
        body += lines + [f"    {w} = {e}" for (w, _), e in zip(block, printed, strict=True)]
    printer = Printer()
    outputs = [printer.doprint(r) for r in rates]
    used = free([e for block in blocks for _, e in block] + list(rates))
    header = unpack(q, "q", used) + unpack(p, "p", used)

    g_lines = ["def G(q, p, out):", *header]
    for j in range(len(u)):
        g_lines += [f"    {w} = {float(i == j)!r}" for i, w in enumerate(u)]
        g_lines += body
        g_lines += [f"    out[{i}, {j}] = {e}" for i, e in enumerate(outputs)]
    r_lines = ["def rhs(q, u, p, out):", *header, *unpack(u, "u", set(u)), *body]
    r_lines += [f"    out[{i}] = {e}" for i, e in enumerate(outputs)]
    return "\n".join(g_lines) + "\n\n\n" + "\n".join(r_lines) + "\n"


def statements(chain: Chain) -> int:
    """The number of statements of ``rhs`` (for the benchmarks: :math:`O(N)`)."""
    return sum(1 for line in generate_chain_source(chain).split("def rhs")[1].splitlines())


__all__ = ["generate_chain_source", "statements"]
