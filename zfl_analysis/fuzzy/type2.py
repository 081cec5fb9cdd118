"""Interval type-2 zero-order Sugeno inference (the FL-T2 baseline).

Footprint of uncertainty (FOU) of every antecedent term, from its type-1
triangle ``(a1, a2, a3)`` of the rule file:

* upper MF = the type-1 triangle itself;
* lower MF = the same core ``a2`` with each existing foot moved inward by
  ``rho`` times that side's width, ``(a1 + rho (a2 - a1), a2, a3 - rho (a3 - a2))``
  (a shoulder side has width 0 and does not move), scaled to height ``h_L``.

Rule firing intervals use the product t-norm,
``f_lower = prod_j h_L mu_L,j(x_j)`` and ``f_upper = prod_j mu_U,j(x_j)``.
Consequents are crisp (the GMIR of each consequent triangle), so the
type-reduced set of output ``o`` is the interval ``[y_l, y_r]`` with

    y_l = min over weights f_i in [f_lower_i, f_upper_i] of sum f c / sum f
    y_r = max over the same,

and the crisp output is ``(y_l + y_r) / 2``.  Three exact ways to compute
``[y_l, y_r]`` are provided, each on batches ``(N, n)`` with ``c`` sorted
ascending along the last axis:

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

With Ruspini antecedent partitions and a complete rule grid (the paper's
rule base), the upper MFs are the type-1 Ruspini MFs, so at most ``2**m``
rules (the corners of one grid cell) have a non-zero firing interval; the
engine then works on those corners only, with the sort order of each cell's
corner consequents computed once at construction.  Other rule bases go
through the dense form over all rules, pre-sorted per output.
"""
from bisect import bisect_left, bisect_right
from itertools import product
import math

import numpy as np

from .sets import membership

#: Type reducers known to :class:`IntervalType2Inference`.
TYPE_REDUCERS = ("km", "ekm", "exhaustive")

_CHUNK = 8192
_EPS = float(np.finfo(float).eps)
#: Batches smaller than this take the per-observation path.
_SMALL_BATCH = 16
#: Observations per chunk on the grid-cell batch path, per reducer: small
#: enough for the temporaries to stay in cache, large enough to amortise the
#: per-call cost of KM's iterations (measured, N = 1e5).
_SPARSE_CHUNK = {"km": 16384, "ekm": 4096, "exhaustive": 4096}


# ------------------------------------------------------------------ the FOU
def check_fou(fou_shrink, lower_height):
    """Validate the FOU parameters; return them as floats.

    Raises
    ------
    TypeError
        If a parameter is not a real number.
    ValueError
        Unless ``0 <= fou_shrink < 1`` and ``0 < lower_height <= 1``.
    """
    out = []
    for value, name, ok, want in (
            (fou_shrink, "fou_shrink (rho)", lambda v: 0.0 <= v < 1.0, "0 <= rho < 1"),
            (lower_height, "lower_height (h_L)", lambda v: 0.0 < v <= 1.0,
             "0 < h_L <= 1")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer,
                                                              np.floating)):
            raise TypeError(f"{name} must be a real number, got {value!r}")
        v = float(value)
        if not (math.isfinite(v) and ok(v)):
            raise ValueError(f"{name} must satisfy {want}, got {value!r}")
        out.append(v)
    return tuple(out)


