"""The one name table: every coordinate, rate and parameter's text, LaTeX and plot label.

Names follow the project's conventions in text (``phi1_dot``, ``x_S2``, ``theta2_1``,
``b_S``); in LaTeX they become the paper's symbols. One rule set makes every entry, so the
printed equations, the plot labels and the CLI cannot disagree:

* a Greek head is its letter (``phi`` is :math:`\\varphi`, as in the paper);
* digits after the head and the part after the first ``_`` are subscripts, joined by a
  comma (``theta2_1`` is :math:`\\theta_{2,1}`, ``x_S2`` is :math:`x_{S2}`);
* ``V_xi_C`` is :math:`V_{\\xi C}`; the suffix ``_dot`` is a dot over the base.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from mecatrail.core.symbols import DOT

GREEK = frozenset(
    [
        "alpha",
        "beta",
        "gamma",
        "delta",
        "epsilon",
        "zeta",
        "eta",
        "theta",
        "iota",
        "kappa",
        "lambda",
        "mu",
        "nu",
        "xi",
        "pi",
        "rho",
        "sigma",
        "tau",
        "upsilon",
        "phi",
        "chi",
        "psi",
        "omega",
        "Omega",
        "Delta",
        "Gamma",
        "Theta",
        "Lambda",
        "Phi",
        "Psi",
    ]
)
_VARIANTS = {"phi": r"\varphi"}


@dataclass(frozen=True)
class Name:
    """One entry of the name table.

    Attributes
    ----------
    name
        The name in text, code, CLI and files (``"phi1_dot"``).
    latex
        LaTeX, without dollars (``"\\dot{\\varphi}_{1}"``).
    """

    name: str
    latex: str

    @property
    def text(self) -> str:
        """The name in plain text: the name itself."""
        return self.name

    @property
    def label(self) -> str:
        """A Matplotlib mathtext label (``"$\\dot{\\varphi}_{1}$"``)."""
        return f"${self.latex}$"


def _latex(name: str) -> str:
    if name.endswith(DOT):
        inner = _latex(name[: -len(DOT)])
        base, sep, sub = inner.partition("_")
        return rf"\dot{{{base}}}{sep}{sub}"
    head, _, tail = name.partition("_")
    match = re.fullmatch(r"([A-Za-z]+?)(\d*)", head)
    letters, digits = (match.group(1), match.group(2)) if match else (head, "")
    if letters in GREEK:
        base = _VARIANTS.get(letters, "\\" + letters)
    elif len(letters) > 1 and letters.startswith("V") and letters[1:] in GREEK:
        base, tail = "V", letters[1:] + ("_" + tail if tail else "")
    else:
        base = letters
    parts = [p for p in (digits, tail.replace("_", ",")) if p]
    word, _, rest = tail.partition("_")
    if word in GREEK and not digits:
        parts = ["\\" + word + (" " + rest.replace("_", ",") if rest else "")]
    return base + ("_{" + ",".join(parts) + "}" if parts else "")


@lru_cache(maxsize=4096)
def entry(name: str) -> Name:
    """The table's entry for ``name``.

    Examples
    --------
    >>> [entry(n).latex for n in ("phi1_dot", "theta2_1", "b_S", "psi", "V_xi_C", "x_S2")]
    ['\\\\dot{\\\\varphi}_{1}', '\\\\theta_{2,1}', 'b_{S}', '\\\\psi', 'V_{\\\\xi C}', 'x_{S2}']
    >>> entry("theta2_1").label
    '$\\\\theta_{2,1}$'
    """
    return Name(name, _latex(name))


def latex(name: str) -> str:
    """LaTeX of ``name`` (:func:`entry`)."""
    return entry(name).latex


def label(name: str) -> str:
    """Plot label of ``name`` (:func:`entry`)."""
    return entry(name).label
