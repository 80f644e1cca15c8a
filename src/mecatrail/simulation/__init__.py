"""Integration of ``q_dot = G(q) u``: inputs, initial states, the SciPy path, the compiled
DOP853, batches, and the :class:`Trajectory` they return."""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {
        "simulate": "mecatrail.simulation.simulator",
        "simulate_batch": "mecatrail.simulation.batch",
        "BatchResult": "mecatrail.simulation.batch",
        "Trajectory": "mecatrail.simulation.trajectory",
        "initial_state": "mecatrail.simulation.initial",
        "DEFAULT_GUARD": "mecatrail.simulation.kernel",
        "status_message": "mecatrail.simulation.batch",
        "FastKernel": "mecatrail.simulation.kernel",
        "load_kernel": "mecatrail.simulation.kernel",
        "cache_dir": "mecatrail.core.cache",
    },
)
