"""Analysis of a train's constraints: counts, holonomic integrals, the Chaplygin test.

Everything is computed from the derived constraints by general methods:

* **equations** is the generic rank of the Pfaffian matrix :math:`A(q)`, **dof** = n - rank;
* **holonomic** is :math:`n - \\operatorname{rank}\\bar\\Delta`, the number of coordinates
  minus the generic rank of the Lie-bracket closure of the admissible-velocity distribution
  (:mod:`mecatrail.analysis.liealgebra`); **nonholonomic** = equations - holonomic;
* the **integrals** are found in closed form: each hitch closure (eq. 23) is one pair, and
  every combination of wheel rows with constant coefficients that eliminates the body-frame
  velocities leaves a constant-coefficient relation between rates, which integrates at once
  (e.g. eq. 12). The tests check that each annihilates ``G`` and that their number equals
  the holonomic count;
* the **Chaplygin test** (paper, Sec. 3, after Neimark and Fufaev): after eliminating what
  the integrals fix, the coefficients of the dependent velocities must contain only the
  independent coordinates (those whose rates are the inputs).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from mecatrail.analysis.kinematics import Kinematics, generic_point, numeric_rank, solve
from mecatrail.analysis.liealgebra import closure_rank
from mecatrail.analysis.singular import singularities
from mecatrail.core.errors import MecatrailError
from mecatrail.core.symbols import DOT, symbol
from mecatrail.model.geometry import Train
from mecatrail.model.scenario import Scenario

_MAX_CHOICES = 256


@dataclass(frozen=True)
class Integral:
    """A holonomic constraint in closed form, ``expr = constant``.

    Attributes
    ----------
    expr
        A function of the coordinates that is constant along every admissible motion.
    solved_for
        The coordinate it is written to give, for reports.
    solution
        ``solved_for`` as a function of the others, with the constant ``c<k>``.
    origin
        Where it comes from: ``"hitch"`` or ``"wheels"``.
    """

    expr: sp.Expr
    solved_for: sp.Symbol
    solution: sp.Expr
    origin: str
    note: str = ""

    def __str__(self) -> str:
        text = f"{self.solved_for} = {sp.sstr(self.solution)}"
        return f"{text}  ({self.note})" if self.note else text


@dataclass(frozen=True)
class Analysis:
    """What the analysis of a train finds. See the module docstring for the methods.

    Attributes
    ----------
    coordinates
        Names of the generalized coordinates.
    independent
        Names of the independent velocities used for ``G`` and the Chaplygin test.
    equations
        Number of independent constraint equations.
    dof
        Degrees of freedom.
    closure_rank
        Generic rank of the Lie-bracket closure of the admissible velocities.
    holonomic, nonholonomic
        How many of the equations are integrable and how many are not.
    integrals
        The holonomic constraints found in closed form.
    chaplygin
        Whether the system is a Chaplygin system in the paper's sense.
    chaplygin_reason
        Why it is or is not.
    singularities
        Where the admissible velocities are undefined: parameter values for which ``G`` is
        undefined everywhere, wheel layouts that lose rank, and singular configurations
        (:mod:`mecatrail.analysis.singular`); empty when there are none.
    """

    train: Train = field(repr=False)
    coordinates: tuple[str, ...]
    independent: tuple[str, ...]
    equations: int
    dof: int
    closure_rank: int
    holonomic: int
    nonholonomic: int
    integrals: tuple[Integral, ...]
    chaplygin: bool
    chaplygin_reason: str
    singularities: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready summary."""
        return {
            "train": self.train.name,
            "coordinates": list(self.coordinates),
            "independent": list(self.independent),
            "equations": self.equations,
            "dof": self.dof,
            "closure_rank": self.closure_rank,
            "holonomic": self.holonomic,
            "nonholonomic": self.nonholonomic,
            "integrals": [str(i) for i in self.integrals],
            "integrals_found": len(self.integrals),
            "chaplygin": self.chaplygin,
            "chaplygin_reason": self.chaplygin_reason,
            "singularities": list(self.singularities),
        }


