"""The grasp measures: TVMMP alpha (G-28, G-29) and the TVMP S_ov (G-25, G-30) with its
vertices, dimension and volume in its own affine hull."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..envelope import FourQuadrantTVS
from ..errors import MotorselError
from ..projection import Projection, project_support
from .lp import GraspLP
from .model import GraspMatrices


@dataclass(frozen=True)
class TVMMP:
    """alpha = min over (REFS vertex k, RVDS vertex l) of alpha_kl (G-29).

    `alphas[k, l]`: one LP each (inf where the LP is unbounded: nothing limits that direction);
    `feasible` is False when some REFS vertex cannot be balanced at all by the drives' torques
    (then alpha is 0 and `unbalanced` lists those vertices). `binding`: the (k, l) pair giving
    alpha. `lps`: LPs solved."""

    alpha: float
    alphas: np.ndarray
    feasible: bool
    unbalanced: tuple[int, ...]
    binding: tuple[int, int] | None
    lps: int


def tvmmp(
    mats: GraspMatrices,
    tvs: list[FourQuadrantTVS],
    wrenches: np.ndarray,
    directions: np.ndarray,
    lp: GraspLP | None = None,
    stop_below: float | None = None,
) -> TVMMP:
    """(G-29): `wrenches` (K, 6) the REFS vertices, `directions` (L, 6) the RVDS vertices
    (zero rows skipped: remark 3 of the paper). One LP, re-solved with new bounds for each
    wrench and new coefficients for each direction. A velocity cone (G-4) has no part in it:
    it restricts the TVMP only, as the paper's (G-28) has no cone term (an RVDS vertex outside
    the cone would otherwise get alpha 0). Every alpha is >= 0, never -0. `lp`: this
    configuration's LP of one wrench block, built before with other TVS: re-used where its rows
    can take these (`GraspLP.set_tvs`), and its solves counted from here. `stop_below`: stop at
    the first alpha below it (a search's target: the TVMMP is then below it too; `alpha` is
    that alpha, the others not computed are NaN)."""
    wrenches = np.atleast_2d(np.asarray(wrenches, float))
    directions = np.atleast_2d(np.asarray(directions, float))
    keep = np.linalg.norm(directions, axis=1) > 0
    if not keep.any():
        raise MotorselError("the RVDS has no vertex other than the origin")
    lp = GraspLP.reuse(lp, mats, tvs, wrenches[:1])
    before = lp.lp.solves
    alphas = np.full((len(wrenches), len(directions)), np.nan)
    unbalanced = []
    for k, w in enumerate(wrenches):
        lp.set_wrench(0, w)
        for ell, r in enumerate(directions):
            if not keep[ell]:
                continue
            lp.set_direction(r)
            res = lp.max_alpha()
            if res.ok:  # alpha >= 0 is a bound: HiGHS may return it as -0.0 (+ 0.0 is +0.0)
                alphas[k, ell] = max(0.0, float(res.x[lp.layout.alpha])) + 0.0
                if stop_below is not None and alphas[k, ell] < stop_below:
                    return TVMMP(float(alphas[k, ell]), alphas, True, (), (k, ell),
                                 lp.lp.solves - before)  # fmt: skip
            elif res.status == "unbounded":
                alphas[k, ell] = np.inf
            elif res.status == "infeasible":
                alphas[k, ell] = 0.0
                if k not in unbalanced:
                    unbalanced.append(k)
            else:
                raise MotorselError(f"the TVMMP LP ended {res.status}")
    used = alphas[:, keep]
    if unbalanced:
        return TVMMP(0.0, alphas, False, tuple(unbalanced), None, lp.lp.solves - before)
    flat = int(np.argmin(used))
    k, ell_kept = np.unravel_index(flat, used.shape)
    ell = int(np.flatnonzero(keep)[ell_kept])
    return TVMMP(float(used.min()), alphas, True, (), (int(k), ell), lp.lp.solves - before)


@dataclass(frozen=True)
class TVMP:
    """The object velocity set S_ov projected on `components` of rdot: a `Projection`
    (vertices, facets, dimension, volume in its affine hull), or infeasible."""

    feasible: bool
    projection: Projection | None
    components: tuple[int, ...]
    lps: int


def tvmp(
    mats: GraspMatrices,
    tvs: list[FourQuadrantTVS],
    wrenches: np.ndarray,
    components=(0, 1, 2, 3, 4, 5),
    cone: np.ndarray | None = None,
) -> TVMP:
    """(G-25)/(G-30): every REFS vertex balanced with one joint speed qdot; S_ov exactly, by
    support LPs (iterative hull in its affine hull)."""
    wrenches = np.atleast_2d(np.asarray(wrenches, float))
    lp = GraspLP(mats, tvs, wrenches, cone)
    first = lp.support(np.zeros(len(components)), components)
    if first.status == "infeasible":
        return TVMP(False, None, tuple(components), lp.lp.solves)

    def support(u: np.ndarray) -> np.ndarray:
        res = lp.support(u, components)
        if res.status == "unbounded":
            raise MotorselError(
                f"the object velocity set is unbounded along {np.round(u, 6).tolist()}: the "
                "contacts leave the object free to move without the fingers (two point contacts "
                "let it spin about the line through them, and its centre moves if that line "
                "misses it); add a contact, or leave tvmp out (the TVMMP stays bounded)"
            )
        if not res.ok:
            raise MotorselError(f"a TVMP support LP ended {res.status}")
        return res.x[lp.layout.rdot][list(components)]

    proj = project_support(support, len(components))
    return TVMP(True, proj, tuple(components), lp.lp.solves)
