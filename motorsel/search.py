"""Search the catalogues for the lightest drives that meet the task's targets (MATH.md section 6).

Exact method: a mixed-integer linear program, one binary x[i, c] per joint i and candidate c.
At each configuration k the required torque is affine in the drive masses (links + payload + the
drives beyond joint i), so an upper bound t[i, k] >= tau_r[i, k] is linear in x; the chosen
drive's envelope bounds the usable speed u[i, k] (torque and speed caps aggregated over x, sloped
edges as big-M rows); the isotropic speed target is H_k u_k >= v (facet normals, measures.py), the
isotropic force target |b_i(x)| <= tau_U[i, c] - F ||a_i|| per joint. Configurations enter lazily:
the MILP is solved over an active set, every configuration is then checked exactly, violated ones
are added, until none is. Candidates that cannot be optimal (dominated: heavier, costlier and with
a smaller envelope than another, where more mass never helps; or unable to hold the torque or
reach the speed at some configuration whatever the other joints carry) are removed first.
The top-K alternatives come from no-good cuts. `brute_force` enumerates, for tests.
"""

from __future__ import annotations

import itertools
import sys
import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from .catalog import Catalog
from .envelope import MODES, Bounds, Drive, Envelope, drive_from_id
from .errors import EnvelopeError, InfeasibleError, MotorselError, TaskError
from .evaluate import Configuration, holding_torque, prepare, required_torque
from .lp import solve
from .measures import facet_normals
from .task import Task, _check_keys, _number

_TARGET_KEYS = {
    "velocity_isotropic",
    "force_isotropic",
    "torque_margin",
    "rvs_generable",
    "peak_speed",
}
_FILTER_KEYS = {
    "mode",
    "voltage_V",
    "current_limit_A",
    "makers",
    "series",
    "max_mass_kg",
    "max_diameter_mm",
    "min_torque_Nm",
    "min_speed_rad_s",
    "direct_drive",
    "actuators",
    "candidates",
    "drive",
}
_SEARCH_KEYS = _FILTER_KEYS | {"objective", "top", "joints"}
TOL = 1e-7  # relative tolerance of the exact check of a MILP solution


@dataclass
class Targets:
    velocity_isotropic: float | None = None
    force_isotropic: float | None = None
    rvs_generable: bool = False
    peak_speed: list[tuple[np.ndarray, float]] = field(default_factory=list)


@dataclass
class JointFilter:
    mode: str = "continuous"
    voltage_V: float | None = None
    current_limit_A: float | None = None
    makers: list[str] | None = None
    series: list[str] | None = None
    max_mass_kg: float | None = None
    max_diameter_mm: float | None = None
    min_torque_Nm: float | None = None  # e.g. torque kept for acceleration, beyond the statics
    min_speed_rad_s: float | None = None
    direct_drive: bool = False
    actuators: bool = True
    candidates: list[str] | None = None


@dataclass
class Candidate:
    """A drive for one joint, its envelope as the MILP sees it: tau <= T, qdot <= W, and the
    sloped edges a_t tau + a_w qdot <= b (a_w = 1); the polygon itself is built on demand."""

    id: str
    drive: Drive
    bounds: Bounds
    mass_kg: float
    objective: float
    T: float = 0.0
    W: float = 0.0
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    _envelope: Envelope | None = None

    @property
    def envelope(self) -> Envelope:
        if self._envelope is None:
            self._envelope = self.bounds.envelope()
        return self._envelope

    def speed_at(self, torque: float) -> float:
        return float(self.bounds.speed_at(torque))

    def torque_at(self, speed: float) -> float:
        t = self.bounds.torque_at(speed)
        return float(t) if np.isfinite(t) else -np.inf


@dataclass
class SearchResult:
    optimal: bool
    feasible: bool
    ranking: list[dict]
    rejected: dict
    diagnosis: list[str]
    settings: dict
    stats: dict


