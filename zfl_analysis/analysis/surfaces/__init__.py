"""Control surfaces of fuzzy maps and the features a control engineer reads off.

A control surface is one output of a fuzzy map (``v`` or ``omega``) over a
grid of distance ``D`` (m) and heading error ``phi_e`` (rad), evaluated in
one vectorised call of the map (never a Python double loop). This package
only computes; :mod:`zfl_analysis.analysis.plots` draws.

>>> import zfl_analysis as zfl
>>> s = zfl.analysis.control_surface("zfl", output="omega")
>>> s.values.shape == (s.D.size, s.phi_e.size)
True
>>> d = zfl.analysis.surface_difference(s, zfl.analysis.control_surface("fl1"))
>>> feats = zfl.analysis.surface_features("zfl")
>>> print(feats.summary())                                # doctest: +SKIP

Features (:func:`surface_features`):

* **local gain** ``d omega / d phi_e`` at ``phi_e = 0`` for every ``D``
  (the small-signal gain of the heading loop), and the **largest slope**
  of every ``omega(phi_e)`` slice with where it occurs (a sampled heading
  loop has a period-2 orbit at some operating point exactly when a chord
  of the slice is as steep as ``2 / h``; see
  :mod:`zfl_analysis.analysis.describing`);
* the **dead band** around ``phi_e = 0``: the heading errors that command
  less than 1 % of the largest turn rate;
* **terraces**: along a slice, each rule cell's slope profile normalised
  by the cell's secant (type-1 bilinear interpolation has 1 everywhere;
  Z-FL's inverse-distance weighting has 0 at the rule cores and a steep
  middle);
* **monotonicity violations**: steps of the surface against the direction
  of the rule table (e.g. ``omega`` decreasing while ``phi_e`` increases,
  or ``v`` dipping between two distance cores that both command ``F``).

Modules: :mod:`.grid` (maps, grids, surfaces and differences),
:mod:`.reliability` (the effect of rule reliabilities), :mod:`.slopes`
(local gain, largest slope, dead band), :mod:`.rule_table` (terraces and
monotonicity against the rule table), :mod:`.features` (the report); this
package re-exports their public names.
"""
from .features import SurfaceFeatures, surface_features
from .grid import (OUTPUT_UNITS, ControlSurface, as_fuzzy_map, control_surface,
                   default_grid, surface_difference)
from .reliability import ReliabilityEffect, reliability_effect, select_rules
from .rule_table import monotonicity_violations, terraces
from .slopes import dead_band, local_gain, max_slope

__all__ = ["ControlSurface", "control_surface", "surface_difference",
           "as_fuzzy_map", "select_rules", "ReliabilityEffect",
           "reliability_effect", "local_gain", "max_slope", "dead_band",
           "terraces", "monotonicity_violations", "SurfaceFeatures",
           "surface_features", "default_grid", "OUTPUT_UNITS"]
