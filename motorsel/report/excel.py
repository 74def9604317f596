"""The Excel workbook: sheets Answer (a search's), Ranking, Drives, Measures, Operating points,
Task, Bill of materials (of the first alternative), and Motion and Supply where the task has a
motion (openpyxl); and
`write_workbook`, which writes the workbooks of every report kind (the grasp reports' too)."""

from __future__ import annotations

import datetime as _dt
import io

from ..units import column_label

SHEETS = ("Ranking", "Drives", "Measures", "Operating points", "Task", "Bill of materials")
SEARCH_SHEETS = ("Answer", *SHEETS)  # a search's workbook opens with its answer


def tables(record: dict) -> dict[str, tuple[list[str], list[list]]]:
    """The workbook's content: sheet -> (headers with units, rows). Also what tests compare."""
    from ..results import answer

    joints = record["task"]["joints"]
    alts = record.get("alternatives", [])
    out: dict[str, tuple[list[str], list[list]]] = {}
    ans = answer(record)
    if ans is not None:  # first: rank 1, and per joint the limit its drive comes closest to
        head = ["joint", "drive (rank 1)", "mass [kg]", "the limit it comes closest to",
                "value", "limit", "unit", "used [%]", "not checked (a datum missing)"]  # fmt: skip
        rows = []
        first = record["ranking"][0]["drives"]
        for j in joints:
            c = ans["closest_limits"].get(j) or {}
            missing = ", ".join(ans["not_checked"].get(j, [])) or None
            rows.append([j, first[j]["drive"], first[j]["mass_kg"], c.get("check"), c.get("value"),
                         c.get("limit"), c.get("unit"),
                         None if c.get("used") is None else 100 * c["used"],
                         missing])  # fmt: skip
        rows.append(["all", "total", ans["total_mass_kg"],
                     "proven optimal" if ans["optimal"] else "optimality not proven",
                     None, None, None, None, None])  # fmt: skip
        for t in ans["targets"]:
            rows.append(["all", t["target"], None, "least over the task / required", t["least"],
                         t["required"], t["unit"], 100 * t["ratio"], None])  # fmt: skip
        out["Answer"] = (head, rows)

    head = [
        "rank",
        "objective",
        "total mass [kg]",
        "min isotropic speed [m/s]",
        "min isotropic force [N]",
        "margin speed [m/s]",
        "margin force [N]",
    ]
    head += [f"{j} drive" for j in joints] + [f"{j} mass [kg]" for j in joints]
    rows = []
    entries = record.get("ranking") or [
        {
            "rank": None,
            "objective": a["total_mass_kg"],
            "total_mass_kg": a["total_mass_kg"],
            "min_velocity_isotropic": min(c["velocity"]["isotropic"] for c in a["configurations"]),
            "min_force_isotropic": None,
            "margins": {},
            "drives": {
                d["joint"]: {"drive": d["drive"], "mass_kg": d["mass_kg"]} for d in a["drives"]
            },
        }
        for a in alts
    ]
    for e in entries:
        m = e.get("margins", {})
        rows.append(
            [
                e["rank"],
                e["objective"],
                e["total_mass_kg"],
                e["min_velocity_isotropic"],
                e["min_force_isotropic"],
                m.get("velocity_isotropic"),
                m.get("force_isotropic"),
            ]
            + [e["drives"][j]["drive"] for j in joints]
            + [e["drives"][j]["mass_kg"] for j in joints]
        )
    out["Ranking"] = (head, rows)

    keys: list[str] = []
    for a in alts:
        for d in a["drives"]:
            for p in d["parts"]:
                for k in p["datasheet"]:
                    if k not in keys and k not in ("id", "source", "notes"):
                        keys.append(k)
    head = ["alternative", "joint", "drive", "part", "kind"] + [column_label(k) for k in keys]
    head += ["source", "notes"]
    rows = []
    for a in alts:
        for d in a["drives"]:
            for p in d["parts"]:
                ds = p["datasheet"]
                rows.append(
                    [a["label"], d["joint"], d["drive"], p["id"], p["kind"]]
                    + [ds.get(k) for k in keys]
                    + [p["source"], ds.get("notes")]
                )
    out["Drives"] = (head, rows)
    speed_unit = record["task"].get("speed_unit", "m/s")
    dims = len(record["task"].get("space") or [])
    mixed = speed_unit not in ("m/s", "rad/s")
    volume_unit = "mixed units" if mixed else f"({speed_unit})^{dims}"
    force_unit = "mixed units" if mixed else f"{'N' if speed_unit == 'm/s' else 'N*m'}^{dims}"

    head = [
        "alternative",
        "configuration",
        "feasible",
        "tip x [m]",
        "tip y [m]",
        "tip z [m]",
        f"velocity volume [{volume_unit}]",
        "isotropic speed [m/s]",
        "peak speed [m/s]",
        "dimension",
        "Yoshikawa measure",
        f"force volume [{force_unit}]",
        "isotropic force [N]",
        "peak force [N]",
    ]
    rows = []
    for a in alts:
        for k, c in enumerate(a["configurations"]):
            v, f = c["velocity"], c.get("force", {})
            rows.append(
                [
                    a["label"],
                    k,
                    c["feasible"],
                    *c["tip_position_m"],
                    v["volume"],
                    v["isotropic"],
                    v["peak"],
                    v["dimension"],
                    c["yoshikawa"]["measure"],
                    f.get("volume"),
                    f.get("isotropic"),
                    f.get("peak"),
                ]
            )
    out["Measures"] = (head, rows)

    head = [
        "alternative",
        "joint",
        "configuration",
        "required torque [N*m]",
        "available torque [N*m]",
        "usable speed [rad/s]",
        "required speed [rad/s]",
        "usable torque [N*m]",
    ]
    rows = []
    for a in alts:
        for i, j in enumerate(joints):
            for k, c in enumerate(a["configurations"]):
                rows.append(
                    [
                        a["label"],
                        j,
                        k,
                        c["torque_required_Nm"][i],
                        c["torque_available_Nm"][i],
                        c["speed_usable_rad_s"][i],
                        c.get("speed_required_rad_s", [None] * len(joints))[i],
                        c.get("torque_usable_Nm", [None] * len(joints))[i],
                    ]
                )
    out["Operating points"] = (head, rows)

    t = record["task"]
    rows = [
        ["task file", t["file"]],
        ["description", t["description"]],
        ["robot", t.get("robot_name") or t["robot"]],
        ["robot file (as read)", t["robot"]],
        ["tip frame", t["tip"]],
        ["joints", ", ".join(joints)],
        ["task space", ", ".join(t["space"])],
        ["payload [kg]", t["payload_kg"]],
        ["drives' own masses", "included" if t["drive_masses"] else "not added"],
        ["torque margin", t["torque_margin"]],
        ["configurations", len(t["configurations"])],
    ]
    rows += [[f"target {k}", _plain(v)] for k, v in t.get("targets", {}).items()]
    search = dict(t.get("search", {}))
    used_top = record.get("settings", {}).get("top")
    if used_top is not None:  # what the run used (--top overrides the task file's [search] top)
        search["top"] = used_top
    for k, v in search.items():
        if k == "joints" and isinstance(v, dict):  # one row per joint and setting
            rows += [
                [f"search joints.{j} {key}", _plain(x)]
                for j, f in v.items()
                for key, x in (f.items() if isinstance(f, dict) else [("", f)])
            ]
        else:
            rows.append([f"search {k}", _plain(v)])
    rows += [[f"{k} version", v] for k, v in record.get("versions", {}).items()]
    rows += [["generated", record.get("generated_at")]]
    out["Task"] = (["key", "value"], rows)
    order = alts[0].get("order") if alts else None
    if order:  # what to order for the first alternative
        supply = {x["joint"]: x for x in order["supply"]}
        head = ["quantity", "kind", "maker", "series", "part number", "id", "joints",
                "supply voltage [V]", "current limit [A] (empty: none given)"]  # fmt: skip
        rows = []

        def one(values):  # a number where the joints agree, else the values as text
            return values[0] if len(values) == 1 else (", ".join(f"{v:g}" for v in values)
                                                       or None)  # fmt: skip

        for p in order["parts"]:
            volts = sorted({supply[j]["voltage_V"] for j in p["joints"] if supply[j]["voltage_V"]})
            amps = sorted(
                {supply[j]["current_limit_A"] for j in p["joints"] if supply[j]["current_limit_A"]}
            )
            kind = {"gear": "gearhead"}.get(p["kind"], p["kind"])  # one word, as the report's
            rows.append([p["quantity"], kind, p["manufacturer"], p["series"],
                         p["part_number"], p["id"], ", ".join(p["joints"]),
                         one(volts), one(amps)])  # fmt: skip
        out["Bill of materials"] = (head, rows)
    mo = alts[0].get("motion") if alts else None
    if mo:  # the first alternative along the motion, per joint (docs/method.md section 7)
        head = ["alternative", "joint", "joint torque peak [N*m]", "joint torque RMS [N*m]",
                "gearhead limit short-term [N*m]", "gearhead limit continuous [N*m]",
                "motor side peak [N*m]", "motor side RMS [N*m]",
                "motor side continuous [N*m]", "peak speed [rad/s]", "points outside envelope",
                "current peak [A]", "current RMS [A]", "voltage margin [V]", "winding [C]",
                "energy fed back at the motor shaft [J/cycle]", "reflected inertia [kg m^2]",
                "inertia ratio",
                "verdict", "failed", "not checked"]  # fmt: skip
        rows = []
        words = {"met": "met", "failed": "FAILED", "not checked": "not checked"}
        for j, m in mo["joints"].items():
            sd = m.get("drive_side") or {}
            status = words[m["status"]] if "status" in m else ("yes" if m["ok"] else "NO")
            rows.append([alts[0]["label"], j, m["peak_torque_Nm"], m["rms_torque_Nm"],
                         m.get("gear_torque_limit_Nm"), m.get("gear_continuous_torque_Nm"),
                         m.get("peak_motor_side_torque_Nm"), m.get("rms_motor_side_torque_Nm"),
                         m["continuous_torque_Nm"], m["peak_speed_rad_s"],
                         m["points_outside_envelope"], sd.get("current_peak_A"),
                         sd.get("current_rms_A"), sd.get("voltage_margin_V"),
                         sd.get("winding_temperature_peak_C", sd.get("winding_temperature_C")),
                         sd.get("regenerated_J"),
                         sd.get("reflected_inertia_kg_m2"), sd.get("inertia_ratio"),
                         status, "; ".join(m.get("failed", [])),
                         "; ".join(m.get("not_checked", []))])  # fmt: skip
        out["Motion"] = (head, rows)
        sides = [(j, m["drive_side"]) for j, m in mo["joints"].items()
                 if m.get("drive_side") and "current_peak_A" in m["drive_side"]]  # fmt: skip
        if sides:  # the supply: voltage cold and hot, the controller's currents, the winding
            head = ["alternative", "joint", "voltage at the motor [V]",
                    "voltage needed cold [V]", "voltage needed hot [V]", "margin cold [V]",
                    "margin hot [V]", "current peak [A]", "current RMS [A]",
                    "controller peak [A]", "controller continuous [A]", "winding [C]",
                    "winding max [C]", "winding max source"]  # fmt: skip
            rows = [[alts[0]["label"], j, sd.get("supply_V"), sd.get("voltage_needed_max_V"),
                     sd.get("voltage_needed_hot_max_V"), sd.get("voltage_margin_V"),
                     sd.get("voltage_margin_hot_V"), sd["current_peak_A"], sd["current_rms_A"],
                     sd.get("current_limit_A"), sd.get("continuous_current_limit_A"),
                     sd.get("winding_temperature_peak_C", sd.get("winding_temperature_C")),
                     sd.get("max_winding_temperature_C"),
                     sd.get("max_winding_temperature_source")] for j, sd in sides]  # fmt: skip
            bus = mo.get("bus") or {}
            if bus.get("joints_counted"):
                rows.append([alts[0]["label"], "bus (all motors)", bus.get("bus_V"), None, None,
                             None, None, bus.get("current_peak_A"), bus.get("current_rms_A"),
                             None, None, None, None,
                             f"power peak {bus['power_peak_W']:.4g} W, mean "
                             f"{bus['power_mean_W']:.4g} W; fed back up to "
                             f"{bus['regen_peak_W']:.4g} W, {bus['regenerated_J']:.4g} J per "
                             "cycle; the controllers' losses not counted"])  # fmt: skip
            out["Supply"] = (head, rows)
    cases = (alts[0].get("load_cases") or []) if alts else []
    if cases:  # every check of every load case, with its limit and share (docs/method.md 7.7)
        from ..checks import Check

        head = ["alternative", "load case", "joint", "joint torque peak [N*m]",
                "motor side peak [N*m]", "check", "value", "limit", "unit", "used [%]",
                "status", "missing"]  # fmt: skip
        rows = []
        for case in cases:
            for j, m in case["joints"].items():
                for c in m.get("checks") or []:
                    chk = Check(c["check"], c.get("value"), c.get("limit"), c.get("unit") or "",
                                c["status"], c.get("missing"))  # fmt: skip
                    used = chk.utilisation if chk.unit != "points" else None
                    rows.append([alts[0]["label"], case["description"], j, m["peak_torque_Nm"],
                                 m.get("peak_motor_side_torque_Nm"), c["check"], c.get("value"),
                                 c.get("limit"), c.get("unit"),
                                 None if used is None else 100 * used, c["status"],
                                 c.get("missing")])  # fmt: skip
        out["Load cases"] = (head, rows)
    return out