def parse_targets(task: Task) -> Targets:
    t = task.raw.get("targets", {})
    _check_keys(t, _TARGET_KEYS, "targets")
    tg = Targets()
    if "velocity_isotropic" in t:
        tg.velocity_isotropic = _number(
            t["velocity_isotropic"], "targets.velocity_isotropic", minimum=0.0
        )
    if "force_isotropic" in t:
        tg.force_isotropic = _number(t["force_isotropic"], "targets.force_isotropic", minimum=0.0)
        if not task.has_rvs:
            raise TaskError(
                "targets.force_isotropic: the task has no required velocity set "
                "(task.required_velocities or required_velocity_ellipsoid)"
            )
    if t.get("rvs_generable"):
        if not task.has_rvs:
            raise TaskError("targets.rvs_generable: the task has no required velocity set")
        tg.rvs_generable = True
    for i, p in enumerate(t.get("peak_speed", [])):
        if not isinstance(p, dict) or set(p) != {"direction", "min_m_s"}:
            raise TaskError(
                f"targets.peak_speed[{i}]: expected {{direction = [...], min_m_s = ...}}"
            )
        d = np.asarray(p["direction"], float)
        k = task.M.shape[1]
        if d.shape != (k,) or not np.linalg.norm(d) > 0:
            raise TaskError(f"targets.peak_speed[{i}].direction: expected {k} numbers, not all 0")
        tg.peak_speed.append(
            (d / np.linalg.norm(d), _number(p["min_m_s"], f"targets.peak_speed[{i}].min_m_s"))
        )
    return tg


def _filter(spec: dict, base: JointFilter, where: str) -> JointFilter:
    f = JointFilter(**{k: getattr(base, k) for k in JointFilter.__dataclass_fields__})
    for k, v in spec.items():
        if k not in _FILTER_KEYS or k == "drive":
            continue
        if k == "mode" and v not in MODES:
            raise TaskError(f"{where}.mode: {v!r}, expected one of {', '.join(MODES)}")
        if k in ("makers", "series", "candidates") and not (
            isinstance(v, list) and all(isinstance(x, str) for x in v)
        ):
            raise TaskError(f"{where}.{k}: expected a list of strings")
        if k in (
            "voltage_V",
            "current_limit_A",
            "max_mass_kg",
            "max_diameter_mm",
            "min_torque_Nm",
            "min_speed_rad_s",
        ):
            v = _number(v, f"{where}.{k}", minimum=0.0)
        setattr(f, k, v)
    if "drive" in spec:
        f.candidates = [str(spec["drive"])]
    return f


def search_settings(task: Task) -> tuple[str, int, dict[str, JointFilter]]:
    s = task.raw.get("search", {})
    _check_keys(s, _SEARCH_KEYS, "search")
    objective = s.get("objective", "mass")
    top = int(s.get("top", 5))
    base = _filter(s, JointFilter(), "search")
    joints = s.get("joints", {})
    for j in joints:
        if j not in task.robot.joints:
            raise TaskError(
                f"search.joints.{j}: no actuated joint {j!r}, expected one of "
                f"{', '.join(task.robot.joints)}"
            )
        _check_keys(joints[j], _FILTER_KEYS, f"search.joints.{j}")
    filters = {j: _filter(joints.get(j, {}), base, f"search.joints.{j}") for j in task.robot.joints}
    return objective, top, filters


# ----------------------------------------------------------------------------- candidates


def _objective_value(drive: Drive, objective: str) -> float | None:
    if objective == "mass":
        return drive.mass_kg
    total = 0.0
    for p in drive.parts:
        if objective not in p.values:
            return None
        v = p.values.get(objective)
        if v is None:
            return None
        total += float(v)
    return total


def _milp_shape(bd: Bounds) -> tuple[float, float, np.ndarray]:
    """T, W and the sloped edges (a_t, a_w, b) of a drive's bounds, normalised to a_w = 1."""
    T = W = np.inf
    edges = []
    for (at, aw), bb in zip(bd.A.tolist(), bd.b.tolist(), strict=True):
        if at > 1e-15:
            T = min(T, bb / at)
        if aw > 1e-15:
            W = min(W, bb / aw)
            if at > 1e-15:
                edges.append((at / aw, 1.0, bb / aw))
    return T, W, np.array(edges).reshape(-1, 3)


