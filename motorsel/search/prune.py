"""Pruning: candidates that cannot be in any feasible or optimal assignment are removed
before the MILP (infeasible ones, and dominated ones where more mass never helps)."""

from __future__ import annotations

from collections import Counter

import numpy as np

from .candidates import Candidate
from .problem import Problem, torque_bounds, update_mass_range


def prune(p: Problem, rejected: list[Counter], workers: int = 1) -> None:
    """Remove candidates that cannot be in any feasible or optimal assignment."""
    n = p.n
    # 1. feasibility whatever the other joints carry (torque lower bounds, RVS speeds)
    for _ in range(3):  # bounds tighten as candidates go
        bounds = [torque_bounds(p, cfg) for cfg in p.cfgs]
        speeds = [cfg.rvs_speed for cfg in p.cfgs if cfg.rvs_speed is not None]
        for i in range(n):
            need_t = max(lo[i] for lo, _ in bounds) / max(1 - p.margin, 1e-12)
            need_w = max((float(w[i]) for w in speeds), default=-np.inf)
            T = np.array([c.T for c in p.cands[i]])
            W = np.array([c.W for c in p.cands[i]])
            weak = T < need_t * (1 - 1e-9)
            slow = ~weak & (need_w > W * (1 + 1e-9))
            if weak.any():
                rejected[i]["cannot hold the required torque"] += int(weak.sum())
            if slow.any():
                rejected[i]["too slow for the required velocities"] += int(slow.sum())
            p.cands[i] = [c for c, bad in zip(p.cands[i], weak | slow, strict=True) if not bad]
        update_mass_range(p)
        if any(not c for c in p.cands):
            return
    # 2. dominance: d lighter (or equal), cheaper (or equal), envelope containing c's -> c out,
    #    where a heavier drive at this joint never lowers another joint's required torque
    joints = [i for i in range(n) if len(p.cands[i]) > 1 and mass_never_helps(p, i)]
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
    update_mass_range(p)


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


def undominated_indices(T, W, alpha, beta, mass, obj, block: int = 256) -> list[int]:
    """Indices (into arrays sorted by objective) of the candidates no earlier kept one dominates:
    d dominates k where d is no heavier, no costlier, and its speed limit is at least k's at every
    torque up to k's max torque (checked exactly at the breakpoints of both: the speed cap, the
    sloped line). Plain arrays in and out, so that joints can be pruned in parallel processes.

    Vectorised in blocks: each block of candidates is compared with every candidate kept before
    it in one array operation, and with the earlier members of the block in another; only the
    choice within a block, which must follow the order, is a loop (over booleans)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        brk = np.where(alpha > 0, (beta - W) / alpha, 0.0)  # where the line meets the speed cap
    eps = 1e-12

    def dominates(d: np.ndarray, k: np.ndarray) -> np.ndarray:
        """(len(d), len(k)): candidate d[i] dominates candidate k[j]."""
        ok = (
            (mass[d][:, None] <= mass[k][None, :])
            & (obj[d][:, None] <= obj[k][None, :])
            & (T[d][:, None] >= T[k][None, :] * (1 - eps))
            & (W[d][:, None] >= W[k][None, :] * (1 - eps))
        )
        di, kj = np.nonzero(ok)  # the line check only where the caps allow dominance
        if not len(di):
            return ok
        dd, kk = d[di], k[kj]
        pts = np.stack([np.clip(brk[kk], 0, T[kk]), T[kk], np.clip(brk[dd], 0, T[kk])], axis=1)
        with np.errstate(invalid="ignore"):
            xi_k = np.minimum(W[kk][:, None], beta[kk][:, None] - alpha[kk][:, None] * pts)
            xi_d = np.minimum(W[dd][:, None], beta[dd][:, None] - alpha[dd][:, None] * pts)
        tol = eps * np.maximum(W[kk], 1e-300)[:, None]
        out = np.zeros_like(ok)
        out[di, kj] = np.all(xi_d >= xi_k - tol, axis=1)
        return out

    kept = np.zeros(0, dtype=np.int64)
    for start in range(0, len(T), block):
        ks = np.arange(start, min(len(T), start + block))
        by_kept = dominates(kept, ks).any(axis=0) if len(kept) else np.zeros(len(ks), bool)
        inside = dominates(ks, ks) & (ks[:, None] < ks[None, :])
        chosen: list[int] = []
        for j in range(len(ks)):
            if by_kept[j] or (chosen and inside[chosen, j].any()):
                continue
            chosen.append(j)
        kept = np.concatenate([kept, ks[chosen]])
    return kept.tolist()


def mass_never_helps(p: Problem, j: int) -> bool:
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
