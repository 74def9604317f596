"""The mixed-integer linear program over an active set of configurations."""

from __future__ import annotations

import numpy as np

from ..lp import solve
from .problem import Problem, torque_bounds, torques_at_speed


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

    def add_rows(self, cols: np.ndarray, vals: np.ndarray, rhs: np.ndarray) -> None:
        """Many rows at once: row r has columns cols[r] and coefficients vals[r] (m, k)."""
        if not len(rhs):
            return
        k = len(self.b)
        rows = np.broadcast_to((k + np.arange(len(rhs)))[:, None], cols.shape)
        nz = vals != 0
        self.r.append(rows[nz])
        self.c.append(np.asarray(cols, dtype=np.int64)[nz])
        self.v.append(vals[nz])
        self.b.extend(np.asarray(rhs, float).tolist())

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


PRESOLVE_ROWS = 20_000  # inequality rows from which the MILP is solved without presolve


class Milp:
    """The MILP over an active set of configurations (rebuilt as the set grows)."""

    # one speed row per joint where its holding torque is a constant (`_fixed_holding`); False:
    # the general big-M rows everywhere (the same answers; the benchmark's reference path)
    fixed_holding_rows = True

    def __init__(self, p: Problem, threads: int | None = None):
        self.p = p
        self.threads = threads
        self.offsets = np.cumsum([0] + [len(cs) for cs in p.cands])
        self.nx = int(self.offsets[-1])
        self.mass = np.concatenate([cs.mass for cs in p.cands])
        self.Tcap = np.concatenate([cs.T for cs in p.cands]) * (1 - p.margin)
        self.Wcap = np.concatenate([cs.W for cs in p.cands])
        self.cost = np.concatenate([cs.objective for cs in p.cands])
        # every candidate's sloped edges a_t tau + a_w qdot <= b, in candidate order, per joint
        self.edges = []
        for i, cs in enumerate(p.cands):
            e = [(self.offsets[i] + ci, *edge) for ci in range(len(cs)) for edge in cs[ci].edges]
            self.edges.append(np.array(e, float).reshape(-1, 4))
        # the drives' masses as n continuous columns after the binaries (each the mass of its
        # joint's chosen drive): a row that depends on the masses takes one coefficient per
        # joint, not one per candidate of every joint that loads it (the same program, sparse)
        self.m0 = self.nx
        # where a drive carries the mass of drives it took out (`slack`): n slack columns after
        # the mass columns, s_i <= sum_c u_c x_c, in the mass column and priced per kg
        self.carry = None
        if p.held is not None:
            self.carry = [np.zeros(len(cs)) if h is None else h.u
                          for cs, h in zip(p.cands, p.held, strict=True)]  # fmt: skip
        self.s0 = self.m0 + p.n
        self.t0 = self.s0 + (p.n if self.carry is not None else 0)
        self.slack_values = np.zeros(p.n)
        self.terms = None  # the motion's torque intervals per candidate, where they depend on x
        self.dead = np.zeros(self.nx, bool)  # candidates that can meet no torque somewhere
        if p.coupled:
            from .coupled import terms_of

            self.terms = terms_of(p)
            # (a candidate the screens left unscreened, `coupled._screen_in_order`, may have no
            # interval at some point: it fails the motion whatever the masses, never chosen)
            self.dead = np.concatenate([~(np.isfinite(t.lo).all(axis=1) & np.isfinite(t.hi)
                                          .all(axis=1)) for t in self.terms])  # fmt: skip

    def solve(
        self,
        active: list[int],
        cuts: list[list[list[int]]],
        time_limit: float | None,
        points: list[tuple[int, int]] = (),
        start: list[int] | None = None,
    ):
        """The best assignment for the active configurations, other than the cut ones (a cut:
        per joint the candidate indices of which not all may be chosen together; an empty list:
        that joint is not in the cut), with the motion's torque at each of `points` (joint,
        point) inside the chosen drive's interval (`coupled`). `start`: an assignment (candidate
        index per joint) believed feasible, for HiGHS to start from (it checks it)."""
        p, n, nx, off = self.p, self.p.n, self.nx, self.offsets
        nv = self.t0 + 2 * n * len(active)
        rows = Rows()
        t0 = self.t0
        for a, k in enumerate(active):
            cfg = p.cfgs[k]
            slot = _Slot(self, rows, cfg, t0=t0 + 2 * n * a, u0=t0 + 2 * n * a + n)
            _, t_hi = torque_bounds(p, cfg)
            for i in range(n):
                xi, t, u = slot.x(i), slot.t[i], slot.u[i]
                bcols, bvals, b0 = slot.holding(i)
                if not len(bcols) and self.fixed_holding_rows:  # b_i does not depend on x
                    self._fixed_holding(rows, i, u, float(t_hi[i]))
                    continue
                for ref in cfg.refs_torque[:, i]:
                    for s in (1.0, -1.0):  # s (b_i + ref) + ell <= t
                        rows.add(
                            np.r_[bcols, t],
                            np.r_[s * bvals, -1.0],
                            -s * (b0 + ref) - cfg.refs_ellipsoid[i],
                        )
                rows.add(np.r_[t, xi], np.r_[1.0, -self.Tcap[xi]], 0.0)  # t <= T(x)
                rows.add(np.r_[u, xi], np.r_[1.0, -self.Wcap[xi]], 0.0)  # u <= W(x)
                t_top = min(float(t_hi[i]), float(self.Tcap[xi].max()))
                w_top = float(self.Wcap[xi].max())
                xc, at, aw, bb = self.edges[i].T  # at t + aw u <= bb where x_c = 1:
                big = at * t_top + aw * w_top - bb  # at t + aw u + big x_c <= bb + big
                on = big > 0
                m = int(on.sum())
                rows.add_rows(
                    np.c_[np.full(m, t), np.full(m, u), xc[on].astype(np.int64)],
                    np.c_[at[on], aw[on], big[on]],
                    bb[on] + big[on],
                )
            for r in p.requirements:
                r.add_rows(slot, k, cfg, p.margin)
        self._motion_rows(rows, points)
        for cut in cuts:  # no-good: not this assignment, nor one of variants at every joint
            used = sum(1 for cis in cut if len(cis))
            rows.add([off[i] + ci for i, cis in enumerate(cut) for ci in cis], 1.0, used - 1)
        upper = np.full(nv, np.inf)
        upper[:nx] = np.where(self.dead, 0.0, 1.0)
        if self.carry is not None:  # s_i <= sum_c u_c x_c (`slack`)
            for i in range(n):
                if self.carry[i].any():
                    rows.add(np.r_[self.s0 + i, np.arange(off[i], off[i + 1])],
                             np.r_[1.0, -self.carry[i]], 0.0)  # fmt: skip
                else:
                    upper[self.s0 + i] = 0.0
        A_ub, b_ub = rows.matrix(nv)
        eq = Rows()
        for i in range(n):
            eq.add(np.arange(off[i], off[i + 1]), 1.0, 1.0)
        for i in range(n):  # m_i = sum_c mass_c x_c (+ s_i): joint i's drive mass [kg]
            carried = [self.s0 + i] if self.carry is not None else []
            eq.add(np.r_[self.m0 + i, np.arange(off[i], off[i + 1]), carried],
                   np.r_[1.0, -self.mass[off[i] : off[i + 1]], -np.ones(len(carried))],
                   0.0)  # fmt: skip
        A_eq, b_eq = eq.matrix(nv)
        cost = np.zeros(nv)
        cost[:nx] = self.cost
        if self.carry is not None:
            from .slack import rate

            cost[self.s0 : self.s0 + n] = rate(p.objective)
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
            # many rows (the big-M speed rows of drives whose holding torque depends on the
            # masses): HiGHS's presolve then takes most of the time and removes little (UR5
            # motion with drive masses: 47,255 rows, presolve 1.8 s of a 2.6 s solve, one node)
            presolve=len(b_ub) < PRESOLVE_ROWS,
            start=None if start is None else self._start(start),
        )
        if not res.ok:
            return res.status, None
        if self.carry is not None:  # the mass each chosen drive carries for others [kg]
            self.slack_values = np.asarray(res.x[self.s0 : self.s0 + n], float).copy()
        return "optimal", [int(np.argmax(res.x[off[i] : off[i + 1]])) for i in range(n)]

    def _start(self, choice) -> tuple[np.ndarray, np.ndarray]:
        """The binaries, mass and slack columns of an assignment (HiGHS completes the rest):
        a list of candidate positions, or (positions, the mass each carries [kg])."""
        choice, carried = choice if isinstance(choice, tuple) else (choice, None)
        n = self.p.n
        carried = np.zeros(n) if carried is None else np.asarray(carried, float)
        x = np.zeros(self.nx)
        x[self.offsets[:-1] + np.asarray(choice)] = 1.0
        m = np.array([self.mass[self.offsets[i] + c] for i, c in enumerate(choice)]) + carried
        cols = np.r_[np.arange(self.nx), self.m0 + np.arange(n)]
        vals = np.r_[x, m]
        if self.carry is not None:
            cols, vals = np.r_[cols, self.s0 + np.arange(n)], np.r_[vals, carried]
        return cols, vals

    def _fixed_holding(self, rows: Rows, i: int, u: int, t: float) -> None:
        """Joint i's rows where its holding torque b_i is a constant: the required torque is then
        the constant t = max_v |b_i + ref_v| + ell_i (`torque_bounds`, whose interval is a point
        here; the least t the general rows allow, and the best, since a larger t only lowers the
        usable speed), so u_i <= sum_c xi_c(t) x_c, with xi_c(t) the speed candidate c has left
        at t (negative, so never chosen, where t is above its torque cap): one row instead of one
        big-M row per sloped edge, and an exact relaxation of the speed where the general rows'
        is weak."""
        off = self.offsets
        speed = self.Wcap[off[i] : off[i + 1]].copy()
        xc, at, _, bb = self.edges[i].T  # a_w = 1 (`milp_shape`)
        np.minimum.at(speed, xc.astype(np.int64) - off[i], bb - at * t)
        speed[self.Tcap[off[i] : off[i + 1]] < t] = -1.0
        rows.add(np.r_[u, np.arange(off[i], off[i + 1])], np.r_[1.0, -speed], 0.0)

    def _motion_rows(self, rows: Rows, points) -> None:
        """tau0 + sum_k D[i, k] m_k(x) <= sum_c hi_c x_c and >= sum_c lo_c x_c at each point:
        the chosen drive's interval of joint torque there (`coupled`), a little looser
        (`coupled.TOL`) so that no assignment the exact check passes is cut."""
        if not points:
            return
        from .coupled import TOL

        loads, off = self.p.coupled_loads(), self.offsets
        for i, s in points:
            t = self.terms[i]
            d = loads.D[s, i, :]
            ks = [k for k in range(self.p.n) if d[k] != 0]
            cols = [np.array([self.m0 + k]) for k in ks]
            vals = [np.array([d[k]]) for k in ks]
            own = np.arange(off[i], off[i + 1])
            dead = self.dead[own]  # (never chosen: any finite coefficient)
            with np.errstate(invalid="ignore"):
                hi = np.where(dead, 0.0, t.hi[:, s] + TOL * (1 + np.abs(t.hi[:, s])))
                lo = np.where(dead, 0.0, t.lo[:, s] - TOL * (1 + np.abs(t.lo[:, s])))
            c = np.concatenate([*cols, own])
            tau0 = float(loads.tau0[s, i])
            rows.add(c, np.concatenate([*vals, -hi]), -tau0)
            rows.add(c, np.concatenate([*[-v for v in vals], lo]), tau0)


