"""Bad input, a fourth round (issue 26): what a new adversarial round found in the commands
added since the last one (fronts, sweeps and their resumed results, records of every kind,
workbooks imported as catalogues). Each case: exit code 2 (or the error the library raises),
one line naming the file, field or value and what was expected, before any long work."""

from __future__ import annotations

import copy
import json
import time

import pytest
from test_bad_input import _assert_one_line, _run, _with, records

from motorsel.errors import MotorselError
from motorsel.record import validate_record

__all__ = ["records"]

HEADER = {"generated_at": "2026-12-17 10:00:00 UTC", "record_version": 1,
          "versions": {"motorsel": "0"}}  # fmt: skip
PARETO = {**HEADER, "kind": "pareto", "task": "t.toml", "variable": "torque_margin", "unit": "",
          "tolerance": 0.01, "searches": 2, "time_s": 1.0, "exact_breakpoints": False,
          "range": [0.0, 0.5],
          "points": [{"level": 0.0, "feasible": True, "optimal": True, "mass_kg": 0.1,
                      "drives": {"j1": "a+b"}},
                     {"level": 0.5, "feasible": True, "optimal": True, "mass_kg": 0.2,
                      "drives": {"j1": "c+d"}}],
          "breakpoints": [{"below": 0.2, "above": 0.21, "mass_before_kg": 0.1,
                           "mass_after_kg": 0.2, "changes": {"j1": ["a+b", "c+d"]}}]}  # fmt: skip
SWEEP = {**HEADER, "kind": "sweep", "sweep": "s.toml", "task": "t.toml", "keys": ["k"],
         "results": [{"variant": 0, "values": {"k": 1}, "feasible": True, "mass_kg": 0.1,
                      "drives": {"j1": "a+b"}, "decided_by": {"j1": "x (50 %)"},
                      "closest": {"joint": "j1", "check": "x", "used": 0.5}}]}  # fmt: skip


def _edit(rec, value, *path):
    rec = copy.deepcopy(rec)
    d = rec
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return rec


def test_the_minimal_records_are_valid():
    validate_record(copy.deepcopy(PARETO))
    validate_record(copy.deepcopy(SWEEP))


@pytest.mark.parametrize(
    ("rec", "words"),
    [
        (_edit(PARETO, "0.05:0.2", "range"), "range: got '0.05:0.2', expected a list"),
        (_edit(PARETO, ["a+b"], "breakpoints", 0, "changes", "j1"),
         "breakpoints[0].changes.j1: got ['a+b'], expected [drive before, after]"),
        (_edit(PARETO, 3, "points", 0, "drives", "j1"), "points[0].drives.j1: got 3"),
        (_edit(SWEEP, "x", "results", 0, "drives"), "results[0].drives: got 'x', expected a"),
        (_edit(SWEEP, "x", "results", 0, "closest"), "results[0].closest: got 'x', expected a"),
        (_edit(SWEEP, "x", "results", 0, "closest", "used"), "results[0].closest.used: got 'x'"),
        (_edit(SWEEP, "lots", "results", 0, "mass_kg"), "results[0].mass_kg: got 'lots'"),
        (_edit(SWEEP, "great", "results", 0, "verdict"),
         "results[0].verdict: got 'great', expected met, failed or not checked"),
    ],
    ids=["range", "changes", "drive", "drives", "closest", "used", "mass", "verdict"],
)
def test_explore_records_of_the_wrong_shape(rec, words):
    with pytest.raises(MotorselError, match=_escaped(words)):
        validate_record(rec)


def _escaped(words: str) -> str:
    import re

    return re.escape(words)


