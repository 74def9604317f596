"""The record of a search or an evaluation: one JSON-ready dict with everything a report shows.

The reports (report/html.py, report/excel.py) render this record alone, so a saved
``result.json`` re-renders with ``motorsel report`` without the catalogue or the robot model.
"""

from __future__ import annotations

import datetime as _dt
import importlib.metadata
import itertools
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from .catalog import Catalog
from .configuration import prepare
from .envelope import MODES, Drive, drive_from_id
from .errors import EnvelopeError
from .evaluate import evaluate
from .evaluation import Evaluation
from .record import RECORD_VERSION
from .search.result import SearchResult
from .task import JointDrive, Task, catalog_for
from .units import ROUND_OFF
from .version import __version__

ALTERNATIVES_SHOWN = 3


def stamp(record: dict) -> dict:
    """The header every record carries, arm or hand: the versions it was made with, when, and
    the record format's version (which `record.migrate` reads)."""
    record["versions"] = _versions()
    record["generated_at"] = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    record["record_version"] = RECORD_VERSION
    return record


def _versions() -> dict:
    out = {"motorsel": __version__}
    for pkg in ("numpy", "scipy", "highspy", "pin", "matplotlib", "jinja2", "openpyxl"):
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def _matrix_list(a):
    return None if a is None else np.asarray(a).tolist()


def robot_name(source: str, task_file: str | Path | None = None) -> str:
    """A robot's source as a reader recognises it: example-robot-data's package path instead of
    the installed location, a URDF path relative to the task file's directory (as the task
    names it) or else to the working directory, where it lies below."""
    marker = "example-robot-data/robots/"
    if marker in source:
        return "example-robot-data " + source.split(marker, 1)[1]
    bases = ([Path(task_file).parent] if task_file else []) + [Path.cwd()]
    for base in bases:
        try:
            return Path(source).resolve().relative_to(base.resolve()).as_posix()
        except (ValueError, OSError):
            continue
    return source


def task_summary(task: Task) -> dict:
    """The task in numbers (and a sentence), for the report's first section."""
    r = task.robot
    n_cfg = len(task.configurations)
    words = (
        f"{r.n}-joint robot ({robot_name(r.source, task.path)}"
        + "".join(f"; the link {j} moves x{s:g} as long" for j, s in r.link_scale.items())
        + "".join(f"; the link {j} moves weighs {m:g} kg (set in the task)"
                  for j, m in r.link_mass_kg.items())
        + f"), tip frame '{r.tip}', judged in "
        f"{'/'.join(task.space)} at {n_cfg} configurations"
        + (" given as tip positions" if task.tip_path is not None else "")
        + f", payload {task.payload_kg:g} kg"
        + (
            ", with required external forces"
            if task.refs_vertices is not None or task.refs_generators is not None
            else ""
        )
        + (", with required velocities" if task.has_rvs else "")
        + ("; drives' own masses included" if task.drive_masses else "; drives' masses not added")
        + "."
    )
    return {
        "file": str(task.path),
        "description": words,
        "robot": r.source,
        "robot_name": robot_name(r.source, task.path),
        **({"link_scale": dict(r.link_scale)} if r.link_scale else {}),
        **({"link_mass_kg": dict(r.link_mass_kg)} if r.link_mass_kg else {}),
        "speed_unit": task.speed_unit,
        "tip": r.tip,
        "joints": list(r.joints),
        "space": list(task.space),
        "gravity_m_s2": np.asarray(r.gravity).tolist(),
        "payload_kg": task.payload_kg,
        "drive_masses": task.drive_masses,
        "torque_margin": task.torque_margin,
        "configurations": task.configurations.tolist(),
        "tip_positions_m": [r.tip_position(q).tolist() for q in task.configurations],
        "motion_times_s": [
            None if task.sample_index(i) is None else float(task.sample_times[task.sample_index(i)])
            for i in range(len(task.configurations))
        ],
        "tip_path": _matrix_list(task.tip_path),
        "refs_vertices_N": _matrix_list(task.refs_vertices),
        "refs_generators_N": _matrix_list(task.refs_generators),
        "rvs_vertices_m_s": _matrix_list(task.rvs_vertices),
        "rvs_generators_m_s": _matrix_list(task.rvs_generators),
        **task.settings_given(),
    }


