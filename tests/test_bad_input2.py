"""Bad input, table-driven, continued (issue 26): values that were accepted silently (time steps
of 1e-300 s, a sampling step longer than the motion, positions outside the model's joint limits,
an ambient of 1e6 C, candidates with a fixed drive, underscores and NUL bytes in catalogues,
records with NaN, 1e400 or negative masses), limits on the work a task may ask for, and inputs
that ended in a traceback or an unhelpful message.

Each case: exit code 2, one line on stderr with the words expected, no traceback, and no file of
the user's changed or added."""

from __future__ import annotations

import csv
import json

import pytest
from conftest import GIVEN_DRIVES, REPO
from test_bad_input import BASE, SEARCH, _add, _assert_one_line, _run, _set, _with, records
from test_evaluate import PLANAR_URDF

__all__ = ["records"]  # the fixture, shared with test_bad_input


def _snapshot(folder) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _run_unchanged(tmp_path, capsys, argv):
    """`_run`, and check that no file under tmp_path was changed, added or removed."""
    before = _snapshot(tmp_path)
    code, out, err = _run(tmp_path, capsys, argv)
    assert _snapshot(tmp_path) == before
    return code, out, err


WAYPOINTS = (
    "[motion]\nwaypoints = [[0, 0], [0.1, 0.1]]\nmax_speed_rad_s = 1\nmax_accel_rad_s2 = 1\n"
)
SAMPLES = "[motion]\ntimes_s = [0, 0.1, 0.2]\npositions = [[0, 0], [0.1, 0.1], [0.2, 0.2]]\n"
LEGS = (
    "[motion]\n[[motion.legs]]\nwaypoints = [[0, 0], [0.1, 0.1]]\nmax_speed_rad_s = 1\n"
    "max_accel_rad_s2 = 1\n"
)

# (id, task text, words the message must contain); command: evaluate
TASK_CASES = [
    (
        "times-1e-300",
        BASE + _set(SAMPLES, "times_s", "[0, 1e-300, 2e-300]"),
        "motion.times_s: the step from sample 0 to 1 is 1e-300 s, expected at least 1e-06 s",
    ),
    (
        "times-step-short-for-length",
        BASE
        + _set(SAMPLES, "times_s", "[0, 1e-5, 1e5]").replace(
            "positions = [[0, 0], [0.1, 0.1], [0.2, 0.2]]", "positions = [[0, 0], [0, 0], [0, 0]]"
        ),
        "motion.times_s: the step from sample 0 to 1 is 1e-05 s, expected at least 0.0001 s",
    ),
    (
        "positions-huge",
        BASE + _set(SAMPLES, "positions", "[[0, 0], [1e307, 0], [-1e307, 0]]"),
        "motion.positions: got [[0, 0], [1e+307, 0], [-1e+307, 0]], expected numbers within "
        "+-1e+09 (SI units)",
    ),
    (
        "sample-longer-than-motion",
        BASE + WAYPOINTS + "sample_s = 100\n",
        "motion.sample_s: 100 s is longer than the motion (0.6325 s)",
    ),
    (
        "leg-sample-longer",
        BASE + LEGS + "sample_s = 100\n",
        "motion.legs[0].sample_s: 100 s is longer than the motion (0.6325 s)",
    ),
    (
        "ambient-1e6",
        BASE + WAYPOINTS + "ambient_C = 1e6\n",
        "motion.ambient_C: 1e+06 C, expected an ambient temperature from -60 to 200 C",
    ),
    (
        "ambient-samples",
        BASE + SAMPLES + "ambient_C = -100\n",
        "motion.ambient_C: -100 C, expected an ambient temperature from -60 to 200 C",
    ),
    # limits on the work
    (
        "accel-1e-9",
        BASE + _set(WAYPOINTS, "max_accel_rad_s2", "1e-9"),
        "motion: 2,000,004 samples per motion (the timing law takes 2e+04 s, sampled every "
        "0.01 s), more than the limit of 200,000; raise it with [limits] motion_samples = ",
    ),
    (
        "sample-1e-7",
        BASE + WAYPOINTS + "sample_s = 1e-7\n",
        "motion: 6,324,560 samples per motion (the timing law takes 0.6325 s, sampled every "
        "1e-07 s), more than the limit of 200,000",
    ),
    (
        "segment-1e6-s",
        BASE + WAYPOINTS + "segment_times_s = [1e6]\n",
        "motion: 100,000,004 samples per motion (the timing law takes 1e+06 s",
    ),
    (
        "accel-denormal",
        BASE + _set(WAYPOINTS, "max_accel_rad_s2", "5e-324"),
        "motion: the timing law's limits give a segment of endless duration",
    ),
    (
        "samples-over-a-lowered-limit",
        BASE + WAYPOINTS + "sample_s = 1e-3\n[limits]\nmotion_samples = 100\n",
        "motion: 637 samples per motion (the timing law takes 0.6325 s, sampled every 0.001 s), "
        "more than the limit of 100; raise it with [limits] motion_samples = 700 if you mean it",
    ),
    (
        "times-over-a-lowered-limit",
        BASE + SAMPLES + "[limits]\nmotion_samples = 2\n",
        "motion.times_s: 3 samples per motion, more than the limit of 2",
    ),
    (
        "legs-over-a-lowered-limit",
        BASE + LEGS + "[limits]\nmotion_samples = 5\n",
        "samples per motion",
    ),
    (
        "configurations-over-the-limit",
        BASE + "[limits]\nconfigurations = 1\n",
        "task.configurations: 2 configurations, more than the limit of 1; raise it with "
        "[limits] configurations = 2",
    ),
    (
        "tip-path-over-the-limit",
        _set(BASE, "configurations", "[[0.3, 0.5]]").replace(
            "configurations = [[0.3, 0.5]]", "tip_path = [[0.15, 0.05], [0.12, 0.08]]"
        )
        + "[limits]\nconfigurations = 1\n",
        "task.tip_path: 2 configurations, more than the limit of 1",
    ),
    (
        "refs-over-the-limit",
        _add(BASE, "task", "external_forces_N = [[1, 0], [0, 1], [-1, 0]]")
        + "[limits]\nrefs_vertices = 2\n",
        "task.external_forces_N: 3 vertices, more than the limit of 2",
    ),
    (
        "limits-str",
        BASE + '[limits]\nmotion_samples = "many"\n',
        "limits.motion_samples: got 'many', expected a whole number >= 1",
    ),
    (
        "limits-zero",
        BASE + "[limits]\nconfigurations = 0\n",
        "limits.configurations: got 0, expected a whole number >= 1",
    ),
    (
        "limits-key",
        BASE + "[limits]\nsamples = 10\n",
        "limits.samples: unknown key, expected one of configurations, force_projections, "
        "motion_samples, refs_vertices, search_samples",
    ),
    ("limits-scalar", "limits = 3\n" + BASE, "limits: got 3, expected a table ([limits])"),
]


