"""Z-number fuzzy inference by alpha-cut interpolation (the paper's Z-FL).

Eqs. 13-17 of the paper with the resolutions of ``docs/method.md``: index
coordinates, observation Z* = (A*, R*), alpha-cut distances over eleven
levels combined Euclidean over the inputs, rule weights
``f_i = (d_i(A*) + d_i(R*))**-p`` with an exact-match rule, consequent
vertex averaging and defuzzification ``P(B*) * P(R*)``.

The per-input alpha-cut distance between A*(u) and an antecedent term is an
exactly piecewise-linear function of the index coordinate u (every alpha-cut
end is affine in u within a cell, so the mean of absolute differences has
kinks only where one of them changes sign). It is tabulated once, at every
kink, when the engine is built; evaluation is then a table lookup that
reproduces the direct formula to rounding (tested against
:func:`alpha_cut_distance`).
"""
import math
import sys
from bisect import bisect_right

import numpy as np

from .sets import ALPHA_LEVELS, alpha_cuts, gmir

#: Distance (index units) below which an observation matches a rule exactly.
EXACT_MATCH_TOL = 1e-12
_CHUNK = 1024
#: The rule sets eq. 13 can average over (:class:`ZFLInference` ``rules``).
RULE_SETS = ("all", "flanking")


def max_weight_exponent(rule_base):
    """Largest weight exponent p for which no weight sum can overflow.

    An observation that matches no rule exactly has every rule distance
    ``delta_i > EXACT_MATCH_TOL`` (else the exact-match rule applies), so
    every weight ``f_i = delta_i**-p < EXACT_MATCH_TOL**-p``. The engine
    sums ``f_i m_ij`` over the ``n`` rules for each column j of the
    consequent moments (GMIR of the consequents, of their reliabilities,
    and 1), all of magnitude at most ``M``; no partial sum can overflow
    while ``n M EXACT_MATCH_TOL**-p <= DBL_MAX``, i.e.

        p <= log(DBL_MAX / (n M)) / log(1 / EXACT_MATCH_TOL).

    An observation within ``EXACT_MATCH_TOL * (1 + 1e-6)`` of a rule
    reaches ``f_i`` within a factor ``1e-6 p`` of the bound, so the bound
    is tight to ``log10(n) / 12`` (0.18 for 153 rules).

    Parameters
    ----------
    rule_base : RuleBase

    Returns
    -------
    float
        The bound (25.44 for the paper's Table 1 at omega_max = 6 rad/s).
    """
    moments = np.abs(np.hstack([
        rule_base.consequent_values(),
        gmir(rule_base.consequent_reliability_triangles())]))
    largest = max(1.0, float(moments.max()))
    return (math.log(sys.float_info.max / (rule_base.n_rules * largest))
            / math.log(1.0 / EXACT_MATCH_TOL))


def alpha_cut_distance(a, b, alphas=ALPHA_LEVELS):
    """Mean alpha-cut distance between triangles (docs/method.md, §3.3).

    ``d = mean_alpha ( |L_alpha(a) - L_alpha(b)| + |U_alpha(a) - U_alpha(b)| ) / 2``

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Triangles, broadcast against each other.
    """
    la, ua = alpha_cuts(a, alphas)
    lb, ub = alpha_cuts(b, alphas)
    return 0.5 * (np.abs(la - lb) + np.abs(ua - ub)).mean(axis=-1)