LOAD_CASE = {"description": "an emergency stop", "states": 3,
             "joints": {"j1": {"status": "met", "checks": []}}}  # fmt: skip


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda r: _with(r, "x", "alternatives", 0, "motion"),
         "alternatives[0].motion: got 'x', expected a table"),
        (lambda r: _with(r, {"samples": 3}, "alternatives", 0, "motion"),
         "alternatives[0].motion.joints: missing"),
        (lambda r: _with(r, "x", "alternatives", 0, "load_cases"),
         "alternatives[0].load_cases: got 'x', expected a list"),
        (lambda r: _with(r, [{"description": "x"}], "alternatives", 0, "load_cases"),
         "alternatives[0].load_cases[0].states: missing"),
        (lambda r: _with(r, [_edit(LOAD_CASE, "great", "joints", "j1", "status")],
                         "alternatives", 0, "load_cases"),
         "alternatives[0].load_cases[0].joints.j1.status: got 'great', expected met, failed"),
        (lambda r: _with(r, [], "alternatives"),
         "alternatives: got [], expected the drive sets evaluated in full"),
    ],
    ids=["motion-str", "motion-joints", "cases-str", "case-fields", "status", "no-alternatives"],
)
def test_search_records_of_the_wrong_shape(tmp_path, capsys, records, edit, words):
    p = tmp_path / "result.json"
    p.write_text(json.dumps(edit(records["evaluation"])))
    code, _, err = _run(tmp_path, capsys, ["report", str(p), "-o", str(tmp_path / "out")])
    _assert_one_line(code, err, words)
    assert not (tmp_path / "out").exists()


def test_a_grasp_search_record_with_too_few_tvmmps():
    rec = {**HEADER, "kind": "grasp-search", "task": "t.toml", "joints": ["a"], "envelopes": {},
           "lift_m": [0.0, 0.01], "candidates": 1, "after_pruning": 1, "checked": 1, "lps": 1,
           "rejected": {}, "ranked": [{"rank": 1, "drive": "x", "mass_per_joint_kg": 0.1,
                                       "mass_total_kg": 0.1, "tvmmp": [1.0], "min_tvmmp": 1.0}]}
    with pytest.raises(MotorselError, match=_escaped("ranked[0].tvmmp: got [1.0], expected 2")):
        validate_record(rec)  # fmt: skip


# ------------------------------------------------------------- fronts and sweeps

PLANAR = """[robot.planar]
lengths_m = [0.1, 0.1]
masses_kg = [0.05, 0.05]
[task]
space = "translation"
payload_kg = 0.1
configurations = [[0.3, 1.2]]
[targets]
velocity_isotropic = 0.1
[search]
top = 1
"""


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--vary", "torque_margin=0:0.5:1000"], "N = 1000, expected 2 to 200 levels"),
        (["--vary", "torque_margin=0:0.5:2", "--tolerance", "1e-300"],
         "--tolerance 1e-300: expected at least (HI - LO) x 1e-06 = 5e-07"),
    ],
    ids=["levels", "tolerance"],
)
def test_a_front_of_too_much_work_is_refused_first(tmp_path, capsys, argv, words):
    (tmp_path / "t.toml").write_text(PLANAR)
    t0 = time.perf_counter()
    code, _, err = _run(tmp_path, capsys, ["pareto", str(tmp_path / "t.toml"), *argv, "--quiet"])
    _assert_one_line(code, err, words)
    assert time.perf_counter() - t0 < 30  # (refused before the searches; generous: shared CPU)


def _sweep(tmp_path, body: str):
    (tmp_path / "t.toml").write_text(PLANAR)
    (tmp_path / "s.toml").write_text('task = "t.toml"\n' + body)
    return tmp_path / "s.toml"


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ("[vary]\n" + "".join(f'"{key}" = {list(range(1, 101))}\n' for key in
                              ("task.payload_kg", "targets.velocity_isotropic", "search.top")),
         "1,000,000 variants, more than max_variants = 1,000 (each is a search of its own)"),
        ("max_variants = 0\n[vary]\n\"task.payload_kg\" = [0.1]\n",
         "max_variants: got 0, expected a whole number from 1 to 1,000,000"),
        ("max_variants = 2\n[vary]\n\"task.payload_kg\" = [0.1, 0.2, 0.3]\n",
         "3 variants, more than max_variants = 2"),
    ],
    ids=["grid", "max-zero", "over-max"],
)
def test_a_sweep_of_too_many_variants_is_refused_first(tmp_path, capsys, body, words):
    s = _sweep(tmp_path, body)
    code, _, err = _run(tmp_path, capsys, ["sweep", str(s), "--quiet"])
    _assert_one_line(code, err, words)


