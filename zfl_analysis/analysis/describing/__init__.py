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
  Its exact sampled form ``G(e^{j omega h})`` is
  :meth:`HeadingLoop.sample_response`.
* :class:`SampledNonlinearity` -- sampler, slice and hold as one block:
  the *sampled describing function* ``N_d(A)`` of the samples a cycle of
  ``N`` samples per period takes (crest, straddling, drifting or locked
  sampling patterns), times the alias factor ``G/H`` so that python-control
  balances the sampled loop on the continuous ``H``.
* :func:`predict_limit_cycles` -- intersections of ``H(j omega)`` with
  ``-1/N(A)`` from :func:`control.describing_function_response`, checked:
  by default of the sampled describing function, one branch per pattern,
  each polished into an exact orbit (:func:`periodic_orbit`) whose
  Floquet multipliers give the stability; or (``method="continuous"``)
  of the classical ``N(A)``, with Loeb's stability test.
* :func:`simulate_heading_loop` -- the *sampled-data* loop simulated
  exactly (held commands, exact integration, exact lag between samples),
  and :meth:`HeadingLoopResponse.cycle` measures what it settles into.
* :func:`period_two_orbits` -- exact period-2 orbits of the sampled loop
  without delay or lag: ``F(a) = 2 a / h`` (a chord of slope ``2/h``).
* :func:`analyse_heading_loop` -- all of the above for one controller,
  ``h`` and ``D``, with the comparison.

Modules: :mod:`.nonlinearity` (the slices and ``N(A)``), :mod:`.loop` (the
linear part), :mod:`.sampled_df` (the sampled describing function),
:mod:`.prediction` and :mod:`.intersections` (describing-function limit
cycles), :mod:`.cycles` (their records), :mod:`.orbits` (exact periodic
orbits and Floquet multipliers), :mod:`.sampled` (the exact sampled loop
simulated, period-2 orbits), :mod:`.heading_analysis` (the orchestration
and the comparison); this package re-exports their public names.

Amplitudes: the classical describing function's ``A`` is the amplitude of
the sinusoid at the nonlinearity's input, compared with the first
harmonic of the continuous ``phi_e(t)`` over one simulated period; the
sampled describing function's ``A`` is the amplitude of the sinusoid
through the samples, compared with the first harmonic (DFT bin) of the
simulated samples. Peaks are reported too.

Why the classical describing function fails near the Nyquist frequency
(the sampled loop's gain there is the continuous model's times the alias
factor, pi/2 at period 2): ``docs/method.md``, "Analysis".
"""
from .heading_analysis import (AGREEMENT, DEFAULT_INITIAL_DEG,  # noqa: F401
                               HeadingLoopAnalysis, analyse_heading_loop)
from .loop import HeadingLoop, heading_loop
from .nonlinearity import (FuzzySlice, StaticNonlinearity,
                           describing_function, fuzzy_slice, wrap)
from .orbits import (PeriodicOrbit, orbit_of_cycle, periodic_orbit,
                     sampled_harmonic)
from .prediction import (DFBranch, DFPrediction, LimitCycle,
                         predict_limit_cycles)
from .sampled import (HeadingLoopResponse, SimulatedCycle, period_two_orbits,
                      simulate_heading_loop)
from .sampled_df import SampledNonlinearity, sampling_patterns

__all__ = ["StaticNonlinearity", "FuzzySlice", "fuzzy_slice",
           "describing_function", "HeadingLoop", "heading_loop",
           "SampledNonlinearity", "sampling_patterns",
           "LimitCycle", "DFBranch", "DFPrediction", "predict_limit_cycles",
           "PeriodicOrbit", "periodic_orbit", "orbit_of_cycle",
           "sampled_harmonic",
           "HeadingLoopResponse", "SimulatedCycle", "simulate_heading_loop",
           "period_two_orbits", "HeadingLoopAnalysis", "analyse_heading_loop",
           "wrap"]
