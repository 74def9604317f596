"""Dominance across masses where the drives' masses count (`search/slack.py`): a lighter drive
that passes its joint's checks whatever the other drives weigh takes a heavier one's place and
carries its mass into the MILP, which decides whether that mass is needed; the drives come back
where it is. Against brute force (with load cases, where nothing was dominated before), by hand
on a counterweight, and the pieces on their own: which kept drive dominated each one left out,
which candidates pass the load cases at every mass, the held drives' bookkeeping."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest
from reference import brute_force
from test_gear_torque import _INTERVAL_CASES, interval_case_task
from test_same_mass_dominance import COUNTERWEIGHT, counterweight_catalog
from test_search import _undominated_reference

from motorsel import load_catalog
from motorsel.loading import load_task
from motorsel.search import make_problem, search, search_settings
from motorsel.search.prune import DOMINATED, load_cases_safe, undominated_indices


@pytest.fixture(scope="module")
def cat():
    return load_catalog()


def _problem(task, cat):
    obj, _, filters = search_settings(task)
    prob, _, _ = make_problem(task, cat, objective=obj, filters=filters, targets=task.targets)
    return prob


def _dominates(arrays, d: int, k: int, eps: float = 1e-12) -> bool:
    """d dominates k, one pair (the per-candidate reference's test)."""
    T, W, alpha, beta, mass, obj = arrays
    if not (mass[d] <= mass[k] and obj[d] <= obj[k] and T[d] >= T[k] * (1 - eps)
            and W[d] >= W[k] * (1 - eps)):  # fmt: skip
        return False
    with np.errstate(invalid="ignore", divide="ignore"):
        brk = np.where(alpha > 0, (beta - W) / alpha, 0.0)
    pts = np.array([np.clip(brk[k], 0, T[k]), T[k], np.clip(brk[d], 0, T[k])])
    xi_k = np.minimum(W[k], beta[k] - alpha[k] * pts)
    xi_d = np.minimum(W[d], beta[d] - alpha[d] * pts)
    return bool(np.all(xi_d >= xi_k - eps * max(W[k], 1e-300)))


@pytest.mark.parametrize("seed", range(6))
def test_each_candidate_left_out_names_a_kept_one_that_dominates_it(seed):
    """`undominated_indices(by=...)`: the same kept candidates as without it, and for every one
    left out the index of a kept candidate that dominates it (checked pair by pair), whatever
    the blocks and champions; the kept ones untouched (-1)."""
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(50, 1200))
    T = rng.choice([0.5, 1.0, 2.0], n) * rng.uniform(0.5, 1.5, n).round(1)
    W = rng.choice([1.0, 2.0, 4.0], n) * rng.uniform(0.5, 1.5, n).round(1)
    has_line = rng.random(n) < 0.7
    alpha = np.where(has_line, rng.uniform(0.5, 3.0, n).round(2), 0.0)
    beta = np.where(has_line, W + alpha * T * rng.uniform(0.1, 1.0, n), np.inf)
    mass = rng.choice([0.1, 0.2, 0.3, 0.5], n) * (1 + 0.01 * rng.integers(0, 3, n))
    obj = mass.copy()
    order = np.lexsort((-W, -T, mass, obj))
    arrays = [a[order] for a in (T, W, alpha, beta, mass, obj)]
    expected = _undominated_reference(*arrays)
    for block, champions in ((256, 32), (7, 32), (64, 1)):
        by = np.full(n, -1, np.int64)
        kept = undominated_indices(*arrays, block=block, champions=champions, by=by)
        assert kept == expected
        out = sorted(set(range(n)) - set(kept))
        assert (by[kept] == -1).all() and (by[out] >= 0).all()
        assert set(by[out].tolist()) <= set(kept)
        assert all(_dominates(arrays, int(by[k]), k) for k in out)
    assert 0 < len(expected) < n


def _case_failures(prob, picked) -> set[str]:
    """The joints whose drive fails a load case in the exact check (`load_cases.stop_checks`),
    the motion's own checks aside."""
    from motorsel.checks import FAILED
    from motorsel.load_cases import stop_checks
    from motorsel.task import JointDrive

    drives = [JointDrive(j, c.envelope, c.mass_kg, c.id, f.mode, f.voltage_V, c.drive,
                         f.current_limit_A, f.continuous_current_A)
              for j, c, f in zip(prob.task.robot.joints, picked, prob.filters, strict=True)]
    out = set()
    for case in prob.task.load_cases:
        res = stop_checks(prob.task, drives, case, unrated_tilt=False)
        out |= {j for j, m in res["joints"].items() if m["status"] == FAILED}
    return out


