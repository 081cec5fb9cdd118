"""Metrics of many runs as a :class:`pandas.DataFrame`, long or wide.

``RunResult.metrics`` is a plain mapping (metric -> float); a set of runs
is a table. :func:`metrics_table` makes one from runs of
:func:`zfl_analysis.run`, batches of :func:`zfl_analysis.run_batch`, grid
task results of ``reproduce`` (objects with ``.task`` and ``.metrics``)
or long-form rows (dicts with ``metric`` and ``value``), in either form:

``"long"``
    One row per run and metric: the run's identity columns, ``metric``,
    ``value`` and ``unit`` (the tidy form, for ``groupby`` and plotting
    libraries).
``"wide"``
    One row per run (its identity columns as the index), one column per
    metric, the paper's five first; the units in ``table.attrs["units"]``.

>>> import zfl_analysis as zfl
>>> runs = [zfl.run(c, "line") for c in ("zfl", "fl1")]
>>> zfl.metrics_table(runs, form="wide")["IAE_D"].shape
(2,)
"""
import math
from collections.abc import Mapping

import numpy as np

from ._checks import check_choice
from .metrics import METRIC_UNITS, PAPER_METRICS

__all__ = ["metrics_table", "TABLE_FORMS", "IDENTITY_COLUMNS"]

#: The forms of :func:`metrics_table`.
TABLE_FORMS = ("long", "wide")
#: Columns that identify a run, in this order (those present are used).
IDENTITY_COLUMNS = ("config", "scenario", "controller", "noise", "seed",
                    "run")


def _missing(value):
    return value is None or (isinstance(value, float) and math.isnan(value))


def _records(item):
    """``(identity dict, metrics mapping)`` pairs of one result."""
    task = getattr(item, "task", None)
    if task is not None:                   # a reproduce grid's TaskResult
        yield ({"config": task.config, "scenario": task.scenario,
                "controller": task.controller, "noise": task.noise,
                "seed": task.seed}, item.metrics)
        return
    if callable(getattr(item, "run_records", None)):    # a BatchResult
        for rec in item.run_records():
            rec = dict(rec)
            yield rec, rec.pop("metrics")
        return
    if hasattr(item, "metrics") and hasattr(item, "scenario"):   # RunResult
        yield ({"scenario": item.scenario.name,
                "controller": item.controller, "noise": item.noise,
                "seed": item.seed}, item.metrics)
        return
    raise TypeError(
        "metrics_table takes RunResults, BatchResults, grid task results "
        f"or long-form rows (dicts with 'metric' and 'value'), got "
        f"{type(item).__name__}")


def _long_rows(results):
    if isinstance(results, Mapping) or not hasattr(results, "__iter__") \
            or callable(getattr(results, "run_records", None)):
        results = [results]
    for item in results:
        if isinstance(item, Mapping):
            if "metric" not in item or "value" not in item:
                raise ValueError(
                    "a long-form row needs 'metric' and 'value' keys, got "
                    f"{sorted(item)}")
            yield dict(item)
            continue
        for ident, metrics in _records(item):
            for m, v in metrics.items():
                yield {**ident, "metric": m, "value": v}


def metrics_table(results, form="long", units=None):
    """Metrics of runs as a table.

    Parameters
    ----------
    results : RunResult, BatchResult, or an iterable of them, of grid task
        results (``.task``, ``.metrics``) or of long-form rows (dicts with
        ``metric``, ``value`` and identity keys)
    form : {"long", "wide"}, default "long"
        See the module docstring.
    units : dict of str -> str, optional
        Units of metrics beyond :data:`~zfl_analysis.metrics.METRIC_UNITS`
        (which it extends; a metric with no known unit gets ``""``).

    Returns
    -------
    pandas.DataFrame
        Long: columns ``[identity..., "metric", "value", "unit"]``, one
        row per run and metric, in the order given. Wide: index the
        identity columns present (of :data:`IDENTITY_COLUMNS`: ``config``
        for grid results, ``run`` for a batch), one float column per
        metric (the paper's five first, then in order of appearance;
        NaN where a run lacks one), ``attrs["units"]`` the metrics' units.

    Raises
    ------
    TypeError
        For an item that is none of the above.
    ValueError
        For an unknown form, or a row without ``metric`` or ``value``.
    """
    import pandas as pd

    check_choice(form, "table form", TABLE_FORMS)
    known = {**METRIC_UNITS, **dict(units or {})}
    rows = list(_long_rows(results))
    ident = [c for c in IDENTITY_COLUMNS if any(c in r for r in rows)]
    extra = list(dict.fromkeys(k for r in rows for k in r
                               if k not in ident and k not in
                               ("metric", "value", "unit")))
    columns = ident + extra + ["metric", "value", "unit"]
    long = pd.DataFrame(
        [{**r, "unit": r.get("unit", known.get(r["metric"], ""))}
         for r in rows], columns=columns)
    if form == "long":
        return long
    names = list(dict.fromkeys(long["metric"]))
    order = [m for m in PAPER_METRICS if m in names]
    order += [m for m in names if m not in order]
    keys = ident + extra
    if not keys:
        raise ValueError("a wide table needs identity columns (scenario, "
                         "controller, noise, seed, ...) to index the runs")
    # one row per distinct identity, in order of appearance (a pivot
    # would sort them, or form the product of the levels)
    ident_of = [tuple(None if _missing(r.get(k)) else r.get(k)
                      for k in keys) for r in rows]
    index = list(dict.fromkeys(ident_of))
    where = {k: i for i, k in enumerate(index)}
    col = {m: j for j, m in enumerate(order)}
    values = np.full((len(index), len(order)), np.nan)
    for r, k in zip(rows, ident_of):
        values[where[k], col[r["metric"]]] = r["value"]
    wide = pd.DataFrame(values, columns=order, index=(
        pd.MultiIndex.from_tuples(index, names=keys) if len(keys) > 1
        else pd.Index([k[0] for k in index], name=keys[0])))
    wide.attrs["units"] = {m: known.get(m, "") for m in order}
    return wide
