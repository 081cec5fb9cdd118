"""Rule activations over runs: tables and summaries on the rule grid.

:func:`firing_table` turns the activations a run recorded
(``zfl.run(..., record_firing=True)``) into a :class:`pandas.DataFrame`,
time x rule; :func:`activation_grid` reduces them over time onto the rule
table (Table 1's D terms x phi_e terms), which
:func:`~zfl_analysis.analysis.plots.plot_firing_heatmap` draws.

>>> import zfl_analysis as zfl
>>> res = zfl.run("fl1", "line", record_firing=True)
>>> table = zfl.analysis.firing_table(res)      # index t (s), columns (D, phi_e)
>>> table.shape
(141, 153)
"""
from dataclasses import dataclass

import numpy as np

from ..fuzzy.sets import membership

__all__ = ["firing_table", "activation_grid", "ActivationGrid",
           "GRID_STATISTICS", "rule_view", "RuleView"]

#: How :func:`activation_grid` reduces a run's activations over time.
GRID_STATISTICS = ("mean", "max", "share")


def _firing_of(result, loop=None):
    """The :class:`~zfl_analysis.fuzzy.firing.RuleFiring` of a run result
    (or the RuleFiring itself; FL-PID's of one `loop`), refusing a run
    recorded without it."""
    firing = getattr(result, "firing", result)
    if firing is None:
        raise ValueError(
            "this run has no rule activations: run it with "
            "record_firing=True (zfl.run or zfl.run_batch)")
    if isinstance(firing, list):
        raise TypeError("a BatchResult has one record per run: pass "
                        "result[i] or result.firing[i]")
    if isinstance(firing, dict):            # one RuleFiring per loop
        if loop not in firing:
            raise ValueError(f"this run recorded the activations of loops "
                             f"{sorted(firing)}: pass loop= one of them, "
                             f"got {loop!r}")
        firing = firing[loop]
    elif loop is not None:
        raise ValueError(f"loop={loop!r}: this run's controller has one "
                         "rule base (no loops)")
    if not hasattr(firing, "rules") or not hasattr(firing, "values"):
        raise TypeError(f"expected a RunResult or a RuleFiring, got "
                        f"{type(result).__name__}")
    return firing


def _frame(firing):
    """One run's record (a RuleFiring, or a dict per loop) as a table."""
    import pandas as pd

    if isinstance(firing, dict):
        return pd.concat({k: f.to_frame() for k, f in firing.items()},
                         axis=1, names=["loop"])
    return firing.to_frame()


def firing_table(result):
    """A run's rule activations as a table, time x rule.

    Parameters
    ----------
    result : RunResult, BatchResult or RuleFiring
        A run of ``zfl.run(..., record_firing=True)`` (or a batch of
        ``zfl.run_batch(..., record_firing=True)``), or its activations.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` (s; for a batch ``(run, t)``), one column per rule,
        a :class:`pandas.MultiIndex` of the inputs' terms (``("VN",
        "SP")`` is ``D = VN, phi_e = SP``). Type-2 maps have a first
        column level ``bound`` (``"lower"``, ``"upper"``); FL-PID one
        ``loop`` (``"v"``, ``"omega"``), its rules ``(e, de)`` terms. Values: Z-FL's
        normalised weights (each row sums to 1), Sugeno's firing
        strengths, the type-2 firing intervals.

    Raises
    ------
    ValueError
        For a run recorded without activations.
    """
    import pandas as pd

    per_run = getattr(result, "firing", None)
    if isinstance(per_run, list):
        if any(f is None for f in per_run):
            raise ValueError("this batch has no rule activations: run it "
                             "with record_firing=True")
        return pd.concat({i: _frame(f) for i, f in enumerate(per_run)},
                         names=["run"])
    firing = getattr(result, "firing", result)
    if isinstance(firing, dict):
        return _frame(firing)
    return _firing_of(result).to_frame()


