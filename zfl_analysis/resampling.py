"""Resampling kernels of the paired statistics, vectorised over comparisons.

:func:`bca_mean_interval` (the BCa bootstrap of a mean, every row of a
``(K, n)`` array in one pass, with ``scipy.stats.bootstrap``'s resamples),
and the pieces that let :func:`zfl_analysis.statistics.paired_comparisons`
run the Wilcoxon test once per distinct signed-rank pattern: :func:`ranks`,
:func:`wilcoxon_key`, :func:`sign_flip_wilcoxon` (docs/method.md §15).
"""

import numpy as np
from scipy import stats

__all__ = ["BOOTSTRAP_RESAMPLES", "BOOTSTRAP_SEED", "bca_mean_interval",
           "ranks", "wilcoxon_key", "sign_flip_wilcoxon"]

#: Resamples of the paired bootstrap.
BOOTSTRAP_RESAMPLES = 9999
#: Seed of the bootstrap's generator (one fresh generator per comparison).
BOOTSTRAP_SEED = 20200121


def _fixed_order_sum(x, weights=None):
    """``sum_j w_j x[..., j]`` added in the order j = 0, 1, ... (bitwise the
    same for any leading shape and on any machine: elementwise IEEE
    operations only, no BLAS, no pairwise reduction)."""
    total = 0.0
    for j in range(x.shape[-1]):
        total = total + (x[..., j] if weights is None
                         else x[..., j] * weights[..., j])
    return total


#: Rows of one pass of :func:`bca_mean_interval` (memory: rows x resamples).
_BOOTSTRAP_ROWS = 256


def bca_mean_interval(d, confidence=0.95, n_resamples=BOOTSTRAP_RESAMPLES,
                      seed=BOOTSTRAP_SEED):
    """BCa bootstrap confidence interval of the mean of each row of `d`.

    Efron & Tibshirani (1993), 14.3 and eq. 15.36, as in
    ``scipy.stats.bootstrap(method="BCa")``, with the same resamples
    (``default_rng(seed).integers(0, n, (n_resamples, n))``, shared by
    every row), so one pass serves every comparison. A resample's mean is
    computed from its counts ``c_j`` (how often observation j is drawn) as
    ``sum_j c_j d_j / n`` in a fixed order: a resample that is a
    permutation of the sample then ties *exactly* with the sample mean
    (scipy's ``np.mean`` of the permuted values may miss it by an ulp and
    move the bias correction z0 by ~1/(2 n_resamples); docs/method.md
    §15).

    Parameters
    ----------
    d : array_like, shape (K, n), n >= 2
        Paired differences, one comparison per row, each with a spread.
    confidence : float
    n_resamples : int
    seed : int

    Returns
    -------
    (ndarray, ndarray)
        Lower and upper bounds, shape (K,). Where BCa degenerates (z0
        infinite: every resample on one side of the mean) the percentile
        interval of the same resamples.

    Examples
    --------
    >>> lo, hi = bca_mean_interval([[0.1, 0.4, 0.2, 0.3]])
    >>> bool(lo[0] < 0.25 < hi[0])
    True
    """
    from scipy.special import ndtr, ndtri

    d = np.asarray(d, dtype=float)
    K, n = d.shape
    idx = np.random.default_rng(seed).integers(0, n, (n_resamples, n))
    counts = np.zeros((n_resamples, n))
    np.add.at(counts, (np.arange(n_resamples)[:, None], idx), 1.0)
    z_alpha = float(ndtri((1 - confidence) / 2))
    q = (1 - confidence) / 2
    keep = ~np.eye(n, dtype=bool)
    lo, hi = np.empty(K), np.empty(K)
    for start in range(0, K, _BOOTSTRAP_ROWS):
        x = d[start:start + _BOOTSTRAP_ROWS]
        theta_b = _fixed_order_sum(x[:, None, :], counts[None]) / n  # (k, B)
        theta = _fixed_order_sum(x[:, None, :], np.ones((1, 1, n))) / n
        below = (np.count_nonzero(theta_b < theta, axis=1)
                 + np.count_nonzero(theta_b <= theta, axis=1))
        z0 = ndtri(below / (2 * n_resamples))
        # jackknife: the mean without observation i
        jack = np.stack([_fixed_order_sum(x[:, keep[i]]) / (n - 1)
                         for i in range(n)], axis=1)                # (k, n)
        u = (n - 1) * (_fixed_order_sum(jack)[:, None] / n - jack)
        with np.errstate(invalid="ignore", divide="ignore"):
            # 0/0 where every jackknife mean is equal: then the levels are
            # nan and the percentile interval is used
            a_hat = (_fixed_order_sum(u ** 3) / n ** 3
                     / (_fixed_order_sum(u ** 2) / n ** 2) ** 1.5 / 6)
            levels = np.stack([ndtr(z0 + (z0 + z) / (1 - a_hat * (z0 + z)))
                               for z in (z_alpha, -z_alpha)], axis=1)
        for k, alphas in enumerate(levels):
            if not np.isfinite(alphas).all():
                alphas = [q, 1 - q]              # percentile interval
            lo[start + k], hi[start + k] = np.quantile(theta_b[k], alphas)
    return lo, hi


def ranks(x):
    """``scipy.stats.rankdata(x)`` (average ranks, as floats); without ties
    by one argsort, which is much cheaper for short rows."""
    order = np.argsort(x, kind="stable")
    if x.size and np.all(np.diff(x[order]) > 0):
        ranks = np.empty(x.size)
        ranks[order] = np.arange(1.0, x.size + 1.0)
        return ranks
    return stats.rankdata(x) if x.size else x


def sign_flip_wilcoxon(n, nz, ranks):
    """Two-sided Wilcoxon ``(p, statistic)`` of n differences with ties or
    zeros, n <= 13: the exact sign-flip permutation test scipy runs there
    (``permutation_test`` over all 2^n sign patterns, statistic R+, its
    relative tolerance 100 eps), by enumeration instead of one call of the
    statistic per pattern. `nz`, `ranks`: as in :func:`wilcoxon_key`.
    """
    observed = float(ranks[nz > 0].sum())
    total = float(ranks.sum())
    # every sign pattern of the n observations (zeros stay zero)
    signs = (np.arange(2 ** n)[:, None] >> np.arange(n)[None, :]) & 1
    null = signs[:, :nz.size] @ ranks if nz.size else np.zeros(2 ** n)
    gamma = abs(np.finfo(float).eps * 100 * observed)
    less = np.count_nonzero(null <= observed + gamma) / 2 ** n
    greater = np.count_nonzero(null >= observed - gamma) / 2 ** n
    return (float(np.clip(min(less, greater) * 2, 0.0, 1.0)),
            min(observed, total - observed))


def wilcoxon_key(n, nz, ranks):
    """What the two-sided Wilcoxon result of n differences depends on.

    `nz`: the non-zero differences, `ranks`: the ranks of their absolute
    values. Without zeros or ties and for n <= 50 scipy's test is exact,
    its statistic and p-value functions of ``(n, R+)``; otherwise (a
    permutation test or the normal approximation) of n, the number of
    zeros and the signed ranks.
    """
    if nz.size == n <= 50 and np.unique(np.abs(nz)).size == n:
        return ("exact", n, float(ranks[nz > 0].sum()))
    return ("signed ranks", n, n - nz.size,
            tuple(sorted(np.where(nz > 0, ranks, -ranks).tolist())))
