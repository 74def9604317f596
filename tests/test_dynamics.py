"""Inverse dynamics (Robot.inverse_dynamics, Pinocchio's RNEA with payload and drive masses)
against the hand-derived equations of motion of a planar 2-link arm, and, at rest, against the
holding torques that the static method computes another way."""

from __future__ import annotations

import numpy as np
import pytest

from motorsel.robot import Robot


def two_link_torque(q, qd, qdd, *, L, m, c, g0, mp, md2):
    """M(q) qdd + C(q, qd) qd + g(q) of a planar 2-link arm: slender rods (inertia m L^2 / 12
    about the centre of mass at c L), a point payload mp at the tip, a point drive mass md2 at
    joint 2; gravity g0 along -y. Derived by hand from the Lagrangian."""
    L1, L2 = L
    m1, m2 = m
    l1, l2 = c[0] * L1, c[1] * L2
    I1, I2 = m1 * L1**2 / 12, m2 * L2**2 / 12
    q1, q2 = q
    c2, s2 = np.cos(q2), np.sin(q2)
    M11 = m1 * l1**2 + I1 + md2 * L1**2 + m2 * (L1**2 + l2**2 + 2 * L1 * l2 * c2) + I2
    M11 += mp * (L1**2 + L2**2 + 2 * L1 * L2 * c2)
    M12 = m2 * (l2**2 + L1 * l2 * c2) + I2 + mp * (L2**2 + L1 * L2 * c2)
    M22 = m2 * l2**2 + I2 + mp * L2**2
    h = (m2 * L1 * l2 + mp * L1 * L2) * s2
    g1 = (m1 * l1 + (m2 + mp + md2) * L1) * g0 * np.cos(q1) + (m2 * l2 + mp * L2) * g0 * np.cos(
        q1 + q2
    )
    g2 = (m2 * l2 + mp * L2) * g0 * np.cos(q1 + q2)
    t1 = M11 * qdd[0] + M12 * qdd[1] - h * (2 * qd[0] * qd[1] + qd[1] ** 2) + g1
    t2 = M12 * qdd[0] + M22 * qdd[1] + h * qd[0] ** 2 + g2
    return np.array([t1, t2])


@pytest.mark.parametrize("seed", range(8))
def test_rnea_equals_the_two_link_equations_of_motion(seed):
    rng = np.random.default_rng(seed)
    L = rng.uniform(0.05, 0.5, 2)
    m = rng.uniform(0.05, 2.0, 2)
    c = rng.uniform(0.2, 0.8, 2)
    mp, md2 = rng.uniform(0, 1.5), rng.uniform(0, 0.5)
    r = Robot.planar_chain(L, m, c, [0.0, -9.81, 0.0])
    loaded = r.loaded_model(mp, [0.3, md2])  # joint 1's drive sits on the base: loads nothing
    for _ in range(5):
        q, qd, qdd = rng.uniform(-3, 3, 2), rng.uniform(-4, 4, 2), rng.uniform(-20, 20, 2)
        tau = r.inverse_dynamics(loaded, q, qd, qdd)
        expected = two_link_torque(q, qd, qdd, L=L, m=m, c=c, g0=9.81, mp=mp, md2=md2)
        assert tau == pytest.approx(expected, rel=1e-10, abs=1e-10)


def test_at_rest_rnea_is_the_static_holding_torque():
    """On the UR5 (with a payload offset and drive masses): RNEA at zero speed and acceleration
    equals links + payload + drive masses as the static method sums them (Jacobians)."""
    pytest.importorskip("example_robot_data")
    from motorsel.robot import example_robot_path

    r = Robot.from_urdf(example_robot_path("ur_description/urdf/ur5_robot.urdf"), tip="tool0")
    r.payload_offset = np.array([0.02, -0.01, 0.08])
    masses = np.array([0.0, 1.0, 0.8, 0.5, 0.4, 0.3])
    loaded = r.loaded_model(1.5, masses)
    rng = np.random.default_rng(1)
    for _ in range(10):
        q = rng.uniform(-3, 3, 6)
        k = r.kinematics(q)
        static = k.gravity_torque + 1.5 * k.payload_torque + k.joint_mass_torque @ masses
        tau = r.inverse_dynamics(loaded, q, np.zeros(6), np.zeros(6))
        assert tau == pytest.approx(static, abs=1e-10)
