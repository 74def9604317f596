"""[[load_case]] tables: what an arm must survive beyond its duty cycle (docs/task-files.md).

    [[load_case]]
    kind = "emergency_stop"
    stop_time_s = 0.15        # from speed to standstill, constant deceleration [s]
    payload_kg = 5.0          # default: the task's payload
    speed_scale = 1.0         # the motion's speeds times this (the rated speed of the arm)
    count = 1000              # e-stops over the gear's life (strain-wave: its allowed number)
    poses = [[...], ...]      # optional, with speed_rad_s: stop from these poses instead
    speed_rad_s = [...]       # per joint, both signs

By default an emergency stop starts from every sample of the task's motion at its speed.

    [[load_case]]
    kind = "rated_payload"
    payload_kg = 5.0          # the arm's rated payload (default: the task's)
    accel_rad_s2 = [...]      # the joints' acceleration limits (one number or one per joint)
    samples = 200             # poses drawn uniformly within the joint limits (seeded), or
    poses = [[...], ...]      # given poses
    seed = 0

At each pose, from rest, every joint's worst combination of the accelerations: for joint i,
qdd_k = sign(g_i) sign(M_ik) a_k gives the largest |tau_i| = |g_i| + sum_k |M_ik| a_k."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import TaskError
from .schema import check_keys, integer, number, string, table

KINDS = ("emergency_stop", "rated_payload")
_KEYS = frozenset(
    {"kind", "stop_time_s", "payload_kg", "speed_scale", "count", "poses", "speed_rad_s", "name"}
)
_RATED_KEYS = frozenset({"kind", "payload_kg", "accel_rad_s2", "samples", "poses", "seed", "name"})
MAX_SAMPLES = 5000  # poses a rated-payload case may draw


@dataclass(frozen=True)
class EmergencyStop:
    """Stop from speed to standstill in `stop_time_s` at constant deceleration; the gearheads'
    momentary peak (their short-term rating where the row gives none) holds the joint torque."""

    name: str
    stop_time_s: float
    payload_kg: float | None = None
    kind = "emergency_stop"  # (a class attribute: the [[load_case]] kind)
    what = "an emergency stop"
    speed_scale: float = 1.0
    count: int | None = None
    poses: np.ndarray | None = None  # (P, n) [rad]
    speed_rad_s: np.ndarray | None = None  # (n,)

    def describe(self) -> str:
        start = (
            f"{len(self.poses)} pose(s) at {np.round(self.speed_rad_s, 4).tolist()} rad/s"
            if self.poses is not None
            else f"every sample of the motion at {self.speed_scale:g} x its speed"
        )
        pay = "" if self.payload_kg is None else f", payload {self.payload_kg:g} kg"
        what = "" if "stop" in self.name.lower() else "emergency stop "  # (said once)
        return f"{self.name}: {what}in {self.stop_time_s:g} s from {start}{pay}"


@dataclass(frozen=True)
class RatedPayload:
    """The rated payload anywhere: at each pose, from rest, the worst combination of the joints'
    accelerations for each joint; the gearheads' short-term ratings hold the joint torques."""

    name: str
    payload_kg: float | None
    accel_rad_s2: np.ndarray  # (n,)
    kind = "rated_payload"
    what = "the rated payload"
    count = None  # (no allowed number: a duty, not a rare peak)
    poses: np.ndarray  # (P, n) [rad]

    def describe(self) -> str:
        pay = "the task's payload" if self.payload_kg is None else f"{self.payload_kg:g} kg"
        what = pay if "payload" in self.name.lower() else f"rated payload ({pay})"  # said once
        return (
            f"{self.name}: {what} at {len(self.poses)} poses, from rest at the "
            f"worst of +-{np.round(self.accel_rad_s2, 4).tolist()} rad/s^2"
        )


def rated_poses(robot, samples: int, seed: int) -> np.ndarray:
    """`samples` poses drawn uniformly within the model's joint limits (+-pi where it gives
    none), seeded."""
    rng = np.random.default_rng(seed)
    lims = [lim if lim is not None else (-np.pi, np.pi) for lim in robot.position_limits()]
    lo, hi = np.array([a for a, _ in lims]), np.array([b for _, b in lims])
    return lo + rng.random((samples, len(lims))) * (hi - lo)


