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
