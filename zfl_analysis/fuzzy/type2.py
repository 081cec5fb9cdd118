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
positive denominator), and the iterations use the monotonicity of KM
(``y_l`` never increases, ``y_r`` never decreases) so that rounding at a tie
can never make them cycle.  A converged KM / EKM also evaluates the
neighbouring switch point once: when y(k) rounds onto c_k the stop test
cannot tell on which side of c_k the exact y lies, and with weights that
span many decades stopping there can be far off (a no-op in exact
arithmetic).  Sums of weights are formed from like-signed terms only
(prefix sums from the left, suffix sums from the right), never as a total
minus a prefix.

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
    # [0.5, 1) by an exact power of two, so tiny rows cannot underflow
    _, e = np.frexp(fu.max(axis=1, keepdims=True))
    fl, fu = np.ldexp(fl, -e), np.ldexp(fu, -e)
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
def _fired_span(fu):
    """First and last rule (sorted order) with f_upper > 0, per column."""
    fired = fu > 0
    n = fu.shape[0]
    return np.argmax(fired, axis=0), n - 1 - np.argmax(fired[::-1], axis=0)


def _cols(a, rows):
    """Columns `rows` of a (n, N) array (all of them for rows=None)."""
    if rows is None or a.shape[1] == 1:
        return a
    return np.take(a, rows, axis=1)         # much faster than a[:, rows]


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


def _km_side(c, fl, fu, y0, left, first, last):
    """One side of vectorised KM; returns (y, iterations per column).

    All columns iterate together until every column's switch index is
    stable.  Converged columns are recomputed (idempotently) until at most a
    quarter of the working set is still moving; then the working set is
    compacted to the moving columns (few gathers, no per-step indexing).
    Floating-point safeguard: the stop test cannot tell on which side of
    c_k a y within rounding of c_k lies, so a converged column also
    evaluates the neighbouring switch point (k - 1 for y_l, k + 1 for y_r)
    and goes on from there if that is better.  In exact arithmetic it never
    is.
    """
    n, N = fl.shape
    idx = np.arange(n)[:, None]
    lo, hi = (first + 1, np.full(N, n)) if left else (np.zeros(N, int), last)
    C, FL, FU = c, fl, fu

    def mean(K):
        with np.errstate(divide="ignore", invalid="ignore"):
            if n > 8:
                first_group = idx < K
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

    K = np.clip(((C <= y0) if left else (C < y0)).sum(axis=0), lo, hi)
    y = np.empty(N)
    iters = np.zeros(N, dtype=int)
    ids = np.arange(N)                       # global column of each working column
    active = np.ones(N, dtype=bool)
    for _ in range(2 * n + 4):
        Y = mean(K)
        K_new = np.clip(((C <= Y) if left else (C < Y)).sum(axis=0), lo, hi)
        # KM is monotone (y_l never rises, y_r never falls): keep k monotone
        # too, so rounding at a tie cannot make the iteration cycle.
        K_new = np.minimum(K_new, K) if left else np.maximum(K_new, K)
        moved = K_new != K
        K_c = K - 1 if left else K + 1
        ok = ~moved & ((K_c >= lo) if left else (K_c <= hi))
        better = np.zeros_like(ok)
        if ok.any():
            Y_c = mean(np.where(ok, K_c, K))
            better = ok & ((Y_c < Y) if left else (Y_c > Y))
        y[ids] = Y
        iters[ids[active]] += 1
        K = np.where(moved, K_new, np.where(better, K_c, K))
        active = moved | better
        n_active = int(active.sum())
        if n_active == 0:
            break
        if n_active <= active.size // 4:     # compact the working set
            keep = np.flatnonzero(active)
            ids, K, lo, hi = ids[keep], K[keep], lo[keep], hi[keep]
            FL, FU = np.take(FL, keep, axis=1), np.take(FU, keep, axis=1)
            C = C if C.shape[1] == 1 else np.take(C, keep, axis=1)
            active = np.ones(keep.size, dtype=bool)
    return y, iters


def _sel(a, rows):
    return a if rows is None else a[rows]


def _km(c, fl, fu, return_iterations=False):
    """Karnik-Mendel on sorted rule-major (n, N) arrays, all columns at once."""
    first, last = _fired_span(fu)
    w = fl + fu                      # the mid-point weights, times 2
    y0 = (c * w).sum(axis=0) / w.sum(axis=0)
    yl, il = _km_side(c, fl, fu, y0, True, first, last)
    yr, ir = _km_side(c, fl, fu, y0, False, first, last)
    if return_iterations:
        return yl, yr, il, ir
    return yl, yr


