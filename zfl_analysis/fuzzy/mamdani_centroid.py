"""Exact centroid of a Mamdani aggregate (piecewise linear), and its tables.

The aggregate ``mu(y) = max_t min(c_t, mu_t(y))`` of triangles ``mu_t``
clipped at levels ``c_t`` is piecewise linear. Its kinks can only lie at a
triangle vertex, where a sloped side crosses a clip level (its own or
another term's plateau), or where two sloped sides cross. The engine
collects all these candidate breakpoints (a superset of the kinks), so
``mu`` is linear on every piece between consecutive ones, and integrates
each piece in closed form: for a linear ``f`` on ``[p, q]`` both moments
``int f`` and ``int y f`` follow exactly from the values of ``f`` at the two
Gauss-Legendre nodes ``(p + q)/2 +- (q - p)/(2 sqrt 3)`` (exact for
polynomials up to degree 3). Evaluating inside the piece rather than at its
ends also makes a shoulder's jump (e.g. ``(0, 0, 1)`` on a universe reaching
below 0) harmless. The result equals the continuous centroid to rounding.

:class:`_Output` holds the per-output tables of both defuzzifications of
:class:`~.mamdani.MamdaniInference` (built once); :func:`_moments_exact` is
the array path, :func:`_moments_exact_one` the per-observation path and
:func:`_moments_exact_rows` that path on ``(n, T)`` levels, row i bit for
bit ``_moments_exact_one`` of row i (its breakpoints, its grades, its
left-to-right sums).
"""
from math import sqrt

import numpy as np

from .sets import membership

# Gauss-Legendre 2-point nodes on [-1, 1] are +-1/sqrt(3).
_G = 1.0 / sqrt(3.0)


def _sides(tri):
    """Sloped sides of triangles as lines ``mu = alpha + beta y``.

    Returns a list of ``(term, kind, alpha, beta, base, width)`` where the
    side's inverse is ``y = base + width * mu`` (``width`` negative for a
    falling side).  Vertical (degenerate) sides are not lines and are left
    out: their abscissa is a vertex, which is a breakpoint anyway.
    """
    sides = []
    for t, (a1, a2, a3) in enumerate(tri.tolist()):
        if a2 > a1:
            beta = 1.0 / (a2 - a1)
            sides.append((t, "rising", -a1 * beta, beta, a1, a2 - a1))
        if a3 > a2:
            beta = -1.0 / (a3 - a2)
            sides.append((t, "falling", a3 / (a3 - a2), beta, a3, -(a3 - a2)))
    return sides


class _Output:
    """Per-output tables for both defuzzifications (built once)."""

    def __init__(self, name, terms, tri, universe, grid_points):
        self.name = name
        self.terms = tuple(terms)
        self.tri = tri
        self.tri_list = [tuple(row) for row in tri.tolist()]
        self.lo, self.hi = universe
        sides = _sides(tri)
        # fixed breakpoints: universe ends, vertices, side-side crossings
        fixed = [self.lo, self.hi] + tri.ravel().tolist()
        for i in range(len(sides)):
            for j in range(i + 1, len(sides)):
                _, _, a_i, b_i, _, _ = sides[i]
                _, _, a_j, b_j, _, _ = sides[j]
                if b_i != b_j:
                    fixed.append((a_j - a_i) / (b_i - b_j))
        fixed = np.unique(np.clip(np.array(fixed), self.lo, self.hi))
        self.fixed = fixed
        self.fixed_list = fixed.tolist()
        # level crossings y = base + width * c_t for every side and term
        self.side_base = np.array([s[4] for s in sides])
        self.side_width = np.array([s[5] for s in sides])
        # per-term tables for the single-observation path: vertices, sides
        # (base, width), and side-side crossings of each pair of terms
        n_terms = len(tri)
        self.term_vertices = [sorted(set(v for v in row
                                         if self.lo < v < self.hi))
                              for row in tri.tolist()]
        self.term_sides = [[(s[4], s[5]) for s in sides if s[0] == t]
                           for t in range(n_terms)]
        self.pair_crossings = {}
        for i in range(len(sides)):
            for j in range(len(sides)):
                ti, _, a_i, b_i, _, _ = sides[i]
                tj, _, a_j, b_j, _, _ = sides[j]
                if ti < tj and b_i != b_j:
                    y = (a_j - a_i) / (b_i - b_j)
                    if self.lo < y < self.hi:
                        self.pair_crossings.setdefault((ti, tj), []).append(y)
        # the same tables as flat arrays, for the rows path
        self.vertex_y = np.array([v for vs in self.term_vertices
                                  for v in vs], dtype=float)
        self.vertex_term = np.array([t for t, vs in
                                     enumerate(self.term_vertices)
                                     for _ in vs], dtype=int)
        pairs = [(s, t, y) for (s, t), ys in self.pair_crossings.items()
                 for y in ys]
        self.pair_y = np.array([y for _, _, y in pairs], dtype=float)
        self.pair_terms = np.array([(s, t) for s, t, _ in pairs],
                                   dtype=int).reshape(-1, 2)
        self.side_term = np.array([s[0] for s in sides], dtype=int)
        self.grid = np.linspace(self.lo, self.hi, grid_points)
        self.grid_mf = membership(tri, self.grid[:, None]).T      # (T, G)


