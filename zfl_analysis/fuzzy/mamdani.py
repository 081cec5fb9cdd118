"""Mamdani fuzzy inference: min firing, min implication, max aggregation, centroid.

For one observation ``x = (x_1, ..., x_m)``:

1. rule strength ``w_i = min_j mu_{A_ij}(x_j)``;
2. implication (clip): rule i restricts its consequent term ``B_i`` of
   every output to ``min(w_i, mu_{B_i}(y))``;
3. aggregation ``mu(y) = max_i min(w_i, mu_{B_i}(y))``.  Rules sharing a
   consequent term t only matter through the largest strength, so
   ``mu(y) = max_t min(c_t, mu_t(y))`` with the clip level
   ``c_t = max {w_i : B_i = t}`` (0 if no rule with term t fires);
4. centroid ``y* = int y mu(y) dy / int mu(y) dy`` over the output universe.

Two defuzzifications are offered:

``"exact"`` (default)
    ``mu`` is piecewise linear.  Its kinks can only lie at a triangle vertex,
    where a sloped side crosses a clip level (its own or another term's
    plateau), or where two sloped sides cross.  The engine collects all
    these candidate breakpoints (a superset of the kinks), so ``mu`` is
    linear on every piece between consecutive ones, and integrates each
    piece in closed form: for a linear ``f`` on ``[p, q]`` both moments
    ``int f`` and ``int y f`` follow exactly from the values of ``f`` at the
    two Gauss-Legendre nodes ``(p + q)/2 +- (q - p)/(2 sqrt 3)`` (exact for
    polynomials up to degree 3).  Evaluating inside the piece rather than at
    its ends also makes a shoulder's jump (e.g. ``(0, 0, 1)`` on a universe
    reaching below 0) harmless.  The result equals the continuous centroid
    to rounding.
``"grid"``
    The textbook discrete centroid ``sum y_g mu(y_g) / sum mu(y_g)`` on
    ``grid_points`` equally spaced points of the universe (201 by default),
    for comparison with grid-based toolboxes.  Its error is O(1/grid).

Generic: the membership functions (triangles ``(a1, a2, a3)``, see
:mod:`.sets`) and the rules are arguments; nothing here knows about robots.
:func:`load_mamdani` reads a two-input rule-table file (TOML) such as
``zfl_analysis/data/zhao_fgs_pid.toml``.
"""
from itertools import product
from math import isfinite, sqrt
from pathlib import Path

import numpy as np

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .rules import RuleBaseError
from .sets import check_triangles, membership

__all__ = ["MamdaniInference", "load_mamdani", "DEFUZZIFICATIONS"]

#: Defuzzification methods of :class:`MamdaniInference`.
DEFUZZIFICATIONS = ("exact", "grid")

_CHUNK = 4096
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
        self.grid = np.linspace(self.lo, self.hi, grid_points)
        self.grid_mf = membership(tri, self.grid[:, None]).T      # (T, G)


