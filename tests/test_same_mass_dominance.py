"""Dominance where a drive's mass may help another joint (statics with the drives' masses
counted): a drive of the same mass takes a weaker one's place outright, a lighter one only
carrying the other's mass into the MILP (`search/slack.py`, tests/test_mass_slack.py). By hand
on a counterweight case, and against brute force on catalogues whose motors come in windings
and gearheads in ratios of one mass each (as real ranges do)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import write_csv
from reference import brute_force
from test_search import GEAR_COLS, MOTOR_COLS, RPM, random_task

from motorsel import load_catalog
from motorsel.loading import load_task
from motorsel.search import make_problem, search, search_settings
from motorsel.search.prune import mass_never_helps

DOMINATED = "dominated (heavier and weaker than another)"

COUNTERWEIGHT = """
[robot.planar]
lengths_m = [0.2, 0.5]
masses_kg = [0.05, 0.05]
[robot]
drive_masses = true
[task]
payload_kg = 0.5
configurations = [[3.141592653589793, 3.141592653589793]]
[targets]
velocity_isotropic = 0.0
[search]
direct_drive = true
actuators = false
top = 3
[search.joints.j1]
candidates = ["t-small1", "t-big1"]
[search.joints.j2]
candidates = ["t-light2", "t-heavy2", "t-heavy2b"]
"""


def counterweight_catalog(d, rows):
    """A catalogue of direct-drive motors (directory d) whose continuous torque is their
    nominal torque, alike in voltage, speeds, resistance and torque constant: rows of (id,
    nominal torque [mN*m], mass [g]), or with (no-load speed [rpm], resistance [ohm], diameter
    [mm]) after them, the torque constant then following the speed."""
    d.mkdir()
    base = [24, 3000, None, 0.2, 76.4, 4000, None, "s"]
    out = []
    for i, torque_mNm, mass_g, *more in rows:
        r = [i, "T", i.removeprefix("t-"), *base]
        r[5], r[9] = torque_mNm, mass_g
        if more:
            nl, R, dia = more
            r[4], r[6] = nl, R
            r[7] = round(24 / (nl * np.pi / 30) * 1000, 3)  # the torque constant [mN*m/A]
            r.append(dia)
        out.append(r)
    write_csv(d / "t-motors.csv", MOTOR_COLS + (["diameter_mm"] if len(out[0]) > 11 else []),
              out)  # fmt: skip
    return load_catalog([d])


def test_a_heavier_drive_that_counterbalances_is_kept_and_a_same_mass_twin_is_not(tmp_path):
    """Link 1 points back (q1 = pi), link 2 forward (q2 = pi): joint 2's drive sits at
    x = -0.2 m, on the other side of joint 1 from the payload, so its mass lowers joint 1's
    torque. Joint 1 holds g (0.05 (-0.1) + 0.05 (0.05) + 0.5 (0.3) - 0.2 m_2) =
    9.81 (0.1475 - 0.2 m_2): 1.2508 N*m with the 100 g light2, 1.1527 N*m with the 150 g heavy2;
    small1 gives 1.2 N*m. So the lightest set is small1 + heavy2 (0.2 kg), though light2 is
    lighter and stronger than heavy2 (a plain dominance would drop heavy2 and answer 0.6 kg:
    light2 takes heavy2's place only carrying its mass, and heavy2 comes back when the MILP
    needs that mass). heavy2b, as heavy2 with less torque and the same mass, is dominated and
    left out."""
    cat = counterweight_catalog(tmp_path / "cat", [
        ("t-small1", 1200, 50), ("t-big1", 3000, 500), ("t-light2", 3000, 100),
        ("t-heavy2", 2700, 150), ("t-heavy2b", 2650, 150)])  # fmt: skip
    (tmp_path / "task.toml").write_text(COUNTERWEIGHT)
    task = load_task(tmp_path / "task.toml", cat)
    objective, _, filters = search_settings(task)
    p, _, _ = make_problem(task, cat, objective=objective, filters=filters, targets=task.targets)
    assert not mass_never_helps(p, 1) and mass_never_helps(p, 0)
    brute = brute_force(p)  # [small1, big1] x [light2, heavy2, heavy2b]
    assert brute[0][0] == pytest.approx(0.2) and sorted(c for _, c in brute[:2]) == [
        [0, 1],
        [0, 2],
    ]
    r = search(task, cat, top=3)
    assert r.optimal
    assert [(e.drives["j1"].drive, e.drives["j2"].drive) for e in r.ranking] == [
        ("t-small1", "t-heavy2"),
        ("t-big1", "t-light2"),
        ("t-big1", "t-heavy2"),
    ]
    assert r.ranking[0].total_mass_kg == pytest.approx(0.2)
    assert r.rejected["j2"] == {DOMINATED: 1}  # heavy2b, by heavy2 (same mass)
    # joint 1's own mass loads no joint: there a lighter drive may dominate as before
    hand = 9.81 * (0.1475 - 0.2 * 0.15)
    assert hand == pytest.approx(1.15268, rel=1e-5) and hand < 1.2 < 9.81 * (0.1475 - 0.02)


def family_catalog(d, rng, n_motors: int, n_gears: int):
    """A random catalogue whose motors come in two windings of one mass and frame size (the
    stronger winding at a higher resistance-to-voltage ratio, as in real ranges) and whose
    gearheads come in three ratios of one mass: ties of mass that dominance can act on."""
    d.mkdir(parents=True, exist_ok=True)
    motors = []
    for k in range(n_motors):
        mass, stall_frac = rng.uniform(10, 300), rng.uniform(0.05, 0.4)
        for w in range(2):
            U, kt, R = rng.uniform(6, 48), rng.uniform(5, 60), rng.uniform(0.3, 20)
            n0 = U / (kt * 1e-3) / RPM
            cont = kt * U / R * stall_frac
            k_id = f"t-m{k}w{w}"
            motors.append([k_id, "T", k_id[2:], round(U, 3), n0, cont, R, kt, n0 * 1.2, mass, "r"])
    gears = []
    for k in range(n_gears):
        mass, eff = rng.uniform(5, 150), rng.uniform(0.5, 0.95)
        cont, peak = rng.uniform(1, 10), rng.uniform(10, 15)
        for r in sorted(rng.uniform(10, 300, size=3)):
            g_id = f"t-g{k}r{round(r)}"
            gears.append([g_id, "T", g_id[2:], r, eff, cont, peak, mass, "r"])
    write_csv(d / "t-motors.csv", MOTOR_COLS, motors)
    write_csv(d / "t-gears.csv", GEAR_COLS, gears)
    pairs = [[m[0], g[0], "r"] for m in motors for g in gears]
    write_csv(d / "t-compatibility.csv", ["motor_id", "gear_id", "source"], pairs)
    return d


def seeded_search(tmp_path, seed: int):
    """A seeded planar 2-link task with the drives' masses counted, on a catalogue with ties of
    mass: (the search's result at top 1, brute force's feasible sets by objective)."""
    rng = np.random.default_rng(seed)
    cat = load_catalog([family_catalog(tmp_path / "cat", rng, n_motors=2, n_gears=2)])
    task = load_task(random_task(tmp_path / "task.toml", rng, 2, force=seed % 2 == 0), cat)
    objective, _, filters = search_settings(task)
    p, _, _ = make_problem(task, cat, objective=objective, filters=filters, targets=task.targets)
    brute = brute_force(p)
    return search(task, cat, top=1), brute


@pytest.mark.parametrize("seed", range(10))
def test_same_mass_dominance_keeps_the_optimum(tmp_path, seed):
    """Seeded planar arms with the drives' masses counted, over configurations on both sides of
    the axes (so more mass helps somewhere), on catalogues with ties of mass: the search's
    optimum is brute force's."""
    r, brute = seeded_search(tmp_path, 500 + seed)
    assert r.optimal and r.feasible == bool(brute), (r.diagnosis, brute[:1])
    if brute:
        assert r.ranking[0].objective == pytest.approx(brute[0][0], rel=1e-12)


