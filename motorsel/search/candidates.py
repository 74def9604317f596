"""Candidate drives per joint: every catalogue drive under a joint's filter, with the
envelope bounds the MILP needs.

The catalogue's motor-gear pairs are held as columns (`Columns`): the bounds of all of them are
computed at once as array operations from per-motor and per-gearhead values, the same
arithmetic, operation by operation, as a single drive's `Drive.bounds` (docs/method.md section
1), so the numbers are equal to the last bit (tests compare the two on the whole catalogue). A
joint's candidates are a `CandidateSet`: indices into the columns, with the arrays the
pruning uses; a `Candidate` object, and its `Drive` and `Bounds`, are made only when asked for
(the survivors of the pruning, reports)."""

from __future__ import annotations

import dataclasses
import functools
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import tolerances
from ..catalog import Catalog
from ..catalog.identity import series_matches
from ..envelope import Bounds, Drive, Envelope, drive_from_id
from ..errors import EnvelopeError, MotorselError, TaskError
from ..task import JointFilter

EDGE_TOL = tolerances.EDGE  # a bound's coefficient counts as zero below this (`milp_shape`)

# a variant of a drive (another winding, bearing or brush option of one size): the same mass
# and objective, max torque and max speed within this (relative); both searches list such
# drives beside the ranked one instead of ranking them again
VARIANT_TOLERANCE = 0.02


class Candidate:
    """A drive for one joint, its envelope as the MILP sees it: tau <= T, qdot <= W, and the
    sloped edges a_t tau + a_w qdot <= b (a_w = 1). The drive, its bounds and polygon are
    built on demand."""

    def __init__(
        self,
        id: str,
        mass_kg: float,
        objective: float,
        T: float,
        W: float,
        edges: np.ndarray,
        *,
        drive: Drive | None = None,
        bounds: Bounds | None = None,
        source: Columns | None = None,
        T_motor: float | None = None,
        T_gear: float = np.inf,
    ):
        self.id, self.mass_kg, self.objective = id, mass_kg, objective
        self.T, self.W, self.edges = T, W, edges
        # the motor side's torque cap and the gearhead's (docs/method.md 7.2)
        self.T_motor = T if T_motor is None else T_motor
        self.T_gear = T_gear
        self._drive, self._bounds, self._source = drive, bounds, source
        self._envelope: Envelope | None = None

    def __repr__(self) -> str:
        return f"Candidate({self.id!r}, {self.mass_kg:g} kg, T={self.T:.4g}, W={self.W:.4g})"

    @property
    def drive(self) -> Drive:
        if self._drive is None:
            self._drive = drive_from_id(self._source.catalog, self.id)
        return self._drive

    @property
    def bounds(self) -> Bounds:
        if self._bounds is None:
            s = self._source
            self._bounds = self.drive.bounds(
                s.mode, voltage_V=s.voltage_V, current_limit_A=s.current_limit_A
            )
        return self._bounds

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

    def speeds_at(self, torques: np.ndarray) -> np.ndarray:
        """`speed_at` of many torques at once (the same arithmetic, element by element)."""
        return np.asarray(self.bounds.speed_at(np.asarray(torques, float)), float)

    def torque_at(self, speed: float) -> float:
        t = self.bounds.torque_at(speed)
        return float(t) if np.isfinite(t) else -np.inf

    def torques_at(self, speeds: np.ndarray) -> np.ndarray:
        """`torque_at` of many speeds at once (-inf where out of reach)."""
        t = np.asarray(self.bounds.torque_at(np.asarray(speeds, float)), float)
        return np.where(np.isfinite(t), t, -np.inf)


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
        if at > EDGE_TOL:
            T = min(T, bb / at)
        if aw > EDGE_TOL:
            W = min(W, bb / aw)
            if at > EDGE_TOL:
                edges.append((at / aw, 1.0, bb / aw))
    return T, W, np.array(edges).reshape(-1, 3)


# ---------------------------------------------------------------------------------------------
# columns


# positions of drives in columns and of their part rows (a catalogue's pairs are far fewer
# than 2**31: `limits.max_pairs`)
INDEX = np.int32


@dataclass(frozen=True)
class Layout:
    """Which rows a list of drives is made of: the positions of the drives with a motor
    (`motored`, a pair or a motor alone; the others are actuators), the distinct motor and
    gearhead ids (sorted), and per motored drive the index of its motor and of its gearhead
    (-1: none) among them."""

    n: int
    motored: np.ndarray
    motor_ids: list[str]
    gear_ids: list[str]
    motor_index: np.ndarray
    gear_index: np.ndarray
    actuators: dict[int, str]  # the others: position -> the actuator's id

    def __post_init__(self):
        if self.n >= 2**31:
            raise MotorselError(f"{self.n:,} drives for one joint: at most 2**31 - 1")

    @classmethod
    def of(cls, drives: list[tuple[str, str | None, str | None]]) -> Layout:
        motored = [k for k, d in enumerate(drives) if d[1] is not None]
        m_ids = sorted({drives[k][1] for k in motored})
        g_ids = sorted({drives[k][2] for k in motored if drives[k][2] is not None})
        m_pos = {m: a for a, m in enumerate(m_ids)}
        g_pos = {g: a for a, g in enumerate(g_ids)}
        mi = np.array([m_pos[drives[k][1]] for k in motored], INDEX)
        gi = np.array([g_pos.get(drives[k][2], -1) for k in motored], INDEX)
        actuators = {k: d[0] for k, d in enumerate(drives) if d[1] is None}
        return cls(len(drives), np.array(motored, INDEX), m_ids, g_ids, mi, gi, actuators)

    @classmethod
    def of_catalog(cls, catalog: Catalog, actuators: bool, direct_drive: bool) -> Layout:
        """The drives a joint's filter draws from the whole catalogue, in `_drives_of`'s order
        (every compatible pair, then the actuators, then the motors alone), without making a
        tuple and an id per drive."""
        pairs = sorted(catalog.compatibility)
        alone = sorted(catalog.motors) if direct_drive else []
        m_ids = sorted(set(pairs) | set(alone))
        m_pos = {m: a for a, m in enumerate(m_ids)}
        per_motor = [catalog.gears_for(m) for m in pairs]
        g_ids = sorted({g for gs in per_motor for g in gs})
        g_pos = {g: a for a, g in enumerate(g_ids)}
        mi = np.repeat(np.array([m_pos[m] for m in pairs], INDEX),
                       [len(gs) for gs in per_motor])  # fmt: skip
        gi = np.array([g_pos[g] for gs in per_motor for g in gs], INDEX)
        acts = sorted(catalog.actuators) if actuators else []
        n_pairs = len(gi)
        motored = np.r_[np.arange(n_pairs), n_pairs + len(acts) + np.arange(len(alone))]
        mi = np.r_[mi, np.array([m_pos[m] for m in alone], INDEX)].astype(INDEX)
        gi = np.r_[gi, np.full(len(alone), -1, INDEX)].astype(INDEX)
        return cls(n_pairs + len(acts) + len(alone), motored.astype(INDEX), m_ids, g_ids, mi,
                   gi, {n_pairs + a: aid for a, aid in enumerate(acts)})  # fmt: skip

    def per_drive(self, which: int) -> np.ndarray:
        """Per drive: the index of its motor (`which` 0) or gearhead (1), -1: none."""
        out = np.full(self.n, -1, INDEX)
        out[self.motored] = self.motor_index if which == 0 else self.gear_index
        return out


