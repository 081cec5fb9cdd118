"""Z-FL inference (method spec section 3) against the spec's own oracles.

Oracles 1-4 of spec section 3.9, each against values worked by hand or
written from the spec, not from the package: exact match at every rule core
(P(U) times the Table 1 value, one-hot weights, named values), |u - k|
distances in interior cells and the shoulder distance, vertex averaging of
the consequents = alpha-cut averaging, and the nearest-rule limit for large
p with P(U) = 1; also the tabulated per-input distances and the alpha-cut
distance against their definition.  The hand reference is
``tests/_zfl_reference.py``.
"""
import math

import numpy as np
import pytest

from zfl_analysis.fuzzy import ZFLInference, load_rule_base
from zfl_analysis.fuzzy.zfl import alpha_cut_distance
from zfl_analysis.maps import fuzzy_map

from _rulefiles import (D_CORES, D_TERMS, PHI_CORES, PHI_TERMS, edited,
                        spec_cell, table_values)
from _zfl_reference import (ALPHAS, P_U, TRI_A, TRI_U, V_TRI, W6, W_TRI,
                            hand_distance, hand_index, hand_spreads,
                            hand_terms, rule_index)
from _zfl_reference import rb_fixture  # noqa: F401  (fixture "rb")


# ========================================================= oracle 1: cores
def test_p_of_usually_is_085():
    assert P_U == pytest.approx(0.85, abs=1e-15)


@pytest.mark.parametrize("p", [1, 2, 4])
def test_every_rule_core_gives_pu_times_table_value(p, rb):
    G = table_values()
    engine = ZFLInference(rb, p=p)
    fmap = fuzzy_map("zfl", p=p)
    X_deg = np.array([(d, c) for c in PHI_CORES for d in D_CORES], float)
    want = np.array([P_U * G[a, b] for a in range(17) for b in range(9)])
    # engine, rule-base units (degrees)
    np.testing.assert_allclose(engine(X_deg), want, rtol=0, atol=1e-14)
    # map, signal units (radians): on its universe, and as a signal through
    # both paths, where -180 deg is +180 deg (wrapped) and that rule answers
    X = np.column_stack([X_deg[:, 0], np.radians(X_deg[:, 1])])
    np.testing.assert_allclose(fmap.on_universe(X), want, rtol=0, atol=1e-14)
    behind = X_deg[:, 1] == -180.0
    want[behind] = want[X_deg[:, 1] == 180.0]
    np.testing.assert_allclose(fmap(X), want, rtol=0, atol=1e-14)
    one = np.array([fmap.evaluate(d, ph) for d, ph in X])
    np.testing.assert_allclose(one, want, rtol=0, atol=1e-14)


def test_core_weights_are_one_hot(rb):
    engine = ZFLInference(rb, p=4)
    idx = rule_index(rb)
    X = np.array([(D_CORES[b], PHI_CORES[a]) for a in range(17)
                  for b in range(9)], float)
    W = engine.weights(X)
    for n, (a, b) in enumerate((a, b) for a in range(17) for b in range(9)):
        want = np.zeros(153)
        want[idx[a, b]] = 1.0
        np.testing.assert_array_equal(W[n], want)


def test_named_hand_values_at_cores():
    m = fuzzy_map("zfl")
    assert m.evaluate(0.0, 0.0) == pytest.approx((0.0, 0.0), abs=1e-15)
    assert m.evaluate(0.05, 0.0) == pytest.approx((0.2125, 0.0), abs=1e-15)
    assert m.evaluate(1.2, 0.0) == pytest.approx((0.425, 0.0), abs=1e-15)
    assert m.evaluate(1.2, math.radians(-10)) == pytest.approx(
        (0.0, -2.55), abs=1e-14)
    assert m.evaluate(0.4, math.radians(90)) == pytest.approx(
        (0.0, 5.1), abs=1e-14)
    r = fuzzy_map("zfl", omega_max="rpm")
    assert r.evaluate(0.4, math.radians(-135)) == pytest.approx(
        (0.0, -0.85 * 0.6 * math.pi / 3), abs=1e-14)


