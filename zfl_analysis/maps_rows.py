"""Fuzzy maps that differ per row, as one vectorised map: :func:`stacked_map`.

A lock-step batch (:func:`zfl_analysis.run_batch`) whose loops differ in a
fuzzy map's run-time settings (a core warp, Z-FL's ``p``, ``omega_max``)
holds one :class:`~zfl_analysis.maps.FuzzyMap` per loop. :func:`stacked_map`
turns them into one map whose :meth:`~zfl_analysis.maps.FuzzyMap.rows`
evaluates row i with map i, in one call per step: the signal-side steps
(checks, angle wrap, unit scale) are shared, the engine is a stacked
engine (:func:`zfl_analysis.fuzzy.stacked.stacked_engine`), and the
output bounds are per row. Row i is bit-identical to ``maps[i].rows`` of
that row, hence to ``maps[i].evaluate`` (docs/method.md §16).
"""
import numpy as np

from .fuzzy.stacked import stacked_engine
from .maps import FuzzyMap

__all__ = ["stacked_map"]


def stacked_map(maps):
    """One map evaluating ``maps[i]`` on row i, or None.

    Parameters
    ----------
    maps : sequence of FuzzyMap
        One per row (rows sharing a map may repeat the same object).

    Returns
    -------
    FuzzyMap or None
        Its :meth:`~zfl_analysis.maps.FuzzyMap.rows` takes exactly
        ``len(maps)`` rows. None if the maps do not stack (different
        kinds, inputs, units, or engines without a common stacked form,
        e.g. fl2 maps of different ``omega_max``): evaluate each map on
        its own rows.

    Examples
    --------
    >>> import numpy as np
    >>> from zfl_analysis.maps import fuzzy_map
    >>> maps = [fuzzy_map("fl1"), fuzzy_map("fl1", core_warp={"phi_e": 1.5})]
    >>> X = np.array([[0.3, 0.2], [0.3, 0.2]])
    >>> both = stacked_map(maps).rows(X)
    >>> bool(np.array_equal(both[1], maps[1].rows(X[1:])[0]))
    True
    """
    maps = list(maps)
    first = maps[0]
    if not all(isinstance(m, FuzzyMap) and m.name == first.name
               and m.input_names == first.input_names
               and m._kinds == first._kinds
               and np.array_equal(m._scale, first._scale)
               and m.output_names == first.output_names for m in maps):
        return None
    engine = stacked_engine([m.engine for m in maps])
    if engine is None:
        return None
    out = FuzzyMap(first.name, engine, first.rule_base, first.params)
    lo = np.stack([m._lo for m in maps])
    hi = np.stack([m._hi for m in maps])
    if not (np.array_equal(lo, lo[:1].repeat(len(maps), 0))
            and np.array_equal(hi, hi[:1].repeat(len(maps), 0))):
        out._lo, out._hi = lo, hi       # per-row bounds (omega_max)
    return out
