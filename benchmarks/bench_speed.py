"""Where users leave the shipped examples: the drives' masses on seven axes, a motion with the
drives' masses, reports, hands. Each case against the path it replaced, rebuilt in this run
from the pieces that remain (so a ratio is measured, never remembered), same answers required.

    .venv/bin/python benchmarks/bench_speed.py [--quick]

1. Panda (7 axes) static search, whole catalogue, 200 configurations (--quick: 40), with the
   drives' masses counted: against no dominance at the joints where more mass may help and
   HiGHS's presolve on at any size, then also with the masses' rows over every candidate's
   binary instead of one column per joint (together: the path before).
2. The UR5 and Panda motion examples (examples/search-ur5, search-panda-motion) with
   drive_masses = true: each against the same search with drive_masses = false (the decoupled
   path, which the coupled one aims at).
3. The UR5 demo's report (`make demo`'s rated UR5, and the cycle alone; `motorsel report` of
   its record, in-process): figures as SVG with a fixed layout, against PNG with tight_layout
   (the path before); and the report's time as a share of the search's.
4. The grasp search with one drive per finger (examples/search-grasp/task-per-finger.toml),
   top 10: against every failed set tested pair by pair, a new LP per check and no
   finger-by-finger screen (the path before, but for the LP's faster build, which stays: the
   ratio understates).
5. The UR5 static search at 5,000 random configurations (--quick: 500) with a required
   velocity set and an isotropic force target, and its answer (rank 1 evaluated, as the CLI
   prints it): against the exact checks one configuration at a time and the configurations
   prepared again for the answer (the path before).
6. A 3-link planar pick-and-place (S-curve tip way-points, pauses, a payload per segment, the
   targets at every sample, about 400 configurations) with drive_masses = true, against the
   same search with drive_masses = false.
"""

from __future__ import annotations

import re
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from motorsel import load_catalog
from motorsel.loading import load_task
from motorsel.search import search

REPO = Path(__file__).resolve().parents[1]
QUICK = "--quick" in sys.argv

PANDA = """
[robot]
example_robot_data = "panda_description/urdf/panda.urdf"
tip = "panda_hand"
joints = ["panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5",
          "panda_joint6", "panda_joint7"]
drive_masses = true
[task]
space = "translation"
payload_kg = 1.0
configurations = {q}
[targets]
velocity_isotropic = 0.2
[search]
mode = "continuous"
top = 1
"""


@contextmanager
def patched(owner, name: str, value):
    saved = getattr(owner, name)
    setattr(owner, name, value)
    try:
        yield
    finally:
        setattr(owner, name, saved)


