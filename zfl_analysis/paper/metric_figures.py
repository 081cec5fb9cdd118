"""The paper's metric figures (Figs. 13-15) and their rivals' companion.

Bars of the paper's metrics per scenario and controller, drawn from
long-form metric rows (``metrics.csv``): :func:`metric_summary_figure`
(one noise level, the paper's layout) and :func:`rivals_summary_figure`
(Z-FL against the rivals, every noise level). A metric that is the same
for every controller in every seed of a scenario gets no bars, only its
value written in the panel (:data:`SAME_NOTE`). Re-exported by
:mod:`zfl_analysis.paper.figures`.

>>> from zfl_analysis.paper.metric_figures import metric_summary_figure
>>> rows = [{"scenario": "line", "controller": c, "noise": "none",
...          "seed": 0, "metric": "IAE_D", "value": v}
...         for c, v in (("zfl", 5.0), ("fl1", 4.1))]
>>> fig = metric_summary_figure(rows, metrics=("IAE_D",))
>>> [t.get_text() for t in fig.axes[0].get_xticklabels()]
['Z-FL', 'FL']
"""
from collections import defaultdict

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .. import figures as _figures
from .._numbers import format_number
from ..metrics import PAPER_METRICS
from ..noise import NOISE_LEVELS
from ..plotstyle import TWO_COLUMN, new_figure, styled
from .catalog import (default_controllers, is_extra, marked_name,
                      paper_scenarios, scenario_title)
from .reproduce.transient import UNITS

__all__ = ["metric_summary_figure", "rivals_summary_figure", "METRIC_COLORS",
           "METRIC_LABELS", "RIVAL_METRICS", "SAME_NOTE"]

#: Colours of the five metrics in the paper's summary figures ("IAE_xy
#: (blue), IAE_D (orange), MAE_xy (yellow), max(D) (purple) and RMSE_D
#: (green)" — MATLAB's default colour order).
METRIC_COLORS = {"IAE_xy": "#0072BD", "IAE_D": "#D95319",
                 "MAE_xy": "#EDB120", "max_D": "#7E2F8E",
                 "RMSE_D": "#77AC30"}
#: Metric names as the paper prints them.
METRIC_LABELS = {"IAE_xy": "IAE$_{xy}$", "IAE_D": "IAE$_D$",
                 "MAE_xy": "MAE$_{xy}$", "max_D": "max$_D$",
                 "RMSE_D": "RMSE$_D$"}
_NOISE_TITLES = {"none": "noise-free", "low": "low noise", "high": "high noise"}

def _title(name):
    return scenario_title(name)


def _paper_order(names):
    return default_controllers(dict.fromkeys(names))


# ------------------------------------------------------------- Figs. 13-15
def _collect(rows, noise, metrics):
    """``{(scenario, controller, metric): [values]}`` of one noise level,
    and ``{(scenario, metric): {(controller, seed): value}}``."""
    values = defaultdict(list)
    by_seed = defaultdict(dict)
    for r in rows:
        if str(r["noise"]) == str(noise) and r["metric"] in metrics:
            v = float(r["value"])
            values[r["scenario"], r["controller"], r["metric"]].append(v)
            by_seed[r["scenario"], r["metric"]][r["controller"],
                                                r.get("seed")] = v
    return values, by_seed


#: Legend entry of a metric that is the same for every controller.
SAME_NOTE = ("= value, no bars: the same for every controller "
             "(the start error: no information)")


def _same_cells(by_seed, controllers):
    """The (scenario, metric) cells equal for every controller (and seed)."""
    return {key for key, cell in by_seed.items()
            if _figures.same_for_every_controller(
                {k: v for k, v in cell.items() if k[0] in controllers})}


def _order(values, controllers, scenarios):
    if controllers is None:
        controllers = _paper_order(c for (_, c, _) in values)
    controllers = [c for c in controllers if any(k[1] == c for k in values)]
    if scenarios is None:
        scenarios = list(paper_scenarios()) + sorted(
            {k[0] for k in values} - set(paper_scenarios()))
    scenarios = [s for s in scenarios if any(k[0] == s for k in values)]
    return controllers, scenarios


def _positions(controllers):
    """x of each controller's group: the paper's, a gap, the extras."""
    paper = [c for c in controllers if not is_extra(c)]
    extra = [c for c in controllers if is_extra(c)]
    xpos = {c: float(i) for i, c in enumerate(paper)}
    xpos.update({c: len(paper) + 0.5 * bool(paper) + i
                 for i, c in enumerate(extra)})
    return xpos, paper, extra


