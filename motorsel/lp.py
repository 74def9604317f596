"""A small LP / MILP wrapper around HiGHS: the only module that imports highspy.

Problem and result are separate objects; infeasible is a status, never None or a print. HiGHS's
own output (its banner included) is switched off, so stdout stays clean for ``--json``.
"""

from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass

import numpy as np

from .errors import MotorselError

INF = np.inf


@dataclass(frozen=True)
class LPResult:
    """status: 'optimal', 'infeasible', 'unbounded' or another HiGHS model status (lower case)."""

    status: str
    x: np.ndarray | None
    objective: float | None

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


def solve(
    c,
    *,
    A_ub=None,
    b_ub=None,
    A_eq=None,
    b_eq=None,
    lower=None,
    upper=None,
    integer=None,
    maximize: bool = False,
    time_limit_s: float | None = None,
    mip_gap: float | None = None,
    threads: int | None = None,
    presolve: bool = True,
    start: tuple[np.ndarray, np.ndarray] | None = None,
) -> LPResult:
    """min (or max) c @ x  s.t.  A_ub x <= b_ub, A_eq x = b_eq, lower <= x <= upper.

    `lower`/`upper` default to -inf/+inf; `integer` is a boolean mask of integer variables.
    A_ub and A_eq may be dense arrays or scipy.sparse matrices. `mip_gap` = 0 asks HiGHS to prove
    optimality (relative and absolute gap 0, up to its feasibility tolerance). `presolve`:
    False skips HiGHS's presolve (the same answer; faster where presolving takes longer than
    the solve). `start`: (columns, values) of a feasible point, or of its integer part (HiGHS
    completes it), to start a MILP from (HiGHS checks it and ignores it where infeasible).
    """
    c = np.asarray(c, float).ravel()
    A, rlo, rup, lo, up = _stack(c.size, A_ub, b_ub, A_eq, b_eq, lower, upper)
    h = _highs(time_limit_s=time_limit_s, mip_gap=mip_gap, threads=threads)
    if not presolve:
        h.setOptionValue("presolve", "off")
    _pass_model(h, -c if maximize else c, A, rlo, rup, lo, up, integer)
    if start is not None:
        cols, vals = (np.asarray(a).ravel() for a in start)
        h.setSolution(len(cols), cols.astype(np.int32), vals.astype(float))
    return _result(h, c)


class ReusableLP:
    """One LP built once and solved many times with changed costs, bounds or coefficients:
    HiGHS keeps its basis between solves, so a changed objective or right-hand side starts
    from the last optimum (the grasp measures solve hundreds of LPs of one structure).

    Rows are A_ub x <= b_ub first, then A_eq x = b_eq, numbered in that order. Minimises
    c @ x; `solve(cost=...)` sets a new cost vector first.
    """

    def __init__(self, c, *, A_ub=None, b_ub=None, A_eq=None, b_eq=None, lower=None, upper=None):
        c = np.asarray(c, float).ravel()
        self.n = c.size
        A, rlo, rup, lo, up = _stack(self.n, A_ub, b_ub, A_eq, b_eq, lower, upper)
        self.m = A.shape[0]
        self.c = c.copy()
        self._h = _highs()
        _pass_model(self._h, c, A, rlo, rup, lo, up, None)
        self.solves = 0

    def set_cost(self, c) -> None:
        c = np.asarray(c, float).ravel()
        if c.size != self.n:
            raise MotorselError(f"cost vector of {c.size} values, expected {self.n}")
        changed = np.flatnonzero(c != self.c)
        if len(changed):
            self._h.changeColsCost(len(changed), changed.astype(np.int32), c[changed])
            self.c = c.copy()

    def set_row_bounds(self, rows, lower, upper) -> None:
        rows = np.asarray(rows, np.int32).ravel()
        lo = np.broadcast_to(np.asarray(lower, float), rows.shape).copy()
        up = np.broadcast_to(np.asarray(upper, float), rows.shape).copy()
        self._h.changeRowsBounds(len(rows), rows, lo, up)

    def set_col_bounds(self, cols, lower, upper) -> None:
        cols = np.asarray(cols, np.int32).ravel()
        lo = np.broadcast_to(np.asarray(lower, float), cols.shape).copy()
        up = np.broadcast_to(np.asarray(upper, float), cols.shape).copy()
        self._h.changeColsBounds(len(cols), cols, lo, up)

    def set_coefficient(self, row: int, col: int, value: float) -> None:
        self._h.changeCoeff(int(row), int(col), float(value))

    def solve(self, cost=None, *, cold: bool = False) -> LPResult:
        """`cold`: forget the last basis first, so the solve runs as on a model just passed (the
        same path and answer as `solve()` of a new LP, without building it again)."""
        if cost is not None:
            self.set_cost(cost)
        if cold:
            self._h.clearSolver()
        self.solves += 1
        return _result(self._h, self.c)


