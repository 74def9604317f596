"""1. The grasp LPs: one HiGHS model per configuration, re-solved with changed bounds and
coefficients, against scipy.optimize.linprog with each LP built from scratch (the same
matrices, assembled anew every time). Same answers (checked), time ratio printed.
2. The per-finger search of examples/search-grasp/task-per-finger.toml at --top 10 (the whole
catalogue's 589 kept drives), with each drive set screened finger by finger (a drive that
fails with the other fingers at their best fails in every set) against the enumeration without
that screen. The same ranking (checked), time and LP ratios printed. About 2 minutes.

Run: .venv/bin/python benchmarks/bench_grasp.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import linprog

from motorsel.grasp.evaluate import joint_tvs
from motorsel.grasp.lp import GraspLP
from motorsel.grasp.measures import tvmmp
from motorsel.grasp.model import grasp_matrices
from motorsel.task.grasp import load_grasp_task

TASK = Path(__file__).resolve().parents[1] / "examples" / "grasp-case2" / "task.toml"


def reused(task, tvs) -> list[float]:
    out = []
    for c in task.configurations:
        m = grasp_matrices(task.hand, c.q, c.object_position_m, list(c.contacts), task.n_fric)
        out.append(tvmmp(m, tvs, task.refs, task.rvds).alpha)
    return out


def from_scratch(task, tvs) -> list[float]:
    out = []
    for c in task.configurations:
        m = grasp_matrices(task.hand, c.q, c.object_position_m, list(c.contacts), task.n_fric)
        best = np.inf
        for w in task.refs:
            for r in task.rvds:
                lp = GraspLP(m, tvs, w[None], None)  # the matrices assembled anew
                res = linprog(**lp.arrays(r), method="highs")
                best = min(best, res.x[lp.layout.alpha] if res.status == 0 else 0.0)
        out.append(best)
    return out


def timed(f, *a, repeat=3):
    best, val = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        val = f(*a)
        best = min(best, time.perf_counter() - t)
    return best, val


def main() -> int:
    task = load_grasp_task(TASK)
    tvs = joint_tvs(task)
    n_lp = len(task.configurations) * len(task.refs) * len(task.rvds)
    t_base, a_base = timed(from_scratch, task, tvs)
    t_new, a_new = timed(reused, task, tvs)
    diff = float(np.max(np.abs(np.array(a_base) - np.array(a_new))))
    print(f"grasp-case2: {len(task.configurations)} configurations, {n_lp} TVMMP LPs")
    print(f"  linprog, each LP built from scratch: {t_base * 1e3:8.1f} ms")
    print(f"  HiGHS, one model per configuration:  {t_new * 1e3:8.1f} ms")
    print(
        f"  ratio (baseline / ours): {t_base / t_new:.2f}x; largest difference in alpha {diff:.2e}"
    )
    ok = diff < 1e-6
    return 0 if per_finger() and ok else 1


def per_finger() -> bool:
    from collections import Counter

    from motorsel.catalog import load_catalog
    from motorsel.grasp import search as gs

    cat = load_catalog()
    task = load_grasp_task(TASK.parents[1] / "search-grasp" / "task-per-finger.toml", cat)
    cands, rejected = gs.candidates_for(task, cat)
    kept = sorted(gs.undominated(cands), key=lambda c: (c.objective, c.mass_kg, c.id))
    runs = {}
    for screen in (False, True):
        t = time.perf_counter()
        r = gs._by_finger(task, kept, 10, len(cands), Counter(rejected), screen=screen)
        runs[screen] = (time.perf_counter() - t, r)
    (t_base, base), (t_new, new) = runs[False], runs[True]
    same = [c.by_finger for c in base.ranked] == [c.by_finger for c in new.ranked]
    print(f"per-finger search, top 10, {len(kept)} kept drives:")
    print(f"  without the finger-by-finger screen: {t_base:6.1f} s, {base.lps} LPs")
    print(f"  with it:                             {t_new:6.1f} s, {new.lps} LPs")
    print(f"  ratio (baseline / ours): {t_base / t_new:.2f}x time, {base.lps / new.lps:.2f}x LPs; "
          f"the same ranking: {same}")  # fmt: skip
    return same


if __name__ == "__main__":
    sys.exit(main())
