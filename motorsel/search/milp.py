"""The mixed-integer linear program over an active set of configurations."""

from __future__ import annotations

import numpy as np

from ..lp import solve
from .assess import rvs_support
from .problem import Problem, torque_bounds, usable_torques


class Rows:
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


class Milp:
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
        rows = Rows()
        tg = p.targets
        for a, k in enumerate(active):
            cfg = p.cfgs[k]
            G = cfg.per_kg
            _, t_hi = torque_bounds(p, cfg)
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
                    tau_u = usable_torques(p.cands[i], float(cfg.rvs_speed[i]))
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
                needs.append((H, rvs_support(p, k)))
            for d, smin in tg.peak_speed:
                needs.append((np.abs(d @ cfg.velocity.MJ)[None, :], np.array([smin])))
            for Hm, need in needs:
                for hrow, val in zip(Hm, need, strict=True):  # sum_i h_i u_i >= val
                    rows.add(u0 + np.arange(n), -hrow, -val)
        for cut in cuts:  # no-good: not this assignment again
            rows.add([off[i] + ci for i, ci in enumerate(cut)], 1.0, n - 1)
        A_ub, b_ub = rows.matrix(nv)
        eq = Rows()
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
