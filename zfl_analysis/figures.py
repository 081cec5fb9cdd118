"""Tracking and metric figures of any runs, each a pyplot-managed Figure.

The functions here only draw. They read :class:`~zfl_analysis.RunResult`
objects (or rows of a metrics table) that were computed elsewhere, never
simulate, and never call ``pyplot.show``. Figures are made through
``pyplot`` (:func:`~zfl_analysis.plotstyle.new_figure`), so ``fig.show()``
and ``plt.show()`` work; they are drawn in the publication style
(:mod:`zfl_analysis.plotstyle`: IEEE column widths, fonts of at least
7 pt at print size) and saved with
:func:`~zfl_analysis.plotstyle.save_figure` (PNG at 300 dpi, PDF with
TrueType fonts, SVG with editable text). Controllers are labelled by
their specs (``ControllerSpec.marked_label``: "Z-FL", "NMPC†").

>>> import zfl_analysis as zfl
>>> from zfl_analysis.figures import tracking_figure
>>> runs = [zfl.run(c, "circle") for c in ("zfl", "fl1")]
>>> fig = tracking_figure(runs, title="Circle")       # as paper Figs. 8-12
>>> [t.get_text() for t in fig.legends[0].get_texts()][:2]
['Z-FL', 'FL']
>>> fig.savefig("circle.png")                         # doctest: +SKIP

Every axes-level helper takes ``ax=`` (a new figure is made when it is
omitted) and returns the axes, so panels can be combined freely. The
paper's own figures (Figs. 5, 7-15, with its controller names and the
extras marked) are in :mod:`zfl_analysis.paper.figures`.
"""
from collections import defaultdict

import numpy as np

from .metrics import METRIC_UNITS, PAPER_METRICS
from .plotstyle import ONE_COLUMN, TWO_COLUMN, new_figure, styled
from .scenarios import scenario_spec
from .signals import REFERENCE_OUTPUT
from .statistics import mean_ci
from .systems.controllers import available_controllers, controller_spec

__all__ = ["tracking_figure", "plot_trajectories", "plot_tracking_errors",
           "plot_velocity", "metrics_bar_figure", "controller_color",
           "controller_label", "same_for_every_controller"]

#: Relative spread under which a metric counts as the same for every
#: controller: the tables' precision (NMPC's rows have 4 significant
#: digits, so two equal values differ by up to 5e-4 after rounding).
SAME_RTOL = 1e-3

#: Colour cycle (matplotlib "tab10"); controllers get colours in the order
#: of :func:`~zfl_analysis.available_controllers`, so a controller has the
#: same colour in every figure.
_PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
            "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")
_LINESTYLES = ("-", "--", ":", "-.")
_REFERENCE_STYLE = dict(color="black", linestyle="--", linewidth=1.2)


def controller_color(name, extra=()):
    """Colour of controller `name`, fixed across figures.

    Parameters
    ----------
    name : str
        Controller name.
    extra : sequence of str, optional
        Names that are not registered controllers (e.g. a custom system's
        name), coloured after the registered ones in this order.

    Returns
    -------
    str
        A hex colour.
    """
    names = list(available_controllers())
    names += [n for n in extra if n not in names]
    index = names.index(name) if name in names else len(names)
    return _PALETTE[index % len(_PALETTE)]


def controller_label(name):
    """Display name of controller `name`: its spec's label, with † for a
    controller the paper did not compare (its name if unregistered).

    >>> controller_label("zfl"), controller_label("nmpc")
    ('Z-FL', 'NMPC†')
    """
    try:
        return controller_spec(name).marked_label
    except ValueError:
        return str(name)


