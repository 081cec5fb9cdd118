"""The sampled-data heading loop itself: exact simulation, period-2 orbits.

:func:`simulate_heading_loop` simulates the loop exactly (held commands,
exact integration, exact lag between samples) and
:meth:`HeadingLoopResponse.cycle` measures what it settles into;
:func:`period_two_orbits` finds the exact period-2 orbits of the loop
without delay or lag: ``F(a) = 2 a / h`` (a chord of slope ``2/h``).
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..._checks import as_finite_array
from .nonlinearity import _wrap_scalar, wrap
from .orbits import NEUTRAL, sampled_harmonic
from .cycles import LimitCycle

__all__ = ["SimulatedCycle", "HeadingLoopResponse", "simulate_heading_loop",
           "period_two_orbits"]


def period_two_orbits(nonlinearity, h, a_max=math.pi, n=20000):
    """Exact symmetric period-2 orbits of the sampled loop (no delay, no lag).

    With ``phi_{k+1} = phi_k - h F(phi_k)`` and F odd, ``phi_k = +-a``
    alternates exactly when ``F(a) = 2 a / h`` (a chord of slope ``2/h``
    through the origin). Between samples ``phi_e`` is a triangle wave of
    peak ``a``, whose first harmonic is ``8 a / pi^2``. The orbit is stable
    when ``|1 - h F'(a)| < 1`` (neutral within ``NEUTRAL`` of 1, as for
    :class:`PeriodicOrbit`).

    Parameters
    ----------
    nonlinearity : StaticNonlinearity
    h : float
        s.
    a_max : float, default pi
        Largest peak considered, rad.

    Returns
    -------
    list of LimitCycle
        ``amplitude`` = first harmonic, ``peak`` = a, frequency ``pi/h``.
    """
    a = np.linspace(a_max / n, a_max, n)
    g = nonlinearity(a) - 2 * a / h
    out = []
    roots = np.flatnonzero(np.sign(g[1:]) * np.sign(g[:-1]) < 0)
    for k in roots:
        r = brentq(lambda x: nonlinearity(x) - 2 * x / h, a[k], a[k + 1],
                   xtol=1e-13)
        d = 1e-6 * max(r, 1e-6)
        slope = (nonlinearity(r + d) - nonlinearity(r - d)) / (2 * d)
        multiplier = (1 - h * slope) ** 2
        stability = ("neutral" if abs(multiplier - 1) <= NEUTRAL else
                     "stable" if multiplier < 1 else "unstable")
        out.append(LimitCycle(8 * r / math.pi ** 2, math.pi / h, stability,
                              "exact period-2", peak=float(r),
                              multiplier=float(multiplier)))
    return out


@dataclass(frozen=True)
class SimulatedCycle:
    """What a simulated heading loop settled into.

    Attributes
    ----------
    kind : str
        ``"equilibrium"`` (period 1: constant, or creeping by less than the
        tolerance per sample), ``"periodic"`` or ``"irregular"``.
    amplitude : float
        First-harmonic amplitude of ``phi_e(t)`` over one period, rad
        (0 for an equilibrium).
    peak : float
        Largest ``|phi_e - mean|`` over the period, rad.
    period : float or None
        Period of the dominant oscillation, s.
    samples : int or None
        Samples after which the sampled sequence repeats (the period, or
        a whole number of periods for a loop locked to a rational
        number of samples per cycle).
    mean : float
        Mean heading error, rad (an equilibrium's offset, e.g. Z-FL's dead
        band).
    sampled_amplitude : float
        First-harmonic amplitude of the *samples* over one period
        (:func:`sampled_harmonic`), rad: what the sampled describing
        function predicts.
    """

    kind: str
    amplitude: float
    peak: float
    period: float
    samples: int
    mean: float
    sampled_amplitude: float = 0.0

    def amplitude_of(self, measure):
        """`amplitude` (``"continuous"``) or `sampled_amplitude`."""
        return (self.sampled_amplitude if measure == "sampled"
                else self.amplitude)

    @property
    def frequency(self):
        return None if not self.period else 2 * math.pi / self.period

    @property
    def sustained(self):
        return self.kind != "equilibrium"

    @property
    def passes_half_turn(self):
        """The heading error goes beyond +-180 deg: spinning (a swing
        beyond pi), or a cycle about the backward heading
        (``|wrap(mean)| + peak > pi``)."""
        return self.sustained and (
            self.peak > math.pi
            or abs(_wrap_scalar(self.mean)) + self.peak > math.pi)

    def same_outcome(self, other):
        """True if this is the outcome `other` stands for.

        Same kind and samples per period, first-harmonic amplitude within
        1e-3 of `other`'s (relative, plus 1e-9 rad), and for an equilibrium
        a mean within 1e-4 rad; two irregular (quasi-periodic) cycles are
        the same within 2 % in amplitude and period.
        """
        if self.kind == other.kind == "irregular":
            # quasi-periodic: the same torus measured over different
            # windows differs by a few per mille to a per cent
            return (abs(self.amplitude / max(other.amplitude, 1e-12) - 1)
                    <= 2e-2 and abs(self.period / other.period - 1) <= 2e-2)
        return (self.kind == other.kind and self.samples == other.samples
                and abs(self.amplitude - other.amplitude)
                <= 1e-3 * max(other.amplitude, 1e-9) + 1e-9
                and (self.kind != "equilibrium"
                     or abs(self.mean - other.mean) < 1e-4))


@dataclass(frozen=True, eq=False)
class HeadingLoopResponse:
    """A simulation of the sampled heading loop.

    Attributes
    ----------
    t : ndarray
        Fine time grid (``substeps`` points per sample), s.
    phi_e : ndarray
        Heading error on `t`, rad, *unwrapped* (continuous).
    t_k, phi_k : ndarray
        Sample instants and the sampled (wrapped) heading errors.
    command : ndarray
        Commanded turn rate computed at each sample, rad/s.
    h : float
    substeps : int
    """

    t: np.ndarray
    phi_e: np.ndarray
    t_k: np.ndarray
    phi_k: np.ndarray
    command: np.ndarray
    h: float
    substeps: int

    def cycle(self, tail=0.5, settle=1e-4, tol=1e-5, max_period=200):
        """Classify and measure the last `tail` fraction of the run.

        Parameters
        ----------
        tail : float, default 0.5
        settle : float, default 1e-4
            rad: an equilibrium changes by less than this per sample (a
            heading error creeping through a dead band counts as settled).
        tol : float, default 1e-5
            Samples one period apart agree to this fraction of the largest
            sample-to-sample change; failing that, to 1 % of it (an orbit
            drifting slowly along a neutral family still counts as
            periodic).
        max_period : int, default 200
            Longest period searched, samples.

        Returns
        -------
        SimulatedCycle
        """
        n = self.phi_k.size
        start = int(n * (1 - tail))
        s = self.phi_k[start:]
        mean = float(np.mean(s))
        M = self.substeps
        if np.max(np.abs(wrap(np.diff(s)))) < settle:
            return SimulatedCycle("equilibrium", 0.0, float(np.ptp(s) / 2),
                                  None, 1, mean)
        swing = float(np.max(np.abs(wrap(np.diff(s)))))
        P = None
        for rel in (tol, 1e-2):     # exact, then slowly drifting (neutral)
            for p in range(2, min(max_period, s.size // 3) + 1):
                if np.max(np.abs(wrap(s[p:] - s[:-p]))) < rel * swing:
                    P = p
                    break
            if P is not None:
                break
        if P is not None:
            x = self.phi_e[-P * M - 1:-1] if self.phi_e.size > P * M else \
                self.phi_e
            x = x[-P * M:]
            tt = np.arange(x.size) / M * self.h
            drift = (self.phi_e[-1] - self.phi_e[-1 - P * M]) / (P * self.h)
            x = x - drift * tt                      # a net spin per period
            T = P * self.h
            # DFT of the fine samples, corrected to the harmonics of their
            # piecewise-linear interpolant (exact between samples without
            # lag): factor sinc^2(pi m / n). A repeat of P samples can hold
            # several oscillations (a loop locked to m cycles in P
            # samples): the cycle is the dominant harmonic m.
            n_pts = x.size
            m = np.arange(1, max(P // 2, 1) + 1)
            kern = np.exp(-2j * math.pi * np.outer(m, tt) / T)
            c = 2.0 / n_pts * (kern @ (x - x.mean()))
            c *= (np.sin(math.pi * m / n_pts) / (math.pi * m / n_pts)) ** 2
            best = int(np.argmax(np.abs(c)))
            xs = x[::M]                              # the sample instants
            return SimulatedCycle("periodic", float(abs(c[best])),
                                  float(np.max(np.abs(x - x.mean()))),
                                  T / m[best], P, float(np.mean(x)),
                                  float(sampled_harmonic(xs, m[best])))
        # irregular: dominant frequency of the fine signal
        x = self.phi_e[start * M:]
        x = x - np.polyval(np.polyfit(np.arange(x.size), x, 1),
                           np.arange(x.size))
        spec = np.fft.rfft(x * np.hanning(x.size))
        freqs = np.fft.rfftfreq(x.size, self.h / M)
        k = int(np.argmax(np.abs(spec[1:]))) + 1
        T = 1.0 / freqs[k]
        return SimulatedCycle("irregular", float(np.sqrt(2) * np.std(x)),
                              float(np.max(np.abs(x))), float(T),
                              None, mean,
                              float(np.sqrt(2) * np.std(x[::M])))


def simulate_heading_loop(nonlinearity, loop, phi_init, n_samples=None,
                          substeps=16, initial_commands=None,
                          initial_rate=0.0):
    """Simulate the sampled heading loop exactly.

    The target's bearing moves at ``nonlinearity.offset`` rad/s (0 for the
    usual operating point ``phi0 = 0``: a fixed target), so ``phi0`` is an
    equilibrium. At every sample ``t_k`` the controller computes
    ``c_k = command(wrap(phi_e(t_k)))``; the command applied over
    ``[t_k, t_k + h)`` is ``c_{k - delay}`` (0 before the first), through
    the first-order lag if any; the heading integrates the actual turn rate
    exactly.

    Parameters
    ----------
    nonlinearity : FuzzySlice (or StaticNonlinearity: command = F)
    loop : HeadingLoop
    phi_init : float
        Heading error at t = 0, rad (the robot at rest).
    n_samples : int, optional
        Default: enough for 60 periods of the DF frequency, at least 400.
    substeps : int, default 16
        Points per sample on the fine grid.
    initial_commands : sequence of float, optional
        The `loop.delay` commands already computed before t = 0, oldest
        first, rad/s (default zeros): with `initial_rate` they start the
        loop on a state of a periodic orbit.
    initial_rate : float, default 0
        Actual turn rate at t = 0 (with a lag), rad/s.

    Returns
    -------
    HeadingLoopResponse
    """
    h, d, tau = loop.h, loop.delay, loop.lag
    phi_init = float(as_finite_array(phi_init, "initial heading error "
                                     "phi_init (rad)", ndim=0))
    initial_rate = float(as_finite_array(initial_rate, "initial turn rate "
                                         "initial_rate (rad/s)", ndim=0))
    if initial_commands is not None:
        initial_commands = as_finite_array(
            initial_commands, "initial_commands (rad/s)", ndim=1)
    if n_samples is None:
        w180, _ = loop.phase_crossover()
        n_samples = max(400, int(60 * 2 * math.pi / w180 / h))
    if int(n_samples) != n_samples or n_samples < 2:
        raise ValueError(f"n_samples must be a whole number >= 2, got "
                         f"{n_samples!r}")
    n_samples = int(n_samples)
    command = getattr(nonlinearity, "command", nonlinearity)
    rate = float(getattr(nonlinearity, "offset", 0.0))
    M = int(substeps)
    s = np.arange(M) / M * h                       # offsets within a sample
    decay = np.exp(-s / tau) if tau > 0 else None
    e_h = math.exp(-h / tau) if tau > 0 else 0.0
    theta, w_a = 0.0, float(initial_rate)
    queue = [0.0] * d
    if initial_commands is not None:
        queue = [float(c) for c in np.atleast_1d(initial_commands)]
        if len(queue) != d:
            raise ValueError(f"initial_commands needs the loop's {d} "
                             f"delayed command(s), got {len(queue)}")
    phi_fine = np.empty(n_samples * M + 1)
    phi_k = np.empty(n_samples)
    cmds = np.empty(n_samples)
    bearing0 = float(phi_init)
    for k in range(n_samples):
        tk = k * h
        phi = bearing0 + rate * tk - theta
        p = _wrap_scalar(phi)
        phi_k[k] = p
        c = float(command(p))
        cmds[k] = c
        queue.append(c)
        u = queue.pop(0)
        if tau > 0:
            dth = u * s + (w_a - u) * tau * (1 - decay)
            phi_fine[k * M:(k + 1) * M] = phi + rate * s - dth
            theta += u * h + (w_a - u) * tau * (1 - e_h)
            w_a = u + (w_a - u) * e_h
        else:
            phi_fine[k * M:(k + 1) * M] = phi + rate * s - u * s
            theta += u * h
    phi_fine[-1] = bearing0 + rate * n_samples * h - theta
    t = np.arange(n_samples * M + 1) / M * h
    return HeadingLoopResponse(t, phi_fine, np.arange(n_samples) * h, phi_k,
                               cmds, h, M)
