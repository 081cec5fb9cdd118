"""The type-1 zero-order Sugeno baseline (method spec section 4.1).

Oracles written here, independent of ``zfl_analysis.fuzzy.sugeno``:
- with the shipped Ruspini partitions the map is the bilinear interpolation
  of the Table 1 GMIR grid in index coordinates (grid from the spec, index
  coordinates computed by hand);
- the engine's fast bilinear path equals its general product-sum form
  (eqs. 7-8) on random points;
- a non-Ruspini rule base (edited copy with widened triangles) goes through
  the general path and matches a product-sum written here with eq. 5
  memberships.
"""
import dataclasses
import math

import numpy as np
import pytest

from zfl_analysis.fuzzy import RuleBaseError, SugenoInference, load_rule_base
from zfl_analysis.maps import fuzzy_map

from _rulefiles import D_CORES, PHI_CORES, edited, ruspini, table_values

W6 = 6.0
W_RPM = 6 * 2 * math.pi / 60


def index_coordinate(x, cores):
    x = min(max(x, cores[0]), cores[-1])
    k = max(i for i in range(len(cores) - 1) if cores[i] <= x)
    return k, (x - cores[k]) / (cores[k + 1] - cores[k])


def hand_bilinear(D, phi_deg, w_max=W6):
    G = table_values(w_max)
    b, s = index_coordinate(D, D_CORES)
    a, t = index_coordinate(phi_deg, PHI_CORES)
    return ((1 - t) * (1 - s) * G[a, b] + (1 - t) * s * G[a, b + 1]
            + t * (1 - s) * G[a + 1, b] + t * s * G[a + 1, b + 1])


def hand_mu(tri, x):
    """Eq. 5, with a flat (vertical) side counted as 1 at the core."""
    a1, a2, a3 = tri
    if x < a1 or x > a3:
        return 0.0
    if x <= a2:
        return 1.0 if a2 == a1 else (x - a1) / (a2 - a1)
    return 1.0 if a3 == a2 else (a3 - x) / (a3 - a2)


def hand_product_sum(D, phi_deg, d_tris, phi_tris, w_max=W6):
    D = min(max(D, D_CORES[0]), D_CORES[-1])
    phi_deg = min(max(phi_deg, PHI_CORES[0]), PHI_CORES[-1])
    G = table_values(w_max)
    num, den = np.zeros(2), 0.0
    for a in range(17):
        for b in range(9):
            f = hand_mu(d_tris[b], D) * hand_mu(phi_tris[a], phi_deg)
            num += f * G[a, b]
            den += f
    return num / den


def principal(phi):
    """phi (rad) in (-pi, pi] by the exact IEEE remainder: the map wraps
    angles, -pi being +pi (method.md §2)."""
    r = math.remainder(phi, 2 * math.pi)
    return math.pi if r == -math.pi else r


def random_points(rng, n):
    # D >= 0 (a negative distance is an error); phi_e inside (-pi, pi):
    # beyond, the map wraps it (tests/test_maps.py)
    D = rng.uniform(0.0, 2.8, n)
    phi = rng.uniform(-math.pi, math.pi, n)
    return np.column_stack([D, phi])


# ==================================================================== tests
@pytest.mark.parametrize("preset, w_max", [("rad_s", W6), ("rpm", W_RPM)])
def test_fl1_is_bilinear_interpolation_of_table1(preset, w_max):
    fmap = fuzzy_map("fl1", omega_max=preset)
    rng = np.random.default_rng(1)
    X = random_points(rng, 400)
    cores = np.array([(d, math.radians(c)) for c in PHI_CORES
                      for d in D_CORES])
    X = np.vstack([X, cores, [[0.0, -math.pi], [2.5, math.pi], [5.0, 9.0],
                              [3.0, -9.0]]])
    H = np.array([hand_bilinear(d, math.degrees(principal(ph)), w_max)
                  for d, ph in X])
    np.testing.assert_allclose(fmap(X), H, rtol=0, atol=1e-12)
    one = np.array([fmap.evaluate(d, ph) for d, ph in X])
    np.testing.assert_allclose(one, H, rtol=0, atol=1e-12)


