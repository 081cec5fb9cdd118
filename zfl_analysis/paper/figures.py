"""The paper's figures (Figs. 5, 7-15), each returned as a matplotlib Figure.

Like :mod:`zfl_analysis.figures` (whose panels the tracking figures reuse),
these functions only draw: they take a rule base, scenarios, runs or
metric rows computed elsewhere and never show or save. Figures are
pyplot-managed (``fig.show()`` works), drawn at print size in the
publication style (:mod:`zfl_analysis.plotstyle`: 7.16 in wide, fonts of
at least 7 pt) and accept ``fig=`` to draw into a figure of yours.
``zfl-analysis reproduce`` saves them as ``paper_figures/figNN_*.png``
and ``.svg`` (``--format png,pdf,svg``); the figure number is in the file
name and the folder's index, not in the figure.

================================  ==========================================
function                          paper
================================  ==========================================
:func:`membership_figure`         Fig. 5 — MFs of D, phi_e and the
                                  reliability terms S, U, A
:func:`scenarios_figure`          Fig. 7 — the five references, start poses
:func:`paper_tracking_figure`     Figs. 8-12 — trajectories, X/Y errors,
                                  linear velocity of every controller
:func:`metric_summary_figure`     Figs. 13-15 — the five metrics per
                                  scenario and controller (noise-free, low,
                                  high; spread over seeds)
:func:`rivals_tracking_figure`    companion of Figs. 8-12: Z-FL and the
                                  rivals, paths and D(t) of every scenario
:func:`rivals_summary_figure`     companion of Figs. 13-15: Z-FL and the
                                  rivals, IAE_xy and IAE_D, every noise
================================  ==========================================

The paper's figures show the paper's four controllers (Z-FL, FL,
FL-Type 2, FL-PID); ``reproduce`` draws the controllers it did not compare
(NMPC, Kanayama, pure pursuit) in companion figures against Z-FL
(``*_rivals``). Where rivals appear they are marked † (their spec's
``marked_label``): dash-dotted lines in the tracking figures, hatched bars
on a grey band in the summaries.

>>> import zfl_analysis as zfl
>>> from zfl_analysis.paper import figures as fp
>>> fig = fp.membership_figure()                      # doctest: +SKIP
>>> fig = fp.paper_tracking_figure([zfl.run(c, "circle")
...                                 for c in ("zfl", "fl1")])  # doctest: +SKIP
"""
from collections import defaultdict

import numpy as np

from .. import figures as _figures
from ..plotstyle import TWO_COLUMN, new_figure, styled
from ..scenarios import scenario as make_scenario
from .catalog import (default_controllers, is_extra, marked_name,
                      paper_scenarios, scenario_title)
from .metric_figures import (METRIC_COLORS, METRIC_LABELS,  # noqa: F401
                             RIVAL_METRICS, SAME_NOTE, metric_summary_figure,
                             rivals_summary_figure)

__all__ = ["membership_figure", "scenarios_figure", "paper_tracking_figure",
           "metric_summary_figure", "rivals_tracking_figure",
           "rivals_summary_figure", "METRIC_COLORS", "METRIC_LABELS",
           "RIVAL_METRICS", "SAME_NOTE"]

_TERM_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                "#17becf", "#8c564b", "#e377c2")


def _title(name):
    return scenario_title(name)


# ------------------------------------------------------------------ Fig. 5
def _triangle_polyline(a, b, c):
    """Vertices of a triangular MF (exact: it is piecewise linear)."""
    return ([a, b, c], [0.0 if b > a else 1.0, 1.0, 0.0 if c > b else 1.0])


def _draw_terms(ax, names, triangles, lo, hi, label_y=1.04):
    for k, (name, (a, b, c)) in enumerate(zip(names, triangles)):
        color = _TERM_COLORS[k % len(_TERM_COLORS)]
        xs, ys = _triangle_polyline(a, b, c)
        ax.plot(xs, ys, color=color, linewidth=1.0)
        ax.fill_between(xs, ys, color=color, alpha=0.06, linewidth=0)
        ax.text(b, label_y, name, rotation=90, ha="center", va="bottom",
                fontsize=7, color=color, clip_on=False)
    ax.set_xlim(lo, hi)
    ax.set_ylim(0, 1.0)
    ax.set_ylabel("membership μ")
    ax.grid(True, alpha=0.25)


