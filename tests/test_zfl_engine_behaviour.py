"""Z-FL inference (method spec section 3): bounds, refusals, presets.

Oracle 5 of spec section 3.9 -- outputs inside the P(U)-scaled bounds for
every p and omega_max preset, and refusal of non-finite inputs and of a bad
p or reliability -- plus the batch path against per-point evaluation, the
paper-literal p = 1 speed at D = 0.6 m (spec section 3.4) and the approach
to the table as p grows (both against ``tests/_zfl_reference.py``), the
named p presets and their errors, and the spec's exact-match tolerance and
alpha levels.
"""
import math

import numpy as np
import pytest

from zfl_analysis.fuzzy import ALPHA_LEVELS, ZFLInference
from zfl_analysis.fuzzy.zfl import EXACT_MATCH_TOL
from zfl_analysis.maps import fuzzy_map

from _zfl_reference import ALPHAS, hand_zfl, random_points
from _zfl_reference import rb_fixture  # noqa: F401  (fixture "rb")


# ======================================== oracle 5: bounds and refusals
@pytest.mark.parametrize("p", [1, 2, 4])
@pytest.mark.parametrize("preset, w_max", [("rad_s", 6.0),
                                           ("rpm", 6 * 2 * math.pi / 60)])
def test_outputs_inside_pu_scaled_bounds(p, preset, w_max):
    fmap = fuzzy_map("zfl", p=p, omega_max=preset)
    rng = np.random.default_rng(15)
    X = random_points(rng, 4000)
    Y = fmap(X)
    assert np.all(np.isfinite(Y))
    # convex combination of the table values times P(U)
    assert np.all((Y[:, 0] >= 0) & (Y[:, 0] <= 0.85 * 0.5 + 1e-12))
    assert np.all(np.abs(Y[:, 1]) <= 0.85 * w_max + 1e-12)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs_raise(bad):
    fmap = fuzzy_map("zfl")
    with pytest.raises(ValueError, match="finite"):
        fmap(np.array([[0.5, 0.1], [bad, 0.0]]))
    with pytest.raises(ValueError, match="finite"):
        fmap(np.array([[0.5, bad]]))
    with pytest.raises(ValueError, match="D"):
        fmap.evaluate(bad, 0.0)
    with pytest.raises(ValueError, match="phi_e"):
        fmap.evaluate(0.5, bad)


def test_engine_refuses_bad_p_and_reliability(rb):
    for p in (0, -1, np.nan, np.inf):
        with pytest.raises(ValueError, match="p"):
            ZFLInference(rb, p=p)
    with pytest.raises(ValueError, match="'Q'"):
        ZFLInference(rb, observation_reliability="Q")


# ====================================== batch vs scalar, p = 1 speed, presets
@pytest.mark.parametrize("p", [1, 2, 4, 3.3])
@pytest.mark.parametrize("preset", ["rad_s", "rpm"])
def test_batch_equals_evaluate(p, preset):
    fmap = fuzzy_map("zfl", p=p, omega_max=preset)
    rng = np.random.default_rng(19)
    X = random_points(rng, 300)
    Y = fmap(X)
    one = np.array([fmap.evaluate(d, ph) for d, ph in X])
    # the two paths sum the 153 weighted terms in different orders, so they
    # agree to a few ulps of the value (|omega| up to 6), not bit for bit
    np.testing.assert_allclose(Y, one, rtol=1e-14, atol=1e-14)


def test_paper_literal_speed_at_06m_is_far_below_04():
    hand = hand_zfl(0.6, 0.0, 1)
    fmap = fuzzy_map("zfl", p=1)
    v, w = fmap.evaluate(0.6, 0.0)
    assert v == pytest.approx(hand[0], abs=1e-12)
    assert w == pytest.approx(0.0, abs=1e-12)
    assert v < 0.1          # spec §3.4: ~0.068 instead of ~0.4
    assert v == pytest.approx(0.068, abs=1e-3)
    # the default exponent p = 4 is close to the table's fast speed
    v4 = fuzzy_map("zfl").evaluate(0.6, 0.0)[0]
    assert v4 == pytest.approx(hand_zfl(0.6, 0.0, 4)[0], abs=1e-12)
    assert v4 > 0.3


@pytest.mark.parametrize("name, p", [("paper-literal", 1.0),
                                     ("kh-stabilised", 2.0),
                                     ("default", 4.0)])
def test_p_presets(name, p):
    a = fuzzy_map("zfl", p=name)
    b = fuzzy_map("zfl", p=p)
    assert a.params["p"] == p
    rng = np.random.default_rng(20)
    X = random_points(rng, 100)
    np.testing.assert_array_equal(a(X), b(X))


def test_unknown_p_preset_and_bad_p_raise():
    with pytest.raises(ValueError, match="paper-literal"):
        fuzzy_map("zfl", p="literal")
    for p in (0, -2.0, float("nan")):
        with pytest.raises(ValueError):
            fuzzy_map("zfl", p=p)


def test_larger_p_is_closer_to_the_table_off_core():
    """Halfway D = 0.6 m between N (0.4) and F (0.8) at phi_e = 0 both
    neighbours say F: v -> P(U) * 0.5 as p grows (hand: monotone)."""
    vs = [hand_zfl(0.6, 0.0, p)[0] for p in (1, 2, 4, 8)]
    assert vs == sorted(vs)
    got = [fuzzy_map("zfl", p=p).evaluate(0.6, 0.0)[0] for p in (1, 2, 4, 8)]
    np.testing.assert_allclose(got, vs, atol=1e-12)


def test_exact_match_tolerance_is_spec_value():
    assert EXACT_MATCH_TOL == 1e-12
    np.testing.assert_allclose(ALPHA_LEVELS, ALPHAS, atol=1e-15)
