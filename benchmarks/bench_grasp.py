"""The grasp LPs: one HiGHS model per configuration, re-solved with changed bounds and
coefficients, against scipy.optimize.linprog with each LP built from scratch (the same
matrices, assembled anew every time). Same answers (checked), time ratio printed.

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
    return 0 if diff < 1e-6 else 1


if __name__ == "__main__":
    sys.exit(main())
