"""Outputs lose nothing: a report never deletes a file motorsel did not write, every overwrite
needs --force, links, files and special files at an output path are refused, and a kill -9 at any
moment leaves the previous output intact and nothing behind after the next run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from conftest import REPO

from motorsel.cli import main
from motorsel.fileio import MANIFEST, write_directory

REPORT_FILES = {"report.html", "report.xlsx", "result.json", MANIFEST}


@pytest.fixture(scope="module")
def record(tmp_path_factory) -> Path:
    """A result.json to render (an evaluation of the shipped 2-link example)."""
    d = tmp_path_factory.mktemp("rec")
    task = REPO / "examples" / "planar2" / "task.toml"
    assert main(["evaluate", str(task), "--report", str(d / "r")]) == 0
    return d / "r" / "result.json"


def _user_project(d: Path) -> dict[str, bytes]:
    """A user's project folder: a task file, notes and a CAD sub-folder."""
    (d / "cad").mkdir(parents=True)
    files = {"task.toml": b"# my task\n", "NOTES.md": b"notes\n", "cad/arm.step": b"STEP"}
    for name, data in files.items():
        (d / name).write_bytes(data)
    return files


def _assert_kept(d: Path, files: dict[str, bytes]) -> None:
    for name, data in files.items():
        assert (d / name).read_bytes() == data, name


def _hidden(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if ".motorsel-" in p.name and p.name != MANIFEST)


