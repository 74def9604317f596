"""Bad input, table-driven: every case is an input, a command, the exit code expected and words
the one-line message must contain. No case may end in a traceback, a second line on stderr, or
exit 0 for input that is wrong; none may leave a file behind where it was refused.

Classes: wrong types and shapes in task files, NaN and inf, values out of range, encodings,
search settings, CLI options, result records (`motorsel report`)."""

from __future__ import annotations

import json
import re

import pytest
from conftest import GIVEN_DRIVES, REPO

from motorsel.cli import main

# A planar task that needs no catalogue (explicit envelopes), so each case runs in milliseconds.
BASE = """
[robot.planar]
lengths_m = [0.1, 0.1]
masses_kg = [0.051, 0.051]
com_fraction = [0.5, 0.5]
[robot]
drive_masses = true
[task]
space = "translation"
payload_kg = 0.1
configurations = [[0.3, 0.5], [1.0, -1.2]]
""" + GIVEN_DRIVES

SEARCH = """
[robot.planar]
lengths_m = [0.1, 0.1]
masses_kg = [0.051, 0.051]
[task]
configurations = [[0.3, 0.5], [1.0, -1.2]]
[targets]
velocity_isotropic = 0.05
[search]
mode = "line"
candidates = ["maxon-110064+maxon-110324", "maxon-118752+maxon-166167"]
"""


def _set(text: str, key: str, value: str) -> str:
    """`text` with the line `key = ...` replaced by `key = value` (the first one)."""
    new, n = re.subn(rf"(?m)^{re.escape(key)} = .*$", f"{key} = {value}", text, count=1)
    assert n == 1, key
    return new


def _add(text: str, section: str, line: str) -> str:
    """`text` with `line` added right under the header `[section]`."""
    assert f"[{section}]\n" in text, section
    return text.replace(f"[{section}]\n", f"[{section}]\n{line}\n", 1)