def _moments_exact(out, c):
    """Area and first moment of the aggregate for clip levels c (n, T), exact.

    Every piece between consecutive candidate breakpoints (the fixed ones
    of `out` and each side at every clip level) is integrated by the
    2-point Gauss-Legendre rule, exact for the linear aggregate there.
    """
    n = len(c)
    crossings = (out.side_base[None, :, None]
                 + out.side_width[None, :, None] * c[:, None, :])
    pts = np.concatenate([np.broadcast_to(out.fixed, (n, len(out.fixed))),
                          crossings.reshape(n, -1)], axis=1)
    pts = np.sort(np.clip(pts, out.lo, out.hi), axis=1)
    mid = 0.5 * (pts[:, 1:] + pts[:, :-1])
    half = 0.5 * (pts[:, 1:] - pts[:, :-1])
    nodes = np.stack([mid - _G * half, mid + _G * half], axis=-1)
    mf = [membership(tri, nodes) for tri in out.tri]      # T x (n, K, 2)
    mu = _aggregate_terms(c, mf)
    area = np.sum(half[..., None] * mu, axis=(1, 2))
    moment = np.sum(half[..., None] * nodes * mu, axis=(1, 2))
    return area, moment


def _aggregate_terms(c, mf):
    """``max_t min(c[:, t], mf[t])`` by a loop over the (few) terms.

    `c` has shape (n, T); each ``mf[t]`` is (G,) or (n, ...).  Faster than
    one reduction over a broadcast (n, ..., T) array.
    """
    mu = None
    for t in range(c.shape[1]):
        # (n,) -> (n, 1) against a grid (G,), (n, 1, 1) against (n, K, 2)
        level = c[:, t].reshape((-1,) + (1,) * (max(np.ndim(mf[t]), 2) - 1))
        clipped = np.minimum(level, mf[t])
        mu = clipped if mu is None else np.maximum(mu, clipped)
    return mu


def _moments_exact_one(out, c):
    """Area and first moment of the aggregate for one observation (floats).

    Same candidate breakpoints as the array path, restricted to what can be
    a kink: vertices and pairwise side crossings of the terms with a
    positive level, and each such term's sides at every level not above its
    own (a side clipped at c_s never reaches a higher plateau).
    """
    active = [t for t, level in enumerate(c) if level > 0.0]
    if not active:
        return 0.0, 0.0
    lo, hi = out.lo, out.hi
    pts = {lo, hi}
    crossings = out.pair_crossings
    for k, s in enumerate(active):
        pts.update(out.term_vertices[s])
        level_s = c[s]
        for t in active[k + 1:]:
            pts.update(crossings.get((s, t), ()))
        for t in active:
            level = c[t]
            if level <= level_s:
                for base, width in out.term_sides[s]:
                    y = base + width * level
                    if lo < y < hi:
                        pts.add(y)
    pts = sorted(pts)
    terms = [(c[t], out.tri_list[t]) for t in active]
    area = moment = 0.0
    for p, q in zip(pts, pts[1:]):
        half = 0.5 * (q - p)
        mid = 0.5 * (q + p)
        for y in (mid - _G * half, mid + _G * half):
            mu = 0.0
            for level, (a1, a2, a3) in terms:
                if a1 <= y <= a3:
                    if y <= a2:
                        g = (y - a1) / (a2 - a1) if a2 > a1 else 1.0
                    else:
                        g = (a3 - y) / (a3 - a2) if a3 > a2 else 1.0
                    if g > level:
                        g = level
                    if g > mu:
                        mu = g
            area += half * mu
            moment += half * y * mu
    return area, moment



