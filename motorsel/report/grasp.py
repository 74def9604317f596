"""Reports of grasp tasks: the TVMMP along the lift against the target (for a search: of every
ranked drive), the balance verdict, binding REFS/RVDS pairs, the TVMP's dimension and volume per
configuration, the drives' envelopes; an HTML page, a workbook and the JSON record, written as the
arm's reports are (`fileio.write_directory`: nothing motorsel cannot prove it wrote is ever
replaced) and its workbook by the same writer (`excel.write_workbook`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..fileio import to_json, write_directory
from . import excel, plots


def _lift_mm(record: dict) -> list[float]:
    if record["kind"] == "grasp-search":
        return [1e3 * x for x in record["lift_m"]]
    return [1e3 * c["lift_m"] for c in record["configurations"]]


def tvmmp_figure(record: dict):
    """TVMMP over the lift [mm]: the given drives (evaluate) or every ranked drive (search),
    the target as a line."""
    plt = plots._figure()
    fig, ax = plt.subplots(figsize=(7.0, 4.2), dpi=110)
    x = _lift_mm(record)
    if record["kind"] == "grasp-search":
        for c in record["ranked"]:
            name = (
                f"set of {1000 * c['mass_total_kg']:.0f} g (table below)"
                if c.get("by_finger")
                else c["drive"]
            )
            ax.plot(x, c["tvmmp"], "o-", ms=3, label=f"#{c['rank']} {name}")
    else:
        y = [c["grasp"].get("tvmmp") for c in record["configurations"]]
        y = [np.nan if v is None else v for v in y]
        ax.plot(x, y, "o-", ms=3, label="the task's drives")
    target = record.get("target_tvmmp")
    if target is not None:
        ax.axhline(target, color="#d62728", lw=1.4, ls="--", label=f"target {target:g}")
    return plots.finish_axes(
        fig,
        ax,
        "lift [mm]",
        "TVMMP α\n(largest scale of the RVDS\nthe drives generate)",
        "TVMMP along the lift",
    )


def render(record: dict) -> str:
    from .html import environment, image_uri

    figs = {"tvmmp": image_uri(tvmmp_figure(record)), "envelopes": []}
    for name, verts in record.get("envelopes", {}).items():
        figs["envelopes"].append(
            (name, image_uri(plots.envelope_data_figure({"given": verts}, None, None, name)))
        )
    tpl = environment().get_template("grasp.html.j2")
    return tpl.render(r=record, fig=figs, lift=_lift_mm(record))


def tables(record: dict) -> dict[str, tuple[list[str], list[list]]]:
    """The workbook's content: sheet -> (headers, rows): Task, then Ranking and TVMMP (search)
    or Configurations and Drives (evaluate)."""
    out: dict[str, tuple[list[str], list[list]]] = {}
    task = [["report", record["kind"]], ["task file", record["task"]]]
    if record.get("target_tvmmp") is not None:
        task.append(["target TVMMP", record["target_tvmmp"]])
    out["Task"] = (["key", "value"], task)
    lift = _lift_mm(record)
    if record["kind"] == "grasp-search":
        per_finger = record.get("assign") == "finger"
        head = ["rank", "drive per finger" if per_finger else "drive (every joint)",
                "mass per joint [kg]", "mass, all joints [kg]", "smallest TVMMP"]  # fmt: skip
        rows = [[c["rank"], c["drive"], c["mass_per_joint_kg"], c["mass_total_kg"],
                 c["min_tvmmp"]] for c in record["ranked"]]  # fmt: skip
        out["Ranking"] = (head, rows)
        heads = [
            f"#{c['rank']}" if c.get("by_finger") else f"#{c['rank']} {c['drive']}"
            for c in record["ranked"]
        ]
        rows = [[x] + [c["tvmmp"][k] for c in record["ranked"]] for k, x in enumerate(lift)]
        out["TVMMP"] = (["lift [mm]", *heads], rows)
    else:
        head = ["#", "lift [mm]", "balanced", "TVMMP", "binding REFS", "binding RVDS",
                "TVMP dimension", "TVMP volume in its hull"]  # fmt: skip
        rows = []
        for k, (x, c) in enumerate(zip(lift, record["configurations"], strict=True)):
            g = c["grasp"]
            b = g.get("binding") or {}
            rows.append([k, x, "yes" if g["feasible"] else "NO", g.get("tvmmp"), b.get("refs"),
                         b.get("rvds"), g.get("dimension"), g.get("hull_volume")])  # fmt: skip
        out["Configurations"] = (head, rows)
        rows = [
            [j, d["drive"] or "given envelope", d["mode"], d["mass_kg"]]
            for j, d in record["drives"].items()
        ]
        out["Drives"] = (["joint", "drive", "mode", "mass [kg]"], rows)
    return out


def workbook_bytes(record: dict) -> bytes:
    """The grasp report's workbook (`tables`), written by the reports' one workbook writer
    (`excel.write_workbook`: no text in it is ever a formula)."""
    return excel.write_workbook(tables(record), generated_at=record.get("generated_at"))


def write_grasp_report(record: dict, out_dir: str | Path, *, force: bool = False) -> Path:
    files = {
        "result.json": to_json(record, indent=1).encode("utf-8"),
        "report.html": render(record).encode("utf-8"),
        "report.xlsx": workbook_bytes(record),
    }
    return write_directory(out_dir, files, force=force, what="report")