def build_candidates(
    catalog: Catalog, f: JointFilter, objective: str, cache: dict, progress=None
) -> tuple[list[Candidate], Counter]:
    """Every drive the catalogue offers under a joint's filter, with its envelope.
    `progress(done, total)` is called now and then."""
    rejected: Counter = Counter()
    if f.candidates is not None:
        ids = list(f.candidates)
    else:
        ids = [f"{m}+{g}" for m in sorted(catalog.compatibility) for g in catalog.gears_for(m)]
        if f.actuators:
            ids += sorted(catalog.actuators)
        if f.direct_drive:
            ids += sorted(catalog.motors)
    out = []
    for n_done, did in enumerate(ids):
        if progress is not None and n_done % 4096 == 0:
            progress(n_done, len(ids))
        key = (did, f.mode, f.voltage_V, f.current_limit_A)
        if key in cache:
            cand = cache[key]
            if isinstance(cand, str):
                rejected[cand] += 1
                continue
        else:
            try:
                drive = drive_from_id(catalog, did)
            except MotorselError as e:
                if f.candidates is not None:
                    raise TaskError(f"search candidates: {e}") from None
                raise
            try:
                bd = drive.bounds(f.mode, voltage_V=f.voltage_V, current_limit_A=f.current_limit_A)
                if not (bd.max_torque > 0 and bd.max_speed > 0):
                    raise EnvelopeError(f"{did}: empty envelope")
            except EnvelopeError:
                cache[key] = f"no {f.mode} envelope (datasheet values missing)"
                rejected[cache[key]] += 1
                continue
            obj = _objective_value(drive, objective)
            if obj is None:
                cache[key] = f"no value for objective {objective!r}"
                rejected[cache[key]] += 1
                continue
            T, W, edges = _milp_shape(bd)
            cand = Candidate(did, drive, bd, drive.mass_kg, obj, T, W, edges)
            cache[key] = cand
        d = cand.drive
        parts = d.parts
        if f.makers is not None and not any(p.manufacturer in f.makers for p in parts):
            rejected["maker not allowed"] += 1
            continue
        if f.series is not None and not any(str(p.values.get("series")) in f.series for p in parts):
            rejected["series not allowed"] += 1
            continue
        if f.max_mass_kg is not None and cand.mass_kg > f.max_mass_kg:
            rejected["heavier than max_mass_kg"] += 1
            continue
        if f.min_torque_Nm is not None and cand.T < f.min_torque_Nm:
            rejected["below min_torque_Nm"] += 1
            continue
        if f.min_speed_rad_s is not None and cand.W < f.min_speed_rad_s:
            rejected["below min_speed_rad_s"] += 1
            continue
        if f.max_diameter_mm is not None:
            dia = [p.values.get("diameter_mm") for p in parts if p.values.get("diameter_mm")]
            if not dia or max(dia) > f.max_diameter_mm:
                rejected["diameter unknown or above max_diameter_mm"] += 1
                continue
        out.append(cand)
    return out, rejected


# ----------------------------------------------------------------------------- the problem


@dataclass
class Problem:
    """Everything the search needs, drive-independent parts computed once per configuration."""

    task: Task
    targets: Targets
    cfgs: list[Configuration]
    cands: list[list[Candidate]]
    margin: float
    mass_lo: np.ndarray  # (n,) lightest candidate per joint
    mass_hi: np.ndarray

    @property
    def n(self) -> int:
        return len(self.cands)


def _torque_bounds(p: Problem, cfg: Configuration) -> tuple[np.ndarray, np.ndarray]:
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


def _usable_torques(cs: list[Candidate], speed: float) -> np.ndarray:
    """xi^-1 of every candidate at one joint speed (-inf where the speed is out of reach)."""
    T = np.array([c.T for c in cs])
    W = np.array([c.W for c in cs])
    t = T.copy()
    for k, c in enumerate(cs):
        if len(c.edges) == 1:
            at, _, bb = c.edges[0]
            t[k] = min(T[k], (bb - speed) / at)
        elif len(c.edges) > 1:
            t[k] = c.torque_at(speed)
    return np.where(speed <= W * (1 + 1e-12), t, -np.inf)