@pytest.mark.parametrize("kind", list(_INTERVAL_CASES))
def test_a_candidate_safe_in_the_load_cases_passes_them_at_every_mass(tmp_path, cat, kind):
    """`load_cases_safe`: a candidate it calls safe passes the load case in the exact check
    whatever the other joints' drives are (every assignment of a small pool, the masses as
    they are); and it is not vacuous: some candidates are safe, and some that are not fail."""
    prob = _problem(interval_case_task(tmp_path / "t.toml", cat, kind, seed=7), cat)
    safe = load_cases_safe(prob)
    joints = prob.task.robot.joints
    checked, unsafe_failed = 0, 0
    for choice in np.ndindex(*[len(cs) for cs in prob.cands]):
        picked = [cs[c] for cs, c in zip(prob.cands, choice, strict=True)]
        failing = _case_failures(prob, picked)
        for i, c in enumerate(choice):
            if safe[i][c]:
                checked += 1
                assert joints[i] not in failing, (joints[i], picked[i].id)
            elif joints[i] in failing:
                unsafe_failed += 1
    assert checked and unsafe_failed


def test_a_lighter_drive_carries_the_mass_that_counterbalances(tmp_path):
    """The counterweight of test_same_mass_dominance (joint 2's drive behind joint 1 lowers its
    torque: 100 g light2 leaves joint 1 at 1.2508 N*m, above small1's 1.2 N*m; 150 g heavy2 at
    1.1527 N*m): light2 dominates heavy2 and heavy2b and carries their 50 g; the MILP's first
    answer is small1 with light2 carrying it, which is no real set (small1 + light2 fails), so
    light2's drives come back (heavy2b, dominated by heavy2 of the same mass, stays out) and
    the answer is small1 + heavy2, 0.2 kg, as brute force."""
    cat = counterweight_catalog(tmp_path / "cat", [
        ("t-small1", 1200, 50), ("t-big1", 3000, 500), ("t-light2", 3000, 100),
        ("t-heavy2", 2700, 150), ("t-heavy2b", 2650, 150)])  # fmt: skip
    (tmp_path / "task.toml").write_text(COUNTERWEIGHT.replace("top = 3", "top = 1"))
    task = load_task(tmp_path / "task.toml", cat)
    r = search(task, cat)
    assert [r.ranking[0].drives[j].drive for j in ("j1", "j2")] == ["t-small1", "t-heavy2"]
    assert r.ranking[0].total_mass_kg == pytest.approx(0.2)
    assert r.stats["mass_carried_expansions"] == 1
    assert r.rejected["j2"] == {DOMINATED: 1}  # heavy2b; heavy2 came back
    assert r.stats["after_pruning"] == [2, 2]  # small1, big1; light2, heavy2 (back)
    # by hand: joint 1 holds g (0.1475 - 0.2 m_2)
    assert 9.81 * (0.1475 - 0.2 * 0.10) > 1.2 > 9.81 * (0.1475 - 0.2 * 0.15)


def test_with_load_cases_and_drive_masses_the_search_equals_brute_force(tmp_path, cat):
    """Seeded three-link arms with the drives' masses counted and a rated payload or an
    emergency stop (before, no dominance ran there): the search's optimum is brute force's,
    and the dominance filter took drives out (the test is not vacuous)."""
    dominated = 0
    for seed in range(3):
        task = interval_case_task(tmp_path / f"t{seed}.toml", cat,
                                  list(_INTERVAL_CASES)[seed % 2], seed=40 + seed)
        brute = brute_force(_problem(task, cat))
        r = search(task, cat, top=1)
        assert r.optimal and r.feasible == bool(brute), seed
        if brute:
            assert r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-12), seed
        dominated += sum(v.get(DOMINATED, 0) for v in r.rejected.values())
    assert dominated


