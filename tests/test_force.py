"""--force replaces only what motorsel can prove it wrote: the manifest records each file's
SHA-256 and size, and a file whose content is not what it records (the user's own file of a
report's name, a report file edited or copied over, a folder of that name, a file an older
version's manifest lists without checksum) is never replaced or deleted, with or without --force.
Each test writes through the CLI and checks that the user's file is byte for byte as it was."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest
from conftest import REPO

import motorsel.fileio as fileio
from motorsel.cli import main
from motorsel.fileio import MANIFEST

REPORT_FILES = {"report.html", "report.xlsx", "result.json", MANIFEST}


@pytest.fixture(scope="module")
def records(tmp_path_factory) -> tuple[Path, Path]:
    """Two saved result.json of the shipped 2-link example that render differently (their time
    stamps differ), so a replaced report can be told from the previous one."""
    d = tmp_path_factory.mktemp("rec")
    task = REPO / "examples" / "planar2" / "task.toml"
    assert main(["evaluate", str(task), "--report", str(d / "r")]) == 0
    first = d / "r" / "result.json"
    rec = json.loads(first.read_text())
    rec["generated_at"] = "2001-02-03 04:05:06 UTC"
    second = d / "second.json"
    second.write_text(fileio.to_json(rec, indent=1))
    return first, second


def _report(result: Path, out: Path, *force: str) -> int:
    return main(["report", str(result), "-o", str(out), *force])


def _written(capsys, result: Path, out: Path, *force: str) -> None:
    assert _report(result, out, *force) == 0
    assert "report written" in capsys.readouterr().err


def _error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("motorsel: error: "), err
    return err


def _snapshot(d: Path) -> dict[str, bytes | None]:
    """Every entry under `d` with its bytes (None for a folder)."""
    return {
        str(p.relative_to(d)): None if p.is_dir() else p.read_bytes() for p in sorted(d.rglob("*"))
    }


def _hidden(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if ".motorsel-" in p.name and p.name != MANIFEST)


@pytest.mark.parametrize(
    "name, content",
    [
        ("report.html", b"<html><body>my own report, by hand</body></html>\n"),
        ("result.json", b'{"tool": "another tool", "result": 42}\n'),
    ],
)
def test_a_directory_with_only_a_users_file_of_a_reports_name_is_not_a_motorsel_report(
    records, tmp_path, capsys, name, content
):
    out = tmp_path / "out"
    out.mkdir()
    (out / name).write_bytes(content)
    before = _snapshot(out)
    for force in ((), ("--force",)):
        assert _report(records[0], out, *force) == 2
        err = _error(capsys)
        assert "not a motorsel report" in err and "holds a motorsel report already" not in err
        assert f"{name} is not a file motorsel wrote" in err
        assert "with or without --force" in err and "move it away" in err
        assert _snapshot(out) == before
    assert (out / name).read_bytes() == content
    assert _hidden(tmp_path) == []


def test_a_users_file_copied_over_a_report_file_is_never_replaced(records, tmp_path, capsys):
    """The manifest names report.html, but what is there now is the user's (copied over it):
    its checksum differs, so the file is not motorsel's."""
    out = tmp_path / "out"
    _written(capsys, records[0], out)
    mine = b"<html>the page I copied here</html>\n"
    (out / "report.html").write_bytes(mine)
    before = _snapshot(out)
    for force in ((), ("--force",)):
        assert _report(records[1], out, *force) == 2
        err = _error(capsys)
        assert f"{out / 'report.html'}: changed since motorsel wrote it" in err
        assert "with or without --force: move it away" in err
        assert _snapshot(out) == before
    assert (out / "report.html").read_bytes() == mine


