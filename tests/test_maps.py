"""Fuzzy maps in signal units: properties for any finite input, refusals.

Truths asserted here come from the method spec, not from the code:
- commands are finite and inside [0, 0.5] x [-omega_max, omega_max] for any
  finite observation (spec §2.3, §3.6); Z-FL's are inside the P(U)-scaled
  box [0, 0.425] x [-0.85 omega_max, 0.85 omega_max] (spec §3.6), which the
  map's final clip to the stated bound cannot produce by itself;
- phi_e is an angle: the map is periodic in it with period 2 pi and takes
  it in (-pi, pi] as the DH block does (method.md §2), so -pi is +pi; D
  beyond 2.5 m is clipped to the universe (spec §2) and a negative D, which
  no distance can be, is an error;
- Table 1 is antisymmetric in phi_e for omega and symmetric for v, and the
  heading partition mirrors (spec §1.1, §2.2): v(D, -phi) = v(D, phi),
  omega(D, -phi) = -omega(D, phi) for -pi < phi < pi;
- non-finite or wrongly shaped observations raise ValueError / TypeError
  naming the problem; nothing non-finite is ever returned.
"""
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from hypothesis.extra import numpy as hnp

from zfl_analysis.maps import (OMEGA_MAX_PRESETS, P_PRESETS, FuzzyMap,
                               fuzzy_map, resolve_omega_max, resolve_p)

W = {"rad_s": 6.0, "rpm": 6 * 2 * math.pi / 60}
CONFIGS = [(name, p, preset) for preset in ("rad_s", "rpm")
           for name, p in (("zfl", 1), ("zfl", 2), ("zfl", 4), ("fl1", None))]
_CACHE = {}


def get_map(name, p, preset):
    key = (name, p, preset)
    if key not in _CACHE:
        kw = {} if p is None else {"p": p}
        _CACHE[key] = fuzzy_map(name, omega_max=preset, **kw)
    return _CACHE[key]


def box(name, preset):
    """(v_max, omega_max) each command must respect."""
    scale = 0.85 if name == "zfl" else 1.0
    return 0.5 * scale, W[preset] * scale


def check_commands(Y, name, preset):
    v_max, w_max = box(name, preset)
    Y = np.asarray(Y, dtype=float)
    assert np.all(np.isfinite(Y)), Y
    assert np.all(Y[..., 0] >= 0.0) and np.all(Y[..., 0] <= v_max + 1e-12), Y
    assert np.all(np.abs(Y[..., 1]) <= w_max + 1e-12), Y


finite = st.floats(allow_nan=False, allow_infinity=False)
distance = st.one_of(
    st.floats(min_value=0.0, allow_nan=False, allow_infinity=False),
    st.sampled_from([0.0, 5e-324, 1e-300, 0.05, 0.6, 2.5, 2.5000001, 1e6,
                     1.7976931348623157e308]))
heading = st.one_of(
    finite,
    st.sampled_from([0.0, -0.0, math.pi, -math.pi, math.nextafter(math.pi, 4),
                     -math.pi / 2, 1e-300, 7.0, -1e10,
                     1.7976931348623157e308, -1.7976931348623157e308]))
configs = st.sampled_from(CONFIGS)
SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


# ======================================================== finite inputs
@SETTINGS
@given(configs, distance, heading)
def test_any_finite_observation_gives_bounded_finite_command(cfg, D, phi):
    name, p, preset = cfg
    fmap = get_map(*cfg)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no overflow/invalid warnings
        one = fmap.evaluate(D, phi)
        batch = fmap(np.array([[D, phi]]))
    assert isinstance(one, tuple) and len(one) == 2
    assert all(isinstance(c, float) for c in one)
    check_commands(one, name, preset)
    check_commands(batch, name, preset)
    np.testing.assert_allclose(batch[0], one, rtol=1e-14, atol=1e-14)


@SETTINGS
@given(configs, hnp.arrays(float, st.tuples(st.integers(0, 40), st.just(2)),
                           elements=st.floats(-1e6, 1e6)))
def test_batches_are_bounded_and_match_evaluate(cfg, X):
    name, p, preset = cfg
    X[:, 0] = np.abs(X[:, 0])
    fmap = get_map(*cfg)
    Y = fmap(X)
    assert Y.shape == (X.shape[0], 2)
    check_commands(Y, name, preset)
    one = np.array([fmap.evaluate(d, ph) for d, ph in X]).reshape(-1, 2)
    np.testing.assert_allclose(Y, one, rtol=1e-14, atol=1e-14)


@SETTINGS
@given(configs, st.floats(0.0, 5.0),
       st.floats(-math.pi, math.pi, exclude_min=True, exclude_max=True))
def test_heading_symmetry(cfg, D, phi):
    fmap = get_map(*cfg)
    v1, w1 = fmap.evaluate(D, phi)
    v2, w2 = fmap.evaluate(D, -phi)
    assert v1 == pytest.approx(v2, abs=1e-12)
    assert w1 == pytest.approx(-w2, abs=1e-12)


