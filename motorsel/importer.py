"""Import vendor spreadsheets (.xlsx, .csv) into catalogue files.

The vendor's own headers are recognised ("No load speed [rpm]", "Nominal torque (max. continuous
torque) [mNm]", "Weight [g]", MGDB's SI columns ``omega_nl``, ``k_t``, ...), with their units
(mNm / Nm / oz-in, rpm / rad/s, g / kg, gcm2 / kgm2, % / fraction, ...). A map file (TOML) overrides
the guess, sets constants and id templates, filters rows, corrects or leaves out rows with the
reason written down. Every row is converted and validated; on any invalid row nothing is written
and every problem is listed. The output is written atomically, never over an existing file
unless forced.
"""

from __future__ import annotations

import csv
import io
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from .catalog import SCHEMA, Column, Value, check_row, columns
from .errors import CatalogError, MotorselError
from .fileio import atomic_write_text, check_output_file
from .units import QUANTITY_UNITS, column_unit, factor, normalise_unit, split_header

# Header names as vendors write them (normalised: lower case, words only) -> catalogue column,
# with the unit to assume when the header names none (MGDB's SI columns), per kind.
_COMMON = {
    "id": ("id", None),
    "manufacturer": ("manufacturer", None),
    "maker": ("manufacturer", None),
    "vendor": ("manufacturer", None),
    "brand": ("manufacturer", None),
    "series": ("series", None),
    "product series": ("series", None),
    "part number": ("part_number", None),
    "part no": ("part_number", None),
    "order number": ("part_number", None),
    "article number": ("part_number", None),
    "product number": ("part_number", None),
    "model": ("part_number", None),
    "description": ("description", None),
    "name": ("description", None),
    "type": ("type", None),
    "weight": ("mass_g", None),
    "mass": ("mass_g", "kg"),
    "diameter": ("diameter_mm", None),
    "outer diameter": ("diameter_mm", None),
    "length": ("length_mm", None),
    "source": ("source", None),
    "notes": ("notes", None),
    "remarks": ("notes", None),
}