# (id, task text, words the message must contain)
TASK_CASES = [
    ("payload-nan", _set(BASE, "payload_kg", "nan"), "task.payload_kg: got nan, expected a finite"),
    ("payload-inf", _set(BASE, "payload_kg", "inf"), "task.payload_kg: got inf, expected a finite"),
    ("payload-neg", _set(BASE, "payload_kg", "-1"), "task.payload_kg: -1 must be >= 0"),
    ("payload-str", _set(BASE, "payload_kg", '"x"'), "task.payload_kg: got 'x', expected a number"),
    (
        "payload-bool",
        _set(BASE, "payload_kg", "true"),
        "task.payload_kg: got True, expected a number",
    ),
    ("payload-table", _set(BASE, "payload_kg", "{a = 1}"), "task.payload_kg: got {'a': 1}"),
    (
        "masses-nan",
        _set(BASE, "masses_kg", "[nan, 0.05]"),
        "robot.planar.masses_kg: got [nan, 0.05]",
    ),
    ("masses-neg", _set(BASE, "masses_kg", "[-1, 0.05]"), "a mass cannot be negative"),
    (
        "lengths-str",
        _set(BASE, "lengths_m", '"abc"'),
        "robot.planar.lengths_m: got 'abc', expected",
    ),
    ("lengths-num", _set(BASE, "lengths_m", "3"), "robot.planar.lengths_m: got 3, expected a list"),
    (
        "lengths-inf",
        _set(BASE, "lengths_m", "[0.1, inf]"),
        "robot.planar.lengths_m: got [0.1, inf]",
    ),
    ("lengths-zero", _set(BASE, "lengths_m", "[0.1, 0]"), "every length must be > 0"),
    (
        "lengths-bools",
        _set(BASE, "lengths_m", "[true, false]"),
        "robot.planar.lengths_m: got [True",
    ),
    ("com-nan", _set(BASE, "com_fraction", "[nan, 0.5]"), "robot.planar.com_fraction: got [nan"),
    ("com-out", _set(BASE, "com_fraction", "[1.5, 0.5]"), "expected values in [0, 1]"),
    (
        "com-short",
        _set(BASE, "com_fraction", "[0.5]"),
        "robot.planar.com_fraction: 1 values, expected 2",
    ),
    (
        "drive-masses-str",
        _set(BASE, "drive_masses", '"yes"'),
        "robot.drive_masses: got 'yes', expected true or false",
    ),
    ("space-num", _set(BASE, "space", "3"), "task.space: got 3, expected a list of strings"),
    ("space-word", _set(BASE, "space", '"sideways"'), "task.space: 'sideways', expected one of"),
    ("space-bad-list", _set(BASE, "space", '["x", "w"]'), "expected distinct components"),
    ("space-twice", _set(BASE, "space", '["x", "x"]'), "expected distinct components"),
    (
        "config-short",
        _set(BASE, "configurations", "[[0.3, 0.5], [1.0]]"),
        "task.configurations[1]: 1 values, expected 2",
    ),
    (
        "config-nan",
        _set(BASE, "configurations", "[[0.3, nan]]"),
        "task.configurations: got [[0.3, nan]], expected finite",
    ),
    (
        "config-str",
        _set(BASE, "configurations", '"up"'),
        "task.configurations: got 'up', expected a list of lists",
    ),
    (
        "config-flat",
        _set(BASE, "configurations", "[0.3, 0.5, 0.1]"),
        "task.configurations: got [0.3, 0.5, 0.1]",
    ),
    (
        "config-and-path",
        _add(BASE, "task", "tip_path = [[0.1, 0.0]]"),
        "give exactly one of configurations or tip_path",
    ),
    ("margin-nan", _add(BASE, "task", "torque_margin = nan"), "task.torque_margin: got nan"),
    (
        "margin-one",
        _add(BASE, "task", "torque_margin = 1.0"),
        "task.torque_margin: 1.0 must be < 1",
    ),
    (
        "weight-singular",
        _add(BASE, "task", "velocity_weight = [[1, 0], [1, 0]]"),
        "task.velocity_weight: expected k <= 2 independent rows",
    ),
    (
        "force-weight-shape",
        _add(BASE, "task", "force_weight = [[1, 0]]"),
        "task.force_weight: 1 rows, expected 2",
    ),
    (
        "refs-nan",
        _add(BASE, "task", "external_forces_N = [[nan, 0]]"),
        "task.external_forces_N: got [[nan, 0]]",
    ),
    (
        "refs-3d",
        _add(BASE, "task", "external_forces_N = [[1, 0, 0]]"),
        "task.external_forces_N[0]: 3 values, expected 2",
    ),
    (
        "refs-both-ell",
        _add(
            BASE,
            "task",
            "external_force_ellipsoid = [[1, 0], [0, 1]]\n"
            "external_force_generators = [[1, 0], [0, 1]]",
        ),
        "give external_force_ellipsoid or external_force_generators, not both",
    ),
    (
        "ellipsoid-singular",
        _add(BASE, "task", "external_force_ellipsoid = [[1, 0], [0, 0]]"),
        "task.external_force_ellipsoid: singular",
    ),
    (
        "offset-short",
        _add(BASE, "task", "payload_offset_m = [0.1]"),
        "task.payload_offset_m: got [0.1], expected a list of 3 numbers",
    ),
    (
        "unknown-task-key",
        _add(BASE, "task", "payload_g = 1"),
        "task.payload_g: unknown key, expected one of",
    ),
    ("unknown-robot-key", _add(BASE, "robot", "tipp = 1"), "robot.tipp: unknown key"),
    (
        "unknown-section",
        BASE + "\n[reportt]\n",
        "top level.reportt: unknown key, expected one of drive_extras, drives, gear_efficiency, "
        "gear_efficiency_back, gear_mass, gear_tilting_moment, limits, load_case, motion, robot, "
        "search, supply, targets, task",
    ),
    ("report-section-gone", BASE + "\n[report]\ntitle = 'x'\n", "top level.report: unknown key"),
    ("task-scalar", BASE.replace("[task]\nspace", "task2 = 1\n[taskx]\nspace"), "unknown key"),
    (
        "planar-scalar",
        BASE.replace(
            "[robot.planar]\nlengths_m = [0.1, 0.1]\nmasses_kg = [0.051, 0.051]\n"
            "com_fraction = [0.5, 0.5]\n[robot]\n",
            "[robot]\nplanar = 3\n",
        ),
        "robot.planar: got 3, expected a table",
    ),
    ("gravity-short", _add(BASE, "robot", "gravity = [0, -9.8, 0, 1]"), "robot.gravity"),
    ("gravity-nan", _add(BASE, "robot", "gravity = [0, nan, 0]"), "robot.gravity: got [0, nan, 0]"),
    (
        "fixed-on-planar",
        _add(BASE, "robot", "fixed = {j1 = 0.0}"),
        "robot.fixed: a planar chain has no joints to fix",
    ),
    (
        "joints-str",
        _add(BASE, "robot", 'joints = "j1"'),
        "robot.joints: got 'j1', expected a list of strings",
    ),
    (
        "urdf-num",
        "[robot]\nurdf = 3\ntip = 'x'\n[task]\nconfigurations = [[0]]\n",
        "robot.urdf: got 3, expected a string",
    ),
    (
        "erd-num",
        "[robot]\nexample_robot_data = 3\ntip = 'x'\n[task]\nconfigurations = [[0]]\n",
        "robot.example_robot_data: got 3, expected a string",
    ),
    (
        "tip-num",
        "[robot]\nurdf = 'a.urdf'\ntip = 3\n[task]\nconfigurations = [[0]]\n",
        "robot.tip: got 3, expected a string",
    ),
    (
        "two-robots",
        _add(BASE, "robot", "urdf = 'a.urdf'"),
        "robot: give exactly one of urdf, example_robot_data or [robot.planar] (got urdf, planar)",
    ),
    ("no-robot", "[task]\nconfigurations = [[0]]\n", "robot: missing table [robot]"),
    (
        "erd-unknown",
        "[robot]\nexample_robot_data = 'nope/x.urdf'\ntip = 'x'\n[task]\nconfigurations = [[0]]\n",
        "robot.example_robot_data: no file 'nope/x.urdf' in example-robot-data",
    ),
    (
        "drives-scalar",
        "drives = 3\n" + BASE.split("[drives.j1]")[0],
        "drives: got 3, expected a table",
    ),
    (
        "drive-scalar",
        BASE.split("[drives.j1]")[0] + "[drives]\nj1 = 3\nj2 = 3\n",
        "drives.j1: got 3, expected a table",
    ),
    ("drive-mass-nan", _set(BASE, "mass_kg", "nan"), "drives.j1.mass_kg: got nan"),
    ("drive-mass-neg", _set(BASE, "mass_kg", "-0.1"), "drives.j1.mass_kg: -0.1 must be >= 0"),
    (
        "envelope-nan",
        _set(BASE, "envelope", "[[0, 0], [nan, 0], [0, 3.0]]"),
        "drives.j1.envelope: got [[0, 0], [nan, 0]",
    ),
    (
        "envelope-3col",
        _set(BASE, "envelope", "[[0, 0, 0], [1, 0, 0], [0, 3, 0]]"),
        "drives.j1.envelope[0]: 3 values, expected 2",
    ),
    (
        "drive-unknown-joint",
        BASE + "[drives.j3]\nenvelope = [[0, 0], [1, 0], [0, 3]]\nmass_kg = 0.1\n",
        "drives.j3: no actuated joint 'j3', expected one of j1, j2",
    ),
    (
        "drive-two-kinds",
        _add(BASE, "drives.j1", 'drive = "maxon-110064+maxon-110324"'),
        "drives.j1: give exactly one of drive",
    ),
    (
        "drive-id-num",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            "drive = 3\n[drives.j2]",
            1,
        ),
        "drives.j1.drive: got 3, expected a string",
    ),
    (
        "drive-mode",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            'drive = "maxon-110064+maxon-110324"\nmode = "fast"\n[drives.j2]',
            1,
        ),
        "drives.j1.mode: 'fast', expected one of",
    ),
    (
        "drive-voltage-str",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            'drive = "maxon-110064+maxon-110324"\nvoltage_V = "x"\n[drives.j2]',
            1,
        ),
        "drives.j1.voltage_V: got 'x', expected a number",
    ),
    (
        "drive-current-neg",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            'drive = "maxon-110064+maxon-110324"\ncurrent_limit_A = -1\n[drives.j2]',
            1,
        ),
        "drives.j1.current_limit_A: -1 must be > 0",
    ),
    (
        "drive-unknown-part",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            'drive = "maxon-99+maxon-110324"\n[drives.j2]',
            1,
        ),
        "drives.j1.drive: unknown motor id 'maxon-99'",
    ),
    (
        "power-missing",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            "power_W = 1.0\nmass_kg = 0.1\n[drives.j2]",
            1,
        ),
        "drives.j1.max_speed_rad_s: missing",
    ),
    (
        "power-nan",
        BASE.replace(
            "envelope = [[0, 0], [1.0, 0], [0, 3.0]]\nmass_kg = 0.05\n[drives.j2]",
            "power_W = nan\nmax_speed_rad_s = 1\nmax_torque_Nm = 1\nmass_kg = 0.1\n[drives.j2]",
            1,
        ),
        "drives.j1.power_W: got nan",
    ),
    ("missing-drive", BASE.split("[drives.j2]")[0], "drives: no drive for joint(s) j2"),
    ("targets-scalar", "targets = 3\n" + BASE, "targets: got 3, expected a table"),
    (
        "target-nan",
        BASE + "[targets]\nvelocity_isotropic = nan\n",
        "targets.velocity_isotropic: got nan",
    ),
    (
        "target-unknown",
        BASE + "[targets]\nvelocity_iso = 0.1\n",
        "targets.velocity_iso: unknown key, expected one of",
    ),
    (
        "target-rvs-str",
        BASE + "[targets]\nrvs_generable = 'yes'\n",
        "targets.rvs_generable: got 'yes', expected true or false",
    ),
    (
        "target-force-no-rvs",
        BASE + "[targets]\nforce_isotropic = 1.0\n",
        "targets.force_isotropic: the task has no required velocity set",
    ),
    (
        "target-peak-shape",
        BASE + "[targets]\npeak_speed = 3\n",
        "targets.peak_speed: got 3, expected a list",
    ),
    (
        "target-peak-zero",
        BASE + "[targets]\npeak_speed = [{direction = [0, 0], min_m_s = 0.1}]\n",
        "targets.peak_speed[0].direction: got [0, 0], expected 2 numbers, not all 0",
    ),
    (
        "target-peak-nan",
        BASE + "[targets]\npeak_speed = [{direction = [1, 0], min_m_s = nan}]\n",
        "targets.peak_speed[0].min_m_s: got nan",
    ),
]

