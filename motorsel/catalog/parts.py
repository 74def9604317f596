"""Catalogue rows as parts: Motor, Gearhead, Actuator (frozen, validated on construction)."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..errors import CatalogError
from .schema import Value, check_row, to_si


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

    @functools.cached_property
    def mass_kg(self) -> float:
        """[kg]; nan where the row leaves it to the task (strain-wave and cycloidal gearheads
        may: `Catalog.with_gear_values`); computed once per part (the search asks for it tens of
        thousands of times)."""
        m = self.si("mass_g")
        return math.nan if m is None else float(m)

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
            "series": self.values.get("series"),
            "label": self.label,
            "mass_kg": None if math.isnan(self.mass_kg) else self.mass_kg,
            "source": self.source,
        }
        if self.kind == "gear":
            out["reduction"] = self.values.get("reduction_nominal") or self.values["reduction"]
        if self.kind in ("motor", "actuator") and self.values.get("nominal_voltage_V"):
            out["nominal_voltage_V"] = float(self.values["nominal_voltage_V"])
        if datasheet:
            out["datasheet"] = {k: v for k, v in self.values.items() if v is not None}
        return out


def mass_text(kg: float, fmt: str = ".4g") -> str:
    """A mass for people, in grams; "not given" where a row leaves it to the task."""
    return "not given (the task sets it)" if math.isnan(kg) else f"{kg * 1e3:{fmt}} g"


def drive_name(parts: list[dict]) -> str:
    """A drive as an engineer names it, from its parts' summaries: maker and series (the part
    number where the series is unknown), a gearhead's ratio: "maxon DCX 12 L + GPX 14 HP 243:1"."""
    bits, makers = [], set()
    for p in parts:
        series = p.get("series")
        if series and str(series).startswith("("):  # a remark in the series column, no name
            series = None
        name = series or p.get("part_number") or p["id"]
        if p.get("kind") == "actuator" and series and p.get("part_number"):
            name = f"{series} {p['part_number']}"  # a servo's series names many sizes
        maker = p.get("manufacturer")
        text = name if maker in makers else f"{maker} {name}"
        makers.add(maker)
        if p.get("kind") == "gear" and p.get("reduction"):
            text += f" {float(p['reduction']):g}:1"
        bits.append(text)
    return " + ".join(bits)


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

    def continuous_torque_Nm(self) -> tuple[float | None, bool]:
        """The motor's continuous (thermal) torque [N*m] and whether it was derived: the
        datasheet's nominal torque, else k_t (nominal current - no-load current); None where
        neither is given."""
        tn = self.si("nominal_torque_mNm")
        if tn is not None:
            return tn, False
        In, kt = self.si("nominal_current_A"), self.torque_constant_Nm_per_A
        if In and kt:
            return kt * (In - (self.si("no_load_current_mA") or 0.0)), True
        return None, False

    def gradient_rad_s_per_Nm(self) -> tuple[float, str]:
        """The slope of the speed-torque line and which datasheet values gave it.

        The line as the datasheet draws it, through the no-load speed and the stall torque,
        where the stall torque is given; else the datasheet gradient; else R / k_t^2. (The
        datasheet's gradient gives a stall torque n0 / gradient that differs from its stated
        stall torque by friction, 0.6-8 % in the shipped rows.)
        """
        stall = self.si("stall_torque_mNm")
        if stall:
            return self.no_load_speed_rad_s / stall, STALL_FROM_DATASHEET
        g = self.si("speed_torque_gradient_rpm_per_mNm")
        if g:
            return g, "speed_torque_gradient_rpm_per_mNm"
        R, kt = self.si("terminal_resistance_ohm"), self.torque_constant_Nm_per_A
        if R and kt:
            return R / kt**2, "terminal_resistance_ohm / torque_constant_mNm_per_A^2"
        raise CatalogError(
            [f"{self.file}:{self.row}:-: motor {self.id} gives no speed-torque line (stall torque, "
             "gradient, or resistance with torque constant)"]
        )  # fmt: skip


STALL_FROM_DATASHEET = "no_load_speed_rpm / stall_torque_mNm (the datasheet's line)"


class Gearhead(Part):
    @property
    def reduction(self) -> float:
        return float(self.values["reduction"])

    @property
    def efficiency(self) -> float | None:
        """The max. efficiency (fraction); None where the row leaves it to the task (strain-wave
        and cycloidal rows may: `Catalog.with_gear_values`)."""
        v = self.values.get("efficiency")
        return None if v is None else float(v)

    @property
    def efficiency_back(self) -> float | None:
        """The efficiency where the load drives the motor (fraction; strain-wave and worm gears
        are less efficient backdriven); None where the row gives none (the forward one is
        used)."""
        v = self.values.get("efficiency_back")
        return None if v is None else float(v)


class Actuator(Part):
    """An integrated actuator (servo): output torque and speed from its datasheet, no gearhead."""


PART_CLASS = {"motor": Motor, "gear": Gearhead, "actuator": Actuator}
