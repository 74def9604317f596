"""The [search] section: objective, number of alternatives, candidate filters per joint."""

from __future__ import annotations

from dataclasses import dataclass

from ..envelope import MODES
from ..errors import TaskError
from .schema import check_keys, number
from .task import Task

_FILTER_KEYS = {
    "mode",
    "voltage_V",
    "current_limit_A",
    "makers",
    "series",
    "max_mass_kg",
    "max_diameter_mm",
    "min_torque_Nm",
    "min_speed_rad_s",
    "direct_drive",
    "actuators",
    "candidates",
    "drive",
}


_SEARCH_KEYS = _FILTER_KEYS | {"objective", "top", "joints"}


@dataclass
class JointFilter:
    mode: str = "continuous"
    voltage_V: float | None = None
    current_limit_A: float | None = None
    makers: list[str] | None = None
    series: list[str] | None = None
    max_mass_kg: float | None = None
    max_diameter_mm: float | None = None
    min_torque_Nm: float | None = None  # e.g. torque kept for acceleration, beyond the statics
    min_speed_rad_s: float | None = None
    direct_drive: bool = False
    actuators: bool = True
    candidates: list[str] | None = None


def joint_filter(spec: dict, base: JointFilter, where: str) -> JointFilter:
    f = JointFilter(**{k: getattr(base, k) for k in JointFilter.__dataclass_fields__})
    for k, v in spec.items():
        if k not in _FILTER_KEYS or k == "drive":
            continue
        if k == "mode" and v not in MODES:
            raise TaskError(f"{where}.mode: {v!r}, expected one of {', '.join(MODES)}")
        if k in ("makers", "series", "candidates") and not (
            isinstance(v, list) and all(isinstance(x, str) for x in v)
        ):
            raise TaskError(f"{where}.{k}: expected a list of strings")
        if k in (
            "voltage_V",
            "current_limit_A",
            "max_mass_kg",
            "max_diameter_mm",
            "min_torque_Nm",
            "min_speed_rad_s",
        ):
            v = number(v, f"{where}.{k}", minimum=0.0)
        setattr(f, k, v)
    if "drive" in spec:
        f.candidates = [str(spec["drive"])]
    return f


def search_settings(task: Task) -> tuple[str, int, dict[str, JointFilter]]:
    s = task.raw.get("search", {})
    check_keys(s, _SEARCH_KEYS, "search")
    objective = s.get("objective", "mass")
    top = int(s.get("top", 5))
    base = joint_filter(s, JointFilter(), "search")
    joints = s.get("joints", {})
    for j in joints:
        if j not in task.robot.joints:
            raise TaskError(
                f"search.joints.{j}: no actuated joint {j!r}, expected one of "
                f"{', '.join(task.robot.joints)}"
            )
        check_keys(joints[j], _FILTER_KEYS, f"search.joints.{j}")
    filters = {
        j: joint_filter(joints.get(j, {}), base, f"search.joints.{j}") for j in task.robot.joints
    }
    return objective, top, filters
