"""Evaluate a robot with given drives along a task: everything the manipulator paper defines.

Per configuration (docs/method.md sections 2-4):
- holding torque b = g_m + sum_k m_k G_k - J_p^T m_p g (links, drives' own masses, payload; M-7)
- required torque with the REFS (M-19..M-24): tau_r,i = max_v |b_i - (J^T f_v)_i| + ||(J^T L)_i||,
  the REFS being the Minkowski sum of the polytope conv{f_v} and the ellipsoid {L u : |u| <= 1}
- usable speed qdot_U,i = xi_i(tau_r,i) (M-8); a drive that cannot hold tau_r is reported
- TVMP (M-9) and its measures in the weighted task space M J (closed forms, measures.py)
- with an RVS: required joint speeds qdot_r (pseudo-inverse, M-27/M-28 with k_q = 0), usable
  torques tau_U,i = xi^-1(qdot_r,i), force polytope (M-34) and its measures
- the classic (Yoshikawa) ellipsoid and measure; the null-space dimension (M-5)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .envelope import Envelope
from .measures import ForcePolytope, VelocityPolytope, yoshikawa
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


RVS_POLYGON = 64  # sides of the polygon circumscribing a flat RVS ellipsoid


def rvs_points(task: Task, i: int) -> np.ndarray | None:
    """Points whose convex hull contains the RVS at configuration i: its vertices, plus (Minkowski)
    a polygon circumscribing its ellipsoid when that is at most 2-D; None for a fuller ellipsoid.
    Required speeds from these points are on the safe side and converge as RVS_POLYGON grows."""
    D = len(task.space)
    pts = task.rvs_vertices[i] if task.rvs_vertices is not None else np.zeros((1, D))
    if task.rvs_generators is not None:
        U, sv, _ = np.linalg.svd(task.rvs_generators[i], full_matrices=False)
        r = int(np.sum(sv > 1e-12 * max(1.0, sv.max())))
        if r > 2:
            return None
        if r == 1:
            ring = np.array([[1.0], [-1.0]]) * sv[0] * U[:, 0][None, :]
        else:
            a = 2 * np.pi * np.arange(RVS_POLYGON) / RVS_POLYGON
            R = 1.0 / np.cos(np.pi / RVS_POLYGON)
            ring = R * (np.c_[np.cos(a), np.sin(a)] * sv[:2]) @ U[:, :2].T
        pts = (pts[:, None, :] + ring[None, :, :]).reshape(-1, D)
    return pts


def null_space_force(
    cfg: Configuration, envelopes: list[Envelope], b: np.ndarray, margin: float, points: np.ndarray
) -> dict:
    """The force polytope of a redundant arm as the paper builds it (M-27, M-33, M-34): for every
    RVS point r_v some joint velocity J^+ r_v + E k_v with |.| <= qdot_r, usable torques within
    each drive's envelope at qdot_r, and |b + a . f^| <= tau_U; projected onto f^ exactly (LPs)."""
    from .errors import MotorselError
    from .projection import project

    J = cfg.J
    D, n = J.shape
    Jp = np.linalg.pinv(J)
    _, sv, Vt = np.linalg.svd(J)
    rank = int(np.sum(sv > 1e-10 * max(1.0, sv.max())))
    E = Vt[rank:].T  # null-space basis (n x r)
    r = E.shape[1]
    V = len(points)
    nv = D + 2 * n + V * r  # f, tau_U, qdot_r, k_v
    rows, rhs = [], []

    def row():
        return np.zeros(nv)

    tau0, w0, k0 = D, D + n, D + 2 * n
    for v, rv in enumerate(points):
        qv = Jp @ rv
        for s in (1.0, -1.0):  # s (J^+ r_v + E k_v) <= qdot_r
            for i in range(n):
                x = row()
                x[k0 + v * r : k0 + (v + 1) * r] = s * E[i]
                x[w0 + i] = -1.0
                rows.append(x)
                rhs.append(-s * qv[i])
    for i, env in enumerate(envelopes):
        for (at, aw), bb, name in zip(env.A, env.b, env.bound_names, strict=True):
            if name.endswith(">= 0"):
                continue
            x = row()  # (tau_U / (1 - margin), qdot_r) in the envelope
            x[tau0 + i] = at / (1 - margin)
            x[w0 + i] = aw
            rows.append(x)
            rhs.append(bb)
        for col in (tau0 + i, w0 + i):
            x = row()
            x[col] = -1.0
            rows.append(x)
            rhs.append(0.0)
        for s in (1.0, -1.0):  # s (b_i + a_i . f) <= tau_U,i
            x = row()
            x[:D] = s * cfg.force_A[i]
            x[tau0 + i] = -1.0
            rows.append(x)
            rhs.append(-s * b[i])
    method = f"null space (M-27), RVS as {V} points"
    try:
        P = project(np.array(rows), np.array(rhs), D)
    except MotorselError as e:
        if "unbounded" in str(e):
            return {
                "volume": None,
                "isotropic": None,
                "peak": None,
                "dimension": D,
                "unbounded": True,
                "method": method,
            }
        return {
            "volume": 0.0,
            "isotropic": 0.0,
            "peak": 0.0,
            "dimension": -1,
            "empty": True,
            "method": method,
        }
    out = {
        "volume": P.volume(),
        "isotropic": P.inradius_at_origin(),
        "peak": P.peak(),
        "dimension": P.dimension,
        "method": method,
        "lps": P.lps,
    }
    if P.dimension < D:
        out["volume_in_hull"] = None
    return out


