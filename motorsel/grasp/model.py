"""A grasp at one configuration: contacts with their states, and the matrices of the grasp
paper's kinematics (G-6 to G-12), statics (G-13 to G-19) and linearised friction (G-23).

Readings of the paper taken here (docs/method.md section 5 says why):
- contact forces are the forces the fingers apply to the object, in the hand frame; a contact's
  force is parametrised by its state: F-point, the full 3-vector; N-point, its normal magnitude
  n_f >= 0 (force n_f n); S-point, n_f >= 0 with the kinetic friction -mu n_f s_hat added (G-15,
  s_hat the unit sliding direction of the object relative to the finger); D-point, none;
- every S-point slides along its own fixed direction at a speed rho_k >= 0 of its own (the paper
  stacks all S-points into one direction with one rho);
- the friction cone of an F-point is replaced by the n_fric-sided pyramid circumscribed about it
  (its faces touch the cone), so the linearised set holds slightly more than the cone;
- object twists are [v; w] with w the angular velocity (rad/s) in the hand frame, about the
  object frame's origin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import TaskError
from ..robot import Hand, skew

STATES = ("F", "N", "S", "D")
STATE_NAMES = {
    "F": "static friction",
    "N": "frictionless",
    "S": "sliding",
    "D": "about to detach",
}


@dataclass(frozen=True)
class Contact:
    """One contact point: on `link` of the hand (or the palm, "base"), at `point_m` (hand
    frame, m), with the unit `normal` pointing into the object, friction coefficient `mu` and
    state F/N/S/D. `sliding` is the unit direction in which the object slides relative to the
    finger at an S-point (tangent to the contact)."""

    name: str
    link: str
    point_m: np.ndarray
    normal: np.ndarray
    mu: float
    state: str
    sliding: np.ndarray | None = None

    def __post_init__(self) -> None:
        where = f"contact {self.name}"
        if self.state not in STATES:
            raise TaskError(f"{where}.state: {self.state!r}, expected one of F, N, S, D")
        n = np.asarray(self.normal, float)
        if n.shape != (3,) or not np.all(np.isfinite(n)) or np.linalg.norm(n) < 1e-12:
            raise TaskError(
                f"{where}.normal: {n.tolist()}, expected a non-zero 3-vector (into the object)"
            )
        object.__setattr__(self, "normal", n / np.linalg.norm(n))
        if not (np.isfinite(self.mu) and self.mu >= 0):
            raise TaskError(f"{where}.mu: {self.mu}, expected a friction coefficient >= 0")
        if self.state == "F" and self.mu == 0:
            raise TaskError(f"{where}: an F-point (static friction) needs mu > 0; use state N")
        if self.state == "S":
            if self.sliding is None:
                raise TaskError(f"{where}.sliding: an S-point needs its sliding direction")
            s = np.asarray(self.sliding, float)
            s = s - (s @ self.normal) * self.normal
            if np.linalg.norm(s) < 1e-9:
                raise TaskError(
                    f"{where}.sliding: {np.asarray(self.sliding).tolist()} has no component "
                    "tangent to the contact, expected a direction along the surface"
                )
            object.__setattr__(self, "sliding", s / np.linalg.norm(s))

    def tangents(self) -> np.ndarray:
        """(2, 3): an orthonormal basis of the contact's tangent plane (T_ij)."""
        n = self.normal
        a = np.eye(3)[int(np.argmin(np.abs(n)))]
        t1 = np.cross(n, a)
        t1 /= np.linalg.norm(t1)
        return np.array([t1, np.cross(n, t1)])