def lower_triangles(triangles, fou_shrink=0.25):
    """Lower-MF triangles of the FOU (unit height; the height is separate).

    Each existing foot of ``(a1, a2, a3)`` moves inward by `fou_shrink` times
    that side's width: ``(a1 + rho (a2 - a1), a2, a3 - rho (a3 - a2))``.

    Parameters
    ----------
    triangles : array_like, shape (..., 3)
        The upper (type-1) triangles.
    fou_shrink : float in [0, 1)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    rho, _ = check_fou(fou_shrink, 1.0)
    tri = np.asarray(triangles, dtype=float)
    out = tri.copy()
    out[..., 0] = tri[..., 0] + rho * (tri[..., 1] - tri[..., 0])
    out[..., 2] = tri[..., 2] - rho * (tri[..., 2] - tri[..., 1])
    return out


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


_BATCH_REDUCERS = {"km": _km, "ekm": _ekm, "exhaustive": _exhaustive}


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


# ------------------------------------------ scalar reducers (few rules, lists)
# c sorted ascending, every f_upper > 0; plain floats, for the per-step path.
def _search_py(c, mean, k, left):
    """Scalar twin of :func:`_switch_search` (c sorted, every f_upper > 0)."""
    n = len(c)
    lo, hi = (1, n) if left else (0, n - 1)
    delta = (2 * n + 4) * _EPS * max(abs(c[0]), abs(c[-1]))
    y = mean(k)
    for _ in range(2 * n + 4):
        ka = min(max(bisect_left(c, y - delta), lo), hi)
        kb = min(max(bisect_right(c, y + delta), lo), hi)
        ya = y if ka == k else mean(ka)
        kn, yn = ka, ya
        if kb != ka:
            yb = y if kb == k else mean(kb)
            if (yb < ya) if left else (yb > ya):
                kn, yn = kb, yb
        if kn == k or not ((yn < y) if left else (yn > y)):
            break
        k, y = kn, yn
    return y


def _km_py(c, fl, fu):
    n = len(c)
    if n == 1:
        return c[0], c[0]
    num = den = 0.0
    for ci, a, b in zip(c, fl, fu):
        num += ci * (a + b)
        den += a + b
    y0 = num / den

    def mean_l(k):                     # the first k rules take f_upper
        num = den = 0.0
        for i in range(n):
            w = fu[i] if i < k else fl[i]
            num += c[i] * w
            den += w
        return num / den if den > 0 else math.inf

    def mean_r(k):                     # the first k rules take f_lower
        num = den = 0.0
        for i in range(n):
            w = fl[i] if i < k else fu[i]
            num += c[i] * w
            den += w
        return num / den if den > 0 else -math.inf

    yl = _search_py(c, mean_l, min(max(bisect_right(c, y0), 1), n), True)
    yr = _search_py(c, mean_r, min(bisect_left(c, y0), n - 1), False)
    return yl, yr


def _tables_py(c, fl, fu):
    """Prefix (i < k) and suffix (i >= k) sums for k = 0..n, as lists."""
    PU, PCU, PL, PCL = [0.0], [0.0], [0.0], [0.0]
    for ci, a, b in zip(c, fl, fu):
        PU.append(PU[-1] + b)
        PCU.append(PCU[-1] + ci * b)
        PL.append(PL[-1] + a)
        PCL.append(PCL[-1] + ci * a)
    SU, SCU, SL, SCL = [0.0], [0.0], [0.0], [0.0]
    for ci, a, b in zip(reversed(c), reversed(fl), reversed(fu)):
        SU.append(SU[-1] + b)
        SCU.append(SCU[-1] + ci * b)
        SL.append(SL[-1] + a)
        SCL.append(SCL[-1] + ci * a)
    return (PU, PCU, PL, PCL, SU[::-1], SCU[::-1], SL[::-1], SCL[::-1])


def _ekm_py(c, fl, fu):
    n = len(c)
    if n == 1:
        return c[0], c[0]
    PU, PCU, PL, PCL, SU, SCU, SL, SCL = _tables_py(c, fl, fu)

    def mean_l(k):
        d = PU[k] + SL[k]
        return (PCU[k] + SCL[k]) / d if d > 0 else math.inf

    def mean_r(k):
        d = PL[k] + SU[k]
        return (PCL[k] + SCU[k]) / d if d > 0 else -math.inf

    yl = _search_py(c, mean_l, min(max(int(math.floor(n / 2.4 + 0.5)), 1), n), True)
    yr = _search_py(c, mean_r, min(int(math.floor(n / 1.7 + 0.5)), n - 1), False)
    return yl, yr


def _exhaustive_py(c, fl, fu):
    if len(c) == 1:
        return c[0], c[0]
    PU, PCU, PL, PCL, SU, SCU, SL, SCL = _tables_py(c, fl, fu)
    yl, yr = math.inf, -math.inf
    for k in range(len(c) + 1):
        d = PU[k] + SL[k]
        if d > 0:
            yl = min(yl, (PCU[k] + SCL[k]) / d)
        d = PL[k] + SU[k]
        if d > 0:
            yr = max(yr, (PCL[k] + SCU[k]) / d)
    return yl, yr


_SCALAR_REDUCERS = {"km": _km_py, "ekm": _ekm_py, "exhaustive": _exhaustive_py}


# ------------------------------------------------------------------ engine
class IntervalType2Inference:
    """Interval type-2 zero-order Sugeno inference over a rule base.

    Parameters
    ----------
    rule_base : RuleBase
    type_reducer : {"km", "ekm", "exhaustive"}, default "km"
        Karnik-Mendel (switch-index termination), enhanced KM, or the
        exhaustive switch-point formula.  All three are exact; they differ
        only in rounding and speed.
    fou_shrink : float in [0, 1), default 0.25
        rho: each foot of a lower MF moves inward by this fraction of its
        side's width.
    lower_height : float in (0, 1], default 0.5
        h_L: height of every lower MF.
    consequents : array_like, shape (n, p), optional
        Crisp rule consequents; default the GMIR of each consequent triangle.

    Notes
    -----
    Observations are in the rule base's units; inputs are clipped to each
    variable's universe (the span of its cores), as for the type-1 engine.
    ``fou_shrink=0, lower_height=1`` collapses the FOU and gives the type-1
    map.
    """

    def __init__(self, rule_base, type_reducer="km", fou_shrink=0.25,
                 lower_height=0.5, consequents=None):
        if not isinstance(type_reducer, str) or type_reducer not in TYPE_REDUCERS:
            raise ValueError(f"unknown type reducer {type_reducer!r}; choose one "
                             "of " + ", ".join(repr(m) for m in TYPE_REDUCERS))
        self.fou_shrink, self.lower_height = check_fou(fou_shrink, lower_height)
        self.type_reducer = type_reducer
        self.rule_base = rule_base
        n, p = rule_base.n_rules, len(rule_base.outputs)
        C = (rule_base.consequent_values() if consequents is None
             else np.asarray(consequents, dtype=float))
        if C.shape != (n, p):
            raise ValueError(f"consequents must have shape {(n, p)}, got {C.shape}")
        if not np.all(np.isfinite(C)):
            raise ValueError("consequents must be finite")
        self.consequents = C
        self._reduce = _BATCH_REDUCERS[type_reducer]
        self._reduce_one = _SCALAR_REDUCERS[type_reducer]
        inputs = rule_base.inputs
        self._lo = np.array([v.universe[0] for v in inputs])
        self._hi = np.array([v.universe[1] for v in inputs])
        self.upper_triangles = tuple(np.array(v.triangles) for v in inputs)
        self.lower_triangles = tuple(lower_triangles(t, self.fou_shrink)
                                     for t in self.upper_triangles)
        self._ante = [np.array(rule_base.antecedents[:, j]) for j in range(len(inputs))]
        # dense path: rules pre-sorted by consequent, once per output
        self._order = [np.argsort(C[:, o], kind="stable") for o in range(p)]
        self._c_sorted = [C[order, o] for o, order in enumerate(self._order)]
        # sparse (grid-cell) path
        self.sparse = (rule_base.grid_order() is not None
                       and all(v.is_ruspini() for v in inputs))
        if self.sparse:
            self._setup_cells()

    # ------------------------------------------------------------ set-up
    def _setup_cells(self):
        rb, C = self.rule_base, self.consequents
        sizes = [v.n_terms for v in rb.inputs]
        m, p = len(sizes), C.shape[1]
        grid = np.empty(sizes + [p])
        grid[tuple(rb.antecedents.T)] = C
        bits = np.array(list(product((0, 1), repeat=m)), dtype=int)   # (2^m, m)
        cell_sizes = [s - 1 for s in sizes]
        cells = np.array(list(product(*[range(s) for s in cell_sizes])), dtype=int)
        corner_c = np.stack([grid[tuple((cells + b).T)] for b in bits], axis=1)
        # (n_cells, 2^m, p): consequent of every corner of every cell
        order = np.argsort(corner_c, axis=1, kind="stable")
        self._bits = bits
        self._cell_sizes = cell_sizes
        # rule-major tables (2^m, n_cells) for the batch path
        self._cell_order = [np.ascontiguousarray(order[:, :, o].T) for o in range(p)]
        self._cell_c = [np.ascontiguousarray(
            np.take_along_axis(corner_c[:, :, o], order[:, :, o], axis=1).T)
            for o in range(p)]
        self._cores = [np.array(v.cores) for v in rb.inputs]
        self._cores_list = [c.tolist() for c in self._cores]
        self._lo_list, self._hi_list = self._lo.tolist(), self._hi.tolist()
        strides = np.cumprod([1] + cell_sizes[::-1])[:-1][::-1]
        self._cell_strides = strides
        self._strides_list = strides.tolist()
        self._cell_tables = [
            [(self._cell_order[o][:, q].tolist(), self._cell_c[o][:, q].tolist())
             for o in range(p)] for q in range(len(cells))]

    # ---------------------------------------------------------- firing
    def _firing(self, X):
        """Rule-major firing intervals (n, N) of a clipped batch."""
        N, n = X.shape[0], self.rule_base.n_rules
        fl, fu = np.ones((n, N)), np.ones((n, N))
        h = self.lower_height
        for j, (up, lo, a) in enumerate(zip(self.upper_triangles,
                                            self.lower_triangles, self._ante)):
            fu *= membership(up[:, None, :], X[:, j])[a]
            fl *= (h * membership(lo[:, None, :], X[:, j]))[a]
        return np.minimum(fl, fu), fu

    def firing_intervals(self, X):
        """Firing intervals of every rule, in rule order.

        Parameters
        ----------
        X : array_like, shape (N, m)
            Observations in the rule base's units (clipped to the universes).

        Returns
        -------
        f_lower, f_upper : ndarray, shape (N, n)
            ``prod_j h_L mu_L`` and ``prod_j mu_U`` (``f_lower <= f_upper``).
        """
        X = np.clip(np.asarray(X, dtype=float), self._lo, self._hi)
        fl, fu = self._firing(X)
        return fl.T, fu.T

    def _corner_firing(self, X):
        """Cell index (N,) and corner firing intervals (2^m, N) of a clipped batch."""
        N = X.shape[0]
        rho, h = self.fou_shrink, self.lower_height
        inv = 1.0 / (1.0 - rho)
        nc = self._bits.shape[0]
        U, L = np.ones((nc, N)), np.ones((nc, N))
        cid = np.zeros(N, dtype=int)
        for j, c in enumerate(self._cores):
            k = np.clip(np.searchsorted(c, X[:, j], side="right") - 1, 0, len(c) - 2)
            s = (X[:, j] - c[k]) / (c[k + 1] - c[k])
            u = np.stack([1.0 - s, s])
            # falling side of term k and rising side of term k+1, feet moved in
            lw = h * np.stack([np.maximum(0.0, 1.0 - s * inv),
                               np.maximum(0.0, (s - rho) * inv)])
            b = self._bits[:, j]
            U *= u[b]
            L *= lw[b]
            cid += k * self._cell_strides[j]
        return cid, np.minimum(L, U), U

    # --------------------------------------------------------- evaluation
    def _dense_interval(self, X, reduce):
        """y_l, y_r (N, p) over all rules, pre-sorted per output; X clipped."""
        N, p = X.shape[0], self.consequents.shape[1]
        yl, yr = np.empty((N, p)), np.empty((N, p))
        for i in range(0, N, _CHUNK):
            fl, fu = self._firing(X[i:i + _CHUNK])
            dead = ~np.any(fu > 0, axis=0)
            if np.any(dead):
                raise ValueError(
                    f"no rule of {self.rule_base.source} fires for observation "
                    f"{X[i + int(np.argmax(dead))].tolist()} (the antecedent "
                    "terms leave a gap)")
            for o, (order, c) in enumerate(zip(self._order, self._c_sorted)):
                yl[i:i + _CHUNK, o], yr[i:i + _CHUNK, o] = reduce(
                    c[:, None], fl[order], fu[order])
        return yl, yr

    def general(self, X, type_reducer=None):
        """The dense form over all rules (reference path), (N, m) -> (N, p).

        `type_reducer` overrides the engine's reducer for this call.
        """
        reduce = self._reduce
        if type_reducer is not None:
            if type_reducer not in TYPE_REDUCERS:
                raise ValueError(f"unknown type reducer {type_reducer!r}; choose "
                                 "one of " + ", ".join(map(repr, TYPE_REDUCERS)))
            reduce = _BATCH_REDUCERS[type_reducer]
        X = np.clip(np.asarray(X, dtype=float), self._lo, self._hi)
        yl, yr = self._dense_interval(X, reduce)
        return 0.5 * (yl + yr)

    def interval(self, X):
        """Type-reduced intervals ``(y_l, y_r)``, each (N, p), for X (N, m)."""
        X = np.clip(np.asarray(X, dtype=float), self._lo, self._hi)
        if not self.sparse:
            return self._dense_interval(X, self._reduce)
        N, p = X.shape[0], self.consequents.shape[1]
        if N < _SMALL_BATCH:            # numpy's fixed costs dominate: per point
            pairs = [self._interval_one(x) for x in X.tolist()]
            return (np.array([a for a, _ in pairs]).reshape(N, p),
                    np.array([b for _, b in pairs]).reshape(N, p))
        yl, yr = np.empty((N, p)), np.empty((N, p))
        # in chunks: small temporaries stay in cache and are reused instead
        # of page-faulting fresh memory on every call
        step = _SPARSE_CHUNK[self.type_reducer]
        for i in range(0, N, step):
            cid, L, U = self._corner_firing(X[i:i + step])
            for o in range(p):
                order = self._cell_order[o][:, cid]
                yl[i:i + step, o], yr[i:i + step, o] = self._reduce(
                    self._cell_c[o][:, cid], np.take_along_axis(L, order, axis=0),
                    np.take_along_axis(U, order, axis=0))
        return yl, yr

    def __call__(self, X):
        """Outputs ``(y_l + y_r) / 2`` for observations X (N, m) -> (N, p)."""
        yl, yr = self.interval(X)
        return 0.5 * (yl + yr)

    def _interval_one(self, x):
        """(y_l list, y_r list) of one observation on the grid-cell path."""
        rho, h = self.fou_shrink, self.lower_height
        inv = 1.0 / (1.0 - rho)
        U, L, cid = [1.0], [1.0], 0
        for xj, lo, hi, c, stride in zip(x, self._lo_list, self._hi_list,
                                         self._cores_list, self._strides_list):
            xj = min(max(xj, lo), hi)
            k = min(max(bisect_right(c, xj) - 1, 0), len(c) - 2)
            s = (xj - c[k]) / (c[k + 1] - c[k])
            l0 = 1.0 - s * inv
            l0 = h * l0 if l0 > 0.0 else 0.0
            l1 = (s - rho) * inv
            l1 = h * l1 if l1 > 0.0 else 0.0
            U = [a * b for a in U for b in (1.0 - s, s)]
            L = [a * b for a in L for b in (l0, l1)]
            cid += k * stride
        reduce = self._reduce_one
        yls, yrs = [], []
        for order, cs in self._cell_tables[cid]:
            c, fl, fu = [], [], []
            for q, cq in zip(order, cs):
                uq = U[q]
                if uq > 0.0:            # rules with a zero firing interval drop out
                    lq = L[q]
                    c.append(cq)
                    fl.append(lq if lq < uq else uq)
                    fu.append(uq)
            yl, yr = reduce(c, fl, fu)
            yls.append(yl)
            yrs.append(yr)
        return yls, yrs

    def evaluate_one(self, x):
        """Outputs for one observation (sequence of m floats) -> list.

        Works on the at most ``2**m`` rules of the observation's grid cell,
        drops those with zero firing, and type-reduces the rest in plain
        Python (same algorithm and sort order as the batch path).
        """
        if not self.sparse:
            return self(np.asarray(x, dtype=float)[None])[0].tolist()
        yls, yrs = self._interval_one(x)
        return [0.5 * (a + b) for a, b in zip(yls, yrs)]


__all__ = ["IntervalType2Inference", "TYPE_REDUCERS", "km_type_reduction",
           "ekm_type_reduction", "exhaustive_type_reduction", "type_reduction",
           "lower_triangles", "check_fou"]