# search settings (command: search)
SEARCH_CASES = [
    (
        "top-str",
        _add(SEARCH, "search", 'top = "five"'),
        "search.top: got 'five', expected a whole number >= 1",
    ),
    (
        "top-float",
        _add(SEARCH, "search", "top = 2.5"),
        "search.top: got 2.5, expected a whole number >= 1",
    ),
    (
        "top-zero",
        _add(SEARCH, "search", "top = 0"),
        "search.top: got 0, expected a whole number >= 1",
    ),
    ("max-mass-nan", _add(SEARCH, "search", "max_mass_kg = nan"), "search.max_mass_kg: got nan"),
    (
        "voltage-str",
        _add(SEARCH, "search", 'voltage_V = "x"'),
        "search.voltage_V: got 'x', expected a number",
    ),
    ("voltage-zero", _add(SEARCH, "search", "voltage_V = 0"), "search.voltage_V: 0 must be > 0"),
    (
        "current-str",
        _add(SEARCH, "search", 'current_limit_A = "x"'),
        "search.current_limit_A: got 'x'",
    ),
    (
        "makers-str",
        _add(SEARCH, "search", 'makers = "maxon"'),
        "search.makers: got 'maxon', expected a list of strings",
    ),
    (
        "direct-str",
        _add(SEARCH, "search", 'direct_drive = "no"'),
        "search.direct_drive: got 'no', expected true or false",
    ),
    (
        "actuators-num",
        _add(SEARCH, "search", "actuators = 1"),
        "search.actuators: got 1, expected true or false",
    ),
    ("mode-fast", _set(SEARCH, "mode", '"fast"'), "search.mode: 'fast', expected one of"),
    ("search-typo", _add(SEARCH, "search", 'modee = "line"'), "search.modee: unknown key"),
    (
        "objective-num",
        _add(SEARCH, "search", "objective = 3"),
        "search.objective: got 3, expected a string",
    ),
    (
        "joints-unknown",
        SEARCH + "[search.joints.j9]\nmode = 'line'\n",
        "search.joints.j9: no actuated joint 'j9'",
    ),
    (
        "joint-scalar",
        SEARCH + "[search.joints]\nj1 = 3\n",
        "search.joints.j1: got 3, expected a table",
    ),
    (
        "joint-key",
        SEARCH + "[search.joints.j1]\nmax_mass = 1\n",
        "search.joints.j1.max_mass: unknown key",
    ),
    (
        "joint-drive-num",
        SEARCH + "[search.joints.j1]\ndrive = 3\n",
        "search.joints.j1.drive: got 3, expected a string",
    ),
    (
        "min-torque-neg",
        SEARCH + "[search.joints.j1]\nmin_torque_Nm = -1\n",
        "search.joints.j1.min_torque_Nm: -1 must be >= 0",
    ),
    (
        "candidate-unknown",
        _set(SEARCH, "candidates", '["maxon-1+maxon-2"]'),
        "candidates for joint j1: unknown motor id 'maxon-1'",
    ),
    (
        "search-scalar",
        "search = 3\n" + SEARCH.split("[search]")[0],
        "search: got 3, expected a table",
    ),
    ("search-with-drives", BASE + "[search]\n", "[drives] fixes every joint's drive"),
    ("nothing-to-search", SEARCH.split("[targets]")[0], "no [targets] and no [search] table"),
]


