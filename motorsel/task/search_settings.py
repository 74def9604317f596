"""The [search] section: objective, number of alternatives, candidate filters per joint."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace

from ..envelope import MODES
from ..errors import TaskError
from ..limits import MAX_CURRENT_A, MAX_VOLTAGE_V
from .schema import boolean, check_keys, integer, number, string, strings, table

FILTER_KEYS = frozenset(
    {
        "mode",
        "voltage_V",
        "current_limit_A",
        "makers",
        "series",
        "max_mass_kg",
        "max_diameter_mm",
        "min_torque_Nm",
        "min_speed_rad_s",
        "direct_drive",
        "actuators",
        "candidates",
        "drive",
        "unknown",
        "unchecked",
    }
)
MAX_TOP = 100  # ranked sets at most (each further one a MILP with one more cut)
SEARCH_KEYS = FILTER_KEYS | {"objective", "top", "joints", "distinct"}
_NUMBERS = (
    "voltage_V",
    "current_limit_A",
    "max_mass_kg",
    "max_diameter_mm",
    "min_torque_Nm",
    "min_speed_rad_s",
)


@dataclass(frozen=True)
class JointFilter:
    """Which catalogue drives may go to a joint, and how their envelope is taken."""

    mode: str = "continuous"
    voltage_V: float | None = None
    current_limit_A: float | None = None
    makers: tuple[str, ...] | None = None
    series: tuple[str, ...] | None = None
    max_mass_kg: float | None = None
    max_diameter_mm: float | None = None
    min_torque_Nm: float | None = None  # e.g. torque kept for acceleration, beyond the statics
    min_speed_rad_s: float | None = None
    direct_drive: bool = False
    actuators: bool = True
    candidates: tuple[str, ...] | None = None
    unknown: str = "keep"  # a drive whose series or diameter the catalogue does not give
    # a drive whose row lacks a rating a motion's check needs (a continuous torque, the
    # gearhead's limits): "reject" (no candidate) or "allow" (ranked, the check named as not
    # made in every output)
    unchecked: str = "reject"
    # the controller's continuous current [A] ([supply]; not a [search] key): the RMS current's
    # limit
    continuous_current_A: float | None = None
    # the motion's ambient [C] and the task's maximum winding temperature [C] where the motor
    # rows give none (from [motion]; not [search] keys): the thermal checks' conditions
    ambient_C: float = 25.0
    winding_max_C: float | None = None
    # [drive_extras] at this joint (housing, bearings, encoder, brake) [kg], in every candidate's
    # mass; set from the task's [drive_extras], not a [search] key
    extra_mass_kg: float = 0.0

    def to_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    def changes(self) -> dict:
        """The [search] settings that differ from the defaults (not those other sections set:
        the motion's thermal conditions)."""
        default = JointFilter().to_dict()
        return {
            k: v for k, v in self.to_dict().items()
            if v != default[k] and k not in ("ambient_C", "winding_max_C")
        }  # fmt: skip


@dataclass(frozen=True)
class SearchSettings:
    objective: str = "mass"
    top: int = 5
    filters: dict[str, JointFilter] = field(default_factory=dict)  # per joint
    distinct: str = "family"  # how ranked sets must differ (docs/task-files.md)

    def given(self) -> dict:
        """The settings as the task file gave them: objective, top, and per joint what differs
        from the defaults."""
        out: dict = {"objective": self.objective, "top": self.top}
        if self.distinct != "family":
            out["distinct"] = self.distinct
        joints = {j: f.changes() for j, f in self.filters.items() if f.changes()}
        if joints:
            out["joints"] = joints
        return out


def joint_filter(spec: dict, base: JointFilter, where: str) -> JointFilter:
    """`base` with the filter keys of `spec` applied."""
    changes: dict = {}
    for k, v in spec.items():
        if k not in FILTER_KEYS or k == "drive":
            continue
        key = f"{where}.{k}"
        if k == "mode":
            v = string(v, key, MODES)
        elif k == "unknown":
            v = string(v, key, ("keep", "drop"))
        elif k == "unchecked":
            v = string(v, key, ("reject", "allow"))
        elif k in ("makers", "series", "candidates"):
            v = tuple(strings(v, key))
        elif k in ("direct_drive", "actuators"):
            v = boolean(v, key)
        elif k in ("voltage_V", "current_limit_A"):
            v = number(v, key, positive=True,
                       maximum=MAX_VOLTAGE_V if k == "voltage_V" else MAX_CURRENT_A)
        elif k in _NUMBERS:
            v = number(v, key, minimum=0.0)
        changes[k] = v
    if "drive" in spec:
        if "candidates" in spec:
            raise TaskError(
                f"{where}: candidates = {list(changes['candidates'])!r} and drive = "
                f"{spec['drive']!r}: give one of candidates or drive (drive fixes the joint's "
                "drive, candidates is a shortlist to choose from)"
            )
        changes["candidates"] = (string(spec["drive"], f"{where}.drive"),)
    return replace(base, **changes)


def objective_columns() -> tuple[list[str], list[str]]:
    """The catalogue's numeric columns (what an objective may sum) and its text columns."""
    from ..catalog.schema import columns

    numeric, text = set(), set()
    for kind in ("motor", "gear", "actuator"):
        for name, col in columns(kind).items():
            (text if col.type == "text" else numeric).add(name)
    return sorted(numeric), sorted(text - numeric)


def read_objective(value, key: str) -> str:
    """`mass` or a numeric catalogue column; anything else is refused with the valid ones."""
    objective = string(value, key)
    numeric, text = objective_columns()
    if objective == "mass" or objective in numeric:
        return objective
    why = "a text column" if objective in text else "not a catalogue column"
    raise TaskError(
        f"{key}: {objective!r} is {why}, expected 'mass' or a numeric catalogue column, "
        f"summed over a drive's parts: {', '.join(numeric)}"
    )


def read_search(data: dict | None, joints: list[str]) -> SearchSettings | None:
    """Parse [search] (None where the task has none)."""
    if data is None:
        return None
    s = table(data, "search")
    check_keys(s, SEARCH_KEYS, "search")
    objective = read_objective(s.get("objective", "mass"), "search.objective")
    top = integer(s.get("top", 5), "search.top", minimum=1, maximum=MAX_TOP)
    base = joint_filter(s, JointFilter(), "search")
    per_joint = table(s.get("joints", {}), "search.joints")
    for j, spec in per_joint.items():
        if j not in joints:
            raise TaskError(
                f"search.joints.{j}: no actuated joint {j!r}, expected one of {', '.join(joints)}"
            )
        check_keys(table(spec, f"search.joints.{j}"), FILTER_KEYS, f"search.joints.{j}")
    filters = {j: joint_filter(per_joint.get(j, {}), base, f"search.joints.{j}") for j in joints}
    distinct = string(s.get("distinct", "family"), "search.distinct", ("variant", "family"))
    return SearchSettings(objective, top, filters, distinct)


VARIANTS_SAY = {  # how the ranked sets' variants are named, by `search.distinct`
    "variant": "or a variant (same mass, envelope within 2 %)",
    "family": "or another of the same families that meets every target (ratio, winding)",
}
VARIANTS_SHOWN = 3  # per joint in the text and the report (every one in the JSON)


def variants_say(distinct: str | None, hand: bool = False) -> str:
    """The words a ranked set's variants are listed under (a hand's search has one target)."""
    say = VARIANTS_SAY[distinct or "variant"]
    return say.replace("every target", "the target") if hand else say


def listed(ids: list[str], where: str = "the JSON's variants") -> str:
    """The first few of a ranked drive's variants, and how many more `where` has."""
    more = len(ids) - VARIANTS_SHOWN
    tail = f" and {more} more ({where})" if more > 0 else ""
    return ", ".join(ids[:VARIANTS_SHOWN]) + tail


def distinct_of(task) -> str:
    """How the task's ranked sets must differ: "family" (default) or "variant"."""
    return task.search.distinct if task.search is not None else "family"


def search_settings(task) -> tuple[str, int, dict[str, JointFilter]]:
    """(objective, top, filters per joint) of a task; the defaults where it has no [search]."""
    s = task.search or SearchSettings(filters={j: JointFilter() for j in task.robot.joints})
    return s.objective, s.top, s.filters


def supplied(f: JointFilter, joint: str, supply) -> JointFilter:
    """`f` with the [supply]'s voltage at the motor, peak and continuous current for `joint`
    (refused where [search] sets its own voltage_V or current_limit_A)."""
    from .supply import OWN_KEYS, refuse_own

    refuse_own([k for k in OWN_KEYS if getattr(f, k) is not None], "search")
    return replace(
        f, voltage_V=supply.motor_V(joint), current_limit_A=supply.peak_current_A[joint],
        continuous_current_A=supply.continuous_current_A[joint],
    )  # fmt: skip
