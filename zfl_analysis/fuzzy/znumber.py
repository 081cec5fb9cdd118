"""Z-numbers ``Z = (A, R)``: a restriction A and its reliability R (eq. 11)."""
from dataclasses import dataclass

import numpy as np

from .sets import check_triangles, gmir, alpha_cuts, ALPHA_LEVELS


@dataclass(frozen=True)
class ZNumber:
    """A Z-number with triangular restriction and reliability.

    Parameters
    ----------
    A : array_like, shape (3,)
        Restriction on the variable's value, in the variable's unit.
    R : array_like, shape (3,)
        Reliability of `A`, a fuzzy probability on [0, 1] (e.g. the
        paper's Sometimes, Usually, Always).
    """

    A: np.ndarray
    R: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "A", check_triangles(self.A, "Z-number A"))
        R = check_triangles(self.R, "Z-number R")
        if R[0] < 0.0 or R[2] > 1.0:
            raise ValueError(
                f"Z-number R must lie in [0, 1], got {R.tolist()}")
        object.__setattr__(self, "R", R)

    def alpha_cuts(self, alphas=ALPHA_LEVELS):
        """Alpha-cuts ``((L_A, U_A), (L_R, U_R))`` of both parts."""
        return alpha_cuts(self.A, alphas), alpha_cuts(self.R, alphas)

    def crisp(self):
        """Crisp value ``P(A) * P(R)`` (eq. 15 with GMIR, eq. 17)."""
        return float(gmir(self.A) * gmir(self.R))
