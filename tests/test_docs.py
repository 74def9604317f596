"""The docs cannot drift from the code: every ```console block of README.md, docs/*.md and
examples/*/README.md is run. Each `$ motorsel ...` line in it is a command, the lines under it
are what it prints (stdout, then stderr), shown in order; `...` stands for lines left out,
`[...]` for the end of a line left out. A number agrees with the printed one within one unit
of its last digit shown; everything else exactly. The blocks are found with sybil's Markdown
lexer (the ```console fences); sybil does not run them, this module does.

Where a command runs: from the repository root, its output files (`-o`, `--plot`, `--report`)
redirected into a temporary directory; or, where the command names a file of the example's own
directory (examples/own-parts: "run in this directory"), in a fresh copy of that directory. A
command may fail (exit 2) only where the block shows its error line."""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

import pytest
from conftest import REPO
from sybil import Document
from sybil.parsers.markdown import CodeBlockParser

from motorsel.cli import main

DOCS = [
    REPO / "README.md",
    *sorted((REPO / "docs").glob("*.md")),
    *sorted((REPO / "examples").glob("*/README.md")),
]
CONSOLE = CodeBlockParser(language="console")
OUTPUT_OPTIONS = {"-o", "--plot", "--report"}


def _blocks(path: Path) -> list[tuple[int, str]]:
    return [(ex.line, ex.parsed) for ex in Document.parse(str(path), CONSOLE)]


def _cases():
    out = []
    for path in DOCS:
        for line, source in _blocks(path):
            rel = path.relative_to(REPO)
            out.append(pytest.param(path, source, id=f"{rel}:{line}"))
    return out


def _commands(source: str) -> list[tuple[str, list[str]]]:
    """(command, its shown lines) per `$ ` line of a block."""
    out: list[tuple[str, list[str]]] = []
    for line in source.splitlines():
        if line.startswith("$ "):
            out.append((line[2:], []))
        elif out:
            out[-1][1].append(line.rstrip())
        elif line.strip():
            raise AssertionError(f"output before any command: {line!r}")
    return out


NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?(?![\w.])")


def _pieces(line: str) -> tuple[list[str], list[str]]:
    """A line's text between the numbers, and its numbers (as written)."""
    return NUMBER.split(line), NUMBER.findall(line)


def _unit(shown: str) -> float:
    """One unit of the last digit shown: 1 for '12', 0.01 for '0.34', 1e-7 for '3.2e-05'."""
    mantissa, _, exp = shown.lower().partition("e")
    decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
    return 10.0 ** (-decimals + (int(exp) if exp else 0))


def _agree(shown: str, printed: str) -> bool:
    return abs(float(shown) - float(printed)) <= _unit(shown) * (1 + 1e-9)


def matches(shown: str, printed: str) -> bool:
    """Whether a shown line stands for a printed one (the rules of the module docstring)."""
    prefix = "[...]" in shown
    if prefix:
        shown = shown.split("[...]")[0]
    st, sn = _pieces(shown)
    pt, pn = _pieces(printed)
    if prefix:
        if len(pn) < len(sn) or any(a != b for a, b in zip(st[:-1], pt, strict=False)):
            return False
        return pt[len(sn)].startswith(st[-1]) and all(map(_agree, sn, pn))
    return st == pt and len(sn) == len(pn) and all(map(_agree, sn, pn))


def _unmatched(shown: list[str], printed: list[str]) -> list[str]:
    """The shown lines not found, in order, among the printed ones."""
    at, missing = 0, []
    for s in shown:
        if not s.strip() or s.strip() == "...":
            continue
        k = next((k for k in range(at, len(printed)) if matches(s, printed[k])), None)
        if k is None:
            missing.append(s)
        else:
            at = k + 1
    return missing


def _run(args: list[str], capsys) -> tuple[int, list[str], list[str]]:
    try:
        code = main(args)
    except SystemExit as e:  # argparse
        code = e.code
    out, err = capsys.readouterr()
    return code, out.splitlines(), err.splitlines()


