"""Describing-function analysis of the heading loop, against simulation."""
import math

import control as ct
import numpy as np
import pytest
from scipy.integrate import quad

import zfl_analysis as zfl
from zfl_analysis import analysis as an
from zfl_analysis.maps import FUZZY_MAPS

from _heading_loops import analysis, share


# ------------------------------------------------------------ wrappers
def test_saturation_df_reproduced_through_wrapper():
    sat = an.StaticNonlinearity(lambda x: np.clip(x, -1.0, 1.0), "sat")
    assert sat._isstatic()
    A = np.array([0.3, 1.0, 1.2, 2.0, 5.0, 20.0])
    exact = np.array([ct.saturation_nonlinearity(1).describing_function(a)
                      for a in A])
    # python-control's own quadrature (100 points), through our wrapper
    np.testing.assert_allclose(ct.describing_function(sat, A), exact,
                               atol=2e-4)
    np.testing.assert_allclose(an.describing_function(sat, A, 1000), exact,
                               atol=1e-6)


def _same_response(ours, theirs):
    np.testing.assert_array_equal(ours.N_vals, theirs.N_vals)
    np.testing.assert_array_equal(np.asarray(ours.intersections),
                                  np.asarray(theirs.intersections))
    np.testing.assert_array_equal(np.asarray(ours.positions),
                                  np.asarray(theirs.positions))


@pytest.mark.parametrize("case", ["saturation", "sampled fuzzy slice"])
def test_vectorised_df_response_is_python_controls(case):
    # the oracle: python-control's own describing_function_response (its
    # double loop over segment pairs), bit for bit, intersections included
    from zfl_analysis.analysis.describing.intersections import (
        describing_function_response)
    if case == "saturation":
        H, F = ct.tf([8], [1, 2, 2, 1]), ct.saturation_nonlinearity(1)
        A, omega = np.linspace(1, 4, 40), np.linspace(0.1, 5, 300)
    else:
        loop = an.heading_loop(0.05, 1)
        w180, _ = loop.sampled_phase_crossover()
        sl = an.FuzzySlice("zfl", D=0.6)
        pattern = an.sampling_patterns(loop, w180)[0]
        F = an.SampledNonlinearity(sl, loop, pattern, w180)
        H, A = loop.system(), np.geomspace(1e-3, 3.0, 40)
        omega = np.linspace(0.5, 1.05 * loop.nyquist_frequency, 200)
    ours = describing_function_response(H, F, A, omega)
    theirs = ct.describing_function_response(H, F, A, omega=omega)
    assert len(theirs.intersections) >= 1
    _same_response(ours, theirs)


def test_wrapper_requires_f0_zero_and_accepts_arrays():
    with pytest.raises(ValueError, match="F\\(0\\) == 0"):
        an.StaticNonlinearity(lambda x: x + 1.0)
    sl = an.fuzzy_slice("fl1", D=0.6)
    x = np.radians([-30.0, -2.5, 0.0, 2.5, 30.0])
    np.testing.assert_allclose(sl(x), [sl(v) for v in x])
    assert sl(0.0) == 0.0
    assert sl(math.radians(2.5)) == pytest.approx(1.5)
    # heading errors are angles: 360 deg more is the same error
    assert sl(math.radians(2.5) + 2 * math.pi) == pytest.approx(1.5)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("name", ["zfl", "fl1"])
@pytest.mark.parametrize("D", [0.1, 0.15])
@pytest.mark.parametrize("A", [0.02, 0.05, 0.3, 2.0])
def test_fuzzy_slice_df_against_first_harmonic_quadrature(name, D, A):
    sl = an.FuzzySlice(name, D=D)
    ref = quad(lambda th: sl(A * math.sin(th)) * math.sin(th), 0, 2 * math.pi,
               limit=400, epsabs=1e-12)[0] / (math.pi * A)
    n400 = an.describing_function(sl, [A], num_points=400)[0]
    n100 = ct.describing_function(sl, [A])[0]
    assert n400.real == pytest.approx(ref, rel=1e-4)
    assert n100.real == pytest.approx(ref, rel=2e-3)
    assert abs(n100.imag) < 1e-9 * max(1.0, abs(ref))   # odd, memoryless


# ------------------------------------------------------------- the loop
@pytest.mark.parametrize("h,delay,lag", [(0.05, 0, 0.0), (1.0, 0, 0.0),
                                         (0.05, 1, 0.0), (0.05, 0, 0.1)])
