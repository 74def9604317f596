"""The `evaluate` and `search` sub-commands for grasp task files (a [hand] table): parse,
call the library, print. Kept apart from cli.py, which serves the arm tasks."""

from __future__ import annotations

import numpy as np

from .errors import InfeasibleError, MotorselError
from .task.search_settings import listed, variants_say


def is_grasp_task(path: str) -> bool:
    """A task file with a [hand] table (read without importing the grasp code). A file whose
    bytes hold no "hand" (and no escape that could spell it in a quoted key) has none: it is
    not parsed twice (a task of thousands of configurations takes about 0.5 s to parse)."""
    from pathlib import Path

    from .task.schema import read_toml

    try:
        if not Path(path).is_file():  # (read_toml names what it is: missing, a FIFO, ...)
            return "hand" in read_toml(path)
        text = Path(path).read_bytes()
    except OSError:
        text = b"hand"  # (read_toml names the problem)
    if b"hand" not in text and b"\\u" not in text and b"\\U" not in text:
        return False
    return "hand" in read_toml(path)


def _check_report(args) -> None:
    """Refuse an unusable report directory now, before any computing."""
    if getattr(args, "report", None):
        from .report.writer import check_report_dir

        check_report_dir(args.report, force=args.force)


def grasp_summary(task) -> dict:
    """The grasp task as a report states it: the contacts at the first configuration (state,
    link, point in the hand frame, friction), the REFS and the RVDS vertices."""
    from .grasp.model import STATE_NAMES

    first = task.configurations[0]
    return {
        "contacts": [{"name": c.name, "state": c.state, "state_name": STATE_NAMES[c.state],
                      "link": c.link, "point_m": [float(x) for x in c.point_m], "mu": c.mu}
                     for c in first.contacts],  # fmt: skip
        "refs_N": np.asarray(task.refs, float).tolist(),
        "rvds": None if task.rvds is None else np.asarray(task.rvds, float).tolist(),
    }


def _write_report(args, record: dict, envelopes: dict, task) -> None:
    if not getattr(args, "report", None):
        return
    import sys

    from .report.grasp import write_grasp_report
    from .report.writer import written_line
    from .results import stamp

    record = stamp({**record, **grasp_summary(task), "envelopes": envelopes})
    write_grasp_report(record, args.report, force=args.force)
    print(written_line(args.report), file=sys.stderr)


def evaluate_command(args, catalog, print_json) -> int:
    from .grasp.evaluate import evaluate_grasp
    from .task.grasp import load_grasp_task

    _check_report(args)
    task = load_grasp_task(args.task, catalog)
    task.check_for("evaluate")
    try:
        results = evaluate_grasp(task)
    except MotorselError as e:
        if str(e).startswith(str(args.task)):
            raise
        kind = InfeasibleError if isinstance(e, InfeasibleError) else MotorselError
        raise kind(f"{args.task}: {e}") from None
    out = {
        "kind": "grasp-evaluation",
        "task": str(task.path),
        "joints": task.hand.joints,
        "drives": {
            j: {"drive": d.drive_id, "mode": d.mode, "mass_kg": d.mass_kg}
            for j, d in task.drives.items()
        },
        "configurations": [r.to_dict(task.space) for r in results],
    }
    if task.tvmmp_target is not None:
        out["target_tvmmp"] = task.tvmmp_target
        out["target_met"] = all(
            r.tvmmp is not None and r.tvmmp.alpha >= task.tvmmp_target for r in results
        )
    envelopes = {}
    for d in task.drives.values():
        name = f"{d.drive_id or 'given envelope'} ({d.mode})"
        envelopes.setdefault(name, d.envelope.vertices.tolist())
    _write_report(args, out, envelopes, task)
    if args.json:
        print_json(out)
        return 0
    contacts = task.configurations[0].contacts
    print(
        f"{args.task}: hand of {task.hand.n} joints, {len(contacts)} contacts "
        f"({', '.join(f'{c.name} {c.state}' for c in contacts)}), REFS {len(task.refs)} "
        f"wrench(es), {len(results)} configuration(s)"
    )
    head = f"  {'#':>3s} {'lift [mm]':>9s} {'balanced':>8s}"
    if task.rvds is not None:
        head += f" {'TVMMP':>9s} {'binding (REFS, RVDS)':>20s}"
    if task.with_tvmp:
        head += f" {'TVMP dim':>8s} {'hull volume':>12s}"
    print(head)
    for k, r in enumerate(results):
        line = f"  {k:3d} {r.lift_m * 1e3:9.2f} {'yes' if r.feasible else 'NO':>8s}"
        if r.tvmmp is not None:
            b = r.tvmmp.binding
            line += f" {r.tvmmp.alpha:9.4g} {'-' if b is None else f'({b[0]}, {b[1]})':>20s}"
        if r.tvmp is not None:
            p = r.tvmp.projection
            line += (
                f" {'-':>8s} {'-':>12s}"
                if p is None
                else f" {p.dimension:8d} {p.hull_volume():12.4g}"
            )
        print(line)
    if task.rvds is not None:
        print(
            "  TVMMP: the largest scale of the RVDS (the object twists asked for) the fingers "
            "can give the object while balancing the REFS; binding (k, l): the REFS vertex k "
            "and RVDS vertex l that set it (from 0)"
        )
    if task.with_tvmp:
        turns = [c for c in task.space if c.startswith("r")]
        units = ", ".join(u for u, some in (("m/s", len(turns) < len(task.space)),
                                            ("rad/s", turns)) if some)  # fmt: skip
        print(
            f"  TVMP: the object velocities in {'/'.join(task.space)} [{units}]; its volume "
            "in its own affine hull (of dimension 'dim')"
        )
    if task.tvmmp_target is not None:
        verdict = "met at every configuration" if out["target_met"] else "NOT met everywhere"
        print(f"  target tvmmp = {task.tvmmp_target:g}: {verdict}")
    if not all(r.feasible for r in results):
        print(
            "  balanced NO: the drives' torques cannot balance the REFS at that configuration "
            "(the grasp is lost there)"
        )
    return 0


