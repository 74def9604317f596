"""What a motion asks of every joint's drive (docs/method.md section 7): the torque along the
motion by inverse dynamics (links, payload and, where the task counts them, the drives' own
masses), its peak and its RMS over the cycle (the thermal check against the drive's continuous
torque), the peak speed, and every operating point (|torque|, |speed|) inside the drive's
envelope. For a catalogue motor (on a gearhead or alone) the drive side too: the rotor's and the
gearhead's input inertia reflected through the ratio, the gear efficiency in the direction the
power flows, the motor current, the supply voltage needed, the steady winding temperature (and,
where the motor row gives its thermal time constants, the periodic peak over the repeated cycle),
the load-to-rotor inertia ratio and the energy fed back per cycle. The motor's friction enters the
current (the row's Coulomb and viscous values where given, else the no-load current)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import tolerances
from .checks import FAILED, MET, NOT_CHECKED, Check, margin_terms, summary, verdict
from .electrical import (
    COPPER_ALPHA,
    RATED_AMBIENT_C,
    continuous_torque_at,
    derating,
    electrical,
    motor_arrays,
    short_source,
    steady_winding,
    voltage_at,
    winding_limit,
)
from .envelope import Envelope
from .errors import EnvelopeError

if TYPE_CHECKING:  # (the task package runs this module's dynamics: no import at run time)
    from .task import Task


def rms(
    times: np.ndarray, values: np.ndarray, dwell_s: float, hold: np.ndarray, axis: int = 0
) -> np.ndarray:
    """sqrt((integral of values^2 dt over the samples, trapezoidal) + hold^2 dwell) / cycle),
    per column (`axis` 0: samples down the rows) or per row (1); the cycle is the motion's
    duration plus the dwell."""
    sq = np.asarray(values, float) ** 2
    if axis == 0:
        energy = np.sum((sq[1:] + sq[:-1]) / 2 * np.diff(times)[:, None], axis=0)
    else:
        energy = np.sum((sq[:, 1:] + sq[:, :-1]) / 2 * np.diff(times)[None, :], axis=1)
    duration = float(times[-1] - times[0]) + dwell_s
    return np.sqrt((energy + hold**2 * dwell_s) / duration)


def _trapz(values: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Trapezoidal integral over the last axis."""
    v = np.asarray(values, float)
    return np.sum((v[..., 1:] + v[..., :-1]) / 2 * np.diff(times), axis=-1)


def mean_over_cycle(times: np.ndarray, values: np.ndarray, dwell_s: float) -> float:
    """(integral of values dt over the samples, trapezoidal) / (the motion's duration + the
    dwell, at 0)."""
    return float(_trapz(values, times)) / (float(times[-1] - times[0]) + dwell_s)


WAVE_AVERAGE = "gearhead average output torque (cubic mean, speed-weighted)"


def drive_side(d, tau, qd, qdd, times, dwell_s, hold, ambient_C, load_inertia,
               winding_max_C: float | None = None) -> dict | None:  # fmt: skip
    """What the motion asks of a catalogue motor (alone or on a gearhead) at one joint, or None
    for a drive without a motor (an actuator, a given envelope). `tau`, `qd`, `qdd`: the joint's
    torque by inverse dynamics, speed and acceleration per sample; `hold`: its torque in the
    dwell; `load_inertia`: the largest joint-space inertia of the arm at this joint [kg m^2].

    Output-equivalent torque (the envelope's axis is i eta tau_m): motor torque
    tau_m = tau / (i eta) + J i qdd where the motor drives the load (tau qd >= 0), tau eta / i +
    J i qdd where the load drives the motor (the gear's losses then help), J = J_rotor + J_gear
    (input side); tau_eq = i eta tau_m, the torque at the shaft that the envelope (shaft torques,
    the motor's own friction already taken off) is checked against. The current is
    (tau_m + sign(w_m) (T_c + k_v |w_m|)) / k_t with the motor's friction where its row gives
    it, else tau_m / k_t + sign(w_m) I_0 (the no-load current: the friction at no-load, opposing
    the motion). The energy fed back per cycle is -integral of min(0, tau_m w_m) dt, at the motor
    shaft."""
    drive = getattr(d, "drive", None)
    m = getattr(drive, "motor", None)
    if m is None:
        return None
    g = drive.gear
    i, eta, J, eta_back = drive.transmission
    tau_eq = drive_torque(tau, qd, qdd, i, eta, J, eta_back)
    tau_m = tau_eq / (i * eta)
    out: dict = {
        "reflected_inertia_kg_m2": i * i * J,
        # the gear's efficiency where the load drives the motor: the row's, else the forward one
        "gear_efficiency_back": eta_back if g is not None else None,
        "gear_efficiency_back_given": g is not None and g.efficiency_back is not None,
        "rotor_inertia_given": m.si("rotor_inertia_gcm2") is not None,
        "torque_Nm": tau_eq,
        "motor_speed_max_rpm": float(np.abs(qd).max() * i * 60 / (2 * np.pi)),
        "input_speed_mean_rpm": mean_over_cycle(times, np.abs(qd) * i, dwell_s) * 60 / (2 * np.pi),
        "input_speed_mean_limit_rpm": g.values.get("max_continuous_input_speed_rpm") if g else None,
        "inertia_ratio": (load_inertia / (i * i)) / m.si("rotor_inertia_gcm2")
        if m.si("rotor_inertia_gcm2")
        else None,
    }
    # at the motor shaft [W], tau_m w_m: negative where the load drives the motor (what reaches
    # the winding, before its copper losses; at the joint it was eta times less)
    power = tau_m * (qd * i)
    out["regenerated_J"] = -float(_trapz(np.minimum(power, 0.0), times)) + 0.0
    if not m.torque_constant_Nm_per_A:
        return out
    ma = motor_arrays([m])
    el = electrical(ma, [i], [eta], tau_eq[None, :], qd, times, dwell_s, [hold], ambient_C, rms)
    current = el.current[0]
    _side_electric(out, d, m, el, ma, current, qd, i, times, dwell_s, ambient_C, winding_max_C)
    _electric_power(out, ma, current, qd, i, float(el.hold_A[0]))
    return out


def _side_electric(out, d, m, el, ma, current, qd, i, times, dwell_s, ambient_C,
                   winding_max_C) -> None:  # fmt: skip
    """`drive_side`'s electrical and thermal part, into `out`."""
    out["friction"] = (
        "the row's Coulomb and viscous friction" if el.friction[0] else "the no-load current"
    )
    out["current_peak_A"] = float(el.peak_A[0])
    out["current_rms_A"] = float(el.rms_A[0])
    out["current_limit_A"] = getattr(d, "current_limit_A", None)
    out["continuous_current_limit_A"] = getattr(d, "continuous_current_A", None)
    if np.isnan(ma["R"][0]):
        return
    supply = d.voltage_V if getattr(d, "voltage_V", None) else m.voltage_V
    out["voltage_needed_max_V"] = float(el.voltage_cold_V[0])
    out["supply_V"] = supply
    out["voltage_margin_V"] = float(supply - el.voltage_cold_V[0])
    t_max, source = winding_limit(m, winding_max_C)
    out["max_winding_temperature_C"] = t_max
    out["max_winding_temperature_source"] = source
    if np.isnan(el.winding_C[0]):
        return
    out["winding_temperature_C"] = float(el.winding_C[0])
    tw, tm = m.si("thermal_time_constant_winding_s"), m.si("thermal_time_constant_motor_s")
    if tw and tm and np.isfinite(out["winding_temperature_C"]):
        peak, _, curve = cycle_temperature(
            times, current, dwell_s, float(el.hold_A[0]), float(ma["R"][0]), float(ma["r1"][0]),
            float(ma["r2"][0]), tw, tm, ambient_C, trace=True,
        )  # fmt: skip
        out["winding_temperature_peak_C"] = peak
        # at the samples' times and the dwell's end
        out["winding_temperature_trace_C"] = [float(v) for v in curve]
    hot = out.get("winding_temperature_peak_C", out["winding_temperature_C"])
    if np.isfinite(hot):  # the voltage with the winding's resistance at that heat
        back = ma["ke"][:, None] * np.abs(qd * i)[None, :]
        U_hot = float(voltage_at(ma["R"], el.current, back, np.array([hot]))[0])
        out["voltage_needed_hot_max_V"] = U_hot
        out["voltage_margin_hot_V"] = float(supply - U_hot)


