"""Plain-Python type reducers for the per-observation path (few rules, lists).

Scalar twins of the batch reducers of :mod:`.type_reduction`: the same
algorithms (KM, enhanced KM, exhaustive switch points), the same switch
index convention and rounding guard, on plain float lists for the at most
``2**m`` rules of one grid cell, where numpy's fixed costs would dominate.
"""
from bisect import bisect_left, bisect_right
import math

from .type_reduction import _EPS


# c sorted ascending, every f_upper > 0; plain floats, for the per-step path.
def _search_py(c, mean, k, left):
    """Scalar twin of :func:`.type_reduction._switch_search` (c sorted, every f_upper > 0)."""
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


def _switched_mean(c, first, rest, k, empty):
    """Mean of c with weights `first` for the first k rules, `rest` after.

    `empty` if the weights sum to 0 (no admissible switch point).
    """
    num = den = 0.0
    for i in range(len(c)):
        w = first[i] if i < k else rest[i]
        num += c[i] * w
        den += w
    return num / den if den > 0 else empty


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
        return _switched_mean(c, fu, fl, k, math.inf)

    def mean_r(k):                     # the first k rules take f_lower
        return _switched_mean(c, fl, fu, k, -math.inf)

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


#: Per-observation reducers on sorted float lists, by reducer name.
SCALAR_REDUCERS = {"km": _km_py, "ekm": _ekm_py, "exhaustive": _exhaustive_py}
