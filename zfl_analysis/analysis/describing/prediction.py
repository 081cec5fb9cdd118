"""Limit cycles of the heading loop predicted by describing function.

Intersections of ``H(j omega)`` with ``-1/N(A)`` from
:func:`control.describing_function_response`, checked
(:func:`predict_limit_cycles`): of the sampled describing function, one
branch per sampling pattern, polished into exact orbits whose Floquet
multipliers give the stability; or of the classical one, with Loeb's
stability test.
"""
import math
from dataclasses import dataclass, field

import control as ct
import numpy as np

from ..._checks import as_finite_array, check_choice
from .nonlinearity import describing_function
from .orbits import orbit_of_cycle
from .sampled_df import SampledNonlinearity, sampling_patterns
from .cycles import DFBranch, LimitCycle
from .intersections import _intersections, _locked_branches

__all__ = ["LimitCycle", "DFBranch", "DFPrediction", "predict_limit_cycles"]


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


METHODS = ("sampled", "continuous")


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
    balance on the exact sampled ``G`` (and, where the crossover is not a
    whole number of samples, the branches locked to a neighbouring whole
    period, :func:`locked_balances`). Each intersection is then polished
    into the exact periodic orbit of the sampled loop it stands for
    (:func:`orbit_of_cycle`), whose Floquet multipliers give the
    stability; branches ending on one orbit report it once.
    ``method="continuous"`` is the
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
                orbit = orbit_of_cycle(nonlinearity, loop, nl.n_samples, a,
                                       nl.phase)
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
        cycles = _one_per_orbit(cycles)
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


def _one_per_orbit(cycles):
    """Cycles of different branches that stand for the same exact orbit: one.

    Kept: the cycle whose predicted amplitude is nearest the orbit's.
    """
    out = []
    for c in sorted(cycles, key=lambda c: (
            c.orbit is None,
            abs(c.orbit.amplitude / c.amplitude - 1) if c.orbit else 0.0)):
        o = c.orbit
        if o is not None and any(
                d.orbit is not None and d.orbit.n_samples == o.n_samples
                and abs(d.orbit.amplitude / o.amplitude - 1) < 1e-9
                and abs(d.orbit.spectral_radius / o.spectral_radius - 1)
                < 1e-6 for d in out):
            continue
        out.append(c)
    return out
