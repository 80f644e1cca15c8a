"""Files: train files (TOML)."""

from mecatrail.core.lazy import exports

__getattr__, __dir__ = exports(
    __name__,
    {n: "mecatrail.io.trainfile" for n in ("read", "write", "loads", "dumps")},
)
