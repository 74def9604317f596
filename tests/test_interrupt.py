"""Ctrl-C (SIGINT) during a command: one line "motorsel: interrupted" on stderr, exit code 130, no
traceback, and the outputs of a previous run left as they were (they are written atomically).

Each case runs the installed command as a process, sends SIGINT while it works, and compares the
previous outputs byte by byte afterwards."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import REPO

from motorsel.cli import main

MOTORSEL = Path(sys.executable).with_name("motorsel")

pytestmark = pytest.mark.skipif(
    not MOTORSEL.exists() or os.name != "posix", reason="needs the installed command and SIGINT"
)


def _snapshot(path: Path) -> dict[str, bytes]:
    """Every file under `path` (or `path` itself) with its bytes."""
    if path.is_file():
        return {path.name: path.read_bytes()}
    return {
        str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()
    }


def _interrupt(argv: list[str], after_s: float, env=None) -> tuple[int, str, str]:
    """Run `motorsel ARGV`, send SIGINT after `after_s` seconds, return (code, stdout, stderr)."""
    p = subprocess.Popen(
        [str(MOTORSEL), *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=REPO,
        env=env,
    )
    time.sleep(after_s)
    assert p.poll() is None, "the command ended before the signal: give it more work"
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        raise AssertionError("the command did not stop within 60 s of SIGINT") from None
    return p.returncode, out, err


def _assert_interrupted(code: int, err: str) -> None:
    assert code == 130, err
    assert "Traceback" not in err, err
    assert err.splitlines() == ["motorsel: interrupted"], err


@pytest.fixture(scope="module")
def env(tmp_path_factory):
    e = dict(os.environ)
    e.setdefault("MOTORSEL_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    return e


@pytest.fixture(scope="module")
def previous_report(tmp_path_factory):
    """The report directory of a quick search (test_bad_input's planar task, a second)."""
    from test_bad_input import SEARCH

    d = tmp_path_factory.mktemp("previous")
    (d / "s.toml").write_text(SEARCH)
    assert main(["search", str(d / "s.toml"), "--quiet", "--report", str(d / "rep")]) == 0
    return d / "rep"


def test_ctrl_c_during_a_search_keeps_the_previous_report(tmp_path, env, previous_report):
    import shutil

    rep = tmp_path / "rep"
    shutil.copytree(previous_report, rep)
    before = _snapshot(rep)
    task = str(REPO / "examples" / "search-ur5" / "cycle.toml")  # about 10 s of work
    code, _, err = _interrupt(["search", task, "--report", str(rep), "--force"], 1.5, env)
    _assert_interrupted(code, err)
    assert _snapshot(rep) == before
    assert sorted(os.listdir(tmp_path)) == ["rep"]  # no temporary directory left beside it


def test_ctrl_c_during_a_report_keeps_the_previous_report(tmp_path, env, previous_report):
    import shutil

    rep = tmp_path / "rep"
    shutil.copytree(previous_report, rep)
    before = _snapshot(rep)
    record = str(previous_report / "result.json")
    # rendering the record again takes about 2 s: the signal lands while the figures are drawn
    code, _, err = _interrupt(["report", record, "-o", str(rep), "--force"], 0.8, env)
    _assert_interrupted(code, err)
    assert _snapshot(rep) == before
    assert sorted(os.listdir(tmp_path)) == ["rep"]


def test_ctrl_c_during_an_evaluation(tmp_path, tmp_path_factory, env):
    # the motion-planar2 arm on a timing law sampled every 0.1 ms: about 6 s with the report
    # (the example itself finished within a second on a fast run, before the signal landed)
    text = (REPO / "examples" / "motion-planar2" / "task.toml").read_text()
    text = text[: text.index("[motion]")] + (
        "[motion]\nwaypoints = [[0.2, -2.4], [1.2, -0.8], [0.2, -2.4]]\nmax_speed_rad_s = 2.0\n"
        "max_accel_rad_s2 = 8.0\nsample_s = 0.0001\ndwell_s = 0.4\n\n"
    ) + text[text.index("[drives.j1]") :]
    task = tmp_path_factory.mktemp("long") / "task.toml"
    task.write_text(text)
    rep = tmp_path / "ev"
    code, _, err = _interrupt(["evaluate", str(task), "--report", str(rep)], 1.5, env)
    _assert_interrupted(code, err)
    assert not rep.exists() and os.listdir(tmp_path) == []


def test_ctrl_c_during_a_catalogue_import(tmp_path, env):
    from test_bad_input import MOTOR_HEADER, RE25

    src = tmp_path / "big.csv"
    rows = [RE25.replace("118752", str(200000 + i), 1) for i in range(40000)]  # a few seconds
    src.write_text(MOTOR_HEADER + "".join(rows))
    out = tmp_path / "cat" / "o-motors.csv"
    (tmp_path / "small.csv").write_text(MOTOR_HEADER + RE25)
    argv = ["catalog", "import", str(tmp_path / "small.csv"), "--kind", "motor", "-o", str(out)]
    assert main(argv) == 0
    before = out.read_bytes()
    argv = ["catalog", "import", str(src), "--kind", "motor", "-o", str(out), "--force"]
    code, _, err = _interrupt(argv, 1.5, env)
    _assert_interrupted(code, err)
    assert out.read_bytes() == before
    assert os.listdir(out.parent) == ["o-motors.csv"]


def test_a_ctrl_c_python_swallowed_still_ends_as_interrupted(monkeypatch, capsys):
    """A KeyboardInterrupt raised inside a weakref callback is printed by Python as 'Exception
    ignored' and the run goes on; motorsel remembers the Ctrl-C and ends with 130 all the
    same (the adversarial round hit it 2 times in 12 during report rendering)."""
    from motorsel import cli

    def swallowed(argv):
        try:
            cli._Sigint.handler(2, None)
        except KeyboardInterrupt:
            pass  # as Python does in a weakref callback
        return 0

    monkeypatch.setattr(cli, "_main", swallowed)
    monkeypatch.setattr(cli._Sigint, "seen", False)
    assert cli.main(["--version"]) == 130
    assert "motorsel: interrupted" in capsys.readouterr().err


def test_a_swallowed_ctrl_c_swaps_in_no_output(tmp_path, capsys):
    """A Ctrl-C that Python swallowed in a weakref callback (its "Exception ignored" lines kept
    quiet by the command's hook) still stops the outputs from being swapped in: the previous
    file stays as it was."""
    import types

    from motorsel.cli import _Sigint
    from motorsel.errors import Interrupt
    from motorsel.fileio import atomic_write_bytes

    p = tmp_path / "report.csv"
    p.write_text("previous")
    Interrupt.seen = True
    try:
        with pytest.raises(KeyboardInterrupt):
            atomic_write_bytes(p, b"new")
    finally:
        Interrupt.seen = False
    assert p.read_text() == "previous" and [x.name for x in tmp_path.iterdir()] == ["report.csv"]
    _Sigint.unraisable(types.SimpleNamespace(exc_type=KeyboardInterrupt))
    assert capsys.readouterr().err == ""
