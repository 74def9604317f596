"""The paper's Fig. 9 on examples/grasp-case2/task.toml: TVMMP along the lift for friction
coefficients 0.1..0.5 (weight 2 N) and for weights 0..3 N (mu = 0.3). Prints one row per case.

Run: .venv/bin/python examples/grasp-case2/sweep.py
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from motorsel.grasp.evaluate import evaluate_grasp
from motorsel.grasp.model import Contact
from motorsel.task.grasp import load_grasp_task

TASK = Path(__file__).with_name("task.toml")


def variant(task, *, mu: float, weight_N: float):
    """The task with every contact's mu and the REFS weight changed (the pose stays)."""
    configs = [
        dataclasses.replace(
            c,
            contacts=tuple(
                Contact(k.name, k.link, k.point_m, k.normal, mu, k.state, k.sliding)
                for k in c.contacts
            ),
        )
        for c in task.configurations
    ]
    refs = np.array([[0.0, 0.0, -weight_N, 0.0, 0.0, 0.0]])
    return dataclasses.replace(task, configurations=tuple(configs), refs=refs)


def curve(task) -> list[float]:
    return [r.tvmmp.alpha for r in evaluate_grasp(task)]


def main() -> int:
    task = load_grasp_task(TASK)
    lifts = [c.lift_m * 1e3 for c in task.configurations]
    print("lift [mm]       " + " ".join(f"{x:6.1f}" for x in lifts))
    for mu in (0.1, 0.2, 0.3, 0.4, 0.5):
        a = curve(variant(task, mu=mu, weight_N=2.0))
        print(f"mu = {mu:.1f}, mg = 2 " + " ".join(f"{x:6.3f}" for x in a))
    for mg in (0.0, 1.0, 2.0, 3.0):
        a = curve(variant(task, mu=0.3, weight_N=mg))
        print(f"mu = 0.3, mg = {mg:.0f} " + " ".join(f"{x:6.3f}" for x in a))
    return 0


if __name__ == "__main__":
    sys.exit(main())