def _stack(n, A_ub, b_ub, A_eq, b_eq, lower, upper):
    """The rows of A_ub x <= b_ub and A_eq x = b_eq as one CSC matrix with row bounds."""
    import scipy.sparse as sp

    lo = np.full(n, -INF) if lower is None else np.asarray(lower, float).ravel()
    up = np.full(n, INF) if upper is None else np.asarray(upper, float).ravel()
    rows_A, rows_lo, rows_up = [], [], []
    if A_ub is not None and len(b_ub):
        rows_A.append(
            sp.csr_matrix(A_ub if sp.issparse(A_ub) else np.asarray(A_ub, float).reshape(-1, n))
        )
        rows_lo.append(np.full(len(b_ub), -INF))
        rows_up.append(np.asarray(b_ub, float).ravel())
    if A_eq is not None and len(b_eq):
        rows_A.append(
            sp.csr_matrix(A_eq if sp.issparse(A_eq) else np.asarray(A_eq, float).reshape(-1, n))
        )
        rows_lo.append(np.asarray(b_eq, float).ravel())
        rows_up.append(np.asarray(b_eq, float).ravel())
    A = sp.vstack(rows_A).tocsc() if rows_A else sp.csc_matrix((0, n))
    rlo = np.concatenate(rows_lo) if rows_lo else np.zeros(0)
    rup = np.concatenate(rows_up) if rows_up else np.zeros(0)
    return A, rlo, rup, lo, up


def _highs(*, time_limit_s=None, mip_gap=None, threads=None):
    import highspy

    with _stdout_silenced():  # HiGHS prints a banner on the first Highs() of a process
        h = highspy.Highs()
        h.setOptionValue("output_flag", bool(os.environ.get("MOTORSEL_HIGHS_LOG")))
    if time_limit_s is not None:
        h.setOptionValue("time_limit", float(time_limit_s))
    if mip_gap is not None:
        h.setOptionValue("mip_rel_gap", float(mip_gap))
        h.setOptionValue("mip_abs_gap", max(float(mip_gap), 1e-9))
    if threads is not None:  # the thread pool is per process: rebuild it at the new size
        highspy.Highs.resetGlobalScheduler(True)
        h.setOptionValue("threads", int(threads))
    return h


def _pass_model(h, cost, A, rlo, rup, lo, up, integer) -> None:
    import highspy

    lp = highspy.HighsLp()
    lp.num_col_ = len(cost)
    lp.num_row_ = A.shape[0]
    lp.col_cost_ = cost
    lp.col_lower_ = lo
    lp.col_upper_ = up
    lp.row_lower_ = rlo
    lp.row_upper_ = rup
    A.sum_duplicates()
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = A.indptr.astype(np.int32)
    lp.a_matrix_.index_ = A.indices.astype(np.int32)
    lp.a_matrix_.value_ = A.data.astype(float)
    if integer is not None and np.any(integer):
        lp.integrality_ = [
            highspy.HighsVarType.kInteger if flag else highspy.HighsVarType.kContinuous
            for flag in np.asarray(integer, bool)
        ]
    h.passModel(lp)


def _result(h, c) -> LPResult:
    """Run HiGHS and read its status: `c` is the caller's cost (for the objective's sign)."""
    import highspy

    run = h.run()
    status = h.modelStatusToString(h.getModelStatus()).lower()
    if run == highspy.HighsStatus.kError or status in (
        "not set",
        "load error",
        "model error",
        "solve error",
        "postsolve error",
    ):
        raise MotorselError(f"HiGHS could not solve the problem (status: {status})")
    if status == "optimal":
        x = np.array(h.getSolution().col_value)
        obj = float(c @ x)
        return LPResult("optimal", x, obj)
    if "infeasible" in status and "unbounded" not in status:
        return LPResult("infeasible", None, None)
    if "unbounded" in status:
        return LPResult("unbounded", None, None)
    return LPResult(status, None, None)


@contextlib.contextmanager
def _stdout_silenced():
    """Point file descriptor 1 at /dev/null for the duration (C++ output bypasses sys.stdout,
    and goes to descriptor 1 even where sys.stdout is another one, as under pytest's capfd)."""
    fd = 1
    sys.stdout.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), fd)
            yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
