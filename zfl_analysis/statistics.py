"""Paired statistics over seeds: Wilcoxon signed-rank, paired bootstrap, Holm.

The paper writes "significantly better" without a statistic. Here every
comparison of Z-FL with another controller is *paired*: the same scenario,
noise level and seed (hence the same wheel-noise realisation) for both, so
the unit of analysis is the per-seed difference ``d_s = a_s - b_s`` of a
metric (``a`` = Z-FL, ``b`` = the rival; every error metric is "lower is
better", so ``d < 0`` favours Z-FL).

For each comparison :func:`paired_comparison` reports

- the two-sided **Wilcoxon signed-rank** test of ``d`` (``scipy.stats.
  wilcoxon``; exact for n <= 50 without ties or zeros, zero differences
  dropped as in Wilcoxon's original method; no non-zero difference gives
  p = 1). With 10 seeds the smallest possible p is 2 / 2^10 = 0.00195;
- a **paired bootstrap** 95 % confidence interval of the mean difference
  (BCa, 9 999 resamples, fixed seed, so the interval is reproducible;
  :func:`bca_mean_interval`, the algorithm of ``scipy.stats.bootstrap``
  vectorised over comparisons);
- **effect sizes**: the matched-pairs rank-biserial correlation
  ``r = (R+ - R-) / (R+ + R-)`` (in [-1, 1]; -1: Z-FL lower on every seed
  and by the largest margins), Cohen's ``d_z = mean(d) / sd(d)``, and the
  relative difference of the means ``mean(a) / mean(b) - 1``.

:func:`holm` adjusts a family of p-values (Holm's step-down method, strong
control of the family-wise error rate). :func:`compare` runs every
comparison of a long-form metric table and Holm-adjusts within each family
``(scenario, noise, metric, group)``: the rivals of one cell of the grid,
with the paper's baselines (``group="paper"``) and the extra controllers
(``group="extra"``) as separate families, so adding an extra controller to
a run never changes a verdict about the paper's baselines.

A run without noise is deterministic: one value per controller, no
sampling variance, no test. Those comparisons carry ``n = 1`` and
``p = nan``; :mod:`zfl_analysis.paper.claims` judges them by the size of the
exact difference.
"""
from collections import defaultdict
from dataclasses import asdict, dataclass
import math
import warnings

import numpy as np
from scipy import stats

__all__ = ["PairedComparison", "paired_comparison", "paired_comparisons",
           "bca_mean_interval", "holm", "mean_ci", "compare", "ALPHA", "BOOTSTRAP_RESAMPLES"]

#: Family-wise significance level of the Holm-adjusted tests.
ALPHA = 0.05
#: Resamples of the paired bootstrap.
BOOTSTRAP_RESAMPLES = 9999
#: Seed of the bootstrap's generator (one fresh generator per comparison).
BOOTSTRAP_SEED = 20200121


@dataclass(frozen=True)
class PairedComparison:
    """One paired comparison of controller `a` with controller `b`.

    Attributes
    ----------
    n : int
        Number of pairs (seeds).
    mean_a, mean_b : float
        Means over the seeds.
    mean_diff : float
        ``mean(a - b)``.
    rel_diff : float
        ``mean(a) / mean(b) - 1`` (nan if ``mean(b) == 0``).
    ci_low, ci_high : float
        Paired-bootstrap confidence interval of `mean_diff` (both equal to
        it when every difference is the same, nan when ``n < 2``).
    wilcoxon : float
        Signed-rank statistic ``min(R+, R-)`` (nan when ``n < 2``).
    p : float
        Two-sided Wilcoxon p-value (nan when ``n < 2``).
    rank_biserial : float
        ``(R+ - R-) / (R+ + R-)``; 0 when all differences are 0, nan
        when ``n < 2``.
    cohen_dz : float
        ``mean(d) / sd(d)`` (ddof 1); +-inf for a constant non-zero
        difference, 0 for all-zero, nan when ``n < 2``.
    a_lower : int
        Number of seeds with ``a < b``.
    p_holm : float
        Holm-adjusted p-value within the comparison's family (set by
        :func:`compare`; equal to `p` otherwise).
    """

    n: int
    mean_a: float
    mean_b: float
    mean_diff: float
    rel_diff: float
    ci_low: float
    ci_high: float
    wilcoxon: float
    p: float
    rank_biserial: float
    cohen_dz: float
    a_lower: int
    p_holm: float = math.nan

    def as_dict(self):
        return asdict(self)