def _run(tmp_path, capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _assert_one_line(code, err, words, expected=2):
    assert code == expected, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert words in err, err


@pytest.mark.parametrize(("case", "text", "words"), TASK_CASES, ids=[c[0] for c in TASK_CASES])
def test_bad_task_file(tmp_path, capsys, case, text, words):
    p = tmp_path / "task.toml"
    p.write_text(text)
    code, out, err = _run(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, words)
    assert str(p) in err  # the message names the file
    assert out == ""


@pytest.mark.parametrize(("case", "text", "words"), SEARCH_CASES, ids=[c[0] for c in SEARCH_CASES])
def test_bad_search_task(tmp_path, capsys, case, text, words):
    p = tmp_path / "task.toml"
    p.write_text(text)
    code, _, err = _run(tmp_path, capsys, ["search", str(p), "--quiet"])
    _assert_one_line(code, err, words)
    assert str(p) in err


@pytest.mark.parametrize(
    ("case", "data", "words"),
    [
        ("latin1", "[task]\n# Gewicht: 5 kg \xb1 0.1\n".encode("latin-1"), "not UTF-8 text (byte"),
        ("binary", b"\x89PNG\r\n\x1a\n\x00\x00", "not UTF-8 text"),
        ("not-toml", b"[robot\nx = ", "not valid TOML"),
        ("nul", b"[robot]\x00", "not valid TOML"),
    ],
    ids=["latin1", "binary", "not-toml", "nul"],
)
def test_task_file_encodings(tmp_path, capsys, case, data, words):
    p = tmp_path / "task.toml"
    p.write_bytes(data)
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(p)])
    _assert_one_line(code, err, words)


