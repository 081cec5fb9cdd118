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
