"""What pytest's doctest collection of ``src`` skips: ``mecatrail/parts.py`` hands out
:mod:`mecatrail.model.parts` itself under its own name (whose doctests run from there), so
collecting it as a file of its own would find another file behind the name."""

collect_ignore = ["mecatrail/parts.py"]
