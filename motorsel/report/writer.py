"""Write a report directory atomically: report.html, report.xlsx and result.json together."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from ..fileio import atomic_replace_dir, to_json
from . import excel, html


def write_report(record: dict, out_dir: str | Path) -> Path:
    """Render into a temporary directory beside `out_dir`, then rename it into place: an
    interrupted run leaves the previous report as it was."""
    out = Path(out_dir)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        (tmp / "result.json").write_text(to_json(record, indent=1))
        (tmp / "report.html").write_text(html.render(record), encoding="utf-8")
        (tmp / "report.xlsx").write_bytes(excel.workbook_bytes(record))
        tmp.chmod(0o755)
        atomic_replace_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
