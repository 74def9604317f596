"""Pruning: candidates that cannot be in any feasible or optimal assignment are removed
before the MILP (infeasible ones, and dominated ones: where more mass may help another joint,
the dominating drive carries their mass into the MILP, `slack`)."""

from __future__ import annotations

import copy
import dataclasses
from collections import Counter
from dataclasses import dataclass

import numpy as np

from .. import tolerances
from . import coupled, slack
from .candidates import CandidateSet, back_efficiencies
from .dominance import dominance_arrays, own_mass_inert, undominated_indices
from .problem import Problem, torque_bounds, update_mass_range

DOMINATED = "dominated (heavier and weaker than another)"


def prune(p: Problem, rejected: list[Counter], cap: float | None = None,
          incumbent=None, screened: bool = False) -> float | None:  # fmt: skip
    """Remove candidates that cannot be in any feasible or optimal assignment. `cap`: where
    the motion's torques depend on the drives' masses, keep only the candidates of sets below
    `cap` times the mass of a feasible set found quickly (`incumbent(p)`: a list of candidate
    positions or None; `run.incumbent`, which searches, hence given, not imported), and return
    that bound [kg] (None: no bound). `screened`: `target_free_screens` has been run (or its
    candidates reused: `Reuse`)."""
    n = p.n
    bound = None
    cases = p.task.load_cases
    if not screened:
        target_free_screens(p, rejected)
    masses_load = bool(cases) and bool(p.task.drive_masses)  # the cases' torques: the masses'
    if p.coupled:  # the motion's torques depend on the drives' masses: after the static
        _static_screens(p, rejected)  # (first: they narrow the masses' ranges at little cost)
        if all(len(c) for c in p.cands):  # the bearings again, on the narrower ranges
            bearing_screen(p, rejected)
        if masses_load and all(len(c) for c in p.cands):
            load_case_interval_screen(p, rejected)
        if cap is not None and incumbent is not None and all(len(c) for c in p.cands):
            quick = incumbent(p)
            if quick is not None:
                bound = cap * float(sum(p.cands[i].mass[c] for i, c in enumerate(quick)))
                p.incumbent = [(p.cands[i][c].id, float(p.cands[i].mass[c]), float(p.cands[i].T[c]),
                                float(p.cands[i].W[c])) for i, c in enumerate(quick)]  # fmt: skip
                coupled.mass_cap(p, bound, rejected)
        if all(len(c) for c in p.cands):
            coupled.screen(p, rejected)
    _static_screens(p, rejected)
    if masses_load and all(len(c) for c in p.cands):
        load_case_interval_screen(p, rejected)
    if any(not c for c in p.cands):
        return bound
    # 2. dominance: d lighter (or equal), cheaper (or equal), envelope containing c's -> c out.
    #    Where the drives' masses count, d must pass every check of its joint that is not a row
    #    of the MILP whatever the other drives weigh (the motion: `coupled.safe`; the load
    #    cases: `load_cases_safe`; the output bearing: `bearing_safe`), and where more mass at
    #    this joint may lower another joint's torque d carries the mass of those it took out
    #    into the MILP (`slack`), which decides whether that mass is needed.
    joints = [i for i in range(n) if len(p.cands[i]) > 1]
    masses = bool(p.task.drive_masses)
    case_ok = load_cases_safe(p) if masses and cases else None
    most = most_tilts(p) if masses and _any_tilt_rating(p) else None
    held: list = [None] * n
    for i in joints:
        if p.coupled:
            lighter = not cases and coupled.mass_is_inert(p, i) and mass_never_helps(p, i)
        else:
            lighter = not cases and mass_never_helps(p, i)
        ok = None if case_ok is None else case_ok[i]
        pos, owner = dominance_keep(p, i, ok, most)
        dropped = len(p.cands[i]) - len(pos)
        if masses and not lighter and dropped:
            held[i] = slack.Held.of(p.cands[i], pos, owner)
        p.cands[i] = p.cands[i].take(pos)
        if dropped:
            rejected[i][DOMINATED] += dropped
    if any(h is not None for h in held):
        p.held = held
    update_mass_range(p)
    return bound


