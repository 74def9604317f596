"""What a search returns, as typed, frozen objects with one plain-data form each (`to_dict`,
`from_dict`): the CLI's `--json`, the `result.json` of a report and the reports all use these
definitions. Units: kg, N*m, rad/s, m/s (or the task space's units), N."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import required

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
    # the motion's checks not made for want of a rating in the drive's rows (only where the
    # task allows such drives: [search] unchecked = "allow")
    not_checked: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        out = {
            "drive": self.drive,
            "mass_kg": self.mass_kg,
            "objective": self.objective,
            "parts": [dict(p) for p in self.parts],
            "max_torque_Nm": self.max_torque_Nm,
            "max_speed_rad_s": self.max_speed_rad_s,
        }
        if self.not_checked:
            out["not_checked"] = list(self.not_checked)
        return out

    @classmethod
    def from_dict(cls, d: dict, where: str = "drive") -> ChosenDrive:
        parts = required(d, "parts", where, list)
        return cls(
            drive=required(d, "drive", where, str),
            mass_kg=float(required(d, "mass_kg", where, _NUM)),
            objective=float(required(d, "objective", where, _NUM)),
            max_torque_Nm=float(required(d, "max_torque_Nm", where, _NUM)),
            max_speed_rad_s=float(required(d, "max_speed_rad_s", where, _NUM)),
            parts=tuple(parts),
            not_checked=tuple(str(x) for x in d.get("not_checked") or ()),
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
    # per joint: other drives with the same mass and objective and an envelope within 2 % that
    # also meet the targets in this set (checked one joint at a time); not ranked again
    variants: dict[str, tuple[str, ...]] = field(default_factory=dict)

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
            "variants": {j: list(v) for j, v in self.variants.items()},
        }

    @classmethod
    def from_dict(cls, d: dict, where: str = "ranking[]") -> RankedSet:
        drives = required(d, "drives", where, dict)
        return cls(
            rank=required(d, "rank", where, int),
            objective=float(required(d, "objective", where, _NUM)),
            total_mass_kg=float(required(d, "total_mass_kg", where, _NUM)),
            drives={j: ChosenDrive.from_dict(v, f"{where}.drives.{j}") for j, v in drives.items()},
            min_velocity_isotropic=required(d, "min_velocity_isotropic", where, _OPT_NUM),
            min_force_isotropic=required(d, "min_force_isotropic", where, _OPT_NUM),
            margins=dict(required(d, "margins", where, dict)),
            velocity_isotropic=tuple(d.get("velocity_isotropic", [])),
            force_isotropic=tuple(d.get("force_isotropic", [])),
            variants={j: tuple(v) for j, v in dict(d.get("variants", {})).items()},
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
        ranking = required(d, "ranking", where, list)
        return cls(
            optimal=bool(required(d, "optimal", where, (bool, type(None)))),
            feasible=required(d, "feasible", where, bool),
            ranking=tuple(
                RankedSet.from_dict(e, f"{where}.ranking[{k}]") for k, e in enumerate(ranking)
            ),
            rejected=dict(required(d, "rejected", where, dict)),
            diagnosis=tuple(required(d, "diagnosis", where, list)),
            settings=dict(required(d, "settings", where, dict)),
            stats=dict(required(d, "stats", where, dict)),
            task=str(d.get("task", "")),
            joints=tuple(d.get("joints", ())),
        )
