"""Catalogues of motors, gearheads and integrated actuators: schema, loading and validation.

A catalogue is a set of CSV files, one kind per file (motors, gears, actuators, compatibility), with
the unit of every number in its column name (``nominal_torque_mNm``, ``no_load_speed_rpm``,
``mass_g``). Values are stored in datasheet units and converted to SI once, by the part objects.
Every row keeps the ``source`` its numbers come from. ``docs/catalog.md`` describes each column.

Validation reports every problem, one line each, as ``FILE:ROW:COLUMN: what is wrong, what was
expected``; ROW counts like a spreadsheet does (the header is row 1).
"""

from __future__ import annotations

import bisect
import csv
import difflib
import functools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from .errors import CatalogError, IncompatibleParts, UnknownPart
from .units import column_unit, factor

KINDS = ("motor", "gear", "actuator", "compatibility")

# file-name endings that say which kind a catalogue file holds
_KIND_SUFFIX = {
    "motors.csv": "motor",
    "gears.csv": "gear",
    "actuators.csv": "actuator",
    "compatibility.csv": "compatibility",
}


@dataclass(frozen=True)
class Column:
    """One catalogue column: its name (with unit), type, whether required, and its range check."""

    name: str
    type: str = "number"  # number | int | text
    required: bool = False
    check: str | None = None  # positive | nonneg | fraction | ratio | sign
    doc: str = ""


_ID = Column("id", "text", True, doc="maker-prefixed part number, unique across the catalogue")
_COMMON_HEAD = [
    _ID,
    Column("manufacturer", "text", True),
    Column("series", "text"),
    Column("part_number", "text"),
    Column("description", "text"),
    Column("type", "text"),
]
_COMMON_TAIL = [
    Column(
        "source", "text", True, doc="where the numbers come from (datasheet, compilation, commit)"
    ),
    Column("source_license", "text"),
    Column("trust", "text", doc="how far the source was checked"),
    Column("notes", "text"),
]

SCHEMA: dict[str, list[Column]] = {
    "motor": _COMMON_HEAD
    + [
        Column("nominal_voltage_V", required=True, check="positive"),
        Column("no_load_speed_rpm", required=True, check="positive"),
        Column("no_load_current_mA", check="nonneg"),
        Column("nominal_speed_rpm", check="nonneg"),
        Column("nominal_torque_mNm", check="positive", doc="max. continuous torque (thermal)"),
        Column("nominal_current_A", check="positive", doc="max. continuous current"),
        Column("stall_torque_mNm", check="positive"),
        Column("stall_current_A", check="positive"),
        Column("max_efficiency", check="fraction", doc="fraction, 0.85 = 85 %"),
        Column("terminal_resistance_ohm", check="positive"),
        Column("terminal_inductance_mH", check="positive"),
        Column("torque_constant_mNm_per_A", check="positive"),
        Column("speed_constant_rpm_per_V", check="positive"),
        Column("speed_torque_gradient_rpm_per_mNm", check="positive"),
        Column("mechanical_time_constant_ms", check="positive"),
        Column("rotor_inertia_gcm2", check="positive"),
        Column("max_speed_rpm", check="positive", doc="max. permissible speed"),
        Column("max_continuous_speed_rpm", check="positive"),
        Column("max_intermittent_torque_mNm", check="positive"),
        Column("max_continuous_power_W", check="positive"),
        Column("thermal_resistance_housing_ambient_K_per_W", check="positive"),
        Column("thermal_resistance_winding_housing_K_per_W", check="positive"),
        Column("thermal_time_constant_winding_s", check="positive"),
        Column("thermal_time_constant_motor_s", check="positive"),
        Column("max_winding_temperature_C"),
        Column("mass_g", required=True, check="positive"),
        Column("diameter_mm", check="positive"),
        Column("length_mm", check="positive"),
    ]
    + _COMMON_TAIL,
    "gear": _COMMON_HEAD
    + [
        Column(
            "reduction", required=True, check="ratio", doc="absolute reduction i = n_in / n_out"
        ),
        Column("reduction_nominal", check="ratio", doc="catalogue label, e.g. 370 for 369.59"),
        Column("stages", "int", check="positive"),
        Column("max_continuous_torque_Nm", check="positive", doc="at the output"),
        Column("max_intermittent_torque_Nm", check="positive", doc="at the output"),
        Column("efficiency", required=True, check="fraction", doc="max. efficiency, fraction"),
        Column("max_continuous_input_speed_rpm", check="positive"),
        Column("max_intermittent_input_speed_rpm", check="positive"),
        Column("nominal_input_speed_rpm", check="positive"),
        Column("mass_g", required=True, check="nonneg", doc="0 where included in the motor's"),
        Column("inertia_gcm2", check="nonneg", doc="referred to the input"),
        Column("backlash", "text", doc="text with its unit, e.g. '1.0 deg'"),
        Column("direction", check="sign", doc="1 = same sense, -1 = reversed"),
        Column("max_motor_shaft_diameter_mm", check="positive"),
        Column("diameter_mm", check="positive"),
        Column("length_mm", check="positive"),
    ]
    + _COMMON_TAIL,
    "actuator": _COMMON_HEAD
    + [
        Column("nominal_voltage_V", required=True, check="positive"),
        Column("output_stall_torque_Nm", required=True, check="positive"),
        Column("output_no_load_speed_rpm", required=True, check="positive"),
        Column("output_continuous_torque_Nm", check="positive", doc="rated continuous torque"),
        Column("stall_current_A", check="positive"),
        Column("gear_ratio", check="ratio"),
        Column("mass_g", required=True, check="positive"),
        Column("diameter_mm", check="positive"),
        Column("length_mm", check="positive"),
    ]
    + _COMMON_TAIL,
    "compatibility": [
        Column("motor_id", "text", True),
        Column("gear_id", "text", True, doc="a gear id, or a prefix ending in '*'"),
        Column("source", "text", True),
        Column("notes", "text"),
    ],
}