class DriveIds(Sequence):
    """The ids of a layout's drives ("motor+gearhead", a motor's alone, an actuator's), each
    made when asked: a large catalogue's drives hold no string each."""

    def __init__(self, layout: Layout):
        self.layout = layout
        self._slot = np.full(layout.n, -1, INDEX)
        self._slot[layout.motored] = np.arange(len(layout.motored))

    def __len__(self) -> int:
        return self.layout.n

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[a] for a in range(*k.indices(len(self)))]
        k = int(k)
        if k < 0:
            k += len(self)
        s, lay = int(self._slot[k]), self.layout
        if s < 0:
            return lay.actuators[k]
        m, g = lay.motor_ids[lay.motor_index[s]], int(lay.gear_index[s])
        return m if g < 0 else f"{m}+{lay.gear_ids[g]}"


@dataclass
class Columns:
    """Drives as arrays, for one mode, supply voltage and current limit. `fail[k]` is why drive
    k has no candidate (no envelope, no objective value), or "" if it has one. Every drive has
    at most one sloped edge here (qdot <= beta - alpha tau; alpha = 0, beta = inf if none);
    drives with more are not made by the catalogue's part types."""

    catalog: Catalog
    mode: str
    voltage_V: float | None
    current_limit_A: float | None
    ids: list[str]
    fail: np.ndarray  # (k,) str
    T: np.ndarray
    W: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    mass: np.ndarray
    objective: np.ndarray
    # what a motion asks of the drive besides its envelope (docs/method.md section 7): the
    # gear's ratio and efficiency (1, 1 without a gear or for an actuator) and the inertia on
    # the motor side, rotor + gearhead input [kg m^2] (0 where not given, and for actuators)
    ratio: np.ndarray = None
    efficiency: np.ndarray = None
    inertia: np.ndarray = None
    # the torque caps apart (docs/method.md 7.2): the motor side's (the speed-torque line's
    # stall torque, the motor's and the controller's limits, output-equivalent) and the
    # gearhead's output limit (inf where none); T is the smaller of the two
    T_motor: np.ndarray = None
    T_gear: np.ndarray = None
    # the gear's efficiency where the load drives the motor (the forward one where none given)
    efficiency_back: np.ndarray = None
    # which part rows the drives are made of (shared by the columns of other modes)
    layout: Layout | None = None
    _made: dict = field(default_factory=dict)
    # the same drives' motor-side and gearhead continuous torques (nan, inf: none), for a motion
    _continuous: tuple | None = None

    # per part slot (0: motor or actuator, 1: gearhead): is there a part, its maker, its series
    # (lower case, None where the catalogue gives none), its diameter [mm] (nan: not given);
    # made from the part rows when a filter first asks
    @functools.cached_property
    def present(self) -> list[np.ndarray]:
        n = len(self.ids)
        return [np.ones(n, bool), self.layout.per_drive(1) >= 0]

    @functools.cached_property
    def makers(self) -> list[np.ndarray]:
        return [self._per_part(k, lambda q: q.manufacturer, "", object) for k in (0, 1)]

    @functools.cached_property
    def series(self) -> list[np.ndarray]:
        return [self._per_part(k, _series_of, None, object) for k in (0, 1)]

    @functools.cached_property
    def diameter(self) -> list[np.ndarray]:
        return [self._per_part(k, _diameter_of, np.nan, float) for k in (0, 1)]

    @functools.cached_property
    def twin_key(self) -> np.ndarray:
        """Per drive, a class of twins: drives of the same gearhead whose motor rows agree in
        every value but the identity and the mass (`TWIN_IGNORED`), so that every check of the
        drive's own joint reads the same numbers for both (-1 - position: an actuator, no
        twin)."""
        lay, cat = self.layout, self.catalog
        classes: dict = {}
        motor_class = np.array([classes.setdefault(_twin_values(cat.motors[m]), len(classes))
                                for m in lay.motor_ids], np.int64)  # fmt: skip
        out = -1 - np.arange(lay.n, dtype=np.int64)
        gears = np.asarray(lay.gear_index, np.int64) + 1  # (0: no gearhead)
        out[lay.motored] = motor_class[lay.motor_index] * (len(lay.gear_ids) + 1) + gears
        return out

    def _per_part(self, slot: int, value, fill, dtype) -> np.ndarray:
        """Per drive, `value` of its part in `slot` (`fill` where it has none)."""
        lay, cat = self.layout, self.catalog
        out = np.full(lay.n, fill, dtype=dtype)
        if slot == 0:
            rows = [value(cat.motors[m]) for m in lay.motor_ids]
            at = lay.motor_index
            for k, a in lay.actuators.items():
                out[k] = value(cat.actuators[a])
        else:
            rows = [value(cat.gears[g]) for g in lay.gear_ids]
            at = lay.gear_index  # (-1: none, the last row)
        table = np.empty(len(rows) + 1, dtype=dtype)
        table[:-1], table[-1] = rows, fill
        out[lay.motored] = table[at]
        return out

    def candidate(self, k: int) -> Candidate:
        c = self._made.get(k)
        if c is None:
            edges = (
                np.array([[self.alpha[k], 1.0, self.beta[k]]])
                if self.alpha[k] > EDGE_TOL
                else np.zeros((0, 3))
            )
            c = Candidate(
                self.ids[k],
                float(self.mass[k]),
                float(self.objective[k]),
                float(self.T[k]),
                float(self.W[k]),
                edges,
                source=self,
                T_motor=float(self.T_motor[k]),
                T_gear=float(self.T_gear[k]),
            )
            self._made[k] = c
        return c


