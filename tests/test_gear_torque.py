"""The gearhead's output carries the joint torque whichever way the power flows: its limits
are checked against it, not against the motor side's output-equivalent torque i eta tau_m
(eta^2 tau where the load drives the motor). And a check that could not be made (a rating the
row lacks) is never passed: the search leaves such drives out unless the task allows them."""

import json

import numpy as np
import pytest
from conftest import family_ranking
from reference import brute_force

from motorsel import load_catalog
from motorsel.cli import main
from motorsel.evaluate import evaluate
from motorsel.loading import load_task
from motorsel.search import make_problem, search, search_settings

G = 9.81
L, M_LINK, COM, PAYLOAD = 0.1, 0.051, 0.5, 0.5
# the joint torque holding the link horizontal: what the gearhead's output carries there
HOLD = G * (PAYLOAD * L + M_LINK * COM * L)  # 0.5155 N*m
GP16A = "maxon-110064+maxon-110324"  # A-max 16 on GP 16 A 369.59:1, 65 %: 0.375 N*m short-term

TASK = """
[robot.planar]
lengths_m = [{L}]
masses_kg = [{m}]
com_fraction = [{c}]
[robot]
drive_masses = {masses}
[task]
space = "translation"
payload_kg = {p}
configurations = [[1.4]]
[motion]
waypoints = {waypoints}
max_speed_rad_s = 0.5
max_accel_rad_s2 = 0.5
sample_s = 0.01
{drives}
"""


def _task(tmp_path, *, lowering=True, masses=False, drives=None, search=None):
    """One link swung through the horizontal at 0.5 rad/s: lowering the payload (the load
    drives the motor) or raising it (the motor drives the load)."""
    way = [[1.2], [-1.2]] if lowering else [[-1.2], [1.2]]
    body = ""
    if drives is not None:
        body = f'[drives.j1]\ndrive = "{drives}"\nmode = "intermittent"\n'
    if search is not None:
        body = '[search]\nmode = "intermittent"\ntop = 1\n' + search
    p = tmp_path / f"link-{'down' if lowering else 'up'}-{masses}.toml"
    p.write_text(
        TASK.format(
            L=L,
            m=M_LINK,
            c=COM,
            p=PAYLOAD,
            masses=str(masses).lower(),
            waypoints=json.dumps(way),
            drives=body,
        )  # fmt: skip
    )
    return p


@pytest.fixture(scope="module")
def cat():
    return load_catalog()


def _brute(task, cat):
    """The task's search problem and brute force's feasible assignments over it (every one
    evaluated exactly), best first."""
    obj, _, filters = search_settings(task)
    prob, _, _ = make_problem(task, cat, objective=obj, filters=filters, targets=task.targets)
    return prob, brute_force(prob)


@pytest.mark.parametrize("lowering", [True, False])
def test_the_gearheads_output_torque_in_both_power_directions(tmp_path, cat, lowering):
    """Through the horizontal at constant speed (no acceleration) the joint torque is HOLD =
    g (m_p L + m_l c L) = 0.5155 N*m. Lowering, the motor side sees eta^2 HOLD = 0.2178 N*m
    (the gear's losses help), raising it sees HOLD itself; the gearhead's output carries HOLD
    in both, above its 0.375 N*m short-term rating: failed, named with both numbers."""
    res = evaluate(load_task(_task(tmp_path, lowering=lowering, drives=GP16A))).to_dict()
    mo = res["motion"]
    eta = cat.gears["maxon-110324"].efficiency
    tau, eq = np.array(mo["joint_torque_Nm"])[:, 0], np.array(mo["torque_Nm"])[:, 0]
    w = np.array(mo["speed_rad_s"])[:, 0]
    k = int(np.argmax(np.abs(tau)))
    assert abs(w[k]) == pytest.approx(0.5)  # cruising: no acceleration there
    assert tau[k] == pytest.approx(HOLD, rel=1e-9)
    assert eq[k] == pytest.approx(eta**2 * HOLD if lowering else HOLD, rel=1e-9)
    j = mo["joints"]["j1"]
    assert j["peak_torque_Nm"] == pytest.approx(HOLD, rel=1e-9)
    gear = next(c for c in j["checks"] if c["check"] == "gearhead output peak torque")
    assert gear["status"] == "failed" and gear["limit"] == pytest.approx(0.375)
    assert "gearhead output peak torque 0.5155 N*m > 0.375 N*m" in j["failed"]
    assert j["status"] == "failed" and j["ok"] is False and j["envelope_ok"] is False


def test_lowering_fails_in_the_evaluate_text(tmp_path, capsys):
    assert main(["evaluate", str(_task(tmp_path, drives=GP16A))]) == 0
    out = capsys.readouterr().out
    assert "failed: gearhead output peak torque 0.5155 N*m > 0.375 N*m" in out
    line = next(x for x in out.splitlines() if x.strip().startswith("j1 ") and "FAILED" in x)
    assert "0.5155" in line


def test_lowering_at_a_lower_speed_limit_passes_on_a_stronger_gear(tmp_path, cat):
    """The same drive with the payload halved: HOLD' = g (0.25 L + m_l c L) = 0.2703 N*m is
    within 0.375 N*m: the gear check is met (it is not a check that always fails)."""
    p = _task(tmp_path, drives=GP16A)
    p.write_text(p.read_text().replace(f"payload_kg = {PAYLOAD}", "payload_kg = 0.25"))
    j = evaluate(load_task(p)).to_dict()["motion"]["joints"]["j1"]
    gear = next(c for c in j["checks"] if c["check"] == "gearhead output peak torque")
    assert gear["value"] == pytest.approx(G * (0.25 * L + M_LINK * COM * L), rel=1e-9)
    assert gear["status"] == "met"


@pytest.mark.parametrize("masses", [False, True])
def test_the_search_rejects_a_gearhead_overloaded_while_braking(tmp_path, cat, masses):
    """Lowering: the GP 16 A drive was ranked when its gear was checked against eta^2 tau; now
    it is left out for the gearhead's rating (the decoupled screen, and the coupled path with
    the drives' masses), and the search equals brute force over a few candidates."""
    others = [f"{m}+{g}" for m, g in cat.pairs() if m == "maxon-110064"][:8]
    cands = json.dumps(sorted({GP16A, *others}))
    p = _task(tmp_path, masses=masses, search=f"candidates = {cands}\n")
    task = load_task(p, cat)
    r = search(task, cat, top=1)
    assert all(x.drives["j1"].drive != GP16A for x in r.ranking)
    prob, brute = _brute(task, cat)
    assert [prob.cands[0][c[0]].id for _, c in brute if prob.cands[0][c[0]].id == GP16A] == []
    if brute:
        assert r.feasible and r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-12)
    else:
        assert not r.feasible
    if not masses:  # the decoupled screen names the reason
        from motorsel.search.prune import GEAR_REASON

        assert r.rejected["j1"].get(GEAR_REASON, 0) >= 1


