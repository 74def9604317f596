"""Reading a saved result record (`result.json`) back: validated against the schema the reports
need before anything is rendered, its version checked (older ones migrated, newer ones refused).

A record that does not fit gives one line naming the file, the key path and what was expected:
`out/result.json: alternatives[0].drives[1].mass_kg: got 'x', expected a number`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from .checks import FAILED, MET, NOT_CHECKED
from .errors import MotorselError, shown
from .pareto import VARIABLES
from .search.result import SearchResult

RECORD_VERSION = 1  # the version this motorsel writes
MAX_BYTES = 200_000_000  # a result record is a few MB at most

NUM, OPT_NUM, MASS, NONNEG, OPT_NONNEG, STR, OPT_STR, BOOL, OPT_BOOL, ANY = (
    "a number (finite)",
    "a number (finite) or null",
    "a number from 0 to 1e9 (a mass in kg)",
    "a number from 0 to 1e9",
    "a number from 0 to 1e9, or null",
    "a string",
    "a string or null",
    "true or false",
    "true, false or null",
    "anything",
)
_LIST = "a list"
_TABLE = "a table"


def _list_of(item) -> dict:
    return {"__list__": item}


def _map_of(item) -> dict:
    """A table of any keys, each value of this shape."""
    return {"__map__": item}


def _optional(spec) -> dict:
    """A key that may be absent (or null); where present, of this shape."""
    return {"__optional__": spec}


def _one_of(*choices, say: str) -> dict:
    """A value that is one of `choices` (`say`: how the error names them)."""
    return {"__one_of__": choices, "__say__": say}


# what a motion's or a load case's joint says of itself: its verdict and its checks' lines
_VERDICT = _one_of(MET, FAILED, NOT_CHECKED, say="met, failed or not checked")
_CHECK = {"check": STR, "status": STR, "value": _optional(NUM), "limit": _optional(NUM),
          "unit": _optional(STR)}  # fmt: skip
# (both optional: records written before the verdicts, of the same record version, have neither)
_JOINT_CHECKS = {"status": _optional(_VERDICT), "checks": _optional(_list_of(_CHECK))}


_PART = {"id": STR, "kind": STR, "label": STR, "source": STR, "datasheet": {}}
_DRIVE = {
    "joint": STR,
    "drive": OPT_STR,
    "mode": STR,
    "voltage_V": OPT_NUM,
    "mass_kg": MASS,
    "max_torque_Nm": NUM,
    "max_speed_rad_s": NUM,
    "envelope_notes": _list_of(STR),
    "envelopes": {},
    "speed_torque_line": ANY,
    "parts": _list_of(_PART),
    "operating_points": _list_of(_list_of(NUM)),
}
_CONFIGURATION = {
    "feasible": BOOL,
    "infeasible_joints": _LIST,
    "speed_usable_rad_s": _list_of(NUM),
    "tip_position_m": _list_of(NUM),
    "torque_available_Nm": _list_of(NUM),
    "torque_required_Nm": _list_of(NUM),
    "velocity": {"dimension": NUM, "isotropic": OPT_NUM, "peak": OPT_NUM, "volume": OPT_NUM},
    "yoshikawa": {"measure": NUM},
}
SCHEMA = {
    "kind": STR,
    "record_version": NUM,
    "generated_at": STR,
    "versions": {"motorsel": STR},
    "task": {
        "file": STR,
        "description": STR,
        "robot": STR,
        "tip": STR,
        "joints": _list_of(STR),
        "space": _list_of(STR),
        "gravity_m_s2": _list_of(NUM),
        "payload_kg": MASS,
        "drive_masses": BOOL,
        "torque_margin": NUM,
        "configurations": _list_of(_list_of(NUM)),
        "refs_vertices_N": ANY,
        "refs_generators_N": ANY,
        "rvs_vertices_m_s": ANY,
        "rvs_generators_m_s": ANY,
        "targets": {},
    },
    "alternatives": _list_of(
        {
            "label": STR,
            "total_mass_kg": MASS,
            "drives": _list_of(_DRIVE),
            "configurations": _list_of(_CONFIGURATION),
            "motion": _optional({"joints": _map_of(_JOINT_CHECKS)}),
            "load_cases": _optional(_list_of({"description": STR, "states": NUM,
                                              "joints": _map_of(_JOINT_CHECKS)})),
        }
    ),
    "views": _list_of(
        {
            "configuration": NUM,
            "plane": _list_of(STR),
            "polygon": _list_of(_list_of(NUM)),
            "ellipse_axes": ANY,
            "flat": ANY,
        }
    ),
    "optimal": OPT_BOOL,
    "feasible": BOOL,
    "ranking": _LIST,  # checked by SearchResult.from_dict
    "rejected": {},
    "diagnosis": _list_of(STR),
    "settings": {},
    "stats": {},
}


def _fits(value: Any, want: str) -> bool:
    if want == ANY:
        return True
    if value is None:
        return want in (OPT_NUM, OPT_STR, OPT_BOOL, OPT_NONNEG)
    if want in (NUM, OPT_NUM, MASS, NONNEG, OPT_NONNEG):
        if isinstance(value, bool) or not isinstance(value, int | float):
            return False
        if isinstance(value, int) and abs(value) > 10**300:  # json reads 5,000 digits
            return False
        if want in (MASS, NONNEG, OPT_NONNEG) and not 0 <= value <= 1e9:  # (1e9 kg: no
            return False  # robot's drives)
        return math.isfinite(value)
    if want in (STR, OPT_STR):
        return isinstance(value, str)
    if want in (BOOL, OPT_BOOL):
        return isinstance(value, bool)
    if want == _LIST:
        return isinstance(value, list)
    return True


def _check(value: Any, spec, where: str) -> None:
    if isinstance(spec, dict) and "__optional__" in spec:
        if value is not None:
            _check(value, spec["__optional__"], where)
        return
    if isinstance(spec, dict) and "__one_of__" in spec:
        if value not in spec["__one_of__"]:
            raise _bad(where, value, spec["__say__"])
        return
    if isinstance(spec, dict) and "__map__" in spec:
        if not isinstance(value, dict):
            raise _bad(where, value, _TABLE)
        for key, item in value.items():
            _check(item, spec["__map__"], f"{where + '.' if where else ''}{key}")
        return
    if isinstance(spec, dict) and "__list__" in spec:
        if not isinstance(value, list):
            raise _bad(where, value, _LIST)
        for k, item in enumerate(value):
            _check(item, spec["__list__"], f"{where}[{k}]")
        return
    if isinstance(spec, dict):
        if not isinstance(value, dict):
            raise _bad(where, value, _TABLE)
        for key, sub in spec.items():
            if key not in value:
                if isinstance(sub, dict) and "__optional__" in sub:
                    continue
                raise MotorselError(f"{where + '.' if where else ''}{key}: missing")
            _check(value[key], sub, f"{where + '.' if where else ''}{key}")
        return
    if not _fits(value, spec):
        raise _bad(where, value, spec)


def check_shape(value: Any, spec, where: str) -> None:
    """Raise `MotorselError` naming the first field of `value` not of the shape `spec` (this
    module's schema language: tables, `_list_of`, `_map_of`, `_optional`, the value kinds)."""
    _check(value, spec, where)


def _bad(where: str, value: Any, want: str) -> MotorselError:
    return MotorselError(f"{where or 'the record'}: got {shown(value)}, expected {want}")


def migrate(record: dict) -> dict:
    """An older record in the current form. Version 1 is the first and the current one: nothing
    to change yet; a newer version is refused. A hand's record written before hands' records
    carried the header (its motorsel version alone, as `version`) reads as version 1."""
    if str(record.get("kind", "")).startswith("grasp") and "record_version" not in record:
        if isinstance(record.get("version"), str):
            record = {**record, "record_version": 1, "versions": {"motorsel": record["version"]}}
    v = record.get("record_version")
    if isinstance(v, bool) or not isinstance(v, int):
        raise MotorselError(f"record_version: got {v!r}, expected a whole number")
    if v > RECORD_VERSION:
        raise MotorselError(
            f"record_version {v} is newer than this motorsel reads ({RECORD_VERSION}); "
            "render it with a newer motorsel"
        )
    if v < 1:
        raise MotorselError(f"record_version {v}: expected 1 to {RECORD_VERSION}")
    return record


_GRASP_COMMON = {"task": STR, "joints": _list_of(STR), "envelopes": {}, "generated_at": STR,
                 "record_version": NUM, "versions": {"motorsel": STR}}  # fmt: skip
GRASP_SCHEMA = {
    "grasp-evaluation": {
        **_GRASP_COMMON,
        "drives": {},
        "configurations": _list_of({"lift_m": NUM, "grasp": {"feasible": BOOL}}),
    },
    "grasp-search": {
        **_GRASP_COMMON,
        "lift_m": _list_of(NUM),
        "assign": _optional(_one_of("same", "finger", say="'same' or 'finger'")),
        "candidates": NUM,
        "after_pruning": NUM,
        "checked": NUM,
        "lps": NUM,
        "rejected": {},
        "ranked": _list_of(
            {
                "rank": NUM,
                "drive": STR,
                "mass_per_joint_kg": OPT_NUM,
                "mass_total_kg": MASS,
                "tvmmp": _list_of(NONNEG),  # (a radius: the TVMMP's, m/s or rad/s)
                "min_tvmmp": NONNEG,
            }  # fmt: skip
        ),
    },
}


_HEADER = {"generated_at": STR, "record_version": NUM, "versions": {"motorsel": STR}}
SWEEP_RESULT = {
    "variant": NUM, "values": {}, "feasible": BOOL, "failed": _optional(BOOL),
    "optimal": _optional(BOOL), "error": _optional(STR), "verdict": _optional(_VERDICT),
    "mass_kg": _optional(MASS), "objective": _optional(NUM),
    "drives": _optional(_map_of(STR)), "decided_by": _optional(_map_of(STR)),
    "closest": _optional({"joint": STR, "check": STR, "used": OPT_NUM}),
    "time_s": _optional(NUM), "not_checked": _optional(_map_of(_list_of(STR))),
}  # one variant's, as `sweep.run_variant` gives it (read back on a resume too)
EXPLORE_SCHEMA = {  # a trade-off front (motorsel pareto), a sweep (motorsel sweep)
    "pareto": {
        **_HEADER, "task": STR, "variable": _one_of(*VARIABLES, say=", ".join(VARIABLES)),
        "unit": STR, "tolerance": NUM,
        "searches": NUM, "time_s": NUM, "exact_breakpoints": BOOL,
        "range": _optional(_list_of(OPT_NUM)),
        "points": _list_of({"level": NUM, "feasible": BOOL, "optimal": BOOL,
                            "mass_kg": OPT_NONNEG, "drives": _map_of(STR)}),
        "breakpoints": _list_of({"below": NUM, "above": NUM, "mass_before_kg": OPT_NUM,
                                 "mass_after_kg": OPT_NUM,
                                 "changes": _map_of(_list_of(OPT_STR))}),
    },
    "sweep": {
        **_HEADER, "sweep": STR, "task": STR, "keys": _list_of(STR),
        "results": _list_of(SWEEP_RESULT),
    },
}  # fmt: skip


def validate_record(record: Any) -> dict:
    """Raise `MotorselError` (without a file name) where `record` is not a result record the
    reports can render; return it, migrated to the current version."""
    if not isinstance(record, dict):
        raise MotorselError("the record: expected a JSON object (the result.json of a report)")
    if record.get("kind") in GRASP_SCHEMA:
        record = migrate(record)
        _check(record, GRASP_SCHEMA[record["kind"]], "")
        if record["kind"] == "grasp-evaluation" and not record["configurations"]:
            raise _bad("configurations", [], "one entry per configuration")
        for k, c in enumerate(record.get("configurations") or []):
            if "tvmmp" in c["grasp"] and not _fits(c["grasp"]["tvmmp"], OPT_NONNEG):
                raise _bad(f"configurations[{k}].grasp.tvmmp", c["grasp"]["tvmmp"], OPT_NONNEG)
        for k, c in enumerate(record.get("ranked") or []):  # one TVMMP per configuration
            if len(c["tvmmp"]) != len(record["lift_m"]):
                raise _bad(f"ranked[{k}].tvmmp", c["tvmmp"],
                           f"{len(record['lift_m'])} values, one per configuration")  # fmt: skip
        if record["kind"] == "grasp-evaluation" and list(record["drives"]) != record["joints"]:
            raise MotorselError(
                f"drives: joints {list(record['drives'])}, expected the record's joints "
                f"{record['joints']}"
            )
        return record
    if record.get("kind") in EXPLORE_SCHEMA:
        record = migrate(record)
        _check(record, EXPLORE_SCHEMA[record["kind"]], "")
        if record["kind"] == "pareto":
            if not record["tolerance"] > 0:
                raise _bad("tolerance", record["tolerance"], "a number > 0")
            lo, hi = (list(record.get("range") or []) + [None, None])[:2]
            if lo is not None and hi is not None and not lo <= hi:
                raise _bad("range", record["range"], "[LO, HI] with LO <= HI")
        for k, b in enumerate(record.get("breakpoints") or []):  # (a pareto record's)
            for j, pair in b["changes"].items():
                if len(pair) != 2:
                    raise _bad(f"breakpoints[{k}].changes.{j}", pair, "[drive before, after]")
        return record
    if record.get("kind") not in ("search", "evaluation"):
        raise MotorselError(
            f"kind: got {record.get('kind')!r}, expected 'search', 'evaluation', "
            "'grasp-search', 'grasp-evaluation', 'pareto' or 'sweep' (the result.json that "
            "'motorsel search/evaluate --report', 'pareto -o' or 'sweep -o' writes)"
        )
    record = migrate(record)
    _check(record, SCHEMA, "")
    SearchResult.from_dict(record, where="result")  # ranking, rejected, diagnosis, ...
    for k, ranked in enumerate(record["ranking"]):  # types checked: masses are numbers here
        masses = [("total_mass_kg", ranked.get("total_mass_kg"))]
        drives = ranked.get("drives") if isinstance(ranked.get("drives"), dict) else {}
        masses += [
            (f"drives.{j}.mass_kg", d.get("mass_kg"))
            for j, d in drives.items()
            if isinstance(d, dict)
        ]
        for key, m in masses:
            if m is not None and not _fits(m, MASS):
                raise _bad(f"ranking[{k}].{key}", m, MASS)
    joints = record["task"]["joints"]
    if "joints" in record and record["joints"] != joints:
        raise MotorselError(
            f"joints: {shown(record['joints'])}, expected the task's joints {joints}"
        )
    for k, alt in enumerate(record["alternatives"]):
        got = [d["joint"] for d in alt["drives"]]
        if got != joints:
            raise MotorselError(
                f"alternatives[{k}].drives: joints {got}, expected the task's joints {joints}"
            )
    if record["kind"] == "evaluation" or record["ranking"]:
        if not record["alternatives"]:
            raise _bad("alternatives", [], "the drive sets evaluated in full (at least one)")
    counts = {len(alt["configurations"]) for alt in record["alternatives"]}
    for k, alt in enumerate(record["alternatives"]):
        if not alt["configurations"]:
            raise _bad(f"alternatives[{k}].configurations", [], "one entry per configuration")
        if len(counts) > 1:
            raise MotorselError(
                f"alternatives[{k}].configurations: {len(alt['configurations'])} entries, "
                f"expected as many as every other alternative ({sorted(counts)} differ)"
            )
    for k, view in enumerate(record["views"]):
        c = view["configuration"]
        if counts and not (isinstance(c, int) and 0 <= c < min(counts)):
            raise _bad(f"views[{k}].configuration", c, f"a configuration 0 to {min(counts) - 1}")
        if len(view["plane"]) != 2:
            raise _bad(f"views[{k}].plane", view["plane"], "two component names")
        for r, vertex in enumerate(view["polygon"]):  # (a tip speed: an axis to draw)
            if len(vertex) != 2 or max(map(abs, vertex)) > 1e9:
                raise _bad(f"views[{k}].polygon[{r}]", vertex, "two coordinates within +-1e9")
    return record


class _NotFinite(Exception):
    """A NaN, Infinity or out-of-range number in a record's JSON text."""


def _no_constant(name: str):
    raise _NotFinite(name)


def _finite_float(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise _NotFinite(text if len(text) <= 40 else text[:37] + "...")
    return x + 0.0  # (-0.0 read as 0.0: no "-0" in what is rendered)


def load_record(path: str | Path) -> dict:
    """Read and validate a saved result record; errors name the file."""
    p = Path(path)
    try:
        if p.is_dir():
            raise MotorselError(f"{p}: is a directory, expected a result.json")
        if p.exists() and not p.is_file():  # (a FIFO would block)
            raise MotorselError(f"{p}: not a regular file (a pipe, device or socket), expected "
                                "a result.json")  # fmt: skip
        if p.stat().st_size > MAX_BYTES:
            raise MotorselError(f"{p}: {p.stat().st_size} bytes, too large for a result record")
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise MotorselError(f"{p}: no such file") from None
    except UnicodeDecodeError:
        raise MotorselError(f"{p}: not a JSON file (not UTF-8 text)") from None
    try:
        record = json.loads(text, parse_constant=_no_constant, parse_float=_finite_float)
    except json.JSONDecodeError as e:
        raise MotorselError(f"{p}: not a JSON file ({e})") from None
    except _NotFinite as e:
        raise MotorselError(
            f"{p}: not a result record: {e} is not a finite number (motorsel writes none)"
        ) from None
    except ValueError as e:  # e.g. an integer of more than 4,300 digits
        raise MotorselError(f"{p}: not a result record ({str(e)[:120]})") from None
    except RecursionError:
        raise MotorselError(f"{p}: not a result record (nested too deeply)") from None
    try:
        return validate_record(record)
    except MotorselError as e:
        raise MotorselError(f"{p}: {e}") from None
    except RecursionError:
        raise MotorselError(f"{p}: not a result record (nested too deeply)") from None