class CandidateSet(Sequence):
    """A joint's candidates: indices into `Columns` (or a plain list of `Candidate`s), with the
    arrays T, W, mass, objective, alpha, beta and the number of sloped edges. Drawn from the
    columns when first read: a joint's set holds only the arrays its screens have asked for (a
    large catalogue's six or seven full sets would hold every array at once)."""

    def __init__(self, columns: Columns | None, idx: np.ndarray, items: list | None = None):
        self.columns, self.idx, self._items = columns, np.asarray(idx, dtype=INDEX), items
        self.kept_unknown: dict[str, int] = {}  # filter field -> kept although not given
        if items is not None:
            self.T = np.array([c.T for c in items], float)
            self.T_motor = np.array([c.T_motor for c in items], float)
            self.T_gear = np.array([c.T_gear for c in items], float)
            self.W = np.array([c.W for c in items], float)
            self.mass = np.array([c.mass_kg for c in items], float)
            self.objective = np.array([c.objective for c in items], float)
            self.n_edges = np.array([len(c.edges) for c in items], dtype=np.int64)
            first = [c.edges[0] if len(c.edges) else (0.0, 1.0, np.inf) for c in items]
            self.alpha = np.array([e[0] for e in first], float)
            self.beta = np.array([e[2] for e in first], float)

    # (a plain list's arrays are set above, in the instance, where these do not look)
    T = functools.cached_property(lambda self: self.columns.T[self.idx])
    W = functools.cached_property(lambda self: self.columns.W[self.idx])
    T_motor = functools.cached_property(lambda self: self.columns.T_motor[self.idx])
    T_gear = functools.cached_property(lambda self: self.columns.T_gear[self.idx])
    mass = functools.cached_property(lambda self: self.columns.mass[self.idx])
    objective = functools.cached_property(lambda self: self.columns.objective[self.idx])
    alpha = functools.cached_property(lambda self: self.columns.alpha[self.idx])
    beta = functools.cached_property(lambda self: self.columns.beta[self.idx])
    n_edges = functools.cached_property(lambda self: (self.alpha > EDGE_TOL).astype(np.int8))

    @classmethod
    def of(cls, items: list[Candidate]) -> CandidateSet:
        items = list(items)
        return cls(None, np.arange(len(items)), items)

    def __len__(self) -> int:
        return len(self.idx)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return self.take(np.arange(len(self))[k])
        k = int(self.idx[k])
        return self._items[k] if self._items is not None else self.columns.candidate(k)

    def take(self, which) -> CandidateSet:
        """The candidates at positions `which` (indices or a boolean mask), in that order."""
        which = np.asarray(which)
        if which.dtype == bool:
            which = np.flatnonzero(which)
        if self._items is not None:
            return CandidateSet.of([self._items[int(self.idx[k])] for k in which])
        return CandidateSet(self.columns, self.idx[which])

    @property
    def twin_key(self) -> np.ndarray:
        """`Columns.twin_key` of these candidates (a plain list's: each its own)."""
        if self._items is not None:
            return -1 - np.arange(len(self), dtype=np.int64)
        return self.columns.twin_key[self.idx]

    @property
    def ids(self) -> list[str]:
        if self._items is not None:
            return [self[k].id for k in range(len(self))]
        return [self.columns.ids[k] for k in self.idx]


def _motor_columns(m, mode: str, U: float | None, I_lim: float | None) -> dict | str:
    """A motor's values for the bounds in `mode` (as `envelope.drive._motor_bounds` reads them),
    or why it has no envelope there."""
    U_nom = m.voltage_V
    U = U_nom if U is None else U
    w0 = m.no_load_speed_rad_s
    if U != U_nom:
        kn, kt = m.speed_constant_rad_s_per_V, m.torque_constant_Nm_per_A
        slope = kn if kn else (1.0 / kt if kt else w0 / U_nom)
        w0 = w0 + (U - U_nom) * slope
        if w0 <= 0:
            return "no-load speed <= 0"
    k, _ = m.gradient_rad_s_per_Nm()
    I0 = m.si("no_load_current_mA") or 0.0
    speed = m.si("max_speed_rpm")
    if mode == "continuous" and m.si("max_continuous_speed_rpm"):
        speed = m.si("max_continuous_speed_rpm")
    kt = m.torque_constant_Nm_per_A
    torque = np.nan  # before the gear's i * eta
    if mode == "continuous":
        tn, _ = m.continuous_torque_Nm()
        if tn is None:
            return "no continuous rating"
        torque = tn
    elif mode == "intermittent":
        mi = m.si("max_intermittent_torque_mNm")
        if mi:
            torque = mi
    kt_lim = above = np.nan  # the current limit's torque is (i eta kt) * (I_lim - I0)
    if I_lim is not None:
        if not kt:
            return "no torque constant"
        kt_lim, above = kt, max(I_lim - I0, 0.0)
    return {
        "w0": w0,
        "k": k,
        "speed": speed or np.nan,
        "torque": torque,
        "kt": kt_lim,
        "above": above,
    }