def test_heading_loop_model(h, delay, lag):
    loop = an.heading_loop(h, delay=delay, lag=lag)
    H = loop.system()
    assert H.isctime() and H.input_labels == ["omega"]
    w180, g = loop.phase_crossover()
    if lag == 0:
        assert w180 == pytest.approx(math.pi / ((2 * delay + 1) * h))
        assert g == pytest.approx(1 / w180)
    w = np.linspace(0.05, 1.0, 20) * math.pi / h
    np.testing.assert_allclose(H(1j * w), loop.frequency_response(w),
                               rtol=2e-3)


def test_heading_loop_refuses_bad_input():
    for bad in (dict(h=0), dict(h=0.05, delay=-1), dict(h=0.05, delay=0.5),
                dict(h=0.05, lag=-1)):
        with pytest.raises(ValueError):
            an.heading_loop(**bad)


def test_limit_cycle_prediction_of_an_analytic_saturation():
    # h = 2 s, one-sample delay: the loop needs N(A) = pi / (3 h) < 1, which
    # the unit saturation reaches at one amplitude above 1 (stable)
    sat = ct.saturation_nonlinearity(1.0)
    loop = an.heading_loop(2.0, delay=1)
    pred = an.predict_limit_cycles(sat, loop, A=np.geomspace(0.1, 10, 80),
                                   method="continuous")
    (cyc,) = pred.cycles
    w180, g = loop.phase_crossover()
    from scipy.optimize import brentq
    a_exact = brentq(lambda a: sat.describing_function(a) - 1 / g, 1.0, 10)
    assert cyc.stable
    assert cyc.frequency == pytest.approx(w180, rel=1e-4)
    assert cyc.amplitude == pytest.approx(a_exact, rel=1e-4)


# ------------------------------------------ prediction vs simulation
# issue 5: every fuzzy controller at the paper's h = 0.05 s and the robot's
# h = 1 s, with the package's loop (no computation delay) and with a
# one-sample delay (the robot's loop also with the 6 rpm turn-rate bound of
# its runs), at a distance core (0.1 m) and mid-cell (0.6 m) -- where the
# two distances give different slices or different cycles:
# - type-1's omega does not depend on D (checked below), so its slice, and
#   every number of its analysis, are the same at both: D = 0.6 m only;
# - interval type-2's slices differ only within +-20 deg of phi_e = 0; at
#   h = 1 s its cycles (the saturated spin, growth, the 6 rpm plateaus)
#   came out identical at both distances: D = 0.6 m only there.
GRID = [(name, h, D, delay, "rad_s") for name in ("zfl", "fl1", "fl2")
        for h in (0.05, 1.0) for D in (0.1, 0.6) for delay in (0, 1)
        if D == 0.6 or name == "zfl" or (name, h) == ("fl2", 0.05)]
GRID += [(name, 1.0, D, delay, "rpm") for name in ("zfl", "fl1", "fl2")
         for D in (0.1, 0.6) for delay in (0, 1)
         if D == 0.6 or name == "zfl"]


def test_type1_slice_does_not_depend_on_distance():
    # why the grid runs type-1 at one distance only
    x = np.linspace(-math.pi, math.pi, 2001)
    for omega_max in ("rad_s", "rpm"):
        at = [an.FuzzySlice("fl1", D=D, omega_max=omega_max)(x)
              for D in (0.1, 0.6, 2.5)]
        np.testing.assert_array_equal(at[0], at[1])
        np.testing.assert_array_equal(at[0], at[2])


@pytest.mark.parametrize("name,h,D,delay,omega_max", [
    pytest.param(*case, marks=share(*case[:4], omega_max=case[4]))
    for case in GRID])
def test_prediction_agrees_with_simulation(name, h, D, delay, omega_max):
    if name not in FUZZY_MAPS:
        pytest.skip(f"fuzzy map {name!r} not available")
    res = analysis(name, h, D, delay, omega_max=omega_max)
    rows = res.comparison()
    assert res.agrees, res.summary()
    for r in rows:
        if r["kind"] == "cycle":
            assert abs(r["amplitude_error"]) <= 0.15
            assert abs(r["period_error"]) <= 0.15
        if r["kind"] == "settles":     # nothing predicted, nothing sustained
            assert all(not c.sustained for c in res.attractors)
        if r["kind"] == "growth":      # the heading spins past 180 deg
            assert any(c.passes_half_turn for c in res.attractors)


