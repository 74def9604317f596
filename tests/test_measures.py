"""Closed-form polytope measures against vertex enumeration + qhull (an independent computation)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, HalfspaceIntersection

from motorsel.measures import ForcePolytope, VelocityPolytope, yoshikawa


def _by_qhull(MJ: np.ndarray, q: np.ndarray) -> tuple[float, float, float]:
    """Volume, inradius and peak of {MJ qdot : |qdot_i| <= q_i} from all 2^n vertices."""
    n = MJ.shape[1]
    S = np.array(list(itertools.product((1.0, -1.0), repeat=n)))
    pts = (S * q) @ MJ.T
    hull = ConvexHull(pts)
    inradius = float(np.min(-hull.equations[:, -1]))  # unit normals: offset = -distance
    return float(hull.volume), inradius, float(np.linalg.norm(pts, axis=1).max())


shapes = st.sampled_from(
    [(2, 2), (2, 3), (2, 4), (2, 6), (3, 3), (3, 4), (3, 6), (3, 7), (4, 5), (6, 6), (6, 7)]
)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(shapes, st.integers(0, 2**32 - 1))
def test_zonotope_closed_forms_equal_qhull(shape, seed):
    D, n = shape
    rng = np.random.default_rng(seed)
    MJ = rng.normal(size=(D, n)) * rng.uniform(0.05, 2.0, size=(1, n))
    q = rng.uniform(0.05, 5.0, size=n)
    vp = VelocityPolytope.at(MJ)
    vol, iso, peak = _by_qhull(MJ, q)
    assert vp.volume(q)[0] == pytest.approx(vol, rel=1e-9)
    assert vp.isotropic(q)[0] == pytest.approx(iso, rel=1e-9)
    assert vp.peak(q)[0] == pytest.approx(peak, rel=1e-9)


def test_many_assignments_at_once_equal_one_by_one():
    rng = np.random.default_rng(3)
    MJ = rng.normal(size=(3, 6))
    Q = rng.uniform(0, 3, size=(500, 6))
    vp = VelocityPolytope.at(MJ)
    vol, iso, peak = vp.volume(Q), vp.isotropic(Q), vp.peak(Q)
    for k in range(0, 500, 50):
        assert vol[k] == pytest.approx(vp.volume(Q[k])[0], rel=1e-12)
        assert iso[k] == pytest.approx(vp.isotropic(Q[k])[0], rel=1e-12)
        assert peak[k] == pytest.approx(vp.peak(Q[k])[0], rel=1e-12)


def test_square_jacobian_facets_are_rows_of_the_inverse():
    """docs/method.md section 3: for square invertible MJ each facet involves one joint:
    isotropic = min_i q_i / ||row_i((MJ)^-1)||."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        MJ = rng.normal(size=(3, 3))
        q = rng.uniform(0.1, 2, size=3)
        expect = np.min(q / np.linalg.norm(np.linalg.inv(MJ), axis=1))
        assert VelocityPolytope.at(MJ).isotropic(q)[0] == pytest.approx(expect, rel=1e-10)


def test_flat_polytope_reports_dimension_and_area():
    """Two joints moving the tip in 3-D space: a parallelogram of area 4 |a1 x a2| q1 q2."""
    MJ = np.array([[0.1, 0.05], [0.0, 0.08], [0.02, 0.0]])
    q = np.array([2.0, 3.0])
    m = VelocityPolytope.at(MJ).measures(q)
    assert m["dimension"] == 2 and m["volume"] == 0 and m["isotropic"] == 0
    area = 4 * np.linalg.norm(np.cross(MJ[:, 0], MJ[:, 1])) * q[0] * q[1]
    assert m["volume_in_hull"] == pytest.approx(area, rel=1e-12)
    # a joint that cannot move makes a full-rank polytope flat too
    MJ3 = np.random.default_rng(0).normal(size=(3, 3))
    m3 = VelocityPolytope.at(MJ3).measures([1.0, 0.0, 2.0])
    assert m3["dimension"] == 2 and m3["isotropic"] == 0
    area3 = 4 * np.linalg.norm(np.cross(MJ3[:, 0], MJ3[:, 2])) * 2.0
    assert m3["volume_in_hull"] == pytest.approx(area3, rel=1e-12)


def test_yoshikawa_measure():
    J = np.array([[1.0, 2.0, 0.5], [0.3, -1.0, 2.0]])
    assert yoshikawa(J)["measure"] == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)))


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.sampled_from([(2, 2), (2, 3), (3, 3), (3, 4), (3, 6)]), st.integers(0, 2**32 - 1))
def test_force_polytope_against_qhull(shape, seed):
    D, n = shape
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, D))
    tau_U = rng.uniform(0.5, 3.0, size=n)
    b = tau_U * rng.uniform(-0.8, 0.8, size=n)  # origin inside
    fp = ForcePolytope(A, b, tau_U)
    m = fp.measures()
    G, h = fp.halfspaces()
    hs = HalfspaceIntersection(np.c_[G, -h], np.zeros(D))
    hull = ConvexHull(hs.intersections)
    assert m["volume"] == pytest.approx(hull.volume, rel=1e-8)
    assert m["isotropic"] == pytest.approx(np.min(-hull.equations[:, -1]), rel=1e-8)
    assert m["peak"] == pytest.approx(np.linalg.norm(hs.intersections, axis=1).max(), rel=1e-8)
    if n == D:  # a parallelotope: volume = prod(2 tau_U) / |det A|
        assert m["volume"] == pytest.approx(np.prod(2 * tau_U) / abs(np.linalg.det(A)), rel=1e-8)


