"""Robust hulls (issue 26, item 1): where qhull stops on a precision error (QH6271 "wide merge"
on near-duplicate points), motorsel builds the hull again from joggled input and says so in a
note; qhull's own text (some 90 lines) never reaches stderr, and no run ends in exit 3."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.spatial
from conftest import GIVEN_DRIVES
from scipy.spatial import ConvexHull, QhullError

from motorsel.cli import main
from motorsel.projection import convex_hull, project_support

CASE1 = Path(__file__).resolve().parents[1] / "examples" / "grasp-case1" / "task.toml"


def _near_duplicates(seed: int = 32):
    """Ten points in 6-D, each four times with noise of 1e-12: qhull (scipy 1.17) stops on
    QH6271 (a wide merge due to a duplicated ridge) without option QJ."""
    rng = np.random.default_rng(seed)
    base = rng.normal(size=(10, 6))
    return base, np.repeat(base, 4, axis=0) + rng.normal(scale=1e-12, size=(40, 6))


def test_plain_qhull_fails_on_the_point_set():
    _, pts = _near_duplicates()
    with pytest.raises(QhullError, match="QH6271"):
        ConvexHull(pts)
    ConvexHull(pts, qhull_options="QJ")  # and joggled input works


def test_a_failing_hull_is_built_joggled_with_a_note_and_no_noise(capfd):
    base, pts = _near_duplicates()
    hull = convex_hull(pts)
    assert hull.note is not None
    assert "QH6271" in hull.note and "joggled" in hull.note and "QJ" in hull.note
    assert hull.volume == pytest.approx(ConvexHull(base).volume, rel=1e-6)
    # one vertex per group of near-duplicates, each a point of the group
    assert len(hull.vertices) == 10
    assert sorted(set(hull.vertices // 4)) == list(range(10))
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_a_hull_qhull_builds_has_no_note():
    base, _ = _near_duplicates()
    hull = convex_hull(base)
    assert hull.note is None and len(hull.vertices) == 10


def test_the_iterative_hull_survives_near_duplicate_support_points(capfd):
    """LP support points of one vertex that differ by round-off: the case of the grasp TVMP."""
    rng = np.random.default_rng(29)
    base = rng.normal(size=(12, 6))

    def support(u):
        return base[np.argmax(base @ u)] + rng.normal(scale=1e-12, size=6)

    P = project_support(support, 6)
    assert len(P.notes) == 1 and "QH6271" in P.notes[0]
    assert P.dimension == 6 and len(P.vertices) == 12
    assert P.volume() == pytest.approx(ConvexHull(base).volume, rel=1e-6)
    assert capfd.readouterr().err == ""


def _qhull_failing(monkeypatch, always: bool):
    """scipy's ConvexHull failing (as qhull does, with its long text) without QJ, or always."""
    real = ConvexHull
    text = "QH6271 qhull topology error (qh_check_dupridge): wide merge\n" + "qhull said\n" * 90

    def fake(points, incremental=False, qhull_options=None):
        if always or not qhull_options or "QJ" not in qhull_options:
            raise QhullError(text)
        return real(points, qhull_options=qhull_options)

    monkeypatch.setattr(scipy.spatial, "ConvexHull", fake)


def test_evaluate_notes_a_joggled_hull_in_its_result(monkeypatch, capfd):
    _qhull_failing(monkeypatch, always=False)
    assert main(["evaluate", str(CASE1), "--json"]) == 0
    out, err = capfd.readouterr()
    assert err == ""
    g = json.loads(out)["configurations"][0]["grasp"]
    assert g["dimension"] == 4 and g["hull_volume"] == pytest.approx(5.772e4, rel=1e-3)
    assert len(g["notes"]) == 1 and "QH6271" in g["notes"][0] and "QJ" in g["notes"][0]


def test_a_hull_qhull_cannot_build_at_all_is_one_line_not_exit_3(monkeypatch, capfd):
    _qhull_failing(monkeypatch, always=True)
    assert main(["evaluate", str(CASE1)]) == 2
    out, err = capfd.readouterr()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "QH6271" in lines[0] and "joggled input" in lines[0] and "qhull said" not in err
    assert "Traceback" not in err and "internal error" not in err