class _InputDistances:
    """Alpha-cut distances from an observation to every term of one input."""

    def __init__(self, variable, alphas):
        self.variable = variable
        self.alphas = np.asarray(alphas, dtype=float)
        c = np.array(variable.cores)
        self.cores, self.cores_list = c, c.tolist()
        self.lo, self.hi = float(c[0]), float(c[-1])
        n = variable.n_terms
        self.last_cell = n - 2
        k, s = variable.index_coordinates(variable.triangles)
        idx = k + s                                     # (n, 3) index coords
        self.terms_idx = idx
        self.left_spread = np.arange(n) - idx[:, 0]
        self.right_spread = idx[:, 2] - np.arange(n)
        grid = self._kinks()
        self.grid, self.grid_list = grid, grid.tolist()
        self.values = self.direct(grid)                 # (K, n)
        self.slopes = np.diff(self.values, axis=0) / np.diff(grid)[:, None]
        # the same table over the input's own axis: u is affine in x within
        # a cell and every core is a breakpoint, so d is affine in x on each
        # segment too; the per-step and batch paths then skip the index map
        k = np.clip(np.floor(grid).astype(int), 0, self.last_cell)
        grid_x = c[k] + (grid - k) * (c[k + 1] - c[k])
        on_core = grid == np.round(grid)
        grid_x[on_core] = c[grid[on_core].astype(int)]
        # kinks found within an ulp of a core collapse onto it in x
        keep = np.concatenate([[True], np.diff(grid_x) > 0])
        grid_x, values_x = grid_x[keep], self.values[keep]
        slopes_x = np.diff(values_x, axis=0) / np.diff(grid_x)[:, None]
        self.grid_x, self.grid_x_list = grid_x, grid_x.tolist()
        self.values_x, self.slopes_x = values_x, slopes_x
        # observation-last copies: batch arithmetic then runs along long,
        # contiguous rows instead of the 9- or 17-term axis
        self.values_x_t = np.ascontiguousarray(values_x.T)
        self.slopes_x_t = np.ascontiguousarray(slopes_x.T)

    def index(self, x):
        """Index coordinate u of clipped inputs `x` (array)."""
        x = np.clip(x, self.lo, self.hi)
        k = np.clip(np.searchsorted(self.cores, x, side="right") - 1,
                    0, self.last_cell)
        return (x - self.cores[k]) / (self.cores[k + 1] - self.cores[k]) + k

    def observation(self, u):
        """Observation triangles A*(u), shape (N, 3), in index coordinates."""
        k = np.clip(np.floor(u).astype(int), 0, self.last_cell)
        s = u - k
        left = (1 - s) * self.left_spread[k] + s * self.left_spread[k + 1]
        right = (1 - s) * self.right_spread[k] + s * self.right_spread[k + 1]
        return np.stack([u - left, u, u + right], axis=-1)

    def direct(self, u):
        """Distances by the definition, shape (N, n_terms) (reference)."""
        obs = self.observation(np.asarray(u, dtype=float))
        return alpha_cut_distance(obs[:, None, :], self.terms_idx[None],
                                  self.alphas)

    def _kinks(self):
        """All u where some alpha-cut end difference changes sign."""
        n = self.variable.n_terms
        lt, ut = alpha_cuts(self.terms_idx, self.alphas)   # (n, A)
        w = 1.0 - self.alphas                              # (A,)
        points = [np.arange(n, dtype=float)]
        for k in range(n - 1):
            ls, rs = self.left_spread, self.right_spread
            # lower end: (k + s) - w (ls_k + s (ls_k1 - ls_k)) - lt = a + b s
            a_lo = k - w * ls[k] - lt
            b_lo = 1.0 - w * (ls[k + 1] - ls[k]) + 0 * lt
            a_up = k + w * rs[k] - ut
            b_up = 1.0 + w * (rs[k + 1] - rs[k]) + 0 * ut
            for a, b in ((a_lo, b_lo), (a_up, b_up)):
                with np.errstate(divide="ignore", invalid="ignore"):
                    s = -a / b
                s = s[np.isfinite(s) & (s > 0) & (s < 1)]
                points.append(k + s)
        return np.unique(np.concatenate(points))

    def distances(self, u):
        """Tabulated distances for index coordinates `u` (N,) -> (N, n)."""
        i = np.clip(np.searchsorted(self.grid, u, side="right") - 1,
                    0, len(self.grid) - 2)
        return self.values[i] + (u - self.grid[i])[:, None] * self.slopes[i]

    def distances_of_inputs(self, x):
        """Tabulated distances for raw inputs `x` (N,), observation-last:
        (n, N). Inputs are clipped to the universe first."""
        # ndarray.clip and minimum/maximum: np.clip's results without its
        # dispatch (tens of microseconds on an int array, more than the
        # arithmetic on the few rows of a root search)
        x = x.clip(self.lo, self.hi)
        i = np.minimum(np.maximum(
            np.searchsorted(self.grid_x, x, side="right") - 1, 0),
            len(self.grid_x) - 2)
        return (np.take(self.values_x_t, i, axis=1)
                + (x - self.grid_x[i]) * np.take(self.slopes_x_t, i, axis=1))

    def distances_of_input(self, x):
        """Tabulated distances for one raw input (float) -> (n,)."""
        x = min(max(x, self.lo), self.hi)
        g = self.grid_x_list
        i = min(max(bisect_right(g, x) - 1, 0), len(g) - 2)
        return self.values_x[i] + (x - g[i]) * self.slopes_x[i]

    def distances_one(self, u):
        """Tabulated distances for one index coordinate (float) -> (n,)."""
        i = min(max(bisect_right(self.grid_list, u) - 1, 0),
                len(self.grid_list) - 2)
        return self.values[i] + (u - self.grid_list[i]) * self.slopes[i]