def same_for_every_controller(values, rtol=SAME_RTOL):
    """Whether a metric is the same for every controller in every seed.

    Such a metric carries no information about the controllers (e.g.
    MAE_xy and max_D, when the largest error is the start error: it is
    the same for every controller by construction).

    Parameters
    ----------
    values : mapping
        ``{(controller, seed): value}`` of one scenario and metric.
    rtol : float, default :data:`SAME_RTOL`

    Returns
    -------
    bool
        False for fewer than two controllers.

    Examples
    --------
    >>> same_for_every_controller({("zfl", 0): 2.1, ("fl1", 0): 2.1})
    True
    >>> same_for_every_controller({("zfl", 0): 2.1, ("fl1", 0): 1.0})
    False
    """
    by_seed = defaultdict(list)
    for (controller, seed), v in values.items():
        by_seed[seed].append(float(v))
    if len({c for c, _ in values}) < 2:
        return False
    return all(max(v) - min(v) <= rtol * max(abs(x) for x in v)
               for v in by_seed.values())


# --------------------------------------------------------------- helpers
def _as_list(results):
    if hasattr(results, "response"):
        return [results]
    results = list(results)
    if not results:
        raise ValueError("need at least one RunResult to plot")
    return results


def _common_scenario(results):
    names = {r.scenario.name for r in results}
    if len(names) > 1:
        raise ValueError("all runs of one tracking figure must share a "
                         f"scenario, got {sorted(names)}")
    return results[0].scenario


def _styles(results, extras=(), names=None):
    """(label, colour, linestyle) of every run.

    One colour per controller; several runs of one controller differ in
    line style, and their labels add what differs (noise, seed).
    Controllers in `extras` are drawn dash-dotted; `names` maps
    controller names to the labels shown (default
    :func:`controller_label`, "NMPC†").
    """
    extra = list(dict.fromkeys(r.controller for r in results))
    vary_noise = len({str(r.noise) for r in results}) > 1
    vary_seed = len({r.seed for r in results}) > 1
    names = names or {}
    count = defaultdict(int)
    styles = []
    for r in results:
        k = count[r.controller]
        count[r.controller] += 1
        details = ([f"noise {r.noise}"] if vary_noise else []) + (
            [f"seed {r.seed}"] if vary_seed else [])
        marked = r.controller in extras
        label = names.get(r.controller, controller_label(r.controller)) + (
            f" ({', '.join(details)})" if details else "")
        style = "-." if marked else _LINESTYLES[k % len(_LINESTYLES)]
        styles.append((label, controller_color(r.controller, extra), style))
    return styles


def _new_axes(ax, **subplot_kw):
    if ax is not None:
        return ax
    return new_figure(2.6, ONE_COLUMN).add_subplot(**subplot_kw)


def _scenario_title(name):
    try:
        return scenario_spec(name).title
    except (TypeError, ValueError):
        return str(name)


def _fine_time(sc, n=1001):
    """Times on [0, T] at least as fine as the scenario's samples."""
    return np.linspace(0.0, sc.T, max(n, sc.H))


def _errors(result):
    t = result.response.time
    xr, yr = (result.signal(s) for s in REFERENCE_OUTPUT)
    return t, xr - result.signal("x"), yr - result.signal("y")


