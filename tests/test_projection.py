"""The exact projection by LPs against closed forms it must reproduce."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from motorsel.errors import MotorselError
from motorsel.measures import ForcePolytope, VelocityPolytope
from motorsel.projection import project


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.sampled_from([(2, 3), (2, 5), (3, 4), (3, 6)]), st.integers(0, 2**32 - 1))
def test_projected_zonotope_equals_closed_forms(shape, seed):
    """{x = M q : |q_i| <= u_i} as the projection of a polytope in (x, q)."""
    D, n = shape
    rng = np.random.default_rng(seed)
    M = rng.normal(size=(D, n))
    u = rng.uniform(0.2, 2.0, size=n)
    A = np.block(
        [
            [np.eye(D), -M],
            [-np.eye(D), M],
            [np.zeros((n, D)), np.eye(n)],
            [np.zeros((n, D)), -np.eye(n)],
        ]
    )
    b = np.r_[np.zeros(2 * D), u, u]
    P = project(A, b, D)
    vp = VelocityPolytope.at(M)
    assert P.volume() == pytest.approx(vp.volume(u)[0], rel=1e-8)
    assert P.inradius_at_origin() == pytest.approx(vp.isotropic(u)[0], rel=1e-8)
    assert P.peak() == pytest.approx(vp.peak(u)[0], rel=1e-8)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.sampled_from([(2, 2), (2, 4), (3, 3), (3, 5)]), st.integers(0, 2**32 - 1))
def test_slabs_equal_force_polytope(shape, seed):
    D, n = shape
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, D))
    tau = rng.uniform(0.5, 2.0, size=n)
    fp = ForcePolytope(A, tau * rng.uniform(-0.7, 0.7, size=n), tau)
    P = project(*fp.halfspaces(), D)
    m = fp.measures()
    assert P.volume() == pytest.approx(m["volume"], rel=1e-8)
    assert P.inradius_at_origin() == pytest.approx(m["isotropic"], rel=1e-8, abs=1e-12)


def test_flat_and_unbounded_projections():
    # a segment in the plane: x = t (1, 2), |t| <= 1, as a projection of (x, t)
    A = np.array([[1, 0, -1], [-1, 0, 1], [0, 1, -2], [0, -1, 2], [0, 0, 1], [0, 0, -1.0]])
    b = np.array([0, 0, 0, 0, 1, 1.0])
    P = project(A, b, 2)
    assert P.dimension == 1 and P.volume() == 0 and P.peak() == pytest.approx(np.sqrt(5))
    with pytest.raises(MotorselError, match="unbounded"):
        project(np.array([[1.0, 0.0]]), np.array([1.0]), 2)
    with pytest.raises(MotorselError, match="empty"):
        project(np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0]), 1)


def test_merge_facets_keeps_one_row_per_hyperplane():
    """The sort-based merge gives the hyperplanes the pairwise comparison gives."""
    from motorsel.projection import merge_facets

    rng = np.random.default_rng(3)
    planes = rng.normal(size=(40, 4))
    planes[:, :3] /= np.linalg.norm(planes[:, :3], axis=1, keepdims=True)
    planes[:5, 0] = 0.0  # several with the same first entry
    rows = np.repeat(planes, rng.integers(1, 6, size=40), axis=0)
    rows = rows + rng.normal(scale=1e-13, size=rows.shape)  # qhull's simplices of one facet
    rows = rows[rng.permutation(len(rows))]
    merged = merge_facets(rows)
    pairwise = []
    for e in rows:
        if not any(np.allclose(e, f, atol=1e-10) for f in pairwise):
            pairwise.append(e)
    assert len(merged) == len(pairwise) == 40
    for p in planes:
        assert np.min(np.abs(merged - p).max(axis=1)) < 1e-9