# ============================================ oracle 2: interior distances
def test_interior_cell_distance_is_index_offset(rb):
    """Cells whose two flanking terms are interior, interior terms k:
    d = |u - k| (translation of equal shapes), u computed here by hand."""
    engine = ZFLInference(rb)
    rng = np.random.default_rng(7)
    D = rng.uniform(D_CORES[1], D_CORES[7], 300)           # cells 1..6
    phi = rng.uniform(PHI_CORES[1], PHI_CORES[15], 300)    # cells 1..14
    X = np.column_stack([D, phi])
    u_d = np.array([hand_index(x, D_CORES)[0] for x in D])
    u_p = np.array([hand_index(x, PHI_CORES)[0] for x in phi])
    for exact in (False, True):
        dd, dp = engine.input_distances(X, exact=exact)
        for k in range(1, 8):
            np.testing.assert_allclose(dd[:, k], np.abs(u_d - k), atol=1e-12)
        for k in range(1, 16):
            np.testing.assert_allclose(dp[:, k], np.abs(u_p - k), atol=1e-12)
    np.testing.assert_allclose(engine.index_coordinates(X),
                               np.column_stack([u_d, u_p]), atol=1e-12)


def test_shoulder_distance_hand_value(rb):
    """A* = (u-1, u, u+1) for u >= 1 against the shoulder (0, 0, 1):
    mean_a (|u - 1 + a| + u) / 2 = u - 1/4 (worked by hand)."""
    engine = ZFLInference(rb)
    D = np.array([0.1, 0.3, 0.8, 1.5])        # u = 2, 3.5, 5, 6.5
    X = np.column_stack([D, np.zeros_like(D)])
    dd, _ = engine.input_distances(X)
    np.testing.assert_allclose(dd[:, 0], [1.75, 3.25, 4.75, 6.25], atol=1e-12)


# ================================= table-based distances vs the definition
def test_tabulated_distances_equal_definition(rb):
    engine = ZFLInference(rb)
    rng = np.random.default_rng(11)
    for tab, cores in zip(engine._inputs, (D_CORES, PHI_CORES)):
        n = len(cores)
        u = np.concatenate([rng.uniform(0, n - 1, 2000),
                            np.arange(n, dtype=float),
                            tab.grid, np.array([1e-15, n - 1 - 1e-15])])
        # the observation triangle and the terms, built here from the spec
        left, right = hand_spreads(n)
        k = np.minimum(np.floor(u).astype(int), n - 2)
        s = u - k
        lo = u - ((1 - s) * np.take(left, k) + s * np.take(left, k + 1))
        hi = u + ((1 - s) * np.take(right, k) + s * np.take(right, k + 1))
        obs = np.stack([lo, u, hi], axis=1)
        terms = np.array(hand_terms(n))
        want = alpha_cut_distance(obs[:, None, :], terms[None], ALPHAS)
        np.testing.assert_allclose(tab.distances(u), want, rtol=0, atol=1e-12)
        one = np.array([tab.distances_one(float(x)) for x in u[:300]])
        np.testing.assert_allclose(one, want[:300], rtol=0, atol=1e-12)
        # the same tables over the input's own axis (what inference uses):
        # u back to x with the spec's cores, by hand
        c = np.asarray(cores, dtype=float)
        x = c[k] + s * (c[k + 1] - c[k])
        np.testing.assert_allclose(tab.distances_of_inputs(x).T, want,
                                   rtol=0, atol=1e-12)
        one_x = np.array([tab.distances_of_input(float(v)) for v in x[:300]])
        np.testing.assert_allclose(one_x, want[:300], rtol=0, atol=1e-12)
        # inputs beyond the universe saturate at the end terms
        np.testing.assert_allclose(
            tab.distances_of_inputs(np.array([c[0] - 5.0, c[-1] + 5.0])).T,
            alpha_cut_distance(np.array([[0, 0, 1], [n - 2, n - 1, n - 1]],
                                        dtype=float)[:, None, :],
                               terms[None], ALPHAS), rtol=0, atol=1e-12)


def test_alpha_cut_distance_matches_hand_formula():
    rng = np.random.default_rng(12)
    for _ in range(200):
        a = np.sort(rng.uniform(-5, 5, 3))
        b = np.sort(rng.uniform(-5, 5, 3))
        assert float(alpha_cut_distance(a, b)) == pytest.approx(
            hand_distance(a, b), abs=1e-12)
    # translation by t: distance |t|
    assert float(alpha_cut_distance([0, 1, 2], [3, 4, 5])) == pytest.approx(3)
    assert float(alpha_cut_distance([0, 1, 2], [0, 1, 2])) == 0.0
    # U vs A by hand: |dL| = 0.2 - 0.05 a, |dU| = 0.15 a, so the mean over
    # the levels (mean a = 1/2) of (0.2 + 0.1 a) / 2 is 0.125
    assert float(alpha_cut_distance(TRI_U, TRI_A)) == pytest.approx(
        0.125, abs=1e-15)


