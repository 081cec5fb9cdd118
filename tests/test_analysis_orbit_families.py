"""What the sampled loop does beyond symmetric cycles, and the check's verdict.

Non-default Z-FL maps (Shepard exponent p = 1 or 2) have slices that are
not monotonic in saturation. Their sampled loops show asymmetric orbits,
period doubling, cycles about the backward heading and irregular motion.
Each test checks one case against a simulation of the same loop: the
orbit the analysis reports must be the attractor the simulation reaches,
and where the first-harmonic analysis cannot describe the motion, the
check must say so rather than agree.
"""
import math

import numpy as np
import pytest

from zfl_analysis import analysis as an

#: Each test is one heading-loop analysis of its own (several CPU-seconds).
pytestmark = pytest.mark.heavy


def test_asymmetric_period_two_orbit_beside_a_repelling_symmetric_one():
    # p = 2, h = 1 s: the symmetric orbit of the crest pattern repels;
    # an orbit of the same swing about an offset mean holds
    sl = an.FuzzySlice("zfl", D=0.1, p=2)
    symmetric = [o for o in an.period_two_orbits(sl, 1.0)
                 if o.peak > 2.0]
    assert symmetric and all(o.stability == "unstable" for o in symmetric)
    res = an.analyse_heading_loop(sl.fmap, h=1.0, D=0.1)
    (c,) = res.prediction.stable_cycles
    o = c.orbit
    assert o.n_samples == 2 and abs(np.mean(o.samples)) > math.radians(5)
    assert res.agrees, res.summary()
    (sim,) = [a for a in res.attractors if a.sustained]
    assert sim.sampled_amplitude == pytest.approx(o.amplitude, rel=1e-6)


def test_period_doubling_of_a_flipping_cycle():
    # p = 2, h = 0.05 s, one-sample delay, at a distance core: the period-6
    # orbit of the cycle has a multiplier below -1, and the loop settles on
    # the orbit it flips into, which repeats after 12 samples
    res = an.analyse_heading_loop("zfl", h=0.05, D=0.1, delay=1, p=2)
    (c,) = res.prediction.stable_cycles
    assert c.orbit.n_samples == 12 and c.orbit.harmonic == 2
    assert c.period == pytest.approx(6 * 0.05)
    assert res.agrees, res.summary()
    (sim,) = [a for a in res.attractors if a.sustained]
    assert sim.samples == 12
    assert sim.period == pytest.approx(6 * 0.05)
    assert sim.sampled_amplitude == pytest.approx(c.orbit.amplitude,
                                                  rel=1e-6)


def test_growth_past_half_a_turn_ends_in_a_cycle_about_the_backward_heading():
    # p = 1, h = 1 s, one-sample delay: no cycle about phi_e = 0 holds and
    # the DF says oscillations grow past 180 deg; the simulated heading
    # error does pass 180 deg and then swings about the backward heading
    res = an.analyse_heading_loop("zfl", h=1.0, D=0.6, delay=1, p=1)
    assert res.prediction.grows and not res.prediction.stable_cycles
    sustained = [a for a in res.attractors if a.sustained]
    assert sustained and all(a.passes_half_turn for a in sustained)
    backward = [a for a in sustained if a.peak < math.pi]
    assert backward and all(abs(an.wrap(a.mean)) > math.radians(90)
                            for a in backward)
    assert res.agrees, res.summary()


def test_irregular_motion_is_reported_as_a_disagreement():
    # p = 1 (the paper-literal exponent), h = 1 s: the slice spikes to
    # omega_max at every rule core; the sampled loop wanders irregularly
    # past +-180 deg. No first-harmonic balance describes it, nothing is
    # predicted to hold, and the check must not agree
    res = an.analyse_heading_loop("zfl", h=1.0, D=0.1, p=1)
    assert not res.prediction.stable_cycles and not res.prediction.grows
    kinds = {a.kind for a in res.attractors}
    assert "irregular" in kinds
    assert not res.agrees
    assert "DISAGREES" in res.summary()
