"""Closed-form TVMP measures against vertex enumeration + qhull and against pycapacity.

    make bench            (or: .venv/bin/python benchmarks/bench_measures.py)

Prints, measured in this one run (so the ratios hold on a loaded machine too):
- time per configuration of volume + isotropic + peak for one drive assignment: closed forms
  (docs/method.md section 3) vs all 2^n vertices + qhull vs pycapacity's velocity_polytope
  (hyperplane shifting) + qhull volume, for a 6-axis (UR5) and a 7-axis (Panda) arm judged in
  translation, and the UR5 judged in full 6-D;
- the time for 10,000 drive assignments at one configuration (closed forms, vectorised) against
  qhull on the same assignments (timed on 200, scaled).
pycapacity is installed in the benchmark environment only (`make bench`).
"""

from __future__ import annotations

import itertools
import time

import numpy as np
from scipy.spatial import ConvexHull

from motorsel.measures import VelocityPolytope
from motorsel.robot import Robot, example_robot_path

ROBOTS = [
    ("UR5 (6 axes), translation", "ur_description/urdf/ur5_robot.urdf", "tool0", None, [0, 1, 2]),
    (
        "Panda (7 axes), translation",
        "panda_description/urdf/panda.urdf",
        "panda_hand",
        [f"panda_joint{i}" for i in range(1, 8)],
        [0, 1, 2],
    ),
    (
        "UR5 (6 axes), full 6-D",
        "ur_description/urdf/ur5_robot.urdf",
        "tool0",
        None,
        [0, 1, 2, 3, 4, 5],
    ),
]
N_CONFIGS = 200


def by_qhull(MJ, q, signs):
    pts = (signs * q) @ MJ.T
    hull = ConvexHull(pts)
    return (
        hull.volume,
        float(np.min(-hull.equations[:, -1])),
        float(np.linalg.norm(pts, axis=1).max()),
    )


def by_pycapacity(MJ, q):
    from pycapacity.robot import velocity_polytope

    poly = velocity_polytope(MJ, q, -q)
    H, d = poly.H, poly.d
    iso = float(np.min(d / np.linalg.norm(H, axis=1)))
    verts = poly.vertices.T
    return ConvexHull(verts).volume, iso, float(np.linalg.norm(verts, axis=1).max())


def closed(MJ, q):
    m = VelocityPolytope.at(MJ).measures(q)
    return m["volume"], m["isotropic"], m["peak"]


def timed(fn, cases):
    t0 = time.perf_counter()
    out = [fn(*c) for c in cases]
    return (time.perf_counter() - t0) / len(cases), out


def main() -> None:
    rng = np.random.default_rng(0)
    try:
        import pycapacity  # noqa: F401

        have_pycap = True
    except ImportError:
        have_pycap = False
    print(
        f"{'robot':32s} {'closed [ms]':>12s} {'qhull [ms]':>11s} {'ratio':>7s} "
        f"{'pycapacity [ms]':>16s} {'ratio':>7s} {'max rel diff':>13s}"
    )
    one_cfg = None
    for label, urdf, tip, joints, rows in ROBOTS:
        robot = Robot.from_urdf(example_robot_path(urdf), tip=tip, joints=joints)
        n = robot.n
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=n)))
        cases = []
        for _ in range(N_CONFIGS):
            q = rng.uniform(-2.5, 2.5, size=n)
            MJ = robot.kinematics(q).J[rows]
            cases.append((MJ, rng.uniform(0.5, 3.0, size=n)))
        t_closed, r_closed = timed(closed, cases)
        t_qhull, r_qhull = timed(by_qhull, [(MJ, q, signs) for MJ, q in cases])
        diff = max(
            abs(a - b) / abs(b)
            for ra, rb in zip(r_closed, r_qhull, strict=True)
            for a, b in zip(ra, rb, strict=True)
        )
        line = f"{label:32s} {t_closed * 1e3:12.3f} {t_qhull * 1e3:11.3f} {t_qhull / t_closed:7.1f}"
        if have_pycap:
            t_pc, _ = timed(by_pycapacity, cases)
            line += f" {t_pc * 1e3:16.3f} {t_pc / t_closed:7.1f}"
        else:
            line += f" {'(not installed)':>16s} {'':>7s}"
        print(line + f" {diff:13.1e}")
        if one_cfg is None:
            one_cfg = (label, cases[0][0], signs)

    label, MJ, signs = one_cfg
    K = 10_000
    Q = rng.uniform(0.5, 3.0, size=(K, MJ.shape[1]))
    t0 = time.perf_counter()
    vp = VelocityPolytope.at(MJ)
    vol, iso, _ = vp.volume(Q), vp.isotropic(Q), vp.peak(Q)
    t_vec = time.perf_counter() - t0
    t0 = time.perf_counter()
    ref = [by_qhull(MJ, q, signs) for q in Q[:200]]
    t_ref = (time.perf_counter() - t0) * K / 200
    diff = max(
        abs(vol[k] - ref[k][0]) / ref[k][0] + abs(iso[k] - ref[k][1]) / ref[k][1]
        for k in range(200)
    )
    print(f"\n{K} drive assignments at one configuration ({label}):")
    print(f"  closed forms, vectorised: {t_vec * 1e3:9.1f} ms")
    print(f"  qhull, one by one:        {t_ref * 1e3:9.1f} ms (200 timed, scaled)")
    print(f"  ratio: {t_ref / t_vec:.0f}x   max rel diff {diff:.1e}")


if __name__ == "__main__":
    main()