# ---------------------------------------------------------------- the iterative hull's LP limit


def test_an_iterative_hull_growing_without_end_is_refused(monkeypatch):
    """Support points off by more than the tolerance (LP round-off on a badly conditioned
    polytope, as a warm-started LP gave on a Panda's force polytope: 25,533 points and 340 GiB
    asked for after three rounds) stop at the limit on LPs, in one line naming the setting."""
    from motorsel.errors import MotorselError

    monkeypatch.setenv("MOTORSEL_MAX_HULL_LPS", "2000")
    rng = np.random.default_rng(1)
    box = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T

    def support(u):
        return box[np.argmax(box @ u)] + rng.normal(scale=1e-5, size=6)

    with pytest.raises(MotorselError) as e:
        project_support(support, 6)
    msg = str(e.value)
    assert "\n" not in msg and "more than the limit of 2,000" in msg
    assert "MOTORSEL_MAX_HULL_LPS=" in msg and "support points in 6-D" in msg


def test_the_lp_limit_on_a_grasp_is_one_line_and_exit_2(monkeypatch, capfd):
    monkeypatch.setenv("MOTORSEL_MAX_HULL_LPS", "20")
    assert main(["evaluate", str(CASE1)]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "MOTORSEL_MAX_HULL_LPS=" in err[0] and "limit of 20" in err[0]
    monkeypatch.setenv("MOTORSEL_MAX_HULL_LPS", "lots")
    assert main(["evaluate", str(CASE1)]) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "MOTORSEL_MAX_HULL_LPS='lots': expected a whole number" in err[0]


def test_the_force_polytope_volume_and_drawn_polygons_survive_a_wide_merge(capfd):
    """measures' hull volume and the reports' polygons go through the same robust hull: the
    near-duplicate set qhull refuses gives the volume of the hull of its ten distinct points
    (to round-off), nothing on stderr; a collinear set is drawn as its segment."""
    from motorsel.measures import _hull_volume
    from motorsel.results import _hull2

    base, pts = _near_duplicates()
    vol, note = _hull_volume(pts)
    assert vol == pytest.approx(ConvexHull(base).volume, rel=1e-6)
    assert note.startswith("qhull stopped on a precision error (QH6271)")
    flat = np.c_[np.linspace(0, 1, 5), 2 * np.linspace(0, 1, 5)]
    drawn = _hull2(flat)
    assert len(drawn) == 2 and {tuple(p) for p in drawn} == {(0.0, 0.0), (1.0, 2.0)}
    assert capfd.readouterr().err == ""


def test_an_arm_evaluation_says_where_qhull_needed_help(tmp_path, capsys, monkeypatch):
    """Where the force polytope's hull needed joggled input, the arm's evaluation says so: a
    note under that configuration in the text, `force.notes` in the JSON (qhull's refusal made
    to happen here by a hull that reports it, at one configuration)."""
    import json

    from motorsel import projection

    (tmp_path / "t.toml").write_text("""
[robot.planar]
lengths_m = [0.1, 0.1]
masses_kg = [0.051, 0.051]
[task]
space = "translation"
payload_kg = 0.1
configurations = [[0.3, 0.5], [0.4, 0.9]]
required_velocities = [[0.05, 0.0], [0.0, 0.05]]
""" + GIVEN_DRIVES)
    inner, calls = projection.convex_hull, []

    def helped(points, what="a polytope"):
        h = inner(points, what)
        calls.append(what)
        if what == "the force polytope" and calls.count(what) == 2:
            return projection.Hull(h.vertices, h.equations, h.volume, "qhull stopped (test)")
        return h

    monkeypatch.setattr(projection, "convex_hull", helped)
    assert main(["evaluate", str(tmp_path / "t.toml")]) == 0
    out = capsys.readouterr().out
    assert out.count("note: qhull stopped (test)") == 1
    calls.clear()
    assert main(["evaluate", str(tmp_path / "t.toml"), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["force"].get("notes") for c in data["configurations"]] == [
        None, ["qhull stopped (test)"]]  # fmt: skip
