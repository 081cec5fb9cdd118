"""Zero-order Sugeno type-1 fuzzy inference (eqs. 6-8 of the paper).

Rule strength is the product of the antecedent grades (eq. 8) and the
output the strength-weighted mean of crisp consequents (eq. 7). Each
consequent is the GMIR of the rule's consequent triangle; reliabilities are
neglected, as the paper does for its FL baseline.

When every input is a Ruspini partition and the rules form a complete grid,
at most 2**m rules fire and the map is the multilinear interpolation of the
consequent grid in index coordinates; the engine then evaluates it that way
(tested against the general product-sum form).
"""
from bisect import bisect_right

import numpy as np

from .sets import membership

_CHUNK = 8192


class SugenoInference:
    """Zero-order Sugeno inference over a rule base.

    Parameters
    ----------
    rule_base : RuleBase
    consequents : array_like, shape (n, p), optional
        Crisp rule consequents; default the GMIR of each consequent triangle.

    Notes
    -----
    Observations are in the rule base's units; inputs are clipped to each
    variable's universe (the span of its cores) before evaluation.
    """

    def __init__(self, rule_base, consequents=None):
        self.rule_base = rule_base
        C = (rule_base.consequent_values() if consequents is None
             else np.asarray(consequents, dtype=float))
        if C.shape != (rule_base.n_rules, len(rule_base.outputs)):
            raise ValueError(
                f"consequents must have shape {(rule_base.n_rules, len(rule_base.outputs))},"
                f" got {C.shape}")
        self.consequents = C
        self._lo = np.array([v.universe[0] for v in rule_base.inputs])
        self._hi = np.array([v.universe[1] for v in rule_base.inputs])
        self._tri = [v.triangles for v in rule_base.inputs]
        self._ante = [np.array(rule_base.antecedents[:, j])
                      for j in range(len(rule_base.inputs))]
        interpolable = (len(rule_base.inputs) == 2
                        and rule_base.grid_order() is not None
                        and all(v.is_ruspini() for v in rule_base.inputs))
        self.bilinear = interpolable
        if interpolable:
            sizes = [v.n_terms for v in rule_base.inputs]
            grid = np.empty(sizes + [C.shape[1]])
            grid[tuple(rule_base.antecedents.T)] = C
            self._grid = grid
            self._grid_list = grid.tolist()
            self._cores = [np.array(v.cores) for v in rule_base.inputs]
            self._cores_list = [c.tolist() for c in self._cores]

    def general(self, X):
        """The product-sum form of eqs. 7-8 for every rule (reference)."""
        X = np.clip(np.asarray(X, dtype=float), self._lo, self._hi)
        f = np.ones((X.shape[0], self.rule_base.n_rules))
        for j, (tri, a) in enumerate(zip(self._tri, self._ante)):
            f *= membership(tri, X[:, j, None])[:, a]
        total = f.sum(axis=1)
        if np.any(total <= 0):
            bad = int(np.argmax(total <= 0))
            raise ValueError(
                f"no rule of {self.rule_base.source} fires for observation "
                f"{X[bad].tolist()} (the antecedent terms leave a gap)")
        return (f @ self.consequents) / total[:, None]

    def _cells(self, X):
        X = np.clip(X, self._lo, self._hi)
        cells = []
        for j, c in enumerate(self._cores):
            k = np.clip(np.searchsorted(c, X[:, j], side="right") - 1,
                        0, len(c) - 2)
            cells.append((k, (X[:, j] - c[k]) / (c[k + 1] - c[k])))
        return cells

    def __call__(self, X):
        """Outputs for observations X (N, m) -> (N, p)."""
        X = np.asarray(X, dtype=float)
        if not self.bilinear:
            return np.concatenate([self.general(X[i:i + _CHUNK])
                                   for i in range(0, len(X), _CHUNK)]
                                  or [np.empty((0, self.consequents.shape[1]))])
        (k0, s0), (k1, s1) = self._cells(X)
        g = self._grid
        s0, s1 = s0[:, None], s1[:, None]
        return ((1 - s0) * ((1 - s1) * g[k0, k1] + s1 * g[k0, k1 + 1])
                + s0 * ((1 - s1) * g[k0 + 1, k1] + s1 * g[k0 + 1, k1 + 1]))

    def evaluate_one(self, x):
        """Outputs for one observation (sequence of m floats) -> list."""
        if not self.bilinear:
            return self.general(np.asarray(x, dtype=float)[None])[0]
        ks = []
        for xj, lo, hi, c in zip(x, self._lo, self._hi, self._cores_list):
            xj = min(max(xj, lo), hi)
            k = min(max(bisect_right(c, xj) - 1, 0), len(c) - 2)
            ks.append((k, (xj - c[k]) / (c[k + 1] - c[k])))
        (k0, s0), (k1, s1) = ks
        g = self._grid_list
        a, b, c_, d = g[k0][k1], g[k0][k1 + 1], g[k0 + 1][k1], g[k0 + 1][k1 + 1]
        return [(1 - s0) * ((1 - s1) * a[i] + s1 * b[i])
                + s0 * ((1 - s1) * c_[i] + s1 * d[i]) for i in range(len(a))]
