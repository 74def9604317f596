"""The four-quadrant TVS (G-2): the envelope mirrored so that torque and speed of either sign
are LP variables (grasping)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import EnvelopeError
from .polygon import Envelope


@dataclass(frozen=True)
class FourQuadrantTVS:
    """(G-2): the signed TVS as linear constraints, for LPs with torque and speed as variables.

    Variables y = [tau, tau_max, tau_min, qdot, qdot_max, qdot_min]; constraints A y <= b say
    tau_min <= tau <= tau_max, qdot_min <= qdot <= qdot_max, and (tau_max, qdot_max),
    (tau_max, -qdot_min), (-tau_min, qdot_max), (-tau_min, -qdot_min) all lie in the envelope.
    The projection on (tau, qdot) is exactly {(tau, qdot) : (|tau|, |qdot|) in the envelope}.
    """

    A: np.ndarray
    b: np.ndarray
    variables: tuple[str, ...] = ("tau", "tau_max", "tau_min", "qdot", "qdot_max", "qdot_min")


def four_quadrant(env: Envelope) -> FourQuadrantTVS:
    """Build the (G-2) constraints of one joint from its envelope."""
    if not isinstance(env, Envelope):
        raise EnvelopeError("the four-quadrant TVS needs a convex envelope (give vertices)")
    rows: list[np.ndarray] = []
    rhs: list[float] = []
    # tau - tau_max <= 0, tau_min - tau <= 0, same for qdot
    for r in ([1, -1, 0, 0, 0, 0], [-1, 0, 1, 0, 0, 0], [0, 0, 0, 1, -1, 0], [0, 0, 0, -1, 0, 1]):
        rows.append(np.array(r, float))
        rhs.append(0.0)
    # (s1 * t_var, s2 * w_var) in P: a_t * s1 * t_var + a_w * s2 * w_var <= b
    for t_idx, s1 in ((1, 1.0), (2, -1.0)):
        for w_idx, s2 in ((4, 1.0), (5, -1.0)):
            for (at, aw), bb in zip(env.A, env.b, strict=True):
                r = np.zeros(6)
                r[t_idx] = s1 * at
                r[w_idx] = s2 * aw
                rows.append(r)
                rhs.append(float(bb))
    return FourQuadrantTVS(np.array(rows), np.array(rhs))
