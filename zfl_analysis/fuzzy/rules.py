"""Rule bases: antecedent terms per input -> consequent Z-numbers per output.

A rule base is data. The paper's Table 1 ships as
``zfl_analysis/data/paper_table1.toml``; :func:`load_rule_base`
(in :mod:`.rulefile`; both are exported by :mod:`zfl_analysis.fuzzy`) reads that file or a user's edited
copy and refuses malformed ones with an error that names the file, the
line, the rule and the field.  This module holds :class:`RuleBase`, the
validated data itself.
"""
from dataclasses import dataclass

import numpy as np

from .sets import check_triangles, gmir


class RuleBaseError(ValueError):
    """A rule base (file or arrays) is malformed; the message says where."""


@dataclass(frozen=True, eq=False)
class RuleBase:
    """A complete set of rules with Z-number antecedents and consequents.

    Parameters
    ----------
    inputs : tuple of LinguisticVariable
        Input variables, in the column order of observations.
    outputs : tuple of OutputVariable
        Output variables, in the column order of results.
    antecedents : array_like of int, shape (n, m)
        Term index of each rule for each input.
    consequents : array_like of int, shape (n, p)
        Term index of each rule for each output.
    reliability : dict of str -> array_like, shape (3,)
        Reliability terms (fuzzy probabilities on [0, 1]).
    antecedent_reliability : array_like of str, shape (n, m)
        Reliability term name of each antecedent Z-number.
    consequent_reliability : array_like of str, shape (n, p)
        Reliability term name of each consequent Z-number.
    name : str
    source : str
        Where the rules came from (file path), used in messages.
    labels : tuple of str, optional
        A human-readable label per rule (default ``"D=OFF, phi_e=TVLN"``).
    """

    inputs: tuple
    outputs: tuple
    antecedents: np.ndarray
    consequents: np.ndarray
    reliability: dict
    antecedent_reliability: np.ndarray
    consequent_reliability: np.ndarray
    name: str = "rule base"
    source: str = "<arrays>"
    labels: tuple = None

    def __post_init__(self):
        where = self.source
        inputs, outputs = tuple(self.inputs), tuple(self.outputs)
        ante = np.asarray(self.antecedents, dtype=int)
        cons = np.asarray(self.consequents, dtype=int)
        n, m, p = ante.shape[0] if ante.ndim == 2 else 0, len(inputs), len(outputs)
        if ante.shape != (n, m) or n == 0:
            raise RuleBaseError(
                f"{where}: antecedents must have shape (n_rules, {m}), got "
                f"{ante.shape}")
        if cons.shape != (n, p):
            raise RuleBaseError(
                f"{where}: consequents must have shape ({n}, {p}), got "
                f"{cons.shape}")
        for j, var in enumerate(inputs):
            if ante[:, j].min() < 0 or ante[:, j].max() >= var.n_terms:
                raise RuleBaseError(
                    f"{where}: antecedent index out of range for input "
                    f"{var.name!r}")
        for j, var in enumerate(outputs):
            if cons[:, j].min() < 0 or cons[:, j].max() >= len(var.term_names):
                raise RuleBaseError(
                    f"{where}: consequent index out of range for output "
                    f"{var.name!r}")
        rel = {}
        for key, tri in dict(self.reliability).items():
            tri = check_triangles(tri, f"{where}: reliability {key!r}")
            if tri.shape != (3,) or tri[0] < 0 or tri[2] > 1:
                raise RuleBaseError(
                    f"{where}: reliability {key!r} must be one triangle in "
                    f"[0, 1], got {tri.tolist()}")
            rel[key] = tri
        ante_rel = np.asarray(self.antecedent_reliability, dtype=object)
        cons_rel = np.asarray(self.consequent_reliability, dtype=object)
        for arr, shape, what in ((ante_rel, (n, m), "antecedent"),
                                 (cons_rel, (n, p), "consequent")):
            if arr.shape != shape:
                raise RuleBaseError(
                    f"{where}: {what} reliabilities must have shape {shape},"
                    f" got {arr.shape}")
            unknown = set(arr.ravel()) - set(rel)
            if unknown:
                raise RuleBaseError(
                    f"{where}: unknown {what} reliability "
                    f"{sorted(map(str, unknown))}; known: {', '.join(rel)}")
        keys = {tuple(row) for row in ante}
        if len(keys) != n:
            raise RuleBaseError(f"{where}: duplicate antecedent combination")
        labels = self.labels
        if labels is None:
            labels = tuple(", ".join(f"{v.name}={v.term_names[t]}"
                                     for v, t in zip(inputs, row))
                           for row in ante)
        for name, value in (("inputs", inputs), ("outputs", outputs),
                            ("antecedents", ante), ("consequents", cons),
                            ("reliability", rel), ("labels", tuple(labels)),
                            ("antecedent_reliability", ante_rel),
                            ("consequent_reliability", cons_rel)):
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def n_rules(self):
        """Number of rules."""
        return self.antecedents.shape[0]

    @property
    def input_names(self):
        """Input signal names, in observation column order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self):
        """Output signal names, in result column order."""
        return tuple(v.name for v in self.outputs)

    @property
    def scales(self):
        """Scales the outputs were built with, e.g. ``{"omega_max": 6.0}``.

        From the rule file's ``scale = "..."`` entries (see
        :func:`load_rule_base`); empty if no output has a scale.
        """
        return {o.scale_name: o.scale for o in self.outputs
                if o.scale_name is not None}

    def rescaled(self, **scales):
        """A copy with the outputs built for other scale values.

        Parameters
        ----------
        **scales : float
            New values by scale name (e.g. ``omega_max=1.0``, rad/s); each
            output using that scale has its triangles and bound multiplied
            by ``new / old``. A name no output uses is an error.
        """
        unknown = sorted(set(scales) - set(self.scales))
        if unknown:
            raise ValueError(
                f"{self.source}: no output uses scale(s) {unknown}; scales:"
                f" {sorted(self.scales)}")
        if all(self.scales[k] == v for k, v in scales.items()):
            return self
        outputs = tuple(o.rescaled(scales[o.scale_name])
                        if o.scale_name in scales else o for o in self.outputs)
        return RuleBase(
            self.inputs, outputs, self.antecedents, self.consequents,
            self.reliability, self.antecedent_reliability,
            self.consequent_reliability, name=self.name, source=self.source,
            labels=self.labels)

    def consequent_triangles(self):
        """Consequent restriction triangles, shape (n, p, 3)."""
        return np.stack([out.triangles[self.consequents[:, j]]
                         for j, out in enumerate(self.outputs)], axis=1)

    def consequent_reliability_triangles(self):
        """Consequent reliability triangles, shape (n, p, 3)."""
        return np.array([[self.reliability[r] for r in row]
                         for row in self.consequent_reliability])

    def antecedent_reliability_triangles(self):
        """Antecedent reliability triangles, shape (n, m, 3)."""
        return np.array([[self.reliability[r] for r in row]
                         for row in self.antecedent_reliability])

    def consequent_values(self):
        """GMIR of every rule's consequent restriction, shape (n, p)."""
        return gmir(self.consequent_triangles())

    def grid_order(self):
        """Input order of a complete rule grid listed in row-major order.

        Returns a tuple of input indices (slowest varying first) if the rules
        are every combination of terms exactly once in that order, else None.
        Engines use it to replace gathers by broadcasting.
        """
        m = len(self.inputs)
        sizes = [v.n_terms for v in self.inputs]
        if self.n_rules != int(np.prod(sizes)):
            return None
        for order in _orders(m):
            grids = np.meshgrid(*[np.arange(sizes[j]) for j in order],
                                indexing="ij")
            want = np.stack([g.ravel() for g in grids], axis=1)
            if np.array_equal(self.antecedents[:, list(order)], want):
                return order
        return None

    def with_reliability(self, consequent=None, antecedent=None):
        """A copy with some reliabilities replaced.

        Parameters
        ----------
        consequent, antecedent : dict, optional
            Maps a rule index to a reliability name (for every output or
            input of that rule) or to a sequence of names (one per column).
        """
        def replace(arr, changes, width):
            arr = np.array(arr, dtype=object)
            for i, value in (changes or {}).items():
                arr[i] = [value] * width if isinstance(value, str) else value
            return arr

        return RuleBase(
            self.inputs, self.outputs, self.antecedents, self.consequents,
            self.reliability,
            replace(self.antecedent_reliability, antecedent, len(self.inputs)),
            replace(self.consequent_reliability, consequent, len(self.outputs)),
            name=self.name, source=self.source, labels=self.labels)


def _orders(m):
    from itertools import permutations
    return permutations(range(m))


__all__ = ["RuleBase", "RuleBaseError"]
