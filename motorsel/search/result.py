"""What a search returns, as typed, frozen objects with one plain-data form each (`to_dict`,
`from_dict`): the CLI's `--json`, the `result.json` of a report and the reports all use these
definitions. Units: kg, N*m, rad/s, m/s (or the task space's units), N."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..errors import MotorselError


def _need(data: Any, key: str, types, where: str):
    if not isinstance(data, dict) or key not in data:
        raise MotorselError(f"{where}: missing key {key!r}")
    value = data[key]
    if not isinstance(value, types) or isinstance(value, bool) and bool not in _tuple(types):
        raise MotorselError(f"{where}.{key}: got {value!r:.60}, expected {_names(types)}")
    return value


def _tuple(types) -> tuple:
    return types if isinstance(types, tuple) else (types,)


def _names(types) -> str:
    return " or ".join("null" if t is type(None) else t.__name__ for t in _tuple(types))


_NUM = (int, float)
_OPT_NUM = (int, float, type(None))


@dataclass(frozen=True)
class ChosenDrive:
    """The drive a ranked set puts at one joint."""

    drive: str
    mass_kg: float
    objective: float
    max_torque_Nm: float
    max_speed_rad_s: float
    parts: tuple[dict, ...] = ()

    def to_dict(self) -> dict:
        return {
            "drive": self.drive,
            "mass_kg": self.mass_kg,
            "objective": self.objective,
            "parts": [dict(p) for p in self.parts],
            "max_torque_Nm": self.max_torque_Nm,
            "max_speed_rad_s": self.max_speed_rad_s,
        }

    @classmethod
    def from_dict(cls, d: dict, where: str = "drive") -> ChosenDrive:
        parts = _need(d, "parts", list, where)
        return cls(
            drive=_need(d, "drive", str, where),
            mass_kg=float(_need(d, "mass_kg", _NUM, where)),
            objective=float(_need(d, "objective", _NUM, where)),
            max_torque_Nm=float(_need(d, "max_torque_Nm", _NUM, where)),
            max_speed_rad_s=float(_need(d, "max_speed_rad_s", _NUM, where)),
            parts=tuple(parts),
        )


@dataclass(frozen=True)
class RankedSet:
    """One alternative of the ranking: a drive per joint, its objective and mass, the minima of
    the measures over the configurations, the margins to the targets, the measures per
    configuration."""

    rank: int
    objective: float
    total_mass_kg: float
    drives: dict[str, ChosenDrive]
    min_velocity_isotropic: float | None
    min_force_isotropic: float | None
    margins: dict[str, float | None]
    velocity_isotropic: tuple[float, ...] = ()
    force_isotropic: tuple[float, ...] = ()

    def to_dict(self) -> dict:
        return {
            "rank": self.rank,
            "objective": self.objective,
            "total_mass_kg": self.total_mass_kg,
            "drives": {j: d.to_dict() for j, d in self.drives.items()},
            "min_velocity_isotropic": self.min_velocity_isotropic,
            "min_force_isotropic": self.min_force_isotropic,
            "margins": dict(self.margins),
            "velocity_isotropic": list(self.velocity_isotropic),
            "force_isotropic": list(self.force_isotropic),
        }

    @classmethod
    def from_dict(cls, d: dict, where: str = "ranking[]") -> RankedSet:
        drives = _need(d, "drives", dict, where)
        return cls(
            rank=_need(d, "rank", int, where),
            objective=float(_need(d, "objective", _NUM, where)),
            total_mass_kg=float(_need(d, "total_mass_kg", _NUM, where)),
            drives={j: ChosenDrive.from_dict(v, f"{where}.drives.{j}") for j, v in drives.items()},
            min_velocity_isotropic=_need(d, "min_velocity_isotropic", _OPT_NUM, where),
            min_force_isotropic=_need(d, "min_force_isotropic", _OPT_NUM, where),
            margins=dict(_need(d, "margins", dict, where)),
            velocity_isotropic=tuple(d.get("velocity_isotropic", [])),
            force_isotropic=tuple(d.get("force_isotropic", [])),
        )


@dataclass(frozen=True)
class SearchResult:
    """The outcome of `search`: proven optimal or not, feasible or not, the ranked alternatives,
    why candidates were left out (per joint and reason), the diagnosis where nothing fits, the
    settings used and the run's statistics."""

    optimal: bool
    feasible: bool
    ranking: tuple[RankedSet, ...]
    rejected: dict[str, dict[str, int]]
    diagnosis: tuple[str, ...]
    settings: dict
    stats: dict
    task: str = ""
    joints: tuple[str, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict:
        return {
            "optimal": self.optimal,
            "feasible": self.feasible,
            "ranking": [e.to_dict() for e in self.ranking],
            "diagnosis": list(self.diagnosis),
            "rejected": {j: dict(r) for j, r in self.rejected.items()},
            "settings": self.settings,
            "stats": self.stats,
            "task": self.task,
            "joints": list(self.joints),
        }

    @classmethod
    def from_dict(cls, d: dict, where: str = "result") -> SearchResult:
        ranking = _need(d, "ranking", list, where)
        return cls(
            optimal=bool(_need(d, "optimal", (bool, type(None)), where)),
            feasible=_need(d, "feasible", bool, where),
            ranking=tuple(
                RankedSet.from_dict(e, f"{where}.ranking[{k}]") for k, e in enumerate(ranking)
            ),
            rejected=dict(_need(d, "rejected", dict, where)),
            diagnosis=tuple(_need(d, "diagnosis", list, where)),
            settings=dict(_need(d, "settings", dict, where)),
            stats=dict(_need(d, "stats", dict, where)),
            task=str(d.get("task", "")),
            joints=tuple(d.get("joints", ())),
        )
