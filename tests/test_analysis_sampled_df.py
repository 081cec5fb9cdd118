"""The sampled describing function and the exact orbits of the sampled loop.

Truths used: the zero-order-hold discretisation python-control computes
(``control.c2d``), relay and saturation balances worked by hand for the
period-6 loop, the exact period-2 condition ``F(a) = 2 a / h``, and the
sampled loop simulated step by step.
"""
import math

import control as ct
import numpy as np
import pytest

from zfl_analysis import analysis as an
from zfl_analysis.analysis.describing import (SampledNonlinearity,
                                              periodic_orbit,
                                              sampled_harmonic,
                                              sampling_patterns)

from _heading_loops import analysis, prediction, share


def relay(M=1.0):
    return an.StaticNonlinearity(lambda x: M * np.sign(x), "relay",
                                 vectorised=True)


# ------------------------------------------------- the sampled loop G(z)
@pytest.mark.parametrize("h,delay,lag", [(0.05, 0, 0.0), (0.05, 1, 0.0),
                                         (1.0, 2, 0.0), (0.05, 1, 0.05),
                                         (0.05, 0, 0.1)])
def test_sample_response_is_the_zoh_discretisation(h, delay, lag):
    P = ct.tf([1.0], [1.0, 0.0])
    if lag:
        P = P * ct.tf([1.0], [lag, 1.0])
    Gd = ct.c2d(P, h, "zoh") * ct.tf([1.0], [1.0] + [0.0] * delay, h)
    loop = an.heading_loop(h, delay=delay, lag=lag)
    w = np.linspace(0.02, 0.98, 25) * math.pi / h
    np.testing.assert_allclose(loop.sample_response(w),
                               Gd(np.exp(1j * w * h)), rtol=1e-9)


@pytest.mark.parametrize("delay", [0, 1, 2])
def test_sampled_phase_crossover_without_lag(delay):
    h = 0.05
    loop = an.heading_loop(h, delay=delay)
    w, g = loop.sampled_phase_crossover()
    # arg G = -pi/2 - w h (d + 1/2) = -pi  ->  w = pi / ((2 d + 1) h)
    assert w == pytest.approx(math.pi / ((2 * delay + 1) * h), rel=1e-12)
    # |G| = h / (2 sin(w h / 2))
    assert g == pytest.approx(h / (2 * math.sin(w * h / 2)), rel=1e-12)
    # the alias factor at Nyquist undoes the hold's sinc: pi/2
    if delay == 0:
        assert loop.alias_factor(w) == pytest.approx(math.pi / 2)


def test_sampled_phase_crossover_with_lag_against_a_scan():
    loop = an.heading_loop(0.05, delay=1, lag=0.05)
    w, g = loop.sampled_phase_crossover()
    grid = np.linspace(1e-3, math.pi / 0.05, 200001)
    phase = np.unwrap(np.angle(loop.sample_response(grid)))
    w_scan = grid[np.argmax(phase <= -math.pi)]
    assert w == pytest.approx(w_scan, abs=2 * (grid[1] - grid[0]))
    assert g == pytest.approx(abs(loop.sample_response(w)), rel=1e-12)


def test_sampling_patterns():
    assert sampling_patterns(an.heading_loop(0.05)) == ("crest",)
    assert sampling_patterns(an.heading_loop(0.05, 1)) == ("crest",
                                                           "straddle")
    assert sampling_patterns(an.heading_loop(0.05, 1, 0.05)) == (
        "averaged",)
    with pytest.raises(ValueError, match="straddle.*impossible"):
        SampledNonlinearity(relay(), an.heading_loop(0.05), "straddle")
    with pytest.raises(ValueError, match="sampling pattern"):
        SampledNonlinearity(relay(), an.heading_loop(0.05), "peak")


