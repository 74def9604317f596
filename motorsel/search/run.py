"""The search itself: prune, solve the MILP over lazily growing configuration sets, check
every answer exactly, rank the top-K by no-good cuts; and brute force, for tests."""

from __future__ import annotations

import dataclasses
import time
from collections import Counter

import numpy as np

from ..catalog import Catalog
from ..task import Task, search_settings
from ..task.search_settings import distinct_of
from . import coupled, slack
from .assess import assess
from .candidates import VARIANT_TOLERANCE, family_of
from .diagnosis import diagnose
from .milp import Milp
from .problem import Problem, make_problem, torque_bounds, update_mass_range
from .progress import Progress, quiet
from .prune import DOMINATED, Reuse, expand_held, prune, target_free_screens, unchecked_found
from .result import ChosenDrive, RankedSet, SearchResult


def search(
    task: Task,
    catalog: Catalog,
    *,
    top: int | None = None,
    progress: Progress = quiet,
    time_limit_s: float | None = None,
    threads: int | None = None,
    mass_cap: bool = True,
    reuse: Reuse | None = None,
) -> SearchResult:
    """The lightest (lowest-objective) drive set meeting the targets, and the next best.

    `mass_cap`: where the motion's torques depend on the drives' masses and the objective is
    mass, search first among the sets below a bound (`MASS_CAP` times the mass of a feasible
    set found quickly, `coupled.greedy`), which narrows the masses every joint may carry; the
    answer is exact where all `top` sets found lie below the bound, and is searched again
    without it where they do not.

    `reuse`: the candidates an earlier search of this task with other targets only screened
    (`prune.Reuse`: a front's levels), kept there for the next."""
    t0 = time.perf_counter()
    if task.motion is not None:  # (refused before any candidate is built)
        task.limits.check("search_samples", len(task.motion.times), f"{task.path}: motion",
                          "each checked for every candidate drive; sample it more coarsely "
                          "(sample_s), or evaluate given drives on it")  # fmt: skip
    objective, top_default, filters = search_settings(task)
    top = top or top_default
    targets = task.targets
    given = reuse.get(task, catalog) if reuse is not None else None
    p, rejected, counts = make_problem(task, catalog, objective=objective, filters=filters,
                                       targets=targets, progress=progress, given=given)  # fmt: skip
    progress("pruning candidates", None)
    if given is None:
        target_free_screens(p, rejected)
        if reuse is not None:
            reuse.keep(task, catalog, p, rejected, counts)
    bound = prune(p, rejected, cap=MASS_CAP if mass_cap and objective == "mass" else None,
                  incumbent=incumbent, screened=True)
    counts["after_pruning"] = [len(cs) for cs in p.cands]
    if bound is not None:
        counts["mass_bound_kg"] = bound
    settings = {
        "objective": objective,
        "top": top,
        "targets": targets.to_dict(task.torque_margin),
        "joints": {j: filters[j].to_dict() for j in task.robot.joints},
        "configurations": len(task.configurations),
        "distinct": distinct_of(task),
        # the supply voltage each joint's envelopes assume: the task's, else each motor's own
        "supply": {
            j: (f"{filters[j].voltage_V:g} V" if filters[j].voltage_V else "the motor's nominal")
            for j in task.robot.joints
        },
    }
    if task.supply is not None:  # [supply]: the bus and the controllers
        settings["bus"] = task.supply.to_dict()
    def result(optimal: bool, ranking: list, diag: list[str], stats: dict) -> SearchResult:
        stats = {**counts, **stats, "time_s": time.perf_counter() - t0}
        rej = {j: dict(rejected[i]) for i, j in enumerate(task.robot.joints)}
        return SearchResult(
            optimal,
            bool(ranking),
            tuple(ranking),
            rej,
            tuple(diag),
            settings,
            stats,
            str(task.path),
            tuple(task.robot.joints),
        )

    if any(not cs for cs in p.cands):
        return result(True, [], diagnose(p), {})
    milp = Milp(p, threads)
    st = Lazy(p, milp)
    ranking = []
    status = "optimal"
    # where the drives' masses couple a motion (large MILPs): each solve starts from a set that
    # passes every check (the quick one for rank 1, a neighbour of the last rank for the next)
    start = _incumbent_positions(p) if p.coupled else None
    while len(ranking) < top:
        status, choice, a = st.best(
            time_limit_s,
            lambda r: progress(
                f"MILP round {r}: {len(st.active)} of {len(p.cfgs)} configurations active, "
                f"{len(ranking)} of {top} found",
                None,
            ),
            start,
        )
        if choice is None:
            break
        groups = _variants(p, choice, distinct_of(task))
        ranking.append(_entry(p, choice, a, len(ranking) + 1, [ok for ok, _ in groups]))
        st.rank_cuts.append(len(st.cuts))
        st.cuts.append([[ci, *cut] for (_, cut), ci in zip(groups, choice, strict=True)])
        if p.coupled and len(ranking) < top:
            start = _neighbour(p, choice, st.cuts)
    if bound is not None and (
        len(ranking) < top or max(e.objective for e in ranking) > bound * (1 + 1e-12)
    ):  # an answer might lie above the bound: search again without it
        progress("searching again without the mass bound", None)
        again = search(task, catalog, top=top, progress=progress, time_limit_s=time_limit_s,
                       threads=threads, mass_cap=False, reuse=reuse)  # fmt: skip
        again.stats["mass_bound_kg"] = f"{bound:.6g} (too tight for {top} sets: not used)"
        again.stats["time_s"] = time.perf_counter() - t0
        return again
    progress("done", 1.0)
    for i, back in enumerate(st.returned):  # candidates again: no longer out
        if back:
            rejected[i][DOMINATED] -= back
            if not rejected[i][DOMINATED]:
                del rejected[i][DOMINATED]
    counts["after_pruning"] = [len(cs) for cs in p.cands]
    feasible = bool(ranking)
    optimal = status in ("optimal", "infeasible") and (feasible or status == "infeasible")
    diag = [] if feasible else diagnose(p)
    stats = {"rounds": st.rounds, "active_configurations": len(st.active), "solver_status": status}
    if st.tolerance_cuts:
        stats["tolerance_cuts"] = st.tolerance_cuts
    if p.held is not None:  # drives that carried others' masses (`slack`), brought back
        stats["mass_carried_expansions"] = st.expansions
    if p.task.motion is not None:
        stats["motion_cuts"] = st.motion_cuts
    if p.coupled:
        stats["motion_points"] = len(st.points)
    return result(optimal, ranking, diag, stats)


