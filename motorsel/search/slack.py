"""Dominance across masses, kept exact by letting the dominating drive carry the mass of the
drives it took out (docs/method.md, section 7.5).

Where the drives' masses count, more mass at a joint may lower another joint's torque (a
drive that counterbalances the payload), so a lighter drive d does not simply replace a heavier
one k that it dominates: the set with k may be feasible where the set with d is not. But if d
passes every check of its own joint whatever the other drives weigh, the set with k is met by
d carrying k's mass: the same masses load every joint, and at its own joint d holds what k
holds. So k leaves the MILP and d's joint gets a continuous slack s (its mass column becomes
m(x) + s) with s <= sum_c u_c x_c, u_c the most mass beyond its own that candidate c may carry
(the heaviest it took out, less its own mass), priced at the objective's rate per kilogram (1
for a mass objective; 0 for another, where d is no costlier than k anyway). Every feasible set
has a point of the MILP of no greater objective: the MILP's optimum bounds the search's.

An answer with s = 0 is a real set. One with s > 0 at a joint is not: if the real set (s = 0)
passes every exact check it is still the optimum (its objective is no more than the MILP's);
else the drives that joint's chosen one took out come back as candidates of their own
(`prune.expand_held`, filtered among themselves the same way) and its slack goes, and the
MILP is solved again. A cut of a set whose failure
depends on the masses (`coupled.no_good`, a load case, a bearing) would also cut the points
where a chosen drive carries another's mass, which are other sets: the drives they stand for
come back first."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .candidates import CandidateSet

TOL_KG = 1e-9  # a slack below this [kg] is the solver's rounding, not a mass carried


@dataclass
class Held:
    """One joint's drives the dominance filter took out for one that may carry their mass."""

    full: CandidateSet  # the joint's candidates before the filter
    pos: np.ndarray  # positions in `full` of the joint's candidates now (the problem's order)
    owner: np.ndarray  # per position in `full`: where its dominating drive is in `full`, or -1
    u: np.ndarray  # per candidate now: the most mass beyond its own it may carry [kg]

    @classmethod
    def of(cls, full: CandidateSet, pos: np.ndarray, owner: np.ndarray) -> Held:
        """From the filter's answer: `pos` the kept positions (in the new order), `owner` per
        position in `full` the position of the kept drive that dominated it (-1: kept)."""
        h = cls(full, np.zeros(0, np.int64), np.asarray(owner, np.int64).copy(), np.zeros(0))
        h.admit(np.asarray(pos, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))
        return h

    def release(self, c: int) -> np.ndarray:
        """Candidate c (a position now) carries no other drive's mass any more: the positions in
        `full` of those it took out, which no drive holds now (`admit` them)."""
        back = np.flatnonzero(self.owner == self.pos[c])
        self.owner[back] = -1
        self.u[c] = 0.0
        return back

    def admit(self, kept: np.ndarray, out: np.ndarray, by: np.ndarray) -> None:
        """Positions in `full` that become candidates (`kept`, appended: the others keep their
        positions), and those (`out`) the ones at `by` (in `full`) take out and carry."""
        self.owner[out] = by
        self.pos = np.r_[self.pos, kept].astype(np.int64)
        extra = np.zeros(len(self.full))
        held = np.flatnonzero(self.owner >= 0)
        if len(held):
            np.maximum.at(extra, self.owner[held],
                          self.full.mass[held] - self.full.mass[self.owner[held]])  # fmt: skip
        self.u = np.r_[self.u, np.maximum(extra[kept], 0.0)]

    def locate(self, drive_id: str) -> tuple[int, float] | None:
        """(position now, mass to carry [kg]) of the candidate standing for drive `drive_id`:
        itself, or the drive that took it out, carrying its mass; None if neither."""
        ids = self.full.ids
        if drive_id not in ids:
            return None
        f = ids.index(drive_id)
        if self.owner[f] >= 0:
            f_c = int(self.owner[f])
            carry = float(self.full.mass[f] - self.full.mass[f_c])
        else:
            f_c, carry = f, 0.0
        where = np.flatnonzero(self.pos == f_c)
        return (int(where[0]), carry) if len(where) else None


def rate(objective: str) -> float:
    """The slack's price per kilogram in the objective (module docstring)."""
    return 1.0 if objective == "mass" else 0.0