def assess(p: Problem, choice: list[int]) -> dict:
    """Exact evaluation of one assignment (candidate index per joint) at every configuration."""
    cands = [p.cands[i][c] for i, c in enumerate(choice)]
    masses = np.array([c.mass_kg for c in cands])
    T = np.array([c.T for c in cands]) * (1 - p.margin)
    tg = p.targets
    v_iso, f_iso = [], []
    violations: list[tuple[int, str, float]] = []  # (config, what, by how much)
    for k, cfg in enumerate(p.cfgs):
        b = holding_torque(cfg, masses)[0]
        tau_r = required_torque(cfg, masses)[0]
        if np.any(tau_r > T * (1 + TOL) + 1e-12):
            i = int(np.argmax(tau_r - T))
            violations.append((k, f"torque at {p.task.robot.joints[i]}", float(tau_r[i] - T[i])))
            v_iso.append(0.0)
            f_iso.append(0.0)
            continue
        qd = np.array([c.speed_at(min(t, c.T)) for c, t in zip(cands, tau_r, strict=True)])
        iso = float(cfg.velocity.isotropic(qd)[0])
        v_iso.append(iso)
        if tg.velocity_isotropic is not None and iso < tg.velocity_isotropic * (1 - TOL) - 1e-12:
            violations.append((k, "velocity_isotropic", tg.velocity_isotropic - iso))
        h = cfg.velocity.H @ qd
        if tg.rvs_generable:
            need = _rvs_support(p, k)
            if np.any(h < need * (1 - TOL) - 1e-12):
                violations.append((k, "rvs_generable", float(np.max(need - h))))
        for d, smin in tg.peak_speed:
            sp = float(np.abs(d @ cfg.velocity.MJ) @ qd)
            if sp < smin * (1 - TOL) - 1e-12:
                violations.append((k, "peak_speed", smin - sp))
        if cfg.rvs_speed is not None:
            tau_u = np.array(
                [c.torque_at(w) for c, w in zip(cands, cfg.rvs_speed, strict=True)]
            ) * (1 - p.margin)
            norms = np.linalg.norm(cfg.force_A, axis=1)
            if np.all(np.isfinite(tau_u)) and np.all(np.abs(b) <= tau_u * (1 + TOL) + 1e-12):
                act = norms > 1e-12
                fi = (
                    float(np.min((tau_u[act] - np.abs(b[act])) / norms[act]))
                    if act.any()
                    else (np.inf)
                )
                fi = max(0.0, fi)
            else:
                fi = 0.0
            f_iso.append(fi)
            if tg.force_isotropic is not None and fi < tg.force_isotropic * (1 - TOL) - 1e-12:
                violations.append((k, "force_isotropic", tg.force_isotropic - fi))
    return {
        "objective": float(sum(c.objective for c in cands)),
        "mass_kg": float(masses.sum()),
        "min_velocity_isotropic": float(min(v_iso)) if v_iso else None,
        "min_force_isotropic": float(min(f_iso)) if f_iso else None,
        "velocity_isotropic": v_iso,
        "force_isotropic": f_iso,
        "violations": violations,
        "feasible": not violations,
    }


def _rvs_support(p: Problem, k: int) -> np.ndarray:
    """|n_T . M r| maximised over the RVS, per facet normal of configuration k (the rows of H)."""
    task, cfg = p.task, p.cfgs[k]
    N = facet_normals(cfg.velocity.MJ)
    need = np.zeros(len(N))
    M = task.M[k]
    if task.rvs_vertices is not None:
        need += np.abs(N @ M @ task.rvs_vertices[k].T).max(axis=1)
    if task.rvs_generators is not None:
        need += np.linalg.norm(N @ M @ task.rvs_generators[k], axis=1)
    return need


# ----------------------------------------------------------------------------- pruning


def _prune(p: Problem, rejected: list[Counter], workers: int = 1) -> None:
    """Remove candidates that cannot be in any feasible or optimal assignment."""
    n = p.n
    # 1. feasibility whatever the other joints carry (torque lower bounds, RVS speeds)
    for _ in range(3):  # bounds tighten as candidates go
        bounds = [_torque_bounds(p, cfg) for cfg in p.cfgs]
        for i in range(n):
            need_t = max(lo[i] for lo, _ in bounds) / max(1 - p.margin, 1e-12)
            keep = []
            for c in p.cands[i]:
                if c.T < need_t * (1 - 1e-9):
                    rejected[i]["cannot hold the required torque"] += 1
                    continue
                if any(
                    cfg.rvs_speed is not None and cfg.rvs_speed[i] > c.W * (1 + 1e-9)
                    for cfg in p.cfgs
                ):
                    rejected[i]["too slow for the required velocities"] += 1
                    continue
                keep.append(c)
            p.cands[i] = keep
        _update_mass_range(p)
        if any(not c for c in p.cands):
            return
    # 2. dominance: d lighter (or equal), cheaper (or equal), envelope containing c's -> c out,
    #    where a heavier drive at this joint never lowers another joint's required torque
    joints = [i for i in range(n) if len(p.cands[i]) > 1 and _mass_never_helps(p, i)]
    prepared = {i: _dominance_arrays(p.cands[i]) for i in joints}
    big = sum(len(prepared[i][0]) for i in joints) > 20_000
    if workers > 1 and big and len(joints) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=min(workers, len(joints))) as pool:
            futures = {i: pool.submit(undominated_indices, *prepared[i][2]) for i in joints}
            kept = {i: f.result() for i, f in futures.items()}
    else:
        kept = {i: undominated_indices(*prepared[i][2]) for i in joints}
    for i in joints:
        order, other, _ = prepared[i]
        p.cands[i] = [order[k] for k in kept[i]] + other
        dropped = len(order) - len(kept[i])
        if dropped:
            rejected[i]["dominated (heavier and weaker than another)"] += dropped
    _update_mass_range(p)