@share("fl1", 0.05, 0.6, 1)
def test_two_coexisting_type1_cycles_are_both_predicted():
    # one-sample delay: the crest and the straddling sampling patterns
    # each balance; the classical describing function sees one cycle
    res = analysis("fl1", 0.05, 0.6, delay=1)
    stable = res.prediction.stable_cycles
    assert sorted(c.pattern for c in stable) == ["crest", "straddle"]
    sustained = [c for c in res.attractors if c.sustained]
    assert len(sustained) == 2 and res.agrees
    assert len(res.classical.stable_cycles) == 1
    assert not an.analyse_heading_loop("fl1", h=0.05, D=0.6, delay=1,
                                       method="continuous").agrees


@pytest.mark.parametrize("name,D", [("zfl", 0.1), ("zfl", 2.5), ("fl2", 0.1),
                                    ("fl2", 0.6)])
def test_exact_period_two_orbits_match_simulation_at_h_005(name, D):
    if name not in FUZZY_MAPS:
        pytest.skip(f"fuzzy map {name!r} not available")
    sl = an.FuzzySlice(name, D=D)
    loop = an.heading_loop(0.05)
    stable = [c for c in an.period_two_orbits(sl, 0.05)
              if c.stability == "stable"]
    assert len(stable) == 1
    orbit = stable[0]
    r = an.simulate_heading_loop(sl, loop, orbit.peak * 1.05, n_samples=1500)
    cyc = r.cycle()
    assert cyc.kind == "periodic" and cyc.samples == 2
    assert cyc.peak == pytest.approx(orbit.peak, rel=1e-6)
    assert cyc.amplitude == pytest.approx(orbit.amplitude, rel=1e-3)


def test_no_period_two_orbit_for_type1_or_zfl_midcell_at_h_005():
    assert an.period_two_orbits(an.FuzzySlice("fl1", D=0.1), 0.05) == []
    assert an.period_two_orbits(an.FuzzySlice("zfl", D=0.6), 0.05) == []


@pytest.mark.parametrize("name,omega_sat", [("zfl", 0.85 * 6.0),
                                            ("fl1", 6.0)])
def test_spin_in_place_at_h_1(name, omega_sat):
    # the saturated period-2 orbit: phi_e = +-h omega_sat / 2 at every
    # sample, where the rule table commands v = O: the robot never drives
    sl = an.FuzzySlice(name, D=0.6)
    big = [c for c in an.period_two_orbits(sl, 1.0) if c.peak > 1.0]
    assert len(big) == 1
    assert big[0].peak == pytest.approx(omega_sat / 2, rel=2e-3)
    fmap = zfl.fuzzy_map(name)
    assert fmap.evaluate(0.6, big[0].peak)[0] < 1e-3
    res = zfl.run(name, "circle", real_robot=True)
    v, w = res.signal("v"), res.signal("omega")
    assert np.all(v[3:] < 1e-3)
    assert np.all(np.abs(w[3:]) > 0.99 * omega_sat)


def test_biased_operating_point_chatters_for_zfl_only():
    # a reference that needs a steady turn rate puts phi_e mid-cell between
    # the cores 0 and 5 deg, where Z-FL's slope exceeds 2/h: period 2
    loop = an.heading_loop(0.05)
    for name, chatters in (("zfl", True), ("fl1", False)):
        sl = an.FuzzySlice(name, D=0.6, phi0=math.radians(2.5))
        r = an.simulate_heading_loop(sl, loop, sl.phi0 + math.radians(1.0),
                                     n_samples=1500)
        cyc = r.cycle()
        assert (cyc.kind == "periodic" and cyc.samples == 2) == chatters


@pytest.mark.heavy
def test_lag_makes_the_cycle_slower_and_the_df_still_agrees():
    res = an.analyse_heading_loop("zfl", h=0.05, D=0.6, delay=1, lag=0.05)
    assert res.prediction.omega_180 < math.pi / (3 * 0.05)
    assert res.agrees, res.summary()


@share("zfl", 1.0, 0.6)
def test_summary_and_figure():
    res = analysis("zfl", 1.0, 0.6)
    text = res.summary()
    for word in ("describing function", "exact period-2", "simulated",
                 "check"):
        assert word in text
    fig = an.describing_function_figure([res])
    assert len([a for a in fig.axes]) == 3
    labels = [a.get_xlabel() for a in fig.axes]
    assert "Re H(j\u03c9) / g" in labels
    assert any("(deg)" in lab for lab in labels)
    assert any("(s)" in lab for lab in labels)