def test_held_drives_bookkeeping_by_hand():
    """`slack.Held` on five candidates of masses 1, 2, 3, 4, 5 kg where the first (kept) took out
    the second and third and the fourth (kept) the fifth: the kept carry 2 kg and 1 kg; a drive
    taken out is found as its taker carrying the difference; released, the first carries
    nothing and the second and third come back after the kept ones, the third now carried by
    the second (1 kg)."""
    from motorsel.search.candidates import Candidate, CandidateSet
    from motorsel.search.slack import Held

    none = np.zeros((0, 3))  # (no sloped edge)
    full = CandidateSet.of([Candidate(f"d{k}", float(k + 1), float(k + 1), 1.0, 1.0, none)
                            for k in range(5)])  # fmt: skip
    h = Held.of(full, [0, 3], np.array([-1, 0, 0, -1, 3]))
    assert h.u.tolist() == [2.0, 1.0]
    assert h.locate("d2") == (0, 2.0) and h.locate("d3") == (1, 0.0) and h.locate("x") is None
    back = h.release(0)
    assert back.tolist() == [1, 2] and h.u.tolist() == [0.0, 1.0]
    h.admit(np.array([1]), np.array([2]), np.array([1]))
    assert h.pos.tolist() == [0, 3, 1] and h.u.tolist() == [0.0, 1.0, 1.0]
    assert [c.id for c in full.take(h.pos)] == ["d0", "d3", "d1"]
    assert h.locate("d2") == (2, 1.0)


def test_a_twin_takes_its_heavier_copys_place_though_not_safe(tmp_path):
    """Twins (`Columns.twin_key`): small1c is small1 copied 1 g heavier under another id. With a
    rated-payload case at the counterweight's pose, small1 is not safe (it holds joint 1 only
    with heavy2 behind the axis), so only the twin rule lets it take small1c's place: small1c
    is left out as dominated, and the answer is still brute force's (small1 + heavy2, 0.2 kg).
    The twin classes by hand: small1 and small1c alike; light2, heavy2 not."""
    cat = counterweight_catalog(tmp_path / "cat", [
        ("t-small1", 1200, 50), ("t-small1c", 1200, 51), ("t-big1", 3000, 500),
        ("t-light2", 3000, 100), ("t-heavy2", 2700, 150), ("t-heavy2b", 2650, 150)])  # fmt: skip
    text = COUNTERWEIGHT.replace("top = 3", "top = 1").replace(
        '["t-small1", "t-big1"]', '["t-small1", "t-small1c", "t-big1"]')
    text = text.replace("[targets]", '[[load_case]]\nkind = "rated_payload"\naccel_rad_s2 = 0.0\n'
                        "poses = [[3.141592653589793, 3.141592653589793]]\n[targets]")
    (tmp_path / "task.toml").write_text(text)
    task = load_task(tmp_path / "task.toml", cat)
    prob = _problem(task, cat)
    ids = prob.cands[0].ids
    key = dict(zip(ids, prob.cands[0].twin_key.tolist(), strict=True))
    assert key["t-small1"] == key["t-small1c"] != key["t-big1"]
    key2 = dict(zip(prob.cands[1].ids, prob.cands[1].twin_key.tolist(), strict=True))
    assert len(set(key2.values())) == 3
    assert not load_cases_safe(prob)[0][ids.index("t-small1")]
    brute = brute_force(prob)
    r = search(task, cat)
    assert r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-12)
    assert [r.ranking[0].drives[j].drive for j in ("j1", "j2")] == ["t-small1", "t-heavy2"]
    assert r.rejected["j1"].get(DOMINATED) == 1  # small1c, by its twin


@pytest.mark.parametrize("seed", range(5))
def test_the_torque_range_under_a_mass_budget_is_the_linear_programs(seed):
    """`MassLoads.box` with a budget: at every point the least and the largest of
    tau0 + D m over lo <= m <= hi, sum m <= budget, as scipy's LP solver finds them (an
    independent computation); without a budget the plain interval, and never wider."""
    from scipy.optimize import linprog

    from motorsel.motion import MassLoads

    rng = np.random.default_rng(seed)
    P, n, i = 12, 5, 1
    D = rng.normal(size=(P, n, n))
    D[:, i, i] = 0.0
    zero = np.zeros((P, n))
    loads = MassLoads(rng.normal(size=(P, n)), D, zero, zero, P)
    lo = rng.uniform(0.0, 0.5, n)
    hi = lo + rng.uniform(0.0, 1.5, n)
    budget = float(lo.sum() + rng.uniform(0.1, 0.6) * (hi - lo).sum())
    a0, b0 = loads.box(lo, hi, i)
    a, b = loads.box(lo, hi, i, budget)
    for s in range(P):
        c = D[s, i, :]
        kw = dict(A_ub=np.ones((1, n)), b_ub=[budget], bounds=list(zip(lo, hi, strict=True)))
        least = linprog(c, **kw).fun + loads.tau0[s, i]
        most = -linprog(-c, **kw).fun + loads.tau0[s, i]
        assert a[s] == pytest.approx(least, abs=1e-9) and b[s] == pytest.approx(most, abs=1e-9)
        free = linprog(c, bounds=list(zip(lo, hi, strict=True))).fun + loads.tau0[s, i]
        assert a0[s] == pytest.approx(free, abs=1e-9)
    assert (a >= a0 - 1e-12).all() and (b <= b0 + 1e-12).all() and ((b - a) < (b0 - a0)).any()