@pytest.mark.parametrize(("case", "text", "words"), TASK_CASES, ids=[c[0] for c in TASK_CASES])
def test_bad_task_file(tmp_path, capsys, case, text, words):
    p = tmp_path / "task.toml"
    p.write_text(text)
    code, out, err = _run_unchanged(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, words)
    assert str(p) in err and out == ""


def test_a_raised_limit_lets_the_task_run(tmp_path, capsys):
    p = tmp_path / "task.toml"
    p.write_text(BASE + "[limits]\nconfigurations = 2\nmotion_samples = 1000\n" + SAMPLES)
    code, out, err = _run(tmp_path, capsys, ["evaluate", str(p)])
    assert code == 0, err


# ------------------------------------------------------------- joint limits of a URDF

URDF_TASK = """[robot]
urdf = "arm.urdf"
tip = "tool"
[task]
configurations = [[0, 0]]
""" + GIVEN_DRIVES

LIMIT_CASES = [
    (
        "waypoint-above",
        URDF_TASK + _set(WAYPOINTS, "waypoints", "[[0, 0], [3.5, 0]]"),
        "motion.waypoints: joint j1 at 3.5 at way-point 1, above its upper limit 3",
        "above its upper limit 3",
    ),
    (
        "waypoint-below",
        URDF_TASK + _set(WAYPOINTS, "waypoints", "[[0, 0], [0, -3.2]]"),
        "motion.waypoints: joint j2 at -3.2 at way-point 1, below its lower limit -3",
        "below its lower limit -3",
    ),
    (
        "sample-above",
        URDF_TASK + _set(SAMPLES, "positions", "[[0, 0], [0, 3.01], [0, 0]]"),
        "motion.positions: joint j2 at 3.01 at sample 1 (0.1 s)",
        "limits [-3, 3]",
    ),
    (
        "leg-above",
        URDF_TASK + _set(LEGS, "waypoints", "[[0, 0], [4, 0]]"),
        "motion.legs[0].waypoints: joint j1 at 4 at way-point 1",
        "above its upper limit 3",
    ),
]


