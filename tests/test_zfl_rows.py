"""The Z-FL lock-step path gives each row what the per-run path gives it.

``ZFLInference.evaluate_rows`` (the lock-step path) forms each row's
weighted sums with one matrix-vector product per row, the product
``evaluate_one`` (the per-run path) forms; a batch row equals the
per-run path bit for bit only if a row's sums do not depend on how many
rows are evaluated together (docs/method.md, "Lock-step batch
simulation"). The oracle is the same observation evaluated alone.
"""
import numpy as np
import pytest

from zfl_analysis.maps import fuzzy_map


@pytest.fixture(scope="module")
def zfl_rows():
    fmap = fuzzy_map("zfl")
    rng = np.random.default_rng(3)
    X = np.column_stack([rng.uniform(0.0, 3.0, 1000),
                         rng.uniform(-np.pi, np.pi, 1000)])
    X[:3, 0] = 0.0                               # on rules: exact matches
    Xr = X * np.asarray(fmap._scale)
    one = np.array([fmap.engine.evaluate_one(x) for x in Xr.tolist()])
    return fmap.engine, Xr, one


@pytest.mark.parametrize("n", [1, 7, 1000])
def test_evaluate_rows_is_evaluate_one_whatever_the_number_of_rows(zfl_rows, n):
    engine, Xr, one = zfl_rows
    np.testing.assert_array_equal(engine.evaluate_rows(Xr[:n]), one[:n])
    # the same rows inside a larger batch, at another offset
    np.testing.assert_array_equal(
        engine.evaluate_rows(np.vstack([Xr[500:], Xr[:n]]))[500:], one[:n])


def test_the_blas_batch_product_agrees_to_rounding(zfl_rows):
    # __call__'s one matrix-matrix product orders its sums by the batch
    # size (docs/method.md: a few ulps, here on this BLAS); it is not a
    # closed-loop path, but it must agree with evaluate_one to rounding
    engine, Xr, one = zfl_rows
    np.testing.assert_allclose(engine(Xr), one, rtol=0, atol=1e-12)