def test_the_coupled_screen_in_order_leaves_what_screening_all_leaves(monkeypatch):
    """`coupled._screen_in_order` skips the candidates that a safe (or twin) candidate already
    found to pass dominates: on the shipped planar motion example (the drives' masses counted,
    the whole catalogue) the pruned candidates are the same as with every candidate screened,
    and fewer were screened."""
    import importlib

    from motorsel.search.run import MASS_CAP, incumbent

    coupled = importlib.import_module("motorsel.search.coupled")
    prune = importlib.import_module("motorsel.search.prune")
    cat = load_catalog()
    task = load_task("examples/search-planar2-motion/task.toml", cat)

    def pruned(screen_all: bool):
        p = _problem(task, cat)
        checked = [0]
        inner = coupled._screen_in_order

        def counting(p_, i, check, is_safe):
            def c(k):
                checked[0] += len(k)
                return check(k)

            if screen_all:
                c(np.arange(len(p_.cands[i])))
            else:
                inner(p_, i, c, is_safe)

        monkeypatch.setattr(coupled, "_screen_in_order", counting)
        prune.prune(p, [Counter() for _ in p.cands], cap=MASS_CAP, incumbent=incumbent)
        return [sorted(cs.ids) for cs in p.cands], checked[0]

    ordered, n_ordered = pruned(False)
    every, n_every = pruned(True)
    assert ordered == every
    assert n_ordered < n_every


def test_a_load_case_cut_without_a_motion_brings_the_carried_drives_back(tmp_path):
    """Found by review: the drives' masses counted, a rated payload at the counterweight's
    pose and no motion (the configuration straight up holds no torque). light2 carries heavy2;
    small1 + light2 fails the case, and the cut of that set must not remove the sets light2's
    carried mass stands for: the answer is small1 + heavy2, 0.2 kg, as brute force (0.6 kg
    before the fix)."""
    cat = counterweight_catalog(tmp_path / "cat", [
        ("t-small1", 1200, 50), ("t-big1", 3000, 500), ("t-light2", 3000, 100),
        ("t-heavy2", 2700, 150), ("t-heavy2b", 2650, 150)])  # fmt: skip
    text = COUNTERWEIGHT.replace("top = 3", "top = 1").replace(
        "configurations = [[3.141592653589793, 3.141592653589793]]",
        "configurations = [[1.5707963267948966, 0.0]]")
    text = text.replace("[targets]", '[[load_case]]\nkind = "rated_payload"\naccel_rad_s2 = 0.0\n'
                        "poses = [[3.141592653589793, 3.141592653589793]]\n[targets]")
    (tmp_path / "task.toml").write_text(text)
    task = load_task(tmp_path / "task.toml", cat)
    brute = brute_force(_problem(task, cat))
    r = search(task, cat)
    assert r.optimal and r.ranking[0].objective == pytest.approx(brute[0][0]) == 0.2
    assert r.stats["mass_carried_expansions"] >= 1