class Lazy:
    """The MILP's lazily grown parts: the active configurations, the motion's points with rows
    (`coupled`), the cuts; `best` solves until an answer passes every exact check."""

    def __init__(self, p: Problem, milp: Milp):
        self.p, self.milp = p, milp
        self.active = _initial_active(p)
        self.points = []  # (joint, point of the motion)
        if p.coupled:
            self.points = coupled.initial_points(p, milp.terms)
        self.cuts: list = []
        self.rank_cuts: list[int] = []  # which of the cuts are a ranked set's (`search`)
        self.start = None  # the solver's start (`best`)
        self.rounds = self.motion_cuts = self.tolerance_cuts = self.expansions = 0
        self.returned = [0] * p.n  # per joint: drives dominated in the pruning, brought back

    def best(self, time_limit_s, round_done=lambda r: None, start: list[int] | None = None):
        """(solver status, the best assignment not cut that passes every exact check or None,
        its exact assessment). `start`: an assignment that passes every exact check and no cut
        excludes, for the solver to start from (it stays feasible as rows are added)."""
        p, every = self.p, range(self.p.n)
        self.start = start  # (dropped where drives come back: `_expand`)
        while True:
            self.rounds += 1
            status, choice = self.milp.solve(self.active, self.cuts, time_limit_s, self.points,
                                             self.start)  # fmt: skip
            round_done(self.rounds)
            if choice is None:
                return status, None, None
            a = assess(p, choice)
            carried = [i for i in every if self.milp.slack_values[i] > slack.TOL_KG
                       and p.held[i] is not None and p.held[i].u[choice[i]] > 0]  # (else noise)
            if carried:  # a chosen drive carries another's mass: not a real set (`slack`)
                if a.feasible:  # the real one meets the MILP's bound: the optimum
                    return status, choice, a
                self._expand(choice, carried)
                continue
            at_cfgs = [v for v in a.violations if v.config is not None]
            worst = _worst_violations(at_cfgs, self.active)
            if worst:
                self.active = sorted(set(self.active) | set(worst))
                continue
            failing = a.motion_failing
            for i, need in a.bearing_failing.items():  # every drive there rated
                self._expand(choice, range(i + 1, p.n))  # (the masses beyond i load it)
                self.cuts.append(coupled.bearing_cut(p, choice, i, need))  # below it, too
            if failing and p.coupled:  # a point's row where it is missing, else a no-good
                new = []
                for i in failing:
                    s, by = coupled.worst_point(p, self.milp.terms, choice, i)
                    if by > 0 and (i, s) not in self.points:
                        new.append((i, s))
                if new:
                    self.points = sorted(set(self.points) | set(new))
                else:
                    for i in failing:
                        loads = every if p.task.load_cases else {
                            i, *(int(k) for k in p.coupled_loads().loaded_by(i))}
                        self._expand(choice, loads)
                        self.cuts.append(coupled.no_good(p, choice, i))
                    self.motion_cuts += len(failing)
                continue
            if failing:  # fails the motion or a load case: not this set again
                self._expand(choice, every)
                self.cuts.append([[ci] for ci in choice])
                self.motion_cuts += 1
                continue
            if not a.feasible:
                # violated only at configurations the MILP already holds: the solver's
                # tolerances accepted what the exact check does not; not this set again
                self._expand(choice, every)
                self.cuts.append([[ci] for ci in choice])
                self.tolerance_cuts += 1
                continue
            return status, choice, a

    def _expand(self, choice: list[int], joints) -> None:
        """Bring back, at these joints, the drives the chosen one carries the mass of
        (`prune.expand_held`), before a cut that depends on the masses (or where the MILP's
        answer carries one): the MILP is built again, without the start (whose carried mass
        may no longer be allowed)."""
        p = self.p
        if p.held is None:
            return
        grown = False
        for i in joints:
            h = p.held[i]
            if h is not None and h.u[choice[i]] > 0:
                back = expand_held(p, i, choice[i])
                self.returned[i] += len(back)
                for r in self.rank_cuts:  # a ranked set's cut excluded the sets the chosen
                    cut = self.cuts[r][i]  # drive carried; the drives back stay excluded
                    if choice[i] in cut:  # with it (ranks after the first: undominated sets)
                        cut.extend(int(k) for k in back)
                grown = True
        if grown:
            update_mass_range(p)
            self.milp = Milp(p, self.milp.threads)
            self.start = None
            self.expansions += 1


