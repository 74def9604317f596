"""Search the catalogues for the lightest drives that meet the task's targets (docs/method.md,
section 6).

Exact method: a mixed-integer linear program, one binary x[i, c] per joint i and candidate c.
At each configuration k the required torque is affine in the drive masses (links + payload + the
drives beyond joint i), so an upper bound t[i, k] >= tau_r[i, k] is linear in x; the chosen
drive's envelope bounds the usable speed u[i, k] (torque and speed caps aggregated over x, sloped
edges as big-M rows); the isotropic speed target is H_k u_k >= v (facet normals, measures.py), the
isotropic force target |b_i(x)| <= tau_U[i, c] - F ||a_i|| per joint. Configurations enter lazily:
the MILP is solved over an active set, every configuration is then checked exactly, violated ones
are added, until none is. Candidates that cannot be optimal (dominated: heavier, costlier and with
a smaller envelope than another, where more mass never helps; or unable to hold the torque or
reach the speed at some configuration whatever the other joints carry) are removed first.
The top-K alternatives come from no-good cuts (tests/reference.py enumerates, for the tests).
"""

from ..task import JointFilter, Targets, search_settings
from .assess import assess
from .candidates import Candidate, build_candidates
from .milp import Milp
from .problem import Problem, make_problem
from .prune import prune, undominated_indices
from .result import ChosenDrive, RankedSet, SearchResult
from .run import search

__all__ = [
    "Candidate",
    "ChosenDrive",
    "JointFilter",
    "Milp",
    "Problem",
    "RankedSet",
    "SearchResult",
    "Targets",
    "assess",
    "build_candidates",
    "make_problem",
    "prune",
    "search",
    "search_settings",
    "undominated_indices",
]
