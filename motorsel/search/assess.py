"""The exact check of one drive assignment at every configuration."""

from __future__ import annotations

import numpy as np

from ..evaluate import operating_point, usable_torques
from ..measures import ForcePolytope, facet_normals
from .problem import TOL, Problem


def assess(p: Problem, choice: list[int]) -> dict:
    """Exact evaluation of one assignment (candidate index per joint) at every configuration."""
    cands = [p.cands[i][c] for i, c in enumerate(choice)]
    masses = np.array([c.mass_kg for c in cands])
    tg = p.targets
    v_iso, f_iso = [], []
    violations: list[tuple[int, str, float]] = []  # (config, what, by how much)
    for k, cfg in enumerate(p.cfgs):
        op = operating_point(cfg, cands, masses, p.margin, rel_tol=TOL, abs_tol=1e-12)
        if not op.holds.all():
            i = int(np.argmax(op.required - op.available))
            short = float(op.required[i] - op.available[i])
            violations.append((k, f"torque at {p.task.robot.joints[i]}", short))
            v_iso.append(0.0)
            f_iso.append(0.0)
            continue
        qd = op.speed
        iso = float(cfg.velocity.isotropic(qd)[0])
        v_iso.append(iso)
        if tg.velocity_isotropic is not None and iso < tg.velocity_isotropic * (1 - TOL) - 1e-12:
            violations.append((k, "velocity_isotropic", tg.velocity_isotropic - iso))
        h = cfg.velocity.H @ qd
        if tg.rvs_generable:
            need = rvs_support(p, k)
            if np.any(h < need * (1 - TOL) - 1e-12):
                violations.append((k, "rvs_generable", float(np.max(need - h))))
        for d, smin in tg.peak_speed:
            sp = float(np.abs(d @ cfg.velocity.MJ) @ qd)
            if sp < smin * (1 - TOL) - 1e-12:
                violations.append((k, "peak_speed", smin - sp))
        if cfg.rvs_speed is not None:
            tau_u, fast = usable_torques(cands, cfg.rvs_speed, p.margin)
            fp = ForcePolytope(cfg.force_A, op.holding, tau_u)
            fi = fp.isotropic(rel_tol=TOL, abs_tol=1e-12) if fast.all() else 0.0
            f_iso.append(fi)
            if tg.force_isotropic is not None and fi < tg.force_isotropic * (1 - TOL) - 1e-12:
                violations.append((k, "force_isotropic", tg.force_isotropic - fi))
    return {
        "objective": float(sum(c.objective for c in cands)),
        "mass_kg": float(masses.sum()),
        "min_velocity_isotropic": float(min(v_iso)) if v_iso else None,
        "min_force_isotropic": float(min(f_iso)) if f_iso else None,
        "velocity_isotropic": v_iso,
        "force_isotropic": f_iso,
        "violations": violations,
        "feasible": not violations,
    }


def rvs_support(p: Problem, k: int) -> np.ndarray:
    """|n_T . M r| maximised over the RVS, per facet normal of configuration k (the rows of H)."""
    task, cfg = p.task, p.cfgs[k]
    N = facet_normals(cfg.velocity.MJ)
    need = np.zeros(len(N))
    M = task.M[k]
    if task.rvs_vertices is not None:
        need += np.abs(N @ M @ task.rvs_vertices[k].T).max(axis=1)
    if task.rvs_generators is not None:
        need += np.linalg.norm(N @ M @ task.rvs_generators[k], axis=1)
    return need
