"""What `evaluate` returns, as typed, frozen objects with one plain-data form each (`to_dict`,
`from_dict`): the CLI's `--json`, the `result.json` of a report and the reports use these
definitions. Units: N*m, rad/s, m, kg; measures in the task space's units."""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import required

_OPTIONAL = ("speed_required_rad_s", "torque_usable_Nm", "force", "targets", "motion_time_s")


def _floats(values) -> tuple[float, ...]:
    return tuple(float(x) for x in values)


@dataclass(frozen=True)
class ConfigurationResult:
    """One configuration: torques [N*m] and speeds [rad/s] per joint, whether every drive holds,
    the measures of the velocity polytope (and of the force polytope under an RVS), Yoshikawa's
    measure, and the targets checked there."""

    q: tuple[float, ...]
    tip_position_m: tuple[float, ...]
    torque_required_Nm: tuple[float, ...]
    torque_holding_Nm: tuple[float, ...]
    torque_available_Nm: tuple[float, ...]
    speed_usable_rad_s: tuple[float, ...]
    feasible: bool
    infeasible_joints: tuple[dict, ...]
    null_space_dimension: int
    yoshikawa: dict
    velocity: dict
    smallest_singular_value: float | None = None  # of the weighted task Jacobian M J
    singular: bool = False  # near-singular pose (configuration.SINGULAR_RATIO)
    speed_required_rad_s: tuple[float, ...] | None = None
    torque_usable_Nm: tuple[float, ...] | None = None
    force: dict | None = None
    targets: tuple[dict, ...] | None = None
    motion_time_s: float | None = None  # a sample of the motion (`[targets] along_motion`)

    def to_dict(self) -> dict:
        out = {
            "q": list(self.q),
            "tip_position_m": list(self.tip_position_m),
            "torque_required_Nm": list(self.torque_required_Nm),
            "torque_holding_Nm": list(self.torque_holding_Nm),
            "torque_available_Nm": list(self.torque_available_Nm),
            "speed_usable_rad_s": list(self.speed_usable_rad_s),
            "feasible": self.feasible,
            "infeasible_joints": [dict(x) for x in self.infeasible_joints],
            "null_space_dimension": self.null_space_dimension,
            "yoshikawa": dict(self.yoshikawa),
            "velocity": dict(self.velocity),
            "smallest_singular_value": self.smallest_singular_value,
            "singular": self.singular,
        }
        for key in _OPTIONAL:
            value = getattr(self, key)
            if isinstance(value, float):
                out[key] = value
            elif value is not None:
                out[key] = (
                    dict(value)
                    if isinstance(value, dict)
                    else [dict(x) if isinstance(x, dict) else x for x in value]
                )
        return out

    @classmethod
    def from_dict(cls, d: dict, where: str = "configuration") -> ConfigurationResult:
        def opt(key, conv):
            return conv(d[key]) if key in d and d[key] is not None else None

        return cls(
            q=_floats(required(d, "q", where)),
            tip_position_m=_floats(required(d, "tip_position_m", where)),
            torque_required_Nm=_floats(required(d, "torque_required_Nm", where)),
            torque_holding_Nm=_floats(required(d, "torque_holding_Nm", where)),
            torque_available_Nm=_floats(required(d, "torque_available_Nm", where)),
            speed_usable_rad_s=_floats(required(d, "speed_usable_rad_s", where)),
            feasible=bool(required(d, "feasible", where)),
            infeasible_joints=tuple(required(d, "infeasible_joints", where)),
            null_space_dimension=int(required(d, "null_space_dimension", where)),
            yoshikawa=dict(required(d, "yoshikawa", where)),
            velocity=dict(required(d, "velocity", where)),
            smallest_singular_value=d.get("smallest_singular_value"),
            singular=bool(d.get("singular", False)),
            speed_required_rad_s=opt("speed_required_rad_s", _floats),
            torque_usable_Nm=opt("torque_usable_Nm", _floats),
            force=opt("force", dict),
            targets=opt("targets", tuple),
            motion_time_s=opt("motion_time_s", float),
        )


@dataclass(frozen=True)
class EvaluatedDrive:
    """The drive given at one joint: its id (None for an explicit envelope), mode, mass [kg],
    caps [N*m, rad/s] and the envelope's vertices."""

    drive: str | None
    mode: str
    mass_kg: float
    max_torque_Nm: float
    max_speed_rad_s: float
    vertices: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        return {
            "drive": self.drive,
            "mode": self.mode,
            "mass_kg": self.mass_kg,
            "max_torque_Nm": self.max_torque_Nm,
            "max_speed_rad_s": self.max_speed_rad_s,
            "vertices": [list(v) for v in self.vertices],
        }

    @classmethod
    def from_dict(cls, d: dict, where: str = "drive") -> EvaluatedDrive:
        return cls(
            drive=required(d, "drive", where),
            mode=str(required(d, "mode", where)),
            mass_kg=float(required(d, "mass_kg", where)),
            max_torque_Nm=float(required(d, "max_torque_Nm", where)),
            max_speed_rad_s=float(required(d, "max_speed_rad_s", where)),
            vertices=tuple(tuple(v) for v in required(d, "vertices", where)),
        )


@dataclass(frozen=True)
class Evaluation:
    """The result of `evaluate`: the task, the drives, every configuration, the targets and
    whether they are met everywhere, and the motion checks where the task has a motion."""

    task: str
    robot: str
    tip: str
    joints: tuple[str, ...]
    space: tuple[str, ...]
    payload_kg: float
    drives: dict[str, EvaluatedDrive]
    configurations: tuple[ConfigurationResult, ...]
    targets: dict = field(default_factory=dict)
    targets_met: bool = True
    motion: dict | None = None
    load_cases: tuple[dict, ...] = ()  # [[load_case]]: `load_cases.stop_checks` per case

    def to_dict(self) -> dict:
        out = {
            "task": self.task,
            "robot": self.robot,
            "tip": self.tip,
            "joints": list(self.joints),
            "space": list(self.space),
            "payload_kg": self.payload_kg,
            "drives": {j: d.to_dict() for j, d in self.drives.items()},
            "configurations": [c.to_dict() for c in self.configurations],
            "targets": dict(self.targets),
            "targets_met": self.targets_met,
        }
        if self.motion is not None:
            out["motion"] = self.motion
        if self.load_cases:
            out["load_cases"] = list(self.load_cases)
        return out

    @classmethod
    def from_dict(cls, d: dict, where: str = "evaluation") -> Evaluation:
        cfgs = required(d, "configurations", where)
        return cls(
            task=str(required(d, "task", where)),
            robot=str(required(d, "robot", where)),
            tip=str(required(d, "tip", where)),
            joints=tuple(required(d, "joints", where)),
            space=tuple(required(d, "space", where)),
            payload_kg=float(required(d, "payload_kg", where)),
            drives={
                j: EvaluatedDrive.from_dict(v, f"{where}.drives.{j}")
                for j, v in required(d, "drives", where).items()
            },
            configurations=tuple(
                ConfigurationResult.from_dict(c, f"{where}.configurations[{k}]")
                for k, c in enumerate(cfgs)
            ),
            targets=dict(d.get("targets", {})),
            targets_met=bool(d.get("targets_met", True)),
            motion=d.get("motion"),
            load_cases=tuple(d.get("load_cases") or ()),
        )