def _actuator_only(tmp_path, allow: bool):
    p = _task(
        tmp_path,
        search='candidates = ["robotis-XC330-M288"]\n' + ('unchecked = "allow"\n' if allow else ""),
    )
    return p


def test_a_drive_without_a_continuous_rating_is_not_ranked_by_default(tmp_path, cat, capsys):
    """The XC330-M288's row has no continuous torque (its stall torque is a momentary rating):
    the RMS over the cycle cannot be checked, so by default the search ranks nothing and says
    why; with unchecked = "allow" it ranks it and names the check not made."""
    r = search(load_task(_actuator_only(tmp_path, allow=False), cat), cat, top=1)
    assert not r.feasible and not r.ranking
    why = [k for k in r.rejected["j1"] if k.startswith("not checked: no continuous torque")]
    assert why and 'unchecked = "allow"' in why[0]
    assert main(["search", str(_actuator_only(tmp_path, allow=False))]) == 2
    err = capsys.readouterr()
    assert "not checked: no continuous torque" in err.out + err.err

    r = search(load_task(_actuator_only(tmp_path, allow=True), cat), cat, top=1)
    assert r.feasible
    marked = r.ranking[0].drives["j1"].not_checked
    assert marked and marked[0].startswith("not checked: no continuous torque")
    assert r.to_dict()["ranking"][0]["drives"]["j1"]["not_checked"] == list(marked)
    assert main(["search", str(_actuator_only(tmp_path, allow=True))]) == 0
    assert "not checked: no continuous torque in the catalogue row" in capsys.readouterr().out


def test_evaluate_never_says_met_for_a_check_not_made(tmp_path):
    """The same actuator in evaluate: its RMS check is 'not checked' with the missing datum,
    the joint's verdict is not checked (never met), `ok` is False."""
    p = _task(tmp_path, drives="robotis-XC330-M288")
    j = evaluate(load_task(p)).to_dict()["motion"]["joints"]["j1"]
    rms = next(c for c in j["checks"] if c["check"] == "RMS torque")
    assert rms["status"] == "not checked" and "output_continuous_torque_Nm" in rms["missing"]
    assert j["rms_within_continuous"] is None
    assert j["status"] in ("not checked", "failed") and j["ok"] is False


# ------------------------------------------------------------- the strain-wave makers' procedure


def test_average_torque_is_the_makers_speed_weighted_cubic_mean():
    """Harmonic Drive's selection example (start 150 N*m for 0.2 s at 10 rpm, 82 N*m for 3 s at
    20 rpm, stop 130 N*m for 0.3 s at 10 rpm, 0.2 s at rest): T_av = (sum |n| t |T|^3 /
    sum |n| t)^(1/3) = 89.4 N*m; the mean output speed 65 / 3.7 = 17.57 rpm. A piecewise
    constant cycle, each jump as two samples at one time (the trapezoid is then exact)."""
    from motorsel.motion import average_torque, mean_over_cycle

    segs = [(150.0, 0.2, 10.0), (82.0, 3.0, 20.0), (130.0, 0.3, 10.0), (0.0, 0.2, 0.0)]
    t, T, n, now = [], [], [], 0.0
    for torque, dt, speed in segs:
        t += [now, now + dt]
        T += [torque, torque]
        n += [speed, speed]
        now += dt
    t, T, n = np.array(t), np.array(T), np.array(n)
    num = sum(abs(s) * dt * abs(x) ** 3 for x, dt, s in segs)
    den = sum(abs(s) * dt for _, dt, s in segs)
    assert (num / den) ** (1 / 3) == pytest.approx(89.38, abs=0.01)  # the hand number
    assert float(average_torque(t, T, n)) == pytest.approx((num / den) ** (1 / 3), rel=1e-12)
    assert mean_over_cycle(t, n, 0.0) == pytest.approx(65 / 3.7, rel=1e-12)
    # not the RMS: sqrt(sum t T^2 / sum t) = sqrt(29742 / 3.7) = 89.66 N*m here
    rms = np.sqrt(sum(dt * x**2 for x, dt, _ in segs) / 3.7)
    assert rms == pytest.approx(89.66, abs=0.01)
    assert abs(rms - float(average_torque(t, T, n))) > 0.2


def test_wave_generator_life_by_hand(cat):
    """L10 = L50 / 5 with L50 = L_n (T_N / T_av)^3 (n_N / n_av), L_n = 50,000 h for SHG:
    an SHG-17-120 (rated 31 N*m at 2000 rpm) at T_av = 20 N*m and 1000 rpm lives
    10,000 x (31 / 20)^3 x 2 = 74,478 h."""
    from motorsel.motion import wave_basis, wave_life_h

    base, rated, n_rated, missing = wave_basis(cat.gears["harmonicdrive-SHG-17-120-2UH"])
    assert (base, rated, n_rated, missing) == (10_000.0, 31.0, 2000.0, "")
    assert float(wave_life_h(base, rated, n_rated, 20.0, 1000.0)) == pytest.approx(
        10_000 * (31 / 20) ** 3 * 2, rel=1e-12
    )
    assert float(wave_life_h(base, rated, n_rated, 0.0, 1000.0)) == np.inf


SWING = """
[robot.planar]
lengths_m = [0.3]
masses_kg = [0.01]
com_fraction = [0.5]
[task]
space = "translation"
payload_kg = 4.75
configurations = [[0.0]]
[motion]
waypoints = [[-1.5707963], [1.5707963]]
max_speed_rad_s = 1.0
max_accel_rad_s2 = 20.0
sample_s = 0.005
dwell_s = 9.0
[gear_efficiency]
"harmonicdrive-SHG-*" = 0.7
[gear_mass]
"harmonicdrive-SHG-14-*" = 0.71
"harmonicdrive-SHG-17-*" = 1.0
"harmonicdrive-SHG-20-*" = 1.38
"""
SHG_14_50 = "alliedmotion-MF0060008_300V+harmonicdrive-SHG-14-50-2UH"


