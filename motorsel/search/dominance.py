"""The dominance filter: of candidates sorted by objective, those no earlier kept one
dominates (no heavier, no costlier, an envelope holding the other's), as plain arrays."""

from __future__ import annotations

import numpy as np

from .candidates import CandidateSet


def dominance_arrays(cs: CandidateSet, among: np.ndarray | None = None):
    """Positions of the candidates with at most one sloped edge, sorted by (objective, mass,
    -T, -W) (stable), of the others, and the arrays `undominated_indices` takes; `among`:
    of the candidates at these positions only (ascending)."""
    among = np.arange(len(cs)) if among is None else np.asarray(among, np.int64)
    edges = cs.n_edges[among]
    simple, other = among[edges <= 1], among[edges > 1]
    order = simple[
        np.lexsort((-cs.W[simple], -cs.T[simple], cs.mass[simple], cs.objective[simple]))
    ]
    arrays = tuple(a[order] for a in (cs.T, cs.W, cs.alpha, cs.beta, cs.mass, cs.objective))
    return order, other, arrays


def undominated(cs: CandidateSet) -> CandidateSet:
    """The candidates no other one dominates (no heavier, no costlier, an envelope holding
    theirs): those of at most one sloped edge filtered, the others all kept; for a choice where
    a drive's mass loads nothing (a hand's fingers, one drive at a time)."""
    order, other, arrays = dominance_arrays(cs)
    return cs.take(np.concatenate([order[undominated_indices(*arrays)], other]))


