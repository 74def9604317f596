"""[drive_extras]: what a drive weighs beyond its motor and gearhead (housing, bearings,
encoder, brake, a frameless motor's stator carrier), per joint or joint-name pattern:

    [drive_extras]
    "*" = 0.05                                   # kg at every joint
    shoulder_lift_joint = { mass_kg = 0.45, what = "housing, cross-roller bearing, encoder" }

The extra counts in the drive's mass wherever that does (the objective, the total, the
loads on the joints before it where the task counts the drives' masses); a joint matched by
several keys takes the sum. Its inertia is not modelled (the extra sits at the joint with
the drive's mass)."""

from __future__ import annotations

import fnmatch

from ..errors import TaskError
from .schema import check_keys, number, table


def read_drive_extras(spec, joints: list[str]) -> dict[str, tuple[float, str]]:
    """Per joint: (extra mass [kg], what it is) where [drive_extras] gives one."""
    if spec is None:
        return {}
    t = table(spec, "drive_extras")
    out: dict[str, tuple[float, list[str]]] = {}
    for key, v in t.items():
        where = f"drive_extras.{key}"
        if isinstance(v, dict):
            check_keys(v, {"mass_kg", "what"}, where)
            kg = number(v.get("mass_kg"), f"{where}.mass_kg", minimum=0.0)
            what = str(v.get("what") or "extras")
        else:
            kg, what = number(v, where, minimum=0.0), "extras"
        if kg > 1000:
            raise TaskError(f"{where}: got {kg:g} kg, expected at most 1000 kg")
        hit = [j for j in joints if fnmatch.fnmatchcase(j, str(key))]
        if not hit:
            raise TaskError(
                f"{where}: matches no actuated joint, expected a joint name or a pattern over "
                f"{', '.join(joints)}"
            )
        for j in hit:
            kg0, whats = out.get(j, (0.0, []))
            out[j] = (kg0 + kg, [*whats, what])
    return {j: (kg, ", ".join(w)) for j, (kg, w) in out.items()}