def _gear_columns(g, mode: str) -> tuple[float, float, float, float, float]:
    """A gearhead's (i, eta, input speed limit, torque limit, backdriving eta) in `mode` (nan:
    none)."""
    cont, inter = g.si("max_continuous_input_speed_rpm"), g.si("max_intermittent_input_speed_rpm")
    speed = (cont or inter) if mode == "continuous" else (inter or cont)
    gc, gi = g.si("max_continuous_torque_Nm"), g.si("max_intermittent_torque_Nm")
    torque = None
    if mode == "continuous":
        torque = gc or None
    elif mode == "intermittent":
        torque = gi or gc or None
    return (
        g.reduction,
        np.nan if g.efficiency is None else g.efficiency,
        speed or np.nan,
        np.nan if torque is None else torque,
        np.nan if g.efficiency_back is None else g.efficiency_back,
    )


# why a pair whose gearhead row leaves the efficiency to the task is no candidate
NO_EFFICIENCY = "gear efficiency not in the catalogue (set it under [gear_efficiency])"
# and one whose gearhead row leaves the mass of the variant to the task
NO_MASS = "gear mass not in the catalogue (set it under [gear_mass])"


def _nanmin(*xs: np.ndarray) -> np.ndarray:
    """Elementwise minimum ignoring nan (nan where all are nan)."""
    out = np.full(np.broadcast(*xs).shape, np.nan)
    for x in xs:
        out = np.where(np.isnan(out) | (x < out), x, out)
    return out


_CHUNK = 65536  # drives per part of `drive_columns`'s arithmetic


def drive_columns(
    catalog: Catalog,
    drives: list[tuple[str, str | None, str | None]] | Layout | None,
    mode: str,
    voltage_V: float | None,
    current_limit_A: float | None,
    objective: str,
    like: Columns | None = None,
) -> Columns:
    """Columns of `drives`, each (id, motor id, gear id): a pair, a motor alone (gear None), or
    an actuator (motor None, the actuator's id as the id), or their `Layout`; or, with `drives`
    None, of the drives of the columns `like` (their ids and layout shared, not built again).
    Pairs and motors alone are computed as arrays; actuators (few) one by one."""
    no_env = f"no {mode} envelope (datasheet values missing)"
    no_obj = f"no value for objective {objective!r}"
    if drives is None:
        ids, layout = like.ids, like.layout
    elif isinstance(drives, Layout):
        ids, layout = DriveIds(drives), drives
    else:
        ids, layout = [d[0] for d in drives], Layout.of(drives)
    n = len(ids)
    T, W = np.zeros(n), np.zeros(n)
    T_motor, T_gear = np.zeros(n), np.full(n, np.inf)
    alpha, beta = np.zeros(n), np.full(n, np.inf)
    mass, obj = np.zeros(n), np.zeros(n)
    fail = np.full(n, "", dtype=object)
    ratio, efficiency, inertia = np.ones(n), np.ones(n), np.zeros(n)
    efficiency_back = np.ones(n)

    def part_value(p, key):
        v = p.values.get(key)
        return np.nan if (key not in p.values or v is None) else float(v)

    motored = layout.motored
    if len(motored):
        m_ids, g_ids = layout.motor_ids, layout.gear_ids
        # per part row, once
        mcols = [_motor_columns(catalog.motors[m], mode, voltage_V, current_limit_A) for m in m_ids]
        m_ok = np.array([isinstance(c, dict) for c in mcols])

        def mcol(key):
            return np.array([c[key] if isinstance(c, dict) else np.nan for c in mcols], float)

        w0_m, kk_m, m_speed, m_torque = mcol("w0"), mcol("k"), mcol("speed"), mcol("torque")
        kt_c, cur_c = mcol("kt"), mcol("above")
        gvals = np.array([_gear_columns(catalog.gears[g], mode) for g in g_ids], float).reshape(
            -1, 5
        )
        rotor = np.array([catalog.motors[m].si("rotor_inertia_gcm2") or 0.0 for m in m_ids])
        g_in = np.array([catalog.gears[g].si("inertia_gcm2") or 0.0 for g in g_ids] + [0.0])
        motors = [catalog.motors[m] for m in m_ids]
        gears = [catalog.gears[g] for g in g_ids]
        m_mass = np.array([p.mass_kg for p in motors])
        g_mass = np.array([p.mass_kg for p in gears] + [0.0])  # last: no gear
        if objective != "mass":
            m_obj = np.array([part_value(p, objective) for p in motors])
            g_obj = np.array([part_value(p, objective) for p in gears] + [0.0])
    for start in range(0, len(motored), _CHUNK):  # per drive, in parts (the temporaries)
        c = slice(start, start + _CHUNK)
        k_idx, mi, gi = motored[c], layout.motor_index[c], layout.gear_index[c]
        has_gear = gi >= 0
        gsel = np.where(has_gear, gi, 0)

        def gcol(j, default, has_gear=has_gear, gsel=gsel):
            if not len(g_ids):
                return np.full(len(has_gear), default)
            return np.where(has_gear, gvals[gsel, j], default)

        i, eta, g_speed, g_torque = gcol(0, 1.0), gcol(1, 1.0), gcol(2, np.nan), gcol(3, np.nan)
        ratio[k_idx], efficiency[k_idx] = i, eta
        back = gcol(4, np.nan)
        efficiency_back[k_idx] = np.where(np.isnan(back), eta, back)
        inertia[k_idx] = rotor[mi] + np.where(has_gear, g_in[gi], 0.0)
        w0, kk = w0_m[mi], kk_m[mi]
        with np.errstate(invalid="ignore", divide="ignore"):
            at = kk / (i * i * eta)
            bb = w0 / i
            speed_lim = _nanmin(m_speed[mi], g_speed) / i
            ie = i * eta
            caps = [ie * m_torque[mi]]
            if current_limit_A is not None:
                caps.append(ie * kt_c[mi] * cur_c[mi])
            m_lim = _nanmin(*caps)
            t_lim = _nanmin(m_lim, g_torque)
            t_line = np.where(at > EDGE_TOL, bb / at, np.inf)
            Tk = np.minimum(t_line, np.where(np.isnan(t_lim), np.inf, t_lim))
            Tm = np.minimum(t_line, np.where(np.isnan(m_lim), np.inf, m_lim))
            Tg = np.where(np.isnan(g_torque), np.inf, g_torque)
            Wk = np.minimum(bb, np.where(np.isnan(speed_lim), np.inf, speed_lim))
            # the emptiness check of `Bounds.max_torque` (coefficients > 0, not > EDGE_TOL)
            t_chk = np.minimum(
                np.where(at > 0, bb / at, np.inf), np.where(np.isnan(t_lim), np.inf, t_lim)
            )
        ok = m_ok[mi] & (t_chk > 0) & (Wk > 0)
        T[k_idx], W[k_idx] = Tk, Wk
        T_motor[k_idx], T_gear[k_idx] = Tm, Tg
        alpha[k_idx] = np.where(at > EDGE_TOL, at, 0.0)
        beta[k_idx] = np.where(at > EDGE_TOL, bb, np.inf)
        fail[k_idx[~ok]] = no_env
        mass[k_idx] = np.where(has_gear, m_mass[mi] + g_mass[gi], m_mass[mi] + 0.0)
        if objective == "mass":
            obj[k_idx] = mass[k_idx]
        else:
            o = np.where(has_gear, 0.0 + m_obj[mi] + g_obj[gi], 0.0 + m_obj[mi])
            obj[k_idx] = o
            fail[k_idx[ok & np.isnan(o)]] = no_obj
        # the reasons in `_one_drive`'s order: the open efficiency first, then the open mass
        fail[k_idx[has_gear & np.isnan(g_mass[gi])]] = NO_MASS
        fail[k_idx[has_gear & np.isnan(eta)]] = NO_EFFICIENCY

    for k, did in sorted(layout.actuators.items()):
        a = catalog.actuators[did]
        d = Drive(did, actuator=a)
        mass[k] = d.mass_kg
        try:
            bd = d.bounds(mode, voltage_V=voltage_V, current_limit_A=current_limit_A)
            if not (bd.max_torque > 0 and bd.max_speed > 0):
                raise EnvelopeError(f"{did}: empty envelope")
        except EnvelopeError:
            fail[k] = no_env
            continue
        value = objective_value(d, objective)
        if value is None:
            fail[k] = no_obj
            continue
        obj[k] = value
        T[k], W[k], edges = milp_shape(bd)
        T_motor[k] = T[k]  # an actuator's limits are all its own (no gearhead apart)
        if len(edges) > 1:  # not made by an actuator's bounds today; kept honest
            raise MotorselError(f"{did}: more than one sloped edge is not supported")
        if len(edges):
            alpha[k], beta[k] = edges[0, 0], edges[0, 2]
    return Columns(
        catalog, mode, voltage_V, current_limit_A, ids, fail, T, W, alpha, beta, mass, obj,
        ratio, efficiency, inertia, T_motor, T_gear, efficiency_back, layout,
    )  # fmt: skip


