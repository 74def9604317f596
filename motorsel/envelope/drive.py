"""A drive (motor + gearhead, motor alone, integrated actuator) and its linear bounds per mode,
supply voltage and controller current limit (docs/method.md section 1)."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..catalog import Actuator, Catalog, Gearhead, Motor
from ..catalog.parts import STALL_FROM_DATASHEET
from ..errors import EnvelopeError, MotorselError
from .polygon import MODES, Envelope, max_other


@dataclass(frozen=True)
class Drive:
    """What sits at one joint: a motor on a gearhead, a motor alone, or an integrated actuator."""

    id: str
    motor: Motor | None = None
    gear: Gearhead | None = None
    actuator: Actuator | None = None

    def __post_init__(self) -> None:
        if (self.motor is None) == (self.actuator is None):
            raise MotorselError(f"drive {self.id!r}: expected a motor or an actuator, not both")
        if self.actuator is not None and self.gear is not None:
            raise MotorselError(f"drive {self.id!r}: an integrated actuator takes no gearhead")

    @functools.cached_property
    def mass_kg(self) -> float:
        """[kg], the parts' masses summed (once per drive)."""
        return sum(p.mass_kg for p in self.parts)

    @property
    def transmission(self) -> tuple[float, float | None, float, float | None]:
        """(ratio, efficiency, motor-side inertia [kg m^2]: the rotor's and the gearhead's input
        inertia, 0 where a row gives none, backdriving efficiency: the row's, else the forward
        one), as a motion reads them; (1, 1, ., 1) without a gearhead, (1, 1, 0, 1) for an
        actuator."""
        m, g = self.motor, self.gear
        J = ((m.si("rotor_inertia_gcm2") or 0.0) if m is not None else 0.0) + (
            (g.si("inertia_gcm2") or 0.0) if g is not None else 0.0
        )
        if g is None:
            return (1.0, 1.0, J, 1.0)
        back = g.efficiency_back
        return (g.reduction, g.efficiency, J, g.efficiency if back is None else back)

    @property
    def parts(self):
        return [p for p in (self.motor, self.gear, self.actuator) if p is not None]

    def envelope(
        self,
        mode: str = "continuous",
        *,
        voltage_V: float | None = None,
        current_limit_A: float | None = None,
    ) -> Envelope:
        """The envelope at the joint in `mode` (continuous | intermittent | line)."""
        return self.bounds(mode, voltage_V=voltage_V, current_limit_A=current_limit_A).envelope()

    def bounds(
        self,
        mode: str = "continuous",
        *,
        voltage_V: float | None = None,
        current_limit_A: float | None = None,
    ) -> Bounds:
        """The envelope's inequalities, without building its polygon (cheap; for the search)."""
        if mode not in MODES:
            raise EnvelopeError(f"mode {mode!r}: expected one of {', '.join(MODES)}")
        if voltage_V is not None and not voltage_V > 0:
            raise EnvelopeError(f"voltage {voltage_V} V: expected > 0")
        if current_limit_A is not None and not current_limit_A > 0:
            raise EnvelopeError(f"current limit {current_limit_A} A: expected > 0")
        if self.actuator is not None:
            return _actuator_bounds(self, mode, voltage_V, current_limit_A)
        return _motor_bounds(self, mode, voltage_V, current_limit_A)


