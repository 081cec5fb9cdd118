"""Intersection search of the describing-function prediction.

python-control's :func:`control.describing_function_response` (as
:func:`describing_function_response`, its segment search vectorised) on
the loop normalised to unit gain (:func:`_intersections`), the polishing root
search (:func:`_polish`), and the branches of cycles locked to a whole
period (:func:`_locked_branches`).
"""
import math
import warnings

import control as ct
import numpy as np
from scipy.optimize import brentq, minimize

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


def describing_function_response(H, F, A, omega, refine=True):
    """:func:`control.describing_function_response`, its search vectorised.

    The same result, bit for bit (tested against python-control): the
    Nyquist response of `H` on `omega` (python-control's
    :func:`~control.nyquist_response`), ``N_vals = -1 / N(A)`` from
    :func:`control.describing_function`, the segment-intersection test of
    python-control's ``_find_intersection`` (same floating-point
    operations, same 1e-8 threshold, same order of the pairs, NaNs passing
    as they do there) evaluated on every pair of segments at once instead
    of in a double Python loop, and the same refinement
    (:func:`scipy.optimize.minimize` of ``|1 + H N|^2`` from the
    interpolated guess, the same warning when it fails). With the default
    800 frequencies and 160 amplitudes the loop was 128,000 Python calls
    per branch, three quarters of a heading-loop analysis.

    Parameters
    ----------
    H : LTI system
    F : callable or DescribingFunctionNonlinearity
    A : array_like
        Amplitudes.
    omega : array_like
        Frequencies of the Nyquist curve, rad/s.
    refine : bool, default True

    Returns
    -------
    control.DescribingFunctionResponse
    """
    A = np.asarray(A)
    response = ct.nyquist_response(H, omega, warn_encirclements=False,
                                   warn_nyquist=False)
    H_omega, H_vals = response.contour.imag, H(response.contour)
    N_vals = -1 / ct.describing_function(F, A)
    # python-control's _find_intersection(N_vals[i], N_vals[i+1],
    # H_vals[j], H_vals[j+1]) on every pair (i, j) at once
    L1a, L1t = N_vals[:-1, None], (N_vals[1:] - N_vals[:-1])[:, None]
    L2a, L2t = H_vals[None, :-1], (H_vals[1:] - H_vals[:-1])[None, :]
    b = L1a - L2a
    with np.errstate(divide="ignore", invalid="ignore"):
        detM = L1t.imag * L2t.real - L1t.real * L2t.imag
        s1 = (L2t.imag * b.real - L2t.real * b.imag) / detM
        s2 = (L1t.imag * b.real - L1t.real * b.imag) / detM
    # written as the negation of python-control's early returns, so that
    # NaNs (which fail every comparison) pass as they do there
    hit = (~(np.abs(detM) < 1e-8) & ~((s1 < 0) | (s1 > 1))
           & ~((s2 < 0) | (s2 > 1)))
    positions, intersections = [], []
    for i, j in zip(*np.nonzero(hit)):
        s_amp, s_omega = s1[i, j], s2[i, j]
        a_guess = (1 - s_amp) * A[i] + s_amp * A[i+1]
        omega_guess = (1 - s_omega) * H_omega[j] + s_omega * H_omega[j+1]
        a_final, omega_final = a_guess, omega_guess
        if refine:
            def _cost(x):
                if x[0] < 0 or x[1] < 0:
                    return 1
                return abs(1 + H(1j * x[1]) *
                           ct.describing_function(F, x[0]))**2
            res = minimize(_cost, [a_guess, omega_guess])
            if not res.success:
                warnings.warn("not able to refine result; returning "
                              "estimate")
            else:
                a_final, omega_final = res.x[0], res.x[1]
        positions.append(H(1j * omega_final))
        intersections.append((a_final, omega_final))
    return ct.DescribingFunctionResponse(response, N_vals, positions,
                                         intersections)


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
            resp = describing_function_response(
                H * (1.0 / gain), _Scaled(nl, gain), A, omega, refine=True)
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
