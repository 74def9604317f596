"""The independent references the tests (and the benchmarks) compare the searches with: every
assignment of a small problem enumerated and checked exactly, no pruning, no MILP, no early
stop. Test code, not part of motorsel: the searches must never depend on it."""

from __future__ import annotations

import itertools

from motorsel.envelope import four_quadrant
from motorsel.grasp.search import _Checker
from motorsel.search.assess import assess


def brute_force(p) -> list[tuple[float, list[int]]]:
    """Every assignment of a search problem (`search.make_problem`) evaluated exactly
    (`search.assess`, the search's own exact check); the feasible ones, by objective."""
    out = []
    for choice in itertools.product(*[range(len(cs)) for cs in p.cands]):
        a = assess(p, list(choice))
        if a["feasible"]:
            out.append((a["objective"], list(choice)))
    return sorted(out)


def brute_force_fingers(task, cands) -> list[tuple[float, tuple[str, ...], float]]:
    """Every assignment of one candidate per finger of a grasp task: (objective over all
    joints, drive per finger, smallest TVMMP), sorted."""
    groups = task.hand.finger_groups()
    check = _Checker(task)
    tv = [four_quadrant(c.envelope) for c in cands]
    out = []
    for combo in itertools.product(range(len(cands)), repeat=len(groups)):
        tvs = [None] * task.hand.n
        for (_, idx), k in zip(groups, combo, strict=True):
            for i in idx:
                tvs[i] = tv[k]
        a = check.alphas(tvs, stop_below=None)
        obj = sum(len(idx) * cands[k].objective for (_, idx), k in zip(groups, combo, strict=True))
        out.append((obj, tuple(cands[k].id for k in combo), float(min(a))))
    return sorted(out)


def brute_force_grasp(task, cands) -> list[tuple[str, float, float]]:
    """Every candidate's smallest TVMMP over a grasp task's configurations, one drive for all
    joints: (id, objective, min alpha)."""
    check = _Checker(task)
    out = []
    for c in cands:
        a = check.alphas(c, stop_below=None)
        out.append((c.id, c.objective, float(min(a))))
    return out
