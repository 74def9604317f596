"""Reading a vendor sheet (.xlsx or .csv) as text: a header and rows."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..errors import MotorselError
from ..fileio import not_csv


def read_sheet(
    path: Path, sheet: str | None, header_row: int = 1
) -> tuple[list[str], list[list[str]]]:
    """Header (row `header_row`, counted from 1 as a spreadsheet does) and the rows below it
    (as text) of an .xlsx sheet or a .csv file."""
    rows = read_rows(path, sheet)
    if header_row > len(rows):
        raise MotorselError(
            f"{path}: header row {header_row} asked for, but the sheet has {len(rows)} rows"
        )
    head = rows[header_row - 1]
    width = len(head)
    while width and str(head[width - 1]).strip() == "":
        width -= 1
    return [str(h).strip() for h in head[:width]], [
        r[:width] + [""] * (width - len(r)) for r in rows[header_row:]
    ]


def read_rows(path: Path, sheet: str | None) -> list[list[str]]:
    """Every row (as text) of an .xlsx sheet or a .csv file."""
    if path.exists() and not path.is_file():  # a FIFO would block, a device never end
        raise MotorselError(f"{path}: not a regular file (a pipe, device or socket), expected "
                            "an .xlsx or .csv file")  # fmt: skip
    suffix = path.suffix.lower()
    if suffix in (".xlsx", ".xlsm"):
        return _read_xlsx(path, sheet)
    if suffix in (".csv", ".txt", ".tsv"):
        if sheet:
            raise MotorselError(f"{path}: --sheet {sheet!r} given, but a CSV file has no sheets")
        return _read_csv(path)
    raise MotorselError(f"{path}: unsupported file type {suffix!r}, expected .xlsx or .csv")


def _read_csv(path: Path) -> list[list[str]]:
    why = not_csv(path)
    if why:
        raise MotorselError(f"{path}: {why}")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        text = path.read_text(encoding="latin-1")
    try:
        dialect = csv.Sniffer().sniff(text[:4096], delimiters=",;\t")
    except csv.Error:
        dialect = csv.excel
    rows = list(csv.reader(io.StringIO(text), dialect))
    if not rows:
        raise MotorselError(f"{path}: empty file, expected a header row")
    return rows


def _read_xlsx(path: Path, sheet: str | None) -> list[list[str]]:
    import openpyxl  # only the importer reads workbooks

    try:
        wb = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except Exception as e:  # openpyxl raises many kinds for a bad file
        raise MotorselError(f"{path}: cannot read as .xlsx ({type(e).__name__}: {e})") from None
    try:
        if sheet is None:
            ws = wb.worksheets[0]
        elif sheet in wb.sheetnames:
            ws = wb[sheet]
        else:
            raise MotorselError(
                f"{path}: no sheet {sheet!r}, expected one of {', '.join(wb.sheetnames)}"
            )
        _bounded(path, ws)
        rows = []
        for r in ws.iter_rows(values_only=True, max_col=MAX_COLUMNS):
            rows.append(["" if c is None else _cell_text(c) for c in r])
            if len(rows) > MAX_ROWS:  # (a sheet that gives no dimension: counted as read)
                raise MotorselError(f"{path}: sheet {ws.title!r}: more than {MAX_ROWS:,} rows, "
                                    "more than a catalogue sheet holds")  # fmt: skip
        title = ws.title
    finally:
        wb.close()
    _no_uncached_formulas(path, title, rows)
    if not rows:
        raise MotorselError(f"{path}: sheet is empty, expected a header row")
    return rows


MAX_ROWS, MAX_COLUMNS, MAX_CELLS = 200_000, 1_000, 5_000_000  # a catalogue sheet, at most


def _bounded(path: Path, ws) -> None:
    """Refuse a sheet whose used range is beyond any catalogue's (a stray cell far away makes
    the reader fill every row to that column: XFD1048576 would take gigabytes)."""
    from openpyxl.utils import get_column_letter

    rows, cols = ws.max_row or 0, ws.max_column or 0
    if rows > MAX_ROWS or cols > MAX_COLUMNS or rows * cols > MAX_CELLS:
        raise MotorselError(
            f"{path}: sheet {ws.title!r} spans A1:{get_column_letter(max(cols, 1))}{rows} "
            f"({rows:,} rows x {cols:,} columns), beyond a catalogue sheet (at most "
            f"{MAX_ROWS:,} rows, {MAX_COLUMNS:,} columns, {MAX_CELLS:,} cells); delete the "
            "cells beyond your table, or export the table as CSV"
        )


def _no_uncached_formulas(path: Path, sheet: str, rows: list[list[str]]) -> None:
    """A formula cell whose value was never saved reads as empty: refuse it rather than take it
    for "not given" (workbooks written by scripts, never opened in a spreadsheet program)."""
    import openpyxl
    from openpyxl.utils import get_column_letter

    wb = openpyxl.load_workbook(path, read_only=True, data_only=False)
    try:
        for i, r in enumerate(wb[sheet].iter_rows(values_only=True, max_col=MAX_COLUMNS,
                                                  max_row=MAX_ROWS + 1)):  # fmt: skip
            for j, c in enumerate(r):
                empty = i >= len(rows) or j >= len(rows[i]) or rows[i][j] == ""
                if empty and isinstance(c, str) and c.startswith("="):
                    raise MotorselError(
                        f"{path}: sheet {sheet!r}, cell {get_column_letter(j + 1)}{i + 1}: "
                        f"formula {c[:40]!r} without a saved value; open and save the workbook "
                        "in a spreadsheet program (or export it as CSV), then import again"
                    )
    finally:
        wb.close()


def _cell_text(c: object) -> str:
    if isinstance(c, float):
        return str(int(c)) if c.is_integer() else repr(c)
    return str(c)
