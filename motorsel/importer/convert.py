"""Converting a vendor sheet into catalogue rows (units, ids, filters, fixes), every row
validated; writing the catalogue file atomically."""

from __future__ import annotations

import csv
import io
import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from ..catalog import SCHEMA, Column, Value, check_row, columns
from ..catalog.schema import PART_TYPES
from ..errors import CatalogError, MotorselError
from ..fileio import atomic_write_text, check_output_file
from ..units import QUANTITY_UNITS, column_unit, factor, normalise_unit, split_header
from .headers import ALIASES
from .maps import ImportMap, SourceColumn, load_map
from .sheets import read_sheet

_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


_NOT_GIVEN = {"", "nan", "inf", "-inf", "+inf", "infinity", "n/a", "na", "-", "--", "none"}


def guess_columns(
    kind: str, header: list[str], m: ImportMap
) -> tuple[list[SourceColumn], list[str]]:
    """The mapping of each source header (map file first, then the catalogue's own names, then
    vendor spellings), and the headers left unmapped."""
    cols = columns(kind)
    aliases = ALIASES[kind]
    out: list[SourceColumn] = []
    unmapped: list[str] = []
    for h in header:
        if h in m.ignore or h == "":
            continue
        if h in m.columns:
            sc = m.columns[h]
            if sc.unit is None and column_unit(h):  # "weight_g": the unit is in the header
                sc = SourceColumn(h, sc.column, column_unit(h)[1])
            out.append(sc)
            continue
        if h in cols:
            out.append(SourceColumn(h, h, column_unit(h)[1] if column_unit(h) else None))
            continue
        name, unit = split_header(h)
        target = aliases.get(name)
        if target is None:
            target = _alias_without_symbol(name, aliases)
        if target is None:
            unmapped.append(h)
            continue
        column, default_unit = target
        out.append(SourceColumn(h, column, unit or default_unit))
    return out, unmapped


def _alias_without_symbol(name: str, aliases: Mapping[str, tuple[str, str | None]]):
    """Datasheet lines often end in a symbol: "No load speed n0", "Terminal resistance R"."""
    words = name.split()
    if len(words) > 1:
        return aliases.get(" ".join(words[:-1]))
    return None


# the part types as vendors write them (lower case, words joined by "_") -> the catalogue's
_TYPE_NAMES = {
    "motor": {"bldc": "bldc", "brushless": "bldc", "brushless_dc": "bldc", "bl_dc": "bldc",
              "ec": "bldc", "brushed_dc": "brushed_dc", "brushed": "brushed_dc",
              "dc": "brushed_dc", "dc_brushed": "brushed_dc"},
    "gear": {"planetary": "planetary", "planetary_gearhead": "planetary",
             "planetary_gear": "planetary", "spur": "spur", "spur_gearhead": "spur",
             "koaxdrive": "koaxdrive", "strain_wave": "strain_wave", "harmonic": "strain_wave",
             "harmonic_drive": "strain_wave", "cycloidal": "cycloidal", "cycloid": "cycloidal"},
    "actuator": {"integrated_servo": "integrated_servo", "servo": "integrated_servo"},
}  # fmt: skip


def part_type(kind: str, text: str) -> str:
    """A part type as a vendor writes it ('BLDC', 'Brushless', 'Planetary gearhead') as the
    catalogue's (`schema.PART_TYPES`); the text as given where it names none of them (the row's
    check then says which are expected)."""
    key = re.sub(r"[\s\-]+", "_", text.strip().lower())
    return _TYPE_NAMES.get(kind, {}).get(key, text)


def _convert(col: Column, src: SourceColumn, text: str) -> tuple[Value, str | None]:
    """Convert one source cell into the catalogue column's unit."""
    t = text.strip()
    if col.type == "text":
        return (t or None), None
    if t.lower() in _NOT_GIVEN:
        return None, None
    t2 = t.replace("\u2212", "-").replace(" ", "")
    if re.fullmatch(r"-?\d+,\d+", t2):  # decimal comma
        t2 = t2.replace(",", ".")
    # a plain decimal number only: Python's float() would also read "2_1" as 21
    if not _NUMBER.fullmatch(t2):
        return None, f"{t!r} is not a number"
    x = float(t2)
    qu = column_unit(col.name)
    if col.check == "fraction":
        unit = normalise_unit(src.unit) if src.unit else None
        if unit in ("%", "pct") or (unit is None and x > 1):
            x *= 0.01
        return x, None
    if qu is None or src.unit in (None, ""):
        return x, None
    quantity, col_unit = qu
    try:
        f_src = factor(quantity, src.unit)
    except KeyError:
        known = ", ".join(k for k in QUANTITY_UNITS[quantity] if k)
        return (
            None,
            f"unit {src.unit!r} is not a {quantity.replace('_', ' ')} unit, expected {known}",
        )
    return x * f_src / factor(quantity, col_unit), None