@dataclass(frozen=True)
class GraspMatrices:
    """The linear maps of one grasp configuration (M joints, D = 6 object twist/wrench axes).

    Force variables f (n_f of them) map to the resultant wrench on the object `W @ f` (G-19) and
    to the joint torques `T @ f + g_f` (G-18). Velocities: `K_eq @ [qdot; rdot] = 0` are the
    contact constraints of F-, N- and S-points (G-10), `K_slide @ [qdot; rdot] + S_rho @ rho = 0`
    the S-points' tangential sliding (G-12), `K_d @ [qdot; rdot] <= 0` the D-points (G-11).
    `friction @ f <= 0` is the pyramid (G-23); `nonneg` marks force variables >= 0 (normal
    magnitudes of N- and S-points)."""

    W: np.ndarray  # (6, n_f)
    T: np.ndarray  # (M, n_f)
    g_f: np.ndarray  # (M,)
    friction: np.ndarray  # (rows, n_f)
    nonneg: np.ndarray  # (n_f,) bool
    K_eq: np.ndarray  # (rows, M + 6)
    K_slide: np.ndarray  # (rows, M + 6)
    S_rho: np.ndarray  # (rows, n_S)
    K_d: np.ndarray  # (rows, M + 6)
    force_owner: tuple[str, ...]  # the contact of each force variable

    @property
    def n_force(self) -> int:
        return self.W.shape[1]

    @property
    def n_slide(self) -> int:
        return self.S_rho.shape[1]


def grasp_matrices(
    hand: Hand, q, object_position_m, contacts: list[Contact], n_fric: int = 16
) -> GraspMatrices:
    """Build the matrices of one configuration (joint angles q [rad], the object frame's
    origin p_o [m]) from its contacts."""
    q = np.asarray(q, float)
    p_o = np.asarray(object_position_m, float)
    M = hand.n
    W_cols, T_cols, owner, nonneg, fric_rows = [], [], [], [], []
    K_eq, K_slide, K_d, S_rho_blocks = [], [], [], []
    angles = 2 * np.pi * np.arange(n_fric) / n_fric
    n_S = sum(c.state == "S" for c in contacts)
    s_index = 0
    for c in contacts:
        J = hand.point_jacobian(q, c.link, c.point_m)  # (3, M), finger side (G-6)
        Gt = np.hstack([np.eye(3), -skew(c.point_m - p_o)])  # G_ij^T: object side (G-6)
        rel = np.hstack([J, -Gt])  # d/dt (p_CF - p_CO) = rel @ [qdot; rdot]
        G = Gt.T  # (6, 3): force at the contact -> wrench about p_o
        if c.state == "D":
            K_d.append(c.normal @ rel)
            continue
        if c.state == "F":
            E = np.eye(3)
            base = len(owner)
            tang = c.tangents()
            for a in angles:  # (cos a t1 + sin a t2) . f <= mu n . f
                row = np.zeros(3)
                row[:] = np.cos(a) * tang[0] + np.sin(a) * tang[1] - c.mu * c.normal
                fric_rows.append((base, row))
            nonneg += [False] * 3
            K_eq.extend(rel)
        else:  # N, S: the normal magnitude n_f >= 0
            direction = c.normal.copy()
            if c.state == "S":  # kinetic friction on the object opposes its sliding (G-15)
                direction = c.normal - c.mu * c.sliding
            E = direction[:, None]
            nonneg.append(True)
            K_eq.append(c.normal @ rel)
            if c.state == "S":  # T (p_CF - p_CO)' = -rho T s_hat (G-12)
                tang = c.tangents()
                K_slide.extend(tang @ rel)
                block = np.zeros((2, n_S))
                block[:, s_index] = tang @ c.sliding
                S_rho_blocks.append(block)
                s_index += 1
        W_cols.append(G @ E)
        T_cols.append(J.T @ E)
        owner += [c.name] * E.shape[1]
    n_f = len(owner)
    W = np.hstack(W_cols) if W_cols else np.zeros((6, 0))
    T = np.hstack(T_cols) if T_cols else np.zeros((M, 0))
    friction = np.zeros((len(fric_rows), n_f))
    for k, (base, row) in enumerate(fric_rows):
        friction[k, base : base + 3] = row
    width = M + 6

    def rows(lst):
        return np.array(lst).reshape(-1, width)

    return GraspMatrices(
        W=W,
        T=T,
        g_f=hand.gravity_torque(q),
        friction=friction,
        nonneg=np.array(nonneg, bool),
        K_eq=rows(K_eq),
        K_slide=rows(K_slide),
        S_rho=np.vstack(S_rho_blocks) if S_rho_blocks else np.zeros((0, n_S)),
        K_d=rows(K_d),
        force_owner=tuple(owner),
    )