def _drive_record(jd: JointDrive, operating: list[tuple[float, float]]) -> dict:
    """A joint's drive: parts with datasheet values and sources, envelopes, operating points."""
    drive: Drive | None = jd.drive
    envs, line = {}, None
    if drive is not None:
        for mode in MODES:
            try:
                e = drive.envelope(mode, voltage_V=jd.voltage_V)
            except EnvelopeError:
                continue
            envs[mode] = e.vertices.tolist()
            if mode == "line":
                line = {
                    k: e.limits[k] for k in ("no_load_speed_rad_s", "stall_torque_Nm", "voltage_V")
                }
    else:
        envs["given"] = jd.envelope.vertices.tolist()
    parts = [p.summary(datasheet=True) for p in drive.parts] if drive is not None else []
    return {
        "joint": jd.joint,
        "drive": jd.drive_id,
        "mode": jd.mode,
        "voltage_V": jd.voltage_V,
        "mass_kg": jd.mass_kg,
        "max_torque_Nm": jd.envelope.max_torque,
        "max_speed_rad_s": jd.envelope.max_speed,
        "envelope_used": jd.envelope.vertices.tolist(),
        "envelope_notes": list(jd.envelope.notes),
        "envelopes": envs,
        "speed_torque_line": line,
        "parts": parts,
        "operating_points": [[float(t), float(w)] for t, w in operating],
    }


def _views(task: Task, result: dict, picks: list[int]) -> list[dict]:
    """TVMP polygons at chosen configurations (2-D; projections of 3-D and higher) beside the
    classic ellipse's shadow on the same plane."""
    views = []
    for k in picks:
        cfg = prepare(task, k)
        c = result["configurations"][k]
        MJ = cfg.velocity.MJ
        dim = MJ.shape[0]
        verts = (
            cfg.velocity.vertices(c["speed_usable_rad_s"]) if c["feasible"] else np.zeros((1, dim))
        )
        comps = (
            list(task.space)
            if task.M[k].shape[0] == len(task.space)
            and np.allclose(task.M[k], np.eye(len(task.space)))
            else [f"w{i + 1}" for i in range(dim)]
        )
        planes = [(0, 1)] if dim == 2 else list(itertools.combinations(range(min(dim, 3)), 2))
        if dim == 1:
            planes = [(0, 0)]
        for a, b in planes:
            P = np.zeros((2, dim))
            P[0, a] = 1
            P[1, b] = 1 if a != b else 0
            pts = verts @ P.T
            poly = _hull2(pts)
            U, s, _ = np.linalg.svd(P @ MJ, full_matrices=False)
            axes = (U * s).T  # 2 x 2 (one joint: 1 x 2, its shadow a segment, padded)
            axes = np.vstack([axes, np.zeros((2 - len(axes), 2))]) if len(axes) < 2 else axes
            views.append(
                {
                    "configuration": k,
                    "plane": [comps[a], comps[b]],
                    "polygon": poly.tolist(),
                    "ellipse_axes": axes.tolist(),
                    "flat": bool(c["velocity"].get("dimension", dim) < dim),
                }
            )
    return views


def _hull2(pts: np.ndarray) -> np.ndarray:
    from .errors import MotorselError
    from .projection import convex_hull

    pts = np.unique(np.round(pts, 12), axis=0)
    if len(pts) < 3:
        return pts
    flat = np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-12 * max(1.0, np.abs(pts).max()))
    try:
        if flat < 2:
            raise ValueError("collinear")
        return pts[convex_hull(pts, "a polygon to draw").vertices]
    except (ValueError, MotorselError):  # collinear: keep the extreme points of the segment
        d = pts - pts.mean(axis=0)
        direction = np.linalg.svd(d)[2][0]
        proj = d @ direction
        return pts[[int(np.argmin(proj)), int(np.argmax(proj))]]


