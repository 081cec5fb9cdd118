"""Rule activations of every engine, as one result type.

:func:`rule_firing` asks an engine how strongly each of its rules fires for
a batch of observations (in the rule base's units) and returns a
:class:`RuleFiring`: the activations, the rules named by their antecedent
terms (``("VN", "SP")`` is the rule ``D = VN and phi_e = SP``) and what an
output is computed from (the crisp consequents, or the consequent terms).

What an activation is depends on the engine (``docs/method.md`` §19):

==============  =============  ==============================================
engine          ``kind``       activation of rule i
==============  =============  ==============================================
Z-FL            ``weights``    ``f_i / sum f`` (eq. 13's normalised weights;
                               they sum to 1)
Sugeno (FL)     ``strengths``  ``prod_j mu_ij(x_j)`` (eq. 8), the inputs
                               clipped to their universes as the engine does
interval T2     ``intervals``  ``[prod_j h_L mu_L,ij, prod_j mu_U,ij]``
                               (:attr:`RuleFiring.lower`, ``.upper``;
                               :attr:`~RuleFiring.values` is the upper one)
Mamdani         ``strengths``  ``min_j mu_ij(x_j)`` (no clipping)
==============  =============  ==============================================

Nothing here knows about signals or robots: the map in signal units is
:meth:`zfl_analysis.maps.FuzzyMap.firing`.
"""
import dataclasses
from dataclasses import dataclass

import numpy as np

from .mamdani import MamdaniInference
from .sets import gmir, membership
from .sugeno import SugenoInference
from .type2 import IntervalType2Inference
from .zfl import ZFLInference

__all__ = ["RuleFiring", "rule_firing", "FIRING_KINDS"]

#: What :attr:`RuleFiring.kind` can be.
FIRING_KINDS = ("weights", "strengths", "intervals")
#: Observations per engine call of :func:`rule_firing`: bounds the
#: temporaries (an engine's distance and weight tables, a few (N, n)
#: arrays) while the result is filled in place.
CHUNK = 8192