@pytest.mark.parametrize("manifest", ["older", "edited"])
def test_a_manifest_that_names_a_users_file_does_not_get_it_deleted(
    records, tmp_path, capsys, manifest
):
    """A manifest lists notes.txt (an older version's list of names, or today's manifest with
    the name added by hand): the new report does not write notes.txt, and it stays."""
    out = tmp_path / "out"
    out.mkdir()
    notes = b"my notes, not motorsel's\n"
    (out / "notes.txt").write_bytes(notes)
    if manifest == "older":
        data = {"written_by": "motorsel", "files": ["notes.txt"]}
    else:
        data = {
            "written_by": "motorsel",
            "format": 2,
            "files": {"notes.txt": {"size": 3, "sha256": "0" * 64}},
        }
    (out / MANIFEST).write_text(json.dumps(data))
    assert _report(records[0], out) == 2
    assert "holds files motorsel did not write (notes.txt" in _error(capsys)
    _written(capsys, records[0], out, "--force")
    assert (out / "notes.txt").read_bytes() == notes
    assert {p.name for p in out.iterdir()} == REPORT_FILES | {"notes.txt"}
    written = json.loads((out / MANIFEST).read_text())["files"]
    assert set(written) == REPORT_FILES - {MANIFEST}  # notes.txt is no longer claimed
    _written(capsys, records[1], out, "--force")  # and again: still kept
    assert (out / "notes.txt").read_bytes() == notes


@pytest.mark.parametrize("listed", [False, True])
def test_a_users_folder_named_like_a_report_file_is_never_deleted(
    records, tmp_path, capsys, listed
):
    """A folder report.xlsx/ of the user's, alone or in place of a previous report's file that
    the manifest lists: motorsel never deletes a folder."""
    out = tmp_path / "out"
    if listed:
        _written(capsys, records[0], out)
        (out / "report.xlsx").unlink()
    (out / "report.xlsx").mkdir(parents=True)
    (out / "report.xlsx" / "sheet.csv").write_bytes(b"a,b\n1,2\n")
    before = _snapshot(out)
    for force in ((), ("--force",)):
        assert _report(records[1], out, *force) == 2
        err = _error(capsys)
        assert f"{out / 'report.xlsx'}: is not a regular file" in err
        assert "never replaces or deletes it, with or without --force" in err
        assert _snapshot(out) == before
    assert _hidden(tmp_path) == []


def test_a_report_of_an_older_version_is_refused_with_what_to_do(records, tmp_path, capsys):
    """An older version's manifest lists names without checksums: the files cannot be proven
    unchanged, so they are named and left to the user."""
    out = tmp_path / "old"
    out.mkdir()
    files = {"report.html": b"old html", "report.xlsx": b"old xlsx", "result.json": b"{}"}
    for name, data in files.items():
        (out / name).write_bytes(data)
    (out / MANIFEST).write_text(json.dumps({"written_by": "motorsel", "files": sorted(files)}))
    before = _snapshot(out)
    for force in ((), ("--force",)):
        assert _report(records[0], out, *force) == 2
        err = _error(capsys)
        assert "not a report motorsel can prove it wrote" in err
        assert "report.html, report.xlsx, result.json are listed by the" in err
        assert "older motorsel version, which records no checksums" in err
        assert "remove them by hand" in err and "another directory" in err
        assert _snapshot(out) == before


def test_an_older_report_without_manifest_is_not_motorsels(records, tmp_path, capsys):
    """What reports written before the manifest existed hold is what any user could name their
    files: nothing proves motorsel wrote them."""
    out = tmp_path / "old"
    out.mkdir()
    for name in ("report.html", "report.xlsx", "result.json"):
        (out / name).write_text("old")
    before = _snapshot(out)
    assert _report(records[0], out, "--force") == 2
    err = _error(capsys)
    assert "not a motorsel report: report.html, report.xlsx, result.json are not files" in err
    assert _snapshot(out) == before


