"""This package's rule bases and engines as MATLAB FIS data, and back out.

:func:`to_fis` turns a type-1 Sugeno rule base (the paper's FL: Table 1
with crisp consequents, the GMIR of each consequent triangle) into a
``sugeno`` FIS (``prod`` AND, ``wtaver``), and a
:class:`~.mamdani.MamdaniInference` (FL-PID's gain tables) into a
``mamdani`` FIS (``min`` AND, ``min`` implication, ``max`` aggregation,
``centroid``); :func:`write_fis` writes either to a ``.fis`` file
(docs/method.md §20). Both evaluate, through
:class:`~.fis_engine.FisInference`, to the engine's numbers: the Sugeno
map exactly (to rounding), the Mamdani map as the engine's ``"grid"``
centroid with the same number of samples.

>>> from zfl_analysis.fuzzy import load_rule_base
>>> fis = to_fis(load_rule_base(scales={"omega_max": 6.0}))
>>> fis.type, fis.n_rules, fis.methods["AndMethod"]
('sugeno', 153, 'prod')
"""
import numpy as np

from .fis_write import write_fis_text
from .fis_model import FIS, FisError, FisMF, FisRule, FisVariable

__all__ = ["to_fis", "write_fis"]

_SUGENO = {"AndMethod": "prod", "OrMethod": "probor", "ImpMethod": "prod",
           "AggMethod": "sum", "DefuzzMethod": "wtaver"}
_MAMDANI = {"AndMethod": "min", "OrMethod": "max", "ImpMethod": "min",
            "AggMethod": "max", "DefuzzMethod": "centroid"}


def _sugeno_from_rule_base(rb, consequents=None, name=None):
    C = rb.consequent_values() if consequents is None else np.asarray(
        consequents, dtype=float)
    inputs = tuple(
        FisVariable(v.name, v.universe,
                    tuple(FisMF(t, "trimf", tuple(map(float, tri)))
                          for t, tri in zip(v.term_names, v.triangles)))
        for v in rb.inputs)
    outputs, cons = [], np.zeros((rb.n_rules, len(rb.outputs)), dtype=int)
    for o, var in enumerate(rb.outputs):
        # one constant per distinct consequent value of this output, named
        # after the term it came from (a crisp C given per rule may differ
        # between rules sharing a term: those get their own constants)
        values, names = [], []
        for i in range(rb.n_rules):
            c = float(C[i, o])
            if c not in values:
                term = var.term_names[rb.consequents[i, o]]
                names.append(term if term not in names else f"{term}_{len(names)}")
                values.append(c)
            cons[i, o] = values.index(c) + 1
        outputs.append(FisVariable(
            var.name, var.bound,
            tuple(FisMF(n, "constant", (v,)) for n, v in zip(names, values))))
    rules = tuple(FisRule(tuple(int(a) + 1 for a in row), tuple(map(int, c)))
                  for row, c in zip(rb.antecedents, cons))
    return FIS(name or rb.name, "sugeno", inputs, tuple(outputs), rules,
               dict(_SUGENO), rb.source)


def _mamdani_from_engine(engine, name=None):
    def mfs(terms, tri):
        return tuple(FisMF(str(t), "trimf", tuple(map(float, row)))
                     for t, row in zip(terms, tri))
    inputs = []
    for n, terms, tri in zip(engine.input_names, engine.input_terms,
                             engine.input_tri):
        lo, hi = float(tri[:, 1].min()), float(tri[:, 1].max())
        inputs.append(FisVariable(n, (lo, hi), mfs(terms, tri)))
    outputs = tuple(FisVariable(n, tuple(u), mfs(terms, tri))
                    for n, u, terms, tri in zip(
                        engine.output_names, engine.universes,
                        engine.output_terms, engine.output_triangles))
    rules = tuple(FisRule(tuple(int(a) + 1 for a in row),
                          tuple(int(c) + 1 for c in cons))
                  for row, cons in zip(engine.antecedents, engine.consequents))
    return FIS(name or getattr(engine, "meta", {}).get("name", "mamdani"),
               "mamdani", tuple(inputs), outputs, rules, dict(_MAMDANI),
               engine.source)


def to_fis(obj, name=None):
    """A :class:`~.fis_model.FIS` of a rule base, an engine or a map.

    Parameters
    ----------
    obj : RuleBase, SugenoInference, MamdaniInference, FIS, FisInference or FuzzyMap
        A :class:`~.rules.RuleBase` or a Sugeno engine becomes a Sugeno
        FIS (crisp consequents: the engine's, or the GMIR of each
        consequent triangle); a Mamdani engine a Mamdani FIS; a map
        (anything with ``.engine``) its engine's FIS.
    name : str, optional
        ``[System] Name`` (default the rule base's).

    Raises
    ------
    FisError
        For what MATLAB's type-1 format cannot hold: Z-FL's Z-number
        interpolation, an interval type-2 engine.
    """
    from .mamdani import MamdaniInference
    from .sugeno import SugenoInference

    if isinstance(obj, FIS):
        return obj
    if isinstance(getattr(obj, "fis", None), FIS):      # a FisInference
        return obj.fis
    engine = getattr(obj, "engine", None)
    if engine is not None and hasattr(obj, "rule_base"):
        return to_fis(engine, name=name)
    if isinstance(obj, SugenoInference):
        return _sugeno_from_rule_base(obj.rule_base, obj.consequents, name)
    if isinstance(obj, MamdaniInference):
        return _mamdani_from_engine(obj, name)
    if hasattr(obj, "consequent_values") and hasattr(obj, "antecedents"):
        return _sugeno_from_rule_base(obj, None, name)
    kind = type(obj).__name__
    source = getattr(obj, "source", None) or getattr(
        getattr(obj, "rule_base", None), "source", kind)
    raise FisError(
        f"{source}: {kind} has no MATLAB .fis form "
        "(type-1 Sugeno rule bases and engines, Mamdani engines and FIS "
        "objects do; Z-FL's Z-number interpolation and the interval type-2 "
        "engine are not written yet)")


def write_fis(obj, path, name=None):
    """Write a rule base, an engine or a map as a MATLAB ``.fis`` file.

    Parameters
    ----------
    obj : RuleBase, SugenoInference, MamdaniInference, FIS or FuzzyMap
        See :func:`to_fis`; e.g. ``zfl.fuzzy_map("fl1")`` (the paper's FL
        on Table 1: D in m, phi_e in deg, v in m/s, omega in rad/s).
    path : str or Path
    name : str, optional
        ``[System] Name``.

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import zfl_analysis as zfl                                  # doctest: +SKIP
    >>> zfl.fuzzy.write_fis(zfl.fuzzy_map("fl1"), "table1.fis")    # doctest: +SKIP
    """
    return write_fis_text(to_fis(obj, name=name), path)
