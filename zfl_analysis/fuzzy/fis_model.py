"""MATLAB fuzzy inference systems (``.fis``) as data: variables, MFs, rules.

The data of a type-1 Mamdani or Sugeno system as MATLAB's Fuzzy Logic
Toolbox writes it (``[System]``, ``[Input<k>]``, ``[Output<k>]``,
``[Rules]``; :mod:`.fis_file` reads and writes the text,
:mod:`.fis_engine` evaluates it). Membership functions follow MATLAB's
definitions (``trimf``, ``trapmf``, ``gaussmf``, ``gauss2mf``, ``gbellmf``,
``sigmf``; Sugeno outputs ``constant`` and ``linear``), docs/method.md §20.

>>> mf = FisMF("good", "trimf", (2.5, 5.0, 7.5))
>>> float(mf(np.array([5.0, 6.25]))[1])
0.5
"""
from dataclasses import dataclass, field

import numpy as np

from .sets import membership

__all__ = ["FisMF", "FisVariable", "FisRule", "FIS", "FisError",
           "MF_PARAMETERS", "SYSTEM_METHODS"]


class FisError(ValueError):
    """A ``.fis`` file or FIS object is malformed or unsupported; the
    message names the file and the line."""


def _trapmf(x, a, b, c, d):
    # MATLAB trapmf: min of the rising and falling sides, each 1 where flat;
    # a vertical side (a == b, c == d) is a step. Broadcasts over arrays
    # of parameters (one term per column).
    with np.errstate(divide="ignore", invalid="ignore"):
        up = np.where(x >= b, 1.0, np.where(x < a, 0.0, (x - a) / (b - a)))
        down = np.where(x <= c, 1.0, np.where(x > d, 0.0, (d - x) / (d - c)))
    return np.minimum(up, down)


def _gauss2mf(x, s1, c1, s2, c2):
    left = np.where(x <= c1, np.exp(-(x - c1) ** 2 / (2 * s1 ** 2)), 1.0)
    right = np.where(x >= c2, np.exp(-(x - c2) ** 2 / (2 * s2 ** 2)), 1.0)
    return left * right


#: Membership functions: name -> (number of parameters, f(x, *params)).
MF_PARAMETERS = {
    "trimf": (3, lambda x, a, b, c: membership(np.stack([a, b, c], -1), x)),
    "trapmf": (4, _trapmf),
    "gaussmf": (2, lambda x, s, c: np.exp(-(x - c) ** 2 / (2 * s ** 2))),
    "gauss2mf": (4, _gauss2mf),
    "gbellmf": (3, lambda x, a, b, c: 1.0 / (1.0 + np.abs((x - c) / a)
                                             ** (2 * b))),
    "sigmf": (2, lambda x, a, c: 1.0 / (1.0 + np.exp(-a * (x - c)))),
}
#: Sugeno output "membership functions": crisp consequents.
SUGENO_OUTPUTS = ("constant", "linear")
#: Methods of ``[System]`` this package evaluates, by key and FIS type.
SYSTEM_METHODS = {
    "AndMethod": ("min", "prod"),
    "OrMethod": ("max", "probor"),
    "ImpMethod": ("min", "prod"),
    "AggMethod": ("max", "sum", "probor"),
    "DefuzzMethod": {"mamdani": ("centroid", "mom"),
                     "sugeno": ("wtaver", "wtsum")},
}


@dataclass(frozen=True)
class FisMF:
    """One membership function (or Sugeno consequent) of a FIS variable.

    Parameters
    ----------
    name : str
        Term name (``'poor'``).
    kind : str
        ``trimf``, ``trapmf``, ``gaussmf`` (params ``[sigma c]``),
        ``gauss2mf``, ``gbellmf``, ``sigmf``; for Sugeno outputs
        ``constant`` (``[c]``) or ``linear`` (``[p_1 ... p_m r]``:
        ``p . x + r``).
    params : tuple of float
        In the variable's unit.
    """

    name: str
    kind: str
    params: tuple

    def __call__(self, x):
        """Grades of `x` (array) in [0, 1]; not for Sugeno consequents."""
        return MF_PARAMETERS[self.kind][1](np.asarray(x, dtype=float),
                                           *self.params)

    @property
    def centre(self):
        """Where the MF peaks (trimf b, trapmf (b + c)/2, gauss c, ...)."""
        p = self.params
        return {"trimf": lambda: p[1], "trapmf": lambda: (p[1] + p[2]) / 2,
                "gaussmf": lambda: p[1], "gauss2mf": lambda: (p[1] + p[3]) / 2,
                "gbellmf": lambda: p[2], "sigmf": lambda: p[1]}.get(
                    self.kind, lambda: p[-1])()