def _ekm_side(c, fl, fu, left, first, last, T):
    """One side of vectorised EKM (Wu & Mendel).

    EKM's incremental update a' = a + s sum_{min(k,k') <= i < max(k,k')}
    c_i (f_up_i - f_lo_i) (likewise b) is carried out on its two parts, the
    upper-weight sum over the first group and the lower-weight sum over the
    second, each held as a prefix / suffix table: a(k) = PCU[k] + SCL[k],
    b(k) = PU[k] + SL[k] for y_l.  Mathematically the same update, O(1) per
    step and column, and b is a sum of non-negative terms (no cancellation,
    which the literal update can suffer when weights span many decades).
    """
    n, N = fl.shape
    if left:
        lo, hi = first + 1, np.full(N, n)
        k0 = math.floor(n / 2.4 + 0.5)       # MATLAB round(), as the original
        A1, A2, B1, B2 = T["PCU"], T["SCL"], T["PU"], T["SL"]
    else:
        lo, hi = np.zeros(N, int), last
        k0 = math.floor(n / 1.7 + 0.5)
        A1, A2, B1, B2 = T["PCL"], T["SCU"], T["PL"], T["SU"]

    def mean_at(rows, kr):
        with np.errstate(divide="ignore", invalid="ignore"):
            return (A1[kr, rows] + A2[kr, rows]) / (B1[kr, rows] + B2[kr, rows])

    rows = np.arange(N)
    k = np.clip(k0, lo, hi)
    y = mean_at(rows, k)
    for it in range(2 * n + 4):
        cr = _cols(c, rows)
        cmp = (cr <= y[rows]) if left else (cr < y[rows])
        k_new = np.clip(cmp.sum(axis=0), lo[rows], hi[rows])
        kr = k[rows]
        if it > 0:      # from the second switch point on, EKM is monotone
            k_new = np.minimum(k_new, kr) if left else np.maximum(k_new, kr)
        moved = k_new != kr
        # converged columns: the neighbouring switch point (see _km_side)
        stay = rows[~moved]
        kc = k[stay] - 1 if left else k[stay] + 1
        ok = (kc >= lo[stay]) if left else (kc <= hi[stay])
        stay, kc = stay[ok], kc[ok]
        yc = mean_at(stay, kc)
        better = (yc < y[stay]) if left else (yc > y[stay])
        stay, kc = stay[better], kc[better]
        y[stay], k[stay] = yc[better], kc
        rows, k_new = rows[moved], k_new[moved]
        if rows.size:
            y[rows] = mean_at(rows, k_new)
            k[rows] = k_new
        rows = np.concatenate([rows, stay])
        if rows.size == 0:
            break
    return y


def _ekm(c, fl, fu):
    first, last = _fired_span(fu)
    T = _sum_tables(c, fl, fu)
    return (_ekm_side(c, fl, fu, True, first, last, T),
            _ekm_side(c, fl, fu, False, first, last, T))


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
        positive ``f_upper``.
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
def _km_py(c, fl, fu):
    n = len(c)
    if n == 1:
        return c[0], c[0]
    num = den = 0.0
    for ci, a, b in zip(c, fl, fu):
        num += ci * (a + b)
        den += a + b
    y0 = num / den

    def mean(k, left):
        num = den = 0.0
        for i in range(n):
            w = (fu[i] if i < k else fl[i]) if left else (fl[i] if i < k else fu[i])
            num += c[i] * w
            den += w
        return num / den if den > 0 else (math.inf if left else -math.inf)

    # y_l: the first k rules take f_upper
    k = min(max(bisect_right(c, y0), 1), n)
    while True:
        y = mean(k, True)
        k2 = min(max(bisect_right(c, y), 1), n, k)
        if k2 == k:                     # converged; check k - 1 (see _km_side)
            if k > 1 and mean(k - 1, True) < y:
                k -= 1
                continue
            break
        k = k2
    yl = y
    # y_r: the first k rules take f_lower
    k = min(bisect_left(c, y0), n - 1)
    while True:
        y = mean(k, False)
        k2 = max(min(bisect_left(c, y), n - 1), k)
        if k2 == k:
            if k < n - 1 and mean(k + 1, False) > y:
                k += 1
                continue
            break
        k = k2
    return yl, y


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

    def y_left(k):
        d = PU[k] + SL[k]
        return (PCU[k] + SCL[k]) / d if d > 0 else math.inf

    def y_right(k):
        d = PL[k] + SU[k]
        return (PCL[k] + SCU[k]) / d if d > 0 else -math.inf

    # y_l: the first k rules take f_upper (see _ekm_side for the update)
    k = min(max(int(math.floor(n / 2.4 + 0.5)), 1), n)
    y, first = y_left(k), True
    while True:
        k2 = min(max(bisect_right(c, y), 1), n)
        if not first:
            k2 = min(k2, k)
        first = False
        if k2 == k:                     # converged; check k - 1 (see _km_side)
            if k > 1 and y_left(k - 1) < y:
                k2 = k - 1
            else:
                break
        k = k2
        y = y_left(k)
    yl = y
    # y_r: the first k rules take f_lower
    k = min(int(math.floor(n / 1.7 + 0.5)), n - 1)
    y, first = y_right(k), True
    while True:
        k2 = min(bisect_left(c, y), n - 1)
        if not first:
            k2 = max(k2, k)
        first = False
        if k2 == k:
            if k < n - 1 and y_right(k + 1) > y:
                k2 = k + 1
            else:
                break
        k = k2
        y = y_right(k)
    return yl, y


def _exhaustive_py(c, fl, fu):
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