def _principal(phi):
    """phi reduced to (-pi, pi] by the IEEE remainder (exact), not by the
    code under test."""
    r = math.remainder(phi, 2 * math.pi)
    return math.pi if r == -math.pi else r


@SETTINGS
@given(configs, st.floats(0.0, 10.0),
       st.floats(-1e300, 1e300, allow_infinity=False))
def test_heading_is_periodic(cfg, D, phi):
    fmap = get_map(*cfg)
    want = fmap.evaluate(D, _principal(phi))
    assert fmap.evaluate(D, phi) == pytest.approx(want, abs=1e-12)
    np.testing.assert_allclose(fmap(np.array([[D, phi]]))[0], want,
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("cfg", CONFIGS)
def test_heading_wraps_not_clips(cfg):
    """2 pi + 0.1 rad is 0.1 rad (a clip would give the command of pi), and
    -pi is pi, the DH block's choice for a target exactly behind."""
    fmap = get_map(*cfg)
    for D in (0.05, 0.6):
        assert fmap.evaluate(D, 2 * math.pi + 0.1) == pytest.approx(
            fmap.evaluate(D, 0.1), abs=1e-12)
        assert fmap.evaluate(D, -math.pi) == fmap.evaluate(D, math.pi)
        assert fmap.evaluate(D, -3 * math.pi / 2) == pytest.approx(
            fmap.evaluate(D, math.pi / 2), abs=1e-12)


@SETTINGS
@given(configs, st.floats(2.5, 1e300), st.floats(-4.0, 4.0))
def test_distance_beyond_universe_is_clipped(cfg, D, phi):
    fmap = get_map(*cfg)
    assert fmap.evaluate(D, phi) == pytest.approx(fmap.evaluate(2.5, phi),
                                                  abs=1e-12)


@pytest.mark.parametrize("cfg", CONFIGS)
def test_negative_distance_is_an_error(cfg):
    fmap = get_map(*cfg)
    for D in (-1.0, -1e-300, -1e300):
        with pytest.raises(ValueError, match=r"observation D is a distance "
                           r"and must be >= 0, got -"):
            fmap.evaluate(D, 0.3)
        with pytest.raises(ValueError, match=r"D is a distance and must be "
                           r">= 0, got .* at index \(1, 0\)"):
            fmap(np.array([[0.5, 0.1], [D, 0.3]]))
    # -0.0 is zero, not negative
    assert fmap.evaluate(-0.0, 0.3) == fmap.evaluate(0.0, 0.3)


@pytest.mark.parametrize("preset", ["rad_s", "rpm"])
def test_fl1_omega_is_nondecreasing_in_heading(preset):
    """Every D column of Table 1 has omega non-decreasing in phi_e, so the
    bilinear map is non-decreasing in phi_e."""
    fmap = get_map("fl1", None, preset)
    phi = np.linspace(-math.pi, math.pi, 721)
    for D in (0.0, 0.03, 0.3, 2.0):
        # on the universe [-pi, pi]: as a signal, -pi is +pi (wrapped)
        Y = fmap.on_universe(np.column_stack([np.full_like(phi, D), phi]))
        assert np.all(np.diff(Y[:, 1]) >= -1e-12)
        np.testing.assert_array_equal(
            fmap(np.column_stack([np.full_like(phi, D), phi]))[1:], Y[1:])


@pytest.mark.parametrize("cfg", CONFIGS)
def test_target_on_the_robot_stops_it(cfg):
    """D = 0, phi_e = 0 is rule (OFF, OFF) -> (O, O)."""
    assert get_map(*cfg).evaluate(0.0, 0.0) == pytest.approx((0.0, 0.0),
                                                             abs=1e-15)


@pytest.mark.parametrize("cfg", CONFIGS)
def test_empty_batch(cfg):
    Y = get_map(*cfg)(np.empty((0, 2)))
    assert Y.shape == (0, 2)


# ============================================================= refusals
@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_observations_raise(cfg, bad):
    fmap = get_map(*cfg)
    X = np.array([[0.3, 0.1], [0.5, 0.2], [0.7, 0.3]])
    for col in (0, 1):
        Xb = X.copy()
        Xb[1, col] = bad
        with pytest.raises(ValueError, match=r"finite.*index \(1, " + str(col)):
            fmap(Xb)
    with pytest.raises(ValueError, match="D must be finite"):
        fmap.evaluate(bad, 0.0)
    with pytest.raises(ValueError, match="phi_e must be finite"):
        fmap.evaluate(0.5, bad)


@pytest.mark.parametrize("cfg", [CONFIGS[2], CONFIGS[3]])
@pytest.mark.parametrize("bad", [np.zeros((4, 3)), np.zeros(2), np.zeros(4),
                                 np.zeros((2, 2, 2)), np.zeros((4, 1)),
                                 np.float64(0.5)])
def test_wrong_shape_raises_value_error(cfg, bad):
    with pytest.raises(ValueError) as info:
        get_map(*cfg)(bad)
    msg = str(info.value)
    assert "(N, 2)" in msg and str(np.shape(bad)) in msg
    assert "D, phi_e" in msg


@pytest.mark.parametrize("cfg", [CONFIGS[2], CONFIGS[3]])
@pytest.mark.parametrize("bad", ["abc", [["0.1", "x"]], [[1 + 2j, 0.0]],
                                 [[object(), 1.0]]])
def test_non_numeric_raises_type_error(cfg, bad):
    with pytest.raises(TypeError, match="numeric"):
        get_map(*cfg)(bad)


def test_evaluate_argument_count_and_strings():
    fmap = get_map("zfl", 4, "rad_s")
    with pytest.raises(ValueError, match="2 values"):
        fmap.evaluate(0.5)
    with pytest.raises(ValueError, match="2 values"):
        fmap.evaluate(0.5, 0.1, 0.2)
    with pytest.raises((ValueError, TypeError)):
        fmap.evaluate("near", 0.1)


def test_lists_are_accepted():
    fmap = get_map("fl1", None, "rad_s")
    np.testing.assert_allclose(fmap([[0.8, 0.0], [0.4, math.pi]]),
                               [[0.5, 0.0], [0.0, 6.0]], atol=1e-14)


# ============================================================ building
def test_presets_and_bounds():
    assert OMEGA_MAX_PRESETS["rad_s"] == 6.0
    assert OMEGA_MAX_PRESETS["rpm"] == pytest.approx(0.6283185307, abs=1e-10)
    assert P_PRESETS == {"default": 4.0, "paper-literal": 1.0,
                         "kh-stabilised": 2.0}
    for preset, w in W.items():
        for name in ("zfl", "fl1"):
            fmap = get_map(name, 4 if name == "zfl" else None, preset)
            assert isinstance(fmap, FuzzyMap)
            np.testing.assert_allclose(fmap.bounds, [[0, 0.5], [-w, w]],
                                       atol=1e-15)
            assert fmap.input_names == ("D", "phi_e")
            assert fmap.output_names == ("v", "omega")
            assert fmap.params["omega_max"] == pytest.approx(w, abs=1e-15)


def test_numeric_omega_max():
    fmap = fuzzy_map("fl1", omega_max=2.0)
    assert fmap.evaluate(0.3, math.pi) == pytest.approx((0.0, 2.0), abs=1e-14)
    assert resolve_omega_max(3) == 3.0
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError):
            fuzzy_map("fl1", omega_max=bad)
    with pytest.raises(ValueError, match="rad_s"):
        fuzzy_map("fl1", omega_max="deg_s")


