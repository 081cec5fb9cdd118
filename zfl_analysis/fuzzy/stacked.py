"""Several inference engines of one kind, one per row: :func:`stacked_engine`.

A lock-step batch whose loops differ only in a fuzzy map's tunable
settings — the term cores (a core warp), Z-FL's weight exponent ``p``, the
output scale — has one engine per loop. Evaluating each engine on its own
rows costs one Python-level call per distinct engine and step; a stacked
engine evaluates them all in one vectorised call on per-row tables:

- :class:`SugenoStack` (type-1 Sugeno on a Ruspini grid, the bilinear
  path): per-row cores ``(N, n_j)`` of each input and per-row consequent
  grids;
- :class:`ZFLStack` (Z-FL on a grid rule base with no reliability
  distance, Table 1): per-row alpha-cut distance tables over each input's
  axis (padded to one length), per-row weight exponents, per-row cores of
  the flanking test, per-row consequent moments;
- :class:`Type2Stack` (interval type-2 on the grid-cell path, one set of
  consequents and one type reducer): per-row cores, FOU width and lower
  height in the corner firing; the corner tables and the reducer shared.

Row i equals the engine of row i's one-observation path
(``evaluate_one``) bit for bit: the same IEEE operations in the same order,
only indexed per row (a table look-up by counting the breakpoints at or
below the input instead of a binary search, which finds the same segment;
the weight power grouped by exponent, as the engine applies it). Engines
that do not fit a stack (another kind, a dense rule base, a reliability
distance, fl2 maps of different ``omega_max``) are left to the caller
(:func:`stacked_engine` returns None).
"""
import numpy as np

from . import type2 as _type2
from .sugeno import SugenoInference
from .type2 import IntervalType2Inference
from .zfl import ZFLInference

__all__ = ["stacked_engine", "SugenoStack", "ZFLStack", "Type2Stack"]


def _segments(breaks, x, lengths):
    """Index of the segment of each row's breakpoints holding ``x``.

    ``breaks`` (N, K) ascending per row (padded with +inf), ``x`` (N,),
    ``lengths`` (N,) the real number of breakpoints per row: what
    ``min(max(bisect_right(b, x) - 1, 0), len(b) - 2)`` gives row by row.
    """
    i = np.count_nonzero(breaks <= x[:, None], axis=1) - 1
    return np.minimum(np.maximum(i, 0), lengths - 2)


def _distinct(engines):
    """Unique engines (identity) and the row -> unique index map."""
    unique, index, seen = [], [], {}
    for e in engines:
        k = seen.get(id(e))
        if k is None:
            k = seen[id(e)] = len(unique)
            unique.append(e)
        index.append(k)
    return unique, np.array(index, dtype=int)


class SugenoStack:
    """Bilinear type-1 Sugeno engines, one per row (see the module docstring).

    Parameters
    ----------
    engines : sequence of SugenoInference
        One per row; all on the bilinear path with the same grid shape.
    """

    def __init__(self, engines):
        unique, idx = _distinct(engines)
        self.n = len(idx)
        self._cores = [np.stack([e._cores[j] for e in unique])[idx]
                       for j in range(2)]                      # (N, n_j)
        self._lo = [c[:, 0] for c in self._cores]
        self._hi = [c[:, -1] for c in self._cores]
        grids = np.stack([e._grid for e in unique])            # (G, n0, n1, p)
        G, n0, n1, p = grids.shape
        # flat tables: one np.take per look-up instead of fancy indexing
        self._grid = grids.reshape(G * n0 * n1, p)
        self._n1 = n1
        self._base = idx * (n0 * n1)                            # (N,)
        self._flat_cores = [c.ravel() for c in self._cores]
        self._offsets = [np.arange(self.n) * c.shape[1] for c in self._cores]

    def evaluate_rows(self, X):
        """Outputs ``(N, p)`` for observations X (N, 2) in the rule base's
        units, row i as engine i's ``evaluate_one(X[i])``."""
        cells = []
        for j, c in enumerate(self._cores):
            x = np.minimum(np.maximum(X[:, j], self._lo[j]), self._hi[j])
            k = np.minimum(np.maximum(
                np.count_nonzero(c <= x[:, None], axis=1) - 1, 0),
                c.shape[1] - 2)
            at = self._offsets[j] + k
            flat = self._flat_cores[j]
            ck, ck1 = np.take(flat, at), np.take(flat, at + 1)
            cells.append((k, (x - ck) / (ck1 - ck)))
        (k0, s0), (k1, s1) = cells
        g, n1 = self._grid, self._n1
        at = self._base + k0 * n1 + k1
        g00, g01 = np.take(g, at, axis=0), np.take(g, at + 1, axis=0)
        g10, g11 = np.take(g, at + n1, axis=0), np.take(g, at + n1 + 1, axis=0)
        s0, s1 = s0[:, None], s1[:, None]
        return ((1 - s0) * ((1 - s1) * g00 + s1 * g01)
                + s0 * ((1 - s1) * g10 + s1 * g11))


