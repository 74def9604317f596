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