def test_task_path_problems(tmp_path, capsys):
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(tmp_path / "none.toml")])
    _assert_one_line(code, err, "none.toml: no such task file")
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(tmp_path)])
    _assert_one_line(code, err, "is a directory, expected a task file")


# ----------------------------------------------------------------------------- CLI options

OPTION_CASES = [
    ("top-zero", ["search", "{search}", "--top", "0"], "--top 0: expected a whole number from 1"),
    ("top-huge", ["search", "{search}", "--top", "1000"], "--top 1000: expected a whole number "
     "from 1 to 100"),
    ("workers-huge", ["search", "{search}", "--workers", "100000"], "--workers 100000: expected "
     "a whole number from 1 to"),
    ("top-str", ["search", "{search}", "--top", "x"], "argument --top: invalid int value: 'x'"),
    (
        "workers-zero",
        ["search", "{search}", "--workers", "0"],
        "--workers 0: expected a whole number from 1 to",
    ),
    (
        "workers-neg",
        ["search", "{search}", "--workers", "-3"],
        "--workers -3: expected a whole number from 1 to",
    ),
    (
        "time-neg",
        ["search", "{search}", "--time-limit", "-5"],
        "--time-limit -5.0: expected a number of seconds > 0",
    ),
    (
        "time-nan",
        ["search", "{search}", "--time-limit", "nan"],
        "--time-limit nan: expected a number of seconds > 0",
    ),
    (
        "voltage-nan",
        ["envelope", "maxon-110064+maxon-110324", "--voltage", "nan"],
        "--voltage nan: expected a number > 0",
    ),
    (
        "voltage-neg",
        ["envelope", "maxon-110064+maxon-110324", "--voltage", "-1"],
        "--voltage -1.0: expected a number > 0",
    ),
    (
        "current-zero",
        ["envelope", "maxon-110064+maxon-110324", "--current-limit", "0"],
        "--current-limit 0.0: expected a number > 0",
    ),
    (
        "plot-format",
        ["envelope", "maxon-110064+maxon-110324", "--plot", "{tmp}/e.svgx"],
        "unknown plot format '.svgx'",
    ),
    (
        "plot-no-suffix",
        ["envelope", "maxon-110064+maxon-110324", "--plot", "{tmp}/e"],
        "unknown plot format '(no suffix)'",
    ),
    ("unknown-drive", ["envelope", "maxon-1+maxon-2"], "unknown motor id 'maxon-1'"),
    (
        "mode",
        ["envelope", "maxon-110064+maxon-110324", "--mode", "fast"],
        "argument --mode: invalid choice: 'fast'",
    ),
    ("report-missing", ["report", "{tmp}/none.json", "-o", "{tmp}/r"], "none.json: no such file"),
    ("report-dir", ["report", "{tmp}", "-o", "{tmp}/r"], "is a directory, expected a result.json"),
    ("validate-missing", ["catalog", "validate", "{tmp}/nothing"], "nothing"),
    ("no-command", [], "the following arguments are required: command"),
]


@pytest.mark.parametrize(("case", "argv", "words"), OPTION_CASES, ids=[c[0] for c in OPTION_CASES])
def test_bad_options(tmp_path, capsys, case, argv, words):
    (tmp_path / "s.toml").write_text(SEARCH)
    argv = [a.format(search=tmp_path / "s.toml", tmp=tmp_path) for a in argv]
    code, _, err = _run(tmp_path, capsys, argv)
    assert code == 2, err
    assert "Traceback" not in err and words in err, err
    assert not (tmp_path / "r").exists() and not (tmp_path / "e.svgx").exists()


# ----------------------------------------------------------------------------- result records


@pytest.fixture(scope="session")  # (built once per worker: three modules use it)
def records(tmp_path_factory):
    """A real evaluation record and a real search record."""
    d = tmp_path_factory.mktemp("records")
    assert (
        main(
            [
                "evaluate",
                str(REPO / "examples" / "planar2" / "task.toml"),
                "--report",
                str(d / "ev"),
            ]
        )
        == 0
    )
    (d / "s.toml").write_text(SEARCH)
    assert main(["search", str(d / "s.toml"), "--quiet", "--report", str(d / "se")]) == 0
    return {
        "evaluation": json.loads((d / "ev" / "result.json").read_text()),
        "search": json.loads((d / "se" / "result.json").read_text()),
    }


def _without(rec, *path):
    rec = json.loads(json.dumps(rec))
    d = rec
    for k in path[:-1]:
        d = d[k]
    del d[path[-1]]
    return rec


def _with(rec, value, *path):
    rec = json.loads(json.dumps(rec))
    d = rec
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return rec