def _electric_power(out: dict, ma: dict, current, qd, ratio, hold_A) -> None:
    """The power the motor draws at its terminals per sample, I (R I + k_e w_m) [W] (negative
    where it feeds back), and in the dwell, R I^2; with the winding's resistance at its
    temperature where known (`_power_W`, `_hold_power_W`: taken by `motion_checks` for the
    bus). `ma`: the motor's `electrical.motor_arrays`."""
    R, kt, ke = float(ma["R"][0]), float(ma["kt"][0]), float(ma["ke"][0])
    if np.isnan(R) or not R or np.isnan(kt) or not kt:
        return
    hot = out.get("winding_temperature_peak_C", out.get("winding_temperature_C", 25.0))
    if not np.isfinite(hot):
        return
    R_hot = R * (1 + COPPER_ALPHA * (hot - 25.0))
    out["_power_W"] = current * (R_hot * current + ke * qd * ratio)
    out["_hold_power_W"] = R_hot * hold_A**2


MAX_SUBSTEPS = 500  # implicit Euler steps of the thermal model within one interval, at most


def cycle_temperature(times, current, dwell_s, hold_A, R25, r1, r2, tau_w, tau_m, ambient_C,
                      trace: bool = False):  # fmt: skip
    """The winding temperature over the cycle repeated without end (its periodic state): the
    two-node thermal model of motor datasheets, winding and housing, C_w = tau_w / R_th1,
    C_h = tau_m / R_th2,

        C_w dT_w/dt = R25 (1 + alpha (T_w - 25)) I^2 - (T_w - T_h) / R_th1
        C_h dT_h/dt = (T_w - T_h) / R_th1 - (T_h - T_amb) / R_th2,

    I^2 linear between the samples, the holding current's through the dwell; implicit
    Euler in steps of at most tau_w / 50 within the samples' spacing, each with its mean I^2.
    Each step is affine in the temperatures (the losses are linear in T_w), so one cycle maps
    its start to its end by an affine map x -> M x + c, and the periodic state is the fixed
    point (I - M)^-1 c; a second pass from it gives the peak. Returns (peak winding
    temperature, (T_w, T_h) at the cycle's start) [C], and with `trace` the winding temperature
    at the samples' times and the dwell's end too."""
    alpha = COPPER_ALPHA
    Cw, Ch = tau_w / r1, tau_m / r2
    t = np.asarray(times, float) - float(times[0])
    i2 = np.asarray(current, float) ** 2
    if dwell_s > 0:  # the holding current through the whole dwell, as in the RMS
        eps = 1e-9 * dwell_s
        t = np.r_[t, t[-1] + eps, t[-1] + dwell_s]
        i2 = np.r_[i2, hold_A**2, hold_A**2]
    grid = [t[:1]]
    for k in range(len(t) - 1):
        d = t[k + 1] - t[k]
        # at most MAX_SUBSTEPS in one interval (a long pause or dwell: implicit Euler is stable
        # in any step and ends at the steady state it tends to; a pause of 1e6 s stays cheap)
        m = max(1, min(MAX_SUBSTEPS, int(np.ceil(d / (tau_w / 50)))))
        grid.append(t[k] + d * np.arange(1, m + 1) / m)
    tg = np.unique(np.concatenate(grid))  # (times that round to one: no step of length 0)
    ig = np.interp(tg, t, i2)
    h = np.diff(tg)
    steps = []
    M, c = np.eye(2), np.zeros(2)
    for k in range(len(h)):
        i2 = (ig[k] + ig[k + 1]) / 2  # the step's mean (I^2 is linear over it)
        p0 = R25 * i2 * (1 - 25 * alpha)  # losses p0 + p1 T_w, T_w at the step's end
        p1 = R25 * i2 * alpha
        A = np.array([[Cw / h[k] + 1 / r1 - p1, -1 / r1], [-1 / r1, Ch / h[k] + 1 / r1 + 1 / r2]])
        Ai = np.linalg.inv(A)
        B = Ai @ np.diag([Cw / h[k], Ch / h[k]])
        d = Ai @ np.array([p0, ambient_C / r2])
        steps.append((B, d))
        M, c = B @ M, B @ c + d
    x = np.linalg.solve(np.eye(2) - M, c)
    start, peak = x.copy(), float(x[0])
    tw = [float(x[0])]
    for B, d in steps:
        x = B @ x + d
        peak = max(peak, float(x[0]))
        tw.append(float(x[0]))
    if not np.isfinite(peak) or min(tw) < ambient_C - 1e-6:  # no periodic state: the losses
        peak = np.inf  # outgrow the cooling somewhere (thermal runaway), not a temperature
    if not trace:
        return peak, (float(start[0]), float(start[1]))
    at = np.r_[np.asarray(times, float) - float(times[0]), t[-1]] if dwell_s > 0 else t
    return peak, (float(start[0]), float(start[1])), np.interp(at, tg, np.array(tw))


def motion_loads(task: Task, masses: np.ndarray | None, with_inertia: bool = True):
    """Joint torques along the task's motion by inverse dynamics (N x n), the holding torque at
    the last pose (n,), and each joint's largest joint-space inertia along it (n,) [kg m^2];
    `masses`: the drives' masses [kg] where the task counts them (None: not). Without them
    these do not depend on the drives, and the search computes them once."""
    mo, robot = task.motion, task.robot

    def along(payload_kg: float):
        loaded = robot.loaded_model(payload_kg, masses)
        tau = np.array(
            [
                robot.inverse_dynamics(loaded, q, qd, qdd)
                for q, qd, qdd in zip(mo.positions, mo.velocities, mo.accelerations, strict=True)
            ]
        )
        rest = np.zeros(robot.n)
        return tau, robot.inverse_dynamics(loaded, mo.positions[-1], rest, rest), loaded

    if mo.payload_kg is None:
        tau, hold, loaded = along(task.payload_kg)
    else:  # a payload per segment: the dynamics is linear in it (a point mass at a fixed place)
        t0, h0, _ = along(0.0)
        t1, h1, _ = along(1.0)
        pay = np.where(np.isnan(mo.payload_kg), task.payload_kg, mo.payload_kg)  # unset: the task's
        tau, hold = t0 + pay[:, None] * (t1 - t0), h0 + pay[-1] * (h1 - h0)
        loaded = robot.loaded_model(float(pay.max()), masses)
    if not with_inertia:  # (the inertia ratio's only; not wanted for the mass decomposition)
        return tau, hold, None
    inertia = np.max([np.diag(robot.mass_matrix(loaded, q)) for q in mo.positions], axis=0)
    return tau, hold, inertia


BEARING = "output bearing tilting moment"
NO_TILT_RATING = "no max_tilting_moment_Nm in the gearhead's row"


def tilt_rating(d) -> float | None:
    """The permissible tilting moment [N*m] of a drive's gearhead's output bearing, or None."""
    gear = getattr(getattr(d, "drive", None), "gear", None)
    return None if gear is None else gear.si("max_tilting_moment_Nm")


