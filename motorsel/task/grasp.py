"""Grasp task files: [hand], [object], [grasp] with its contacts (and an optional lift), the
drives of the finger joints, [targets] tvmmp, [search]. `load_grasp_task` -> `GraspTask`.

docs/task-files.md ("Grasp tasks") describes every key. The hand is defined finger by finger
(each a serial chain from its base) or by a URDF; contacts sit on links; the pose is given as
joint angles, or solved from the contact points (`solve_pose`), and a lift moves the object and
solves the pose at every step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..catalog import Catalog
from ..errors import TaskError
from ..grasp.model import Contact
from ..robot import FingerSpec, Hand, example_robot_path, skew
from .drives import (
    JointDrive,
    load_joint_drive,
    read_gear_efficiency,
    read_gear_mass,
    with_gear_settings,
)
from .schema import (
    boolean,
    check_keys,
    integer,
    matrix,
    number,
    read_toml,
    string,
    table,
    vector,
)
from .search_settings import MAX_TOP, JointFilter, joint_filter, read_objective

TOP_KEYS = frozenset(
    {"hand", "object", "grasp", "drives", "targets", "search", "gear_efficiency", "gear_mass"}
)
_HAND_KEYS = {"gravity", "fingers", "finger_defaults", "urdf", "example_robot_data", "joints"}
_FINGER_KEYS = {"base_m", "base_rpy_deg", "axes", "lengths_m", "masses_kg", "com_fraction"}
_OBJECT_KEYS = {"position_m", "radius_m", "mu"}
_GRASP_KEYS = {
    "q",
    "solve_pose",
    "contacts",
    "refs_N",
    "rvds",
    "velocity_cone",
    "space",
    "tvmp",
    "n_fric",
    "lift",
}
_CONTACT_KEYS = {"name", "link", "point_m", "along_m", "normal", "mu", "state", "sliding"}
_LIFT_KEYS = {"direction", "distance_m", "steps"}
# the work of a grasp task, bounded before any of it: the friction cones' edges (16 is the
# papers' choice; the LPs grow with them) and the lift's configurations (each some LPs: 6,000
# steps took 50 s on Case 2)
MAX_FRICTION_EDGES = 256
MAX_LIFT_STEPS = 1_000
_SEARCH_KEYS = {"assign", "top", "objective", "mode", "voltage_V", "current_limit_A"}
_SEARCH_KEYS |= {"makers", "series", "max_mass_kg", "max_diameter_mm", "candidates"}
_SEARCH_KEYS |= {"actuators", "direct_drive", "distinct"}
GRASP_SPACES = {"full": (0, 1, 2, 3, 4, 5), "translation": (0, 1, 2), "rotation": (3, 4, 5)}
COMPONENT_NAMES = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class ContactSpec:
    """A contact as the task file gives it: `point_m` is where it is at the first
    configuration (hand frame); `local_m` the same point in its link's frame (it moves with the
    link)."""

    name: str
    link: str
    point_m: np.ndarray
    local_m: np.ndarray
    normal: np.ndarray | None  # None: from the ball object (towards its centre)
    mu: float
    state: str
    sliding: np.ndarray | str | None  # a direction, "auto" (along the lift) or None


@dataclass(frozen=True)
class GraspConfiguration:
    """One grasp configuration: joint angles [rad], object position [m], its contacts."""

    q: np.ndarray
    object_position_m: np.ndarray
    contacts: tuple[Contact, ...]
    lift_m: float = 0.0


@dataclass(frozen=True)
class GraspTask:
    path: Path
    hand: Hand
    configurations: tuple[GraspConfiguration, ...]
    refs: np.ndarray  # (K, 6) REFS vertices [N, N*m]
    rvds: np.ndarray | None  # (L, 6) RVDS vertices
    cone: np.ndarray | None  # (k, 6) A_rvd rows
    components: tuple[int, ...]
    with_tvmp: bool
    n_fric: int
    drives: dict[str, JointDrive] = field(default_factory=dict)
    tvmmp_target: float | None = None
    assign: str = "same"
    top: int = 5
    objective: str = "mass"
    distinct: str = "family"  # how ranked drives (sets) must differ, as an arm search's
    joint_filter: JointFilter = field(default_factory=JointFilter)
    sections: frozenset[str] = frozenset()
    gear_efficiency: dict[str, float] = field(default_factory=dict)  # [gear_efficiency]
    gear_mass: dict[str, float] = field(default_factory=dict)  # [gear_mass], kg

    @property
    def space(self) -> list[str]:
        return [COMPONENT_NAMES[i] for i in self.components]

    def check_for(self, command: str) -> None:
        if command == "evaluate" and not self.drives:
            raise TaskError(
                f"{self.path}: drives: no [drives] table; add [drives.all] (every joint) or "
                f"[drives.JOINT], or run 'motorsel search {self.path}'"
            )
        if command == "search":
            if "drives" in self.sections:
                raise TaskError(
                    f"{self.path}: drives: [drives] fixes the drives a search chooses; run "
                    f"'motorsel evaluate {self.path}', or leave [drives] out"
                )
            if self.tvmmp_target is None:
                raise TaskError(
                    f"{self.path}: targets.tvmmp: missing, expected the TVMMP every "
                    "configuration must reach (e.g. tvmmp = 0.1)"
                )


def load_grasp_task(path: str | Path, catalog: Catalog | None = None) -> GraspTask:
    path = Path(path)
    try:
        return _load(path, read_toml(path), catalog)
    except TaskError as e:
        if str(e).startswith(str(path)):
            raise
        raise TaskError(f"{path}: {e}") from None


def _hand(data: dict, base: Path) -> Hand:
    h = table(data["hand"], "hand")
    check_keys(h, _HAND_KEYS, "hand")
    gravity = vector(h.get("gravity", [0.0, 0.0, -9.81]), "hand.gravity", 3)
    sources = [k for k in ("fingers", "urdf", "example_robot_data") if k in h]
    if len(sources) != 1:
        raise TaskError(
            "hand: give exactly one of [hand.fingers.NAME] tables, urdf or example_robot_data"
        )
    if "fingers" not in h:
        joints = h.get("joints")
        if joints is not None:
            joints = [string(j, "hand.joints[]") for j in joints]
        if "urdf" in h:
            p = base / string(h["urdf"], "hand.urdf")
        else:
            p = example_robot_path(string(h["example_robot_data"], "hand.example_robot_data"))
        return Hand.from_urdf(p, joints, gravity)
    defaults = table(h.get("finger_defaults", {}), "hand.finger_defaults")
    check_keys(defaults, _FINGER_KEYS - {"base_m"}, "hand.finger_defaults")
    fingers = []
    for name, spec in table(h["fingers"], "hand.fingers").items():
        where = f"hand.fingers.{name}"
        spec = {**defaults, **table(spec, where)}
        check_keys(spec, _FINGER_KEYS, where)
        if "base_m" not in spec or "axes" not in spec:
            missing = "base_m" if "base_m" not in spec else "axes"
            raise TaskError(f"{where}.{missing}: missing")
        axes = [string(a, f"{where}.axes[]") for a in spec["axes"]]
        n = len(axes)
        fingers.append(
            FingerSpec(
                name,
                tuple(vector(spec["base_m"], f"{where}.base_m", 3)),
                tuple(axes),
                tuple(vector(spec.get("lengths_m", [0.0] * n), f"{where}.lengths_m", n)),
                tuple(vector(spec.get("masses_kg", [0.0] * n), f"{where}.masses_kg", n)),
                tuple(vector(spec.get("com_fraction", [0.5] * n), f"{where}.com_fraction", n)),
                tuple(
                    vector(spec.get("base_rpy_deg", [0.0, 0.0, 0.0]), f"{where}.base_rpy_deg", 3)
                ),
            )
        )
    if not fingers:
        raise TaskError("hand.fingers: no finger, expected [hand.fingers.NAME] tables")
    return Hand.from_fingers(fingers, gravity)


def _contacts(g: dict, hand: Hand, mu_default: float | None) -> list[dict]:
    raw = g.get("contacts")
    if not isinstance(raw, list) or not raw:
        raise TaskError("grasp.contacts: missing, expected [[grasp.contacts]] tables")
    out = []
    names = set()
    for i, c in enumerate(raw):
        where = f"grasp.contacts[{i}]"
        c = table(c, where)
        check_keys(c, _CONTACT_KEYS, where)
        name = string(c.get("name", f"c{i + 1}"), f"{where}.name")
        if name in names:
            raise TaskError(f"{where}.name: {name!r} is used twice")
        names.add(name)
        if "link" not in c:
            raise TaskError(f"{where}.link: missing, expected a link of the hand or 'base'")
        link = string(c["link"], f"{where}.link")
        try:
            hand.check_link(link)
        except TaskError as e:
            raise TaskError(f"{where}.{e}") from None
        state = string(c.get("state", "F"), f"{where}.state", ("F", "N", "S", "D"))
        if "mu" in c:
            mu = number(c["mu"], f"{where}.mu", minimum=0.0)
        elif mu_default is not None:
            mu = mu_default
        elif state in ("F", "S"):
            raise TaskError(f"{where}.mu: missing (and no object.mu), expected mu >= 0")
        else:
            mu = 0.0
        if "point_m" not in c:
            raise TaskError(f"{where}.point_m: missing, expected the contact point [m]")
        point = vector(c["point_m"], f"{where}.point_m", 3)
        along = c.get("along_m")
        if along is not None:
            along = number(along, f"{where}.along_m")
        normal = vector(c["normal"], f"{where}.normal", 3) if "normal" in c else None
        sliding = c.get("sliding")
        if isinstance(sliding, str):
            sliding = string(sliding, f"{where}.sliding", ("auto",))
        elif sliding is not None:
            sliding = vector(sliding, f"{where}.sliding", 3)
        if state == "S" and sliding is None:
            raise TaskError(f"{where}.sliding: an S-point needs its sliding direction or 'auto'")
        out.append(
            dict(
                name=name,
                link=link,
                point=point,
                along=along,
                normal=normal,
                mu=mu,
                state=state,
                sliding=sliding,
                where=where,
            )
        )
    return out


def _load(path: Path, data: dict, catalog: Catalog | None) -> GraspTask:
    check_keys(data, TOP_KEYS, "top level")
    hand = _hand(data, path.parent)
    obj = table(data.get("object", {}), "object")
    check_keys(obj, _OBJECT_KEYS, "object")
    if "position_m" not in obj:
        raise TaskError("object.position_m: missing, expected the object frame's origin [m]")
    p_o = vector(obj["position_m"], "object.position_m", 3)
    radius = (
        number(obj["radius_m"], "object.radius_m", positive=True) if "radius_m" in obj else None
    )
    mu_default = number(obj["mu"], "object.mu", minimum=0.0) if "mu" in obj else None
    if "grasp" not in data:
        raise TaskError("grasp: missing, expected a [grasp] table with contacts")
    g = table(data["grasp"], "grasp")
    check_keys(g, _GRASP_KEYS, "grasp")
    specs = _contacts(g, hand, mu_default)
    q0 = vector(g.get("q", [0.0] * hand.n), "grasp.q", hand.n)
    solve_pose = boolean(g.get("solve_pose", False), "grasp.solve_pose")
    n_fric = integer(g.get("n_fric", 16), "grasp.n_fric", minimum=3, maximum=MAX_FRICTION_EDGES)
    refs = matrix(g.get("refs_N", [[0.0] * 6]), "grasp.refs_N", cols=6)
    rvds = matrix(g["rvds"], "grasp.rvds", cols=6) if "rvds" in g else None
    if rvds is not None and not np.any(np.linalg.norm(rvds, axis=1) > 0):
        raise TaskError("grasp.rvds: every vertex is zero, expected at least one direction")
    cone = (
        matrix(g["velocity_cone"], "grasp.velocity_cone", cols=6) if "velocity_cone" in g else None
    )
    space = string(g.get("space", "full"), "grasp.space", tuple(GRASP_SPACES))
    with_tvmp = boolean(g.get("tvmp", rvds is None), "grasp.tvmp")
    if rvds is None and not with_tvmp:
        raise TaskError("grasp: nothing to compute: give grasp.rvds (TVMMP) or tvmp = true")

    lift = None
    if "lift" in g:
        lt = table(g["lift"], "grasp.lift")
        check_keys(lt, _LIFT_KEYS, "grasp.lift")
        direction = vector(lt.get("direction", [0.0, 0.0, 1.0]), "grasp.lift.direction", 3)
        if np.linalg.norm(direction) == 0:
            raise TaskError("grasp.lift.direction: zero, expected the direction of the lift")
        distance = number(lt.get("distance_m", 0.0), "grasp.lift.distance_m", minimum=0.0)
        steps = integer(lt.get("steps", 11), "grasp.lift.steps", minimum=1, maximum=MAX_LIFT_STEPS)
        lift = (direction / np.linalg.norm(direction), distance, steps)
    if any(isinstance(s["sliding"], str) for s in specs) and lift is None:
        raise TaskError("grasp.contacts: sliding = 'auto' needs [grasp.lift] (its direction)")

    # the first pose: given, or solved so that each contact's link point reaches its point
    if solve_pose:
        targets = []
        for s in specs:
            if s["link"] == Hand.PALM:
                continue
            if s["along"] is None:
                raise TaskError(
                    f"{s['where']}.along_m: missing; solve_pose needs where on its link each "
                    "contact is (distance along the link from its joint, m)"
                )
            targets.append((s["link"], np.array([0.0, 0.0, s["along"]]), s["point"]))
        q0, miss = hand.solve_points(q0, targets)
        if miss > 1e-6:
            raise TaskError(
                f"grasp.solve_pose: the fingers cannot put every contact on its link point "
                f"(missed by {miss * 1e3:.3g} mm); check the contact points, along_m and q"
            )
    locals_ = []
    for s in specs:
        R, t = hand.link_pose(q0, s["link"])
        locals_.append(R.T @ (s["point"] - t))
    contact_specs = [
        ContactSpec(
            s["name"], s["link"], s["point"], loc, s["normal"], s["mu"], s["state"], s["sliding"]
        )
        for s, loc in zip(specs, locals_, strict=True)
    ]
    for s in specs:
        if s["normal"] is None and radius is None:
            raise TaskError(
                f"{s['where']}.normal: missing (and the object has no radius_m), expected "
                "the unit normal into the object"
            )
    configs = _configurations(hand, q0, p_o, radius, contact_specs, lift)

    gear_eff = read_gear_efficiency(data.get("gear_efficiency", {}))
    gear_mass = read_gear_mass(data.get("gear_mass", {}))
    drives = _drives(data.get("drives"), hand, catalog, gear_eff, gear_mass)
    targets = table(data.get("targets", {}), "targets")
    check_keys(targets, {"tvmmp"}, "targets")
    tvmmp_target = (
        number(targets["tvmmp"], "targets.tvmmp", positive=True) if "tvmmp" in targets else None
    )
    if tvmmp_target is not None and rvds is None:
        raise TaskError("targets.tvmmp: needs grasp.rvds (the directions the TVMMP is taken in)")
    s = table(data.get("search", {}), "search")
    check_keys(s, _SEARCH_KEYS, "search")
    assign = string(s.get("assign", "same"), "search.assign", ("same", "finger"))
    top = integer(s.get("top", 5), "search.top", minimum=1, maximum=MAX_TOP)
    objective = read_objective(s.get("objective", "mass"), "search.objective")
    distinct = string(s.get("distinct", "family"), "search.distinct", ("variant", "family"))
    jf = joint_filter(s, JointFilter(), "search")
    return GraspTask(
        path=path,
        hand=hand,
        configurations=tuple(configs),
        refs=refs,
        rvds=rvds,
        cone=cone,
        components=GRASP_SPACES[space],
        with_tvmp=with_tvmp,
        n_fric=n_fric,
        drives=drives,
        tvmmp_target=tvmmp_target,
        assign=assign,
        top=top,
        objective=objective,
        distinct=distinct,
        joint_filter=jf,
        sections=frozenset(data),
        gear_efficiency=gear_eff,
        gear_mass=gear_mass,
    )


def _configurations(hand, q0, p_o, radius, specs, lift) -> list[GraspConfiguration]:
    """The first configuration, then the lift's steps: the object moved along the lift, every
    finger contact's link point kept on the object's point (the pose solved step by step from
    the previous one); palm contacts only while the object has not left the palm."""
    steps = [0.0] if lift is None else list(np.linspace(0.0, lift[1], lift[2]))
    out = []
    q = q0.copy()
    finger = [s for s in specs if s.link != Hand.PALM]
    for k, d in enumerate(steps):
        shift = np.zeros(3) if lift is None else d * lift[0]
        if k > 0:
            targets = [(s.link, s.local_m, s.point_m + shift) for s in finger]
            q, miss = hand.solve_points(q, targets)
            if miss > 1e-6:
                raise TaskError(
                    f"grasp.lift: at {d * 1e3:.4g} mm the fingers cannot follow the object "
                    f"(missed by {miss * 1e3:.3g} mm); shorten distance_m"
                )
        po = p_o + shift
        contacts = []
        for s in specs:
            if s.link == Hand.PALM and d > 0:
                continue  # the object has left the palm
            point = s.point_m + shift
            normal = s.normal if s.normal is not None else po - point
            if s.normal is None and abs(np.linalg.norm(normal) - radius) > 0.05 * radius:
                raise TaskError(
                    f"contact {s.name}: point_m {np.round(point, 6).tolist()} is "
                    f"{np.linalg.norm(normal) * 1e3:.4g} mm from the ball's centre, expected "
                    f"about its radius {radius * 1e3:.4g} mm (or give the contact's normal)"
                )
            sliding = s.sliding
            if isinstance(sliding, str):
                sliding = _auto_sliding(hand, q, po, specs, s, point, lift[0])
            try:
                contacts.append(Contact(s.name, s.link, point, normal, s.mu, s.state, sliding))
            except TaskError as e:
                raise TaskError(f"grasp.contacts: {e}") from None
        out.append(GraspConfiguration(q.copy(), po, tuple(contacts), float(d)))
    return out


def _auto_sliding(hand, q, po, specs, s, point, direction) -> np.ndarray:
    """The paper's choice for Case 2: with the joints following the object's lift at the
    constraining contacts by least squares (qdot = J_c^+ G_c^T rdot), the S-point's sliding
    direction is set parallel to A_s [qdot; rdot] (tangential part taken by `Contact`)."""
    rdot = np.r_[direction, 0.0, 0.0, 0.0]
    rows_J, rows_G = [], []
    for c in specs:
        if c.state == "D" or c.link == Hand.PALM:
            continue
        R, t = hand.link_pose(q, c.link)
        p = t + R @ c.local_m
        J = hand.point_jacobian(q, c.link, p)
        Gt = np.hstack([np.eye(3), -skew(p - po)])
        if c.state != "F":  # N- and S-points constrain the normal direction only (G-7)
            n = c.normal if c.normal is not None else (po - p) / np.linalg.norm(po - p)
            J, Gt = n @ J, n @ Gt
        rows_J.append(np.atleast_2d(J))
        rows_G.append(np.atleast_2d(Gt))
    Jc, Gc = np.vstack(rows_J), np.vstack(rows_G)
    qdot = np.linalg.pinv(Jc) @ (Gc @ rdot)
    Gt = np.hstack([np.eye(3), -skew(point - po)])
    # as the paper: s_hat parallel to A_s [J_c^+ G_c^T; I] rdot, the finger's velocity relative to
    # the object under that follow (with the opposite sign, friction pulls the object down)
    return hand.point_jacobian(q, s.link, point) @ qdot - Gt @ rdot


def _drives(
    spec, hand: Hand, catalog, gear_eff: dict[str, float], gear_mass: dict[str, float]
) -> dict[str, JointDrive]:
    if gear_eff or gear_mass:  # a pattern that matches nothing is refused now, as an arm's
        if catalog is None:
            from ..catalog import load_catalog

            catalog = load_catalog()
        with_gear_settings(catalog, gear_eff, gear_mass)
    if spec is None:
        return {}
    d = table(spec, "drives")
    for j in d:
        if j != "all" and j not in hand.joints:
            raise TaskError(
                f"drives.{j}: no joint {j!r} in the hand, expected 'all' or one of "
                f"{', '.join(hand.joints)}"
            )
    missing = [j for j in hand.joints if j not in d and "all" not in d]
    if missing:
        raise TaskError(f"drives: no drive for joint(s) {', '.join(missing)}; add [drives.all]")
    if catalog is None and any("drive" in table(v, f"drives.{j}") for j, v in d.items()):
        from ..catalog import load_catalog

        catalog = load_catalog()
    if catalog is not None:
        catalog = with_gear_settings(catalog, gear_eff, gear_mass)
    shared = load_joint_drive("all", d["all"], catalog) if "all" in d else None
    out = {}
    for j in hand.joints:
        out[j] = load_joint_drive(j, d[j], catalog) if j in d else shared
    return out
