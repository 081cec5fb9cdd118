"""Intersection search of the describing-function prediction.

python-control's :func:`control.describing_function_response` on the loop
normalised to unit gain (:func:`_intersections`), the polishing root
search (:func:`_polish`), and the branches of cycles locked to a whole
period (:func:`_locked_branches`).
"""
import math
import warnings

import control as ct
import numpy as np
from scipy.optimize import brentq

from .cycles import DFBranch, LimitCycle
from .orbits import periodic_orbit
from .sampled_df import SampledNonlinearity, locked_balances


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

        resp, found = _intersections(H, nl, A, omega, N_of, gain, w_M,
                                     w_max, [])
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
        branches.append(DFBranch("locked", nl, resp,
                                 np.abs(nl.sampled_gain(A)) * G_M / gain))
        cycles.append(LimitCycle(
            a_star, w_M, orbit.stability, "sampled describing function",
            float(np.max(np.abs(nl.pattern_samples(a_star)))),
            orbit.spectral_radius, "sampled", "locked", orbit))
    return branches