def _cut(choice: list[int], cuts: list) -> bool:
    """Some no-good cut excludes this assignment (every joint it names in its list)."""
    return any(all(not cis or c in cis for c, cis in zip(choice, cut, strict=True))
               for cut in cuts)  # fmt: skip


def _neighbour(p: Problem, choice: list[int], cuts: list, per_joint: int = 3) -> list[int] | None:
    """A start for the next rank: the lightest of the sets that differ from `choice` at one
    joint, by one of the next `per_joint` candidates there in order of the objective that no cut
    excludes, and pass every exact check; None if none does."""
    best, best_cost = None, np.inf
    base = sum(float(p.cands[i].objective[c]) for i, c in enumerate(choice))
    for i, ci in enumerate(choice):
        cs = p.cands[i]
        order = np.argsort(cs.objective, kind="stable")
        order = order[cs.objective[order] >= cs.objective[ci]]
        tried = 0
        for c in order:
            if c == ci:
                continue
            trial = [*choice[:i], int(c), *choice[i + 1 :]]
            cost = base - float(cs.objective[ci]) + float(cs.objective[c])
            if cost >= best_cost or tried >= per_joint:
                break
            if _cut(trial, cuts):
                continue
            tried += 1
            if assess(p, trial).feasible:
                best, best_cost = trial, cost
                break
    return best


