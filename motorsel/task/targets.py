"""The [targets] section: what the search must meet at every configuration."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import TaskError
from .schema import check_keys, number
from .task import Task

_TARGET_KEYS = {
    "velocity_isotropic",
    "force_isotropic",
    "torque_margin",
    "rvs_generable",
    "peak_speed",
}


@dataclass
class Targets:
    velocity_isotropic: float | None = None
    force_isotropic: float | None = None
    rvs_generable: bool = False
    peak_speed: list[tuple[np.ndarray, float]] = field(default_factory=list)


def parse_targets(task: Task) -> Targets:
    t = task.raw.get("targets", {})
    check_keys(t, _TARGET_KEYS, "targets")
    tg = Targets()
    if "velocity_isotropic" in t:
        tg.velocity_isotropic = number(
            t["velocity_isotropic"], "targets.velocity_isotropic", minimum=0.0
        )
    if "force_isotropic" in t:
        tg.force_isotropic = number(t["force_isotropic"], "targets.force_isotropic", minimum=0.0)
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
            (d / np.linalg.norm(d), number(p["min_m_s"], f"targets.peak_speed[{i}].min_m_s"))
        )
    return tg


def targets_dict(t: Targets, margin: float) -> dict:
    return {
        "velocity_isotropic": t.velocity_isotropic,
        "force_isotropic": t.force_isotropic,
        "rvs_generable": t.rvs_generable,
        "torque_margin": margin,
        "peak_speed": [{"direction": d.tolist(), "min_m_s": s} for d, s in t.peak_speed],
    }