@dataclass(frozen=True)
class ActivationGrid:
    """A statistic of a run's activations per rule, on the rule table.

    Attributes
    ----------
    values : ndarray, shape (n_terms_0, n_terms_1)
        Entry ``[a, b]``: the rule with term a of the first input (rows,
        ``D``) and term b of the second (columns, ``phi_e``); NaN where
        the rule base has no rule.
    statistic : str
        ``"mean"`` or ``"max"`` of the activation over the run, or
        ``"share"``, the fraction of the steps at which the rule has the
        largest activation.
    input_names : tuple of str
    terms : tuple of tuple of str
    kind : str
        The activations' kind (``"weights"``, ``"strengths"`` or, for
        type 2, ``"intervals"``: the upper firing strengths are used).
    """

    values: np.ndarray
    statistic: str
    input_names: tuple
    terms: tuple
    kind: str


def activation_grid(result, statistic="mean", loop=None):
    """Reduce a run's activations over time onto the rule table.

    Parameters
    ----------
    result : RunResult or RuleFiring
        Recorded with ``record_firing=True`` (``values`` shape
        ``(T, n_rules)``).
    statistic : {"mean", "max", "share"}, default "mean"
        Mean or maximum activation over the run, or the share of steps at
        which the rule is the most active one (ties: the first rule).
    loop : {"v", "omega"}, optional
        FL-PID: the loop whose scheduler's activations to take.

    Returns
    -------
    ActivationGrid

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> g = zfl.analysis.activation_grid(
    ...     zfl.run("zfl", "line", record_firing=True), "share")
    >>> g.values.shape, round(float(np.nansum(g.values)), 12)
    ((9, 17), 1.0)
    """
    firing = _firing_of(result, loop)
    if statistic not in GRID_STATISTICS:
        raise ValueError(f"unknown statistic {statistic!r}; choose one of "
                         + ", ".join(map(repr, GRID_STATISTICS)))
    v = np.atleast_2d(firing.values)
    if v.ndim != 2:
        raise ValueError(f"activation_grid needs one run's activations "
                         f"(T, n), got shape {firing.values.shape}")
    if statistic == "mean":
        per_rule = v.mean(axis=0)
    elif statistic == "max":
        per_rule = v.max(axis=0)
    else:
        per_rule = np.bincount(v.argmax(axis=1), minlength=v.shape[1]) \
            / len(v)
    return ActivationGrid(firing.grid(per_rule), statistic,
                          firing.input_names, firing.terms, firing.kind)


@dataclass(frozen=True)
class RuleView:
    """What a ``ruleview`` figure shows for one observation.

    Attributes
    ----------
    map_name : str
    observation : tuple of float
        The observation in signal units (``D`` m, ``phi_e`` rad).
    observation_rb : tuple of float
        The same in the rule base's units (``phi_e`` in deg), the axes of
        the antecedent panels.
    input_names, input_units, output_names, output_units : tuple of str
    firing : RuleFiring
        Every rule's activation for the observation.
    rules : ndarray of int
        The rules shown, most active first.
    antecedent_triangles : ndarray, shape (k, m, 3)
        Their antecedent terms (rule-base units).
    grades : ndarray, shape (k, m)
        ``mu(x_j)`` of each of their antecedent terms (inputs clipped to
        the universe, as the engines do).
    consequent_triangles : ndarray, shape (k, p, 3)
    output : tuple of float
        The map's command for the observation (what the aggregate panel
        marks).
    output_triangles : tuple of ndarray
        Every term of each output, for the aggregate panel.
    aggregation : tuple of str
        How each command follows from the activations, with its numbers
        (Z-FL: ``P(B*) x P(R*)``; Sugeno: the weighted mean; type 2: the
        midpoint of the type-reduced interval ``[y_l, y_r]``).
    lower_triangles : ndarray, shape (k, m, 3), or None
        Type 2: the lower MFs of the shown antecedent terms (unit height;
        drawn at :attr:`lower_height`).
    lower_height : float or None
    """

    map_name: str
    observation: tuple
    observation_rb: tuple
    input_names: tuple
    input_units: tuple
    output_names: tuple
    output_units: tuple
    firing: object
    rules: np.ndarray
    antecedent_triangles: np.ndarray
    grades: np.ndarray
    consequent_triangles: np.ndarray
    output: tuple
    output_triangles: tuple
    aggregation: tuple = ()
    lower_triangles: np.ndarray = None
    lower_height: float = None


