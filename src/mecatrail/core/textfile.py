"""A user's text file read once, with one message for each way the reading fails (no model
or SymPy import: the warm path of the command line reads train files with it too)."""

from __future__ import annotations

from pathlib import Path

from mecatrail.core.errors import MecatrailError


def read_text(path: str | Path, what: str = "train file") -> str:
    """The UTF-8 text of the file at ``path`` (``what`` names it in messages).

    Raises
    ------
    MecatrailError
        If the file does not exist or cannot be read as UTF-8 text (field ``source``).
    """
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MecatrailError(
            f"{what}: {str(path)!r} does not exist", field="source", value=str(path),
            allowed=f"an existing {what}",
        ) from None  # fmt: skip
    except (OSError, UnicodeDecodeError) as exc:
        raise MecatrailError(
            f"{what} {str(path)!r}: cannot read it: {exc}", field="source", value=str(path),
            allowed=f"a readable UTF-8 {what}",
        ) from None  # fmt: skip
