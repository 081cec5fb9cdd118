"""Limit cycles of the heading loop predicted by describing function.

Intersections of ``H(j omega)`` with ``-1/N(A)`` from
:func:`control.describing_function_response`, checked
(:func:`predict_limit_cycles`): of the sampled describing function, one
branch per sampling pattern, polished into exact orbits whose Floquet
multipliers give the stability; or of the classical one, with Loeb's
stability test.
"""
import math
import warnings
from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy.optimize import brentq

from ..._checks import as_finite_array, check_choice
from .nonlinearity import describing_function
from .orbits import periodic_orbit
from .sampled_df import (SampledNonlinearity, locked_balances,
                         sampling_patterns)

__all__ = ["LimitCycle", "DFBranch", "DFPrediction", "predict_limit_cycles"]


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


@dataclass(frozen=True, eq=False)
class DFPrediction:
    """What :func:`predict_limit_cycles` found.

    Attributes
    ----------
    cycles : list of LimitCycle
        Every checked intersection of every branch, by amplitude.
    branches : list of DFBranch
        One per sampling pattern (one for the classical method).
    amplitudes : ndarray
        The amplitudes of the analysis, rad.
    omega_180, gain : float
        Phase crossover of the loop (sampled ``G`` or continuous ``H``)
        and its gain there, s: a cycle needs ``N(A) = 1 / gain``.
    grows : bool
        ``N(A) gain > 1`` at the largest amplitude: the loop is unstable
        there, so oscillations grow beyond it (the heading spins).
    method : str
        ``"sampled"`` or ``"continuous"``.
    notes : list of str
    """

    cycles: list
    branches: list
    amplitudes: np.ndarray
    omega_180: float
    gain: float
    grows: bool
    method: str = "sampled"
    notes: list = field(default_factory=list)

    @property
    def stable_cycles(self):
        return [c for c in self.cycles if c.stable]

    @property
    def response(self):
        """python-control's result of the first branch."""
        return self.branches[0].response

    @property
    def N(self):
        """Largest describing function over the branches, per amplitude."""
        return np.max([b.N for b in self.branches], axis=0)

    @property
    def source(self):
        return ("sampled describing function" if self.method == "sampled"
                else "describing function")

    def plot(self, **kwargs):
        """python-control's Nyquist / describing-function plot (branch 1)."""
        return ct.describing_function_plot(self.response, **kwargs)


def _default_amplitudes(n=160, a_min=1e-4, a_max=math.pi * (1 - 1e-9)):
    # just below pi: a sample at +pi wraps to -pi (the same heading error)
    return np.geomspace(a_min, a_max, n)


class _Scaled(ct.DescribingFunctionNonlinearity):
    """``k N(A)`` of a nonlinearity (a loop normalised to unit gain)."""

    def __init__(self, nonlinearity, k):
        super().__init__()
        self.nonlinearity, self.k = nonlinearity, float(k)

    def __call__(self, x):
        return self.k * self.nonlinearity(x)

    def _isstatic(self):
        return True

    def describing_function(self, A):
        # python-control calls this with scalars and returns its own
        # numerical result as a 1-element array
        return self.k * complex(np.ravel(
            ct.describing_function(self.nonlinearity, A))[0])


METHODS = ("sampled", "continuous")


