"""Z-FL inference (method spec section 3) against a hand implementation.

The map, the engine and its rule weights, end to end, against the
straightforward implementation of the whole of spec section 3 in
``tests/_zfl_reference.py`` (which uses nothing from the package): for
p = 1, 2, 4 at random points, cores, cell edges and beyond the universes;
with reliability distances (antecedent and observation reliability A);
with rules listed in a shuffled order (the engine's general path); with
edited consequent reliabilities; and with non-Ruspini antecedent triangles
whose per-input distances have kinks inside the cells.
"""
import math

import numpy as np
import pytest

from zfl_analysis.fuzzy import ZFLInference, load_rule_base
from zfl_analysis.maps import fuzzy_map

from _rulefiles import (D_CORES, PHI_CORES, edited, shipped_text, table_values,
                        write)
from _zfl_reference import (P_U, TRI_A, TRI_U, W6, hand_distance,
                            hand_observation, hand_terms, hand_zfl,
                            random_points, rule_index)
from _zfl_reference import rb_fixture  # noqa: F401  (fixture "rb")


# ===================================== the hand implementation, end to end
@pytest.mark.parametrize("p", [1, 2, 4])
def test_map_equals_hand_implementation(p):
    fmap = fuzzy_map("zfl", p=p)
    rng = np.random.default_rng(100 + p)
    X = random_points(rng, 240)
    # a few special points: cores, cell edges, universe ends and beyond
    # (phi_e -4 rad wraps to 2 pi - 4 rad, method.md §2)
    extra = np.array([[0.0, 0.0], [2.5, math.pi], [3.0, -4.0], [0.6, 0.0],
                      [0.075, math.radians(2.5)], [0.0, math.radians(-7.5)],
                      [0.4, math.radians(1e-9)], [1e-13, 0.0]])
    X = np.vstack([X, extra])
    Y = fmap(X)
    H = np.array([hand_zfl(d, math.degrees(math.remainder(ph, 2 * math.pi)),
                           p) for d, ph in X])
    np.testing.assert_allclose(Y, H, rtol=0, atol=1e-10)


def test_weights_equal_hand_weights(rb):
    engine = ZFLInference(rb, p=2)
    idx = rule_index(rb)
    rng = np.random.default_rng(16)
    X = np.column_stack([rng.uniform(0, 2.5, 30), rng.uniform(-180, 180, 30)])
    W = engine.weights(X)
    for n, (d, ph) in enumerate(X):
        f = hand_zfl(d, ph, 2, return_weights=True)
        np.testing.assert_allclose(W[n, idx.ravel()], f.ravel(), atol=1e-12)


def test_hand_implementation_with_reliability_distances(tmp_path):
    """Antecedent reliability A for D and observation reliability A: the
    reliability distance enters every rule (no exact match any more)."""
    old = 'reliability = "U"       # antecedent reliability of every D term'
    path = edited(tmp_path, [(old, old.replace('"U"', '"A"'))])
    rng = np.random.default_rng(17)
    X = random_points(rng, 80)
    X = np.vstack([X, [[0.4, 0.0], [0.05, math.radians(5)]]])   # cores too
    for obs, obs_tri, ante in (("U", TRI_U, (TRI_A, TRI_U)),
                               ("A", TRI_A, (TRI_A, TRI_U))):
        fmap = fuzzy_map("zfl", p=4, rule_base=path,
                         observation_reliability=obs)
        H = np.array([hand_zfl(d, math.degrees(ph), 4, obs_rel=obs_tri,
                               ante_rel=ante) for d, ph in X])
        np.testing.assert_allclose(fmap(X), H, rtol=0, atol=1e-10)
    # shipped file, observation reliability A: both inputs at distance d(A, U)
    fmap = fuzzy_map("zfl", p=4, observation_reliability="A")
    H = np.array([hand_zfl(d, math.degrees(ph), 4, obs_rel=TRI_A)
                  for d, ph in X])
    np.testing.assert_allclose(fmap(X), H, rtol=0, atol=1e-10)
    # at a core the rule is no longer an exact match: v < P(U) * 0.5
    assert fmap.evaluate(0.8, 0.0)[0] < 0.85 * 0.5 - 1e-4
    w = fmap.engine.weights(np.array([[0.8, 0.0]]))
    assert w.max() < 1.0 and (w > 0).all()


