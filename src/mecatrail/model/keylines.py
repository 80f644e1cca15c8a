"""Where each key of a TOML text is: a map from the key's path (array indices included) to
its line, for located error messages."""

from __future__ import annotations

import re

Path_ = tuple[str | int, ...]

_HEADER = re.compile(r"^\[(\[?)\s*([^\[\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(
    r"^((?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_\-]+|\"[^\"]*\"|'[^']*'))*)\s*="
)


def _split_key(text: str) -> list[str]:
    parts = re.findall(r"\"[^\"]*\"|'[^']*'|[A-Za-z0-9_\-]+", text)
    return [p[1:-1] if p[:1] in "\"'" else p for p in parts]


def key_lines(text: str) -> dict[Path_, int]:
    """Best-effort map from each key's path (array indices included) to its line number.

    Understands table headers, arrays of tables and ``key = value`` lines; keys inside
    inline tables and multi-line values map to the line of the enclosing key.
    """
    lines: dict[Path_, int] = {}
    counts: dict[Path_, int] = {}
    table: Path_ = ()
    in_multiline = False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if line.count('"""') % 2 or line.count("'''") % 2:
            in_multiline = not in_multiline
        if in_multiline or not line or line.startswith("#"):
            continue
        header = _HEADER.match(line)
        if header:
            keys = _split_key(header.group(2))
            resolved: Path_ = ()
            for i, key in enumerate(keys):
                resolved += (key,)
                if i < len(keys) - 1 and resolved in counts:
                    resolved += (counts[resolved] - 1,)
            if header.group(1):
                counts[resolved] = counts.get(resolved, 0) + 1
                lines.setdefault(resolved, number)
                resolved += (counts[resolved] - 1,)
            table = resolved
            lines.setdefault(table, number)
            continue
        assignment = _KEY.match(line)
        if assignment:
            lines.setdefault((*table, *_split_key(assignment.group(1))), number)
    return lines