def _signed_ranks(d):
    nz = d[d != 0]
    if nz.size == 0:
        return 0.0, 0.0
    ranks = stats.rankdata(np.abs(nz))
    return float(ranks[nz > 0].sum()), float(ranks[nz < 0].sum())


def paired_comparison(a, b, *, confidence=0.95,
                      n_resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED):
    """Paired comparison of two equally long samples (same seeds, same order).

    Parameters
    ----------
    a, b : array_like, shape (n,)
        Metric values of the two controllers, seed by seed.
    confidence : float, default 0.95
        Level of the bootstrap interval.
    n_resamples : int
        Bootstrap resamples.
    seed : int
        Seed of the bootstrap generator.

    Returns
    -------
    PairedComparison

    Raises
    ------
    ValueError
        If the samples are empty, differ in length or hold a non-finite
        value.
    """
    a = np.asarray(a, dtype=float).ravel()
    b = np.asarray(b, dtype=float).ravel()
    if a.size == 0 or a.size != b.size:
        raise ValueError(f"paired samples need equal, non-zero lengths; got "
                         f"{a.size} and {b.size}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise ValueError("paired samples must be finite")
    d = a - b
    n = int(d.size)
    mean_a, mean_b, mean_d = float(a.mean()), float(b.mean()), float(d.mean())
    rel = mean_a / mean_b - 1.0 if mean_b != 0 else math.nan
    r_plus, r_minus = _signed_ranks(d)
    total = r_plus + r_minus
    rank_biserial = (r_plus - r_minus) / total if total else 0.0
    if n < 2:
        rank_biserial = math.nan
        return PairedComparison(n, mean_a, mean_b, mean_d, rel, math.nan,
                                math.nan, math.nan, math.nan, rank_biserial,
                                math.nan, int(np.sum(d < 0)), math.nan)
    if total == 0:
        p, w = 1.0, 0.0
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            res = stats.wilcoxon(d, zero_method="wilcox",
                                 alternative="two-sided")
        p, w = float(res.pvalue), float(res.statistic)
        if not math.isfinite(p):         # a single non-zero difference
            p = 1.0
    sd = float(np.std(d, ddof=1))
    if sd > 0:
        dz = mean_d / sd
    else:
        dz = 0.0 if mean_d == 0 else math.copysign(math.inf, mean_d)
    if np.ptp(d) == 0:
        lo = hi = float(d[0])
    else:
        lo, hi = (float(v[0]) for v in
                  bca_mean_interval(d[None, :], confidence, n_resamples,
                                    seed))
    return PairedComparison(n, mean_a, mean_b, mean_d, rel, lo, hi, w, p,
                            rank_biserial, dz, int(np.sum(d < 0)), p)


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
    §13).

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


def _ranks(x):
    """``scipy.stats.rankdata(x)`` (average ranks, as floats); without ties
    by one argsort, which is much cheaper for short rows."""
    order = np.argsort(x, kind="stable")
    if x.size and np.all(np.diff(x[order]) > 0):
        ranks = np.empty(x.size)
        ranks[order] = np.arange(1.0, x.size + 1.0)
        return ranks
    return stats.rankdata(x) if x.size else x