@dataclass(frozen=True)
class Bounds:
    """A drive's envelope as named inequalities A [tau, w] <= b (axes not included)."""

    A: np.ndarray
    b: np.ndarray
    names: tuple[str, ...]
    mode: str
    label: str
    notes: tuple[str, ...]
    limits: dict

    @property
    def max_torque(self) -> float:
        """min over the bounds of b / a_tau: the polygon's largest torque (it holds the origin)."""
        a = self.A[:, 0]
        return float(np.min(self.b[a > 0] / a[a > 0]))

    @property
    def max_speed(self) -> float:
        a = self.A[:, 1]
        return float(np.min(self.b[a > 0] / a[a > 0]))

    @property
    def gear_torque(self) -> float:
        """The gearhead's output torque limit in this mode [N*m], which the joint torque must
        keep in both power directions (inf: no gearhead, or its row gives none)."""
        return float(self.limits.get("gear_torque_Nm", np.inf))

    def motor_side(self) -> Bounds:
        """These bounds without the gearhead's torque limit (with the motor's own, the
        controller's, in its place): what the output-equivalent motor torque i eta tau_m of a
        motion is checked against; the gearhead's limit holds the joint torque (`gear_torque`)."""
        if "gear_torque_Nm" not in self.limits:
            return self
        keep = [
            k
            for k, n in enumerate(self.names)
            if not (n.startswith("gear ") and self.A[k, 1] == 0.0)
        ]
        A, b, names = self.A[keep], self.b[keep], [self.names[k] for k in keep]
        if "motor_torque_Nm" in self.limits and not any(
            self.A[k, 1] == 0.0 and self.A[k, 0] > 0 for k in keep
        ):
            A = np.r_[A, [[1.0, 0.0]]]
            b = np.r_[b, self.limits["motor_torque_Nm"]]
            names.append(self.limits["motor_torque_bound"])
        limits = {k: v for k, v in self.limits.items() if k != "gear_torque_Nm"}
        if "motor_torque_Nm" in limits:
            limits["max_torque_Nm"] = limits["motor_torque_Nm"]
        else:
            limits.pop("max_torque_Nm", None)
        return Bounds(A, b, tuple(names), self.mode, self.label, self.notes, limits)

    def speed_at(self, torque):
        """As Envelope.speed_at, from the inequalities alone."""
        return max_other(
            self.A, self.b, np.abs(np.asarray(torque, float)), 0, self.max_torque, self.max_speed
        )

    def torque_at(self, speed):
        return max_other(
            self.A, self.b, np.abs(np.asarray(speed, float)), 1, self.max_torque, self.max_speed
        )

    def envelope(self) -> Envelope:
        env = Envelope.from_halfplanes(
            self.A,
            self.b,
            mode=self.mode,
            label=self.label,
            notes=self.notes,
            limits=self.limits,
            names=self.names,
        )
        active = env.active_bounds()
        inactive = [n for n in self.names if n not in active]
        extra = [f"bounded by {', '.join(active)}"]
        if inactive:
            extra.append(f"not reached: {', '.join(inactive)}")
        return Envelope(
            env.A,
            env.b,
            env.vertices,
            self.mode,
            self.label,
            (*extra, *env.notes),
            env.limits,
            env.bound_names,
        )


def no_efficiency(drive_id: str, gear_id: str) -> str:
    """Why a drive whose gearhead row leaves the efficiency to the task has no envelope yet."""
    return (
        f"{drive_id}: gearhead {gear_id} gives no efficiency (its catalogue row leaves it to the "
        "task): set it under [gear_efficiency] in the task file (`motorsel envelope`: "
        "--gear-efficiency)"
    )