def wants_tilt(d, unrated: bool = True) -> bool:
    """A drive whose output bearing's tilting moment is checked (its gearhead's row gives the
    rating) or, `unrated`, said to be not checked (a strain-wave unit, which has an output
    bearing of its own, whose row does not; the search's exact check, which cannot fail on
    it, leaves it out)."""
    gear = getattr(getattr(d, "drive", None), "gear", None)
    return gear is not None and (
        tilt_rating(d) is not None or (unrated and gear.values.get("type") == "strain_wave")
    )


def bearing_check(name: str, d, peak: float, margin: float = 0.0) -> tuple[Check, bool]:
    """The check of a joint's peak tilting moment `peak` [N*m] against its gearhead's output
    bearing (`tilt_rating`, less the task's torque `margin`, as every peak's limit), and
    whether the search makes it (the row gives the rating)."""
    keep, with_margin = margin_terms(margin)
    limit = tilt_rating(d)
    if limit is None:  # (not checked: no margin to name)
        return Check.of(name, peak, None, "N*m", NO_TILT_RATING), False
    return Check.of(name + with_margin, peak, keep * limit, "N*m", NO_TILT_RATING), True


def tilting_along(task: Task, masses: np.ndarray | None) -> np.ndarray:
    """(N, n), or (N + 1, n) with the holding point where the motion dwells: the output
    bearings' tilting moments [N*m] along the motion (`Robot.tilting_moments`; a payload per
    segment combined as the torques are, before the norm)."""
    return np.linalg.norm(tilting_vectors(task, masses), axis=2)


_AFFINE: dict[tuple, tuple] = {}  # (what, ids) -> (the task, f(0), f(e_k) - f(0) per k)


def affine_in_masses(key: tuple, task, f, masses: np.ndarray | None):
    """f(masses) for an f affine in the drives' masses (a point mass at each joint: the
    inverse dynamics is linear in them), as f(0) + sum_k m_k (f(e_k) - f(0)), the n + 1
    evaluations made once per `key` and task; `f` may return a tuple of arrays. None: f(None)
    (the masses not counted), evaluated directly."""
    if masses is None:
        return f(None)
    hit = _AFFINE.get(key)
    if hit is None or hit[0] is not task:
        n = task.robot.n
        base = f(np.zeros(n))
        single = not isinstance(base, tuple)
        base = (base,) if single else base
        units = []
        for k in range(n):
            e = np.zeros(n)
            e[k] = 1.0
            fk = f(e)
            fk = (fk,) if single else fk
            units.append([a - b for a, b in zip(fk, base, strict=True)])
        per = [np.array([u[j] for u in units]) for j in range(len(base))]
        if len(_AFFINE) >= 16:
            _AFFINE.clear()
        hit = _AFFINE[key] = (task, base, per, single)
    _, base, per, single = hit
    m = np.asarray(masses, float)
    out = tuple(b + np.tensordot(m, u, axes=1) for b, u in zip(base, per, strict=True))
    return out[0] if single else out


def tilting_vectors(task: Task, masses: np.ndarray | None) -> np.ndarray:
    """(rows, n, 3): `tilting_along`'s moments as vectors (affine in the drives' masses:
    `affine_in_masses`)."""
    return affine_in_masses(("motion", id(task)), task,
                            lambda m: _tilting_vectors(task, m), masses)  # fmt: skip


def _tilting_vectors(task: Task, masses: np.ndarray | None) -> np.ndarray:
    mo, robot = task.motion, task.robot
    rest = np.zeros(robot.n)

    def along(payload_kg: float) -> np.ndarray:
        loaded = robot.loaded_model(payload_kg, masses)
        m = [robot.tilting_moments(loaded, q, qd, qdd)
             for q, qd, qdd in zip(mo.positions, mo.velocities, mo.accelerations, strict=True)]
        if mo.dwell_s > 0:
            m.append(robot.tilting_moments(loaded, mo.positions[-1], rest, rest))
        return np.array(m)

    if mo.payload_kg is None:
        vec = along(task.payload_kg)
    else:
        v0, v1 = along(0.0), along(1.0)
        pay = np.where(np.isnan(mo.payload_kg), task.payload_kg, mo.payload_kg)
        if mo.dwell_s > 0:
            pay = np.r_[pay, pay[-1]]
        vec = v0 + pay[:, None, None] * (v1 - v0)
    return vec


def drive_torque(tau, qd, qdd, ratio, eta, J, eta_back=None):
    """Output-equivalent torque i eta tau_m of drives (arrays over drives, broadcast against the
    samples: `tau`, `qd`, `qdd` (N,), `ratio`, `eta`, `J`, `eta_back` (K, 1)) as in
    `drive_side`: the forward efficiency eta where the motor drives the load, the backdriving
    one (`eta_back`, default eta) where the load drives the motor."""
    back = eta if eta_back is None else eta_back
    motoring = tau * qd >= 0
    tau_m = np.where(motoring, tau / (ratio * eta), tau * back / ratio) + J * ratio * qdd
    return ratio * eta * tau_m


def friction_torque(w_m, coulomb, viscous):
    """The motor's own friction at motor speed w_m [rad/s]: sign(w_m) (T_c + k_v |w_m|) (0 at
    rest)."""
    return np.sign(w_m) * (coulomb + viscous * np.abs(w_m))


def motor_friction(m) -> tuple[float, float]:
    """(Coulomb [N*m], viscous [N*m s/rad]) of a motor row (0 where not given)."""
    return (m.si("friction_torque_mNm") or 0.0), (m.si("viscous_friction_mNm_per_krpm") or 0.0)


def screen(tau, qd, qdd, times, dwell_s, hold, ratio, eta, J, T, W, alpha, beta, T_cont,
           T_gear, T_cont_gear, chunk: int = 4096, eta_back=None, first: bool = True):  # fmt: skip
    """`_screen` over blocks of `chunk` candidates (the arrays are candidates x samples;
    `eta_back`: the backdriving efficiencies, default the forward ones), after `first_pass`
    (`first` False: the caller has made it)."""
    arrays = [
        np.asarray(a, float)
        for a in (ratio, eta, J, T, W, alpha, beta, T_cont, T_gear, T_cont_gear,
                  eta if eta_back is None else eta_back)
    ]
    n = len(arrays[0])
    inside, rms_ok = np.zeros(n, bool), np.zeros(n, bool)
    fast = np.arange(n)
    if first:
        fast = np.flatnonzero(first_pass(tau, qd, qdd, hold, *arrays[:7], arrays[8],
                                         eta_back=arrays[10]))  # fmt: skip
    for a in range(0, len(fast), chunk):
        k = fast[a : a + chunk]
        inside[k], rms_ok[k] = _screen(tau, qd, qdd, times, dwell_s, hold, *[x[k] for x in arrays])
    return inside, rms_ok


def first_pass(tau, qd, qdd, hold, ratio, eta, J, T, W, alpha, beta, T_gear, eta_back=None,
               chunk: int = 16384, which=None) -> np.ndarray:  # fmt: skip
    """Per candidate, whether it may pass `_screen`: the speed along the motion (the same for
    every drive) within its cap, and its envelope and gearhead at the few samples that are
    hardest whatever the drive (largest torque, speed, acceleration), where most drives fail.
    A candidate flagged False fails `_screen`. `which`: only the candidates at these positions
    of the arrays (the others False), read a chunk at a time."""
    arrays = [np.asarray(a, float) for a in (ratio, eta, J, T, W, alpha, beta, T_gear,
                                             eta if eta_back is None else eta_back)]  # fmt: skip
    n = len(arrays[0])
    out = np.zeros(n, bool)
    fast = np.arange(n) if which is None else np.asarray(which, np.int64)
    tol = tolerances.SCREEN
    fast = fast[np.abs(qd).max() <= arrays[4][fast] * (1 + tol) + tol]
    hard = np.unique(np.r_[np.argsort(-np.abs(tau))[:8], np.argsort(-np.abs(qd))[:8],
                           np.argsort(-np.abs(qdd))[:8]])  # fmt: skip
    if len(hard) >= len(tau):
        out[fast] = True
        return out
    inf = np.full(n, np.inf)
    steps = np.arange(len(hard), dtype=float)  # (no RMS here: its limits are inf)
    for a in range(0, len(fast), chunk):
        k = fast[a : a + chunk]
        out[k], _ = _screen(
            tau[hard], qd[hard], qdd[hard], steps, 0.0, hold,
            *[x[k] for x in arrays[:7]], inf[k], arrays[7][k], inf[k], arrays[8][k],
        )  # fmt: skip
    return out


