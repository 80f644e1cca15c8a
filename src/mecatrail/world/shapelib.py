"""The optional libraries of the world layer (the ``[world]`` extra): a clear error when one
is missing, instead of an ``ImportError`` deep in a verb."""

from __future__ import annotations

import importlib.util

from mecatrail.core.errors import MecatrailError

__all__ = ["require", "require_shapely"]

#: Import name -> the distribution that provides it.
_PROVIDERS = {"shapely": "shapely", "ezdxf": "ezdxf", "yaml": "pyyaml", "PIL": "pillow"}


def require(module: str, what: str) -> None:
    """Refuse ``what`` unless ``module`` can be imported, naming the extra to install."""
    if importlib.util.find_spec(module) is None:
        raise MecatrailError(
            f"{what} needs {_PROVIDERS.get(module, module)}: pip install 'mecatrail[world]'",
            field=module, value=None, allowed="installed (the [world] extra)",
        )  # fmt: skip


def require_shapely() -> None:
    """Refuse unless Shapely 2 is installed."""
    require("shapely", "the world geometry")
