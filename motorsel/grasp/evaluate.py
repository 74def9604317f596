"""Evaluate a grasp task with given drives: at every configuration (the lift's steps), the
TVMMP (G-29) and, where asked, the TVMP (G-25/G-30) with its dimension and volume."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..envelope import FourQuadrantTVS, four_quadrant
from ..errors import EnvelopeError, InfeasibleError, TaskError
from ..lp import solve
from .measures import TVMMP, TVMP, tvmmp, tvmp
from .model import grasp_matrices


@dataclass(frozen=True)
class GraspResult:
    """One configuration's answers."""

    lift_m: float
    q: np.ndarray
    object_position_m: np.ndarray
    tvmmp: TVMMP | None
    tvmp: TVMP | None

    @property
    def feasible(self) -> bool:
        if self.tvmmp is not None:
            return self.tvmmp.feasible
        return self.tvmp is not None and self.tvmp.feasible

    def to_dict(self, space: list[str]) -> dict:
        """The result as JSON values; no -0.0 among them (a record shows 0 where it is 0)."""
        g: dict = {"feasible": self.feasible}
        if self.tvmmp is not None:
            t = self.tvmmp
            g["tvmmp"] = _plain(t.alpha)
            g["alphas"] = [[None if np.isnan(a) else a for a in row] for row in _plain(t.alphas)]
            g["binding"] = (
                None if t.binding is None else {"refs": t.binding[0], "rvds": t.binding[1]}
            )
            if t.unbalanced:
                g["unbalanced_refs"] = list(t.unbalanced)
        if self.tvmp is not None:
            p = self.tvmp.projection
            g["space"] = space
            g["dimension"] = None if p is None else p.dimension
            g["volume"] = None if p is None else _plain(p.volume())
            g["hull_volume"] = None if p is None else _plain(p.hull_volume())
            g["vertices"] = None if p is None else _plain(p.vertices)
            g["hull_basis"] = None if p is None else _plain(p.basis.T)
            if p is not None and p.notes:  # where qhull needed help (projection.convex_hull)
                g["notes"] = list(p.notes)
        return {
            "lift_m": _plain(self.lift_m),
            "q": _plain(self.q),
            "object_position_m": _plain(self.object_position_m),
            "grasp": g,
        }


def _plain(x):
    """A number or array as JSON values with -0.0 made 0.0 (-0.0 + 0.0 is +0.0; nan and inf
    stay)."""
    return (np.asarray(x, float) + 0.0).tolist()


def joint_tvs(task, envelopes=None) -> list[FourQuadrantTVS]:
    """The (G-2) constraints of every finger joint from its drive (or from `envelopes`)."""
    out = []
    for j in task.hand.joints:
        env = task.drives[j].envelope if envelopes is None else envelopes[j]
        try:
            out.append(four_quadrant(env))
        except EnvelopeError as e:
            raise TaskError(f"drives.{j}: {e}") from None
    return out


def evaluate_grasp(task, tvs: list[FourQuadrantTVS] | None = None, *, with_tvmp=None):
    """Every configuration of `task` with its drives (or the given TVS)."""
    tvs = joint_tvs(task) if tvs is None else tvs
    with_tvmp = task.with_tvmp if with_tvmp is None else with_tvmp
    out = []
    for cfg in task.configurations:
        mats = grasp_matrices(
            task.hand, cfg.q, cfg.object_position_m, list(cfg.contacts), task.n_fric
        )
        a = tvmmp(mats, tvs, task.refs, task.rvds) if task.rvds is not None else None
        p = tvmp(mats, tvs, task.refs, task.components, task.cone) if with_tvmp else None
        if (a is not None and not a.feasible) or (p is not None and not p.feasible):
            check_balance(task, mats, len(out))
        out.append(GraspResult(cfg.lift_m, cfg.q, cfg.object_position_m, a, p))
    return out


def can_balance(mats, w) -> bool:
    """Whether contact forces within the (linearised) friction cones balance the wrench w at
    all, whatever the joint torques (G-19, G-23)."""
    n = mats.n_force
    res = solve(
        np.zeros(n),
        A_ub=mats.friction if len(mats.friction) else None,
        b_ub=np.zeros(len(mats.friction)),
        A_eq=mats.W,
        b_eq=-np.asarray(w, float),
        lower=np.where(mats.nonneg, 0.0, -np.inf),
    )
    return res.ok


def check_balance(task, mats, index: int) -> None:
    """Raise for a REFS vertex no contact forces can balance: bad input, not a drive's limit."""
    for k, w in enumerate(task.refs):
        if not can_balance(mats, w):
            raise InfeasibleError(
                f"{task.path}: grasp.refs_N[{k}]: the contacts cannot balance the wrench "
                f"{np.round(w, 6).tolist()} at configuration {index} with any joint torques "
                "(no contact forces inside the friction cones do); add contacts, friction or "
                "change the REFS"
            )