class MamdaniInference:
    """Mamdani inference with min firing, min implication and max aggregation.

    Parameters
    ----------
    inputs : sequence of array_like, each shape (n_j, 3)
        Triangles ``(a1, a2, a3)`` of each input's terms.
    outputs : sequence of array_like, each shape (T_o, 3)
        Triangles of each output's terms.
    antecedents : array_like of int, shape (n_rules, m)
        Term index of each rule for each input.
    consequents : array_like of int, shape (n_rules, p)
        Term index of each rule for each output.
    universes : sequence of (float, float), optional
        Integration interval of each output (default: the span of its
        triangles, ``[min a1, max a3]``).
    defuzzification : {"exact", "grid"}, default "exact"
        See the module docstring.
    grid_points : int or sequence of int, default 201
        Points of the ``"grid"`` centroid, per output if a sequence.
    input_names, output_names : sequence of str, optional
        Used in messages and by :func:`load_mamdani`.
    input_terms, output_terms : sequence of sequence of str, optional
        Term names, for messages and inspection.

    Notes
    -----
    Observations are not clipped: outside a variable's terms every grade is
    that of the triangles (shoulders ``(a, a, b)`` are 1 only on
    ``[a, b]``).  An observation that fires no rule (or whose fired
    consequents have no area inside the universe) has no centroid and is
    an error naming it.
    """

    def __init__(self, inputs, outputs, antecedents, consequents, *,
                 universes=None, defuzzification="exact", grid_points=201,
                 input_names=None, output_names=None, input_terms=None,
                 output_terms=None):
        if defuzzification not in DEFUZZIFICATIONS:
            raise ValueError(
                f"unknown defuzzification {defuzzification!r}; choose one of "
                + ", ".join(repr(d) for d in DEFUZZIFICATIONS))
        self.defuzzification = defuzzification
        m, p = len(inputs), len(outputs)
        if m == 0 or p == 0:
            raise ValueError("a Mamdani system needs at least one input and "
                             "one output")
        self.input_names = tuple(input_names or
                                 (f"x{j + 1}" for j in range(m)))
        self.output_names = tuple(output_names or
                                  (f"y{o + 1}" for o in range(p)))
        if len(self.input_names) != m or len(self.output_names) != p:
            raise ValueError("one name per input and per output is needed")
        self.input_tri = []
        for j, tri in enumerate(inputs):
            tri = check_triangles(tri, f"input {self.input_names[j]!r} terms")
            if tri.ndim != 2 or len(tri) == 0:
                raise ValueError(
                    f"input {self.input_names[j]!r} needs a (n_terms, 3) "
                    f"array of triangles, got shape {tri.shape}")
            self.input_tri.append(tri)
        self.input_terms = tuple(tuple(names) for names in input_terms) \
            if input_terms else tuple(tuple(f"t{k}" for k in range(len(t)))
                                      for t in self.input_tri)
        out_tri = []
        for o, tri in enumerate(outputs):
            tri = check_triangles(tri, f"output {self.output_names[o]!r} terms")
            if tri.ndim != 2 or len(tri) == 0:
                raise ValueError(
                    f"output {self.output_names[o]!r} needs a (n_terms, 3) "
                    f"array of triangles, got shape {tri.shape}")
            out_tri.append(tri)
        output_terms = tuple(tuple(names) for names in output_terms) \
            if output_terms else tuple(tuple(f"t{k}" for k in range(len(t)))
                                       for t in out_tri)
        self.output_terms = output_terms
        ante = np.asarray(antecedents)
        cons = np.asarray(consequents)
        if ante.ndim != 2 or ante.shape[1] != m or len(ante) == 0:
            raise ValueError(
                f"antecedents must have shape (n_rules, {m}), got {ante.shape}")
        if cons.shape != (len(ante), p):
            raise ValueError(
                f"consequents must have shape ({len(ante)}, {p}), got "
                f"{cons.shape}")
        if not (np.issubdtype(ante.dtype, np.integer)
                and np.issubdtype(cons.dtype, np.integer)):
            raise ValueError("antecedents and consequents must be integer "
                             "term indices")
        for j, tri in enumerate(self.input_tri):
            if ante[:, j].min() < 0 or ante[:, j].max() >= len(tri):
                raise ValueError(
                    f"antecedent term index out of range for input "
                    f"{self.input_names[j]!r} ({len(tri)} terms)")
        for o, tri in enumerate(out_tri):
            if cons[:, o].min() < 0 or cons[:, o].max() >= len(tri):
                raise ValueError(
                    f"consequent term index out of range for output "
                    f"{self.output_names[o]!r} ({len(tri)} terms)")
        self.antecedents = ante.astype(int)
        self.consequents = cons.astype(int)
        for arr in (self.antecedents, self.consequents):
            arr.setflags(write=False)
        if universes is None:
            universes = [(float(t[:, 0].min()), float(t[:, 2].max()))
                         for t in out_tri]
        if len(universes) != p:
            raise ValueError(f"one universe per output is needed, got "
                             f"{len(universes)} for {p} outputs")
        if np.ndim(grid_points) == 0:
            grid_points = [grid_points] * p
        if len(grid_points) != p:
            raise ValueError("one grid_points per output is needed")
        self._outputs = []
        for o, (tri, uni, g) in enumerate(zip(out_tri, universes,
                                              grid_points)):
            lo, hi = (float(v) for v in uni)
            if not (isfinite(lo) and isfinite(hi) and lo < hi):
                raise ValueError(
                    f"universe of output {self.output_names[o]!r} must be "
                    f"finite with lo < hi, got {uni!r}")
            if int(g) != g or g < 2:
                raise ValueError(f"grid_points must be integers >= 2, got {g!r}")
            self._outputs.append(_Output(self.output_names[o],
                                         output_terms[o], tri, (lo, hi),
                                         int(g)))
        self.universes = tuple((o.lo, o.hi) for o in self._outputs)
        #: Where the rules came from (a file path for :func:`load_mamdani`).
        self.source = "<arrays>"
        #: The file's ``[meta]`` table and parsed rule tables, if any.
        self.meta = {}
        self.tables = None
        # rule lookup for the single-observation path
        self._rules_by_key = {}
        for i, key in enumerate(map(tuple, self.antecedents.tolist())):
            self._rules_by_key.setdefault(key, []).append(i)
        self._cons_list = self.consequents.tolist()
        self._input_tri_list = [[tuple(r) for r in t.tolist()]
                                for t in self.input_tri]
        # (n_rules, T_o) masks: which rules have term t
        self._masks = [self.consequents[:, o, None]
                       == np.arange(len(out.terms))[None, :]
                       for o, out in enumerate(self._outputs)]

    # ----------------------------------------------------------- inspection
    @property
    def n_rules(self):
        """Number of rules."""
        return len(self.antecedents)

    @property
    def output_triangles(self):
        """Triangles of each output's terms (list of (T_o, 3) arrays)."""
        return [out.tri for out in self._outputs]

    def _check_X(self, X):
        X = np.asarray(X, dtype=float)
        m = len(self.input_tri)
        if X.ndim != 2 or X.shape[1] != m:
            raise ValueError(f"observations must have shape (N, {m}), got "
                             f"{X.shape}")
        if not np.all(np.isfinite(X)):
            bad = np.argwhere(~np.isfinite(X))[0]
            raise ValueError(
                f"observation {tuple(int(i) for i in bad)} "
                f"({self.input_names[bad[1]]}) must be finite, got "
                f"{X[tuple(bad)]!r}")
        return X

    def firing(self, X):
        """Rule strengths ``w_i = min_j mu_{A_ij}(x_j)``, shape (N, n_rules)."""
        X = self._check_X(X)
        w = None
        for j, tri in enumerate(self.input_tri):
            g = membership(tri, X[:, j, None])[:, self.antecedents[:, j]]
            w = g if w is None else np.minimum(w, g)
        return w

    def levels(self, X):
        """Clip level of every output term, ``c_t = max {w_i : B_i = t}``.

        Returns a list (one per output) of arrays of shape (N, T_o).
        """
        w = self.firing(X)
        zeros = np.zeros(len(w))
        return [np.stack([w[:, mask[:, t]].max(axis=1) if mask[:, t].any()
                          else zeros for t in range(mask.shape[1])], axis=1)
                for mask in self._masks]

    def aggregate(self, levels, y, output=0):
        """Aggregated membership ``max_t min(c_t, mu_t(y))`` of one output.

        Parameters
        ----------
        levels : array_like, shape (N, T_o) or (T_o,)
            Clip levels (from :meth:`levels`).
        y : array_like
            Points; result shape ``levels.shape[:-1] + y.shape``.
        output : int or str
        """
        out = self._output(output)
        c = np.asarray(levels, dtype=float)
        y = np.asarray(y, dtype=float)
        mf = membership(out.tri, y[..., None])                # y.shape + (T,)
        c = c.reshape(c.shape[:-1] + (1,) * y.ndim + c.shape[-1:])
        return np.max(np.minimum(c, mf), axis=-1)

    def _output(self, output):
        if isinstance(output, str):
            output = self.output_names.index(output)
        return self._outputs[output]

    # ----------------------------------------------------------- centroids
    def moments(self, levels, output=0, defuzzification=None):
        """Area and first moment of the aggregate for clip levels (N, T_o).

        Returns two arrays of shape (N,); with ``"grid"`` both are the plain
        sums over the grid (their ratio is the discrete centroid).
        """
        out = self._output(output)
        c = np.atleast_2d(np.asarray(levels, dtype=float))
        method = defuzzification or self.defuzzification
        if method == "exact":
            area, moment = self._moments_exact(out, c)
        elif method == "grid":
            mu = _aggregate_terms(c, out.grid_mf)
            area, moment = mu.sum(axis=1), mu @ out.grid
        else:
            raise ValueError(f"unknown defuzzification {method!r}")
        return area, moment

    def centroid(self, levels, output=0, defuzzification=None):
        """Centroid of the aggregate for clip levels (N, T_o) -> (N,).

        NaN where the aggregate is empty (all levels 0).
        """
        area, moment = self.moments(levels, output, defuzzification)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(area > 0, moment / np.where(area > 0, area, 1.0),
                            np.nan)

    @staticmethod
    def _moments_exact(out, c):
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

    def _raise_empty(self, x, o):
        raise ValueError(
            f"no rule fires for observation "
            f"{dict(zip(self.input_names, [float(v) for v in x]))} with a "
            f"consequent inside the universe of output "
            f"{self.output_names[o]!r}: the centroid is undefined")

    # ----------------------------------------------------------- evaluation
    def __call__(self, X, defuzzification=None):
        """Crisp outputs for observations X (N, m) -> (N, p)."""
        X = self._check_X(X)
        parts = []
        for start in range(0, len(X), _CHUNK):
            chunk = X[start:start + _CHUNK]
            cols = []
            for o, c in enumerate(self.levels(chunk)):
                area, moment = self.moments(c, o, defuzzification)
                if np.any(~(area > 0)):
                    self._raise_empty(chunk[int(np.argmax(~(area > 0)))], o)
                cols.append(moment / area)
            parts.append(np.stack(cols, axis=1))
        if not parts:
            return np.empty((0, len(self._outputs)))
        return np.concatenate(parts)

    def levels_one(self, x):
        """Clip levels for one observation: a list (per output) of lists."""
        nonzero = []
        for xj, tris in zip(x, self._input_tri_list):
            grades = []
            for k, (a1, a2, a3) in enumerate(tris):
                g = _grade(xj, a1, a2, a3)
                if g > 0.0:
                    grades.append((k, g))
            nonzero.append(grades)
        levels = [[0.0] * len(out.terms) for out in self._outputs]
        rules = self._rules_by_key
        cons = self._cons_list
        for combo in product(*nonzero):
            idx = rules.get(tuple(k for k, _ in combo))
            if idx is None:
                continue
            w = min(g for _, g in combo)
            for i in idx:
                for o, t in enumerate(cons[i]):
                    if w > levels[o][t]:
                        levels[o][t] = w
        return levels

    def evaluate_one(self, x, defuzzification=None):
        """Crisp outputs for one observation (sequence of m floats) -> list.

        Same values as :meth:`__call__` to rounding (~1e-15), without array
        set-up: the per-step path of a controller.
        """
        if len(x) != len(self.input_tri):
            raise ValueError(f"observation must have {len(self.input_tri)} "
                             f"values, got {len(x)}")
        for j, xj in enumerate(x):
            if not isfinite(xj):
                raise ValueError(f"input {self.input_names[j]!r} must be "
                                 f"finite, got {float(xj)!r}")
        method = defuzzification or self.defuzzification
        result = []
        for o, (out, c) in enumerate(zip(self._outputs, self.levels_one(x))):
            if method == "exact":
                area, moment = _moments_exact_one(out, c)
            else:
                area, moment = (float(a[0]) for a in self.moments([c], o,
                                                                  "grid"))
            if not area > 0.0:
                self._raise_empty(x, o)
            result.append(moment / area)
        return result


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