@dataclass(frozen=True, eq=False)
class RuleFiring:
    """Rule activations for a batch of observations.

    Attributes
    ----------
    engine : {"zfl", "sugeno", "type2", "mamdani"}
        The engine that computed them.
    kind : {"weights", "strengths", "intervals"}
        ``"weights"``: normalised, each row sums to 1 (Z-FL);
        ``"strengths"``: firing strengths in [0, 1], not normalised
        (Sugeno's product, Mamdani's min); ``"intervals"``: interval type-2
        firing intervals ``[lower, upper]``.
    values : ndarray, shape (..., n)
        The activation of each of the n rules (for ``"intervals"`` the
        upper firing strength); leading axes are the observations' (one
        observation: ``(n,)``; a batch ``(N, n)``; a batch of runs
        ``(N, T, n)``).
    rules : tuple of tuple of str
        Rule i named by its antecedent terms, one per input, in the order
        of :attr:`input_names` (e.g. ``("VN", "SP")``).
    input_names, output_names : tuple of str
    terms : tuple of tuple of str
        Every input's term names, in the order of their cores (the axes of
        :meth:`grid`).
    antecedents : ndarray of int, shape (n, m)
        Term index of each rule for each input.
    consequent_terms : tuple of tuple of str
        Rule i's consequent term of each output.
    consequents : ndarray, shape (n, p) or None
        Crisp consequents the output is a weighted mean of (Sugeno and
        type-2: the GMIR of each consequent triangle; Z-FL: ``P(B_i)``,
        the GMIR of the restriction); None for Mamdani (its output is the
        centroid of the clipped consequent sets).
    consequent_reliability : ndarray, shape (n, p) or None
        Z-FL only: ``P(R_i)``, the GMIR of each consequent reliability;
        the output is ``(w . P(B)) (w . P(R))``.
    lower, upper : ndarray, shape like values, or None
        The firing interval (``"intervals"`` only).
    time : ndarray, shape (T,) or None
        Sample times, s, when the activations were recorded over a run
        (then ``values`` has shape ``(T, n)``, or ``(N, T, n)``).

    Examples
    --------
    >>> import numpy as np, zfl_analysis as zfl
    >>> f = zfl.fuzzy_map("fl1").firing([0.3, np.radians(25.0)])
    >>> f.kind, f.values.shape, f.rules[f.values.argmax()]
    ('strengths', (153,), ('VN', 'VSP'))
    """

    engine: str
    kind: str
    values: np.ndarray
    rules: tuple
    input_names: tuple
    output_names: tuple
    terms: tuple
    antecedents: np.ndarray
    consequent_terms: tuple
    consequents: np.ndarray = None
    consequent_reliability: np.ndarray = None
    lower: np.ndarray = None
    upper: np.ndarray = None
    time: np.ndarray = None

    @property
    def n_rules(self):
        """Number of rules."""
        return len(self.rules)

    @property
    def normalised(self):
        """True if every observation's activations sum to 1 (Z-FL)."""
        return self.kind == "weights"

    def rule_index(self, rule):
        """Index of a rule named by its antecedent terms, e.g. ``("VN", "SP")``.

        Raises
        ------
        KeyError
            Naming the rule and the inputs' terms, for a rule that is not
            in the rule base.
        """
        key = tuple(rule)
        try:
            return self.rules.index(key)
        except ValueError:
            raise KeyError(
                f"no rule {key!r} (one term per input "
                f"{self.input_names}; terms: " + "; ".join(
                    f"{n}: {', '.join(t)}" for n, t in
                    zip(self.input_names, self.terms)) + ")") from None

    def grid(self, values=None):
        """Activations on the rule table's grid (two inputs).

        Parameters
        ----------
        values : array_like, shape (..., n), optional
            Per-rule numbers (default :attr:`values`), e.g. a mean over a
            run.

        Returns
        -------
        ndarray, shape (..., n_terms_0, n_terms_1)
            Entry ``[a, b]`` is the rule with term a of the first input
            and term b of the second; NaN where the rule base has no such
            rule.
        """
        if len(self.terms) != 2:
            raise ValueError(f"grid() needs two inputs, this rule base has "
                             f"{len(self.terms)}: {self.input_names}")
        v = self.values if values is None else np.asarray(values, float)
        if v.shape[-1] != self.n_rules:
            raise ValueError(f"values must have {self.n_rules} rules on the "
                             f"last axis, got shape {v.shape}")
        out = np.full(v.shape[:-1] + tuple(len(t) for t in self.terms),
                      np.nan)
        a, b = self.antecedents[:, 0], self.antecedents[:, 1]
        out[..., a, b] = v
        return out

    def take(self, index):
        """The activations of some observations (index on the leading
        axes of :attr:`values`), the rules and consequents unchanged."""
        def cut(a):
            return None if a is None else a[index]
        return dataclasses.replace(self, values=self.values[index],
                                   lower=cut(self.lower),
                                   upper=cut(self.upper))

    def to_frame(self):
        """The activations as a :class:`pandas.DataFrame`.

        One row per observation (index ``t`` in s when recorded over a run,
        else ``observation``), one column per rule (a
        :class:`pandas.MultiIndex` of the input names' terms); for
        ``"intervals"`` the column index has a first level ``bound``
        (``"lower"``, ``"upper"``).

        Raises
        ------
        ValueError
            For activations with more than one leading axis (a batch of
            runs: take one run first).
        """
        import pandas as pd

        v = np.atleast_2d(self.values)
        if v.ndim != 2:
            raise ValueError(
                f"to_frame() needs activations of shape (N, n), got "
                f"{self.values.shape}: take one run first (.take(i))")
        if self.time is not None:
            index = pd.Index(self.time, name="t")
        else:
            index = pd.RangeIndex(len(v), name="observation")
        columns = pd.MultiIndex.from_tuples(self.rules,
                                            names=list(self.input_names))
        if self.kind != "intervals":
            return pd.DataFrame(v, index=index, columns=columns)
        parts = {"lower": np.atleast_2d(self.lower),
                 "upper": np.atleast_2d(self.upper)}
        return pd.concat({k: pd.DataFrame(a, index=index, columns=columns)
                          for k, a in parts.items()}, axis=1,
                         names=["bound"])