def test_force_polytope_origin_outside_and_empty():
    A = np.eye(2)
    # joint 1 must push: |1.5 + f1| <= 1 -> f1 in [-2.5, -0.5]; origin outside, isotropic 0
    m = ForcePolytope(A, np.array([1.5, 0.0]), np.array([1.0, 1.0])).measures()
    assert m["isotropic"] == 0 and m["volume"] == pytest.approx(2 * 2)
    # zero usable torque at a joint: a flat set (a segment of length 2)
    m = ForcePolytope(A, np.array([0.0, 0.0]), np.array([0.0, 1.0])).measures()
    assert m["dimension"] == 1 and m["volume"] == 0 and m["volume_in_hull"] == pytest.approx(2)
    # singular J: forces along the singular direction cost no torque
    m = ForcePolytope(np.array([[1.0, 0.0], [2.0, 0.0]]), np.zeros(2), np.ones(2)).measures()
    assert m["unbounded"] and m["volume"] is None


def test_the_dimension_without_an_svd_is_the_svds_rank():
    """`VelocityPolytope.dimension` skips the SVD where MJ's conditioning times min q / max q
    proves the full rank: on random, singular and nearly singular MJ, with zero, tiny and
    wildly different speeds, it equals the numerical rank of MJ diag(q) by SVD."""
    from motorsel.measures import RANK_TOL, VelocityPolytope

    rng = np.random.default_rng(11)
    cases = []
    for D, n in ((2, 2), (2, 3), (3, 6), (3, 7), (6, 7), (3, 2)):
        A = rng.normal(size=(D, n))
        cases.append(A)
        if D <= n:
            B = A.copy()
            B[-1] = B[0] * (1 + 1e-13)  # nearly singular
            cases.append(B)
            C = A.copy()
            C[:, 0] *= 1e-12  # one generator nearly nothing
            cases.append(C)
    for A in cases:
        vp = VelocityPolytope.at(A)
        n = A.shape[1]
        Q = np.abs(rng.normal(size=(60, n)))
        Q[:10, 0] = 0.0
        Q[10:20, 1 % n] = 1e-15
        Q[20:30] *= 10.0 ** rng.uniform(-12, 12, size=(10, n))
        s = np.linalg.svd(A[None] * Q[:, None, :], compute_uv=False)
        want = np.sum(s > RANK_TOL * np.maximum(s.max(axis=1, keepdims=True), 1e-300), axis=1)
        assert np.array_equal(vp.dimension(Q), want), A.shape


def test_measures_of_many_configurations_at_once_equal_one_at_a_time():
    """`isotropic_speeds` (one polytope per row, grouped by facet count, a batched product) and
    `ForcePolytope.isotropic_many` give what each polytope gives alone: on random, singular
    and flat cases (zero speeds, a generator of nothing, the origin outside the force set, no
    joint bounding the force), to the last bit or within 1e-15 relative."""
    from motorsel.configuration import usable_torques, usable_torques_at
    from motorsel.envelope import Envelope
    from motorsel.measures import isotropic_speeds

    rng = np.random.default_rng(5)
    polys, Q = [], []
    for k in range(80):
        D, n = ((2, 2), (2, 3), (3, 6), (3, 4))[k % 4]
        A = rng.normal(size=(D, n))
        if k % 5 == 1:
            A[-1] = A[0]  # singular: fewer facets, isotropic 0
        if k % 7 == 2:
            A[:, 0] = 0.0  # a joint that moves nothing
        polys.append(VelocityPolytope.at(A))
        q = np.abs(rng.normal(size=n))
        if k % 3 == 0:
            q[rng.integers(n)] = 0.0  # a drive with no speed left: flat
        Q.append(q)
    by_n: dict[int, list[int]] = {}
    for k, p in enumerate(polys):
        by_n.setdefault(p.MJ.shape[1], []).append(k)
    for ks in by_n.values():  # (rows of one length: one Q per joint count)
        got = isotropic_speeds([polys[k] for k in ks], np.array([Q[k] for k in ks]))
        want = np.array([polys[k].isotropic(Q[k])[0] for k in ks])
        assert np.allclose(got, want, rtol=1e-15, atol=0) and np.array_equal(got == 0, want == 0)
    assert (want == 0).any() and (want > 0).any()

    K, n, D = 40, 4, 3
    A = rng.normal(size=(K, n, D))
    A[3] = 0.0  # no joint bounds the force: inf
    b = 0.2 * rng.normal(size=(K, n))
    tau = np.abs(rng.normal(size=(K, n))) + 0.5
    b[5, 2] = tau[5, 2] * 1.5  # the origin outside: 0
    got = ForcePolytope.isotropic_many(A, b, tau, rel_tol=1e-7, abs_tol=1e-12)
    want = [ForcePolytope(A[k], b[k], tau[k]).isotropic(rel_tol=1e-7, abs_tol=1e-12)
            for k in range(K)]  # fmt: skip
    assert np.array_equal(got, want) and got[3] == np.inf and got[5] == 0 and (got > 0).sum() > 30

    env = Envelope.from_halfplanes(np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 1.0]]),
                                   np.array([2.0, 3.0, 3.5]))  # fmt: skip
    speeds = np.array([[0.0, 1.0], [2.9, 3.0], [3.2, 0.5]])  # 3.2 rad/s: out of reach
    tau_u, fast = usable_torques_at([env, env], speeds, 0.1)
    for k in range(3):
        t1, f1 = usable_torques([env, env], speeds[k], 0.1)
        assert np.array_equal(tau_u[k], t1) and np.array_equal(fast[k], f1)
    assert not fast[2, 0] and fast[2, 1]
