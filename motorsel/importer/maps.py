"""Map files (TOML): what overrides the guessed columns, constants, id templates, row filters,
corrections and exclusions with their reasons; every value's shape checked."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..catalog import SCHEMA
from ..errors import MotorselError, shown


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
    header_row: int | None = None  # from 1; None: found by `convert.find_header`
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
        "header_row",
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
        return MotorselError(f"{self.path}: {key}: got {shown(value)}, expected {expected}")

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
    if "header_row" in data:
        h = data["header_row"]
        if isinstance(h, bool) or not isinstance(h, int) or h < 1:
            raise r.fail("header_row", h, "a row number >= 1")
        m.header_row = h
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
