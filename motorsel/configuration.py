"""One configuration of a task: the drive-independent quantities (Jacobian, gravity and payload
torques, torque per kg of drive, REFS and RVS in joint space, the TVMP's structure), and the
operating point of a set of drives there (docs/method.md section 2): the torque each must hold and
the speed it has left. `evaluate` and the requirements both build on it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .measures import VelocityPolytope
from .robot import Kinematics
from .task import Task


@dataclass(frozen=True)
class Configuration:
    """The drive-independent quantities of one configuration, in the task's components."""

    kin: Kinematics
    J: np.ndarray  # (D, n) selected rows of the tip Jacobian
    base_torque: np.ndarray  # (n,) links + payload
    per_kg: np.ndarray  # (n, n) holding torque per kg of drive at each joint
    refs_torque: np.ndarray  # (V, n): -(J^T f_v) for each REFS vertex (V = 1, zeros, if none)
    refs_ellipsoid: np.ndarray  # (n,) ||(J^T L)_i|| (zeros if none)
    velocity: VelocityPolytope
    rvs_speed: np.ndarray | None  # (n,) required joint speeds (None if no RVS)
    force_A: np.ndarray  # (n, D) -J^T M_f^-1


def prepare(task: Task, i: int) -> Configuration:
    """The drive-independent quantities at the task's configuration i."""
    q = task.configurations[i]
    kin = task.robot.kinematics(q)
    J = kin.J[task.rows]
    D, n = J.shape
    base = kin.gravity_torque + task.payload_kg * kin.payload_torque
    per_kg = kin.joint_mass_torque if task.drive_masses else np.zeros((n, n))
    s = task.sample_index(i)
    if s is not None:  # a sample of the motion: the torque it needs there, not statics
        base = task.sample_torque[s]
        per_kg = task.sample_per_kg[s] if task.drive_masses else np.zeros((n, n))
    refs = -(task.refs_vertices[i] @ J) if task.refs_vertices is not None else np.zeros((1, n))
    ell = (
        np.linalg.norm(J.T @ task.refs_generators[i], axis=1)
        if task.refs_generators is not None
        else np.zeros(n)
    )
    rvs = None
    if task.has_rvs:
        Jp = np.linalg.pinv(J)
        rvs = np.zeros(n)
        if task.rvs_vertices is not None:
            rvs = rvs + np.abs(task.rvs_vertices[i] @ Jp.T).max(axis=0)
        if task.rvs_generators is not None:
            rvs = rvs + np.linalg.norm(Jp @ task.rvs_generators[i], axis=1)
    vp = VelocityPolytope.at(task.M[i] @ J)
    return Configuration(
        kin, J, base, per_kg, refs, ell, vp, rvs, -(J.T @ np.linalg.inv(task.M_f[i]))
    )


_PREPARED: list = []  # the last task's configurations: [(its inputs, [Configuration])]


def _prepare_inputs(task: Task) -> tuple:
    """Everything `prepare` reads from a task. Arrays and the robot are compared by identity:
    a task copied with other drives or targets (`dataclasses.replace`) shares them."""
    return (
        task.robot, task.rows, task.configurations, task.refs_vertices, task.refs_generators,
        task.rvs_vertices, task.rvs_generators, task.M, task.M_f, task.sample_torque,
        task.sample_per_kg, task.n_static, task.payload_kg, task.drive_masses,
    )  # fmt: skip


def prepare_all(task: Task) -> list[Configuration]:
    """`prepare` at every configuration of the task. The last task's list is kept, so that a
    search and the evaluation of its answer (the same task with the drives found) prepare the
    configurations once; the list is shared, its entries frozen."""
    inputs = _prepare_inputs(task)
    if _PREPARED:
        last, cfgs = _PREPARED[0]
        if len(last) == len(inputs) and all(
            a is b or (isinstance(a, (float, int, bool)) and a == b)
            for a, b in zip(last, inputs, strict=True)
        ):
            return cfgs
    cfgs = [prepare(task, i) for i in range(len(task.configurations))]
    _PREPARED[:] = [(inputs, cfgs)]
    return cfgs


class SpeedTorque(Protocol):
    """What a drive's envelope answers (an `Envelope`, a `ConstantPowerEnvelope`, a search
    candidate): its max torque [N*m], the speed left at a torque, the torque left at a speed."""

    max_torque: float

    def speed_at(self, torque: float) -> float: ...

    def torque_at(self, speed: float) -> float: ...


@dataclass(frozen=True)
class OperatingPoint:
    """What the drives face at one configuration (per joint, SI units): the holding torque b, the
    required torque tau_r (M-21, M-24), the torque available ((1 - margin) x max torque), whether
    each drive holds, and the usable speed qdot_U = xi(tau_r) (M-8; 0 where it does not hold)."""

    holding: np.ndarray
    required: np.ndarray
    available: np.ndarray
    holds: np.ndarray
    speed: np.ndarray


