"""Task files (TOML): robot, task, drives, targets, search settings. Parsed into a `Task`, every
key checked; docs/task-files.md describes every key. Errors name the key and the problem, in one
line. One module per section; `schema` holds the validators they share."""

from .drives import JointDrive, load_joint_drive
from .robot_section import load_robot
from .schema import check_keys, matrix, number, read_toml, vector
from .search_settings import JointFilter, search_settings
from .targets import Targets, parse_targets, targets_dict
from .task import PLANAR_SPACES, SPACES, Task, load_task

__all__ = [
    "PLANAR_SPACES",
    "SPACES",
    "JointDrive",
    "JointFilter",
    "Targets",
    "Task",
    "check_keys",
    "load_joint_drive",
    "load_robot",
    "load_task",
    "matrix",
    "number",
    "parse_targets",
    "read_toml",
    "search_settings",
    "targets_dict",
    "vector",
]
