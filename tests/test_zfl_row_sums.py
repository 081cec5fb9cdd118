"""The Z-FL engine's row-wise reduction does not depend on the batch size.

``row_sums`` is the one reduction the per-run (``evaluate_one``) and the
lock-step (``evaluate_rows``) Z-FL paths share (docs/method.md, "Lock-step
batch simulation"); a batch row equals the per-run path bit for bit only
if a row's sums do not depend on how many rows are reduced together or
where they sit in memory. The oracle is the same row reduced alone.
"""
import numpy as np
import pytest

from zfl_analysis.fuzzy.zfl import row_sums
from zfl_analysis.maps import fuzzy_map

N_RULES, N_COLS = 153, 5


def _weights(n, seed):
    """Rule weights with the spread of Z-FL's (1/q**2 over decades)."""
    rng = np.random.default_rng(seed)
    return 10.0 ** rng.uniform(-6, 8, (n, N_RULES))


@pytest.mark.parametrize("n", [1, 7, 1000])
def test_a_row_sums_the_same_whatever_the_number_of_rows(n):
    F = _weights(n, n)
    M = np.random.default_rng(99).normal(size=(N_COLS, N_RULES))
    S = row_sums(F, M)
    assert S.shape == (n, N_COLS)
    alone = np.vstack([row_sums(F[i:i + 1], M) for i in range(n)])
    np.testing.assert_array_equal(S, alone)
    # the sums are dot products (checked against exact sums to rounding)
    exact = np.array([[float(np.sum(np.array(F[i] * M[j], dtype=np.longdouble)))
                       for j in range(N_COLS)] for i in range(min(n, 7))])
    np.testing.assert_allclose(S[:len(exact)], exact, rtol=1e-13)


def test_a_row_sums_the_same_at_any_memory_offset_and_with_out():
    # rows at every 8-byte offset of a larger buffer (unaligned for SIMD)
    F = _weights(64, 5)
    M = np.random.default_rng(7).normal(size=(N_COLS, N_RULES))
    ref = row_sums(F, M)
    for shift in range(1, 5):
        buf = np.empty(F.size + shift)
        Fs = buf[shift:].reshape(F.shape)
        Fs[...] = F
        out = np.empty((64, N_COLS))
        assert row_sums(Fs, M, out=out) is out
        np.testing.assert_array_equal(out, ref)
    # more rows around them change nothing either
    big = np.vstack([_weights(500, 1), F, _weights(333, 2)])
    np.testing.assert_array_equal(row_sums(big, M)[500:564], ref)


def test_zfl_evaluate_rows_is_evaluate_one_for_1_7_and_1000_rows():
    fmap = fuzzy_map("zfl")
    engine = fmap.engine
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(0.0, 3.0, 1000),
                         rng.uniform(-np.pi, np.pi, 1000)])
    X[:3, 0] = 0.0                               # on rules: exact matches
    Xr = X * np.asarray(fmap._scale)
    one = np.array([engine.evaluate_one(x) for x in Xr.tolist()])
    for n in (1, 7, 1000):
        np.testing.assert_array_equal(engine.evaluate_rows(Xr[:n]), one[:n])
