"""The [motion] section: a motion of the arm as time-stamped joint positions, with the joint
speeds and accelerations given or computed from the samples (second-order finite differences,
`numpy.gradient` with second-order edges); or as joint-space way-points with a timing law
(rest-to-rest trapezoidal speed profiles under joint speed and acceleration limits, every joint
of a segment on one normalised profile so that they start and stop together), sampled with
exact speeds and accelerations; and an optional dwell at the last pose."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import TaskError
from ..limits import DEFAULT, MIN_STEP_S, MIN_STEP_SHARE, Limits
from .schema import check_keys, matrix, number, table, vector

MOTION_KEYS = frozenset(
    {
        "times_s",
        "positions",
        "velocities",
        "accelerations",
        "dwell_s",
        "ambient_C",
        "life_h",
        "max_winding_temperature_C",
        "waypoints",
        "profile",
        "max_speed_rad_s",
        "max_accel_rad_s2",
        "max_jerk_rad_s3",
        "sample_s",
        "pause_s",
        "segment_payload_kg",
        "segment_times_s",
        "tip_waypoints",
        "max_tip_speed_m_s",
        "max_tip_accel_m_s2",
        "max_tip_jerk_m_s3",
        "ik_initial",
        "legs",
        "time_scale",
    }
)
LEG_KEYS = frozenset(
    {"waypoints", "profile", "max_speed_rad_s", "max_accel_rad_s2", "max_jerk_rad_s3",
     "sample_s", "pause_s", "segment_payload_kg", "segment_times_s", "payload_kg", "dwell_s"}
)  # fmt: skip


@dataclass(frozen=True)
class Motion:
    """Samples k = 0..N-1 at times t_k [s]: joint positions q [rad], speeds qd [rad/s] and
    accelerations qdd [rad/s^2] (N x n each); then `dwell_s` [s] held at the last pose."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    dwell_s: float = 0.0
    derived: bool = True  # speeds and accelerations computed from the positions
    ambient_C: float = 25.0  # for the winding temperature
    law: str = ""  # how samples, speeds and accelerations came from a timing law, if they did
    payload_kg: np.ndarray | None = None  # (N,) per sample where segments differ, else None
    life_h: float | None = None  # the life the gears must reach on this cycle [h] (strain-wave L10)
    # the motors' maximum winding temperature [C] where their rows give none (else the maker's
    # default for the family, `electrical.winding_limit`)
    max_winding_temperature_C: float | None = None


AMBIENT_C = (-60.0, 200.0)  # the ambient temperatures a motion may give [C]


def _ambient(t: dict) -> float:
    lo, hi = AMBIENT_C
    x = number(t.get("ambient_C", 25.0), "motion.ambient_C")
    if not lo <= x <= hi:
        raise TaskError(
            f"motion.ambient_C: {x:g} C, expected an ambient temperature from {lo:g} to {hi:g} C"
        )
    return x


def read_motion(data, n: int, limits: Limits = DEFAULT) -> Motion | None:
    if data is None:
        return None
    t = table(data, "motion")
    check_keys(t, MOTION_KEYS, "motion")
    if "legs" in t:
        return _legs(t, n, limits)
    if "waypoints" in t:
        return _timed_waypoints(t, n, limits)
    if "tip_waypoints" in t:
        raise TaskError("motion.tip_waypoints: needs the robot (read by the task loader)")
    for k in ("times_s", "positions"):
        if k not in t:
            raise TaskError(f"motion.{k}: missing (a motion is times_s and positions)")
    times = vector(t["times_s"], "motion.times_s")
    if len(times) < 3:
        raise TaskError(f"motion.times_s: {len(times)} samples, expected at least 3")
    limits.check("motion_samples", len(times), "motion.times_s")
    if np.any(np.diff(times) <= 0):
        raise TaskError("motion.times_s: expected strictly increasing times")
    _check_steps(times)
    q = matrix(t["positions"], "motion.positions", cols=n, rows=len(times))
    given = [k for k in ("velocities", "accelerations") if k in t]
    if len(given) == 1:
        raise TaskError(f"motion.{given[0]}: give both velocities and accelerations, or neither")
    if given:
        qd = matrix(t["velocities"], "motion.velocities", cols=n, rows=len(times))
        qdd = matrix(t["accelerations"], "motion.accelerations", cols=n, rows=len(times))
    else:
        qd, qdd = differences(q, times, "motion.positions")
    dwell = number(t.get("dwell_s", 0.0), "motion.dwell_s", minimum=0.0)
    ambient = _ambient(t)
    return Motion(times, q, qd, qdd, dwell, not given, ambient)