def test_force_replaces_a_previous_report_and_refuses_once_a_file_is_edited(
    records, tmp_path, capsys
):
    out = tmp_path / "out"
    _written(capsys, records[0], out)
    first = _snapshot(out)
    assert _report(records[1], out) == 2
    assert "holds a motorsel report already; pass --force" in _error(capsys)
    _written(capsys, records[1], out, "--force")  # the previous report goes, as a whole
    second = _snapshot(out)
    assert set(second) == REPORT_FILES
    assert second["result.json"] != first["result.json"]
    assert second["result.json"] == records[1].read_bytes()
    manifest = json.loads(second[MANIFEST])
    for name, entry in manifest["files"].items():
        assert entry["size"] == len(second[name])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # nothing hidden left

    edited = second["report.html"].replace(b"</body>", b"<p>my remarks</p></body>")
    (out / "report.html").write_bytes(edited)
    before = _snapshot(out)
    assert _report(records[0], out, "--force") == 2
    err = _error(capsys)
    assert f"{out / 'report.html'}: changed since motorsel wrote it" in err
    assert "move it away" in err
    assert _snapshot(out) == before
    (out / "report.html").rename(tmp_path / "remarks.html")  # as the message says
    _written(capsys, records[0], out, "--force")
    assert (tmp_path / "remarks.html").read_bytes() == edited
    assert (out / "result.json").read_bytes() == records[0].read_bytes()


def test_a_copy_of_a_report_is_replaced_in_place(records, tmp_path, capsys):
    """A copied report's files are motorsel's (their checksums match), its folder is not: the
    files are replaced one by one and the folder stays."""
    import shutil

    out = tmp_path / "out"
    _written(capsys, records[0], out)
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    inode = copy.stat().st_ino
    _written(capsys, records[1], copy, "--force")
    assert copy.stat().st_ino == inode
    assert (copy / "result.json").read_bytes() == records[1].read_bytes()
    assert {p.name for p in copy.iterdir()} == REPORT_FILES


def _read_only(d: Path) -> None:
    for p in [d, *d.iterdir()]:
        p.chmod(p.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


def _writable(d: Path) -> None:
    for p in [d, *d.iterdir()]:
        p.chmod(p.stat().st_mode | stat.S_IWUSR)


def test_a_read_only_previous_report_is_refused_before_anything_is_written(
    records, tmp_path, capsys, monkeypatch
):
    out = tmp_path / "out"
    _written(capsys, records[0], out)
    _read_only(out)
    if os.geteuid() == 0:  # root may write anything: let the check see what a user would
        real = os.access
        monkeypatch.setattr(
            fileio.os, "access", lambda p, mode: False if Path(p) == out else real(p, mode)
        )
    before = _snapshot(out)
    try:
        assert _report(records[1], out, "--force") == 2
        err = _error(capsys)
        assert f"{out}: is read-only" in err and "nothing was changed" in err
        assert "chmod u+w" in err
        assert _snapshot(out) == before
        assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    finally:
        _writable(out)


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores file permissions")
def test_a_read_only_previous_report_for_real(records, tmp_path, capsys):
    out = tmp_path / "out"
    _written(capsys, records[0], out)
    _read_only(out)
    try:
        assert _report(records[1], out, "--force") == 2
        assert "is read-only" in _error(capsys)
        assert (out / "result.json").read_bytes() == records[0].read_bytes()
        assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    finally:
        _writable(out)


def test_an_error_after_the_swap_says_the_new_report_is_in_place(
    records, tmp_path, capsys, monkeypatch
):
    """The previous report cannot be removed once the new one is in place (here: a file in it
    cannot be deleted): the message says the new report is there and where the old one is."""
    out = tmp_path / "out"
    _written(capsys, records[0], out)
    real = Path.unlink

    def unlink(self, missing_ok=False):
        if ".out.motorsel-" in self.parent.name and self.name == "report.xlsx":
            raise PermissionError(13, "Permission denied", str(self))
        return real(self, missing_ok=missing_ok)

    monkeypatch.setattr(Path, "unlink", unlink)
    assert _report(records[1], out, "--force") == 2
    err = _error(capsys)
    left = [p for p in tmp_path.iterdir() if p.name != "out"]
    assert len(left) == 1 and left[0].name.startswith(".out.motorsel-")
    assert f"{out}: the new report is in place, but the previous one could not be removed" in err
    assert f"Permission denied: {left[0] / 'report.xlsx'}" in err
    assert f"it was left in {left[0]}" in err
    assert (out / "result.json").read_bytes() == records[1].read_bytes()
    assert (left[0] / "report.xlsx").is_file() and (left[0] / MANIFEST).is_file()
    monkeypatch.undo()
    fileio._remove_folder(left[0])  # what is left is still provably motorsel's
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