@pytest.mark.parametrize(
    ("case", "text", "words", "more"), LIMIT_CASES, ids=[c[0] for c in LIMIT_CASES]
)
def test_positions_outside_the_joint_limits(tmp_path, capsys, case, text, words, more):
    (tmp_path / "arm.urdf").write_text(PLANAR_URDF)
    p = tmp_path / "task.toml"
    p.write_text(text)
    code, _, err = _run_unchanged(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, words)
    assert more in err


def test_positions_within_the_joint_limits_are_taken(tmp_path, capsys):
    (tmp_path / "arm.urdf").write_text(PLANAR_URDF)
    p = tmp_path / "task.toml"
    p.write_text(URDF_TASK + _set(WAYPOINTS, "waypoints", "[[0, 0], [3, -3]]"))
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(p)])
    assert code == 0, err


# ------------------------------------------------------------- search settings

SEARCH_CASES = [
    (
        "candidates-and-drive",
        SEARCH + '[search.joints.j1]\ncandidates = ["maxon-110064+maxon-110324"]\n'
        'drive = "maxon-118752+maxon-166167"\n',
        "search.joints.j1: candidates = ['maxon-110064+maxon-110324'] and drive = "
        "'maxon-118752+maxon-166167': give one of candidates or drive",
    ),
    (
        "candidates-and-drive-in-search",
        _add(SEARCH, "search", 'drive = "maxon-118752+maxon-166167"'),
        "search: candidates = ['maxon-110064+maxon-110324', 'maxon-118752+maxon-166167'] and "
        "drive = 'maxon-118752+maxon-166167': give one of candidates or drive",
    ),
    (
        "objective-text-column",
        _add(SEARCH, "search", 'objective = "manufacturer"'),
        "search.objective: 'manufacturer' is a text column, expected 'mass' or a numeric "
        "catalogue column, summed over a drive's parts: diameter_mm,",
    ),
    (
        "objective-unknown",
        _add(SEARCH, "search", 'objective = "price"'),
        "search.objective: 'price' is not a catalogue column, expected 'mass' or a numeric",
    ),
]


@pytest.mark.parametrize(("case", "text", "words"), SEARCH_CASES, ids=[c[0] for c in SEARCH_CASES])
def test_bad_search_task(tmp_path, capsys, case, text, words):
    p = tmp_path / "task.toml"
    p.write_text(text)
    code, _, err = _run_unchanged(tmp_path, capsys, ["search", str(p), "--quiet"])
    _assert_one_line(code, err, words)
    assert str(p) in err


def test_a_numeric_objective_is_taken(tmp_path, capsys):
    p = tmp_path / "task.toml"
    p.write_text(_add(SEARCH, "search", 'objective = "mass_g"'))
    code, _, err = _run(tmp_path, capsys, ["search", str(p), "--quiet"])
    assert code == 0, err


def test_a_gear_efficiency_pattern_matching_nothing(tmp_path, capsys):
    p = tmp_path / "task.toml"
    p.write_text(SEARCH + '[gear_efficiency]\n"nothing-*" = 0.7\n')
    code, _, err = _run_unchanged(tmp_path, capsys, ["search", str(p), "--quiet"])
    _assert_one_line(code, err, "matches no gearhead")
    assert "nothing-*" in err


# ------------------------------------------------------------- catalogues


