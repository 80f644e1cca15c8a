"""The cache's size bound: whole entries removed, least recently used first; the CLI's
``cache info`` and ``cache prune``."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from mecatrail.cli import main
from mecatrail.core import prune, store
from mecatrail.core.errors import MecatrailError


def _entry(root: Path, kind: str, key: str, size: int, age_days: float) -> list[Path]:
    """A generated module, a marker and numba's file for ``key``, used ``age_days`` ago."""
    files = [
        root / kind / f"mecatrail_kernel_{key}.py",
        root / kind / f"mecatrail_kernel_{key}.linked",
        root / kind / "__pycache__" / f"mecatrail_kernel_{key}.rhs-10.py311.nbc",
    ]
    when = time.time() - age_days * 86400.0
    for path in files:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"x" * size)
        os.utime(path, (when, when))
    return files


def test_entries_are_grouped_by_key_and_pruned_whole_oldest_first(tmp_path: Path) -> None:
    old = _entry(tmp_path, "kernels", "a" * 24, 1000, 30)
    mid = _entry(tmp_path, "kernels", "b" * 24, 1000, 10)
    new = _entry(tmp_path, "dynamics", "c" * 24, 1000, 1)
    (tmp_path / "README").write_text("not an entry")
    found = prune.summary(tmp_path)
    assert [e.key[0] for e in found.entries] == ["c", "a", "b"]  # sorted by kind, key
    assert found.by_kind() == {"dynamics": (1, 3000), "kernels": (2, 6000)}
    assert found.size == 9000 + len("not an entry")
    removed, freed = prune.prune(limit=5000, root=tmp_path)
    assert (removed, freed) == (2, 6000)  # the two oldest, each with all three files
    assert not any(p.exists() for p in old + mid) and all(p.exists() for p in new)
    assert (tmp_path / "README").exists()


def test_prune_by_age_and_everything(tmp_path: Path) -> None:
    old = _entry(tmp_path, "kernels", "a" * 24, 10, 30)
    new = _entry(tmp_path, "kernels", "b" * 24, 10, 1)
    assert prune.prune(older_than=7, root=tmp_path) == (1, 30)
    assert not old[0].exists() and new[0].exists()
    assert prune.prune(everything=True, root=tmp_path) == (1, 30)
    assert prune.summary(tmp_path).entries == ()


def test_a_write_past_the_bound_prunes_the_cache(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv(prune.MAX_ENV, "0.01")  # 10 kB
    monkeypatch.setattr(prune, "_CHECKED", [False])
    stale = _entry(tmp_path, "kernels", "a" * 24, 20_000, 5)
    store.write(tmp_path / "kernels" / f"mecatrail_kernel_{'d' * 24}.py", "kernel", {}, "x = 1\n")
    assert not stale[0].exists()
    assert (tmp_path / "kernels" / f"mecatrail_kernel_{'d' * 24}.py").exists()


def test_a_bad_bound_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(prune.MAX_ENV, "lots")
    with pytest.raises(MecatrailError, match="MECATRAIL_CACHE_MAX_MB") as error:
        prune.max_bytes()
    assert error.value.field == prune.MAX_ENV


def test_the_cli_shows_and_prunes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    _entry(tmp_path, "kernels", "a" * 24, 500_000, 3)
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    assert "kernels" in out and "1 entries" in out and "1.5 MB" in out
    assert main(["cache", "prune", "--max-mb", "1"]) == 0
    assert "removed 1 entries, 1.5 MB" in capsys.readouterr().out
    assert main(["cache", "prune", "--older-than", "-1"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.parametrize("value", ["inf", "1e400", "nan", "1e9"])
def test_a_bound_too_large_for_the_cli_is_one_line(
    value: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--max-mb inf`` overflowed ``int`` into a traceback; now exit 2 and one line."""
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    assert main(["cache", "prune", "--max-mb", value]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--max-mb" in err and "Traceback" not in err


def test_a_bad_bound_stops_info_before_it_prints(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("MECATRAIL_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv(prune.MAX_ENV, "-1")
    assert main(["cache", "info"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "< 1e9" in err