def test_weights_with_reliability_distance_equal_hand_weights(rb):
    engine = ZFLInference(rb, p=4, observation_reliability="A")
    idx = rule_index(rb)
    rng = np.random.default_rng(21)
    X = np.column_stack([rng.uniform(0, 2.5, 30), rng.uniform(-180, 180, 30)])
    X = np.vstack([X, [[0.4, 0.0], [0.05, 5.0]]])
    W = engine.weights(X)
    for n, (d, ph) in enumerate(X):
        f = hand_zfl(d, ph, 4, obs_rel=TRI_A, return_weights=True)
        np.testing.assert_allclose(W[n, idx.ravel()], f.ravel(), atol=1e-12)
    # rule distances: every rule carries sqrt(2) * d(A, U) = sqrt(2) / 8
    delta = engine.rule_distances(X)
    assert delta.min() >= math.sqrt(2) * 0.125 - 1e-12


@pytest.mark.parametrize("obs", ["U", "A"])
def test_rule_order_does_not_matter(rb, obs):
    """Rules listed in a shuffled order (no grid: the engine's general
    path) give the hand implementation's map too."""
    from zfl_analysis.fuzzy import RuleBase
    perm = np.random.default_rng(22).permutation(rb.n_rules)
    shuffled = RuleBase(
        rb.inputs, rb.outputs, rb.antecedents[perm], rb.consequents[perm],
        rb.reliability, rb.antecedent_reliability[perm],
        rb.consequent_reliability[perm], source="shuffled")
    assert shuffled.grid_order() is None
    engine = ZFLInference(shuffled, p=4, observation_reliability=obs)
    rng = np.random.default_rng(23)
    X = np.column_stack([rng.uniform(-0.1, 2.6, 100),
                         rng.uniform(-190, 190, 100)])
    X = np.vstack([X, [(d, c) for c in PHI_CORES[::4] for d in D_CORES[::3]]])
    obs_tri = TRI_U if obs == "U" else TRI_A
    H = np.array([hand_zfl(d, ph, 4, obs_rel=obs_tri) for d, ph in X])
    np.testing.assert_allclose(engine(X), H, rtol=0, atol=1e-10)
    one = np.array([engine.evaluate_one(list(x)) for x in X])
    np.testing.assert_allclose(one, H, rtol=0, atol=1e-10)


def test_hand_implementation_with_edited_consequent_reliability(tmp_path):
    old = "OFF   |  O,O   SL,O  F,O   F,O   F,O"
    new = "OFF   |  O,O   SL,O  F:S,O F,O   F:A,O:S"
    path = edited(tmp_path, [(old, new)])
    rel = np.full((17, 9, 2), P_U)
    rel[8, 2, 0] = 0.5                       # VVN: v reliability S
    rel[8, 4] = (5.9 / 6, 0.5)               # N: v A, omega S
    rng = np.random.default_rng(18)
    X = np.vstack([random_points(rng, 80),
                   [[0.1, 0.0], [0.4, 0.0], [0.3, 0.01]]])
    fmap = fuzzy_map("zfl", p=4, rule_base=path)
    H = np.array([hand_zfl(d, math.degrees(ph), 4, cons_rel=rel)
                  for d, ph in X])
    np.testing.assert_allclose(fmap(X), H, rtol=0, atol=1e-10)