def _one_motor(tmp_path, column: str, value: str):
    """A catalogue directory with the first curated motor, one cell replaced."""
    rows = list(csv.reader((REPO / "catalogs" / "curated-motors.csv").open()))
    rows = [rows[0], rows[1]]
    rows[1][rows[0].index("id")] = "mine-1"
    rows[1][rows[0].index(column)] = value
    d = tmp_path / "cat"
    d.mkdir()
    with (d / "mine-motors.csv").open("w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    return d


CATALOGUE_CASES = [
    ("underscore", "nominal_voltage_V", "2_4", ":2:nominal_voltage_V: '2_4' is not a number"),
    ("underscore-int", "nominal_voltage_V", "1_000", "'1_000' is not a number"),
    ("nul-number", "nominal_voltage_V", "24\x00", "holds a NUL byte"),
    ("nul-text", "series", "RE\x0025", ":2:series: 'RE\\x0025' holds a NUL byte"),
]


@pytest.mark.parametrize(
    ("case", "column", "value", "words"), CATALOGUE_CASES, ids=[c[0] for c in CATALOGUE_CASES]
)
def test_bad_catalogue_cell(tmp_path, capsys, case, column, value, words):
    d = _one_motor(tmp_path, column, value)
    argv = ["catalog", "list", "motors", "--catalog", str(d), "--no-shipped"]
    code, out, err = _run_unchanged(tmp_path, capsys, argv)
    _assert_one_line(code, err, words)
    assert "mine-motors.csv" in err and out == ""


def test_a_nul_byte_in_a_task_file(tmp_path, capsys):
    p = tmp_path / "task.toml"
    p.write_bytes(BASE.replace("[task]", "# a comment \x00\n[task]").encode())
    code, _, err = _run_unchanged(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, "not valid TOML")
    p.write_bytes(BASE.replace('space = "translation"', 'space = "trans\x00lation"').encode())
    code, _, err = _run_unchanged(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, "not valid TOML")


def test_a_compatibility_rule_of_millions_of_pairs(tmp_path, capsys, monkeypatch):
    d = tmp_path / "cat"
    d.mkdir()
    (d / "all-compatibility.csv").write_text("motor_id,gear_id,source\n*,*,everything\n")
    task = tmp_path / "task.toml"
    task.write_text(SEARCH)
    argv = ["search", str(task), "--quiet", "--catalog", str(d)]
    code, _, err = _run_unchanged(tmp_path, capsys, argv)
    _assert_one_line(
        code,
        err,
        "all-compatibility.csv:2:gear_id: motor_id '*' (1035 motors) with gear_id '*' (2526 "
        "gearheads) give 2,614,410 compatible pairs, more than the limit of 1,000,000",
    )
    assert "MOTORSEL_MAX_PAIRS=3000000" in err
    monkeypatch.setenv("MOTORSEL_MAX_PAIRS", "3000000")
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(d)])
    assert code == 0 and "2614410 motor-gearhead pairs" in err + _, err
    monkeypatch.setenv("MOTORSEL_MAX_PAIRS", "lots")
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(d)])
    _assert_one_line(code, err, "MOTORSEL_MAX_PAIRS='lots': expected a whole number >= 1")


# ------------------------------------------------------------- result records

RECORD_CASES = [
    (
        "payload-nan",
        lambda r: json.dumps(_with(r, float("nan"), "task", "payload_kg")),
        "not a result record: NaN is not a finite number",
    ),
    (
        "payload-1e400",
        lambda r: json.dumps(_with(r, "@@", "task", "payload_kg")).replace('"@@"', "1e400"),
        "not a result record: 1e400 is not a finite number",
    ),
    (
        "payload-infinity",
        lambda r: json.dumps(_with(r, float("inf"), "task", "payload_kg")),
        "not a result record: Infinity is not a finite number",
    ),
    (
        "payload-negative",
        lambda r: json.dumps(_with(r, -1.0, "task", "payload_kg")),
        "task.payload_kg: got -1.0, expected a number from 0 to 1e9 (a mass in kg)",
    ),
    (
        "total-mass-negative",
        lambda r: json.dumps(_with(r, -0.5, "alternatives", 0, "total_mass_kg")),
        "alternatives[0].total_mass_kg: got -0.5, expected a number from 0 to 1e9",
    ),
    (
        "drive-mass-negative",
        lambda r: json.dumps(_with(r, -0.5, "alternatives", 0, "drives", 0, "mass_kg")),
        "alternatives[0].drives[0].mass_kg: got -0.5, expected a number from 0 to 1e9",
    ),
    (
        "digits-5000",
        lambda r: json.dumps(_with(r, "@@", "task", "payload_kg")).replace('"@@"', "9" * 5000),
        "not a result record (Exceeds the limit (4300 digits)",
    ),
    (
        "digits-400",
        lambda r: json.dumps(_with(r, "@@", "task", "payload_kg")).replace('"@@"', "9" * 400),
        "task.payload_kg: got 99999",
    ),
]


@pytest.mark.parametrize(("case", "text", "words"), RECORD_CASES, ids=[c[0] for c in RECORD_CASES])
@pytest.mark.parametrize("kind", ["evaluation", "search"])
def test_bad_result_record(tmp_path, capsys, records, case, text, words, kind):
    p = tmp_path / "result.json"
    p.write_text(text(records[kind]))
    argv = ["report", str(p), "-o", str(tmp_path / "out")]
    code, _, err = _run_unchanged(tmp_path, capsys, argv)
    _assert_one_line(code, err, words)
    assert "result.json" in err


