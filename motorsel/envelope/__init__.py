"""A drive's torque-velocity envelope (TVS) at the joint: a convex polygon in (|torque|, |speed|).

docs/method.md section 1; papers (M-1), (M-2), (M-3), (G-1), (G-2). A DC motor on a gearhead of
reduction i and efficiency eta, seen at the output: torque tau = i * eta * tau_m, speed
w = w_m / i. Every bound is linear in (tau, w):

- speed-torque line at supply voltage U:  w <= (w0(U) - k * tau / (i * eta)) / i
- speed limit:   w <= min(motor max speed, gear max input speed) / i
- torque limit:  tau <= min(i * eta * tau_motor_limit, gear output torque limit)

so the envelope is P = {(tau, w) >= 0 : A [tau, w] <= b}, kept in both H-form (A, b) and V-form
(vertices, counter-clockwise from the origin). Units: N*m, rad/s, V, A, kg.

Modules: ``polygon`` (the Envelope polygon and its maps, the constant-power variant), ``drive``
(a motor on a gearhead, or an actuator, and its bounds per mode, voltage and current limit),
``quadrants`` (the four-quadrant form for LPs).
"""

from .drive import Bounds, Drive, drive_from_id
from .polygon import MODES, ConstantPowerEnvelope, Envelope
from .quadrants import FourQuadrantTVS, four_quadrant

__all__ = [
    "Bounds",
    "ConstantPowerEnvelope",
    "Drive",
    "Envelope",
    "FourQuadrantTVS",
    "MODES",
    "drive_from_id",
    "four_quadrant",
]