def test_fl1_hand_values():
    m = fuzzy_map("fl1")
    # rule cores: the table value itself (reliabilities neglected)
    assert m.evaluate(0.8, 0.0) == pytest.approx((0.5, 0.0), abs=1e-14)
    assert m.evaluate(0.05, 0.0) == pytest.approx((0.25, 0.0), abs=1e-14)
    assert m.evaluate(0.8, math.radians(-5)) == pytest.approx((0.0, -3.0),
                                                              abs=1e-14)
    # halfway TVVN-VVN: (0.25 + 0.5) / 2
    assert m.evaluate(0.075, 0.0) == pytest.approx((0.375, 0.0), abs=1e-14)
    # halfway OFF-TVSP at D = 1: v = 0.25, omega = 1.5
    assert m.evaluate(1.0, math.radians(2.5)) == pytest.approx((0.25, 1.5),
                                                               abs=1e-12)
    # quarter way in both: D = 0.0125 (OFF-TVVN), phi = 1.25 deg (OFF-TVSP)
    v, w = m.evaluate(0.0125, math.radians(1.25))
    assert v == pytest.approx(0.75 * 0.25 * 0.25, abs=1e-12)
    assert w == pytest.approx(0.25 * 3.0, abs=1e-12)
    # beyond the D universe: clipped; phi_e is an angle: wrapped, so 50 rad
    # is 50 - 16 pi = -0.265 rad, and -pi (target behind) is +pi
    assert m.evaluate(100.0, 0.0) == pytest.approx((0.5, 0.0), abs=1e-14)
    assert m.evaluate(0.4, 50.0) == pytest.approx(
        m.evaluate(0.4, 50.0 - 16 * math.pi), abs=1e-12)
    assert m.evaluate(0.4, math.pi) == pytest.approx((0.0, 6.0), abs=1e-14)
    assert m.evaluate(0.4, -math.pi) == pytest.approx((0.0, 6.0), abs=1e-14)


def test_fast_path_equals_general_product_sum():
    rb = load_rule_base(scales={"omega_max": W6})
    eng = SugenoInference(rb)
    assert eng.bilinear
    rng = np.random.default_rng(2)
    X = np.column_stack([rng.uniform(-0.3, 2.8, 3000),
                         rng.uniform(-200, 200, 3000)])
    X = np.vstack([X, [(d, c) for c in PHI_CORES for d in D_CORES]])
    np.testing.assert_allclose(eng(X), eng.general(X), rtol=0, atol=1e-12)
    one = np.array([eng.evaluate_one(x) for x in X[:500]])
    np.testing.assert_allclose(one, eng.general(X[:500]), rtol=0, atol=1e-12)


def test_general_form_equals_hand_product_sum_on_shipped_file():
    rb = load_rule_base(scales={"omega_max": W6})
    eng = SugenoInference(rb)
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(-0.3, 2.8, 200),
                         rng.uniform(-200, 200, 200)])
    d_tris, p_tris = ruspini(D_CORES), ruspini(PHI_CORES)
    H = np.array([hand_product_sum(d, ph, d_tris, p_tris) for d, ph in X])
    np.testing.assert_allclose(eng.general(X), H, rtol=0, atol=1e-12)


