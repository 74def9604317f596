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

import numpy as np

from .configuration import (
    Configuration,
    conditioning,
    operating_points,
    prepare_all,
    usable_torques_at,
)
from .envelope import Envelope
from .evaluation import ConfigurationResult, EvaluatedDrive, Evaluation
from .measures import EMPTY_FORCE_POLYTOPE, ForcePolytope, yoshikawa
from .requirements import Point, isotropic_measures, requirements_of
from .task import Task
from .units import round_off_to_zero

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
    from .errors import EmptyProjection, UnboundedProjection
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
    except UnboundedProjection:
        return {
            "volume": None,
            "isotropic": None,
            "peak": None,
            "dimension": D,
            "unbounded": True,
            "method": method,
        }
    except EmptyProjection:  # no force the joints can hold: an empty polytope, a result
        return {**EMPTY_FORCE_POLYTOPE, "method": method}
    # any other failure of the projection is an error, never an empty polytope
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


def exact_force_projections(task: Task) -> int:
    """The configurations at which the force polytope is projected exactly by LPs: those with an
    RVS, where the arm has more joints than the task components (its null space lowers the
    required joint speeds, M-27)."""
    if not task.has_rvs or task.robot.n <= len(task.space):
        return 0
    return sum(rvs_points(task, i) is not None for i in range(len(task.configurations)))


def projection_weight(dimension: int) -> int:
    """What one exact projection counts against [limits] force_projections, in 3-D ones: its
    support LPs grow with the polytope's facets, about 3 times a dimension more (a UR5's 3-D
    projection about 0.02 s, a Panda's 6-D one about 0.5 s)."""
    return 3 ** max(0, dimension - 3)


def check_force_work(task: Task, sets: int = 1, what: str = "") -> None:
    """Refuse, before any of it starts, more exact force projections than [limits] allows (a
    projection in D > 3 dimensions counted as `projection_weight(D)` 3-D ones)."""
    configs = exact_force_projections(task)
    if configs:
        D = len(task.space)
        weight = projection_weight(D)
        many = f"{sets} drive sets x " if sets > 1 else ""
        if weight > 1:
            why = (f"in 3-D ones: {what}{many}{configs:,} configurations of a redundant arm with "
                   f"an RVS, projected by LPs in {D}-D, each counting {weight}")  # fmt: skip
        else:
            why = (f"{what}{many}{configs:,} configurations of a redundant arm with an RVS, each "
                   "projected by LPs")  # fmt: skip
        task.limits.check("force_projections", configs * sets * weight, str(task.path), why)


def evaluate(task: Task, *, force: bool = True) -> Evaluation:
    """The result of `motorsel evaluate` (`Evaluation.to_dict()` is its JSON form). `force =
    False`: without the force polytope (and the RVS's required speeds), for what needs the
    drives' checks only (the search's answer)."""
    if force:
        check_force_work(task)
    joints = task.robot.joints
    drives = [task.drives[j] for j in joints]
    envelopes = [d.envelope for d in drives]
    masses = np.array([d.mass_kg for d in drives])
    margin = task.torque_margin
    cfgs = prepare_all(task)
    reqs = requirements_of(task.targets)
    for r in reqs:
        r.prepare(task, cfgs)
    with_rvs = [k for k, cfg in enumerate(cfgs) if cfg.rvs_speed is not None]
    usable: list = [None] * len(cfgs)  # (tau_U, fast) at the RVS, every drive's in one call
    if with_rvs:
        speeds = np.array([cfgs[k].rvs_speed for k in with_rvs])
        tau_all, fast_all = usable_torques_at(envelopes, speeds, margin)
        for row, k in enumerate(with_rvs):
            usable[k] = (tau_all[row], fast_all[row])
    ops = operating_points(cfgs, envelopes, masses, margin)
    held = [k for k, op in enumerate(ops) if op.holds.all()]
    tg = task.targets  # (the targets' measures as the search computes them)
    v_at, f_at = isotropic_measures(cfgs, ops, envelopes, margin, held,
                                    tg.velocity_isotropic is not None,
                                    tg.force_isotropic is not None, usable)  # fmt: skip
    out_cfgs = []
    for i, q in enumerate(task.configurations):
        cfg, op = cfgs[i], ops[i]
        b, tau_r, tau_max, holds, qdot = op.holding, op.required, op.available, op.holds, op.speed
        scale = float(np.max(np.abs(tau_max), initial=0.0))  # torques of round-off size: 0
        tau_r, b = round_off_to_zero(tau_r, scale), round_off_to_zero(b, scale)
        s = task.sample_index(i)
        entry: dict = {
            "q": q.tolist(),
            "motion_time_s": None if s is None else float(task.sample_times[s]),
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
        smallest, _, singular = conditioning(cfg)
        entry["smallest_singular_value"] = smallest
        entry["singular"] = singular
        vel = (
            cfg.velocity.measures(qdot)
            if holds.all()
            else {"volume": 0.0, "isotropic": 0.0, "peak": 0.0, "dimension": 0}
        )
        entry["velocity"] = vel
        if cfg.rvs_speed is not None and force:
            entry["speed_required_rad_s"] = cfg.rvs_speed.tolist()
            tau_u, fast_enough = usable[i]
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
        if reqs:  # the task's targets, checked as the search checks them
            pt = Point(task, i, cfg, op, envelopes, margin, v_at.get(i), f_at.get(i))
            entry["targets"] = [
                {"target": r.name, "short_by": by, "met": by == 0}
                for r in reqs
                for by in [r.shortfall(pt) if holds.all() else None]
            ]
        out_cfgs.append(ConfigurationResult.from_dict(entry))
    motion = None
    if task.motion is not None:
        from .motion import motion_checks

        motion = motion_checks(task)
    cases = ()
    if task.load_cases:
        from .load_cases import stop_checks

        order = [task.drives[j] for j in task.robot.joints]
        cases = tuple(stop_checks(task, order, case) for case in task.load_cases)
    return Evaluation(
        task=str(task.path),
        robot=task.robot.source,
        tip=task.robot.tip,
        joints=tuple(joints),
        space=tuple(task.space),
        payload_kg=task.payload_kg,
        drives={
            d.joint: EvaluatedDrive(
                d.drive_id,
                d.mode,
                d.mass_kg,
                float(d.envelope.max_torque),
                float(d.envelope.max_speed),
                tuple(tuple(v) for v in d.envelope.vertices.tolist()),
            )
            for d in drives
        },
        configurations=tuple(out_cfgs),
        targets=task.targets.given(margin),
        targets_met=all(c.feasible for c in out_cfgs)
        and all(t["met"] for c in out_cfgs for t in c.targets or ()),
        motion=motion,
        load_cases=cases,
    )
