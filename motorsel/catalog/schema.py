"""The catalogue schema: columns with their units and ranges, per kind; values parsed and
checked, and the self-consistency of a motor's datasheet values."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..units import column_unit, factor

KINDS = ("motor", "gear", "actuator", "compatibility")


# file-name endings that say which kind a catalogue file holds
KIND_SUFFIX = {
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
        Column("max_winding_temperature_C", check="winding_temperature"),
        Column("friction_torque_mNm", check="nonneg", doc="Coulomb friction at the shaft"),
        Column(
            "viscous_friction_mNm_per_krpm", check="nonneg", doc="viscous friction at the shaft"
        ),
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
        Column(
            "max_continuous_torque_Nm",
            check="positive",
            doc="at the output; strain-wave/cycloidal: the limit for average torque",
        ),
        Column(
            "max_intermittent_torque_Nm",
            check="positive",
            doc="at the output; strain-wave/cycloidal: the limit for repeated peak torque",
        ),
        Column(
            "rated_torque_Nm",
            check="positive",
            doc="strain-wave/cycloidal: the rating for life at the rated input speed (shown)",
        ),
        Column(
            "momentary_peak_torque_Nm",
            check="positive",
            doc="strain-wave/cycloidal: the emergency limit, never an operating range (shown)",
        ),
        Column(
            "max_tilting_moment_Nm",
            check="positive",
            doc="the output bearing's permissible (dynamic) tilting moment, where it has one",
        ),
        Column("efficiency", required=True, check="fraction", doc="max. efficiency, fraction"),
        Column(
            "efficiency_back",
            check="fraction",
            doc="backdriven (the load drives the motor), fraction; the forward one where empty",
        ),
        Column("max_continuous_input_speed_rpm", check="positive"),
        Column("max_intermittent_input_speed_rpm", check="positive"),
        Column("nominal_input_speed_rpm", check="positive"),
        Column(
            "mass_g",
            required=True,
            check="nonneg",
            doc="0 where included in the motor's; strain-wave/cycloidal: of the variant named",
        ),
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
    if "\x00" in text:
        return None, f"{text!r} holds a NUL byte (\\x00), expected text; is this a binary file?"
    if "\n" in text or "\r" in text:  # (a quoted cell over a line end: a quote left open?)
        return None, (f"{text[:40]!r} runs over a line end, expected one line; is a quote left "
                      "open?")  # fmt: skip
    if col.type == "text":
        return text, None
    try:
        if "_" in text:  # Python reads 2_1 as 21; a datasheet never means that
            raise ValueError(text)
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


WINDING_C = (40.0, 400.0)  # a winding's maximum temperature [C]: class A insulation is 105 C,
# class H 180 C, the hottest datasheets 155-240 C
MAGNITUDE = 1e9  # no catalogue value reaches it in its column's unit (1,000 t in g, 1e9 rpm)


def check_range(col: Column, x: float) -> str | None:
    """The range problem of a parsed number, or None."""
    if abs(x) > MAGNITUDE:  # (the overflow of every formula it enters, and a unit slip)
        return f"{_fmt(x)} is beyond {MAGNITUDE:.0e}{_unit_words(col.name)}: no part has that"
    if col.check == "positive" and not x > 0:
        return f"{_fmt(x)} must be > 0{_unit_words(col.name)}"
    if col.check == "nonneg" and not x >= 0:
        return f"{_fmt(x)} must be >= 0{_unit_words(col.name)}"
    if col.check == "fraction" and not 0 < x <= 1:
        return f"{_fmt(x)} is outside (0, 1], expected a fraction (0.9 = 90 %)"
    if col.check == "ratio" and not x >= 1:
        return f"{_fmt(x)} must be >= 1, expected a reduction n_in/n_out"
    if col.check == "winding_temperature" and not WINDING_C[0] <= x <= WINDING_C[1]:
        return (f"{_fmt(x)} C, expected a winding's maximum temperature from {WINDING_C[0]:g} to "
                f"{WINDING_C[1]:g} C")  # fmt: skip
    if col.check == "sign" and x not in (1, -1):
        return f"{_fmt(x)} must be 1 (same sense) or -1 (reversed)"
    return None


def _fmt(x: float) -> str:
    return f"{x:.6g}"


# the part types docs/catalog.md documents, per kind (the `type` column may also be empty)
PART_TYPES = {
    "motor": ("brushed_dc", "bldc"),
    "gear": ("planetary", "spur", "koaxdrive", "strain_wave", "cycloidal"),
    "actuator": ("integrated_servo",),
}


def check_row(kind: str, values: Mapping[str, Value]) -> list[tuple[str, str]]:
    """Problems of one parsed row as (column, message): required cells, ranges, consistency."""
    cols = columns(kind)
    problems: list[tuple[str, str]] = []
    for name, col in cols.items():
        v = values.get(name)
        if v is None:
            if col.required and not _may_be_empty(kind, name, values):
                problems.append((name, f"empty, expected a value{_unit_words(name)} (required)"))
            continue
        if col.type != "text":
            p = check_range(col, float(v))
            if p:
                problems.append((name, p))
    if kind == "motor" and not problems:
        problems += motor_consistency(values)
    if kind == "gear" and not problems:
        problems += _torque_ladder(values)
    kind_type = values.get("type")
    if kind in PART_TYPES and kind_type is not None and kind_type not in PART_TYPES[kind]:
        problems.append(
            ("type", f"{kind_type!r}, expected one of {', '.join(PART_TYPES[kind])} (or empty)")
        )
    if kind in ("motor", "gear", "actuator"):
        pid = values.get("id")
        if isinstance(pid, str) and "+" in pid:
            problems.append(
                ("id", f"{pid!r} contains '+', which joins motor and gear ids in a drive")
            )
    return problems


# gear types whose catalogues draw the efficiency as curves over speed, torque and temperature,
# and whose public transcriptions often give a weight without saying of which variant (component
# set, unit, lightweight unit): their rows may leave these empty, and the task sets them
# (docs/task-files.md): the gear column -> the task table that sets it
FROM_TASK_TYPES = ("strain_wave", "cycloidal")
FROM_TASK = {"efficiency": "gear_efficiency", "mass_g": "gear_mass",
             "efficiency_back": "gear_efficiency_back",
             "max_tilting_moment_Nm": "gear_tilting_moment"}  # fmt: skip


def _may_be_empty(kind: str, name: str, values: Mapping[str, Value]) -> bool:
    return kind == "gear" and name in FROM_TASK and values.get("type") in FROM_TASK_TYPES


def _torque_ladder(v: Mapping[str, Value]) -> list[tuple[str, str]]:
    """A gearhead's torque limits in their order: continuous (a strain-wave gear's average) <=
    intermittent (repeated peak) <= momentary peak, where given."""
    ladder = [
        c
        for c in (
            "max_continuous_torque_Nm",
            "max_intermittent_torque_Nm",
            "momentary_peak_torque_Nm",
        )
        if v.get(c) is not None
    ]
    out = []
    for lo, hi in zip(ladder[:-1], ladder[1:], strict=True):
        if float(v[hi]) < float(v[lo]):
            out.append((hi, f"{v[hi]} below {lo} = {v[lo]}, expected at least that"))
    return out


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