def _screen(tau, qd, qdd, times, dwell_s, hold, ratio, eta, J, T, W, alpha, beta, T_cont,
            T_gear, T_cont_gear, eta_back):  # fmt: skip
    """The motion checks of many drives at one joint at once, for a torque along the motion
    that does not depend on the drive (drive masses not counted): (every point inside the
    motor side's bounds tau_eq <= T, qd <= W, alpha tau_eq + qd <= beta and the joint torque
    within the gearhead's limit, |tau| <= T_gear; the RMS of tau_eq within the motor side's
    continuous torque and the RMS of tau within the gearhead's). A relaxation of
    `motion_checks` by `tolerances.SCREEN` (against its `CHECK`), so that no drive passing the exact
    check fails here."""
    col = lambda a: np.asarray(a, float)[:, None]  # noqa: E731
    t = np.abs(drive_torque(tau[None, :], qd[None, :], qdd[None, :], col(ratio), col(eta), col(J),
                            col(eta_back)))
    w = np.abs(qd)[None, :]
    tp, wp = t, w
    if dwell_s > 0:  # the holding point, as in `motion_checks`
        tp = np.c_[t, np.full((len(t), 1), abs(hold))]
        wp = np.c_[np.broadcast_to(w, t.shape), np.zeros((len(t), 1))]
    tol = tolerances.SCREEN
    with np.errstate(invalid="ignore"):
        inside = (
            (tp <= col(T) * (1 + tol) + tol)
            & (wp <= col(W) * (1 + tol) + tol)
            & (col(alpha) * tp + wp <= col(beta) * (1 + tol) + tol)
        ).all(axis=1)
    inside &= gear_holds(tau, hold, dwell_s, T_gear, tol)
    t_rms = rms(times, t, dwell_s, np.full(len(t), hold), axis=1)
    out_rms = float(rms(times, np.abs(tau)[:, None], dwell_s, np.array([hold]))[0])
    cool = (t_rms <= np.asarray(T_cont, float) * (1 + tol) + tol) & (
        out_rms <= np.asarray(T_cont_gear, float) * (1 + tol) + tol
    )
    return inside, cool


VOLTAGE_REASON = "fails the motion (voltage needed above what the supply gives the motor)"
CURRENT_REASON = "fails the motion (peak current above the controller's)"
RMS_CURRENT_REASON = "fails the motion (RMS current above the controller's continuous current)"
WINDING_REASON = "fails the motion (winding above its maximum temperature)"


def side_fails(sa: dict, tau, qd, qdd, times, dwell_s, hold, ratio, eta, J, ambient_C,
               tol: float = tolerances.SCREEN, chunk: int = 2048,
               eta_back=None) -> dict[str, np.ndarray]:  # fmt: skip
    """The drive side's checks (`_side_checks`) of many drives at one joint at once, for a
    torque along the motion that does not depend on the drive: per reason, which drives fail
    it (by `tol`, relative and absolute, so that none that passes the exact check fails here).
    `sa`: `candidates.side_arrays`; a check whose data a drive lacks is not failed here (it
    is reported as not checked). Drives whose rows give thermal time constants get the
    periodic peak of `cycle_temperature`, one by one, as `drive_side` does."""
    n = len(ratio)
    out = {r: np.zeros(n, bool) for r in (VOLTAGE_REASON, CURRENT_REASON, RMS_CURRENT_REASON,
                                          WINDING_REASON)}  # fmt: skip
    has = ~np.isnan(sa["kt"])
    loose = lambda v, lim: v > lim * (1 + tol) + tol  # noqa: E731  (nan limit: False)
    for a in range(0, n, chunk):
        k = np.arange(a, min(n, a + chunk))
        k = k[has[k]]
        if not len(k):
            continue
        ma = {key: v[k] for key, v in sa.items()}
        back = eta if eta_back is None else np.asarray(eta_back, float)
        tau_eq = drive_torque(tau[None, :], qd[None, :], qdd[None, :], ratio[k][:, None],
                              eta[k][:, None], J[k][:, None], back[k][:, None])  # fmt: skip
        el = electrical(ma, ratio[k], eta[k], tau_eq, qd, times, dwell_s,
                        np.full(len(k), hold), ambient_C, rms)  # fmt: skip
        out[CURRENT_REASON][k] = loose(el.peak_A, ma["I_peak"])
        out[RMS_CURRENT_REASON][k] = loose(el.rms_A, ma["I_cont"])
        hot = el.winding_C.copy()
        cyc = np.flatnonzero(~np.isnan(ma["tw"]) & ~np.isnan(ma["tm"]) & np.isfinite(hot))
        for c in cyc:  # the periodic peak where the row gives the time constants
            hot[c] = cycle_temperature(
                times, el.current[c], dwell_s, float(el.hold_A[c]), float(ma["R"][c]),
                float(ma["r1"][c]), float(ma["r2"][c]), float(ma["tw"][c]), float(ma["tm"][c]),
                ambient_C,
            )[0]  # fmt: skip
        back = ma["ke"][:, None] * np.abs(qd[None, :] * ratio[k][:, None])
        need = np.where(np.isfinite(hot), voltage_at(ma["R"], el.current, back, hot),
                        el.voltage_cold_V)  # fmt: skip
        with np.errstate(invalid="ignore"):
            out[VOLTAGE_REASON][k] = loose(need, ma["supply"])
            out[WINDING_REASON][k] = ~np.isnan(hot) & loose(hot, ma["t_max"])
    return out


def side_bound_fails(sa: dict, g_abs, ratio, eta, speed, times, dwell_s, samples: int,
                     ambient_C, upper: bool, tol: float = 0.0) -> np.ndarray:  # fmt: skip
    """Per drive, whether the drive side's checks (`_side_checks`) can fail, from bounds on
    |i eta tau_m| per point `g_abs` (K, P: the samples, then the holding point where there is
    one): with `upper` False the least values (a drive flagged fails whatever the masses: a
    screen), with `upper` True the largest (a drive not flagged passes whatever the masses:
    `coupled.safe`). The current's magnitude lies within |tau_m| / k_t -+ the friction's
    (|T_c + k_v |w_m|| / k_t, or I_0 without the row's friction; none at rest), and the
    peak, the RMS, the steady winding temperature and the voltage needed grow with it. A drive
    whose row gives thermal time constants is flagged when `upper` (its periodic peak is not
    bounded here) and judged by its steady temperature otherwise."""
    ratio, eta = np.asarray(ratio, float), np.asarray(eta, float)
    K = len(ratio)
    kt = sa["kt"]
    w_m = np.abs(np.asarray(speed, float)[:samples])[None, :] * ratio[:, None]
    own = (sa["coulomb"] != 0) | (sa["viscous"] != 0)
    fric = np.where(own[:, None], (sa["coulomb"][:, None] + sa["viscous"][:, None] * w_m)
                    / kt[:, None], sa["I0"][:, None])  # fmt: skip
    fric = np.where(w_m > 0, fric, 0.0)
    if g_abs.shape[1] > samples:  # the holding point: at rest
        fric = np.c_[fric, np.zeros((K, g_abs.shape[1] - samples))]
    with np.errstate(invalid="ignore", divide="ignore"):
        base = g_abs / (ratio * eta * kt)[:, None]
        current = base + fric if upper else np.maximum(base - fric, 0.0)
        hold = current[:, samples] if current.shape[1] > samples else np.zeros(K)
        rms_A = rms(times, current[:, :samples], dwell_s, hold, axis=1)
        peak = current[:, :samples].max(axis=1)
        hot = steady_winding(sa["R"], rms_A, sa["r1"], sa["r2"], ambient_C)
        back = sa["ke"][:, None] * w_m
        cold = (sa["R"][:, None] * current[:, :samples] + back).max(axis=1)
        need = np.where(np.isfinite(hot), voltage_at(sa["R"], current[:, :samples], back, hot),
                        cold)  # fmt: skip
        loose = lambda v, lim: v > lim * (1 + tol) + tol  # noqa: E731  (nan: False)
        bad = loose(peak, sa["I_peak"]) | loose(rms_A, sa["I_cont"]) | loose(need, sa["supply"])
        bad |= ~np.isnan(hot) & loose(hot, sa["t_max"])
    if upper:
        bad |= ~np.isnan(sa["tw"]) & ~np.isnan(sa["tm"]) & ~np.isnan(kt)
    return bad & ~np.isnan(kt)


