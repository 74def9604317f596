"""The [drives] section: the drive at each joint, from the catalogue or given by its envelope
or its power."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..catalog import Catalog
from ..envelope import MODES, ConstantPowerEnvelope, Envelope, drive_from_id
from ..errors import MotorselError, TaskError
from ..limits import MAX_CURRENT_A, MAX_VOLTAGE_V
from .schema import check_keys, matrix, number, string, table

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
    current_limit_A: float | None = None  # the controller's, where the task gives one
    continuous_current_A: float | None = None  # the controller's continuous current ([supply])


def load_joint_drive(joint: str, spec: dict, catalog: Catalog | None) -> JointDrive:
    where = f"drives.{joint}"
    spec = table(spec, where)
    check_keys(spec, _DRIVE_KEYS, where)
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
        vals = {k: number(spec[k], f"{where}.{k}", minimum=0.0) for k in _POWER_KEYS}
        try:
            env = ConstantPowerEnvelope(**vals, label=joint)
        except MotorselError as e:
            raise TaskError(f"{where}: {e}") from None
        return JointDrive(
            joint, env, number(spec["mass_kg"], f"{where}.mass_kg", minimum=0.0), mode="power"
        )
    if "envelope" in spec:
        if "mass_kg" not in spec:
            raise TaskError(f"{where}.mass_kg: missing, expected the drive's mass in kg")
        mass = number(spec["mass_kg"], f"{where}.mass_kg", minimum=0.0)
        points = matrix(spec["envelope"], f"{where}.envelope", cols=2)
        try:
            env = Envelope.from_vertices(points, label=joint)
        except MotorselError as e:
            raise TaskError(f"{where}.envelope: {e}") from None
        inside = _inside_hull(env, points)
        if inside is not None:  # (the hull would fill a dip between them: an optimistic range)
            raise TaskError(
                f"{where}.envelope: vertex {points[inside].tolist()} lies inside the convex "
                "hull of the others; a torque-speed range is convex: give the corners of its "
                "outline only (a dip between them would be filled)"
            )
        return JointDrive(joint, env, mass)
    mode = string(spec.get("mode", "continuous"), f"{where}.mode", MODES)
    drive_id = string(spec["drive"], f"{where}.drive")
    voltage = (
        number(spec["voltage_V"], f"{where}.voltage_V", positive=True, maximum=MAX_VOLTAGE_V)
        if "voltage_V" in spec
        else None
    )
    current = (
        number(spec["current_limit_A"], f"{where}.current_limit_A", positive=True,
               maximum=MAX_CURRENT_A)
        if "current_limit_A" in spec
        else None
    )
    if catalog is None:
        from ..catalog import load_catalog

        catalog = load_catalog()
    try:
        drive = drive_from_id(catalog, drive_id)
        env = drive.envelope(mode, voltage_V=voltage, current_limit_A=current)
    except MotorselError as e:
        raise TaskError(f"{where}.drive: {e}") from None
    if "mass_kg" in spec:
        mass = number(spec["mass_kg"], f"{where}.mass_kg", minimum=0.0)
    elif math.isnan(drive.mass_kg):
        raise TaskError(f"{where}.drive: {no_mass(drive)}")
    else:
        mass = drive.mass_kg
    return JointDrive(joint, env, mass, drive.id, mode, voltage, drive, current)


def no_mass(drive) -> str:
    """Why a drive whose gearhead row leaves the mass to the task has no mass yet."""
    return (  # only a gearhead row may leave it open (motors and actuators must give theirs)
        f"{drive.id}: gearhead {drive.gear.id} gives no mass (its catalogue row "
        "leaves the variant's mass to the task): set it under [gear_mass] in the task file, or "
        "give the drive's mass_kg"
    )


def read_gear_efficiency(spec, name: str = "gear_efficiency") -> dict[str, float]:
    """[gear_efficiency]: gear id or fnmatch pattern (`harmonicdrive-CSG-*`) -> the efficiency
    (fraction) for gearheads whose catalogue rows give none (strain-wave, cycloidal: their
    makers draw it as curves over speed, torque and temperature; read yours off the chart).
    [gear_efficiency_back] (`name`) likewise: the efficiency where the load drives the motor."""
    out = {}
    for key, v in table(spec, name).items():
        eta = number(v, f"{name}.{key}", positive=True)
        if eta > 1:
            raise TaskError(f"{name}.{key}: {eta:g}, expected a fraction in (0, 1]")
        out[str(key)] = eta
    return out


def read_gear_mass(spec) -> dict[str, float]:
    """[gear_mass]: gear id or fnmatch pattern -> the mass [kg] of the variant you use, for
    gearheads whose catalogue rows give none (strain-wave and cycloidal rows from transcriptions
    that do not say whether a weight is the component set's or the unit's)."""
    return {
        str(key): number(v, f"gear_mass.{key}", positive=True)
        for key, v in table(spec, "gear_mass").items()
    }


def read_gear_tilting_moment(spec) -> dict[str, float]:
    """[gear_tilting_moment]: gear id or fnmatch pattern -> its output bearing's permissible
    tilting moment [N*m], for gearheads whose rows give none (a strain-wave unit's cross roller
    bearing: its maker's table per size)."""
    return {
        str(key): number(v, f"gear_tilting_moment.{key}", positive=True)
        for key, v in table(spec, "gear_tilting_moment").items()
    }


def with_gear_settings(
    catalog: Catalog, efficiency: dict[str, float], mass_kg: dict[str, float],
    efficiency_back: dict[str, float] | None = None,
    tilting_moment: dict[str, float] | None = None,
) -> Catalog:  # fmt: skip
    """The catalogue with the efficiencies, masses and bearing ratings a task's
    [gear_efficiency], [gear_mass], [gear_efficiency_back] and [gear_tilting_moment] set (for
    the gearheads whose rows leave them to the task)."""
    try:
        out = catalog.with_gear_values("efficiency", efficiency, "gear_efficiency")
        out = out.with_gear_values("efficiency_back", efficiency_back or {},
                                   "gear_efficiency_back")  # fmt: skip
        out = out.with_gear_values("max_tilting_moment_Nm", tilting_moment or {},
                                   "gear_tilting_moment")  # fmt: skip
        return out.with_gear_values("mass_g", mass_kg, "gear_mass", scale=1e3)
    except MotorselError as e:
        raise TaskError(str(e)) from None


def catalog_for(task, catalog: Catalog) -> Catalog:
    """The catalogue as a task (a `Task` or a `GraspTask`) sees it: with the efficiencies and
    masses its [gear_efficiency] and [gear_mass] set."""
    back = getattr(task, "gear_efficiency_back", {})  # (arms only: a hand has no motion)
    tilt = getattr(task, "gear_tilting_moment", {})
    if not task.gear_efficiency and not task.gear_mass and not back and not tilt:
        return catalog
    try:
        return with_gear_settings(catalog, task.gear_efficiency, task.gear_mass, back, tilt)
    except TaskError as e:
        raise TaskError(f"{task.path}: {e}") from None


def _inside_hull(env: Envelope, points) -> int | None:
    """The first given point strictly inside the envelope (its convex hull with the origin and
    the axes' projections), not on its outline, or None."""
    import numpy as np

    scale = max(float(np.abs(points).max()), 1e-12)
    slack = env.b[None, :] - np.asarray(points, float) @ env.A.T  # (P, edges), >= 0 inside
    interior = np.flatnonzero(slack.min(axis=1) > 1e-9 * scale)
    return int(interior[0]) if len(interior) else None