def workbook_bytes(record: dict) -> bytes:
    """The arm report's workbook (`tables`), written by `write_workbook`."""
    return write_workbook(tables(record), generated_at=record.get("generated_at"))


# text a spreadsheet program would read as a formula (or as the start of one: a sign, an @, a
# tab or line break before one) when the cell is entered or edited; a workbook's XML gives a
# carriage return back as a line feed, so both
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r", "\n")


def write_workbook(sheets: dict[str, tuple[list, list[list]]], *, generated_at=None) -> bytes:
    """The one workbook writer of the reports (arm and grasp): one sheet per entry, name ->
    (headers, rows), headers bold and frozen, a filter, columns as wide as their values.

    Every cell is data: text is never a formula. openpyxl takes any string starting with '=' as
    one; such a cell, and every string that starts like a formula (`_FORMULA_START`), is stored
    as text with the quote prefix Excel and LibreOffice use to keep it text when edited. A
    control character that a workbook cannot hold becomes U+FFFD. The file's time stamps are
    `generated_at` (the record's "%Y-%m-%d %H:%M:%S UTC"), 2000-01-01 without one."""
    import openpyxl
    from openpyxl.styles import Font, PatternFill
    from openpyxl.utils import get_column_letter

    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    stamp = _dt.datetime(2000, 1, 1)
    try:
        stamp = _dt.datetime.strptime(generated_at or "", "%Y-%m-%d %H:%M:%S UTC")
    except ValueError:
        pass
    wb.properties.created = wb.properties.modified = stamp
    wb.properties.creator = "motorsel"
    for name, (head, rows) in sheets.items():
        ws = wb.create_sheet(name)
        ws.append([_cell(v) for v in head])
        for r in rows:
            ws.append([_cell(v) for v in r])
        for row in ws.iter_rows():
            for cell in row:
                _as_data(cell)
        for cell in ws[1]:
            cell.font = Font(bold=True)
            cell.fill = PatternFill("solid", fgColor="EEF3F8")
        ws.freeze_panes = "A2"
        if rows:
            ws.auto_filter.ref = f"A1:{get_column_letter(len(head))}{len(rows) + 1}"
        for col in range(1, len(head) + 1):
            letter = get_column_letter(col)
            width = max(
                [len(str(ws.cell(1, col).value or ""))]
                + [len(_shown(ws.cell(r, col).value)) for r in range(2, len(rows) + 2)]
            )
            ws.column_dimensions[letter].width = min(60, width + 2)
            for r in range(2, len(rows) + 2):
                c = ws.cell(r, col)
                if isinstance(c.value, float):  # four decimals, or a power of ten
                    fixed = c.value == 0 or 1e-3 <= abs(c.value) < 1e4
                    c.number_format = "0.0000" if fixed else "0.00E+00"
    return _saved(wb, stamp)