def _intersections(H, nl, A, omega, N_of, gain, w180, w_max, notes,
                   real_balance=False):
    """Checked intersections ``(a, w)`` of ``H`` with ``-1/N`` of `nl`.

    python-control's segment intersection test drops segments whose cross
    product is below 1e-8 (absolute), which at h = 0.05 s (|H| ~ 0.02 s)
    loses real crossings; so the search runs on the loop normalised to
    unit gain at the phase crossover, ``H / gain`` against ``gain N``.
    With `real_balance` (a real describing function on a loop whose
    crossover is exact) each intersection is polished to machine
    precision by a bracketing root search of ``N(A) gain = 1``
    (python-control's own refinement stops near 1e-7).
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with np.errstate(divide="ignore", invalid="ignore"):
            resp = ct.describing_function_response(
                H * (1.0 / gain), _Scaled(nl, gain), A, omega=omega,
                refine=True)
    refine_failed = any("refine" in str(w.message) for w in caught)
    found = []
    for a, w in resp.intersections:
        a, w = float(a), float(w)
        ok = (0 < w <= w_max and A[0] <= a <= A[-1])
        if ok:
            n = ct.describing_function(nl, [a])[0]
            ok = abs(1 + H(1j * w) * n) < 1e-3
        if not ok and refine_failed and A[0] <= a <= A[-1]:
            # polish on the exact phase crossover: N(A) gain = 1
            k = int(np.clip(np.searchsorted(A, a), 1, A.size - 1))
            lo, hi = A[max(k - 2, 0)], A[min(k + 1, A.size - 1)]
            f = lambda x: N_of(x) * gain - 1.0        # noqa: E731
            if f(lo) * f(hi) < 0:
                a, w = brentq(f, lo, hi, xtol=1e-12), w180
                ok = True
                notes.append("refined by root search on the exact phase "
                             "crossover")
        if ok and real_balance:
            a, w = _polish(a, A, lambda x: N_of(x) * gain - 1.0), w180
        if ok and not any(abs(a - b) <= 1e-3 * a and abs(w - v) <= 1e-3 * w
                          for b, v in found):
            found.append((a, w))
    return resp, found


def _polish(a, A, f):
    """Root of `f` bracketed by the amplitude grid next to `a` (else `a`)."""
    k = int(np.clip(np.searchsorted(A, a), 1, A.size - 1))
    pts = A[max(k - 2, 0):min(k + 2, A.size)]
    vals = [f(x) for x in pts]
    best = None
    for (x0, f0), (x1, f1) in zip(zip(pts, vals), zip(pts[1:], vals[1:])):
        if f0 == 0:
            return float(x0)
        if f0 * f1 < 0:
            r = brentq(f, x0, x1, xtol=1e-15, rtol=1e-15)
            if best is None or abs(r - a) < abs(best - a):
                best = r
    return a if best is None else float(best)


def predict_limit_cycles(nonlinearity, loop, A=None, omega=None,
                         method="sampled"):
    """Limit cycles of the sampled heading loop, by describing function.

    Calls :func:`control.describing_function_response` on the continuous
    LTI model of `loop` (Padé delay) and keeps the intersections that are
    real: frequency at most the Nyquist frequency ``pi/h`` (5 % slack for
    the Padé phase), amplitude inside `A`, and ``|1 + H N|`` below 1e-3.
    An intersection whose refinement python-control reported as failed is
    polished with a bracketing root search of ``N(A) gain = 1``.

    ``method="sampled"`` (default) passes one :class:`SampledNonlinearity`
    per sampling pattern: the describing function of sampler, slice and
    hold, with the alias factor that makes the balance on ``H`` the
    balance on the exact sampled ``G``. Each intersection is then polished
    into the exact periodic orbit of the sampled loop
    (:func:`periodic_orbit`, from the pattern's samples), whose Floquet
    multipliers give the stability. ``method="continuous"`` is the
    classical describing function ``N(A)`` of the slice against ``H``,
    stability by Loeb's criterion (stable where ``N`` decreases through
    ``1/gain``).

    Parameters
    ----------
    nonlinearity : StaticNonlinearity (e.g. FuzzySlice)
    loop : HeadingLoop
    A : array_like, optional
        Amplitudes, rad; default 160 geometric points 1e-4 .. pi.
    omega : array_like, optional
        Frequencies, rad/s; default 800 points up to 1.05 pi/h.
    method : {"sampled", "continuous"}, default "sampled"

    Returns
    -------
    DFPrediction
    """
    check_choice(method, "method", METHODS)
    A = _default_amplitudes() if A is None else np.sort(np.atleast_1d(
        as_finite_array(A, "amplitudes A")))
    if np.any(A <= 0):
        raise ValueError(f"amplitudes A must be positive, got min {A[0]!r}")
    w_max = 1.05 * loop.nyquist_frequency
    if omega is None:
        omega = np.linspace(w_max / 800, w_max, 800)
    H = loop.system()
    notes = []
    if method == "sampled":
        w180, gain = loop.sampled_phase_crossover()
        blocks = [SampledNonlinearity(nonlinearity, loop, p, w180)
                  for p in sampling_patterns(loop, w180)]
        measure = "sampled"
    else:
        w180, gain = loop.phase_crossover()
        blocks = [nonlinearity]
        measure = "continuous"
    source = ("sampled describing function" if method == "sampled"
              else "describing function")
    branches, cycles = [], []
    for nl in blocks:
        if method == "sampled":
            def N_of(a, nl=nl):
                return float(np.real(nl.sampled_gain([a])[0]))
            N = np.real(nl.sampled_gain(A))
            pattern = nl.pattern
        else:
            def N_of(a):
                return float(np.real(describing_function(nonlinearity,
                                                         [a])[0]))
            N = None
            pattern = "continuous"
        real_balance = (method == "continuous" and loop.lag == 0) or (
            method == "sampled" and nl.n_samples is not None
            and abs(nl.alias.imag) < 1e-9 * abs(nl.alias))
        resp, found = _intersections(H, nl, A, omega, N_of, gain, w180,
                                     w_max, notes, real_balance)
        if N is None:
            with np.errstate(divide="ignore"):
                N = np.real(-1.0 / resp.N_vals) / gain
        branches.append(DFBranch(pattern, nl, resp, N))
        for a, w in found:
            orbit = None
            if method == "sampled" and nl.n_samples is not None:
                orbit = periodic_orbit(nonlinearity, loop,
                                       nl.pattern_samples(a))
            if orbit is not None:
                stability, mult = orbit.stability, orbit.spectral_radius
            else:
                da = 1e-3 * a
                stable = N_of(a + da) < N_of(max(a - da, 1e-12))
                stability, mult = ("stable" if stable else "unstable"), None
            peak = (float(np.max(np.abs(nl.pattern_samples(a))))
                    if method == "sampled" and nl.n_samples else None)
            cycles.append(LimitCycle(a, w, stability, source, peak, mult,
                                     measure, None if method != "sampled"
                                     else pattern, orbit))
    if method == "sampled":
        branches += _locked_branches(nonlinearity, loop, H, A, omega, w_max,
                                     gain, cycles, notes)
    cycles.sort(key=lambda c: c.amplitude)
    grows = bool(any(b.N[-1] * gain > 1.0 for b in branches
                     if b.pattern != "locked"))
    if grows:
        notes.append(f"N(A) gain > 1 up to A = {A[-1]:.3g} rad: "
                     "oscillations grow beyond the analysed amplitudes")
    return DFPrediction(cycles, branches, A, w180, gain, grows, method,
                        notes)


def _locked_branches(nonlinearity, loop, H, A, omega, w_max, gain, cycles,
                     notes):
    """Branches of cycles locked to a whole period (:func:`locked_balances`).

    Each balance becomes a :class:`SampledNonlinearity` at its period and
    phase, whose intersection python-control must find at that period;
    it is kept only if it polishes into an exact orbit (new ones are
    appended to `cycles`).
    """
    branches = []
    for M, psi, a_star in locked_balances(nonlinearity, loop, A):
        w_M = 2 * math.pi / (M * loop.h)
        nl = SampledNonlinearity(nonlinearity, loop, "locked", w_M,
                                 phase=psi)
        G_M = abs(complex(loop.sample_response(w_M)))

        def N_of(a, nl=nl, G_M=G_M):
            return float(abs(nl.sampled_gain([a])[0])) * G_M / gain

        _, found = _intersections(H, nl, A, omega, N_of, gain, w_M, w_max,
                                  [])
        if not any(abs(a / a_star - 1) < 1e-2 and abs(w / w_M - 1) < 1e-2
                   for a, w in found):
            continue
        orbit = periodic_orbit(nonlinearity, loop, nl.pattern_samples(a_star))
        if orbit is None:
            notes.append(f"locked balance at {M} samples, A = {a_star:.4g} "
                         "rad: no exact orbit nearby, dropped")
            continue
        if any(c.orbit is not None and c.orbit.n_samples == M and
               abs(c.orbit.amplitude / orbit.amplitude - 1) < 1e-6
               for c in cycles):
            continue
        resp = _intersections(H, nl, A, omega, N_of, gain, w_M, w_max, [])[0]
        branches.append(DFBranch("locked", nl, resp,
                                 np.abs(nl.sampled_gain(A)) * G_M / gain))
        cycles.append(LimitCycle(
            a_star, w_M, orbit.stability, "sampled describing function",
            float(np.max(np.abs(nl.pattern_samples(a_star)))),
            orbit.spectral_radius, "sampled", "locked", orbit))
    return branches