# ----------------------------------------- hand-worked sampled balances
def test_sampled_df_of_a_relay_worked_by_hand():
    # period 6 (delay 1): crest samples a (1, 1/2, -1/2, -1, -1/2, 1/2)
    # give relay commands M (1, 1, -1, -1, -1, 1): DFT bins 4M and 3a,
    # N_d = 4M / (3a); straddle samples (sqrt3/2) a (1, 0, -1, -1, 0, 1)
    # give M (1, 0, -1, -1, 0, 1): N_d = 2M / (sqrt3 a)
    M, a = 2.0, np.array([0.1, 0.7, 3.0])
    loop = an.heading_loop(0.05, delay=1)
    crest = SampledNonlinearity(relay(M), loop, "crest")
    straddle = SampledNonlinearity(relay(M), loop, "straddle")
    np.testing.assert_allclose(crest.sampled_gain(a), 4 * M / (3 * a),
                               rtol=1e-12)
    np.testing.assert_allclose(straddle.sampled_gain(a),
                               2 * M / (math.sqrt(3) * a), rtol=1e-12)
    np.testing.assert_allclose(crest.pattern_samples(1.0),
                               [1, .5, -.5, -1, -.5, .5], atol=1e-12)


def test_relay_cycle_with_one_sample_delay_worked_by_hand():
    # |G| = h at the period-6 crossover, so the crest branch balances at
    # a = 4 M h / 3; the exact orbit x_{k+1} = x_k - h M sign(x_{k-1})
    # is h M (3/2, 1/2, -1/2, -3/2, -1/2, 1/2), whose first harmonic is
    # exactly 4 M h / 3 (the relay's commands are the same square wave)
    M, h = 1.5, 0.2
    loop = an.heading_loop(h, delay=1)
    pred = an.predict_limit_cycles(relay(M), loop,
                                   A=np.geomspace(1e-3, 3.0, 200))
    crest = [c for c in pred.cycles if c.pattern == "crest"]
    assert len(crest) == 1
    (c,) = crest
    assert c.amplitude == pytest.approx(4 * M * h / 3, rel=1e-6)
    assert c.period == pytest.approx(6 * h, rel=1e-9)
    orbit = c.orbit
    np.testing.assert_allclose(orbit.samples,
                               h * M * np.array([1.5, .5, -.5, -1.5, -.5,
                                                 .5]), atol=1e-9)
    assert orbit.amplitude == pytest.approx(4 * M * h / 3, rel=1e-9)
    # the relay's slope is 0: shifting every sample a little changes no
    # command, so the shifted orbit is an orbit too (multiplier 1)
    assert orbit.stability == "neutral"
    assert orbit.spectral_radius == pytest.approx(1.0, abs=1e-12)


def test_saturation_cycle_with_one_sample_delay_worked_by_hand():
    # unit saturation, h = 2 s: crest samples (a, a/2, ...) with a/2 > 1
    # act as a relay: a = 4 h / 3 = 8/3; with a/2 < 1 the bins give
    # N_d = (2 + a) / (3 a), which would need a = 4, inconsistent
    sat = ct.saturation_nonlinearity(1.0)
    loop = an.heading_loop(2.0, delay=1)
    sampled = SampledNonlinearity(
        an.StaticNonlinearity(lambda x: np.clip(x, -1, 1), vectorised=True),
        loop)
    a = np.array([1.2, 1.6])
    np.testing.assert_allclose(sampled.sampled_gain(a), (2 + a) / (3 * a))
    pred = an.predict_limit_cycles(sampled.nonlinearity, loop,
                                   A=np.geomspace(0.1, 10, 300))
    crest = [c for c in pred.cycles if c.pattern == "crest"]
    assert [round(c.amplitude, 9) for c in crest] == [round(8 / 3, 9)]
    del sat


