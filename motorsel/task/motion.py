"""The [motion] section: a motion of the arm as time-stamped joint positions, with the joint
speeds and accelerations given or computed from the samples (second-order finite differences,
`numpy.gradient` with second-order edges); or as joint-space way-points with a timing law
(rest-to-rest trapezoidal speed profiles under joint speed and acceleration limits, every joint
of a segment on one normalised profile so that they start and stop together), sampled with
exact speeds and accelerations; and an optional dwell at the last pose."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import TaskError
from .schema import check_keys, matrix, number, table, vector

MOTION_KEYS = frozenset(
    {
        "times_s",
        "positions",
        "velocities",
        "accelerations",
        "dwell_s",
        "ambient_C",
        "waypoints",
        "profile",
        "max_speed_rad_s",
        "max_accel_rad_s2",
        "sample_s",
    }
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
    law: str = ""  # how samples, speeds and accelerations came from a timing law, if they did


def read_motion(data, n: int) -> Motion | None:
    if data is None:
        return None
    t = table(data, "motion")
    check_keys(t, MOTION_KEYS, "motion")
    if "waypoints" in t:
        return _timed_waypoints(t, n)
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


def _per_joint(value, key: str, n: int) -> np.ndarray:
    if isinstance(value, int | float) and not isinstance(value, bool):
        v = np.full(n, float(number(value, key, positive=True)))
    else:
        v = vector(value, key, n)
        if np.any(v <= 0):
            raise TaskError(f"{key}: expected values > 0")
    return v


def trapezoid(v: float, a: float) -> tuple[float, float]:
    """Rest-to-rest over a distance of 1 with speed <= v, acceleration <= a, in the least time:
    (acceleration time, total time); a triangle where v is not reached."""
    if v * v / a >= 1.0:
        ta = float(np.sqrt(1.0 / a))
        return ta, 2 * ta
    ta = v / a
    return ta, 2 * ta + (1.0 - v * v / a) / v


def _profile(t: np.ndarray, ta: float, T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normalised trapezoid s(t), s'(t), s''(t) from 0 to 1 in T with acceleration time ta."""
    peak = 1.0 / (T - ta)  # the cruise speed (the profile's area is 1)
    acc = peak / ta
    s = np.where(
        t < ta,
        0.5 * acc * t**2,
        np.where(t <= T - ta, 0.5 * acc * ta**2 + peak * (t - ta), 1.0 - 0.5 * acc * (T - t) ** 2),
    )
    sd = np.where(t < ta, acc * t, np.where(t <= T - ta, peak, acc * (T - t)))
    sdd = np.where(t < ta, acc, np.where(t <= T - ta, 0.0, -acc))
    return s, sd, sdd


def _timed_waypoints(t: dict, n: int) -> Motion:
    for k in ("times_s", "positions", "velocities", "accelerations"):
        if k in t:
            raise TaskError(f"motion.{k}: give way-points with a timing law, or samples; not both")
    w = matrix(t["waypoints"], "motion.waypoints", cols=n)
    if len(w) < 2:
        raise TaskError(f"motion.waypoints: {len(w)} way-point(s), expected at least 2")
    profile = t.get("profile", "trapezoidal")
    if profile != "trapezoidal":
        raise TaskError(f"motion.profile: {profile!r}, expected 'trapezoidal'")
    for k in ("max_speed_rad_s", "max_accel_rad_s2"):
        if k not in t:
            raise TaskError(f"motion.{k}: missing (a trapezoidal timing law needs both limits)")
    vmax = _per_joint(t["max_speed_rad_s"], "motion.max_speed_rad_s", n)
    amax = _per_joint(t["max_accel_rad_s2"], "motion.max_accel_rad_s2", n)
    dt = number(t.get("sample_s", 0.01), "motion.sample_s", positive=True)
    times, q, qd, qdd = [np.zeros(1)], [w[:1]], [np.zeros((1, n))], [np.zeros((1, n))]
    start = 0.0
    for k in range(len(w) - 1):
        dq = w[k + 1] - w[k]
        move = np.abs(dq) > 0
        if not move.any():
            raise TaskError(f"motion.waypoints[{k + 1}]: the same as way-point {k}")
        # the normalised profile's limits: the tightest joint's
        v = float(np.min(vmax[move] / np.abs(dq[move])))
        a = float(np.min(amax[move] / np.abs(dq[move])))
        ta, T = trapezoid(v, a)
        local = np.unique(np.r_[np.arange(dt, T, dt), T, ta, T - ta])
        local = local[(local > 0) & (local <= T)]
        keep = np.r_[True, np.diff(local) > 1e-6 * dt]  # the grid and a phase end may coincide
        local = local[keep]
        s, sd, sdd = _profile(local, ta, T)
        times.append(start + local)
        q.append(w[k] + np.outer(s, dq))
        qd.append(np.outer(sd, dq))
        qdd.append(np.outer(sdd, dq))
        start += T
    dwell = number(t.get("dwell_s", 0.0), "motion.dwell_s", minimum=0.0)
    ambient = number(t.get("ambient_C", 25.0), "motion.ambient_C", minimum=-60.0)
    law = (
        f"from way-points by a trapezoidal timing law (speed <= {_limits(vmax)} rad/s, "
        f"acceleration <= {_limits(amax)} rad/s^2), sampled every {dt:g} s"
    )
    return Motion(
        np.concatenate(times), np.vstack(q), np.vstack(qd), np.vstack(qdd), dwell, False, ambient,
        law,
    )  # fmt: skip


def _limits(v: np.ndarray) -> str:
    return f"{v[0]:g}" if np.all(v == v[0]) else "[" + ", ".join(f"{x:g}" for x in v) + "]"
