"""What each unit of a target costs: the exact trade-off front of drive mass against one target,
by the epsilon-constraint method (docs/method.md, "The trade-off front").

Each point of the front is a search with the target set to that level: a proven optimum (the
lightest drive set meeting every target, the varied one at that level). The lightest mass can
only grow with the level (a set that meets a higher level meets every lower one). So the set
found at a level stays the optimum up to the level it reaches itself (for a speed or force
target: its least isotropic speed or force over the configurations, which the search reports):
the front of a speed or force target is walked from LO, each search starting just above the
level the last set reaches (STEP), and every breakpoint is exact to that step. For the torque
margin (whose reach the search does not report) N levels are searched and, between two whose
optimal masses differ, the level is bisected until the change is located within the tolerance.
Each breakpoint names the joints whose drive changes there.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from .errors import MotorselError

MAX_LEVELS = 200  # --vary LO:HI:N, at most (each level a search)
MIN_TOLERANCE = 1e-6  # --tolerance, at least this times HI - LO (about 20 halvings a breakpoint)
# the targets a front may vary: name -> (what it is, its unit, where it lives in the task)
VARIABLES = {
    "velocity_isotropic": ("the isotropic tip speed target", "m/s"),
    "force_isotropic": ("the isotropic tip force target", "N"),
    "torque_margin": ("the torque margin", "fraction"),
}
SAME_MASS = 1e-9  # relative: two optima of one mass (ties between sets are no breakpoint)
STEP = 1e-6  # relative: the next level above the one a set reaches (the exact check's slack is
# far below it, so the set is out there)
REACHED = {"velocity_isotropic": "min_velocity_isotropic", "force_isotropic": "min_force_isotropic"}


@dataclass(frozen=True)
class FrontPoint:
    """The optimum at one level of the varied target."""

    level: float
    feasible: bool
    optimal: bool  # proven (MILP gap 0), or infeasible proven
    mass_kg: float | None
    objective: float | None
    drives: dict[str, str]  # joint -> drive id (empty where infeasible)
    reach: float | None = None  # the level of the varied target the set reaches (speed, force)
    time_s: float = 0.0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class Breakpoint:
    """Where the optimum changes: below `below` the optimum is `before`'s, from `above` on it is
    `after`'s (above - below <= the tolerance, or the grid's own points where they are that
    close already)."""

    below: float
    above: float
    mass_before_kg: float | None
    mass_after_kg: float | None  # None: no drive set meets the level
    changes: dict[str, tuple[str | None, str | None]]  # joint -> (drive before, after)

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self),
                "changes": {j: list(v) for j, v in self.changes.items()}}  # fmt: skip


@dataclass
class Front:
    variable: str
    unit: str
    task: str
    tolerance: float
    points: list[FrontPoint] = field(default_factory=list)  # sorted by level
    breakpoints: list[Breakpoint] = field(default_factory=list)
    searches: int = 0
    time_s: float = 0.0
    exact: bool = False  # breakpoints at the level the set below reaches (else bisected)
    hi: float | None = None  # the top of the range asked

    def to_dict(self) -> dict:
        return {
            "kind": "pareto",
            "exact_breakpoints": self.exact,
            "range": [self.points[0].level if self.points else None, self.hi],
            "task": self.task,
            "variable": self.variable,
            "unit": self.unit,
            "tolerance": self.tolerance,
            "searches": self.searches,
            "time_s": self.time_s,
            "points": [p.to_dict() for p in self.points],
            "breakpoints": [b.to_dict() for b in self.breakpoints],
        }

    def csv(self) -> str:
        """The front as a table: one row per level searched, the drive at every joint."""
        joints = joints_in(self.points)
        head = [f"{self.variable} [{self.unit}]", "feasible", "proven optimal", "drive mass [kg]",
                "objective", *joints]  # fmt: skip
        rows = [",".join(head)]
        for p in self.points:
            cells = [f"{p.level:.10g}", str(p.feasible).lower(), str(p.optimal).lower(),
                     "" if p.mass_kg is None else f"{p.mass_kg:.6g}",
                     "" if p.objective is None else f"{p.objective:.6g}",
                     *(p.drives.get(j, "") for j in joints)]  # fmt: skip
            rows.append(",".join(_csv_cell(c) for c in cells))
        return "\n".join(rows) + "\n"


def joints_in(rows) -> list[str]:
    """The joints the rows' drive sets name (front points, sweep results: objects or their
    dicts), in the order they first appear."""
    drives = (r.get("drives") if isinstance(r, dict) else r.drives for r in rows)
    return list(dict.fromkeys(j for d in drives for j in (d or {})))


def _csv_cell(text: str) -> str:
    """A CSV cell that a spreadsheet shows as the text it is (quoted where needed, a leading
    formula character defused)."""
    if text[:1] in ("=", "+", "-", "@") and not _is_number(text):
        text = "'" + text
    if any(ch in text for ch in ',"\n'):
        text = '"' + text.replace('"', '""') + '"'
    return text


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def parse_vary(spec: str) -> tuple[str, float, float, int]:
    """`TARGET=LO:HI[:N]` -> (target, lo, hi, n); errors name the part that is wrong."""
    name, eq, rng = spec.partition("=")
    name = name.strip()
    if not eq or name not in VARIABLES:
        raise MotorselError(
            f"--vary {spec!r}: expected TARGET=LO:HI[:N] with TARGET one of "
            f"{', '.join(VARIABLES)} (e.g. velocity_isotropic=0.1:0.5:5)"
        )
    parts = rng.split(":")
    if len(parts) not in (2, 3):
        raise MotorselError(f"--vary {spec!r}: expected LO:HI or LO:HI:N after '='")
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else 5
    except ValueError:
        raise MotorselError(
            f"--vary {spec!r}: LO and HI must be numbers and N a whole number"
        ) from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi <= lo:
        raise MotorselError(f"--vary {spec!r}: expected 0 <= LO < HI, finite")
    if name == "torque_margin" and hi >= 1:
        raise MotorselError(f"--vary {spec!r}: a torque margin is a fraction below 1")
    if not 2 <= n <= MAX_LEVELS:
        raise MotorselError(f"--vary {spec!r}: N = {n}, expected 2 to {MAX_LEVELS} levels (each "
                            "a search)")  # fmt: skip
    return name, lo, hi, n


def with_level(task, name: str, level: float):
    """The task with the varied target at `level`."""
    if name == "torque_margin":
        return dataclasses.replace(task, torque_margin=float(level))
    return dataclasses.replace(task, targets=dataclasses.replace(task.targets, **{name: level}))


def front(task, catalog, name: str, lo: float, hi: float, n: int, *,
          tolerance: float | None = None, progress=None, time_limit_s=None):  # fmt: skip
    """The front of drive mass against target `name` over [lo, hi]: `n` levels, then every
    change of the optimum located within `tolerance` (default (hi - lo) / 1000)."""
    from .search import search
    from .search.prune import Reuse

    if name == "force_isotropic" and not task.has_rvs:
        raise MotorselError(f"{task.path}: --vary force_isotropic: the task has no required "
                            "velocity set (targets.force_isotropic needs one: "
                            "required_velocities, or an ellipsoid or generators)")  # fmt: skip
    tol = (hi - lo) / 1000 if tolerance is None else float(tolerance)
    if not (np.isfinite(tol) and tol >= (hi - lo) * MIN_TOLERANCE):
        raise MotorselError(
            f"--tolerance {tolerance}: expected at least (HI - LO) x {MIN_TOLERANCE:g} = "
            f"{(hi - lo) * MIN_TOLERANCE:.3g} (each halving of a step is one more search)"
        )
    out = Front(name, VARIABLES[name][1], str(task.path), tol)
    t0 = time.perf_counter()
    cache: dict[float, FrontPoint] = {}
    reuse = Reuse()  # the screens that do not depend on the level, done once (speed, force)

    def at(level: float) -> FrontPoint:
        if level in cache:
            return cache[level]
        s0 = time.perf_counter()
        r = search(with_level(task, name, level), catalog, top=1, time_limit_s=time_limit_s,
                   reuse=reuse)  # fmt: skip
        out.searches += 1
        best = r.ranking[0] if r.ranking else None
        p = FrontPoint(
            level=float(level),
            feasible=best is not None,
            optimal=bool(r.optimal),
            mass_kg=None if best is None else float(best.total_mass_kg),
            objective=None if best is None else float(best.objective),
            drives={} if best is None else {j: d.drive for j, d in best.drives.items()},
            reach=None if best is None or name not in REACHED else getattr(best, REACHED[name]),
            time_s=time.perf_counter() - s0,
        )
        cache[level] = p
        if progress:
            progress(p, out.searches)
        return p

    def same(a: FrontPoint, b: FrontPoint) -> bool:
        if a.feasible != b.feasible:
            return False
        if not a.feasible:
            return True
        return abs(a.objective - b.objective) <= SAME_MASS * max(1.0, abs(a.objective))

    def locate(a: FrontPoint, b: FrontPoint) -> list[Breakpoint]:
        if same(a, b):
            return []
        if b.level - a.level <= tol * (1 + 1e-12):
            return [_breakpoint(a, b, a.level, b.level)]
        m = at((a.level + b.level) / 2)
        return locate(a, m) + locate(m, b)

    if name in REACHED:  # walk: each set is the optimum up to what it reaches
        level, prev = float(lo), None
        while True:
            p = at(level)
            if prev is not None and not same(prev, p):
                out.breakpoints.append(_breakpoint(prev, p, prev.reach, level))
            if not p.feasible or p.reach is None or p.reach >= hi:
                break
            prev, level = p, max(p.reach * (1 + STEP), level * (1 + STEP), level + 1e-12)
        out.exact = True
    else:
        grid = [at(float(v)) for v in np.linspace(lo, hi, n)]
        for a, b in zip(grid, grid[1:], strict=False):
            if not a.feasible:  # infeasible here: at every higher level too
                break
            out.breakpoints += locate(a, b)
    out.hi = float(hi)
    out.points = sorted(cache.values(), key=lambda p: p.level)
    out.time_s = time.perf_counter() - t0
    return out


def _breakpoint(a: FrontPoint, b: FrontPoint, below: float, above: float) -> Breakpoint:
    joints = list(a.drives or b.drives)
    changes = {j: (a.drives.get(j), b.drives.get(j)) for j in joints
               if a.drives.get(j) != b.drives.get(j)}  # fmt: skip
    return Breakpoint(float(below), float(above), a.mass_kg, b.mass_kg, changes)


def front_figure(record: dict):
    """Drive mass against the varied target (a front's record): the optimum is constant between
    breakpoints (steps), each level searched a dot, infeasible levels marked on the axis."""
    from .report.plots import _figure, _margins

    plt = _figure()
    fig, ax = plt.subplots(figsize=(7.0, 4.4), dpi=110)
    points = record["points"]
    hi = (record.get("range") or [None, None])[1]
    ok = [p for p in points if p["feasible"]]
    if ok:
        xs = [p["level"] for p in ok]
        ys = [p["mass_kg"] for p in ok]
        last = ok[-1].get("reach")
        end = min(hi, last) if hi is not None and last else hi
        sx, sy = (xs + [end], ys + [ys[-1]]) if end is not None and end > xs[-1] else (xs, ys)
        ax.step(sx, sy, where="post", color="#3182bd", lw=1.6, label="lightest drive set")
        ax.plot(xs, ys, "o", color="#3182bd", ms=4, label="levels searched (each a proven optimum)")
    bad = [p["level"] for p in points if not p["feasible"]]
    if bad:
        ax.plot(bad, [0.0] * len(bad), "x", color="#d62728", ms=7, mew=2, clip_on=False,
                label="no drive set meets the level")  # fmt: skip
    for b in record["breakpoints"]:
        ax.axvline((b["below"] + b["above"]) / 2, color="#999999", lw=0.8, ls=":")
    ax.set_xlabel(f"{record['variable']} [{record['unit']}]")
    ax.set_ylabel("drive mass [kg]")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.set_title(f"what each level of {record['variable']} costs "
                 f"({len(record['breakpoints'])} breakpoints, dotted)", fontsize=10)  # fmt: skip
    if ax.get_legend_handles_labels()[0]:  # (a record without points has nothing to name)
        ax.legend(fontsize=8, loc="lower right")
    return _margins(fig, left=0.8, right=0.2, bottom=0.55, top=0.4)
