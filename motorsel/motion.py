"""What a motion asks of every joint's drive (docs/method.md section 7): the torque along the
motion by inverse dynamics (links, payload and, where the task counts them, the drives' own
masses), its peak and its RMS over the cycle (the thermal check against the drive's continuous
torque), the peak speed, and every operating point (|torque|, |speed|) inside the drive's
envelope. Not yet included: the rotor and gearhead inertia reflected through the ratio, gear
efficiency and motor friction (so the torques are those at the joint of an ideal drive)."""

from __future__ import annotations

import numpy as np

from .envelope import Envelope
from .errors import EnvelopeError
from .task import Task


def rms(times: np.ndarray, values: np.ndarray, dwell_s: float, hold: np.ndarray) -> np.ndarray:
    """sqrt((integral of values^2 dt over the samples, trapezoidal) + hold^2 dwell) / cycle),
    per column; the cycle is the motion's duration plus the dwell."""
    sq = values**2
    energy = np.sum((sq[1:] + sq[:-1]) / 2 * np.diff(times)[:, None], axis=0)
    duration = float(times[-1] - times[0]) + dwell_s
    return np.sqrt((energy + hold**2 * dwell_s) / duration)


def motion_checks(task: Task) -> dict:
    """The motion's demands on the task's drives, per joint, with the checks (JSON-ready)."""
    mo = task.motion
    robot = task.robot
    drives = [task.drives[j] for j in robot.joints]
    masses = np.array([d.mass_kg for d in drives]) if task.drive_masses else None
    loaded = robot.loaded_model(task.payload_kg, masses)
    tau = np.array(
        [
            robot.inverse_dynamics(loaded, q, qd, qdd)
            for q, qd, qdd in zip(mo.positions, mo.velocities, mo.accelerations, strict=True)
        ]
    )
    hold = robot.inverse_dynamics(loaded, mo.positions[-1], np.zeros(robot.n), np.zeros(robot.n))
    tau_rms = rms(mo.times, tau, mo.dwell_s, hold)
    joints = {}
    for i, (j, d) in enumerate(zip(robot.joints, drives, strict=True)):
        continuous = None
        if d.drive is not None:
            try:
                continuous = float(d.drive.envelope("continuous", voltage_V=d.voltage_V).max_torque)
            except EnvelopeError:
                continuous = None
        elif d.mode == "given":
            continuous = float(d.envelope.max_torque)
        env = d.envelope
        if isinstance(env, Envelope):
            inside = env.contains(tau[:, i], mo.velocities[:, i])
        else:  # a power-rated drive: its exact speed limit
            inside = np.array(
                [
                    abs(t) <= env.max_torque and abs(w) <= env.speed_at(abs(t)) * (1 + 1e-9)
                    for t, w in zip(tau[:, i], mo.velocities[:, i], strict=True)
                ]
            )
        rms_ok = None if continuous is None else bool(tau_rms[i] <= continuous * (1 + 1e-9))
        joints[j] = {
            "peak_torque_Nm": float(np.abs(tau[:, i]).max()),
            "rms_torque_Nm": float(tau_rms[i]),
            "peak_speed_rad_s": float(np.abs(mo.velocities[:, i]).max()),
            "continuous_torque_Nm": continuous,
            "rms_within_continuous": rms_ok,
            "points_outside_envelope": int((~inside).sum()),
            "ok": bool(inside.all() and rms_ok is not False),
        }
    return {
        "samples": len(mo.times),
        "duration_s": float(mo.times[-1] - mo.times[0]),
        "dwell_s": mo.dwell_s,
        "derivatives": "from the positions by 2nd-order finite differences"
        if mo.derived
        else "given",
        "torque_Nm": tau.tolist(),
        "joints": joints,
        "ok": all(v["ok"] for v in joints.values()),
    }