class ZFLInference:
    """Z-number alpha-cut interpolative reasoning with GMIR defuzzification.

    Parameters
    ----------
    rule_base : RuleBase
        Rules with Z-number antecedents and consequents.
    p : float, default 4
        Weight exponent of ``f_i = delta_i**-p``; eq. 14 of the paper has
        p = 1 (see ``docs/method.md`` for why the default is 4).
    observation_reliability : str, default "U"
        Name of the reliability term R* given to every observation.
    alphas : array_like, optional
        Alpha-levels of the distance (default 0, 0.1, ..., 1).
    rules : {"all", "flanking"}, default "all"
        The rules the weighted average of eq. 13 runs over: ``"all"``
        (the paper's eq. 13: every rule, Shepard-like) or ``"flanking"``
        (Kóczy–Hirota's original reasoning: only the 2^m rules of the
        table cell around the observation, the rules whose antecedents
        flank it in every input; with p = 1 KH's linear interpolation).
        The map of ``"flanking"`` jumps where an observation crosses a
        core (the cell changes; ``docs/method.md`` §5).

    Notes
    -----
    Observations are in the rule base's units (e.g. phi_e in degrees);
    :class:`zfl_analysis.maps.FuzzyMap` converts signals at the boundary.
    Everything except the observation is computed here, once.
    """

    def __init__(self, rule_base, p=4, observation_reliability="U",
                 alphas=ALPHA_LEVELS, rules="all"):
        if rules not in RULE_SETS:
            raise ValueError(f"rules must be one of {RULE_SETS}, got "
                             f"{rules!r}")
        self.rules = rules
        p = float(p)
        if not (np.isfinite(p) and p > 0):
            raise ValueError(f"weight exponent p must be positive, got {p!r}")
        p_max = max_weight_exponent(rule_base)
        if p > p_max:
            raise ValueError(
                f"weight exponent p must be in (0, {p_max:.4g}] for rule base"
                f" {rule_base.source} (beyond it the weights delta**-p of an "
                f"observation near a rule overflow), got {p!r}")
        if observation_reliability not in rule_base.reliability:
            raise ValueError(
                f"observation reliability {observation_reliability!r} is not"
                " a reliability term of the rule base; known: "
                + ", ".join(rule_base.reliability))
        self.rule_base, self.p = rule_base, p
        self.alphas = np.asarray(alphas, dtype=float)
        self._inputs = [_InputDistances(v, self.alphas)
                        for v in rule_base.inputs]
        # d_i(R*) of eq. 14 for every reliability term R* the observation
        # can have, once: the reliability path (an observation whose R*
        # follows the measurement, docs/method.md §5c) is then a look-up
        ante_rel = rule_base.antecedent_reliability_triangles()
        self.reliability_distances = {}
        for term, r_obs in rule_base.reliability.items():
            d_rel = alpha_cut_distance(r_obs, ante_rel, self.alphas)
            dist = np.sqrt((d_rel ** 2).sum(axis=1))                # (n,)
            dist.setflags(write=False)
            self.reliability_distances[term] = (dist, not np.any(dist))
        self.observation_reliability = observation_reliability
        self.reliability_distance, self._no_rel_distance = \
            self.reliability_distances[observation_reliability]
        # a sparse table (docs/method.md §5b): Kóczy–Hirota's flanking
        # rules may all be absent; such an observation uses every rule
        sizes = [v.n_terms for v in rule_base.inputs]
        self._complete = rule_base.n_rules == int(np.prod(sizes))
        n_out = len(rule_base.outputs)
        self._n_out = n_out
        # one product gives sum f P(B), sum f P(R) and sum f for all outputs
        self._moments = np.hstack([
            rule_base.consequent_values(),
            gmir(rule_base.consequent_reliability_triangles()),
            np.ones((rule_base.n_rules, 1))])
        order = rule_base.grid_order()
        self._grid = order if order is not None and len(order) == 2 else None
        self._antecedents = [np.array(rule_base.antecedents[:, j])
                             for j in range(len(rule_base.inputs))]
        self._eps_sq = EXACT_MATCH_TOL ** 2

    # ------------------------------------------------------------ pieces
    def index_coordinates(self, X):
        """Index coordinates of observations X (N, m) -> (N, m)."""
        X = np.asarray(X, dtype=float)
        return np.stack([t.index(X[:, j]) for j, t in enumerate(self._inputs)],
                        axis=1)

    def input_distances(self, X, exact=False):
        """Per-input alpha-cut distances d^A_jt: list of (N, n_j) arrays.

        ``exact=True`` evaluates the definition instead of the table.
        """
        U = self.index_coordinates(X)
        return [(t.direct if exact else t.distances)(U[:, j])
                for j, t in enumerate(self._inputs)]

    def rule_distances(self, X, exact=False):
        """``delta_i = d_i(A*) + d_i(R*)`` for every rule, shape (N, n)."""
        d = self.input_distances(X, exact)
        q = sum(dj[:, a] ** 2 for dj, a in zip(d, self._antecedents))
        return np.sqrt(q) + self.reliability_distance

    def weights(self, X, exact=False):
        """Normalised rule weights f_i / sum f, shape (N, n)."""
        f = self._weights_from_delta(self.rule_distances(X, exact))
        if self.rules == "flanking":
            f = f * self._flanking_rules(X).T
        return f / f.sum(axis=1, keepdims=True)

    def flanking(self, X):
        """Which rules flank each observation, observation-last (n, N) bool.

        Rule i flanks observation x when, in every input j, its term is
        one of the two whose cores bound x_j's cell (``k_j`` and
        ``k_j + 1`` with ``k_j = floor(u_j)``, the last cell for the
        universe's upper end): the 2^m rules Kóczy–Hirota interpolate.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        mask = np.ones((self.rule_base.n_rules, X.shape[0]), dtype=bool)
        for j, t in enumerate(self._inputs):
            k = np.clip(np.floor(t.index(X[:, j])).astype(int), 0,
                        t.last_cell)
            a = self._antecedents[j][:, None]
            mask &= (a == k[None, :]) | (a == k[None, :] + 1)
        return mask

    def _flanking_rules(self, X):
        """:meth:`flanking`, except that an observation none of whose
        flanking rules exists (a sparse table, docs/method.md §5b) gets
        every rule: the average of eq. 13 over all present rules."""
        mask = self.flanking(X)
        if not self._complete:
            mask[:, ~mask.any(axis=0)] = True
        return mask

    def _weights_from_delta(self, delta):
        tol = EXACT_MATCH_TOL
        f = np.maximum(delta, tol) ** -self.p
        hit = delta.min(axis=1) <= tol
        if hit.any():
            f[hit] = delta[hit] <= tol
        return f

    # ------------------------------------------------------------ inference
    def _weights_t(self, d, out=None, rel=None):
        """Un-normalised rule weights, observation-last.

        Parameters
        ----------
        d : list of ndarray, shape (n_j, N)
            Per-input distances to every term.
        out : ndarray, shape (n, N), optional
            Buffer for the result (grid rule bases only).
        rel : tuple, optional
            ``(d_i(R*) (n,), all zero)`` of the observation's reliability
            term (:attr:`reliability_distances`); default the engine's
            ``observation_reliability``.

        Returns
        -------
        ndarray, shape (n, N)
        """
        eps_sq = self._eps_sq
        rel_distance, no_rel_distance = rel or (self.reliability_distance,
                                                self._no_rel_distance)
        if self._grid is not None and no_rel_distance:
            a, b = self._grid
            A, B = d[a] * d[a], d[b] * d[b]
            n_obs = A.shape[1]
            if out is None:
                out = np.empty((A.shape[0] * B.shape[0], n_obs))
            f = out
            np.add(A[:, None, :], B[None, :, :],
                   out=f.reshape(A.shape[0], B.shape[0], n_obs))
            # min over the grid of A_a + B_b is min A + min B
            hit = np.flatnonzero(A.min(axis=0) + B.min(axis=0) <= eps_sq)
            self._inverse_power(f)
            if hit.size:
                q_hit = (A[:, None, hit] + B[None, :, hit]).reshape(-1, hit.size)
                f[:, hit] = q_hit <= eps_sq
            return f
        q = sum(dj[a] ** 2 for dj, a in zip(d, self._antecedents))
        if no_rel_distance:
            hit = q.min(axis=0) <= eps_sq
            f = self._inverse_power(q.copy())
            if hit.any():
                f[:, hit] = q[:, hit] <= eps_sq
            return f
        delta = np.sqrt(q) + rel_distance[:, None]
        return self._weights_from_delta(delta.T).T


    def _inverse_power(self, q):
        """``q ** (-p/2)`` in place; q = 0 gives inf (exact matches are
        handled by the caller)."""
        half = 0.5 * self.p
        with np.errstate(divide="ignore", over="ignore"):
            if half == 2.0:
                np.multiply(q, q, out=q)
                return np.divide(1.0, q, out=q)
            if half == 1.0:
                return np.divide(1.0, q, out=q)
            return np.power(q, -half, out=q)

    def _defuzzify(self, moments):
        """Crisp outputs from ``[sum f P(B), sum f P(R), sum f]`` columns."""
        p = self._n_out
        total = moments[..., -1:]
        return (moments[..., :p] / total) * (moments[..., p:2 * p] / total)

    def __call__(self, X):
        """Crisp outputs ``P(B*) * P(R*)`` for observations X (N, m).

        Observations are in the rule base's units and assumed finite (the
        public :class:`~zfl_analysis.maps.FuzzyMap` checks them).
        """
        # (N, n) @ (n, 2p+1) with the weights' transposed view: this BLAS
        # shape stays single-threaded, so it does not stall when the other
        # core is busy (the (2p+1, n) @ (n, N) form did)
        return self._chunked(X, lambda f, moments: f.T @ moments)

    def evaluate_rows(self, X, reliability=None):
        """As :meth:`__call__`, but each row bit-identical to :meth:`evaluate_one`.

        The weighted sums ``f @ [P(B), P(R), 1]`` are one matrix-vector
        product per observation (NumPy's stacked ``matmul``), as
        :meth:`evaluate_one` does, instead of one matrix-matrix product
        whose sums BLAS orders differently depending on N (a few ulps,
        which a closed loop can amplify). For the lock-step batch
        simulator (:func:`zfl_analysis.run_batch`).

        Parameters
        ----------
        X : ndarray, shape (N, m)
            Observations in the rule base's units, finite.
        reliability : str or sequence of str, optional
            The observations' reliability term R*, one for all or one per
            row (the reliability path, docs/method.md §5c); default the
            engine's ``observation_reliability``. Row i equals
            ``evaluate_one(X[i], reliability[i])`` bit for bit.

        Returns
        -------
        ndarray, shape (N, p)
        """
        def rows(f, moments):
            # contiguous rows: the strided view's product differs from
            # evaluate_one's in the last bit for some rule counts (15)
            return np.matmul(np.ascontiguousarray(f.T)[:, None, :],
                             moments)[:, 0]

        if reliability is None or isinstance(reliability, str):
            return self._chunked(X, rows, self._rel(reliability))
        terms = np.asarray(reliability, dtype=object)
        X = np.asarray(X, dtype=float)
        if terms.shape != (X.shape[0],):
            raise ValueError(f"reliability: one term per observation "
                             f"({X.shape[0]}), got shape {terms.shape}")
        out = np.empty((X.shape[0], self._n_out))
        for term in dict.fromkeys(terms.tolist()):
            at = np.flatnonzero(terms == term)
            out[at] = self._chunked(X[at], rows, self._rel(term))
        return out

    def _rel(self, term):
        """:attr:`reliability_distances` of `term` (None: the engine's)."""
        if term is None:
            return None
        try:
            return self.reliability_distances[term]
        except (KeyError, TypeError):
            raise ValueError(
                f"observation reliability {term!r} is not a reliability term"
                " of the rule base; known: "
                + ", ".join(self.reliability_distances)) from None

    def _chunked(self, X, weighted_sums, rel=None):
        """Outputs for X (N, m) in chunks of :data:`_CHUNK` rows, the
        weighted sums ``weighted_sums(f, moments) -> (N, 2p+1)`` of the
        transposed weights f (n, N); `rel` as in :meth:`_weights_t`."""
        X = np.asarray(X, dtype=float)
        out = np.empty((X.shape[0], self._n_out))
        moments = self._moments
        buffer = np.empty((self.rule_base.n_rules, min(_CHUNK, len(X))))
        for start in range(0, X.shape[0], _CHUNK):
            Xc = X[start:start + _CHUNK]
            d = [t.distances_of_inputs(Xc[:, j])
                 for j, t in enumerate(self._inputs)]
            f = self._weights_t(d, out=buffer[:, :len(Xc)], rel=rel)
            if self.rules == "flanking":
                f *= self._flanking_rules(Xc)
            out[start:start + _CHUNK] = self._defuzzify(
                weighted_sums(f, moments))
        return out

    def evaluate_one(self, x, reliability=None):
        """Crisp outputs for one observation (sequence of m floats) -> (p,).

        `reliability` is the observation's reliability term R* (default
        the engine's ``observation_reliability``), docs/method.md §5c.
        """
        d = [t.distances_of_input(xj)[:, None]
             for t, xj in zip(self._inputs, x)]
        f = self._weights_t(d, rel=self._rel(reliability))[:, 0]
        if self.rules == "flanking":
            f = f * self._flanking_rules(
                np.asarray(x, dtype=float)[None, :])[:, 0]
        return self._defuzzify(f @ self._moments)

    def consequent(self, X):
        """The interpolated consequent Z-numbers before defuzzification.

        Returns
        -------
        B, R : ndarray, shape (N, p, 3)
            Vertex-averaged restriction and reliability triangles of eq. 13.
        """
        w = self.weights(X)
        rb = self.rule_base
        B = np.einsum("ni,ipk->npk", w, rb.consequent_triangles())
        R = np.einsum("ni,ipk->npk", w, rb.consequent_reliability_triangles())
        return B, R