def _motor_bounds(d: Drive, mode: str, U: float | None, I_lim: float | None) -> Bounds:
    m, g = d.motor, d.gear
    assert m is not None
    notes: list[str] = []
    i, eta = (g.reduction, g.efficiency) if g is not None else (1.0, 1.0)
    if eta is None:
        raise EnvelopeError(no_efficiency(d.id, g.id))
    U_nom = m.voltage_V
    U = U_nom if U is None else U
    w0 = m.no_load_speed_rad_s
    if U != U_nom:
        kn = m.speed_constant_rad_s_per_V
        kt = m.torque_constant_Nm_per_A
        if kn:
            slope, how = kn, "speed_constant_rpm_per_V"
        elif kt:
            slope, how = 1.0 / kt, "1/torque_constant"
        else:
            slope, how = w0 / U_nom, "no-load speed proportional to voltage"
        w0 = w0 + (U - U_nom) * slope
        notes.append(f"no-load speed at {U:g} V from the {U_nom:g} V value with slope {how}")
        if w0 <= 0:
            raise EnvelopeError(f"{d.id}: at {U:g} V the motor does not turn (no-load speed <= 0)")
    k, k_how = m.gradient_rad_s_per_Nm()
    notes.append(f"speed-torque gradient from {k_how}")
    if k_how != STALL_FROM_DATASHEET:
        notes.append(
            "stall torque derived as no-load speed / gradient, not the datasheet's (none given)"
        )
    I0 = m.si("no_load_current_mA") or 0.0
    A: list[list[float]] = [[k / (i * i * eta), 1.0]]
    b: list[float] = [w0 / i]
    names = [f"speed-torque line at {U:g} V"]
    limits: dict = {
        "voltage_V": U,
        "no_load_speed_rad_s": w0 / i,
        "stall_torque_Nm": w0 / k * i * eta,
        "stall_torque_source": "datasheet" if k_how == STALL_FROM_DATASHEET else "derived",
    }

    # speed limits (motor, gear input), referred to the output
    motor_speed = m.si("max_speed_rpm")
    if mode == "continuous" and m.si("max_continuous_speed_rpm"):
        motor_speed = m.si("max_continuous_speed_rpm")
    speeds = {"motor max speed": motor_speed}
    if g is not None:
        cont, inter = (
            g.si("max_continuous_input_speed_rpm"),
            g.si("max_intermittent_input_speed_rpm"),
        )
        speeds["gear max input speed"] = (
            (cont or inter) if mode == "continuous" else (inter or cont)
        )
    speeds = {k_: v for k_, v in speeds.items() if v}
    if speeds:
        name, w_lim = min(speeds.items(), key=lambda kv: kv[1])
        A.append([0.0, 1.0])
        b.append(w_lim / i)
        names.append(name)
        limits["max_speed_rad_s"] = w_lim / i
    if g is not None and not any(k_.startswith("gear") for k_ in speeds):
        notes.append("gearhead gives no input-speed limit")

    torques: dict[str, float] = {}
    kt = m.torque_constant_Nm_per_A
    if mode == "continuous":
        tn, derived = m.continuous_torque_Nm()
        if derived:
            notes.append("nominal torque derived as k_t * (nominal current - no-load current)")
        if tn is None:
            raise EnvelopeError(
                f"{d.id}: motor {m.id} has no continuous rating (nominal_torque_mNm, or "
                "nominal_current_A with torque_constant_mNm_per_A); "
                "use mode 'intermittent' or 'line'"
            )
        torques["motor nominal torque"] = i * eta * tn
        if g is not None:
            gc = g.si("max_continuous_torque_Nm")
            if gc:
                torques["gear max continuous torque"] = gc
            else:
                notes.append("gearhead gives no continuous torque limit")
    elif mode == "intermittent":
        mi = m.si("max_intermittent_torque_mNm")
        if mi:
            torques["motor max intermittent torque"] = i * eta * mi
        if g is not None:
            gi = g.si("max_intermittent_torque_Nm")
            gc = g.si("max_continuous_torque_Nm")
            if gi:
                torques["gear max intermittent torque"] = gi
            elif gc:
                torques["gear max continuous torque"] = gc
                notes.append("gearhead gives no intermittent torque: its continuous limit is used")
            else:
                notes.append("gearhead gives no torque limit")
    if I_lim is not None:
        if not kt:
            raise EnvelopeError(
                f"{d.id}: a current limit needs the motor's torque_constant_mNm_per_A"
            )
        torques["controller current limit"] = i * eta * kt * max(I_lim - I0, 0.0)
    return _with_torque_cap(A, b, names, limits, torques, mode, d.id, notes)