def _line(cs: list[Candidate]) -> tuple[np.ndarray, np.ndarray]:
    """(alpha, beta) of the one sloped edge qdot <= beta - alpha tau (0, inf if none)."""
    alpha = np.array([c.edges[0, 0] if len(c.edges) else 0.0 for c in cs])
    beta = np.array([c.edges[0, 2] if len(c.edges) else np.inf for c in cs])
    return alpha, beta


def _dominance_arrays(cs: list[Candidate]):
    simple = [c for c in cs if len(c.edges) <= 1]
    other = [c for c in cs if len(c.edges) > 1]
    order = sorted(simple, key=lambda c: (c.objective, c.mass_kg, -c.T, -c.W))
    alpha, beta = _line(order)
    arrays = (
        np.array([c.T for c in order]),
        np.array([c.W for c in order]),
        alpha,
        beta,
        np.array([c.mass_kg for c in order]),
        np.array([c.objective for c in order]),
    )
    return order, other, arrays


def undominated_indices(T, W, alpha, beta, mass, obj) -> list[int]:
    """Indices (into arrays sorted by objective) of the candidates no earlier one dominates.
    Plain arrays in and out, so that joints can be pruned in parallel processes."""
    with np.errstate(invalid="ignore", divide="ignore"):
        brk = np.where(alpha > 0, (beta - W) / alpha, 0.0)  # where the line meets the speed cap
    kept: list[int] = []
    eps = 1e-12
    for k in range(len(T)):
        if kept:
            d = np.array(kept)
            ok = (
                (mass[d] <= mass[k])
                & (obj[d] <= obj[k])
                & (T[d] >= T[k] * (1 - eps))
                & (W[d] >= W[k] * (1 - eps))
            )
            if ok.any():
                d = d[ok]
                pts = np.stack(
                    [
                        np.zeros(len(d)) + np.clip(brk[k], 0, T[k]),
                        np.full(len(d), T[k]),
                        np.clip(brk[d], 0, T[k]),
                    ],
                    axis=1,
                )
                xi_k = np.minimum(W[k], beta[k] - alpha[k] * pts)
                xi_d = np.minimum(W[d][:, None], beta[d][:, None] - alpha[d][:, None] * pts)
                if np.any(np.all(xi_d >= xi_k - eps * max(W[k], 1e-300), axis=1)):
                    continue
        kept.append(k)
    return kept


def _update_mass_range(p: Problem) -> None:
    p.mass_lo = np.array([min((c.mass_kg for c in cs), default=0.0) for cs in p.cands])
    p.mass_hi = np.array([max((c.mass_kg for c in cs), default=0.0) for cs in p.cands])


def _mass_never_helps(p: Problem, j: int) -> bool:
    """True if more mass at joint j can only raise (never lower) every required torque: at
    every configuration and REFS vertex, the sign of joint j's gravity torque on joint i agrees
    with the sign of b_i + refs over the whole range of masses."""
    for cfg in p.cfgs:
        G = cfg.per_kg
        mid = cfg.base_torque + G @ ((p.mass_lo + p.mass_hi) / 2)
        rad = np.abs(G) @ ((p.mass_hi - p.mass_lo) / 2)
        for i in range(p.n):
            g = G[i, j]
            if abs(g) < 1e-15:
                continue
            for r in cfg.refs_torque[:, i]:
                lo, hi = mid[i] + r - rad[i], mid[i] + r + rad[i]
                if g > 0 and lo < 0 or g < 0 and hi > 0:
                    return False
    return True


# ----------------------------------------------------------------------------- MILP


class _Rows:
    """Sparse rows of A x <= b, collected as triplets."""

    def __init__(self):
        self.r, self.c, self.v, self.b = [], [], [], []

    def add(self, cols, vals, rhs: float) -> None:
        k = len(self.b)
        cols = np.atleast_1d(np.asarray(cols, dtype=np.int64))
        vals = np.broadcast_to(np.asarray(vals, float), cols.shape)
        nz = vals != 0
        self.r.append(np.full(int(nz.sum()), k))
        self.c.append(cols[nz])
        self.v.append(vals[nz])
        self.b.append(rhs)

    def matrix(self, ncols: int):
        import scipy.sparse as sp

        if not self.b:
            return None, np.zeros(0)
        return (
            sp.csr_matrix(
                (np.concatenate(self.v), (np.concatenate(self.r), np.concatenate(self.c))),
                shape=(len(self.b), ncols),
            ),
            np.array(self.b),
        )