@styled
def membership_figure(rule_base=None, fig=None):
    """Fig. 5: membership functions of D, phi_e and the reliability terms.

    Parameters
    ----------
    rule_base : RuleBase or path, optional
        Default the paper's Table 1 (``data/paper_table1.toml``; the paper
        gives no numbers, docs/method.md §2 lists ours).
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 x 6 in.

    Returns
    -------
    matplotlib.figure.Figure
        (a) the nine terms of D (m), (b) the seventeen of phi_e (deg),
        (c) the reliability terms on [0, 1] with their GMIRs P(.)
        (Table 1 uses U throughout).
    """
    from ..fuzzy import load_rule_base
    from ..fuzzy.sets import gmir

    from ..maps import OMEGA_MAX_PRESETS

    rb = rule_base if hasattr(rule_base, "inputs") else load_rule_base(
        rule_base, scales={"omega_max": OMEGA_MAX_PRESETS["rad_s"]})
    fig = new_figure(6.0, TWO_COLUMN, fig)
    axes = fig.subplots(3, 1, height_ratios=(1, 1, 0.9))
    letters = "abc"
    for k, var in enumerate(rb.inputs[:2]):
        ax = axes[k]
        tri = np.asarray(var.triangles)
        _draw_terms(ax, var.term_names, tri, tri[:, 1].min(),
                    tri[:, 1].max())
        unit = {"deg": "deg"}.get(var.unit, var.unit)
        what = {"D": "distance D", "phi_e": "heading error φ$_e$"}.get(
            var.name, var.name)
        ax.set_xlabel(f"{what} ({unit})")
        ax.set_title(f"({letters[k]}) {what}: {var.n_terms} terms "
                     f"(antecedent reliability {', '.join(sorted(set(var.reliability)))})",
                     loc="left", pad=24)
        if var.unit == "deg":
            ax.set_xticks(np.arange(-180, 181, 45))
    ax = axes[2]
    names = list(rb.reliability)
    tris = np.array([rb.reliability[n] for n in names])
    full = {"S": "S (sometimes)", "U": "U (usually)", "A": "A (always)"}
    for k, (name, (a, b, c)) in enumerate(zip(names, tris)):
        color = ("#2ca02c", "#1f77b4", "#d62728")[k % 3]
        xs, ys = _triangle_polyline(a, b, c)
        P = float(gmir(np.array([a, b, c])))
        ax.plot(xs, ys, color=color, linewidth=1.2,
                label=f"{full.get(name, name)} = ({a:g}, {b:g}, {c:g}), "
                      f"P = {P:.3f}")
        ax.axvline(P, color=color, linestyle=":", linewidth=1)
    ax.set_xlim(0, 1.0)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("probability (dimensionless)")
    ax.set_ylabel("membership μ")
    ax.set_title("(c) reliability terms (dotted: GMIR P, eq. 17)",
                 loc="left")
    ax.legend(loc="upper left")
    ax.grid(True, alpha=0.25)
    fig.suptitle("Membership functions of the Z-FL rule base "
                 f"({rb.n_rules} rules; {rb.source.split('/')[-1]})")
    return fig


# ------------------------------------------------------------------ Fig. 7
def _arrow(ax, x, y, dx, dy, color, lw=0.9, scale=8):
    ax.annotate("", xy=(x + dx, y + dy), xytext=(x, y),
                arrowprops=dict(arrowstyle="-|>", color=color, lw=lw,
                                mutation_scale=scale), zorder=5)