def test_report_into_a_project_folder_refused_without_force(record, tmp_path, capsys):
    proj = tmp_path / "proj"
    files = _user_project(proj)
    assert main(["report", str(record), "-o", str(proj)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "holds files motorsel did not write (NOTES.md, cad, task.toml)" in err
    assert "--force" in err
    _assert_kept(proj, files)
    assert sorted(p.name for p in proj.iterdir()) == ["NOTES.md", "cad", "task.toml"]
    assert _hidden(tmp_path) == []


def test_search_report_into_the_task_folder_keeps_the_task(tmp_path, capsys):
    """`motorsel search proj/task.toml --report proj` must not delete proj/task.toml."""
    proj = tmp_path / "proj"
    files = _user_project(proj)
    task = (REPO / "examples" / "search-planar2" / "task.toml").read_text()
    (proj / "task.toml").write_text(task)
    files["task.toml"] = task.encode()
    args = ["search", str(proj / "task.toml"), "--report", str(proj), "--quiet", "--top", "1"]
    t0 = time.perf_counter()
    assert main(args) == 2
    assert time.perf_counter() - t0 < 5  # refused before searching
    assert "did not write" in capsys.readouterr().err
    _assert_kept(proj, files)


def test_force_replaces_only_motorsel_files(record, tmp_path):
    proj = tmp_path / "proj"
    files = _user_project(proj)
    for _ in range(2):  # the second run replaces the first report, still keeping the user's files
        assert main(["report", str(record), "-o", str(proj), "--force"]) == 0
        _assert_kept(proj, files)
        names = {p.name for p in proj.iterdir()}
        assert names == {"NOTES.md", "cad", "task.toml"} | REPORT_FILES
    manifest = json.loads((proj / MANIFEST).read_text())
    assert set(manifest["files"]) == REPORT_FILES - {MANIFEST}
    assert _hidden(tmp_path) == [] and _hidden(proj) == []


def test_current_directory_as_report(record, tmp_path, monkeypatch, capsys):
    files = _user_project(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["report", str(record), "-o", str(tmp_path)]) == 2
    assert main(["report", str(record), "-o", "."]) == 2
    capsys.readouterr()
    _assert_kept(tmp_path, files)
    assert main(["report", str(record), "-o", ".", "--force"]) == 0
    _assert_kept(tmp_path, files)
    assert os.getcwd() == str(tmp_path) and (tmp_path / "report.html").is_file()


def test_an_empty_or_own_directory(record, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    assert main(["report", str(record), "-o", str(out)]) == 0  # empty: nothing to lose
    assert {p.name for p in out.iterdir()} == REPORT_FILES
    assert main(["report", str(record), "-o", str(out)]) == 2
    assert "holds a motorsel report already; pass --force" in capsys.readouterr().err
    before = (out / "report.html").read_bytes()
    assert main(["report", str(record), "-o", str(out), "--force"]) == 0
    assert (out / "report.html").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_a_previous_file_the_new_report_does_not_write_goes_away(tmp_path):
    out = tmp_path / "o"
    write_directory(out, {"front.csv": b"1", "front.png": b"2"}, force=False)
    (out / "user.txt").write_text("mine")
    write_directory(out, {"front.csv": b"3"}, force=True)  # in place: user.txt is foreign
    assert {p.name for p in out.iterdir()} == {"front.csv", "user.txt", MANIFEST}
    assert (out / "front.csv").read_bytes() == b"3"


@pytest.mark.parametrize("kind", ["file", "symlink-dir", "symlink-dangling"])
def test_report_path_that_is_not_a_directory(record, tmp_path, capsys, kind):
    target = tmp_path / "out"
    if kind == "file":
        target.write_text("thesis")
        expected = "exists and is not a directory"
    else:
        (tmp_path / "real").mkdir()
        target.symlink_to(tmp_path / ("real" if kind == "symlink-dir" else "nowhere"))
        expected = "is a symbolic link"
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["report", str(record), "-o", str(target)]) == 2
    assert expected in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing hidden left
    if kind == "file":
        assert target.read_text() == "thesis"
    # again: a leftover of a failed run must not block a later one
    assert main(["report", str(record), "-o", str(tmp_path / "fine")]) == 0


def test_a_file_inside_a_foreign_directory_named_like_a_report_file(record, tmp_path, capsys):
    out = tmp_path / "o"
    (out / "report.html").mkdir(parents=True)  # a folder where the report's file would go
    (out / "keep.txt").write_text("k")
    assert main(["report", str(record), "-o", str(out), "--force"]) == 2
    assert "is not a regular file" in capsys.readouterr().err
    assert (out / "report.html").is_dir() and (out / "keep.txt").read_text() == "k"


# ----------------------------------------------------------------------------- single files


def test_import_refuses_special_files_and_links(tmp_path, capsys):
    src = tmp_path / "m.csv"
    src.write_text(
        "id,manufacturer,part_number,mass_g,nominal_voltage_V,no_load_speed_rpm,"
        "nominal_torque_mNm,stall_torque_mNm,torque_constant_mNm_per_A,terminal_resistance_ohm,"
        "no_load_current_mA,speed_constant_rpm_per_V,speed_torque_gradient_rpm_per_mNm,"
        "max_speed_rpm,source\n"
    )
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", "/dev/null"]) == 2
    assert "special file" in capsys.readouterr().err
    assert (
        main(["catalog", "import", str(src), "--kind", "motor", "-o", "/dev/null", "--force"]) == 2
    )
    assert Path("/dev/null").is_char_device()
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(fifo), "--force"]) == 2
    assert "special file" in capsys.readouterr().err
    link = tmp_path / "link.csv"
    link.symlink_to(tmp_path / "elsewhere.csv")
    assert main(["catalog", "import", str(src), "--kind", "motor", "-o", str(link), "--force"]) == 2
    assert "symbolic link" in capsys.readouterr().err
    assert not (tmp_path / "elsewhere.csv").exists()


def test_envelope_plot_needs_force_and_a_known_format(tmp_path, capsys):
    drive = "maxon-110064+maxon-110324"
    png = tmp_path / "e.png"
    png.write_text("my picture")
    assert main(["envelope", drive, "--plot", str(png)]) == 2
    assert "exists; pass --force" in capsys.readouterr().err
    assert png.read_text() == "my picture"
    assert main(["envelope", drive, "--plot", str(png), "--force"]) == 0
    assert png.read_bytes().startswith(b"\x89PNG")
    assert main(["envelope", drive, "--plot", str(tmp_path / "e.svgx")]) == 2
    err = capsys.readouterr().err
    assert "unknown plot format '.svgx'; expected one of .png, .svg, .pdf" in err
    assert main(["envelope", drive, "--plot", str(tmp_path / "e.svg")]) == 0
    assert b"<svg" in (tmp_path / "e.svg").read_bytes()
    assert main(["envelope", drive, "--plot", str(tmp_path / "e.pdf")]) == 0
    assert (tmp_path / "e.pdf").read_bytes().startswith(b"%PDF")
    assert not (tmp_path / "e.svgx").exists()


