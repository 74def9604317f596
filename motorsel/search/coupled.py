"""A motion searched with the drives' masses in the model (docs/method.md, section 7.5): the
torque along the motion then depends on the drives chosen, but only linearly, and the checks
stay exact.

Inverse dynamics is linear in the masses of the drives (point masses at fixed places on the
links): at every point s of the motion, tau(s) = tau0(s) + D(s) m. A drive's own part (its rotor
and gearhead inertia through the ratio, its efficiency in the direction the power flows) turns
the joint torque tau into the output-equivalent torque g(tau) = f(tau) + r, f(tau) = tau where
the motor drives the load and eta eta_b tau where the load drives it (eta_b the backdriving
efficiency, the forward one where the row gives none), r = eta i^2 J qdd. f is
increasing, so the motor side's condition |g(tau)| <= A (A: its torque at that speed) is an
interval of the joint torque, and so is the gearhead's |tau| <= T_gear (its output carries the
joint torque in both power directions): their meet lo <= tau <= hi, per drive and point;
with one drive chosen per joint (binaries x, sum 1), `tau0 + D m(x) <= sum_c hi_c x_c` and
`>= sum_c lo_c x_c` are exact linear rows of the MILP, added lazily for the points an answer
breaks. The RMS torque over the cycle is checked exactly on every answer; a failure cuts the
failing drive together with the masses it carried (a no-good over that joint and the joints
whose masses load it, which no other choice affects)."""

from __future__ import annotations

import dataclasses
from collections import Counter
from dataclasses import dataclass

import numpy as np

from .. import tolerances
from ..motion import MassLoads
from .candidates import PROCEDURE, CandidateSet, back_efficiencies, side_arrays
from .problem import available_torque

# a drive that fails a check over the whole cycle whatever the masses in range
CYCLE_REASON = (
    "fails the motion (over the cycle: its RMS, a strain-wave gear's average torque, the mean "
    "input speed or the life)"
)
RPM_PER = 60 / (2 * np.pi)  # rpm per rad/s
TOL = tolerances.SCREEN  # relative: the screens and rows are looser than the exact check


def _finv(y: np.ndarray, speed: np.ndarray, brake: np.ndarray) -> np.ndarray:
    """The joint torque tau with f(tau) = y: y where y and the speed have the same sign (the
    motor drives), y / (eta eta_b) where not (the load drives the motor)."""
    return np.where(y * speed >= 0, y, y / brake)


@dataclass
class JointTerms:
    """One joint's candidates along the motion: the feasible joint-torque interval per point,
    and what the output-equivalent torque adds (r: the rotor's inertia through the ratio) and
    scales (eta eta_b where the load drives the motor) on the samples."""

    lo: np.ndarray  # (K, P) [N*m]
    hi: np.ndarray
    r: np.ndarray  # (K, P) eta i^2 J qdd (0 at the holding point)
    brake: np.ndarray  # (K, 1) eta eta_b: f(tau) / tau where the load drives the motor
    T_cont: np.ndarray  # (K,) the motor side's continuous torque (inf where the drive has none)
    T_cont_gear: np.ndarray  # (K,) the gearhead's continuous output torque (inf: none)
    ratio: np.ndarray  # (K,)
    proc: dict  # `candidates.gear_procedure`'s arrays (strain-wave average torque, n_av, life)
    eta: np.ndarray  # (K,) the forward efficiency (the motor's current: tau_eq / (i eta kt))

    def take(self, which: np.ndarray) -> JointTerms:
        """The terms of the candidates at positions `which` (indices or a boolean mask)."""
        return JointTerms(self.lo[which], self.hi[which], self.r[which], self.brake[which],
                          self.T_cont[which], self.T_cont_gear[which], self.ratio[which],
                          {key: v[which] for key, v in self.proc.items()},
                          self.eta[which])  # fmt: skip