def test_a_dask_address_that_is_none(tmp_path, capsys):
    pytest.importorskip("distributed")
    s = _sweep(tmp_path, "[vary]\n\"task.payload_kg\" = [0.1]\n")
    code, _, err = _run(tmp_path, capsys, ["sweep", str(s), "--quiet", "--dask", "not an address"])
    _assert_one_line(code, err, "--dask 'not an address': no Dask scheduler reached there")


@pytest.fixture(scope="module")
def resumable(tmp_path_factory):
    """A sweep of two variants run into a directory: its results file, read back below."""
    from motorsel.cli import main

    d = tmp_path_factory.mktemp("sweep")
    (d / "t.toml").write_text(PLANAR)
    (d / "s.toml").write_text('task = "t.toml"\n[vary]\n"task.payload_kg" = [0.1, 0.2]\n')
    assert main(["sweep", str(d / "s.toml"), "--quiet", "-o", str(d / "out")]) == 0
    return d, (d / "out" / "results.jsonl").read_bytes()


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda b: b + b"\xff\xfe binary\n" + b.splitlines(keepends=True)[1],
         "results.jsonl: line 4: not a result this sweep wrote"),
        (lambda b: b.replace(b'"values"', b'"valuez"', 1),
         "results.jsonl: line 2: values: missing"),
        (lambda b: b.replace(b'"mass_kg": ', b'"mass_kg": "x", "y": ', 1),
         "results.jsonl: line 2: mass_kg: got 'x'"),
        (lambda b: b.replace(b'"task.payload_kg": 0.1', b'"task.payload_kg": 0.3', 1),
         "results.jsonl: line 2: values: {'task.payload_kg': 0.3}, not variant 0's"),
    ],
    ids=["binary", "no-values", "mass-str", "other-values"],
)
def test_a_resumed_results_file_not_of_this_sweep(tmp_path, capsys, resumable, edit, words):
    d, good = resumable
    state = d / "out" / "results.jsonl"
    state.write_bytes(edit(good))
    try:
        code, _, err = _run(tmp_path, capsys, ["sweep", str(d / "s.toml"), "--quiet", "-o",
                                               str(d / "out")])  # fmt: skip
    finally:
        state.write_bytes(good)  # (the next case starts from the sweep's own file)
    _assert_one_line(code, err, words)
    assert "delete the line (its variant is searched again)" in err


def test_a_last_line_cut_short_is_searched_again(tmp_path, capsys, resumable):
    d, good = resumable
    state = d / "out" / "results.jsonl"
    lines = good.splitlines(keepends=True)
    state.write_bytes(b"".join(lines[:-1]) + lines[-1][:20])
    try:
        code, _, err = _run(tmp_path, capsys, ["sweep", str(d / "s.toml"), "--quiet", "-o",
                                               str(d / "out")])  # fmt: skip
        assert code == 0, err
        after = state.read_bytes().splitlines()  # the cut line dropped, its variant again
        assert len(after) == len(lines) and all(json.loads(x) for x in after)
        assert sorted(json.loads(x)["variant"] for x in after[1:]) == [0, 1]
    finally:
        state.write_bytes(good)


# ------------------------------------------------------------- workbooks


def test_a_workbook_with_a_cell_far_away(tmp_path, capsys):
    """One cell at XFD1048576 made the reader fill a million rows of 16,384 columns (3 GB)."""
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = "M"
    ws.append(["id", "manufacturer", "nominal_voltage_V"])
    ws.append(["lab-1", "Lab", 24])
    ws["XFD1048576"] = "end"
    wb.save(tmp_path / "v.xlsx")
    argv = ["catalog", "import", str(tmp_path / "v.xlsx"), "--kind", "motor", "-o",
            str(tmp_path / "o.csv")]
    code, _, err = _run(tmp_path, capsys, argv)
    _assert_one_line(code, err, "sheet 'M' spans A1:XFD1048576 (1,048,576 rows x 16,384 columns)")
    assert not (tmp_path / "o.csv").exists()