def analyze(source: Train | Scenario | str, independent: Sequence[str] | None = None) -> Analysis:
    """Count, classify and test the constraints of a train, a scenario or a preset.

    ``independent`` (default: the scenario's, else the train's default choice) names the
    velocities ``G`` is solved for; the counts do not depend on it, the Chaplygin test does.

    Examples
    --------
    >>> from mecatrail.model.presets import preset
    >>> a = analyze(preset("four-mecanum").train)
    >>> a.equations, a.dof, a.holonomic, a.nonholonomic, a.chaplygin
    (4, 3, 2, 2, True)
    """
    kin = solve(source, None if independent is None else tuple(independent))
    train = kin.train
    constraints = kin.constraints
    n = len(constraints.coordinates)
    points = [generic_point(constraints, seed) for seed in (11, 12)]
    a_rank = max(numeric_rank(_numeric(constraints.pfaffian, point)) for point in points)
    dof = n - a_rank
    values = {symbol(p.name): p.value for p in train.parameters}
    g_numeric = kin.G.subs(values)
    fields = [sp.Matrix(g_numeric[:, j]) for j in range(g_numeric.cols)]
    rank = closure_rank(fields, sp.Matrix(constraints.coordinates), points)
    holonomic = n - rank
    integrals = find_integrals(kin)
    chaplygin, reason = chaplygin_test(kin, integrals)
    return Analysis(
        train=train,
        coordinates=tuple(str(q) for q in constraints.coordinates),
        independent=tuple(str(u) for u in kin.independent),
        equations=a_rank,
        dof=dof,
        closure_rank=rank,
        holonomic=holonomic,
        nonholonomic=a_rank - holonomic,
        integrals=tuple(integrals),
        chaplygin=chaplygin,
        chaplygin_reason=reason,
        singularities=tuple(singularities(kin).messages()),
    )


def _numeric(matrix: sp.Matrix, point: dict[sp.Symbol, float]) -> np.ndarray:
    return np.array(matrix.subs(point).evalf(), dtype=float)


