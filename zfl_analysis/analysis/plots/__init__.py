"""Figures of the analysis: control surfaces and describing functions.

Every function only draws what :mod:`~zfl_analysis.analysis.surfaces` and
:mod:`~zfl_analysis.analysis.describing` computed. Axes-level functions
take ``ax=`` (a new figure is made when it is omitted) and return the
matplotlib :class:`~matplotlib.figure.Figure`; the ``*_figure`` functions
lay out several panels and take ``fig=``. New figures are pyplot-managed
(``fig.show()`` works) and drawn in the publication style
(:mod:`zfl_analysis.plotstyle`: IEEE column widths, fonts of at least
7 pt).

>>> import zfl_analysis as zfl
>>> from zfl_analysis.analysis import plots
>>> s = zfl.analysis.control_surface("zfl")
>>> fig = plots.plot_surface_heatmap(s)
>>> fig.savefig("omega.png")                              # doctest: +SKIP

Modules: :mod:`.surface_plots` (control surfaces), :mod:`.describing_plots`
(describing functions and the simulated heading loop), :mod:`.firing_plots`
(rule activations), :mod:`.common`
(labels, axes); this package re-exports their public names.
"""
from .common import output_label
from .describing_plots import (describing_function_figure,
                               plot_describing_gain, plot_heading_simulation,
                               plot_nyquist_df, wrap_display)  # noqa: F401
from .firing_plots import plot_firing_heatmap, ruleview_figure
from .surface_plots import (plot_slices, plot_surface_3d, plot_surface_heatmap,
                            reliability_figure, surface_figure)

__all__ = ["plot_surface_3d", "plot_surface_heatmap", "plot_slices",
           "surface_figure", "reliability_figure", "plot_nyquist_df",
           "plot_describing_gain", "plot_heading_simulation",
           "describing_function_figure", "output_label",
           "plot_firing_heatmap", "ruleview_figure"]