# ------------------------------------------------------------- files that never end


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["catalog", "validate", "{fifo}"], "not a regular file (a pipe, device or socket)"),
        (["catalog", "validate", "/dev/zero"], "/dev/zero:-:-: not a regular file"),
        (["catalog", "import", "{fifo}", "--kind", "motor", "-o", "{tmp}/o.csv"],
         "not a regular file (a pipe, device or socket), expected an .xlsx or .csv file"),
        (["evaluate", "{fifo}"], "not a regular file (a pipe, device or socket), expected a task"),
        (["report", "{fifo}", "-o", "{tmp}/out"], "expected a result.json"),
    ],
    ids=["validate-fifo", "validate-device", "import-fifo", "task-fifo", "record-fifo"],
)
def test_a_pipe_or_device_is_refused_not_read(tmp_path, capsys, argv, words):
    """A FIFO would block the read for ever, /dev/zero never end: refused at once."""
    import os

    fifo = tmp_path / "lab-motors.csv"
    os.mkfifo(fifo)
    argv = [a.format(fifo=fifo, tmp=tmp_path) for a in argv]
    code, _, err = _run(tmp_path, capsys, argv)
    _assert_one_line(code, err, words)


UR5_STOP = """[robot]
example_robot_data = "ur_description/urdf/ur5_robot.urdf"
tip = "tool0"
[task]
space = "translation"
configurations = [[0.0, -1.2, 1.4, -1.7, -1.57, 0.0]]
[drives]
{drives}
[[load_case]]
kind = "emergency_stop"
stop_time_s = 0.3
poses = [{pose}]
speed_rad_s = {speeds}
"""


@pytest.mark.parametrize(
    ("pose", "speeds", "words"),
    [
        ("[0.0, -1.2, 1.4, -1.7, -1.57, 0.0]", "[1e9, 1, 1, 1, 1, 1]",
         "load_case[0].speed_rad_s: expected 6 speeds from 0 to 1e3 rad/s"),
        ("[0.0, 0.0, 40.0, 0.0, 0.0, 0.0]", "[1, 1, 1, 1, 1, 1]",
         "load_case[0].poses: joint elbow_joint at 40 at pose 0, above its upper limit 3.14159"),
    ],
    ids=["speed-1e9", "pose-outside"],
)
def test_an_emergency_stop_from_impossible_states(tmp_path, capsys, pose, speeds, words):
    drives = "".join(f'[drives.{j}]\nenvelope = [[0, 0], [50, 0], [50, 3], [0, 3]]\nmass_kg = 1\n'
                     for j in ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                               "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"))  # fmt: skip
    (tmp_path / "t.toml").write_text(UR5_STOP.format(drives=drives, pose=pose, speeds=speeds))
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(tmp_path / "t.toml")])
    _assert_one_line(code, err, words)


def test_a_front_or_sweep_of_a_grasp_task(tmp_path, capsys):
    from conftest import REPO

    grasp = REPO / "examples" / "search-grasp" / "task.toml"
    code, _, err = _run(tmp_path, capsys, ["pareto", str(grasp), "--vary",
                                           "velocity_isotropic=0.1:0.2"])  # fmt: skip
    _assert_one_line(code, err, "a grasp task ([hand]); motorsel pareto takes arm tasks only")
    (tmp_path / "s.toml").write_text(f'task = "{grasp}"\n[vary]\n"grasp.n_fric" = [8, 16]\n')
    code, _, err = _run(tmp_path, capsys, ["sweep", str(tmp_path / "s.toml")])
    _assert_one_line(code, err, "is a grasp task ([hand]); motorsel sweep takes arm tasks only")


def test_a_sweep_whose_variants_fail_says_so_on_one_line(tmp_path, capsys):
    """Exit 2, each failed variant in the table, and one line on stderr naming the first."""
    s = _sweep(tmp_path, '[vary]\n"task.payload_kg" = [0.1, -1.0, -2.0]\n')
    code, out, err = _run(tmp_path, capsys, ["sweep", str(s), "--quiet"])
    _assert_one_line(code, err, "2 of 3 variants could not be searched; the first, variant 1: ")
    assert "task.payload_kg" in err and out.count("task.payload_kg") >= 3


# ------------------------------------------------------------- the round's other findings