# relative tolerances of the motor consistency checks (docs/catalog.md explains the choice)
NO_LOAD_SPEED_TOLERANCE = 0.10
CONSTANTS_TOLERANCE = 0.05


Value = float | int | str | None


def columns(kind: str) -> dict[str, Column]:
    """The columns of a catalogue kind, by name."""
    return {c.name: c for c in SCHEMA[kind]}


@functools.lru_cache(maxsize=256)
def to_si(column: str) -> float:
    """Factor from a catalogue column's unit to SI (1 for dimensionless columns)."""
    qu = column_unit(column)
    return factor(*qu) if qu else 1.0


def parse_value(col: Column, text: str) -> tuple[Value, str | None]:
    """Parse one cell; returns (value, problem). Empty cells are None (not given)."""
    text = text.strip()
    if text == "":
        return None, None
    if col.type == "text":
        return text, None
    try:
        x = float(text)
    except ValueError:
        unit = _unit_words(col.name)
        return None, f"{text!r} is not a number, expected a number{unit}"
    if not math.isfinite(x):
        return None, (
            f"{text!r} is not a finite number, expected a number; leave the cell empty where the "
            "datasheet gives no value"
        )
    if col.type == "int":
        if x != int(x):
            return None, f"{text!r} is not a whole number, expected an integer"
        return int(x), None
    return x, None


def _unit_words(name: str) -> str:
    qu = column_unit(name)
    return f" in {name.rsplit('_', 1)[-1]}" if qu else ""


def check_range(col: Column, x: float) -> str | None:
    """The range problem of a parsed number, or None."""
    if col.check == "positive" and not x > 0:
        return f"{_fmt(x)} must be > 0{_unit_words(col.name)}"
    if col.check == "nonneg" and not x >= 0:
        return f"{_fmt(x)} must be >= 0{_unit_words(col.name)}"
    if col.check == "fraction" and not 0 < x <= 1:
        return f"{_fmt(x)} is outside (0, 1], expected a fraction (0.9 = 90 %)"
    if col.check == "ratio" and not x >= 1:
        return f"{_fmt(x)} must be >= 1, expected a reduction n_in/n_out"
    if col.check == "sign" and x not in (1, -1):
        return f"{_fmt(x)} must be 1 (same sense) or -1 (reversed)"
    return None


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def check_row(kind: str, values: Mapping[str, Value]) -> list[tuple[str, str]]:
    """Problems of one parsed row as (column, message): required cells, ranges, consistency."""
    cols = columns(kind)
    problems: list[tuple[str, str]] = []
    for name, col in cols.items():
        v = values.get(name)
        if v is None:
            if col.required:
                problems.append((name, f"empty, expected a value{_unit_words(name)} (required)"))
            continue
        if col.type != "text":
            p = check_range(col, float(v))
            if p:
                problems.append((name, p))
    if kind == "motor" and not problems:
        problems += motor_consistency(values)
    if kind in ("motor", "gear", "actuator"):
        pid = values.get("id")
        if isinstance(pid, str) and "+" in pid:
            problems.append(
                ("id", f"{pid!r} contains '+', which joins motor and gear ids in a drive")
            )
    return problems


