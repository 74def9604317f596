"""Writing outputs without losing anything: a reader sees the old file or the new one, never half
of one, and motorsel never deletes or replaces a file it cannot prove it wrote.

- A single output file (`catalog import -o`, `envelope --plot`) is written to a temporary file
  beside it and renamed into place. An existing file is replaced only with `force`; a path that
  is a directory, a symbolic link or a special file (a device, a FIFO) is refused.
- A report directory holds the files motorsel wrote and a manifest (`.motorsel-manifest.json`)
  that records each file's size and SHA-256, and, where motorsel made the folder, the folder's
  device and inode. A file is motorsel's only while its content is what the manifest records;
  only such a file is ever replaced or deleted. Everything else is the user's:
  - A file the new output would replace that motorsel cannot prove it wrote (no manifest
    records it, its content changed since, or an older version's manifest lists it without a
    checksum), or a folder, link or special file of such a name, is refused with or without
    `force`; the one-line message names it and says what to do (move it away, or write
    elsewhere). A directory none of whose files motorsel can prove is "not a motorsel report".
  - Without `force` a directory that holds anything is refused: "holds a motorsel report
    already" where everything in it is motorsel's, "holds files motorsel did not write"
    otherwise.
  - With `force`, a folder motorsel made that holds nothing but its own files is written as a
    whole in a temporary folder, which is swapped into place atomically; the previous report's
    files are then removed one by one, each checked again, and its folder once empty. A folder
    that holds other files too, a folder motorsel did not make (it existed before, or it is a
    copy) and the current directory get the new files in place, each replaced atomically: the
    manifest first records each file's previous and new content, so a run killed half-way leaves
    only files motorsel can prove; a file of the previous report that the new one does not write
    goes; every other file and every folder stays as it was.
  - No folder is deleted unless motorsel made it (its manifest records that very folder; a
    folder is never one of the files), and then only once nothing else is in it. A read-only
    report folder that would be swapped is refused before anything is written. Where something
    fails after the new report is in place, the message says so, and what was left where.
- A manifest of an older version lists names only. Its files cannot be proven unchanged (an
  edited or copied-in file looks the same), so they are never replaced: writing over them is
  refused, with or without `force`, with a message that names them and says to remove them by
  hand if they only hold that old report, or to write elsewhere. That manifest itself is
  motorsel's and is replaced; a file of that name that is not a motorsel manifest is refused.
- Temporary files and folders carry the writing process's id in their name
  (`.NAME.motorsel-tmp-PID-XXXX`); the next write to the same place removes those whose process
  is gone, so a killed run leaves nothing behind once the command runs again. A temporary folder
  gets its files under temporary names first, each renamed once whole, so what a killed run left
  is either a whole file its manifest proves or a temporary file; a temporary folder holding
  anything else stays.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import json
import math
import os
import re
import secrets
import stat
from pathlib import Path

from .errors import Interrupt, OutputError

# file formats a plot can be saved in, by suffix, with the metadata that would make the bytes
# differ from run to run (creation dates) switched off (here, where nothing needs numpy)
PLOT_FORMATS = {
    ".png": ("png", {"Software": None}),
    ".svg": ("svg", {"Date": None}),
    ".pdf": ("pdf", {"CreationDate": None}),
}

MANIFEST = ".motorsel-manifest.json"
# every name motorsel writes into a directory: a manifest (copied, edited) that lists another
# file never makes that file motorsel's, so it is never replaced or removed
OUTPUT_NAMES = frozenset({"report.html", "report.xlsx", "result.json", "front.csv", "front.png",
                          "sweep.csv", "sweep.png"})  # fmt: skip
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
        if Interrupt.seen:  # (as in `_write_whole`)
            raise KeyboardInterrupt
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


# ----------------------------------------------------------------------------- directories


class _Manifest:
    """A manifest motorsel wrote: what each file held (`files`: name -> {"size", "sha256"}, or
    None for a manifest of an older version, which recorded names only), what an interrupted
    in-place write was putting there (`pending`), and the folder motorsel made (its device and
    inode, or None where the folder was there before)."""

    def __init__(self, files: dict, pending: dict, folder: dict | None):
        self.files, self.pending, self.folder = files, pending, folder

    def entries(self, name: str) -> list[dict]:
        """The contents `name` may have and still be the file motorsel wrote."""
        return [e for e in (self.files.get(name), self.pending.get(name)) if e]


def _plain_name(name) -> bool:
    return (
        isinstance(name, str)
        and name not in ("", ".", "..", MANIFEST)
        and "/" not in name
        and "\0" not in name
    )


def _valid_entry(e) -> bool:
    return (
        isinstance(e, dict)
        and isinstance(e.get("size"), int)
        and not isinstance(e.get("size"), bool)
        and isinstance(e.get("sha256"), str)
        and re.fullmatch(r"[0-9a-f]{64}", e["sha256"]) is not None
    )


def _read_manifest(folder: Path) -> _Manifest | None:
    """The manifest motorsel wrote in `folder`, or None where there is none or the file there is
    not one of motorsel's (that file is then foreign like any other)."""
    p = folder / MANIFEST
    try:
        if not stat.S_ISREG(os.lstat(p).st_mode):
            return None
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("written_by") != "motorsel":
        return None
    files = data.get("files")
    if isinstance(files, list):  # an older version's manifest: names, no checksums
        if not all(_plain_name(f) for f in files):
            return None
        return _Manifest(dict.fromkeys(files), {}, None)
    pending = data.get("pending", {})
    folder_id = data.get("folder")
    tables = (files, pending)
    if not all(isinstance(t, dict) for t in tables) or not all(
        _plain_name(k) and _valid_entry(v) for t in tables for k, v in t.items()
    ):
        return None
    if folder_id is not None and not (
        isinstance(folder_id, dict)
        and all(isinstance(folder_id.get(k), int) for k in ("device", "inode"))
    ):
        return None
    return _Manifest(files, pending, folder_id)