def _saved(wb, stamp: _dt.datetime) -> bytes:
    """The workbook's bytes, the same for the same content: openpyxl's `save` stamps the file
    as modified now and its zip members with the time of writing; here both are `stamp`."""
    import zipfile

    from openpyxl.writer.excel import ExcelWriter

    raw = io.BytesIO()
    with zipfile.ZipFile(raw, "w", zipfile.ZIP_DEFLATED, allowZip64=True) as archive:
        ExcelWriter(wb, archive).save()
    out = io.BytesIO()
    when = (max(stamp.year, 1980), stamp.month, stamp.day, stamp.hour, stamp.minute, stamp.second)
    with zipfile.ZipFile(raw) as src, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            member = zipfile.ZipInfo(info.filename, date_time=when)
            member.compress_type = zipfile.ZIP_DEFLATED
            dst.writestr(member, src.read(info))
    return out.getvalue()


def _as_data(cell) -> None:
    """Keep a cell's text text (see `write_workbook`)."""
    if cell.data_type == "f" or (
        isinstance(cell.value, str) and cell.value.startswith(_FORMULA_START)
    ):
        cell.data_type = "s"
        cell.quotePrefix = True


def _plain(v):
    """A setting as a cell: numbers and text as they are, lists joined by commas."""
    if isinstance(v, list | tuple):
        return ", ".join(str(_plain(x)) for x in v)
    if isinstance(v, dict):
        return "; ".join(f"{k} = {_plain(x)}" for k, x in v.items())
    return v


def _cell(v):
    """A value as openpyxl takes it: lists and tables as text, text without the control
    characters a workbook cannot hold."""
    from openpyxl.cell.cell import ILLEGAL_CHARACTERS_RE

    if isinstance(v, list | dict | tuple):
        v = str(v)
    if isinstance(v, str):
        return ILLEGAL_CHARACTERS_RE.sub("\ufffd", v)
    return v


def _shown(v) -> str:
    if isinstance(v, float):
        return f"{v:.4f}"
    return "" if v is None else str(v)
