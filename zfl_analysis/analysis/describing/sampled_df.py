"""The sampled describing function: sampler, F and hold as one block.

A sampled controller never sees the sinusoid the classical describing
function assumes: it sees ``N`` samples of it per period. For a cycle of
``N = 2 pi / (omega h)`` samples per period with the samples at phases
``theta_k = 2 pi k / N + psi`` of ``x = A sin(theta)``, the *sampled*
describing function is the ratio of the first harmonics (DFT bins) of
the command sequence and of the sample sequence,

``N_d(A) = sum F(A sin theta_k) e^{-j theta_k} / sum A sin(theta_k) e^{-j theta_k}``,

and the loop balances where ``1 + G(e^{j omega h}) N_d(A) = 0`` with the
exact sample-to-sample response ``G`` (:meth:`HeadingLoop.sample_response`).
For a period of two samples there is a single harmonic, so the balance is
exact (``F(a) = 2 a / h``); for longer periods only the command's higher
harmonics are neglected.

The sampling phase ``psi`` matters. Where the phase crossover falls on a
whole number of samples per period (no lag: ``N = 2 (2 d + 1)``), a
symmetric cycle has its samples either at the crests (``"crest"``,
``psi = pi / 2``) or straddling them (``"straddle"``, ``psi = pi / 2 +
pi / N``); both make ``N_d`` real, and each is a branch of the analysis
(two coexisting cycles are possible). Otherwise the sampling phase drifts
from period to period and averages out (``"averaged"``): ``N_d`` is then
the classical ``N(A)``, but the loop is still ``G``, not ``H``.

:class:`SampledNonlinearity` packs ``N_d(A)`` times the alias factor
``G / H`` into the ``describing_function`` method python-control's
:func:`control.describing_function_response` uses, so the intersection
with the continuous Padé model ``H`` is the sampled balance.
"""
import math

import control as ct
import numpy as np
from scipy.optimize import root

from ..._checks import as_finite_array, check_choice
from .nonlinearity import describing_function

__all__ = ["SampledNonlinearity", "sampling_patterns", "locked_balances",
           "PATTERNS"]

#: Sampling patterns of a cycle (see the module docstring).
PATTERNS = ("crest", "straddle", "averaged", "locked")

#: Samples per period this close to a whole number count as whole.
WHOLE = 1e-6


def sampling_patterns(loop, frequency=None):
    """The sampling patterns a cycle at `frequency` can have in `loop`.

    Parameters
    ----------
    loop : HeadingLoop
    frequency : float, optional
        rad/s; default the sampled phase crossover.

    Returns
    -------
    tuple of str
        ``("crest",)`` for a period of two samples, ``("crest",
        "straddle")`` for a whole number above 2, ``("averaged",)``
        otherwise.
    """
    if frequency is None:
        frequency = loop.sampled_phase_crossover()[0]
    n = 2 * math.pi / (frequency * loop.h)
    if abs(n - round(n)) > WHOLE:
        return ("averaged",)
    return ("crest",) if round(n) == 2 else ("crest", "straddle")


