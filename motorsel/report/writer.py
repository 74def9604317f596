"""Write a report directory: report.html, report.xlsx and result.json together, never replacing
or deleting a file that motorsel cannot prove it wrote (`fileio.write_directory`)."""

from __future__ import annotations

from pathlib import Path

from ..fileio import check_directory, to_json, write_directory
from . import excel, html

REPORT_FILES = ("report.html", "report.xlsx", "result.json")


def write_report(record: dict, out_dir: str | Path, *, force: bool = False) -> Path:
    """Render the record, then write the three files into `out_dir`. A directory that holds a
    previous report is replaced only with `force`; one that holds other files too keeps them;
    a file of the same name as one of the report's that motorsel cannot prove it wrote (the
    user's, or one changed since) is refused, with `force` too."""
    if str(record.get("kind", "")).startswith("grasp"):
        from .grasp import write_grasp_report

        return write_grasp_report(record, out_dir, force=force)
    if record.get("kind") in ("pareto", "sweep"):
        from .explore import write_explore_report

        return write_explore_report(record, out_dir, force=force)
    files = {
        "result.json": to_json(record, indent=1).encode("utf-8"),
        "report.html": html.render(record).encode("utf-8"),
        "report.xlsx": excel.workbook_bytes(record),
    }
    return write_directory(out_dir, files, force=force, what="report")


def written_line(out_dir: str | Path) -> str:
    """What the CLI says on stderr once a report is written."""
    return f"report written: {out_dir}/report.html (and report.xlsx, result.json)"


def check_report_dir(out_dir: str | Path, *, force: bool = False) -> None:
    """Raise `OutputError` now, before any computing, where `write_report` would refuse."""
    check_directory(out_dir, REPORT_FILES, force=force, what="report")