def operating_point(
    cfg: Configuration,
    drives: Sequence[SpeedTorque],
    masses: np.ndarray,
    margin: float,
    *,
    rel_tol: float = 1e-12,
    abs_tol: float = 0.0,
) -> OperatingPoint:
    """The operating point of every joint's drive at one configuration; a drive holds where
    tau_r <= available (1 + rel_tol) + abs_tol."""
    b = holding_torque(cfg, masses)[0]
    tau_r = required_torque(cfg, masses)[0]
    max_t = np.array([d.max_torque for d in drives])
    available = max_t * (1 - margin)
    holds = tau_r <= available * (1 + rel_tol) + abs_tol
    speed = np.array(
        [
            float(d.speed_at(min(t, m))) if ok else 0.0
            for d, t, m, ok in zip(drives, tau_r, max_t, holds, strict=True)
        ]
    )
    return OperatingPoint(b, tau_r, available, holds, speed)


def operating_points(
    cfgs: Sequence[Configuration],
    drives: Sequence[SpeedTorque],
    masses: np.ndarray,
    margin: float,
    *,
    rel_tol: float = 1e-12,
    abs_tol: float = 0.0,
) -> list[OperatingPoint]:
    """`operating_point` at many configurations, each drive's speeds in one call where it has
    `speeds_at` (search candidates): the same numbers."""
    b = np.array([holding_torque(cfg, masses)[0] for cfg in cfgs]).reshape(len(cfgs), -1)
    tau_r = np.array([required_torque(cfg, masses)[0] for cfg in cfgs]).reshape(len(cfgs), -1)
    max_t = np.array([d.max_torque for d in drives])
    available = max_t * (1 - margin)
    holds = tau_r <= available * (1 + rel_tol) + abs_tol
    speed = np.zeros_like(tau_r)
    for i, d in enumerate(drives):
        on = np.flatnonzero(holds[:, i])
        if not len(on):
            continue
        t = np.minimum(tau_r[on, i], max_t[i])
        many = getattr(d, "speeds_at", None)
        speed[on, i] = many(t) if many else [float(d.speed_at(x)) for x in t]
    return [OperatingPoint(b[k], tau_r[k], available, holds[k], speed[k]) for k in range(len(cfgs))]


def usable_torques(
    drives: Sequence[SpeedTorque], speeds: np.ndarray, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """tau_U,i = (1 - margin) xi_i^-1(qdot_r,i) (M-25) and whether each drive reaches its speed
    at all (tau_U = 0 where not)."""
    t = np.array([float(d.torque_at(w)) for d, w in zip(drives, speeds, strict=True)])
    fast = np.isfinite(t)
    return np.where(fast, t, 0.0) * (1 - margin), fast


def usable_torques_at(
    drives: Sequence[SpeedTorque], speeds: np.ndarray, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """`usable_torques` at many configurations at once (speeds (K, n) -> (K, n), (K, n)), each
    drive's torques in one call of its envelope's vectorised `torque_at` where it has one (the
    same arithmetic, element by element)."""
    speeds = np.asarray(speeds, float).reshape(-1, len(drives))
    t = np.empty_like(speeds)
    for i, d in enumerate(drives):
        many = getattr(d, "torques_at", None)
        if many is not None:
            t[:, i] = many(speeds[:, i])
        else:
            t[:, i] = [float(d.torque_at(w)) for w in speeds[:, i]]
    fast = np.isfinite(t)
    return np.where(fast, t, 0.0) * (1 - margin), fast


def holding_torque(cfg: Configuration, drive_mass_kg: np.ndarray) -> np.ndarray:
    """b: torque to hold the configuration without external force (rows: assignments)."""
    m = np.atleast_2d(drive_mass_kg)
    return cfg.base_torque[None, :] + m @ cfg.per_kg.T


def required_torque(cfg: Configuration, drive_mass_kg: np.ndarray) -> np.ndarray:
    """tau_r (M-21, M-24) for one or many drive-mass vectors (K, n) -> (K, n)."""
    b = holding_torque(cfg, drive_mass_kg)
    worst = np.abs(b[:, None, :] + cfg.refs_torque[None, :, :]).max(axis=1)
    return worst + cfg.refs_ellipsoid[None, :]


SINGULAR_RATIO = (
    1e-3  # smallest / largest singular value of M J below which a pose is near-singular
)


def conditioning(cfg: Configuration) -> tuple[float, float, bool]:
    """(smallest, largest) singular value of the weighted task Jacobian M J at a configuration,
    and whether it is singular or nearly so: rank below the task space's dimension, or the
    smallest below SINGULAR_RATIO times the largest. There the tip cannot move (or hardly) in
    some direction, so no isotropic speed target can be met, whatever the drives."""
    MJ = cfg.velocity.MJ
    sv = np.linalg.svd(MJ, compute_uv=False)
    k = MJ.shape[0]
    smallest = float(sv[k - 1]) if len(sv) >= k else 0.0
    largest = float(sv[0]) if len(sv) else 0.0
    return smallest, largest, bool(smallest <= SINGULAR_RATIO * max(largest, 1e-300))
