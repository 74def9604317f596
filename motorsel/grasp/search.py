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
from ..search.candidates import VARIANT_TOLERANCE, Candidate, build_candidates, family_of
from ..search.dominance import undominated
from .lp import GraspLP
from .measures import tvmmp
from .model import grasp_matrices


@dataclass(frozen=True)
class GraspChoice:
    """One alternative: the drive at every joint, its objective, the TVMMP per configuration."""

    drive_id: str
    mass_kg: float  # per joint (one drive for all), else None
    objective: float
    tvmmp: tuple[float, ...]
    envelope_vertices: np.ndarray
    by_finger: dict | None = None  # finger -> (drive id, mass per joint, its joints' count)
    mass_total_kg: float | None = None
    envelopes: dict | None = None  # drive id -> envelope vertices, per finger's drive
    # what also meets the target but differs only by a variant (search.distinct = "variant") or
    # within the same families (= "family", the default): drive ids (one drive for all), or
    # {finger: drive ids}, each in the ranked set's place (one drive per finger)
    variants: list = field(default_factory=list)


@dataclass
class GraspSearchResult:
    target: float
    ranked: list[GraspChoice]
    candidates: int
    pruned: int
    checked: int
    lps: int
    rejected: Counter = field(default_factory=Counter)
    complete: bool = True  # False: the enumeration stopped at its limit (not proven)
    skipped: int = 0  # drive sets left out without an LP (inside one that failed)
    twins: int = 0  # drive sets left out as a ranked one's variants (or of its families)

    @property
    def feasible(self) -> bool:
        return bool(self.ranked)

    def to_dict(self, task) -> dict:
        return {
            "kind": "grasp-search",
            "task": str(task.path),
            "assign": task.assign,
            "distinct": task.distinct,
            "target_tvmmp": self.target,
            "lift_m": [c.lift_m for c in task.configurations],
            "candidates": self.candidates,
            "after_pruning": self.pruned,
            "checked": self.checked,
            "lps": self.lps,
            "rejected": dict(self.rejected),
            "complete": self.complete,
            "skipped_inside_failed": self.skipped,
            "skipped_as_variants": self.twins,
            "ranked": [
                {
                    "rank": k + 1,
                    "drive": c.drive_id,
                    "mass_per_joint_kg": c.mass_kg,
                    "mass_total_kg": c.mass_total_kg
                    if c.mass_total_kg is not None
                    else c.mass_kg * task.hand.n,
                    "objective": c.objective,
                    "tvmmp": list(c.tvmmp),
                    "min_tvmmp": min(c.tvmmp),
                    **(
                        {
                            "by_finger": {
                                f: {"drive": d, "mass_per_joint_kg": m, "joints": n}
                                for f, (d, m, n) in c.by_finger.items()
                            },
                        }
                        if c.by_finger
                        else {}
                    ),  # fmt: skip
                    "variants": c.variants,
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
        self.built: dict[int, GraspLP] = {}  # per configuration: its LP, its TVS changed in place

    def alphas(self, cand, *, stop_below: float | None) -> list[float] | None:
        """`cand`: one candidate for every joint, or a list of four-quadrant TVS per joint."""
        tvs = cand if isinstance(cand, list) else [four_quadrant(cand.envelope)] * self.task.hand.n
        out = [np.nan] * len(self.mats)
        for i in list(self.order):
            lp = self.built[i] = GraspLP.reuse(self.built.get(i), self.mats[i], tvs,
                                               self.task.refs[:1])  # fmt: skip
            r = tvmmp(self.mats[i], tvs, self.task.refs, self.task.rvds, lp=lp,
                      stop_below=stop_below)  # fmt: skip
            self.lps += r.lps
            out[i] = r.alpha
            if stop_below is not None and r.alpha < stop_below:
                self.order.remove(i)
                self.order.insert(0, i)  # the hardest configuration first next time
                return None
        return out


def candidates_for(task, catalog) -> tuple[list[Candidate], Counter]:
    from ..task import catalog_for

    catalog = catalog_for(task, catalog)  # with the task's [gear_efficiency]
    cands, rejected = build_candidates(catalog, task.joint_filter, task.objective, {})
    return cands, rejected


def search_grasp(task, catalog, *, top: int | None = None, prune: bool = True):
    """The `top` lightest drives (by the task's objective) with TVMMP >= target everywhere."""
    top = task.top if top is None else top
    cands, rejected = candidates_for(task, catalog)
    if prune:
        kept = list(undominated(cands))
    else:
        kept = list(cands)
    kept.sort(key=lambda c: (c.objective, c.mass_kg, c.id))
    if task.assign == "finger":
        return _by_finger(task, kept, top, len(cands), rejected)
    check = _Checker(task)
    same = _twins(task.distinct)
    ranked, ranked_cands, checked = [], [], 0
    for cand in kept:
        twin = next((r for r, c in zip(ranked, ranked_cands, strict=True) if same(cand, c)), None)
        if twin is not None and len(twin.variants) >= VARIANTS_LISTED:
            continue  # a lighter one of its families (or variants) is ranked, enough listed
        checked += 1
        alphas = check.alphas(cand, stop_below=task.tvmmp_target)
        if alphas is None:
            rejected["TVMMP below the target at some configuration"] += 1
            continue
        if twin is not None:  # one of its families (or a variant) is ranked already
            twin.variants.append(cand.id)
            continue
        ranked_cands.append(cand)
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


VARIANTS_LISTED = 12  # per ranked drive, at most (one drive for all)
VARIANTS_CHECKED = 6  # per finger of a ranked set, the closest checked (one drive per finger)
MAX_SETS = 20000  # drive sets taken from the enumeration at most (then: not proven)


def _inside(a, b) -> bool:
    """Candidate a's envelope lies inside candidate b's."""
    if a is b:
        return True
    ea, eb = a.envelope, b.envelope
    if ea.max_torque > eb.max_torque * (1 + 1e-12) or ea.max_speed > eb.max_speed * (1 + 1e-12):
        return False
    return bool(eb.contains(ea.vertices[:, 0], ea.vertices[:, 1]).all())


class _Covered:
    """Whether a drive set is covered by a failed one: at every finger its drive's envelope
    inside the failed set's (then it fails too: the TVMMP only grows with the envelopes). The
    failed sets as one array, tested finger by finger on the rows still covering, each pair of
    drives decided once (the sets an enumeration takes share their drives)."""

    def __init__(self, kept: list[Candidate], fingers: int):
        self.kept = kept
        self.T = np.array([c.envelope.max_torque for c in kept])
        self.W = np.array([c.envelope.max_speed for c in kept])
        self.failed = np.zeros((0, fingers), dtype=np.int64)
        self.count = 0
        self.pairs: dict[tuple[int, int], bool] = {}

    def add(self, combo: tuple[int, ...]) -> None:
        if self.count == len(self.failed):
            grown = np.zeros((max(64, 2 * len(self.failed)), self.failed.shape[1]), np.int64)
            grown[: self.count] = self.failed
            self.failed = grown
        self.failed[self.count] = combo
        self.count += 1

    def inside(self, a: int, bs: np.ndarray) -> np.ndarray:
        """Per b in `bs`: drive a's envelope inside drive b's (`_inside`)."""
        out = (self.T[a] <= self.T[bs] * (1 + 1e-12)) & (self.W[a] <= self.W[bs] * (1 + 1e-12))
        out[bs == a] = True
        for k in np.flatnonzero(out & (bs != a)):
            key = (a, int(bs[k]))
            if key not in self.pairs:
                self.pairs[key] = _inside(self.kept[a], self.kept[key[1]])
            out[k] = self.pairs[key]
        return out

    def __call__(self, combo: tuple[int, ...]) -> bool:
        rows = self.failed[: self.count]
        for f, a in enumerate(combo):
            if not len(rows):
                return False
            drives, back = np.unique(rows[:, f], return_inverse=True)
            rows = rows[self.inside(a, drives)[back]]
        return bool(len(rows))


def _twins(distinct: str):
    """Whether candidates a and b count as one for the ranking: of the same families (maker
    and series of motor and gearhead, distinct = "family") or variants of one size (another
    winding, brush or bearing option: the same mass and objective, max torque and speed
    within VARIANT_TOLERANCE, distinct = "variant")."""

    def variant(a, b) -> bool:
        if a is b:
            return True
        ea, eb = a.envelope, b.envelope
        return (
            a.mass_kg == b.mass_kg
            and a.objective == b.objective
            and abs(ea.max_torque - eb.max_torque) <= VARIANT_TOLERANCE * eb.max_torque
            and abs(ea.max_speed - eb.max_speed) <= VARIANT_TOLERANCE * eb.max_speed
        )

    def family(a, b) -> bool:
        return a is b or family_of(a) == family_of(b)

    return family if distinct == "family" else variant


def _by_finger(task, kept: list[Candidate], top: int, n_cands: int, rejected: Counter,
               screen: bool = True):  # fmt: skip
    """One drive per finger (`assign = "finger"`): the best-first enumeration of the module's
    docstring. `screen`: a drive set is first screened finger by finger (each drive with the
    other fingers at their best; False only for benchmarks/bench_grasp.py's baseline)."""
    import heapq

    from ..envelope import Envelope

    groups = task.hand.finger_groups()
    check = _Checker(task)
    n = task.hand.n
    empty = GraspSearchResult(task.tvmmp_target, [], n_cands, len(kept), 0, 0, rejected)
    if not kept:
        return empty
    tv = [four_quadrant(c.envelope) for c in kept]
    big = four_quadrant(
        Envelope.from_vertices(
            [[max(c.envelope.max_torque for c in kept), max(c.envelope.max_speed for c in kept)]]
        )
    )  # holds every candidate's envelope

    def tvs_of(picks: dict[int, object]) -> list:
        out = [big] * n
        for f, t in picks.items():
            for i in groups[f][1]:
                out[i] = t
        return out

    checked = 0
    first = []  # per finger: the first candidate that can work with the others at their best
    for f, (name, _) in enumerate(groups):
        k0 = None
        for k in range(len(kept)):
            checked += 1
            if check.alphas(tvs_of({f: tv[k]}), stop_below=task.tvmmp_target) is not None:
                k0 = k
                break
        if k0 is None:
            rejected[
                f"no drive at finger {name} meets the target even with the others at their best"
            ] += 1  # noqa: E501
            return GraspSearchResult(
                task.tvmmp_target, [], n_cands, len(kept), checked, check.lps, rejected
            )
        if k0:
            rejected[f"too weak at finger {name} whatever the other fingers have"] += k0
        first.append(k0)
    weight = [len(idx) for _, idx in groups]

    def cost(combo) -> float:
        return sum(w * kept[k].objective for w, k in zip(weight, combo, strict=True))

    # per finger and drive: whether it meets the target with the other fingers at their best,
    # decided when a drive set first asks (a drive that fails so fails in every set)
    alone: list[dict[int, bool]] = [{k0: True} for k0 in first]

    def can_work(f: int, k: int) -> bool:
        nonlocal checked
        if not screen:
            return True
        if k not in alone[f]:
            checked += 1
            ok = check.alphas(tvs_of({f: tv[k]}), stop_below=task.tvmmp_target) is not None
            alone[f][k] = ok
        return alone[f][k]

    start = tuple(first)
    heap = [(cost(start), start)]
    seen = {start}
    covered = _Covered(kept, len(groups))
    same = _twins(task.distinct)
    ranked, ranked_combos, taken, skipped, twins = [], [], 0, 0, 0
    complete = True
    while heap and len(ranked) < top:
        if taken >= MAX_SETS:
            complete = False
            break
        _, combo = heapq.heappop(heap)
        taken += 1
        for f in range(len(groups)):
            nxt = combo[:f] + (combo[f] + 1,) + combo[f + 1 :]
            if nxt[f] < len(kept) and nxt not in seen:
                seen.add(nxt)
                heapq.heappush(heap, (cost(nxt), nxt))
        twin = next((r for r, c in zip(ranked, ranked_combos, strict=True)
                     if all(same(kept[a], kept[b]) for a, b in zip(combo, c, strict=True))),
                    None)  # fmt: skip
        if twin is not None:  # a ranked set but for variants (or within its families)
            twins += 1
            continue
        if not all(can_work(f, k) for f, k in enumerate(combo)) or covered(combo):
            skipped += 1
            continue
        checked += 1
        alphas = check.alphas(
            tvs_of({f: tv[k] for f, k in enumerate(combo)}), stop_below=task.tvmmp_target
        )
        if alphas is None:
            covered.add(combo)
            continue
        by = {name: (kept[k].id, kept[k].mass_kg, len(idx))
              for (name, idx), k in zip(groups, combo, strict=True)}  # fmt: skip
        ranked_combos.append(combo)
        # per finger: the closest of its families (or variants) that meet the target in its
        # place, the other fingers as ranked
        variants = {}
        for f, (name, _) in enumerate(groups):
            k0 = kept[combo[f]]
            near = [k for k in range(len(kept)) if k != combo[f] and same(kept[k], k0)]
            near.sort(key=lambda k: abs(kept[k].envelope.max_torque / k0.envelope.max_torque - 1)
                      + abs(kept[k].envelope.max_speed / k0.envelope.max_speed - 1))  # fmt: skip
            ok = []
            for k in near[:VARIANTS_CHECKED]:
                if not can_work(f, k):
                    continue
                checked += 1
                trial = {g: tv[c] for g, c in enumerate(combo)} | {f: tv[k]}
                if check.alphas(tvs_of(trial), stop_below=task.tvmmp_target) is not None:
                    ok.append(kept[k].id)
            if ok:
                variants[name] = ok
        choice = GraspChoice(
            "; ".join(f"{name}: {d}" for name, (d, _, _) in by.items()),
            None,
            cost(combo),
            tuple(alphas),
            kept[combo[0]].envelope.vertices,
            by,
            float(sum(m * c for _, m, c in by.values())),
            {kept[k].id: kept[k].envelope.vertices for k in combo},
            variants,
        )
        ranked.append(choice)
    if covered.count:
        rejected["drive set with the TVMMP below the target at some configuration"] += (
            covered.count
        )
    r = GraspSearchResult(
        task.tvmmp_target, ranked, n_cands, len(kept), checked, check.lps, rejected, complete
    )
    r.skipped = skipped
    r.twins = twins
    return r
