r"""Kernel source for the compiled fast path of a long train, from its recursive form.

The same functions and :class:`~mecatrail.numeric.kernel.KernelSource` as
:func:`~mecatrail.numeric.kernel.generate_kernel`, printed from the straight-line program
of the chain (:meth:`Chain.program <mecatrail.analysis.chain.Chain.program>`) instead of
the monomials of the expanded :math:`G`: per cart its link (its twist and wheel rates from
the twist in front, in its hitch angle), :math:`O(N)` statements per evaluation for
:math:`N` carts, compiled in time :math:`O(N)`. Nothing is expanded: the sines and cosines
of the angle sums that make the monomials of a long train explode never appear.

Reduced integration (``reduce=True``), from the chain's own structure, with constant
inputs:

* the lead's link depends on no coordinate (the lead driven by its wheel rates): its twist
  :math:`T_0 = M_0 u` is constant, computed once per trajectory (``prepare``); the lead's
  heading and wheel angles advance linearly (:math:`q_i(t) = q_i(0) + \dot q_i t`) and its
  position is the closed-form SE(2) pose of a constant twist
  (:mod:`mecatrail.simulation.compiled.twist`);
* every trailer's position is recovered from its hitch closure (eq. 23,
  :attr:`Constraints.hitched_positions`), the holonomic integral of the hitch;
* the hitch angles and the carts' wheel angles are integrated: the right-hand side runs the
  links of the carts only, from the lead's constant twist.

When the lead's link depends on its configuration (its position rates independent) or with
``reduce=False`` the whole program is integrated, every coordinate whose rate is not
constant (the full integration, the check of the reduced one). Only the statements the
integrated rates need are printed. No unit-circle lift: the program takes the sine and
cosine of each hitch angle once per stage and builds the headings by the addition theorem.
"""

from __future__ import annotations

import re

import sympy as sp

from mecatrail.analysis.chain import twist_symbols
from mecatrail.analysis.kinematics import Kinematics
from mecatrail.analysis.reduction import Pose, Recovery, Reduction
from mecatrail.core.symbols import symbol
from mecatrail.numeric.kernel import KernelSource, _recovery
from mecatrail.numeric.printer import Printer, cse_lines, free, unpack
from mecatrail.numeric.render import OPTIONS

_NAME = re.compile(r"\b[A-Za-z_]\w*\b")


def _needed(lines: list[tuple[str, str]], used: set[str]) -> list[str]:
    """The statements ``(target, text)`` that the names ``used`` depend on, in order."""
    kept: list[str] = []
    for target, text in reversed(lines):
        if target in used:
            kept.append(text)
            used |= set(_NAME.findall(text.split("=", 1)[1]))
    return kept[::-1]


