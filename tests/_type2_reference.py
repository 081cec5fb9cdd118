"""Shared by the type-2 tests: independent truths for interval type reduction.

Nothing here is built from the package's own code.

(a) Vertex enumeration.  y_l (y_r) is the minimum (maximum) of
    sum w c / sum w over the box f_lower <= w <= f_upper; a linear-fractional
    function on a box attains it at a vertex, so for n <= 8 rules the tests
    try all 2**n vertices.  This is the definition, not an algorithm
    (in floats, :func:`_vertex_truth`, and in exact rationals,
    :func:`_vertex_truth_exact`, for the hypothesis property).
(b) This module's own loop over the switch points k = 0..n of the design
    note's formula (spec section 4.2, "Reference/oracle"), for larger n
    (:func:`_switch_point_truth`).

Also: random firing-interval batches over ties, zero lower / upper firing
and shared or per-row consequents; the comparison helper; the tolerance
``ATOL``; and the ``pyit2fls`` fixture (PyIT2FLS, skipped when missing),
which the test modules import by its bound name ``pyit2fls_fixture``.
"""

import math
from itertools import product

import numpy as np
import pytest

ATOL = 1e-12


# ============================================================ random intervals
def _random_batch(rng, N, n, *, shared_c, ties, zero_lower, zero_upper, scale=1.0):
    """N random firing-interval rows over n rules; every row fires a rule."""
    c = rng.normal(size=(n,) if shared_c else (N, n)) * rng.choice([1.0, 10.0])
    if ties:
        c = np.round(c)                        # many equal consequents
    fu = rng.random((N, n)) * scale
    fl = fu * rng.random((N, n))
    if rng.random() < 0.3:
        fl = fu * rng.choice([0.0, 0.5, 1.0], size=(N, n))   # f_lower = 0 or = f_upper
    if zero_lower:
        fl[rng.random((N, n)) < 0.5] = 0.0
    if zero_upper:
        dead = rng.random((N, n)) < 0.6
        dead[np.arange(N), rng.integers(0, n, N)] = False    # keep one fired rule
        fu[dead] = 0.0
        fl[dead] = 0.0
    return c, fl, fu


def _batches(seed, sizes=(1, 2, 3, 4, 5, 6, 8), rows=60):
    """Yield (c, fl, fu) batches over every combination of the options."""
    rng = np.random.default_rng(seed)
    for n in sizes:
        for shared_c, ties, zero_lower, zero_upper in product((True, False), repeat=4):
            yield _random_batch(rng, rows, n, shared_c=shared_c, ties=ties,
                                zero_lower=zero_lower, zero_upper=zero_upper,
                                scale=rng.choice([1.0, 1e-3]))


def _vertex_truth(c, fl, fu):
    """(y_l, y_r) of one row by enumerating every vertex of the weight box."""
    n = len(c)
    bits = np.array(list(product((0, 1), repeat=n)), dtype=bool)
    W = np.where(bits, fu, fl)
    den = W.sum(axis=1)
    ok = den > 0
    y = (W[ok] @ c) / den[ok]
    return y.min(), y.max()


def _vertex_truth_exact(c, fl, fu):
    """As :func:`_vertex_truth`, in exact rational arithmetic (then rounded)."""
    from fractions import Fraction as Q
    c = [Q(float(x)) for x in c]
    lo, up = [Q(float(x)) for x in fl], [Q(float(x)) for x in fu]
    ys = []
    for bits in product((0, 1), repeat=len(c)):
        w = [u if b else l for b, l, u in zip(bits, lo, up)]
        den = sum(w)
        if den > 0:
            ys.append(sum(a * b for a, b in zip(c, w)) / den)
    return float(min(ys)), float(max(ys))


def _switch_point_truth(c, fl, fu):
    """(y_l, y_r) by this module's own loop over the switch points of spec 4.2."""
    order = sorted(range(len(c)), key=lambda i: c[i])
    c = [float(c[i]) for i in order]
    fl = [float(fl[i]) for i in order]
    fu = [float(fu[i]) for i in order]
    yl, yr = math.inf, -math.inf
    for k in range(len(c) + 1):
        wl = fu[:k] + fl[k:]
        wr = fl[:k] + fu[k:]
        if sum(wl) > 0:
            yl = min(yl, sum(a * b for a, b in zip(c, wl)) / sum(wl))
        if sum(wr) > 0:
            yr = max(yr, sum(a * b for a, b in zip(c, wr)) / sum(wr))
    return yl, yr


def _rows(c, fl, fu):
    C = np.broadcast_to(c, fl.shape)
    return [(C[i], fl[i], fu[i]) for i in range(fl.shape[0])]


def _assert_pair(got, want, what, atol=ATOL):
    gl, gr = (np.asarray(g, dtype=float) for g in got)
    wl, wr = (np.asarray(w, dtype=float) for w in want)
    err = np.maximum(np.abs(gl - wl), np.abs(gr - wr))
    assert np.all(np.isfinite(gl)) and np.all(np.isfinite(gr)), what
    assert err.max() <= atol, (
        f"{what}: max |diff| {err.max():.3e} at row {int(np.argmax(err))}")
    return float(err.max())


@pytest.fixture(scope="module", name="pyit2fls")
def pyit2fls_fixture():
    mod = pytest.importorskip("pyit2fls")
    from pyit2fls import pyit2fls as core
    return mod, core
