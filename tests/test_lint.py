"""ruff (lint) over the package, tests, benchmarks and examples: lint that blocks."""

from __future__ import annotations

import shutil
import subprocess
import sys

from conftest import REPO


def test_ruff_clean():
    ruff = shutil.which("ruff") or str(REPO / ".venv" / "bin" / "ruff")
    r = subprocess.run(
        [ruff, "check", "motorsel", "tests", "benchmarks", "examples"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert sys.version_info >= (3, 11)