_FIELD = re.compile(r"\{([^{}|]+)(?:\|(slug))?\}")


def _template(tpl: str, row: Mapping[str, str], where: str) -> str:
    """Fill ``{Header}`` from the source row; ``{Header|slug}`` keeps lower-case letters, digits."""

    def field_value(match: re.Match) -> str:
        name, flt = match.group(1), match.group(2)
        if name not in row:
            raise MotorselError(
                f"{where}: template {tpl!r} names {{{name}}}, but the source has no column {name!r}"
            )
        value = row[name]
        return _maker_slug(value) if flt == "slug" else value

    return _FIELD.sub(field_value, tpl)


def _maker_slug(manufacturer: str) -> str:
    return re.sub(r"[^a-z0-9]+", "", manufacturer.lower()) or "unknown"


@dataclass
class ImportResult:
    kind: str
    header: list[str]
    rows: list[dict[str, Value]]
    unmapped: list[str]
    excluded: list[tuple[int, str, str]]  # (source row, id, reason)
    fixed: list[tuple[int, str, str]]
    filtered: int
    assumed_units: list[str] = field(default_factory=list)


def convert(
    path: str | Path,
    kind: str,
    sheet: str | None = None,
    map_file: str | Path | None = None,
    header_row: int | None = None,
) -> ImportResult:
    """Read and convert a spreadsheet to catalogue rows; CatalogError lists every bad row.
    `header_row` (from 1): where the column names are; default: the map's, else found (the
    first of the top rows whose cells name the most catalogue columns: title rows above the
    header, common in vendor exports, are skipped)."""
    src = Path(path)
    if not src.exists():
        raise MotorselError(f"{src}: no such file")
    m = load_map(map_file) if map_file else ImportMap()
    if kind not in SCHEMA:
        raise MotorselError(f"--kind {kind!r}: expected one of {', '.join(SCHEMA)}")
    if m.kind and m.kind != kind:
        raise MotorselError(f"{m.path}: kind = {m.kind!r}, but --kind {kind} was given")
    if m.format == "wide":
        return _convert_wide(src, kind, m)
    row_of_header = header_row or m.header_row or find_header(src, sheet or m.sheet, kind, m)
    header, rows = read_sheet(src, sheet or m.sheet, row_of_header)
    mapping, unmapped = guess_columns(kind, header, m)
    cols = columns(kind)
    shown = src.name
    problems: list[str] = []
    for sc in mapping:
        if sc.column not in cols:
            problems.append(
                f"{m.path}:columns:{sc.header}: maps to {sc.column!r}, which is not a {kind} column"
            )
    targets = [sc.column for sc in mapping]
    for c in set(targets):
        if targets.count(c) > 1:
            hs = [sc.header for sc in mapping if sc.column == c]
            problems.append(
                f"{shown}:{row_of_header}:{hs[1]}: {hs} all map to {c!r}; map one in a map file"
            )
    assumed: list[str] = []
    for sc in mapping:
        qu = column_unit(sc.column) if sc.column in cols else None
        if qu is None or cols[sc.column].check == "fraction":
            continue
        if not sc.unit:
            assumed.append(f"{sc.header} -> {sc.column.rsplit('_', 1)[-1]}")
            continue
        try:
            factor(qu[0], sc.unit)
        except KeyError:
            known = ", ".join(k for k in QUANTITY_UNITS[qu[0]] if k)
            problems.append(
                f"{shown}:{row_of_header}:{sc.header}: unit {sc.unit!r} is not a "
                f"{qu[0].replace('_', ' ')} "
                f"unit, expected one of {known}"
            )
    if problems:
        raise CatalogError(problems)
    index = {h: i for i, h in enumerate(header)}
    result = ImportResult(kind, [c.name for c in SCHEMA[kind]], [], unmapped, [], [], 0, assumed)
    ids_seen: dict[str, int] = {}
    for r, raw in enumerate(rows, start=row_of_header + 1):
        if not any(str(c).strip() for c in raw):
            continue
        raw = list(raw) + [""] * (len(header) - len(raw))
        srow = {h: str(raw[i]).strip() for h, i in index.items()}
        fix_notes = []
        for fx in m.fixes:
            if all(srow.get(k) == str(v) for k, v in fx["match"].items()):
                srow.update({k: str(v) for k, v in fx["set"].items()})
                result.fixed.append((r, str(fx["match"]), fx["reason"]))
                changed = ", ".join(f"{k} = {v}" for k, v in fx["set"].items())
                fix_notes.append(f"corrected on import ({changed}): {fx['reason']}")
        if any(srow.get(k) not in allowed for k, allowed in m.where.items()):
            result.filtered += 1
            continue
        dropped = next(
            (
                ex
                for ex in m.exclude_rows
                if all(srow.get(k) == str(v) for k, v in ex["match"].items())
            ),
            None,
        )
        if dropped:
            result.excluded.append((r, str(dropped["match"]), dropped["reason"]))
            continue
        values: dict[str, Value] = {c: None for c in cols}
        bad = False
        for sc in mapping:
            text = srow[sc.header]
            if sc.column in m.values and text in m.values[sc.column]:
                text = m.values[sc.column][text]
            elif sc.column == "type":
                text = part_type(kind, text)
            v, p = _convert(cols[sc.column], sc, text)
            if p:
                problems.append(f"{shown}:{r}:{sc.header}: {p}, expected {_expect(sc.column)}")
                bad = True
            values[sc.column] = v
        for c, tpl in m.constants.items():
            if c not in cols:
                raise MotorselError(f"{m.path}: constants.{c}: not a {kind} column")
            text = _template(tpl, srow, m.path)
            v, p = _convert(cols[c], SourceColumn(c, c, None), text)
            values[c] = v
        if fix_notes and "notes" in cols:
            values["notes"] = "; ".join(
                x for x in (*fix_notes, str(values.get("notes") or "")) if x
            )
        if m.id:
            values["id"] = _template(m.id, srow, m.path)
        elif values.get("id") is None and values.get("manufacturer") and values.get("part_number"):
            values["id"] = f"{_maker_slug(str(values['manufacturer']))}-{values['part_number']}"
        if values.get("source") is None and "source" in cols:
            values["source"] = (
                f"imported from {shown}" + (f" sheet {sheet}" if sheet else "") + (f" row {r}")
            )
        pid = str(values.get("id") or values.get("motor_id") or "")
        if pid in m.exclude:
            result.excluded.append((r, pid, m.exclude[pid]))
            continue
        if bad:
            continue
        wrong = _fill_identity(kind, values)
        if wrong:
            problems.append(f"{shown}:{r}:part_number: {wrong}")
            continue
        for c, msg in check_row(kind, values):
            where = next((sc.header for sc in mapping if sc.column == c), c)
            if c == "type":  # a name of the vendor's own: say how to map it
                given, first = json.dumps(str(values.get("type"))), json.dumps(PART_TYPES[kind][0])
                msg += f"; map it in a --map file, e.g. [values.type] {given} = {first}"
            problems.append(f"{shown}:{r}:{where}: {msg}")
            bad = True
        if kind != "compatibility" and pid:
            if pid in ids_seen:
                problems.append(
                    f"{shown}:{r}:id: duplicate id {pid!r}, first at row {ids_seen[pid]}"
                )
                bad = True
            ids_seen[pid] = r
        if not bad:
            result.rows.append(values)
    unused_fix = [fx for fx in m.fixes if not any(str(fx["match"]) == f[1] for f in result.fixed)]
    if unused_fix:
        problems.append(f"{m.path}:fix: no row matches {unused_fix[0]['match']} (stale entry)")
    unused = set(m.exclude) - {e[1] for e in result.excluded}
    if unused:
        problems.append(f"{m.path}:exclude: no row has id {sorted(unused)[0]!r} (stale entry)")
    if problems:
        raise CatalogError(problems)
    return result