@styled
def scenarios_figure(scenarios=None, real_robot=False, fig=None):
    """Fig. 7: the reference paths with their start poses.

    Parameters
    ----------
    scenarios : sequence of str
        Default the paper's five, in its order.
    real_robot : bool
        Draw the Sec. V start heading (0 rad) instead of -pi.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per scenario: the reference over [0, T] (arrows: its
        direction of travel every T/6), its point at t = 0 (square) and
        at t = T (triangle), and the robot's start pose (dot, heading
        arrow).
    """
    scenarios = paper_scenarios() if scenarios is None else scenarios
    scs = [make_scenario(s, real_robot=real_robot) for s in scenarios]
    ncols = 3
    nrows = -(-(len(scs) + 1) // ncols)
    fig = new_figure(2.45 * nrows, TWO_COLUMN, fig)
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for k, (ax, sc) in enumerate(zip(axes, scs)):
        t = np.linspace(0, sc.T, 1501)
        x, y = sc.reference(t)
        ax.plot(x, y, color="#1f77b4", linewidth=1.2)
        span = max(np.ptp(x), np.ptp(y), 0.5)
        for tk in np.linspace(0, sc.T, 7)[:-1] + sc.T / 12:
            px, py = sc.reference(tk)
            vx, vy = sc.reference_velocity(tk)
            sp = np.hypot(vx, vy)
            if sp > 1e-9:
                L = 0.06 * span
                _arrow(ax, float(px), float(py), L * vx / sp, L * vy / sp,
                       "#1f77b4")
        ax.plot(*sc.reference(0.0), marker="s", color="#1f77b4",
                markerfacecolor="white", markersize=5, linestyle="none")
        ax.plot(*sc.reference(sc.T), marker="^", color="#1f77b4",
                markersize=5, linestyle="none")
        x0, y0, th0 = sc.initial_pose
        ax.plot([x0], [y0], marker="o", color="black", markersize=4.5,
                linestyle="none")
        L = 0.15 * span
        _arrow(ax, x0, y0, L * np.cos(th0), L * np.sin(th0), "black",
               lw=1.2, scale=10)
        right = x0 > 0.5 * (x.min() + x.max())
        heading = {0.0: "0", -np.pi: "−π", np.pi: "π"}.get(
            float(th0), f"{th0:.2f}")
        # below the start when it is at the top of the path, else above
        low = y0 >= y.max() - 0.1 * np.ptp(y)
        ax.annotate(f"start ({x0:g} m, {y0:g} m, {heading} rad)",
                    (x0, y0), xytext=(6 if right else -6, -8 if low else 9),
                    textcoords="offset points",
                    ha="right" if right else "left",
                    va="top" if low else "bottom",
                    fontsize=7, bbox=dict(boxstyle="round,pad=0.2",
                                          fc="white", ec="none", alpha=0.8))
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(True, alpha=0.3)
        speed = sc.reference_speed(t)
        v_text = (f"v$_r$ = {speed.mean():.2f} m/s"
                  if np.ptp(speed) < 1e-6 else
                  f"v$_r$ {speed.min():.2f}–{speed.max():.2f} m/s")
        ax.set_title(f"({'abcde'[k] if k < 5 else k}) {_title(sc.name)}\n"
                     f"T = {sc.T:g} s, {v_text}")
    legend_ax = axes[len(scs)]
    legend_ax.axis("off")
    handles = [
        legend_ax.plot([], [], color="#1f77b4", lw=1.2,
                       label="reference path (arrows: direction)")[0],
        legend_ax.plot([], [], marker="s", color="#1f77b4",
                       markerfacecolor="white", linestyle="none",
                       label="reference at t = 0")[0],
        legend_ax.plot([], [], marker="^", color="#1f77b4", linestyle="none",
                       label="reference at t = T")[0],
        legend_ax.plot([], [], marker="o", color="black", linestyle="none",
                       label="robot start (arrow: heading)")[0]]
    legend_ax.legend(handles=handles, loc="center", frameon=False,
                     fontsize=8)
    for ax in axes[len(scs) + 1:]:
        ax.axis("off")
    h = scs[0].h
    fig.suptitle("Reference scenarios and start poses "
                 f"(h = {h:g} s{', real-robot start heading' if real_robot else ''})")
    return fig


# -------------------------------------------------------------- Figs. 8-12
def _paper_order(names):
    return default_controllers(dict.fromkeys(names))


@styled
def paper_tracking_figure(results, title=None, speed="ground", fig=None):
    """Figs. 8-12: trajectories, X/Y errors and linear velocity.

    Parameters
    ----------
    results : sequence of RunResult
        Runs of one scenario (the paper: noise-free, one per controller;
        ``reproduce`` draws the paper's four, and Z-FL with the rivals in
        a companion figure).
    title : str, optional
        Default: the scenario, noise and step (no figure number: that
        belongs in the caption); ``""`` for none.
    speed : {"ground", "command"}, default "ground"
        Bottom panel: the speed the robot achieved (the paper's "achieved
        linear velocity") or the commanded ``v``.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.

    Returns
    -------
    matplotlib.figure.Figure
        :func:`zfl_analysis.figures.tracking_figure` with the paper's four
        controllers first, under their spec's labels, and the others drawn
        dash-dotted and marked †.
    """
    results = list(results)
    order = _paper_order(r.controller for r in results)
    results.sort(key=lambda r: order.index(r.controller))
    sc = results[0].scenario
    extras = [c for c in order if is_extra(c)]
    if title is None:
        noises = ", ".join(dict.fromkeys(str(r.noise) for r in results))
        title = (f"{_title(sc.name)} trajectory tracking (noise {noises}, "
                 f"h = {sc.h:g} s)")
    fig = _figures.tracking_figure(results, title=title, extras=extras,
                                   names={c: marked_name(c) for c in order},
                                   speed=speed, fig=fig)
    if speed == "ground":
        fig.axes[-1].set_ylabel("speed |Δp|/h (m/s)")
    # Z-FL on top, then the paper's order; the extras underneath.
    labels = {marked_name(c): rank for rank, c in enumerate(order)}
    for ax in fig.axes:
        for line in ax.get_lines():
            rank = labels.get(line.get_label())
            if rank is not None:
                line.set_zorder(3.0 - rank / (len(order) + 1))
    return fig


@styled
def rivals_tracking_figure(results, title=None, fig=None):
    """Companion of Figs. 8-12: Z-FL and the rivals on every scenario.

    Parameters
    ----------
    results : sequence of RunResult
        Runs of several scenarios (``reproduce``: noise-free, Z-FL and the
        rivals).
    title : str, optional
        ``""`` for none.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.

    Returns
    -------
    matplotlib.figure.Figure
        Top row: the paths of each scenario
        (:func:`zfl_analysis.figures.plot_trajectories`); bottom row: the
        distance to the reference D(t), log scale. One legend below.
    """
    results = list(results)
    if not results:
        raise ValueError("need at least one RunResult to plot")
    by = defaultdict(list)
    for r in results:
        by[r.scenario.name].append(r)
    scenarios = [s for s in paper_scenarios() if s in by] + sorted(
        set(by) - set(paper_scenarios()))
    order = _paper_order(r.controller for r in results)
    extras = [c for c in order if is_extra(c)]
    names = {c: marked_name(c) for c in order}
    fig = new_figure(3.5, TWO_COLUMN, fig)
    axes = fig.subplots(2, len(scenarios), squeeze=False,
                        height_ratios=(1.35, 1))
    for j, s in enumerate(scenarios):
        runs = sorted(by[s], key=lambda r: order.index(r.controller))
        _figures.plot_trajectories(runs, ax=axes[0, j], legend=False,
                                   extras=extras, names=names)
        axes[0, j].set_title(_title(s))
        axes[0, j].set_xlabel("x (m)", labelpad=1)
        if j:
            axes[0, j].set_ylabel("")
        ax = axes[1, j]
        for r in runs:
            ls = "-." if r.controller in extras else "-"
            ax.plot(r.response.time, np.maximum(r.signal("D"), 1e-4),
                    color=_figures.controller_color(r.controller),
                    linestyle=ls, linewidth=0.9)
        ax.set_yscale("log")
        ax.set_xlim(0, runs[0].scenario.T)
        ax.set_xlabel("t (s)", labelpad=1)
        ax.grid(True, alpha=0.3)
        if j == 0:
            ax.set_ylabel("D (m), floor 10$^{-4}$")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center",
               ncol=min(len(labels), 5), frameon=False)
    if title is None:
        noises = ", ".join(dict.fromkeys(str(r.noise) for r in results))
        title = ("Z-FL against the controllers the paper did not compare (†)"
                 f": noise {noises}, h = {results[0].scenario.h:g} s")
    if title:
        fig.suptitle(title)
    return fig