def _actuator_bounds(d: Drive, mode: str, U: float | None, I_lim: float | None) -> Bounds:
    a = d.actuator
    assert a is not None
    U_nom = float(a.si("nominal_voltage_V"))
    s = 1.0 if U is None else U / U_nom
    T, W = float(a.si("output_stall_torque_Nm")) * s, float(a.si("output_no_load_speed_rpm")) * s
    notes = ["speed-torque line from the datasheet's output stall torque and no-load speed"]
    if s != 1.0:
        notes.append(f"stall torque and no-load speed scaled by U/U_nom = {s:.4g}")
    A: list[list[float]] = [[W / T, 1.0]]
    b: list[float] = [W]
    names = [f"speed-torque line at {U_nom * s:g} V"]
    limits = {
        "voltage_V": U_nom * s,
        "no_load_speed_rad_s": W,
        "stall_torque_Nm": T,
        "stall_torque_source": "datasheet",
    }
    torques: dict[str, float] = {}
    if mode == "continuous":
        tc = a.si("output_continuous_torque_Nm")
        if tc is None:
            raise EnvelopeError(
                f"{d.id}: actuator has no continuous torque rating (output_continuous_torque_Nm); "
                "use mode 'intermittent' or 'line'"
            )
        torques["actuator continuous torque"] = tc
    if I_lim is not None:
        Is = a.si("stall_current_A")
        if not Is:
            raise EnvelopeError(f"{d.id}: a current limit needs the actuator's stall_current_A")
        torques["controller current limit"] = T * min(1.0, I_lim / (Is * s))
        notes.append("current limit taken as proportional to stall torque / stall current")
    return _with_torque_cap(A, b, names, limits, torques, mode, d.id, notes)


def _with_torque_cap(A, b, names, limits, torques: dict[str, float], mode, label, notes) -> Bounds:
    """Add the lowest of the named torque limits (if any) and freeze the bounds. The gearhead's
    own limit and the lowest of the others are kept apart in `limits` as well
    (`gear_torque_Nm`, `motor_torque_Nm`): the polygon's torque axis is the output-equivalent
    motor torque i eta tau_m where the motor drives the load, but the gearhead's output carries
    the joint torque in both power directions, so a motion checks the two separately
    (docs/method.md 7.2)."""
    gear = {k: v for k, v in torques.items() if k.startswith("gear ")}
    motor = {k: v for k, v in torques.items() if not k.startswith("gear ")}
    if gear:
        limits["gear_torque_Nm"] = min(gear.values())
    if motor:
        limits["motor_torque_bound"], limits["motor_torque_Nm"] = min(
            motor.items(), key=lambda kv: kv[1]
        )
    if torques:
        name, t_lim = min(torques.items(), key=lambda kv: kv[1])
        A.append([1.0, 0.0])
        b.append(t_lim)
        names.append(name)
        limits["max_torque_Nm"] = t_lim
    return Bounds(
        np.array(A, float), np.array(b, float), tuple(names), mode, label, tuple(notes), limits
    )


def drive_from_id(catalog: Catalog, drive_id: str) -> Drive:
    """A drive from its id: ``MOTOR_ID+GEAR_ID``, a motor alone (direct drive) or an actuator."""
    drive_id = drive_id.strip()
    if "+" in drive_id:
        mid, gid = (s.strip() for s in drive_id.split("+", 1))
        motor, gear = catalog.motor(mid), catalog.gear(gid)
        catalog.check_compatible(mid, gid)
        return Drive(drive_id, motor=motor, gear=gear)
    if drive_id in catalog.actuators:
        return Drive(drive_id, actuator=catalog.actuators[drive_id])
    if drive_id in catalog.motors:
        return Drive(drive_id, motor=catalog.motors[drive_id])
    if drive_id in catalog.gears:
        raise MotorselError(
            f"{drive_id!r} is a gearhead; a drive is MOTOR_ID+GEAR_ID, a motor or an actuator"
        )
    from ..errors import UnknownPart

    raise UnknownPart(drive_id, catalog.close_ids(drive_id), "drive")