def find_header(src: Path, sheet: str | None, kind: str, m: ImportMap, look: int = 30) -> int:
    """The row (from 1) among the first `look` whose cells name the most catalogue columns
    (map file, catalogue names, vendor spellings); row 1 where none names two."""
    from .sheets import read_rows

    rows = read_rows(src, sheet)[:look]
    best, best_n = 1, 1
    for i, row in enumerate(rows, start=1):
        cells = [str(c).strip() for c in row if str(c).strip()]
        if len(cells) < 2:
            continue
        mapped, _ = guess_columns(kind, cells, m)
        if len(mapped) > best_n:
            best, best_n = i, len(mapped)
    return best


def _fill_identity(kind: str, values: dict) -> str | None:
    """Fill a row's empty series, description, diameter, length (and a gearhead's nominal
    ratio) from its part number where a rule of `catalog.identity` reads it, and say so in the
    notes; or say how the part number contradicts the row (then nothing is filled)."""
    from ..catalog.identity import contradictions, describe, identify

    if kind not in ("motor", "gear", "actuator") or not values.get("part_number"):
        return None
    ident = identify(str(values.get("manufacturer") or ""), kind, str(values["part_number"]))
    if ident is None:
        return None
    wrong = contradictions(ident, values)
    if wrong:
        return (
            f"{'; '.join(wrong)} (rule {ident.rule}, docs/catalog.md): correct the row or "
            "leave it out with the reason (map file [exclude])"
        )
    filled = []
    for col, v in (
        ("series", ident.series),
        ("diameter_mm", ident.diameter_mm),
        ("length_mm", ident.length_mm),
        ("reduction_nominal", ident.encoded.get("reduction_nominal")),
    ):
        if v is not None and col in values and values[col] in (None, ""):
            values[col] = v
            filled.append(col)
    if "description" in values and values["description"] in (None, ""):
        values["description"] = describe(
            str(values["manufacturer"]), kind, ident, values.get("type")
        )
        filled.append("description")
    if filled and "notes" in values:
        note = f"{', '.join(filled)} read from the part number (rule {ident.rule}, docs/catalog.md)"
        values["notes"] = "; ".join(x for x in (str(values.get("notes") or ""), note) if x)
    return None