def family_of(c: Candidate) -> tuple:
    """A drive's motor and gearhead families: (maker, series) per part, the part number where
    the series is not given. Ranked sets differ in a family at some joint (search.distinct =
    "family", the default); the other ratios and windings of a family are its variants."""
    return tuple((q.manufacturer, _series_of(q) or q.id.strip().lower()) for q in c.drive.parts)


# the motor row's values a twin may differ in: what names it and what it weighs (of the name,
# a check reads only what a maxon motor's brushes give: `_twin_values` keeps that)
TWIN_IGNORED = frozenset({"id", "part_number", "description", "notes", "source", "mass_g"})


def _twin_values(m) -> tuple:
    """A motor row's values but `TWIN_IGNORED`, and what a check reads from those: the winding
    limit a maxon motor's brushes give (named in its description or part number)."""
    from ..electrical import winding_limit

    own = tuple(sorted((k, str(v)) for k, v in m.values.items() if k not in TWIN_IGNORED))
    return (*own, ("winding limit", winding_limit(m)[0]))


def _series_of(p) -> str | None:
    v = p.values.get("series")
    return str(v).strip().lower() if v not in (None, "") and str(v).strip() else None


def _diameter_of(p) -> float:
    v = p.values.get("diameter_mm")
    return float(v) if v not in (None, "") else np.nan


UNKNOWN_SERIES = 'series not given in the catalogue (unknown = "drop")'
UNKNOWN_DIAMETER = 'diameter not given in the catalogue (unknown = "drop")'


def _drives_of(catalog: Catalog, f: JointFilter) -> list[tuple[str, str | None, str | None]]:
    """(id, motor, gear) of every drive a joint's filter draws from, in the catalogue's order."""
    if f.candidates is not None:
        out = []
        for did in f.candidates:
            try:
                d = drive_from_id(catalog, did)
            except MotorselError as e:
                raise TaskError(f"candidates: {e}") from None
            if d.actuator is not None:
                out.append((d.id, None, None))
            else:
                out.append((d.id, d.motor.id, d.gear.id if d.gear is not None else None))
        return out
    out = [(f"{m}+{g}", m, g) for m, g in catalog.pairs()]
    if f.actuators:
        out += [(a, None, None) for a in sorted(catalog.actuators)]
    if f.direct_drive:
        out += [(m, m, None) for m in sorted(catalog.motors)]
    return out