def undominated_indices(
    T, W, alpha, beta, mass, obj, block: int = 256, champions: int = 32, *, eps: float = 1e-12,
    can_dominate=None, same_mass: bool = False, check=None, check_block: int | None = None,
    by: np.ndarray | None = None, twins: np.ndarray | None = None,
) -> list[int]:  # fmt: skip
    """Indices (into arrays sorted by objective) of the candidates no earlier kept one dominates:
    d dominates k where d is no heavier, no costlier, and its speed limit is at least k's at every
    torque up to k's max torque (checked exactly at the breakpoints of both: the speed cap, the
    sloped line). Plain arrays in and out.

    Vectorised in blocks: each block of candidates is compared with every candidate kept before
    it in one array operation, and with the earlier members of the block in another; only the
    choice within a block, which must follow the order, is a loop (over booleans). A block is
    first compared with the `champions` kept candidates that have dominated most so far: most
    candidates are dominated by one of a few, and only the others are compared with all.
    `can_dominate`: only these may dominate (default all; a mask, or a function of sorted
    positions asked once for each candidate whose caps would let it dominate another);
    `same_mass`: only a candidate of the same mass. `eps`: the relative tolerance of the
    comparisons (0: exact). `check`: a candidate must also pass it to
    be kept or to dominate: called with the indices of each block's candidates no kept one
    dominates, it returns which pass (those a kept candidate dominates are never checked).
    The answer is the filter of the candidates that pass: one that a passing candidate
    dominates is dominated by a kept one (dominance is transitive and follows the order).
    `check_block`: a block's candidates are checked in parts of this many, each after those
    kept from the parts before it (fewer checks; the block stays large for the comparisons
    with the kept ones). `by`: an array of len(T), filled where given with the index of the
    kept candidate that dominated each one left out (untouched for the kept ones and for those
    `check` failed). `twins`: a class per candidate; where `can_dominate` refuses a candidate,
    it may still take the place of one of its own class."""
    with np.errstate(invalid="ignore", divide="ignore"):
        brk = np.where(alpha > 0, (beta - W) / alpha, 0.0)  # where the line meets the speed cap
    known = np.zeros(len(T), bool)  # `can_dominate` decided so far (a callable: once each)
    verdict = np.zeros(len(T), bool)

    def allowed(d: np.ndarray) -> np.ndarray:
        if not callable(can_dominate):
            return np.asarray(can_dominate, bool)[d]
        new = np.unique(d[~known[d]])
        if len(new):
            verdict[new] = np.asarray(can_dominate(new), bool)
            known[new] = True
        return verdict[d]

    def caps(d: np.ndarray, k: np.ndarray, before: bool = False) -> np.ndarray:
        """(len(d), len(k)): d[i] no heavier, no costlier, its caps at least k[j]'s (`before`:
        and d[i] earlier in the order than k[j])."""
        ok = (
            (mass[d][:, None] <= mass[k][None, :])
            & (obj[d][:, None] <= obj[k][None, :])
            & (T[d][:, None] >= T[k][None, :] * (1 - eps))
            & (W[d][:, None] >= W[k][None, :] * (1 - eps))
        )
        if before:
            ok &= d[:, None] < k[None, :]
        if same_mass:
            ok &= mass[d][:, None] == mass[k][None, :]
        if can_dominate is not None:
            rows = np.flatnonzero(ok.any(axis=1))
            if len(rows):  # (asked only of those whose caps would let them dominate)
                may = allowed(d[rows])[:, None]
                if twins is not None:
                    may = may | (twins[d[rows]][:, None] == twins[k][None, :])
                ok[rows] &= may
        return ok

    def line(dd: np.ndarray, kk: np.ndarray) -> np.ndarray:
        """Per pair (dd[m], kk[m]) whose caps allow it: dd's speed limit at least kk's at every
        torque up to kk's max (at the breakpoints of both)."""
        out = np.zeros(len(dd), bool)
        for a in range(0, len(dd), 1 << 16):  # (in parts: a few MB of temporaries at a time)
            d_, k_ = dd[a : a + (1 << 16)], kk[a : a + (1 << 16)]
            pts = np.stack([np.clip(brk[k_], 0, T[k_]), T[k_], np.clip(brk[d_], 0, T[k_])],
                           axis=1)  # fmt: skip
            with np.errstate(invalid="ignore"):
                xi_k = np.minimum(W[k_][:, None], beta[k_][:, None] - alpha[k_][:, None] * pts)
                xi_d = np.minimum(W[d_][:, None], beta[d_][:, None] - alpha[d_][:, None] * pts)
            tol = eps * np.maximum(W[k_], 1e-300)[:, None]
            out[a : a + len(d_)] = np.all(xi_d >= xi_k - tol, axis=1)
        return out

    def dominates(d: np.ndarray, k: np.ndarray, before: bool = False) -> np.ndarray:
        """(len(d), len(k)): candidate d[i] dominates candidate k[j]."""
        ok = caps(d, k, before)
        di, kj = np.nonzero(ok)  # the line check only where the caps allow dominance
        out = np.zeros_like(ok)
        if len(di):
            out[di, kj] = line(d[di], k[kj])
        return out

    kept = np.zeros(0, dtype=np.int64)
    wins = np.zeros(0, dtype=np.int64)  # per kept candidate: how many it has dominated so far
    for start in range(0, len(T), block):
        ks = np.arange(start, min(len(T), start + block))
        by_kept = np.zeros(len(ks), bool)
        if len(kept):
            # first against the few kept ones that dominated most so far (most candidates fall
            # there), then the rest against every kept one: the same answer, fewer comparisons
            # (each candidate against the first of them, by wins, whose caps allow it)
            top = np.argsort(-wins, kind="stable")[:champions]
            ok = caps(kept[top], ks)
            j = np.flatnonzero(ok.any(axis=0))
            first = top[ok[:, j].argmax(axis=0)]
            hit = line(kept[first], ks[j])
            by_kept[j[hit]] = True
            np.add.at(wins, first[hit], 1)
            if by is not None:
                by[ks[j[hit]]] = kept[first[hit]]
            open_ = np.flatnonzero(~by_kept)
            if len(open_):
                hit = dominates(kept, ks[open_])
                by_kept[open_] = hit.any(axis=0)
                wins += hit.sum(axis=1)
                if by is not None:
                    some = hit.any(axis=0)
                    by[ks[open_[some]]] = kept[hit[:, some].argmax(axis=0)]
        ks = ks[~by_kept]  # the block's members no kept one dominates, in order
        base = len(kept)
        for a in range(0, len(ks), check_block or block):
            sub = ks[a : a + (check_block or block)]
            if len(kept) > base:  # against those kept since the block began
                hit = dominates(kept[base:], sub)
                wins[base:] += hit.sum(axis=1)
                if by is not None:
                    some = hit.any(axis=0)
                    by[sub[some]] = kept[base:][hit[:, some].argmax(axis=0)]
                sub = sub[~hit.any(axis=0)]
            if check is not None and len(sub):
                sub = sub[np.asarray(check(sub), bool)]
            inside = dominates(sub, sub, before=True)
            chosen: list[int] = []
            for j in range(len(sub)):
                if chosen and inside[chosen, j].any():
                    if by is not None:
                        by[sub[j]] = sub[chosen[int(inside[chosen, j].argmax())]]
                    continue
                chosen.append(j)
            kept = np.concatenate([kept, sub[chosen]])
            wins = np.concatenate([wins, inside[chosen].sum(axis=1)])
    return kept.tolist()


def own_mass_inert(p, i: int) -> bool:
    """Joint i's drive's own mass loads joint i nowhere: at no configuration, and nowhere along
    the motion where its torques depend on the masses (a drive sits on the link before its
    joint; the load cases use the same model)."""
    if any(cfg.per_kg[i, i] != 0 for cfg in p.cfgs):
        return False
    return not p.coupled or not np.any(p.coupled_loads().D[:, i, i])
