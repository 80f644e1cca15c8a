"""Cache keys of a train's artefacts: the train's structure (everything but the parameter
values, which the artefacts take as arrays) and the choice of independent velocities, on top
of :mod:`mecatrail.core.cache` (sources and library versions, files)."""

from __future__ import annotations

from collections.abc import Sequence

from mecatrail.core.cache import (
    DERIVATION,
    cache_dir,
    digest_key,
    load_pickle,
    source_digest,
    store_pickle,
    write_atomic,
)
from mecatrail.model.geometry import Train

__all__ = [
    "DERIVATION", "cache_dir", "key", "load_pickle", "source_digest", "store_pickle",
    "train_structure", "write_atomic",
]  # fmt: skip


def train_structure(train: Train, independent: Sequence[str] | None) -> dict[str, object]:
    """What of a train an artefact depends on: everything but the parameter values."""
    return {
        "bodies": repr(train.bodies),
        "hitches": repr(train.hitches),
        "parameters": [(p.name, p.unit) for p in train.parameters],
        "independent": None if independent is None else list(independent),
    }


def key(
    train: Train, independent: Sequence[str] | None, sources: tuple[str, ...], kind: str
) -> str:
    """The cache key of artefact ``kind`` of ``train``, produced by ``sources``."""
    return digest_key(train_structure(train, independent), sources, kind)