def build_candidates(
    catalog: Catalog, f: JointFilter, objective: str, cache: dict, progress=None
) -> tuple[CandidateSet, Counter]:
    """Every drive the catalogue offers under a joint's filter, with its envelope bounds, as a
    `CandidateSet`; and how many were rejected, by reason (in the order the reasons first
    occur in the catalogue). `cache` keeps columns between joints with the same settings."""
    key = (
        f.mode,
        f.voltage_V,
        f.current_limit_A,
        objective,
        f.candidates,
        f.actuators,
        f.direct_drive,
        f.extra_mass_kg,
    )
    if progress is not None:
        progress(0, 1)
    cols = cache.get(key)
    if cols is None:
        drives = (_drives_of(catalog, f) if f.candidates is not None
                  else Layout.of_catalog(catalog, f.actuators, f.direct_drive))  # fmt: skip
        cols = drive_columns(catalog, drives, f.mode, f.voltage_V, f.current_limit_A, objective)
        if f.extra_mass_kg:  # [drive_extras]: in every drive's mass (and a mass objective)
            extra = f.extra_mass_kg
            cols = dataclasses.replace(
                cols,
                mass=cols.mass + extra,
                objective=cols.objective + extra if objective == "mass" else cols.objective,
                _made={},
                _continuous=None,
            )
        cache[key] = cols
    reason = cols.fail.copy()
    left = cols.fail == ""

    def reject(mask: np.ndarray, why: str) -> None:
        nonlocal left
        hit = left & mask
        reason[hit] = why
        left = left & ~hit

    unknown: dict[str, np.ndarray] = {}  # kept although the filter's field is not given

    def unknown_field(mask: np.ndarray, field_name: str, why: str) -> None:
        if f.unknown == "drop":
            reject(mask, why)
        else:
            unknown[field_name] = mask

    if f.makers is not None:
        allowed = set(f.makers)
        reject(
            ~(_isin(cols.makers[0], allowed) | _isin(cols.makers[1], allowed)),
            "maker not allowed",
        )
    if f.series is not None:
        ok = np.zeros(len(cols.ids), bool)
        unk = np.zeros(len(cols.ids), bool)
        names = {v for v in (*cols.series[0], *cols.series[1]) if v is not None}
        allowed = {v for v in names if series_matches(v, f.series)}
        for k in (0, 1):
            ok |= cols.present[k] & _isin(cols.series[k], allowed)
            unk |= cols.present[k] & np.equal(cols.series[k], None)
        reject(~ok & ~unk, "series not allowed")
        unknown_field(~ok & unk, "series", UNKNOWN_SERIES)
    if f.max_mass_kg is not None:
        reject(cols.mass > f.max_mass_kg, "heavier than max_mass_kg")
    if f.min_torque_Nm is not None:
        reject(cols.T < f.min_torque_Nm, "below min_torque_Nm")
    if f.min_speed_rad_s is not None:
        reject(cols.W < f.min_speed_rad_s, "below min_speed_rad_s")
    if f.max_diameter_mm is not None:
        over = np.zeros(len(cols.ids), bool)
        unk = np.zeros(len(cols.ids), bool)
        for k in (0, 1):
            d = cols.diameter[k]
            with np.errstate(invalid="ignore"):
                over |= cols.present[k] & (d > f.max_diameter_mm)
            unk |= cols.present[k] & np.isnan(d)
        reject(over, "diameter above max_diameter_mm")
        unknown_field(unk, "diameter", UNKNOWN_DIAMETER)
    rejected: Counter = Counter()
    bad = np.flatnonzero(reason != "")
    if len(bad):
        whys, first, counts = np.unique(
            reason[bad].astype(str), return_index=True, return_counts=True
        )
        for a in np.argsort(first, kind="stable"):
            rejected[str(whys[a])] = int(counts[a])
    if progress is not None:
        progress(1, 1)
    out = CandidateSet(cols, np.flatnonzero(left))
    out.kept_unknown = {k: int((left & m).sum()) for k, m in unknown.items()}
    return out, rejected


def _isin(values: np.ndarray, allowed: set) -> np.ndarray:
    return np.fromiter((v in allowed for v in values), dtype=bool, count=len(values))


def motion_arrays(cs: CandidateSet, catalog: Catalog, f: JointFilter, objective: str):
    """Per candidate: gear ratio, efficiency, motor-side inertia [kg m^2], the motor side's
    continuous torque [N*m] (output-equivalent, at the filter's voltage without a current
    limit; nan where the drive has no continuous rating) and the gearhead's continuous output
    torque [N*m] (inf where no gearhead or its row gives none; a strain-wave gear's limit for
    average torque), as the motion check reads them (`motion.motion_checks`: the RMS of
    i eta tau_m against the first, the RMS of the joint torque, or its speed-weighted cubic
    mean for a strain-wave gear, against the second); then the arrays of `gear_procedure`
    (PROCEDURE, as floats)."""
    if cs.columns is None:
        ratio, eta, J, T, Tg = [], [], [], [], []
        for k in range(len(cs)):
            d = cs[k].drive
            i, e, inertia, _ = d.transmission
            ratio.append(i)
            eta.append(e)
            J.append(inertia)
            try:
                bd = d.bounds("continuous", voltage_V=f.voltage_V)
                T.append(bd.motor_side().max_torque)
                Tg.append(bd.gear_torque)
            except EnvelopeError:
                T.append(np.nan)
                Tg.append(np.inf)
        base = (np.array(ratio), np.array(eta), np.array(J), np.array(T), np.array(Tg, float))
        return (*base, *_procedure_arrays(cs))
    cols = cs.columns
    if getattr(cols, "_continuous", None) is None:  # (kept: the two arrays only)
        cont = cols
        if f.mode != "continuous" or f.current_limit_A is not None:
            cont = drive_columns(catalog, None, "continuous", f.voltage_V, None, objective,
                                 like=cols)  # fmt: skip
        has = cont.fail == ""
        cols._continuous = (np.where(has, cont.T_motor, np.nan), np.where(has, cont.T_gear, np.inf))
        del cont
    T, Tg = cols._continuous
    ratio, eta = cols.ratio[cs.idx], cols.efficiency[cs.idx]
    T = _derated(cs, T[cs.idx], ratio, eta, f)
    return (ratio, eta, cols.inertia[cs.idx], T, Tg[cs.idx], *_procedure_arrays(cs))