TIME_SCALE = (0.01, 100.0)  # a cycle made this many times as long (a sweep's knob)


def with_time_scale(motion: Motion, data) -> Motion:
    """The motion with [motion] time_scale k applied (default 1): every sample's time and the
    dwell k times as long, its speeds / k and accelerations / k^2 (the same path, k times as
    slow: a cycle-time knob for sweeps)."""
    if motion is None or not isinstance(data, dict) or "time_scale" not in data:
        return motion
    lo, hi = TIME_SCALE
    k = number(data["time_scale"], "motion.time_scale", positive=True)
    if not lo <= k <= hi:
        raise TaskError(f"motion.time_scale: {k:g}, expected a factor from {lo:g} to {hi:g}")
    times = motion.times * k
    _check_steps(times, f"motion.time_scale = {k:g}: ")
    how = motion.law or ("from the positions by 2nd-order finite differences" if motion.derived
                         else "given")  # (as the motion's outputs name it)
    law = f"{how}; every time x{k:g} (time_scale)"
    return dataclasses.replace(
        motion, times=times, velocities=motion.velocities / k,
        accelerations=motion.accelerations / k**2, dwell_s=motion.dwell_s * k, law=law,
    )  # fmt: skip


def _check_steps(times: np.ndarray, cause: str = "") -> None:
    """Refuse time steps too short to take differences over: below MIN_STEP_S, or below
    MIN_STEP_SHARE of the motion's length (the sample times' own rounding); `cause` names what
    made them so (a time scale)."""
    steps = np.diff(times)
    length = float(times[-1] - times[0])
    floor = max(MIN_STEP_S, MIN_STEP_SHARE * length)
    k = int(np.argmin(steps))
    if steps[k] < floor:
        raise TaskError(
            f"{cause}motion.times_s: the step from sample {k} to {k + 1} is {steps[k]:.6g} s, "
            f"expected at least {floor:.6g} s (1e-6 s, and 1e-9 of the motion's {length:.4g} s)"
        )


def differences(q: np.ndarray, times: np.ndarray, key: str) -> tuple[np.ndarray, np.ndarray]:
    """Speeds and accelerations of the positions `q` at `times` (second-order finite
    differences); a TaskError naming `key` where they are not finite numbers."""
    with np.errstate(all="ignore"):
        qd = np.gradient(q, times, axis=0, edge_order=2)
        qdd = np.gradient(qd, times, axis=0, edge_order=2)
    if not (np.all(np.isfinite(qd)) and np.all(np.isfinite(qdd))):
        raise TaskError(
            f"{key}: the speeds or accelerations from these positions and times are not finite "
            "numbers (positions too large, or times too close)"
        )
    return qd, qdd


def _per_joint(value, key: str, n: int) -> np.ndarray:
    if isinstance(value, int | float) and not isinstance(value, bool):
        v = np.full(n, float(number(value, key, positive=True)))
    else:
        v = vector(value, key, n)
        if np.any(v <= 0):
            raise TaskError(f"{key}: expected values > 0")
    return v


def trapezoid(v: float, a: float) -> tuple[float, float]:
    """Rest-to-rest over a distance of 1 with speed <= v, acceleration <= a, in the least time:
    (acceleration time, total time); a triangle where v is not reached."""
    if v * v / a >= 1.0:
        ta = float(np.sqrt(1.0 / a))
        return ta, 2 * ta
    ta = v / a
    return ta, 2 * ta + (1.0 - v * v / a) / v


