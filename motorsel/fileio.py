"""Writing outputs without losing anything: a reader sees the old file or the new one, never half
of one, and motorsel never deletes or replaces a file it did not write.

- A single output file (`catalog import -o`, `envelope --plot`) is written to a temporary file
  beside it and renamed into place. An existing file is replaced only with `force`; a path that
  is a directory, a symbolic link or a special file (a device, a FIFO) is refused.
- A report directory holds the files motorsel wrote and a manifest (`.motorsel-manifest.json`)
  that lists them. A new or empty directory, or one that holds only a previous report (with
  `force`), is written as a whole in a temporary directory and swapped into place atomically.
  A directory that also holds other files is refused; with `force` only the files of the
  manifest are replaced, each atomically, and every other file is left as it was.
- Temporary files and folders carry the writing process's id in their name
  (`.NAME.motorsel-tmp-PID-XXXX`); the next write to the same place removes those whose process
  is gone, so a killed run leaves nothing behind once the command runs again.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import json
import math
import os
import re
import secrets
import shutil
import stat
from pathlib import Path

from .errors import OutputError

# file formats a plot can be saved in, by suffix, with the metadata that would make the bytes
# differ from run to run (creation dates) switched off (here, where nothing needs numpy)
PLOT_FORMATS = {
    ".png": ("png", {"Software": None}),
    ".svg": ("svg", {"Date": None}),
    ".pdf": ("pdf", {"CreationDate": None}),
}

MANIFEST = ".motorsel-manifest.json"
# what reports written before the manifest existed contain; such a directory is motorsel's own
_LEGACY_REPORT_FILES = frozenset({"report.html", "report.xlsx", "result.json"})
_TMP = re.compile(r"^\.(?P<name>.*)\.motorsel-(?P<kind>tmp|old)-(?P<pid>\d+)-[0-9a-f]{8}$")


def _tmp_name(name: str, kind: str = "tmp") -> str:
    return f".{name}.motorsel-{kind}-{os.getpid()}-{secrets.token_hex(4)}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


# ----------------------------------------------------------------------------- single files


def check_output_file(path: str | Path, *, force: bool, option: str = "--force") -> Path:
    """Raise `OutputError` unless `path` may be written: it does not exist, or it is a regular
    file and `force` is set. Returns the path."""
    path = Path(path)
    if path.is_symlink():
        raise OutputError(f"{path}: is a symbolic link; give the path of a regular file")
    if not path.exists():
        if path.parent.exists() and not path.parent.is_dir():
            raise OutputError(f"{path}: {path.parent} is not a directory")
        return path
    mode = path.stat().st_mode
    if stat.S_ISDIR(mode):
        raise OutputError(f"{path}: is a directory; give the path of a file")
    if not stat.S_ISREG(mode):
        raise OutputError(f"{path}: is a special file (device, FIFO or socket); refusing to write")
    if not force:
        raise OutputError(f"{path}: exists; pass {option} to overwrite it")
    return path


def remove_stale(folder: Path, name: str | None = None) -> None:
    """Remove temporary files and folders that a killed motorsel run left in `folder` (only
    those whose process is gone; with `name`, only those made for that output)."""
    try:
        entries = os.listdir(folder)
    except OSError:
        return
    for entry in entries:
        m = _TMP.match(entry)
        if not m or (name is not None and m["name"] != name) or _alive(int(m["pid"])):
            continue
        p = folder / entry
        if p.is_symlink() or not p.exists():
            continue
        if p.is_dir():
            if m["kind"] == "old" and not (folder / m["name"]).exists():
                # killed between the two renames of a swap: the previous report goes back
                os.replace(p, folder / m["name"])
            elif _only_motorsel_files(p):
                shutil.rmtree(p, ignore_errors=True)
        elif p.is_file():
            p.unlink(missing_ok=True)


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write `data` to a temporary file beside `path`, then rename it into place. The caller
    checks first (`check_output_file`) whether `path` may be replaced."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(path.parent, path.name)
    tmp = path.parent / _tmp_name(path.name)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


# ----------------------------------------------------------------------------- directories


def _manifest_files(folder: Path) -> set[str] | None:
    """The files a motorsel manifest in `folder` lists, or None where there is none (or it is not
    one of ours)."""
    p = folder / MANIFEST
    if p.is_symlink() or not p.is_file():
        return None
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
        files = data["files"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not isinstance(files, list) or not all(isinstance(f, str) and "/" not in f for f in files):
        return None
    return set(files)


def _ours(folder: Path) -> set[str]:
    """The entries of `folder` that motorsel wrote."""
    listed = _manifest_files(folder)
    if listed is not None:
        return listed | {MANIFEST}
    entries = set(os.listdir(folder))
    return entries if entries <= _LEGACY_REPORT_FILES else set()


def _only_motorsel_files(folder: Path) -> bool:
    """True where `folder` holds nothing but files motorsel wrote (no sub-folder)."""
    entries = set(os.listdir(folder))
    return entries <= _ours(folder) and not any((folder / e).is_dir() for e in entries)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directories atomically (Linux renameat2 RENAME_EXCHANGE); False where the system
    cannot."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    rc = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _is_cwd_or_above(path: Path) -> bool:
    cwd = Path.cwd().resolve()
    p = path.resolve()
    return p == cwd or p in cwd.parents


def check_directory(
    out: str | Path, names: list[str] | tuple[str, ...], *, force: bool, what: str = "report"
) -> tuple[Path, str, set[str]]:
    """Decide how the files `names` may be written into the directory `out`, or raise
    `OutputError`. Returns the absolute path, the way ("new", "swap" or "in-place") and the
    files of a previous output there that the new one does not write again. What a killed
    run left beside or in `out` is cleaned up first."""
    given = Path(out)
    if given.is_symlink():
        raise OutputError(
            f"{given}: is a symbolic link; give the path of a directory to write the {what} into"
        )
    out = Path(os.path.abspath(given))
    if not out.name:
        raise OutputError(f"{given}: cannot write a {what} into the file-system root")
    remove_stale(out.parent, out.name)
    if out.is_dir() and not out.is_symlink():
        remove_stale(out)
    if out.exists() and not out.is_dir():
        raise OutputError(
            f"{given}: exists and is not a directory (a {what} is a directory of files: "
            f"{', '.join(sorted(names))})"
        )
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputError(f"{given}: {parent} is not a directory")
            break
    if not out.exists():
        return out, "new", set()
    entries = set(os.listdir(out))
    ours = _ours(out)
    foreign = sorted(entries - ours)
    if entries and not force:
        if foreign:
            shown = ", ".join(foreign[:5])
            if len(foreign) > 5:
                shown += f" and {len(foreign) - 5} more"
            raise OutputError(
                f"{given}: holds files motorsel did not write ({shown}); choose an empty or new "
                f"directory, or pass --force to replace only motorsel's {what} files in it"
            )
        raise OutputError(f"{given}: holds a motorsel {what} already; pass --force to replace it")
    old = ours - set(names) - {MANIFEST}
    if foreign or _is_cwd_or_above(out):
        for name in names:
            p = out / name
            if p.is_symlink() or (p.exists() and not p.is_file()):
                raise OutputError(f"{p}: is not a regular file; refusing to replace it")
        return out, "in-place", old
    return out, "swap", old


def write_directory(
    out: str | Path, files: dict[str, bytes], *, force: bool, what: str = "report"
) -> Path:
    """Write `files` (name -> content) into the directory `out` with a manifest, losing nothing
    (see the module docstring). Raises `OutputError` where that cannot be done."""
    path, way, old = check_directory(out, tuple(files), force=force, what=what)
    path.parent.mkdir(parents=True, exist_ok=True)
    manifest = json.dumps({"written_by": "motorsel", "files": sorted(files)}, indent=1)
    # the manifest first: a half-written temporary folder is recognisable as ours
    content = {MANIFEST: manifest.encode("utf-8"), **files}
    if way == "in-place":
        _write_in_place(path, content, old=old)
    else:
        _write_whole(path, content, swap=way == "swap")
    return path


def _write_whole(out: Path, content: dict[str, bytes], *, swap: bool) -> None:
    tmp = out.parent / _tmp_name(out.name)
    tmp.mkdir()
    try:
        for name, data in content.items():
            with open(tmp / name, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)
        _fsync_dir(tmp)
        if not swap:
            os.rename(tmp, out)
        elif _exchange(tmp, out):
            shutil.rmtree(tmp)  # now the previous report
        else:
            old = out.parent / _tmp_name(out.name, "old")
            os.rename(out, old)
            os.rename(tmp, out)
            shutil.rmtree(old)
        _fsync_dir(out.parent)
    except BaseException:
        if tmp.exists() and not tmp.is_symlink():
            shutil.rmtree(tmp, ignore_errors=True)
        raise


def _write_in_place(out: Path, content: dict[str, bytes], *, old: set[str]) -> None:
    """Replace motorsel's own files in a directory that holds other files too, one at a time,
    each atomically; the manifest last."""
    for name, data in sorted(content.items(), key=lambda kv: kv[0] == MANIFEST):
        atomic_write_bytes(out / name, data)
    for name in old:
        p = out / name
        if p.is_file() and not p.is_symlink():
            p.unlink()


# ----------------------------------------------------------------------------- JSON


def finite(x):
    """JSON has no inf or NaN: those become null (recursively)."""
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [finite(v) for v in x]
    return x


def to_json(obj, indent: int | None = None) -> str:
    return json.dumps(finite(obj), allow_nan=False, indent=indent)