def test_only_the_cubic_mean_fails_a_strain_wave_gear(tmp_path):
    """A 4.75 kg payload at 0.3 m swung from hanging to upright at 1 rad/s, then 9 s at rest
    upright (no torque): the joint torque's RMS over the cycle (5.08 N*m) is within the
    SHG-14-50's 9 N*m limit for average torque, but the maker's average, the cubic mean
    weighted by speed (the dwell weighs nothing), is 10.5 N*m: failed, on that check alone."""
    p = tmp_path / "swing.toml"
    p.write_text(SWING + f'[drives.j1]\ndrive = "{SHG_14_50}"\nmode = "intermittent"\n')
    mo = evaluate(load_task(p)).to_dict()["motion"]
    j = mo["joints"]["j1"]
    t = np.array(mo["times_s"])
    tau, w = (
        np.abs(np.array(mo["joint_torque_Nm"])[:, 0]),
        np.abs(np.array(mo["speed_rad_s"])[:, 0]),
    )
    f = tau**3 * w  # the cubic mean by an independent trapezoidal sum
    num = sum((f[k] + f[k + 1]) / 2 * (t[k + 1] - t[k]) for k in range(len(t) - 1))
    den = sum((w[k] + w[k + 1]) / 2 * (t[k + 1] - t[k]) for k in range(len(t) - 1))
    assert j["gear_average_torque_Nm"] == pytest.approx((num / den) ** (1 / 3), rel=1e-9)
    assert j["rms_torque_Nm"] < 9.0 < j["gear_average_torque_Nm"]
    failed = [c["check"] for c in j["checks"] if c["status"] == "failed"]
    assert failed == ["gearhead average output torque (cubic mean, speed-weighted)"]
    assert j["gear_life_L10_h"] > 0


@pytest.mark.parametrize("masses", [False, True])
def test_the_search_sizes_strain_wave_gears_by_the_cubic_mean(tmp_path, cat, masses):
    """The same swing as a search over a few SHG units (the drives' masses in the model, or
    counted): the SHG-14-50, whose RMS passes, is left out for its average torque; the answer
    equals brute force."""
    from motorsel.search.coupled import CYCLE_REASON
    from motorsel.search.prune import WAVE_AVERAGE_REASON

    cands = [SHG_14_50] + [
        f"alliedmotion-MF0060008_300V+harmonicdrive-SHG-{g}-2UH"
        for g in ("14-80", "17-50", "17-80")
    ]
    p = tmp_path / "swing-search.toml"
    p.write_text(
        SWING.replace("[task]", f"[robot]\ndrive_masses = {str(masses).lower()}\n[task]")
        + f'[search]\nmode = "intermittent"\ntop = 3\ncandidates = {json.dumps(cands)}\n'
    )
    task = load_task(p, cat)
    r = search(task, cat, top=3)
    assert r.feasible and all(x.drives["j1"].drive != SHG_14_50 for x in r.ranking)
    assert r.rejected["j1"].get(CYCLE_REASON if masses else WAVE_AVERAGE_REASON) == 1
    prob, brute = _brute(task, cat)
    assert r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-12)


# ------------------------------------------------------------------- load cases: emergency stop

ESTOP = """
[robot.planar]
lengths_m = [1.0]
masses_kg = [0.001]
com_fraction = [0.5]
[robot]
gravity = [0.0, 0.0, -9.81]
drive_masses = {masses}
[task]
space = "translation"
payload_kg = 25.0
configurations = [[0.0]]
[motion]
waypoints = [[0.0], [1.0]]
max_speed_rad_s = 0.5
max_accel_rad_s2 = 0.5
sample_s = 0.01
{case}
[gear_efficiency]
"harmonicdrive-SHG-*" = 0.7
[gear_mass]
"harmonicdrive-SHG-17-*" = 1.0
"harmonicdrive-SHG-20-*" = 1.38
"harmonicdrive-SHG-25-*" = 2.1
"""
STOP = '[[load_case]]\nkind = "emergency_stop"\nstop_time_s = 0.1\ncount = {count}\n'
SHG17 = "alliedmotion-MF0060008_300V+harmonicdrive-SHG-17-120-2UH"


def _estop(tmp_path, *, count=1000, masses=False, case=True, tail=""):
    p = tmp_path / f"estop-{count}-{masses}-{case}.toml"
    p.write_text(
        ESTOP.format(masses=str(masses).lower(), case=STOP.format(count=count) if case else "")
        + tail
    )
    return p


def test_an_emergency_stop_fails_on_the_momentary_peak(tmp_path, cat, capsys):
    """25 kg at 1 m in a horizontal plane (no gravity torque), stopped from 0.5 rad/s in 0.1 s:
    the joint torque is m L^2 qdd = 25 x 1 x 5 = 125 N*m, above the SHG-17-120's 112 N*m
    momentary peak; its motor side, braking, sees i eta tau_m = eta^2 x 125 + eta i^2 J x 5 N*m.
    The allowed number of such stops, 1e4 / 2 / (n_in / 60 x t) with n_in = 0.5 x 120 rad/s,
    is 5,236: 1,000 are met, 10,000 fail."""
    tail = f'[drives.j1]\ndrive = "{SHG17}"\nmode = "intermittent"\n'
    res = evaluate(load_task(_estop(tmp_path, tail=tail))).to_dict()
    assert res["motion"]["joints"]["j1"]["status"] != "failed"  # the cycle alone passes
    (case,) = res["load_cases"]
    j = case["joints"]["j1"]
    assert j["peak_torque_Nm"] == pytest.approx(125.0, rel=1e-3)  # (the link's 1 g adds 0.03 %)
    g, m = cat.gears["harmonicdrive-SHG-17-120-2UH"], cat.motors["alliedmotion-MF0060008_300V"]
    J = (m.values["rotor_inertia_gcm2"] + g.values["inertia_gcm2"]) * 1e-7
    tau = j["peak_torque_Nm"]
    assert j["peak_motor_side_torque_Nm"] == pytest.approx(
        0.49 * tau + 0.7 * 120**2 * J * 5.0, rel=1e-9
    )
    assert j["failed"] == [
        "load case 1: gearhead output peak torque (momentary peak) 125 N*m > 112 N*m"
    ]
    n_in = 0.5 * 120 * 60 / (2 * np.pi)
    allowed = 1e4 / 2 / (n_in / 60 * 0.1)
    peaks = next(c for c in j["checks"] if c["check"].endswith("allowed momentary peaks"))
    assert peaks["value"] == pytest.approx(allowed, rel=1e-12) and peaks["status"] == "met"
    assert round(allowed) == 5236
    res = evaluate(load_task(_estop(tmp_path, count=10_000, tail=tail))).to_dict()
    peaks = next(
        c
        for c in res["load_cases"][0]["joints"]["j1"]["checks"]
        if c["check"].endswith("allowed momentary peaks")
    )
    assert peaks["status"] == "failed"
    assert main(["evaluate", str(_estop(tmp_path, tail=tail))]) == 0
    out = capsys.readouterr().out
    assert (
        "failed: load case 1: gearhead output peak torque (momentary peak) 125 N*m > 112 N*m" in out
    )
    # the report's load-case table: the check with its limit and share, 125 / 112 = 112 %
    rep = tmp_path / "rep"
    assert main(["evaluate", str(_estop(tmp_path, tail=tail)), "--report", str(rep)]) == 0
    html = (rep / "report.html").read_text()
    assert (
        "<b>FAILED: gearhead output peak torque (momentary peak) 125 N*m &gt; 112 N*m (112 %)</b>"
        in html
    )
    assert "met: allowed momentary peaks 5236 stops &gt;= 1000 stops (19 %)" in html  # 1000 / 5236
    import openpyxl

    ws = openpyxl.load_workbook(rep / "report.xlsx")["Load cases"]
    rows = [[c.value for c in r] for r in ws.iter_rows()]
    col = {h: k for k, h in enumerate(rows[0])}
    peak = next(r for r in rows[1:] if "momentary peak" in str(r[col["check"]]))
    assert peak[col["limit"]] == 112 and peak[col["status"]] == "failed"
    assert peak[col["used [%]"]] == pytest.approx(100 * peak[col["value"]] / 112)