def _grade(x, a1, a2, a3):
    """Membership of a float in one triangle (same rule as `membership`)."""
    if x < a1 or x > a3:
        return 0.0
    if x <= a2:
        return (x - a1) / (a2 - a1) if a2 > a1 else 1.0
    return (a3 - x) / (a3 - a2) if a3 > a2 else 1.0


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


# ---------------------------------------------------------------- file I/O
def _parse_table(text, where, row_terms, col_terms, out_terms):
    rows = [line.strip() for line in text.strip().splitlines()
            if line.strip() and not line.strip().startswith("#")]
    if len(rows) != len(row_terms):
        raise RuleBaseError(
            f"{where}: expected {len(row_terms)} rows ({', '.join(row_terms)})"
            f", got {len(rows)}")
    table = np.empty((len(row_terms), len(col_terms)), dtype=int)
    for r, (line, want) in enumerate(zip(rows, row_terms)):
        label, sep, body = line.partition(":")
        if not sep or label.strip() != want:
            raise RuleBaseError(
                f"{where}: row {r + 1} must start with '{want}:', got "
                f"{line!r}")
        tokens = body.split()
        if len(tokens) != len(col_terms):
            raise RuleBaseError(
                f"{where}: row {want} needs {len(col_terms)} entries (columns "
                f"{', '.join(col_terms)}), got {len(tokens)}")
        for k, tok in enumerate(tokens):
            if tok not in out_terms:
                raise RuleBaseError(
                    f"{where}: row {want}, column {col_terms[k]}: unknown "
                    f"term {tok!r}; known: {', '.join(out_terms)}")
            table[r, k] = out_terms.index(tok)
    return table