# ----------------------------------------------------------------------------- kill -9

# A child process writes a report (or an import) and stops for good at one chosen step: before
# the k-th fsync, or before a rename or the directory swap. The parent kills it there with
# SIGKILL and checks what is on disk.
_CHILD = textwrap.dedent(
    """
    import os, sys, time
    from pathlib import Path
    import motorsel.fileio as fio
    stage, ready, what, out = sys.argv[1], Path(sys.argv[2]), sys.argv[3], sys.argv[4]
    count = {"n": 0}

    def hang():
        ready.write_text("x")
        time.sleep(600)

    real_fsync, real_rename, real_replace, real_x = os.fsync, os.rename, os.replace, fio._exchange
    def fsync(fd):
        count["n"] += 1
        if stage == f"fsync{count['n']}":
            hang()
        real_fsync(fd)
    def rename(a, b):
        count["renames"] = count.get("renames", 0) + 1
        if stage == "rename" or (stage == "between-renames" and count["renames"] == 2):
            hang()
        real_rename(a, b)
    def replace(a, b):
        if stage == "replace":
            hang()
        real_replace(a, b)
    def exchange(a, b):
        if stage == "exchange":
            hang()
        if stage == "between-renames":  # a system without an atomic swap: two renames
            return False
        return real_x(a, b)
    os.fsync, os.rename, os.replace, fio._exchange = fsync, rename, replace, exchange
    if what == "report":
        fio.write_directory(out, {"report.html": b"new html", "result.json": b"new json"},
                            force=True)
    else:
        fio.atomic_write_bytes(out, b"new csv")
    ready.write_text("done")
    """
)


def _kill_at(stage: str, what: str, out: Path, tmp: Path) -> str:
    ready = tmp / f"ready-{stage}"
    ready.unlink(missing_ok=True)
    p = subprocess.Popen([sys.executable, "-c", _CHILD, stage, str(ready), what, str(out)])
    deadline = time.time() + 60
    while not ready.exists() and p.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    if p.poll() is None:
        p.send_signal(signal.SIGKILL)
    p.wait()
    return ready.read_text() if ready.exists() else ""


@pytest.mark.parametrize(
    "stage", ["fsync1", "fsync2", "fsync3", "fsync4", "exchange", "rename", "replace"]
)
def test_kill_during_a_report_keeps_the_previous_one(tmp_path, stage):
    work = tmp_path / "work"
    work.mkdir()
    out = work / "out"
    write_directory(out, {"report.html": b"old html", "result.json": b"old json"}, force=False)
    how = _kill_at(stage, "report", out, tmp_path)
    html, js = (out / "report.html").read_bytes(), (out / "result.json").read_bytes()
    # all old or all new, never a mix, never half a file
    assert (html, js) in ((b"old html", b"old json"), (b"new html", b"new json")), how
    # the next run cleans up what the killed one left
    write_directory(out, {"report.html": b"3", "result.json": b"3"}, force=True)
    assert sorted(p.name for p in work.iterdir()) == ["out"]
    assert {p.name for p in out.iterdir()} == {"report.html", "result.json", MANIFEST}


@pytest.mark.parametrize("stage", ["fsync1", "fsync2", "replace"])
def test_kill_during_a_report_in_a_shared_folder_keeps_every_file_whole(tmp_path, stage):
    out = tmp_path / "proj"
    out.mkdir()
    (out / "mine.txt").write_text("mine")
    write_directory(out, {"report.html": b"old html", "result.json": b"old json"}, force=True)
    _kill_at(stage, "report", out, tmp_path)
    assert (out / "mine.txt").read_text() == "mine"
    assert (out / "report.html").read_bytes() in (b"old html", b"new html")
    assert (out / "result.json").read_bytes() in (b"old json", b"new json")
    write_directory(out, {"report.html": b"3", "result.json": b"3"}, force=True)
    assert {p.name for p in out.iterdir()} == {"report.html", "result.json", "mine.txt", MANIFEST}