def test_an_import_never_writes_over_its_inputs(tmp_path, capsys):
    """`-o` naming the sheet read or the --map file was written over, even its data lost with
    --force: refused always, the file untouched."""
    sheet = tmp_path / "v.csv"
    sheet.write_text("id,manufacturer\nlab-1,Lab\n")
    mapping = tmp_path / "m.toml"
    mapping.write_text("[columns]\n")
    for out, words in ((sheet, "is the sheet read"), (mapping, "is the --map file")):
        before = out.read_bytes()
        argv = ["catalog", "import", str(sheet), "--kind", "motor", "--map", str(mapping), "-o",
                str(out), "--force"]  # fmt: skip
        code, _, err = _run(tmp_path, capsys, argv)
        _assert_one_line(code, err, f"{words}; give another output file (--force never replaces")
        assert out.read_bytes() == before


def test_json_never_says_minus_zero():
    from motorsel.fileio import to_json

    assert to_json({"speed_rad_s": [[-0.0, 1.0], [0.0, -1e-300]]}) == (
        '{"speed_rad_s": [[0.0, 1.0], [0.0, -1e-300]]}')


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["pareto", "{t}", "--vary", "force_isotropic=1:10"],
         "--vary force_isotropic: the task has no required velocity set"),
        (["pareto", "{t}", "--vary", "velocity_isotropic=0.1:0.2", "--vary",
          "torque_margin=0:0.5"], "--vary given 2 times: a front varies one target"),
        (["sweep", "{s}", "--dask", "tcp://127.0.0.1:1", "--workers", "2"],
         "--dask and --workers: on a cluster its workers run the variants"),
    ],
    ids=["force-no-rvs", "vary-twice", "dask-and-workers"],
)
def test_front_and_sweep_options(tmp_path, capsys, argv, words):
    s = _sweep(tmp_path, '[vary]\n"task.payload_kg" = [0.1]\n')
    argv = [a.format(t=tmp_path / "t.toml", s=s) for a in argv]
    code, _, err = _run(tmp_path, capsys, argv)
    _assert_one_line(code, err, words)


def test_a_sweep_file_key_it_does_not_read(tmp_path, capsys):
    s = _sweep(tmp_path, 'top = 3\n[vary]\n"task.payload_kg" = [0.1]\n')
    code, _, err = _run(tmp_path, capsys, ["sweep", str(s)])
    _assert_one_line(code, err, "top: unknown key, expected one of command, max_variants")


def test_a_variants_error_names_the_sweep_that_set_the_value(tmp_path, capsys):
    s = _sweep(tmp_path, '[vary]\n"task.payload_kg" = ["heavy"]\n')
    code, out, err = _run(tmp_path, capsys, ["sweep", str(s), "--quiet"])
    assert code == 2
    assert f"(task.payload_kg is set by {s}, variant 0)" in out


@pytest.mark.parametrize(
    ("raw", "words"),
    [
        (lambda head, rest: head[:20], "results.jsonl: line 1: not the header a sweep writes"),
        (lambda head, rest: b"\xef\xbb\xbf" + head + rest, None),  # a BOM: read
        (lambda head, rest: b"", None),  # empty: a new sweep there
    ],
    ids=["cut-header", "bom", "empty"],
)
def test_a_damaged_or_empty_results_file(tmp_path, capsys, resumable, raw, words):
    d, good = resumable
    state = d / "out" / "results.jsonl"
    head, rest = good.split(b"\n", 1)
    state.write_bytes(raw(head + b"\n", rest))
    try:
        code, _, err = _run(tmp_path, capsys, ["sweep", str(d / "s.toml"), "--quiet", "-o",
                                               str(d / "out")])  # fmt: skip
        if words is None:
            assert code == 0, err
            lines = state.read_bytes().removeprefix(b"\xef\xbb\xbf").splitlines()
            assert sorted(json.loads(x)["variant"] for x in lines[1:]) == [0, 1]
        else:
            _assert_one_line(code, err, words)
    finally:
        state.write_bytes(good)


def test_a_supply_current_for_some_joints_says_which(tmp_path):
    from motorsel.cli import bus_line

    bus = {"bus_V": {"j1": 48.0, "j2": 48.0}, "output_fraction": 0.9,
           "peak_current_A": {"j1": None, "j2": 5.0}, "continuous_current_A": {"j1": None,
                                                                                "j2": None}}
    assert bus_line(bus) == ("48 V bus, at most 0.9 x that at the motors, 5 A peak at j2 (none "
                             "given at the others)")  # fmt: skip