RECORD_CASES = [
    (
        "no-kind",
        lambda r: _without(r, "kind"),
        "kind: got None, expected 'search', 'evaluation', 'grasp-search', 'grasp-evaluation', "
        "'pareto' or 'sweep'",
    ),
    ("kind-other", lambda r: _with(r, "grasp", "kind"), "kind: got 'grasp'"),
    (
        "no-version",
        lambda r: _without(r, "record_version"),
        "record_version: got None, expected a whole number",
    ),
    (
        "version-99",
        lambda r: _with(r, 99, "record_version"),
        "record_version 99 is newer than this motorsel reads (1)",
    ),
    (
        "version-str",
        lambda r: _with(r, "1", "record_version"),
        "record_version: got '1', expected a whole number",
    ),
    ("version-0", lambda r: _with(r, 0, "record_version"), "record_version 0: expected 1 to 1"),
    (
        "task-str",
        lambda r: _with(r, "task.toml", "task"),
        "task: got 'task.toml', expected a table",
    ),
    ("no-joints", lambda r: _without(r, "task", "joints"), "task.joints: missing"),
    ("no-alternatives", lambda r: _without(r, "alternatives"), "alternatives: missing"),
    (
        "no-drives",
        lambda r: _without(r, "alternatives", 0, "drives"),
        "alternatives[0].drives: missing",
    ),
    (
        "drive-mass-str",
        lambda r: _with(r, "x", "alternatives", 0, "drives", 1, "mass_kg"),
        "alternatives[0].drives[1].mass_kg: got 'x', expected a number",
    ),
    (
        "drive-joint-wrong",
        lambda r: _with(r, "j9", "alternatives", 0, "drives", 0, "joint"),
        "alternatives[0].drives: joints ['j9', 'j2'], expected the task's joints",
    ),
    ("view-no-plane", lambda r: _without(r, "views", 0, "plane"), "views[0].plane: missing"),
    (
        "view-plane-3",
        lambda r: _with(r, ["x", "y", "z"], "views", 0, "plane"),
        "views[0].plane: got ['x', 'y', 'z'], expected two component names",
    ),
    (
        "configs-str",
        lambda r: _with(r, "many", "alternatives", 0, "configurations"),
        "alternatives[0].configurations: got 'many', expected a list",
    ),
    (
        "velocity-missing",
        lambda r: _without(r, "alternatives", 0, "configurations", 0, "velocity"),
        "alternatives[0].configurations[0].velocity: missing",
    ),
    (
        "feasible-str",
        lambda r: _with(r, "yes", "feasible"),
        "feasible: got 'yes', expected true or false",
    ),
    ("not-object", lambda r: [1, 2], "the record: expected a JSON object"),
]
SEARCH_RECORD_CASES = [
    (
        "ranking-drive-mass",
        lambda r: _with(r, "x", "ranking", 0, "drives", "j1", "mass_kg"),
        "result.ranking[0].drives.j1.mass_kg: got 'x', expected int or float",
    ),
    (
        "ranking-no-rank",
        lambda r: _without(r, "ranking", 0, "rank"),
        "result.ranking[0]: missing key 'rank'",
    ),
    (
        "ranking-str",
        lambda r: _with(r, "first", "ranking"),
        "ranking: got 'first', expected a list",
    ),
    ("diagnosis-num", lambda r: _with(r, 3, "diagnosis"), "diagnosis: got 3, expected a list"),
]


def _render(tmp_path, capsys, record, text=None):
    p = tmp_path / "result.json"
    if text is None:
        text = json.dumps(record)
    p.write_text(text)
    return _run(tmp_path, capsys, ["report", str(p), "-o", str(tmp_path / "out")])


@pytest.mark.parametrize(
    ("case", "change", "words"), RECORD_CASES, ids=[c[0] for c in RECORD_CASES]
)
@pytest.mark.parametrize("kind", ["evaluation", "search"])
def test_bad_result_record(tmp_path, capsys, records, case, change, words, kind):
    code, _, err = _render(tmp_path, capsys, change(records[kind]))
    _assert_one_line(code, err, words)
    assert "result.json" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("case", "change", "words"), SEARCH_RECORD_CASES, ids=[c[0] for c in SEARCH_RECORD_CASES]
)
def test_bad_search_record(tmp_path, capsys, records, case, change, words):
    code, _, err = _render(tmp_path, capsys, change(records["search"]))
    _assert_one_line(code, err, words)
    assert not (tmp_path / "out").exists()


def test_deeply_nested_and_non_json_records(tmp_path, capsys, records):
    code, _, err = _render(tmp_path, capsys, None, "[" * 100_000 + "]" * 100_000)
    _assert_one_line(code, err, "nested too deeply")
    code, _, err = _render(tmp_path, capsys, None, "{not json")
    _assert_one_line(code, err, "not a JSON file")
    (tmp_path / "result.json").write_bytes(b"\xff\xfe\x00")
    code, _, err = _run(
        tmp_path, capsys, ["report", str(tmp_path / "result.json"), "-o", str(tmp_path / "o")]
    )
    _assert_one_line(code, err, "not UTF-8 text")