def _moments_exact_rows(out, c):
    """Area and first moment for clip levels c (n, T): row i bit for bit
    :func:`_moments_exact_one` ``(out, c[i])``.

    The same breakpoints (each row's candidates of the per-observation
    path; a candidate a row does not have is replaced by ``lo``, a
    zero-width piece that adds exactly 0), the same grade formula per
    term (an inactive term's level 0 clips it to 0, which a max ignores),
    and the same sums in the same order: ``area += half * mu`` node after
    node, piece after piece, as one running sum (``cumsum``, sequential)
    from 0.0.
    """
    c = np.asarray(c, dtype=float)
    n = len(c)
    lo, hi = out.lo, out.hi
    active = c > 0.0
    cand = [np.full((n, 2), [lo, hi])]
    if out.vertex_y.size:
        cand.append(np.where(active[:, out.vertex_term], out.vertex_y, lo))
    if out.pair_y.size:
        s, t = out.pair_terms[:, 0], out.pair_terms[:, 1]
        cand.append(np.where(active[:, s] & active[:, t], out.pair_y, lo))
    if out.side_term.size:
        # side k of term s_k at every level c_t: (n, sides, T)
        y = (out.side_base[None, :, None]
             + out.side_width[None, :, None] * c[:, None, :])
        own = c[:, out.side_term]                          # c_{s_k}, (n, S)
        keep = ((active[:, out.side_term, None] & active[:, None, :])
                & (c[:, None, :] <= own[:, :, None]) & (lo < y) & (y < hi))
        cand.append(np.where(keep, y, lo).reshape(n, -1))
    pts = np.sort(np.concatenate(cand, axis=1), axis=1)
    p, q = pts[:, :-1], pts[:, 1:]
    half = 0.5 * (q - p)
    mid = 0.5 * (q + p)
    nodes = np.stack([mid - _G * half, mid + _G * half], axis=-1)  # (n,K,2)
    mu = np.zeros(nodes.shape)
    for level, (a1, a2, a3) in zip(c.T, out.tri_list):
        mu = np.maximum(mu, np.minimum(_grade_rows(nodes, a1, a2, a3),
                                       level[:, None, None]))
    h2 = half[..., None]
    zero = np.zeros((n, 1))
    area = np.cumsum(np.concatenate([zero, (h2 * mu).reshape(n, -1)],
                                    axis=1), axis=1)[:, -1]
    moment = np.cumsum(np.concatenate(
        [zero, (h2 * nodes * mu).reshape(n, -1)], axis=1), axis=1)[:, -1]
    return area, moment


def _grade_rows(y, a1, a2, a3):
    """The per-observation path's grade of points `y` in one triangle
    (``a1 <= y <= a3``: the rising side up to ``a2``, then the falling
    one; a vertical side 1 at its vertex), except that outside the
    triangle it may be negative instead of 0, which the aggregate's
    ``max`` with 0 cannot tell apart. Both sides sloped: ``min`` of the
    two sides' lines is the side in force (rising <= 1 <= falling up to
    ``a2``, the other way after it), bit for bit the same quotient."""
    if a2 > a1 and a3 > a2:
        return np.minimum((y - a1) / (a2 - a1), (a3 - y) / (a3 - a2))
    if a3 > a2:                         # vertical rising side at a1 = a2
        return np.where(y >= a1, (a3 - y) / (a3 - a2), 0.0)
    if a2 > a1:                         # vertical falling side at a2 = a3
        return np.where(y <= a3, (y - a1) / (a2 - a1), 0.0)
    return (y == a1) * 1.0
