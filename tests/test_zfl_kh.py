"""Kóczy–Hirota interpolation as a Z-FL option (issue 13 item 5).

Oracles: the flanking rules worked by hand from Table 1's cores; the
alpha-cut distances by their definition (``exact=True``); the three
evaluation paths of the engine against each other and against the
weighted consequents; ``zfl.run`` for the lock-step batch.
"""
import numpy as np
import pytest

import zfl_analysis as zfl
from zfl_analysis.fuzzy import load_rule_base
from zfl_analysis.fuzzy.sets import gmir
from zfl_analysis.fuzzy.zfl import ZFLInference


@pytest.fixture(scope="module")
def rb():
    return load_rule_base(scales={"omega_max": 6.0})


@pytest.fixture(scope="module")
def kh(rb):
    return ZFLInference(rb, p=1, rules="flanking")


def test_the_flanking_rules_by_hand(rb, kh):
    # D = 0.3 m lies between VN (0.2) and N (0.4): terms 3, 4;
    # phi_e = 12 deg between VVSP (10) and VSP (20): terms 10, 11
    mask = kh.flanking(np.array([[0.3, 12.0]]))[:, 0]
    got = {(int(a), int(b)) for a, b in rb.antecedents[mask]}
    assert got == {(3, 10), (3, 11), (4, 10), (4, 11)}
    # the universe's upper ends use the last cell
    mask = kh.flanking(np.array([[2.5, 180.0]]))[:, 0]
    assert {(int(a), int(b)) for a, b in rb.antecedents[mask]} == {
        (7, 15), (7, 16), (8, 15), (8, 16)}


def test_weights_are_inverse_distances_over_the_cell(rb, kh):
    X = np.array([[0.3, 12.0], [1.0, -47.0], [0.07, 3.0]])
    w = kh.weights(X)
    delta = kh.rule_distances(X, exact=True)       # the definition
    mask = kh.flanking(X).T
    want = np.where(mask, 1.0 / delta, 0.0)
    want /= want.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(w, want, rtol=1e-12, atol=1e-15)
    assert ((w > 0).sum(axis=1) == 4).all()


def test_the_three_paths_and_the_weighted_consequents_agree(rb, kh):
    X = np.array([[0.3, 12.0], [1.0, -47.0], [0.07, 3.0], [2.4, 179.0]])
    w = kh.weights(X)
    pb = w @ rb.consequent_values()                     # (N, 2)
    pr = w @ gmir(rb.consequent_reliability_triangles())
    want = pb * pr
    np.testing.assert_allclose(kh(X), want, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(kh.evaluate_rows(X), want, rtol=1e-12,
                               atol=1e-14)
    for x, y in zip(X, want):
        np.testing.assert_allclose(kh.evaluate_one(x), y, rtol=1e-12,
                                   atol=1e-14)


def test_on_a_core_the_rule_itself(rb, kh):
    # D = N (0.4 m), phi_e = VVSP (10 deg)
    i = int(np.flatnonzero((rb.antecedents == (4, 10)).all(axis=1))[0])
    y = kh(np.array([[0.4, 10.0]]))[0]
    rel = gmir(rb.consequent_reliability_triangles()[i])
    np.testing.assert_allclose(y, rb.consequent_values()[i] * rel,
                               rtol=1e-12)


def test_the_map_jumps_where_the_cell_changes(kh):
    """The flanking cell changes at a core, so the map is discontinuous
    there (documented; the all-rule map is continuous)."""
    eps = 1e-6
    below = kh(np.array([[0.5, 10.0 - eps]]))[0, 1]
    above = kh(np.array([[0.5, 10.0 + eps]]))[0, 1]
    assert abs(above - below) > 0.1            # rad/s
    full = ZFLInference(kh.rule_base, p=1)
    assert abs(full(np.array([[0.5, 10.0 + eps]]))[0, 1]
               - full(np.array([[0.5, 10.0 - eps]]))[0, 1]) < 1e-4


def test_the_option_through_the_controller_and_the_batch():
    fm = zfl.fuzzy_map("zfl", interpolation="kh")
    assert fm.params["p"] == 1.0 and fm.params["interpolation"] == "kh"
    assert zfl.fuzzy_map("zfl", interpolation="kh", p=4).params["p"] == 4.0
    res = zfl.run_batch("zfl", "line", seeds=[0, 1], noise="low",
                        options={"interpolation": "kh"})
    for i, seed in enumerate((0, 1)):
        one = zfl.run("zfl", "line", noise="low", seed=seed,
                      interpolation="kh")
        assert res.metrics["IAE_D"].iloc[i] == pytest.approx(
            one.metrics["IAE_D"], rel=1e-12)


def test_bad_interpolation_is_a_clear_error():
    with pytest.raises(ValueError, match="interpolation"):
        zfl.fuzzy_map("zfl", interpolation="linear")
    with pytest.raises(ValueError, match="Z-FL option"):
        zfl.fuzzy_map("fl1", interpolation="kh")
    with pytest.raises(ValueError, match="rules must be one of"):
        ZFLInference(load_rule_base(scales={"omega_max": 6.0}), rules="near")
