"""Type reduction of interval firing strengths with crisp consequents.

For rules with crisp consequents ``c_i`` and firing intervals
``[f_lower_i, f_upper_i]`` the type-reduced set is the interval
``[y_l, y_r]`` with

    y_l = min over weights f_i in [f_lower_i, f_upper_i] of sum f c / sum f
    y_r = max over the same.

Three exact ways to compute ``[y_l, y_r]`` are provided, each on batches
``(N, n)`` with ``c`` sorted ascending along the last axis:

* :func:`km_type_reduction` -- Karnik-Mendel, terminating when the switch
  index stops changing (not on a tolerance);
* :func:`ekm_type_reduction` -- enhanced KM (Wu & Mendel 2009): Mendel's
  start points ``round(n/2.4)``, ``round(n/1.7)`` and incremental sums;
* :func:`exhaustive_type_reduction` -- the switch-point formula evaluated at
  every ``k = 0..n`` with cumulative sums, min / max over ``k``.

Switch index convention: for ``y_l`` the first ``k`` rules (in ascending
``c``) take ``f_upper`` and the rest ``f_lower``, ``k = #{i: c_i <= y}``; for
``y_r`` the first ``k`` take ``f_lower``, ``k = #{i: c_i < y}``.  ``k`` is
clamped so that the group carrying ``f_upper`` contains a fired rule (a
positive denominator).  Rounding guard (a no-op in exact arithmetic): a
consequent within y's rounding error may lie on either side of the exact y,
so each step evaluates the switch points with all such consequents on
either side and takes the better, moving only on a strict improvement (no
cycling); with weights that span many decades, stopping on the wrong side
of a consequent that y rounds onto can be far off.  Sums of weights are
formed from like-signed terms only (prefix sums from the left, suffix sums
from the right), never as a total minus a prefix.

The plain-Python twins for the per-observation path of
:class:`~.type2.IntervalType2Inference` are in :mod:`.type_reduction_scalar`.
Nothing here knows about rule bases: the reducers are usable alone.
"""
import math

import numpy as np

#: Type reducers known to :class:`~.type2.IntervalType2Inference`.
TYPE_REDUCERS = ("km", "ekm", "exhaustive")

_EPS = float(np.finfo(float).eps)


# ---------------------------------------------------- type reduction: checks
def _prepare(c, f_lower, f_upper, presorted, what):
    """Arrays (N, n) for the public type reducers, validated."""
    fl = np.asarray(f_lower, dtype=float)
    fu = np.asarray(f_upper, dtype=float)
    cc = np.asarray(c, dtype=float)
    if fl.shape != fu.shape or fl.ndim not in (1, 2) or fl.shape[-1] == 0:
        raise ValueError(
            f"{what}: f_lower and f_upper must have the same shape (n,) or "
            f"(N, n) with n >= 1, got {fl.shape} and {fu.shape}")
    if cc.shape not in (fl.shape, fl.shape[-1:]):
        raise ValueError(
            f"{what}: c must have shape {fl.shape[-1:]} or {fl.shape}, got "
            f"{cc.shape}")
    single = fl.ndim == 1
    fl, fu = np.atleast_2d(fl), np.atleast_2d(fu)
    for arr, name in ((cc, "c"), (fl, "f_lower"), (fu, "f_upper")):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{what}: {name} must be finite")
    if np.any(fl < 0) or np.any(fl > fu):
        bad = np.argwhere((fl < 0) | (fl > fu))[0]
        raise ValueError(
            f"{what}: firing intervals must satisfy 0 <= f_lower <= f_upper; "
            f"row {bad[0]}, rule {bad[1]}: [{fl[tuple(bad)]!r}, "
            f"{fu[tuple(bad)]!r}]")
    dead = ~np.any(fu > 0, axis=1)
    if np.any(dead):
        raise ValueError(
            f"{what}: row {int(np.argmax(dead))} has no rule with a positive "
            "upper firing strength (the output is undefined)")
    # weighted means are scale-free: bring each row's largest f_upper into
    # [0.5, 1) by an exact power of two, so tiny rows cannot underflow; what
    # is then below the normal range (< 2.2e-308 of the row's largest) is 0
    _, e = np.frexp(fu.max(axis=1, keepdims=True))
    fl, fu = np.ldexp(fl, -e), np.ldexp(fu, -e)
    tiny = np.finfo(float).tiny
    fl[fl < tiny] = 0.0
    fu[fu < tiny] = 0.0
    cc = np.broadcast_to(cc, fl.shape)
    if presorted:
        if np.any(np.diff(cc, axis=1) < 0):
            raise ValueError(
                f"{what}: c must be sorted ascending along the last axis; "
                "pass presorted=False to sort it")
    else:
        order = np.argsort(cc, axis=1, kind="stable")
        cc = np.take_along_axis(cc, order, axis=1)
        fl = np.take_along_axis(fl, order, axis=1)
        fu = np.take_along_axis(fu, order, axis=1)
    # the engines work rule-major, (n, N)
    return (np.ascontiguousarray(cc.T), np.ascontiguousarray(fl.T),
            np.ascontiguousarray(fu.T), single)


