"""The compiled path: kernels of trains, the DOP853 integrator template and its renderings,
the tape interpreter, batches of trajectories."""
