"""Z-FL inference (method spec section 3) against oracles independent of it.

- The five oracles of spec section 3.9: exact match at every rule core,
  |u - k| distances in interior cells, vertex averaging = alpha-cut
  averaging, the nearest-rule limit, bounds and non-finite refusals.
- The tabulated per-input distances against the definition.
- A straightforward hand implementation of the whole algorithm (index
  coordinates, A* spread interpolation, 11 alpha-levels, Euclidean
  combination, f = delta**-p with the exact-match rule, normalisation,
  P(B*) P(R*)) written below from the spec with loops and NumPy; it uses
  nothing from the package. Table 1 and the membership functions are
  written here and in ``tests/_rulefiles.py`` from spec sections 1.2 and 2.
"""
import math

import numpy as np
import pytest

from zfl_analysis.fuzzy import ALPHA_LEVELS, ZFLInference, load_rule_base
from zfl_analysis.fuzzy.zfl import EXACT_MATCH_TOL, alpha_cut_distance
from zfl_analysis.maps import fuzzy_map

from _rulefiles import (D_CORES, D_TERMS, PHI_CORES, PHI_TERMS, edited,
                        shipped_text, spec_cell, table_values, write)

W6 = 6.0
ALPHAS = [i / 10 for i in range(11)]
P_U = (0.7 + 4 * 0.85 + 1.0) / 6            # 0.85
TRI_U = (0.7, 0.85, 1.0)
TRI_A = (0.9, 1.0, 1.0)
TRI_ONE = (1.0, 1.0, 1.0)

# ------------------------------------------------- spec Table 1 (§1.2, §2)
V_TRI = {"O": (-0.125, 0, 0.125), "SL": (0.125, 0.25, 0.375),
         "F": (0.375, 0.5, 0.625)}
W_TRI = {"N": (-1.25, -1, -0.75), "SN": (-0.75, -0.5, -0.25),
         "O": (-0.25, 0, 0.25), "SP": (0.25, 0.5, 0.75), "P": (0.75, 1, 1.25)}


# -------------------------------------------------------- hand reference
def hand_index(x, cores):
    """Spec §3.1: clip, cell k, position s; returns (u, k, s)."""
    n = len(cores)
    x = min(max(x, cores[0]), cores[-1])
    k = 0
    for i in range(n):
        if cores[i] <= x:
            k = i
    k = min(max(k, 0), n - 2)
    s = (x - cores[k]) / (cores[k + 1] - cores[k])
    return k + s, k, s


def hand_spreads(n, tris=None, cores=None):
    """Left/right spreads of the terms in index coordinates: 1 for interior
    sides, 0 for a shoulder's outer side (Ruspini); for other triangles
    (vertices inside the universe) the index coordinates of their feet."""
    if tris is None:
        left = [0.0] + [1.0] * (n - 1)
        right = [1.0] * (n - 1) + [0.0]
        return left, right
    left = [k - hand_index(t[0], cores)[0] for k, t in enumerate(tris)]
    right = [hand_index(t[2], cores)[0] - k for k, t in enumerate(tris)]
    return left, right


def hand_observation(x, cores, tris=None):
    """Spec §3.2: A* = (u - l, u, u + r) with interpolated spreads."""
    u, k, s = hand_index(x, cores)
    left, right = hand_spreads(len(cores), tris, cores)
    l_ = (1 - s) * left[k] + s * left[k + 1]
    r_ = (1 - s) * right[k] + s * right[k + 1]
    return (u - l_, u, u + r_)


def hand_terms(n, tris=None, cores=None):
    left, right = hand_spreads(n, tris, cores)
    return [(k - left[k], float(k), k + right[k]) for k in range(n)]


def hand_distance(a, b):
    """Spec §3.3: mean over the 11 levels of (|dL| + |dU|) / 2."""
    total = 0.0
    for al in ALPHAS:
        la, ua = a[0] + al * (a[1] - a[0]), a[2] - al * (a[2] - a[1])
        lb, ub = b[0] + al * (b[1] - b[0]), b[2] - al * (b[2] - b[1])
        total += 0.5 * (abs(la - lb) + abs(ua - ub))
    return total / len(ALPHAS)