def rule_view(fmap, x, top=6):
    """The rules behind one command of a fuzzy map (MATLAB's ``ruleview``).

    Parameters
    ----------
    fmap : FuzzyMap
    x : array_like, shape (m,)
        One observation in signal units (``D`` m, ``phi_e`` rad).
    top : int, default 6
        How many rules to show, the most active first (Z-FL gives every
        rule a weight; a type-1 Sugeno map fires at most 4 of Table 1's).

    Returns
    -------
    RuleView
        Drawn by :func:`~zfl_analysis.analysis.plots.ruleview_figure`.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> view = zfl.analysis.rule_view(zfl.fuzzy_map("fl1"), [0.2, -0.0349])
    >>> [view.firing.rules[i] for i in view.rules[:2]]
    [('VN', 'OFF'), ('VN', 'TVSN')]
    """
    if isinstance(top, bool) or not isinstance(top, (int, np.integer)) \
            or top < 1:
        raise ValueError(f"top must be a positive integer, got {top!r}")
    firing = fmap.firing(x)
    if firing.values.ndim != 1:
        raise ValueError(f"rule_view takes one observation (m,), got shape "
                         f"{np.shape(x)}")
    rb = fmap.rule_base
    y = fmap.evaluate(*np.asarray(x, dtype=float).tolist())
    x_rb = fmap.in_rule_units(np.asarray(x, dtype=float)[None])[0]
    order = np.argsort(-firing.values, kind="stable")
    shown = order[:min(top, np.count_nonzero(firing.values) or 1)]
    ante = np.stack([np.stack([v.triangles[rb.antecedents[i, j]]
                               for j, v in enumerate(rb.inputs)])
                     for i in shown])
    clipped = [min(max(float(xj), v.universe[0]), v.universe[1])
               for xj, v in zip(x_rb, rb.inputs)]
    grades = np.array([[float(membership(ante[r, j], clipped[j]))
                        for j in range(len(rb.inputs))]
                       for r in range(len(shown))])
    cons = rb.consequent_triangles()[shown]
    lower = height = None
    if firing.kind == "intervals":
        lows = fmap.engine.lower_triangles
        lower = np.stack([np.stack([lows[j][rb.antecedents[i, j]]
                                    for j in range(len(rb.inputs))])
                          for i in shown])
        height = float(fmap.engine.lower_height)
        yl, yr = fmap.engine.interval(x_rb[None])
        how = tuple(f"[y_l, y_r] = [{a:.4g}, {b:.4g}], midpoint"
                    for a, b in zip(yl[0], yr[0]))
    elif firing.kind == "weights":
        w = firing.values
        how = tuple(f"P(B*) {pb:.4g} \u00d7 P(R*) {pr:.4g}" for pb, pr in
                    zip(w @ firing.consequents,
                        w @ firing.consequent_reliability))
    else:
        how = ("\u03a3 f c / \u03a3 f",) * len(rb.outputs)
    return RuleView(
        fmap.name, tuple(float(v) for v in np.asarray(x, dtype=float)),
        tuple(float(v) for v in x_rb), rb.input_names,
        tuple(v.unit for v in rb.inputs), rb.output_names,
        tuple(o.unit for o in rb.outputs), firing, shown, ante, grades,
        cons, tuple(y), tuple(o.triangles for o in rb.outputs), how, lower,
        height)