def test_hand_implementation_non_ruspini(tmp_path):
    """Widened / narrowed antecedent triangles: A*'s spreads are no longer
    all 1 and the per-input distance has kinks inside the cells."""
    text = shipped_text()
    d_tris = [[D_CORES[max(k - 1, 0)], D_CORES[k], D_CORES[min(k + 1, 8)]]
              for k in range(9)]
    phi_tris = [[PHI_CORES[max(k - 1, 0)], PHI_CORES[k],
                 PHI_CORES[min(k + 1, 16)]] for k in range(17)]
    for old, new, tris, k, tri in (
            # VN's feet reach past VVN's left foot and F's right foot: the
            # alpha-cut ends are no longer in term order, so the distance
            # has kinks inside cells, not only at the cores
            ("VN   = [0.10, 0.20, 0.40]", "VN   = [0.01, 0.20, 1.00]",
             d_tris, 3, [0.01, 0.20, 1.00]),
            ("F    = [0.40, 0.80, 1.20]", "F    = [0.60, 0.80, 1.00]",
             d_tris, 5, [0.60, 0.80, 1.00]),
            ("TVF  = [1.80, 2.50, 2.50]", "TVF  = [1.50, 2.50, 2.50]",
             d_tris, 8, [1.50, 2.50, 2.50]),
            ("SP   = [  20.0,   35.0,   60.0]",
             "SP   = [   7.0,   35.0,  150.0]", phi_tris, 12, [7, 35, 150]),
            ("TVSN = [ -10.0,   -5.0,    0.0]",
             "TVSN = [  -7.0,   -5.0,    4.0]", phi_tris, 7, [-7, -5, 4])):
        assert text.count(old) == 1
        text = text.replace(old, new)
        tris[k] = tri
    path = write(tmp_path, text, "wide.toml")
    rb_w = load_rule_base(path, scales={"omega_max": W6})
    assert not rb_w.inputs[0].is_ruspini()
    engine = ZFLInference(rb_w, p=4)
    for tab in engine._inputs:          # kinks strictly inside some cell
        assert np.any(np.abs(tab.grid - np.round(tab.grid)) > 1e-6)
    rng = np.random.default_rng(24)
    X = np.column_stack([rng.uniform(-0.1, 2.6, 200),
                         rng.uniform(-190, 190, 200)])
    X = np.vstack([X, rng.uniform([0.0, -12.0], [1.6, 95.0], (200, 2))])
    # per-input distances: table vs definition vs hand
    for exact in (False, True):
        dd, dp = engine.input_distances(X, exact=exact)
        for n, (d, ph) in enumerate(X[:120]):
            od = hand_observation(d, D_CORES, d_tris)
            op = hand_observation(ph, PHI_CORES, phi_tris)
            np.testing.assert_allclose(
                dd[n], [hand_distance(od, t)
                        for t in hand_terms(9, d_tris, D_CORES)], atol=1e-12)
            np.testing.assert_allclose(
                dp[n], [hand_distance(op, t)
                        for t in hand_terms(17, phi_tris, PHI_CORES)],
                atol=1e-12)
    H = np.array([hand_zfl(d, ph, 4, d_tris=d_tris, phi_tris=phi_tris)
                  for d, ph in X])
    np.testing.assert_allclose(engine(X), H, rtol=0, atol=1e-10)
    fmap = fuzzy_map("zfl", p=4, rule_base=path)
    # through the public map on its universe (phi_e clipped like the hand
    # version, not wrapped), where D >= 0
    ok = X[:, 0] >= 0.0
    Xr = np.column_stack([X[ok, 0], np.radians(X[ok, 1])])
    np.testing.assert_allclose(fmap.on_universe(Xr), H[ok], rtol=0,
                               atol=1e-10)
    # exact match still holds at the cores
    G = table_values()
    for a in range(0, 17, 2):
        for b in range(9):
            # -180 deg is +180 deg as a signal (wrapped): that rule answers
            want = G[16 if PHI_CORES[a] == -180.0 else a, b]
            assert fmap.evaluate(D_CORES[b], math.radians(PHI_CORES[a])) == \
                pytest.approx(tuple(P_U * want), abs=1e-14)
