"""Triangular fuzzy numbers: membership (eq. 5), alpha-cuts, GMIR (eqs. 16-17).

Oracles are independent of ``zfl_analysis.fuzzy.sets``:
- GMIR against numerical quadrature of eq. 16 (scipy.integrate.quad) for
  triangles of several heights w (method spec section 3.7: the value does not
  depend on w);
- membership grades worked out by hand from eq. 5, including shoulders
  (a1 == a2 or a2 == a3) and singletons (b, b, b);
- alpha-cut ends at alpha = 0 (the support [a1, a3]) and alpha = 1 (the
  core a2), and the affine formula in between, written out here.
"""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import quad

from zfl_analysis.fuzzy import (ALPHA_LEVELS, ZNumber, alpha_cuts,
                                check_triangles, gmir, membership)


def _random_triangles(rng, n):
    a1 = rng.uniform(-10, 10, n)
    a2 = a1 + rng.uniform(0, 5, n)
    a3 = a2 + rng.uniform(0, 5, n)
    return np.stack([a1, a2, a3], axis=1)


def _eq16(tri, w):
    """Eq. 16 by quadrature for a triangle of height w.

    L(x) rises from 0 at a1 to w at a2, R(x) falls from w at a2 to 0 at a3,
    so L^-1(h) = a1 + (a2 - a1) h / w and R^-1(h) = a3 - (a3 - a2) h / w.
    """
    a1, a2, a3 = tri
    num, _ = quad(lambda h: h * 0.5 * ((a1 + (a2 - a1) * h / w)
                                       + (a3 - (a3 - a2) * h / w)), 0.0, w,
                  epsabs=1e-13, epsrel=1e-13)
    den, _ = quad(lambda h: h, 0.0, w, epsabs=1e-14, epsrel=1e-14)
    return num / den


# ------------------------------------------------------------------ GMIR
@pytest.mark.parametrize("w", [1.0, 0.75, 0.5, 0.2, 0.01])
def test_gmir_equals_quadrature_of_eq16(w):
    rng = np.random.default_rng(int(w * 1000))
    tris = _random_triangles(rng, 25)
    got = gmir(tris)
    want = np.array([_eq16(t, w) for t in tris])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)


def test_gmir_hand_values():
    # (a1 + 4 a2 + a3) / 6 worked by hand
    assert gmir([0.7, 0.85, 1.0]) == pytest.approx(0.85, abs=1e-15)   # U
    assert gmir([0.2, 0.5, 0.8]) == pytest.approx(0.5, abs=1e-15)     # S
    assert gmir([0.9, 1.0, 1.0]) == pytest.approx(5.9 / 6, abs=1e-15)  # A
    assert gmir([0.0, 0.0, 6.0]) == pytest.approx(1.0, abs=1e-15)
    assert gmir([3.0, 3.0, 3.0]) == pytest.approx(3.0, abs=1e-15)     # singleton
    assert gmir([-0.125, 0.0, 0.125]) == pytest.approx(0.0, abs=1e-15)
    # batch shape (..., 3) -> (...)
    out = gmir(np.zeros((4, 5, 3)))
    assert out.shape == (4, 5)


def test_gmir_is_linear_in_the_vertices():
    rng = np.random.default_rng(1)
    a, b = _random_triangles(rng, 10), _random_triangles(rng, 10)
    lam = rng.uniform(0, 1, (10, 1))
    np.testing.assert_allclose(gmir(lam * a + (1 - lam) * b),
                               lam[:, 0] * gmir(a) + (1 - lam[:, 0]) * gmir(b),
                               atol=1e-12)


def test_znumber_crisp_is_product_of_gmirs():
    z = ZNumber([0.375, 0.5, 0.625], [0.7, 0.85, 1.0])
    assert z.crisp() == pytest.approx(0.5 * 0.85, abs=1e-15)
    z = ZNumber([0.0, 1.0, 5.0], [0.9, 1.0, 1.0])
    assert z.crisp() == pytest.approx((0 + 4 + 5) / 6 * 5.9 / 6, abs=1e-15)


def test_znumber_refuses_reliability_outside_unit_interval():
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        ZNumber([0, 1, 2], [0.5, 0.9, 1.2])
    with pytest.raises(ValueError, match="a1 <= a2 <= a3"):
        ZNumber([2, 1, 3], [0.5, 0.9, 1.0])


# ------------------------------------------------------------ membership
@pytest.mark.parametrize("tri, x, want", [
    # ordinary triangle (1, 3, 7), eq. 5 by hand
    ((1, 3, 7), -5.0, 0.0), ((1, 3, 7), 1.0, 0.0), ((1, 3, 7), 2.0, 0.5),
    ((1, 3, 7), 2.5, 0.75), ((1, 3, 7), 3.0, 1.0), ((1, 3, 7), 4.0, 0.75),
    ((1, 3, 7), 6.0, 0.25), ((1, 3, 7), 7.0, 0.0), ((1, 3, 7), 9.0, 0.0),
    # left shoulder (a1 == a2): 1 at the core, falls to the right
    ((0, 0, 0.05), 0.0, 1.0), ((0, 0, 0.05), 0.01, 0.8),
    ((0, 0, 0.05), 0.025, 0.5), ((0, 0, 0.05), 0.05, 0.0),
    ((0, 0, 0.05), 0.2, 0.0),
    # right shoulder (a2 == a3): rises to 1 at the core
    ((1.8, 2.5, 2.5), 2.5, 1.0), ((1.8, 2.5, 2.5), 2.15, 0.5),
    ((1.8, 2.5, 2.5), 1.8, 0.0), ((1.8, 2.5, 2.5), 1.0, 0.0),
    ((-180, -180, -135), -180.0, 1.0), ((-180, -180, -135), -157.5, 0.5),
    ((135, 180, 180), 171.0, 0.8),
    # singleton (b, b, b): 1 at b, 0 elsewhere
    ((2, 2, 2), 2.0, 1.0), ((2, 2, 2), 2.0 + 1e-9, 0.0),
    ((2, 2, 2), 2.0 - 1e-9, 0.0), ((2, 2, 2), -7.0, 0.0),
])
def test_membership_hand_values(tri, x, want):
    assert float(membership(np.array(tri, float), x)) == pytest.approx(
        want, abs=1e-12)