def _profile(t: np.ndarray, ta: float, T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normalised trapezoid s(t), s'(t), s''(t) from 0 to 1 in T with acceleration time ta."""
    peak = 1.0 / (T - ta)  # the cruise speed (the profile's area is 1)
    acc = peak / ta
    s = np.where(
        t < ta,
        0.5 * acc * t**2,
        np.where(t <= T - ta, 0.5 * acc * ta**2 + peak * (t - ta), 1.0 - 0.5 * acc * (T - t) ** 2),
    )
    sd = np.where(t < ta, acc * t, np.where(t <= T - ta, peak, acc * (T - t)))
    # at a corner the sample takes the harder side: the end of the acceleration (full speed and
    # full acceleration) and the start of the deceleration; the cruise between them asks less
    # (the torque is linear in the acceleration at a given state)
    sdd = np.where(t <= ta, acc, np.where(t < T - ta, 0.0, -acc))
    return s, sd, sdd


def scurve(v: float, a: float, j: float) -> list[tuple[float, float]]:
    """Rest-to-rest over a distance of 1 with speed <= v, acceleration <= a and jerk <= j in
    the least time: the seven phases (duration, jerk) of the jerk-limited profile (some of
    length 0). The acceleration phase to a speed V takes V/a + a/j where V >= a^2/j (the
    acceleration limit reached), else 2 sqrt(V/j), and covers V times half its time; V is v
    where two of them fit in the distance, else the V at which they fill it (bisection)."""

    def accel_phase(V: float) -> tuple[float, float]:  # (jerk time, constant-acceleration time)
        if V >= a * a / j:
            return a / j, V / a - a / j
        return float(np.sqrt(V / j)), 0.0

    def distance(V: float) -> float:  # of the acceleration and deceleration phases
        tj, tc = accel_phase(V)
        return V * (2 * tj + tc)

    V = v
    if distance(v) > 1.0:
        lo, hi = 0.0, v
        for _ in range(200):
            mid = (lo + hi) / 2
            lo, hi = (mid, hi) if distance(mid) <= 1.0 else (lo, mid)
        V = lo
    tj, tc = accel_phase(V)
    cruise = max(0.0, (1.0 - distance(V)) / V)
    return [(tj, j), (tc, 0.0), (tj, -j), (cruise, 0.0), (tj, -j), (tc, 0.0), (tj, j)]


def _phases_profile(t: np.ndarray, phases) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s, s', s'' at times t of a profile of piecewise-constant jerk from rest at 0."""
    s, sd, sdd = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
    x = v = acc = 0.0
    start = 0.0
    for k, (d, jerk) in enumerate(phases):
        end = start + d
        last = k == len(phases) - 1
        on = (t >= start) & ((t < end) | (last & (t <= end + 1e-12)))
        tau = t[on] - start
        s[on] = x + v * tau + acc * tau**2 / 2 + jerk * tau**3 / 6
        sd[on] = v + acc * tau + jerk * tau**2 / 2
        sdd[on] = acc + jerk * tau
        x, v, acc = (
            x + v * d + acc * d**2 / 2 + jerk * d**3 / 6,
            v + acc * d + jerk * d**2 / 2,
            (acc + jerk * d),
        )
        start = end
    return s, sd, sdd


def _law(t: dict, where: str, n: int | None, unit: str):
    """The timing law's profile and limits: speed, acceleration, jerk (None for trapezoidal),
    each one per joint (n) or one number (n None: along a tip path); `where` names the keys'
    prefix (`max_` for joints, `max_tip_` for a tip path)."""
    profile = t.get("profile", "trapezoidal")
    if profile not in ("trapezoidal", "s-curve"):
        raise TaskError(f"motion.profile: {profile!r}, expected 'trapezoidal' or 's-curve'")
    keys = [f"{where}speed_{unit}_s", f"{where}accel_{unit}_s2", f"{where}jerk_{unit}_s3"]
    need = keys[:2] + keys[2:] * (profile == "s-curve")
    for k in need:
        if k not in t:
            raise TaskError(f"motion.{k}: missing (a{'n' if profile == 's-curve' else ''} "
                            f"{profile} timing law needs {' and '.join(need)})")  # fmt: skip
    if profile == "trapezoidal" and keys[2] in t:
        raise TaskError(f"motion.{keys[2]}: only for profile = 's-curve'")

    def limit(k):
        if n is None:
            return np.array([number(t[k], f"motion.{k}", positive=True)])
        return _per_joint(t[k], f"motion.{k}", n)

    return profile, limit(keys[0]), limit(keys[1]), limit(keys[2]) if keys[2] in t else None


def _duration(v: float, a: float, j: float | None, jerk: bool) -> float:
    if not jerk:
        return trapezoid(v, a)[1]
    return float(sum(d for d, _ in scurve(v, a, j)))


def _speed_for_time(v: float, a: float, j: float | None, T: float, jerk: bool, key: str) -> float:
    """The peak speed (at most v) with which the profile, its acceleration (and jerk) at their
    limits, takes exactly T over the distance 1 (bisection: the time falls as the speed rises)."""
    fastest = _duration(v, a, j, jerk)
    if T < fastest * (1 - 1e-9):
        raise TaskError(
            f"{key}: {T:g} s is shorter than the {fastest:.4g} s the speed and acceleration "
            "limits allow for this segment"
        )
    lo, hi = 1e-12, v
    for _ in range(200):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if _duration(mid, a, j, jerk) < T else (mid, hi)
    return (lo + hi) / 2


PAUSE_EDGE_S = 1e-6  # the pause's first sample, just after the motion stops there


def _pause(times, q, qd, qdd, payload, start, duration, pose, held) -> None:
    """Samples of a pause at rest at `pose` from `start` for `duration` [s], holding `held`
    [kg]: one just after its start and one at its end, so that the torque is the holding
    torque throughout (and a change of payload a step, not a ramp)."""
    n = len(pose)
    for at in (start + min(PAUSE_EDGE_S, duration / 2), start + duration):
        times.append(np.array([at]))
        q.append(np.asarray(pose, float)[None, :])
        qd.append(np.zeros((1, n)))
        qdd.append(np.zeros((1, n)))
        payload.append(np.full(1, held))


def _check_sampling(plans, pauses: np.ndarray, dt: float, limits: Limits) -> None:
    """Refuse a sampling step longer than the motion, and a motion of more samples than the
    limit, before sampling it."""
    length = float(sum(p[2] for p in plans) + pauses.sum())
    if not np.isfinite(length):
        raise TaskError(
            "motion: the timing law's limits give a segment of endless duration; expected "
            "speed, acceleration (and jerk) limits that move the arm"
        )
    if dt > length:
        raise TaskError(
            f"motion.sample_s: {dt:g} s is longer than the motion ({length:.4g} s), expected a "
            "step of at most its length"
        )
    count = sum(p[2] / dt + len(p[3]) + 1 for p in plans) + 2 * np.count_nonzero(pauses) + 1
    why = f"the timing law takes {length:.4g} s, sampled every {dt:g} s"
    limits.check("motion_samples", count, "motion", why)


def _sample_segments(
    t: dict, w: np.ndarray, limits_of, jerk: bool, what: str, noun: str, limits: Limits = DEFAULT
):
    """Rest-to-rest segments between the points `w` (rows), each on one normalised profile
    whose limits `limits_of(d)` gives for its displacement d (speed, acceleration, jerk or
    None), sampled every `sample_s` and at every phase end; pauses at inner points and a payload
    per segment. Returns times, positions, speeds, accelerations, the payload per sample (None
    where not given) and a note on the pauses."""
    n = w.shape[1]
    dt = number(t.get("sample_s", 0.01), "motion.sample_s", positive=True)
    pauses = np.zeros(len(w))
    if "pause_s" in t:
        if len(w) <= 2:
            raise TaskError(f"motion.pause_s: only for inner {noun}s (there are none)")
        inner = vector(t["pause_s"], "motion.pause_s", len(w) - 2)
        if np.any(inner < 0):
            raise TaskError("motion.pause_s: expected values >= 0")
        pauses[1:-1] = inner
    given = None
    if "segment_times_s" in t:
        given = vector(t["segment_times_s"], "motion.segment_times_s", len(w) - 1)
        if np.any(given <= 0):
            raise TaskError("motion.segment_times_s: expected durations > 0")
    loads = None
    if "segment_payload_kg" in t:
        loads = vector(t["segment_payload_kg"], "motion.segment_payload_kg", len(w) - 1)
        if np.any(loads < 0):
            raise TaskError("motion.segment_payload_kg: expected masses >= 0")
    plans = []  # per segment: displacement, acceleration time, duration, phase ends, phases
    for k in range(len(w) - 1):
        dq = w[k + 1] - w[k]
        if not np.any(np.abs(dq) > 0):
            raise TaskError(f"motion.{what}[{k + 1}]: the same as {noun} {k}")
        v, a, j = limits_of(dq)
        if given is not None:  # slower than the limits allow: a lower peak speed fills the time
            v = _speed_for_time(v, a, j, float(given[k]), jerk, f"motion.segment_times_s[{k}]")
        ta, phases = 0.0, None
        if not jerk:
            ta, T = trapezoid(v, a)
            ends = [ta, T - ta]
        else:
            phases = scurve(v, a, j)
            ends = list(np.cumsum([d for d, _ in phases]))
            T = float(ends[-1])
        plans.append((dq, ta, T, ends, phases))
    _check_sampling(plans, pauses, dt, limits)
    times, q, qd, qdd = [np.zeros(1)], [w[:1]], [np.zeros((1, n))], [np.zeros((1, n))]
    payload = [np.full(1, loads[0] if loads is not None else np.nan)]
    start = 0.0
    for k, (dq, ta, T, ends, phases) in enumerate(plans):
        local = np.unique(np.r_[np.arange(dt, T, dt), T, ends])
        local = local[(local > 0) & (local <= T)]
        keep = np.r_[True, np.diff(local) > 1e-6 * dt]  # the grid and a phase end may coincide
        local = local[keep]
        s, sd, sdd = _profile(local, ta, T) if not jerk else _phases_profile(local, phases)
        if jerk:
            s[-1], sd[-1], sdd[-1] = 1.0, 0.0, 0.0  # at rest on the point (rounding)
        times.append(start + local)
        q.append(w[k] + np.outer(s, dq))
        qd.append(np.outer(sd, dq))
        qdd.append(np.outer(sdd, dq))
        payload.append(np.full(len(local), loads[k] if loads is not None else np.nan))
        start += T
        if pauses[k + 1] > 0:  # at rest on the point: samples at the pause's start and end
            held = np.nan  # while it pauses the arm holds the heavier of the two segments' loads
            if loads is not None:
                held = max(loads[k], loads[min(k + 1, len(loads) - 1)])
            _pause(times, q, qd, qdd, payload, start, pauses[k + 1], w[k + 1], held)
            start += pauses[k + 1]
    note = ""
    if pauses.any():
        note = f"; pauses at {noun}s " + ", ".join(
            f"{k} ({pauses[k]:g} s)" for k in np.flatnonzero(pauses)
        )
    if loads is not None:
        note += "; payload per segment " + ", ".join(f"{m:g}" for m in loads) + " kg"
    return (np.concatenate(times), np.vstack(q), np.vstack(qd), np.vstack(qdd),
            None if loads is None else np.concatenate(payload), note, dt)  # fmt: skip


def _timed_waypoints(t: dict, n: int, limits: Limits = DEFAULT) -> Motion:
    for k in ("times_s", "positions", "velocities", "accelerations", "tip_waypoints"):
        if k in t:
            raise TaskError(f"motion.{k}: give way-points with a timing law, or samples; not both")
    w = matrix(t["waypoints"], "motion.waypoints", cols=n)
    if len(w) < 2:
        raise TaskError(f"motion.waypoints: {len(w)} way-point(s), expected at least 2")
    profile, vmax, amax, jmax = _law(t, "max_", n, "rad")

    def limits_of(dq):  # the normalised profile's limits: the tightest joint's
        move = np.abs(dq) > 0
        v = float(np.min(vmax[move] / np.abs(dq[move])))
        a = float(np.min(amax[move] / np.abs(dq[move])))
        j = None if jmax is None else float(np.min(jmax[move] / np.abs(dq[move])))
        return v, a, j

    times, q, qd, qdd, payload, note, dt = _sample_segments(
        t, w, limits_of, jmax is not None, "waypoints", "way-point", limits
    )
    dwell = number(t.get("dwell_s", 0.0), "motion.dwell_s", minimum=0.0)
    ambient = _ambient(t)
    bounds = f"speed <= {_limits(vmax)} rad/s, acceleration <= {_limits(amax)} rad/s^2"
    if jmax is not None:
        bounds += f", jerk <= {_limits(jmax)} rad/s^3"
    law = f"from way-points by {'an s-curve' if jmax is not None else 'a trapezoidal'} timing "
    law += f"law ({bounds}), sampled every {dt:g} s{note}"
    return Motion(times, q, qd, qdd, dwell, False, ambient, law, payload)


def tip_path_motion(
    t: dict, robot, rows: list[int], q0: np.ndarray, hold: list[int], limits: Limits = DEFAULT
) -> Motion:
    """[motion] tip_waypoints: straight tip segments between the points (the task's
    translational components), each rest to rest on one profile along its length under the tip
    speed, acceleration (and jerk) limits; the joint positions by inverse kinematics at every
    sample, from `q0` on (each sample from the last: the path's closest solution), with the
    `hold` joints kept; the joint speeds and accelerations by second-order finite differences
    of the positions."""
    for k in ("times_s", "positions", "velocities", "accelerations", "waypoints"):
        if k in t:
            raise TaskError(f"motion.{k}: give tip_waypoints or {k}, not both")
    w = matrix(t["tip_waypoints"], "motion.tip_waypoints", cols=len(rows))
    if len(w) < 2:
        raise TaskError(f"motion.tip_waypoints: {len(w)} point(s), expected at least 2")
    profile, vmax, amax, jmax = _law(t, "max_tip_", None, "m")

    def limits_of(d):
        L = float(np.linalg.norm(d))
        return vmax[0] / L, amax[0] / L, None if jmax is None else jmax[0] / L

    times, x, _, _, payload, note, dt = _sample_segments(
        t, w, limits_of, jmax is not None, "tip_waypoints", "tip way-point", limits
    )
    q, miss = robot.follow_path(x, rows, q0, hold)
    if miss is not None:
        k, err = miss
        raise TaskError(
            f"motion.tip_waypoints: the path at {times[k]:.4g} s ({x[k].round(4).tolist()}) "
            f"is not reached by inverse kinematics (residual {err * 1e3:.3g} mm); is it in "
            "the workspace?"
        )
    qd, qdd = differences(q, times, "motion.tip_waypoints")
    dwell = number(t.get("dwell_s", 0.0), "motion.dwell_s", minimum=0.0)
    ambient = _ambient(t)
    bounds = f"tip speed <= {vmax[0]:g} m/s, acceleration <= {amax[0]:g} m/s^2"
    if jmax is not None:
        bounds += f", jerk <= {jmax[0]:g} m/s^3"
    kind = "an s-curve" if jmax is not None else "a trapezoidal"
    law = (
        f"from tip way-points: straight segments, {kind} timing law along each ({bounds}), "
        f"sampled every {dt:g} s{note}; joint positions by inverse kinematics, speeds and "
        "accelerations by 2nd-order finite differences"
    )
    return Motion(times, q, qd, qdd, dwell, True, ambient, law, payload)


def _legs(t: dict, n: int, limits: Limits = DEFAULT) -> Motion:
    """[[motion.legs]]: several motions one after the other, one duty cycle (a pick, a place, a
    return): each leg joint way-points with its own timing law and limits, its payload
    (`payload_kg`, default the task's) and a pause at its end (`dwell_s`); each leg starts where
    the last one ended. The cycle's `dwell_s` and `ambient_C` are the motion's."""
    for k in ("times_s", "positions", "velocities", "accelerations", "waypoints", "tip_waypoints"):
        if k in t:
            raise TaskError(f"motion.{k}: give legs or {k}, not both")
    legs = t["legs"]
    if not isinstance(legs, list) or not legs or not all(isinstance(x, dict) for x in legs):
        raise TaskError("motion.legs: expected [[motion.legs]] tables, at least one")
    parts, laws = [], []
    for k, leg in enumerate(legs):
        where = f"motion.legs[{k}]"
        check_keys(leg, LEG_KEYS, where)
        if "waypoints" not in leg:
            raise TaskError(f"{where}.waypoints: missing (a leg is joint way-points)")
        try:
            mo = _timed_waypoints({kk: v for kk, v in leg.items() if kk != "payload_kg"}, n, limits)
        except TaskError as e:
            raise TaskError(str(e).replace("motion.", f"{where}.", 1)) from None
        if parts and not np.allclose(mo.positions[0], parts[-1][0].positions[-1], atol=1e-9):
            raise TaskError(
                f"{where}.waypoints[0]: {mo.positions[0].tolist()}, expected where leg {k - 1} "
                f"ends, {parts[-1][0].positions[-1].tolist()}"
            )
        pay = (
            number(leg["payload_kg"], f"{where}.payload_kg", minimum=0.0)
            if "payload_kg" in leg
            else np.nan
        )
        parts.append((mo, pay))
        limits.check("motion_samples", sum(len(m.times) for m, _ in parts), "motion.legs")
        laws.append(f"leg {k}: {mo.law}" + (f"; {mo.dwell_s:g} s pause" if mo.dwell_s else ""))
    times, q, qd, qdd, payload = [], [], [], [], []
    start = 0.0
    for k, (mo, pay) in enumerate(parts):
        p = mo.payload_kg if mo.payload_kg is not None else np.full(len(mo.times), pay)
        p = np.where(np.isnan(p), pay, p)
        first = 0 if k == 0 else 1  # a leg's first sample is the last one's last
        times.append(start + mo.times[first:])
        q.append(mo.positions[first:])
        qd.append(mo.velocities[first:])
        qdd.append(mo.accelerations[first:])
        payload.append(p[first:])
        start += float(mo.times[-1])
        if mo.dwell_s > 0 and k < len(parts) - 1:  # the pause after the leg, at rest
            both = np.array([p[-1], parts[k + 1][1]])  # the heavier of the two legs' loads
            known = both[~np.isnan(both)]
            held = known.max() if len(known) else np.nan
            _pause(times, q, qd, qdd, payload, start, mo.dwell_s, mo.positions[-1], held)
            start += mo.dwell_s
    if parts[-1][0].dwell_s:
        raise TaskError(
            f"motion.legs[{len(parts) - 1}].dwell_s: the last leg's pause is the cycle's dwell; "
            "give it as motion.dwell_s"
        )
    dwell = number(t.get("dwell_s", 0.0), "motion.dwell_s", minimum=0.0)
    ambient = _ambient(t)
    pay = np.concatenate(payload)
    return Motion(
        np.concatenate(times), np.vstack(q), np.vstack(qd), np.vstack(qdd), dwell, False,
        ambient, "; ".join(laws), None if np.all(np.isnan(pay)) else pay,
    )  # fmt: skip


def _limits(v: np.ndarray) -> str:
    return f"{v[0]:g}" if np.all(v == v[0]) else "[" + ", ".join(f"{x:g}" for x in v) + "]"
