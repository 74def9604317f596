"""The command line: one JSON object with --json, plots that decode, one-line errors, exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import pytest
from conftest import REPO

import motorsel
from motorsel.cli import main


def test_public_namespace():
    ns: dict = {}
    exec("from motorsel import *", ns)
    assert sorted(motorsel.__all__) == motorsel.__all__
    for name in motorsel.__all__:
        assert name in ns


def test_envelope_json_is_one_object(capsys):
    assert main(["envelope", "maxon-110064+maxon-110324", "--mode", "line", "--json"]) == 0
    out = capsys.readouterr().out
    data = json.loads(out)  # exactly one object, nothing else on stdout
    assert out.strip().count("\n") == 0
    for key in ("vertices", "max_torque_Nm", "max_speed_rad_s", "mass_kg"):
        assert key in data
    assert data["mass_kg"] == pytest.approx(0.052)
    # line mode: the datasheet stall torque 4.84 mNm through the gear (not 11500 rpm / 2580)
    assert data["max_torque_Nm"] == pytest.approx(369.59493715206 * 0.65 * 4.84e-3)
    assert [p["id"] for p in data["parts"]] == ["maxon-110064", "maxon-110324"]


def test_envelope_with_catalog_option_and_voltage(small_catalog, capsys):
    args = [
        "envelope",
        "maxon-118752+maxon-166167",
        "--catalog",
        str(small_catalog),
        "--no-shipped",
        "--mode",
        "line",
        "--voltage",
        "12",
        "--json",
    ]
    assert main(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["limits"]["voltage_V"] == 12


def test_envelope_text_and_plot(tmp_path, capsys):
    png = tmp_path / "env.png"
    assert main(["envelope", "maxon-118752+maxon-166167", "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "continuous envelope at the joint, drive mass 320.0 g" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image

    img = matplotlib.image.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 500
    assert img.std() > 0.05  # something is drawn


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["envelope", "maxon-118752+maxon-110324"],
            "motorsel: error: gearhead 'maxon-110324' does not mount on motor 'maxon-118752' "
            "according to the catalogue's compatibility tables; 3 gearheads do, e.g. maxon-144043, "
            "maxon-166167, maxon-166936",
        ),
        (["envelope", "maxon-99999999"], "motorsel: error: unknown drive id 'maxon-99999999'"),
        (
            ["envelope", "maxon-110324"],
            "motorsel: error: 'maxon-110324' is a gearhead; a drive is MOTOR_ID+GEAR_ID, "
            "a motor or an actuator",
        ),
        (
            ["envelope", "robotis-XM430-W350"],
            "motorsel: error: robotis-XM430-W350: actuator has no continuous torque rating "
            "(output_continuous_torque_Nm); use mode 'intermittent' or 'line'",
        ),
        (
            ["envelope", "maxon-110064+maxon-110324", "--mode", "fast"],
            "motorsel envelope: error: argument --mode: invalid choice: 'fast'",
        ),
        (
            ["envelope", "maxon-110064+maxon-110324", "--voltage", "-1"],
            "motorsel: error: --voltage -1.0: expected a number > 0",
        ),
        (
            ["envelope", "maxon-110064+maxon-110324", "--catalog", "/nonexistent"],
            "/nonexistent:-:-: no such file or directory, expected a catalogue CSV",
        ),
    ],
)
def test_bad_input_one_line_exit_2(argv, message, capsys):
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(message), captured.err
    assert len(captured.err.strip().splitlines()) == 1
    assert "Traceback" not in captured.err


def test_console_script_runs_without_traceback():
    r = subprocess.run(
        [sys.executable, "-m", "motorsel.cli", "envelope", "nope"], capture_output=True, text=True
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stdout == ""


def test_catalog_list_and_show(capsys):
    assert main(["catalog", "list", "drives", "--grep", "maxon-110064+"]) == 0
    drives = capsys.readouterr().out.split()
    assert "maxon-110064+maxon-110324" in drives
    assert main(["catalog", "show", "maxon-110324"]) == 0
    out = capsys.readouterr().out
    assert "reduction" in out and "369.5949" in out and "source" in out


def test_wheel_ships_catalogues_and_templates(tmp_path):
    """An installed (not editable) motorsel finds its catalogues: they are inside the wheel."""
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(REPO),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    wheel = next(tmp_path.glob("motorsel-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert "motorsel/_data/catalogs/maxon-motors.csv" in names
    assert "motorsel/_data/catalogs/maxon-compatibility.csv" in names
    assert any(n.startswith("motorsel/_data/templates/") for n in names)


def test_help_states_defaults(capsys):
    assert main(["envelope", "--help"]) == 0
    out = capsys.readouterr().out
    assert "(default: continuous)" in out and "(default: nominal)" in out
    assert main(["search", "--help"]) == 0
    out = capsys.readouterr().out
    assert "(default 1)" in out and "(default: [search] top, 5)" in out


def test_progress_without_a_terminal_is_a_line_now_and_then(capsys):
    """Without a terminal the search's progress is a line every 10 s (by a clock the test
    drives), none before, none at the end."""
    from motorsel.cli import _ProgressLines

    t = [0.0]
    lines = _ProgressLines(clock=lambda: t[0])
    for now, what, share in ((1.0, "building candidates", 0.1), (10.5, "pruning", None),
                             (12.0, "MILP round 1", None), (21.0, "MILP round 2", 0.5),
                             (40.0, "done", 1.0)):  # fmt: skip
        t[0] = now
        lines(what, share)
    err = capsys.readouterr().err.splitlines()
    assert err == ["motorsel: pruning (10 s so far)", "motorsel: MILP round 2 (21 s so far, 50 %)"]