def _where(doc: Path, commands, tmp_path: Path) -> Path:
    """The repository root, or a fresh copy of the example's directory where a command names
    one of its files."""
    here = doc.parent
    if here == REPO or here.parent.name == "docs":
        return REPO
    for command, _ in commands:
        for a in shlex.split(command)[1:]:
            if not a.startswith("-") and (here / a).exists() and not (REPO / a).exists():
                work = tmp_path / here.name
                shutil.copytree(here, work)
                return work
    return REPO


@pytest.mark.parametrize(("doc", "source"), _cases())
def test_console_blocks_show_what_motorsel_prints(doc, source, tmp_path, capsys, monkeypatch):
    commands = _commands(source)
    assert commands, "a console block without a command"
    cwd = _where(doc, commands, tmp_path)
    monkeypatch.chdir(cwd)
    for command, shown in commands:
        words = shlex.split(command)
        assert words[0] == "motorsel", f"only motorsel commands run here: {command!r}"
        args = words[1:]
        if cwd == REPO:  # outputs into the temporary directory, never into the repository
            args = [str(tmp_path / Path(a).name) if i and args[i - 1] in OUTPUT_OPTIONS else a
                    for i, a in enumerate(args)]  # fmt: skip
        code, out, err = _run(args, capsys)
        missing = _unmatched(shown, out + err)
        assert not missing, f"{command}: not printed:\n" + "\n".join(missing)
        if code != 0:
            assert any(matches(s, e) for s in shown for e in err), (
                f"{command}: exit {code}, its error not shown: {err}"
            )


def test_every_block_showing_a_command_is_run():
    """A block that shows `$ motorsel` is a ```console block (so it is run), in every doc."""
    fence = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
    for path in DOCS:
        for m in fence.finditer(path.read_text()):
            if re.search(r"^\$ motorsel", m.group(2), re.M):
                assert m.group(1) == "console", f"{path.relative_to(REPO)}: {m.group(2)[:60]!r}"


def test_the_docs_have_console_blocks():
    docs = {p.values[0].relative_to(REPO).as_posix() for p in _cases()}
    assert {"README.md", "examples/own-parts/README.md", "examples/search-ur5/README.md"} <= docs


@pytest.mark.parametrize(
    ("shown", "printed", "same"),
    [
        ("max torque 1.1627 N*m", "max torque 1.1627 N*m", True),
        ("max torque 1.1627 N*m", "max torque 1.1628 N*m", True),  # one unit of the last digit
        ("max torque 1.1627 N*m", "max torque 1.1629 N*m", False),
        ("max torque 1.16 N*m", "max torque 1.1627 N*m", True),  # rounded in the doc
        ("max torque 1.16 N*m", "max torque 1.1750 N*m", False),
        ("9.67e-05 s", "9.68e-05 s", True),
        ("9.67e-05 s", "9.69e-05 s", False),
        ("maxon-GPX14HP", "maxon-GPX15HP", False),  # digits inside a word are text
        ("rounds, [...]", "rounds, 1.0 s", True),
        ("x 0.5 [...]", "x 0.5 y 2", True),
        ("x 0.5 [...]", "x 0.7 y 2", False),
        ("  j1  93 %", "  j1  93 %", True),
        ("  j1  93 %", " j1  93 %", False),  # indentation exact
        ("[509, 634] after", "[509, 634] after", True),
    ],
)
def test_the_line_rule(shown, printed, same):
    assert matches(shown, printed) is same


def test_shown_lines_must_come_in_order():
    assert _unmatched(["a", "...", "b"], ["a", "x", "b"]) == []
    assert _unmatched(["b", "a"], ["a", "b"]) == ["a"]


def test_the_readmes_envelope_plot_is_what_the_code_draws(tmp_path, capsys):
    """docs/img/amax16-gp16a-envelope.png (shown in the README) equals, pixel for pixel, what
    `motorsel envelope ... --plot` draws today (regenerate it with `make docs-img`)."""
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