def _names(input_terms, antecedents):
    return tuple(tuple(terms[k] for terms, k in zip(input_terms, row))
                 for row in antecedents.tolist())


def _from_rule_base(engine, kind, rb, values, **extra):
    terms = tuple(v.term_names for v in rb.inputs)
    cons_terms = tuple(tuple(o.term_names[k] for o, k in zip(rb.outputs, row))
                       for row in rb.consequents.tolist())
    return RuleFiring(
        engine=engine, kind=kind, values=values,
        rules=_names(terms, rb.antecedents), input_names=rb.input_names,
        output_names=rb.output_names, terms=terms,
        antecedents=np.asarray(rb.antecedents), consequent_terms=cons_terms,
        **extra)


def _clipped(engine, X):
    return np.clip(X, engine._lo, engine._hi)


def rule_firing(engine, X):
    """Rule activations of an engine for observations in its units.

    Parameters
    ----------
    engine : ZFLInference, SugenoInference, IntervalType2Inference or MamdaniInference
    X : array_like, shape (N, m)
        Observations in the rule base's units (e.g. ``phi_e`` in degrees
        for Table 1), finite.

    Returns
    -------
    RuleFiring
        ``values`` of shape (N, n); see the module docstring for what an
        activation is per engine.

    Raises
    ------
    TypeError
        For an engine of another type.
    """
    X = np.asarray(X, dtype=float)
    if len(X) <= CHUNK:
        return _rule_firing(engine, X)
    first = _rule_firing(engine, X[:CHUNK])
    # type 2: values is the upper array itself, filled once
    fields = (("lower", "upper") if first.kind == "intervals"
              else ("values",))
    out = {k: np.empty((len(X), first.n_rules)) for k in fields}
    for start in range(0, len(X), CHUNK):
        part = first if start == 0 else _rule_firing(
            engine, X[start:start + CHUNK])
        for k in fields:
            out[k][start:start + CHUNK] = getattr(part, k)
    if first.kind == "intervals":
        out["values"] = out["upper"]
    return dataclasses.replace(first, **out)


def _rule_firing(engine, X):
    """:func:`rule_firing` on one chunk."""
    if isinstance(engine, ZFLInference):
        rb = engine.rule_base
        return _from_rule_base(
            "zfl", "weights", rb, engine.weights(X),
            consequents=rb.consequent_values(),
            consequent_reliability=gmir(
                rb.consequent_reliability_triangles()))
    if isinstance(engine, IntervalType2Inference):
        lower, upper = engine.firing_intervals(X)
        return _from_rule_base("type2", "intervals", engine.rule_base, upper,
                               consequents=engine.consequents, lower=lower,
                               upper=upper)
    if isinstance(engine, SugenoInference):
        rb = engine.rule_base
        Xc = _clipped(engine, X)
        f = np.ones((len(X), rb.n_rules))
        for j, var in enumerate(rb.inputs):
            f *= membership(var.triangles, Xc[:, j, None])[
                :, rb.antecedents[:, j]]
        return _from_rule_base("sugeno", "strengths", rb, f,
                               consequents=engine.consequents)
    if isinstance(engine, MamdaniInference):
        terms = engine.input_terms
        out_terms = engine.output_terms
        return RuleFiring(
            engine="mamdani", kind="strengths", values=engine.firing(X),
            rules=_names(terms, engine.antecedents),
            input_names=engine.input_names, output_names=engine.output_names,
            terms=terms, antecedents=engine.antecedents,
            consequent_terms=tuple(
                tuple(t[k] for t, k in zip(out_terms, row))
                for row in engine.consequents.tolist()))
    raise TypeError(
        "rule_firing needs a ZFLInference, SugenoInference, "
        "IntervalType2Inference or MamdaniInference engine, got "
        f"{type(engine).__name__}")
