"""Evaluating a type-1 :class:`~.fis_model.FIS` as MATLAB's ``evalfis`` does.

For observations ``X`` (N, m), vectorised over N (docs/method.md §20):

1. inputs are clipped to each input's ``Range`` (``clip=True``, default;
   MATLAB warns and evaluates the MFs where the value is);
2. each rule's antecedent grades (NOT: ``1 - mu``; index 0: the input is
   not used) are combined by ``AndMethod`` (min, prod) or ``OrMethod``
   (max, probor) by the rule's connective, then multiplied by its weight:
   the firing strength ``w_i``;
3. Sugeno: rule output ``z_i`` is the constant or ``p . x + r`` (x the
   clipped inputs); ``wtaver`` gives ``sum w z / sum w``, ``wtsum``
   ``sum w z`` (rules with consequent 0 for an output are left out);
4. Mamdani: each output is sampled on ``points`` equally spaced values of
   its Range (MATLAB's ``NumSamplePoints``, default 101); rule i's
   consequent ``mu_B(y)`` (NOT: ``1 - mu``) is implied by ``ImpMethod``
   (min: ``min(w_i, mu_B)``, prod: ``w_i mu_B``), aggregated over the rules
   by ``AggMethod`` (max, sum, probor) and defuzzified: ``centroid`` is
   ``sum y mu / sum mu`` on the samples, ``mom`` the mean of the samples
   where ``mu`` is largest.

An observation that fires no rule (``sum w = 0``; a Mamdani aggregate of
zero area) has no output; MATLAB returns the middle of the range with a
warning, this engine raises naming the observation.

>>> from zfl_analysis.fuzzy.fis_file import parse_fis, _EXAMPLE
>>> FisInference(parse_fis(_EXAMPLE))(np.array([[0.3]])).tolist()
[[0.5]]
"""
import numpy as np

from .fis_model import MF_PARAMETERS, FisError
from .sets import membership

__all__ = ["FisInference", "DEFAULT_POINTS"]

#: MATLAB's default number of samples of a Mamdani output.
DEFAULT_POINTS = 101
#: Largest temporary of one chunk, elements: the Mamdani (rows, rules,
#: samples) array stays near 32 MB.
_CHUNK_ELEMENTS = 1 << 22


def _probor(a, b):
    return a + b - a * b


def _grades_function(kind, params):
    """``f(x)`` -> grades (N, T) of the MFs of one `kind` with `params`
    (one tuple per MF), parameters stacked once here."""
    p = np.array(params, dtype=float)                         # (T, n)
    if kind == "trimf":
        return lambda x: membership(p, x)
    f = MF_PARAMETERS[kind][1]
    cols = tuple(p[:, i] for i in range(p.shape[1]))
    return lambda x: f(x, *cols)


def _reduce(values, method, axis):
    """AND/OR/aggregation of `values` along `axis` by MATLAB's name."""
    if method in ("min",):
        return values.min(axis=axis)
    if method in ("max",):
        return values.max(axis=axis)
    if method == "prod":
        return values.prod(axis=axis)
    if method == "sum":
        return values.sum(axis=axis)
    if method == "probor":
        values = np.moveaxis(values, axis, 0)
        out = values[0]
        for v in values[1:]:
            out = _probor(out, v)
        return out
    raise FisError(f"unknown method {method!r}")


