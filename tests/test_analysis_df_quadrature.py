"""The vectorised describing function is python-control's, to rounding.

Oracles: python-control's own generic quadrature (a plain
``control.DescribingFunctionNonlinearity`` without a
``describing_function`` method, called with scalars only), python-control's
analytic saturation describing function, and the ideal relay ``4 M /
(pi A)``.
"""
import math

import control as ct
import numpy as np
import pytest

from zfl_analysis import analysis as an
from zfl_analysis.analysis.describing import SampledNonlinearity
from zfl_analysis.analysis.describing.nonlinearity import quadrature


class ScalarOnly(ct.DescribingFunctionNonlinearity):
    """`F` as python-control sees a bare nonlinearity: scalars only.

    No ``describing_function`` method (the base class raises
    NotImplementedError), so :func:`control.describing_function` falls
    back to its own point-by-point quadrature: the oracle.
    """

    def __init__(self, F):
        super().__init__()
        self.F = F

    def __call__(self, x):
        assert np.ndim(x) == 0, "python-control calls with scalars"
        return float(self.F(float(x)))

    def _isstatic(self):
        return True


#: Amplitudes, rad: small signal to beyond pi (where the input wraps).
AMPLITUDES = np.array([1e-4, 0.003, 0.02, 0.05, 0.3, 1.0, 2.0, 3.1, 4.0])

SLICES = [("zfl", 0.1, 0.0), ("zfl", 0.6, 0.0), ("fl1", 0.15, 0.0),
          ("fl2", 0.6, 0.0), ("zfl", 0.6, 0.2)]


def assert_agrees(new, ref, rtol=1e-10):
    # relative to the largest value: components near 0 (the imaginary part
    # of a memoryless map) agree in absolute terms
    np.testing.assert_allclose(new, ref, rtol=rtol,
                               atol=rtol * float(np.max(np.abs(ref))))


@pytest.mark.parametrize("name,D,phi0", SLICES)
def test_fuzzy_slice_df_is_python_controls_quadrature(name, D, phi0):
    sl = an.FuzzySlice(name, D=D, phi0=phi0)
    ref = ct.describing_function(ScalarOnly(sl), AMPLITUDES)
    # through python-control's hook, and directly (all amplitudes at once)
    assert_agrees(ct.describing_function(sl, AMPLITUDES), ref)
    assert_agrees(an.describing_function(sl, AMPLITUDES), ref)
    # a scalar amplitude gives a scalar, as python-control's refinement
    # expects
    n = sl.describing_function(AMPLITUDES[4])
    assert isinstance(n, complex)
    assert n == pytest.approx(complex(ref[4]), rel=1e-10)


def test_point_count_is_python_controls():
    sl = an.FuzzySlice("fl1", D=0.6)
    A = [0.02, 0.3, 2.0]
    for n in (37, 400):
        assert_agrees(an.describing_function(sl, A, num_points=n),
                      ct.describing_function(ScalarOnly(sl), A,
                                             num_points=n))


def test_python_control_uses_the_vectorised_method():
    calls = []

    def sat(x):
        calls.append(np.shape(x))
        return np.clip(x, -1.0, 1.0)

    F = an.StaticNonlinearity(sat, "sat", vectorised=True)
    calls.clear()                       # drop the F(0) check
    A = np.array([0.5, 1.5, 3.0])
    ct.describing_function(F, A)
    # one call per amplitude with all 100 phases, not 100 scalar calls
    assert calls == [(100,)] * A.size


def test_zero_and_negative_amplitudes_as_python_control():
    sl = an.FuzzySlice("zfl", D=0.6)
    A = np.array([0.0, 0.5])
    assert_agrees(ct.describing_function(sl, A),
                  ct.describing_function(ScalarOnly(sl), A))
    assert ct.describing_function(sl, [0.0])[0] == 1.0
    with pytest.raises(ValueError, match="A < 0"):
        ct.describing_function(sl, [-0.1])


def test_response_intersections_match_python_controls_quadrature():
    # the whole describing_function_response (grid, intersection test and
    # refinement) on a saturation against the generic quadrature
    H = ct.tf([8.0], [1.0, 2.0, 2.0, 1.0])
    sat = an.StaticNonlinearity(lambda x: np.clip(x, -1.0, 1.0), "sat",
                                vectorised=True)
    A = np.linspace(1.0, 5.0, 30)
    omega = np.linspace(0.5, 3.0, 200)
    new = ct.describing_function_response(H, sat, A, omega=omega)
    ref = ct.describing_function_response(H, ScalarOnly(sat), A, omega=omega)
    assert len(new.intersections) == len(ref.intersections) == 1
    assert_agrees(new.N_vals, ref.N_vals)
    np.testing.assert_allclose(new.intersections, ref.intersections,
                               rtol=1e-6)


# ------------------------------------------------------- analytic cases
def test_saturation_against_python_controls_analytic_df():
    sat = an.StaticNonlinearity(lambda x: np.clip(x, -1.0, 1.0), "sat",
                                vectorised=True)
    A = np.array([0.3, 1.0, 1.2, 2.0, 5.0, 20.0])
    exact = np.array([ct.saturation_nonlinearity(1).describing_function(a)
                      for a in A])
    np.testing.assert_allclose(an.describing_function(sat, A, 2000), exact,
                               atol=1e-6)


def test_ideal_relay_is_4M_over_pi_A():
    M = 0.7
    relay = an.StaticNonlinearity(lambda x: M * np.sign(x), "relay",
                                  vectorised=True)
    A = np.array([0.01, 0.5, 2.0, 10.0])
    # an odd point count: no phase at pi, where sin(pi) = 1.2e-16 would
    # switch the relay early; the rule's error is O(dtheta^2) (5e-8 here)
    N = an.describing_function(relay, A, num_points=4001)
    np.testing.assert_allclose(N.real, 4 * M / (math.pi * A), rtol=1e-6)
    np.testing.assert_allclose(N.imag * A, 0.0, atol=1e-12)


# -------------------------------------- sampled: the drifting pattern
def test_averaged_sampled_df_is_python_controls_quadrature():
    # no whole number of samples per period: the averaged pattern is the
    # classical N(A) (400 points) times the alias factor
    loop = an.heading_loop(0.05, delay=1, lag=0.05)
    sl = an.FuzzySlice("zfl", D=0.6)
    nl = SampledNonlinearity(sl, loop, "averaged")
    A = np.array([0.01, 0.2, 1.5])
    ref = ct.describing_function(ScalarOnly(sl), A, num_points=400)
    assert_agrees(nl.sampled_gain(A), ref)
    assert_agrees(ct.describing_function(nl, A), ref * nl.alias)
