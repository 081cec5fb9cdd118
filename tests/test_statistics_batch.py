"""The vectorised paired statistics against independent oracles.

Oracles: ``scipy.stats.bootstrap`` (BCa) and ``scipy.stats.wilcoxon``
themselves, and the per-pair path :func:`paired_comparison` for the batch
:func:`paired_comparisons`. The bootstrap is compared with scipy on
dyadic data (multiples of 1/8 below 2^40): every sum of a resample is then
exact in floating point, so scipy's ``np.mean`` and our counts-based mean
agree to the bit and any difference is a difference of method.
"""
import math
import warnings

import numpy as np
import pytest
from scipy import stats

from zfl_analysis import statistics as zst


def _scipy_bca(d, n_resamples=zst.BOOTSTRAP_RESAMPLES,
               seed=zst.BOOTSTRAP_SEED):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.bootstrap((d,), np.mean, confidence_level=0.95,
                              n_resamples=n_resamples, method="BCa",
                              vectorized=True,
                              rng=np.random.default_rng(seed))
    return res.confidence_interval.low, res.confidence_interval.high


def test_bca_equals_scipy_on_exact_data():
    rng = np.random.default_rng(7)
    d = rng.integers(-40, 40, size=(6, 10)) / 8.0        # dyadic: exact sums
    d[3] = np.arange(10) / 8.0                            # no ties
    lo, hi = zst.bca_mean_interval(d)
    for k in range(d.shape[0]):
        ref = _scipy_bca(d[k])
        assert lo[k] == pytest.approx(ref[0], rel=1e-12, abs=1e-15)
        assert hi[k] == pytest.approx(ref[1], rel=1e-12, abs=1e-15)
        assert lo[k] <= d[k].mean() <= hi[k]


def test_bca_close_to_scipy_on_real_data():
    # scipy's np.mean of a permuted resample may miss the sample mean by
    # an ulp (~n!/n^n of the resamples: 0.04 % at n = 10), which moves its
    # bias correction z0 by ~1e-4 and the bounds by a few 1e-4 of the
    # interval's width (measured: up to 1.5e-4)
    rng = np.random.default_rng(11)
    d = rng.normal(0.3, 1.0, size=(4, 10))
    lo, hi = zst.bca_mean_interval(d)
    for k in range(4):
        ref = _scipy_bca(d[k])
        width = ref[1] - ref[0]
        assert abs(lo[k] - ref[0]) <= 1e-3 * width
        assert abs(hi[k] - ref[1]) <= 1e-3 * width


def _random_pairs(rng, K=8, n=10):
    b = rng.normal(2.0, 0.4, size=(K, n))
    a = b + rng.normal(0.0, 0.2, size=(K, n))
    a[1] = b[1]                                   # all differences zero
    a[2] = b[2] + 0.5                             # constant difference
    a[3, :4] = b[3, :4]                           # zeros (permutation test)
    a[4] = b[4] + np.round(rng.normal(0, 1, n)) / 4   # ties
    return a, b


def test_batch_equals_per_pair_exactly():
    a, b = _random_pairs(np.random.default_rng(5))
    batch = zst.paired_comparisons(a, b)
    for k, res in enumerate(batch):
        one = zst.paired_comparison(a[k], b[k])
        for field, value in one.as_dict().items():
            got = getattr(res, field)
            assert got == value or (math.isnan(got) and math.isnan(value)), (
                k, field, got, value)


@pytest.mark.heavy
@pytest.mark.parametrize("n", [5, 13])
def test_wilcoxon_of_ties_and_zeros_equals_scipy(n):
    rng = np.random.default_rng(n)
    for _ in range(2):
        d = np.round(rng.normal(0, 1.5, n) * 2) / 2       # ties and zeros
        if not np.any(d):
            continue
        res = zst.paired_comparisons(d[None, :], np.zeros((1, n)))[0]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = stats.wilcoxon(d, zero_method="wilcox")
        assert (res.p, res.wilcoxon) == (float(ref.pvalue),
                                         float(ref.statistic))


def test_exact_wilcoxon_equals_scipy():
    rng = np.random.default_rng(2)
    d = rng.normal(0.1, 1.0, size=(12, 10))
    res = zst.paired_comparisons(d, np.zeros_like(d))
    for k in range(12):
        ref = stats.wilcoxon(d[k])
        assert res[k].p == float(ref.pvalue)
        assert res[k].wilcoxon == float(ref.statistic)


def test_compare_equals_per_pair_comparisons():
    rng = np.random.default_rng(9)
    rows = []
    for s in ("line", "circle"):
        for c in ("zfl", "fl1", "kanayama"):
            for m in ("IAE_D", "max_D"):
                for k in range(8):
                    rows.append({"scenario": s, "controller": c,
                                 "noise": "low", "seed": k, "metric": m,
                                 "value": float(rng.normal(3, 0.3))})
    out = zst.compare(rows, "zfl", ["fl1", "kanayama"])
    assert len(out) == 2 * 2 * 2
    value = {(r["scenario"], r["controller"], r["metric"], r["seed"]):
             r["value"] for r in rows}
    for c in out:
        a = [value[c["scenario"], "zfl", c["metric"], k] for k in range(8)]
        b = [value[c["scenario"], c["b"], c["metric"], k] for k in range(8)]
        one = zst.paired_comparison(a, b).as_dict()
        assert {k: c[k] for k in one if k != "p_holm"} == {
            k: v for k, v in one.items() if k != "p_holm"}


def test_batch_input_errors():
    with pytest.raises(ValueError, match=r"\(K, n\)"):
        zst.paired_comparisons([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="row 1"):
        zst.paired_comparisons([[1.0, 2.0], [np.inf, 1.0]],
                               [[1.0, 2.0], [1.0, 1.0]])
