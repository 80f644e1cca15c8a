"""Integration of ``q_dot = G(q) u``: inputs, initial states, the SciPy path, the compiled
DOP853, batches, and the :class:`Trajectory` they return."""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {
        "simulate": "mecatrail.simulation.simulator",
        "simulate_batch": "mecatrail.simulation.compiled.batch",
        "BatchResult": "mecatrail.simulation.compiled.batch",
        "Compiled": "mecatrail.simulation.compiled.paths",
        "Trajectory": "mecatrail.simulation.trajectory",
        "initial_state": "mecatrail.simulation.initial",
        "DEFAULT_GUARD": "mecatrail.simulation.compiled.loader",
        "status_message": "mecatrail.simulation.compiled.batch",
        "FastKernel": "mecatrail.simulation.compiled.loader",
        "load_kernel": "mecatrail.simulation.compiled.loader",
        "cache_dir": "mecatrail.core.cache",
    },
)
