"""The compiled fast path: kinematics compiled per train, a compiled DOP853, batches.

>>> from mecatrail.fast import simulate_batch
>>> from mecatrail.presets import preset
>>> result = simulate_batch(preset("four-mecanum-trailer"), parameters={"b_S": [0.1, 0.2]})
>>> result.end("alpha").shape
(2,)

See :mod:`mecatrail.fast.codegen` (kernel generation), :mod:`mecatrail.fast.integrator`
(the integrator and its step guard), :mod:`mecatrail.fast.build` (the disk cache) and
:mod:`mecatrail.fast.batch` (the batch API).
"""

from mecatrail.fast.batch import DEFAULT_GUARD, BatchResult, simulate_batch, status_message
from mecatrail.fast.build import FastKernel, cache_dir, load_kernel

__all__ = [
    "DEFAULT_GUARD",
    "BatchResult",
    "FastKernel",
    "cache_dir",
    "load_kernel",
    "simulate_batch",
    "status_message",
]