def back_efficiencies(cs: CandidateSet) -> np.ndarray:
    """Per candidate the gear's efficiency where the load drives the motor: the row's
    backdriving efficiency, else the forward one (1 without a gear), as `Drive.transmission`
    gives it."""
    if cs.columns is None:
        return np.array([cs[k].drive.transmission[3] for k in range(len(cs))], float)
    return cs.columns.efficiency_back[cs.idx]


def motor_rows(cs: CandidateSet) -> tuple[list, np.ndarray]:
    """(the distinct motor rows of the candidates' drives, per candidate the index of its
    motor among them, -1 for an actuator)."""
    if cs.columns is not None:
        cols = cs.columns
        if getattr(cols, "_motors", None) is None:
            rows = [cols.catalog.motors[m] for m in cols.layout.motor_ids]
            cols._motors = (rows, cols.layout.per_drive(0))
        rows, idx = cols._motors
        return rows, idx[cs.idx]
    rows, idx, where = [], [], {}
    for k in range(len(cs)):
        m = cs[k].drive.motor
        if m is None:
            idx.append(-1)
            continue
        if m.id not in where:
            where[m.id] = len(rows)
            rows.append(m)
        idx.append(where[m.id])
    return rows, np.array(idx, np.int64)


def _per_motor(cs: CandidateSet, key: tuple, compute):
    """(`compute(motor rows)`, per candidate the index of its motor row, -1 for none): once per
    columns and `key` (the search asks it at every pass of every screen), else anew."""
    rows, idx = motor_rows(cs)
    if cs.columns is None:
        return compute(rows), idx
    cache = cs.columns.__dict__.setdefault("_per_motor", {})
    if key not in cache:
        cache[key] = compute(rows)
    return cache[key], idx


def _derated(cs: CandidateSet, T_cont, ratio, eta, f: JointFilter) -> np.ndarray:
    """The motor side's continuous torque at the motion's ambient (`motion._derated` for one
    drive): unchanged at or below 25 C and for actuators; else the motor's continuous torque
    with its current derated (`electrical.derating`), output-equivalent, capped by the 25 C
    value; nan where the motor's maximum winding temperature is not known."""
    from ..electrical import RATED_AMBIENT_C, continuous_torque_at, derating, winding_limit

    if f.ambient_C <= RATED_AMBIENT_C:
        return T_cont
    def derated(m) -> float:
        factor = derating(winding_limit(m, f.winding_max_C)[0], f.ambient_C)
        t = None if factor is None else continuous_torque_at(m, factor)
        return np.nan if t is None else t

    tn, idx = _per_motor(cs, ("derated", f.ambient_C, f.winding_max_C),
                         lambda rows: np.array([derated(m) for m in rows], float))  # fmt: skip
    out = np.array(T_cont, float)
    motor = np.flatnonzero(idx >= 0)  # (an actuator's rating is left as it is)
    at = tn[idx[motor]]
    out[motor] = np.where(np.isnan(at), np.nan, np.fmin(out[motor], ratio[motor] * eta[motor] * at))
    return out


def side_arrays(cs: CandidateSet, f: JointFilter) -> dict[str, np.ndarray]:
    """Per candidate, what the drive side's checks read (`motion._side_checks`):
    `electrical.MOTOR_FIELDS` of its motor (nan for an actuator), `t_max` its maximum winding
    temperature (`electrical.winding_limit`; nan where not known), `supply` the voltage at
    the motor (the filter's, else the motor's nominal), `I_peak` and `I_cont` the controller's
    peak and continuous current (nan where the task gives none)."""
    from ..electrical import MOTOR_FIELDS, motor_row, winding_limit

    def rows_table(rows) -> np.ndarray:
        table = np.array([(*motor_row(m), winding_limit(m, f.winding_max_C)[0] or np.nan)
                          for m in rows], float).reshape(-1, len(MOTOR_FIELDS) + 1)  # fmt: skip
        return np.vstack([table, np.full(len(MOTOR_FIELDS) + 1, np.nan)])  # row -1: no motor

    table, idx = _per_motor(cs, ("side", f.winding_max_C), rows_table)
    out = {name: table[idx, k] for k, name in enumerate((*MOTOR_FIELDS, "t_max"))}
    out["supply"] = np.full(len(cs), f.voltage_V) if f.voltage_V else out["U_nom"]
    nan = np.full(len(cs), np.nan)
    out["I_peak"] = nan if f.current_limit_A is None else np.full(len(cs), f.current_limit_A)
    out["I_cont"] = (
        nan if f.continuous_current_A is None else np.full(len(cs), f.continuous_current_A)
    )
    for k in ("I0", "coulomb", "viscous"):  # (0 for an actuator too: no motor, no friction)
        out[k] = np.nan_to_num(out[k])
    return out

# why a drive is no candidate for a motion when a rating its checks need is missing (the task
# may rank such drives with [search] unchecked = "allow"; every output then names the rating)
NO_CONTINUOUS = "not checked: no continuous torque in the catalogue row (the RMS over the cycle)"
NO_GEAR_CONTINUOUS = "not checked: no continuous torque in the gearhead's row (its RMS)"
NO_GEAR_PEAK = "not checked: no torque limit of the gearhead in this mode (its peak)"
NO_LIFE_BASIS = "not checked: no life basis for the strain-wave gear (rated torque, speed, series)"
NO_DERATING = ("not checked: the continuous torque is rated at 25 C ambient and no maximum "
               "winding temperature is known to derate it (set [motion] "
               "max_winding_temperature_C)")  # fmt: skip