class FisInference:
    """A type-1 FIS as an engine: ``__call__(X)`` (N, m) -> (N, p).

    Parameters
    ----------
    fis : FIS
    points : int or sequence of int, default 101
        Samples of each Mamdani output's range (MATLAB's
        ``NumSamplePoints``); per output if a sequence.
    clip : bool, default True
        Clip inputs to their ranges first (see the module docstring).

    Notes
    -----
    Observations are in the FIS's own units. :meth:`evaluate_one` is the
    same computation on one row.
    """

    def __init__(self, fis, points=DEFAULT_POINTS, clip=True):
        self.fis = fis
        self.rule_base = fis
        self.clip = bool(clip)
        m, p = len(fis.inputs), len(fis.outputs)
        self._lo = np.array([v.range[0] for v in fis.inputs], dtype=float)
        self._hi = np.array([v.range[1] for v in fis.inputs], dtype=float)
        R = len(fis.rules)
        if R == 0:
            raise FisError(f"{fis.source}: the FIS has no rules")
        ante = np.array([r.antecedent for r in fis.rules], dtype=int)
        cons = np.array([r.consequent for r in fis.rules], dtype=int)
        self._ante, self._cons = ante.reshape(R, m), cons.reshape(R, p)
        self._weight = np.array([r.weight for r in fis.rules], dtype=float)
        self._or = np.array([r.connective == 2 for r in fis.rules])
        self._methods = dict(fis.methods)
        # per input: the MFs grouped by type, evaluated in one call each
        self._mf_groups = []
        for var in fis.inputs:
            groups = {}
            for k, mf in enumerate(var.mfs):
                groups.setdefault(mf.kind, []).append(k)
            self._mf_groups.append([
                (_grades_function(kind, [var.mfs[k].params for k in idx]),
                 np.array(idx)) for kind, idx in groups.items()])
        # per input: gather index, NOT mask and unused mask (None if none)
        self._gather = [np.maximum(np.abs(self._ante[:, j]) - 1, 0)
                        for j in range(m)]
        self._negated = [(self._ante[:, j] < 0) if (self._ante[:, j] < 0).any()
                         else None for j in range(m)]
        self._unused = [(self._ante[:, j] == 0) if (self._ante[:, j] == 0).any()
                        else None for j in range(m)]
        self._unit_weights = bool(np.all(self._weight == 1.0))
        if fis.type == "mamdani":
            if np.ndim(points) == 0:
                points = [points] * p
            if len(points) != p or any(int(g) != g or g < 2 for g in points):
                raise FisError(f"{fis.source}: points must be an integer >= 2"
                               f" (or one per output), got {points!r}")
            self._grids = [np.linspace(v.range[0], v.range[1], int(g))
                           for v, g in zip(fis.outputs, points)]
            # (T_o + 1, G): row 0 is "no consequent" (all zero)
            self._out_mu = [np.vstack([np.zeros_like(y)]
                                      + [mf(y) for mf in v.mfs])
                            for v, y in zip(fis.outputs, self._grids)]
        else:
            self._sugeno = []
            for o, v in enumerate(fis.outputs):
                coef = np.zeros((len(v.mfs) + 1, m + 1))
                for k, mf in enumerate(v.mfs, start=1):
                    if mf.kind == "constant":
                        coef[k, m] = mf.params[0]
                    else:
                        coef[k] = mf.params
                self._sugeno.append(coef[self._cons[:, o]])   # (R, m + 1)
            self._sugeno_constant = self._sugeno_used = None
            if all(not c[:, :m].any() for c in self._sugeno):
                used = (self._cons != 0).astype(float)           # (R, p)
                self._sugeno_used = used
                self._sugeno_constant = np.column_stack(
                    [c[:, m] for c in self._sugeno]) * used

    def firing(self, X):
        """Rule firing strengths ``w`` (N, n_rules), weights included,
        for observations in the FIS's units (clipped if ``clip``)."""
        X = self._prepare(X)
        return self._firing(X)

    def _prepare(self, X):
        X = np.asarray(X, dtype=float)
        m = len(self.fis.inputs)
        if X.ndim != 2 or X.shape[1] != m:
            raise FisError(f"{self.fis.source}: observations must have shape"
                           f" (N, {m}), got {X.shape}")
        return X.clip(self._lo, self._hi) if self.clip else X

    def _grades(self, j, x):
        """Grades (N, T_j) of column `x` in input j's MFs."""
        var_groups = self._mf_groups[j]
        if len(var_groups) == 1:
            return var_groups[0][0](x[:, None])
        mu = np.empty((len(x), len(self.fis.inputs[j].mfs)))
        for f, idx in var_groups:
            mu[:, idx] = f(x[:, None])
        return mu

    def _combine(self, parts, method):
        out = parts[0]
        for g in parts[1:]:
            if method == "min":
                out = np.minimum(out, g)
            elif method == "max":
                out = np.maximum(out, g)
            elif method == "prod":
                out = out * g
            else:                                            # probor
                out = _probor(out, g)
        return out

    def _firing(self, X):
        ands, ors = [], []
        for j in range(X.shape[1]):
            g = self._grades(j, X[:, j])[:, self._gather[j]]      # (N, R)
            if self._negated[j] is not None:
                g = np.where(self._negated[j], 1.0 - g, g)
            unused = self._unused[j]
            # an unused input is the identity of the rule's connective
            ands.append(g if unused is None else np.where(unused, 1.0, g))
            ors.append(g if unused is None else np.where(unused, 0.0, g))
        if not self._or.any():
            w = self._combine(ands, self._methods["AndMethod"])
        elif self._or.all():
            w = self._combine(ors, self._methods["OrMethod"])
        else:
            w = np.where(self._or, self._combine(ors, self._methods["OrMethod"]),
                         self._combine(ands, self._methods["AndMethod"]))
        return w if self._unit_weights else w * self._weight

    def _no_rule(self, X, rows, output):
        i = int(np.flatnonzero(rows)[0])
        raise FloatingPointError(
            f"{self.fis.source}: no rule fires output {output!r} for "
            f"observation {X[i].tolist()} (MATLAB would return the middle of"
            " its range)")

    def _sugeno_out(self, X, w):
        if self._sugeno_constant is not None:
            # every consequent a constant: one product for all outputs
            # (rules without an output have weight 0 in its column)
            num = w @ self._sugeno_constant                     # (N, p)
            if self._methods["DefuzzMethod"] == "wtsum":
                return num
            den = w @ self._sugeno_used                         # (N, p)
            if (den <= 0).any():
                o = int(np.flatnonzero((den <= 0).any(axis=0))[0])
                self._no_rule(X, den[:, o] <= 0, self.fis.outputs[o].name)
            return num / den
        out = np.empty((X.shape[0], len(self.fis.outputs)))
        Xa = np.column_stack([X, np.ones(len(X))])
        for o, coef in enumerate(self._sugeno):
            used = self._cons[:, o] != 0
            wo = w[:, used]
            z = Xa @ coef[used].T                                    # (N, R)
            num = (wo * z).sum(axis=1)
            if self._methods["DefuzzMethod"] == "wtsum":
                out[:, o] = num
                continue
            den = wo.sum(axis=1)
            if (den <= 0).any():
                self._no_rule(X, den <= 0, self.fis.outputs[o].name)
            out[:, o] = num / den
        return out

    def _mamdani_out(self, X, w):
        out = np.empty((X.shape[0], len(self.fis.outputs)))
        imp, agg = self._methods["ImpMethod"], self._methods["AggMethod"]
        for o, (y, table) in enumerate(zip(self._grids, self._out_mu)):
            c = self._cons[:, o]
            used = c != 0
            mu_b = table[np.abs(c[used])]                            # (R, G)
            mu_b = np.where((c[used] < 0)[:, None], 1.0 - mu_b, mu_b)
            wo = w[:, used, None]
            implied = (np.minimum(wo, mu_b[None]) if imp == "min"
                       else wo * mu_b[None])                         # (N, R, G)
            mu = _reduce(implied, agg, 1)                            # (N, G)
            if self._methods["DefuzzMethod"] == "centroid":
                area = mu.sum(axis=1)
                if (area <= 0).any():
                    self._no_rule(X, area <= 0, self.fis.outputs[o].name)
                out[:, o] = (mu @ y) / area
            else:                                                    # mom
                top = mu.max(axis=1, keepdims=True)
                if (top <= 0).any():
                    self._no_rule(X, top[:, 0] <= 0, self.fis.outputs[o].name)
                at = mu == top
                out[:, o] = (at @ y) / at.sum(axis=1)
        return out

    def __call__(self, X):
        """Outputs (N, p) for observations X (N, m) in the FIS's units."""
        X = self._prepare(X)
        width = len(self.fis.rules) * (
            max(len(y) for y in self._grids) if self.fis.type == "mamdani"
            else len(self.fis.inputs) + 1)
        chunk = max(1, _CHUNK_ELEMENTS // width)
        parts = []
        for i in range(0, max(len(X), 1), chunk):
            Xi = X[i:i + chunk]
            w = self._firing(Xi)
            parts.append(self._sugeno_out(Xi, w) if self.fis.type == "sugeno"
                         else self._mamdani_out(Xi, w))
        return np.concatenate(parts)

    def evaluate_one(self, x):
        """Outputs (list) for one observation (sequence of m floats)."""
        return self(np.asarray(x, dtype=float)[None])[0].tolist()