def _entry(data: bytes) -> dict:
    return {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def _manifest_bytes(files: dict, folder: dict | None, pending: dict | None = None) -> bytes:
    data = {"written_by": "motorsel", "format": 2, "files": dict(sorted(files.items()))}
    if pending:
        data["pending"] = dict(sorted(pending.items()))
    if folder:
        data["folder"] = folder
    return (json.dumps(data, indent=1) + "\n").encode("utf-8")


def _folder_id(folder: Path) -> dict:
    st = os.stat(folder)
    return {"device": st.st_dev, "inode": st.st_ino}


def _made_by_motorsel(folder: Path, manifest: _Manifest | None) -> bool:
    """True where `folder` is the very folder motorsel made (not a copy, nor a folder that was
    there before motorsel wrote into it)."""
    if manifest is None or manifest.folder is None:
        return False
    try:
        return _folder_id(folder) == manifest.folder
    except OSError:
        return False


def _is_regular(path: Path) -> bool:
    try:
        return stat.S_ISREG(os.lstat(path).st_mode)
    except OSError:
        return False


def _digest(path: Path) -> dict | None:
    """Size and SHA-256 of the regular file `path` (not following a link), or None."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            return None
        h, size = hashlib.sha256(), 0
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
            size += len(chunk)
    return {"size": size, "sha256": h.hexdigest()}


def _matches(path: Path, entries: list[dict]) -> bool:
    """True where `path` is a regular file whose content is one of `entries`."""
    if not entries:
        return False
    try:
        st = os.lstat(path)
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode) or all(e["size"] != st.st_size for e in entries):
        return False
    d = _digest(path)
    return d is not None and any(d == {"size": e["size"], "sha256": e["sha256"]} for e in entries)


def _stale_tmp_file(folder: Path, name: str) -> bool:
    """A temporary file a killed motorsel run left (its name says so, its process is gone)."""
    m = _TMP.match(name)
    return (
        bool(m) and m["kind"] == "tmp" and not _alive(int(m["pid"])) and _is_regular(folder / name)
    )


# what an entry of a directory is: motorsel's own file ("ours", its content as the manifest
# records it), a file motorsel wrote and someone changed since ("changed"), one an older
# version's manifest lists without checksum ("unproven"), anything else that is a regular file
# ("foreign") or not a regular file at all ("not-a-file": a folder, a link, a special file)
def _survey(folder: Path) -> tuple[_Manifest | None, dict[str, str]]:
    manifest = _read_manifest(folder)
    status: dict[str, str] = {}
    for name in os.listdir(folder):
        p = folder / name
        if not _is_regular(p):
            status[name] = "not-a-file"
        elif name == MANIFEST:
            status[name] = "ours" if manifest is not None else "foreign"
        elif manifest is None or (name not in manifest.files and name not in manifest.pending):
            status[name] = "foreign"
        elif name not in OUTPUT_NAMES:  # listed, but not a name motorsel writes: the user's
            status[name] = "foreign"
        elif not manifest.entries(name):
            status[name] = "unproven"
        else:
            status[name] = "ours" if _matches(p, manifest.entries(name)) else "changed"
    return manifest, status


def _listed(names) -> str:
    names = sorted(names)
    shown = ", ".join(names[:5])
    return shown + (f" and {len(names) - 5} more" if len(names) > 5 else "")


def _remove_folder(folder: Path) -> list[str]:
    """Remove the folder `folder` if motorsel made it, with the files in it that motorsel wrote
    (and temporary files of killed runs); returns what stays (nothing where it is gone). A file
    motorsel cannot prove it wrote, and any sub-folder, stays, and with them the folder."""
    manifest = _read_manifest(folder)
    made = _made_by_motorsel(folder, manifest)
    kept = []
    for name in sorted(os.listdir(folder)):
        p = folder / name
        if name == MANIFEST and manifest is not None:
            continue
        if _stale_tmp_file(folder, name) or (
            made and manifest is not None and _matches(p, manifest.entries(name))
        ):
            p.unlink()
        else:
            kept.append(name)
    if manifest is not None:
        if kept or not made:  # the folder stays: so does what says whose files these are
            return kept + [MANIFEST]
        (folder / MANIFEST).unlink()
    if kept:
        return kept
    # motorsel made it, or it is a temporary folder of a killed run that held nothing else
    os.rmdir(folder)
    return []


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
        try:
            mode = os.lstat(p).st_mode
            if stat.S_ISDIR(mode):
                if m["kind"] == "old" and not os.path.lexists(folder / m["name"]):
                    # killed between the two renames of a swap: the previous report goes back
                    os.rename(p, folder / m["name"])
                else:
                    _remove_folder(p)
            elif stat.S_ISREG(mode) and m["kind"] == "tmp":
                p.unlink()
        except OSError:
            continue  # left for a later run (or the user) to remove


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


class DirectoryPlan:
    """How `write_directory` writes into a directory (what `check_directory` found there)."""

    def __init__(self, path, given, way, *, previous=None, old=(), folder=None):
        self.path: Path = path  # absolute
        self.given: str = given  # as the user wrote it, for messages
        self.way: str = way  # "new", "swap" or "in-place"
        self.previous: dict = previous or {}  # motorsel's files there now: name -> size, sha256
        self.old: frozenset[str] = frozenset(old)  # of those, what the new output does not write
        self.folder: dict | None = folder  # the folder motorsel made, in-place


def check_directory(
    out: str | Path, names: list[str] | tuple[str, ...], *, force: bool, what: str = "report"
) -> DirectoryPlan:
    """Decide how the files `names` may be written into the directory `out`, or raise
    `OutputError` (see the module docstring). What a killed run left beside or in `out` is
    cleaned up first."""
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
        return DirectoryPlan(out, str(given), "new")
    try:
        manifest, status = _survey(out)
    except OSError as e:
        raise OutputError(f"{given}: cannot read the directory ({e.strerror})") from None
    _refuse_what_is_not_ours(given, status, set(names) | {MANIFEST}, what)
    foreign = {n for n, s in status.items() if s != "ours"}
    if status and not force:
        if foreign:
            raise OutputError(
                f"{given}: holds files motorsel did not write ({_listed(foreign)}); choose an "
                f"empty or new directory, or pass --force to replace only motorsel's {what} files "
                "in it"
            )
        raise OutputError(f"{given}: holds a motorsel {what} already; pass --force to replace it")
    previous = {}
    for name, s in status.items():
        if s == "ours" and name != MANIFEST and (d := _digest(out / name)) is not None:
            previous[name] = d
    old = set(previous) - set(names)
    made = _made_by_motorsel(out, manifest)
    if foreign or not made or _is_cwd_or_above(out):
        return DirectoryPlan(
            out, str(given), "in-place", previous=previous, old=old,
            folder=manifest.folder if made else None,
        )  # fmt: skip
    if not os.access(out, os.W_OK | os.X_OK):
        raise OutputError(
            f"{given}: is read-only, so motorsel could not remove the previous {what} from it "
            f"after putting the new one in its place; nothing was changed: make it writable "
            f"(chmod u+w {given}), or write the {what} into another directory"
        )
    return DirectoryPlan(out, str(given), "swap", previous=previous, old=old)


def _refuse_what_is_not_ours(given, status, writes, what) -> None:
    """Raise `OutputError` where writing `writes` would replace something motorsel cannot prove
    it wrote. That holds with or without --force; the message names the file."""
    clash = {n: status[n] for n in writes if n in status and status[n] != "ours"}
    if not clash:
        return
    again = f"with or without --force: move {{}} away, or write the {what} into another directory"
    for name, s in sorted(clash.items()):
        p = Path(given) / name
        if s == "not-a-file":
            raise OutputError(
                f"{p}: is not a regular file (a folder, a link or a special file); motorsel "
                f"never replaces or deletes it, " + again.format("it")
            )
        if name == MANIFEST:
            raise OutputError(
                f"{p}: is not a manifest motorsel wrote (or one it can read); motorsel never "
                "replaces it, " + again.format("it")
            )
        if s == "changed":
            raise OutputError(
                f"{p}: changed since motorsel wrote it (its content no longer matches the "
                f"{what}'s {MANIFEST}); motorsel never replaces or deletes such a file, "
                + again.format("it")
            )
    proven = any(s == "ours" and n != MANIFEST for n, s in status.items())
    unproven = sorted(n for n, s in clash.items() if s == "unproven")
    if unproven:
        they = "it" if len(unproven) == 1 else "them"
        raise OutputError(
            f"{given}: not a {what} motorsel can prove it wrote: {_listed(unproven)} "
            f"{'is' if len(unproven) == 1 else 'are'} listed by the {MANIFEST} of an older "
            f"motorsel version, which records no checksums, so motorsel cannot tell whether "
            f"{they} changed since and never replaces {they}, with or without --force: remove "
            f"{they} by hand if {they} only {'holds' if they == 'it' else 'hold'} that old "
            f"{what}, or write the {what} into another directory"
        )
    foreign = sorted(clash)
    it = "it" if len(foreign) == 1 else "them"
    lead = f"{given}: " + ("" if proven else f"not a motorsel {what}: ")
    raise OutputError(
        lead + f"{_listed(foreign)} {'is' if len(foreign) == 1 else 'are'} not "
        f"{'a file' if len(foreign) == 1 else 'files'} motorsel wrote (no {MANIFEST} records "
        f"{it} with a checksum); motorsel never replaces {it}, " + again.format(it)
    )


def write_directory(
    out: str | Path, files: dict[str, bytes], *, force: bool, what: str = "report"
) -> Path:
    """Write `files` (name -> content) into the directory `out` with a manifest, losing nothing
    (see the module docstring). Raises `OutputError` where that cannot be done, and where
    something went wrong after the new files were in place, says what is where."""
    assert set(files) <= OUTPUT_NAMES, set(files) - OUTPUT_NAMES  # (a new output: name it there)
    plan = check_directory(out, tuple(files), force=force, what=what)
    entries = {name: _entry(data) for name, data in files.items()}
    try:
        plan.path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"{plan.given}: cannot create {e.filename} ({e.strerror})") from None
    if plan.way == "in-place":
        _write_in_place(plan, files, entries, what)
    else:
        _write_whole(plan, files, entries, what)
    return plan.path


def _put(folder: Path, name: str, data: bytes) -> None:
    """Write a file in the temporary folder: under a temporary name, then renamed, so that a
    file there under its own name is always whole (a killed run's folder can be proven ours)."""
    tmp = folder / _tmp_name(name)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, folder / name)


def _discard(tmp: Path, names) -> None:
    """Remove the temporary folder this run made, with what this run wrote into it."""
    if not os.path.isdir(tmp) or os.path.islink(tmp):
        return
    with contextlib.suppress(OSError):
        for entry in os.listdir(tmp):
            m = _TMP.match(entry)
            if (entry in names or (m and int(m["pid"]) == os.getpid())) and _is_regular(
                tmp / entry
            ):
                (tmp / entry).unlink()
        os.rmdir(tmp)


def _write_whole(plan: DirectoryPlan, files, entries, what: str) -> None:
    """Write everything into a temporary folder beside the directory, then rename it into place
    or swap it with the previous report, whose folder then goes (only motorsel's files were
    in it, and motorsel made it)."""
    out = plan.path
    tmp = out.parent / _tmp_name(out.name)
    swapped = None
    try:
        tmp.mkdir()
        # the manifest first: a half-written temporary folder is recognisable as ours
        _put(tmp, MANIFEST, _manifest_bytes(entries, _folder_id(tmp)))
        for name, data in files.items():
            _put(tmp, name, data)
        umask = os.umask(0)
        os.umask(umask)
        tmp.chmod(0o777 & ~umask)
        _fsync_dir(tmp)
        if Interrupt.seen:  # a Ctrl-C that Python swallowed on the way: the previous output
            raise KeyboardInterrupt  # stays
        if plan.way == "new":
            if os.path.lexists(out):  # made since the check: a rename would replace an empty one
                raise FileExistsError(errno.EEXIST, f"appeared while the {what} was written", out)
            os.rename(tmp, out)
        elif _exchange(tmp, out):
            swapped = tmp  # now the previous report
        else:
            swapped = out.parent / _tmp_name(out.name, "old")
            os.rename(out, swapped)
            try:
                os.rename(tmp, out)
            except BaseException:
                os.rename(swapped, out)
                swapped = None
                raise
    except BaseException as e:
        if swapped is None:
            _discard(tmp, [MANIFEST, *files])
        if isinstance(e, OSError) and swapped is None:
            raise OutputError(
                f"{plan.given}: could not write the {what} ({e.strerror}: {e.filename}); "
                "nothing there was changed"
            ) from None
        raise
    _fsync_dir(out.parent)
    if swapped is None:
        return
    try:
        kept, why = _remove_folder(swapped), None
    except OSError as e:
        kept, why = None, f"{e.strerror}: {e.filename}"
    if kept or why:
        because = why or f"it holds files motorsel cannot prove it wrote: {_listed(kept)}"
        raise OutputError(
            f"{plan.given}: the new {what} is in place, but the previous one could not be "
            f"removed ({because}); it was left in {swapped}: look through it, then delete it "
            "by hand"
        )


def _write_in_place(plan: DirectoryPlan, files, entries, what: str) -> None:
    """Replace motorsel's own files in a directory that holds other files too (or a folder
    motorsel did not make, or the current one), one at a time, each atomically. The manifest
    first lists each file's previous and new content, so a run killed half-way leaves files
    that are all provably motorsel's; the final manifest last."""
    out = plan.path
    done: list[str] = []
    current = MANIFEST
    try:
        atomic_write_bytes(out / MANIFEST, _manifest_bytes(plan.previous, plan.folder, entries))
        for current in sorted(files):
            p = out / current
            # checked again just before: the file may have been edited since the check
            if os.path.lexists(p) and not _matches(p, [e for e in [plan.previous.get(current)]
                                                       if e]):  # fmt: skip
                raise OutputError(
                    f"{p}: changed while the {what} was written; it was left as it is"
                    + (f" ({', '.join(done)} are new)" if done else "")
                    + f": move it away, or write the {what} into another directory"
                )
            atomic_write_bytes(p, files[current])
            done.append(current)
        for current in sorted(plan.old):
            p = out / current
            if _matches(p, [plan.previous[current]]):
                p.unlink()
        current = MANIFEST
        atomic_write_bytes(out / MANIFEST, _manifest_bytes(entries, plan.folder))
    except OSError as e:
        state = (
            f"{', '.join(done)} {'is' if len(done) == 1 else 'are'} new, the others as before"
            if done
            else "no file was changed"
        )
        raise OutputError(
            f"{plan.given}: writing the {what} failed at {current} ({e.strerror}); {state}"
        ) from None


# ----------------------------------------------------------------------------- JSON


def finite(x):
    """JSON has no inf or NaN: those become null (recursively); -0.0 becomes 0.0 (a speed of
    "-0" is no speed)."""
    if isinstance(x, float):
        return x + 0.0 if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [finite(v) for v in x]
    return x


def to_json(obj, indent: int | None = None) -> str:
    return json.dumps(finite(obj), allow_nan=False, indent=indent)


ZIP_MAGIC = b"PK\x03\x04"  # an .xlsx workbook is a zip archive
XLS_MAGIC = b"\xd0\xcf\x11\xe0"  # an old .xls workbook (OLE2)


def not_csv(path: Path) -> str | None:
    """Why a file named .csv is not CSV text (an Excel workbook renamed), or None."""
    try:
        with open(path, "rb") as fh:
            block = fh.read(4096)
    except OSError:
        return None
    head = block[:4]
    if head == ZIP_MAGIC:
        return "an Excel workbook (.xlsx, a zip archive), not CSV text; rename it to .xlsx"
    if head == XLS_MAGIC:
        return "an old Excel workbook (.xls), not CSV text; save it as .xlsx or .csv"
    if block[:2] in (b"\xff\xfe", b"\xfe\xff") or (
        len(block) >= 8 and block[1::2].count(0) > len(block) // 4
    ):  # (Excel's "Unicode Text" and other UTF-16 exports: every other byte a NUL)
        return "UTF-16 text, not UTF-8 CSV; save it as CSV UTF-8 (comma delimited)"
    control = [k for k, b in enumerate(block) if b < 32 and b not in (9, 10, 13)]
    if control and (control[0] == 0 or len(control) > max(2, len(block) // 100)):
        # (text has tabs and line ends; control bytes from its start, or many, are binary
        # data; a stray one in a cell is named with its row and column where it is read)
        k = control[0]
        return f"binary data (byte 0x{block[k]:02x} at offset {k}), not CSV text"
    return None