class SampledNonlinearity(ct.DescribingFunctionNonlinearity):
    """Sampler, static nonlinearity and hold, at one cycle frequency.

    Calling it evaluates ``F`` (so it is still the controller); its
    :meth:`describing_function` is the sampled describing function times
    the alias factor ``G / H`` of `loop` at `frequency`, which is what
    :func:`control.describing_function_response` needs to find the
    sampled balance on the continuous model ``loop.system()``.

    Parameters
    ----------
    nonlinearity : StaticNonlinearity (e.g. FuzzySlice)
    loop : HeadingLoop
    pattern : {"crest", "straddle", "averaged"}, default "crest"
    frequency : float, optional
        Cycle frequency, rad/s; default the sampled phase crossover.
    num_points : int, default 400
        Quadrature points of the ``"averaged"`` pattern.

    Attributes
    ----------
    n_samples : int or None
        Samples per period (None for ``"averaged"``).
    phase : float or None
        Sampling phase ``psi`` of the first sample, rad.
    alias : complex
        ``G(e^{j omega h}) / H(j omega)`` at `frequency`.
    """

    def __init__(self, nonlinearity, loop, pattern="crest", frequency=None,
                 num_points=400, phase=None):
        super().__init__()
        check_choice(pattern, "sampling pattern", PATTERNS)
        if frequency is None:
            frequency = loop.sampled_phase_crossover()[0]
        self.nonlinearity, self.loop = nonlinearity, loop
        self.pattern, self.frequency = pattern, float(frequency)
        self.num_points = int(num_points)
        allowed = sampling_patterns(loop, self.frequency)
        if pattern == "locked":
            n = 2 * math.pi / (self.frequency * loop.h)
            if abs(n - round(n)) > WHOLE or round(n) < 2 or phase is None:
                raise ValueError(f"a locked pattern needs a whole number of "
                                 f"samples per period (got {n:.6g}) and a "
                                 f"sampling phase (got {phase!r})")
            self.n_samples, self.phase = int(round(n)), float(phase)
        elif pattern not in allowed:
            n = 2 * math.pi / (self.frequency * loop.h)
            raise ValueError(f"sampling pattern {pattern!r} impossible for "
                             f"a cycle of {n:.6g} samples per period; "
                             f"possible: {allowed}")
        elif pattern == "averaged":
            self.n_samples, self.phase = None, None
        else:
            N = int(round(2 * math.pi / (self.frequency * loop.h)))
            self.n_samples = N
            self.phase = math.pi / 2 + (math.pi / N if pattern == "straddle"
                                        else 0.0)
        self.alias = complex(loop.alias_factor(self.frequency))
        # the pattern is fixed: python-control calls describing_function
        # once per amplitude, so the samples and the DFT kernel are built
        # here, not per call
        if self.n_samples is not None:
            self._unit = self._unit_samples()
            N = self.n_samples
            self._kern = (np.array([1.0, -1.0]) if N == 2 else
                          np.exp(-2j * math.pi * np.arange(N) / N))
        self.name = f"sampled {getattr(nonlinearity, 'name', 'F')}"

    def __call__(self, x):
        return self.nonlinearity(x)

    def _isstatic(self):
        return True

    def sample_phases(self):
        """``theta_k`` of the pattern's samples over one period, rad."""
        k = np.arange(self.n_samples)
        return 2 * math.pi * k / self.n_samples + self.phase

    def _unit_samples(self):
        s = np.sin(self.sample_phases())
        # a straddling pattern has samples at the zero crossings: exactly
        # 0 (sin(pi) = 1.2e-16 would flip a relay)
        s[np.abs(s) < 1e-12] = 0.0
        return s

    def pattern_samples(self, amplitude):
        """The heading errors a cycle of `amplitude` is sampled at, rad."""
        return float(amplitude) * self._unit

    def sampled_gain(self, A):
        """``N_d(A)``: first harmonic of the commands over the samples', 1/s.

        Parameters
        ----------
        A : array_like
            Amplitudes of the sinusoid through the samples, rad (> 0).

        Returns
        -------
        ndarray of complex
        """
        A = np.atleast_1d(np.asarray(A, dtype=float))
        # python-control's refinement probes A = 0 (and may wander): use
        # the small-signal limit there, never evaluate F at NaN
        nan = np.isnan(A)
        A = np.where(nan | (A <= 0), 1e-9, A)
        if self.pattern == "averaged":
            out = describing_function(self.nonlinearity, A, self.num_points)
            return np.where(nan, np.nan, out)
        x = A[:, None] * self._unit[None, :]
        y = self.nonlinearity(x.ravel()).reshape(x.shape)
        return np.where(nan, np.nan, (y @ self._kern) / (x @ self._kern))

    def describing_function(self, A):
        """``N_d(A) G/H``: the gain python-control balances against ``H``."""
        out = self.sampled_gain(A) * self.alias
        return out[0] if np.ndim(A) == 0 else out

    def __repr__(self):
        return (f"<SampledNonlinearity {self.pattern} "
                f"{self.n_samples or 'drifting'} samples/period of "
                f"{getattr(self.nonlinearity, 'name', 'F')}>")


