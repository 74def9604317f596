"""Why no drive set works: per joint and target, the best the candidates can do."""

from __future__ import annotations

import numpy as np

from ..configuration import conditioning
from .assess import assess
from .problem import Problem, torque_bounds


def diagnose(p: Problem) -> list[str]:
    """Why no drive set works: per joint and target, the best the candidates can do."""
    joints = p.task.robot.joints
    out = []
    for i, cs in enumerate(p.cands):
        if not cs:
            out.append(f"joint {joints[i]}: no candidate is left (see the rejection counts)")
    if out:
        # how far the strongest candidate misses the torque, with the lightest drives elsewhere
        return out + torque_misses(p)
    for k, cfg in enumerate(p.cfgs):
        smallest, largest, singular = conditioning(cfg)
        if singular:
            out.append(
                f"configuration {k} is singular or nearly (smallest singular value of the task "
                f"Jacobian {smallest:.3g}, largest {largest:.3g}): the tip can hardly move in "
                "some direction there, whatever the drives"
            )
    best = [int(np.argmax(cs.W)) for cs in p.cands]
    strongest = [int(np.argmax(cs.T)) for cs in p.cands]
    for name, choice in (("the fastest", best), ("the strongest", strongest)):
        a = assess(p, choice)
        for k, what, by in a["violations"][:5]:
            if k < 0:
                out.append(
                    f"{what} fails with {name} candidates at every joint (peak or RMS torque "
                    f"{100 * by:.3g} % above the drive's rating, or a speed out of reach)"
                )
                continue
            out.append(
                f"{what} fails at configuration {k} with {name} candidates at every joint "
                f"(misses by {by:.4g} {_unit(p, what)})"
            )
    if not out:
        out.append(
            "no combination meets every target at every configuration together (each "
            "target alone can be met)"
        )
    return out


def _unit(p: Problem, what: str) -> str:
    """The unit of a shortfall: N*m for a torque, N for a force, the task space's speed unit."""
    if what.startswith("torque"):
        return "N*m"
    if what.startswith("force"):
        return "N"
    return p.task.speed_unit


def torque_misses(p: Problem) -> list[str]:
    out = []
    joints = p.task.robot.joints
    lo = np.array([torque_bounds(p, cfg)[0] for cfg in p.cfgs])  # (configurations, joints)
    for i in range(p.n):
        k = int(np.argmax(lo[:, i]))
        need = lo[k, i] if lo[k, i] > 1e-9 else 0.0  # not a rounding residue of 0
        out.append(f"joint {joints[i]}: needs at least {need:.4g} N*m at configuration {k}")
    return out