# ------------------------------------------------------------ tracking
@styled
def plot_trajectories(results, ax=None, legend=True, *, extras=(),
                      names=None):
    """Reference and achieved paths in the x-y plane, start pose marked.

    Parameters
    ----------
    results : RunResult or list of RunResult
        Runs of one scenario.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure is made if omitted.
    legend : bool, default True
        Draw a legend in `ax`.
    extras : sequence of str, optional
        Controllers drawn dash-dotted (the paper's figures: its rivals).
    names : mapping, optional
        Label of each controller (default :func:`controller_label`).

    Returns
    -------
    matplotlib.axes.Axes
    """
    results = _as_list(results)
    sc = _common_scenario(results)
    ax = _new_axes(ax)
    # The reference path itself, finer than the samples (h = 1 s on the
    # real robot would draw it as a polygon).
    ax.plot(*sc.reference(_fine_time(sc)), label="reference", zorder=3,
            **_REFERENCE_STYLE)
    for r, (label, color, ls) in zip(results,
                                     _styles(results, extras, names)):
        ax.plot(r.signal("x"), r.signal("y"), color=color, linestyle=ls,
                linewidth=1.0, label=label, zorder=2)
        # End point, so a robot that barely moves still shows up.
        ax.plot(r.signal("x")[-1:], r.signal("y")[-1:], marker="X",
                color=color, markeredgecolor="white", markersize=6,
                markeredgewidth=0.5, linestyle="none", zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    # Arrow length relative to the drawn extent, so it reads on any scale.
    xr, yr = REFERENCE_OUTPUT
    xs = np.concatenate([np.concatenate([r.signal("x"), r.signal(xr)])
                         for r in results])
    ys = np.concatenate([np.concatenate([r.signal("y"), r.signal(yr)])
                         for r in results])
    extent = max(np.ptp(xs), np.ptp(ys), 1e-6)
    x0, y0, th0 = sc.initial_pose
    length = 0.12 * extent
    ax.plot([x0], [y0], marker="o", color="black", markersize=4.5,
            linestyle="none", label="start pose (arrow: heading)", zorder=4)
    ax.plot([], [], marker="X", color="0.4", linestyle="none",
            markersize=6, label="end of run")
    ax.annotate("", xy=(x0 + length * np.cos(th0), y0 + length * np.sin(th0)),
                xytext=(x0, y0), zorder=4,
                arrowprops=dict(arrowstyle="-|>", color="black", lw=1.0,
                                mutation_scale=9))
    xr0, yr0 = sc.reference(0.0)
    ax.plot([xr0], [yr0], marker="s", color="black", markerfacecolor="white",
            markersize=4.5, linestyle="none", label="reference at t = 0",
            zorder=4)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, alpha=0.3)
    if legend:
        ax.legend(loc="best", framealpha=0.85)
    return ax


@styled
def plot_tracking_errors(results, ax_x=None, ax_y=None, *, extras=(),
                         names=None):
    """Position errors ``X_e = xr - x`` and ``Y_e = yr - y`` over time.

    Parameters
    ----------
    results : RunResult or list of RunResult
    ax_x, ax_y : matplotlib.axes.Axes, optional
        Axes for ``X_e`` and ``Y_e``. If only `ax_x` is given, both errors
        go there (``X_e`` solid, ``Y_e`` dotted); if neither, a new figure
        with two axes is made.
    extras, names : optional
        As in :func:`plot_trajectories`.

    Returns
    -------
    (matplotlib.axes.Axes, matplotlib.axes.Axes)
        The axes of ``X_e`` and of ``Y_e`` (the same object when shared).
    """
    results = _as_list(results)
    if ax_x is None:
        fig = new_figure(2.4)
        ax_x, ax_y = fig.subplots(1, 2, sharey=True)
    shared = ax_y is None
    ax_y = ax_x if shared else ax_y
    for r, (label, color, ls) in zip(results,
                                     _styles(results, extras, names)):
        t, xe, ye = _errors(r)
        ax_x.plot(t, xe, color=color, linestyle=ls, linewidth=1.0,
                  label=f"{label}: X_e" if shared else label)
        ax_y.plot(t, ye, color=color, linestyle=":" if shared else ls,
                  linewidth=1.0, label=f"{label}: Y_e" if shared else label)
    for ax, name in ((ax_x, "X"), (ax_y, "Y")):
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.set_xlabel("t (s)")
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, results[0].scenario.T)
        if not shared:
            ax.set_ylabel(f"{name}_e = {name.lower()}r - {name.lower()} (m)")
            ax.set_title(f"Error in {name}")
    if shared:
        ax_x.set_ylabel("error (m)")
    return ax_x, ax_y