def holding_torque(cfg: Configuration, drive_mass_kg: np.ndarray) -> np.ndarray:
    """b: torque to hold the configuration without external force (rows: assignments)."""
    m = np.atleast_2d(drive_mass_kg)
    return cfg.base_torque[None, :] + m @ cfg.per_kg.T


def required_torque(cfg: Configuration, drive_mass_kg: np.ndarray) -> np.ndarray:
    """tau_r (M-21, M-24) for one or many drive-mass vectors (K, n) -> (K, n)."""
    b = holding_torque(cfg, drive_mass_kg)
    worst = np.abs(b[:, None, :] + cfg.refs_torque[None, :, :]).max(axis=1)
    return worst + cfg.refs_ellipsoid[None, :]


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


def usable_torques(
    drives: Sequence[SpeedTorque], speeds: np.ndarray, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """tau_U,i = (1 - margin) xi_i^-1(qdot_r,i) (M-25) and whether each drive reaches its speed
    at all (tau_U = 0 where not)."""
    t = np.array([float(d.torque_at(w)) for d, w in zip(drives, speeds, strict=True)])
    fast = np.isfinite(t)
    return np.where(fast, t, 0.0) * (1 - margin), fast


def evaluate(task: Task) -> dict:
    """The result of `motorsel evaluate` as a JSON-ready dict."""
    joints = task.robot.joints
    drives = [task.drives[j] for j in joints]
    envelopes = [d.envelope for d in drives]
    masses = np.array([d.mass_kg for d in drives])
    margin = task.torque_margin
    out_cfgs = []
    for i, q in enumerate(task.configurations):
        cfg = prepare(task, i)
        op = operating_point(cfg, envelopes, masses, margin)
        b, tau_r, tau_max, holds, qdot = op.holding, op.required, op.available, op.holds, op.speed
        entry: dict = {
            "q": q.tolist(),
            "tip_position_m": cfg.kin.tip_position.tolist(),
            "torque_required_Nm": tau_r.tolist(),
            "torque_holding_Nm": b.tolist(),
            "torque_available_Nm": tau_max.tolist(),
            "speed_usable_rad_s": qdot.tolist(),
            "feasible": bool(holds.all()),
            "infeasible_joints": [
                {
                    "joint": j,
                    "torque_required_Nm": float(t),
                    "torque_available_Nm": float(a),
                    "shortfall_Nm": float(t - a),
                }
                for j, t, a, ok in zip(joints, tau_r, tau_max, holds, strict=True)
                if not ok
            ],
            "null_space_dimension": int(task.robot.n - np.linalg.matrix_rank(cfg.J)),
            "yoshikawa": yoshikawa(cfg.velocity.MJ),
        }
        vel = (
            cfg.velocity.measures(qdot)
            if holds.all()
            else {"volume": 0.0, "isotropic": 0.0, "peak": 0.0, "dimension": 0}
        )
        entry["velocity"] = vel
        if cfg.rvs_speed is not None:
            entry["speed_required_rad_s"] = cfg.rvs_speed.tolist()
            tau_u, fast_enough = usable_torques(envelopes, cfg.rvs_speed, margin)
            entry["torque_usable_Nm"] = tau_u.tolist()
            points = rvs_points(task, i)
            exact = (
                entry["null_space_dimension"] > 0
                and points is not None
                and all(isinstance(d.envelope, Envelope) for d in drives)
            )
            if exact:  # redundant arm: the null space lowers the required joint speeds (M-27)
                fm = null_space_force(
                    cfg,
                    [d.envelope for d in drives],
                    b,
                    margin,
                    points,
                )
            elif fast_enough.all():
                fp = ForcePolytope(cfg.force_A, b, tau_u)
                fm = fp.measures()
                fm.pop("vertices", None)
                fm["method"] = (
                    "closed form"
                    if entry["null_space_dimension"] == 0
                    else "pseudo-inverse joint speeds (k_q = 0)"
                )
            else:
                slow = [j for j, ok in zip(joints, fast_enough, strict=True) if not ok]
                fm = {
                    "volume": 0.0,
                    "isotropic": 0.0,
                    "peak": 0.0,
                    "dimension": 0,
                    "too_slow_joints": slow,
                }
            entry["force"] = fm
        out_cfgs.append(entry)
    return {
        "task": str(task.path),
        "robot": task.robot.source,
        "tip": task.robot.tip,
        "joints": joints,
        "space": task.space,
        "payload_kg": task.payload_kg,
        "drives": {
            d.joint: {
                "drive": d.drive_id,
                "mode": d.mode,
                "mass_kg": d.mass_kg,
                "max_torque_Nm": d.envelope.max_torque,
                "max_speed_rad_s": d.envelope.max_speed,
                "vertices": d.envelope.vertices.tolist(),
            }
            for d in drives
        },
        "configurations": out_cfgs,
    }