def hand_zfl(D, phi_deg, p, w_max=W6, p_u=P_U, obs_rel=TRI_U,
             ante_rel=(TRI_U, TRI_U), G=None, cons_rel=None,
             return_weights=False, d_tris=None, phi_tris=None):
    """The whole of spec §3 for one observation (D [m], phi_e [deg]).

    ante_rel: the antecedent reliability triangles of D and phi_e terms;
    cons_rel: GMIR of each rule's consequent reliability, (17, 9, 2) (default
    p_u everywhere).
    """
    G = table_values(w_max) if G is None else G
    obs_d = hand_observation(D, D_CORES, d_tris)
    obs_p = hand_observation(phi_deg, PHI_CORES, phi_tris)
    dd = [hand_distance(obs_d, t) for t in hand_terms(9, d_tris, D_CORES)]
    dp = [hand_distance(obs_p, t)
          for t in hand_terms(17, phi_tris, PHI_CORES)]
    dr_d = hand_distance(obs_rel, ante_rel[0])
    dr_p = hand_distance(obs_rel, ante_rel[1])
    d_rel = math.sqrt(dr_d ** 2 + dr_p ** 2)
    delta = np.empty((17, 9))
    for a in range(17):
        for b in range(9):
            delta[a, b] = math.sqrt(dd[b] ** 2 + dp[a] ** 2) + d_rel
    if delta.min() <= 1e-12:
        f = (delta <= 1e-12).astype(float)
    else:
        f = delta ** (-float(p))
    f = f / f.sum()
    if return_weights:
        return f
    rel = np.full((17, 9, 2), p_u) if cons_rel is None else cons_rel
    pb = [(f * G[:, :, o]).sum() for o in range(2)]
    pr = [(f * rel[:, :, o]).sum() for o in range(2)]
    v = min(max(pb[0] * pr[0], 0.0), 0.5)
    w = min(max(pb[1] * pr[1], -w_max), w_max)
    return v, w


def random_points(rng, n):
    """(D [m], phi_e [rad]) over and a little beyond the universes."""
    D = rng.uniform(-0.1, 2.7, n)
    phi = rng.uniform(-math.pi - 0.2, math.pi + 0.2, n)
    near = rng.uniform(0, 0.3, n // 4), rng.uniform(-0.4, 0.4, n // 4)
    return np.column_stack([np.concatenate([D, near[0]]),
                            np.concatenate([phi, near[1]])])


def rule_index(rb):
    """(17, 9) array: rule number of (phi_e term a, D term b)."""
    idx = np.full((17, 9), -1)
    for i, (b, a) in enumerate(rb.antecedents):
        assert rb.inputs[0].term_names[b] == D_TERMS[b]
        assert rb.inputs[1].term_names[a] == PHI_TERMS[a]
        idx[a, b] = i
    assert np.all(idx >= 0)
    return idx


@pytest.fixture(scope="module")
def rb():
    return load_rule_base(scales={"omega_max": W6})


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
    # map, signal units (radians) through both paths
    X = np.column_stack([X_deg[:, 0], np.radians(X_deg[:, 1])])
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
    p = 60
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
        if order[1] < 1.5 * order[0]:
            continue      # too close to a Voronoi edge for p = 60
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
            assert got == pytest.approx(tuple(G[a, b]), abs=1e-14)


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


# ===================================== the hand implementation, end to end
@pytest.mark.parametrize("p", [1, 2, 4])
def test_map_equals_hand_implementation(p):
    fmap = fuzzy_map("zfl", p=p)
    rng = np.random.default_rng(100 + p)
    X = random_points(rng, 240)
    # a few special points: cores, cell edges, universe ends and beyond
    extra = np.array([[0.0, 0.0], [2.5, math.pi], [3.0, -4.0], [0.6, 0.0],
                      [0.075, math.radians(2.5)], [-1.0, math.radians(-7.5)],
                      [0.4, math.radians(1e-9)], [1e-13, 0.0]])
    X = np.vstack([X, extra])
    Y = fmap(X)
    H = np.array([hand_zfl(d, math.degrees(ph), p) for d, ph in X])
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
    Xr = np.column_stack([X[:, 0], np.radians(X[:, 1])])
    np.testing.assert_allclose(fmap(Xr), H, rtol=0, atol=1e-10)
    # exact match still holds at the cores
    G = table_values()
    for a in range(0, 17, 2):
        for b in range(9):
            assert fmap.evaluate(D_CORES[b], math.radians(PHI_CORES[a])) == \
                pytest.approx(tuple(P_U * G[a, b]), abs=1e-14)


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