def _rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


_UNIT_LABEL = {
    "no_load_speed_rpm": "rpm",
    "speed_constant_rpm_per_V": "rpm/V",
    "stall_torque_mNm": "mNm",
    "stall_current_A": "A",
    "speed_torque_gradient_rpm_per_mNm": "rpm/mNm",
}


def motor_consistency(v: Mapping[str, Value]) -> list[tuple[str, str]]:
    """Check that a motor's datasheet numbers agree with the DC-motor model.

    U = R I + w / k_t: the no-load speed must match (U - R I0) / k_t (within 10 %: brush drop,
    friction and the BLDC conventions for k_t and k_e make real datasheets differ by up to ~9 %),
    and the constants must agree within 5 %: k_n * k_t = 1 (SI), stall torque = k_t U / R,
    stall current = U / R, speed/torque gradient = R / k_t^2.
    """
    out: list[tuple[str, str]] = []

    def si(name: str) -> float | None:
        x = v.get(name)
        if x is None:
            return None
        qu = column_unit(name)
        return float(x) * (factor(*qu) if qu else 1.0)

    def compare(column: str, model: str, predicted: float | None, tolerance: float) -> None:
        """One check: the column's value against the model's prediction (both SI)."""
        given = si(column)
        if given is None or predicted is None or _rel(given, predicted) <= tolerance:
            return
        to_column = 1.0 / factor(*column_unit(column))
        out.append(
            (
                column,
                f"{_fmt(given * to_column)} disagrees with {model} = {_fmt(predicted * to_column)} "
                f"{_UNIT_LABEL[column]} by {100 * _rel(given, predicted):.1f} %, "
                f"expected within {100 * tolerance:.0f} %",
            )
        )

    U = si("nominal_voltage_V")
    R, kt = si("terminal_resistance_ohm"), si("torque_constant_mNm_per_A")
    I0 = si("no_load_current_mA") or 0.0
    stall, grad = si("stall_torque_mNm"), si("speed_torque_gradient_rpm_per_mNm")
    ok = bool(U and R and kt)
    compare(
        "no_load_speed_rpm",
        "(U - R*I0)/k_t",
        (U - R * I0) / kt if ok else None,
        NO_LOAD_SPEED_TOLERANCE,
    )
    compare("speed_constant_rpm_per_V", "1/k_t", 1 / kt if kt else None, CONSTANTS_TOLERANCE)
    compare("stall_torque_mNm", "k_t*U/R", kt * U / R if ok else None, CONSTANTS_TOLERANCE)
    compare("stall_current_A", "U/R", U / R if U and R else None, CONSTANTS_TOLERANCE)
    compare(
        "speed_torque_gradient_rpm_per_mNm",
        "R/k_t^2",
        R / kt**2 if R and kt else None,
        CONSTANTS_TOLERANCE,
    )
    if not (grad or stall or (R and kt)):
        out.append(
            (
                "stall_torque_mNm",
                "empty, and no other way to the speed-torque line: expected stall_torque_mNm, "
                "speed_torque_gradient_rpm_per_mNm, or terminal_resistance_ohm with "
                "torque_constant_mNm_per_A",
            )
        )
    return out


# ----------------------------------------------------------------------------- parts