def _bar_panel(ax, values, same, s, group, controllers, rng, ticks=True):
    """One scenario's bars of the metrics `group` (one unit), a group of
    bars per controller; a metric equal for every controller gets its
    value written instead of bars."""
    xpos, paper, extra = _positions(controllers)
    notes = [(m, np.mean([np.mean(values[s, c, m]) for c in controllers
                          if values.get((s, c, m))]))
             for m in group if (s, m) in same]
    drawn = [m for m in group if (s, m) not in same]
    width = 0.8 / max(len(drawn), 1)
    if extra and paper:
        ax.axvspan(xpos[extra[0]] - 0.5, xpos[extra[-1]] + 0.5, color="0.92",
                   zorder=0, linewidth=0)
    # One bar, one error-bar and one dot artist per panel (not per bar):
    # the same picture, far fewer artists.
    bar_x, bar_h, bar_c, hatched = [], [], [], []
    err_x, err_y, err_lo, err_hi, dot_x, dot_y = [], [], [], [], [], []
    for k, m in enumerate(drawn):
        for c in controllers:
            v = values.get((s, c, m))
            if not v:
                continue
            x = xpos[c] + (k - (len(drawn) - 1) / 2) * width
            mean = float(np.mean(v))
            bar_x.append(x)
            bar_h.append(mean)
            bar_c.append(METRIC_COLORS.get(m))
            hatched.append(is_extra(c) and bool(paper))
            if len(v) > 1:
                err_x.append(x)
                err_y.append(mean)
                err_lo.append(max(0.0, mean - min(v)))
                err_hi.append(max(0.0, max(v) - mean))
                jitter = (rng.random(len(v)) - 0.5) * width * 0.5
                dot_x += list(x + jitter)
                dot_y += list(v)
    bars = ax.bar(bar_x, bar_h, width * 0.95, color=bar_c, linewidth=0,
                  zorder=2)
    for patch, extra_bar in zip(bars, hatched):
        if extra_bar:
            patch.set_hatch("///")
            patch.set_edgecolor("white")
    if err_x:
        ax.errorbar(err_x, err_y, yerr=[err_lo, err_hi], color="black",
                    capsize=1.2, linewidth=0.6, linestyle="none", zorder=4)
        ax.plot(dot_x, dot_y, linestyle="none", marker=".", markersize=1.5,
                color="black", alpha=0.55, zorder=5)
    if notes:                 # head room: the notes sit above the bars
        top = max([h + e for h, e in zip(err_y, err_hi)] + bar_h + [0.0])
        ax.set_ylim(0, (top or 1.0) * (1.08 + 0.14 * len(notes)))
    for n, (m, level) in enumerate(notes):
        ax.text(0.03, 0.97 - 0.1 * n,
                f"= {METRIC_LABELS.get(m, m)} {format_number(level)} "
                f"{UNITS.get(m, '')}", transform=ax.transAxes, ha="left",
                va="top", fontsize=7, color=METRIC_COLORS.get(m), zorder=6,
                bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none",
                          alpha=0.8))
    if ticks:
        ax.set_xticks([xpos[c] for c in controllers],
                      [marked_name(c) for c in controllers], rotation=50,
                      ha="right", rotation_mode="anchor")
    else:
        ax.set_xticks([xpos[c] for c in controllers], [])
    ax.set_xlim(-0.6, max(xpos.values()) + 0.6)
    ax.set_ylim(bottom=0)
    ax.grid(True, axis="y", alpha=0.3, zorder=0)
    ax.set_axisbelow(True)


def _bar_legend(fig, metrics, same, extra):
    handles = [Patch(color=METRIC_COLORS.get(m), label=METRIC_LABELS.get(m, m)
                     + f" ({UNITS.get(m, '')})") for m in metrics]
    if same:
        handles.append(Line2D([], [], linestyle="none", marker="$=$",
                              color="0.3", label=SAME_NOTE))
    if extra:
        handles.append(Patch(facecolor="0.6", hatch="///", edgecolor="white",
                             label="† not in the paper"))
    fig.legend(handles=handles, loc="outside lower center",
               ncol=min(len(handles), 4), frameon=False)


def _unit_groups(metrics):
    groups = [[m for m in metrics if UNITS.get(m) == "m·s"],
              [m for m in metrics if UNITS.get(m) != "m·s"]]
    return [g for g in groups if g]


def _group_label(group):
    return (", ".join(METRIC_LABELS.get(m, m) for m in group)
            + f" ({UNITS.get(group[0], '')})")


