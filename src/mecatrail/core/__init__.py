"""The bottom layer: the package's errors, symbols, the expression parser, the name table.

Everything else may import from here; this package imports nothing of mecatrail's.
"""
