"""The reports of a trade-off front (`motorsel pareto`) and of a sweep (`motorsel sweep`): one
page with the answer, the plot and the table; the workbook by the reports' one writer; the
record (result.json) that `motorsel report` renders again."""

from __future__ import annotations

from pathlib import Path

from ..fileio import to_json, write_directory
from . import excel
from .html import environment, image_uri

EXPLORE_KINDS = ("pareto", "sweep")


def _joints(record: dict) -> list[str]:
    from ..pareto import joints_in

    return joints_in(record["points"] if record["kind"] == "pareto" else record["results"])


def figure(record: dict):
    if record["kind"] == "pareto":
        from ..pareto import front_figure

        return front_figure(record)
    from ..sweep import sweep_figure

    return sweep_figure(record)


def render(record: dict) -> str:
    tpl = environment().get_template("explore.html.j2")
    return tpl.render(r=record, fig=image_uri(figure(record)), joints=_joints(record))


def tables(record: dict) -> dict[str, tuple[list[str], list[list]]]:
    """The workbook's content: the front's levels and breakpoints, or the sweep's variants."""
    joints = _joints(record)
    if record["kind"] == "pareto":
        var, unit = record["variable"], record["unit"]
        head = [f"{var} [{unit}]", "feasible", "proven optimal", "drive mass [kg]",
                f"reached [{unit}]", *joints]  # fmt: skip
        rows = [[p["level"], p["feasible"], p["optimal"], p["mass_kg"], p.get("reach"),
                 *((p.get("drives") or {}).get(j) for j in joints)]
                for p in record["points"]]  # fmt: skip
        bps = [[b["below"], b["above"], b["mass_before_kg"], b["mass_after_kg"],
                "; ".join(f"{j}: {x} -> {y}" for j, (x, y) in b["changes"].items())]
               for b in record["breakpoints"]]  # fmt: skip
        return {
            "Front": (head, rows),
            "Breakpoints": ([f"below [{unit}]", f"above [{unit}]", "mass before [kg]",
                             "mass after [kg]", "the joints whose drive changes"], bps),
        }  # fmt: skip
    from ..sweep import table

    return {"Variants": table(list(record["keys"]), record["results"])}


def write_explore_report(record: dict, out_dir: str | Path, *, force: bool = False,
                         extra: dict[str, bytes] | None = None) -> Path:  # fmt: skip
    """result.json, report.html and report.xlsx (and `extra` files) into `out_dir`."""
    files = {
        "result.json": to_json(record, indent=1).encode("utf-8"),
        "report.html": render(record).encode("utf-8"),
        "report.xlsx": excel.write_workbook(tables(record),
                                            generated_at=record.get("generated_at")),  # fmt: skip
        **(extra or {}),
    }
    return write_directory(out_dir, files, force=force, what="report")