@dataclass(frozen=True)
class FisVariable:
    """An input or output variable: a name, a range and its terms.

    Parameters
    ----------
    name : str
    range : (float, float)
        MATLAB's ``Range``: inputs are clipped to it before evaluation
        (:class:`~.fis_engine.FisInference`); a Mamdani output is sampled
        on it; for a map in signal units it is the output's bound.
    mfs : tuple of FisMF
    unit : str, default ""
        Not in the file format; set by
        :meth:`zfl_analysis.FuzzyMap.from_fis` (e.g. ``"deg"``).
    """

    name: str
    range: tuple
    mfs: tuple
    unit: str = ""

    @property
    def term_names(self):
        """Names of the terms, in file order."""
        return tuple(mf.name for mf in self.mfs)

    @property
    def cores(self):
        """The Range's ends and the MFs' centres inside it, ascending (the
        grid points of a control surface)."""
        lo, hi = self.range
        inside = [mf.centre for mf in self.mfs if lo < mf.centre < hi]
        return np.unique(np.array([lo, hi] + inside, dtype=float))

    @property
    def universe(self):
        """The Range, ``(low, high)``."""
        return tuple(self.range)

    @property
    def bound(self):
        """The range, as the bound of an output of a map."""
        return tuple(self.range)


@dataclass(frozen=True)
class FisRule:
    """One line of ``[Rules]``.

    Parameters
    ----------
    antecedent : tuple of int
        Per input, 1-based MF index; 0 = input not used; negative = NOT.
    consequent : tuple of int
        Per output, 1-based MF index; 0 = output not set; negative = NOT
        (Mamdani only).
    weight : float
        In [0, 1], multiplies the firing strength.
    connective : int
        1 = AND, 2 = OR.
    """

    antecedent: tuple
    consequent: tuple
    weight: float = 1.0
    connective: int = 1


@dataclass(frozen=True)
class FIS:
    """A type-1 fuzzy inference system as MATLAB's ``.fis`` files hold it.

    Parameters
    ----------
    name : str
    type : {"mamdani", "sugeno"}
    inputs, outputs : tuple of FisVariable
    rules : tuple of FisRule
    methods : dict
        ``AndMethod``, ``OrMethod``, ``ImpMethod``, ``AggMethod``,
        ``DefuzzMethod`` (MATLAB's names, see :data:`SYSTEM_METHODS`).
    source : str
        Where it came from (a path), used in messages.
    version : str, default "2.0"

    Examples
    --------
    >>> from zfl_analysis.fuzzy import read_fis
    >>> fis = read_fis("tests/data/fis/tipper.fis")     # doctest: +SKIP
    >>> fis.input_names, fis.output_names               # doctest: +SKIP
    (('service', 'food'), ('tip',))
    """

    name: str
    type: str
    inputs: tuple
    outputs: tuple
    rules: tuple
    methods: dict = field(default_factory=dict)
    source: str = "<FIS>"
    version: str = "2.0"

    @property
    def input_names(self):
        """Input names, in column order."""
        return tuple(v.name for v in self.inputs)

    @property
    def output_names(self):
        """Output names, in column order."""
        return tuple(v.name for v in self.outputs)

    @property
    def n_rules(self):
        """Number of rules."""
        return len(self.rules)

    def renamed(self, names):
        """A copy with variables renamed (old name -> new name)."""
        known = self.input_names + self.output_names
        unknown = sorted(set(names) - set(known))
        if unknown:
            raise FisError(f"{self.source}: cannot rename unknown variable(s)"
                           f" {unknown}; variables: {list(known)}")

        def one(v):
            return FisVariable(names.get(v.name, v.name), v.range, v.mfs,
                               v.unit)
        return FIS(self.name, self.type, tuple(map(one, self.inputs)),
                   tuple(map(one, self.outputs)), self.rules,
                   dict(self.methods), self.source, self.version)

    def with_units(self, units):
        """A copy whose variables carry `units` (name -> unit string)."""
        unknown = sorted(set(units) - set(self.input_names)
                         - set(self.output_names))
        if unknown:
            raise FisError(f"{self.source}: units for unknown variable(s) "
                           f"{unknown}; variables: "
                           f"{list(self.input_names + self.output_names)}")

        def one(v):
            return FisVariable(v.name, v.range, v.mfs, units.get(v.name, v.unit))
        return FIS(self.name, self.type, tuple(map(one, self.inputs)),
                   tuple(map(one, self.outputs)), self.rules,
                   dict(self.methods), self.source, self.version)