class _InputTables:
    """One input's distance tables over its axis, one per row, padded."""

    def __init__(self, tables, idx):
        K = max(len(t.grid_x) for t in tables)
        n_terms = tables[0].values_x_t.shape[0]
        G = len(tables)
        grid = np.full((G, K), np.inf)
        values = np.zeros((G, n_terms, K))
        slopes = np.zeros((G, n_terms, K - 1))
        for g, t in enumerate(tables):
            k = len(t.grid_x)
            grid[g, :k] = t.grid_x
            values[g, :, :k] = t.values_x_t
            slopes[g, :, :k - 1] = t.slopes_x_t
        self.grid = grid[idx]                                  # (N, K)
        self.lengths = np.array([len(t.grid_x) for t in tables])[idx]
        self.lo = np.array([t.lo for t in tables])[idx]
        self.hi = np.array([t.hi for t in tables])[idx]
        self.values, self.slopes, self.idx = values, slopes, idx
        self.cores = np.stack([t.cores for t in tables])[idx]  # (N, n)
        self.last_cell = tables[0].last_cell

    def distances(self, x):
        """Observation-last distances (n_terms, N), as
        ``_InputDistances.distances_of_inputs`` of each row's table."""
        x = np.minimum(np.maximum(x, self.lo), self.hi)
        i = _segments(self.grid, x, self.lengths)
        r = np.arange(len(x))
        g = self.idx
        return (self.values[g, :, i].T
                + (x - self.grid[r, i]) * self.slopes[g, :, i].T)

    def cells(self, x):
        """``floor`` of each row's index coordinate (the flanking cell)."""
        c = self.cores
        x = np.minimum(np.maximum(x, self.lo), self.hi)
        k = np.minimum(np.maximum(
            np.count_nonzero(c <= x[:, None], axis=1) - 1, 0),
            self.last_cell)
        r = np.arange(len(x))
        u = (x - c[r, k]) / (c[r, k + 1] - c[r, k]) + k
        return np.minimum(np.maximum(np.floor(u).astype(int), 0),
                          self.last_cell)


class ZFLStack:
    """Z-FL engines on one grid rule base, one per row (module docstring).

    Parameters
    ----------
    engines : sequence of ZFLInference
        One per row; grid rule bases of one shape with no reliability
        distance, the same rule set (``rules``).
    """

    def __init__(self, engines):
        unique, idx = _distinct(engines)
        first = unique[0]
        self.n, self._first, self._idx = len(idx), first, idx
        self._inputs = [_InputTables([e._inputs[j] for e in unique], idx)
                        for j in range(len(first._inputs))]
        # rows by weight exponent: the engine's power, one call per value
        by_p = {}
        for i, k in enumerate(idx):
            by_p.setdefault(unique[k].p, (unique[k], []))[1].append(i)
        self._powers = [(e, np.array(rows, dtype=int))
                        for e, rows in by_p.values()]
        moments = [e._moments for e in unique]
        if all(np.array_equal(m, moments[0]) for m in moments):
            self._moments = moments[0]                          # shared
        else:
            self._moments = np.stack(moments)[idx]              # (N, n, q)
        self._flanking = first.rules == "flanking"
        self._antecedents = first._antecedents

    def _weights_t(self, d):
        """Un-normalised weights (n_rules, N): ``ZFLInference._weights_t``
        of each row's engine on its column."""
        first = self._first
        a, b = first._grid
        eps_sq = first._eps_sq
        A, B = d[a] * d[a], d[b] * d[b]
        n_obs = A.shape[1]
        f = np.empty((A.shape[0] * B.shape[0], n_obs))
        np.add(A[:, None, :], B[None, :, :],
               out=f.reshape(A.shape[0], B.shape[0], n_obs))
        hit = np.flatnonzero(A.min(axis=0) + B.min(axis=0) <= eps_sq)
        if len(self._powers) == 1:
            self._powers[0][0]._inverse_power(f)
        else:
            for engine, rows in self._powers:
                f[:, rows] = engine._inverse_power(f[:, rows])
        if hit.size:
            q_hit = (A[:, None, hit] + B[None, :, hit]).reshape(-1, hit.size)
            f[:, hit] = q_hit <= eps_sq
        return f

    def evaluate_rows(self, X):
        """Outputs ``(N, p)`` for observations X (N, m) in the rule base's
        units, row i as engine i's ``evaluate_one(X[i])``."""
        d = [t.distances(X[:, j]) for j, t in enumerate(self._inputs)]
        f = self._weights_t(d)
        if self._flanking:
            mask = np.ones(f.shape, dtype=bool)
            for j, t in enumerate(self._inputs):
                k = t.cells(X[:, j])
                a = self._antecedents[j][:, None]
                mask &= (a == k[None, :]) | (a == k[None, :] + 1)
            f *= mask
        # (N, 1, n) @ (n, q) or (N, n, q): one vector-matrix product per
        # row, as evaluate_one's f @ moments
        sums = np.matmul(f.T[:, None, :], self._moments)[:, 0]
        return self._first._defuzzify(sums)