def locked_balances(nonlinearity, loop, A, n_phase=40, periods=None):
    """Cycles locked to a whole number of samples: ``(M, psi, a)`` balances.

    Where the sampled phase crossover is not a whole number ``N`` of
    samples per period (an actuator lag), the loop can lock to a nearby
    whole period ``M`` instead, the sampling phase making up the phase
    ``G`` lacks there: ``1 + G(e^{j omega_M h}) N_d(a, psi) = 0`` with
    ``omega_M = 2 pi / (M h)``, two real equations for the amplitude and
    the phase. Solved from the sign changes of both parts on an
    ``A x psi`` grid, then by :func:`scipy.optimize.root`.

    Parameters
    ----------
    nonlinearity : StaticNonlinearity (vectorised)
    loop : HeadingLoop
    A : array_like
        Amplitudes searched, rad.
    n_phase : int, default 40
        Phases per ``2 pi / M`` (the phases of one sampling grid).
    periods : sequence of int, optional
        Whole periods tried; default ``floor(N)`` and ``ceil(N)`` (none
        when N is whole: the crest and straddling patterns cover it).

    Returns
    -------
    list of (int, float, float)
        ``(M, psi, a)``, by M then a.
    """
    A = np.sort(np.atleast_1d(as_finite_array(A, "amplitudes A")))
    if A.size < 2 or A[0] <= 0:
        raise ValueError("amplitudes A must be at least two positive values")
    if periods is None:
        n = 2 * math.pi / (loop.sampled_phase_crossover()[0] * loop.h)
        if abs(n - round(n)) <= WHOLE:
            return []
        periods = sorted({int(math.floor(n)), int(math.ceil(n))})
    out = []
    for M in periods:
        if M < 3:
            continue
        G = complex(loop.sample_response(2 * math.pi / (M * loop.h)))
        k = np.arange(M)
        kern = np.exp(-2j * math.pi * k / M)

        def residual(a, psi, M=M, G=G, k=k, kern=kern):
            x = (np.asarray(a)[..., None]
                 * np.sin(2 * math.pi * k / M + np.asarray(psi)[..., None]))
            y = nonlinearity(x.ravel()).reshape(x.shape)
            return 1 + G * (y @ kern) / (x @ kern)

        psi = np.arange(n_phase) * 2 * math.pi / (M * n_phase)
        R = residual(A[:, None], psi[None, :])
        # cells (amplitude step x phase step, the phase axis periodic)
        # whose four corners change sign in both parts
        corners = [R[:-1], R[1:], np.roll(R, -1, axis=1)[:-1],
                   np.roll(R, -1, axis=1)[1:]]
        seeds = np.ones(R[:-1].shape, dtype=bool)
        for part in (np.real, np.imag):
            c = np.stack([part(v) for v in corners])
            seeds &= (c.min(axis=0) < 0) & (c.max(axis=0) > 0)

        def f(z):
            r = complex(residual(z[0], z[1]))
            return [r.real, r.imag]

        found = []
        for i, j in zip(*np.nonzero(seeds)):
            sol = root(f, [A[i], psi[j]], method="hybr")
            a, p = float(sol.x[0]), float(sol.x[1]) % (2 * math.pi / M)
            if (not sol.success or not A[0] <= a <= A[-1]
                    or abs(complex(residual(a, p))) > 1e-9):
                continue
            if not any(abs(a - b) <= 1e-6 * a and abs(p - q) <= 1e-6
                       for b, q in found):
                found.append((a, p))
        out += [(M, p, a) for a, p in sorted(found)]
    return out
