"""Task files (TOML): robot, task, drives. Parsed into a `Task`, every key checked.

docs/task-files.md describes every key. Errors name the key and the problem, in one line.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .catalog import Catalog
from .envelope import MODES, ConstantPowerEnvelope, Envelope, drive_from_id
from .errors import MotorselError, TaskError
from .robot import COMPONENTS, Robot, example_robot_path

SPACES = {
    "translation": ["x", "y", "z"],
    "rotation": ["rx", "ry", "rz"],
    "full": list(COMPONENTS),
}
PLANAR_SPACES = {"translation": ["x", "y"], "rotation": ["rz"], "full": ["x", "y", "rz"]}

_ROBOT_KEYS = {
    "urdf",
    "example_robot_data",
    "planar",
    "tip",
    "joints",
    "fixed",
    "gravity",
    "drive_masses",
}
_PLANAR_KEYS = {"lengths_m", "masses_kg", "com_fraction"}
_TASK_KEYS = {
    "space",
    "payload_kg",
    "payload_offset_m",
    "configurations",
    "tip_path",
    "ik_initial",
    "ik_hold",
    "external_forces_N",
    "external_force_ellipsoid",
    "external_force_generators",
    "required_velocities",
    "required_velocity_ellipsoid",
    "required_velocity_generators",
    "velocity_weight",
    "force_weight",
    "torque_margin",
}
_DRIVE_KEYS = {
    "drive",
    "mode",
    "voltage_V",
    "current_limit_A",
    "envelope",
    "mass_kg",
    "power_W",
    "max_speed_rad_s",
    "max_torque_Nm",
}
_POWER_KEYS = ("power_W", "max_speed_rad_s", "max_torque_Nm")
_TOP_KEYS = {"robot", "task", "drives", "targets", "search", "report"}


@dataclass
class JointDrive:
    """The drive at one joint: its id (or None for an explicit envelope), envelope and mass."""

    joint: str
    envelope: Envelope | ConstantPowerEnvelope
    mass_kg: float
    drive_id: str | None = None
    mode: str = "given"
    voltage_V: float | None = None
    drive: object | None = None  # the catalogue Drive, where there is one


@dataclass
class Task:
    path: Path
    robot: Robot
    space: list[str]
    rows: list[int]
    payload_kg: float
    configurations: np.ndarray  # (N, n)
    tip_path: np.ndarray | None
    # per configuration (leading axis N; a value given once is repeated):
    refs_vertices: np.ndarray | None  # (N, V, D)
    refs_generators: np.ndarray | None  # (N, D, k): f = L u, |u| <= 1
    rvs_vertices: np.ndarray | None  # (N, V, D)
    rvs_generators: np.ndarray | None  # (N, D, k)
    M: np.ndarray  # (N, k, D) velocity weight
    M_f: np.ndarray  # (N, D, D) force weight
    drive_masses: bool
    torque_margin: float
    drives: dict[str, JointDrive] = field(default_factory=dict)
    raw: dict = field(default_factory=dict)

    @property
    def D(self) -> int:
        return len(self.space)

    @property
    def has_rvs(self) -> bool:
        return self.rvs_vertices is not None or self.rvs_generators is not None


def read_toml(path: str | Path) -> dict:
    p = Path(path)
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise TaskError(f"{p}: no such task file") from None
    except tomllib.TOMLDecodeError as e:
        raise TaskError(f"{p}: not valid TOML ({e})") from None


def _check_keys(table: dict, allowed: set[str], where: str) -> None:
    for k in table:
        if k not in allowed:
            raise TaskError(
                f"{where}.{k}: unknown key, expected one of {', '.join(sorted(allowed))}"
            )


def _matrix(
    value: Any, key: str, *, cols: int | None = None, rows: int | None = None
) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TaskError(f"{key}: expected a list of lists of numbers") from None
    if a.ndim == 1 and cols is not None and a.size == cols:
        a = a[None, :]
    if a.ndim != 2:
        raise TaskError(f"{key}: expected a list of lists of numbers (a matrix)")
    if cols is not None and a.shape[1] != cols:
        raise TaskError(f"{key}: rows have {a.shape[1]} values, expected {cols}")
    if rows is not None and a.shape[0] != rows:
        raise TaskError(f"{key}: {a.shape[0]} rows, expected {rows}")
    if not np.all(np.isfinite(a)):
        raise TaskError(f"{key}: every entry must be a finite number")
    return a


def _vector(value: Any, key: str, size: int | None = None) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TaskError(f"{key}: expected a list of numbers") from None
    if a.ndim != 1 or (size is not None and a.size != size):
        want = f"{size} numbers" if size else "a list of numbers"
        raise TaskError(f"{key}: {value!r} has the wrong shape, expected {want}")
    if not np.all(np.isfinite(a)):
        raise TaskError(f"{key}: every entry must be a finite number")
    return a


def _number(value: Any, key: str, *, minimum: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise TaskError(f"{key}: {value!r} is not a number")
    if minimum is not None and value < minimum:
        raise TaskError(f"{key}: {value} must be >= {minimum}")
    return float(value)


def load_robot(data: dict, base: Path) -> Robot:
    rob = data.get("robot")
    if not isinstance(rob, dict):
        raise TaskError("robot: missing table [robot]")
    _check_keys(rob, _ROBOT_KEYS, "robot")
    sources = [k for k in ("urdf", "example_robot_data", "planar") if k in rob]
    if len(sources) != 1:
        raise TaskError(
            "robot: give exactly one of urdf, example_robot_data or [robot.planar]"
            + (f" (got {', '.join(sources)})" if sources else "")
        )
    gravity = rob.get("gravity")
    if gravity is not None:
        gravity = _vector(gravity, "robot.gravity")
    if "planar" in rob:
        pl = rob["planar"]
        _check_keys(pl, _PLANAR_KEYS, "robot.planar")
        for k in ("lengths_m", "masses_kg"):
            if k not in pl:
                raise TaskError(f"robot.planar.{k}: missing")
        if "tip" in rob and rob["tip"] != "tip":
            raise TaskError(f"robot.tip: {rob['tip']!r}: a planar chain's tip frame is 'tip'")
        robot = Robot.planar_chain(
            pl["lengths_m"], pl["masses_kg"], pl.get("com_fraction"), gravity
        )
    else:
        if "tip" not in rob:
            raise TaskError("robot.tip: missing, expected the name of the tip frame")
        path = (
            (base / rob["urdf"]) if "urdf" in rob else example_robot_path(rob["example_robot_data"])
        )
        robot = Robot.from_urdf(
            path, tip=rob["tip"], joints=None, fixed=rob.get("fixed"), gravity=gravity
        )
    if "joints" in rob:
        joints = rob["joints"]
        if not isinstance(joints, list) or not all(isinstance(j, str) for j in joints):
            raise TaskError("robot.joints: expected a list of joint names")
        robot = Robot(
            robot.model,
            robot.tip,
            list(joints),
            robot.fixed,
            robot.gravity,
            planar=robot.planar,
            source=robot.source,
        )
    return robot


def load_task(
    path: str | Path, catalog: Catalog | None = None, *, need_drives: bool = True
) -> Task:
    """Read a task file; with `need_drives`, every actuated joint needs a [drives.JOINT]."""
    path = Path(path)
    data = read_toml(path)
    _check_keys(data, _TOP_KEYS, "top level")
    robot = load_robot(data, path.parent)
    n = robot.n
    t = data.get("task", {})
    _check_keys(t, _TASK_KEYS, "task")
    space_spec = t.get("space", "translation")
    spaces = PLANAR_SPACES if robot.planar else SPACES
    if isinstance(space_spec, str):
        if space_spec not in spaces:
            raise TaskError(
                f"task.space: {space_spec!r}, expected one of {', '.join(spaces)} "
                "or a list of components"
            )
        space = spaces[space_spec]
    else:
        space = list(space_spec)
        bad = [c for c in space if c not in COMPONENTS]
        if bad or len(set(space)) != len(space) or not space:
            raise TaskError(
                f"task.space: {space_spec!r}, expected distinct components from "
                f"{', '.join(COMPONENTS)}"
            )
    rows = [COMPONENTS.index(c) for c in space]
    D = len(space)
    payload = _number(t.get("payload_kg", 0.0), "task.payload_kg", minimum=0.0)
    if "payload_offset_m" in t:
        robot.payload_offset = _vector(t["payload_offset_m"], "task.payload_offset_m", 3)
    margin = _number(
        t.get("torque_margin", data.get("targets", {}).get("torque_margin", 0.0)),
        "task.torque_margin",
        minimum=0.0,
    )
    if margin >= 1:
        raise TaskError(f"task.torque_margin: {margin} must be < 1")

    tip_path = None
    if ("configurations" in t) == ("tip_path" in t):
        raise TaskError("task: give exactly one of configurations or tip_path")
    if "configurations" in t:
        configs = _matrix(t["configurations"], "task.configurations", cols=n)
    else:
        tip_path = _matrix(t["tip_path"], "task.tip_path", cols=D)
        configs = _solve_path(robot, tip_path, space, t)

    N = len(configs)

    def per_config(key: str, value, check) -> np.ndarray:
        """A matrix given once, or one per configuration (a list of N matrices)."""
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise TaskError(
                f"task.{key}: expected a matrix (list of lists of numbers) or one per configuration"
            ) from None
        if a.ndim == 3:
            if a.shape[0] != N:
                raise TaskError(
                    f"task.{key}: {a.shape[0]} matrices, expected one per configuration ({N})"
                )
            mats = [check(m, f"task.{key}[{i}]") for i, m in enumerate(a)]
        else:
            mats = [check(value, f"task.{key}")] * N
        return np.array(mats)

    def vertices(key):
        if key not in t:
            return None
        return per_config(key, t[key], lambda v, k: _matrix(v, k, cols=D))

    def generators(ell_key, gen_key):
        if ell_key in t and gen_key in t:
            raise TaskError(f"task: give {ell_key} or {gen_key}, not both")

        def inverse(v, k):
            Mf = _matrix(v, k, cols=D, rows=D)
            if abs(np.linalg.det(Mf)) < 1e-12:
                raise TaskError(
                    f"{k}: singular; for a flat ellipsoid give {gen_key} (f = L u, |u| <= 1)"
                )
            return np.linalg.inv(Mf)

        if ell_key in t:
            return per_config(ell_key, t[ell_key], inverse)
        if gen_key in t:
            return per_config(gen_key, t[gen_key], lambda v, k: _matrix(v, k, rows=D))
        return None

    def weight(v, k):
        M = _matrix(v, k, cols=D)
        if M.shape[0] > D or np.linalg.matrix_rank(M) < M.shape[0]:
            raise TaskError(f"{k}: expected k <= {D} independent rows of {D} values")
        return M

    def force_weight(v, k):
        M_f = _matrix(v, k, cols=D, rows=D)
        if abs(np.linalg.det(M_f)) < 1e-12:
            raise TaskError(f"{k}: singular, expected an invertible matrix")
        return M_f

    M = per_config("velocity_weight", t.get("velocity_weight", np.eye(D).tolist()), weight)
    M_f = per_config("force_weight", t.get("force_weight", np.eye(D).tolist()), force_weight)
    task = Task(
        path=path,
        robot=robot,
        space=space,
        rows=rows,
        payload_kg=payload,
        configurations=configs,
        tip_path=tip_path,
        refs_vertices=vertices("external_forces_N"),
        refs_generators=generators("external_force_ellipsoid", "external_force_generators"),
        rvs_vertices=vertices("required_velocities"),
        rvs_generators=generators("required_velocity_ellipsoid", "required_velocity_generators"),
        M=M,
        M_f=M_f,
        drive_masses=bool(data.get("robot", {}).get("drive_masses", True)),
        torque_margin=margin,
        raw=data,
    )
    drives = data.get("drives", {})
    if not isinstance(drives, dict):
        raise TaskError("drives: expected tables [drives.JOINT]")
    for j in drives:
        if j not in robot.joints:
            raise TaskError(
                f"drives.{j}: no actuated joint {j!r}, expected one of {', '.join(robot.joints)}"
            )
    if need_drives and not drives and "search" in data:
        need_drives = False  # a search task: the drives are what is searched for
    if need_drives:
        missing = [j for j in robot.joints if j not in drives]
        if missing:
            raise TaskError(
                f"drives: no drive for joint(s) {', '.join(missing)}; add "
                f'[drives.{missing[0]}] with drive = "MOTOR+GEAR" or an envelope'
            )
        for j in robot.joints:
            task.drives[j] = load_joint_drive(j, drives[j], catalog)
    return task


def load_joint_drive(joint: str, spec: dict, catalog: Catalog | None) -> JointDrive:
    where = f"drives.{joint}"
    if not isinstance(spec, dict):
        raise TaskError(f"{where}: expected a table")
    _check_keys(spec, _DRIVE_KEYS, where)
    kinds = [k for k in ("drive", "envelope", "power_W") if k in spec]
    if len(kinds) != 1:
        raise TaskError(
            f"{where}: give exactly one of drive (a catalogue id), envelope "
            "(vertices) or power_W (with max_speed_rad_s and max_torque_Nm)"
        )
    if "power_W" in spec:  # (M-3): known only by its power and speed
        missing = [k for k in (*_POWER_KEYS, "mass_kg") if k not in spec]
        if missing:
            raise TaskError(
                f"{where}.{missing[0]}: missing (a power-rated drive needs "
                f"{', '.join((*_POWER_KEYS, 'mass_kg'))})"
            )
        vals = {k: _number(spec[k], f"{where}.{k}", minimum=0.0) for k in _POWER_KEYS}
        try:
            env = ConstantPowerEnvelope(**vals, label=joint)
        except MotorselError as e:
            raise TaskError(f"{where}: {e}") from None
        return JointDrive(
            joint, env, _number(spec["mass_kg"], f"{where}.mass_kg", minimum=0.0), mode="power"
        )
    if "envelope" in spec:
        if "mass_kg" not in spec:
            raise TaskError(f"{where}.mass_kg: missing, expected the drive's mass in kg")
        mass = _number(spec["mass_kg"], f"{where}.mass_kg", minimum=0.0)
        try:
            env = Envelope.from_vertices(
                _matrix(spec["envelope"], f"{where}.envelope", cols=2), label=joint
            )
        except MotorselError as e:
            raise TaskError(f"{where}.envelope: {e}") from None
        return JointDrive(joint, env, mass)
    mode = spec.get("mode", "continuous")
    if mode not in MODES:
        raise TaskError(f"{where}.mode: {mode!r}, expected one of {', '.join(MODES)}")
    if catalog is None:
        from .catalog import load_catalog

        catalog = load_catalog()
    try:
        drive = drive_from_id(catalog, str(spec["drive"]))
        voltage = spec.get("voltage_V")
        env = drive.envelope(mode, voltage_V=voltage, current_limit_A=spec.get("current_limit_A"))
    except MotorselError as e:
        raise TaskError(f"{where}.drive: {e}") from None
    mass = (
        drive.mass_kg
        if "mass_kg" not in spec
        else _number(spec["mass_kg"], f"{where}.mass_kg", minimum=0.0)
    )
    return JointDrive(joint, env, mass, drive.id, mode, voltage, drive)


def _solve_path(robot: Robot, tip_path: np.ndarray, space: list[str], t: dict) -> np.ndarray:
    if any(c.startswith("r") for c in space):
        raise TaskError("task.tip_path: only for translational spaces; give configurations")
    rows = [COMPONENTS.index(c) for c in space]
    q0 = np.zeros(robot.n)
    if "ik_initial" in t:
        q0 = _vector(t["ik_initial"], "task.ik_initial", robot.n)
    hold = []
    for j, val in t.get("ik_hold", {}).items():
        if j not in robot.joints:
            raise TaskError(
                f"task.ik_hold.{j}: not an actuated joint, expected one of "
                f"{', '.join(robot.joints)}"
            )
        k = robot.joints.index(j)
        q0[k] = _number(val, f"task.ik_hold.{j}")
        hold.append(k)
    out = []
    q = q0
    for i, target in enumerate(tip_path):
        q, err = robot.inverse_kinematics(target, rows, q, hold)
        if err > 1e-6:
            raise TaskError(
                f"task.tip_path[{i}]: {target.tolist()} not reached by inverse "
                f"kinematics (residual {err * 1e3:.3g} mm); is it in the workspace?"
            )
        out.append(q.copy())
    return np.array(out)