@styled
def plot_velocity(results, ax=None, reference=True, *, extras=(),
                  names=None, speed="command"):
    """Linear velocity over time: the command ``v``, or the speed achieved.

    Parameters
    ----------
    results : RunResult or list of RunResult
    ax : matplotlib.axes.Axes, optional
    reference : bool, default True
        Also draw the reference speed ``|d(xr, yr)/dt|`` (dashed black).
    extras, names : optional
        As in :func:`plot_trajectories`.
    speed : {"command", "ground"}, default "command"
        ``"command"``: the controller's output ``v``. ``"ground"``: the
        speed over ground ``|p_{k+1} - p_k| / h`` the robot achieved
        (differs from the command where the wheels clip or noise acts).

    Returns
    -------
    matplotlib.axes.Axes
    """
    results = _as_list(results)
    ax = _new_axes(ax)
    if reference:
        # Wide and grey underneath, so runs that match it stay visible.
        sc = results[0].scenario
        t = _fine_time(sc)
        ax.plot(t, sc.reference_speed(t), label="reference speed",
                color="0.55", linestyle="--", linewidth=1.8, zorder=1)
    if speed not in ("command", "ground"):
        raise ValueError(f"speed must be 'command' or 'ground', got "
                         f"{speed!r}")
    for r, (label, color, ls) in zip(results,
                                     _styles(results, extras, names)):
        t = r.response.time
        if speed == "ground":
            v = np.hypot(np.diff(r.signal("x")), np.diff(r.signal("y")))
            v = np.append(v / np.diff(t), np.nan)   # held over each step
        else:
            v = r.signal("v")
        ax.step(t, v, where="post", color=color,
                linestyle=ls, linewidth=1.0, label=label, zorder=2)
    ax.set_xlim(0, results[0].scenario.T)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("v (m/s)" if speed == "command"
                  else "speed over ground (m/s)")
    ax.grid(True, alpha=0.3)
    return ax


@styled
def tracking_figure(results, title=None, fig=None, *, extras=(),
                    names=None, speed="command"):
    """Trajectories, X/Y errors and linear velocity (as paper Figs. 8-12).

    Parameters
    ----------
    results : RunResult or list of RunResult
        Runs of one scenario, e.g. one per controller. Each controller is
        drawn in its own colour (:func:`controller_color`).
    title : str, optional
        Figure title; default names the scenario and the noise level(s);
        ``""`` for none.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (it should be empty); a new one otherwise
        (7.16 in wide, IEEE double column).
    extras : sequence of str, optional
        Controllers drawn dash-dotted (the paper's figures: its rivals).
    names : mapping, optional
        Label of each controller (default :func:`controller_label`).
    speed : {"command", "ground"}, default "command"
        Bottom right panel: the commanded ``v`` or the speed over ground
        (see :func:`plot_velocity`).

    Returns
    -------
    matplotlib.figure.Figure
        Left: reference and achieved paths, equal aspect, robot start
        pose with a heading arrow. Right, over time: ``X_e``, ``Y_e`` and
        the linear velocity with the reference speed. One legend below.

    Raises
    ------
    ValueError
        If `results` is empty or mixes scenarios.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> fig = tracking_figure([zfl.run("fl1", "line")], title="")
    >>> [ax.get_ylabel() for ax in fig.axes][1:]
    ['X$_e$ (m)', 'Y$_e$ (m)', 'v (m/s)']
    """
    results = _as_list(results)
    sc = _common_scenario(results)
    fig = new_figure(4.3, TWO_COLUMN, fig)
    grid = fig.add_gridspec(3, 2, width_ratios=(1.15, 1))
    ax_traj = fig.add_subplot(grid[:, 0])
    ax_x = fig.add_subplot(grid[0, 1])
    ax_y = fig.add_subplot(grid[1, 1], sharex=ax_x, sharey=ax_x)
    ax_v = fig.add_subplot(grid[2, 1], sharex=ax_x)
    style = dict(extras=extras, names=names)
    plot_trajectories(results, ax=ax_traj, legend=False, **style)
    plot_tracking_errors(results, ax_x=ax_x, ax_y=ax_y, **style)
    plot_velocity(results, ax=ax_v, speed=speed, **style)
    for ax, name in ((ax_x, "X"), (ax_y, "Y")):
        ax.set_title("")
        ax.set_xlabel("")
        ax.set_ylabel(f"{name}$_e$ (m)")
        ax.tick_params(labelbottom=False)
    for line in ax_v.get_lines()[1:]:   # thin and see-through: one
        line.set_linewidth(0.6)         # controller's chatter must not
        line.set_alpha(0.6)             # hide the others
    # One legend for all panels, below them, so it never hides data.
    # Runs first, then the reference items.
    handles, labels = ax_traj.get_legend_handles_labels()
    order = list(range(1, len(results) + 1)) + [0] + list(
        range(len(results) + 1, len(labels)))
    handles, labels = [handles[i] for i in order], [labels[i] for i in order]
    v_handles, v_labels = ax_v.get_legend_handles_labels()
    handles.insert(len(results) + 1, v_handles[0])
    labels.insert(len(results) + 1, v_labels[0])
    fig.legend(handles, labels, loc="outside lower center",
               ncol=min(len(labels), 5), frameon=False)
    if title is None:
        noises = ", ".join(dict.fromkeys(str(r.noise) for r in results))
        robot = ", real-robot settings" if sc.real_robot else ""
        title = (f"Trajectory tracking: {sc.name} (noise {noises}, "
                 f"h = {sc.h:g} s{robot})")
    if title:
        fig.suptitle(title)
    return fig