ALIASES: dict[str, dict[str, tuple[str, str | None]]] = {
    "motor": _COMMON
    | {
        "nominal voltage": ("nominal_voltage_V", "V"),
        "rated voltage": ("nominal_voltage_V", "V"),
        "voltage": ("nominal_voltage_V", "V"),
        "v": ("nominal_voltage_V", "V"),
        "no load speed": ("no_load_speed_rpm", None),
        "no load speed n0": ("no_load_speed_rpm", None),
        "omega nl": ("no_load_speed_rpm", "rad/s"),
        "no load current": ("no_load_current_mA", None),
        "i nl": ("no_load_current_mA", "A"),
        "nominal speed": ("nominal_speed_rpm", None),
        "rated speed": ("nominal_speed_rpm", None),
        "nominal torque": ("nominal_torque_mNm", None),
        "rated torque": ("nominal_torque_mNm", None),
        "max continuous torque": ("nominal_torque_mNm", None),
        "continuous torque": ("nominal_torque_mNm", None),
        "nominal current": ("nominal_current_A", None),
        "rated current": ("nominal_current_A", None),
        "max continuous current": ("nominal_current_A", None),
        "i nom": ("nominal_current_A", "A"),
        "stall torque": ("stall_torque_mNm", None),
        "starting torque": ("stall_torque_mNm", None),
        "stall current": ("stall_current_A", None),
        "starting current": ("stall_current_A", None),
        "max efficiency": ("max_efficiency", None),
        "terminal resistance": ("terminal_resistance_ohm", None),
        "terminal resistance phase to phase": ("terminal_resistance_ohm", None),
        "r": ("terminal_resistance_ohm", "ohm"),
        "terminal inductance": ("terminal_inductance_mH", None),
        "terminal inductance phase to phase": ("terminal_inductance_mH", None),
        "l": ("terminal_inductance_mH", "H"),
        "torque constant": ("torque_constant_mNm_per_A", None),
        "k t": ("torque_constant_mNm_per_A", "Nm/A"),
        "kt": ("torque_constant_mNm_per_A", "Nm/A"),
        "speed constant": ("speed_constant_rpm_per_V", None),
        "speed torque gradient": ("speed_torque_gradient_rpm_per_mNm", None),
        "mechanical time constant": ("mechanical_time_constant_ms", None),
        "rotor inertia": ("rotor_inertia_gcm2", None),
        "inertia": ("rotor_inertia_gcm2", "kgm2"),
        "max permissible speed": ("max_speed_rpm", None),
        "max speed": ("max_speed_rpm", None),
        "max int speed": ("max_speed_rpm", "rad/s"),
        "max cont speed": ("max_continuous_speed_rpm", "rad/s"),
        "max int torque": ("max_intermittent_torque_mNm", "Nm"),
        "max cont power": ("max_continuous_power_W", "W"),
        "thermal resistance housing ambient": ("thermal_resistance_housing_ambient_K_per_W", None),
        "thermal resistance winding housing": ("thermal_resistance_winding_housing_K_per_W", None),
        "rth1": ("thermal_resistance_winding_housing_K_per_W", "K/W"),
        "rth2": ("thermal_resistance_housing_ambient_K_per_W", "K/W"),
        "thermal time constant winding": ("thermal_time_constant_winding_s", None),
        "thermal time constant motor": ("thermal_time_constant_motor_s", None),
        "max winding temperature": ("max_winding_temperature_C", None),
        "max permissible winding temperature": ("max_winding_temperature_C", None),
    },
    "gear": _COMMON
    | {
        "reduction": ("reduction", ""),
        "absolute reduction": ("reduction", ""),
        "reduction absolute": ("reduction", ""),
        "gear ratio": ("reduction", ""),
        "ratio": ("reduction", ""),
        "reduction nominal": ("reduction_nominal", ""),
        "nominal reduction": ("reduction_nominal", ""),
        "number of stages": ("stages", ""),
        "stages": ("stages", ""),
        "max continuous torque": ("max_continuous_torque_Nm", None),
        "max continuous torque at gear output": ("max_continuous_torque_Nm", None),
        "max cont torque": ("max_continuous_torque_Nm", "Nm"),
        "max intermittent torque": ("max_intermittent_torque_Nm", None),
        "max intermittent torque at gear output": ("max_intermittent_torque_Nm", None),
        "max int torque": ("max_intermittent_torque_Nm", "Nm"),
        "max efficiency": ("efficiency", None),
        "efficiency": ("efficiency", None),
        "max continuous input speed": ("max_continuous_input_speed_rpm", None),
        "max intermittent input speed": ("max_intermittent_input_speed_rpm", None),
        "nominal input speed": ("nominal_input_speed_rpm", None),
        "mass inertia": ("inertia_gcm2", None),
        "inertia": ("inertia_gcm2", "kgm2"),
        "average backlash no load": ("backlash", None),
        "backlash": ("backlash", None),
        "direction": ("direction", ""),
        "direction of rotation": ("direction", ""),
        "max motor shaft diameter": ("max_motor_shaft_diameter_mm", None),
    },
    "actuator": _COMMON
    | {
        "nominal voltage": ("nominal_voltage_V", "V"),
        "rated voltage": ("nominal_voltage_V", "V"),
        "voltage": ("nominal_voltage_V", "V"),
        "stall torque": ("output_stall_torque_Nm", None),
        "output stall torque": ("output_stall_torque_Nm", None),
        "no load speed": ("output_no_load_speed_rpm", None),
        "output no load speed": ("output_no_load_speed_rpm", None),
        "continuous torque": ("output_continuous_torque_Nm", None),
        "rated torque": ("output_continuous_torque_Nm", None),
        "stall current": ("stall_current_A", None),
        "gear ratio": ("gear_ratio", ""),
        "integrated gear ratio": ("gear_ratio", ""),
    },
    "compatibility": {
        "motor id": ("motor_id", None),
        "motor": ("motor_id", None),
        "gear id": ("gear_id", None),
        "gearhead": ("gear_id", None),
        "gear": ("gear_id", None),
        "source": ("source", None),
        "notes": ("notes", None),
    },
}

_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_NOT_GIVEN = {"", "nan", "inf", "-inf", "+inf", "infinity", "n/a", "na", "-", "--", "none"}


@dataclass(frozen=True)
class SourceColumn:
    """How one source header maps to a catalogue column: target and the unit of the source."""

    header: str
    column: str
    unit: str | None  # unit of the source values (None: text, or same as the column)


