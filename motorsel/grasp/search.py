"""The lightest finger drives meeting a TVMMP target at every grasp configuration.

With one drive for every joint (`assign = "same"`, as the paper's hand), the search is exact
and needs no MILP: a drive whose envelope contains another's can only raise every alpha_kl (its
LP's feasible set grows), and the drives' masses do not load the fingers (a hand's drives sit
in the palm or forearm; the finger links' masses are given). So the candidates, Pareto-pruned
(no lighter drive with an envelope at least as large), are tried in order of the objective; the
first that meets the target everywhere is the optimum and the next ones the alternatives. Each
candidate's check stops at its first failing configuration, and the configuration that failed
last is tried first.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ..envelope import four_quadrant
from ..search.candidates import Candidate, build_candidates
from ..search.prune import _dominance_arrays, undominated_indices
from .measures import tvmmp
from .model import grasp_matrices


@dataclass(frozen=True)
class GraspChoice:
    """One alternative: the drive at every joint, its objective, the TVMMP per configuration."""

    drive_id: str
    mass_kg: float
    objective: float
    tvmmp: tuple[float, ...]
    envelope_vertices: np.ndarray


@dataclass
class GraspSearchResult:
    target: float
    ranked: list[GraspChoice]
    candidates: int
    pruned: int
    checked: int
    lps: int
    rejected: Counter = field(default_factory=Counter)

    @property
    def feasible(self) -> bool:
        return bool(self.ranked)

    def to_dict(self, task) -> dict:
        return {
            "kind": "grasp-search",
            "task": str(task.path),
            "assign": task.assign,
            "target_tvmmp": self.target,
            "lift_m": [c.lift_m for c in task.configurations],
            "candidates": self.candidates,
            "after_pruning": self.pruned,
            "checked": self.checked,
            "lps": self.lps,
            "rejected": dict(self.rejected),
            "ranked": [
                {
                    "rank": k + 1,
                    "drive": c.drive_id,
                    "mass_per_joint_kg": c.mass_kg,
                    "mass_total_kg": c.mass_kg * task.hand.n,
                    "objective": c.objective,
                    "tvmmp": list(c.tvmmp),
                    "min_tvmmp": min(c.tvmmp),
                }
                for k, c in enumerate(self.ranked)
            ],
        }


class _Checker:
    """TVMMP of one drive at every configuration, stopping at the first below the target."""

    def __init__(self, task):
        self.task = task
        self.mats = [
            grasp_matrices(task.hand, c.q, c.object_position_m, list(c.contacts), task.n_fric)
            for c in task.configurations
        ]
        self.order = list(range(len(self.mats)))
        self.lps = 0

    def alphas(self, cand: Candidate, *, stop_below: float | None) -> list[float] | None:
        tvs = [four_quadrant(cand.envelope)] * self.task.hand.n
        out = [np.nan] * len(self.mats)
        for i in list(self.order):
            r = tvmmp(self.mats[i], tvs, self.task.refs, self.task.rvds, self.task.cone)
            self.lps += r.lps
            out[i] = r.alpha
            if stop_below is not None and r.alpha < stop_below:
                self.order.remove(i)
                self.order.insert(0, i)  # the hardest configuration first next time
                return None
        return out


def candidates_for(task, catalog) -> tuple[list[Candidate], Counter]:
    cands, rejected = build_candidates(catalog, task.joint_filter, task.objective, {})
    return cands, rejected


def search_grasp(task, catalog, *, top: int | None = None, prune: bool = True):
    """The `top` lightest drives (by the task's objective) with TVMMP >= target everywhere."""
    top = task.top if top is None else top
    cands, rejected = candidates_for(task, catalog)
    if prune:
        order, other, arrays = _dominance_arrays(cands)
        kept = list(cands.take(np.concatenate([order[undominated_indices(*arrays)], other])))
    else:
        kept = list(cands)
    kept.sort(key=lambda c: (c.objective, c.mass_kg, c.id))
    check = _Checker(task)
    ranked, checked = [], 0
    for cand in kept:
        checked += 1
        alphas = check.alphas(cand, stop_below=task.tvmmp_target)
        if alphas is None:
            rejected["TVMMP below the target at some configuration"] += 1
            continue
        ranked.append(
            GraspChoice(
                cand.id, cand.mass_kg, cand.objective, tuple(alphas), cand.envelope.vertices
            )
        )
        if len(ranked) >= top:
            break
    return GraspSearchResult(
        task.tvmmp_target, ranked, len(cands), len(kept), checked, check.lps, rejected
    )


def brute_force_grasp(task, cands: list[Candidate]) -> list[tuple[str, float, float]]:
    """Every candidate's smallest TVMMP over the configurations, no pruning and no early stop
    (for tests): (id, objective, min alpha)."""
    check = _Checker(task)
    out = []
    for c in cands:
        a = check.alphas(c, stop_below=None)
        out.append((c.id, c.objective, float(min(a))))
    return out
