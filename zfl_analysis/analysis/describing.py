"""Describing-function analysis of the heading loop of a fuzzy controller.

The heading loop: a target at a fixed distance ``D``, the robot turning on
the spot. The controller samples the heading error ``phi_e`` every ``h``
seconds, commands ``omega = F(phi_e)`` (a slice of its fuzzy map at that
``D``), holds it for one sample (after ``delay`` samples of computation),
an optional first-order actuator lag turns it into the actual turn rate,
and the heading integrates it: ``d theta / dt = omega_a``,
``phi_e = bearing - theta``.

* :class:`FuzzySlice` -- ``omega(phi_e)`` at fixed ``D`` as a static
  :class:`control.DescribingFunctionNonlinearity` (``_isstatic()`` is
  True; python-control computes ``N(A)`` numerically);
  :class:`StaticNonlinearity` wraps any scalar function the same way.
* :func:`heading_loop` -- the linear part as a **continuous** LTI system:
  integrator, the sample-and-hold as its average delay ``h/2``, the
  computation delay ``delay * h`` (both as one Padé approximant), and the
  optional lag. (python-control's ``describing_function_response``
  reports ``sin(omega h)`` instead of ``omega`` for discrete-time systems.)
* :func:`predict_limit_cycles` -- intersections of ``H(j omega)`` with
  ``-1/N(A)`` from :func:`control.describing_function_response`, checked,
  with Loeb's stability test.
* :func:`simulate_heading_loop` -- the *sampled-data* loop simulated
  exactly (held commands, exact integration, exact lag between samples),
  and :meth:`HeadingLoopResponse.cycle` measures what it settles into.
* :func:`period_two_orbits` -- exact period-2 orbits of the sampled loop
  without delay or lag: ``F(a) = 2 a / h`` (a chord of slope ``2/h``).
* :func:`analyse_heading_loop` -- all of the above for one controller,
  ``h`` and ``D``, with the comparison.

Amplitudes: the describing function's ``A`` is the amplitude of the
sinusoid at the nonlinearity's input; a simulated cycle is measured by the
first-harmonic amplitude of the continuous ``phi_e(t)`` over one period
(the signal the DF approximates by a sinusoid). Its peak is reported too.

Why the sample-and-hold is a pure delay of ``h/2`` (unit gain, not the
``sinc`` magnitude of the zero-order hold): at the period-2 frequency
``pi/h`` the held sequence's fundamental is the sinc response *plus* its
alias, which doubles it; for a relay the first harmonics then balance
exactly (``docs/method.md``, "Analysis").
"""
import math
import warnings
from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy.optimize import brentq

from .._checks import as_finite_array, check_choice
from .surfaces import _map_label, as_fuzzy_map

__all__ = ["StaticNonlinearity", "FuzzySlice", "fuzzy_slice",
           "describing_function", "HeadingLoop", "heading_loop",
           "LimitCycle", "DFPrediction", "predict_limit_cycles",
           "HeadingLoopResponse", "SimulatedCycle", "simulate_heading_loop",
           "period_two_orbits", "HeadingLoopAnalysis", "analyse_heading_loop",
           "wrap"]

#: Relative agreement asked of predicted and simulated cycles (issue 5).
AGREEMENT = 0.15


