"""The linear part of the sampled heading loop as a continuous LTI model.

Integrator, the sample-and-hold as its average delay ``h/2``, the
computation delay ``delay * h`` (both as one Padé approximant), and the
optional first-order actuator lag (why the hold is a pure delay: see
:mod:`zfl_analysis.analysis.describing`).
"""
import math
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import brentq

from ..._checks import as_finite_array

__all__ = ["HeadingLoop", "heading_loop"]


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

    def sample_response(self, omega):
        """Exact sample-to-sample response ``G(e^{j omega h})``, complex array.

        The zero-order-hold discretisation of integrator and lag with the
        computation delay: from the command sequence to the sampled
        heading, ``G(z) = z^{-d} (h / (z - 1) - lag (1 - e) / (z - e))``,
        ``e = exp(-h / lag)``. It includes every alias of the held
        command, so it is what a sampled controller actually sees.
        """
        w = np.asarray(omega, dtype=float)
        return self._hold_shape(w) * np.exp(
            -1j * (w * self.h * (self.delay + 0.5) + math.pi / 2)) \
            * self.h / (2 * np.sin(w * self.h / 2))

    def _hold_shape(self, w):
        """``G(e^{jwh})`` over the pure integrator's, ``1`` without lag."""
        if self.lag <= 0:
            return np.ones_like(w, dtype=complex)
        z = np.exp(1j * w * self.h)
        e = math.exp(-self.h / self.lag)
        return 1.0 - self.lag * (1 - e) * (z - 1) / (self.h * (z - e))

    def alias_factor(self, omega):
        """``G(e^{j omega h}) / H(j omega)``: what sampling adds to the model.

        ``H`` here is the exact continuous model (true delay); without lag
        the factor is real, ``(omega h / 2) / sin(omega h / 2)`` (the hold's
        sinc magnitude undone, and more, by the aliases): pi/2 at the
        Nyquist frequency.
        """
        w = np.asarray(omega, dtype=float)
        return self.sample_response(w) / self.frequency_response(w)

    def sampled_phase_crossover(self):
        """Lowest frequency where the exact sampled ``G`` has phase -180 deg.

        Returns
        -------
        omega_180 : float
            rad/s, at most the Nyquist frequency ``pi / h`` (where it lies
            for ``delay = 0`` without lag: the period-2 cycle).
        gain : float
            ``|G(e^{j omega_180 h})|``, s: a sampled cycle needs
            ``N_d(A) = 1 / gain`` (:class:`SampledNonlinearity`).
        """
        h, w_nyq = self.h, math.pi / self.h
        grid = np.linspace(1e-6, 1.0, 4001) * w_nyq
        shape_phase = np.unwrap(np.angle(self._hold_shape(grid)))
        excess = math.pi / 2 - grid * h * (self.delay + 0.5) + shape_phase
        below = np.flatnonzero(excess <= 1e-12)
        if below.size == 0:
            raise ValueError(f"the sampled heading loop ({self.describe()}) "
                             "has no phase crossover below the Nyquist "
                             "frequency")
        k = int(below[0])
        if k == 0 or excess[k] >= -1e-12:
            w = float(grid[k])
        else:
            def phase_excess(x):
                ph = float(np.angle(self._hold_shape(np.array([x]))[0]))
                ph += 2 * math.pi * round((shape_phase[k] - ph)
                                          / (2 * math.pi))
                return math.pi / 2 - x * h * (self.delay + 0.5) + ph
            w = brentq(phase_excess, grid[k - 1], grid[k], xtol=1e-14)
        return w, float(abs(self.sample_response(w)))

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