@dataclass
class ImportMap:
    """A parsed map file (see docs/catalog.md, "Map files")."""

    kind: str | None = None
    sheet: str | None = None
    format: str = "table"  # table | wide
    id: str | None = None  # template over source headers, e.g. "maxon-{ID}"
    constants: dict[str, str] = field(default_factory=dict)
    columns: dict[str, SourceColumn] = field(default_factory=dict)
    ignore: list[str] = field(default_factory=list)
    where: dict[str, list[str]] = field(default_factory=dict)
    values: dict[str, dict[str, str]] = field(default_factory=dict)
    exclude: dict[str, str] = field(default_factory=dict)
    exclude_rows: list[dict] = field(default_factory=list)
    fixes: list[dict] = field(default_factory=list)
    key_strip: str = ""
    key_prefix: str = ""
    path: str = "<no map>"


_MAP_KEYS = frozenset(
    {
        "kind",
        "sheet",
        "format",
        "id",
        "constants",
        "columns",
        "ignore",
        "where",
        "values",
        "exclude",
        "exclude_rows",
        "fix",
        "keys",
    }
)


class _MapReader:
    """Typed access to a map file's values; every error names the file and the key."""

    def __init__(self, path: Path):
        self.path = path

    def fail(self, key: str, value, expected: str) -> MotorselError:
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."
        return MotorselError(f"{self.path}: {key}: got {shown}, expected {expected}")

    def text(self, value, key: str) -> str:
        if not isinstance(value, str):
            raise self.fail(key, value, "a string")
        return value

    def scalar(self, value, key: str) -> str:
        if isinstance(value, bool) or not isinstance(value, str | int | float):
            raise self.fail(key, value, "a string or a number")
        return str(value)

    def texts(self, value, key: str) -> list[str]:
        if not isinstance(value, list) or not all(isinstance(x, str | int | float) for x in value):
            raise self.fail(key, value, "a list of strings")
        return [str(x) for x in value]

    def table(self, value, key: str) -> dict:
        if not isinstance(value, dict):
            raise self.fail(key, value, "a table")
        return value

    def tables(self, value, key: str, keys: set[str]) -> list[dict]:
        if not isinstance(value, list):
            raise self.fail(key, value, f"a list of tables with {', '.join(sorted(keys))}")
        for i, item in enumerate(value):
            if not isinstance(item, dict) or not keys <= set(item):
                raise self.fail(f"{key}[{i}]", item, f"a table with {', '.join(sorted(keys))}")
            self.table(item["match"], f"{key}[{i}].match")
            self.text(item["reason"], f"{key}[{i}].reason")
            if "set" in keys:
                self.table(item["set"], f"{key}[{i}].set")
        return list(value)