# ======================================= oracle 3: vertex = alpha averaging
def test_vertex_averaging_equals_alpha_cut_averaging(rb):
    engine = ZFLInference(rb, p=4)
    rng = np.random.default_rng(13)
    X = np.column_stack([rng.uniform(0, 2.5, 40), rng.uniform(-180, 180, 40)])
    B, R = engine.consequent(X)
    W = engine.weights(X)
    idx = rule_index(rb)
    # consequent triangles of every rule, from the spec
    Bi = np.empty((153, 2, 3))
    for a in range(17):
        for b in range(9):
            v, w = spec_cell(PHI_TERMS[a], D_TERMS[b])
            Bi[idx[a, b], 0] = V_TRI[v]
            Bi[idx[a, b], 1] = np.array(W_TRI[w]) * W6
    for al in ALPHAS:
        lo_i = Bi[..., 0] + al * (Bi[..., 1] - Bi[..., 0])     # (153, 2)
        up_i = Bi[..., 2] - al * (Bi[..., 2] - Bi[..., 1])
        lo_star = B[..., 0] + al * (B[..., 1] - B[..., 0])     # (N, 2)
        up_star = B[..., 2] - al * (B[..., 2] - B[..., 1])
        np.testing.assert_allclose(lo_star, W @ lo_i, atol=1e-12)
        np.testing.assert_allclose(up_star, W @ up_i, atol=1e-12)
        # reliability: every rule U, so R* = U at every alpha
        np.testing.assert_allclose(R[..., 0] + al * (R[..., 1] - R[..., 0]),
                                   0.7 + al * 0.15, atol=1e-12)
    # and defuzzifying B*, R* gives the engine's output
    gm = lambda t: (t[..., 0] + 4 * t[..., 1] + t[..., 2]) / 6   # noqa: E731
    np.testing.assert_allclose(gm(B) * gm(R), engine(X), atol=1e-12)


# ======================================== oracle 4: nearest-rule limit
def test_pu_one_large_p_gives_nearest_rule(tmp_path):
    path = edited(tmp_path, [("U = [0.7, 0.85, 1.0]", "U = [1.0, 1.0, 1.0]")])
    rb1 = load_rule_base(path, scales={"omega_max": W6})
    # the largest p accepted (maps.P_MAX: beyond, the weights of an
    # observation near a rule overflow); with the Voronoi margin below the
    # other rules share at most ~4 * 2.5**-25 = 4e-10 of the weight
    p = 25
    engine = ZFLInference(rb1, p=p)
    fmap = fuzzy_map("zfl", p=p, rule_base=path)
    G = table_values()
    rng = np.random.default_rng(14)
    # inside cells with interior flanks the alpha-cut nearest rule is the
    # index-nearest rule (shoulder terms are at least 3/4 away there)
    D = rng.uniform(D_CORES[1], D_CORES[7], 3000)
    phi = rng.uniform(PHI_CORES[1], PHI_CORES[15], 3000)
    checked = 0
    for d, ph in zip(D, phi):
        ud, up = hand_index(d, D_CORES)[0], hand_index(ph, PHI_CORES)[0]
        dist = np.array([[math.hypot(up - a, ud - b) for b in range(9)]
                         for a in range(17)])
        order = np.sort(dist.ravel())
        if order[1] < 2.5 * order[0]:
            continue      # too close to a Voronoi edge for p = 25
        a, b = np.unravel_index(np.argmin(dist), dist.shape)
        got = fmap.evaluate(d, math.radians(ph))
        assert got == pytest.approx(tuple(G[a, b]), abs=1e-6), (d, ph)
        assert tuple(engine([[d, ph]])[0]) == pytest.approx(tuple(G[a, b]),
                                                            abs=1e-6)
        checked += 1
    assert checked > 300


def test_pu_one_exact_at_cores(tmp_path):
    path = edited(tmp_path, [("U = [0.7, 0.85, 1.0]", "U = [1.0, 1.0, 1.0]")])
    fmap = fuzzy_map("zfl", p=4, rule_base=path)
    G = table_values()
    for a in range(17):
        for b in range(9):
            got = fmap.evaluate(D_CORES[b], math.radians(PHI_CORES[a]))
            # -180 deg is +180 deg as a signal (wrapped): that rule answers
            want = G[16 if PHI_CORES[a] == -180.0 else a, b]
            assert got == pytest.approx(tuple(want), abs=1e-14)
