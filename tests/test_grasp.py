"""Grasp measures (grasp paper, G-2 to G-30): LPs against an independent scipy formulation,
the TVMP projection against its constraints and LP maxima, the paper's Cases 1 and 2, the
search against brute force, bad input."""

from __future__ import annotations

import dataclasses
import re
import sys
from pathlib import Path

import numpy as np
import pytest
from reference import brute_force_grasp
from scipy.optimize import linprog

from motorsel.cli import main
from motorsel.envelope import Envelope, four_quadrant
from motorsel.errors import TaskError
from motorsel.grasp.evaluate import evaluate_grasp
from motorsel.grasp.lp import GraspLP
from motorsel.grasp.measures import tvmmp, tvmp
from motorsel.grasp.model import Contact, grasp_matrices
from motorsel.grasp.search import candidates_for, search_grasp
from motorsel.task.grasp import load_grasp_task

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "examples" / "grasp-case1"
CASE2 = ROOT / "examples" / "grasp-case2"


# ---------------------------------------------------------------- an independent formulation


def linprog_alpha(mats, env: Envelope, w, r_hat) -> float | None:
    """(G-28) written again for scipy: the TVS as |tau|, |qdot| in the envelope (four sign rows
    per edge, no auxiliary variables: valid for envelopes closed downwards, as drives' are).
    Variables [f, tau, qdot, rdot, rho, alpha]. None where infeasible."""
    M = mats.T.shape[0]
    nf, ns = mats.n_force, mats.n_slide
    n = nf + 2 * M + 6 + ns + 1
    i_f, i_t, i_q, i_r, i_s, i_a = 0, nf, nf + M, nf + 2 * M, nf + 2 * M + 6, n - 1
    eq, beq, ub, bub = [], [], [], []

    def row(pairs):
        r = np.zeros(n)
        for start, vals in pairs:
            vals = np.atleast_1d(vals)
            r[start : start + len(vals)] = vals
        return r

    for k in range(6):
        eq.append(row([(i_f, mats.W[k])]))
        beq.append(-w[k])
    for j in range(M):
        r = row([(i_f, -mats.T[j])])
        r[i_t + j] = 1.0
        eq.append(r)
        beq.append(mats.g_f[j])
    for K in mats.K_eq:
        eq.append(row([(i_q, K[:M]), (i_r, K[M:])]))
        beq.append(0.0)
    for K, S in zip(mats.K_slide, mats.S_rho, strict=True):
        eq.append(row([(i_q, K[:M]), (i_r, K[M:]), (i_s, S)]))
        beq.append(0.0)
    for K in mats.K_d:
        ub.append(row([(i_q, K[:M]), (i_r, K[M:])]))
        bub.append(0.0)
    for F in mats.friction:
        ub.append(row([(i_f, F)]))
        bub.append(0.0)
    for k in range(6):
        r = np.zeros(n)
        r[i_r + k] = 1.0
        r[i_a] = -r_hat[k]
        eq.append(r)
        beq.append(0.0)
    for j in range(M):
        for (at, aw), b in zip(env.A, env.b, strict=True):
            if at <= 0 and aw <= 0:
                continue  # tau >= 0, qdot >= 0 of the first quadrant: mirrored away here
            assert at >= 0 and aw >= 0  # closed downwards
            for s1 in (1, -1):
                for s2 in (1, -1):
                    r = np.zeros(n)
                    r[i_t + j] = s1 * at
                    r[i_q + j] = s2 * aw
                    ub.append(r)
                    bub.append(b)
    bounds = [(None, None)] * n
    for k in range(nf):
        if mats.nonneg[k]:
            bounds[i_f + k] = (0, None)
    for k in range(ns):
        bounds[i_s + k] = (0, None)
    bounds[i_a] = (0, None)
    c = np.zeros(n)
    c[i_a] = -1.0
    res = linprog(c, A_ub=np.array(ub), b_ub=bub, A_eq=np.array(eq), b_eq=beq, bounds=bounds)
    if res.status == 2:
        return None
    assert res.status == 0, res.message
    return float(res.x[i_a])


_CASE2_TASK = []


def random_grasp(rng):
    """Case 2's hand holding the ball at a random step of the lift, every contact in a random
    state (F, N, S with a random sliding direction, D) with a random mu."""
    if not _CASE2_TASK:
        _CASE2_TASK.append(load_grasp_task(CASE2 / "task.toml"))
    task = _CASE2_TASK[0]
    cfg = task.configurations[int(rng.integers(len(task.configurations)))]
    contacts = []
    for c in cfg.contacts:
        state = "D" if c.link == "base" else str(rng.choice(["F", "F", "N", "S", "D"]))
        contacts.append(
            Contact(
                c.name,
                c.link,
                c.point_m,
                c.normal,
                float(rng.uniform(0.2, 0.8)),
                state,
                sliding=rng.normal(size=3) if state == "S" else None,
            )
        )
    return task.hand, cfg.q, cfg.object_position_m, contacts


