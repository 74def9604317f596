"""A cache of validated catalogues on disk, so that every command after the first starts fast.

The key is a SHA-256 over motorsel's version, this cache's format, the source of the code that
validates (this package and units.py) and every catalogue file's name and bytes: a changed,
added or removed file gives another key, so a stale entry is never used, and every set of
catalogue files (the shipped ones, a user's directory beside them) has its own
entry. An entry that cannot be read back whole, or whose stored key differs, is rebuilt, never
trusted. The cache lives in `$MOTORSEL_CACHE_DIR`, else `$XDG_CACHE_HOME/motorsel`, else
`~/.cache/motorsel`; `MOTORSEL_CACHE_DIR=off` turns it off. It holds pickles of motorsel's own
objects, written and read by the same user: keep it a directory only you can write to. A cache
that cannot be written (read-only home, full disk) is silently skipped.
"""

from __future__ import annotations

import hashlib
import os
import pickle
from collections.abc import Callable, Sequence
from pathlib import Path

from ..limits import max_pairs
from ..version import __version__

FORMAT = 4  # bump when the cached objects change shape
KEEP = 8  # entries kept; older ones are removed


def cache_dir() -> Path | None:
    env = os.environ.get("MOTORSEL_CACHE_DIR")
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "none") else Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return Path(xdg) / "motorsel" if xdg else Path.home() / ".cache" / "motorsel"


def _code_hash():
    """A hash over motorsel's version, this cache's format, the limit on compatible pairs
    (which decides which rows are refused) and the source of the code that validates: a
    changed rule is never answered from an entry that the old rules wrote (during development
    the version does not change)."""
    h = hashlib.sha256(f"motorsel {__version__} cache {FORMAT} {max_pairs()}\n".encode())
    here = Path(__file__).resolve().parent
    for src in sorted([*here.glob("*.py"), here.parent / "units.py"]):
        h.update(src.read_bytes())
    return h


def key_of(files: Sequence[Path]) -> str | None:
    """The cache key of a set of catalogue files (None where one cannot be read)."""
    h = _code_hash()
    for f in files:
        try:
            data = Path(f).read_bytes()
        except OSError:
            return None
        h.update(f"{os.path.abspath(f)}\n{len(data)}\n".encode())
        h.update(data)
    return h.hexdigest()


def cached(files: Sequence[Path], build: Callable[[], object], summarise=None, *,
           summary_only: bool = False) -> object:  # fmt: skip
    """`build()`'s result for these files, from the cache where a valid entry exists. An entry
    also holds `summarise(value)` apart, so that `summary_only` reads that without unpickling
    the value (what `catalog validate` prints needs no parts)."""
    folder = cache_dir()
    key = key_of(files) if folder is not None else None
    if folder is None or key is None:
        value = build()
        return summarise(value) if summary_only else value
    path = folder / f"catalog-{key[:40]}.pickle"
    try:
        stored_key, summary, body = pickle.loads(path.read_bytes())
        if stored_key == key:
            return summary if summary_only else pickle.loads(body)
    except Exception:  # missing, truncated, corrupt or foreign: rebuild
        pass
    value = build()
    summary = summarise(value) if summarise is not None else None
    _store(folder, path, key, summary, value)
    return summary if summary_only else value


def _store(folder: Path, path: Path, key: str, summary: object, value: object,
           pattern: str = "catalog-*.pickle", keep: int = KEEP) -> None:  # fmt: skip
    from ..fileio import atomic_write_bytes

    try:
        folder.mkdir(parents=True, exist_ok=True)
        body = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        atomic_write_bytes(
            path, pickle.dumps((key, summary, body), protocol=pickle.HIGHEST_PROTOCOL)
        )
        entries = sorted(folder.glob(pattern), key=lambda p: p.stat().st_mtime)
        for old in entries[:-keep]:
            old.unlink(missing_ok=True)
    except OSError:
        pass  # no cache then; nothing is lost


KEEP_TABLES = 64  # one file's checked rows each (the shipped files, a few users' files)


def cached_table(path: Path, display: str, build: Callable[[], object]) -> object:
    """`build()`'s result for one catalogue file (its rows read and checked on their own), from
    the cache where a valid entry exists: a user's directory beside the shipped catalogues then
    re-checks only its own files. The key holds the file's bytes and the name it is shown by
    (problems and parts carry it)."""
    folder = cache_dir()
    if folder is None:
        return build()
    try:
        data = Path(path).read_bytes()
    except OSError:
        return build()
    h = _code_hash()
    h.update(f"table\n{display}\n{len(data)}\n".encode())
    h.update(data)
    key = h.hexdigest()
    entry = folder / f"table-{key[:40]}.pickle"
    try:
        stored_key, _, body = pickle.loads(entry.read_bytes())
        if stored_key == key:
            return pickle.loads(body)
    except Exception:  # missing, truncated, corrupt or foreign: rebuild
        pass
    value = build()
    _store(folder, entry, key, None, value, pattern="table-*.pickle", keep=KEEP_TABLES)
    return value