def test_default_map_is_zfl_p4_rad_s():
    m = fuzzy_map()
    assert m.name == "zfl" and m.params["p"] == 4.0
    assert m.params["omega_max"] == 6.0
    assert resolve_p("default") == 4.0 and resolve_p(2) == 2.0


def test_unknown_map_name():
    with pytest.raises(ValueError, match="zfl"):
        fuzzy_map("no-such-map")


@pytest.mark.parametrize("name", ["zfl", "fl1"])
def test_commands_are_clipped_to_the_stated_bound(tmp_path, name):
    """Spec §3.6: clip to [0, 0.5] x [-omega_max, omega_max] as a guard. A
    user file whose consequents exceed the bound (F = 0.7 m/s, P = 1.3
    omega_max) still yields commands inside it, on both paths. (The loader
    refuses such consequents unless the output declares ``clip = true``.)"""
    from zfl_analysis.fuzzy import default_rule_base_path
    text = default_rule_base_path().read_text(encoding="utf-8")
    for old, new in (("F  = [ 0.375, 0.500, 0.625]", "F  = [0.6, 0.7, 0.8]"),
                     ("P  = [ 0.75,  1.00,  1.25]", "P  = [1.2, 1.3, 1.4]"),
                     ("bound = [0.0, 0.5]", "bound = [0.0, 0.5]\nclip = true"),
                     ("bound = [-1.0, 1.0]",
                      "bound = [-1.0, 1.0]\nclip = true")):
        assert text.count(old) == 1
        text = text.replace(old, new)
    path = tmp_path / "loud.toml"
    path.write_text(text, encoding="utf-8")
    fmap = fuzzy_map(name, rule_base=path)
    X = np.array([[0.8, 0.0], [0.4, math.pi], [0.4, math.radians(60)]])
    want = [[0.5, 0.0], [0.0, 6.0], [0.0, 6.0]]
    np.testing.assert_allclose(fmap(X), want, atol=1e-14)
    np.testing.assert_allclose([fmap.evaluate(*x) for x in X], want,
                               atol=1e-14)