@pytest.mark.parametrize("name,D,shared", [
    pytest.param("zfl", 0.1, True, marks=share("zfl", 0.05, 0.1)),
    ("zfl", 2.5, False),
    pytest.param("fl2", 0.1, True, marks=share("fl2", 0.05, 0.1)),
    pytest.param("fl2", 0.6, True, marks=share("fl2", 0.05, 0.6))])
def test_period_two_sampled_df_is_the_exact_chord_condition(name, D, shared):
    # no delay: the only branch is the crest pattern +-a, whose balance
    # F(a) / a = 1 / |G| = 2 / h is the exact period-2 condition
    h = 0.05
    sl = an.FuzzySlice(name, D=D)
    pred = (prediction(name, h, D) if shared   # the same call, made once
            else an.predict_limit_cycles(sl, an.heading_loop(h)))
    stable = pred.stable_cycles
    assert len(stable) == 1 and stable[0].period == pytest.approx(2 * h)
    a = stable[0].amplitude
    assert sl(a) == pytest.approx(2 * a / h, rel=1e-9)
    (exact,) = [c for c in an.period_two_orbits(sl, h)
                if c.stability == "stable"]
    assert a == pytest.approx(exact.peak, rel=1e-9)


@share("zfl", 0.05, 0.1)
def test_classical_df_misses_the_period_two_cycle_the_sampled_df_finds():
    res = analysis("zfl", 0.05, 0.1)
    assert res.classical.cycles == []            # max N(A) < pi / h
    assert res.agrees and not an.analyse_heading_loop(
        "zfl", h=0.05, D=0.1, method="continuous").agrees
    (c,) = res.prediction.stable_cycles
    assert math.degrees(c.amplitude) == pytest.approx(3.4715, abs=1e-3)


# ------------------------------------------------------ exact orbits
@share("fl2", 0.05, 0.6)
def test_orbit_multipliers_without_delay_are_the_slope_product():
    # d = 0: the one-period Jacobian is prod (1 - h F'(x_k))
    sl, h = an.FuzzySlice("fl2", D=0.6), 0.05
    (c,) = prediction("fl2", h, 0.6).stable_cycles
    x = c.orbit.samples
    eps = 1e-7
    slopes = [(sl(v + eps) - sl(v - eps)) / (2 * eps) for v in x]
    assert c.orbit.spectral_radius == pytest.approx(
        abs(np.prod([1 - h * s for s in slopes])), rel=1e-6)


@share("fl2", 0.05, 0.6, 1)
@pytest.mark.parametrize("pattern,expect", [("crest", "stable"),
                                            ("straddle", "unstable")])
def test_orbit_stability_matches_simulation(pattern, expect):
    # fl2, one-sample delay: both patterns balance, but the straddle
    # orbit has a sample at phi_e = 0 where fl2's slope (102 1/s) makes
    # it repel -- Loeb's criterion on N_d (stable) cannot see that
    sl, loop = an.FuzzySlice("fl2", D=0.6), an.heading_loop(0.05, 1)
    (c,) = [c for c in prediction("fl2", 0.05, 0.6, 1).cycles
            if c.pattern == pattern]
    assert c.orbit.stability == expect
    o = c.orbit
    r = an.simulate_heading_loop(sl, loop, o.samples[0] * (1 + 1e-6),
                                 n_samples=600,
                                 initial_commands=[o.commands[-1]])
    drift = np.max(np.abs(r.phi_k[-6:] - np.roll(o.samples, 0)))
    assert (drift < 1e-6) == (expect == "stable")


@share("fl1", 0.05, 0.6, 1)
def test_simulation_started_on_an_orbit_stays_on_it_and_measures_it():
    sl, loop = an.FuzzySlice("fl1", D=0.6), an.heading_loop(0.05, 1)
    for c in prediction("fl1", 0.05, 0.6, 1).stable_cycles:
        o = c.orbit
        r = an.simulate_heading_loop(sl, loop, o.samples[0], n_samples=300,
                                     initial_commands=[o.commands[-1]])
        np.testing.assert_allclose(r.phi_k[:6], o.samples, atol=1e-12)
        cyc = r.cycle()
        assert cyc.samples == 6
        assert cyc.sampled_amplitude == pytest.approx(o.amplitude, rel=1e-9)