def test_good_records_render(tmp_path, capsys, records):
    for kind, rec in records.items():
        (tmp_path / kind).mkdir()
        code, _, err = _render(tmp_path / kind, capsys, rec)
        assert code == 0, err
        assert (tmp_path / kind / "out" / "report.html").is_file()


def test_report_into_the_current_directory_is_refused(tmp_path, capsys, records, monkeypatch):
    (tmp_path / "result.json").write_text(json.dumps(records["evaluation"]))
    (tmp_path / "notes.txt").write_text("mine")
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(tmp_path, capsys, ["report", "result.json", "-o", "."])
    _assert_one_line(code, err, "not a motorsel report: result.json is not a file motorsel wrote")
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_the_case_count():
    n = (
        len(TASK_CASES)
        + len(SEARCH_CASES)
        + 4
        + len(OPTION_CASES)
        + 2 * len(RECORD_CASES)
        + len(SEARCH_RECORD_CASES)
    )
    assert n >= 150, n


# ----------------------------------------------------------------------------- imports and maps

MOTOR_HEADER = (
    "Part number,Manufacturer,Nominal voltage [V],No load speed [rpm],No load current [mA],"
    "Nominal torque (max. continuous torque) [mNm],Nominal current (max. continuous current) [A],"
    "Stall torque [mNm],Terminal resistance [Ω],Torque constant [mNm/A],Speed constant [rpm/V],"
    "Speed/torque gradient [rpm/mNm],Max. permissible speed [rpm],Weight [g],Source\n"
)
RE25 = "118752,maxon,24,9560,36.9,26.3,1.16,243,2.32,23.4,408,40.3,14000,130,datasheet\n"

MAP_CASES = [
    ("constants-num", "constants = 3\n", "constants: got 3, expected a table"),
    (
        "constants-list",
        "[constants]\nsource = [1, 2]\n",
        "constants.source: got [1, 2], expected a string",
    ),
    ("ignore-num", "ignore = 3\n", "ignore: got 3, expected a list of strings"),
    ("ignore-str", 'ignore = "Colour"\n', "ignore: got 'Colour', expected a list of strings"),
    (
        "where-str",
        '[where]\ntype = "planetary"\n',
        "where.type: got 'planetary', expected a list of strings",
    ),
    ("where-num", "where = 3\n", "where: got 3, expected a table"),
    ("values-num", "values = 3\n", "values: got 3, expected a table"),
    ("values-inner", "[values]\ntype = 3\n", "values.type: got 3, expected a table"),
    ("exclude-num", "exclude = 3\n", "exclude: got 3, expected a table"),
    ("exclude-reason", "[exclude]\nmaxon-1 = 3\n", "exclude.maxon-1: got 3, expected a string"),
    ("exclude-rows-num", "exclude_rows = 3\n", "exclude_rows: got 3, expected a list of tables"),
    (
        "exclude-rows-keys",
        'exclude_rows = [{match = {a = "b"}}]\n',
        "exclude_rows[0]: got {'match'",
    ),
    (
        "exclude-rows-match",
        'exclude_rows = [{match = 3, reason = "r"}]\n',
        "exclude_rows[0].match: got 3, expected a table",
    ),
    ("fix-num", "fix = 3\n", "fix: got 3, expected a list of tables"),
    (
        "fix-set",
        'fix = [{match = {a = "b"}, set = 3, reason = "r"}]\n',
        "fix[0].set: got 3, expected a table",
    ),
    ("keys-num", "keys = 3\n", "keys: got 3, expected a table"),
    ("keys-strip", "[keys]\nstrip = 3\n", "keys.strip: got 3, expected a string"),
    ("columns-num", "columns = 3\n", "columns: got 3, expected a table"),
    ("columns-bad", '[columns]\n"Colour" = 3\n', "columns.'Colour': expected a column name"),
    ("kind-num", "kind = 3\n", "kind: got 3, expected a string"),
    ("kind-word", 'kind = "spring"\n', "kind: got 'spring', expected one of motor, gear"),
    ("id-num", "id = 3\n", "id: got 3, expected a string"),
    ("format", 'format = "long"\n', "format = 'long', expected 'table' or 'wide'"),
    ("unknown", "colums = 3\n", "unknown key 'colums'"),
    ("toml", "[constants\n", "not valid TOML"),
]


@pytest.mark.parametrize(("case", "text", "words"), MAP_CASES, ids=[c[0] for c in MAP_CASES])
def test_bad_map_file(tmp_path, capsys, case, text, words):
    (tmp_path / "m.csv").write_text(MOTOR_HEADER + RE25)
    (tmp_path / "map.toml").write_text(text)
    argv = ["catalog", "import", str(tmp_path / "m.csv"), "--kind", "motor"]
    argv += ["--map", str(tmp_path / "map.toml"), "-o", str(tmp_path / "o-motors.csv")]
    code, _, err = _run(tmp_path, capsys, argv)
    _assert_one_line(code, err, words)
    assert "map.toml" in err and not (tmp_path / "o-motors.csv").exists()