def gear_holds(tau, hold, dwell_s, T_gear, tol: float = tolerances.SCREEN) -> np.ndarray:
    """Per drive: the joint torque's peak along the motion (and the holding point) within the
    gearhead's output limit `T_gear` (inf: none), by the screens' tolerance."""
    peak = max(float(np.abs(tau).max()), abs(hold) if dwell_s > 0 else 0.0)
    return peak <= np.asarray(T_gear, float) * (1 + tol) + tol


def _side_utilisation(side: dict, ambient_C: float) -> dict:
    """The drive side's shares of its limits, where both are known: peak current / the
    controller's limit, the voltage needed / the supply, the winding's rise over ambient / the
    rise it may take (to its maximum), mean input speed / the gearhead's limit for it."""
    out = {}
    if side.get("current_limit_A"):
        out["current"] = side["current_peak_A"] / side["current_limit_A"]
    if side.get("supply_V"):
        need = side.get("voltage_needed_hot_max_V", side["voltage_needed_max_V"])
        out["voltage"] = need / side["supply_V"]
    t_max = side.get("max_winding_temperature_C")
    if t_max and "winding_temperature_C" in side and t_max > ambient_C:
        hot = side.get("winding_temperature_peak_C", side["winding_temperature_C"])
        out["winding"] = (hot - ambient_C) / (t_max - ambient_C)
    if side.get("input_speed_mean_limit_rpm"):
        out["mean_input_speed"] = side["input_speed_mean_rpm"] / side["input_speed_mean_limit_rpm"]
    return {k: float(v) for k, v in out.items()}


# Strain-wave gears are selected by their maker's procedure (Harmonic Drive AG, "HFUS-2A
# Component Sets, Engineering Data", 1019658 11/2014, section 4.1 "Selection procedure" and
# 4.1.2 "Life of the Wave Generator Bearing", table 21.1): the average output torque as the
# speed-weighted cubic mean against the limit for average torque, the average input speed
# against its limit, start/stop peaks against the limit for repeated peak torque, and the
# wave generator bearing's life L50 = L_n (T_N / T_av)^3 (n_N / n_in_av), L10 ~ L50 / 5, with
# T_N the rated torque at the rated input speed n_N (2000 rpm) and L_n by series:
WAVE_L50_H = {"CSG": 50_000.0, "SHG": 50_000.0, "HFUC": 35_000.0, "HFUS": 35_000.0,
              "CSD": 35_000.0, "CPU": 35_000.0, "CSF": 35_000.0, "SHD": 35_000.0}  # fmt: skip


def average_torque(times, tau, speed) -> np.ndarray:
    """The strain-wave makers' average load torque, the speed-weighted cubic mean
    T_av = (integral |T|^3 |n| dt / integral |n| dt)^(1/3) over the samples (trapezoidal; the
    dwell, at rest, weighs nothing); `tau` (..., N), `speed` (N,). 0 where the joint never
    moves."""
    w = np.abs(np.asarray(speed, float))
    den = float(_trapz(w, times))
    if not den > 0:
        return np.zeros(np.shape(tau)[:-1])
    return (_trapz(np.abs(np.asarray(tau, float)) ** 3 * w, times) / den) ** (1 / 3)


def wave_basis(g) -> tuple[float | None, float | None, float | None, str]:
    """A strain-wave gear's life basis: (L10 at rated torque and speed [h], rated torque
    [N*m], rated input speed [rpm], what is missing ("" if nothing))."""
    series = str(g.values.get("series") or g.values.get("part_number") or "").upper()
    family = next((f for f in sorted(WAVE_L50_H, key=len, reverse=True) if series.startswith(f)),
                  None)  # fmt: skip
    rated, n_rated = g.values.get("rated_torque_Nm"), g.values.get("nominal_input_speed_rpm")
    missing = []
    if family is None:
        missing.append(f"no life basis known for series {series or '(none)'}")
    if not rated:
        missing.append("no rated_torque_Nm in the gearhead's row")
    if not n_rated:
        missing.append("no nominal_input_speed_rpm in the gearhead's row")
    base = WAVE_L50_H[family] / 5 if family else None
    return base, (float(rated) if rated else None), (float(n_rated) if n_rated else None), (
        "; ".join(missing)
    )


