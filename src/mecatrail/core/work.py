"""A bound on work counted, not timed: a search charges the operations it examines and stops
at ``limit`` (the same answer on any machine, however loaded), with a wall-clock deadline
as a last resort against a step that runs away inside a library."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

__all__ = ["GUARD_TEXT", "OutOfBudget", "Work"]

GUARD_TEXT = "the wall-clock guard ran out"
"""What a search stopped by its wall-clock deadline says."""


class OutOfBudget(Exception):
    """A bound ran out (its reason, as text)."""


class Work:
    """Operations counted against ``limit``, and a deadline in ``clock``'s seconds.

    Parameters
    ----------
    limit
        The most operations the search may charge (``math.inf``: no bound).
    deadline
        When the wall-clock guard runs out, on ``clock`` (``math.inf``: never).
    clock
        The clock of the deadline (default :func:`time.perf_counter`).
    """

    def __init__(
        self,
        limit: float = math.inf,
        deadline: float = math.inf,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.spent = 0
        self.limit = limit
        self.deadline = deadline
        self.clock = clock

    def clocked(self) -> bool:
        """Whether the wall-clock deadline has passed."""
        return self.clock() > self.deadline

    def text(self) -> str:
        """Why the work bound stopped the search."""
        return f"the work bound of {self.limit:g} operations examined ran out at {self.spent}"

    def charge(self, amount: int) -> None:
        """Count ``amount`` operations; raise :class:`OutOfBudget` past either bound."""
        self.spent += amount
        if self.spent > self.limit:
            raise OutOfBudget(self.text())
        if self.clocked():
            raise OutOfBudget(GUARD_TEXT)
