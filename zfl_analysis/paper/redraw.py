"""Redraw the figures of the long studies from their committed tables.

``reproduce --plant p3dx`` (~1,000 CPU-s), ``reproduce --tuned``
(~3,700 CPU-s) and ``sensitivity`` (~360 CPU-s) draw figures from tables
they also write. Those figures are redrawn here from the tables alone, no
simulation, so a change of style reaches them in seconds:

=====================================  ====================================
figure                                 read from
=====================================  ====================================
``p3dx_fig_summary_{none,low,high}``   ``p3dx_metrics.csv``
``p3dx_fig_kinematic_vs_physics``      ``p3dx_summary.csv``
``tuned/tuned_comparison``             ``tuned/cells.csv``
``sensitivity/verdict_map``            ``sensitivity/verdicts.csv``
=====================================  ====================================

The p3dx tracking figures (``p3dx_fig_tracking_*``) draw whole time
responses, which no table holds: they need the runs
(``reproduce --plant p3dx``).

>>> from zfl_analysis.paper.redraw import redraw_committed
>>> paths = redraw_committed("paper_figures")          # doctest: +SKIP
"""
import csv
from pathlib import Path

from ..noise import NOISE_LEVELS
from ..plotstyle import save_figure
from .p3dx_experiments.report import comparison_figure, sec_v_summary_figure
from .p3dx_experiments.settings import PREFIX
from .sensitivity.report import verdict_map_from_csv
from .tuned.report import tuned_figure_from_csv

__all__ = ["redraw_committed", "REDRAWN"]

#: The tables each redrawn figure reads (relative to the folder).
REDRAWN = {f"{PREFIX}fig_summary_{n}": f"{PREFIX}metrics.csv"
           for n in NOISE_LEVELS}
REDRAWN.update({f"{PREFIX}fig_kinematic_vs_physics": f"{PREFIX}summary.csv",
                "tuned/tuned_comparison": "tuned/cells.csv",
                "sensitivity/verdict_map": "sensitivity/verdicts.csv"})


def _rows(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _save(fig, path, formats):
    import matplotlib.pyplot as plt

    try:
        return save_figure(fig, path.parent, path.name, formats)
    finally:
        plt.close(fig)


def redraw_committed(folder="paper_figures"):
    """Redraw every figure of :data:`REDRAWN` whose table is in `folder`.

    Formats as the commands write them: PNG for ``p3dx_*``, PNG and SVG
    for ``tuned/`` and ``sensitivity/``.

    Parameters
    ----------
    folder : str or Path, default "paper_figures"

    Returns
    -------
    list of Path
        The files written (none for a study whose table is absent).

    Raises
    ------
    ValueError
        If a table is malformed (naming the file).
    """
    import matplotlib
    matplotlib.use("Agg")

    folder = Path(folder)
    written = []
    metrics = folder / f"{PREFIX}metrics.csv"
    if metrics.is_file():
        rows = _rows(metrics)
        seeds = len({r["seed"] for r in rows})
        for noise in NOISE_LEVELS:
            if any(r["noise"] == noise for r in rows):
                written += _save(sec_v_summary_figure(rows, noise, seeds),
                                 folder / f"{PREFIX}fig_summary_{noise}",
                                 ("png",))
    summary = folder / f"{PREFIX}summary.csv"
    if summary.is_file():
        rows = _rows(summary)
        controllers = list(dict.fromkeys(r["controller"] for r in rows))
        scenarios = [s for s in dict.fromkeys(r["scenario"] for r in rows)
                     if s != "sum"]
        seeds = sorted({int(r["n"]) for r in rows})
        if len(seeds) != 1:
            raise ValueError(f"{summary}: cells of {seeds} seeds; expected "
                             "one number")
        written += _save(comparison_figure(rows, controllers, scenarios,
                                           seeds[0]),
                         folder / f"{PREFIX}fig_kinematic_vs_physics",
                         ("png",))
    cells = folder / "tuned" / "cells.csv"
    if cells.is_file():
        written += _save(tuned_figure_from_csv(cells),
                         folder / "tuned" / "tuned_comparison",
                         ("png", "svg"))
    verdicts = folder / "sensitivity" / "verdicts.csv"
    if verdicts.is_file():
        written += _save(verdict_map_from_csv(verdicts),
                         folder / "sensitivity" / "verdict_map",
                         ("png", "svg"))
    return written
