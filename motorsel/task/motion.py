"""The [motion] section: a motion of the arm as time-stamped joint positions, with the joint
speeds and accelerations given or computed from the samples (second-order finite differences,
`numpy.gradient` with second-order edges), and an optional dwell at the last pose."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import TaskError
from .schema import check_keys, matrix, number, table, vector

MOTION_KEYS = frozenset(
    {"times_s", "positions", "velocities", "accelerations", "dwell_s", "ambient_C"}
)


@dataclass(frozen=True)
class Motion:
    """Samples k = 0..N-1 at times t_k [s]: joint positions q [rad], speeds qd [rad/s] and
    accelerations qdd [rad/s^2] (N x n each); then `dwell_s` [s] held at the last pose."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    dwell_s: float = 0.0
    derived: bool = True  # speeds and accelerations computed from the positions
    ambient_C: float = 25.0  # for the winding temperature


def read_motion(data, n: int) -> Motion | None:
    if data is None:
        return None
    t = table(data, "motion")
    check_keys(t, MOTION_KEYS, "motion")
    for k in ("times_s", "positions"):
        if k not in t:
            raise TaskError(f"motion.{k}: missing (a motion is times_s and positions)")
    times = vector(t["times_s"], "motion.times_s")
    if len(times) < 3:
        raise TaskError(f"motion.times_s: {len(times)} samples, expected at least 3")
    if np.any(np.diff(times) <= 0):
        raise TaskError("motion.times_s: expected strictly increasing times")
    q = matrix(t["positions"], "motion.positions", cols=n, rows=len(times))
    given = [k for k in ("velocities", "accelerations") if k in t]
    if len(given) == 1:
        raise TaskError(f"motion.{given[0]}: give both velocities and accelerations, or neither")
    if given:
        qd = matrix(t["velocities"], "motion.velocities", cols=n, rows=len(times))
        qdd = matrix(t["accelerations"], "motion.accelerations", cols=n, rows=len(times))
    else:
        qd = np.gradient(q, times, axis=0, edge_order=2)
        qdd = np.gradient(qd, times, axis=0, edge_order=2)
    dwell = number(t.get("dwell_s", 0.0), "motion.dwell_s", minimum=0.0)
    ambient = number(t.get("ambient_C", 25.0), "motion.ambient_C", minimum=-60.0)
    return Motion(times, q, qd, qdd, dwell, not given, ambient)
