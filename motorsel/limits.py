"""Limits on the work one run may take, all in one place: a task (or a catalogue) that would need
more is refused before any of that work starts, with the count it would take and the setting that
raises the limit. They catch typing slips (an acceleration limit of 1e-9 rad/s^2, a sample step
of 1e-7 s, a `*,*` compatibility row) that would otherwise run for minutes or fill the memory.

A task file raises a limit in its `[limits]` table (`motion_samples = 1_000_000`); the catalogue's
limit on compatible pairs, read before any task, by the environment variable
`MOTORSEL_MAX_PAIRS`; the limit on support LPs of one exact projection by
`MOTORSEL_MAX_HULL_LPS`. docs/task-files.md lists them.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass

from .errors import MotorselError, TaskError, shown

# name in [limits] -> (default, what is counted: the noun of the message)
TASK_LIMITS: dict[str, tuple[int, str]] = {
    "motion_samples": (200_000, "samples per motion"),  # a cycle's legs together
    "configurations": (100_000, "configurations"),  # or tip-path points, lift steps
    "refs_vertices": (10_000, "vertices"),  # of a REFS, an RVS, an RVDS
    # a redundant arm's force polytope with an RVS, projected exactly by LPs at each
    # configuration (a UR5's 3-D about 0.02 s, a Panda's 6-D 0.3 to 0.6 s): per run, all the
    # drive sets evaluated (a search report's three) together
    "force_projections": (1_000, "exact force-polytope projections"),
    # the motion samples a search checks every candidate drive at (each joint's ~80k candidates
    # at every sample: 2,000 samples of the UR5 example take about 40 s; a search with the drives'
    # masses in the motion keeps about 1.4 MB a sample); `evaluate` is not bound by it
    "search_samples": (2_000, "motion samples for a search"),
}

PAIRS_VARIABLE = "MOTORSEL_MAX_PAIRS"
PAIRS_DEFAULT = 1_000_000  # the shipped catalogues give 85,454 pairs

# the support LPs of one exact projection (projection.project_support: a redundant arm's force
# polytope, a grasp's TVMP): a Panda's 6-D force polytope takes 110 to 300, Case 1's TVMP about
# 400; an iterative hull that LP round-off makes grow without end would take millions (and
# tens of GB) before its round limit. Checked before each round's LPs.
HULL_LPS_VARIABLE = "MOTORSEL_MAX_HULL_LPS"
HULL_LPS_DEFAULT = 50_000

# a drive's supply voltage and current limit: beyond these no robot drive (and the envelope's
# speed-torque line would run to numbers no check can hold)
MAX_VOLTAGE_V = 1e4
MAX_CURRENT_A = 1e4

# the shortest time step of a motion: at least this, and at least MIN_STEP_SHARE of its length
MIN_STEP_S = 1e-6
MIN_STEP_SHARE = 1e-9


@dataclass(frozen=True)
class Limits:
    """The task's limits (the defaults where [limits] does not set them)."""

    motion_samples: int = TASK_LIMITS["motion_samples"][0]
    configurations: int = TASK_LIMITS["configurations"][0]
    refs_vertices: int = TASK_LIMITS["refs_vertices"][0]
    force_projections: int = TASK_LIMITS["force_projections"][0]
    search_samples: int = TASK_LIMITS["search_samples"][0]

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
    return _whole_number_variable(PAIRS_VARIABLE, PAIRS_DEFAULT)


def _whole_number_variable(name: str, default: int) -> int:
    text = os.environ.get(name, "").strip()
    if not text:
        return default
    try:
        value = int(text.replace(",", "").replace("_", ""))
    except ValueError:
        value = 0
    if value < 1:
        raise MotorselError(f"{name}={text!r}: expected a whole number >= 1")
    return value


def check_environment() -> None:
    """Read every limit the environment sets, so that a bad value is refused at the start of a
    run (not only by the run that happens to need it)."""
    max_pairs()
    max_hull_lps()


def max_hull_lps() -> int:
    """The limit on support LPs of one projection (`MOTORSEL_MAX_HULL_LPS`)."""
    return _whole_number_variable(HULL_LPS_VARIABLE, HULL_LPS_DEFAULT)


def hull_lps_problem(count: int, points: int, dim: int) -> str | None:
    """The message for a projection whose next round would bring its LPs to `count`, above the
    limit, or None."""
    limit = max_hull_lps()
    if count <= limit:
        return None
    return (
        f"the exact projection (iterative hull, {points:,} support points in {dim}-D so far) "
        f"would take {count:,} support LPs, more than the limit of {limit:,}: LP round-off on a "
        "badly conditioned polytope makes it grow without end; raise the limit with the "
        f"environment variable {HULL_LPS_VARIABLE}={_more(count).replace('_', '')} if you "
        "mean it"
    )


def pairs_problem(where: str, count: int, what: str, limit: int | None = None) -> str | None:
    """The problem line for `count` pairs (of `what`) above the catalogue's limit (`limit`:
    `max_pairs()` read once by the caller), or None."""
    limit = max_pairs() if limit is None else limit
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
