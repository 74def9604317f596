"""The command blocks of README.md that show `$ motorsel ...` and its output: each command is
run and every shown line must be printed (a line `...` stands for lines left out, `[...]` for
the end of a line left out; numbers as shown). So the README cannot drift from the code."""

from __future__ import annotations

import re
import shlex

import pytest
from conftest import REPO

from motorsel.cli import main

BLOCK = re.compile(r"```\n\$ (motorsel [^\n]+)\n(.*?)```", re.S)


def _blocks(path):
    return [(m.group(1), m.group(2).splitlines()) for m in BLOCK.finditer(path.read_text())]


def _matches(shown: str, printed: list[str]) -> bool:
    if "[...]" in shown:
        head = shown.split("[...]")[0]
        return any(p.startswith(head) for p in printed)
    return shown in printed


@pytest.mark.parametrize(
    ("command", "shown"), _blocks(REPO / "README.md"), ids=lambda x: str(x)[:60]
)
def test_readme_blocks_show_what_motorsel_prints(command, shown, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    args = shlex.split(command)[1:]
    args = [str(tmp_path / a) if a.endswith(".png") else a for a in args]  # plots elsewhere
    main(args)
    out = capsys.readouterr().out.splitlines()
    missing = [s for s in shown if s.strip() and s.strip() != "..." and not _matches(s, out)]
    assert not missing, "\n".join(missing)


def test_the_readme_has_command_blocks():
    assert len(_blocks(REPO / "README.md")) >= 3


def test_the_readmes_envelope_plot_is_what_the_code_draws(tmp_path, capsys):
    """docs/img/amax16-gp16a-envelope.png (shown in the README) equals, pixel for pixel, what
    `motorsel envelope ... --plot` draws today (regenerate it with that command)."""
    import matplotlib.image as mpimg
    import numpy as np

    out = tmp_path / "env.png"
    assert (
        main(["envelope", "maxon-110064+maxon-110324", "--mode", "line", "--plot", str(out)]) == 0
    )
    capsys.readouterr()
    shown = mpimg.imread(REPO / "docs" / "img" / "amax16-gp16a-envelope.png")
    drawn = mpimg.imread(out)
    assert shown.shape == drawn.shape and np.abs(shown - drawn).max() < 1e-6
