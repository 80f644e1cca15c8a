"""Numbers from the symbolic layer: the code printer and generator for every numeric
consumer, and the on-disk cache keys. Nothing below this package calls SymPy at run time."""