def dominance_keep(p: Problem, i: int, ok: np.ndarray | None = None,
                   most: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The positions of joint i's candidates the dominance filter keeps (those it compares
    first, then the others) and, per candidate, the position of the kept one that dominated it
    (-1: kept). Where the drives' masses count, only a candidate that passes what the MILP does
    not hold whatever the other drives weigh may take another's place: the load cases (`ok`,
    from `load_cases_safe`, where there are any), the output bearing (`bearing_safe`, over
    `most`, where a rating is given) and the motion (`coupled.safe`, asked lazily); or one of
    its twins (`Columns.twin_key`: the same gearhead and a motor alike in every value but its
    mass), which passes every check of the joint exactly where its twin does, as a drive's own
    mass loads only the joints before it (`dominance.own_mass_inert`)."""
    cs = p.cands[i]
    order, other, arrays = dominance_arrays(cs)
    owner = np.full(len(cs), -1, np.int64)
    by = np.full(len(order), -1, np.int64)
    if not p.task.drive_masses:
        kept = undominated_indices(*arrays, by=by)
    else:
        allow = np.ones(len(cs), bool) if ok is None else np.asarray(ok, bool)
        if most is not None:
            allow = allow & bearing_safe(p, i, most)

        def can(d: np.ndarray) -> np.ndarray:
            """Whether the candidates at sorted positions d may take another's place:
            `coupled.safe` (the motion whatever the masses) asked only for these."""
            at = order[d]
            out = allow[at].copy()
            if p.coupled and out.any():
                out[out] = coupled.safe(p, i, at[out])[at[out]]
            return out

        twins = cs.twin_key[order] if own_mass_inert(p, i) else None
        kept = undominated_indices(*arrays, can_dominate=can, by=by, twins=twins)
    out = np.flatnonzero(by >= 0)
    owner[order[out]] = order[by[out]]
    return np.concatenate([order[kept], other]), owner


def expand_held(p: Problem, i: int, c: int) -> np.ndarray:
    """Joint i's candidate c carries no other drive's mass any more: the drives it took out
    come back as candidates (appended; the others keep their positions), filtered among
    themselves as the pruning filtered them (`dominance_keep`: the ones a returned drive
    dominates stay out, carried by it). The positions of those that came back."""
    h = p.held[i]
    back = h.release(c)
    if not len(back):
        return np.zeros(0, np.int64)
    sub = dataclasses.replace(p, cands=[*p.cands[:i], h.full.take(back), *p.cands[i + 1 :]],
                              held=None)  # (the same ranges of the masses)
    case_ok = load_cases_safe(sub, only=i)[i] if p.task.load_cases else None
    most = most_tilts(p) if _any_tilt_rating(sub) else None
    pos, owner = dominance_keep(sub, i, case_ok, most)
    out = np.flatnonzero(owner >= 0)
    before = len(h.pos)
    h.admit(back[pos], back[out], back[owner[out]])
    p.cands[i] = h.full.take(h.pos)
    return np.arange(before, len(h.pos))


def _any_tilt_rating(p: Problem) -> bool:
    from .candidates import gear_procedure

    return any(len(cs) and not np.isnan(gear_procedure(cs)["tilt_cap"].astype(float)).all()
               for cs in p.cands)  # fmt: skip


def target_free_screens(p: Problem, rejected: list[Counter]) -> None:
    """The screens whose verdicts do not depend on the task's targets: the ratings a check of
    the motion or a load case needs, the load cases and the motion where the drives' masses do
    not count (joint by joint: the same torques whatever the drives)."""
    cases = p.task.load_cases
    if p.task.motion is not None or cases:
        unchecked_screen(p, rejected)
    if cases and not p.task.drive_masses:  # (with the masses counted: the exact check alone)
        load_case_screen(p, rejected)
    if p.task.motion is not None or cases:
        bearing_screen(p, rejected)
    if p.task.motion is not None and not p.coupled:  # (last: `motion_screen`)
        motion_screen(p, rejected)


@dataclass
class Reuse:
    """The candidates `target_free_screens` left, kept for the next search of the same task and
    catalogue that differs from it in its targets only (a front's levels: `pareto.front`). A
    task that differs in anything else (its margin, motion, drives' masses, ...) is screened
    anew, and kept in place of the old one."""

    task: object = None
    catalog: object = None
    kept: tuple | None = None  # (candidates per joint, rejected per joint, counts)
    hits: int = 0

    def _same(self, task, catalog) -> bool:
        if self.kept is None or catalog is not self.catalog or type(task) is not type(self.task):
            return False
        return all(getattr(task, f.name) is getattr(self.task, f.name)
                   for f in dataclasses.fields(task) if f.name != "targets")  # fmt: skip

    def get(self, task, catalog):
        """(candidates, rejected, counts) as copies, or None where the task is not the one kept."""
        if not self._same(task, catalog):
            return None
        self.hits += 1
        cands, rejected, counts = self.kept
        return list(cands), [Counter(r) for r in rejected], copy.deepcopy(counts)

    def keep(self, task, catalog, p: Problem, rejected: list[Counter], counts: dict) -> None:
        self.task, self.catalog = task, catalog
        self.kept = (list(p.cands), [Counter(r) for r in rejected], copy.deepcopy(counts))


def unchecked_found(p: Problem, i: int, cs: CandidateSet) -> dict[str, np.ndarray]:
    """Per reason, which of joint i's candidates `cs` lack a rating a check of the task needs
    (`candidates.unchecked_ratings`): a motion's (with the life where it asks one), else only
    the gearhead's peak limit the load cases need."""
    from .candidates import NO_GEAR_PEAK, unchecked_ratings

    mo = p.task.motion
    life = mo.life_h if mo is not None else None
    found = unchecked_ratings(cs, p.catalog, p.filters[i], p.objective, life_h=life)
    if mo is None:  # load cases only
        found = {k: v for k, v in found.items() if k == NO_GEAR_PEAK}
    return found


def unchecked_screen(p: Problem, rejected: list[Counter]) -> None:
    """Drop the candidates whose row lacks a rating one of the motion's checks needs (a
    continuous torque for the RMS, the gearhead's limits for the joint torque), unless the
    joint's filter allows them (`unchecked = "allow"`): a check not made is never passed."""
    for i, cs in enumerate(p.cands):
        if not len(cs) or p.filters[i].unchecked == "allow":
            continue
        drop = np.zeros(len(cs), bool)
        for reason, mask in unchecked_found(p, i, cs).items():
            new = mask & ~drop
            if new.any():
                rejected[i][f'{reason}; [search] unchecked = "allow" ranks it'] += int(new.sum())
            drop |= mask
        p.cands[i] = cs.take(~drop)
    update_mass_range(p)


def load_case_screen(p: Problem, rejected: list[Counter]) -> None:
    """Drop the candidates that fail a load case on their own (the joint torques of an
    emergency stop do not depend on the drives when their masses are not counted): the joint
    torque above the gearhead's limit for a rare peak, the motor side's points outside its
    range, a strain-wave gear's allowed number of momentary peaks below the case's count. As
    `load_cases.stop_checks`, all candidates at once, by the screens' tolerance."""
    from ..load_cases import stop_torques
    from ..motion import screen
    from .candidates import PROCEDURE, motion_arrays

    for case in p.task.load_cases:
        _, qd, qdd, tau = stop_torques(p.task, case, None)
        if not len(tau):
            continue
        steps = np.arange(len(tau), dtype=float)  # (no time axis: no RMS here)
        for i, cs in enumerate(p.cands):
            if not len(cs):
                continue
            ratio, eta, J, _, _, *rest = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
            proc = dict(zip(PROCEDURE, rest, strict=True))
            if case.kind == "rated_payload":
                cap = cs.T_gear  # the gearhead's rating in the search's mode
            else:  # an emergency stop: its limit for a rare peak
                cap = np.where(np.isnan(proc["peak_cap"]), np.inf, proc["peak_cap"])
            inf = np.full(len(cs), np.inf)
            keep = 1.0 - p.margin
            inside, _ = screen(tau[:, i], qd[:, i], qdd[:, i], steps, 0.0, 0.0, ratio, eta, J,
                               keep * cs.T_motor, cs.W, cs.alpha / keep, cs.beta, inf, keep * cap,
                               inf, eta_back=back_efficiencies(cs))  # fmt: skip
            ok = inside & ~_too_few_peaks(case, qd[:, i], ratio, proc)
            if (~ok).any():
                rejected[i][f"fails {case.name} ({case.what})"] += int((~ok).sum())
            p.cands[i] = cs.take(ok)
    update_mass_range(p)


def load_case_interval_screen(p: Problem, rejected: list[Counter], rounds: int = 3) -> None:
    """With the drives' masses counted: drop the candidates that fail a load case whatever
    masses the other joints' candidates carry. A drive's mass is a point mass at its joint, so
    the joint torques of a state are affine in the masses, tau(m) = tau(0) + sum_k m_k D_k
    (inverse dynamics with one unit mass at a time); over the box of the masses still possible
    each torque lies in an interval. An emergency stop's states do not depend on the masses:
    a candidate fails everywhere where even the least |torque| of the interval at some state
    breaks its gearhead's rare-peak limit, or the least |output-equivalent torque| (monotone
    in the joint torque, in both power directions) leaves its motor side's range. A rated-
    payload case's peak at joint i is max over poses of |g_i| + sum_k |M_ik| a_k, with g and M
    affine in the masses too: the least of each term over the box bounds it from below. Both
    by the screens' tolerance; the survivors are still checked exactly."""
    for _ in range(rounds):
        before = [len(cs) for cs in p.cands]
        for case in p.task.load_cases:
            if case.kind == "emergency_stop":
                _stop_interval_screen(p, case, rejected)
            else:
                _rated_interval_screen(p, case, rejected)
            if any(not len(cs) for cs in p.cands):
                update_mass_range(p)
                return
        update_mass_range(p)
        if [len(cs) for cs in p.cands] == before:
            return


def _too_few_peaks(case, qd_i: np.ndarray, ratio: np.ndarray, proc: dict,
                   tol: float | None = None) -> np.ndarray:  # fmt: skip
    """Per candidate, a strain-wave gear whose allowed number of momentary peaks at this stop's
    input speed is below the case's count (none where the case gives no count), by `tol`
    (default the screens')."""
    from ..load_cases import allowed_peaks

    if case.count is None:
        return np.zeros(len(ratio), bool)
    tol = _TOL if tol is None else tol
    n_in = np.abs(qd_i).max() * ratio * 60 / (2 * np.pi)
    return (proc["wave"] > 0) & (allowed_peaks(n_in, case.stop_time_s) < case.count * (1 - tol))


def _least_abs(mid: np.ndarray, rad: np.ndarray) -> np.ndarray:
    """min |x| over x in [mid - rad, mid + rad]."""
    return np.maximum(np.abs(mid) - rad, 0.0)


def _unit_mass_models(p: Problem, case):
    """The model loaded with the case's payload and no drive mass, then with 1 kg at each
    joint in turn (the affine map of the masses)."""
    robot = p.task.robot
    pay = p.task.payload_kg if case.payload_kg is None else case.payload_kg
    n = robot.n
    return robot.loaded_model(pay, np.zeros(n)), [robot.loaded_model(pay, np.eye(n)[k])
                                                  for k in range(n)]  # fmt: skip


_TOL = tolerances.SCREEN  # the screens' relative tolerance


def _stop_intervals(p: Problem, case):
    """An emergency stop's states (speeds qd, accelerations qdd; they do not depend on the
    drives) and the joint torques' intervals there over the masses' box, as mid and radius
    (S, n): tau(m) = tau(0) + sum_k m_k D_k, by inverse dynamics with one unit mass at a time;
    None where the case has no state."""
    from ..load_cases import stop_states

    robot = p.task.robot
    q, qd, qdd = stop_states(p.task, case)
    if not len(q):
        return None
    base, units = _unit_mass_models(p, case)
    t0 = np.array([robot.inverse_dynamics(base, *s) for s in zip(q, qd, qdd, strict=True)])
    D = np.array([[robot.inverse_dynamics(u, *s) for s in zip(q, qd, qdd, strict=True)]
                  for u in units]) - t0[None]  # (n, S, n): the torques of 1 kg at joint k
    mid_m, rad_m = (p.mass_lo + p.mass_hi) / 2, (p.mass_hi - p.mass_lo) / 2
    mid = t0 + np.einsum("k,ksi->si", mid_m, D)
    rad = np.einsum("k,ksi->si", rad_m, np.abs(D))
    return qd, qdd, mid, rad


def _rated_peaks(p: Problem, case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A rated-payload case's peak per joint, max over poses of |g_i| + sum_k |M_ik| a_k with g
    and M affine in the masses: its least and its most over the masses' box (each term's least
    and most), and the accelerations a [rad/s^2] (n,)."""
    robot = p.task.robot
    n = robot.n
    base, units = _unit_mass_models(p, case)
    rest = np.zeros(n)
    mid_m, rad_m = (p.mass_lo + p.mass_hi) / 2, (p.mass_hi - p.mass_lo) / 2
    acc = np.asarray(case.accel_rad_s2, float) * np.ones(n)
    least, most = np.zeros(n), np.zeros(n)
    for q in case.poses:
        g0, M0 = robot.inverse_dynamics(base, q, rest, rest), robot.mass_matrix(base, q)
        dg = np.array([robot.inverse_dynamics(u, q, rest, rest) for u in units]) - g0
        dM = np.array([robot.mass_matrix(u, q) for u in units]) - M0
        g_mid, g_rad = g0 + mid_m @ dg, rad_m @ np.abs(dg)
        M_mid = M0 + np.einsum("k,kij->ij", mid_m, dM)
        M_rad = np.einsum("k,kij->ij", rad_m, np.abs(dM))
        least = np.maximum(least, _least_abs(g_mid, g_rad) + _least_abs(M_mid, M_rad) @ acc)
        most = np.maximum(most, np.abs(g_mid) + g_rad + (np.abs(M_mid) + M_rad) @ acc)
    return least, most, acc


def _short_term_torque(cs: CandidateSet) -> np.ndarray:
    """Each candidate's motor side's torque at rest: its torque cap, or the sloped edge's at
    zero speed where that is lower."""
    line = cs.beta / np.where(cs.alpha > 0, cs.alpha, 1.0)
    return np.where(cs.alpha > 0, np.minimum(cs.T_motor, line), cs.T_motor)


def _stop_interval_screen(p: Problem, case, rejected: list[Counter]) -> None:
    from .candidates import PROCEDURE, motion_arrays

    states = _stop_intervals(p, case)
    if states is None:
        return
    qd, qdd, mid, rad = states
    keep = 1.0 - p.margin
    for i, cs in enumerate(p.cands):
        ratio, eta, J, _, _, *rest = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
        proc = dict(zip(PROCEDURE, rest, strict=True))
        cap = np.where(np.isnan(proc["peak_cap"]), np.inf, proc["peak_cap"])
        lo, hi = mid[:, i] - rad[:, i], mid[:, i] + rad[:, i]
        w = qd[:, i]
        # the gearhead, the speed and the peaks' count per candidate first (a number each);
        # the motor side's points only for those left, in blocks (candidates x states)
        bad = _least_abs(mid[:, i], rad[:, i]).max() > keep * cap * (1 + _TOL) + _TOL
        bad |= np.abs(w).max() > cs.W * (1 + _TOL) + _TOL
        bad |= _too_few_peaks(case, w, ratio, proc)
        back = back_efficiencies(cs)
        todo = np.flatnonzero(~bad & (cs.n_edges <= 1))
        for k in np.array_split(todo, max(1, -(-len(todo) // _BLOCK))):
            if not len(k):
                continue
            least_eq = _eq_extremes(lo, hi, w, qdd[:, i], ratio[k], eta[k], J[k], back[k])[0]
            least_eq /= keep
            col = (lambda x, k=k: np.asarray(x, float)[k, None])  # noqa: E731
            sloped = col(cs.alpha) * least_eq + np.abs(w) > col(cs.beta) * (1 + _TOL) + _TOL
            bad[k] |= ((least_eq > col(cs.T_motor) * (1 + _TOL) + _TOL) | sloped).any(axis=1)
        if bad.any():
            rejected[i][f"fails {case.name} ({case.what}) whatever the other drives weigh"] += (
                int(bad.sum()))
            p.cands[i] = cs.take(~bad)


_BLOCK = 4096  # candidates at a time where an array holds one value per state of a load case


def _eq_extremes(lo, hi, w, a, ratio, eta, J, back) -> tuple[np.ndarray, np.ndarray]:
    """The least and the largest |output-equivalent torque| per candidate and state for a
    joint torque anywhere in [lo, hi] at each state (speeds w, accelerations a): as
    `motion.drive_torque`, tau + i^2 eta J a where the motor drives and eta eta_b tau + i^2 eta
    J a where the load drives it, increasing in tau, so its extremes over the interval are at
    the ends."""
    r = (ratio**2 * eta * J)[:, None] * a[None, :]
    brake = (eta * back)[:, None]
    ends = []
    for t in (lo, hi):
        ends.append(np.where((t * w >= 0)[None, :], t[None, :], brake * t[None, :]) + r)
    eq_lo, eq_hi = ends
    least = np.where((eq_lo <= 0) & (eq_hi >= 0), 0.0, np.minimum(np.abs(eq_lo), np.abs(eq_hi)))
    return least, np.maximum(np.abs(eq_lo), np.abs(eq_hi))


def _rated_interval_screen(p: Problem, case, rejected: list[Counter]) -> None:
    from .candidates import motion_arrays

    least, _, acc = _rated_peaks(p, case)  # per joint: the least its peak can be
    keep = 1.0 - p.margin
    for i, cs in enumerate(p.cands):
        ratio, eta, J, *_ = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
        gear = least[i] > keep * cs.T_gear * (1 + _TOL) + _TOL
        # the motor side at rest: i eta tau_m = tau + i^2 eta J qdd_i, at least |tau| less the
        # rotor's share, within the short-term torque (the sloped edge's at zero speed)
        eq = np.maximum(least[i] - ratio**2 * eta * J * acc[i], 0.0) / keep
        motor = (cs.n_edges <= 1) & (eq > _short_term_torque(cs) * (1 + _TOL) + _TOL)
        bad = gear | motor
        if bad.any():
            rejected[i][f"fails {case.name} ({case.what}) whatever the other drives weigh"] += (
                int(bad.sum()))
            p.cands[i] = cs.take(~bad)


def load_cases_safe(p: Problem, only: int | None = None) -> list[np.ndarray]:
    """Per joint, which candidates pass every load case whatever the other drives weigh (each
    drive's mass anywhere in [p.mass_lo, p.mass_hi]): the mirror of
    `load_case_interval_screen`, at the unfavourable end of each interval and with the
    screens' tolerance against the candidate (a safe candidate passes the exact check). An
    emergency stop: the largest |joint torque| of each state's interval within the gearhead's
    rare-peak limit, the largest |output-equivalent torque| (increasing in the joint torque)
    within its motor side's range, the speed within reach, and a strain-wave gear's allowed
    peaks at least the case's count. A rated payload: max over poses of |g_i| + sum_k |M_ik|
    a_k at most the largest |g_i| and |M_ik| over the box, within the gearhead's rating, and
    with the rotor's share added within the motor side's short-term torque. Candidates of
    more than one sloped edge are never safe here (the screens do not model them). The
    output bearing: `bearing_safe`. `only`: of that joint's candidates only (the others read
    True)."""
    out = [np.ones(len(cs), bool) for cs in p.cands]
    joints = range(p.n) if only is None else [only]
    for case in p.task.load_cases:
        if case.kind == "emergency_stop":
            _stop_safe(p, case, out, joints)
        else:
            _rated_safe(p, case, out, joints)
    for i, cs in enumerate(p.cands):
        out[i] &= cs.n_edges <= 1
    return out


def _stop_safe(p: Problem, case, out: list[np.ndarray], joints) -> None:
    from .candidates import PROCEDURE, motion_arrays

    states = _stop_intervals(p, case)
    if states is None:
        return
    qd, qdd, mid, rad = states
    keep, tight = 1.0 - p.margin, 1.0 - _TOL
    for i in joints:
        cs = p.cands[i]
        if not len(cs):
            continue
        ratio, eta, J, _, _, *rest = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
        proc = dict(zip(PROCEDURE, rest, strict=True))
        cap = np.where(np.isnan(proc["peak_cap"]), np.inf, proc["peak_cap"])
        lo, hi = mid[:, i] - rad[:, i], mid[:, i] + rad[:, i]
        w = qd[:, i]
        ok = np.maximum(np.abs(lo), np.abs(hi)).max() <= keep * cap * tight
        ok &= np.abs(w).max() <= cs.W * tight
        ok &= ~_too_few_peaks(case, w, ratio, proc, tol=0.0)
        back = back_efficiencies(cs)
        todo = np.flatnonzero(ok & (cs.n_edges <= 1))
        for k in np.array_split(todo, max(1, -(-len(todo) // _BLOCK))):
            if not len(k):
                continue
            most_eq = _eq_extremes(lo, hi, w, qdd[:, i], ratio[k], eta[k], J[k], back[k])[1]
            most_eq /= keep
            col = (lambda x, k=k: np.asarray(x, float)[k, None])  # noqa: E731
            ok[k] &= (most_eq <= col(cs.T_motor) * tight).all(axis=1)
            ok[k] &= (col(cs.alpha) * most_eq + np.abs(w) <= col(cs.beta) * tight).all(axis=1)
        out[i] &= ok


def _rated_safe(p: Problem, case, out: list[np.ndarray], joints) -> None:
    from .candidates import motion_arrays

    _, most, acc = _rated_peaks(p, case)  # per joint: the most its peak can be
    keep, tight = 1.0 - p.margin, 1.0 - _TOL
    for i in joints:
        cs = p.cands[i]
        if not len(cs):
            continue
        ratio, eta, J, *_ = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
        ok = most[i] <= keep * cs.T_gear * tight
        eq = (most[i] + ratio**2 * eta * J * acc[i]) / keep  # (the rotor's share: either sign)
        out[i] &= ok & (eq <= _short_term_torque(cs) * tight)


BEARING_REASON = "the output bearing's tilting moment above the gearhead's rating"


def bearing_screen(p: Problem, rejected: list[Counter]) -> None:
    """Drop the candidates whose gearhead's output bearing is rated below the largest tilting
    moment the motion and the load cases put on it: with the drives' masses not counted the
    same whatever the drives (`motion.tilting_along`, `load_cases.case_tilts`); with them
    counted, the least it can be over the candidates' masses (`_least_tilt`: the motion and
    the emergency stops, whose states do not depend on the drives), the exact check deciding
    the rest (`assess`: a failing set is cut)."""
    from ..load_cases import case_tilts
    from ..motion import tilting_along
    from .candidates import gear_procedure

    if p.task.drive_masses:
        return _coupled_bearing_screen(p, rejected)

    caps = [gear_procedure(cs)["tilt_cap"].astype(float) for cs in p.cands]
    if all(np.isnan(c).all() for c in caps):
        return  # no row gives a rating: nothing to compute
    need = np.zeros(p.n)
    if p.task.motion is not None:
        need = np.maximum(need, tilting_along(p.task, None).max(axis=0))
    for case in p.task.load_cases:
        tilts = case_tilts(p.task, case, None)
        if len(tilts):
            need = np.maximum(need, tilts.max(axis=0))
    keep = 1.0 - p.margin  # the torque margin holds for the bearing's rating too
    for i, cs in enumerate(p.cands):
        bad = ~np.isnan(caps[i]) & (need[i] > keep * caps[i] * (1 + _TOL) + _TOL)
        if bad.any():
            rejected[i][BEARING_REASON] += int(bad.sum())
            p.cands[i] = cs.take(~bad)
    update_mass_range(p)


def _affine_parts(p: Problem, vectors):
    """`vectors(masses)` (rows, n, 3), affine in the masses, as M(mid) and, per joint k whose
    candidates' masses spread, (rad_k, U_k): M(m) = M(mid) + sum_k (m_k - mid_k) U_k."""
    n = p.n
    mid, rad = (p.mass_lo + p.mass_hi) / 2, (p.mass_hi - p.mass_lo) / 2
    zero = vectors(np.zeros(n))
    parts = []
    for k in range(n):
        if rad[k] > 0:
            unit = np.zeros(n)
            unit[k] = 1.0
            parts.append((rad[k], vectors(unit) - zero))
    return vectors(mid), parts


def _least_tilt(p: Problem, vectors) -> np.ndarray:
    """Per joint, the least its largest tilting moment can be over the candidates' masses
    (each drive's between p.mass_lo and p.mass_hi): `vectors(masses)` (rows, n, 3) is affine in
    the masses, M(m) = M(mid) + sum_k (m_k - mid_k) U_k, so with u the direction of M(mid),
    |M(m)| >= u . M(m) >= |M(mid)| - sum_k rad_k |u . U_k| at every row, and the largest over
    rows is at least the largest of these bounds."""
    at_mid, parts = _affine_parts(p, vectors)
    size = np.linalg.norm(at_mid, axis=2)
    u = at_mid / np.where(size > 0, size, 1.0)[:, :, None]
    bound = size - sum((r * np.abs(np.einsum("rjx,rjx->rj", u, U)) for r, U in parts),
                       np.zeros(size.shape))  # fmt: skip
    return bound.max(axis=0) if len(bound) else np.zeros(p.n)


def _most_tilt(p: Problem, vectors) -> np.ndarray:
    """Per joint, the most its largest tilting moment can be over the candidates' masses (the
    mirror of `_least_tilt`): |M(m)| <= |M(mid)| + sum_k rad_k |U_k| at every row."""
    at_mid, parts = _affine_parts(p, vectors)
    size = np.linalg.norm(at_mid, axis=2)
    bound = size
    for r, U in parts:
        bound = bound + r * np.linalg.norm(U, axis=2)
    return bound.max(axis=0) if len(bound) else np.zeros(p.n)


def bearing_safe(p: Problem, i: int, most: np.ndarray | None = None) -> np.ndarray:
    """Which of joint i's candidates pass the output bearing's check whatever the other drives
    weigh (no rating: the search does not fail it; else rated at least the most the moment can
    be along the motion and in every load case, `most_tilts`, or `most` where given): with
    `coupled.safe` and `load_cases_safe`, those that may take another's place in the dominance
    filter where the drives' masses count."""
    from .candidates import gear_procedure

    cap = gear_procedure(p.cands[i])["tilt_cap"].astype(float)
    if np.isnan(cap).all():
        return np.ones(len(cap), bool)
    most = most_tilts(p) if most is None else most
    return np.isnan(cap) | (most[i] <= (1.0 - p.margin) * cap * (1 - _TOL))


def most_tilts(p: Problem) -> np.ndarray:
    """Per joint, the most its output bearing's largest tilting moment can be over the drives'
    masses (`_most_tilt`): along the motion, at an emergency stop's states, and at a rated
    payload's poses over every corner of the accelerations (each corner's moments affine in
    the masses)."""
    from ..load_cases import corner_accelerations, rated_parts, stop_tilt_vectors
    from ..motion import tilting_vectors

    most = np.zeros(p.n)
    if p.task.motion is not None:
        most = np.maximum(most, _most_tilt(p, lambda m: tilting_vectors(p.task, m)))
    for case in p.task.load_cases:
        if case.kind != "rated_payload":
            most = np.maximum(most, _most_tilt(
                p, lambda m, c=case: stop_tilt_vectors(p.task, c, m)))  # fmt: skip
        elif len(case.poses):
            for corner in corner_accelerations(case, p.n):

                def vectors(m, c=case, a=corner):
                    b, per = rated_parts(p.task, c, m)
                    return b + np.einsum("k,pkjx->pjx", a, per)

                most = np.maximum(most, _most_tilt(p, vectors))
    return most


def _rated_vectors(p: Problem, case):
    """A rated-payload case's tilting moments as an affine function of the drives' masses:
    at each pose and joint the corner of the accelerations that is worst at the masses' mid
    range, kept (its moment is a lower bound of the worst over the corners at any masses)."""
    from ..load_cases import corner_accelerations, rated_tilt_parts

    robot, n = p.task.robot, p.n
    pay = p.task.payload_kg if case.payload_kg is None else case.payload_kg
    corners = corner_accelerations(case, n)

    def parts(masses):
        from ..motion import affine_in_masses

        return affine_in_masses(
            ("rated", id(p.task), id(case)), p.task,
            lambda m: rated_tilt_parts(robot, robot.loaded_model(pay, m), case), masses,
        )  # fmt: skip

    b, per = parts((p.mass_lo + p.mass_hi) / 2)
    m = b[:, None] + np.einsum("ck,pkjx->pcjx", corners, per)
    worst = corners[np.linalg.norm(m, axis=3).argmax(axis=1)]  # (pose, joint, k)

    def vectors(masses):
        b, per = parts(masses)
        return b + np.einsum("pjk,pkjx->pjx", worst, per)

    return vectors


def _coupled_bearing_screen(p: Problem, rejected: list[Counter]) -> None:
    from ..load_cases import stop_tilt_vectors
    from ..motion import tilting_vectors
    from .candidates import gear_procedure

    caps = [gear_procedure(cs)["tilt_cap"].astype(float) for cs in p.cands]
    if all(np.isnan(c).all() for c in caps):
        return
    keep = 1.0 - p.margin
    for _ in range(3):  # the mass ranges tighten as candidates go
        need = np.zeros(p.n)
        if p.task.motion is not None:
            need = np.maximum(need, _least_tilt(p, lambda m: tilting_vectors(p.task, m)))
        for case in p.task.load_cases:
            if case.kind != "rated_payload":
                need = np.maximum(need, _least_tilt(
                    p, lambda m, c=case: stop_tilt_vectors(p.task, c, m)))  # fmt: skip
            elif len(case.poses):
                need = np.maximum(need, _least_tilt(p, _rated_vectors(p, case)))
        dropped = 0
        for i, cs in enumerate(p.cands):
            cap = caps[i]
            bad = ~np.isnan(cap) & (need[i] > keep * cap * (1 + _TOL) + _TOL)
            if bad.any():
                rejected[i][BEARING_REASON + " whatever the other drives weigh"] += int(bad.sum())
                p.cands[i] = cs.take(~bad)
                caps[i] = cap[~bad]
                dropped += int(bad.sum())
        update_mass_range(p)
        if not dropped:
            break


GEAR_REASON = "fails the motion (the joint torque above the gearhead's rating)"
WAVE_AVERAGE_REASON = "fails the motion (average torque above the strain-wave gear's limit)"
MEAN_SPEED_REASON = "fails the motion (mean input speed above the gearhead's limit)"
LIFE_REASON = "fails the motion (strain-wave gear life L10 below the task's life_h)"


def motion_screen(p: Problem, rejected: list[Counter]) -> None:
    """Drop the candidates that fail the task's motion on their own: with the drives' masses
    not counted, a joint's torque along the motion is the same whatever the drives, and each
    candidate is checked (its envelope at every sample, its RMS against its continuous torque,
    its rotor inertia and efficiency included, its gearhead maker's procedure, its drive side)
    as `motion.motion_checks` does, many at once.

    The motion is the last screen of a candidate on its own before the dominance filter
    (`prune`), which keeps, of the candidates that pass every check, those no lighter one's
    envelope holds. So the candidates are checked in the filter's order, and one that a
    candidate already found to pass dominates is not checked at all: it is dropped as
    dominated, as the filter would drop it (`undominated_indices`, `check`). The same
    candidates are left; a tenfold catalogue of near copies costs little more than the
    shipped one."""
    tau, hold, _ = p.motion_loads()
    for i, cs in enumerate(p.cands):
        if len(cs):
            p.cands[i] = _motion_screen_joint(p, i, tau[:, i], hold[i], rejected[i])
    update_mass_range(p)


def _motion_screen_joint(p: Problem, i: int, tau: np.ndarray, hold: float,
                         rejected: Counter) -> CandidateSet:  # fmt: skip
    """`motion_screen` at joint i (`tau`: its torque along the motion, `hold`: at rest)."""
    from ..motion import (
        average_torque,
        first_pass,
        gear_holds,
        mean_over_cycle,
        screen,
        side_fails,
    )
    from .candidates import PROCEDURE, motion_arrays, procedure_fails, side_arrays

    mo = p.task.motion
    f = p.filters[i]
    keep = 1.0 - p.margin  # the torque margin holds for the peaks: the caps times keep
    # first the gearhead's peak, which needs no array but its limit (most fail it where the
    # torque is high), then every check for the rest
    gear = ~gear_holds(tau, hold, mo.dwell_s, keep * p.cands[i].T_gear)
    if gear.any():
        rejected[GEAR_REASON] += int(gear.sum())
    cs = p.cands[i].take(~gear)
    ratio, eta, J, T_cont, T_cont_gear, *rest = motion_arrays(cs, p.catalog, f, p.objective)
    proc = dict(zip(PROCEDURE, rest, strict=True))
    wave = proc["wave"] > 0
    limits = (ratio, eta, J, keep * cs.T_motor, cs.W, cs.alpha / keep, cs.beta,
              np.where(np.isnan(T_cont), np.inf, T_cont), keep * cs.T_gear,
              np.where(wave, np.inf, T_cont_gear),  # strain-wave: the average torque
              back_efficiencies(cs))  # fmt: skip
    w, acc = mo.velocities[:, i], mo.accelerations[:, i]
    # the gearhead maker's procedure: a strain-wave gear's average torque (the speed-
    # weighted cubic mean) and life, every gearhead's mean input speed where it has a limit
    t_av = float(average_torque(mo.times, tau, w))
    n_out = mean_over_cycle(mo.times, np.abs(w), mo.dwell_s) * 60 / (2 * np.pi)
    avg_bad, speed_bad, life_bad = procedure_fails(
        proc, ratio, T_cont_gear, t_av, n_out, mo.life_h, tolerances.SCREEN
    )
    proc_bad = avg_bad | speed_bad | life_bad
    del T_cont, T_cont_gear, rest, proc, wave  # (a large catalogue's arrays: in limits now)
    n = len(cs)
    inside, rms_ok, side_bad = np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, bool)
    checked = np.zeros(n, bool)

    def passes(k: np.ndarray) -> np.ndarray:
        """Check the candidates at positions k (every check of the motion); which pass."""
        checked[k] = True
        inside[k], rms_ok[k] = screen(
            tau, w, acc, mo.times, mo.dwell_s, hold,
            *[x[k] for x in limits[:-1]], eta_back=limits[-1][k], first=False,
        )  # fmt: skip
        # the drive side: voltage needed with the winding hot, the controller's currents,
        # the winding's temperature (`motion._side_checks`), where the rest passes
        kk = k[inside[k] & rms_ok[k] & ~proc_bad[k]]
        if len(kk):
            fails = side_fails(
                side_arrays(cs.take(kk), f), tau, w, acc, mo.times,
                mo.dwell_s, hold, ratio[kk], eta[kk], J[kk], mo.ambient_C,
                eta_back=limits[-1][kk],
            )  # fmt: skip
            for why, mask in fails.items():
                new = mask & ~side_bad[kk]
                if new.any():
                    rejected[why] += int(new.sum())
                side_bad[kk] |= mask
        return inside[k] & rms_ok[k] & ~proc_bad[k] & ~side_bad[k]

    # then the checks that need no pass along the whole motion: the gearhead maker's
    # procedure, then, for those that pass, the speed and the hardest samples
    # (`motion.first_pass`)
    fp = first_pass(tau, w, acc, hold, *limits[:7], limits[8], eta_back=limits[-1],
                    which=np.flatnonzero(~proc_bad))  # fmt: skip
    may = ~proc_bad & fp
    # then the rest in the dominance filter's order (the drives' masses do not count here:
    # the filter may take any lighter drive)
    order, other, arrays = dominance_arrays(cs, np.flatnonzero(may))
    passes(other)
    # (exact comparisons, eps 0: a drive dropped here has one that passes with caps at least
    # its own, so the static screens after, monotone in the caps, drop it wherever they drop
    # that one)
    kept = order[undominated_indices(*arrays, block=4096, check_block=256, eps=0.0,
                                     check=lambda ks: passes(order[ks]))]  # fmt: skip
    ok = inside & rms_ok & ~proc_bad & ~side_bad
    chosen = np.zeros(n, bool)
    chosen[kept], chosen[other] = True, ok[other]

    def count(why: str, mask: np.ndarray) -> None:  # why the others are out
        if mask.any():
            rejected[why] += int(mask.sum())

    for mask, why in ((avg_bad, WAVE_AVERAGE_REASON), (speed_bad, MEAN_SPEED_REASON),
                      (life_bad, LIFE_REASON)):  # fmt: skip
        count(why, mask)  # (not checked along the whole motion: it fails here)
    count("fails the motion (a point outside its envelope)",
          ~proc_bad & (~fp | checked & ~inside))  # fmt: skip
    count("fails the motion (RMS torque above its continuous torque)",
          checked & inside & ~rms_ok)  # fmt: skip
    count(DOMINATED, may & ~checked | ok & ~chosen)
    return cs.take(chosen)


def _static_screens(p: Problem, rejected: list[Counter]) -> None:
    n = p.n
    # 1. feasibility whatever the other joints carry (torque lower bounds, RVS speeds)
    for _ in range(3):  # bounds tighten as candidates go
        bounds = [torque_bounds(p, cfg) for cfg in p.cfgs]
        speeds = [cfg.rvs_speed for cfg in p.cfgs if cfg.rvs_speed is not None]
        for i in range(n):
            need_t = max(lo[i] for lo, _ in bounds) / max(1 - p.margin, 1e-12)
            need_w = max((float(w[i]) for w in speeds), default=-np.inf)
            T, W = p.cands[i].T, p.cands[i].W
            # (by the screens' tolerance: looser than the exact check's, never tighter)
            weak = T < need_t * (1 - _TOL)
            slow = ~weak & (need_w > W * (1 + _TOL))
            if weak.any():
                rejected[i]["cannot hold the required torque"] += int(weak.sum())
            if slow.any():
                rejected[i]["too slow for the required velocities"] += int(slow.sum())
            p.cands[i] = p.cands[i].take(~(weak | slow))
        update_mass_range(p)
        if any(not c for c in p.cands):
            return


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