def test_a_ranked_set_with_a_negative_mass(tmp_path, capsys, records):
    p = tmp_path / "result.json"
    p.write_text(json.dumps(_with(records["search"], -1.0, "ranking", 0, "total_mass_kg")))
    code, _, err = _run_unchanged(tmp_path, capsys, ["report", str(p), "-o", str(tmp_path / "o")])
    _assert_one_line(code, err,
                     "ranking[0].total_mass_kg: got -1.0, expected a number from 0 to 1e9")


# ------------------------------------------------------------- tracebacks and messages (items 4, 5)

ITEM4_CASES = [
    (
        "configurations-empty",
        _set(BASE, "configurations", "[]"),
        "task.configurations: empty, expected at least one configuration",
    ),
    (
        "digits-5000",
        _set(BASE, "payload_kg", "9" * 5000),
        "not a task file: a number too long to read",
    ),
    (
        "lengths-1e308",
        _set(BASE, "lengths_m", "[1e308, 1e308]"),
        "robot.planar.lengths_m: got [1e+308, 1e+308], expected numbers within +-1e+09",
    ),
    (
        "masses-1e300",
        _set(BASE, "masses_kg", "[1e300, 0.05]"),
        "robot.planar.masses_kg: got [1e+300, 0.05], expected numbers within +-1e+09",
    ),
    (
        "actuator-with-gear",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05",
            'drive = "robotis-XM430-W210+maxon-110324"',
            1,
        ),
        "drives.j1.drive: 'robotis-XM430-W210' is no motor id: it is an integrated actuator: "
        "give 'robotis-XM430-W210' alone as the drive, without a gearhead",
    ),
    (
        "gear-as-motor",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05",
            'drive = "maxon-110324+maxon-110324"',
            1,
        ),
        "'maxon-110324' is no motor id: it is a gearhead",
    ),
    (
        "motor-as-gear",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05",
            'drive = "maxon-110064+maxon-110064"',
            1,
        ),
        "'maxon-110064' is no gearhead id: it is a motor, not a gearhead",
    ),
]


@pytest.mark.parametrize(("case", "text", "words"), ITEM4_CASES, ids=[c[0] for c in ITEM4_CASES])
def test_no_traceback_for(tmp_path, capsys, case, text, words):
    p = tmp_path / "task.toml"
    p.write_text(text)
    code, out, err = _run_unchanged(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, words)
    assert "Traceback" not in err and "internal error" not in err and "Warning" not in err


def test_a_urdf_without_actuated_joints(tmp_path, capsys):
    (tmp_path / "nj.urdf").write_text(
        '<?xml version="1.0"?>\n<robot name="x"><link name="base"/><link name="tool"/>'
        '<joint name="t" type="fixed"><parent link="base"/><child link="tool"/></joint></robot>\n'
    )
    p = tmp_path / "task.toml"
    p.write_text('[robot]\nurdf = "nj.urdf"\ntip = "tool"\n[task]\nconfigurations = [[0]]\n')
    code, _, err = _run_unchanged(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, "nj.urdf has no actuated joint (no 1-DoF joint that is not fixed)")
    assert "values, expected 0" not in err


def test_a_byte_order_mark_is_read(tmp_path, capsys):
    p = tmp_path / "task.toml"
    p.write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    code, out, err = _run(tmp_path, capsys, ["evaluate", str(p)])
    assert code == 0, err


def _workbook(path):
    import openpyxl

    wb = openpyxl.Workbook()
    wb.active.append(["Part number", "Manufacturer"])
    wb.save(path)


def test_an_excel_file_named_csv(tmp_path, capsys):
    _workbook(tmp_path / "vendor.csv")
    argv = ["catalog", "import", str(tmp_path / "vendor.csv"), "--kind", "motor"]
    argv += ["-o", str(tmp_path / "o-motors.csv")]
    code, _, err = _run_unchanged(tmp_path, capsys, argv)
    _assert_one_line(code, err, "vendor.csv: an Excel workbook (.xlsx, a zip archive), not CSV")
    d = tmp_path / "cat"
    d.mkdir()
    _workbook(d / "my-motors.csv")
    code, _, err = _run_unchanged(tmp_path, capsys, ["catalog", "validate", str(d), "--no-shipped"])
    assert code == 2 and "my-motors.csv:-:-: an Excel workbook" in err, err


def test_a_record_without_configurations(tmp_path, capsys, records):
    p = tmp_path / "result.json"
    p.write_text(json.dumps(_with(records["search"], [], "alternatives", 0, "configurations")))
    code, _, err = _run_unchanged(tmp_path, capsys, ["report", str(p), "-o", str(tmp_path / "o")])
    _assert_one_line(code, err, "alternatives[0].configurations: got [], expected one entry")