def test_membership_broadcasts_and_is_in_unit_interval():
    tris = np.array([[0, 1, 2], [0, 0, 1], [1, 2, 2], [3, 3, 3]], float)
    x = np.linspace(-1, 4, 101)[:, None]
    mu = membership(tris, x)
    assert mu.shape == (101, 4)
    assert np.all((mu >= 0) & (mu <= 1))
    # peak of each term at its core
    np.testing.assert_array_equal(membership(tris, tris[:, 1]), 1.0)


def test_membership_symmetric_triangle_hand_formula():
    # mu = max(0, 1 - |x - c| / h) for the symmetric triangle (c-h, c, c+h)
    rng = np.random.default_rng(2)
    c, h = rng.uniform(-5, 5, 200), rng.uniform(0.1, 3, 200)
    x = rng.uniform(-10, 10, 200)
    tri = np.stack([c - h, c, c + h], axis=1)
    np.testing.assert_allclose(membership(tri, x),
                               np.maximum(0, 1 - np.abs(x - c) / h), atol=1e-12)


# ------------------------------------------------------------ alpha-cuts
def test_alpha_levels_are_eleven_tenths():
    np.testing.assert_allclose(ALPHA_LEVELS, [i / 10 for i in range(11)],
                               atol=1e-15)


def test_alpha_cut_support_and_core():
    rng = np.random.default_rng(3)
    tris = _random_triangles(rng, 50)
    lo, up = alpha_cuts(tris, [0.0, 1.0])
    np.testing.assert_array_equal(lo[:, 0], tris[:, 0])   # support
    np.testing.assert_array_equal(up[:, 0], tris[:, 2])
    np.testing.assert_allclose(lo[:, 1], tris[:, 1], atol=1e-12)   # core
    np.testing.assert_allclose(up[:, 1], tris[:, 1], atol=1e-12)


def test_alpha_cut_hand_values():
    lo, up = alpha_cuts(np.array([1.0, 3.0, 7.0]), [0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(lo, [1.0, 1.5, 2.0, 3.0], atol=1e-15)
    np.testing.assert_allclose(up, [7.0, 6.0, 5.0, 3.0], atol=1e-15)
    # singleton: every cut is the point
    lo, up = alpha_cuts(np.array([2.0, 2.0, 2.0]))
    np.testing.assert_array_equal(lo, 2.0)
    np.testing.assert_array_equal(up, 2.0)
    # default levels: 11 of them, shape (..., 11)
    lo, up = alpha_cuts(np.zeros((4, 3)))
    assert lo.shape == up.shape == (4, 11)


def test_core_cut_is_the_core_even_beside_a_wide_side():
    # Hypothesis found it: U_1 = a3 - (a3 - a2) cancels to 0 for (0, 1e-121,
    # 1), which put the core outside its own alpha = 1 cut
    tri = np.array([0.0, 1.4478360558132223e-121, 1.0])
    lo, up = alpha_cuts(tri, [1.0])
    assert lo[0] == up[0] == tri[1]
    assert float(membership(tri, up[0])) == 1.0
    lo, up = alpha_cuts(np.array([-1.0, 1e-130, 1e-120]), [1.0])
    assert lo[0] == up[0] == 1e-130


@settings(max_examples=60, deadline=None)
@given(st.tuples(st.floats(-100, 100), st.floats(0, 50), st.floats(0, 50)),
       st.floats(0, 1))
def test_alpha_cut_is_level_set_of_membership(abc, alpha):
    a1, d1, d2 = abc
    tri = np.array([a1, a1 + d1, a1 + d1 + d2])
    lo, up = alpha_cuts(tri, [alpha])
    assert lo[0] <= up[0] + 1e-12
    # ends are where the membership equals alpha (on non-degenerate sides)
    if d1 > 1e-6 and alpha > 0:
        assert float(membership(tri, lo[0])) == pytest.approx(alpha, abs=1e-6)
    if d2 > 1e-6 and alpha > 0:
        assert float(membership(tri, up[0])) == pytest.approx(alpha, abs=1e-6)


# ------------------------------------------------------- check_triangles
@pytest.mark.parametrize("bad, pattern", [
    ([2.0, 1.0, 3.0], "a1 <= a2 <= a3"),
    ([1.0, 3.0, 2.0], "a1 <= a2 <= a3"),
    ([[0, 1, 2], [0, 2, 1]], "a1 <= a2 <= a3"),
    ([1.0, 2.0], "3 vertices"),
    ([1.0, 2.0, 3.0, 4.0], "3 vertices"),
    (5.0, "3 vertices"),
    ([0.0, np.nan, 1.0], "finite"),
    ([0.0, 1.0, np.inf], "finite"),
])
def test_check_triangles_refuses(bad, pattern):
    with pytest.raises(ValueError, match=pattern):
        check_triangles(bad, "my term")
    with pytest.raises(ValueError, match="my term"):
        check_triangles(bad, "my term")


def test_check_triangles_accepts_degenerate_and_returns_float():
    out = check_triangles([[0, 0, 1], [1, 1, 1], [0, 1, 1]])
    assert out.dtype == float and out.shape == (3, 3)