@styled
def metric_summary_figure(rows, noise="none", controllers=None,
                          scenarios=None, metrics=PAPER_METRICS, title=None,
                          fig=None):
    """Figs. 13-15: the paper's five metrics per scenario and controller.

    The paper's layout: one panel per scenario, a group of bars per
    controller, one bar per metric in the paper's colours (IAE_xy blue,
    IAE_D orange, MAE_xy yellow, max_D purple, RMSE_D green). Because the
    integral metrics (m·s) are an order of magnitude larger than the
    others (m), each scenario has two panels, one per unit. A metric that
    is the same for every controller in every seed of a scenario (MAE_xy
    and max_D equal the start error in four of the five scenarios: by
    construction, not by the controllers) gets no bars there, only its
    value written in the panel ("= MAE_xy 2.1 m"), explained in the
    legend.

    Parameters
    ----------
    rows : iterable of mapping
        Long-form metric rows (e.g. ``metrics.csv``).
    noise : {"none", "low", "high"}
    controllers, scenarios : sequence of str, optional
        Default: those in `rows`, the paper's controllers first
        (``reproduce`` draws the paper's four; the rivals are in
        :func:`rivals_summary_figure`).
    metrics : sequence of str
    title : str, optional
        Default: the noise level and what bars and whiskers are (no
        figure number: that belongs in the caption); ``""`` for none.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.

    Returns
    -------
    matplotlib.figure.Figure
        Bars: mean over seeds; whiskers (noisy levels): the range over
        seeds (min to max); dots: the individual seeds. Extras: hatched
        bars on a grey band, names marked †.

    Raises
    ------
    ValueError
        If no row has noise level `noise`.
    """
    rows = list(rows)
    values, by_seed = _collect(rows, noise, set(metrics))
    if not values:
        raise ValueError(f"no metric rows with noise {noise!r}")
    controllers, scenarios = _order(values, controllers, scenarios)
    same = _same_cells(by_seed, controllers)
    groups = _unit_groups(metrics)
    n_seeds = max(len(v) for v in values.values())
    fig = new_figure(1.75 * len(groups) + 1.25, TWO_COLUMN, fig)
    axes = fig.subplots(len(groups), len(scenarios), squeeze=False)
    rng = np.random.default_rng(0)
    for j, s in enumerate(scenarios):
        for i, group in enumerate(groups):
            ax = axes[i, j]
            _bar_panel(ax, values, same, s, group, controllers, rng,
                       ticks=i == len(groups) - 1)
            if j == 0:
                ax.set_ylabel(_group_label(group))
            if i == 0:
                ax.set_title(_title(s))
    _bar_legend(fig, metrics, {k for k in same if k[0] in scenarios},
                any(is_extra(c) for c in controllers)
                and not all(is_extra(c) for c in controllers))
    if title is None:
        delta = NOISE_LEVELS.get(str(noise))
        spread = (f"; bars: mean over {n_seeds} seeds, whiskers: min–max, "
                  "dots: the seeds" if n_seeds > 1
                  else "; one deterministic run per controller")
        title = (f"Tracking metrics, {_NOISE_TITLES.get(noise, noise)}"
                 + (f" (δ = {delta:g} rad/s)" if delta else "") + spread)
    if title:
        fig.suptitle(title)
    return fig


#: The metrics of the rivals' companion of Figs. 13-15.
RIVAL_METRICS = ("IAE_xy", "IAE_D")


@styled
def rivals_summary_figure(rows, controllers=None, scenarios=None,
                          metrics=RIVAL_METRICS, title=None, fig=None):
    """Companion of Figs. 13-15: Z-FL against the rivals, every noise level.

    One row per noise level, one panel per scenario, the bars of
    :func:`metric_summary_figure` (mean over seeds, whiskers min-max,
    dots the seeds) for metrics of one unit (default the integral ones,
    IAE_xy and IAE_D, m·s).

    Parameters
    ----------
    rows : iterable of mapping
        Long-form metric rows of every noise level.
    controllers, scenarios : sequence of str, optional
        Default: those in `rows` (``reproduce``: Z-FL and the rivals).
    metrics : sequence of str, default ("IAE_xy", "IAE_D")
        Metrics of one unit.
    title : str, optional
        ``""`` for none.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If no row has one of `metrics`, or `metrics` mix units.
    """
    rows = list(rows)
    metrics = list(metrics)
    if len({UNITS.get(m) for m in metrics}) != 1:
        raise ValueError(f"metrics {metrics} mix units "
                         f"{sorted({str(UNITS.get(m)) for m in metrics})}: "
                         "one panel has one axis")
    levels = [(n, _collect(rows, n, set(metrics))) for n in NOISE_LEVELS]
    levels = [(n, v) for n, v in levels if v[0]]
    if not levels:
        raise ValueError(f"no metric rows with metrics {metrics}")
    everything = {k: v for _, (vals, _) in levels for k, v in vals.items()}
    controllers, scenarios = _order(everything, controllers, scenarios)
    fig = new_figure(1.35 * len(levels) + 1.05, TWO_COLUMN, fig)
    axes = fig.subplots(len(levels), len(scenarios), squeeze=False)
    rng = np.random.default_rng(0)
    same_any = set()
    for i, (noise, (values, by_seed)) in enumerate(levels):
        same = _same_cells(by_seed, controllers)
        same_any |= same
        for j, s in enumerate(scenarios):
            ax = axes[i, j]
            _bar_panel(ax, values, same, s, metrics, controllers, rng,
                       ticks=i == len(levels) - 1)
            if j == 0:
                ax.set_ylabel(f"{_NOISE_TITLES.get(noise, noise)}\n"
                              + _group_label(metrics))
            if i == 0:
                ax.set_title(_title(s))
    _bar_legend(fig, metrics, same_any,
                any(is_extra(c) for c in controllers)
                and not all(is_extra(c) for c in controllers))
    if title is None:
        title = ("Z-FL against the controllers the paper did not compare (†)"
                 "; bars: mean over the seeds, whiskers: min–max")
    if title:
        fig.suptitle(title)
    return fig
