"""The [targets] section: what the search must meet at every configuration."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import TaskError
from .schema import boolean, check_keys, fail, integer, number, table, vector

TARGET_KEYS = frozenset(
    {"velocity_isotropic", "force_isotropic", "torque_margin", "rvs_generable", "peak_speed",
     "along_motion", "along_motion_every"}
)  # fmt: skip


@dataclass(frozen=True)
class Targets:
    """Isotropic tip speed [m/s or the task space's units] and force [N] at every configuration,
    the required velocity set generable, and peak speeds in given directions."""

    velocity_isotropic: float | None = None
    force_isotropic: float | None = None
    rvs_generable: bool = False
    peak_speed: tuple[tuple[np.ndarray, float], ...] = ()  # (unit direction, min speed)
    along_motion: bool = False  # the targets also at the motion's samples, dynamic torques
    along_motion_every: int = 1  # every k-th sample (and the last)

    def to_dict(self, torque_margin: float) -> dict:
        return {
            "velocity_isotropic": self.velocity_isotropic,
            "force_isotropic": self.force_isotropic,
            "rvs_generable": self.rvs_generable,
            "torque_margin": torque_margin,
            "along_motion": self.along_motion,
            "along_motion_every": self.along_motion_every if self.along_motion else None,
            "peak_speed": [{"direction": d.tolist(), "min_m_s": s} for d, s in self.peak_speed],
        }

    def given(self, torque_margin: float) -> dict:
        """Only the targets that are set (what the task file asked for)."""
        full = self.to_dict(torque_margin)
        return {k: v for k, v in full.items() if v not in (None, False, [], 0.0)}


def read_targets(data: dict | None, *, has_rvs: bool, k: int) -> Targets:
    """Parse [targets]; `has_rvs`: the task has a required velocity set; `k`: the number of
    weighted task-space components (rows of the velocity weight)."""
    if data is None:
        return Targets()
    t = table(data, "targets")
    check_keys(t, TARGET_KEYS, "targets")
    v_iso = f_iso = None
    if "velocity_isotropic" in t:
        v_iso = number(t["velocity_isotropic"], "targets.velocity_isotropic", minimum=0.0)
    if "force_isotropic" in t:
        f_iso = number(t["force_isotropic"], "targets.force_isotropic", minimum=0.0)
        if not has_rvs:
            raise TaskError(
                "targets.force_isotropic: the task has no required velocity set "
                "(task.required_velocities or required_velocity_ellipsoid)"
            )
    rvs = boolean(t.get("rvs_generable", False), "targets.rvs_generable")
    if rvs and not has_rvs:
        raise TaskError("targets.rvs_generable: the task has no required velocity set")
    peaks = []
    spec = t.get("peak_speed", [])
    if not isinstance(spec, list):
        raise fail("targets.peak_speed", spec, "a list of {direction = [...], min_m_s = ...}")
    for i, p in enumerate(spec):
        where = f"targets.peak_speed[{i}]"
        if not isinstance(p, dict) or set(p) != {"direction", "min_m_s"}:
            raise fail(where, p, "{direction = [...], min_m_s = ...}")
        d = vector(p["direction"], f"{where}.direction", k)
        if not np.linalg.norm(d) > 0:
            raise fail(f"{where}.direction", p["direction"], f"{k} numbers, not all 0")
        peaks.append((d / np.linalg.norm(d), number(p["min_m_s"], f"{where}.min_m_s")))
    along = boolean(t.get("along_motion", False), "targets.along_motion")
    every = integer(t.get("along_motion_every", 1), "targets.along_motion_every", minimum=1)
    return Targets(v_iso, f_iso, rvs, tuple(peaks), along, every)