class Type2Stack:
    """Interval type-2 engines on one grid rule base, one per row: per-row
    cores, FOU width and lower height (the module docstring).

    Parameters
    ----------
    engines : sequence of IntervalType2Inference
        One per row; the grid-cell (sparse) path, the same consequents and
        type reducer.

    Notes
    -----
    The engine's own batch path (``interval``) with each row's cores,
    ``rho``, ``1 / (1 - rho)`` and ``h_L`` as ``(N,)`` arrays, the corner
    tables and the reducer shared; below ``_SMALL_BATCH`` rows the engine
    goes point by point, and so does this (each row's ``evaluate_one``).
    """

    def __init__(self, engines):
        unique, idx = _distinct(engines)
        first = unique[0]
        self.n, self._first = len(idx), first
        self._engines = [unique[k] for k in idx]
        m = len(first._cores)
        self._cores = [np.stack([e._cores[j] for e in unique])[idx]
                       for j in range(m)]
        self._rho = np.array([e.fou_shrink for e in unique])[idx]
        self._h = np.array([e.lower_height for e in unique])[idx]
        self._inv = 1.0 / (1.0 - self._rho)

    def evaluate_rows(self, X):
        """Outputs ``(N, p)`` for observations X (N, m) in the rule base's
        units, row i as engine i's ``evaluate_one(X[i])``."""
        first = self._first
        if len(X) < _type2._SMALL_BATCH:
            return np.array([e.evaluate_one(x) for e, x in
                             zip(self._engines, X.tolist())])
        N = len(X)
        r = np.arange(N)
        rho, h, inv = self._rho, self._h, self._inv
        nc = first._bits.shape[0]
        U, L = np.ones((nc, N)), np.ones((nc, N))
        cid = np.zeros(N, dtype=int)
        for j, c in enumerate(self._cores):
            x = np.minimum(np.maximum(X[:, j], c[:, 0]), c[:, -1])
            k = np.minimum(np.maximum(
                np.count_nonzero(c <= x[:, None], axis=1) - 1, 0),
                c.shape[1] - 2)
            s = (x - c[r, k]) / (c[r, k + 1] - c[r, k])
            u = np.stack([1.0 - s, s])
            lw = h * np.stack([np.maximum(0.0, 1.0 - s * inv),
                               np.maximum(0.0, (s - rho) * inv)])
            b = first._bits[:, j]
            U *= u[b]
            L *= lw[b]
            cid += k * first._cell_strides[j]
        L = np.minimum(L, U)
        p = first.consequents.shape[1]
        yl, yr = np.empty((N, p)), np.empty((N, p))
        for o in range(p):
            order = first._cell_order[o][:, cid]
            yl[:, o], yr[:, o] = first._reduce(
                first._cell_c[o][:, cid], np.take_along_axis(L, order, axis=0),
                np.take_along_axis(U, order, axis=0))
        return 0.5 * (yl + yr)


def stacked_engine(engines):
    """One engine evaluating ``engines[i]`` on row i, or None.

    Parameters
    ----------
    engines : sequence
        The inference engine of each row.

    Returns
    -------
    SugenoStack, ZFLStack, Type2Stack or None
        None when the engines are not all of one stackable kind (see the
        module docstring): the caller then evaluates each engine on its
        own rows.
    """
    engines = list(engines)
    first = engines[0]
    if all(type(e) is SugenoInference for e in engines):
        shape = first._grid.shape if first.bilinear else None
        if shape is not None and len(shape) == 3 and all(
                e.bilinear and e._grid.shape == shape for e in engines):
            return SugenoStack(engines)
        return None
    if all(type(e) is ZFLInference for e in engines):
        ok = all(e._grid is not None and e._no_rel_distance
                 and e._grid == first._grid and e.rules == first.rules
                 and e._moments.shape == first._moments.shape
                 and [t.values_x_t.shape[0] for t in e._inputs]
                 == [t.values_x_t.shape[0] for t in first._inputs]
                 and e._n_out == first._n_out
                 and all(np.array_equal(x, y) for x, y in
                         zip(e._antecedents, first._antecedents))
                 for e in engines)
        return ZFLStack(engines) if ok else None
    if all(type(e) is IntervalType2Inference for e in engines):
        ok = all(e.sparse and e.type_reducer == first.type_reducer
                 and e.consequents.shape == first.consequents.shape
                 and np.array_equal(e.consequents, first.consequents)
                 and [len(c) for c in e._cores]
                 == [len(c) for c in first._cores] for e in engines)
        return Type2Stack(engines) if ok else None
    return None
