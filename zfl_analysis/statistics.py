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

from .resampling import (BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED,
                         bca_mean_interval, ranks as _ranks,
                         sign_flip_wilcoxon, wilcoxon_key)

__all__ = ["PairedComparison", "paired_comparison", "paired_comparisons",
           "bca_mean_interval", "holm", "mean_ci", "compare", "ALPHA", "BOOTSTRAP_RESAMPLES"]

#: Family-wise significance level of the Holm-adjusted tests.
ALPHA = 0.05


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

    Examples
    --------
    >>> c = paired_comparison([1.0, 2.0, 3.0, 4.0], [1.5, 2.5, 3.4, 4.6],
    ...                       n_resamples=999)
    >>> c.n, round(c.mean_diff, 3), c.a_lower, round(c.p, 3)
    (4, -0.5, 4, 0.125)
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

    Examples
    --------
    >>> c = paired_comparison([1.0, 2.0, 3.0, 4.0], [1.5, 2.5, 3.4, 4.6],
    ...                       n_resamples=999)
    >>> round(c.rel_diff, 4)                   # mean(a) / mean(b) - 1
    -0.1667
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


def paired_comparisons(a, b, *, confidence=0.95,
                       n_resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED):
    """:func:`paired_comparison` of many pairs of samples at once.

    Row ``k`` of the result equals ``paired_comparison(a[k], b[k])``
    exactly (``tests/test_statistics_batch.py``): every row's bootstrap
    draws the same resamples (one generator seeded `seed`, as there), so
    all rows are resampled in one pass of :func:`bca_mean_interval`; the
    Wilcoxon test runs once per distinct signed-rank pattern
    (:func:`~zfl_analysis.resampling.wilcoxon_key`), not once per row.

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
            key = wilcoxon_key(n, nz, ranks)
            if key not in tests and key[0] != "exact" and n <= 13:
                tests[key] = sign_flip_wilcoxon(n, nz, ranks)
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

    Parameters
    ----------
    values : array_like, shape (n,)
        Finite values (a metric over seeds), in the metric's unit.
    confidence : float, default 0.95
        Level of the interval.

    Returns
    -------
    (float, float)
        ``(mean, half_width)``, in the unit of `values`.

    Examples
    --------
    >>> mean, half = mean_ci([1.0, 2.0, 3.0])     # t(0.975, 2) * 1 / sqrt(3)
    >>> mean, round(half, 4)
    (2.0, 2.4841)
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

    Examples
    --------
    >>> rows = [{"scenario": "line", "controller": c, "noise": "low",
    ...          "seed": s, "metric": "IAE_D", "value": v + 0.5 * (c == "fl1")}
    ...         for c in ("zfl", "fl1")
    ...         for s, v in enumerate([1.0, 1.2, 0.9, 1.1, 1.05])]
    >>> (row,) = compare(rows, "zfl", ["fl1"], n_resamples=999)
    >>> row["b"], round(row["mean_diff"], 6), row["a_lower"]    # m·s
    ('fl1', -0.5, 5)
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