@dataclass(frozen=True)
class Part:
    """A catalogue row: its values in datasheet units (as in the file) and where it was read."""

    kind: str
    values: Mapping[str, Value]
    file: str = "<memory>"
    row: int = 0

    def __post_init__(self) -> None:
        problems = check_row(self.kind, self.values)
        if problems:
            raise CatalogError([f"{self.file}:{self.row}:{c}: {m}" for c, m in problems])

    @property
    def id(self) -> str:
        return str(self.values["id"])

    @property
    def manufacturer(self) -> str:
        return str(self.values["manufacturer"])

    @property
    def source(self) -> str:
        return str(self.values["source"])

    def si(self, column: str) -> float | None:
        """The value of a numeric column in SI units (None where not given)."""
        x = self.values.get(column)
        if x is None:
            return None
        return float(x) * to_si(column)

    @property
    def mass_kg(self) -> float:
        return float(self.si("mass_g") or 0.0)

    @property
    def label(self) -> str:
        bits = [
            self.manufacturer,
            str(self.values.get("series") or ""),
            str(self.values.get("part_number") or ""),
        ]
        return " ".join(b for b in bits if b)

    def summary(self, *, datasheet: bool = False) -> dict:
        """The part as plain data for results: id, kind, maker, part number, label, mass [kg],
        source; with `datasheet`, every value given in the catalogue row too."""
        out = {
            "id": self.id,
            "kind": self.kind,
            "manufacturer": self.manufacturer,
            "part_number": self.values.get("part_number"),
            "label": self.label,
            "mass_kg": self.mass_kg,
            "source": self.source,
        }
        if datasheet:
            out["datasheet"] = {k: v for k, v in self.values.items() if v is not None}
        return out


class Motor(Part):
    """A motor. SI accessors are properties; missing values are None."""

    @property
    def voltage_V(self) -> float:
        return float(self.si("nominal_voltage_V"))

    @property
    def no_load_speed_rad_s(self) -> float:
        return float(self.si("no_load_speed_rpm"))

    @property
    def torque_constant_Nm_per_A(self) -> float | None:
        return self.si("torque_constant_mNm_per_A")

    @property
    def speed_constant_rad_s_per_V(self) -> float | None:
        return self.si("speed_constant_rpm_per_V")

    def gradient_rad_s_per_Nm(self) -> tuple[float, str]:
        """The slope of the speed-torque line and which datasheet values gave it.

        Datasheet gradient if given; else R / k_t^2; else no-load speed / stall torque.
        """
        g = self.si("speed_torque_gradient_rpm_per_mNm")
        if g:
            return g, "speed_torque_gradient_rpm_per_mNm"
        R, kt = self.si("terminal_resistance_ohm"), self.torque_constant_Nm_per_A
        if R and kt:
            return R / kt**2, "terminal_resistance_ohm / torque_constant_mNm_per_A^2"
        stall = self.si("stall_torque_mNm")
        return self.no_load_speed_rad_s / float(stall), "no_load_speed_rpm / stall_torque_mNm"


class Gearhead(Part):
    @property
    def reduction(self) -> float:
        return float(self.values["reduction"])

    @property
    def efficiency(self) -> float:
        return float(self.values["efficiency"])


class Actuator(Part):
    """An integrated actuator (servo): output torque and speed from its datasheet, no gearhead."""


_PART_CLASS = {"motor": Motor, "gear": Gearhead, "actuator": Actuator}


# ----------------------------------------------------------------------------- files


@dataclass
class RawTable:
    """A catalogue file as read: its kind, header, and rows of raw text (row numbers 2...)."""

    path: str
    kind: str | None
    header: list[str]
    rows: list[list[str]]


def kind_of(path: Path, header: list[str]) -> str | None:
    """The kind of a catalogue file, from its name or else its header."""
    for suffix, kind in _KIND_SUFFIX.items():
        if path.name.endswith(suffix):
            return kind
    h = set(header)
    if {"motor_id", "gear_id"} <= h:
        return "compatibility"
    if "reduction" in h:
        return "gear"
    if "output_stall_torque_Nm" in h:
        return "actuator"
    if "no_load_speed_rpm" in h:
        return "motor"
    return None


def read_table(path: Path, display: str | None = None) -> RawTable:
    with open(path, newline="", encoding="utf-8-sig") as fh:
        reader = csv.reader(fh)
        header = next(reader, [])
        rows = list(reader)
    header = [h.strip() for h in header]
    return RawTable(display or str(path), kind_of(path, header), header, rows)


def catalog_files(paths: Iterable[str | Path]) -> list[Path]:
    """The CSV files of the catalogue paths given (a directory means its *.csv files)."""
    out: list[Path] = []
    for p in paths:
        p = Path(p)
        if p.is_dir():
            found = sorted(q for q in p.iterdir() if q.suffix.lower() == ".csv" and q.is_file())
            if not found:
                raise CatalogError(
                    f"{p}:-:-: no catalogue files (*.csv) in this directory, expected files such "
                    "as my-motors.csv, my-gears.csv (docs/catalog.md)"
                )
            out += found
        else:
            out.append(p)
    return out


