"""Wheel-speed noise against the paper's three-phase description (Sec. IV-D)."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from zfl_analysis.noise import NOISE_LEVELS, noise_delta, wheel_noise
from zfl_analysis.scenarios import SCENARIOS, scenario


def phases(t):
    """Boolean masks (right only, left only, both), from the paper's text."""
    T = t[-1]
    return t < T / 3, (t >= T / 3) & (t < 2 * T / 3), t >= 2 * T / 3


def test_levels_are_the_papers_deltas():
    assert NOISE_LEVELS == {"none": 0.0, "low": 0.1, "high": 1.0}
    assert noise_delta("LOW") == 0.1
    assert noise_delta(0.25) == 0.25


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("real_robot", [False, True])
def test_phases_land_on_the_right_wheel(name, real_robot):
    t = scenario(name, real_robot=real_robot).timepts
    dw = wheel_noise(t, "high", seed=3)
    assert dw.shape == (2, t.size)
    right_only, left_only, both = phases(t)
    assert right_only.any() and left_only.any() and both.any()
    dwr, dwl = dw
    # Exact zeros where a wheel is untouched, non-zero where it is noisy
    # (a standard normal draw is exactly zero with probability 0).
    np.testing.assert_array_equal(dwl[right_only], 0.0)
    np.testing.assert_array_equal(dwr[left_only], 0.0)
    assert np.all(dwr[right_only] != 0) and np.all(dwl[left_only] != 0)
    assert np.all(dwr[both] != 0) and np.all(dwl[both] != 0)


def test_boundary_samples_start_the_next_phase():
    # T = 0.15 with h = 0.05: samples sit on T/3 and 2T/3 in exact
    # arithmetic, but 3 * 0.05 != 0.15 in floating point.
    t = np.arange(4) * 0.05
    dwr, dwl = wheel_noise(t, "low", seed=0)
    assert dwr[0] != 0 and dwl[0] == 0       # t = 0: right only
    assert dwr[1] == 0 and dwl[1] != 0       # t = T/3: left only
    assert dwr[2] != 0 and dwl[2] != 0       # t = 2T/3: both
    assert dwr[3] != 0 and dwl[3] != 0       # t = T: both


def test_real_robot_phase_boundary_on_a_sample():
    # T = 27 s, h = 1 s: t = 9 s is exactly T/3, t = 18 s exactly 2T/3.
    t = np.arange(28.0)
    dwr, dwl = wheel_noise(t, "high", seed=5)
    assert dwr[8] != 0 and dwl[8] == 0
    assert dwr[9] == 0 and dwl[9] != 0
    assert dwr[17] == 0 and dwl[17] != 0
    assert dwr[18] != 0 and dwl[18] != 0


def test_same_seed_identical_different_seed_different():
    t = scenario("circle").timepts
    a = wheel_noise(t, "low", seed=42)
    np.testing.assert_array_equal(a, wheel_noise(t, "low", seed=42))
    b = wheel_noise(t, "low", seed=43)
    assert not np.array_equal(a, b)


def test_rng_argument_matches_seed():
    t = scenario("line").timepts
    np.testing.assert_array_equal(
        wheel_noise(t, "high", rng=np.random.default_rng(9)),
        wheel_noise(t, "high", seed=9))


def test_levels_share_the_random_stream():
    t = scenario("lemniscate").timepts
    low = wheel_noise(t, "low", seed=11)
    high = wheel_noise(t, "high", seed=11)
    np.testing.assert_allclose(high, 10 * low, rtol=1e-14, atol=0)
    custom = wheel_noise(t, 0.37, seed=11)
    np.testing.assert_allclose(custom, 0.37 * high, rtol=1e-14, atol=0)


def test_none_is_all_zeros_and_not_negative_zero():
    t = scenario("circle").timepts
    dw = wheel_noise(t, "none", seed=1)
    np.testing.assert_array_equal(dw, 0.0)
    assert not np.any(np.signbit(dw))
    np.testing.assert_array_equal(wheel_noise(t, 0.0, seed=1), 0.0)


@pytest.mark.parametrize("level, delta", [("low", 0.1), ("high", 1.0)])
def test_noise_is_zero_mean_with_std_delta(level, delta):
    t = np.arange(30001) * 0.05
    dwr, dwl = wheel_noise(t, level, seed=2020)
    right_only, left_only, both = phases(t)
    for samples in (dwr[right_only], dwl[left_only], dwr[both], dwl[both]):
        # 10000 samples: standard error of the std is delta/141.
        assert np.std(samples) == pytest.approx(delta, rel=0.05)
        assert abs(np.mean(samples)) < 0.05 * delta
    # Independent wheels in the last phase.
    assert abs(np.corrcoef(dwr[both], dwl[both])[0, 1]) < 0.05


@settings(max_examples=60, deadline=None)
@given(n=st.integers(2, 400), h=st.floats(0.001, 2.0),
       seed=st.integers(0, 2 ** 32))
def test_phase_structure_for_any_grid(n, h, seed):
    t = np.arange(n) * h
    dwr, dwl = wheel_noise(t, "high", seed=seed)
    # Within-tolerance boundary samples count as the later phase, so test
    # only samples clearly inside a phase.
    s = 3 * t / t[-1]
    clear = np.abs(s - np.round(s)) > 1e-6
    np.testing.assert_array_equal(dwl[clear & (s < 1)], 0.0)
    np.testing.assert_array_equal(dwr[clear & (s > 1) & (s < 2)], 0.0)
    assert np.all(dwr[clear & ((s < 1) | (s > 2))] != 0)
    assert np.all(dwl[clear & (s > 1)] != 0)


@pytest.mark.parametrize("bad", ["medium", "", -0.1, np.nan, np.inf])
def test_bad_level_value(bad):
    with pytest.raises(ValueError):
        wheel_noise(np.arange(5.0), bad, seed=0)


@pytest.mark.parametrize("bad", [None, True, [0.1], object()])
def test_bad_level_type(bad):
    with pytest.raises(TypeError, match="noise level"):
        wheel_noise(np.arange(5.0), bad, seed=0)


def test_unknown_level_lists_the_names():
    with pytest.raises(ValueError, match="'none', 'low', 'high'"):
        noise_delta("loud")


def test_bad_seed():
    t = np.arange(5.0)
    with pytest.raises(ValueError, match="non-negative"):
        wheel_noise(t, "low", seed=-1)
    for bad in (1.5, "7", True):
        with pytest.raises(TypeError, match="seed"):
            wheel_noise(t, "low", seed=bad)
    with pytest.raises(ValueError, match="either seed or rng"):
        wheel_noise(t, "low", seed=1, rng=np.random.default_rng(1))
    with pytest.raises(TypeError, match="Generator"):
        wheel_noise(t, "low", rng=np.random.RandomState(1))


@pytest.mark.parametrize("bad, message", [
    ([0.0], "at least 2"),
    ([0.0, np.nan, 1.0], "finite"),
    ([0.0, 1.0, 1.0], "strictly increasing"),
    ([1.0, 0.0], "strictly increasing"),
    (np.zeros((2, 3)), "dimension"),
])
def test_bad_timepts(bad, message):
    with pytest.raises(ValueError, match=message):
        wheel_noise(bad, "low", seed=0)