def test_sampled_harmonic():
    k = np.arange(8)
    x = 0.3 * np.sin(2 * np.pi * k / 8 + 0.4) + 0.1
    assert sampled_harmonic(x) == pytest.approx(0.3)
    assert sampled_harmonic([0.2, -0.2]) == pytest.approx(0.2)


def test_orbit_and_simulation_refuse_bad_input():
    sl, loop = an.FuzzySlice("fl1", D=0.6), an.heading_loop(0.05, 1)
    with pytest.raises(ValueError, match="guess"):
        periodic_orbit(sl, loop, [0.1])
    with pytest.raises(ValueError, match="guess"):
        periodic_orbit(sl, loop, [0.1, np.nan])
    with pytest.raises(ValueError, match="1 delayed command"):
        an.simulate_heading_loop(sl, loop, 0.1, initial_commands=[0.0, 1.0])
    with pytest.raises(ValueError, match="method"):
        an.predict_limit_cycles(sl, loop, method="exact")
    with pytest.raises(ValueError, match="positive"):
        an.predict_limit_cycles(sl, loop, A=[0.0, 0.1])
    # no orbit near a guess at the equilibrium
    assert periodic_orbit(sl, loop, np.zeros(6)) is None
    with pytest.raises(ValueError, match="phi_init"):
        an.simulate_heading_loop(sl, loop, np.nan)
    with pytest.raises(ValueError, match="initial_rate"):
        an.simulate_heading_loop(sl, loop, 0.1, initial_rate=np.inf)
    with pytest.raises(ValueError, match="initial_commands"):
        an.simulate_heading_loop(sl, loop, 0.1, initial_commands=[np.nan])
    with pytest.raises(ValueError, match="n_samples"):
        an.simulate_heading_loop(sl, loop, 0.1, n_samples=1.5)
    with pytest.raises(ValueError, match="n_samples"):
        an.orbit_of_cycle(sl, loop, 1, 0.1, 0.0)
    with pytest.raises(ValueError, match="amplitude"):
        an.orbit_of_cycle(sl, loop, 6, np.nan, 0.0)
    from zfl_analysis.analysis.describing.sampled_df import locked_balances
    with pytest.raises(ValueError, match="amplitudes"):
        locked_balances(sl, an.heading_loop(0.05, 1, 0.02), [0.0, 0.1])


@share("fl1", 0.05, 0.6, 1, 0.02)
def test_actuator_lag_locks_a_second_cycle_to_eight_samples():
    # tau = 0.02 s: the crossover is 7.51 samples per period, the phase
    # drifts (averaged branch: quasi-periodic ~14 deg), and type-1 also
    # has a cycle locked to 8 samples (~23 deg) from large starts
    res = analysis("fl1", 0.05, 0.6, 1, 0.02)
    pats = {c.pattern for c in res.prediction.stable_cycles}
    assert pats == {"averaged", "locked"}
    (locked,) = [c for c in res.prediction.stable_cycles
                 if c.pattern == "locked"]
    assert locked.orbit.n_samples == 8
    assert locked.period == pytest.approx(8 * 0.05)
    assert res.agrees, res.summary()
    kinds = sorted(c.kind for c in res.attractors if c.sustained)
    assert kinds == ["irregular", "periodic"]
    # the locked balance holds with the complex G of the lagged loop
    nl = [b.nonlinearity for b in res.prediction.branches
          if b.pattern == "locked"]
    G = res.loop.sample_response(2 * math.pi / (8 * 0.05))
    assert min(abs(1 + G * n.sampled_gain([locked.amplitude])[0])
               for n in nl) < 1e-8