def _pick_configurations(result: dict) -> list[int]:
    cfgs = result["configurations"]
    n = len(cfgs)
    iso = [c["velocity"]["isotropic"] for c in cfgs]
    picks = [0, n // 2, n - 1, int(np.argmin(iso))]
    return sorted(set(picks))


def _alternative(
    task: Task,
    drives: dict[str, JointDrive],
    rank: int | None,
    label: str,
    result: Evaluation | None = None,
    force: bool = True,
) -> dict:
    """One set of drives evaluated along the task (`result`: its evaluation, where done already;
    `force = False`: without the force polytope)."""
    t = replace(task, drives=drives)
    res = (result if result is not None else evaluate(t, force=force)).to_dict()
    joints = task.robot.joints
    ops = {
        j: [(c["torque_required_Nm"][i], c["speed_usable_rad_s"][i]) for c in res["configurations"]]
        for i, j in enumerate(joints)
    }
    records = [_drive_record(drives[j], ops[j]) for j in joints]
    mo = res.get("motion")
    if mo:  # the cycle's operating points, drawn over the envelope
        tau = np.abs(np.asarray(mo["torque_Nm"], float))
        speed = np.abs(np.asarray(mo["speed_rad_s"], float))
        for i, d in enumerate(records):
            d["motion_points"] = np.c_[tau[:, i], speed[:, i]].tolist()
    for d in records:  # how much of each drive the task uses, over the configurations
        need = max((t for t, _ in d["operating_points"]), default=0.0)
        d["torque_required_max_Nm"] = need
        d["torque_utilisation"] = need / d["max_torque_Nm"] if d["max_torque_Nm"] > 0 else None
        d["speed_usable_min_rad_s"] = min((w for _, w in d["operating_points"]), default=None)
    return {
        "rank": rank,
        "label": label,
        "total_mass_kg": float(sum(d.mass_kg for d in drives.values())),
        "drives": records,
        "order": _order_list(drives, joints),
        "motion": res.get("motion"),
        "load_cases": res.get("load_cases", []),
        "configurations": res["configurations"],
        "_task": t,
        "_result": res,
    }


def _order_list(drives: dict[str, JointDrive], joints) -> dict:
    """What to order for one drive set: every part with its quantity and the joints it goes
    to, and per joint the supply voltage and controller current limit the envelope assumed."""
    parts: dict[str, dict] = {}
    supply = []
    for j in joints:
        jd = drives[j]
        d = jd.drive
        if d is None:
            supply.append({"joint": j, "voltage_V": None, "current_limit_A": None})
            continue
        for p in d.parts:
            e = parts.setdefault(
                p.id,
                {
                    "id": p.id,
                    "kind": p.kind,
                    "manufacturer": p.manufacturer,
                    "series": p.values.get("series"),
                    "part_number": p.values.get("part_number"),
                    "quantity": 0,
                    "joints": [],
                },
            )
            e["quantity"] += 1
            e["joints"].append(j)
        volts = jd.voltage_V
        if volts is None and d.motor is not None:
            volts = d.motor.voltage_V
        elif volts is None and d.actuator is not None:
            volts = d.actuator.si("nominal_voltage_V")
        supply.append(
            {
                "joint": j,
                "voltage_V": volts,
                "voltage_is_nominal": jd.voltage_V is None,
                "current_limit_A": jd.current_limit_A,
            }
        )
    return {"parts": list(parts.values()), "supply": supply}


def _closest_limits(alt: dict, margin: float = 0.0) -> dict[str, dict]:
    """Per joint of an evaluated alternative, the check its drive comes closest to (or fails
    by most): the largest share of its limit among the checks made, from the torque held at
    the configurations (against the maximum less the torque `margin`, as searched), the
    motion's checks and the load cases'. {joint: {check, value, limit, unit, used}}; `used` =
    value / limit, for a value that must reach its limit (a life: `checks.AT_LEAST`) limit /
    value (above 1: failed)."""
    from .checks import AT_LEAST

    out: dict[str, dict] = {}

    def offer(j: str, check: str, value, limit, unit: str) -> None:
        number = (int, float)
        if not (isinstance(value, number) and isinstance(limit, number)):
            return  # (a record read back may hold anything here: not a check made)
        if isinstance(value, bool) or not limit > 0 or not math.isfinite(value):
            return
        if abs(value) <= ROUND_OFF * limit:
            value = 0.0  # a torque of round-off size is none (held by an axis gravity misses)
        if check.split(",")[0].endswith(AT_LEAST):  # (the name before ", along ...")
            used = limit / value if value > 0 else math.inf
        else:
            used = abs(value) / limit
        if j not in out or used > out[j]["used"]:
            out[j] = {"check": check, "value": float(value), "limit": float(limit),
                      "unit": unit, "used": float(used)}  # fmt: skip

    keep = 1.0 - margin if isinstance(margin, (int, float)) and 0 <= margin < 1 else 1.0
    for d in alt.get("drives", []):
        top = d.get("max_torque_Nm")
        what = f"torque held at the configurations, against the {d['mode']} maximum"
        if keep < 1:
            what += f" less the {100 * (1 - keep):.0f} % torque margin"
        offer(d["joint"], what, d.get("torque_required_max_Nm"),
              keep * top if isinstance(top, (int, float)) else None, "N*m")  # fmt: skip
    sources = [("along the motion", (alt.get("motion") or {}).get("joints", {}))]
    sources += [(c.get("description", "load case"), c.get("joints", {}))
                for c in alt.get("load_cases") or []]  # fmt: skip
    for where, joints in sources:
        for j, m in joints.items():
            for c in m.get("checks") or []:
                if c.get("status") in ("met", "failed") and c.get("unit") != "points":
                    check = str(c["check"])
                    head, _, rest = check.partition(": ")
                    if rest and where.startswith(head):  # a load case's name said once
                        check = rest
                    offer(j, f"{check}, {where}", c.get("value"), c.get("limit"),
                          c.get("unit", ""))  # fmt: skip
    return out


def _not_checked(alt: dict) -> dict[str, list[str]]:
    """Per joint of an evaluated alternative, the checks that could not be made (a datum the
    row or the task lacks), by name, along the motion and in the load cases: what the answer's
    closest limit does not cover."""
    out: dict[str, list[str]] = {}
    sources = [("", (alt.get("motion") or {}).get("joints", {}))]
    sources += [(f"{c.get('name')}: ", c.get("joints", {})) for c in alt.get("load_cases") or []]
    for prefix, joints in sources:  # a load case's check by its name alone: each named once
        for j, m in joints.items():
            for c in m.get("checks") or []:
                name = str(c.get("check")).removeprefix(prefix)
                if c.get("status") == "not checked" and name not in out.get(j, []):
                    out.setdefault(j, []).append(name)
    return out


def answer(record: dict) -> dict | None:
    """The answer of a search record, first in every output: rank 1's total mass and parts to
    order, and what decided it: per joint the limit its drive comes closest to
    (`_closest_limits`) and the checks that could not be made (`_not_checked`), and each
    target's margin (the least value over the task against
    the target). None where nothing was found."""
    if record.get("kind") != "search" or not record.get("ranking"):
        return None
    first = record["ranking"][0]
    alts = record.get("alternatives") or []
    targets = (record.get("task") or {}).get("targets") or {}
    margins = []
    speed_unit = (record.get("task") or {}).get("speed_unit", "m/s")
    for key, least, unit, label in (
        ("velocity_isotropic", "min_velocity_isotropic", speed_unit, "isotropic tip speed"),
        ("force_isotropic", "min_force_isotropic", "N", "isotropic tip force"),
    ):
        need, got = targets.get(key), first.get(least)
        if isinstance(need, (int, float)) and need and isinstance(got, (int, float)):
            margins.append({"target": key, "label": label, "required": float(need),
                            "least": float(got), "unit": unit,
                            "ratio": float(got) / float(need)})  # fmt: skip
    return {
        "rank": 1,
        "total_mass_kg": first["total_mass_kg"],
        "optimal": bool(record.get("optimal")),
        "drives": {j: d["drive"] for j, d in first["drives"].items()},
        "closest_limits": _closest_limits(
            alts[0], (record.get("task") or {}).get("torque_margin") or 0.0
        )
        if alts
        else {},
        "not_checked": _not_checked(alts[0]) if alts else {},
        "targets": margins,
    }


def _finish(record: dict, alternatives: list[dict], task: Task) -> dict:
    if alternatives:
        first = alternatives[0]
        record["views"] = _views(
            first["_task"], first["_result"], _pick_configurations(first["_result"])
        )
    else:
        record["views"] = []
    for a in alternatives:
        a.pop("_task")
        a.pop("_result")
    record["alternatives"] = alternatives
    stamp(record)
    if record.get("kind") == "search":
        record["answer"] = answer(record)
    return record


def evaluation_record(task: Task, result: Evaluation | None = None) -> dict:
    """The record of `motorsel evaluate`: the given drives along the task (`result`: the
    evaluation already made, so that it is not made twice)."""
    alt = _alternative(task, task.drives, None, "given drives", result)
    record = {
        "kind": "evaluation",
        "task": task_summary(task),
        "ranking": [],
        "rejected": {},
        "diagnosis": [],
        "settings": {},
        "stats": {},
        "optimal": None,
        "feasible": all(c["feasible"] for c in alt["configurations"]),
    }
    return _finish(record, [alt], task)


def _ranked_alternative(task: Task, catalog: Catalog, result: SearchResult, entry,
                        force: bool = True) -> dict:  # fmt: skip
    """A ranked set evaluated in full, its drives as the search judged them (mode, voltage,
    current limits, [drive_extras]); `catalog` with the task's gear settings applied."""
    filters = result.settings["joints"]
    drives = {}
    for j in task.robot.joints:
        f = filters[j]
        d = drive_from_id(catalog, entry.drives[j].drive)
        env = d.envelope(f["mode"], voltage_V=f["voltage_V"], current_limit_A=f["current_limit_A"])
        extra = (task.drive_extras.get(j) or (0.0, ""))[0]  # [drive_extras], as searched
        drives[j] = JointDrive(
            j, env, d.mass_kg + extra, d.id, f["mode"], f["voltage_V"], d,
            f["current_limit_A"], f.get("continuous_current_A"),
        )  # fmt: skip
    return _alternative(task, drives, entry.rank, f"rank {entry.rank}", force=force)


def search_record(task: Task, catalog: Catalog, result: SearchResult) -> dict:
    """The record of `motorsel search`: the ranking, and the best few evaluated in full."""
    record = {**result.to_dict(), "kind": "search", "task": task_summary(task)}
    catalog = catalog_for(task, catalog)  # with the task's [gear_efficiency] and [gear_mass]
    alts = [_ranked_alternative(task, catalog, result, entry)
            for entry in result.ranking[:ALTERNATIVES_SHOWN]]  # fmt: skip
    return _finish(record, alts, task)


def search_answer(task: Task, catalog: Catalog, result: SearchResult) -> dict | None:
    """`answer` of a search result, rank 1 alone evaluated (for the CLI's text)."""
    if not result.ranking:
        return None
    alt = _ranked_alternative(task, catalog_for(task, catalog), result, result.ranking[0],
                              force=False)  # (the answer needs the drives' checks alone)
    alt.pop("_task")
    alt.pop("_result")
    record = {**result.to_dict(), "kind": "search", "task": task_summary(task),
              "alternatives": [alt]}  # fmt: skip
    return answer(record)