def _initial_active(p: Problem) -> list[int]:
    """Start with the configurations hardest for the strongest drives and for the lightest, and
    those where each joint's torque can be largest."""
    strongest = [int(np.argmax(cs.T * cs.W)) for cs in p.cands]
    lightest = [int(np.argmin(cs.objective)) for cs in p.cands]
    picks = set()
    for choice in (strongest, lightest):  # the hardest for the strongest and the lightest
        a = assess(p, choice)
        for values in (a.velocity_isotropic, a.force_isotropic):
            if values:
                picks.add(int(np.argmin(values)))
    hi = np.array([torque_bounds(p, cfg)[1] for cfg in p.cfgs])  # (configurations, joints)
    picks.update(int(k) for k in np.argmax(hi, axis=0))
    return sorted(picks)


def _worst_violations(violations, active, limit: int = 4) -> list[int]:
    ks = {}
    for v in violations:
        if v.config not in active:
            ks[v.config] = max(ks.get(v.config, 0.0), v.by)
    return [k for k, _ in sorted(ks.items(), key=lambda kv: -kv[1])[:limit]]


MASS_CAP = 1.2  # the mass bound of a coupled motion search, times a quick feasible set's mass

VARIANTS_CHECKED = 12  # per joint, at most (the closest)


def _variants(p: Problem, choice: list[int], distinct: str = "family") -> list[list[int]]:
    """Per joint, the candidates that are variants of the chosen one and meet every target when
    put in its place (the other joints as chosen); the next ranks then differ by more than a
    variant. distinct = "variant": another winding, bearing or brush option of the same size
    (the same mass and objective, max torque and speed within 2 %). distinct = "family": any
    drive of the same motor and gearhead families (maker and series, or the part number where
    the series is unknown), whatever its ratio or winding."""
    out = []
    for i, ci in enumerate(choice):
        cs = p.cands[i]
        if distinct == "family":
            keys = [family_of(cs[k]) for k in range(len(cs))]
            same = np.array([k == keys[ci] for k in keys])
        else:
            same = (
                (np.abs(cs.mass - cs.mass[ci]) <= 1e-12)
                & (
                    np.abs(cs.objective - cs.objective[ci])
                    <= 1e-12 * max(1.0, abs(cs.objective[ci]))
                )
                & (np.abs(cs.T - cs.T[ci]) <= VARIANT_TOLERANCE * cs.T[ci])
                & (np.abs(cs.W - cs.W[ci]) <= VARIANT_TOLERANCE * cs.W[ci])
            )
        same[ci] = False
        near = np.flatnonzero(same)
        gap = np.abs(cs.T[near] / cs.T[ci] - 1) + np.abs(cs.W[near] / cs.W[ci] - 1)
        ok = []
        for k in near[np.argsort(gap, kind="stable")][:VARIANTS_CHECKED]:  # the closest first
            trial = list(choice)
            trial[i] = int(k)
            if assess(p, trial).feasible:
                ok.append(int(k))
        if distinct == "family":  # cut the whole family, list the closest that work
            out.append((ok, [int(k) for k in near]))
        else:
            out.append((ok, ok))
    return out


