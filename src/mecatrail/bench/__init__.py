"""Benchmarks: the baselines mecatrail is measured against, timing helpers, and the logic of
the ``bench`` commands (the CLI only parses and prints). Speed is measured here and in
``benchmarks/``, never in the tests."""