def _sign_flip_wilcoxon(n, nz, ranks):
    """Two-sided Wilcoxon ``(p, statistic)`` of n differences with ties or
    zeros, n <= 13: the exact sign-flip permutation test scipy runs there
    (``permutation_test`` over all 2^n sign patterns, statistic R+, its
    relative tolerance 100 eps), by enumeration instead of one call of the
    statistic per pattern. `nz`, `ranks`: as in :func:`_wilcoxon_key`.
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


def _wilcoxon_key(n, nz, ranks):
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


def paired_comparisons(a, b, *, confidence=0.95,
                       n_resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED):
    """:func:`paired_comparison` of many pairs of samples at once.

    Row ``k`` of the result equals ``paired_comparison(a[k], b[k])``
    exactly (``tests/test_statistics_batch.py``): every row's bootstrap
    draws the same resamples (one generator seeded `seed`, as there), so
    all rows are resampled in one pass of :func:`bca_mean_interval`; the
    Wilcoxon test runs once per distinct signed-rank pattern
    (:func:`_wilcoxon_key`), not once per row.

    Parameters
    ----------
    a, b : array_like, shape (K, n)
        Row k: the metric values of the two controllers on the same n
        seeds.
    confidence, n_resamples, seed
        As in :func:`paired_comparison`.

    Returns
    -------
    list of PairedComparison
        One per row.

    Raises
    ------
    ValueError
        If the arrays are not 2-D of one shape with n >= 1, or a row holds
        a non-finite value (the row is named).

    Examples
    --------
    >>> res = paired_comparisons([[1.0, 2.0, 3.5]], [[2.0, 2.5, 3.0]])
    >>> res[0] == paired_comparison([1.0, 2.0, 3.5], [2.0, 2.5, 3.0])
    True
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim != 2 or a.shape != b.shape or a.shape[1] == 0:
        raise ValueError(f"paired samples need two (K, n) arrays of one "
                         f"shape with n >= 1; got {a.shape} and {b.shape}")
    bad = ~(np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1))
    if bad.any():
        raise ValueError(f"paired samples must be finite (row "
                         f"{int(np.flatnonzero(bad)[0])} is not)")
    K, n = a.shape
    d = a - b
    if n < 2:
        return [paired_comparison(a[k], b[k]) for k in range(K)]
    lo, hi = np.empty(K), np.empty(K)
    spread = np.ptp(d, axis=1) > 0
    lo[~spread] = hi[~spread] = d[~spread, 0]
    lo[spread], hi[spread] = bca_mean_interval(d[spread], confidence,
                                               n_resamples, seed)
    tests = {}
    out = []
    for k in range(K):
        dk = d[k]
        nz = dk[dk != 0]
        ranks = _ranks(np.abs(nz))
        r_plus, r_minus = float(ranks[nz > 0].sum()), float(
            ranks[nz < 0].sum())
        total = r_plus + r_minus
        if total == 0:
            p, w = 1.0, 0.0
        else:
            key = _wilcoxon_key(n, nz, ranks)
            if key not in tests and key[0] != "exact" and n <= 13:
                tests[key] = _sign_flip_wilcoxon(n, nz, ranks)
            if key not in tests:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    res = stats.wilcoxon(dk, zero_method="wilcox",
                                         alternative="two-sided")
                tests[key] = (float(res.pvalue), float(res.statistic))
            p, w = tests[key]
            if not math.isfinite(p):
                p = 1.0
        mean_a, mean_b = float(a[k].mean()), float(b[k].mean())
        mean_d = float(dk.mean())
        sd = float(np.std(dk, ddof=1))
        if sd > 0:
            dz = mean_d / sd
        else:
            dz = 0.0 if mean_d == 0 else math.copysign(math.inf, mean_d)
        low, high = float(lo[k]), float(hi[k])
        out.append(PairedComparison(
            n, mean_a, mean_b, mean_d,
            mean_a / mean_b - 1.0 if mean_b != 0 else math.nan, low, high,
            w, p, (r_plus - r_minus) / total if total else 0.0, dz,
            int(np.sum(dk < 0)), p))
    return out


