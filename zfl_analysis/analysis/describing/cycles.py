"""Result records of the describing-function analysis: cycles and branches."""
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["LimitCycle", "DFBranch"]


@dataclass(frozen=True)
class LimitCycle:
    """A limit cycle (predicted or exact).

    Attributes
    ----------
    amplitude : float
        First-harmonic amplitude of ``phi_e``, rad: of the continuous
        ``phi_e(t)`` (``measure == "continuous"``, the classical describing
        function) or of its samples (``measure == "sampled"``).
    frequency : float
        rad/s.
    stability : str
        ``"stable"``, ``"unstable"`` or ``"neutral"``: from the Floquet
        multipliers of the exact orbit where one was found (`orbit`), else
        Loeb's criterion; neutral where the slice is flat (e.g. saturated:
        then every offset copy of the orbit is an orbit too).
    source : str
        ``"sampled describing function"``, ``"describing function"`` or
        ``"exact period-2"``.
    peak : float or None
        Peak deviation of ``phi_e``, rad, where known.
    multiplier : float or None
        Exact orbits: largest Floquet multiplier magnitude (below 1:
        stable).
    measure : str
        ``"continuous"`` or ``"sampled"`` (what `amplitude` measures).
    pattern : str or None
        Sampling pattern of a sampled prediction (``"crest"``,
        ``"straddle"``, ``"averaged"``).
    orbit : PeriodicOrbit or None
        The exact orbit of the sampled loop this prediction converged to.
    """

    amplitude: float
    frequency: float
    stability: str
    source: str = "describing function"
    peak: float = None
    multiplier: float = None
    measure: str = "continuous"
    pattern: str = None
    orbit: object = field(default=None, compare=False, repr=False)

    @property
    def stable(self):
        """True unless the cycle repels (stable or neutral)."""
        return self.stability != "unstable"

    @property
    def period(self):
        """s."""
        return 2 * math.pi / self.frequency


@dataclass(frozen=True, eq=False)
class DFBranch:
    """One sampling pattern's describing function and python-control result.

    Attributes
    ----------
    pattern : str
        ``"continuous"`` (classical) or a sampling pattern.
    nonlinearity : DescribingFunctionNonlinearity
        What was passed to :func:`control.describing_function_response`.
    response : control.DescribingFunctionResponse
    N : ndarray
        Real part of the describing function (classical ``N(A)`` or the
        sampled ``N_d(A)``) on the prediction's amplitudes, 1/s.
    """

    pattern: str
    nonlinearity: object
    response: object
    N: np.ndarray