def find_integrals(kin: Kinematics) -> list[Integral]:
    """The holonomic constraints of the train in closed form.

    1. Each hitch closure (eq. 23) gives the trailer's position.
    2. The wheel rows of a body are linear with constant coefficients in its body-frame
       velocity :math:`V` and the rates. Every left null vector :math:`\\lambda` of their
       :math:`V`-columns gives :math:`\\lambda^T(\\text{rows}) = c^T\\dot q = 0` with
       constant ``c``, hence the integral :math:`c^T q = \\text{const}` (e.g. eq. 12). The
       relations of one body are brought to reduced row echelon form with the body's
       heading first and its wheels last to first, so each is solved for its own coordinate:
       the heading (``psi``, or a trailer's ``chi``), then the last wheels (``phi4``).
    """
    constraints = kin.constraints
    q = constraints.coordinates
    train = kin.train
    result: list[Integral] = []
    constants = iter(sp.numbered_symbols("c", start=1))

    for target, expr in constraints.hitched_positions.items():
        result.append(Integral(target - expr, target, expr + next(constants), "hitch"))

    rate_of = dict(zip(constraints.rates, q, strict=True))
    for k, body in enumerate(train.bodies):
        quasi = list(constraints.quasi[2 * k : 2 * k + 2])
        rows = [row for row in constraints.rows if row.kind == "wheel" and row.body == k]
        # write the rows in the body's own heading rate omega (eq. 24 solved for the rate
        # of the last angle that enters the heading)
        heading_rate = _heading_rate(kin, k)
        own = symbol((train.bodies[0].heading if k == 0 else train.hitches[k - 1].angle) + DOT)
        omega = symbol(f"{body.heading}{DOT}")
        exprs = [sp.expand(row.expr.subs(own, omega - (heading_rate - own))) for row in rows]
        wheel_rates = [symbol(w.name + DOT) for w in body.wheels]
        columns = [omega, *reversed(wheel_rates)]
        matrix = sp.Matrix([[e.coeff(v) for v in quasi + columns] for e in exprs])
        if matrix.free_symbols & set(q):  # pragma: no cover - wheel rows are constant by law
            raise MecatrailError("analysis: wheel rows depend on the configuration")
        v_block, r_block = matrix[:, : len(quasi)], matrix[:, len(quasi) :]
        forms = [(null.T * r_block) for null in v_block.T.nullspace()]
        forms = [f.applyfunc(sp.simplify) for f in forms]
        forms = [f for f in forms if not f.is_zero_matrix]
        if not forms:
            continue
        reduced, pivots = sp.Matrix.vstack(*forms).rref(simplify=True)
        heading_expr = constraints.headings[k]
        for row, pivot in enumerate(pivots):
            coefficients = [sp.simplify(c) for c in reduced[row, :]]
            target_rate = columns[pivot]
            others = [
                -coefficients[j] * _angle(columns[j], rate_of, heading_expr, omega)
                for j in range(len(columns))
                if j != pivot and coefficients[j] != 0
            ]
            solution = sp.collect(sp.Add(*others), [rate_of[c] for c in wheel_rates])
            note = ""
            if target_rate == omega:
                solved_for = symbol(body.heading)
                expr = heading_expr - solution
                if k > 0:
                    note = f"{body.heading} = {sp.sstr(heading_expr)}"
            else:
                solved_for = rate_of[target_rate]
                expr = solved_for - solution
            result.append(
                Integral(sp.expand(expr), solved_for, solution + next(constants), "wheels", note)
            )
    return result


def _heading_rate(kin: Kinematics, k: int) -> sp.Expr:
    """The rate of body ``k``'s heading in generalized velocities (eq. 24)."""
    heading = kin.constraints.headings[k]
    return sp.expand(
        sum(
            (sp.diff(heading, q) * r for q, r in zip(kin.coordinates, kin.rates, strict=True)),
            sp.Integer(0),
        )
    )


def _angle(
    column: sp.Symbol, rate_of: dict[sp.Symbol, sp.Symbol], heading: sp.Expr, omega: sp.Symbol
) -> sp.Expr:
    return heading if column == omega else rate_of[column]


def _preference(kin: Kinematics) -> list[sp.Symbol]:
    """Coordinates in the order the Chaplygin test eliminates them: wheels last to first,
    then the heading and hitch angles, then positions; dependent ones before independent."""
    train = kin.train
    independent = {kin.coordinates[kin.rates.index(u)] for u in kin.independent}
    angles = [symbol(train.bodies[0].heading)] + [symbol(h.angle) for h in train.hitches]
    wheels = [symbol(w.name) for w in reversed(train.wheels)]
    others = [c for c in kin.coordinates if c not in angles and c not in wheels]
    ordered = wheels + angles + others
    return [c for c in ordered if c not in independent] + [c for c in ordered if c in independent]