@share("fl1", 1.0, 0.6, 1, omega_max="rpm")
def test_flat_slice_orbit_families_pick_the_member_that_holds():
    # 6 rpm at h = 1 s with a one-sample delay: type-1's slice is flat on
    # plateaus (0.31 and 0.63 rad/s), so orbits come in neutral families;
    # the straddling pattern polishes into a member with a sample at 0
    # (slope 3.6 1/s: it repels), a neighbour with every sample on a
    # plateau holds -- that one is the cycle's orbit
    sl = an.FuzzySlice("fl1", D=0.6, omega_max="rpm")
    loop = an.heading_loop(1.0, delay=1)
    straddle = SampledNonlinearity(sl, loop, "straddle")
    (c,) = [c for c in prediction("fl1", 1.0, 0.6, 1, omega_max="rpm").cycles
            if c.pattern == "straddle"]
    own = periodic_orbit(sl, loop, straddle.pattern_samples(c.amplitude))
    for orbit, holds in ((own, False), (c.orbit, True)):
        assert (orbit.stability != "unstable") == holds
        r = an.simulate_heading_loop(sl, loop, orbit.samples[0] + 1e-6,
                                     n_samples=240,
                                     initial_commands=[orbit.commands[-1]])
        stays = np.max(np.abs(r.phi_k[-6:] - orbit.samples)) < 1e-3
        assert stays == holds


@pytest.mark.heavy
def test_biased_operating_point_chatter_is_predicted():
    # a reference that needs a steady turn rate puts Z-FL mid-cell (phi0 =
    # 2.5 deg), where its slope (56 1/s) exceeds 2/h: the closed-loop
    # chatter. The classical describing function predicts nothing there;
    # the sampled one predicts the period-2 cycle
    res = an.analyse_heading_loop("zfl", h=0.05, D=0.6,
                                  phi0=math.radians(2.5))
    assert res.classical.cycles == []
    (c,) = res.prediction.stable_cycles
    assert c.period == pytest.approx(0.1)
    assert res.agrees, res.summary()
    (sim,) = [a for a in res.attractors if a.sustained]
    assert sim.samples == 2
    assert sim.sampled_amplitude == pytest.approx(c.amplitude, rel=0.01)
    fl1 = an.analyse_heading_loop("fl1", h=0.05, D=0.6,
                                  phi0=math.radians(2.5))
    assert fl1.prediction.cycles == [] and fl1.agrees


@pytest.mark.parametrize("name,lag,pattern,periods,rel", [
    # one real multiplier: exact decay
    pytest.param("fl2", 0.0, "crest", 8, 0.01,
                 marks=share("fl2", 0.05, 0.6, 1)),
    # a complex pair: decay on average
    pytest.param("fl1", 0.02, "locked", 8, 0.25,
                 marks=share("fl1", 0.05, 0.6, 1, 0.02)),
])
def test_floquet_radius_is_the_simulated_decay_per_period(name, lag, pattern,
                                                          periods, rel):
    # independent of the Jacobian product: perturb the orbit's state, run
    # the sampled loop, and measure how fast the deviation shrinks
    sl, loop = an.FuzzySlice(name, D=0.6), an.heading_loop(0.05, 1, lag)
    (c,) = [c for c in prediction(name, 0.05, 0.6, 1, lag).stable_cycles
            if c.pattern == pattern]
    o, N = c.orbit, c.orbit.n_samples
    r = an.simulate_heading_loop(
        sl, loop, o.samples[0] + 1e-7, n_samples=N * (periods + 1),
        initial_commands=[o.commands[-1]],
        initial_rate=0.0 if o.rates is None else o.rates[0])
    dev = [np.max(np.abs(r.phi_k[m * N:(m + 1) * N] - o.samples))
           for m in range(periods + 1)]
    decay = (dev[periods] / dev[0]) ** (1.0 / periods)
    assert decay == pytest.approx(o.spectral_radius, rel=rel)