class _Slot:
    """One active configuration of the MILP, as requirements see it (`requirements.MilpSlot`):
    columns t_i (required torque bound) and u_i (usable speed) per joint, the binaries."""

    def __init__(self, milp: Milp, rows: Rows, cfg, *, t0: int, u0: int):
        n = milp.p.n
        self.milp, self.rows, self.cfg = milp, rows, cfg
        self.t = t0 + np.arange(n)
        self.u = u0 + np.arange(n)

    def x(self, i: int) -> np.ndarray:
        off = self.milp.offsets
        return np.arange(off[i], off[i + 1])

    def holding(self, i: int) -> tuple[np.ndarray, np.ndarray, float]:
        """b_i(x) = base_i + sum_l G[i, l] m_l, m_l the mass column of joint l: columns,
        coefficients, constant."""
        G, m0 = self.cfg.per_kg, self.milp.m0
        ms = [m for m in range(len(self.u)) if G[i, m] != 0]
        cols = np.array([m0 + m for m in ms], dtype=np.int64)
        return cols, G[i, ms].astype(float), float(self.cfg.base_torque[i])

    def torques_at(self, i: int, speed: float) -> np.ndarray:
        return torques_at_speed(self.milp.p.cands[i], speed)

    def add(self, cols, vals, rhs: float) -> None:
        self.rows.add(cols, vals, rhs)