def timed(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def ranking(r) -> list:
    return [round(e.objective, 9) for e in r.ranking]


def panda_static(tmp: Path, cat) -> None:
    import importlib

    prune = importlib.import_module("motorsel.search.prune")  # (the package exports a function)

    n = 40 if QUICK else 200
    base = np.array([0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8])
    q = (base + np.random.default_rng(0).uniform(-0.4, 0.4, size=(n, 7))).round(4).tolist()
    path = tmp / "panda.toml"
    path.write_text(PANDA.format(q=q))
    task = load_task(path, cat)
    t_new, new = timed(lambda: search(task, cat, top=1))
    inner = prune.dominance_keep

    def before(p, i, ok=None, most=None):  # no dominance where more mass may help
        if p.task.drive_masses and not prune.mass_never_helps(p, i):
            return np.arange(len(p.cands[i])), np.full(len(p.cands[i]), -1)
        return inner(p, i, ok, most)

    milp = importlib.import_module("motorsel.search.milp")

    def dense_holding(self, i):  # b_i over every candidate of every joint that loads joint i
        G, off, mass = self.cfg.per_kg, self.milp.offsets, self.milp.mass
        ms = [m for m in range(len(self.u)) if G[i, m] != 0]
        cols = np.concatenate([np.arange(off[m], off[m + 1]) for m in ms] or [np.zeros(0, int)])
        vals = np.concatenate([G[i, m] * mass[off[m] : off[m + 1]] for m in ms] or [np.zeros(0)])
        return cols, vals, float(self.cfg.base_torque[i])

    with patched(prune, "dominance_keep", before), patched(milp, "PRESOLVE_ROWS", 10**12):
        t_mid, mid = timed(lambda: search(load_task(path, cat), cat, top=1))
        with patched(milp._Slot, "holding", dense_holding):
            t_old, old = timed(lambda: search(load_task(path, cat), cat, top=1))
    assert ranking(mid) == ranking(old)
    assert ranking(new) == ranking(old), (ranking(new), ranking(old))
    print(f"1. Panda static, drive masses, {n} configurations: {t_new:.1f} s "
          f"(after pruning {new.stats['after_pruning']}); without dominance where more mass "
          f"may help and presolve {t_mid:.1f} s (after pruning {mid.stats['after_pruning']}), "
          f"and with the "
          f"masses over every candidate's binary (the path before) {t_old:.1f} s: "
          f"{t_old / t_new:.1f}x; "
          f"same optimum {new.ranking[0].objective:.4f} kg")  # fmt: skip


def _both(tmp: Path, name: str, text: str) -> tuple[Path, Path]:
    """The task with drive_masses = false and = true, whichever it says."""
    paths = []
    for flag in ("false", "true"):
        p = tmp / f"{name.replace('/', '-')}-{flag}.toml"
        p.write_text(re.sub(r"(?m)^drive_masses = (true|false)", f"drive_masses = {flag}", text))
        paths.append(p)
    return paths[0], paths[1]


def motion_examples(tmp: Path, cat) -> None:
    for name in ("search-ur5/cycle.toml", "search-panda-motion/task.toml"):
        given, coupled = _both(tmp, name, (REPO / "examples" / name).read_text())
        t_dec, dec = timed(lambda p=given: search(load_task(p, cat), cat, top=3))
        t_cou, cou = timed(lambda p=coupled: search(load_task(p, cat), cat, top=3))
        print(f"2. {name}, top 3: drive_masses = false {t_dec:.1f} s "
              f"({dec.ranking[0].total_mass_kg:.4f} kg); true {t_cou:.1f} s "
              f"({cou.ranking[0].total_mass_kg:.4f} kg, after pruning "
              f"{cou.stats['after_pruning']}): {t_cou / t_dec:.1f}x the decoupled search")


def report(tmp: Path, cat) -> None:
    import base64

    from motorsel.report import html, plots
    from motorsel.report.writer import write_report
    from motorsel.results import search_record

    def tight(fig, **kw):
        fig.tight_layout()
        return fig

    def png_uri(fig):
        return "data:image/png;base64," + base64.b64encode(plots.figure_png(fig)).decode()

    for name, what in (("task.toml", "UR5 demo (make demo's: rated, load cases, drive masses)"),
                       ("cycle.toml", "UR5 cycle")):  # fmt: skip
        task = load_task(REPO / "examples" / "search-ur5" / name, cat)
        t_search, r = timed(lambda task=task: search(task, cat, top=3))
        record = search_record(task, cat, r)
        write_report(record, tmp / "warm", force=True)  # (fonts and templates loaded once)
        t_new, _ = timed(lambda record=record: write_report(record, tmp / "new", force=True))
        with patched(plots, "_margins", tight), patched(html, "image_uri", png_uri):
            t_old, _ = timed(lambda record=record: write_report(record, tmp / "old", force=True))
        print(f"3. {what} report, top 3 (record given): {t_new:.2f} s; PNG with tight_layout "
              f"{t_old:.2f} s: {t_old / t_new:.1f}x; the report is {100 * t_new / t_search:.0f} "
              f"% of its search's {t_search:.1f} s")  # fmt: skip


def grasp(tmp: Path, cat) -> None:
    from motorsel.grasp import lp as grasp_lp
    from motorsel.grasp import search as gs
    from motorsel.task.grasp import load_grasp_task

    # with distinct = "variant", as the issue measured its 68.5 s (ranks may then differ by a
    # ratio or a winding only; the default, "family", checks far more sets)
    src = REPO / "examples" / "search-grasp" / "task-per-finger.toml"
    path = tmp / "task-per-finger-variant.toml"
    path.write_text(src.read_text().replace('assign = "finger"', 'assign = "finger"\n'
                                            'distinct = "variant"'))
    task = load_grasp_task(path, cat)
    top = 3 if QUICK else 10
    t_new, new = timed(lambda: gs.search_grasp(task, cat, top=top))

    def pairwise(self, combo):  # every failed set, every finger, one polygon test each
        rows = self.failed[: self.count]
        return any(all(gs._inside(self.kept[a], self.kept[b]) for a, b in zip(combo, g,
                                                                                strict=True))
                   for g in rows)  # fmt: skip

    inner = gs._by_finger

    def unscreened(*a, **k):  # no finger-by-finger screen
        return inner(*a, **{**k, "screen": False})

    with (patched(gs._Covered, "__call__", pairwise),
          patched(grasp_lp.GraspLP, "set_tvs", lambda self, tvs: False),
          patched(gs, "_by_finger", unscreened)):  # fmt: skip
        t_old, old = timed(lambda: gs.search_grasp(task, cat, top=top))
    assert [c.objective for c in new.ranked] == [c.objective for c in old.ranked]
    print(f"4. grasp search per finger, top {top}: {t_new:.1f} s; pairwise tests, an LP per "
          f"check and no finger-by-finger screen (the path before) {t_old:.1f} s: "
          f"{t_old / t_new:.1f}x; same {len(new.ranked)} sets")


def ur5_many(tmp: Path, cat) -> None:
    import importlib

    from motorsel.configuration import prepare
    from motorsel.results import search_answer

    run_ = importlib.import_module("motorsel.search.assess")
    problem = importlib.import_module("motorsel.search.problem")
    evaluate_ = importlib.import_module("motorsel.evaluate")
    n = 500 if QUICK else 5000
    text = (REPO / "examples" / "search-ur5-static" / "task.toml").read_text()
    rng = np.random.default_rng(1)
    centre, width = np.array([0, -1.0, 1.4, -2.0, -1.57, 0.0]), np.array([1, .2, .2, .3, .3, 1])
    q = (centre + rng.uniform(-1, 1, size=(n, 6)) * width).round(4).tolist()
    text = re.sub(r"configurations = \[\[.*?\]\]\n", f"configurations = {q}\n", text, flags=re.S)
    text = text.replace("[targets]\n", "required_velocities = [[0.1, 0, 0], [-0.1, 0, 0], "
                        "[0, 0.1, 0], [0, -0.1, 0], [0, 0, 0.1], [0, 0, -0.1]]\n\n[targets]\n"
                        "force_isotropic = 2.0\n")  # fmt: skip
    path = tmp / "ur5-many.toml"
    path.write_text(text)

    def job():
        task = load_task(path, cat)
        r = search(task, cat, top=1)
        return r, search_answer(task, cat, r)

    t_new, (new, ans) = timed(job)

    def one_by_one(*a, **kw):  # every point's measures computed alone
        return {}, {}

    def again(task):  # the configurations prepared anew for every use
        return [prepare(task, i) for i in range(len(task.configurations))]

    with (patched(run_, "isotropic_measures", one_by_one),
          patched(evaluate_, "isotropic_measures", one_by_one),
          patched(problem, "prepare_all", again),
          patched(evaluate_, "prepare_all", again)):  # fmt: skip
        t_old, (old, ans_old) = timed(job)
    assert ranking(new) == ranking(old) and ans == ans_old
    print(f"5. UR5 static, {n} configurations, RVS and force target, search and answer: "
          f"{t_new:.1f} s; one configuration at a time {t_old:.1f} s: {t_old / t_new:.1f}x; "
          f"same optimum {new.ranking[0].objective:.4f} kg")  # fmt: skip


PICK_AND_PLACE = """
[robot.planar]
lengths_m = [0.3, 0.25, 0.1]
masses_kg = [0.4, 0.3, 0.1]
com_fraction = [0.5, 0.5, 0.5]
[robot]
drive_masses = true
gravity = [0.0, -9.81, 0.0]
[task]
space = "translation"
payload_kg = 0.5
configurations = [[0.6, -1.2, 0.3], [1.2, -1.5, 0.4]]
[motion]
tip_waypoints = [[0.45, 0.15], [0.45, 0.02], [0.45, 0.15], [0.2, 0.35], [0.2, 0.22],
                 [0.2, 0.35], [0.45, 0.15]]
profile = "s-curve"
max_tip_speed_m_s = 0.6
max_tip_accel_m_s2 = 3.0
max_tip_jerk_m_s3 = 30.0
sample_s = 0.01
pause_s = [0.3, 0.0, 0.0, 0.3, 0.0]
segment_payload_kg = [0.0, 0.5, 0.5, 0.5, 0.0, 0.0]
dwell_s = 0.5
ik_initial = [0.6, -1.2, 0.3]
[targets]
velocity_isotropic = 0.2
along_motion = true
along_motion_every = 1
[search]
objective = "mass"
mode = "intermittent"
top = 1
actuators = false
"""


def pick_and_place(tmp: Path, cat) -> None:
    dec, cou = _both(tmp, "pick-and-place", PICK_AND_PLACE)
    t_dec, a = timed(lambda: search(load_task(dec, cat), cat))
    t_cou, b = timed(lambda: search(load_task(cou, cat), cat))
    n = len(load_task(cou, cat).configurations)
    print(f"6. 3-link planar pick-and-place, S-curve tip way-points, pauses, payload per "
          f"segment, targets at every sample ({n} configurations): drive_masses = false "
          f"{t_dec:.1f} s ({a.ranking[0].total_mass_kg:.4f} kg); true {t_cou:.1f} s "
          f"({b.ranking[0].total_mass_kg:.4f} kg): {t_cou / t_dec:.1f}x the decoupled search")


def main() -> None:
    cat = load_catalog()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        panda_static(tmp, cat)
        motion_examples(tmp, cat)
        report(tmp, cat)
        grasp(tmp, cat)
        ur5_many(tmp, cat)
        pick_and_place(tmp, cat)


if __name__ == "__main__":
    main()