def test_a_no_good_leaves_a_same_mass_drive_that_carries_another(tmp_path):
    """Found by review: a coupled counterweight motion whose objective is the diameter, so the
    MILP prefers light2b (10 mm) to light2 (20 mm), both 100 g, light2 carrying heavy2's 50 g.
    The no-good of small1 + light2b lists the drives of light2b's mass at joint 2, but not
    light2, whose points stand for heavy2 too: the answer is small1 + heavy2 (30 mm), as brute
    force (60 mm before the fix)."""
    cat = counterweight_catalog(tmp_path / "cat", [
        ("t-small1", 1200, 50, 3000, 0.2, 10), ("t-big1", 3000, 500, 3000, 0.2, 50),
        ("t-light2", 3000, 100, 3000, 0.2, 20), ("t-light2b", 2800, 100, 3500, 0.2, 10),
        ("t-heavy2", 2700, 150, 3000, 0.22, 20)])  # fmt: skip
    text = COUNTERWEIGHT.replace("top = 3", "top = 1").replace(
        '["t-light2", "t-heavy2", "t-heavy2b"]', '["t-light2", "t-light2b", "t-heavy2"]')
    text = text.replace("[targets]", "[motion]\nwaypoints = [[3.141592653589793, "
                        "3.141592653589793], [3.1615926535897933, 3.141592653589793]]\n"
                        "max_speed_rad_s = 0.1\nmax_accel_rad_s2 = 1.0\nsample_s = 0.02\n"
                        "[targets]").replace("direct_drive = true", 'direct_drive = true\n'
                                             'mode = "intermittent"\nobjective = "diameter_mm"')
    (tmp_path / "task.toml").write_text(text)
    task = load_task(tmp_path / "task.toml", cat)
    brute = brute_force(_problem(task, cat))
    r = search(task, cat)
    assert r.optimal and r.ranking[0].objective == pytest.approx(brute[0][0]) == 30.0
    assert [r.ranking[0].drives[j].drive for j in ("j1", "j2")] == ["t-small1", "t-heavy2"]


UNSCREENED = """
[robot.planar]
lengths_m = [0.2, 0.5]
masses_kg = [0.05, 0.05]
[robot]
drive_masses = true
[task]
payload_kg = 0.2
configurations = [[1.5707963267948966, 0.0]]
[motion]
waypoints = [[-0.8, 0.0], [0.8, 0.0]]
max_speed_rad_s = 2.0
max_accel_rad_s2 = 5.0
sample_s = 0.01
[[load_case]]
kind = "emergency_stop"
payload_kg = 1.0
stop_time_s = 0.5
poses = [[0.0, 0.0]]
speed_rad_s = [0.1, 0.1]
[targets]
velocity_isotropic = 0.0
[search]
direct_drive = true
actuators = false
top = 1
[search.joints.j1]
candidates = {j1}
[search.joints.j2]
candidates = ["t-light2", "t-heavy2"]
"""


@pytest.mark.parametrize("fillers", [2, 1023])
def test_a_candidate_the_ordered_screen_skipped_never_breaks_the_milp(tmp_path, fillers):
    """Found by review: the coupled screen skips k1 (too slow for the motion) as dominated by
    d1, which passes the motion whatever the masses but not the emergency stop at the heavier
    joint-2 drive, so the dominance filter keeps k1 (d1 may not take its place) and k1 reaches
    the MILP unscreened, without a torque interval at some point; it must simply never be
    chosen. With 1,023 slow fillers before them d1 and k1 fall in another of the screen's
    blocks (the skip), with 2 in the same (no skip): the same answer, d1 + light2, 0.15 kg,
    brute force's where it is small enough to run."""
    rows = [(f"t-f{k}", 7520, 40 + 9.9 * k / fillers, 15, 0.2, None) for k in range(fillers)]
    rows += [("t-d1", 7540, 50, 3000, 0.2, None), ("t-k1", 7520, 60, 15, 0.2, None),
             ("t-big1", 9000, 500, 3000, 0.2, None), ("t-light2", 6000, 100, 3000, 0.2, None),
             ("t-heavy2", 6500, 130, 3000, 0.2, None)]  # fmt: skip
    cat = counterweight_catalog(tmp_path / "cat", [r[:5] + (10,) for r in rows])
    j1 = json.dumps(["t-d1", "t-k1", "t-big1", *(f"t-f{k}" for k in range(fillers))])
    (tmp_path / "task.toml").write_text(UNSCREENED.format(j1=j1))
    task = load_task(tmp_path / "task.toml", cat)
    r = search(task, cat)
    assert r.optimal and [r.ranking[0].drives[j].drive for j in ("j1", "j2")] == [
        "t-d1", "t-light2"]
    assert r.ranking[0].objective == pytest.approx(0.15)
    if fillers < 5:
        assert brute_force(_problem(task, cat))[0][0] == pytest.approx(0.15)