def generate_chain_kernel(
    kinematics: Kinematics, *, reduce: bool = True, lift: bool = True
) -> KernelSource:
    """Generate the kernel source of ``kinematics`` from its chain (see the module
    docstring); ``kinematics.chain`` must be set. ``reduce`` and ``lift`` as for
    :func:`~mecatrail.numeric.kernel.generate_kernel`."""
    chain = kinematics.chain
    if chain is None:
        raise ValueError("generate_chain_kernel: the kinematics were solved whole")
    c = chain.constraints
    q, u, p = c.coordinates, chain.independent, c.parameter_symbols
    blocks, rates = chain.program()
    rate_of = dict(zip(q, rates, strict=True))
    lead = blocks[0][2:]  # the lead's link (its heading's cosine and sine aside)
    constant = reduce and not (free([e for _, e in lead]) & set(q))
    given = {w for w, _ in lead} | set(u) if constant else set(u)
    linear = [s for s in q if free([rate_of[s]]) <= given | set(p)]
    poses: list[Pose] = []
    recovered: list[Recovery] = []
    if constant:
        x, y = (symbol(n) for n in c.train.bodies[0].position)
        v_xi, v_eta, omega = twist_symbols(c.train, 0)
        poses.append(Pose(x, y, c.headings[0], v_xi, v_eta, omega))
        linear = [s for s in linear if s not in (x, y)]
        hitched = c.hitched_positions
        recovered = [Recovery(s, e, "hitch") for s, e in hitched.items()]
        program = blocks[1:]
    else:
        program = blocks
    fixed = set(linear) | {s for pose in poses for s in (pose.x, pose.y)}
    fixed |= {r.coordinate for r in recovered}
    integrated = [s for s in q if s not in fixed]
    printer = Printer()
    exprs = [[e for _, e in block] for block in program]
    lifted: list[sp.Symbol] = []
    if lift:  # the integrated angles whose sine and cosine the program takes, and only those
        flat = [e for block in exprs for e in block]
        lifted = [s for s in integrated if any(e.has(sp.sin(s), sp.cos(s)) for e in flat)]
        atoms = {f(s): symbol(f"_{f.__name__}_{s}") for s in lifted for f in (sp.cos, sp.sin)}
        replaced = [e.xreplace(atoms) for e in flat]
        lifted = [s for s in lifted if not any(e.has(s) for e in replaced)]
        atoms = {f(s): symbol(f"_{f.__name__}_{s}") for s in lifted for f in (sp.cos, sp.sin)}
        exprs = [[e.xreplace(atoms) for e in block] for block in exprs]
    lines: list[tuple[str, str]] = []
    for k, (block, values) in enumerate(zip(program, exprs, strict=True)):
        common, printed = cse_lines(values, f"_x{k}_")
        lines += [(t.split("=")[0].strip(), t) for t in common]
        lines += [(str(w), f"    {w} = {e}") for (w, _), e in zip(block, printed, strict=True)]
    outputs = [printer.doprint(rate_of[s]) for s in integrated]
    used = set().union(*(set(_NAME.findall(o)) for o in outputs)) if outputs else set()
    body_lines = _needed(lines, used)
    needed = set().union(*(set(_NAME.findall(t)) for t in body_lines)) | used
    # linear coordinates the program still reads cannot advance outside the state
    moved = [s for s in linear if str(s) in needed]
    if moved:
        linear = [s for s in linear if s not in moved]
        integrated = [s for s in q if s in set(integrated) | set(moved)]
        outputs = [printer.doprint(rate_of[s]) for s in integrated]
    lifted = [s for s in lifted if f"_cos_{s}" in needed or f"_sin_{s}" in needed]

    # constants: p, then u, then the lead's twist and rates (constant case), then the
    # constant rates of the linear coordinates, the pose's twist and the integral constants
    n_p, n_u = len(p), len(u)
    slots: dict[str, int] = {str(s): k for k, s in enumerate(p)}
    slots |= {str(w): n_p + j for j, w in enumerate(u)}
    prepare = ["def prepare(p, u, c):", *unpack(p, "p", set(p)), *unpack(u, "u", set(u))]
    prepare += [f"    c[{k}] = {s}" for k, s in enumerate(p)]
    prepare += [f"    c[{n_p + j}] = {w}" for j, w in enumerate(u)]
    n_const = n_p + n_u
    if constant:
        common, printed = cse_lines([e for _, e in lead], "_l")
        prepare += common
        for (w, _), e in zip(lead, printed, strict=True):
            prepare.append(f"    {w} = {e}")
            prepare.append(f"    c[{n_const}] = {w}")
            slots[str(w)] = n_const
            n_const += 1
    linear_const = []
    for s in linear:
        linear_const.append(n_const)
        prepare.append(f"    c[{n_const}] = {printer.doprint(rate_of[s])}")
        n_const += 1
    twist_const = [slots[str(twist_symbols(c.train, 0)[0])]] if constant else []
    # the pose reads its twist from three consecutive slots: the link's first three
    anchor_const = n_const
    n_const += len(recovered)

    rhs = ["def rhs(y, c, out):"]
    reads = needed | set().union(*(set(_NAME.findall(o)) for o in outputs))
    rhs += [f"    {name} = c[{k}]" for name, k in slots.items() if name in reads]
    rhs += [f"    {s} = y[{a}]" for a, s in enumerate(integrated) if str(s) in reads]
    n_a = len(integrated)
    for m, s in enumerate(lifted):
        rhs += [f"    _cos_{s} = y[{n_a + 2 * m}]", f"    _sin_{s} = y[{n_a + 2 * m + 1}]"]
    rhs += _needed(lines, set().union(*(set(_NAME.findall(o)) for o in outputs)))
    rhs += [f"    out[{a}] = {o}" for a, o in enumerate(outputs)]
    for m, s in enumerate(lifted):  # (cos s)' = -sin(s) s', (sin s)' = cos(s) s'
        a = integrated.index(s)
        rhs.append(f"    out[{n_a + 2 * m}] = -_sin_{s}*out[{a}]")
        rhs.append(f"    out[{n_a + 2 * m + 1}] = _cos_{s}*out[{a}]")
    if not integrated:
        rhs.append("    return")

    closure = list(c.hitched_positions.values())
    h_lines, h_exprs = cse_lines(closure, "_h")
    close = ["def close(q, p):", *unpack(q, "q", free(closure) & set(q))]
    close += unpack(p, "p", free(closure)) + h_lines
    close += [
        f"    q[{q.index(s)}] = {e}" for s, e in zip(c.hitched_positions, h_exprs, strict=True)
    ]
    if not closure:
        close.append("    return")
    plan = Reduction(tuple(integrated), tuple(linear), tuple(poses), tuple(recovered))
    anchor, complete = _recovery(plan, q, p, twist_const, anchor_const)
    source = "\n\n\n".join(
        f"@njit({OPTIONS})\n" + "\n".join(lines)
        for lines in (prepare, rhs, close, anchor, complete)
    )
    return KernelSource(
        source=source + "\n",
        coordinates=tuple(str(s) for s in q),
        independent=tuple(str(s) for s in u),
        parameters=tuple(str(s) for s in p),
        hitched=tuple(str(s) for s in c.hitched_positions),
        guarded=tuple(str(s) for s in integrated if str(s) in reads),
        lifted=tuple(str(s) for s in lifted),
        step_guard=not (constant and lift),
        n_state=len(integrated) + 2 * len(lifted),
        n_const=max(n_const, 1),
        active=tuple(q.index(s) for s in integrated),
        linear=tuple(q.index(s) for s in linear),
        linear_const=tuple(linear_const),
    )