def check_table(t: RawTable) -> tuple[list[str], list[tuple[int, Part | dict[str, Value]]]]:
    """Problems of one table, and its valid rows: parts (motor, gear, actuator files) or parsed
    values (compatibility files)."""
    problems: list[str] = []
    if t.kind is None:
        return [
            f"{t.path}:1:-: cannot tell what this file holds, expected a name ending in "
            f"{', '.join(_KIND_SUFFIX)} or the columns of one of them"
        ], []
    cols = columns(t.kind)
    seen: set[str] = set()
    for name in t.header:
        if name not in cols:
            close = difflib.get_close_matches(name, cols, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            problems.append(
                f"{t.path}:1:{name}: unknown column{hint}, expected one of the {t.kind} columns "
                "in docs/catalog.md"
            )
        if name in seen:
            problems.append(f"{t.path}:1:{name}: column given twice, expected once")
        seen.add(name)
    for name, col in cols.items():
        if col.required and name not in seen:
            problems.append(
                f"{t.path}:1:{name}: missing column, expected a column {name!r} "
                f"(required in a {t.kind} file)"
            )
    if problems:
        return problems, []
    parsed: list[tuple[int, dict[str, Value]]] = []
    for i, raw in enumerate(t.rows, start=2):
        if not any(cell.strip() for cell in raw):
            continue
        if len(raw) != len(t.header):
            problems.append(
                f"{t.path}:{i}:-: {len(raw)} cells, expected {len(t.header)} like the header"
            )
            continue
        values: dict[str, Value] = {}
        bad = False
        for name, text in zip(t.header, raw, strict=True):
            v, p = parse_value(cols[name], text)
            if p:
                problems.append(f"{t.path}:{i}:{name}: {p}")
                bad = True
            values[name] = v
        if bad:
            continue
        if t.kind in _PART_CLASS:  # the part checks its row on construction: once
            try:
                parsed.append((i, _PART_CLASS[t.kind](t.kind, values, t.path, i)))
            except CatalogError as e:
                problems += e.problems
            continue
        row_problems = check_row(t.kind, values)
        problems += [f"{t.path}:{i}:{c}: {m}" for c, m in row_problems]
        if not row_problems:
            parsed.append((i, values))
    return problems, parsed


# ----------------------------------------------------------------------------- catalogue


@dataclass
class Catalog:
    """Motors, gearheads and actuators by id, and which gearhead mounts on which motor."""

    motors: dict[str, Motor] = field(default_factory=dict)
    gears: dict[str, Gearhead] = field(default_factory=dict)
    actuators: dict[str, Actuator] = field(default_factory=dict)
    compatibility: dict[str, set[str]] = field(default_factory=dict)
    compatibility_source: dict[tuple[str, str], str] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)

    def part(self, part_id: str) -> Part:
        for table in (self.motors, self.gears, self.actuators):
            if part_id in table:
                return table[part_id]
        raise UnknownPart(part_id, self.close_ids(part_id))

    def close_ids(self, part_id: str, n: int = 3) -> list[str]:
        ids = [*self.motors, *self.gears, *self.actuators]
        return difflib.get_close_matches(part_id, ids, n=n, cutoff=0.6)

    def motor(self, part_id: str) -> Motor:
        if part_id not in self.motors:
            raise UnknownPart(part_id, self.close_ids(part_id), "motor")
        return self.motors[part_id]

    def gear(self, part_id: str) -> Gearhead:
        if part_id not in self.gears:
            raise UnknownPart(part_id, self.close_ids(part_id), "gearhead")
        return self.gears[part_id]

    def gears_for(self, motor_id: str) -> list[str]:
        """Ids of the gearheads that mount on a motor, sorted."""
        return sorted(self.compatibility.get(motor_id, ()))

    def check_compatible(self, motor_id: str, gear_id: str) -> None:
        if gear_id not in self.compatibility.get(motor_id, ()):
            fits = self.gears_for(motor_id)
            listed = (
                f"; {len(fits)} gearheads do, e.g. {', '.join(fits[:5])}"
                if fits
                else ("; the catalogue lists no gearhead for it")
            )
            raise IncompatibleParts(
                f"gearhead {gear_id!r} does not mount on motor {motor_id!r} according to the "
                f"catalogue's compatibility tables{listed}"
            )

    def drive_ids(self) -> list[str]:
        """Every drive the catalogue offers: motor+gear pairs and integrated actuators."""
        pairs = [f"{m}+{g}" for m in sorted(self.compatibility) for g in self.gears_for(m)]
        return pairs + sorted(self.actuators)