def test_the_seeded_cases_exercise_same_mass_dominance(tmp_path):
    """The seeds above are not vacuous: in some, a joint where mass may help has candidates
    left out as dominated by one of the same mass."""
    hits = 0
    for seed in range(10):
        rng = np.random.default_rng(500 + seed)
        cat = load_catalog([family_catalog(tmp_path / f"cat{seed}", rng, 2, 2)])
        path = random_task(tmp_path / f"t{seed}.toml", rng, 2, force=seed % 2 == 0)
        task = load_task(path, cat)
        objective, _, filters = search_settings(task)
        p, _, _ = make_problem(
            task, cat, objective=objective, filters=filters, targets=task.targets
        )
        joints = task.robot.joints
        helps = [j for i, j in enumerate(joints) if not mass_never_helps(p, i)]
        r = search(task, cat, top=1)
        hits += sum(r.rejected[j].get(DOMINATED, 0) > 0 for j in helps)
    assert hits >= 2


@pytest.mark.parametrize("seed", range(4))
def test_without_presolve_the_same_optimum(tmp_path, seed, monkeypatch):
    """Large MILPs are solved without HiGHS's presolve (`milp.PRESOLVE_ROWS`): forced on these
    seeded cases, the optimum is still brute force's."""
    import importlib

    milp = importlib.import_module("motorsel.search.milp")
    monkeypatch.setattr(milp, "PRESOLVE_ROWS", 0)
    calls = []
    inner = importlib.import_module("motorsel.lp").solve

    def solve(*a, **k):
        calls.append(k["presolve"])
        return inner(*a, **k)

    monkeypatch.setattr(milp, "solve", solve)
    r, brute = seeded_search(tmp_path, 600 + seed)
    assert r.optimal and r.feasible == bool(brute)
    if brute:
        assert calls and not any(calls)
        assert r.ranking[0].objective == pytest.approx(brute[0][0], rel=1e-12)