class _Milp:
    """The MILP over an active set of configurations (rebuilt as the set grows)."""

    def __init__(self, p: Problem, threads: int | None = None):
        self.p = p
        self.threads = threads
        self.offsets = np.cumsum([0] + [len(cs) for cs in p.cands])
        self.nx = int(self.offsets[-1])
        cat = [
            np.array([getattr(c, a) for c in cs])
            for a in ("mass_kg", "T", "W", "objective")
            for cs in p.cands
        ]
        n = p.n
        self.mass = np.concatenate(cat[0:n])
        self.Tcap = np.concatenate(cat[n : 2 * n]) * (1 - p.margin)
        self.Wcap = np.concatenate(cat[2 * n : 3 * n])
        self.cost = np.concatenate(cat[3 * n : 4 * n])

    def solve(self, active: list[int], cuts: list[list[int]], time_limit: float | None):
        p, n, nx, off = self.p, self.p.n, self.nx, self.offsets
        nv = nx + 2 * n * len(active)
        rows = _Rows()
        tg = p.targets
        for a, k in enumerate(active):
            cfg = p.cfgs[k]
            G = cfg.per_kg
            _, t_hi = _torque_bounds(p, cfg)
            t0, u0 = nx + 2 * n * a, nx + 2 * n * a + n
            for i in range(n):
                xi = np.arange(off[i], off[i + 1])
                # b_i(x) = base_i + sum_l G[i, l] mass_l x_l: its columns and coefficients
                bcols = np.concatenate(
                    [np.arange(off[m], off[m + 1]) for m in range(n) if G[i, m] != 0]
                    or [np.zeros(0, np.int64)]
                )
                bvals = np.concatenate(
                    [G[i, m] * self.mass[off[m] : off[m + 1]] for m in range(n) if G[i, m] != 0]
                    or [np.zeros(0)]
                )
                for ref in cfg.refs_torque[:, i]:
                    for s in (1.0, -1.0):  # s (b_i + ref) + ell <= t
                        rows.add(
                            np.r_[bcols, t0 + i],
                            np.r_[s * bvals, -1.0],
                            -s * (cfg.base_torque[i] + ref) - cfg.refs_ellipsoid[i],
                        )
                rows.add(np.r_[t0 + i, xi], np.r_[1.0, -self.Tcap[xi]], 0.0)  # t <= T(x)
                rows.add(np.r_[u0 + i, xi], np.r_[1.0, -self.Wcap[xi]], 0.0)  # u <= W(x)
                t_top = min(float(t_hi[i]), float(self.Tcap[xi].max()))
                w_top = float(self.Wcap[xi].max())
                for ci, c in enumerate(p.cands[i]):
                    for at, aw, bb in c.edges:  # at t + aw u <= bb where x_c = 1
                        big = at * t_top + aw * w_top - bb
                        if big > 0:
                            rows.add([t0 + i, u0 + i, off[i] + ci], [at, aw, big], bb + big)
                if tg.force_isotropic is not None and cfg.rvs_speed is not None:
                    tau_u = _usable_torques(p.cands[i], float(cfg.rvs_speed[i]))
                    tau_u = np.where(np.isfinite(tau_u), tau_u, -1e6) * (1 - p.margin)
                    need = tg.force_isotropic * np.linalg.norm(cfg.force_A[i])
                    for s in (1.0, -1.0):  # s b_i(x) <= sum tau_U x - need
                        cols = np.r_[bcols, xi]
                        vals = np.r_[s * bvals, -tau_u]
                        rows.add(cols, vals, -need - s * cfg.base_torque[i])
            H = cfg.velocity.H
            needs = []
            if tg.velocity_isotropic is not None:
                needs.append((H, np.full(len(H), tg.velocity_isotropic)))
            if tg.rvs_generable:
                needs.append((H, _rvs_support(p, k)))
            for d, smin in tg.peak_speed:
                needs.append((np.abs(d @ cfg.velocity.MJ)[None, :], np.array([smin])))
            for Hm, need in needs:
                for hrow, val in zip(Hm, need, strict=True):  # sum_i h_i u_i >= val
                    rows.add(u0 + np.arange(n), -hrow, -val)
        for cut in cuts:  # no-good: not this assignment again
            rows.add([off[i] + ci for i, ci in enumerate(cut)], 1.0, n - 1)
        A_ub, b_ub = rows.matrix(nv)
        eq = _Rows()
        for i in range(n):
            eq.add(np.arange(off[i], off[i + 1]), 1.0, 1.0)
        A_eq, b_eq = eq.matrix(nv)
        cost = np.zeros(nv)
        cost[:nx] = self.cost
        upper = np.full(nv, np.inf)
        upper[:nx] = 1.0
        integer = np.zeros(nv, bool)
        integer[:nx] = True
        res = solve(
            cost,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq,
            b_eq=b_eq,
            lower=np.zeros(nv),
            upper=upper,
            integer=integer,
            time_limit_s=time_limit,
            mip_gap=0.0,
            threads=self.threads,
        )
        if not res.ok:
            return res.status, None
        return "optimal", [int(np.argmax(res.x[off[i] : off[i + 1]])) for i in range(n)]


