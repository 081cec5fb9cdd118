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
    The continuous centroid of the piecewise-linear aggregate, integrated
    piece by piece in closed form (see :mod:`.mamdani_centroid`); equal to
    it to rounding.
``"grid"``
    The textbook discrete centroid ``sum y_g mu(y_g) / sum mu(y_g)`` on
    ``grid_points`` equally spaced points of the universe (201 by default),
    for comparison with grid-based toolboxes.  Its error is O(1/grid).

Generic: the membership functions (triangles ``(a1, a2, a3)``, see
:mod:`.sets`) and the rules are arguments; nothing here knows about robots.
:func:`load_mamdani` (:mod:`.mamdani_file`) reads a two-input rule-table
file (TOML) such as ``zfl_analysis/data/zhao_fgs_pid.toml``.
"""
from itertools import product
from math import isfinite

import numpy as np

from .mamdani_centroid import (_Output, _aggregate_terms, _moments_exact,
                               _moments_exact_one, _moments_exact_rows)
from .sets import check_triangles, membership

__all__ = ["MamdaniInference", "DEFUZZIFICATIONS"]

#: Defuzzification methods of :class:`MamdaniInference`.
DEFUZZIFICATIONS = ("exact", "grid")

_CHUNK = 4096
#: Below this many observations evaluate_rows goes row by row (the same
#: bits; the array path's ~60 NumPy calls cost more than a few scalar
#: evaluations: measured crossover ~10 rows, FL-PID's engine).
_ROWS_MIN = 10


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
        self.input_tri = _term_triangles(inputs, self.input_names, "input")
        self.input_terms = _term_names(input_terms, self.input_tri)
        out_tri = _term_triangles(outputs, self.output_names, "output")
        output_terms = _term_names(output_terms, out_tri)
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
        _check_term_indices(ante, self.input_tri, self.input_names,
                            "antecedent", "input")
        _check_term_indices(cons, out_tri, self.output_names,
                            "consequent", "output")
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
        #: Cells a loaded file left absent and the loader filled, by output.
        self.filled = {}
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
        # for evaluate_rows: all masks side by side (as 0/1 floats), each
        # output's columns, and the outputs grouped by equal tables
        self._term_mask = np.concatenate(self._masks, axis=1) * 1.0
        ends = np.cumsum([0] + [len(o.terms) for o in self._outputs])
        self._term_cols = [slice(a, b) for a, b in zip(ends, ends[1:])]
        groups = {}
        for o, out in enumerate(self._outputs):
            key = (tuple(out.tri_list), out.lo, out.hi)
            groups.setdefault(key, []).append(o)
        self._output_groups = [(g, np.array(g)) for g in groups.values()]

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
            area, moment = _moments_exact(out, c)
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


    def evaluate_rows(self, X):
        """Crisp outputs ``(N, p)`` for observations X (N, m), row i bit for
        bit :meth:`evaluate_one` ``(X[i])``: the levels of :meth:`levels`
        (min and max are exact, the grades the same formula) and the
        per-observation centroid's breakpoints and sums on all rows at
        once (``_moments_exact_rows``). For the lock-step batch of a
        controller (``FuzzyPIDBatch``); ``"grid"``, and fewer than
        ``_ROWS_MIN`` rows, go row by row.

        Examples
        --------
        >>> import numpy as np
        >>> eng = MamdaniInference([[(-1, -1, 1), (-1, 1, 1)]],
        ...                        [[(0, 0, 1), (0, 1, 1)]], [[0], [1]],
        ...                        [[0], [1]])
        >>> X = np.array([[-0.3], [0.6]])
        >>> bool((eng.evaluate_rows(X)[:, 0]
        ...       == [eng.evaluate_one(x)[0] for x in X.tolist()]).all())
        True
        """
        X = self._check_X(X)
        if self.defuzzification != "exact" or len(X) < _ROWS_MIN:
            return np.array([self.evaluate_one(x) for x in X.tolist()]
                            ).reshape(len(X), len(self._outputs))
        n = len(X)
        # every output term's level at once: max over its rules of the
        # firing (a 0/1 mask times w is w or 0 exactly; max is exact)
        w = self.firing(X)
        levels = (w[:, :, None] * self._term_mask).max(axis=1)
        out = np.empty((n, len(self._outputs)))
        # outputs with the same tables are one call on their stacked rows
        for outputs, cols in self._output_groups:
            c = np.concatenate([levels[:, self._term_cols[o]]
                                for o in outputs])
            area, moment = _moments_exact_rows(self._outputs[outputs[0]], c)
            if not (area > 0.0).all():
                k = int(np.argmin(area > 0.0))
                self._raise_empty(X[k % n], outputs[k // n])
            out[:, cols] = (moment / area).reshape(len(outputs), n).T
        return out


def _term_triangles(sets, names, kind):
    """Validated (n_terms, 3) triangle arrays, one per input or output."""
    out = []
    for name, tri in zip(names, sets):
        tri = check_triangles(tri, f"{kind} {name!r} terms")
        if tri.ndim != 2 or len(tri) == 0:
            raise ValueError(
                f"{kind} {name!r} needs a (n_terms, 3) "
                f"array of triangles, got shape {tri.shape}")
        out.append(tri)
    return out


def _term_names(names, tris):
    """The given term names as tuples, default ``t0, t1, ...`` per variable."""
    return tuple(tuple(n) for n in names) if names else tuple(
        tuple(f"t{k}" for k in range(len(t))) for t in tris)


def _check_term_indices(idx, tris, names, what, kind):
    """Every column j of `idx` must index a term of variable j."""
    for j, (tri, name) in enumerate(zip(tris, names)):
        if idx[:, j].min() < 0 or idx[:, j].max() >= len(tri):
            raise ValueError(
                f"{what} term index out of range for {kind} "
                f"{name!r} ({len(tri)} terms)")


def _grade(x, a1, a2, a3):
    """Membership of a float in one triangle (same rule as `membership`)."""
    if x < a1 or x > a3:
        return 0.0
    if x <= a2:
        return (x - a1) / (a2 - a1) if a2 > a1 else 1.0
    return (a3 - x) / (a3 - a2) if a3 > a2 else 1.0



# the loader builds a MamdaniInference: imported last, re-exported here