def wave_life_h(base, rated, n_rated, t_av, n_av):
    """L10 = L10_base (T_N / T_av)^3 (n_N / n_av) [h] (inf where the gear carries nothing or
    does not turn)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        life = base * (rated / np.asarray(t_av, float)) ** 3 * (n_rated / np.asarray(n_av, float))
    return np.where((np.asarray(t_av) > 0) & (np.asarray(n_av) > 0), life, np.inf)


def inside_envelope(env, torques, speeds) -> np.ndarray:
    """Per point, (|torque|, |speed|) inside `env` (an Envelope, or a power-rated drive: its
    exact speed limit)."""
    if isinstance(env, Envelope):
        return env.contains(torques, speeds)
    return np.array(
        [
            abs(t) <= env.max_torque and abs(v) <= env.speed_at(abs(t)) * (1 + 1e-9)
            for t, v in zip(torques, speeds, strict=True)
        ],
        bool,
    )


_LIMITS: dict[tuple, tuple[object, dict]] = {}  # drive_limits of catalogue drives, by settings


def drive_limits(d, ambient_C: float = 25.0, winding_max_C: float | None = None) -> dict:
    """`_drive_limits`, kept per catalogue drive and settings (a search's exact checks ask
    for the same drives' limits again and again: one joint's drive changes between two sets)."""
    drive = getattr(d, "drive", None)
    if drive is None:
        return _drive_limits(d, ambient_C, winding_max_C)
    key = (id(drive), d.mode, d.voltage_V, d.current_limit_A, ambient_C, winding_max_C)
    hit = _LIMITS.get(key)
    if hit is None or hit[0] is not drive:  # (an id reused by another drive: computed anew)
        if len(_LIMITS) >= 20_000:
            _LIMITS.clear()
        hit = _LIMITS[key] = (drive, _drive_limits(d, ambient_C, winding_max_C))
    out = dict(hit[1])
    if not out["gear"]:  # (a motor alone or an actuator: the joint's own envelope)
        out["envelope"] = d.envelope
    return out


def _drive_limits(d, ambient_C: float = 25.0, winding_max_C: float | None = None) -> dict:
    """What a motion is checked against at a joint with the task's drive `d`: the envelope of
    the motor side (for a motor on a gearhead: without the gearhead's torque limit, which holds
    the joint torque instead), the continuous torque for the RMS (a motor's derated for an
    ambient above 25 C, `electrical.derating`, with its maximum winding temperature from
    `electrical.winding_limit`), and the gearhead's peak and continuous output limits, each
    None where a datum is missing (with what is missing)."""
    drive = getattr(d, "drive", None)
    out = {
        "envelope": d.envelope,
        "points_name": "operating points outside the envelope",
        "rms_name": "RMS torque",
        "continuous": None,
        "continuous_missing": "",
        "gear": False,
        "gear_peak": None,
        "gear_peak_missing": "",
        "gear_continuous": None,
        "wave": False,
    }
    if drive is None:
        if d.mode == "given":
            out["continuous"] = float(d.envelope.max_torque)
        else:
            out["continuous_missing"] = "a drive known by its power gives no continuous torque"
        return out
    try:
        cont = drive.bounds("continuous", voltage_V=d.voltage_V)
        out["continuous"] = float(cont.motor_side().max_torque)
        if drive.motor is not None and ambient_C > RATED_AMBIENT_C:
            out.update(_derated(drive, out["continuous"], ambient_C, winding_max_C))
    except EnvelopeError:
        out["continuous_missing"] = (
            "no output_continuous_torque_Nm in the actuator's row"
            if drive.actuator is not None
            else "no continuous rating in the motor's row (nominal_torque_mNm, or "
            "nominal_current_A with torque_constant_mNm_per_A)"
        )
    g = drive.gear
    if g is None:
        return out
    bd = drive.bounds(d.mode, voltage_V=d.voltage_V, current_limit_A=d.current_limit_A)
    out["envelope"] = bd.motor_side().envelope()
    out["points_name"] = "operating points outside the motor side's envelope"
    out["rms_name"] = "motor-side RMS torque (output-equivalent)"
    out["gear"] = True
    if np.isfinite(bd.gear_torque):
        out["gear_peak"] = bd.gear_torque
    elif d.mode == "line":
        out["gear_peak_missing"] = (
            "line mode holds no gearhead torque limit; modes intermittent and continuous do"
        )
    else:
        out["gear_peak_missing"] = "no torque rating in the gearhead's row"
    out["gear_continuous"] = g.si("max_continuous_torque_Nm") or None
    out["wave"] = g.values.get("type") == "strain_wave"
    return out


def _with_note(name: str, note: str) -> str:
    """`name (note)`, or `name (its words; note)` where the name ends in parentheses."""
    if not note:
        return name
    return f"{name[:-1]}; {note})" if name.endswith(")") else f"{name} ({note})"


def _derated(drive, T_cont: float, ambient_C: float, winding_max_C: float | None) -> dict:
    """The motor side's continuous torque at an ambient above 25 C: the motor's continuous
    current derated by `electrical.derating` (output-equivalent, capped by the 25 C value's
    other limits), or None with why where its maximum winding temperature is not known."""
    m = drive.motor
    t_max, source = winding_limit(m, winding_max_C)
    f = derating(t_max, ambient_C)
    name = f"continuous torque at {ambient_C:g} C ambient"
    if f is None:
        return {
            "continuous": None,
            "rms_suffix": name,
            "continuous_missing": f"the continuous torque is rated at 25 C ambient, and "
            f"derating it to {ambient_C:g} C needs the motor's maximum winding temperature "
            "(none in its row, no default for its maker: set [motion] "
            "max_winding_temperature_C)",
        }
    i, eta, *_ = drive.transmission
    tn = continuous_torque_at(m, f)
    return {
        "continuous": float(min(T_cont, i * eta * tn)) if tn is not None else None,
        "rms_suffix": name,
        "derating": {"factor": f, "ambient_C": ambient_C, "max_winding_temperature_C": t_max,
                     "source": source},  # fmt: skip
    }


VOLTAGE_CHECK = "voltage needed at the motor"


def _side_checks(side: dict) -> list[Check]:
    """The drive side's checks (docs/method.md 7.3), each met, failed or not checked: the
    voltage needed (with the winding's resistance at its temperature where that is known)
    against what the supply puts on the motor, the peak current against the controller's
    limit, the RMS current against its continuous current (where the task gives them), the
    winding temperature against its maximum (labelled with where that comes from)."""
    out = []
    hot = side.get("winding_temperature_peak_C", side.get("winding_temperature_C"))
    runaway = hot is not None and not np.isfinite(hot)
    if "voltage_needed_hot_max_V" in side and not runaway:  # the winding's resistance when hot
        out.append(Check.of(f"{VOLTAGE_CHECK} (winding at {hot:.0f} C)",
                            side["voltage_needed_hot_max_V"], side["supply_V"], "V"))  # fmt: skip
    elif runaway and "voltage_needed_max_V" in side:
        out.append(Check.of(f"{VOLTAGE_CHECK} (winding at 25 C: it has no steady temperature)",
                            side["voltage_needed_max_V"], side["supply_V"], "V"))  # fmt: skip
    elif "voltage_needed_max_V" in side:
        out.append(Check.of(f"{VOLTAGE_CHECK} (winding at 25 C: its heat not known)",
                            side["voltage_needed_max_V"], side["supply_V"], "V"))  # fmt: skip
    else:
        why = "no torque constant or terminal resistance in the motor's row"
        out.append(Check(VOLTAGE_CHECK, None, None, "V", NOT_CHECKED, why))
    for key, name, value in (("current_limit_A", "peak current", "current_peak_A"),
                             ("continuous_current_limit_A", "RMS current (the controller's "
                              "continuous current)", "current_rms_A")):  # fmt: skip
        if side.get(key) is None:
            continue
        if value in side:
            out.append(Check.of(name, side[value], side[key], "A"))
        else:
            out.append(Check(name, None, side[key], "A", NOT_CHECKED,
                             "no torque constant in the motor's row"))  # fmt: skip
    if "winding_temperature_C" in side:
        limit = side.get("max_winding_temperature_C")
        source = side.get("max_winding_temperature_source", "")
        name = "winding temperature" + (f" (limit: {short_source(source)})" if limit is not None
                                        else "")  # fmt: skip
        if runaway:  # failed whatever the limit: no temperature the winding settles at
            out.append(Check(f"{name}: none steady, the losses outgrow the cooling (thermal "
                             "runaway)", None, limit, "C", FAILED, ""))  # fmt: skip
        else:
            out.append(Check.of(name, hot, limit, "C", source))
    else:
        out.append(Check("winding temperature", None, None, "C", NOT_CHECKED,
                         "no thermal resistances (or resistance, torque constant) in the motor's "
                         "row"))  # fmt: skip
    return out


def motion_checks(task: Task, drives=None, loads=None, unrated_tilt: bool = True) -> dict:
    """The motion's demands on the drives (default: the task's), per joint, with the checks
    (JSON-ready), each met, failed or not checked (`checks`). The motor side's output-equivalent
    torque i eta tau_m is checked against the motor side's envelope and its RMS against the
    motor's continuous torque; the joint torque, which the gearhead's output carries whichever
    way the power flows, against the gearhead's peak and continuous limits (docs/method.md
    7.2). Per joint `envelope_status`: those checks together (what the search requires);
    `status`: those and the drive side's; `envelope_ok` and `ok` are True only where met.
    `loads`: `motion_loads` for these drives, where already computed; `unrated_tilt`: the
    tilting moment of a bearing without a rating reported too (`wants_tilt`)."""
    mo = task.motion
    robot = task.robot
    drives = [task.drives[j] for j in robot.joints] if drives is None else list(drives)
    if loads is None:
        masses = np.array([d.mass_kg for d in drives]) if task.drive_masses else None
        loads = motion_loads(task, masses)
    tau, hold, inertia = loads
    sides = [
        drive_side(
            d, tau[:, i], mo.velocities[:, i], mo.accelerations[:, i], mo.times, mo.dwell_s,
            hold[i], mo.ambient_C, inertia[i], mo.max_winding_temperature_C,
        )
        for i, d in enumerate(drives)
    ]  # fmt: skip
    # the motor side's torque: output-equivalent, i eta tau_m, with the drive's own inertia and
    # losses where known; the gearhead's output carries the joint torque tau itself
    tau_eq = tau.copy()
    for i, side in enumerate(sides):
        if side is not None:
            tau_eq[:, i] = side.pop("torque_Nm")
    bus = bus_sums(task, sides, mo)
    rms_eq = rms(mo.times, tau_eq, mo.dwell_s, hold)
    rms_out = rms(mo.times, tau, mo.dwell_s, hold)
    tilt = None  # the output bearings' tilting moments, where a drive's is checked or said
    if any(wants_tilt(d, unrated_tilt) for d in drives):
        tilt = tilting_along(task, np.array([d.mass_kg for d in drives])
                             if task.drive_masses else None)  # fmt: skip
    keep, with_margin = margin_terms(task.torque_margin)  # the margin holds for the peaks too
    joints = {}
    for i, (j, d) in enumerate(zip(robot.joints, drives, strict=True)):
        lim = drive_limits(d, mo.ambient_C, mo.max_winding_temperature_C)
        env = lim["envelope"]
        w = mo.velocities[:, i]
        pts_t, pts_w, pts_out = tau_eq[:, i], w, tau[:, i]
        if mo.dwell_s > 0:  # the holding point at the last pose is an operating point too
            pts_t, pts_w = np.r_[pts_t, hold[i]], np.r_[pts_w, 0.0]
            pts_out = np.r_[pts_out, hold[i]]
        inside = inside_envelope(env, pts_t / keep, pts_w)
        peak_eq, peak_out = float(np.abs(pts_t).max()), float(np.abs(pts_out).max())
        outside = int((~inside).sum())
        checks = [
            Check(
                lim["points_name"] + with_margin, float(outside), 0.0, "points",
                MET if not outside else FAILED,
            ),
            Check.of(_with_note(lim["rms_name"], lim.get("rms_suffix", "")), float(rms_eq[i]),
                     lim["continuous"], "N*m",
                     lim["continuous_missing"]),
        ]  # fmt: skip
        unchecked_later: list[Check] = []
        wave_life = None
        if lim["gear"]:  # (a motor on a gearhead: its drive side is there)
            side = sides[i]
            checks.append(
                Check.of("gearhead output peak torque" + with_margin, peak_out,
                         None if lim["gear_peak"] is None else keep * lim["gear_peak"], "N*m",
                         lim["gear_peak_missing"])
            )  # fmt: skip
            if lim["wave"]:  # the maker's average torque, not the RMS
                t_av = float(average_torque(mo.times, tau[:, i], w))
                checks.append(
                    Check.of(WAVE_AVERAGE, t_av, lim["gear_continuous"], "N*m",
                             "no limit for average torque in the gearhead's row")
                )  # fmt: skip
            else:
                checks.append(
                    Check.of("gearhead output RMS torque", float(rms_out[i]),
                             lim["gear_continuous"], "N*m",
                             "no max_continuous_torque_Nm in the gearhead's row")
                )  # fmt: skip
            # the mean input speed: the search makes it where the row gives the limit; where
            # not, it is reported as not checked with the drive side's checks (and ranked)
            n_av, limit = side["input_speed_mean_rpm"], side["input_speed_mean_limit_rpm"]
            why = "no max_continuous_input_speed_rpm in the gearhead's row"
            speed_check = Check.of("gearhead mean input speed", n_av, limit, "rpm", why)
            (checks if limit else unchecked_later).append(speed_check)
            if lim["wave"]:
                base, rated, n_rated, missing = wave_basis(d.drive.gear)
                if not missing:
                    wave_life = float(wave_life_h(base, rated, n_rated, t_av, n_av))
                need = mo.life_h
                if need is not None:
                    checks.append(
                        Check.at_least("gearhead life L10", wave_life, need, "h", missing)
                    )
        peak_tilt = None
        if tilt is not None and wants_tilt(d, unrated_tilt):
            peak_tilt = float(tilt[:, i].max())
            chk, made = bearing_check(BEARING, d, peak_tilt, task.torque_margin)
            (checks if made else unchecked_later).append(chk)
        side = sides[i]
        side_list = _side_checks(side) if side is not None else []
        # the search makes those made of the drive side's checks too; the others (a datum the
        # row lacks) are reported as not checked
        checks += [c for c in side_list if c.status != NOT_CHECKED]
        search_checks = len(checks)  # the ones the search makes
        checks += unchecked_later + [c for c in side_list if c.status == NOT_CHECKED]
        envelope_status = verdict(c.status for c in checks[:search_checks])
        listed = summary(checks)
        joints[j] = {
            # the joint torque: what the gearhead's output carries, in both power directions
            "peak_torque_Nm": peak_out,
            "rms_torque_Nm": float(rms_out[i]),
            # the motor side's, output-equivalent (i eta tau_m), against the envelope
            "peak_motor_side_torque_Nm": peak_eq,
            "rms_motor_side_torque_Nm": float(rms_eq[i]),
            "peak_speed_rad_s": float(np.abs(w).max()),
            "motor_side_max_torque_Nm": float(env.max_torque),
            "continuous_torque_Nm": lim["continuous"],
            "gear_torque_limit_Nm": lim["gear_peak"] if lim["gear"] else None,
            "gear_continuous_torque_Nm": lim["gear_continuous"] if lim["gear"] else None,
            "rms_within_continuous": None
            if lim["continuous"] is None
            else bool(checks[1].status == MET),
            "points_outside_envelope": outside,
            "utilisation": {  # share of each limit the cycle uses (1 = all of it)
                "peak_torque": peak_eq / env.max_torque if env.max_torque > 0 else None,
                "rms_torque": checks[1].utilisation,
                "peak_speed": float(np.abs(w).max() / env.max_speed)
                if env.max_speed > 0
                else None,
            },
            **listed,
            # what the search requires: met, failed or not checked
            "envelope_status": envelope_status,
            "envelope_ok": envelope_status == MET,
            "ok": listed["status"] == MET,
        }
        if lim["gear"]:
            u = joints[j]["utilisation"]
            u["gear_peak_torque"] = checks[2].utilisation
            u["gear_rms_torque"] = checks[3].utilisation  # (the average torque, strain-wave)
        if "derating" in lim:  # the continuous torque at the task's ambient
            joints[j]["continuous_derating"] = lim["derating"]
        if peak_tilt is not None:
            joints[j]["bearing_tilting_moment_Nm"] = peak_tilt
        if lim["wave"]:
            joints[j]["gear_average_torque_Nm"] = t_av
            joints[j]["gear_life_L10_h"] = wave_life
        if side is not None:
            joints[j]["drive_side"] = side
            joints[j]["utilisation"].update(_side_utilisation(side, mo.ambient_C))
    return {
        "samples": len(mo.times),
        "duration_s": float(mo.times[-1] - mo.times[0]),
        "dwell_s": mo.dwell_s,
        "derivatives": mo.law
        or ("from the positions by 2nd-order finite differences" if mo.derived else "given"),
        "ambient_C": mo.ambient_C,
        "times_s": mo.times.tolist(),
        "hold_torque_Nm": hold.tolist(),
        "speed_rad_s": mo.velocities.tolist(),
        "torque_Nm": tau_eq.tolist(),  # the motor side's, output-equivalent
        "joint_torque_Nm": tau.tolist(),  # what the gearheads' outputs carry
        "joints": joints,
        "supply": task.supply.to_dict() if task.supply is not None else None,
        "bus": bus,
        "envelope_ok": all(v["envelope_ok"] for v in joints.values()),
        "status": verdict(v["status"] for v in joints.values()),
        "ok": all(v["ok"] for v in joints.values()),
    }


def bus_sums(task: Task, sides: list, mo) -> dict:
    """The bus that feeds every joint's motor (docs/method.md 7.8): the motors' terminal power
    summed per sample (a joint braking feeds the others first), its peak, its mean over the
    cycle, the peak power fed back and the energy fed back per cycle (what a braking resistor
    or a battery takes); with one bus voltage ([supply]) the bus current's peak and RMS. The
    controllers' own losses are not counted. Joints whose drive has no motor data are named
    and left out. Takes the `_power_W` entries out of `sides`."""
    joints = task.robot.joints
    P = np.zeros(len(mo.times))
    hold_P = 0.0
    counted, missing = [], []
    for j, side in zip(joints, sides, strict=True):
        power = side.pop("_power_W", None) if side is not None else None
        hold_power = side.pop("_hold_power_W", 0.0) if side is not None else 0.0
        if power is None:
            missing.append(j)
            continue
        counted.append(j)
        P = P + power
        hold_P += hold_power
    if not counted:
        return {"joints_counted": [], "joints_missing": missing}
    duration = float(mo.times[-1] - mo.times[0]) + mo.dwell_s
    energy = float(_trapz(P, mo.times)) + hold_P * mo.dwell_s
    out = {
        "joints_counted": counted,
        "joints_missing": missing,
        "power_W": P.tolist(),
        "power_peak_W": float(max(P.max(), hold_P)),
        "power_mean_W": energy / duration,
        "regen_peak_W": float(max(0.0, -P.min())),
        "regenerated_J": -float(_trapz(np.minimum(P, 0.0), mo.times)) + 0.0,
        "controller_losses": "not counted",
    }
    volts = set(task.supply.bus_V.values()) if task.supply is not None else set()
    if len(volts) == 1:
        U = volts.pop()
        current = P / U
        out["bus_V"] = U
        out["current_peak_A"] = float(max(np.abs(current).max(), hold_P / U))
        out["current_rms_A"] = float(rms(mo.times, current[:, None], mo.dwell_s,
                                         np.array([hold_P / U]))[0])  # fmt: skip
    return out


@dataclass
class MassLoads:
    """The motion's joint torques as affine functions of the drives' masses, at its points
    (the samples, then the holding point at the last pose where the cycle has a dwell):
    tau(m) = tau0 + D @ m."""

    tau0: np.ndarray  # (P, n) [N*m] without drive masses
    D: np.ndarray  # (P, n, n) [N*m/kg] per kg of drive k, at joint i
    speed: np.ndarray  # (P, n) [rad/s] joint speed at each point
    accel: np.ndarray  # (P, n) [rad/s^2]
    samples: int  # N: the first N points are samples; a point N is the holding point

    def torques(self, masses: np.ndarray) -> np.ndarray:
        return self.tau0 + self.D @ np.asarray(masses, float)

    def box(self, lo: np.ndarray, hi: np.ndarray, i: int,
            budget: float | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """The range of joint i's torque at every point over masses in [lo, hi] and, where a
        `budget` [kg] is given, of total at most that: beyond the lightest masses, the budget
        left goes first to the drives that add the most torque per kg (a fractional knapsack,
        exact for a linear function over the box cut by the budget)."""
        D = self.D[:, i, :]
        room = hi - lo
        base = self.tau0[:, i] + D @ lo
        up, down = np.maximum(D, 0.0), np.maximum(-D, 0.0)
        top, bottom = base + up @ room, base - down @ room
        if budget is not None:
            left = max(budget * (1 + 1e-12) - float(lo.sum()), 0.0)
            if left < room.sum():
                top = np.minimum(top, base + _fill(up, room, left))
                bottom = np.maximum(bottom, base - _fill(down, room, left))
        return bottom, top

    def loaded_by(self, i: int) -> np.ndarray:
        """The joints whose drives' masses change joint i's torque somewhere."""
        return np.flatnonzero(np.abs(self.D[:, i, :]).max(axis=0) > 0)


def _fill(per_kg: np.ndarray, room: np.ndarray, left: float) -> np.ndarray:
    """Per row of `per_kg` (>= 0, one column per drive), the most sum_k per_kg[k] x_k with
    0 <= x_k <= room[k] and sum_k x_k <= left: the largest coefficients filled first."""
    order = np.argsort(-per_kg, axis=1, kind="stable")
    c = np.take_along_axis(per_kg, order, axis=1)
    r = room[order]
    before = np.cumsum(r, axis=1) - r
    return (c * np.clip(left - before, 0.0, r)).sum(axis=1)


def mass_loads(task) -> MassLoads:
    """`MassLoads` of the task's motion, by inverse dynamics with no drive mass and with 1 kg at
    each drive in turn (exact: the dynamics is linear in a point mass)."""
    mo, n = task.motion, task.robot.n
    tau0, hold0, _ = motion_loads(task, np.zeros(n), with_inertia=False)
    cols, hcols = [], []
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        t, h, _ = motion_loads(task, e, with_inertia=False)
        cols.append(t - tau0)
        hcols.append(h - hold0)
    D = np.stack(cols, axis=2)  # (N, n, n)
    Dh = np.stack(hcols, axis=1)  # (n, n)
    speed, accel = mo.velocities, mo.accelerations
    N = len(tau0)
    if mo.dwell_s > 0:
        tau0 = np.r_[tau0, hold0[None, :]]
        D = np.concatenate([D, Dh[None]], axis=0)
        speed = np.r_[speed, np.zeros((1, n))]
        accel = np.r_[accel, np.zeros((1, n))]
    return MassLoads(tau0, D, np.asarray(speed, float), np.asarray(accel, float), N)


def with_motion_samples(task: Task) -> Task:
    """The task with the motion's samples (every `along_motion_every`-th, and the last) added
    as configurations after its own, each with the joint torque the motion needs there by
    inverse dynamics (links, payload; the drives' masses linearly, per kg) in place of the
    static holding torque: the targets then hold while the arm moves (docs/method.md 7.6).
    Per-configuration values of [task] (forces, velocities, weights) must be the same at every
    configuration; the samples take them."""
    import dataclasses

    from .errors import TaskError

    mo = task.motion
    idx = np.arange(0, len(mo.times), task.targets.along_motion_every)
    if idx[-1] != len(mo.times) - 1:
        idx = np.r_[idx, len(mo.times) - 1]
    if task.drive_masses:  # the torques affine in the drives' masses
        loads = mass_loads(task)
        tau0, per_kg = loads.tau0, loads.D
    else:  # the drives' masses are in the model: the torques alone (no decomposition to make)
        tau0 = motion_loads(task, None, with_inertia=False)[0]
        per_kg = np.zeros((len(tau0), task.robot.n, task.robot.n))
    n0 = len(task.configurations)

    def repeat(name: str):
        a = getattr(task, name)
        if a is None:
            return None
        if not np.allclose(a, a[:1], rtol=0, atol=0):
            raise TaskError(
                f"targets.along_motion: task.{name} differs between configurations; the motion's "
                "samples need one value for all (give it once)"
            )
        return np.concatenate([a, np.repeat(a[:1], len(idx), axis=0)])

    names = ("refs_vertices", "refs_generators", "rvs_vertices", "rvs_generators", "M", "M_f")
    return dataclasses.replace(
        task,
        configurations=np.r_[task.configurations, mo.positions[idx]],
        **{k: repeat(k) for k in names},
        n_static=n0,
        sample_torque=tau0[idx],
        sample_per_kg=per_kg[idx],
        sample_times=mo.times[idx],
    )