# -------------------------------------------------------------- summary
def _aggregate(rows, noise, metrics, spread="sd"):
    """Mean, spread (standard deviation, or the 95 % t-interval's
    half-width for ``spread="ci"``) and count of every metric value.

    Returns ``{(scenario, controller, metric): (mean, std, n)}``, the
    scenarios and controllers in order of first appearance, and the
    ``(scenario, metric)`` cells whose values are the same for every
    controller in every seed (:func:`same_for_every_controller`).
    """
    values = defaultdict(list)
    by_seed = defaultdict(dict)
    scenarios, controllers = {}, {}
    for row in rows:
        if str(row["noise"]) != str(noise) or row["metric"] not in metrics:
            continue
        scenarios.setdefault(row["scenario"])
        controllers.setdefault(row["controller"])
        v = float(row["value"])
        values[row["scenario"], row["controller"], row["metric"]].append(v)
        by_seed[row["scenario"], row["metric"]][
            row["controller"], row.get("seed")] = v
    if spread == "ci":
        stats = {key: (*mean_ci(v), len(v)) for key, v in values.items()}
    else:
        stats = {key: (float(np.mean(v)), float(np.std(v)), len(v))
                 for key, v in values.items()}
    same = {key for key, v in by_seed.items() if same_for_every_controller(v)}
    return stats, list(scenarios), list(controllers), same


#: How a cell that is the same for every controller is drawn.
_SAME_STYLE = dict(facecolor="0.85", edgecolor="0.45", hatch="....",
                   linewidth=0.5)
_SAME_LABEL = "same for every controller (no information)"