@pytest.mark.parametrize("stage", ["fsync1", "replace"])
def test_kill_during_an_import_keeps_the_previous_file(tmp_path, stage):
    work = tmp_path / "work"
    work.mkdir()
    out = work / "motors.csv"
    out.write_bytes(b"old csv")
    _kill_at(stage, "file", out, tmp_path)
    assert out.read_bytes() == b"old csv"
    from motorsel.fileio import atomic_write_bytes

    atomic_write_bytes(out, b"next")
    assert sorted(p.name for p in work.iterdir()) == ["motors.csv"]


def test_a_stale_folder_of_another_owner_is_not_removed(tmp_path):
    """Only folders that hold nothing but motorsel's files are cleaned up."""
    out = tmp_path / "out"
    stale = tmp_path / ".out.motorsel-tmp-999999999-deadbeef"
    stale.mkdir()
    (stale / "thesis.docx").write_text("not ours")
    write_directory(out, {"front.csv": b"1"}, force=False)
    assert (stale / "thesis.docx").read_text() == "not ours"


def test_kill_between_the_two_renames_of_a_system_without_swap(tmp_path, record):
    """Where the directory cannot be swapped atomically, a kill between moving the old report
    aside and moving the new one in leaves the old one hidden; the next run puts it back."""
    work = tmp_path / "work"
    work.mkdir()
    out = work / "out"
    write_directory(out, {"report.html": b"old html", "result.json": b"old json"}, force=False)
    _kill_at("between-renames", "report", out, tmp_path)
    assert not out.exists()  # the moment the kill hit
    # the next command, even one that is refused, restores the previous report first
    assert main(["report", str(record), "-o", str(out)]) == 2
    assert (out / "report.html").read_bytes() == b"old html"
    assert sorted(p.name for p in work.iterdir()) == ["out"]


# ----------------------------------------------------------------------------- user text


def _poison(record: dict, text: str) -> dict:
    """The record with `text` put into every name that comes from user data."""
    rec = json.loads(json.dumps(record))
    rec["task"]["file"] = text + ".toml"
    rec["task"]["robot"] = text
    for alt in rec["alternatives"]:
        for d in alt["drives"]:
            d["drive"] = text + d["drive"]
            for p in d["parts"]:
                for key in ("id", "label", "source"):
                    p[key] = text + str(p[key])
                p["datasheet"]["series"] = text
    return rec


# text a spreadsheet program reads as (the start of) a formula
_FORMULAS = ['=HYPERLINK("http://evil.example/?x","pwn")', "=1+1", "+1+1", "-1+1", "@SUM(1)",
             "\t=1+1", "\r=1+1"]  # fmt: skip


def _no_formula_in(data: bytes) -> list[str]:
    """Every text cell of the workbook `data` that starts like a formula; asserts that none is
    one (in openpyxl's reading and in the sheets' XML) and that each is kept as quoted text."""
    import io
    import zipfile

    import openpyxl

    with zipfile.ZipFile(io.BytesIO(data)) as z:
        sheets = [n for n in z.namelist() if n.startswith("xl/worksheets/")]
        assert sheets and not any(b"<f>" in z.read(n) or b"<f " in z.read(n) for n in sheets)
    wb = openpyxl.load_workbook(io.BytesIO(data))
    seen = []
    for ws in wb.worksheets:
        for row in ws.iter_rows():
            for cell in row:
                assert cell.data_type != "f", (ws.title, cell.coordinate, cell.value)
                if isinstance(cell.value, str) and cell.value[:1] in "=+-@\t\r\n":
                    assert cell.data_type == "s" and cell.quotePrefix, (ws.title, cell.value)
                    seen.append(cell.value)
    return seen


@pytest.mark.parametrize("evil", _FORMULAS)
def test_no_user_text_becomes_a_formula_in_the_workbook(record, evil):
    from motorsel.report import excel

    data = excel.workbook_bytes(_poison(json.loads(record.read_text()), evil))
    seen = _no_formula_in(data)
    read = evil.replace("\r", "\n")  # XML gives a carriage return back as a line feed
    assert sum(v.startswith(read) for v in seen) >= 4  # the text is there, as text