RANKS_MOTORS = (
    "id,manufacturer,part_number,nominal_voltage_V,no_load_speed_rpm,nominal_torque_mNm,"
    "terminal_resistance_ohm,torque_constant_mNm_per_A,max_speed_rpm,mass_g,source,diameter_mm\n"
) + """t-a0,T,a0,24,4000.0,1288.6962904458671,0.5,57.296,5320.0,80.0,s,10.0
t-a1,T,a1,24,3000.0,1059.1423444536874,0.2,76.394,3990.0,500.0,s,20.0
t-a2,T,a2,24,4000.0,1478.822663443848,0.5,57.296,5320.0,500.0,s,30.0
t-b0,T,b0,24,4000.0,2925.5947962630885,0.5,57.296,5320.0,100.0,s,30.0
t-b1,T,b1,24,4000.0,2696.1894766936216,0.2,57.296,5320.0,180.0,s,30.0
t-b1t,T,b1t,24,4000.0,2696.1894766936216,0.2,57.296,5320.0,100.0,s,20.0
t-b2,T,b2,24,3000.0,3004.161621791561,0.2,76.394,3990.0,180.0,s,30.0
t-b3,T,b3,24,4000.0,2626.863384225802,0.2,57.296,5320.0,80.0,s,10.0
t-b3t,T,b3t,24,4000.0,2626.863384225802,0.2,57.296,5320.0,220.0,s,20.0
t-b4,T,b4,24,3000.0,2620.449012484354,0.5,76.394,3990.0,150.0,s,30.0
"""
RANKS_TASK = """[robot.planar]
lengths_m = [0.2, 0.5]
masses_kg = [0.05, 0.05]
[robot]
drive_masses = true
[task]
payload_kg = 0.481
configurations = [[3.1701, 3.2214]]
[motion]
waypoints = [[3.1701, 3.2214], [3.2024, 3.1878]]
max_speed_rad_s = 0.1
max_accel_rad_s2 = 1.45
sample_s = 0.02
[[load_case]]
kind = "emergency_stop"
stop_time_s = 0.13
[targets]
velocity_isotropic = 0.0
[search]
direct_drive = true
actuators = false
mode = "intermittent"
objective = "mass"
top = 3
[search.joints.j1]
candidates = ["t-a0", "t-a1", "t-a2"]
[search.joints.j2]
candidates = ["t-b0", "t-b1", "t-b1t", "t-b2", "t-b3", "t-b3t", "t-b4"]
"""


def test_ranks_stay_in_order_when_carried_drives_come_back(tmp_path):
    """Found by review (a seeded counterweight with a motion and an emergency stop, top 3):
    rank 1's cut also excludes the sets its drives carry the masses of; when a later rank's
    search brought those drives back, a set of rank 1's with a drive it had carried came back
    as rank 3, lighter than rank 2 (0.16, 0.26, 0.18 kg). The cuts of ranked sets now extend to
    the drives that come back: the ranks are in order, rank 1 is brute force's, and no rank
    holds a drive that another ranked set's drive at that joint took out."""
    d = tmp_path / "cat"
    d.mkdir()
    (d / "t-motors.csv").write_text(RANKS_MOTORS)
    (tmp_path / "task.toml").write_text(RANKS_TASK)
    cat = load_catalog([d])
    task = load_task(tmp_path / "task.toml", cat)
    brute = brute_force(_problem(task, cat))
    r = search(task, cat, top=3)
    got = [e.objective for e in r.ranking]
    assert r.optimal and got == sorted(got) and got[0] == pytest.approx(brute[0][0])
    assert len(got) == 3 and got[1] > got[0]