def joint_terms(
    cs: CandidateSet, arrays, loads: MassLoads, i: int, pts=None, margin: float = 0.0
) -> JointTerms:
    """`JointTerms` of joint i's candidates `cs` (`arrays`: `candidates.motion_arrays`) at the
    motion's points `pts` (default all): the interval of the motor side's envelope, |g(tau)| <=
    A, met with the gearhead's, |tau| <= T_gear (the joint torque is what its output carries)."""
    ratio, eta, J, T_cont, T_cont_gear, *rest = (np.asarray(a, float) for a in arrays)
    proc = dict(zip(PROCEDURE, rest, strict=True))
    proc["wave"] = proc["wave"] > 0
    pts = slice(None) if pts is None else pts
    speed, accel = loads.speed[pts, i], loads.accel[pts, i]
    keep = 1.0 - margin  # the torque margin holds for the peaks: |g| <= keep A, |tau| <= keep T_g
    A = keep * available_torque(cs, speed, motor_side=True)
    r = (eta * ratio**2 * J)[:, None] * accel[None, :]
    brake = (eta * back_efficiencies(cs))[:, None]
    T_gear = keep * cs.T_gear[:, None]
    with np.errstate(invalid="ignore"):
        lo = np.maximum(_finv(-A - r, speed[None, :], brake), -T_gear)
        hi = np.minimum(_finv(A - r, speed[None, :], brake), T_gear)
    empty = ~np.isfinite(A)
    lo[empty], hi[empty] = np.inf, -np.inf
    T_cont = np.where(np.isnan(T_cont), np.inf, T_cont)
    return JointTerms(lo, hi, r, brake, T_cont, T_cont_gear, ratio, proc, eta)


def hard_points(loads: MassLoads, i: int, a: np.ndarray, b: np.ndarray, k: int = 8):
    """The points most likely to break a drive at joint i whatever it is: the largest torque
    (either end of its range), speed and acceleration, and the holding point."""
    pick = [np.argsort(-np.maximum(np.abs(a), np.abs(b)))[:k],
            np.argsort(-np.abs(loads.speed[:, i]))[:k], np.argsort(-np.abs(loads.accel[:, i]))[:k],
            np.arange(loads.samples, len(a))]  # fmt: skip
    return np.unique(np.concatenate(pick))


def g_range(t: JointTerms, loads: MassLoads, i: int, a: np.ndarray, b: np.ndarray):
    """The least and the largest |g(tau)| per candidate and point for tau in [a, b] (g is
    increasing, so its extremes are at the ends)."""
    s = loads.speed[:, i][None, :]
    ga = np.where(a[None, :] * s >= 0, a[None, :], t.brake * a[None, :]) + t.r
    gb = np.where(b[None, :] * s >= 0, b[None, :], t.brake * b[None, :]) + t.r
    least = np.where((ga <= 0) & (gb >= 0), 0.0, np.minimum(np.abs(ga), np.abs(gb)))
    return least, np.maximum(np.abs(ga), np.abs(gb))