def _agreeing_moving_cases(seed: int) -> int:
    """One seeded random grasp: our TVMMP LPs against scipy's linprog (asserted), and how many
    (REFS, direction) pairs give the object some speed."""
    rng = np.random.default_rng(seed)
    hand, q, po, contacts = random_grasp(rng)
    mats = grasp_matrices(hand, q, po, contacts, n_fric=8)
    env = Envelope.from_vertices([[0, 0], [0, 20.0], [0.8, 16.0], [1.2, 0.0]])
    tvs = [four_quadrant(env)] * hand.n
    refs = np.vstack([[0, 0, -1.0, 0, 0, 0] + rng.normal(0, 0.1, 6) for _ in range(2)])
    dirs = rng.normal(size=(3, 6))
    ours = tvmmp(mats, tvs, refs, dirs)
    seen = 0
    for k, w in enumerate(refs):
        for ell, r in enumerate(dirs):
            theirs = linprog_alpha(mats, env, w, r)
            got = ours.alphas[k, ell]
            if theirs is None:
                assert k in ours.unbalanced
            else:
                assert got == pytest.approx(theirs, rel=1e-6, abs=1e-7)
                seen += theirs > 1e-6
    return seen


@pytest.mark.parametrize("seed", range(12))
def test_tvmmp_lp_agrees_with_scipy_on_random_grasps(seed):
    _agreeing_moving_cases(seed)


def test_the_random_grasps_include_moving_ones():
    """The seeded cases above are not all unbalanced or frozen (else they would test little);
    recomputed here, so that the test stands alone (the suite runs in several processes)."""
    seen = [_agreeing_moving_cases(seed) for seed in range(12)]
    assert sum(x > 0 for x in seen) >= 4


def test_the_lp_is_built_once_and_resolved():
    task = load_grasp_task(CASE2 / "task.toml")
    cfg = task.configurations[0]
    mats = grasp_matrices(task.hand, cfg.q, cfg.object_position_m, list(cfg.contacts))
    r = tvmmp(mats, [four_quadrant(task.drives["f1_j1"].envelope)] * 16, task.refs, task.rvds)
    assert r.lps == len(task.rvds)  # one model, one solve per direction


# ---------------------------------------------------------------- the TVMP projection


def _case1():
    task = load_grasp_task(CASE1 / "task.toml")
    cfg = task.configurations[0]
    mats = grasp_matrices(task.hand, cfg.q, cfg.object_position_m, list(cfg.contacts))
    tvs = [four_quadrant(task.drives[j].envelope) for j in task.hand.joints]
    return task, mats, tvs