def holm(pvalues):
    """Holm step-down adjusted p-values (nan treated as 1).

    Parameters
    ----------
    pvalues : sequence of float

    Returns
    -------
    list of float
        Adjusted p-values in the input order, each in [0, 1], monotone in
        the order of the raw p-values.

    Examples
    --------
    >>> holm([0.01, 0.04, 0.03])
    [0.03, 0.06, 0.06]
    """
    p = np.array([1.0 if (v is None or not math.isfinite(v)) else float(v)
                  for v in pvalues])
    m = p.size
    order = np.argsort(p, kind="stable")
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        adjusted[i] = running
    return [float(round(v, 15)) for v in adjusted]


def mean_ci(values, confidence=0.95):
    """Mean and half-width of its Student-t confidence interval.

    Returns ``(mean, half_width)``; the half-width is nan for one value
    and 0 for identical values.
    """
    v = np.asarray(values, dtype=float).ravel()
    mean = float(v.mean())
    if v.size < 2:
        return mean, math.nan
    sem = float(np.std(v, ddof=1)) / math.sqrt(v.size)
    return mean, float(stats.t.ppf(0.5 + confidence / 2, v.size - 1) * sem)


def _index(rows):
    """{(scenario, controller, noise, metric): {seed: value}}."""
    table = defaultdict(dict)
    for r in rows:
        table[r["scenario"], r["controller"], str(r["noise"]),
              r["metric"]][int(r["seed"])] = float(r["value"])
    return table


def compare(rows, a="zfl", rivals=(), groups=None, metrics=None,
            n_resamples=BOOTSTRAP_RESAMPLES):
    """Paired comparisons of controller `a` with each rival, Holm-adjusted.

    Parameters
    ----------
    rows : iterable of mapping
        Long-form metric rows (``scenario, controller, noise, seed,
        metric, value``).
    a : str, default "zfl"
        The controller under test.
    rivals : sequence of str
        Controllers compared with `a` (those without rows are skipped).
    groups : mapping of str -> str, optional
        Family of each rival (default ``"paper"`` for all); Holm's
        adjustment runs within ``(scenario, noise, metric, group)``.
    metrics : sequence of str, optional
        Metrics to compare (default every metric of `a`'s rows).
    n_resamples : int
        Bootstrap resamples.

    Returns
    -------
    list of dict
        One per ``(scenario, noise, metric, rival)`` with keys
        ``scenario, noise, metric, a, b, group`` and the fields of
        :class:`PairedComparison`. Pairs use the seeds both controllers
        have.
    """
    groups = dict(groups or {})
    table = _index(rows)
    # cells in the order the rows list them (the grid's order)
    cells = list(dict.fromkeys(
        (s, n, m) for (s, c, n, m) in table if c == a
        and (metrics is None or m in metrics)))
    out, samples = [], []
    for s, noise, m in cells:
        mine = table[s, a, noise, m]
        for b in rivals:
            theirs = table.get((s, b, noise, m))
            if not theirs or b == a:
                continue
            seeds = sorted(set(mine) & set(theirs))
            if not seeds:
                continue
            samples.append(([mine[k] for k in seeds],
                            [theirs[k] for k in seeds]))
            out.append({"scenario": s, "noise": noise, "metric": m, "a": a,
                        "b": b, "group": groups.get(b, "paper")})
    # all comparisons of one sample size in one vectorised pass
    by_size = defaultdict(list)
    for i, (x, _) in enumerate(samples):
        by_size[len(x)].append(i)
    for members in by_size.values():
        results = paired_comparisons([samples[i][0] for i in members],
                                     [samples[i][1] for i in members],
                                     n_resamples=n_resamples)
        for i, res in zip(members, results):
            out[i].update(res.as_dict())
    families = defaultdict(list)
    for i, row in enumerate(out):
        families[row["scenario"], row["noise"], row["metric"],
                 row["group"]].append(i)
    for members in families.values():
        raw = [out[i]["p"] for i in members]
        if all(not math.isfinite(p) for p in raw):
            continue                     # deterministic cell: no test
        for i, adj in zip(members, holm(raw)):
            out[i]["p_holm"] = adj
    return out