def search_command(args, catalog, print_json) -> int:
    from .grasp.search import search_grasp
    from .task.grasp import load_grasp_task

    _check_report(args)
    task = load_grasp_task(args.task, catalog)
    task.check_for("search")
    r = search_grasp(task, catalog, top=args.top)
    out = {**r.to_dict(task), "joints": task.hand.joints}
    _write_report(
        args,
        out,
        {
            f"#{k + 1} {c.drive_id}": c.envelope_vertices.tolist() for k, c in enumerate(r.ranked)
        }  # fmt: skip
        if task.assign == "same"
        else {d: v.tolist() for c in r.ranked for d, v in c.envelopes.items()},
        task,
    )
    if args.json:
        print_json(out)
    else:
        how = "one drive per finger" if task.assign == "finger" else "one drive for all"
        print(
            f"{args.task}: {task.hand.n} finger joints, {how}, TVMMP >= "
            f"{task.tvmmp_target:g} at {len(task.configurations)} configuration(s)"
        )
        print(
            f"  {r.candidates} catalogue drives, {r.pruned} after dominance pruning, "
            f"{r.checked} checked ({r.lps} LPs)"
        )
        say = variants_say(task.distinct, hand=True)
        for c in out["ranked"]:
            if "by_finger" in c:
                print(
                    f"  #{c['rank']} {c['mass_total_kg'] * 1e3:.0f} g for all, smallest TVMMP "
                    f"{c['min_tvmmp']:.4g}"
                )
                for f, d in c["by_finger"].items():
                    print(
                        f"      {f}: {d['drive']} ({d['mass_per_joint_kg'] * 1e3:.1f} g per joint)"
                    )
                    if c["variants"].get(f):
                        print(f"          {say}: " + listed(c["variants"][f]))
                continue
            print(
                f"  #{c['rank']} {c['drive']}: {c['mass_per_joint_kg'] * 1e3:.1f} g per joint "
                f"({c['mass_total_kg'] * 1e3:.0f} g for all), smallest TVMMP {c['min_tvmmp']:.4g}"
            )
            if c["variants"]:
                print(f"      {say}: " + listed(c["variants"]))
        if not r.complete:
            print(
                f"  not proven optimal: the enumeration stopped after {r.checked} drive sets "
                "(its limit)"
            )
    if not r.feasible:
        raise InfeasibleError(
            f"no catalogue drive meets TVMMP >= {task.tvmmp_target:g} at every configuration "
            f"({r.checked} checked)"
        )
    return 0