def load_map(path: str | Path) -> ImportMap:
    """Read a map file; MotorselError names the file and the key at fault."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise MotorselError(f"{p}: no such map file") from None
    except IsADirectoryError:
        raise MotorselError(f"{p}: is a directory, expected a map file (TOML)") from None
    except UnicodeDecodeError as e:
        raise MotorselError(
            f"{p}: not UTF-8 text (byte {e.start}); save the map as UTF-8"
        ) from None
    except tomllib.TOMLDecodeError as e:
        raise MotorselError(f"{p}: not valid TOML ({e})") from None
    r = _MapReader(p)
    m = ImportMap(path=str(p))
    for k in data:
        if k not in _MAP_KEYS:
            raise MotorselError(
                f"{p}: unknown key {k!r}, expected one of {', '.join(sorted(_MAP_KEYS))}"
            )
    if "kind" in data:
        m.kind = r.text(data["kind"], "kind")
        if m.kind not in SCHEMA:
            raise r.fail("kind", m.kind, f"one of {', '.join(SCHEMA)}")
    m.sheet = r.text(data["sheet"], "sheet") if "sheet" in data else None
    m.format = r.text(data.get("format", "table"), "format")
    if m.format not in ("table", "wide"):
        raise MotorselError(f"{p}: format = {m.format!r}, expected 'table' or 'wide'")
    m.id = r.text(data["id"], "id") if "id" in data else None
    m.constants = {
        str(k): r.scalar(v, f"constants.{k}")
        for k, v in r.table(data.get("constants", {}), "constants").items()
    }
    for header, spec in r.table(data.get("columns", {}), "columns").items():
        if isinstance(spec, str):
            m.columns[header] = SourceColumn(header, spec, None)
        elif isinstance(spec, dict) and isinstance(spec.get("column"), str):
            unit = spec.get("unit")
            if unit is not None:
                r.text(unit, f"columns.{header}.unit")
            m.columns[header] = SourceColumn(header, spec["column"], unit)
        else:
            raise MotorselError(
                f"{p}: columns.{header!r}: expected a column name or {{column = ..., unit = ...}}"
            )
    m.ignore = r.texts(data.get("ignore", []), "ignore")
    m.where = {
        k: r.texts(v, f"where.{k}") for k, v in r.table(data.get("where", {}), "where").items()
    }
    m.values = {
        k: {str(a): r.scalar(b, f"values.{k}.{a}") for a, b in r.table(v, f"values.{k}").items()}
        for k, v in r.table(data.get("values", {}), "values").items()
    }
    m.exclude = {
        str(k): r.text(v, f"exclude.{k}")
        for k, v in r.table(data.get("exclude", {}), "exclude").items()
    }
    m.exclude_rows = r.tables(data.get("exclude_rows", []), "exclude_rows", {"match", "reason"})
    m.fixes = r.tables(data.get("fix", []), "fix", {"match", "set", "reason"})
    keys = r.table(data.get("keys", {}), "keys")
    m.key_strip = r.text(keys.get("strip", ""), "keys.strip")
    m.key_prefix = r.text(keys.get("prefix", ""), "keys.prefix")
    return m


# ----------------------------------------------------------------------------- reading


def read_sheet(path: Path, sheet: str | None) -> tuple[list[str], list[list[str]]]:
    """Header and rows (as text) of an .xlsx sheet or a .csv file."""
    suffix = path.suffix.lower()
    if suffix in (".xlsx", ".xlsm"):
        return _read_xlsx(path, sheet)
    if suffix in (".csv", ".txt", ".tsv"):
        if sheet:
            raise MotorselError(f"{path}: --sheet {sheet!r} given, but a CSV file has no sheets")
        return _read_csv(path)
    raise MotorselError(f"{path}: unsupported file type {suffix!r}, expected .xlsx or .csv")


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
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
    return [h.strip() for h in rows[0]], rows[1:]


def _read_xlsx(path: Path, sheet: str | None) -> tuple[list[str], list[list[str]]]:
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
        rows = [
            ["" if c is None else _cell_text(c) for c in r] for r in ws.iter_rows(values_only=True)
        ]
        title = ws.title
    finally:
        wb.close()
    _no_uncached_formulas(path, title, rows)
    if not rows:
        raise MotorselError(f"{path}: sheet is empty, expected a header row")
    width = len(rows[0])
    while width and rows[0][width - 1] == "":
        width -= 1
    return [h.strip() for h in rows[0][:width]], [
        r[:width] + [""] * (width - len(r)) for r in rows[1:]
    ]


def _no_uncached_formulas(path: Path, sheet: str, rows: list[list[str]]) -> None:
    """A formula cell whose value was never saved reads as empty: refuse it rather than take it
    for "not given" (workbooks written by scripts, never opened in a spreadsheet program)."""
    import openpyxl
    from openpyxl.utils import get_column_letter

    wb = openpyxl.load_workbook(path, read_only=True, data_only=False)
    try:
        for i, r in enumerate(wb[sheet].iter_rows(values_only=True)):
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


# ----------------------------------------------------------------------------- mapping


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
    path: str | Path, kind: str, sheet: str | None = None, map_file: str | Path | None = None
) -> ImportResult:
    """Read and convert a spreadsheet to catalogue rows; CatalogError lists every bad row."""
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
    header, rows = read_sheet(src, sheet or m.sheet)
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
            problems.append(f"{shown}:1:{hs[1]}: {hs} all map to {c!r}; map one in a map file")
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
                f"{shown}:1:{sc.header}: unit {sc.unit!r} is not a {qu[0].replace('_', ' ')} "
                f"unit, expected one of {known}"
            )
    if problems:
        raise CatalogError(problems)
    index = {h: i for i, h in enumerate(header)}
    result = ImportResult(kind, [c.name for c in SCHEMA[kind]], [], unmapped, [], [], 0, assumed)
    ids_seen: dict[str, int] = {}
    for r, raw in enumerate(rows, start=2):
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
            values["notes"] = " ".join([*fix_notes, str(values.get("notes") or "")]).strip()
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
        for c, msg in check_row(kind, values):
            where = next((sc.header for sc in mapping if sc.column == c), c)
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
) -> ImportResult:
    """Convert and write a catalogue file atomically; refuses to overwrite unless `force`."""
    out = check_output_file(out, force=force)
    result = convert(path, kind, sheet, map_file)
    if not result.rows:
        raise MotorselError(f"{path}: no rows to import (after filters and exclusions)")
    check_output_file(out, force=force)  # again: it may have appeared while converting
    atomic_write_text(out, to_csv(result))
    return result