@pytest.mark.parametrize("masses", [False, True])
def test_the_search_sizes_for_the_emergency_stop(tmp_path, cat, masses):
    """Only the emergency stop rejects the SHG-17-120 (the cycle alone takes it): with the load
    case the search takes a larger unit, equal to brute force, with and without drive masses."""
    cands = [SHG17] + [
        f"alliedmotion-MF0060008_300V+harmonicdrive-SHG-{s}-2UH" for s in ("20-120", "25-120")
    ]
    tail = f'[search]\nmode = "intermittent"\ntop = 2\ncandidates = {json.dumps(cands)}\n'
    plain = search(load_task(_estop(tmp_path, masses=masses, case=False, tail=tail), cat), cat)
    assert plain.ranking[0].drives["j1"].drive == SHG17  # without the stop, the lightest
    task = load_task(_estop(tmp_path, masses=masses, tail=tail), cat)
    r = search(task, cat, top=2)
    assert r.feasible and all(x.drives["j1"].drive != SHG17 for x in r.ranking)
    if not masses:
        assert r.rejected["j1"].get("fails load case 1 (an emergency stop)") == 1
    prob, brute = _brute(task, cat)
    expected = [b[0] for b in family_ranking(prob, brute, 2)]
    assert [x.objective for x in r.ranking] == pytest.approx(expected)


@pytest.mark.parametrize("masses", [False, True])
def test_the_search_counts_a_strain_wave_gears_allowed_peaks(tmp_path, cat, masses):
    """10,000 stops asked: the SHG units allow 1e4 / (2 n_in / 60 t) at their input speed (an
    SHG-17-120 from 0.5 rad/s in 0.1 s: 5,236, by hand above), fewer at a higher ratio; the
    search rejects by that count as brute force does, screened with and without the drives'
    masses counted."""
    cands = [f"alliedmotion-MF0060008_300V+harmonicdrive-SHG-{s}-2UH"
             for s in ("17-120", "20-50", "20-120", "25-50", "25-120")]  # fmt: skip
    tail = f'[search]\nmode = "intermittent"\ntop = 2\ncandidates = {json.dumps(cands)}\n'
    task = load_task(_estop(tmp_path, count=10_000, masses=masses, tail=tail), cat)
    r = search(task, cat, top=2)
    prob, brute = _brute(task, cat)
    expected = [b[0] for b in family_ranking(prob, brute, 2)]
    assert [x.objective for x in r.ranking] == pytest.approx(expected)
    assert all(x.drives["j1"].drive.endswith("-50-2UH") for x in r.ranking)  # (the 120s: too few)