def chaplygin_test(kin: Kinematics, integrals: list[Integral]) -> tuple[bool, str]:
    """Whether the system is a Chaplygin system in the paper's sense, and why.

    Independent coordinates are those whose rates are the inputs. Each integral may be used
    to eliminate one dependent coordinate in which it is linear with a constant coefficient.
    For every such choice (up to 256), the eliminated coordinates are substituted in ``G``;
    the system is Chaplygin if for some choice no remaining dependent velocity has a
    coefficient that contains a dependent coordinate.
    """
    q = kin.coordinates
    independent_q = {q[kin.rates.index(u)] for u in kin.independent}
    options: list[list[tuple[sp.Symbol, sp.Expr]]] = []
    for integral in integrals:
        choices = []
        for c in _ordered_candidates(kin, integral):
            coefficient = sp.diff(integral.expr, c)
            if c in independent_q or coefficient == 0 or coefficient.free_symbols & set(q):
                continue
            constant = next(iter(integral.solution.free_symbols - set(q) - _params(kin)), 0)
            # the integral is linear in c with a constant coefficient: solve directly
            rest = sp.expand(integral.expr - coefficient * c)
            choices.append((c, sp.expand((constant - rest) / coefficient)))
        options.append(choices or [(sp.Integer(0), sp.Integer(0))])
    first_reason = ""
    seen: set[frozenset[sp.Symbol]] = set()
    for n_tried, choice in enumerate(itertools.product(*options)):
        if n_tried >= _MAX_CHOICES:
            break
        eliminated = {c: e for c, e in choice if c != 0}
        if len(eliminated) < len([c for c, _ in choice if c != 0]):
            continue  # two integrals eliminating the same coordinate
        if frozenset(eliminated) in seen:
            continue
        seen.add(frozenset(eliminated))
        substitution = _resolve(eliminated)
        failure = _chaplygin_failure(kin, independent_q, substitution)
        if failure is None:
            names = ", ".join(str(c) for c in substitution) or "nothing"
            return True, (
                f"with {names} eliminated by the integrals, the coefficients of the dependent "
                "velocities contain only independent coordinates"
            )
        if not first_reason:
            first_reason = failure
    return False, first_reason


def _ordered_candidates(kin: Kinematics, integral: Integral) -> list[sp.Symbol]:
    preference = _preference(kin)
    present = [c for c in kin.coordinates if integral.expr.has(c)]
    first = [integral.solved_for] if integral.solved_for in present else []
    return first + sorted((c for c in present if c not in first), key=preference.index)


def _depends_on(expr: sp.Expr, variable: sp.Symbol, seed: int = 7) -> bool:
    """Whether ``expr`` changes with ``variable`` (numerically, at random values of all
    symbols; robust against terms that cancel, unlike a look at the free symbols)."""
    rng = np.random.default_rng(seed)
    others = sorted(expr.free_symbols - {variable}, key=str)
    for _ in range(2):
        point = {s: sp.Float(rng.uniform(0.2, 1.3), 30) for s in others}
        base = expr.xreplace(point)
        a, b = (complex(base.xreplace({variable: sp.Float(v, 30)})) for v in (0.37, 1.21))
        if abs(a - b) > 1e-12 * max(1.0, abs(a), abs(b)):
            return True
    return False


def _params(kin: Kinematics) -> set[sp.Symbol]:
    return set(kin.constraints.parameter_symbols)


def _resolve(eliminated: dict[sp.Symbol, sp.Expr]) -> dict[sp.Symbol, sp.Expr]:
    """Substitute eliminated coordinates into each other until none is left on the right."""
    result = dict(eliminated)
    for _ in range(len(result) + 1):
        if not any(e.has(*result) for e in result.values()):
            break
        result = {c: e.xreplace(result) for c, e in result.items()}
    return {c: sp.expand(e) for c, e in result.items()}


def _chaplygin_failure(
    kin: Kinematics, independent_q: set[sp.Symbol], substitution: dict[sp.Symbol, sp.Expr]
) -> str | None:
    q = set(kin.coordinates)
    for i, rate in enumerate(kin.rates):
        coordinate = kin.coordinates[i]
        if rate in kin.independent or coordinate in substitution:
            continue
        for j, u in enumerate(kin.independent):
            coefficient = kin.G[i, j].xreplace(substitution)
            suspects = sorted(
                (s for s in coefficient.free_symbols & q if s not in independent_q), key=str
            )
            bad = [str(s) for s in suspects if _depends_on(coefficient, s)]
            if bad:
                return (
                    f"{rate}: the coefficient of {u} depends on the dependent coordinate"
                    f"{'s' if len(bad) > 1 else ''} {', '.join(bad)}"
                )
    return None