def test_map_file_encoding(tmp_path, capsys):
    (tmp_path / "m.csv").write_text(MOTOR_HEADER + RE25)
    (tmp_path / "map.toml").write_bytes("# Gr\xf6\xdfe\n".encode("latin-1"))
    argv = ["catalog", "import", str(tmp_path / "m.csv"), "--kind", "motor"]
    argv += ["--map", str(tmp_path / "map.toml"), "-o", str(tmp_path / "o-motors.csv")]
    code, _, err = _run(tmp_path, capsys, argv)
    _assert_one_line(code, err, "map.toml: not UTF-8 text")


def test_an_underscore_number_is_not_a_number(tmp_path, capsys):
    (tmp_path / "m.csv").write_text(MOTOR_HEADER + RE25.replace(",24,", ",2_4,", 1))
    argv = ["catalog", "import", str(tmp_path / "m.csv"), "--kind", "motor"]
    code, _, err = _run(tmp_path, capsys, [*argv, "-o", str(tmp_path / "o-motors.csv")])
    assert code == 2 and "'2_4' is not a number" in err, err
    assert not (tmp_path / "o-motors.csv").exists()


def test_full_precision_survives_an_import(tmp_path, capsys):
    from motorsel.catalog import load_catalog

    (tmp_path / "m.csv").write_text(MOTOR_HEADER + RE25.replace(",9560,", ",9560.5951234,", 1))
    argv = ["catalog", "import", str(tmp_path / "m.csv"), "--kind", "motor"]
    out = tmp_path / "cat" / "o-motors.csv"
    code, _, err = _run(tmp_path, capsys, [*argv, "-o", str(out)])
    assert code == 0, err
    assert ",9560.5951234," in out.read_text()
    assert load_catalog([out]).motors["maxon-118752"].values["no_load_speed_rpm"] == 9560.5951234


def test_a_formula_without_a_saved_value_is_refused(tmp_path, capsys):
    import openpyxl

    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(MOTOR_HEADER.strip().split(","))
    ws.append([int(x) if x.isdigit() else x for x in RE25.strip().split(",")])
    ws["C2"] = "=12*2"  # openpyxl saves the formula, never its value
    wb.save(tmp_path / "m.xlsx")
    argv = ["catalog", "import", str(tmp_path / "m.xlsx"), "--kind", "motor"]
    code, _, err = _run(tmp_path, capsys, [*argv, "-o", str(tmp_path / "o-motors.csv")])
    _assert_one_line(code, err, "cell C2: formula '=12*2' without a saved value")
    assert not (tmp_path / "o-motors.csv").exists()


def test_catalogue_directories(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("x")
    code, _, err = _run(tmp_path, capsys, ["catalog", "list", "motors", "--catalog", str(empty)])
    assert code == 2 and "no catalogue files (*.csv) in this directory" in err, err
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(empty)])
    assert code == 2 and "no catalogue files" in err, err
    upper = tmp_path / "upper"
    upper.mkdir()
    (upper / "MY-MOTORS.CSV").write_text(MOTOR_HEADER + RE25)
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(upper)])
    assert code == 2 and "MY-MOTORS.CSV" in err  # read (and found not to be in catalogue form)
    nul = tmp_path / "nul"
    nul.mkdir()
    (nul / "x-motors.csv").write_bytes(b"id,manufacturer\x00\n")
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(nul)])
    assert code == 2 and "x-motors.csv" in err and "Traceback" not in err, err


@pytest.mark.parametrize("mass", ["-0.5", "nan"])
def test_a_urdf_link_with_a_bad_mass(tmp_path, capsys, mass):
    from test_evaluate import PLANAR_URDF

    (tmp_path / "arm.urdf").write_text(
        PLANAR_URDF.replace('<mass value="0.051"/>', f'<mass value="{mass}"/>', 1)
    )
    p = tmp_path / "t.toml"
    p.write_text('[robot]\nurdf = "arm.urdf"\ntip = "tool"\n[task]\nconfigurations = [[0, 0]]\n')
    code, _, err = _run(tmp_path, capsys, ["evaluate", str(p)])
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "robot.urdf" in err and ("expected a finite mass >= 0" in err or "cannot be read" in err)


@pytest.mark.parametrize(("kind", "value"), [("motors", "hydraulic"), ("gears", "harmonic drive")])
def test_a_part_type_outside_the_documented_ones(tmp_path, capsys, kind, value):
    import csv

    src = REPO / "catalogs" / ("curated-motors.csv" if kind == "motors" else "curated-gears.csv")
    rows = list(csv.reader(src.open()))
    col = rows[0].index("type")
    rows[1][col] = value
    out = tmp_path / f"x-{kind}.csv"
    with out.open("w", newline="") as fh:
        csv.writer(fh).writerows(rows[:2])
    code, _, err = _run(tmp_path, capsys, ["catalog", "validate", str(out)])
    assert code == 2 and f":2:type: {value!r}, expected one of" in err, err
