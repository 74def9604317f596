"""The [robot] section: a URDF, an example-robot-data robot or a planar chain."""

from __future__ import annotations

from pathlib import Path

from ..errors import TaskError
from ..robot import Robot, example_robot_path
from .schema import check_keys, vector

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


def load_robot(data: dict, base: Path) -> Robot:
    rob = data.get("robot")
    if not isinstance(rob, dict):
        raise TaskError("robot: missing table [robot]")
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
    if "planar" in rob:
        pl = rob["planar"]
        check_keys(pl, _PLANAR_KEYS, "robot.planar")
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
