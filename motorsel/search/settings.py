"""The [targets] and [search] sections of a task file (moved here from search.py)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..envelope import MODES
from ..errors import TaskError
from ..task import Task, _check_keys, _number

_TARGET_KEYS = {
    "velocity_isotropic",
    "force_isotropic",
    "torque_margin",
    "rvs_generable",
    "peak_speed",
}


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
class Targets:
    velocity_isotropic: float | None = None
    force_isotropic: float | None = None
    rvs_generable: bool = False
    peak_speed: list[tuple[np.ndarray, float]] = field(default_factory=list)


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


def parse_targets(task: Task) -> Targets:
    t = task.raw.get("targets", {})
    _check_keys(t, _TARGET_KEYS, "targets")
    tg = Targets()
    if "velocity_isotropic" in t:
        tg.velocity_isotropic = _number(
            t["velocity_isotropic"], "targets.velocity_isotropic", minimum=0.0
        )
    if "force_isotropic" in t:
        tg.force_isotropic = _number(t["force_isotropic"], "targets.force_isotropic", minimum=0.0)
        if not task.has_rvs:
            raise TaskError(
                "targets.force_isotropic: the task has no required velocity set "
                "(task.required_velocities or required_velocity_ellipsoid)"
            )
    if t.get("rvs_generable"):
        if not task.has_rvs:
            raise TaskError("targets.rvs_generable: the task has no required velocity set")
        tg.rvs_generable = True
    for i, p in enumerate(t.get("peak_speed", [])):
        if not isinstance(p, dict) or set(p) != {"direction", "min_m_s"}:
            raise TaskError(
                f"targets.peak_speed[{i}]: expected {{direction = [...], min_m_s = ...}}"
            )
        d = np.asarray(p["direction"], float)
        k = task.M.shape[1]
        if d.shape != (k,) or not np.linalg.norm(d) > 0:
            raise TaskError(f"targets.peak_speed[{i}].direction: expected {k} numbers, not all 0")
        tg.peak_speed.append(
            (d / np.linalg.norm(d), _number(p["min_m_s"], f"targets.peak_speed[{i}].min_m_s"))
        )
    return tg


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
            v = _number(v, f"{where}.{k}", minimum=0.0)
        setattr(f, k, v)
    if "drive" in spec:
        f.candidates = [str(spec["drive"])]
    return f


def search_settings(task: Task) -> tuple[str, int, dict[str, JointFilter]]:
    s = task.raw.get("search", {})
    _check_keys(s, _SEARCH_KEYS, "search")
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
        _check_keys(joints[j], _FILTER_KEYS, f"search.joints.{j}")
    filters = {
        j: joint_filter(joints.get(j, {}), base, f"search.joints.{j}") for j in task.robot.joints
    }
    return objective, top, filters


def targets_dict(t: Targets, margin: float) -> dict:
    return {
        "velocity_isotropic": t.velocity_isotropic,
        "force_isotropic": t.force_isotropic,
        "rvs_generable": t.rvs_generable,
        "torque_margin": margin,
        "peak_speed": [{"direction": d.tolist(), "min_m_s": s} for d, s in t.peak_speed],
    }