def _expect(column: str) -> str:
    qu = column_unit(column)
    return f"a number in {column.rsplit('_', 1)[-1]}" if qu else "a number"


def _convert_wide(src: Path, kind: str, m: ImportMap) -> ImportResult:
    """MGDB-style compatibility: each row a motor key followed by the keys of its gearheads."""
    if kind != "compatibility":
        raise MotorselError(f"{m.path}: format = 'wide' is only for --kind compatibility")
    with open(src, newline="", encoding="utf-8-sig") as fh:
        rows = list(csv.reader(fh))

    def to_id(key: str) -> str:
        key = key.strip()
        if m.key_strip and key.startswith(m.key_strip):
            key = key[len(m.key_strip) :]
        return m.key_prefix + key

    source = m.constants.get("source", f"imported from {src.name}")
    result = ImportResult(kind, [c.name for c in SCHEMA[kind]], [], [], [], [], 0)
    seen: set[tuple[str, str]] = set()
    for r, raw in enumerate(rows, start=1):
        keys = [k for k in raw if k.strip()]
        if not keys:
            continue
        motor = to_id(keys[0])
        for k in keys[1:]:
            gear = to_id(k)
            reason = m.exclude.get(motor) or m.exclude.get(gear)
            if reason:
                result.excluded.append((r, f"{motor}+{gear}", reason))
                continue
            if (motor, gear) in seen:
                continue
            seen.add((motor, gear))
            result.rows.append(
                {"motor_id": motor, "gear_id": gear, "source": source, "notes": None}
            )
    return result


def format_value(v: Value) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        # 12 significant digits: every digit a datasheet gives (369.5951234 stays so), without
        # the noise of unit conversion (11500.000000000002 rpm is written 11500)
        return f"{v:.12g}"
    return str(v)


def to_csv(result: ImportResult) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(result.header)
    for row in result.rows:
        w.writerow([format_value(row.get(c)) for c in result.header])
    return buf.getvalue()


def import_file(
    path: str | Path,
    kind: str,
    out: str | Path,
    *,
    sheet: str | None = None,
    map_file: str | Path | None = None,
    force: bool = False,
    header_row: int | None = None,
) -> ImportResult:
    """Convert and write a catalogue file atomically; refuses to overwrite unless `force`, and
    refuses always to write over one of its inputs (the sheet, the map file)."""
    for given, what in ((path, "the sheet read"), (map_file, "the --map file")):
        if given is not None and Path(out).exists() and Path(given).exists() \
                and os.path.samefile(out, given):  # fmt: skip  (a link to it too)
            raise MotorselError(
                f"{out}: is {what}; give another output file (--force never replaces an input)"
            )
    out = check_output_file(out, force=force)
    result = convert(path, kind, sheet, map_file, header_row)
    if not result.rows:
        raise MotorselError(f"{path}: no rows to import (after filters and exclusions)")
    check_output_file(out, force=force)  # again: it may have appeared while converting
    atomic_write_text(out, to_csv(result))
    return result