def _seeded_counterweight(root, seed: int):
    """A seeded two-link counterweight (near q = (pi, pi): joint 2's drive behind joint 1's
    axis, the payload in front), direct-drive motors with twins (alike but for mass and
    name), a short motion or none, a rated payload or an emergency stop or none, the objective
    the mass or the diameter: the cases where a carried mass matters."""
    from test_search import MOTOR_COLS, write_csv

    rng = np.random.default_rng(seed)
    d = root / f"c{seed}"
    d.mkdir(parents=True)
    rows, per = [], [[], []]

    def motor(name, torque, mass, nl, R, dia):
        kt = round(24 / (nl * np.pi / 30) * 1000, 3)
        return [name, "T", name[2:], 24, nl, torque, R, kt, nl * 1.33, mass, "s", dia]

    for j, (lo, hi, masses) in enumerate(((1000, 1500, [30, 50, 80, 150, 300, 500]),
                                          (2600, 3200, [80, 100, 120, 150, 180, 220]))):
        for k in range(int(rng.integers(2 + j, 5 + j))):
            r = motor(f"t-{'ab'[j]}{k}", float(rng.uniform(lo, hi)), float(rng.choice(masses)),
                      float(rng.choice([3000, 4000])), float(rng.choice([0.2, 0.5])),
                      float(rng.choice([10, 20, 30])))  # fmt: skip
            rows.append(r)
            per[j].append(r[0])
            if rng.random() < 0.35:  # a twin
                t = [r[0] + "t", *r[1:2], r[2] + "t", *r[3:9], float(rng.choice(masses)), "s",
                     float(rng.choice([10, 20, 30]))]  # fmt: skip
                rows.append(t)
                per[j].append(t[0])
    write_csv(d / "t-motors.csv", MOTOR_COLS + ["diameter_mm"], rows)
    q = [round(np.pi + float(rng.normal(0, 0.05)), 4) for _ in range(2)]
    text = ("[robot.planar]\nlengths_m = [0.2, 0.5]\nmasses_kg = [0.05, 0.05]\n[robot]\n"
            f"drive_masses = true\n[task]\npayload_kg = {rng.uniform(0.45, 0.55):.3f}\n"
            f"configurations = [{q}]\n")  # fmt: skip
    motion = rng.random() < 0.5
    if motion:
        q1 = [round(x + float(rng.uniform(-0.05, 0.05)), 4) for x in q]
        text += (f"[motion]\nwaypoints = [{q}, {q1}]\nmax_speed_rad_s = 0.1\n"
                 f"max_accel_rad_s2 = {rng.uniform(0.5, 3):.2f}\nsample_s = 0.02\n")
    u = rng.random()
    if u < 0.3:
        pose = [round(np.pi + float(rng.normal(0, 0.05)), 4) for _ in range(2)]
        text += ('[[load_case]]\nkind = "rated_payload"\n'
                 f"accel_rad_s2 = {rng.uniform(0, 0.5):.2f}\nposes = [{pose}]\n")
    elif u < 0.5 and motion:
        stop = rng.uniform(0.05, 0.3)
        text += f'[[load_case]]\nkind = "emergency_stop"\nstop_time_s = {stop:.2f}\n'
    objective = "mass" if rng.random() < 0.75 else "diameter_mm"
    text += ('[targets]\nvelocity_isotropic = 0.0\n[search]\ndirect_drive = true\n'
             f'actuators = false\nmode = "intermittent"\nobjective = "{objective}"\ntop = 3\n'
             f"[search.joints.j1]\ncandidates = {json.dumps(per[0])}\n"
             f"[search.joints.j2]\ncandidates = {json.dumps(per[1])}\n")
    (d / "task.toml").write_text(text)
    cat = load_catalog([d])
    return load_task(d / "task.toml", cat), cat


def test_seeded_counterweights_with_twins_equal_brute_force(tmp_path):
    """Seeded counterweights (`_seeded_counterweight`), top 3: rank 1 is brute force's, every
    ranked set is feasible (brute force has it), the ranks are in order; and not vacuous: in
    some of them drives came back from a carried mass, and twins were taken out."""
    returned = 0
    for seed in range(30):
        task, cat = _seeded_counterweight(tmp_path, seed)
        p = _problem(task, cat)
        brute = brute_force(p)
        r = search(task, cat, top=3)
        assert r.optimal and r.feasible == bool(brute), seed
        if not brute:
            continue
        assert r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-9), seed
        feasible = {tuple(p.cands[i][c].id for i, c in enumerate(ch)) for _, ch in brute}
        for e in r.ranking:
            assert tuple(e.drives[j].drive for j in task.robot.joints) in feasible, seed
        got = [e.objective for e in r.ranking]
        assert all(b >= a - 1e-9 for a, b in zip(got[:-1], got[1:], strict=True)), (seed, got)
        returned += bool(r.stats.get("mass_carried_expansions"))
    assert returned >= 3