def _read_rated(t: dict, where: str, robot) -> RatedPayload:
    check_keys(t, _RATED_KEYS, where)
    n = robot.n
    pay = t.get("payload_kg")
    pay = None if pay is None else number(pay, f"{where}.payload_kg", minimum=0.0)
    acc = t.get("accel_rad_s2")
    if acc is None:
        raise TaskError(f"{where}.accel_rad_s2: missing (the joints' acceleration limits)")
    acc = np.full(n, float(acc)) if isinstance(acc, int | float) else np.asarray(acc, float)
    if acc.shape != (n,) or not np.all(np.isfinite(acc)) or np.any(acc < 0) or np.any(acc > 1e4):
        raise TaskError(f"{where}.accel_rad_s2: expected one or {n} values from 0 to 1e4 rad/s^2")
    if ("poses" in t) == ("samples" in t):
        raise TaskError(f"{where}: give samples (poses drawn within the joint limits) or poses")
    if "poses" in t:
        poses = np.asarray(t["poses"], float) if isinstance(t["poses"], list) else None
        if poses is None or poses.ndim != 2 or poses.shape[1] != n or not len(poses):
            raise TaskError(f"{where}.poses: expected a list of poses of {n} joint values")
        if not np.all(np.isfinite(poses)):
            raise TaskError(f"{where}.poses: expected finite joint values")
    else:
        k = integer(t["samples"], f"{where}.samples", minimum=1)
        if k > MAX_SAMPLES:
            raise TaskError(f"{where}.samples: got {k}, expected at most {MAX_SAMPLES}")
        seed = integer(t.get("seed", 0), f"{where}.seed", minimum=0)
        poses = rated_poses(robot, k, seed)
    return RatedPayload(str(t.get("name") or where), pay, acc, poses)


def read_load_cases(data, n: int, has_motion: bool, robot=None) -> tuple:
    """Parse the task's [[load_case]] list (empty where it has none)."""
    if data is None:
        return ()
    if not isinstance(data, list):
        raise TaskError("load_case: expected [[load_case]] tables (a list)")
    out = []
    for k, item in enumerate(data):
        where = f"load_case[{k}]"
        t = table(item, where)
        if "name" in t and not string(t["name"], f"{where}.name").strip():  # (text: `name =
            raise TaskError(f"{where}.name: empty, expected the load case's name")  # 5` a slip)
        kind = t.get("kind")
        if kind not in KINDS:
            raise TaskError(f"{where}.kind: got {kind!r}, expected one of {', '.join(KINDS)}")
        if kind == "rated_payload":
            rated = _read_rated(t, where, robot)
            out.append(dataclasses.replace(rated, name=str(t.get("name") or f"load case {k + 1}")))
            continue
        check_keys(t, _KEYS, where)
        stop = number(t.get("stop_time_s"), f"{where}.stop_time_s", positive=True)
        if stop < 1e-4 or stop > 60:
            raise TaskError(f"{where}.stop_time_s: got {stop:g} s, expected 1e-4 to 60 s")
        pay = t.get("payload_kg")
        pay = None if pay is None else number(pay, f"{where}.payload_kg", minimum=0.0)
        scale = number(t.get("speed_scale", 1.0), f"{where}.speed_scale", positive=True,
                       maximum=100.0)  # fmt: skip
        count = t.get("count")
        count = None if count is None else integer(count, f"{where}.count", minimum=1)
        poses = speeds = None
        if ("poses" in t) != ("speed_rad_s" in t):
            raise TaskError(f"{where}: give poses and speed_rad_s together (or neither)")
        if "poses" in t:
            poses = np.asarray(t["poses"], float) if isinstance(t["poses"], list) else None
            if poses is None or poses.ndim != 2 or poses.shape[1] != n or not len(poses):
                raise TaskError(f"{where}.poses: expected a list of poses of {n} joint values")
            speeds = np.asarray(t["speed_rad_s"], float)
            if (speeds.shape != (n,) or not np.all(np.isfinite(speeds)) or np.any(speeds < 0)
                    or np.any(speeds > 1e3)):  # fmt: skip
                raise TaskError(f"{where}.speed_rad_s: expected {n} speeds from 0 to 1e3 rad/s")
            if not np.all(np.isfinite(poses)):
                raise TaskError(f"{where}.poses: expected finite joint values")
        elif not has_motion:
            raise TaskError(
                f"{where}: an emergency stop starts from the motion's samples; the task has no "
                "[motion]: give poses and speed_rad_s"
            )
        name = str(t.get("name") or f"load case {k + 1}")
        out.append(EmergencyStop(name, stop, pay, scale, count, poses, speeds))
    return tuple(out)