def test_a_load_case_name_is_text(tmp_path, capsys):
    from conftest import REPO

    text = (REPO / "examples" / "search-ur5" / "picked.toml").read_text()
    (tmp_path / "t.toml").write_text(text.replace('name = "emergency stop"', "name = 5"))
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(tmp_path / "t.toml")])
    _assert_one_line(code, err, "load_case[1].name: got 5, expected a string")


def test_a_whole_last_line_without_its_line_end(tmp_path, capsys, resumable):
    """A result whose line end was never written is kept, and its line ended, so that the next
    result starts a line of its own (it was glued on: both lost at the next resume)."""
    d, good = resumable
    state = d / "out" / "results.jsonl"
    state.write_bytes(good.rstrip(b"\n"))
    try:
        code, _, err = _run(tmp_path, capsys, ["sweep", str(d / "s.toml"), "--quiet", "-o",
                                               str(d / "out")])  # fmt: skip
        assert code == 0, err
        assert state.read_bytes() == good  # (both variants kept, none searched again)
    finally:
        state.write_bytes(good)


def test_records_of_the_same_version_before_the_verdicts_still_read(records):
    """Motion joints without status or checks (records of version 1 written before the
    three-valued verdicts) are still valid."""
    old = _with(records["evaluation"], {"joints": {"j1": {"peak_torque_Nm": 1.0}}},
                "alternatives", 0, "motion")  # fmt: skip
    validate_record(old)


def test_a_sweep_value_nan_is_its_own_on_a_resume():
    from motorsel.sweep import _canonical

    assert _canonical({"k": float("nan")}) == _canonical({"k": float("nan")})


def test_a_time_scale_that_makes_the_steps_too_short_is_named(tmp_path, capsys):
    motion = ("[motion]\ntimes_s = [0, 0.00005, 0.0001, 0.00015]\n"
              "positions = [[0.3, 1.2], [0.31, 1.2], [0.32, 1.2], [0.33, 1.2]]\n"
              "time_scale = 0.01\n")  # fmt: skip
    (tmp_path / "t.toml").write_text(PLANAR.replace("[targets]", motion + "[targets]"))
    code, _, err = _run(tmp_path, capsys, ["search", str(tmp_path / "t.toml")])
    _assert_one_line(code, err, "motion.time_scale = 0.01: motion.times_s: the step from sample")
    assert "expected at least 1e-06 s" in err


@pytest.mark.parametrize(
    ("tail", "name"),
    [(b'{"decided_by": {"j1": "tor\n', "cut with its line end"), (b"\xff\xfe\x00 x\n", "binary")],
    ids=["cut-with-newline", "binary-last"],
)
def test_a_damaged_last_line_is_dropped(tmp_path, capsys, resumable, tail, name):
    """A damaged last line (cut short with its line end written, binary bytes) is dropped and
    its variant searched again: no damaged line stays in the file for the next resume."""
    d, good = resumable
    state = d / "out" / "results.jsonl"
    head, first, second = good.splitlines(keepends=True)
    state.write_bytes(head + first + tail)
    try:
        code, _, err = _run(tmp_path, capsys, ["sweep", str(d / "s.toml"), "--quiet", "-o",
                                               str(d / "out")])  # fmt: skip
        assert code == 0, err
        after = state.read_bytes().splitlines()
        assert all(json.loads(x) for x in after) and len(after) == 3, name
    finally:
        state.write_bytes(good)


def test_a_catalogue_of_thousands_of_bad_cells_prints_the_first_ones(tmp_path, capsys):
    d = tmp_path / "c"
    d.mkdir()
    head = "id,manufacturer,nominal_voltage_V,no_load_speed_rpm,stall_torque_mNm,mass_g,source\n"
    (d / "lab-motors.csv").write_text(head + "".join(f"lab-{k},Lab,24,x,y,z,bench\n"
                                                     for k in range(400)))  # fmt: skip
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(d), "--no-shipped"])
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 202, len(lines)
    assert lines[200].startswith("... and 1,000 more problems like these")
    assert lines[201].startswith("1200 problems;")