def _terms(section, where):
    terms = section.get("terms")
    if not isinstance(terms, dict) or not terms:
        raise RuleBaseError(f"{where}: needs a [..terms] table of triangles")
    names = tuple(terms)
    try:
        tri = check_triangles([terms[k] for k in names], f"{where} terms")
    except ValueError as exc:
        raise RuleBaseError(str(exc)) from None
    if tri.ndim != 2:
        raise RuleBaseError(f"{where}: every term must be [a1, a2, a3]")
    return names, tri


def load_mamdani(path, *, defuzzification="exact", grid_points=None):
    """Read a two-input Mamdani rule-table file (TOML).

    The file has ``[inputs.<name>.terms]`` for exactly two inputs (rows,
    then columns of every table), ``[outputs.<name>]`` with an optional
    ``universe = [lo, hi]`` and ``grid_points`` and a ``.terms`` table, and
    ``[tables]`` with one multi-line string per output: one line per row
    term, ``"ROW: t t t ..."`` with one output term name per column term.
    See ``zfl_analysis/data/zhao_fgs_pid.toml``.

    Parameters
    ----------
    path : str or Path
    defuzzification : {"exact", "grid"}, default "exact"
    grid_points : int or sequence of int, optional
        Overrides the file's per-output ``grid_points`` (default 201).

    Returns
    -------
    MamdaniInference
        With ``source`` (the path) and ``meta`` (the ``[meta]`` table)
        attributes.

    Raises
    ------
    RuleBaseError
        If the file is missing, not TOML, or malformed; the message names
        the file and the field (table, row, column).
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise RuleBaseError(f"cannot read rule-table file {path}: "
                            f"{exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise RuleBaseError(f"{path}: not valid TOML: {exc}") from None
    inputs = data.get("inputs")
    outputs = data.get("outputs")
    tables = data.get("tables")
    if not isinstance(inputs, dict) or len(inputs) != 2:
        raise RuleBaseError(f"{path}: [inputs] must define exactly two inputs"
                            f" (rows, columns), got "
                            f"{list(inputs) if isinstance(inputs, dict) else inputs!r}")
    if not isinstance(outputs, dict) or not outputs:
        raise RuleBaseError(f"{path}: [outputs] must define at least one "
                            "output")
    if not isinstance(tables, dict):
        raise RuleBaseError(f"{path}: missing [tables]")
    in_names = tuple(inputs)
    in_terms, in_tri = zip(*(_terms(inputs[n], f"{path}: inputs.{n}")
                             for n in in_names))
    out_names = tuple(outputs)
    out_terms, out_tri, universes, grids = [], [], [], []
    for name in out_names:
        sec = outputs[name]
        terms, tri = _terms(sec, f"{path}: outputs.{name}")
        uni = sec.get("universe", [float(tri[:, 0].min()),
                                   float(tri[:, 2].max())])
        if (not isinstance(uni, list) or len(uni) != 2
                or not all(isinstance(v, (int, float)) for v in uni)
                or not uni[0] < uni[1]):
            raise RuleBaseError(f"{path}: outputs.{name}.universe must be "
                                f"[lo, hi] with lo < hi, got {uni!r}")
        out_terms.append(terms)
        out_tri.append(tri)
        universes.append(tuple(float(v) for v in uni))
        grids.append(sec.get("grid_points", 201))
    missing = [n for n in out_names if n not in tables]
    extra = [n for n in tables if n not in out_names]
    if missing or extra:
        raise RuleBaseError(f"{path}: [tables] must have one table per output"
                            f" {list(out_names)}; missing {missing}, unknown "
                            f"{extra}")
    grid = [_parse_table(tables[n], f"{path}: tables.{n}", in_terms[0],
                         in_terms[1], out_terms[o])
            for o, n in enumerate(out_names)]
    rows, cols = np.meshgrid(np.arange(len(in_terms[0])),
                             np.arange(len(in_terms[1])), indexing="ij")
    antecedents = np.stack([rows.ravel(), cols.ravel()], axis=1)
    consequents = np.stack([g.ravel() for g in grid], axis=1)
    try:
        engine = MamdaniInference(
            in_tri, out_tri, antecedents, consequents, universes=universes,
            defuzzification=defuzzification,
            grid_points=grids if grid_points is None else grid_points,
            input_names=in_names, output_names=out_names,
            input_terms=in_terms, output_terms=out_terms)
    except ValueError as exc:
        raise RuleBaseError(f"{path}: {exc}") from None
    engine.source = str(path)
    engine.meta = dict(data.get("meta", {}))
    engine.tables = {n: g for n, g in zip(out_names, grid)}
    return engine