def wrap(angle):
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _wrap_scalar(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


# ------------------------------------------------------- nonlinearities
class StaticNonlinearity(ct.DescribingFunctionNonlinearity):
    """A memoryless scalar function for describing-function analysis.

    python-control evaluates ``F`` point by point with scalars and requires
    ``F(0) == 0``; ``_isstatic()`` is True so it skips its warm-up pass.

    Parameters
    ----------
    func : callable
        ``func(x)`` for a float (and, if `vectorised`, for an ndarray).
    name : str, optional
    vectorised : bool, default False
        `func` accepts arrays (used for plotting; python-control always
        calls with scalars).
    """

    def __init__(self, func, name="F", vectorised=False):
        super().__init__()
        self._func, self.name, self._vectorised = func, name, vectorised
        f0 = float(np.squeeze(func(0.0)))
        if f0 != 0.0:
            raise ValueError(f"nonlinearity {name!r} must satisfy F(0) == 0 "
                             f"for describing-function analysis, got {f0!r}")

    def __call__(self, x):
        if np.ndim(x) == 0:
            return float(np.squeeze(self._func(float(x))))
        x = np.asarray(x, dtype=float)
        if self._vectorised:
            return np.asarray(self._func(x), dtype=float)
        return np.array([float(np.squeeze(self._func(v))) for v in x.ravel()]
                        ).reshape(x.shape)

    def _isstatic(self):
        return True

    def __repr__(self):
        return f"<{type(self).__name__} {self.name}>"


class FuzzySlice(StaticNonlinearity):
    """One output of a fuzzy map along ``phi_e`` at a fixed distance.

    ``slice(x) = command(phi0 + x) - command(phi0)``: the deviation of the
    command from its value at the operating point ``phi0`` (0 by default,
    where an odd map gives ``command(0) = 0``).

    Parameters
    ----------
    map_or_name : FuzzyMap, fuzzy controller or str, default "zfl"
    D : float, default 0.6
        Distance, m.
    output : {"omega", "v"}, default "omega"
    phi0 : float, default 0
        Operating heading error, rad.
    wrap_input : bool, default True
        Heading errors are angles: ``command`` wraps its argument to
        [-pi, pi) as the DH block does, so amplitudes above pi are seen
        as the controller sees them.
    **map_options
        For a map name (``omega_max``, ``p``, ``rule_base``, ...).

    Attributes
    ----------
    fmap : FuzzyMap
    offset : float
        ``command(phi0)``.
    """

    def __init__(self, map_or_name="zfl", D=0.6, output="omega", phi0=0.0,
                 wrap_input=True, **map_options):
        fmap = as_fuzzy_map(map_or_name, **map_options)
        check_choice(output, "output", fmap.output_names)
        self.fmap, self.D, self.output = fmap, float(D), output
        self.phi0, self.wrap_input = float(phi0), bool(wrap_input)
        self._col = fmap.output_names.index(output)
        self._evaluate = fmap.evaluate
        self.offset = 0.0
        self.offset = self.command(self.phi0)
        name = (f"{output} of {_map_label(fmap)} at D = {self.D:g} m"
                + (f", phi_e = {math.degrees(self.phi0):g} deg"
                   if self.phi0 else ""))
        super().__init__(self._increment, name, vectorised=True)

    def command(self, phi_e):
        """The map's output at heading error(s) `phi_e` (rad), absolute."""
        if np.ndim(phi_e) == 0:
            p = float(phi_e)
            if self.wrap_input:
                p = _wrap_scalar(p)
            return self._evaluate(self.D, p)[self._col]
        p = np.asarray(phi_e, dtype=float)
        if self.wrap_input:
            p = wrap(p)
        X = np.column_stack([np.full(p.size, self.D), p.ravel()])
        return self.fmap(X)[:, self._col].reshape(p.shape)

    def _increment(self, x):
        if np.ndim(x) == 0:
            return self.command(self.phi0 + x) - self.offset
        return self.command(self.phi0 + np.asarray(x)) - self.offset

    @property
    def bound(self):
        """Largest magnitude of the output, in its unit."""
        return float(np.abs(self.fmap.bounds[self._col]).max())


def fuzzy_slice(map_or_name="zfl", D=0.6, output="omega", **options):
    """Shorthand for :class:`FuzzySlice`."""
    return FuzzySlice(map_or_name, D, output, **options)


def describing_function(nonlinearity, A, num_points=100):
    """``N(A)`` of a static nonlinearity, by :func:`control.describing_function`.

    Parameters
    ----------
    nonlinearity : StaticNonlinearity or callable
    A : array_like
        Amplitudes (> 0).
    num_points : int, default 100
        Points per period of python-control's quadrature.

    Returns
    -------
    ndarray of complex
    """
    A = np.atleast_1d(as_finite_array(A, "amplitudes A"))
    if np.any(A <= 0):
        raise ValueError("amplitudes must be positive")
    return ct.describing_function(nonlinearity, A, num_points=num_points)


# ------------------------------------------------------------- the loop
@dataclass(frozen=True)
class HeadingLoop:
    """Linear part of the sampled heading loop (see :func:`heading_loop`).

    Attributes
    ----------
    h : float
        Sample time, s.
    delay : int
        Computation delay, samples (0: the command computed from the
        sample at ``t_k`` acts from ``t_k``, as ``zfl.run`` simulates).
    lag : float
        Actuator time constant, s (0: none).
    pade_order : int
        Order of the Padé approximant of the delay ``(delay + 1/2) h``.
    """

    h: float
    delay: int = 0
    lag: float = 0.0
    pade_order: int = 6

    @property
    def dead_time(self):
        """Equivalent delay of hold and computation, ``(delay + 1/2) h``, s."""
        return (self.delay + 0.5) * self.h

    @property
    def nyquist_frequency(self):
        """``pi / h``, rad/s: no sampled cycle is faster (period 2 h)."""
        return math.pi / self.h

    def system(self):
        """``H(s) = pade(e^{-s T_d}) / (s (lag s + 1))`` from omega to theta.

        Returns
        -------
        control.StateSpace
            Continuous time; input ``omega`` (rad/s), output ``theta``
            (rad). For a fixed target ``phi_e = bearing - theta``, so with
            an odd slice F the loop is H with F in negative feedback.
        """
        num, den = ct.pade(self.dead_time, self.pade_order)
        H = ct.tf(num, den) * ct.tf([1.0], [1.0, 0.0])
        if self.lag > 0:
            H = H * ct.tf([1.0], [self.lag, 1.0])
        return ct.ss(H, inputs="omega", outputs="theta",
                     name="heading_loop")

    def frequency_response(self, omega):
        """Exact ``H(j omega)`` (true delay, no Padé), complex array."""
        w = np.asarray(omega, dtype=float)
        H = np.exp(-1j * w * self.dead_time) / (1j * w)
        if self.lag > 0:
            H = H / (1j * w * self.lag + 1)
        return H

    def phase_crossover(self):
        """Frequency where the exact ``H`` has phase -180 deg, and ``|H|`` there.

        Returns
        -------
        omega_180 : float
            rad/s.
        gain : float
            ``|H(j omega_180)|``, s; a cycle needs ``N(A) = 1 / gain``.
        """
        def phase_excess(w):
            return (math.pi / 2 - w * self.dead_time
                    - math.atan(w * self.lag))

        w = brentq(phase_excess, 1e-12, 10 * math.pi / self.dead_time)
        return w, float(abs(self.frequency_response(w)))

    def describe(self):
        parts = [f"h = {self.h:g} s", "integrator",
                 f"sample-and-hold (h/2 = {self.h / 2:g} s)"]
        parts.append(f"computation delay {self.delay} sample(s)"
                     if self.delay else "no computation delay")
        parts.append(f"actuator lag {self.lag:g} s" if self.lag
                     else "no actuator lag")
        return ", ".join(parts) + f" (Padé order {self.pade_order})"


def heading_loop(h, delay=0, lag=0.0, pade_order=6):
    """The heading loop's linear part at sample time `h`.

    Parameters
    ----------
    h : float
        Sample time, s (0.05 in the paper's simulations, 1 on its robot).
    delay : int, default 0
        Computation delay in samples. 0 is the package's closed loop (the
        command computed at ``t_k`` is held over ``[t_k, t_k + h)``); 1 is a
        controller that needs one sample to compute.
    lag : float, default 0
        First-order actuator time constant, s.
    pade_order : int, default 6

    Returns
    -------
    HeadingLoop
    """
    h = float(as_finite_array(h, "sample time h", ndim=0))
    if h <= 0:
        raise ValueError(f"sample time h must be positive, got {h!r}")
    if int(delay) != delay or delay < 0:
        raise ValueError(f"delay must be a whole number of samples >= 0, "
                         f"got {delay!r}")
    lag = float(as_finite_array(lag, "actuator lag", ndim=0))
    if lag < 0:
        raise ValueError(f"actuator lag must be >= 0, got {lag!r}")
    if int(pade_order) != pade_order or pade_order < 1:
        raise ValueError(f"pade_order must be a positive integer, got "
                         f"{pade_order!r}")
    return HeadingLoop(h, int(delay), lag, int(pade_order))


# -------------------------------------------------------- prediction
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


def period_two_orbits(nonlinearity, h, a_max=math.pi, n=20000):
    """Exact symmetric period-2 orbits of the sampled loop (no delay, no lag).

    With ``phi_{k+1} = phi_k - h F(phi_k)`` and F odd, ``phi_k = +-a``
    alternates exactly when ``F(a) = 2 a / h`` (a chord of slope ``2/h``
    through the origin). Between samples ``phi_e`` is a triangle wave of
    peak ``a``, whose first harmonic is ``8 a / pi^2``. The orbit is stable
    when ``|1 - h F'(a)| < 1``.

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
        stability = ("neutral" if abs(multiplier - 1) < 1e-6 else
                     "stable" if multiplier < 1 else "unstable")
        out.append(LimitCycle(8 * r / math.pi ** 2, math.pi / h, stability,
                              "exact period-2", peak=float(r),
                              multiplier=float(multiplier)))
    return out


# --------------------------------------------------------- simulation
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
        s.
    samples : int or None
        Samples per period.
    mean : float
        Mean heading error, rad (an equilibrium's offset, e.g. Z-FL's dead
        band).
    """

    kind: str
    amplitude: float
    peak: float
    period: float
    samples: int
    mean: float

    @property
    def frequency(self):
        return None if not self.period else 2 * math.pi / self.period

    @property
    def sustained(self):
        return self.kind != "equilibrium"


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
            # DFT of the fine samples, corrected to the first harmonic of
            # their piecewise-linear interpolant (exact between samples
            # without lag): factor sinc^2(pi / N)
            n_pts = x.size
            c = 2.0 / n_pts * np.sum((x - x.mean())
                                     * np.exp(-2j * math.pi * tt / T))
            c *= (math.sin(math.pi / n_pts) / (math.pi / n_pts)) ** 2
            return SimulatedCycle("periodic", float(abs(c)),
                                  float(np.max(np.abs(x - x.mean()))),
                                  T, P, float(np.mean(x)))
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
                              None, mean)


