"""The search problem: candidates and the drive-independent quantities of every
configuration, and the bounds both the pruning and the MILP use."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ..catalog import Catalog
from ..configuration import Configuration, prepare_all
from ..errors import TaskError
from ..requirements import Requirement, requirements_of
from ..task import JointFilter, Targets, Task, catalog_for
from .candidates import CandidateSet, build_candidates
from .progress import Progress, quiet


@dataclass
class Problem:
    """Everything the search needs, drive-independent parts computed once per configuration."""

    task: Task
    targets: Targets
    cfgs: list[Configuration]
    cands: list[CandidateSet]
    margin: float
    mass_lo: np.ndarray  # (n,) lightest candidate per joint
    mass_hi: np.ndarray
    requirements: list[Requirement] = field(default_factory=list)
    filters: list[JointFilter] = field(default_factory=list)  # per joint
    catalog: Catalog | None = None
    objective: str = "mass"
    _motion_loads: tuple | None = None
    _coupled: object | None = None
    _loads_by_masses: dict = field(default_factory=dict)
    # a feasible set found quickly, if any: per joint (drive id, mass, max torque, max speed)
    incumbent: list[tuple[str, float, float, float]] | None = None
    # per joint, the drives the dominance filter took out for one that carries their mass
    # (`slack.Held`; None: none), set by the pruning's last step
    held: list | None = None
    # the most the drives of a set may weigh together [kg] where the search is bounded by mass
    # (`coupled.mass_cap`; None: no bound): the masses' ranges are cut by it
    mass_budget: float | None = None

    @property
    def coupled(self) -> bool:
        """A motion with the drives' masses in the model (`coupled`): its torques depend on the
        drives chosen."""
        return self.task.motion is not None and bool(self.task.drive_masses)

    def coupled_loads(self):
        """`motion.MassLoads` of the task's motion (computed once)."""
        if self._coupled is None:
            from ..motion import mass_loads

            self._coupled = mass_loads(self.task)
        return self._coupled

    def motion_loads(self) -> tuple | None:
        """The task's motion loads (`motion.motion_loads`), the same for every assignment where
        the drives' masses are in the model, computed once; None where the drives' masses
        count (then they depend on the assignment: `coupled_loads`)."""
        if self.task.drive_masses:
            return None
        if self._motion_loads is None:
            from ..motion import motion_loads

            self._motion_loads = motion_loads(self.task, None)
        return self._motion_loads

    def motion_loads_for(self, masses: np.ndarray) -> tuple:
        """`motion.motion_loads` with these drive masses [kg] (the task's own where they do not
        count), computed once per set of masses: the ranks' variants and the cuts' neighbours
        carry the masses of a set already checked."""
        if not self.task.drive_masses:
            return self.motion_loads()
        from ..motion import motion_loads

        key = tuple(float(m) for m in masses)
        if key not in self._loads_by_masses:
            if len(self._loads_by_masses) >= 256:  # (bounded: a long search checks many sets)
                self._loads_by_masses.pop(next(iter(self._loads_by_masses)))
            self._loads_by_masses[key] = motion_loads(self.task, np.asarray(key))
        return self._loads_by_masses[key]

    @property
    def n(self) -> int:
        return len(self.cands)


def torque_bounds(p: Problem, cfg: Configuration) -> tuple[np.ndarray, np.ndarray]:
    """Interval bounds of tau_r per joint over every drive-mass choice (masses in [lo, hi])."""
    G = cfg.per_kg  # (n, n)
    mid = cfg.base_torque + G @ ((p.mass_lo + p.mass_hi) / 2)
    rad = np.abs(G) @ ((p.mass_hi - p.mass_lo) / 2)
    lo_b, hi_b = mid - rad, mid + rad  # bounds of b_i
    # tau_r = max_v |b + refs_v| + ell
    lo = np.zeros(p.n)
    hi = np.zeros(p.n)
    for r in cfg.refs_torque:
        a, bb = lo_b + r, hi_b + r
        lo = np.maximum(lo, np.where((a <= 0) & (bb >= 0), 0.0, np.minimum(np.abs(a), np.abs(bb))))
        hi = np.maximum(hi, np.maximum(np.abs(a), np.abs(bb)))
    return lo + cfg.refs_ellipsoid, hi + cfg.refs_ellipsoid


