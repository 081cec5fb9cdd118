"""Limit cycles of the heading loop predicted by describing function.

Intersections of ``H(j omega)`` with ``-1/N(A)`` from
:func:`control.describing_function_response`, checked, with Loeb's
stability test (:func:`predict_limit_cycles`).
"""
import math
import warnings
from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy.optimize import brentq

from ..._checks import as_finite_array
from .nonlinearity import describing_function

__all__ = ["LimitCycle", "DFPrediction", "predict_limit_cycles"]


@dataclass(frozen=True)
class LimitCycle:
    """A limit cycle (predicted or exact).

    Attributes
    ----------
    amplitude : float
        First-harmonic amplitude of ``phi_e``, rad.
    frequency : float
        rad/s.
    stability : str
        ``"stable"``, ``"unstable"`` or ``"neutral"``: Loeb's criterion
        (predicted) or the orbit's multiplier (exact; neutral where the
        slice is flat, e.g. saturated: then every offset copy of the
        orbit is an orbit too).
    source : str
        ``"describing function"`` or ``"exact period-2"``.
    peak : float or None
        Peak deviation of ``phi_e``, rad, where known.
    multiplier : float or None
        Exact orbits: ``d phi_{k+2} / d phi_k = (1 - h F'(a))^2`` (below
        1: stable).
    """

    amplitude: float
    frequency: float
    stability: str
    source: str = "describing function"
    peak: float = None
    multiplier: float = None

    @property
    def stable(self):
        """True unless the cycle repels (stable or neutral)."""
        return self.stability != "unstable"

    @property
    def period(self):
        """s."""
        return 2 * math.pi / self.frequency


@dataclass(frozen=True, eq=False)
class DFPrediction:
    """What :func:`predict_limit_cycles` found.

    Attributes
    ----------
    cycles : list of LimitCycle
        Every checked intersection, by amplitude.
    response : control.DescribingFunctionResponse
        python-control's result (for :meth:`plot` and inspection); its
        ``N_vals`` hold ``-1/N(A)``.
    amplitudes : ndarray
        The amplitudes of the analysis, rad.
    N : ndarray
        ``N(A)`` (real part), 1/s.
    omega_180, gain : float
        Phase crossover of the exact H and ``|H|`` there.
    grows : bool
        ``N(A) |H| > 1`` at the largest amplitude: the loop is unstable
        there, so oscillations grow beyond it (the heading spins).
    notes : list of str
    """

    cycles: list
    response: object
    amplitudes: np.ndarray
    N: np.ndarray
    omega_180: float
    gain: float
    grows: bool
    notes: list = field(default_factory=list)

    @property
    def stable_cycles(self):
        return [c for c in self.cycles if c.stable]

    def plot(self, **kwargs):
        """python-control's Nyquist / describing-function plot."""
        return ct.describing_function_plot(self.response, **kwargs)


def _default_amplitudes(n=160, a_min=1e-4, a_max=math.pi):
    return np.geomspace(a_min, a_max, n)


def predict_limit_cycles(nonlinearity, loop, A=None, omega=None):
    """Limit cycles of ``H`` with ``F`` in negative feedback, by describing function.

    Calls :func:`control.describing_function_response` on the continuous
    LTI model of `loop` (Padé delay) and keeps the intersections that are
    real: frequency at most the Nyquist frequency ``pi/h`` (5 % slack for
    the Padé phase), amplitude inside `A`, and ``|1 + H N|`` below 1e-3.
    An intersection whose refinement python-control reported as failed is
    polished with a bracketing root search of ``N(A) |H(j w_180)| = 1``.
    Stability by Loeb's criterion: stable where ``N(A)`` decreases
    through ``1/|H|``.

    Parameters
    ----------
    nonlinearity : StaticNonlinearity (e.g. FuzzySlice)
    loop : HeadingLoop
    A : array_like, optional
        Amplitudes, rad; default 160 geometric points 1e-4 .. pi.
    omega : array_like, optional
        Frequencies, rad/s; default 800 points up to 1.05 pi/h.

    Returns
    -------
    DFPrediction
    """
    A = _default_amplitudes() if A is None else np.sort(np.atleast_1d(
        as_finite_array(A, "amplitudes A")))
    w_max = 1.05 * loop.nyquist_frequency
    if omega is None:
        omega = np.linspace(w_max / 800, w_max, 800)
    H = loop.system()
    notes = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with np.errstate(divide="ignore", invalid="ignore"):
            resp = ct.describing_function_response(H, nonlinearity, A,
                                                   omega=omega, refine=True)
    refine_failed = any("refine" in str(w.message) for w in caught)
    N = -1.0 / resp.N_vals
    w180, gain = loop.phase_crossover()

    def N_of(a):
        return float(np.real(describing_function(nonlinearity, [a])[0]))

    cycles = []
    for a, w in resp.intersections:
        a, w = float(a), float(w)
        ok = (0 < w <= w_max and A[0] <= a <= A[-1])
        if ok:
            res = abs(1 + H(1j * w) * describing_function(nonlinearity, [a])[0])
            ok = res < 1e-3
        if not ok and refine_failed and A[0] <= a <= A[-1]:
            # polish on the exact phase crossover: N(A) = 1 / |H(j w180)|
            k = int(np.clip(np.searchsorted(A, a), 1, A.size - 1))
            lo, hi = A[max(k - 2, 0)], A[min(k + 1, A.size - 1)]
            f = lambda x: N_of(x) * gain - 1.0        # noqa: E731
            try:
                if f(lo) * f(hi) < 0:
                    a, w = brentq(f, lo, hi, xtol=1e-10), w180
                    ok = True
                    notes.append("refined by root search on the exact phase "
                                 "crossover")
            except ValueError:
                pass
        if not ok:
            continue
        if any(abs(a - c.amplitude) <= 1e-3 * a and abs(w - c.frequency)
               <= 1e-3 * w for c in cycles):
            continue
        da = 1e-3 * a
        stable = N_of(a + da) < N_of(max(a - da, 1e-12))
        cycles.append(LimitCycle(a, w, "stable" if stable else "unstable"))
    cycles.sort(key=lambda c: c.amplitude)
    grows = bool(np.real(N[-1]) * gain > 1.0)
    if grows:
        notes.append(f"N(A) |H| > 1 up to A = {A[-1]:.3g} rad: oscillations "
                     "grow beyond the analysed amplitudes")
    return DFPrediction(cycles, resp, A, np.real(N), w180, gain, grows, notes)