@styled
def metrics_bar_figure(rows, noise="none", metrics=PAPER_METRICS, title=None,
                       fig=None, spread="sd"):
    """Grouped bars of tracking metrics per scenario and controller.

    One panel per metric, one group of bars per scenario, one bar (in
    its colour) per controller, the bar height the mean over seeds and
    the error bar one standard deviation (or a confidence interval). A
    scenario where a metric is the same for every controller in every
    seed (MAE_xy and max_D are the start error when the robot only
    closes in) is drawn as one hatched grey bar, marked in the legend:
    it carries no information about the controllers.

    Parameters
    ----------
    rows : iterable of mapping
        Long-form metric rows with keys ``scenario, controller, noise,
        seed, metric, value`` (e.g. ``csv.DictReader`` of the
        ``metrics.csv`` written by ``zfl-analysis reproduce``); `value`
        may be a string.
    noise : str, default "none"
        Noise level whose rows are drawn.
    metrics : sequence of str, default PAPER_METRICS
        Metrics to draw, one panel each (two columns; the legend below).
    title : str, optional
        ``""`` for none.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.
    spread : {"sd", "ci"}, default "sd"
        Error bars: one standard deviation of the seeds (ddof 0), or the
        half-width of the 95 % Student-t confidence interval of their mean
        (:func:`zfl_analysis.statistics.mean_ci`).

    Returns
    -------
    matplotlib.figure.Figure
        As many panels as metrics, and the legend below them (or, for an
        odd count, in the last row's free cell: never an empty row).

    Raises
    ------
    ValueError
        If no row has noise level `noise` and one of `metrics`, or for an
        unknown `spread`.

    Examples
    --------
    >>> rows = [{"scenario": "line", "controller": c, "noise": "none",
    ...          "seed": 0, "metric": m, "value": v}
    ...         for c, v in (("zfl", 1.0), ("fl1", 2.0))
    ...         for m in ("IAE_D", "RMSE_D")]
    >>> fig = metrics_bar_figure(rows, metrics=("IAE_D", "RMSE_D"))
    >>> len(fig.axes), [t.get_text() for t in fig.legends[0].get_texts()]
    (2, ['Z-FL', 'FL'])
    """
    if spread not in ("sd", "ci"):
        raise ValueError(f"spread must be 'sd' or 'ci', got {spread!r}")
    metrics = tuple(metrics)
    stats, scenarios, controllers, same = _aggregate(rows, noise, metrics,
                                                     spread)
    if not stats:
        raise ValueError(f"no metric rows with noise {noise!r} and metrics "
                         f"{list(metrics)}")
    ncols = 2 if len(metrics) > 1 else 1
    nrows = -(-len(metrics) // ncols)
    fig = new_figure(1.75 * nrows + 0.7, TWO_COLUMN if ncols > 1
                     else ONE_COLUMN, fig)
    grid = fig.add_gridspec(nrows, ncols)
    axes = [fig.add_subplot(grid[k // ncols, k % ncols])
            for k in range(len(metrics))]
    # an odd count leaves one cell of the last row: the legend goes there
    spare = (fig.add_subplot(grid[nrows - 1, ncols - 1])
             if len(metrics) % ncols else None)
    pos = np.arange(len(scenarios))
    width = 0.8 / len(controllers)
    seeds = max(n for _, _, n in stats.values())
    for ax, metric in zip(axes, metrics):
        flat = [j for j, s in enumerate(scenarios) if (s, metric) in same]
        for k, name in enumerate(controllers):
            got = [stats.get((s, name, metric), (np.nan, 0.0, 0))
                   if (s, metric) not in same else (np.nan, 0.0, 0)
                   for s in scenarios]
            ax.bar(pos + (k - (len(controllers) - 1) / 2) * width,
                   [g[0] for g in got], width,
                   yerr=[g[1] for g in got] if seeds > 1 else None,
                   capsize=1.5, error_kw={"elinewidth": 0.6},
                   label=controller_label(name),
                   color=controller_color(name, controllers))
        if flat:
            common = [np.mean([stats[scenarios[j], c, metric][0]
                               for c in controllers
                               if (scenarios[j], c, metric) in stats])
                      for j in flat]
            ax.bar(pos[flat], common, 0.8, label=_SAME_LABEL, **_SAME_STYLE)
        unit = METRIC_UNITS.get(metric, "")
        ax.set_ylabel(f"{metric} ({unit})" if unit else metric)
        ax.set_xticks(pos, [_scenario_title(s) for s in scenarios])
        ax.grid(True, axis="y", alpha=0.3)
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if spare is not None:
        spare.axis("off")
        spare.legend(handles, labels, loc="center", ncol=2, frameon=False,
                     title="controller")
    else:
        fig.legend(handles, labels, loc="outside lower center",
                   ncol=min(len(labels), 4), frameon=False)
    if title is None:
        what = "sd" if spread == "sd" else "95 % CI (t)"
        extra = (f", mean ± {what} over {seeds} seeds" if seeds > 1 else "")
        title = f"Tracking metrics, noise {noise}{extra}"
    if title:
        fig.suptitle(title)
    return fig