def tau_range(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The least and the largest |tau| per point for tau in [a, b], as (1, P) rows."""
    least = np.where((a <= 0) & (b >= 0), 0.0, np.minimum(np.abs(a), np.abs(b)))
    return least[None, :], np.maximum(np.abs(a), np.abs(b))[None, :]


def cool(t: JointTerms, g_abs: np.ndarray, tau_abs: np.ndarray, mo, speed: np.ndarray,
         samples: int, loose: bool = False, side: dict | None = None,
         upper: bool = False) -> np.ndarray:  # fmt: skip
    """Per candidate, the checks over the whole cycle, from |g| per candidate and point `g_abs`
    (K, P) and |tau| per point `tau_abs` (1, P) (the least or the largest over the masses, for
    a screen or `safe`): the motor side's RMS within its continuous torque; the joint torque's
    RMS within the gearhead's continuous torque, or for a strain-wave gear its speed-weighted
    cubic mean within the limit for average torque; the mean input speed within its limit
    where the row gives one; a strain-wave gear's life L10 at least `mo.life_h` where the task
    sets it (`loose`: by `TOL`, for the screens)."""
    from ..motion import average_torque, mean_over_cycle
    from .candidates import procedure_fails

    tol = TOL if loose else 0.0
    ok = rms_of(g_abs, mo.times, mo.dwell_s, samples) <= t.T_cont * (1 + tol) + tol
    tau_rms = rms_of(tau_abs, mo.times, mo.dwell_s, samples)  # (a strain-wave gear: below)
    ok &= t.proc["wave"] | (tau_rms <= t.T_cont_gear * (1 + tol) + tol)
    t_av = average_torque(mo.times, tau_abs[:, :samples], speed[:samples])
    n_out = mean_over_cycle(mo.times, np.abs(speed[:samples]), mo.dwell_s) * RPM_PER
    for fails in procedure_fails(t.proc, t.ratio, t.T_cont_gear, t_av, n_out,
                                 mo.life_h, tol):  # fmt: skip
        ok &= ~fails
    if side is not None and ok.any():  # the drive side's checks, on bounds of the current
        from ..motion import side_bound_fails  # (`upper`: the largest), for those left

        k = np.flatnonzero(ok)
        ok[k] = ~side_bound_fails({key: v[k] for key, v in side.items()}, g_abs[k], t.ratio[k],
                                  t.eta[k], speed, mo.times, mo.dwell_s, samples, mo.ambient_C,
                                  upper, tol)  # fmt: skip
    return ok


def rms_of(values: np.ndarray, times: np.ndarray, dwell_s: float, samples: int) -> np.ndarray:
    """`motion.rms` per row of (K, P) |torque| values: the samples, then the holding point."""
    from ..motion import rms

    hold = values[:, samples] if values.shape[1] > samples else np.zeros(len(values))
    return rms(times, values[:, :samples], dwell_s, hold, axis=1)


def _meets(t: JointTerms, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per candidate: its interval meets the torque range [a, b] at every point (a little
    loose, `TOL`)."""
    return ((t.hi + TOL * (1 + np.abs(t.hi)) >= a) & (t.lo - TOL * (1 + np.abs(t.lo)) <= b)).all(
        axis=1
    )


def screen(p, rejected: list[Counter], chunk: int = 2048) -> None:
    """Drop the candidates that fail the motion whatever masses the other joints' candidates
    give (their torque interval misses the joint's torque range at some point, or their RMS
    torque at the most favourable masses exceeds their continuous torque), three passes as the
    mass ranges tighten."""
    from .candidates import motion_arrays
    from .problem import update_mass_range

    loads = p.coupled_loads()
    mo = p.task.motion
    boxes: dict[int, tuple] = {}
    for _ in range(3):
        for i, cs in enumerate(p.cands):
            if not len(cs):
                continue
            a, b = loads.box(p.mass_lo, p.mass_hi, i, p.mass_budget)
            if i in boxes and np.array_equal(boxes[i][0], a) and np.array_equal(boxes[i][1], b):
                continue  # the same torque range as in the last pass: the same survivors
            boxes[i] = (a, b)
            hard = hard_points(loads, i, a, b)
            keep, hot = np.ones(len(cs), bool), np.zeros(len(cs), bool)
            fast = np.abs(loads.speed[:, i]).max() <= cs.W * (1 + TOL) + TOL
            # the gearhead's limit first, a number per candidate: where the least |torque| over
            # the masses at some point is above it, no interval can meet the range (`_meets`)
            cap = (1.0 - p.margin) * cs.T_gear
            fast &= tau_range(a, b)[0].max() <= cap + TOL * (1 + cap)
            arrays = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
            side = side_arrays(cs, p.filters[i])

            is_safe = np.zeros(len(cs), bool)

            def check(k: np.ndarray, i=i, cs=cs, a=a, b=b, hard=hard, fast=fast, arrays=arrays,
                      side=side, keep=keep, hot=hot, is_safe=is_safe) -> np.ndarray:  # fmt: skip
                """Which of the candidates at positions k pass the screen (the others marked
                out: `keep`, and `hot` where the cycle's checks fail them), and of those which
                pass whatever the masses (`is_safe`, as `safe` decides it, on the same terms)."""
                k = np.asarray(k)
                passed = np.zeros(len(cs), bool)
                for s in range(0, len(k), chunk):
                    c = k[s : s + chunk]
                    c = c[fast[c]]
                    if len(c):  # first at the few hardest points, the whole motion for the rest
                        t = joint_terms(
                            cs.take(c), [x[c] for x in arrays], loads, i, hard, margin=p.margin
                        )
                        c = c[_meets(t, a[hard], b[hard])]
                    if not len(c):
                        continue
                    t = joint_terms(cs.take(c), [x[c] for x in arrays], loads, i, margin=p.margin)
                    meets = _meets(t, a, b)
                    c, t = c[meets], t.take(meets)
                    least, most = g_range(t, loads, i, a, b)
                    side_c = {key: v[c] for key, v in side.items()}
                    ok = cool(t, least, tau_range(a, b)[0], mo, loads.speed[:, i], loads.samples,
                              loose=True, side=side_c)  # fmt: skip
                    passed[c[ok]] = True
                    hot[c[~ok]] = True
                    w = np.flatnonzero(ok)  # (of those, which pass whatever the masses)
                    is_safe[c[w[_holds(t.take(w), most[w], a, b, loads, i, mo,
                                       {key: v[w] for key, v in side_c.items()})]]] = True
                keep[k[~passed[k]]] = False
                return passed[k]

            _screen_in_order(p, i, check, is_safe)
            out = ~keep & ~hot
            if out.any():
                rejected[i]["fails the motion (a point outside its envelope)"] += int(out.sum())
            if hot.any():
                rejected[i][CYCLE_REASON] += int(hot.sum())
            p.cands[i] = cs.take(keep)
        update_mass_range(p)


def _screen_in_order(p, i: int, check, is_safe: np.ndarray) -> None:
    """Screen joint i's candidates (`check`: positions -> which pass, setting `is_safe` of
    those that pass whatever the masses) in the dominance filter's order, and not those that
    a candidate already found to pass dominates and may take the place of (it is safe, or it
    is their twin, whose verdict is theirs): they stay candidates, unscreened, and the
    dominance filter takes them out after the screens (a screen only ever removes; what it
    leaves, the exact checks decide)."""
    from .dominance import dominance_arrays, own_mass_inert, undominated_indices

    cs = p.cands[i]
    order, other, arrays = dominance_arrays(cs)
    twins = cs.twin_key[order] if own_mass_inert(p, i) else None
    undominated_indices(*arrays, check=lambda d: check(order[d]), block=4096, check_block=1024,
                        can_dominate=lambda d: is_safe[order[d]], twins=twins)  # fmt: skip
    if len(other):
        check(other)


def safe(p, i: int, which: np.ndarray | None = None, chunk: int = 4096) -> np.ndarray:
    """Which of joint i's candidates pass the motion for every mass the other joints'
    candidates can give (their interval holds the joint's whole torque range at every point,
    their RMS at the least favourable masses is within their continuous torque): only these
    may take another's place in the dominance filter. `which`: decide only for these positions
    (the others read False); in blocks of `chunk` candidates (memory: candidates x points)."""
    from .candidates import motion_arrays

    loads, mo, cs = p.coupled_loads(), p.task.motion, p.cands[i]
    if which is not None or len(cs) > chunk:
        which = np.arange(len(cs)) if which is None else np.asarray(which)
        out = np.zeros(len(cs), bool)
        for s in range(0, len(which), chunk):
            k = which[s : s + chunk]
            sub = dataclasses.replace(p, cands=[*p.cands[:i], cs.take(k), *p.cands[i + 1 :]],
                                      held=None)
            out[k] = safe(sub, i, chunk=chunk)
        return out
    a, b = loads.box(p.mass_lo, p.mass_hi, i, p.mass_budget)
    arrays = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
    hard = hard_points(loads, i, a, b)
    t = joint_terms(cs, arrays, loads, i, hard, margin=p.margin)
    k = np.flatnonzero(((t.lo <= a[hard]) & (t.hi >= b[hard])).all(axis=1))
    t = joint_terms(cs.take(k), [x[k] for x in arrays], loads, i, margin=p.margin)
    _, most = g_range(t, loads, i, a, b)
    side = {key: v[k] for key, v in side_arrays(cs, p.filters[i]).items()}
    out = np.zeros(len(cs), bool)
    out[k[_holds(t, most, a, b, loads, i, mo, side)]] = True
    return out


def _holds(t: JointTerms, most: np.ndarray, a: np.ndarray, b: np.ndarray, loads, i: int, mo,
           side: dict) -> np.ndarray:  # fmt: skip
    """Per candidate of `t`, whether it passes the motion whatever the masses in range: its
    interval holds the joint's whole torque range [a, b] at every point, and the cycle's
    checks pass at the largest |g| per point (`most`, from `g_range`) and |tau|."""
    ok = ((t.lo <= a) & (t.hi >= b)).all(axis=1)
    if ok.any():
        w = np.flatnonzero(ok)
        ok[w] = cool(t.take(w), most[w], tau_range(a, b)[1], mo, loads.speed[:, i],
                     loads.samples, side={key: v[w] for key, v in side.items()}, upper=True)
    return ok


def mass_is_inert(p, i: int) -> bool:
    """True if joint i's drive mass loads no joint anywhere (on the base: the first joint)."""
    loads = p.coupled_loads()
    static = all(not np.any(cfg.per_kg[:, i]) for cfg in p.cfgs)
    return static and not np.any(loads.D[:, :, i])


def terms_of(p) -> list[JointTerms]:
    """`JointTerms` of every joint's (pruned) candidates, for the MILP's rows."""
    from .candidates import motion_arrays

    loads = p.coupled_loads()
    return [
        joint_terms(
            cs, motion_arrays(cs, p.catalog, p.filters[i], p.objective), loads, i, margin=p.margin
        )
        for i, cs in enumerate(p.cands)
    ]


def worst_point(p, terms: list[JointTerms], choice: list[int], i: int) -> tuple[int, float]:
    """The point of the motion where joint i's chosen drive is furthest outside its interval
    (with the chosen drives' masses), and by how much [N*m] (<= 0: inside everywhere)."""
    masses = np.array([p.cands[k].mass[c] for k, c in enumerate(choice)])
    tau = p.coupled_loads().torques(masses)[:, i]
    t, c = terms[i], choice[i]
    by = np.maximum(tau - t.hi[c], t.lo[c] - tau)
    s = int(np.argmax(by))
    return s, float(by[s])


def initial_points(p, terms: list[JointTerms]) -> list[tuple[int, int]]:
    """Per joint, the points of largest and smallest torque at the middle of the mass ranges."""
    loads = p.coupled_loads()
    tau = loads.torques((p.mass_lo + p.mass_hi) / 2)
    out = set()
    for i in range(p.n):
        out.add((i, int(np.argmax(tau[:, i]))))
        out.add((i, int(np.argmin(tau[:, i]))))
    return sorted(out)


def no_good(p, choice: list[int], i: int) -> list[list[int]]:
    """A cut for joint i's drive failing the motion: not this drive at joint i together with
    drives of the same masses at every joint that loads it (the failure depends on nothing
    else); other joints free (empty lists)."""
    if p.task.load_cases:  # a load case may be loaded by masses the motion
        return [[c] for c in choice]  # never feels: cut this very set, nothing more
    cut: list[list[int]] = [[] for _ in range(p.n)]
    cut[i] = [choice[i]]
    for k in p.coupled_loads().loaded_by(i):
        if k == i:
            continue
        same = _same_mass(p, k, choice[k])
        cut[k] = [choice[k], *[int(c) for c in same if c != choice[k]]]
    return cut


def _same_mass(p, k: int, c: int) -> np.ndarray:
    """Joint k's candidates of candidate c's mass that carry no other drive's mass (`slack`:
    one that does stands for sets of other masses too, which a cut must not remove)."""
    cs = p.cands[k]
    same = cs.mass == cs.mass[c]
    h = p.held[k] if p.held is not None else None
    if h is not None:
        same &= h.u == 0
    return np.flatnonzero(same)


def bearing_cut(p, choice: list[int], i: int, need: float) -> list[list[int]]:
    """A cut for joint i's output bearing failing on a tilting moment `need` [N*m]: not any
    drive at joint i rated below it (less the torque margin, as the exact check), together
    with drives of the same masses at every joint beyond i (the moment depends on nothing else:
    the drives at i and before it sit on the links before the joint); the others free."""
    from .candidates import PROCEDURE, motion_arrays

    cs = p.cands[i]
    cap = dict(zip(PROCEDURE, motion_arrays(cs, p.catalog, p.filters[i], p.objective)[5:],
                   strict=True))["tilt_cap"]  # fmt: skip
    keep = 1.0 - p.margin
    with np.errstate(invalid="ignore"):
        weak = np.flatnonzero(~np.isnan(cap) & (need > keep * cap * (1 + 1e-9) + 1e-12))
    cut: list[list[int]] = [[] for _ in range(p.n)]
    cut[i] = sorted({int(choice[i]), *(int(c) for c in weak)})
    if p.task.drive_masses:
        for k in range(i + 1, p.n):
            cut[k] = sorted({int(choice[k]), *(int(c) for c in _same_mass(p, k, choice[k]))})
    return cut


def greedy(p) -> list[int] | None:
    """A feasible assignment found quickly, or None: from the last joint to the first (a
    joint's motion depends only on the drives beyond it), the lightest candidate that passes
    its motion with the drives already chosen beyond it; then the exact check of the whole."""
    from .assess import assess
    from .candidates import motion_arrays

    loads, mo = p.coupled_loads(), p.task.motion
    choice = [0] * p.n
    masses = np.zeros(p.n)
    for i in reversed(range(p.n)):
        cs = p.cands[i]
        tau = loads.torques(masses)[:, i]
        arrays = motion_arrays(cs, p.catalog, p.filters[i], p.objective)
        side_all = side_arrays(cs, p.filters[i])
        found = None
        order = np.argsort(cs.objective, kind="stable")
        hard = hard_points(loads, i, tau, tau)
        for s in range(0, len(cs), 512):
            k = order[s : s + 512]  # (first at the few hardest points, in the objective's order)
            t = joint_terms(cs.take(k), [x[k] for x in arrays], loads, i, hard, margin=p.margin)
            k = k[((t.lo <= tau[hard]) & (t.hi >= tau[hard])).all(axis=1)]
            if not len(k):
                continue
            t = joint_terms(cs.take(k), [x[k] for x in arrays], loads, i, margin=p.margin)
            inside = ((t.lo <= tau) & (t.hi >= tau)).all(axis=1)
            k, t = k[inside], t.take(inside)
            if not len(k):
                continue
            least, _ = g_range(t, loads, i, tau, tau)
            exact, _ = tau_range(tau, tau)
            side = {key: v[k] for key, v in side_all.items()}
            ok = cool(t, least, exact, mo, loads.speed[:, i], loads.samples, side=side,
                      upper=True)  # fmt: skip
            if ok.any():
                found = int(k[np.argmax(ok)])
                break
        if found is None:
            return None
        choice[i], masses[i] = found, cs.mass[found]
    return choice if assess(p, choice).feasible else None


def mass_cap(p, bound: float, rejected: list[Counter]) -> None:
    """Drop the candidates that cannot be in a set of total mass <= `bound` [kg] (their mass
    and the lightest of every other joint above it); the search checks afterwards that its
    answers lie below the bound, and searches again without it where not."""
    from .problem import update_mass_range

    p.mass_budget = bound
    for i, cs in enumerate(p.cands):
        room = bound - (p.mass_lo.sum() - p.mass_lo[i])
        heavy = cs.mass > room * (1 + 1e-12)
        if heavy.any():
            rejected[i][f"too heavy for a set below {bound:.4g} kg (the search's bound)"] += int(
                heavy.sum()
            )
            p.cands[i] = cs.take(~heavy)
    update_mass_range(p)


def ladder(cs: CandidateSet, lightest: int = 32) -> np.ndarray:
    """Positions of a few candidates spanning a joint's range: the `lightest` ones (the
    lightest of each class of twins, `Columns.twin_key`) and, in order of the objective, every
    one with more torque, or more speed, than all before it."""
    order = np.argsort(cs.objective, kind="stable")
    more_t = cs.T[order] > np.maximum.accumulate(np.r_[-np.inf, cs.T[order][:-1]])
    more_w = cs.W[order] > np.maximum.accumulate(np.r_[-np.inf, cs.W[order][:-1]])
    keep = more_t | more_w
    _, first = np.unique(cs.twin_key[order], return_index=True)
    first = np.sort(first)[:lightest]  # (positions in `order` of each class's lightest)
    keep[first] = True
    return np.sort(order[keep])
