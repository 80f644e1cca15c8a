"""How the suite runs (``tests`` and the doctests of ``src``): one BLAS thread per
worker, the tests marked ``slow`` first.

``pytest -n auto`` already runs one worker per core; BLAS threads on top of that
oversubscribe the cores, and the suite's matrices are a few rows wide (a 6x6 Riccati solve
takes ten times longer on two threads of a busy 2-core machine than on one). The variables
are set before NumPy is first imported in a worker, and the tests' subprocesses inherit
them.

The order: the tests marked ``slow`` first, the rest after, each group in its collection
order.
With ``pytest -n auto --dist worksteal`` each worker runs its share in order and steals
from the others' tails when it runs dry; long tests at the front and short ones at the
back keep the workers busy to the end, instead of one worker finishing a 40 s test alone
while the other idles. The order changes nothing a test checks: no test depends on
another having run.
"""

from __future__ import annotations

import os

import pytest

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

#: The doctest collection of ``src`` skips ``mecatrail/parts.py``: it hands out
#: :mod:`mecatrail.model.parts` itself under its own name (whose doctests run from there), so
#: collecting it as a file of its own would find another file behind the name.
collect_ignore = ["src/mecatrail/parts.py"]


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Stable sort: ``slow`` tests first (docstring)."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
