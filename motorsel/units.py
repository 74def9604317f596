"""Units of catalogue columns and spreadsheet headers, and their factors to SI.

Internally motorsel works in SI (N*m, rad/s, kg, m, A, V, ohm, H, kg*m^2). Catalogue columns carry
their unit in the name (``nominal_torque_mNm``); spreadsheet headers carry it in brackets
(``No load speed [rpm]``). Both are converted through this one table.
"""

from __future__ import annotations

import math
import re

# a drive's operating ranges (docs/method.md section 1); here, where nothing needs numpy
MODES = ("continuous", "intermittent", "line")

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm
# relative to its scale (a drive's maximum torque, a limit), a value this small is round-off
# (a vertical axis's gravity torque of 1e-16 N*m): stored and shown as 0
ROUND_OFF = 1e-12


def round_off_to_zero(values, scale: float):
    """`values` (an array) with the entries of round-off size against `scale` set to 0."""
    import numpy as np

    v = np.array(values, dtype=float)
    v[np.abs(v) <= ROUND_OFF * abs(scale)] = 0.0
    return v

# quantity -> {unit spelling (normalised) -> factor to SI}
QUANTITY_UNITS: dict[str, dict[str, float]] = {
    "torque": {
        "mnm": 1e-3,
        "nm": 1.0,
        "knm": 1e3,
        "ncm": 1e-2,
        "oz-in": 7.0615518e-3,
        "ozin": 7.0615518e-3,
        "ozf-in": 7.0615518e-3,
        "lbf-in": 0.112984829,
        "lb-in": 0.112984829,
    },
    "speed": {
        "rpm": RPM,
        "min-1": RPM,
        "1/min": RPM,
        "rad/s": 1.0,
        "rps": 2.0 * math.pi,
        "deg/s": math.pi / 180.0,
    },
    "mass": {"g": 1e-3, "kg": 1.0, "lb": 0.45359237, "oz": 0.028349523125},
    "inertia": {
        "gcm2": 1e-7,
        "gcm^2": 1e-7,
        "g*cm2": 1e-7,
        "g*cm^2": 1e-7,
        "g cm2": 1e-7,
        "kgm2": 1.0,
        "kgm^2": 1.0,
        "kg*m2": 1.0,
        "kg*m^2": 1.0,
        "kgcm2": 1e-4,
        "kg*cm2": 1e-4,
        "kgcm^2": 1e-4,
    },
    "current": {"a": 1.0, "ma": 1e-3},
    "voltage": {"v": 1.0},
    "resistance": {"ohm": 1.0, "ω": 1.0, "mohm": 1e-3, "mω": 1e-3},
    "inductance": {"h": 1.0, "mh": 1e-3, "uh": 1e-6, "µh": 1e-6},
    "fraction": {"fraction": 1.0, "%": 0.01, "pct": 0.01},
    "torque_constant": {"mnm/a": 1e-3, "nm/a": 1.0},
    "speed_constant": {"rpm/v": RPM, "min-1/v": RPM, "rad/s/v": 1.0, "rad/(s*v)": 1.0},
    "gradient": {
        "rpm/mnm": RPM / 1e-3,
        "min-1/mnm": RPM / 1e-3,
        "rad/s/nm": 1.0,
        "rad/(s*nm)": 1.0,
    },
    "damping": {
        "mnm/krpm": 1e-3 / (1000 * RPM),
        "nm/(rad/s)": 1.0,
        "nms/rad": 1.0,
        "nm*s/rad": 1.0,
        "mnm/rpm": 1e-3 / RPM,
    },
    "length": {"mm": 1e-3, "m": 1.0, "cm": 1e-2},
    "time": {"ms": 1e-3, "s": 1.0},
    "thermal_resistance": {"k/w": 1.0},
    "temperature": {"c": 1.0, "°c": 1.0, "degc": 1.0},
    "power": {"w": 1.0, "kw": 1e3},
    "count": {"": 1.0},
    "ratio": {"": 1.0, ":1": 1.0},
}

