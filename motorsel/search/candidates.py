"""Candidate drives per joint: every catalogue drive under a joint's filter, with the
envelope bounds the MILP needs."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from ..catalog import Catalog
from ..envelope import Bounds, Drive, Envelope, drive_from_id
from ..errors import EnvelopeError, MotorselError, TaskError
from ..task import JointFilter


@dataclass
class Candidate:
    """A drive for one joint, its envelope as the MILP sees it: tau <= T, qdot <= W, and the
    sloped edges a_t tau + a_w qdot <= b (a_w = 1); the polygon itself is built on demand."""

    id: str
    drive: Drive
    bounds: Bounds
    mass_kg: float
    objective: float
    T: float = 0.0
    W: float = 0.0
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    _envelope: Envelope | None = None

    @property
    def envelope(self) -> Envelope:
        if self._envelope is None:
            self._envelope = self.bounds.envelope()
        return self._envelope

    @property
    def max_torque(self) -> float:
        return self.T

    def speed_at(self, torque: float) -> float:
        return float(self.bounds.speed_at(torque))

    def torque_at(self, speed: float) -> float:
        t = self.bounds.torque_at(speed)
        return float(t) if np.isfinite(t) else -np.inf


def objective_value(drive: Drive, objective: str) -> float | None:
    if objective == "mass":
        return drive.mass_kg
    total = 0.0
    for p in drive.parts:
        if objective not in p.values:
            return None
        v = p.values.get(objective)
        if v is None:
            return None
        total += float(v)
    return total


def milp_shape(bd: Bounds) -> tuple[float, float, np.ndarray]:
    """T, W and the sloped edges (a_t, a_w, b) of a drive's bounds, normalised to a_w = 1."""
    T = W = np.inf
    edges = []
    for (at, aw), bb in zip(bd.A.tolist(), bd.b.tolist(), strict=True):
        if at > 1e-15:
            T = min(T, bb / at)
        if aw > 1e-15:
            W = min(W, bb / aw)
            if at > 1e-15:
                edges.append((at / aw, 1.0, bb / aw))
    return T, W, np.array(edges).reshape(-1, 3)


def build_candidates(
    catalog: Catalog, f: JointFilter, objective: str, cache: dict, progress=None
) -> tuple[list[Candidate], Counter]:
    """Every drive the catalogue offers under a joint's filter, with its envelope.
    `progress(done, total)` is called now and then."""
    rejected: Counter = Counter()
    if f.candidates is not None:
        ids = list(f.candidates)
    else:
        ids = [f"{m}+{g}" for m in sorted(catalog.compatibility) for g in catalog.gears_for(m)]
        if f.actuators:
            ids += sorted(catalog.actuators)
        if f.direct_drive:
            ids += sorted(catalog.motors)
    out = []
    for n_done, did in enumerate(ids):
        if progress is not None and n_done % 4096 == 0:
            progress(n_done, len(ids))
        key = (did, f.mode, f.voltage_V, f.current_limit_A)
        if key in cache:
            cand = cache[key]
            if isinstance(cand, str):
                rejected[cand] += 1
                continue
        else:
            try:
                drive = drive_from_id(catalog, did)
            except MotorselError as e:
                if f.candidates is not None:
                    raise TaskError(f"candidates: {e}") from None
                raise
            try:
                bd = drive.bounds(f.mode, voltage_V=f.voltage_V, current_limit_A=f.current_limit_A)
                if not (bd.max_torque > 0 and bd.max_speed > 0):
                    raise EnvelopeError(f"{did}: empty envelope")
            except EnvelopeError:
                cache[key] = f"no {f.mode} envelope (datasheet values missing)"
                rejected[cache[key]] += 1
                continue
            obj = objective_value(drive, objective)
            if obj is None:
                cache[key] = f"no value for objective {objective!r}"
                rejected[cache[key]] += 1
                continue
            T, W, edges = milp_shape(bd)
            cand = Candidate(did, drive, bd, drive.mass_kg, obj, T, W, edges)
            cache[key] = cand
        d = cand.drive
        parts = d.parts
        if f.makers is not None and not any(p.manufacturer in f.makers for p in parts):
            rejected["maker not allowed"] += 1
            continue
        if f.series is not None and not any(str(p.values.get("series")) in f.series for p in parts):
            rejected["series not allowed"] += 1
            continue
        if f.max_mass_kg is not None and cand.mass_kg > f.max_mass_kg:
            rejected["heavier than max_mass_kg"] += 1
            continue
        if f.min_torque_Nm is not None and cand.T < f.min_torque_Nm:
            rejected["below min_torque_Nm"] += 1
            continue
        if f.min_speed_rad_s is not None and cand.W < f.min_speed_rad_s:
            rejected["below min_speed_rad_s"] += 1
            continue
        if f.max_diameter_mm is not None:
            dia = [p.values.get("diameter_mm") for p in parts if p.values.get("diameter_mm")]
            if not dia or max(dia) > f.max_diameter_mm:
                rejected["diameter unknown or above max_diameter_mm"] += 1
                continue
        out.append(cand)
    return out, rejected