def _entry(
    p: Problem, choice: list[int], a: dict, rank: int, groups: list[list[int]] | None = None
) -> RankedSet:
    joints = p.task.robot.joints
    drives = {}
    for j, i, ci in zip(joints, range(p.n), choice, strict=True):
        c = p.cands[i][ci]
        d = c.drive
        unchecked = ()
        checked = p.task.motion is not None or p.task.load_cases
        if checked and p.filters[i].unchecked == "allow":
            found = unchecked_found(p, i, p.cands[i].take([ci]))
            unchecked = tuple(why for why, mask in found.items() if mask[0])
        drives[j] = ChosenDrive(
            drive=c.id,
            mass_kg=c.mass_kg,
            objective=c.objective,
            max_torque_Nm=c.T,
            max_speed_rad_s=c.W,
            parts=tuple(q.summary() for q in d.parts) if d else (),
            not_checked=unchecked,
        )
    tg = p.targets
    v_min = a.min_velocity_isotropic if tg.velocity_isotropic is not None else None
    f_min = a.min_force_isotropic if tg.force_isotropic is not None else None
    return RankedSet(
        rank=rank,
        objective=a.objective,
        total_mass_kg=a.mass_kg,
        drives=drives,
        min_velocity_isotropic=v_min,
        min_force_isotropic=f_min,
        margins={
            "velocity_isotropic": None if v_min is None else v_min - tg.velocity_isotropic,
            "force_isotropic": None if f_min is None else f_min - tg.force_isotropic,
        },
        velocity_isotropic=a.velocity_isotropic,
        force_isotropic=a.force_isotropic,
        variants={
            j: tuple(p.cands[i][k].id for k in ks)
            for j, (i, ks) in zip(joints, enumerate(groups or []), strict=False)
            if ks
        },
    )


def _incumbent_positions(p: Problem) -> list[int] | None:
    """The quick feasible set the pruning found (`Problem.incumbent`) as positions in the pruned
    candidates: each drive, or where dominance took it out, one of the same mass whose envelope
    holds its own; None where there is none, or where that set fails the exact check."""
    if p.incumbent is None:
        return None
    out, carried = [], np.zeros(p.n)
    for i, (cs, (drive, mass, T, W)) in enumerate(zip(p.cands, p.incumbent, strict=True)):
        ids = cs.ids
        if drive in ids:
            out.append(ids.index(drive))
            continue
        h = p.held[i] if p.held is not None else None
        at = h.locate(drive) if h is not None else None
        if at is not None:  # taken out by a drive that carries its mass (`slack`)
            out.append(at[0])
            carried[i] = at[1]
            continue
        near = np.flatnonzero((cs.mass == mass) & (cs.T >= T * (1 - 1e-12))
                              & (cs.W >= W * (1 - 1e-12)))  # fmt: skip
        if not len(near):
            return None
        out.append(int(near[0]))
    if carried.any():  # the MILP's point of the quick set (its masses, stronger drives)
        return out, carried
    return out if assess(p, out).feasible else None


def incumbent(p: Problem, time_limit_s: float | None = 20.0) -> list[int] | None:
    """A feasible assignment to bound a coupled search by (the mass cap of `prune`):
    `coupled.greedy`'s, else the best one over a few candidates per joint (`coupled.ladder`:
    the MILP with every exact check, on a copy of the problem), mapped back to the full
    candidate sets; None if neither finds one."""
    quick = coupled.greedy(p)
    if quick is not None:
        return quick
    picks = [coupled.ladder(cs) for cs in p.cands]
    sub = dataclasses.replace(p, cands=[cs.take(k) for cs, k in zip(p.cands, picks, strict=True)],
                              held=None)
    update_mass_range(sub)
    coupled.screen(sub, [Counter() for _ in sub.cands])  # over these candidates' masses
    if not all(len(cs) for cs in sub.cands):
        return None
    status, choice, _ = Lazy(sub, Milp(sub)).best(time_limit_s)
    if choice is None:
        return None
    out = []
    for cs, full, c in zip(sub.cands, p.cands, choice, strict=True):
        out.append(full.ids.index(cs.ids[c]))  # the same drive in the full set
    return out
