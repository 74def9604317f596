"""The grasp LPs, built once per configuration and re-solved with changed bounds and costs.

Variables, in this order: for each REFS block b (one per REFS vertex balanced at the same
time), the contact forces f_b and for every joint the six four-quadrant TVS variables
y = [tau, tau_max, tau_min, qdot_b, qdot_max, qdot_min] (G-2); then, shared by all blocks, the
joint speeds qdot (M), the object twist rdot (6), the S-points' sliding speeds rho and the gauge
alpha. Constraints: (G-10 to G-12) on [qdot; rdot], (G-18, G-19) balance and torques with the
friction pyramid (G-23) per block, qdot_b = qdot, the TVS (G-2) per joint and block, the RVDS
cone A_rvd rdot <= 0 (G-4), and rdot = alpha r_hat for the TVMMP (G-28).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..envelope import FourQuadrantTVS
from ..lp import ReusableLP
from .model import GraspMatrices


@dataclass(frozen=True)
class Layout:
    """Where each variable group sits in x."""

    n_force: int
    M: int
    blocks: int
    n_slide: int

    @property
    def block_size(self) -> int:
        return self.n_force + 6 * self.M

    def force(self, b: int) -> slice:
        s = b * self.block_size
        return slice(s, s + self.n_force)

    def tvs(self, b: int) -> slice:
        s = b * self.block_size + self.n_force
        return slice(s, s + 6 * self.M)

    def tau(self, b: int) -> np.ndarray:
        return self.tvs(b).start + 6 * np.arange(self.M)

    def qdot_b(self, b: int) -> np.ndarray:
        return self.tvs(b).start + 6 * np.arange(self.M) + 3

    @property
    def qdot(self) -> slice:
        s = self.blocks * self.block_size
        return slice(s, s + self.M)

    @property
    def rdot(self) -> slice:
        s = self.qdot.stop
        return slice(s, s + 6)

    @property
    def rho(self) -> slice:
        s = self.rdot.stop
        return slice(s, s + self.n_slide)

    @property
    def alpha(self) -> int:
        return self.rho.stop

    @property
    def n(self) -> int:
        return self.alpha + 1


class GraspLP:
    """The LP of one configuration with `wrenches` (B, 6) balanced at once, each in its block.

    `tvs`: the (G-2) constraints of every joint, in the hand's joint order. `cone`: rows of
    A_rvd (G-4), or None. With `direction` set (`set_direction`), rdot = alpha r_hat."""

    def __init__(
        self,
        mats: GraspMatrices,
        tvs: list[FourQuadrantTVS],
        wrenches: np.ndarray,
        cone: np.ndarray | None = None,
    ):
        wrenches = np.atleast_2d(np.asarray(wrenches, float))
        M = mats.T.shape[0]
        if len(tvs) != M:
            raise ValueError(f"{len(tvs)} TVS for {M} joints")
        L = Layout(mats.n_force, M, len(wrenches), mats.n_slide)
        self.layout, self.mats = L, mats
        ub, ub_rhs, eq, eq_rhs = [], [], [], []  # (row, column, value) triplets; right sides
        every = np.arange(L.n)

        def put(rows_list, rhs_list, blocks: list[tuple[object, np.ndarray]], rhs):
            """Rows whose coefficients are (column index array or slice, matrix) pairs, as
            triplets (one sparse matrix is made of them at the end)."""
            first = sum(len(r) for r in rhs_list)
            for cols, mat in blocks:
                idx = every[cols] if isinstance(cols, slice) else np.asarray(cols)
                mat = np.asarray(mat, float)
                r, c = np.nonzero(mat)
                rows_list.append((first + r, idx[c], mat[r, c]))
            rhs_list.append(np.asarray(rhs, float))

        self._balance_rows = []
        self._tvs_rows: list[list[np.ndarray]] = [[] for _ in wrenches]  # per block, per joint
        self.tvs = list(tvs)
        for b, w in enumerate(wrenches):
            # balance (G-19): W f_b + w_b = 0
            self._balance_rows.append(sum(len(r) for r in eq_rhs) + np.arange(6))
            put(eq, eq_rhs, [(L.force(b), mats.W)], -w)
            # torques (G-18): tau_b - T f_b = g_f
            put(eq, eq_rhs, [(L.tau(b), np.eye(M)), (L.force(b), -mats.T)], mats.g_f)
            # one joint speed for every block
            put(eq, eq_rhs, [(L.qdot_b(b), np.eye(M)), (L.qdot, -np.eye(M))], np.zeros(M))
            # TVS (G-2) of every joint
            for j, t in enumerate(tvs):
                cols = L.tvs(b).start + 6 * j + np.arange(6)
                self._tvs_rows[b].append(sum(len(r) for r in ub_rhs) + np.arange(len(t.b)))
                put(ub, ub_rhs, [(cols, t.A)], t.b)
            if len(mats.friction):
                put(ub, ub_rhs, [(L.force(b), mats.friction)], np.zeros(len(mats.friction)))
        qr = np.r_[np.arange(L.n)[L.qdot], np.arange(L.n)[L.rdot]]
        if len(mats.K_eq):
            put(eq, eq_rhs, [(qr, mats.K_eq)], np.zeros(len(mats.K_eq)))
        if len(mats.K_slide):
            put(
                eq,
                eq_rhs,
                [(qr, mats.K_slide), (L.rho, mats.S_rho)],
                np.zeros(len(mats.K_slide)),
            )
        if len(mats.K_d):
            put(ub, ub_rhs, [(qr, mats.K_d)], np.zeros(len(mats.K_d)))
        if cone is not None and len(cone):
            cone = np.atleast_2d(np.asarray(cone, float))
            put(ub, ub_rhs, [(L.rdot, cone)], np.zeros(len(cone)))
        # rdot - alpha r_hat = 0 (coefficients of alpha set per direction)
        self._direction_rows = sum(len(r) for r in eq_rhs) + np.arange(6)
        put(eq, eq_rhs, [(L.rdot, np.eye(6)), ([L.alpha], -np.ones((6, 1)))], np.zeros(6))
        n_ub = sum(len(r) for r in ub_rhs)
        self._balance_rows = [r + n_ub for r in self._balance_rows]
        self._direction_rows = self._direction_rows + n_ub
        lower = np.full(L.n, -np.inf)
        upper = np.full(L.n, np.inf)
        for b in range(L.blocks):
            f = np.arange(L.n)[L.force(b)]
            lower[f[mats.nonneg]] = 0.0
        lower[L.rho] = 0.0
        lower[L.alpha] = 0.0
        self.b_ub = np.concatenate(ub_rhs) if ub_rhs else np.zeros(0)
        self.b_eq = np.concatenate(eq_rhs)
        self.A_ub, self.A_eq = (
            sp.csr_matrix(
                (np.concatenate([v for *_, v in t] or [np.zeros(0)]),
                 (np.concatenate([r for r, *_ in t] or [np.zeros(0, int)]),
                  np.concatenate([c for _, c, _ in t] or [np.zeros(0, int)]))),
                shape=(len(rhs), L.n),
            )
            for t, rhs in ((ub, self.b_ub), (eq, self.b_eq))
        )  # fmt: skip
        self.lower, self.upper = lower, upper
        self.lp = ReusableLP(
            np.zeros(L.n),
            A_ub=self.A_ub,
            b_ub=self.b_ub,
            A_eq=self.A_eq,
            b_eq=self.b_eq,
            lower=lower,
            upper=upper,
        )
        self._direction = None
        self.free_direction()

    @classmethod
    def reuse(cls, lp: GraspLP | None, mats: GraspMatrices, tvs: list[FourQuadrantTVS],
              wrenches: np.ndarray) -> GraspLP:  # fmt: skip
        """`lp` (built for these `mats` and wrenches) with these TVS where its rows can take
        them (`set_tvs`), else a new LP."""
        if lp is not None and lp.set_tvs(tvs):
            return lp
        return cls(mats, tvs, wrenches)

    # ------------------------------------------------------------------ changes

    def set_tvs(self, tvs: list[FourQuadrantTVS]) -> bool:
        """The joints' (G-2) constraints changed in place where a joint's new TVS has as many
        rows as its old one and no coefficient outside the torque and speed bound columns
        (every `four_quadrant` TVS); False, nothing changed, where not (build a new LP)."""
        changed = [j for j, t in enumerate(tvs) if t is not self.tvs[j]]
        for j in changed:
            old, new = self.tvs[j], tvs[j]
            if new.A.shape != old.A.shape or not np.array_equal(new.A[:4], old.A[:4]):
                return False
            if np.any(new.A[4:, [0, 3]]) or np.any(old.A[4:, [0, 3]]):
                return False  # (only the torque and speed bound columns are changed below)
        for j in changed:
            new = tvs[j]
            for b, per_joint in enumerate(self._tvs_rows):
                rows, start = per_joint[j], self.layout.tvs(b).start + 6 * j
                for r in range(4, len(new.b)):
                    for c in (1, 2, 4, 5):
                        if new.A[r, c] != self.tvs[j].A[r, c]:
                            self.lp.set_coefficient(rows[r], start + c, new.A[r, c])
                self.lp.set_row_bounds(rows, -np.inf, new.b)
                self.b_ub[rows] = new.b
            self.tvs[j] = new
        if changed:
            self.A_ub = None  # (stale: `arrays` needs an LP built with these TVS)
        return True

    def set_wrench(self, b: int, w) -> None:
        w = np.asarray(w, float)
        self.lp.set_row_bounds(self._balance_rows[b], -w, -w)
        self.b_eq[self._balance_rows[b] - len(self.b_ub)] = -w

    def set_direction(self, r_hat) -> None:
        """rdot = alpha r_hat (G-28)."""
        r_hat = np.asarray(r_hat, float)
        for row, val in zip(self._direction_rows, r_hat, strict=True):
            self.lp.set_coefficient(row, self.layout.alpha, -val)
        self.lp.set_row_bounds(self._direction_rows, 0.0, 0.0)
        self.lp.set_col_bounds([self.layout.alpha], 0.0, np.inf)
        self._direction = r_hat

    def free_direction(self) -> None:
        """No direction: rdot free, alpha fixed at 0 (for support LPs of the TVMP)."""
        self.lp.set_row_bounds(self._direction_rows, -np.inf, np.inf)
        self.lp.set_col_bounds([self.layout.alpha], 0.0, 0.0)
        self._direction = None

    # ------------------------------------------------------------------ solves

    def max_alpha(self):
        """(G-28): max alpha with alpha r_hat generable; the LPResult (x in layout order)."""
        c = np.zeros(self.layout.n)
        c[self.layout.alpha] = -1.0
        return self.lp.solve(c)

    def support(self, u, components) -> object:
        """max u . rdot[components] over the TVMP's LP (the direction freed)."""
        c = np.zeros(self.layout.n)
        idx = np.arange(self.layout.n)[self.layout.rdot][list(components)]
        c[idx] = -np.asarray(u, float)
        return self.lp.solve(c)

    def arrays(self, r_hat=None) -> dict:
        """The LP as plain arrays for another solver (scipy's linprog), maximising alpha along
        `r_hat` (or with the direction free and alpha = 0): c, A_ub, b_ub, A_eq, b_eq, bounds."""
        L = self.layout
        A_eq = self.A_eq.tolil(copy=True)
        rows = self._direction_rows - len(self.b_ub)
        lower, upper = self.lower.copy(), self.upper.copy()
        b_eq = self.b_eq.copy()
        A_ub, b_ub = self.A_ub, self.b_ub
        if A_ub is None:
            raise ValueError("arrays() of an LP whose TVS were changed in place: build it anew")
        if r_hat is None:
            keep = np.setdiff1d(np.arange(A_eq.shape[0]), rows)
            A_eq, b_eq = A_eq[keep], b_eq[keep]
            upper[L.alpha] = 0.0
        else:
            for row, val in zip(rows, np.asarray(r_hat, float), strict=True):
                A_eq[row, L.alpha] = -val
        c = np.zeros(L.n)
        c[L.alpha] = -1.0
        return dict(
            c=c,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq.tocsr(),
            b_eq=b_eq,
            bounds=list(zip(lower, upper, strict=True)),
        )
