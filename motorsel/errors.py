"""One exception tree for everything motorsel reports to a user.

Every message is meant to be read by an engineer: it names the file, row, column, key or value at
fault and says what was expected. The CLI prints the message on one line and exits with code 2.
"""

from __future__ import annotations

import math
import sys


def shown(value) -> str:
    """A value as an error message quotes it: its repr, cut to 60 characters."""
    s = repr(value)
    return s if len(s) <= 60 else s[:57] + "..."


def required(data, key: str, where: str, types=None):
    """`data[key]`, or a MotorselError naming `where` when data is no table or lacks the key, or
    (with `types`) when the value is not of those types (a boolean is no number)."""
    if not isinstance(data, dict) or key not in data:
        raise MotorselError(f"{where}: missing key {key!r}")
    value = data[key]
    if types is None:
        return value
    kinds = types if isinstance(types, tuple) else (types,)
    if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
        names = " or ".join("null" if t is type(None) else t.__name__ for t in kinds)
        raise MotorselError(f"{where}.{key}: got {shown(value)}, expected {names}")
    if isinstance(value, float) and not math.isfinite(value):
        raise MotorselError(f"{where}.{key}: got {shown(value)}, expected a finite number")
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > _FLOAT_MAX:
        raise MotorselError(
            f"{where}.{key}: an integer of {len(str(abs(value)))} digits, expected a number "
            "within the range of floating point (about 1.8e308)"
        )
    return value


_FLOAT_MAX = sys.float_info.max


class MotorselError(Exception):
    """Base of every error motorsel raises on bad input."""


class CatalogError(MotorselError):
    """A catalogue file is malformed or contradicts itself.

    `problems` holds every problem found, one line each, as `FILE:ROW:COLUMN: message`.
    """

    def __init__(self, problems: list[str] | str):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        super().__init__("\n".join(self.problems))


class UnknownPart(MotorselError):
    """A part id that is not in the catalogue; lists the closest known ids."""

    def __init__(self, part_id: str, known: list[str], what: str = "part", why: str = ""):
        self.part_id = part_id
        self.known = [k for k in known if k != part_id]  # never "did you mean" the same id
        hint = f"; did you mean {', '.join(self.known)}?" if self.known else ""
        if why:  # the id is in the catalogue, as another kind of part
            super().__init__(f"{part_id!r} is no {what} id: {why}")
        else:
            super().__init__(f"unknown {what} id {part_id!r}{hint}")


class IncompatibleParts(MotorselError):
    """A gearhead that does not mount on the motor it was paired with."""


class ProjectionError(MotorselError):
    """A polytope projection that could not be made (an internal failure, reported)."""


class UnboundedProjection(ProjectionError):
    """The projected set is unbounded (a result: e.g. a force polytope with a free direction)."""


class EmptyProjection(ProjectionError):
    """The set to project is empty (a result: e.g. no force the joints can hold)."""


class EnvelopeError(MotorselError):
    """A drive's torque-speed envelope cannot be built from the data given."""


class TaskError(MotorselError):
    """A task file (robot, task, drives, targets) is malformed or names something unknown."""


class InfeasibleError(MotorselError):
    """No drive set meets the task's targets; the message says which target fails where."""


class OutputError(MotorselError):
    """An output path that motorsel may not write: it exists (and --force was not given), holds
    files motorsel did not write, or is a link, a directory or a special file."""


class Interrupt:
    """A Ctrl-C the run has seen (`seen`, set by the command's SIGINT handler), also where
    Python swallowed its KeyboardInterrupt (in a weakref callback): outputs are then not
    swapped in (`fileio`), so the previous ones stay as they were."""

    seen = False
