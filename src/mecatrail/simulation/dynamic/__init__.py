"""Forward and inverse dynamics runs: the equations of motion of a train as numeric code,
their start, their integration, and the torques a motion takes."""