def _result(yl, yr, single):
    if single:
        return float(yl[0]), float(yr[0])
    return yl, yr


# The batch engines below work rule-major: arrays of shape (n, N), one
# column per observation, so every reduction over the rules runs over long
# contiguous rows.  c is (n, N) or (n, 1) (consequents shared by all
# observations), sorted ascending along axis 0; every column has a rule
# with f_upper > 0.
def _sum_tables(c, fl, fu):
    """Prefix sums (over i < k) and suffix sums (over i >= k), (n + 1, N)."""
    n, N = fl.shape

    # row by row: np.cumsum along axis 0 is many times slower for small n
    def prefix(x):
        out = np.empty((n + 1, N))
        out[0] = 0.0
        for i in range(n):
            np.add(out[i], x[i], out=out[i + 1])
        return out

    def suffix(x):
        out = np.empty((n + 1, N))
        out[n] = 0.0
        for i in range(n - 1, -1, -1):
            np.add(out[i + 1], x[i], out=out[i])
        return out

    cu, cl = c * fu, c * fl
    return {"PU": prefix(fu), "PCU": prefix(cu), "PL": prefix(fl), "PCL": prefix(cl),
            "SU": suffix(fu), "SCU": suffix(cu), "SL": suffix(fl), "SCL": suffix(cl)}


def _exhaustive(c, fl, fu):
    """Exact [y_l, y_r] by the switch-point formula at every k (c sorted).

    y_l = min_k (sum_{i<k} c f_up + sum_{i>=k} c f_lo) / (same without c),
    y_r = max_k (sum_{i<k} c f_lo + sum_{i>=k} c f_up) / (...), over the
    k = 0..n with a positive denominator.  Prefix sums from the left and
    suffix sums from the right (no total-minus-prefix cancellation).
    """
    T = _sum_tables(c, fl, fu)
    num_l, den_l = T["PCU"] + T["SCL"], T["PU"] + T["SL"]
    num_r, den_r = T["PCL"] + T["SCU"], T["PL"] + T["SU"]
    # a zero denominator has a zero numerator (all its weights are 0): the
    # 0/0 = NaN is skipped by fmin / fmax
    with np.errstate(divide="ignore", invalid="ignore"):
        yl = np.fmin.reduce(num_l / den_l, axis=0)
        yr = np.fmax.reduce(num_r / den_r, axis=0)
    return yl, yr


def _switch_search(left, K0, mean, data, lo, hi):
    """The switch-point iteration shared by KM and EKM, all columns at once.

    ``mean(K, data)`` is y at switch points K (KM: recomputed from the
    weights; EKM: from the prefix / suffix tables); ``data["C"]`` holds the
    sorted consequents and ``data["DELTA"]`` the rounding band of y (below).
    Step: the next switch point is k' = #{c <= y} (y_l) or #{c < y} (y_r),
    clamped to [lo, hi]; stop when it repeats -- the switch index, not a
    tolerance.

    Floating-point safeguards, no-ops in exact arithmetic (where every KM
    step improves y and the band is empty): y carries a rounding error of at
    most delta = (2n + 4) eps max|c|, so a consequent within delta of y may
    lie on either side of the exact y.  Each step therefore evaluates both
    switch points, with every such consequent on the lower side
    (#{c < y - delta}) and on the upper side (#{c <= y + delta}), and takes
    the better; a move is made only if it strictly improves y, so rounding
    can neither cycle nor make things worse.  (Stopping on the wrong side of
    a consequent that y rounds onto can be far off when the weights span
    many decades.)  Converged columns are recomputed (idempotently) until at
    most a quarter of the working set still moves; then the working set is
    compacted.

    Returns y (N,) and the number of switch points visited per column.
    """
    N = lo.shape[0]
    n = data["C"].shape[0]

    def better(a, b):
        return a < b if left else a > b

    K = K0
    Y = mean(K, data)
    y = Y.copy()
    iters = np.ones(N, dtype=int)
    ids = np.arange(N)
    for _ in range(2 * n + 4):
        C, delta = data["C"], data["DELTA"][0]
        Ka = np.clip((C < Y - delta).sum(axis=0), lo, hi)
        Kb = np.clip((C <= Y + delta).sum(axis=0), lo, hi)
        Ya = np.where(Ka == K, Y, mean(Ka, data))
        split = Kb != Ka
        if split.any():
            Yb = np.where(Kb == K, Y, mean(Kb, data))
            take_b = split & better(Yb, Ya)
            Kn, Yn = np.where(take_b, Kb, Ka), np.where(take_b, Yb, Ya)
        else:
            Kn, Yn = Ka, Ya
        active = (Kn != K) & better(Yn, Y)
        K = np.where(active, Kn, K)
        Y = np.where(active, Yn, Y)
        y[ids] = Y
        iters[ids[active]] += 1
        n_active = int(active.sum())
        if n_active == 0:
            break
        if n_active <= active.size // 4:     # compact the working set
            keep = np.flatnonzero(active)
            ids, K, Y, lo, hi = ids[keep], K[keep], Y[keep], lo[keep], hi[keep]
            data = {key: (v if v.shape[1] == 1 else np.take(v, keep, axis=1))
                    for key, v in data.items()}
    return y, iters