# ----------------------------------------------------------------------------- search


def make_problem(
    task: Task,
    catalog: Catalog,
    *,
    objective: str,
    filters: dict[str, JointFilter],
    targets: Targets,
    progress: bool = False,
) -> tuple[Problem, list[Counter], dict]:
    cache: dict = {}
    cands, rejected = [], []
    for j in task.robot.joints:
        bar = (
            (lambda done, total, j=j: _bar(f"candidates for {j}", done, total))
            if progress
            else None
        )
        cs, rej = build_candidates(catalog, filters[j], objective, cache, bar)
        cands.append(cs)
        rejected.append(rej)
    cfgs = [prepare(task, k) for k in range(len(task.configurations))]
    p = Problem(
        task, targets, cfgs, cands, task.torque_margin, np.zeros(len(cands)), np.zeros(len(cands))
    )
    _update_mass_range(p)
    counts = {"candidates": [len(cs) for cs in cands]}
    return p, rejected, counts


def search(
    task: Task,
    catalog: Catalog,
    *,
    top: int | None = None,
    progress: bool = False,
    time_limit_s: float | None = None,
    threads: int | None = None,
) -> SearchResult:
    """The lightest (lowest-objective) drive set meeting the targets, and the next best."""
    t0 = time.perf_counter()
    objective, top_default, filters = search_settings(task)
    top = top or top_default
    targets = parse_targets(task)
    p, rejected, counts = make_problem(
        task, catalog, objective=objective, filters=filters, targets=targets, progress=progress
    )
    if progress:
        print("\rpruning candidates ...".ljust(72), end="", file=sys.stderr, flush=True)
    _prune(p, rejected, workers=threads or 1)
    counts["after_pruning"] = [len(cs) for cs in p.cands]
    settings = {
        "objective": objective,
        "top": top,
        "targets": _targets_dict(targets, task.torque_margin),
        "joints": {j: vars(filters[j]) for j in task.robot.joints},
        "configurations": len(task.configurations),
    }
    rej = {j: dict(rejected[i]) for i, j in enumerate(task.robot.joints)}
    if any(not cs for cs in p.cands):
        diag = _diagnose(p)
        return SearchResult(
            True, False, [], rej, diag, settings, {**counts, "time_s": time.perf_counter() - t0}
        )
    milp = _Milp(p, threads)
    active = _initial_active(p)
    ranking, cuts = [], []
    rounds = 0
    status = "optimal"
    while len(ranking) < top:
        while True:
            rounds += 1
            status, choice = milp.solve(active, cuts, time_limit_s)
            if progress:
                line = (
                    f"MILP round {rounds}: {len(active)} of {len(p.cfgs)} configurations "
                    f"active, {len(ranking)} of {top} found"
                )
                print(f"\r{line:72s}", end="", file=sys.stderr, flush=True)
            if choice is None:
                break
            a = assess(p, choice)
            worst = _worst_violations(a["violations"], active)
            if not worst:
                break
            active = sorted(set(active) | set(worst))
        if choice is None:
            break
        ranking.append(_entry(p, choice, a, len(ranking) + 1))
        cuts.append(choice)
    if progress:
        print(file=sys.stderr)
    feasible = bool(ranking)
    optimal = status in ("optimal", "infeasible") and (feasible or status == "infeasible")
    diag = [] if feasible else _diagnose(p)
    stats = {
        **counts,
        "rounds": rounds,
        "active_configurations": len(active),
        "time_s": time.perf_counter() - t0,
        "solver_status": status,
    }
    return SearchResult(optimal, feasible, ranking, rej, diag, settings, stats)


def _bar(what: str, done: int, total: int, width: int = 30) -> None:
    """A progress bar on stderr (only called when stderr is a terminal)."""
    frac = done / total if total else 1.0
    fill = int(round(width * frac))
    print(
        f"\r{what:32s} [{'#' * fill}{'.' * (width - fill)}] {100 * frac:3.0f} %",
        end="",
        file=sys.stderr,
        flush=True,
    )


def _targets_dict(t: Targets, margin: float) -> dict:
    return {
        "velocity_isotropic": t.velocity_isotropic,
        "force_isotropic": t.force_isotropic,
        "rvs_generable": t.rvs_generable,
        "torque_margin": margin,
        "peak_speed": [{"direction": d.tolist(), "min_m_s": s} for d, s in t.peak_speed],
    }


