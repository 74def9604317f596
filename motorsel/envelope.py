"""A drive's torque-velocity envelope (TVS) at the joint: a convex polygon in (|torque|, |speed|).

docs/method.md section 1; papers (M-1), (M-2), (M-3), (G-1), (G-2). A DC motor on a gearhead of
reduction i and efficiency eta, seen at the output: torque tau = i * eta * tau_m, speed
w = w_m / i. Every bound is linear in (tau, w):

- speed-torque line at supply voltage U:  w <= (w0(U) - k * tau / (i * eta)) / i
- speed limit:   w <= min(motor max speed, gear max input speed) / i
- torque limit:  tau <= min(i * eta * tau_motor_limit, gear output torque limit)

so the envelope is P = {(tau, w) >= 0 : A [tau, w] <= b}, kept in both H-form (A, b) and V-form
(vertices, counter-clockwise from the origin). Units: N*m, rad/s, V, A, kg.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .catalog import Actuator, Catalog, Gearhead, Motor
from .errors import EnvelopeError, MotorselError

MODES = ("continuous", "intermittent", "line")


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points, counter-clockwise, collinear points dropped (monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts, dtype=float).reshape(-1, 2)
    scale = max(max(abs(x), abs(y)) for x, y in pts) or 1.0

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def chain(seq):
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= 1e-12 * scale * scale:
                out.pop()
            out.append(p)
        return out

    lower, upper = chain(pts), chain(reversed(pts))
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _start_at_origin(v: np.ndarray) -> np.ndarray:
    k = int(np.argmin(np.abs(v).sum(axis=1)))
    return np.roll(v, -k, axis=0)


@dataclass(frozen=True)
class Envelope:
    """A convex torque-velocity polygon in the positive quadrant, containing the origin.

    `A`, `b`: H-form A @ [tau, w] <= b (tau >= 0 and w >= 0 included). `vertices`: V-form,
    counter-clockwise from (0, 0). `notes`: which datasheet values bound it and any fallbacks taken.
    """

    A: np.ndarray
    b: np.ndarray
    vertices: np.ndarray
    mode: str = "given"
    label: str = ""
    notes: tuple[str, ...] = ()
    limits: dict = field(default_factory=dict)
    bound_names: tuple[str, ...] = ()

    @classmethod
    def from_halfplanes(
        cls,
        A: Sequence,
        b: Sequence,
        *,
        mode: str = "given",
        label: str = "",
        notes: Sequence[str] = (),
        limits: dict | None = None,
        names: Sequence[str] = (),
    ) -> Envelope:
        """Build from inequalities A [tau, w] <= b; tau >= 0, w >= 0 are added.

        `names` (one per row of A) say what each bound is; `active_bounds()` reports those that
        touch the polygon."""
        A = np.vstack([np.asarray(A, float).reshape(-1, 2), [[-1.0, 0.0], [0.0, -1.0]]])
        b = np.concatenate([np.asarray(b, float).ravel(), [0.0, 0.0]])
        names = tuple(names) or tuple(f"bound {k}" for k in range(len(b) - 2))
        names = names + ("torque >= 0", "speed >= 0")
        if not np.all(np.isfinite(A)) or not np.all(np.isfinite(b)):
            raise EnvelopeError(f"{label or 'envelope'}: non-finite bound in {b.tolist()}")
        scale = float(np.max(np.abs(b))) or 1.0
        pts = []
        m = len(b)
        for i in range(m):
            for j in range(i + 1, m):
                M = A[[i, j]]
                det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
                if abs(det) < 1e-14 * (np.abs(M).max() ** 2):
                    continue
                x = np.linalg.solve(M, b[[i, j]])
                if np.all(A @ x <= b + 1e-9 * scale * np.maximum(1.0, np.abs(A).sum(axis=1))):
                    pts.append(np.maximum(x, 0.0))
        v = _hull(np.array(pts)) if pts else np.zeros((0, 2))
        if len(v) < 3:
            raise EnvelopeError(
                f"{label or 'envelope'}: the limits leave no torque-speed area "
                f"(vertices {np.round(v, 6).tolist()})"
            )
        return cls(A, b, _start_at_origin(v), mode, label, tuple(notes), dict(limits or {}), names)

    @classmethod
    def from_vertices(
        cls, points: Sequence[Sequence[float]], *, label: str = "", notes: Sequence[str] = ()
    ) -> Envelope:
        """Envelope of a measured actuator given by (|tau| N*m, |w| rad/s) points.

        The polygon is the convex hull of the points, the origin and the points' projections on
        both axes (a drive that can hold tau at speed w can also hold less of either).
        """
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
            raise EnvelopeError(f"{label or 'envelope'}: expected a list of [torque, speed] pairs")
        if not np.all(np.isfinite(p)) or np.any(p < 0):
            bad = p[~np.all(np.isfinite(p) & (p >= 0), axis=1)][0].tolist()
            raise EnvelopeError(
                f"{label or 'envelope'}: vertex {bad} is not >= 0; vertices are (|torque| N*m, "
                "|speed| rad/s)"
            )
        closure = np.vstack(
            [p, [[0.0, 0.0]], np.c_[p[:, 0], 0 * p[:, 1]], np.c_[0 * p[:, 0], p[:, 1]]]
        )
        v = _hull(closure)
        if len(v) < 3:
            raise EnvelopeError(f"{label or 'envelope'}: the vertices span no area")
        v = _start_at_origin(v)
        nxt = np.roll(v, -1, axis=0)
        d = nxt - v
        A = np.c_[d[:, 1], -d[:, 0]]
        norm = np.linalg.norm(A, axis=1, keepdims=True)
        A = A / norm
        b = np.einsum("ij,ij->i", A, v)
        names = tuple(f"edge {k}" for k in range(len(b)))
        return cls(A, b, v, "given", label, tuple(notes), {}, names)

    # ------------------------------------------------------------------ queries

    @property
    def max_torque(self) -> float:
        """Largest |torque| in the envelope, N*m."""
        return float(self.vertices[:, 0].max())

    @property
    def max_speed(self) -> float:
        """Largest |speed| in the envelope, rad/s."""
        return float(self.vertices[:, 1].max())

    def speed_at(self, torque):
        """xi_tau->qdot (M-1): the largest |speed| usable while exerting |torque| (N*m -> rad/s).

        Concave and non-increasing on [0, max_torque]; NaN beyond it (the drive cannot hold the
        torque at all). Accepts scalars or arrays.
        """
        return self._max_other(np.abs(np.asarray(torque, float)), 0)

    def torque_at(self, speed):
        """xi_qdot->tau (M-2): the largest |torque| usable while moving at |speed| (rad/s -> N*m).

        NaN beyond max_speed."""
        return self._max_other(np.abs(np.asarray(speed, float)), 1)

    def _max_other(self, x: np.ndarray, axis: int):
        return _max_other(self.A, self.b, x, axis, self.max_torque, self.max_speed)

    def active_bounds(self) -> list[str]:
        """Names of the bounds that form an edge of the polygon (two vertices on them)."""
        scale = max(self.max_torque, self.max_speed)
        out = []
        for name, a, bb in zip(self.bound_names, self.A, self.b, strict=True):
            on = np.abs(self.vertices @ a - bb) <= 1e-9 * max(1.0, abs(bb), scale)
            if on.sum() >= 2 and not name.endswith(">= 0"):
                out.append(name)
        return out

    def contains(self, torque, speed, tol: float = 1e-9) -> np.ndarray:
        """Whether (|torque|, |speed|) points lie in the envelope (relative tolerance)."""
        pts = np.c_[np.abs(np.ravel(torque)), np.abs(np.ravel(speed))]
        scale = np.maximum(1.0, np.abs(self.b))
        return np.all(pts @ self.A.T <= self.b + tol * scale, axis=1)

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "mode": self.mode,
            "vertices": [[float(t), float(w)] for t, w in self.vertices],
            "inequalities": {
                "A": self.A.tolist(),
                "b": self.b.tolist(),
                "meaning": "A @ [torque_Nm, speed_rad_s] <= b",
            },
            "max_torque_Nm": self.max_torque,
            "max_speed_rad_s": self.max_speed,
            "limits": self.limits,
            "active_bounds": self.active_bounds(),
            "notes": list(self.notes),
        }


def _max_other(A: np.ndarray, b: np.ndarray, x, axis: int, max_torque: float, max_speed: float):
    """The largest value of the other coordinate at coordinate `axis` = x, over the polygon
    A [tau, w] <= b; NaN beyond the polygon. One function for envelopes and bounds."""
    other = 1 - axis
    bounding = A[:, other] > 1e-15
    limiting = ~bounding & (A[:, axis] > 1e-15)
    xs = np.atleast_1d(np.asarray(x, float))[:, None]
    vals = (b[bounding] - A[bounding, axis] * xs) / A[bounding, other]
    y = vals.min(axis=1)
    top = max_torque if axis == 0 else max_speed
    beyond = (xs[:, 0] > top * (1 + 1e-12) + 1e-15) | (y < -1e-12 * max(max_speed, max_torque))
    if limiting.any():
        xmax = (b[limiting] / A[limiting, axis]).min()
        beyond |= xs[:, 0] > xmax * (1 + 1e-12) + 1e-15
    y = np.where(beyond, np.nan, np.maximum(y, 0.0))
    return float(y[0]) if np.ndim(x) == 0 else y.reshape(np.shape(x))


@dataclass(frozen=True)
class ConstantPowerEnvelope:
    """(M-3): a drive known only by its power psi, max speed and max torque.

    xi(tau) = min(max_speed, psi / tau) for tau <= max_torque. The set under a hyperbola is not
    convex, so this is not an `Envelope`; `speed_at` and `torque_at` are exact, and `vertices`
    samples the boundary for plots. Where a convex TVS is needed (grasp LPs), give vertices instead.
    """

    power_W: float
    max_speed_rad_s: float
    max_torque_Nm: float
    label: str = ""
    mode: str = "power"

    def __post_init__(self) -> None:
        for name in ("power_W", "max_speed_rad_s", "max_torque_Nm"):
            x = getattr(self, name)
            if not (np.isfinite(x) and x > 0):
                raise EnvelopeError(f"{self.label or 'power envelope'}: {name} = {x}, expected > 0")

    @property
    def max_torque(self) -> float:
        return self.max_torque_Nm

    @property
    def max_speed(self) -> float:
        return self.max_speed_rad_s

    def speed_at(self, torque):
        t = np.abs(np.asarray(torque, float))
        with np.errstate(divide="ignore"):
            w = np.minimum(self.max_speed_rad_s, self.power_W / t)
        w = np.where(t > self.max_torque_Nm * (1 + 1e-12), np.nan, w)
        return float(w) if np.ndim(w) == 0 else w

    def torque_at(self, speed):
        w = np.abs(np.asarray(speed, float))
        with np.errstate(divide="ignore"):
            t = np.minimum(self.max_torque_Nm, self.power_W / w)
        t = np.where(w > self.max_speed_rad_s * (1 + 1e-12), np.nan, t)
        return float(t) if np.ndim(t) == 0 else t

    @property
    def notes(self) -> tuple[str, ...]:
        return (
            f"constant power {self.power_W:g} W (M-3): speed = min(max speed, P / torque); "
            "the region is not convex",
        )

    @property
    def vertices(self) -> np.ndarray:
        t_corner = min(self.power_W / self.max_speed_rad_s, self.max_torque_Nm)
        ts = np.linspace(t_corner, self.max_torque_Nm, 33)
        pts = [[0.0, 0.0], [0.0, self.max_speed_rad_s]] + [[t, self.speed_at(t)] for t in ts]
        return np.array(pts + [[self.max_torque_Nm, 0.0]])


# ----------------------------------------------------------------------------- drives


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

    @property
    def mass_kg(self) -> float:
        return sum(p.mass_kg for p in self.parts)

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

    def speed_at(self, torque):
        """As Envelope.speed_at, from the inequalities alone."""
        return _max_other(
            self.A, self.b, np.abs(np.asarray(torque, float)), 0, self.max_torque, self.max_speed
        )

    def torque_at(self, speed):
        return _max_other(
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


def _motor_bounds(d: Drive, mode: str, U: float | None, I_lim: float | None) -> Bounds:
    m, g = d.motor, d.gear
    assert m is not None
    notes: list[str] = []
    i, eta = (g.reduction, g.efficiency) if g is not None else (1.0, 1.0)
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
    I0 = m.si("no_load_current_mA") or 0.0
    A: list[list[float]] = [[k / (i * i * eta), 1.0]]
    b: list[float] = [w0 / i]
    names = [f"speed-torque line at {U:g} V"]
    limits: dict[str, float] = {
        "voltage_V": U,
        "no_load_speed_rad_s": w0 / i,
        "stall_torque_Nm": w0 / k * i * eta,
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
        tn = m.si("nominal_torque_mNm")
        if tn is None:
            In = m.si("nominal_current_A")
            if In and kt:
                tn = kt * (In - I0)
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
    limits = {"voltage_V": U_nom * s, "no_load_speed_rad_s": W, "stall_torque_Nm": T}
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
    """Add the lowest of the named torque limits (if any) and freeze the bounds."""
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
    from .errors import UnknownPart

    raise UnknownPart(drive_id, catalog.close_ids(drive_id), "drive")


# ----------------------------------------------------------------------------- four quadrants


@dataclass(frozen=True)
class FourQuadrantTVS:
    """(G-2): the signed TVS as linear constraints, for LPs with torque and speed as variables.

    Variables y = [tau, tau_max, tau_min, qdot, qdot_max, qdot_min]; constraints A y <= b say
    tau_min <= tau <= tau_max, qdot_min <= qdot <= qdot_max, and (tau_max, qdot_max),
    (tau_max, -qdot_min), (-tau_min, qdot_max), (-tau_min, -qdot_min) all lie in the envelope.
    The projection on (tau, qdot) is exactly {(tau, qdot) : (|tau|, |qdot|) in the envelope}.
    """

    A: np.ndarray
    b: np.ndarray
    variables: tuple[str, ...] = ("tau", "tau_max", "tau_min", "qdot", "qdot_max", "qdot_min")


def four_quadrant(env: Envelope) -> FourQuadrantTVS:
    """Build the (G-2) constraints of one joint from its envelope."""
    if not isinstance(env, Envelope):
        raise EnvelopeError("the four-quadrant TVS needs a convex envelope (give vertices)")
    rows: list[np.ndarray] = []
    rhs: list[float] = []
    # tau - tau_max <= 0, tau_min - tau <= 0, same for qdot
    for r in ([1, -1, 0, 0, 0, 0], [-1, 0, 1, 0, 0, 0], [0, 0, 0, 1, -1, 0], [0, 0, 0, -1, 0, 1]):
        rows.append(np.array(r, float))
        rhs.append(0.0)
    # (s1 * t_var, s2 * w_var) in P: a_t * s1 * t_var + a_w * s2 * w_var <= b
    for t_idx, s1 in ((1, 1.0), (2, -1.0)):
        for w_idx, s2 in ((4, 1.0), (5, -1.0)):
            for (at, aw), bb in zip(env.A, env.b, strict=True):
                r = np.zeros(6)
                r[t_idx] = s1 * at
                r[w_idx] = s2 * aw
                rows.append(r)
                rhs.append(float(bb))
    return FourQuadrantTVS(np.array(rows), np.array(rhs))
