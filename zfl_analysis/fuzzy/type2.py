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

and the crisp output is ``(y_l + y_r) / 2``.  The three exact type reducers
(KM, enhanced KM, exhaustive switch points) are in :mod:`.type_reduction`
(usable alone, re-exported here) and, for the per-observation path, in
:mod:`.type_reduction_scalar`.

With Ruspini antecedent partitions and a complete rule grid (the paper's
rule base), the upper MFs are the type-1 Ruspini MFs, so at most ``2**m``
rules (the corners of one grid cell) have a non-zero firing interval; the
engine then works on those corners only, with the sort order of each cell's
corner consequents computed once at construction.  Other rule bases go
through the dense form over all rules, pre-sorted per output.
"""
from bisect import bisect_right
from itertools import product
import math

import numpy as np

from .sets import membership
from .type_reduction import (BATCH_REDUCERS as _BATCH_REDUCERS, TYPE_REDUCERS,
                             ekm_type_reduction, exhaustive_type_reduction,
                             km_type_reduction, type_reduction)
from .type_reduction_scalar import (  # noqa: F401 - the _py names: re-exported
    SCALAR_REDUCERS as _SCALAR_REDUCERS, _ekm_py, _exhaustive_py, _km_py)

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