def test_tvmp_vertices_are_feasible_and_support_values_match_lp_maxima():
    task, mats, tvs = _case1()
    res = tvmp(mats, tvs, task.refs)
    P = res.projection
    lp = GraspLP(mats, tvs, task.refs)
    # every vertex is generable: alpha = 1 is reachable along it (scipy, from scratch)
    env = task.drives["f1_j1"].envelope
    for v in P.vertices[:: max(1, len(P.vertices) // 8)]:
        a = linprog_alpha(mats, env, task.refs[0], v)
        assert a is not None and a >= 1 - 1e-6
    rng = np.random.default_rng(3)
    for _ in range(10):
        u = rng.normal(size=6)
        best = lp.support(u, range(6))
        assert best.ok
        lp_max = float(u @ best.x[lp.layout.rdot])
        assert float((P.vertices @ u).max()) == pytest.approx(lp_max, rel=1e-6, abs=1e-8)


def test_case1_tvmp_is_four_dimensional_as_the_paper_says():
    """Case 1, all F-points: the TVMP lies in the space of [beta, ydot, phidot, thetadot], beta
    the turn about finger 3's knuckle (xdot : zdot = 4 : 1, the paper's beta)."""
    task, mats, tvs = _case1()
    P = tvmp(mats, tvs, task.refs).projection
    assert P.dimension == 4
    assert P.volume() == 0.0 and P.hull_volume() > 0
    B = P.basis
    knuckle = np.array([0.05, 0.0, 0.0])
    r = task.configurations[0].object_position_m - knuckle
    beta = np.r_[np.cross([0, 1, 0], r), 0, 1, 0]  # v = w x (p_o - c), w about +y
    assert beta[0] / beta[2] == pytest.approx(-4.0)
    for v in (beta, np.eye(6)[1], np.eye(6)[3], np.eye(6)[5]):
        v = v / np.linalg.norm(v)
        assert np.linalg.norm(B.T @ v) == pytest.approx(1.0, abs=1e-6)


def test_tvmp_dimension_is_the_rank_of_the_contact_constraints():
    """Independently: with torques inside their limits, the TVMP spans the projection of the
    null space of the contact equations on rdot (linear algebra, no LP)."""
    for name in ("task.toml", "task-yaw.toml"):
        task = load_grasp_task(CASE1 / name)
        cfg = task.configurations[0]
        mats = grasp_matrices(task.hand, cfg.q, cfg.object_position_m, list(cfg.contacts))
        tvs = [four_quadrant(task.drives[j].envelope) for j in task.hand.joints]
        _, s, Vt = np.linalg.svd(mats.K_eq)
        null = Vt[int(np.sum(s > 1e-10)) :]
        rank = np.linalg.matrix_rank(null[:, task.hand.n :], tol=1e-9)
        assert tvmp(mats, tvs, task.refs).projection.dimension == rank
    assert rank == 3  # the yaw-and-flexion hand of task-yaw.toml


def test_case1_sliding_point_moves_the_object_only_towards_plus_x():
    task = load_grasp_task(CASE1 / "task-sliding.toml")
    P = evaluate_grasp(task)[0].tvmp.projection
    assert P.vertices[:, 0].min() >= -1e-9 and P.vertices[:, 0].max() > 0.5
    # the same grasp all F: translation only along y (the paper's first finding)
    fixed = dataclasses.replace(
        task,
        configurations=tuple(
            dataclasses.replace(
                c,
                contacts=tuple(
                    Contact(k.name, k.link, k.point_m, k.normal, k.mu, "F") for k in c.contacts
                ),
            )
            for c in task.configurations
        ),
    )
    Q = evaluate_grasp(fixed)[0].tvmp.projection
    assert Q.dimension == 1
    assert np.abs(Q.vertices[:, [0, 2]]).max() < 1e-9 and np.abs(Q.vertices[:, 1]).max() > 0.1


# ---------------------------------------------------------------- Case 2 (Figs. 8, 9)

sys.path.insert(0, str(CASE2))
from sweep import variant  # noqa: E402


def _curve(task):
    return np.array([r.tvmmp.alpha for r in evaluate_grasp(task)])


def test_case2_tvmmp_rises_then_falls_along_the_lift():
    a = _curve(load_grasp_task(CASE2 / "task.toml"))
    peak = int(np.argmax(a))
    assert 0 < peak < len(a) - 1
    assert np.all(np.diff(a[peak:]) < 0) and a[-1] < 0.8 * a[peak]


def test_case2_tvmmp_grows_with_friction_and_falls_with_weight():
    task = load_grasp_task(CASE2 / "task.toml")
    by_mu = np.array([_curve(variant(task, mu=mu, weight_N=2.0)) for mu in (0.1, 0.3, 0.5)])
    assert np.all(np.diff(by_mu, axis=0) >= -1e-9) and np.any(np.diff(by_mu, axis=0) > 1e-4)
    by_mg = np.array([_curve(variant(task, mu=0.3, weight_N=mg)) for mg in (0.0, 1.0, 2.0, 3.0)])
    assert np.all(np.diff(by_mg, axis=0) <= 1e-9) and np.any(np.diff(by_mg, axis=0) < -1e-4)


def test_case2_sliding_and_frictionless_fingers_give_nearly_the_same_start():
    n = _curve(load_grasp_task(CASE2 / "task.toml"))
    s = _curve(load_grasp_task(CASE2 / "task-sliding.toml"))
    assert np.allclose(n[:5], s[:5], rtol=0.02)


# ---------------------------------------------------------------- search


def test_grasp_search_equals_brute_force_on_a_small_candidate_set():
    from motorsel.catalog import load_catalog

    cat = load_catalog()
    task = load_grasp_task(ROOT / "examples" / "search-grasp" / "task.toml", cat)
    everything, _ = candidates_for(task, cat)
    rng = np.random.default_rng(0)
    pick = rng.choice(len(everything), size=40, replace=False)
    # and two windings each of the example's two lightest answers (one family each)
    twins = [f"maxon-ECXZ13L1KN50N1IL1D{w}A+maxon-GPX16HPKLSL0243CPLW" for w in (419, 488)]
    twins += [f"maxon-ECXZ13M2KN48N1IL1D{w}B+maxon-GPX16HPKLSL0231CPLW" for w in (468, 497)]
    ids = tuple(sorted({everything[i].id for i in pick} | set(twins)))
    small = dataclasses.replace(
        task, joint_filter=dataclasses.replace(task.joint_filter, candidates=ids), top=3
    )
    cands, _ = candidates_for(small, cat)
    brute = brute_force_grasp(small, cands)
    ok = sorted((obj, i) for i, obj, a in brute if a >= small.tvmmp_target)
    assert ok, "the seeded set should hold a feasible drive"
    # the optimum is brute force's; the next ones are brute force's in order, without the
    # drives another no heavier one dominates (a larger envelope: never a worse TVMMP) and
    # without those of a ranked one's families (distinct = "family", the default), which are
    # listed under it, each meeting the target
    import importlib

    from motorsel.search.candidates import family_of

    prune = importlib.import_module("motorsel.search.dominance")
    order, other, arrays = prune.dominance_arrays(cands)
    kept = {cands[int(k)].id for k in [*order[prune.undominated_indices(*arrays)], *other]}
    assert kept == {c.id for c in prune.undominated(cands)}
    by_id = {i: a for i, _, a in brute}
    of = {c.id: c for c in cands}

    def family(a, b):
        return family_of(of[a]) == family_of(of[b])

    def variant(a, b):  # one size: the same mass, the envelope within 2 %
        ea, eb = of[a].envelope, of[b].envelope
        return of[a].mass_kg == of[b].mass_kg and (
            abs(ea.max_torque / eb.max_torque - 1) <= 0.02
            and abs(ea.max_speed / eb.max_speed - 1) <= 0.02
        )

    twins = {}
    for distinct, same in (("family", family), ("variant", variant)):
        expected = []
        for _, i in ok:
            if i in kept and not any(same(i, e) for e in expected):
                expected.append(i)
        twins[distinct] = len([i for _, i in ok if i in kept]) - len(expected)
        got = search_grasp(dataclasses.replace(small, distinct=distinct), cat)
        assert got.ranked[0].drive_id == ok[0][1]
        assert [c.drive_id for c in got.ranked] == expected[:3], distinct
        for c in got.ranked:
            assert all(same(v, c.drive_id) and by_id[v] >= small.tvmmp_target
                       for v in c.variants)  # fmt: skip
        assert all(by_id[c.drive_id] >= small.tvmmp_target for c in got.ranked)
        assert got.checked <= len(cands)
    # the seeded set holds feasible drives of one family, and of one size
    assert twins["family"] >= 2 and twins["variant"] >= 1, twins


# ---------------------------------------------------------------- CLI and bad input


def test_evaluate_cli_prints_the_tvmmp_along_the_lift(capsys):
    assert main(["evaluate", str(CASE2 / "task.toml")]) == 0
    out = capsys.readouterr().out
    assert "TVMMP" in out and out.count("yes") == 10


def _write(tmp_path, text: str) -> Path:
    p = tmp_path / "task.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "old, new, message",
    [
        ('link = "f3_link4"', 'link = "f3_link9"', "f3_link9': not a link of the hand"),
        (
            'state = "F"\n\n[[grasp.contacts]]\nname = "f3-base"',
            'state = "F"\nnormal = [0, 0, 0]\n\n[[grasp.contacts]]\nname = "f3-base"',
            "normal: [0.0, 0.0, 0.0], expected a non-zero 3-vector",
        ),
        ("\nmu = 0.3\n", "\nmu = -0.3\n", "object.mu: -0.3 must be >= 0"),
        (
            "refs_N = [[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]]",
            "refs_N = [[0.0, 0.0, 0.0, 0.0, 0.0, 9.0]]",
            "grasp.refs_N[0]: the contacts cannot balance the wrench",
        ),
        ('state = "F"', 'state = "X"', "grasp.contacts[0].state: 'X', expected one of F, N, S, D"),
    ],
)
def test_bad_grasp_input_is_one_line_and_exit_2(tmp_path, capsys, old, new, message):
    text = (CASE1 / "task.toml").read_text()
    assert old in text
    if "refs_N" in old:  # a frictionless grasp cannot resist a twist about z
        text = text.replace('state = "F"', 'state = "N"')
    p = _write(tmp_path, text.replace(old, new, 1))
    assert main(["evaluate", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err


def test_solve_pose_that_cannot_reach_says_so(tmp_path):
    text = (CASE1 / "task.toml").read_text().replace("[0.171, 0.0, 0.072]", "[0.9, 0.0, 0.072]")
    with pytest.raises(TaskError, match="cannot put every contact on its link point"):
        load_grasp_task(_write(tmp_path, text))


def test_the_benchmark_baseline_gives_the_same_alphas():
    """bench_grasp.py's scipy baseline (the LP's arrays, linprog) and the re-solved HiGHS model
    agree on Case 2."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_grasp import from_scratch, reused

    from motorsel.grasp.evaluate import joint_tvs

    task = load_grasp_task(CASE2 / "task.toml")
    task = dataclasses.replace(task, configurations=task.configurations[::4])
    tvs = joint_tvs(task)
    assert np.allclose(from_scratch(task, tvs), reused(task, tvs), atol=1e-7)


def test_a_urdf_hand_gives_point_jacobians_equal_to_finite_differences():
    pytest.importorskip("example_robot_data")
    from motorsel.robot import Hand, example_robot_path

    hand = Hand.from_urdf(
        example_robot_path("allegro_hand_description/urdf/allegro_right_hand.urdf"),
        None,
        [0, 0, -9.81],
    )
    assert hand.n == 16
    rng = np.random.default_rng(1)
    q = rng.uniform(0, 0.8, hand.n)
    link, local = "link_3.0_tip", np.array([0.01, 0.0, 0.02])

    def point(qq):
        R, t = hand.link_pose(qq, link)
        return t + R @ local

    J = hand.point_jacobian(q, link, point(q))
    eps = 1e-7
    fd = np.array([(point(q + eps * e) - point(q - eps * e)) / (2 * eps) for e in np.eye(16)]).T
    assert np.allclose(J, fd, atol=1e-7)
    assert np.count_nonzero(np.abs(J).sum(axis=0) > 1e-12) == 4  # one finger's joints only


# ---------------------------------------------------------------- reports


def test_grasp_reports_evaluate_and_search(tmp_path, capsys):
    """Both grasp commands write report.html (TVMMP plot and tables), report.xlsx and
    result.json; the numbers are the JSON's; `motorsel report` renders the record again; an
    existing report is only replaced with --force."""
    import json

    import openpyxl

    task = CASE2 / "task.toml"
    out = tmp_path / "ev"
    assert main(["evaluate", str(task), "--report", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rec = json.loads((out / "result.json").read_text())
    html = (out / "report.html").read_text()
    assert rec["kind"] == "grasp-evaluation" and "data:image/svg+xml;base64," in html
    # the task section states the contacts (state, link, point), the REFS and the RVDS
    task_obj = load_grasp_task(task)
    first = task_obj.configurations[0].contacts
    assert [(c["name"], c["state"], c["link"]) for c in rec["contacts"]] == [
        (c.name, c.state, c.link) for c in first
    ]
    assert rec["refs_N"] == task_obj.refs.tolist() and rec["rvds"] == task_obj.rvds.tolist()
    assert html.count("<tr><td>", html.index('id="contacts-table"')) >= len(first)
    assert "REFS: wrenches to balance" in html and "RVDS: object twists asked for" in html
    alphas = [c["grasp"]["tvmmp"] for c in data["configurations"]]
    assert [c["grasp"]["tvmmp"] for c in rec["configurations"]] == alphas
    assert f"{alphas[-1]:.4g}" in html
    wb = openpyxl.load_workbook(out / "report.xlsx")
    rows = list(wb["Configurations"].iter_rows(min_row=2, values_only=True))
    assert [r[3] for r in rows] == pytest.approx(alphas)
    assert main(["evaluate", str(task), "--report", str(out)]) == 2  # exists: needs --force
    assert "--force" in capsys.readouterr().err
    again = tmp_path / "again"
    assert main(["report", str(out / "result.json"), "-o", str(again)]) == 0
    assert (again / "report.html").read_text().count("<tr>") == html.count("<tr>")
    # the header of every record (the arm's too): the versions, when, the format's version;
    # a record of an earlier motorsel (its version alone) still renders, a newer one does not
    from motorsel.record import RECORD_VERSION

    assert rec["record_version"] == RECORD_VERSION and rec["versions"]["motorsel"]
    old = {k: v for k, v in rec.items() if k not in ("record_version", "versions")}
    (tmp_path / "old.json").write_text(json.dumps({**old, "version": "0.1.0"}))
    assert main(["report", str(tmp_path / "old.json"), "-o", str(tmp_path / "o")]) == 0
    assert "motorsel 0.1.0" in (tmp_path / "o" / "report.html").read_text()
    (tmp_path / "new.json").write_text(json.dumps({**rec, "record_version": 99}))
    assert main(["report", str(tmp_path / "new.json"), "-o", str(tmp_path / "n")]) == 2
    assert "record_version 99 is newer" in capsys.readouterr().err

    small = tmp_path / "s.toml"
    text = (ROOT / "examples" / "search-grasp" / "task.toml").read_text()
    small.write_text(text.replace("top = 3", "top = 2"))
    sout = tmp_path / "se"
    assert main(["search", str(small), "--report", str(sout), "--json", "--top", "2"]) == 0
    data = json.loads(capsys.readouterr().out)
    rec = json.loads((sout / "result.json").read_text())
    assert rec["kind"] == "grasp-search" and len(rec["ranked"]) == 2
    assert [c["drive"] for c in rec["ranked"]] == [c["drive"] for c in data["ranked"]]
    assert len(rec["envelopes"]) == 2
    wb = openpyxl.load_workbook(sout / "report.xlsx")
    assert [r[1] for r in wb["Ranking"].iter_rows(min_row=2, values_only=True)] == [
        c["drive"] for c in data["ranked"]
    ]


def test_allegro_pinch_example_and_a_free_spin(tmp_path, capsys):
    """examples/grasp-allegro: a URDF hand with two fingertip contacts balances the ball with a
    3-D translation TVMP; moving the centre off the line through the contacts makes the velocity
    set unbounded (the free spin then moves the centre), and evaluate says so on one line."""
    import json

    pytest.importorskip("example_robot_data")
    task = ROOT / "examples" / "grasp-allegro" / "task.toml"
    assert main(["evaluate", str(task), "--json"]) == 0
    g = json.loads(capsys.readouterr().out)["configurations"][0]["grasp"]
    assert g["feasible"] and g["dimension"] == 3 and g["tvmmp"] > 1.0
    assert g["binding"]["rvds"] == 4  # +z: lifting, against the weight
    off = tmp_path / "off.toml"
    off.write_text(task.read_text().replace("0.1057, 0.0319, 0.00805", "0.1057, 0.0319, 0.0081"))
    assert main(["evaluate", str(off)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(off) in err and "free to move" in err


# ---------------------------------------------------------------- one drive per finger

FINGER_SET = (  # the drives a whole-catalogue search gives the four fingers (see the test below)
    "maxon-ECXZ13L1KN50N1IL1D419A+maxon-GPX16CAKLSL0243CPLW",
    "maxon-ECXZ13M1VF40N1IL1D532A+maxon-GPX16HPKLSL0439CPLW",
    "maxon-ECXZ13M1VF40N1IL1D532A+maxon-GPX14HPKLSL0231CPLW",
    "maxon-DCX06M01EBKL570+maxon-GPX06AAKLSL0221CPLW",
)


def _finger_task(cat, ids=None, top=3):
    task = load_grasp_task(ROOT / "examples" / "search-grasp" / "task.toml", cat)
    jf = (
        task.joint_filter if ids is None else dataclasses.replace(task.joint_filter, candidates=ids)
    )
    return dataclasses.replace(
        task, joint_filter=jf, top=top, assign="finger", configurations=task.configurations[::9]
    )


def test_finger_groups_of_a_hand():
    from motorsel.catalog import load_catalog

    task = _finger_task(load_catalog())
    groups = task.hand.finger_groups()
    assert [g for g, _ in groups] == ["f1", "f2", "f3", "f4"]
    assert [idx for _, idx in groups] == [
        [0, 1, 2, 3],
        [4, 5, 6, 7],
        [8, 9, 10, 11],
        [12, 13, 14, 15],
    ]


def test_search_with_one_drive_per_finger_equals_brute_force():
    """Four candidates at four fingers: all 256 drive sets evaluated exactly against the
    enumeration (with and without the dominance filter); the best set's TVMMP recomputed by
    evaluate with its drives joint by joint."""
    from reference import brute_force_fingers

    from motorsel.catalog import load_catalog
    from motorsel.grasp.evaluate import evaluate_grasp, joint_tvs

    cat = load_catalog()
    small = _finger_task(cat, FINGER_SET)
    cands, _ = candidates_for(small, cat)
    brute = brute_force_fingers(small, list(cands))
    ok = [b for b in brute if b[2] >= small.tvmmp_target]
    assert ok and len(ok) < len(brute)
    for prune in (False, True):
        got = search_grasp(small, cat, prune=prune)
        assert [c.objective for c in got.ranked] == pytest.approx([b[0] for b in ok[:3]])
        assert got.complete and got.checked < len(brute)
    best = got.ranked[0]
    assert tuple(d for d, _, _ in best.by_finger.values()) == ok[0][1]
    envs = {}
    for (_, idx), did in zip(small.hand.finger_groups(), ok[0][1], strict=True):
        env = next(c for c in cands if c.id == did).envelope
        envs.update({small.hand.joints[i]: env for i in idx})
    res = evaluate_grasp(small, joint_tvs(small, envs), with_tvmp=False)
    assert min(r.tvmmp.alpha for r in res) == pytest.approx(min(best.tvmmp), rel=1e-9)
    assert best.mass_total_kg == pytest.approx(
        sum(4 * next(c for c in cands if c.id == d).mass_kg for d in ok[0][1])
    )


def test_covered_sets_as_the_pairwise_rule():
    """`_Covered` (failed sets as one array, finger by finger, pairs decided once) answers as
    the rule it replaces: some failed set has, at every finger, an envelope holding this set's
    drive's (`_inside`), on seeded sets of real candidates with nested and crossing envelopes."""
    from motorsel.catalog import load_catalog
    from motorsel.grasp.search import _Covered, _inside

    cat = load_catalog()
    cands, _ = candidates_for(_finger_task(cat, FINGER_SET), cat)
    kept = list(cands)
    rng = np.random.default_rng(3)
    covered = _Covered(kept, 4)
    failed = []
    hits = 0
    for _ in range(300):
        combo = tuple(int(k) for k in rng.integers(0, len(kept), size=4))
        naive = any(
            all(_inside(kept[a], kept[b]) for a, b in zip(combo, g, strict=True)) for g in failed
        )
        assert covered(combo) == naive, combo
        hits += naive
        if not naive and rng.random() < 0.5:
            failed.append(combo)
            covered.add(combo)
    assert 0 < hits < 300 and covered.count == len(failed)


def test_one_drive_per_finger_is_lighter_than_one_for_all():
    """On the whole catalogue (maxon, up to 0.3 kg, as the example): per finger never heavier
    than one drive for every joint, here markedly lighter."""
    from motorsel.catalog import load_catalog

    cat = load_catalog()
    per_finger = search_grasp(_finger_task(cat, top=1), cat)
    same = search_grasp(dataclasses.replace(_finger_task(cat, top=1), assign="same"), cat)
    assert per_finger.ranked[0].mass_total_kg < 0.8 * same.ranked[0].mass_kg * 16
    assert tuple(d for d, _, _ in per_finger.ranked[0].by_finger.values()) == FINGER_SET


def test_per_finger_search_report(tmp_path, capsys):
    """The CLI on a per-finger search: text per finger, the JSON's sets by finger, a report
    whose ranking names every finger's drive and whose workbook has one row per set."""
    import json

    import openpyxl

    text = (ROOT / "examples" / "search-grasp" / "task-per-finger.toml").read_text()
    text = text.replace("steps = 10", "steps = 1").replace(
        'makers = ["maxon"]', f"candidates = {json.dumps(list(FINGER_SET))}"
    )
    task = tmp_path / "f.toml"
    task.write_text(text)
    out = tmp_path / "rep"
    assert main(["search", str(task), "--report", str(out), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["assign"] == "finger" and rec["ranked"]
    best = rec["ranked"][0]
    assert set(best["by_finger"]) == {"f1", "f2", "f3", "f4"}
    assert best["mass_per_joint_kg"] is None
    html = (out / "report.html").read_text()
    assert "drive per finger" in html
    assert all(d["drive"] in html for d in best["by_finger"].values())
    wb = openpyxl.load_workbook(out / "report.xlsx")
    assert wb["Ranking"].max_row == 1 + len(rec["ranked"])
    assert main(["search", str(task)]) == 0
    assert "f4: " in capsys.readouterr().out


def test_allegro_pinch_moved_sideways(capsys):
    """examples/grasp-allegro/task-move.toml: a URDF hand follows the ball 20 mm to the side,
    both fingertip frames on the moved contact points at every step (forward kinematics), the
    grasp balanced throughout and the TVMMP falling as the fingers stretch."""
    import json

    pytest.importorskip("example_robot_data")
    path = ROOT / "examples" / "grasp-allegro" / "task-move.toml"
    assert main(["evaluate", str(path), "--json"]) == 0
    cfgs = json.loads(capsys.readouterr().out)["configurations"]
    alphas = [c["grasp"]["tvmmp"] for c in cfgs]
    assert len(cfgs) == 5 and all(c["grasp"]["feasible"] for c in cfgs)
    assert all(b < a for a, b in zip(alphas, alphas[1:], strict=False))
    task = load_grasp_task(path)
    c0 = task.configurations[0]
    local = {}  # each contact's point in its link's frame at the given pose
    for c in c0.contacts:
        R, t = task.hand.link_pose(c0.q, c.link)
        local[c.name] = (c.point_m, R.T @ (c.point_m - t))
    for cfg in task.configurations:
        for c in cfg.contacts:
            R, t = task.hand.link_pose(cfg.q, c.link)
            start, loc = local[c.name]
            assert t + R @ loc == pytest.approx(start + [0.0, cfg.lift_m, 0.0], abs=1e-9)


# ---------------------------------------------------------------- velocity cone, no -0 (issue 26)


def _case2_text(steps: int = 2) -> str:
    text = (CASE2 / "task.toml").read_text()
    assert "\nsteps = 10\n" in text and "\nsolve_pose = true\n" in text
    return text.replace("\nsteps = 10\n", f"\nsteps = {steps}\n")


def _json_evaluate(capsys, path) -> dict:
    import json

    assert main(["evaluate", str(path), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_velocity_cone_restricts_the_tvmp_only(tmp_path, capsys):
    """docs/task-files.md: A_rvd rdot <= 0 restricts the TVMP; the TVMMP (G-28, G-29) has no cone
    term, so an RVDS vertex outside the cone keeps its alpha (it was 0 before, printed -0)."""
    plain = _case2_text()
    coned = plain.replace(
        "\nsolve_pose = true\n", "\nsolve_pose = true\nvelocity_cone = [[1, 0, 0, 0, 0, 0]]\n"
    )
    a = _json_evaluate(capsys, _write(tmp_path, plain))
    coned_path = tmp_path / "coned.toml"
    coned_path.write_text(coned)
    b = _json_evaluate(capsys, coned_path)
    for ca, cb in zip(a["configurations"], b["configurations"], strict=True):
        np.testing.assert_allclose(cb["grasp"]["alphas"], ca["grasp"]["alphas"], rtol=1e-9)
        # RVDS vertices 0 and 1 have xdot = +1, outside the cone: alpha is not 0 for them
        assert min(cb["grasp"]["alphas"][0][:2]) > 0.5
    # the TVMP: the cone cuts it (Case 1's TVMP reaches ydot > 0 without it)
    task, mats, tvs = _case1()
    cone = np.array([[0.0, 1.0, 0.0, 0.0, 0.0, 0.0]])
    free = tvmp(mats, tvs, task.refs).projection
    cut = tvmp(mats, tvs, task.refs, cone=cone).projection
    assert free.vertices[:, 1].max() > 1e-3
    assert cut.vertices[:, 1].max() <= 1e-9 and cut.hull_volume() < free.hull_volume()


def test_no_negative_zero_is_printed_or_stored(tmp_path, capsys):
    """A direction into the palm (a D contact, at the start of the lift) gives alpha = 0, which
    HiGHS returns as -0.0: the table prints 0 and the JSON stores 0.0."""
    import math

    text = _case2_text()
    start = text.index("\nrvds = ")
    end = text.index("\nsolve_pose = true\n")
    text = text[:start] + "\nrvds = [[0.0, 0.0, -1.0, 0.0, 0.0, 0.0]]" + text[end:]
    p = _write(tmp_path, text)
    assert main(["evaluate", str(p)]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines()[2:] if line.strip()[:1].isdigit()]
    assert rows[0][3] == "0" and float(rows[1][3]) > 0, out  # the palm is left at the end
    # no number printed as a negative zero ("-0", "-0.00"); other text may hold "-0" (a path)
    assert not re.search(r"(?<![\w.])-0(\.0*)?(?![\w.])", out), out
    d = _json_evaluate(capsys, p)
    g = d["configurations"][0]["grasp"]
    assert g["tvmmp"] == 0.0 and math.copysign(1.0, g["tvmmp"]) == 1.0
    assert math.copysign(1.0, g["alphas"][0][0]) == 1.0
    for c in d["configurations"]:
        assert all(math.copysign(1.0, x) == 1.0 for x in c["q"] if x == 0.0)


def test_grasp_text_output_says_what_tvmmp_and_binding_mean(capsys):
    """Case 2's table has TVMMP and binding columns: a line below says what they are."""
    assert main(["evaluate", str(CASE2 / "task.toml")]) == 0
    out = capsys.readouterr().out
    assert "binding (REFS, RVDS)" in out
    assert "TVMMP: the largest scale of the RVDS" in out
    assert "binding (k, l): the REFS vertex k" in out


def _tvs_key(tv) -> bytes:
    return tv.A.tobytes() + tv.b.tobytes()


def test_per_finger_enumeration_with_a_monotone_stand_in_equals_brute_force(monkeypatch):
    """The enumeration's pruning (a drive that fails with the other fingers at their best, a set
    inside a failed one) is exact for any TVMMP that grows with the envelopes: with a stand-in
    alpha = min over fingers of min(T / T_need, W / W_need) (T, W a drive's largest torque and
    speed, needs per finger), 12 real candidates in order of mass, heavier weak ones among them,
    the ranked sets' objectives equal those of brute force over all 12^4 sets, and drives that
    fail alone at a finger after a lighter one that works are screened out."""
    import collections
    import itertools

    from motorsel.catalog import load_catalog
    from motorsel.envelope import four_quadrant
    from motorsel.grasp import search as gs

    cat = load_catalog()
    task = _finger_task(cat)
    cands, _ = candidates_for(task, cat)
    pool = sorted(cands, key=lambda c: c.objective)
    kept = []
    for k in np.random.default_rng(7).choice(len(pool), size=40, replace=False):
        c = pool[int(k)]  # distinct masses: a ranking without ties
        if all(abs(c.objective - d.objective) > 1e-9 for d in kept):
            kept.append(c)
    kept = sorted(kept[:12], key=lambda c: c.objective)
    T = np.array([c.envelope.max_torque for c in kept])
    W = np.array([c.envelope.max_speed for c in kept])
    box = (T.max(), W.max())  # the enumeration's envelope holding every candidate's
    key = {_tvs_key(four_quadrant(c.envelope)): (T[k], W[k]) for k, c in enumerate(kept)}
    groups = task.hand.finger_groups()
    need = [(float(np.quantile(T, q)), float(np.quantile(W, 0.2))) for q in (0.3, 0.5, 0.4, 0.1)]

    def alpha(tw) -> float:
        return min(min(t / nt, w / nw) for (t, w), (nt, nw) in zip(tw, need, strict=True))

    class StandIn:
        def __init__(self, task):
            self.lps = 0

        def alphas(self, tvs, *, stop_below):
            a = alpha([key.get(_tvs_key(tvs[idx[0]]), box) for _, idx in groups])
            return None if stop_below is not None and a < stop_below else [a]

    monkeypatch.setattr(gs, "_Checker", StandIn)
    small = dataclasses.replace(task, tvmmp_target=1.0, distinct="variant")
    res = gs._by_finger(small, kept, 5, len(kept), collections.Counter())
    weight = [len(idx) for _, idx in groups]
    brute = sorted(
        sum(w * kept[k].objective for w, k in zip(weight, combo, strict=True))
        for combo in itertools.product(range(len(kept)), repeat=len(groups))
        if alpha([(T[k], W[k]) for k in combo]) >= 1.0
    )
    assert 5 <= len(brute) < len(kept) ** 4
    assert [c.objective for c in res.ranked] == pytest.approx(brute[:5])

    def alone(f, k):
        return alpha([(T[k], W[k]) if g == f else box for g in range(len(groups))]) >= 1.0

    screened = [(f, k) for f in range(len(groups)) for k in range(len(kept))
                if not alone(f, k) and any(alone(f, j) for j in range(k))]  # fmt: skip
    assert screened and res.skipped > 0 and res.checked < 200