# the unit suffix of a catalogue column name -> (quantity, unit spelling)
COLUMN_SUFFIXES: dict[str, tuple[str, str]] = {
    "_mNm_per_A": ("torque_constant", "mnm/a"),
    "_mNm_per_krpm": ("damping", "mnm/krpm"),
    "_rpm_per_V": ("speed_constant", "rpm/v"),
    "_rpm_per_mNm": ("gradient", "rpm/mnm"),
    "_K_per_W": ("thermal_resistance", "k/w"),
    "_mNm": ("torque", "mnm"),
    "_Nm": ("torque", "nm"),
    "_rpm": ("speed", "rpm"),
    "_mA": ("current", "ma"),
    "_A": ("current", "a"),
    "_V": ("voltage", "v"),
    "_ohm": ("resistance", "ohm"),
    "_mH": ("inductance", "mh"),
    "_gcm2": ("inertia", "gcm2"),
    "_g": ("mass", "g"),
    "_mm": ("length", "mm"),
    "_ms": ("time", "ms"),
    "_s": ("time", "s"),
    "_C": ("temperature", "c"),
    "_W": ("power", "w"),
}


def normalise_unit(text: str) -> str:
    """Lower-case a unit spelling and drop spaces and the middle dot: ``mN·m`` -> ``mnm``."""
    t = text.strip().lower().replace("·", "").replace("⋅", "").replace(" ", "")
    t = t.replace("²", "2").replace("mn*m", "mnm").replace("n*m", "nm").replace("n.m", "nm")
    t = t.replace("mn.m", "mnm").replace("min⁻¹", "min-1").replace("ohms", "ohm")
    return t


def column_unit(column: str) -> tuple[str, str] | None:
    """The (quantity, unit) a catalogue column name carries, or None for text/dimensionless."""
    for suffix, qu in COLUMN_SUFFIXES.items():
        if column.endswith(suffix):
            return qu
    return None


def factor(quantity: str, unit: str) -> float:
    """Factor that converts a value in `unit` of `quantity` to SI; KeyError if unknown."""
    return QUANTITY_UNITS[quantity][normalise_unit(unit)]


def quantity_of_unit(unit: str) -> list[str]:
    """Every quantity that knows this unit spelling (``Nm`` is a torque, ``rpm`` a speed)."""
    u = normalise_unit(unit)
    return [q for q, units in QUANTITY_UNITS.items() if u in units and u]


_BRACKETS = re.compile(r"[\[(]([^\[\]()]*)[\])]")


def split_header(header: str) -> tuple[str, str | None]:
    """Split a vendor header into its name and unit.

    ``"No load speed [rpm]"`` -> ``("no load speed", "rpm")``;
    ``"Nominal torque (max. continuous torque) [mNm]"`` -> ``("nominal torque", "mNm")``.
    The unit is the last bracketed part that is a known unit; other bracketed text is dropped,
    except that a square-bracketed part is always taken as the unit (known or not), so that an
    unknown unit is reported rather than ignored.
    """
    unit = None
    for inner in _BRACKETS.findall(header):
        if quantity_of_unit(inner):
            unit = inner.strip()
    if unit is None:
        square = re.findall(r"\[([^\[\]]*)\]", header)
        if square and square[-1].strip():
            unit = square[-1].strip()
    name = _BRACKETS.sub(" ", header)
    name = re.sub(r"[^0-9a-zA-Z%]+", " ", name).strip().lower()
    return name, unit


_SHOWN_UNITS = {
    "_mNm_per_A": "mN·m/A",
    "_mNm_per_krpm": "mN·m per 1000 rpm",
    "_rpm_per_V": "rpm/V",
    "_rpm_per_mNm": "rpm/mN·m",
    "_K_per_W": "K/W",
    "_mNm": "mN·m",
    "_Nm": "N·m",
    "_rpm": "rpm",
    "_mA": "mA",
    "_A": "A",
    "_V": "V",
    "_ohm": "Ω",
    "_mH": "mH",
    "_gcm2": "g·cm²",
    "_g": "g",
    "_mm": "mm",
    "_ms": "ms",
    "_s": "s",
    "_C": "°C",
    "_W": "W",
}


def column_label(column: str) -> str:
    """A catalogue column as a datasheet line reads: ``no_load_speed_rpm`` -> "no-load speed
    [rpm]", ``torque_constant_mNm_per_A`` -> "torque constant [mN·m/A]"."""
    for suffix, unit in _SHOWN_UNITS.items():
        if column.endswith(suffix):
            name = column[: -len(suffix)].replace("_", " ").replace("no load", "no-load")
            return f"{name} [{unit}]"
    name = column.replace("_", " ")
    return {
        "efficiency": "efficiency [fraction]",
        "max efficiency": "max. efficiency [fraction]",
    }.get(name, name)