def _initial_active(p: Problem) -> list[int]:
    """Start with the configurations hardest for the strongest drives."""
    strongest = [int(np.argmax([c.T * c.W for c in cs])) for cs in p.cands]
    a = assess(p, strongest)
    picks = set()
    if a["velocity_isotropic"]:
        picks.add(int(np.argmin(a["velocity_isotropic"])))
    if a["force_isotropic"]:
        picks.add(int(np.argmin(a["force_isotropic"])))
    hi = np.array([_torque_bounds(p, cfg)[1] for cfg in p.cfgs])  # (configurations, joints)
    picks.update(int(k) for k in np.argmax(hi, axis=0))
    return sorted(picks)


def _worst_violations(violations, active, limit: int = 4) -> list[int]:
    ks = {}
    for k, _, by in violations:
        if k not in active:
            ks[k] = max(ks.get(k, 0.0), by)
    return [k for k, _ in sorted(ks.items(), key=lambda kv: -kv[1])[:limit]]


def _entry(p: Problem, choice: list[int], a: dict, rank: int) -> dict:
    joints = p.task.robot.joints
    drives = {}
    for j, i, ci in zip(joints, range(p.n), choice, strict=True):
        c = p.cands[i][ci]
        d = c.drive
        drives[j] = {
            "drive": c.id,
            "mass_kg": c.mass_kg,
            "objective": c.objective,
            "parts": [
                {
                    "id": q.id,
                    "kind": q.kind,
                    "manufacturer": q.manufacturer,
                    "part_number": q.values.get("part_number"),
                    "mass_kg": q.mass_kg,
                    "source": q.source,
                }
                for q in d.parts
            ]
            if d
            else [],
            "max_torque_Nm": c.T,
            "max_speed_rad_s": c.W,
        }
    tg = p.targets
    return {
        "rank": rank,
        "objective": a["objective"],
        "total_mass_kg": a["mass_kg"],
        "drives": drives,
        "min_velocity_isotropic": a["min_velocity_isotropic"]
        if tg.velocity_isotropic is not None
        else None,
        "min_force_isotropic": a["min_force_isotropic"] if tg.force_isotropic is not None else None,
        "margins": {
            "velocity_isotropic": (a["min_velocity_isotropic"] - tg.velocity_isotropic)
            if tg.velocity_isotropic is not None
            else None,
            "force_isotropic": (a["min_force_isotropic"] - tg.force_isotropic)
            if tg.force_isotropic is not None
            else None,
        },
        "velocity_isotropic": a["velocity_isotropic"],
        "force_isotropic": a["force_isotropic"],
    }


def _diagnose(p: Problem) -> list[str]:
    """Why no drive set works: per joint and target, the best the candidates can do."""
    joints = p.task.robot.joints
    out = []
    for i, cs in enumerate(p.cands):
        if not cs:
            out.append(f"joint {joints[i]}: no candidate is left (see the rejection counts)")
    if out:
        # how far the strongest candidate misses the torque, with the lightest drives elsewhere
        return out + _torque_misses(p)
    best = [int(np.argmax([c.W for c in cs])) for cs in p.cands]
    strongest = [int(np.argmax([c.T for c in cs])) for cs in p.cands]
    for name, choice in (("the fastest", best), ("the strongest", strongest)):
        a = assess(p, choice)
        for k, what, by in a["violations"][:5]:
            out.append(
                f"{what} fails at configuration {k} with {name} candidates at every joint "
                f"(misses by {by:.4g})"
            )
    if not out:
        out.append(
            "no combination meets every target at every configuration together (each "
            "target alone can be met)"
        )
    return out


def _torque_misses(p: Problem) -> list[str]:
    out = []
    joints = p.task.robot.joints
    lo = np.array([_torque_bounds(p, cfg)[0] for cfg in p.cfgs])  # (configurations, joints)
    for i in range(p.n):
        k = int(np.argmax(lo[:, i]))
        out.append(f"joint {joints[i]}: needs at least {lo[k, i]:.4g} N*m at configuration {k}")
    return out


def brute_force(p: Problem) -> list[tuple[float, list[int]]]:
    """Every assignment evaluated exactly; feasible ones sorted by objective (for tests)."""
    out = []
    for choice in itertools.product(*[range(len(cs)) for cs in p.cands]):
        a = assess(p, list(choice))
        if a["feasible"]:
            out.append((a["objective"], list(choice)))
    return sorted(out)


def require_feasible(result: SearchResult) -> None:
    if not result.feasible:
        raise InfeasibleError("; ".join(result.diagnosis))