def simulate_heading_loop(nonlinearity, loop, phi_init, n_samples=None,
                          substeps=16):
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

    Returns
    -------
    HeadingLoopResponse
    """
    h, d, tau = loop.h, loop.delay, loop.lag
    if n_samples is None:
        w180, _ = loop.phase_crossover()
        n_samples = max(400, int(60 * 2 * math.pi / w180 / h))
    command = getattr(nonlinearity, "command", nonlinearity)
    rate = float(getattr(nonlinearity, "offset", 0.0))
    M = int(substeps)
    s = np.arange(M) / M * h                       # offsets within a sample
    decay = np.exp(-s / tau) if tau > 0 else None
    e_h = math.exp(-h / tau) if tau > 0 else 0.0
    theta, w_a = 0.0, 0.0
    queue = [0.0] * d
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


# ----------------------------------------------------------- analysis
#: Initial heading errors (deg) of the simulations of an analysis.
DEFAULT_INITIAL_DEG = (1.0, 3.3, 10.0, 45.0, 90.0, 170.0)


@dataclass(frozen=True, eq=False)
class HeadingLoopAnalysis:
    """Prediction, exact orbits and simulations of one heading loop.

    Attributes
    ----------
    nonlinearity : FuzzySlice
    loop : HeadingLoop
    prediction : DFPrediction
    exact : list of LimitCycle or None
        :func:`period_two_orbits` (no delay, no lag only).
    simulations : list of (float, HeadingLoopResponse, SimulatedCycle)
        Initial heading error (rad), response, what it settled into.
    """

    nonlinearity: object
    loop: HeadingLoop
    prediction: DFPrediction
    exact: list
    simulations: list

    @property
    def attractors(self):
        """Distinct simulated outcomes (by kind, period, amplitude)."""
        seen = []
        for _, _, c in self.simulations:
            if not any(c.kind == o.kind and c.samples == o.samples and
                       abs(c.amplitude - o.amplitude) <= 1e-3 * max(
                           o.amplitude, 1e-9) + 1e-9 and
                       (c.kind != "equilibrium" or abs(c.mean - o.mean) < 1e-4)
                       for o in seen):
                seen.append(c)
        return seen

    def comparison(self):
        """Predicted against simulated behaviour, row by row.

        Returns
        -------
        list of dict
            ``kind`` is one of

            * ``"cycle"``: a predicted stable cycle and the nearest sustained
              simulated one (``amplitude_error``, ``period_error``:
              relative; agrees within 15 % each);
            * ``"growth"``: the DF says oscillations grow past pi; agrees if
              a simulation spins (peak heading error beyond 180 deg);
            * ``"settles"``: nothing predicted; agrees if every simulation
              settles;
            * ``"unpredicted"``: a sustained simulated cycle that no
              predicted cycle (within 15 %) nor the growth explains.
        """
        sustained = [c for c in self.attractors if c.sustained]
        pred = self.prediction
        rows, explained = [], set()
        for p in pred.stable_cycles:
            best = min(sustained, default=None, key=lambda c: abs(
                math.log(max(c.amplitude, 1e-12) / p.amplitude)))
            row = {"kind": "cycle", "predicted": p, "simulated": best,
                   "amplitude_error": None, "period_error": None,
                   "agrees": False}
            if best is not None:
                row["amplitude_error"] = best.amplitude / p.amplitude - 1
                row["period_error"] = best.period / p.period - 1
                row["agrees"] = bool(abs(row["amplitude_error"]) <= AGREEMENT
                                     and abs(row["period_error"]) <= AGREEMENT)
            for c in sustained:
                if (abs(c.amplitude / p.amplitude - 1) <= AGREEMENT and
                        abs(c.period / p.period - 1) <= AGREEMENT):
                    explained.add(id(c))
            rows.append(row)
        if pred.grows:
            spinning = [c for c in sustained if c.peak > math.pi]
            explained.update(id(c) for c in spinning)
            rows.append({"kind": "growth", "predicted": None,
                         "simulated": spinning[0] if spinning else None,
                         "amplitude_error": None, "period_error": None,
                         "agrees": bool(spinning)})
        if not pred.stable_cycles and not pred.grows:
            rows.append({"kind": "settles", "predicted": None,
                         "simulated": sustained[0] if sustained else None,
                         "amplitude_error": None, "period_error": None,
                         "agrees": not sustained})
            explained.update(id(c) for c in sustained)
        for c in sustained:
            if id(c) not in explained:
                rows.append({"kind": "unpredicted", "predicted": None,
                             "simulated": c, "amplitude_error": None,
                             "period_error": None, "agrees": False})
        return rows

    @property
    def agrees(self):
        """True if every row of :meth:`comparison` agrees."""
        return all(r["agrees"] for r in self.comparison())

    def summary(self):
        """Text report: model, predicted, exact and simulated cycles."""
        nl, loop, pr = self.nonlinearity, self.loop, self.prediction
        deg = math.degrees
        lines = [f"{nl.name}; {loop.describe()}",
                 f"  phase crossover {pr.omega_180:.4g} rad/s (period "
                 f"{2 * math.pi / pr.omega_180:.4g} s = "
                 f"{2 * math.pi / pr.omega_180 / loop.h:.3g} h), |H| = "
                 f"{pr.gain:.4g} s: a cycle needs N(A) = {1 / pr.gain:.4g} 1/s;"
                 f" max N(A) = {pr.N.max():.4g} 1/s"]
        if not pr.cycles:
            lines.append("  describing function: no limit cycle predicted")
        if pr.grows:
            lines.append("  describing function: N(A) |H| > 1 up to A = pi: "
                         "large oscillations grow past +-180 deg (the robot "
                         "spins)")
        for c in pr.cycles:
            lines.append(
                f"  describing function: {c.stability}"
                f" cycle, A = {c.amplitude:.4g} rad ({deg(c.amplitude):.3g} "
                f"deg), omega = {c.frequency:.4g} rad/s, period "
                f"{c.period:.4g} s ({c.period / loop.h:.3g} samples)")
        for c in self.exact or []:
            lines.append(
                f"  exact period-2 orbit: {c.stability} (multiplier "
                f"{c.multiplier:.4g}), peak +-{c.peak:.4g} rad "
                f"({deg(c.peak):.3g} deg), first harmonic {c.amplitude:.4g} "
                f"rad ({deg(c.amplitude):.3g} deg)"
                + ("; near-neutral: the slice is almost flat there, so "
                   "the orbit drifts slowly instead of diverging"
                   if c.stability == "unstable" and c.multiplier < 1.01
                   else ""))
        if self.exact is not None and not self.exact:
            lines.append("  exact period-2 orbit: none")
        for c in self.attractors:
            starts = ", ".join(f"{deg(p0):g}" for p0, _, s in self.simulations
                               if s is c or (s.kind == c.kind and s.samples
                                             == c.samples and abs(
                                                 s.amplitude - c.amplitude)
                                             <= 1e-3 * max(c.amplitude, 1e-9)
                                             + 1e-9 and (c.kind != "equilibrium"
                                                         or abs(s.mean - c.mean)
                                                         < 1e-4)))
            if c.kind == "equilibrium":
                lines.append(f"  simulated: settles at phi_e = "
                             f"{deg(c.mean):.3g} deg (from {starts} deg)")
            else:
                lines.append(
                    f"  simulated: {c.kind} cycle, A = {c.amplitude:.4g} rad "
                    f"({deg(c.amplitude):.3g} deg, peak {deg(c.peak):.3g} deg)"
                    f", period {c.period:.4g} s ({c.period / loop.h:.3g} "
                    f"samples) (from {starts} deg)")
        for r in self.comparison():
            if r["kind"] == "settles":
                lines.append("  check: no cycle predicted; "
                             + ("every simulation settles: agrees"
                                if r["agrees"] else
                                "a simulation sustains a cycle: DISAGREES"))
            elif r["kind"] == "growth":
                lines.append("  check: growth past 180 deg predicted; "
                             + ("a simulation spins: agrees" if r["agrees"]
                                else "no simulation spins: DISAGREES"))
            elif r["kind"] == "unpredicted":
                c = r["simulated"]
                lines.append(f"  check: simulated cycle A = {c.amplitude:.4g}"
                             f" rad, period {c.period:.4g} s matches no "
                             "prediction: DISAGREES")
            elif r["simulated"] is None:
                lines.append("  check: predicted cycle not found in any "
                             "simulation: DISAGREES")
            else:
                lines.append(
                    f"  check: amplitude {100 * r['amplitude_error']:+.1f} %, "
                    f"period {100 * r['period_error']:+.1f} % -> "
                    + ("agrees (within 15 %)" if r["agrees"]
                       else "DISAGREES (beyond 15 %)"))
        return "\n".join(lines)


def analyse_heading_loop(map_or_name="zfl", h=0.05, D=0.6, delay=0, lag=0.0,
                         initial=None, n_samples=None, A=None, pade_order=6,
                         phi0=0.0, **map_options):
    """Describing-function prediction and simulation of one heading loop.

    Parameters
    ----------
    map_or_name : FuzzyMap, fuzzy controller or str, default "zfl"
    h : float, default 0.05
        Sample time, s.
    D : float, default 0.6
        Distance of the slice, m.
    delay, lag, pade_order
        See :func:`heading_loop`.
    initial : sequence of float, optional
        Initial heading errors, rad; default 1, 3.3, 10, 45, 90, 170 deg
        plus the peak of every predicted stable cycle.
    n_samples : int, optional
        Length of each simulation (see :func:`simulate_heading_loop`).
    A : array_like, optional
        Amplitudes of the analysis, rad.
    phi0 : float, default 0
        Operating heading error, rad: the target's bearing then turns at
        ``omega(phi0)`` so that ``phi0`` is the equilibrium (a reference
        that needs a steady turn rate). The slice is then not odd and
        python-control's describing function drops its bias term, so the
        prediction is rougher; the simulation is exact.
    **map_options
        For a map name (``omega_max``, ``p``, ...).

    Returns
    -------
    HeadingLoopAnalysis
    """
    nl = FuzzySlice(map_or_name, D, phi0=phi0, **map_options)
    loop = heading_loop(h, delay, lag, pade_order)
    pred = predict_limit_cycles(nl, loop, A=A)
    exact = (period_two_orbits(nl, h) if loop.delay == 0 and loop.lag == 0
             and phi0 == 0 else None)
    if initial is None:
        initial = [math.radians(a) for a in DEFAULT_INITIAL_DEG]
        initial += [min(c.amplitude * math.pi ** 2 / 8, math.pi - 1e-3)
                    for c in pred.stable_cycles]
        initial = [nl.phi0 + a for a in initial]
    sims = []
    for p0 in initial:
        r = simulate_heading_loop(nl, loop, float(p0), n_samples=n_samples)
        sims.append((float(p0), r, r.cycle()))
    return HeadingLoopAnalysis(nl, loop, pred, exact, sims)
