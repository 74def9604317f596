"""The [robot] section: a URDF, an example-robot-data robot or a planar chain."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import TaskError
from ..robot import Robot, example_robot_path
from .schema import check_keys, number, string, strings, table, vector

_ROBOT_KEYS = {
    "urdf",
    "example_robot_data",
    "planar",
    "tip",
    "joints",
    "fixed",
    "gravity",
    "drive_masses",
    "link_scale",
    "link_mass_kg",
}


_PLANAR_KEYS = {"lengths_m", "masses_kg", "com_fraction"}
MAX_LENGTH_M = 1e3  # a planar chain's links: beyond these no robot (and the inertias overflow)
MAX_MASS_KG = 1e6


def load_robot(data: dict, base: Path) -> Robot:
    rob = data.get("robot")
    if rob is None:
        raise TaskError("robot: missing table [robot]")
    rob = table(rob, "robot")
    check_keys(rob, _ROBOT_KEYS, "robot")
    sources = [k for k in ("urdf", "example_robot_data", "planar") if k in rob]
    if len(sources) != 1:
        raise TaskError(
            "robot: give exactly one of urdf, example_robot_data or [robot.planar]"
            + (f" (got {', '.join(sources)})" if sources else "")
        )
    gravity = rob.get("gravity")
    if gravity is not None:
        gravity = vector(gravity, "robot.gravity")
    joints = strings(rob["joints"], "robot.joints") if "joints" in rob else None
    scale = {j: number(v, f"robot.link_scale.{j}", positive=True)
             for j, v in table(rob.get("link_scale", {}), "robot.link_scale").items()}  # fmt: skip
    masses = {}
    for j, v in table(rob.get("link_mass_kg", {}), "robot.link_mass_kg").items():
        masses[j] = number(v, f"robot.link_mass_kg.{j}", minimum=0.0, maximum=MAX_MASS_KG)
    if "planar" in rob:
        if masses:
            raise TaskError("robot.link_mass_kg: a planar chain's masses are "
                            "robot.planar.masses_kg; change (or vary) those")  # fmt: skip
        if scale:
            raise TaskError("robot.link_scale: a planar chain's links are robot.planar.lengths_m; "
                            "change (or vary) those")  # fmt: skip
        pl = table(rob["planar"], "robot.planar")
        check_keys(pl, _PLANAR_KEYS, "robot.planar")
        for k in ("lengths_m", "masses_kg"):
            if k not in pl:
                raise TaskError(f"robot.planar.{k}: missing")
        if "tip" in rob and rob["tip"] != "tip":
            raise TaskError(f"robot.tip: {rob['tip']!r}: a planar chain's tip frame is 'tip'")
        if "fixed" in rob:
            raise TaskError("robot.fixed: a planar chain has no joints to fix; leave a link out")
        lengths = vector(pl["lengths_m"], "robot.planar.lengths_m")
        masses = vector(pl["masses_kg"], "robot.planar.masses_kg")
        for key, v, most, unit in (
            ("lengths_m", lengths, MAX_LENGTH_M, "m"),
            ("masses_kg", masses, MAX_MASS_KG, "kg"),
        ):
            if v.size and np.max(np.abs(v)) > most:
                raise TaskError(
                    f"robot.planar.{key}: {np.max(np.abs(v)):g} {unit}, expected at most "
                    f"{most:g} {unit} (a robot's link)"
                )
        robot = Robot.planar_chain(
            lengths,
            masses,
            vector(pl["com_fraction"], "robot.planar.com_fraction")
            if "com_fraction" in pl
            else None,
            gravity,
        )
        if joints is not None:
            robot = Robot(
                robot.model, robot.tip, joints, {}, robot.gravity, planar=True, source=robot.source
            )
        return robot
    if "tip" not in rob:
        raise TaskError("robot.tip: missing, expected the name of the tip frame")
    tip = string(rob["tip"], "robot.tip")
    fixed = {}
    for j, v in table(rob.get("fixed", {}), "robot.fixed").items():
        fixed[j] = number(v, f"robot.fixed.{j}")
    if "urdf" in rob:
        path = base / string(rob["urdf"], "robot.urdf")
    else:
        path = example_robot_path(string(rob["example_robot_data"], "robot.example_robot_data"))
    return Robot.from_urdf(path, tip=tip, joints=joints, fixed=fixed, gravity=gravity,
                           link_scale=scale, link_mass_kg=masses)  # fmt: skip