def test_non_ruspini_rule_base_uses_general_path(tmp_path):
    path = edited(tmp_path, [
        ("VN   = [0.10, 0.20, 0.40]", "VN   = [0.05, 0.20, 0.80]"),
        ("SP   = [  20.0,   35.0,   60.0]", "SP   = [  10.0,   35.0,   90.0]"),
        ("TVSN = [ -10.0,   -5.0,    0.0]", "TVSN = [ -12.0,   -5.0,    4.0]"),
    ])
    rb = load_rule_base(path, scales={"omega_max": W6})
    assert not rb.inputs[0].is_ruspini() and not rb.inputs[1].is_ruspini()
    eng = SugenoInference(rb)
    assert not eng.bilinear
    d_tris, p_tris = ruspini(D_CORES), ruspini(PHI_CORES)
    d_tris[3] = [0.05, 0.20, 0.80]
    p_tris[12] = [10.0, 35.0, 90.0]
    p_tris[7] = [-12.0, -5.0, 4.0]
    rng = np.random.default_rng(4)
    X = np.column_stack([rng.uniform(-0.3, 2.8, 300),
                         rng.uniform(-200, 200, 300)])
    X = np.vstack([X, rng.uniform([0.0, -15], [0.9, 95], (300, 2))])
    H = np.array([hand_product_sum(d, ph, d_tris, p_tris) for d, ph in X])
    np.testing.assert_allclose(eng(X), H, rtol=0, atol=1e-12)
    one = np.array([eng.evaluate_one(x) for x in X[:100]])
    np.testing.assert_allclose(one, H[:100], rtol=0, atol=1e-12)
    # it differs from the bilinear map where the widened terms overlap
    B = np.array([hand_bilinear(d, ph) for d, ph in X])
    assert np.abs(H - B).max() > 1e-3
    # and through the public map, in signal units, on its universe (phi_e
    # clipped like the hand version, not wrapped), where D >= 0
    fmap = fuzzy_map("fl1", rule_base=path)
    ok = X[:, 0] >= 0.0
    Xr = np.column_stack([X[ok, 0], np.radians(X[ok, 1])])
    np.testing.assert_allclose(fmap.on_universe(Xr), H[ok], rtol=0,
                               atol=1e-12)


def test_gap_in_antecedents_raises(tmp_path):
    # A rule file with the gap is refused when it is loaded ...
    path = edited(tmp_path, [
        ("VVN  = [0.05, 0.10, 0.20]", "VVN  = [0.05, 0.10, 0.12]"),
        ("VN   = [0.10, 0.20, 0.40]", "VN   = [0.18, 0.20, 0.40]"),
    ])
    with pytest.raises(RuleBaseError, match="no rule would fire"):
        load_rule_base(path, scales={"omega_max": W6})
    # ... and the engine still refuses an observation no rule covers in a
    # rule base built in code (which no loader checked)
    rb = load_rule_base(scales={"omega_max": W6})
    d_var = rb.inputs[0]
    tri = np.array(d_var.triangles, dtype=float)
    names = list(d_var.term_names)
    tri[names.index("VVN")] = (0.05, 0.10, 0.12)
    tri[names.index("VN")] = (0.18, 0.20, 0.40)
    gapped = dataclasses.replace(
        rb, inputs=(dataclasses.replace(d_var, triangles=tri),) + rb.inputs[1:])
    eng = SugenoInference(gapped)
    with pytest.raises(ValueError, match="no rule"):
        eng(np.array([[0.15, 0.0]]))
    assert eng(np.array([[0.11, 0.0]])).shape == (1, 2)


def test_custom_consequents_and_shape_check():
    rb = load_rule_base(scales={"omega_max": W6})
    C = np.zeros((153, 2))
    C[:, 0] = np.arange(153)
    eng = SugenoInference(rb, consequents=C)
    # at each rule's core the rule's own consequent
    X = np.array([[D_CORES[b], PHI_CORES[a]]
                  for b, a in rb.antecedents], float)
    np.testing.assert_allclose(eng(X)[:, 0], np.arange(153), atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        SugenoInference(rb, consequents=np.zeros((152, 2)))


@pytest.mark.parametrize("preset, w_max", [("rad_s", W6), ("rpm", W_RPM)])
def test_fl1_bounds(preset, w_max):
    fmap = fuzzy_map("fl1", omega_max=preset)
    rng = np.random.default_rng(5)
    Y = fmap(random_points(rng, 5000))
    assert np.all((Y[:, 0] >= 0) & (Y[:, 0] <= 0.5))
    assert np.all(np.abs(Y[:, 1]) <= w_max)
    # the extremes are reached (no reliability scaling in type-1)
    assert fmap.evaluate(2.5, 0.0)[0] == pytest.approx(0.5, abs=1e-14)
    assert fmap.evaluate(0.3, math.pi)[1] == pytest.approx(w_max, abs=1e-14)
    # -w_max at the left edge of the universe; as a signal -pi is +pi
    assert fmap.on_universe([[0.3, -math.pi]])[0, 1] == pytest.approx(
        -w_max, abs=1e-14)
    assert fmap.evaluate(0.3, -math.pi)[1] == pytest.approx(w_max, abs=1e-14)