def unchecked_ratings(
    cs: CandidateSet, catalog: Catalog, f: JointFilter, objective: str, life_h=None
):
    """Per reason (NO_CONTINUOUS, NO_DERATING, NO_GEAR_CONTINUOUS, NO_GEAR_PEAK, and
    NO_LIFE_BASIS where the task asks a life), which of the candidates lack the rating that a
    motion's check needs (`motion.motion_checks` reports it as not checked)."""
    _, _, _, T_cont, T_cont_gear, *rest = motion_arrays(cs, catalog, f, objective)
    proc = dict(zip(PROCEDURE, rest, strict=True))
    if cs.columns is not None:
        gear = cs.columns.present[1][cs.idx]
    else:
        gear = np.array([cs[k].drive.gear is not None for k in range(len(cs))], bool)
    rated = T_cont
    if f.ambient_C > 25.0:  # which have no rating at all, and which only no derating
        rated = motion_arrays(cs, catalog, dataclasses.replace(f, ambient_C=25.0), objective)[3]
    out = {
        NO_CONTINUOUS: np.isnan(rated),
        NO_DERATING: np.isnan(T_cont) & ~np.isnan(rated),
        NO_GEAR_CONTINUOUS: gear & np.isinf(T_cont_gear),
        NO_GEAR_PEAK: gear & np.isinf(cs.T_gear),
    }
    if life_h is not None:
        out[NO_LIFE_BASIS] = (proc["wave"] > 0) & np.isnan(proc["life_base"])
    return out


# motion_arrays[5:]
PROCEDURE = ("wave", "n_av_limit", "life_base", "rated", "n_rated", "peak_cap", "tilt_cap")


def _procedure_arrays(cs: CandidateSet) -> tuple[np.ndarray, ...]:
    proc = gear_procedure(cs)
    return tuple(proc[n].astype(float) for n in PROCEDURE)


def gear_procedure(cs: CandidateSet) -> dict[str, np.ndarray]:
    """Per candidate, what its gearhead's maker's procedure needs beyond the envelope
    (`motion.motion_checks`): `wave` (a strain-wave gear: its average torque is the speed-
    weighted cubic mean, not the RMS), `n_av_limit` (its limit for average input speed [rpm],
    nan where none), the strain-wave life basis `life_base` [h], `rated` [N*m], `n_rated`
    [rpm] (nan where not known), `peak_cap`, its limit for a rare peak (an emergency
    stop: `load_cases.gear_peak_limit`) [N*m] (nan: no gearhead or no rating), and `tilt_cap`,
    its output bearing's permissible tilting moment [N*m] (nan where the row gives none)."""
    from ..load_cases import gear_peak_limit
    from ..motion import wave_basis

    def of(g) -> tuple:
        if g is None:
            return (False, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
        lim = g.values.get("max_continuous_input_speed_rpm")
        lim = float(lim) if lim else np.nan
        cap = gear_peak_limit(g)[0]
        cap = np.nan if cap is None else cap
        tilt = g.values.get("max_tilting_moment_Nm")
        tilt = float(tilt) if tilt else np.nan
        if g.values.get("type") != "strain_wave":
            return (False, lim, np.nan, np.nan, np.nan, cap, tilt)
        base, rated, n_rated, missing = wave_basis(g)
        if missing:
            return (True, lim, np.nan, np.nan, np.nan, cap, tilt)
        return (True, lim, base, rated, n_rated, cap, tilt)

    def arrays(rows) -> dict[str, np.ndarray]:
        arr = np.array(rows, float).reshape(-1, len(PROCEDURE))
        out = {n: arr[:, k] for k, n in enumerate(PROCEDURE)}
        out["wave"] = out["wave"] > 0
        return out

    if cs.columns is not None:  # once per columns, for every drive of the catalogue
        cols = cs.columns
        if getattr(cols, "_procedure", None) is None:  # (once per gearhead, then per drive)
            gears = cols.layout.gear_ids
            per_gear = arrays([of(cols.catalog.gears[g]) for g in gears] + [of(None)])
            at = cols.layout.per_drive(1)  # (-1, no gearhead: the last row)
            cols._procedure = (per_gear, at)
        per_gear, at = cols._procedure
        at = at[cs.idx]
        return {n: v[at] for n, v in per_gear.items()}
    return arrays([of(cs[k].drive.gear) for k in range(len(cs))])


def procedure_fails(proc: dict, ratio, T_cont_gear, t_av, output_speed_mean_rpm: float,
                    life_h: float | None, tol: float):  # fmt: skip
    """Per candidate, the cycle checks of its gearhead maker's procedure that fail (masks):
    a strain-wave gear's average torque `t_av` (the speed-weighted cubic mean of the joint
    torque) above its limit for average torque, the mean input speed (the output's mean times
    the ratio) above the row's limit where it gives one, a strain-wave gear's life L10 below
    `life_h` where the task asks one (an unknown basis is not failed here: it is unchecked);
    `proc`: `gear_procedure`'s arrays (as `motion_arrays` gives them), `tol` relative and
    absolute (the screens' looseness; 0 for the exact side)."""
    from ..motion import wave_life_h

    wave = np.asarray(proc["wave"]) > 0
    average = wave & (t_av > T_cont_gear * (1 + tol) + tol)
    n_av = output_speed_mean_rpm * np.asarray(ratio, float)
    limit = proc["n_av_limit"]
    speed = ~np.isnan(limit) & (n_av > limit * (1 + tol) + tol)
    life = np.zeros(len(wave), bool)
    if life_h is not None and wave.any():
        L10 = wave_life_h(proc["life_base"], proc["rated"], proc["n_rated"], t_av, n_av)
        life = wave & (np.nan_to_num(L10, nan=np.inf) < life_h * (1 - tol))
    return average, speed, life
