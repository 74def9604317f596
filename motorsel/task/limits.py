"""Limits on the work one run may take, all in one place: a task (or a catalogue) that would need
more is refused before any of that work starts, with the count it would take and the setting that
raises the limit. They catch typing slips (an acceleration limit of 1e-9 rad/s^2, a sample step
of 1e-7 s, a `*,*` compatibility row) that would otherwise run for minutes or fill the memory.

A task file raises a limit in its `[limits]` table (`motion_samples = 1_000_000`); the catalogue's
limit on compatible pairs, read before any task, by the environment variable
`MOTORSEL_MAX_PAIRS`. docs/task-files.md lists them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass

from ..errors import MotorselError, TaskError, shown

# name in [limits] -> (default, what is counted: the noun of the message)
TASK_LIMITS: dict[str, tuple[int, str]] = {
    "motion_samples": (200_000, "samples per motion"),  # a cycle's legs together
    "configurations": (100_000, "configurations"),  # or tip-path points, lift steps
    "refs_vertices": (10_000, "vertices"),  # of a REFS, an RVS, an RVDS
}

PAIRS_VARIABLE = "MOTORSEL_MAX_PAIRS"
PAIRS_DEFAULT = 1_000_000  # the shipped catalogues give 85,454 pairs

# the shortest time step of a motion: at least this, and at least MIN_STEP_SHARE of its length
MIN_STEP_S = 1e-6
MIN_STEP_SHARE = 1e-9


@dataclass(frozen=True)
class Limits:
    """The task's limits (the defaults where [limits] does not set them)."""

    motion_samples: int = TASK_LIMITS["motion_samples"][0]
    configurations: int = TASK_LIMITS["configurations"][0]
    refs_vertices: int = TASK_LIMITS["refs_vertices"][0]

    def check(self, name: str, count: float, where: str, why: str = "") -> None:
        """Refuse `count` where it is above the limit `name`; `where` starts the message, `why`
        (where given) says where the count comes from."""
        limit = getattr(self, name)
        if count > limit:
            noun = TASK_LIMITS[name][1]
            raise TaskError(
                f"{where}: {_count(count)} {noun}{f' ({why})' if why else ''}, more than the "
                f"limit of {limit:,}; raise it with [limits] {name} = {_more(count)} if you "
                "mean it"
            )


DEFAULT = Limits()


def read_limits(data) -> Limits:
    """The `[limits]` table of a task file (every key a whole number >= 1)."""
    if data is None:
        return DEFAULT
    if not isinstance(data, Mapping):
        raise TaskError(f"limits: got {shown(data)}, expected a table ([limits])")
    values = {}
    for k, v in data.items():
        if k not in TASK_LIMITS:
            raise TaskError(
                f"limits.{k}: unknown key, expected one of {', '.join(sorted(TASK_LIMITS))}"
            )
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise TaskError(f"limits.{k}: got {shown(v)}, expected a whole number >= 1")
        values[k] = v
    return Limits(**values)


def max_pairs() -> int:
    """The catalogue's limit on compatible motor + gearhead pairs (`MOTORSEL_MAX_PAIRS`)."""
    text = os.environ.get(PAIRS_VARIABLE, "").strip()
    if not text:
        return PAIRS_DEFAULT
    try:
        value = int(text.replace(",", ""))
    except ValueError:
        value = 0
    if value < 1:
        raise MotorselError(f"{PAIRS_VARIABLE}={text!r}: expected a whole number >= 1")
    return value


def pairs_problem(where: str, count: int, what: str) -> str | None:
    """The problem line for `count` pairs (of `what`) above the catalogue's limit, or None."""
    limit = max_pairs()
    if count <= limit:
        return None
    return (
        f"{where}: {what} give {count:,} compatible pairs, more than the limit of {limit:,} "
        f"(a search builds a candidate of every pair); narrow the rule, or raise the limit "
        f"with the environment variable {PAIRS_VARIABLE}={_more(count).replace('_', '')} "
        "if you mean it"
    )


def _count(count: float) -> str:
    """A count as a message gives it: 1,234,567 (rounded up), or 2.4e+152 where that is long."""
    return f"{math.ceil(count):,}" if count < 1e15 else f"{count:.2g}"


def _more(count: float) -> str:
    """A round number at least `count`, to suggest as the raised limit (N where absurd)."""
    if not count < 1e15:
        return "N"
    count = math.ceil(count)
    if count < 10:
        return str(count)
    step = 10 ** int(math.log10(count))
    return f"{-(-count // step) * step:_}"