def test_the_same_record_gives_the_same_workbook_at_any_time(record, monkeypatch):
    """openpyxl stamps a saved file with the time of saving; the reports' workbooks carry the
    record's time stamp only, so a file's checksum (the manifest's) depends on its content."""
    import time

    from motorsel.report import excel

    rec = json.loads(record.read_text())
    first = excel.workbook_bytes(rec)
    real = time.time
    monkeypatch.setattr(time, "time", lambda: real() + 86400 * 400)
    assert excel.workbook_bytes(rec) == first


def _grasp_task(src: Path, dest: Path, finger: str, **replace: str) -> None:
    """A grasp example with its finger f1 renamed."""
    text = src.read_text()
    text = text.replace("[hand.fingers.f1]", f"[hand.fingers.{json.dumps(finger)}]")
    text = text.replace('name = "f1"', f"name = {json.dumps(finger)}")
    text = text.replace('link = "f1_link4"', f"link = {json.dumps(finger + '_link4')}")
    for old, new in replace.items():
        text = text.replace(old, new)
    dest.write_text(text)


def test_no_user_text_becomes_a_formula_in_a_grasp_workbook(tmp_path, monkeypatch, capsys):
    """A grasp task file named =1+1 with a finger named =1+1 (evaluate, and a per-finger search
    whose ranking names each finger's drive), and a record whose task is a HYPERLINK formula:
    each report renders, and its workbook holds the names as text, no formula."""
    from test_grasp import FINGER_SET

    monkeypatch.chdir(tmp_path)
    _grasp_task(REPO / "examples" / "grasp-case2" / "task.toml", tmp_path / "=1+1", "=1+1")
    assert main(["evaluate", "=1+1", "--report", "ev"]) == 0
    seen = _no_formula_in((tmp_path / "ev" / "report.xlsx").read_bytes())
    assert "=1+1" in seen and "=1+1_j1" in seen  # the task file, the finger's joints

    search = REPO / "examples" / "search-grasp" / "task-per-finger.toml"
    _grasp_task(search, tmp_path / "@f.toml", "=1+1", **{
        "steps = 10": "steps = 1",
        'makers = ["maxon"]': f"candidates = {json.dumps(list(FINGER_SET))}",
    })  # fmt: skip
    assert main(["search", "@f.toml", "--report", "se", "--quiet"]) == 0
    seen = _no_formula_in((tmp_path / "se" / "report.xlsx").read_bytes())
    assert "@f.toml" in seen and any(v.startswith("=1+1: maxon-") for v in seen)

    from motorsel.record import load_record
    from motorsel.report.grasp import workbook_bytes

    for kind in ("ev", "se"):
        rec = json.loads((tmp_path / kind / "result.json").read_text())
        for k, evil in enumerate(_FORMULAS):
            rec["task"] = evil
            (tmp_path / f"{kind}{k}.json").write_text(json.dumps(rec))
            if k == 0:  # the whole report once; the workbook (what is tested) for every one
                assert main(["report", f"{kind}{k}.json", "-o", f"{kind}{k}"]) == 0
                data = (tmp_path / f"{kind}{k}" / "report.xlsx").read_bytes()
            else:
                data = workbook_bytes(load_record(tmp_path / f"{kind}{k}.json"))
            seen = _no_formula_in(data)
            assert evil.replace("\r", "\n") in seen
    capsys.readouterr()


def test_dollar_signs_in_names_do_not_break_plots(record, tmp_path):
    from motorsel.report.writer import write_report

    rec = _poison(json.loads(record.read_text()), r"$\notacommand{$")
    out = write_report(rec, tmp_path / "r")
    assert r"\notacommand" in (out / "report.html").read_text()


# ----------------------------------------------------------------------------- the CLI's last line


def test_an_internal_error_is_one_line_and_exit_3(monkeypatch, capsys):
    import motorsel.cli as cli

    def broken(args):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(cli, "cmd_list", broken)
    assert main(["catalog", "list", "motors"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "internal error: ZeroDivisionError" in err and "catalog list motors" in err
    with pytest.raises(ZeroDivisionError):
        main(["--debug", "catalog", "list", "motors"])


def test_a_closed_pipe_ends_quietly():
    p = subprocess.run(
        f"{sys.executable} -m motorsel.cli catalog list drives | head -n 2",
        shell=True,
        capture_output=True,
        text=True,
    )
    assert len(p.stdout.splitlines()) == 2
    assert p.stderr == ""