@pytest.mark.parametrize(
    ("case", "words"),
    [
        ('[[load_case]]\nkind = "crash"\nstop_time_s = 0.1\n', "load_case[0].kind: got 'crash'"),
        ('[[load_case]]\nkind = "emergency_stop"\nstop_time_s = 0.0\n', "stop_time_s"),
        (
            '[[load_case]]\nkind = "emergency_stop"\nstop_time_s = 0.1\nposes = [[0.0]]\n',
            "give poses and speed_rad_s together",
        ),
        ('[[load_case]]\nkind = "emergency_stop"\nstop_time_s = 0.1\nspeed = 1\n', "speed"),
    ],
)
def test_bad_load_cases(tmp_path, capsys, case, words):
    p = tmp_path / "bad.toml"
    p.write_text(
        ESTOP.format(masses="false", case=case)
        + f'[drives.j1]\ndrive = "{SHG17}"\nmode = "intermittent"\n'
    )
    assert main(["evaluate", str(p)]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_an_emergency_stop_from_given_poses_and_speeds(tmp_path):
    """poses and speed_rad_s instead of the motion: stopped from +-0.5 rad/s at the pose, the
    same 125 N*m (two states, both signs)."""
    case = (
        '[[load_case]]\nkind = "emergency_stop"\nstop_time_s = 0.1\nposes = [[0.3]]\n'
        "speed_rad_s = [0.5]\n"
    )
    p = tmp_path / "poses.toml"
    p.write_text(
        ESTOP.format(masses="false", case=case)
        + f'[drives.j1]\ndrive = "{SHG17}"\nmode = "intermittent"\n'
    )
    (res,) = evaluate(load_task(p)).to_dict()["load_cases"]
    assert res["states"] == 2
    assert res["joints"]["j1"]["peak_torque_Nm"] == pytest.approx(125.0, rel=1e-3)


def test_strain_wave_life_against_the_tasks_life_h(tmp_path, cat):
    """[motion] life_h: the SHG-14-80's L10 on the swing, 10,000 h x (T_N / T_av)^3 x (2000 /
    n_av) with its rated 10 N*m and the cycle's mean input speed (80 x pi rad over 3.19 + 9 s),
    recomputed here; a life_h 1 % above it fails, 1 % below is met; the search leaves the unit
    out for it with the reason."""
    from motorsel.search.prune import LIFE_REASON

    drive = "alliedmotion-MF0060008_300V+harmonicdrive-SHG-14-80-2UH"

    def run(life_h):
        p = tmp_path / f"life-{life_h}.toml"
        text = SWING.replace("dwell_s = 9.0", f"dwell_s = 9.0\nlife_h = {life_h}")
        p.write_text(text + f'[drives.j1]\ndrive = "{drive}"\nmode = "intermittent"\n')
        return evaluate(load_task(p)).to_dict()["motion"]

    mo = run(1000.0)
    j = mo["joints"]["j1"]
    t = np.array(mo["times_s"])
    n_av = 80 * np.pi / (t[-1] - t[0] + 9.0) * 60 / (2 * np.pi)  # [rpm]: pi rad in the cycle
    life = 10_000 * (10.0 / j["gear_average_torque_Nm"]) ** 3 * (2000 / n_av)
    assert j["gear_life_L10_h"] == pytest.approx(life, rel=1e-6)
    for need, status in ((1.01 * life, "failed"), (0.99 * life, "met")):
        c = next(
            c for c in run(need)["joints"]["j1"]["checks"] if c["check"] == "gearhead life L10"
        )
        assert c["status"] == status and c["limit"] == pytest.approx(need)
    p = tmp_path / "life-search.toml"
    p.write_text(
        SWING.replace("[task]", "[robot]\ndrive_masses = false\n[task]").replace(
            "dwell_s = 9.0", f"dwell_s = 9.0\nlife_h = {1.01 * life}"
        )
        + f'[search]\nmode = "intermittent"\ncandidates = ["{drive}"]\n'
    )
    r = search(load_task(p, cat), cat, top=1)
    assert not r.feasible and r.rejected["j1"].get(LIFE_REASON) == 1


@pytest.mark.parametrize("masses", [False, True])
def test_the_torque_margin_holds_along_the_motion(tmp_path, cat, masses):
    """[task] torque_margin = 0.3 holds for the motion's peaks too: lowering 0.25 kg needs
    9.81 (0.25 x 0.1 + 0.051 x 0.05) = 0.2703 N*m of the GP 16 A, within its 0.375 N*m but
    not within 0.7 x 0.375 = 0.2625 N*m: failed in evaluate; the search (decoupled and with
    the drives' masses) leaves it out and equals brute force."""
    need = G * (0.25 * L + M_LINK * COM * L)
    p = _task(tmp_path, masses=masses, drives=GP16A)
    p.write_text(
        p.read_text().replace(f"payload_kg = {PAYLOAD}", "payload_kg = 0.25\ntorque_margin = 0.3")
    )
    j = evaluate(load_task(p)).to_dict()["motion"]["joints"]["j1"]
    gear = next(c for c in j["checks"] if c["check"].startswith("gearhead output peak torque"))
    assert "30 % torque margin" in gear["check"] and gear["status"] == "failed"
    assert gear["limit"] == pytest.approx(0.7 * 0.375) and gear["value"] == pytest.approx(need)
    others = [f"{m}+{g}" for m, g in cat.pairs() if m == "maxon-110064"][:8]
    cands = json.dumps(sorted({GP16A, *others}))
    q = _task(tmp_path, masses=masses, search=f"candidates = {cands}\n")
    q.write_text(
        q.read_text().replace(f"payload_kg = {PAYLOAD}", "payload_kg = 0.25\ntorque_margin = 0.3")
    )
    task = load_task(q, cat)
    r = search(task, cat, top=3)
    assert all(x.drives["j1"].drive != GP16A for x in r.ranking)
    prob, brute = _brute(task, cat)
    assert brute and r.feasible
    expected = [b[0] for b in family_ranking(prob, brute, 3)]
    assert [x.objective for x in r.ranking] == pytest.approx(expected)
    no_margin = load_task(_task(tmp_path, masses=masses, drives=GP16A), cat)
    assert no_margin.torque_margin == 0


def test_a_trapezoids_corner_samples_keep_full_acceleration_at_full_speed():
    """The end of the acceleration phase (full speed, full acceleration) and the start of the
    deceleration are samples with those values, so the hardest instants of the law are in the
    motion's checks even where no grid point lands on them."""
    from motorsel.task.motion import read_motion

    mo = read_motion(
        {
            "waypoints": [[0.0], [1.0]],
            "max_speed_rad_s": 1.0,
            "max_accel_rad_s2": 3.0,
            "sample_s": 0.07,
        },  # fmt: skip
        1,
    )
    w, a = mo.velocities[:, 0], mo.accelerations[:, 0]
    full = np.isclose(np.abs(w), 1.0) & np.isclose(np.abs(a), 3.0)
    assert np.any(full & (a > 0)) and np.any(full & (a < 0))
    # the corners are at 1/3 s and 1 s (1/3 s to full speed, 2/3 s cruising)
    assert mo.times[full & (a > 0)][0] == pytest.approx(1 / 3)
    assert mo.times[full & (a < 0)][0] == pytest.approx(1.0)


def test_mixed_supply_voltages_are_said(tmp_path, capsys):
    """Without a common supply voltage the search judges each motor at its own nominal voltage:
    the text says so in one line with the voltages rank 1 mixes, the JSON's settings per joint,
    the report in a note; with [search] voltage_V none of it."""
    from conftest import REPO

    task = REPO / "examples" / "search-planar2" / "task.toml"
    assert main(["search", str(task), "--top", "1", "--report", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("  supply:"))
    assert "each motor is judged at its own nominal voltage" in line and " V)" in line
    rec = json.loads((tmp_path / "r" / "result.json").read_text())
    assert set(rec["settings"]["supply"].values()) == {"the motor's nominal"}
    assert (
        "Supply: no common supply voltage was given" in (tmp_path / "r" / "report.html").read_text()
    )
    p = tmp_path / "bus.toml"
    p.write_text(task.read_text().replace("[search]", "[search]\nvoltage_V = 12"))
    assert main(["search", str(p), "--top", "1"]) == 0
    assert "supply:" not in capsys.readouterr().out


# ------------------------------------------------------------------------ [drive_extras]

EXTRAS = """
[robot.planar]
lengths_m = [0.1, 0.1]
masses_kg = [0.051, 0.051]
com_fraction = [0.5, 0.5]
[robot]
drive_masses = true
[task]
space = "translation"
payload_kg = 0.2
configurations = [[0.3, 0.5]]
{extras}
[drives.j1]
drive = "{d}"
mode = "intermittent"
[drives.j2]
drive = "{d}"
mode = "intermittent"
"""


def test_drive_extras_count_in_the_drives_mass_by_hand(tmp_path, capsys):
    """30 g of housing and encoder at j2 (the elbow): the drive weighs 82 g, and joint 1 holds
    0.03 x 9.81 x 0.1 x cos(0.3) N*m more (the extra sits at the elbow, 0.1 m out)."""
    torques = {}
    for name, extras in (
        ("plain", ""),
        ("extras", '[drive_extras]\nj2 = { mass_kg = 0.03, what = "housing and encoder" }'),
    ):
        p = tmp_path / f"{name}.toml"
        p.write_text(EXTRAS.format(extras=extras, d=GP16A))
        res = evaluate(load_task(p)).to_dict()
        torques[name] = res["configurations"][0]["torque_required_Nm"]
        if name == "extras":
            assert res["drives"]["j2"]["mass_kg"] == pytest.approx(0.052 + 0.03)
            assert main(["evaluate", str(p)]) == 0
            assert "includes 30 g of drive extras (housing and encoder" in capsys.readouterr().out
    assert abs(torques["extras"][0]) - abs(torques["plain"][0]) == pytest.approx(
        0.03 * 9.81 * 0.1 * np.cos(0.3), rel=1e-9
    )
    assert torques["extras"][1] == pytest.approx(torques["plain"][1], abs=1e-12)


def test_the_search_counts_drive_extras_and_says_so(tmp_path, cat, capsys):
    """A search with 50 g of extras at every joint (drive masses counted): every ranked drive's
    mass is its parts' plus 50 g, the answer equals brute force; a frameless motor without
    extras is flagged 'add housing'."""
    pool = sorted(
        {
            f"{m}+{g}"
            for m, g in cat.pairs()
            if m.startswith(("maxon-DCX1", "maxon-DCX22", "faulhaber-2"))
        }
    )
    others = [str(x) for x in np.random.default_rng(5).choice(pool, 16, replace=False)]
    text = EXTRAS.split("[drives.j1]")[0].format(extras='[drive_extras]\n"*" = 0.05', d="")
    text += "[targets]\nvelocity_isotropic = 0.05\n"
    text += f'[search]\nmode = "intermittent"\ntop = 2\ncandidates = {json.dumps(others)}\n'
    p = tmp_path / "s.toml"
    p.write_text(text)
    task = load_task(p, cat)
    r = search(task, cat, top=2)
    assert r.feasible
    for x in r.ranking:
        for d in x.drives.values():
            parts = sum(q["mass_kg"] for q in d.parts)
            assert d.mass_kg == pytest.approx(parts + 0.05, abs=1e-12)
    prob, brute = _brute(task, cat)
    assert r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-12)
    assert main(["search", str(p)]) == 0
    assert "includes 50 g of drive extras" in capsys.readouterr().out
    # a frameless motor without extras
    q = _estop(
        tmp_path,
        case=False,
        tail=f'[search]\nmode = "intermittent"\ntop = 1\ncandidates = ["{SHG17}"]\n',
    )
    assert main(["search", str(q)]) == 0
    assert "add housing: a frameless motor" in capsys.readouterr().out


def test_drive_extras_that_match_no_joint_are_refused(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text(EXTRAS.format(extras="[drive_extras]\nelbow = 0.1", d=GP16A))
    assert main(["evaluate", str(p)]) == 2
    err = capsys.readouterr().err
    assert (
        "drive_extras.elbow: matches no actuated joint" in err
        and len(err.strip().splitlines()) == 1
    )


# ------------------------------------------------------------------- load cases: rated payload

RATED = """
[robot.planar]
lengths_m = [0.3, 0.25]
masses_kg = [0.2, 0.15]
com_fraction = [0.5, 0.5]
[robot]
drive_masses = {masses}
[task]
space = "translation"
payload_kg = 0.1
configurations = [[0.3, 0.5]]
[[load_case]]
kind = "rated_payload"
payload_kg = 0.5
accel_rad_s2 = [4.0, 6.0]
{where}
"""


def test_rated_payload_is_the_worst_corner_of_the_acceleration_box(tmp_path):
    """At each pose, from rest, the largest |tau_i| over |qdd_k| <= a_k is |g_i| + sum |M_ik| a_k:
    checked against every corner of the box by inverse dynamics (independently), at 20 drawn
    poses within the limits; and by hand for one link: m g L + m L^2 a."""
    from motorsel.load_cases import stop_torques

    p = tmp_path / "rated.toml"
    p.write_text(
        RATED.format(masses="false", where="samples = 20\nseed = 3")
        + f'[drives.j1]\ndrive = "{GP16A}"\nmode = "intermittent"\n'
        + f'[drives.j2]\ndrive = "{GP16A}"\nmode = "intermittent"\n'
    )
    task = load_task(p)
    (case,) = task.load_cases
    assert case.poses.shape == (20, 2)
    q, qd, qdd, tau = stop_torques(task, case, None)
    robot = task.robot
    loaded = robot.loaded_model(0.5, None)
    for k, pose in enumerate(case.poses):
        mine = np.abs(tau[2 * k : 2 * k + 2]).max(axis=0)
        corners = [
            robot.inverse_dynamics(loaded, pose, np.zeros(2), np.array([s1 * 4.0, s2 * 6.0]))
            for s1 in (1, -1)
            for s2 in (1, -1)
        ]
        assert mine == pytest.approx(np.abs(corners).max(axis=0), rel=1e-12)
    # one link, horizontal: 2 kg at 0.5 m, 4 rad/s^2 -> 2 x 9.81 x 0.5 + 2 x 0.25 x 4 = 11.81
    one = tmp_path / "one.toml"
    one.write_text(
        '[robot.planar]\nlengths_m = [0.5]\nmasses_kg = [1e-6]\n[task]\nspace = "translation"\n'
        "payload_kg = 0.1\nconfigurations = [[0.0]]\n"
        '[[load_case]]\nkind = "rated_payload"\npayload_kg = 2.0\naccel_rad_s2 = 4.0\n'
        "poses = [[0.0]]\n"
        f'[drives.j1]\ndrive = "{SHG17}"\nmode = "intermittent"\n'
        '[gear_efficiency]\n"harmonicdrive-SHG-*" = 0.7\n[gear_mass]\n"harmonicdrive-SHG-*" = 1.0\n'
    )
    (res,) = evaluate(load_task(one)).to_dict()["load_cases"]
    j = res["joints"]["j1"]
    assert j["peak_torque_Nm"] == pytest.approx(2 * 9.81 * 0.5 + 2 * 0.25 * 4, rel=1e-5)
    gear = next(c for c in j["checks"] if "gearhead output peak torque" in c["check"])
    assert gear["limit"] == pytest.approx(70.0) and gear["status"] == "met"


@pytest.mark.parametrize("masses", [False, True])
def test_the_search_sizes_for_the_rated_payload(tmp_path, cat, masses):
    """A rated 0.5 kg anywhere (poses drawn within the limits) with the cycle-free task: the
    search equals brute force, with and without drive masses; the case rejects drives the
    task's own pose would take."""
    pool = sorted(
        {f"{m}+{g}" for m, g in cat.pairs() if m.startswith(("maxon-DCX22", "faulhaber-3"))}
    )
    cands = [str(x) for x in np.random.default_rng(2).choice(pool, 20, replace=False)]
    search_text = f'[search]\nmode = "intermittent"\ntop = 2\ncandidates = {json.dumps(cands)}\n'
    p = tmp_path / f"rated-{masses}.toml"
    p.write_text(RATED.format(masses=str(masses).lower(), where="samples = 12") + search_text)
    task = load_task(p, cat)
    r = search(task, cat, top=2)
    prob, brute = _brute(task, cat)
    assert brute and r.feasible
    expected = [b[0] for b in family_ranking(prob, brute, 2)]
    assert [x.objective for x in r.ranking] == pytest.approx(expected)
    plain = tmp_path / f"plain-{masses}.toml"
    plain.write_text(
        RATED.split("[[load_case]]")[0].format(masses=str(masses).lower()) + search_text
    )
    r0 = search(load_task(plain, cat), cat, top=1)
    assert r0.ranking[0].objective < r.ranking[0].objective  # the case asks more


# ------------------------------------------------ review findings: load cases in the search


def test_a_load_case_with_drive_masses_is_not_screened_without_them(tmp_path, cat):
    """A rated payload at a pose where the elbow drive's mass lowers joint 1's torque (elbow
    behind the base, tip in front): screened without the masses the GP 16 A at joint 1 was
    rejected and the search said infeasible; the exact check with the masses passes it, and the
    search now equals brute force."""
    j2 = "maxon-110089+maxon-144005"
    p = tmp_path / "behind.toml"
    p.write_text(
        "[robot.planar]\nlengths_m = [0.1, 0.3]\nmasses_kg = [0.001, 0.001]\n"
        "com_fraction = [0.5, 0.5]\n[robot]\ndrive_masses = true\n[task]\n"
        'space = "translation"\npayload_kg = 0.214\nconfigurations = [[1.5707963, 0.0]]\n'
        '[[load_case]]\nkind = "rated_payload"\naccel_rad_s2 = 0.0\n'
        "poses = [[3.14159265, 3.14159265]]\n"
        f"[search.joints.j1]\ncandidates = {json.dumps([GP16A])}\n"
        f"[search.joints.j2]\ncandidates = {json.dumps([j2])}\n"
        '[search]\nmode = "intermittent"\ntop = 1\n'
    )
    task = load_task(p, cat)
    r = search(task, cat, top=1)
    prob, brute = _brute(task, cat)
    assert brute and r.feasible and r.ranking[0].objective == pytest.approx(brute[0][0])


def test_a_load_case_whose_gear_limit_is_missing_is_not_ranked(tmp_path, cat):
    """Load cases without a motion, in line mode (which holds no gearhead torque limit): the
    rated payload's gearhead check cannot be made, so no drive is ranked by default."""
    others = [f"{m}+{g}" for m, g in cat.pairs() if m == "maxon-110064"][:10]
    p = tmp_path / "line.toml"
    p.write_text(
        "[robot.planar]\nlengths_m = [0.1]\nmasses_kg = [0.051]\ncom_fraction = [0.5]\n"
        '[robot]\ndrive_masses = false\n[task]\nspace = "translation"\npayload_kg = 0.2\n'
        'configurations = [[1.4]]\n[[load_case]]\nkind = "rated_payload"\naccel_rad_s2 = 2.0\n'
        f'poses = [[0.0]]\n[search]\nmode = "line"\ntop = 1\ncandidates = {json.dumps(others)}\n'
    )
    r = search(load_task(p, cat), cat, top=1)
    assert not r.ranking
    assert any(
        k.startswith("not checked: no torque limit of the gearhead") for k in r.rejected["j1"]
    )


def test_a_strain_wave_gear_without_a_life_basis_is_not_ranked_when_a_life_is_asked(
    tmp_path, cat, monkeypatch
):
    """With [motion] life_h, a strain-wave row whose life basis is missing (a user's row; the
    shipped ones have it) cannot have its life checked: not ranked by default, named."""
    from motorsel import motion as motion_module
    from motorsel.search.candidates import NO_LIFE_BASIS

    monkeypatch.setattr(
        motion_module, "wave_basis", lambda g: (None, None, None, "no rated_torque_Nm")
    )
    drive = "alliedmotion-MF0060008_300V+harmonicdrive-SHG-14-80-2UH"
    p = tmp_path / "nolife.toml"
    p.write_text(
        SWING.replace("[task]", "[robot]\ndrive_masses = false\n[task]").replace(
            "dwell_s = 9.0", "dwell_s = 9.0\nlife_h = 1000"
        )
        + f'[search]\nmode = "intermittent"\ncandidates = ["{drive}"]\n'
    )
    r = search(load_task(p, cat), cat, top=1)
    assert not r.ranking
    assert any(k.startswith(NO_LIFE_BASIS) for k in r.rejected["j1"])


THREE_LINK = """
[robot.planar]
lengths_m = [0.25, 0.2, 0.15]
masses_kg = [0.2, 0.15, 0.1]
[robot]
drive_masses = true
[task]
space = "translation"
payload_kg = 0.2
configurations = [[0.4, -0.6, 0.5]]
{motion}
{case}
[search]
mode = "intermittent"
top = 2
unchecked = "allow"
"""
_STOP_MOTION = """[motion]
waypoints = [[0.4, -0.6, 0.5], [1.2, -1.4, 1.0]]
max_speed_rad_s = 2.0
max_accel_rad_s2 = 8.0
sample_s = 0.02"""
_INTERVAL_CASES = {
    "emergency stop": ('[[load_case]]\nkind = "emergency_stop"\nstop_time_s = 0.05\n',
                       _STOP_MOTION),
    "rated payload": ('[[load_case]]\nkind = "rated_payload"\npayload_kg = 0.6\n'
                      "accel_rad_s2 = 6.0\nsamples = 8\n", ""),
}  # fmt: skip


def interval_case_task(path, cat, kind: str, seed: int):
    """THREE_LINK with the load case `kind` of `_INTERVAL_CASES` (and its motion), the drives'
    masses counted, over 5 maxon DCX drives drawn by `seed` and the GP 16 A drive."""
    case, motion = _INTERVAL_CASES[kind]
    pool = sorted({f"{m}+{g}" for m, g in cat.pairs()
                   if m.startswith(("maxon-DCX1", "maxon-DCX2"))})  # fmt: skip
    rng = np.random.default_rng(seed)
    cands = [str(x) for x in rng.choice(pool, 5, replace=False)] + [GP16A]
    path.write_text(THREE_LINK.format(motion=motion, case=case)
                    + f"candidates = {json.dumps(cands)}\n")  # fmt: skip
    return load_task(path, cat)


@pytest.mark.parametrize("kind", list(_INTERVAL_CASES))
def test_the_load_case_screen_with_drive_masses_drops_only_what_fails_at_every_mass(
    tmp_path, cat, kind
):
    """With the drives' masses counted, a load case's torques are affine in the masses: the
    interval screen drops the candidates that fail at every mass the other joints allow. Here
    it drops some; none of them is in any feasible set brute force finds over the whole pool
    (every assignment checked exactly, the masses as they are), and the search's ranking equals
    brute force's."""
    from collections import Counter

    from motorsel.search.prune import load_case_interval_screen

    task = interval_case_task(tmp_path / "t.toml", cat, kind, seed=7)
    prob, brute = _brute(task, cat)
    assert brute, "no feasible set: the case is too hard to test anything"
    in_feasible = [{prob.cands[i][c[i]].id for _, c in brute} for i in range(prob.n)]
    expected = [b[0] for b in family_ranking(prob, brute, 2)]
    before = [list(map(str, (cs[k].id for k in range(len(cs))))) for cs in prob.cands]
    rejected = [Counter() for _ in range(prob.n)]
    load_case_interval_screen(prob, rejected)
    after = [{cs[k].id for k in range(len(cs))} for cs in prob.cands]
    dropped = [set(b) - a for b, a in zip(before, after, strict=True)]
    assert sum(map(len, dropped)) > 0  # (the screen does something here)
    for i in range(prob.n):
        assert not dropped[i] & in_feasible[i], (i, dropped[i] & in_feasible[i])
    r = search(task, cat, top=2)
    assert [x.objective for x in r.ranking] == pytest.approx(expected)


def test_the_interval_screen_keeps_a_drive_that_a_heavier_neighbour_lets_pass(tmp_path, cat):
    """The elbow drive's mass counterbalances the payload at joint 1 (elbow behind the base,
    tip in front): the small joint-1 drives fail with a light elbow drive and with the masses'
    midpoint, and pass with a heavy one. The interval screen must keep them (their least
    |torque| over the masses' box is below their rating), and the search's best equal brute
    force's (a screen that judged the midpoint alone left the search infeasible here)."""
    pairs = cat.pairs()

    def drives(prefix, n, seed):
        pool = sorted({f"{m}+{g}" for m, g in pairs if m.startswith(prefix)})
        return [str(x) for x in np.random.default_rng(seed).choice(pool, n, replace=False)]

    j1 = drives("maxon-DCX10", 8, 1)
    j2 = drives("maxon-DCX16", 3, 2) + drives("maxon-DCX32", 3, 3) + drives("maxon-DCX35", 2, 4)
    p = tmp_path / "counterweight.toml"
    p.write_text(
        "[robot.planar]\nlengths_m = [0.1, 0.3]\nmasses_kg = [0.001, 0.001]\n"
        "com_fraction = [0.5, 0.5]\n[robot]\ndrive_masses = true\n[task]\n"
        'space = "translation"\npayload_kg = 0.5\nconfigurations = [[1.5707963, 0.0]]\n'
        '[[load_case]]\nkind = "rated_payload"\naccel_rad_s2 = 0.0\n'
        "poses = [[3.14159265, 3.14159265]]\n"
        f"[search.joints.j1]\ncandidates = {json.dumps(j1)}\n"
        f"[search.joints.j2]\ncandidates = {json.dumps(j2)}\n"
        '[search]\nmode = "intermittent"\ntop = 3\nunchecked = "allow"\n'
    )
    task = load_task(p, cat)
    prob, brute = _brute(task, cat)
    assert brute, "no feasible set: the case tests nothing"
    light = min(prob.cands[1].mass)
    assert all(prob.cands[1][c[1]].mass_kg > light for _, c in brute)  # (only heavy elbows)
    expected = [b[0] for b in family_ranking(prob, brute, 3)]
    r = search(task, cat, top=3)
    assert r.ranking and [x.objective for x in r.ranking] == pytest.approx(expected)


def test_evaluate_lists_every_check_with_its_share_of_the_limit(tmp_path, capsys):
    """`evaluate --checks`: every check of the motion, met ones too, with value / limit in %:
    lowering 0.5 kg the gearhead's output carries 0.5155 N*m of its 0.375 N*m (137 %, by hand
    0.5155 / 0.375 = 1.375), the motor side's RMS against its continuous torque likewise."""
    from motorsel.cli import main

    p = _task(tmp_path, lowering=True, drives=GP16A)
    assert main(["evaluate", str(p), "--checks"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if "gearhead output peak torque" in ln)
    assert line.split() == ["failed:", "137", "%", "gearhead", "output", "peak", "torque",
                            "0.5155", "N*m", ">", "0.375", "N*m"]  # fmt: skip
    assert main(["evaluate", str(p)]) == 0  # without --checks: the failed and unchecked only
    assert "        met:" not in capsys.readouterr().out
    assert "        met:" in out


def _backdriven(tmp_path, back: float | None, **kw):
    p = _task(tmp_path, **kw)
    if back is not None:
        p.write_text(p.read_text() + f'\n[gear_efficiency_back]\n"maxon-*" = {back}\n')
    return p


@pytest.mark.parametrize("lowering", [True, False])
def test_a_backdriving_efficiency_where_the_load_drives_the_motor(tmp_path, cat, lowering):
    """[gear_efficiency_back] (or a row's efficiency_back): lowering at constant speed the motor
    side sees eta eta_b HOLD = 0.65 x 0.3 x 0.5155 = 0.1005 N*m (by hand) instead of eta^2
    HOLD; raising, HOLD itself whatever eta_b; the gearhead's output carries HOLD either way. The
    text says which efficiency a backdriven gear was judged with."""
    p = _backdriven(tmp_path, 0.3, lowering=lowering, drives=GP16A)
    res = evaluate(load_task(p)).to_dict()
    mo = res["motion"]
    tau, eq = np.array(mo["joint_torque_Nm"])[:, 0], np.array(mo["torque_Nm"])[:, 0]
    k = int(np.argmax(np.abs(tau)))
    assert eq[k] == pytest.approx(0.65 * 0.3 * HOLD if lowering else HOLD, rel=1e-9)
    assert eq[k] == pytest.approx(0.1005 if lowering else 0.5155, abs=5e-5)
    side = mo["joints"]["j1"]["drive_side"]
    assert side["gear_efficiency_back"] == 0.3 and side["gear_efficiency_back_given"]
    assert mo["joints"]["j1"]["peak_torque_Nm"] == pytest.approx(HOLD, rel=1e-9)


def test_the_backdriving_efficiency_in_the_evaluate_text(tmp_path, capsys):
    assert main(["evaluate", str(_backdriven(tmp_path, 0.3, drives=GP16A))]) == 0
    out = capsys.readouterr().out
    assert "backdriven gears (the load driving the motor): the backdriving efficiency at j1 (0.3)" \
        in out
    assert main(["evaluate", str(_task(tmp_path, drives=GP16A))]) == 0
    assert "the forward efficiency assumed (no row gives one)" in capsys.readouterr().out


@pytest.mark.parametrize("masses", [False, True])
def test_the_search_with_a_backdriving_efficiency_equals_brute_force(tmp_path, cat, masses):
    """Lowering 0.2 kg on the A-max 16 110045 with each of its gearheads: with eta_b = 0.3 the
    gear's losses brake more, so lighter drives hold the lowering on their motor side (the
    optimum 0.048 -> 0.046 kg); the search (screens, and the coupled path with the drives'
    masses) equals brute force, which evaluates every drive exactly, with and without it."""
    pairs = sorted(f"{m}+{g}" for m, g in cat.pairs() if m == "maxon-110045")
    best = {}
    for back in (None, 0.3):
        p = _backdriven(tmp_path, back, masses=masses,
                        search=f"candidates = {json.dumps(pairs)}\n")  # fmt: skip
        p.write_text(p.read_text().replace(f"payload_kg = {PAYLOAD}", "payload_kg = 0.2"))
        task = load_task(p, cat)
        r = search(task, cat, top=1)
        _, brute = _brute(task, cat)
        assert r.feasible and brute
        assert r.ranking[0].objective == pytest.approx(brute[0][0], abs=1e-12)
        best[back] = brute[0][0]
    assert best[0.3] < best[None] - 1e-3  # (the efficiency decides here)