def _expand(pattern: str, gear_ids: list[str], gear_set: set[str]) -> list[str]:
    """Gear ids a compatibility entry names: itself, or all ids with a prefix ending in '*'."""
    if pattern.endswith("*"):
        prefix = pattern[:-1]
        start = bisect.bisect_left(gear_ids, prefix)
        out = []
        for g in gear_ids[start:]:
            if not g.startswith(prefix):
                break
            out.append(g)
        return out
    return [pattern] if pattern in gear_set else []


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def validate(paths: Iterable[str | Path] | None = None) -> tuple[list[str], Catalog]:
    """Validate catalogue files together; returns (problems, catalogue of the valid rows).

    Checks per file: kind, unknown/missing/duplicate columns, numbers, ranges, self-consistency
    of motor data; across files: duplicate ids, compatibility rows naming parts that do not exist.
    """
    files = catalog_files(paths if paths is not None else default_catalog_dirs())
    problems: list[str] = []
    cat = Catalog()
    first_seen: dict[str, str] = {}
    compat_rows: list[tuple[str, int, dict[str, Value]]] = []
    for path in files:
        if not path.exists():
            problems.append(f"{path}:-:-: no such file or directory, expected a catalogue CSV")
            continue
        shown = _display(path)
        try:
            table = read_table(path, shown)
        except (OSError, UnicodeDecodeError, csv.Error) as e:
            problems.append(f"{shown}:-:-: cannot read as CSV ({e}), expected UTF-8 CSV")
            continue
        cat.files.append(shown)
        p, rows = check_table(table)
        problems += p
        for i, row in rows:
            if table.kind == "compatibility":
                compat_rows.append((shown, i, row))
                continue
            part = row
            pid = part.id
            where = f"{shown}:{i}"
            if pid in first_seen:
                problems.append(f"{where}:id: duplicate id {pid!r}, first at {first_seen[pid]}")
                continue
            first_seen[pid] = where
            {"motor": cat.motors, "gear": cat.gears, "actuator": cat.actuators}[table.kind][pid] = (
                part
            )
    gear_ids = sorted(cat.gears)
    gear_set = set(gear_ids)
    for shown, i, values in compat_rows:
        mid, gid = str(values["motor_id"]), str(values["gear_id"])
        ok = True
        if mid not in cat.motors:
            close = difflib.get_close_matches(mid, list(cat.motors), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            problems.append(f"{shown}:{i}:motor_id: {mid!r} names no motor in the catalogue{hint}")
            ok = False
        matched = _expand(gid, gear_ids, gear_set)
        if not matched:
            what = "matches no gearhead" if gid.endswith("*") else "names no gearhead"
            problems.append(f"{shown}:{i}:gear_id: {gid!r} {what} in the catalogue")
            ok = False
        if ok:
            cat.compatibility.setdefault(mid, set()).update(matched)
            for g in matched:
                cat.compatibility_source.setdefault((mid, g), str(values["source"]))
    return problems, cat


def load_catalog(paths: Iterable[str | Path] | None = None) -> Catalog:
    """Load catalogue files (default: the shipped catalogues); CatalogError lists every problem."""
    problems, cat = validate(paths)
    if problems:
        raise CatalogError(problems)
    return cat


def default_catalog_dirs() -> list[Path]:
    """The shipped catalogues: inside the installed package, or the source tree's catalogs/."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "_data" / "catalogs", here.parent / "catalogs"):
        if candidate.is_dir():
            return [candidate]
    raise CatalogError(
        "shipped catalogues not found: expected motorsel/_data/catalogs or catalogs/"
    )


def templates_dir() -> Path:
    """The report templates: inside the installed package, or the source tree's reports/."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "_data" / "templates", here.parent / "reports" / "templates"):
        if candidate.is_dir():
            return candidate
    raise CatalogError("report templates not found: expected motorsel/_data/templates")
