"""The small trains the composed counts are computed on (:mod:`mecatrail.analysis.report`):
one body alone as a lead, the two-body train of one hitch, and the *kind* of such a train
(the train up to names, with its parameter values), the key of their memo."""

from __future__ import annotations

import re

import sympy as sp

from mecatrail.model.geometry import Body, Hitch, Parameter, Train


def _used(
    train: Train, bodies: tuple[Body, ...], hitches: tuple[Hitch, ...]
) -> tuple[Parameter, ...]:
    """The parameters of ``train`` that the wheels of ``bodies`` and ``hitches`` use."""
    names: set[str] = set()
    for body in bodies:
        for wheel in body.wheels:
            names |= {str(s) for s in _exprs(wheel)}
    for hitch in hitches:
        names |= {str(s) for s in (hitch.b_front.free_symbols | hitch.b_rear.free_symbols)}
    return tuple(p for p in train.parameters if p.name in names)


def _exprs(wheel: object) -> set[sp.Symbol]:
    """The symbols in a wheel's fields."""
    found: set[sp.Symbol] = set()
    for value in vars(wheel).values():
        items = value if isinstance(value, tuple) else (value,)
        for item in items:
            if isinstance(item, sp.Basic):
                found |= {s for s in item.free_symbols if isinstance(s, sp.Symbol)}
    return found


def single(train: Train, k: int) -> Train:
    """Body ``k`` of ``train`` alone, as a lead body (a trailer's heading its coordinate)."""
    body = train.bodies[k]
    return Train((body,), (), _used(train, (body,), ()), f"{train.name}:{body.name}")


def local(train: Train, k: int) -> Train:
    """The two-body train of hitch ``k``: body ``k - 1`` as the lead, the hitch, trailer ``k``."""
    bodies = (train.bodies[k - 1], train.bodies[k])
    hitches = (train.hitches[k - 1],)
    return Train(bodies, hitches, _used(train, bodies, hitches), f"{train.name}:hitch{k}")


def kind(local: Train) -> str:
    """The local train up to names: its structure with every name replaced by its place of
    first appearance, and the parameter values in that order."""
    names = [*local.coordinates, *(b.name for b in local.bodies)]
    names += [b.heading for b in local.bodies] + [p.name for p in local.parameters]
    text = repr((local.bodies, local.hitches))
    longest_first = sorted(set(names), key=len, reverse=True)
    pattern = re.compile("|".join(rf"\b{re.escape(n)}\b" for n in longest_first))
    tokens: dict[str, str] = {}
    for match in pattern.finditer(text):
        tokens.setdefault(match.group(0), f"@{len(tokens)}")
    canonical = pattern.sub(lambda m: tokens[m.group(0)], text)
    values = sorted((tokens.get(p.name, p.name), p.unit, p.value) for p in local.parameters)
    return canonical + repr(values)