def _rounding_band(c):
    """delta = (2n + 4) eps max|c| per column, shape (1, N) or (1, 1)."""
    n = c.shape[0]
    return (2 * n + 4) * _EPS * np.abs(c).max(axis=0, keepdims=True)


def _bounds(fu, left):
    """Admissible switch points: the f_upper group must hold a fired rule."""
    n, N = fu.shape
    fired = fu > 0
    if left:                                  # first k upper: k > first fired
        return np.argmax(fired, axis=0) + 1, np.full(N, n)
    return np.zeros(N, int), n - 1 - np.argmax(fired[::-1], axis=0)


def _km_mean(left):
    def mean(K, d):
        C, FL, FU = d["C"], d["FL"], d["FU"]
        n = FL.shape[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            if n > 8:
                first_group = np.arange(n)[:, None] < K
                w = (np.where(first_group, FU, FL) if left
                     else np.where(first_group, FL, FU))
                return (C * w).sum(axis=0) / w.sum(axis=0)
            # few rules: row by row is several times faster than 2-D where
            num = den = 0.0
            for i in range(n):
                first_group = i < K
                w = (np.where(first_group, FU[i], FL[i]) if left
                     else np.where(first_group, FL[i], FU[i]))
                num = num + C[i] * w
                den = den + w
            return num / den
    return mean


def _km(c, fl, fu, return_iterations=False):
    """Karnik-Mendel on sorted rule-major (n, N) arrays, all columns at once.

    Start: the mean with the mid-point weights (f_lower + f_upper) / 2 gives
    the first switch point; every step recomputes y from the weights.
    """
    w = fl + fu                      # the mid-point weights, times 2
    y0 = (c * w).sum(axis=0) / w.sum(axis=0)
    data = {"C": c, "DELTA": _rounding_band(c), "FL": fl, "FU": fu}
    out = []
    for left in (True, False):
        lo, hi = _bounds(fu, left)
        K0 = np.clip(((c <= y0) if left else (c < y0)).sum(axis=0), lo, hi)
        out.append(_switch_search(left, K0, _km_mean(left), data, lo, hi))
    (yl, il), (yr, ir) = out
    if return_iterations:
        return yl, yr, il, ir
    return yl, yr


def _ekm(c, fl, fu):
    """Enhanced KM (Wu & Mendel) on sorted rule-major (n, N) arrays.

    Start switch points round(n / 2.4) (y_l) and round(n / 1.7) (y_r),
    rounded half up as MATLAB's round().  EKM's incremental update
    a' = a + s sum_{min(k,k') <= i < max(k,k')} c_i (f_up_i - f_lo_i)
    (likewise b) is carried out on its two parts, the upper-weight sum over
    the first group and the lower-weight sum over the second, each held as
    a prefix / suffix table, a(k) = PCU[k] + SCL[k], b(k) = PU[k] + SL[k]
    for y_l: mathematically the same update, O(1) per step and column, and
    b is a sum of non-negative terms (no cancellation, which the literal
    update suffers when weights span many decades).
    """
    n, N = fl.shape
    T = _sum_tables(c, fl, fu)
    out = []
    for left, start, keys in ((True, 2.4, ("PCU", "SCL", "PU", "SL")),
                              (False, 1.7, ("PCL", "SCU", "PL", "SU"))):
        lo, hi = _bounds(fu, left)
        data = {"C": c, "DELTA": _rounding_band(c), **{k: T[k] for k in keys}}
        a1, a2, b1, b2 = keys

        def mean(K, d, a1=a1, a2=a2, b1=b1, b2=b2):
            j = np.arange(K.shape[0])
            with np.errstate(divide="ignore", invalid="ignore"):
                return (d[a1][K, j] + d[a2][K, j]) / (d[b1][K, j] + d[b2][K, j])

        K0 = np.clip(np.full(N, math.floor(n / start + 0.5)), lo, hi)
        out.append(_switch_search(left, K0, mean, data, lo, hi)[0])
    return tuple(out)


#: Batch engines on sorted rule-major (n, N) arrays, by reducer name.
BATCH_REDUCERS = {"km": _km, "ekm": _ekm, "exhaustive": _exhaustive}


def km_type_reduction(c, f_lower, f_upper, *, presorted=True,
                      return_iterations=False):
    """Karnik-Mendel type reduction of interval firing strengths.

    Parameters
    ----------
    c : array_like, shape (n,) or (N, n)
        Crisp rule consequents, sorted ascending along the last axis (unless
        ``presorted=False``).
    f_lower, f_upper : array_like, shape (n,) or (N, n)
        Firing intervals, ``0 <= f_lower <= f_upper``, each row with a
        positive ``f_upper``.  Each row is rescaled by a power of two (exact)
        so that its largest ``f_upper`` lies in [0.5, 1); strengths that are
        then below the normal floating-point range (below ~2.2e-308 times
        the row's largest) count as 0.
    presorted : bool, default True
        If False, each row is sorted by ``c`` first (stable).
    return_iterations : bool, default False
        Also return the number of KM iterations of each row for y_l and y_r.

    Returns
    -------
    y_l, y_r : ndarray, shape (N,), or floats for 1-D input
        (then ``it_l, it_r`` if `return_iterations`).

    Notes
    -----
    Starts from the mean with weights ``(f_lower + f_upper) / 2`` and stops
    when the switch index repeats, so the result is the exact fixed point
    (no tolerance).  All rows iterate together; a row leaves the loop when
    its switch index is stable.
    """
    cc, fl, fu, single = _prepare(c, f_lower, f_upper, presorted, "KM")
    yl, yr, il, ir = _km(cc, fl, fu, return_iterations=True)
    out = _result(yl, yr, single)
    if return_iterations:
        return out + ((int(il[0]), int(ir[0])) if single else (il, ir))
    return out


def ekm_type_reduction(c, f_lower, f_upper, *, presorted=True):
    """Enhanced Karnik-Mendel (Wu & Mendel 2009) type reduction.

    Same arguments and result as :func:`km_type_reduction`.  Start switch
    points ``round(n / 2.4)`` (y_l) and ``round(n / 1.7)`` (y_r), rounded half
    up as in the original; the sums are updated incrementally,
    ``a += s * sum c (f_upper - f_lower)`` over the rules whose weight
    switched, and the iteration stops when the switch index repeats.
    """
    cc, fl, fu, single = _prepare(c, f_lower, f_upper, presorted, "EKM")
    return _result(*_ekm(cc, fl, fu), single)


def exhaustive_type_reduction(c, f_lower, f_upper, *, presorted=True):
    """Exact type reduction by the switch-point formula at every k.

    ``y_l = min_k [sum_{i<=k} c_i f_up_i + sum_{i>k} c_i f_lo_i] /
    [sum_{i<=k} f_up_i + sum_{i>k} f_lo_i]`` and ``y_r`` the max with the
    roles of the bounds swapped, over ``k = 0..n`` with a positive
    denominator (c sorted).  Non-iterative and exact; the reference for KM
    and EKM.  Same arguments and result as :func:`km_type_reduction`.
    """
    cc, fl, fu, single = _prepare(c, f_lower, f_upper, presorted, "exhaustive")
    return _result(*_exhaustive(cc, fl, fu), single)


def type_reduction(c, f_lower, f_upper, method="km", *, presorted=True):
    """``[y_l, y_r]`` by the named method (``"km"``, ``"ekm"``, ``"exhaustive"``)."""
    if method not in TYPE_REDUCERS:
        raise ValueError(f"unknown type reducer {method!r}; choose one of "
                         + ", ".join(repr(m) for m in TYPE_REDUCERS))
    fn = {"km": km_type_reduction, "ekm": ekm_type_reduction,
          "exhaustive": exhaustive_type_reduction}[method]
    return fn(c, f_lower, f_upper, presorted=presorted)



__all__ = ["TYPE_REDUCERS", "km_type_reduction", "ekm_type_reduction",
           "exhaustive_type_reduction", "type_reduction"]
