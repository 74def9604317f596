"""The envelope polygon: H-form and V-form, the speed left at a torque and the torque left
at a speed (M-1, M-2); the constant-power drive (M-3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import EnvelopeError
from ..units import MODES as MODES  # defined without numpy (the CLI's start); re-exported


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
        return self.max_other(np.abs(np.asarray(torque, float)), 0)

    def torque_at(self, speed):
        """xi_qdot->tau (M-2): the largest |torque| usable while moving at |speed| (rad/s -> N*m).

        NaN beyond max_speed."""
        return self.max_other(np.abs(np.asarray(speed, float)), 1)

    def speeds_at(self, torques: np.ndarray) -> np.ndarray:
        """`speed_at` of many torques at once (an array, NaN beyond max_torque)."""
        return np.asarray(self.speed_at(np.asarray(torques, float)), float)

    def torques_at(self, speeds: np.ndarray) -> np.ndarray:
        """`torque_at` of many speeds at once (an array, NaN beyond max_speed)."""
        return np.asarray(self.torque_at(np.asarray(speeds, float)), float)

    def max_other(self, x: np.ndarray, axis: int):
        return max_other(self.A, self.b, x, axis, self.max_torque, self.max_speed)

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


def max_other(A: np.ndarray, b: np.ndarray, x, axis: int, max_torque: float, max_speed: float):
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

    def speeds_at(self, torques: np.ndarray) -> np.ndarray:
        return np.asarray(self.speed_at(np.asarray(torques, float)), float)

    def torques_at(self, speeds: np.ndarray) -> np.ndarray:
        return np.asarray(self.torque_at(np.asarray(speeds, float)), float)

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