def available_torque(cs: CandidateSet, speeds: np.ndarray, motor_side: bool = False,
                     reach: tuple[float, float] = (1e-9, 1e-9)) -> np.ndarray:  # fmt: skip
    """(K, P): every candidate's largest |torque| at each |speed| (-inf beyond its reach, with
    `reach` = (relative, absolute) slack on the speed limit: the exact check's by default);
    `motor_side`: of its motor side alone (the output-equivalent i eta tau_m, without the
    gearhead's torque limit, which holds the joint torque)."""
    w = np.abs(np.asarray(speeds, float))[None, :]
    T, W = (cs.T_motor if motor_side else cs.T)[:, None], cs.W[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        line = np.where(cs.alpha[:, None] > 0, (cs.beta[:, None] - w) / cs.alpha[:, None], np.inf)
    A = np.minimum(T, line)
    for k in np.flatnonzero(cs.n_edges > 1):
        t = np.asarray(cs[int(k)].bounds.torque_at(w[0]), float)
        A[k] = np.where(np.isfinite(t), t, -np.inf)
    return np.where(w <= W * (1 + reach[0]) + reach[1], A, -np.inf)


def torques_at_speed(cs: CandidateSet, speed: float) -> np.ndarray:
    """xi^-1 of every candidate at one joint speed (-inf where the speed is out of reach, the
    MILP's slack on the limit)."""
    return available_torque(cs, np.array([speed]), reach=(1e-12, 0.0))[:, 0]


def update_mass_range(p: Problem) -> None:
    """The range of the mass each joint's drive may have: over its candidates, and up to the
    most a candidate may carry for the drives it took out (`slack`)."""
    p.mass_lo = np.array([cs.mass.min() if len(cs) else 0.0 for cs in p.cands])
    p.mass_hi = np.array([cs.mass.max() if len(cs) else 0.0 for cs in p.cands])
    for i, h in enumerate(p.held or ()):
        if h is not None and len(p.cands[i]):
            if len(h.u) != len(p.cands[i]):
                raise RuntimeError("a joint's candidates changed without their held drives")
            p.mass_hi[i] = max(p.mass_hi[i], float((p.cands[i].mass + h.u).max()))


def make_problem(
    task: Task,
    catalog: Catalog,
    *,
    objective: str,
    filters: dict[str, JointFilter],
    targets: Targets,
    progress: Progress = quiet,
    given: tuple | None = None,
) -> tuple[Problem, list[Counter], dict]:
    """The problem of `task`; `given`: its candidates, what was rejected and the counts, from
    an earlier search of the same task (`prune.Reuse`), instead of building them."""
    catalog = catalog_for(task, catalog)  # with the task's [gear_efficiency]
    cands, rejected = [], []
    if given is not None:
        cands, rejected, counts = given
        return _problem(task, catalog, objective, filters, targets, cands), rejected, counts
    cache: dict = {}
    for j in task.robot.joints:

        def bar(done: int, total: int, j=j) -> None:
            progress(f"candidates for {j}", done / total if total else 1.0)

        try:
            cs, rej = build_candidates(catalog, filters[j], objective, cache, bar)
        except TaskError as e:
            raise TaskError(
                f"{task.path}: {str(e).replace('candidates', f'candidates for joint {j}', 1)}"
            ) from None
        cands.append(cs)
        rejected.append(rej)
    counts: dict = {"candidates": [len(cs) for cs in cands]}
    unknown = {j: cs.kept_unknown for j, cs in zip(task.robot.joints, cands, strict=True)}
    unknown = {j: {k: n for k, n in u.items() if n} for j, u in unknown.items()}
    if any(unknown.values()):
        counts["kept_unknown"] = {j: u for j, u in unknown.items() if u}
    return _problem(task, catalog, objective, filters, targets, cands), rejected, counts


def _problem(task, catalog, objective, filters, targets, cands) -> Problem:
    cfgs = prepare_all(task)
    reqs = requirements_of(targets)
    for r in reqs:
        r.prepare(task, cfgs)
    n = len(cands)
    p = Problem(
        task, targets, cfgs, cands, task.torque_margin, np.zeros(n), np.zeros(n), reqs,
        [filters[j] for j in task.robot.joints], catalog, objective,
    )  # fmt: skip
    update_mass_range(p)
    return p
